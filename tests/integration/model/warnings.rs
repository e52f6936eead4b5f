//! Unknown keys are warnings naming the path and the known keys; known files give none.

use super::*;

const TYPO_ROBOT: &str = r#"
name = "flat"
nmae = "typo"
base = [[300,0,0],[150,260,0],[-150,260,0],[-300,0,0],[-150,-260,0],[150,-260,0]]
platform = [[100,50,0],[-10,110,0],[-90,60,0],[-90,-60,0],[-10,-110,0],[100,-50,0]]
[home]
position = [0, 0, 500]
rotaton = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
[limit]
leg_length = [100.0, 900.0]
"#;

#[test]
fn unknown_keys_are_warnings_naming_path_and_known_keys() {
    let (g, warnings) = parse_robot_with_warnings(TYPO_ROBOT).unwrap();
    assert_eq!(g, parse_robot(TYPO_ROBOT).unwrap());
    assert_eq!(g.stroke(), None, "[limit] is not [limits]");
    assert_eq!(
        warnings,
        [
            "unknown key `home.rotaton` ignored (known: position, rotation)",
            "unknown key `limit` ignored (known: name, units, base, platform, home, limits, offsets, not_identified, provenance)",
            "unknown key `nmae` ignored (known: name, units, base, platform, home, limits, offsets, not_identified, provenance)",
        ]
    );
    let robot = format!(
        "{ROBOT}
[limits]
leg_length = [100.0, 900.0]
stroke = 3
"
    );
    assert_eq!(
        parse_robot_with_warnings(&robot).unwrap().1,
        ["unknown key `limits.stroke` ignored (known: leg_length)"]
    );

    let text = format!(
        "{MEASUREMENTS}comment = \"x\"\n[[pair]]\nclamped = [1, 3]\nposes = [[600.0, 611.0, 602.0, 613.0, 614.0, 615.0]]\npose = 1\n"
    );
    let (m, warnings) = parse_measurements_with_warnings(&text, &ParseOptions::default()).unwrap();
    assert_eq!(m, parse_measurements(&text).unwrap());
    assert_eq!(
        warnings,
        [
            "unknown key `pair[0].comment` ignored (known: clamped, driven, poses)",
            "unknown key `pair[1].pose` ignored (known: clamped, driven, poses)",
        ]
    );
    let text = MEASUREMENTS.replace("units", "unit");
    assert_eq!(
        parse_measurements_with_warnings(&text, &ParseOptions::default())
            .unwrap()
            .1,
        ["unknown key `unit` ignored (known: units, quantity, home, pair)"]
    );

    let text = PROTOCOL.replace("noise = { kind = \"uniform\", amplitude = 0.001 }", "nosie = { kind = \"uniform\", amplitude = 0.001 }\nnoise = { kind = \"uniform\", amplitude = 0.001, sigam = 2 }");
    let (p, warnings) = parse_protocol_with_warnings(&format!("{text}lenghts = [1.0]\n")).unwrap();
    assert_eq!(p.noise, Noise::Uniform { amplitude: 0.001 });
    assert_eq!(
        warnings,
        [
            "unknown key `noise.sigam` ignored (known: kind, amplitude, sigma)",
            "unknown key `nosie` ignored (known: units, noise, seed, record, pair)",
            "unknown key `pair[0].lenghts` ignored (known: clamped, angles, driven, lengths)",
        ]
    );
    // errors still win over warnings
    assert!(
        parse_protocol_with_warnings(
            "nosie = 1\nseed = -1\n[[pair]]\nclamped = [1, 2]\nangles = [3]\n"
        )
        .is_err()
    );
}

#[test]
fn known_files_give_no_warnings() {
    assert_eq!(
        parse_robot_with_warnings(ROBOT).unwrap().1,
        Vec::<String>::new()
    );
    assert_eq!(
        parse_protocol_with_warnings(PROTOCOL).unwrap().1,
        Vec::<String>::new()
    );
    let checks = ParseOptions::default();
    assert_eq!(
        parse_measurements_with_warnings(MEASUREMENTS, &checks)
            .unwrap()
            .1,
        Vec::<String>::new()
    );
    // everything the writers write is known
    let g = builtin("nategh-agheli-2009-measured")
        .unwrap()
        .with_stroke([400.0, 800.0])
        .unwrap();
    assert_eq!(
        parse_robot_with_warnings(&write_robot(&g, &["c"]))
            .unwrap()
            .1,
        Vec::<String>::new()
    );
    let p = parse_protocol("noise = { kind = \"gaussian\", sigma = 0.001 }\nseed = 2\n[[pair]]\nclamped = [1, 2]\nangles = [-40, 20]\n[[pair]]\nclamped = [1, 3]\ndriven = 4\nlengths = [600.0, 610.0]\nangles = [-10, 10]\n").unwrap();
    assert_eq!(
        parse_protocol_with_warnings(&write_protocol(&p, &["c"]))
            .unwrap()
            .1,
        Vec::<String>::new()
    );
    let m = simulate(&g, &p).unwrap().measurements;
    assert_eq!(
        parse_measurements_with_warnings(&write_measurements(&m, &["c"]), &checks)
            .unwrap()
            .1,
        Vec::<String>::new()
    );
    // and so is every good file of the corpus
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/good");
    for name in ["robot.toml", "robot-stroke.toml"] {
        assert_eq!(
            parse_robot_with_warnings(&read_file(data.join(name).to_str().unwrap()).unwrap())
                .unwrap()
                .1,
            Vec::<String>::new(),
            "{name}"
        );
    }
    assert_eq!(
        parse_protocol_with_warnings(
            &read_file(data.join("protocol.toml").to_str().unwrap()).unwrap()
        )
        .unwrap()
        .1,
        Vec::<String>::new()
    );
    assert_eq!(
        parse_measurements_with_warnings(
            &read_file(data.join("measurements.toml").to_str().unwrap()).unwrap(),
            &checks
        )
        .unwrap()
        .1,
        Vec::<String>::new()
    );
}
