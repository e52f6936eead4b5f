//! Files: I/O and syntax errors, invalid and missing keys, noise parameters, built-in names.

use super::*;

#[test]
fn io_errors_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.toml");
    let missing = missing.to_str().unwrap();
    for e in [
        load_robot(missing).unwrap_err(),
        read_file(missing).unwrap_err(),
    ] {
        assert!(
            matches!(&e, ModelError::Io { path, .. } if path == missing),
            "{e:?}"
        );
        assert!(e.to_string().contains(missing));
    }
    let e = load_robot(dir.path().to_str().unwrap()).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }), "{e:?}");
}

#[test]
fn syntax_errors_name_the_line() {
    for e in [
        parse_robot("name = \"x\"\nbase = [[1, 2, 3]").unwrap_err(),
        parse_measurements("units = \"mm\"\nhome = [1, 2, 3, 4, 5, 6,]]").unwrap_err(),
        parse_protocol("seed = 1\n[[pair]\n").unwrap_err(),
    ] {
        assert!(
            matches!(&e, ModelError::Syntax { message, line: Some(2) } if message.contains("line 2")),
            "{e:?}"
        );
    }
    // a value of the wrong type is a syntax error too, with its line
    let e = parse_protocol("seed = 1\nnoise = \"loud\"\n").unwrap_err();
    assert!(
        matches!(&e, ModelError::Syntax { message, line: Some(2) } if message.contains("line 2")),
        "{e:?}"
    );
    let e = robot_err("name = \"flat\"", "name = 3");
    assert!(matches!(&e, ModelError::Syntax { .. }), "{e:?}");
}

#[test]
fn invalid_key_wrong_count() {
    assert_invalid_key(
        robot_err("[[300,0,0],", "[[300,0,0],[1,1,1],"),
        "base",
        |p| matches!(p, KeyProblem::WrongCount { .. }),
        "expected 6 points (one per leg), got 7",
    );
    assert_invalid_key(
        robot_err("[[100,50,0],", "[[100,50],"),
        "platform[0]",
        |p| matches!(p, KeyProblem::PointSize { got: 2 }),
        "a point has 3 coordinates, got 2",
    );
    assert_invalid_key(
        robot_err("position = [0, 0, 500]", "position = [0, 500]"),
        "home.position",
        |p| matches!(p, KeyProblem::PointSize { got: 2 }),
        "3 coordinates",
    );
    assert_invalid_key(
        robot_err(
            "position = [0, 0, 500]",
            "position = [0, 0, 500]\nrotation = [[1, 0, 0]]",
        ),
        "home.rotation",
        |p| matches!(p, KeyProblem::WrongCount { .. }),
        "expected 3 rows, got 1",
    );
    assert_invalid_key(
        measurement_err("home = [600.0, ", "home = ["),
        "home",
        |p| matches!(p, KeyProblem::WrongCount { .. }),
        "expected 6 leg lengths (legs 1..6), got 5",
    );
    assert_invalid_key(
        measurement_err(", 605.5]", "]"),
        "pair[0].poses[0]",
        |p| matches!(p, KeyProblem::WrongCount { .. }),
        "got 5",
    );
    assert_invalid_key(
        measurement_err("clamped = [1, 2]", "clamped = [1]"),
        "pair[0].clamped",
        |p| matches!(p, KeyProblem::PairSize { got: 1 }),
        "a pair clamps 2 legs, got 1",
    );
    assert_invalid_key(
        protocol_err("lengths = [600.0, 610.0]", "lengths = []"),
        "pair[0].lengths",
        |p| matches!(p, KeyProblem::Empty { .. }),
        "no lengths",
    );
    assert_invalid_key(
        protocol_err(
            "lengths = [600.0, 610.0]",
            "lengths = [600.0, 610.0]\nangles = [1.0, 2.0, 3.0]",
        ),
        "pair[0].angles",
        |p| matches!(p, KeyProblem::HintCount { .. }),
        "3 angles given as hints for 2 lengths",
    );
}

#[test]
fn invalid_key_negative_length() {
    let text = format!(
        "{MEASUREMENTS}\n[[pair]]\nclamped = [1, 3]\nposes = [[600.0, 611.0, 602.0, 613.0, 614.0, 615.0], [600.0, 591.0, 602.0, 593.0, 594.0, 595.0], [600.0, 612.0, 602.0, -3.0, 615.0, 616.0]]\n"
    );
    let e = parse_measurements(&text).unwrap_err();
    assert_eq!(
        e.to_string(),
        "key `pair[1].poses[2][3]`: length must be positive, got -3 mm (if the file holds sensor readings, which may be zero or negative, say so with quantity = \"reading\")"
    );
    assert_invalid_key(
        measurement_err("home = [600.0,", "home = [0.0,"),
        "home[0]",
        |p| matches!(p, KeyProblem::RecordedLengthNotPositive { .. }),
        "must be positive, got 0 mm",
    );
    assert_invalid_key(
        protocol_err("[600.0, 610.0]", "[600.0, -610.0]"),
        "pair[0].lengths[1]",
        |p| matches!(p, KeyProblem::LengthNotPositive { .. }),
        "must be positive",
    );
}

#[test]
fn invalid_key_absurd_length() {
    assert_invalid_key(
        measurement_err("604.5, 605.5]", "604.5, 605500.0]"),
        "pair[0].poses[0][5]",
        |p| matches!(p, KeyProblem::LengthTooLarge { .. }),
        "absurd length 605500 mm",
    );
    assert_invalid_key(
        measurement_err("601.0, 602.0", "601.0, inf"),
        "home[2]",
        |p| {
            matches!(
                p,
                KeyProblem::NotFinite { .. } | KeyProblem::LengthNotFinite { .. }
            )
        },
        "not a finite number",
    );
    assert_invalid_key(
        protocol_err("[600.0, 610.0]", "[6e6, 610.0]"),
        "pair[0].lengths[0]",
        |p| matches!(p, KeyProblem::LengthTooLarge { .. }),
        "absurd length",
    );
    assert_invalid_key(
        protocol_err("amplitude = 0.001", "amplitude = nan"),
        "noise.amplitude",
        |p| matches!(p, KeyProblem::NoiseParameter { .. }),
        "finite number >= 0",
    );
}

#[test]
fn invalid_key_unknown_units() {
    assert_invalid_key(
        measurement_err("units = \"mm\"", "units = \"in\""),
        "units",
        |p| matches!(p, KeyProblem::UnknownUnits { .. }),
        "unknown units \"in\"",
    );
    assert_invalid_key(
        robot_err("name = \"flat\"", "name = \"flat\"\nunits = \"m\""),
        "units",
        |p| matches!(p, KeyProblem::UnknownUnits { .. }),
        "only \"mm\" is supported",
    );
}

#[test]
fn invalid_key_clamp_slipped() {
    assert_invalid_key(
        measurement_err("[600.0, 601.0, 590.0", "[600.0, 601.02, 590.0"),
        "pair[0].poses[1][1]",
        |p| matches!(p, KeyProblem::ClampSlipped { .. }),
        "the clamp slipped",
    );
    // within the tolerance it is accepted, and the tolerance is a parameter
    let text = MEASUREMENTS.replace("[600.0, 601.0, 590.0", "[600.0, 601.005, 590.0");
    parse_measurements(&text).unwrap();
    let strict = ParseOptions {
        clamp_tolerance: 0.001,
        ..ParseOptions::default()
    };
    assert_invalid_key(
        parse_measurements_with(&text, &strict).unwrap_err(),
        "pair[0].poses[1][1]",
        |p| matches!(p, KeyProblem::ClampSlipped { .. }),
        "slipped",
    );
}

#[test]
fn invalid_key_identical_poses() {
    assert_invalid_key(
        measurement_err(
            "[600.0, 601.0, 590.0, 602.5, 603.5, 604.5]",
            "[600.0, 601.0, 610.0, 603.5, 604.5, 605.5]",
        ),
        "pair[0].poses[1]",
        |p| matches!(p, KeyProblem::PoseRepeatsPose { .. }),
        "identical to pose 0",
    );
    // identical pose measurements are still recognised when written by hand
    let g = hexapod();
    let pair = ClampedPair::new(1, 2).unwrap();
    let m = Measurements::lengths(
        g.home_lengths(),
        vec![platform_model::PairMeasurements {
            pair,
            driven: None,
            poses: [0.2, 0.4, 0.2]
                .iter()
                .map(|t| g.pair_leg_lengths(pair, *t))
                .collect(),
        }],
    );
    assert_invalid_key(
        parse_measurements(&write_measurements(&m, &[])).unwrap_err(),
        "pair[0].poses[2]",
        |p| matches!(p, KeyProblem::PoseRepeatsPose { .. }),
        "identical to pose 0",
    );
}

#[test]
fn invalid_key_pose_equal_to_home() {
    assert_invalid_key(
        measurement_err(
            "[600.0, 601.0, 590.0, 602.5, 603.5, 604.5]",
            "[600.0, 601.0, 602.0, 603.0, 604.0, 605.0]",
        ),
        "pair[0].poses[1]",
        |p| matches!(p, KeyProblem::PoseRepeatsHome),
        "pose repeats the home lengths",
    );
}

#[test]
fn invalid_key_other_values() {
    assert_invalid_key(
        protocol_err("seed = 1", "seed = -4"),
        "seed",
        |p| matches!(p, KeyProblem::Negative { .. }),
        "must be >= 0, got -4",
    );
    assert_invalid_key(
        protocol_err("kind = \"uniform\"", "kind = \"brown\""),
        "noise.kind",
        |p| matches!(p, KeyProblem::UnknownNoiseKind { .. }),
        "unknown noise kind",
    );
    assert_invalid_key(
        protocol_err(
            "driven = 4\nlengths = [600.0, 610.0]",
            "angles = [10.0, 190.0]",
        ),
        "pair[0].angles[1]",
        |p| matches!(p, KeyProblem::AngleOutOfRange { .. }),
        "[-180, 180], got 190",
    );
    assert_invalid_key(
        measurement_err(
            "poses = [[600.0, 601.0, 610.0, 603.5, 604.5, 605.5], [600.0, 601.0, 590.0, 602.5, 603.5, 604.5]]",
            "poses = []",
        ),
        "pair[0].poses",
        |p| matches!(p, KeyProblem::Empty { .. }),
        "no poses",
    );
    assert_invalid_key(
        robot_err(
            "position = [0, 0, 500]",
            "position = [0, 0, 500]\n[limits]\nleg_length = [9, 3]",
        ),
        "limits.leg_length",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::InvalidStroke { .. })),
        "0 <= min < max",
    );
    let e = hexapod().with_stroke([f64::NAN, 1000.0]).unwrap_err();
    assert!(matches!(&e, ModelError::InvalidStroke { .. }), "{e:?}");
}

#[test]
fn missing_keys() {
    assert_missing_key(robot_err("[home]\nposition = [0, 0, 500]", ""), "home");
    assert_missing_key(robot_err("position = [0, 0, 500]", ""), "home.position");
    assert_missing_key(parse_robot("").unwrap_err(), "base");
    assert_missing_key(robot_err("platform =", "platfrom ="), "platform");
    assert_missing_key(
        measurement_err("home = [600.0, 601.0, 602.0, 603.0, 604.0, 605.0]", ""),
        "home",
    );
    assert_missing_key(measurement_err("clamped = [1, 2]", ""), "pair[0].clamped");
    assert_missing_key(
        measurement_err(
            "poses = [[600.0, 601.0, 610.0, 603.5, 604.5, 605.5], [600.0, 601.0, 590.0, 602.5, 603.5, 604.5]]",
            "",
        ),
        "pair[0].poses",
    );
    // the key is the real path; the explanation is in the hint
    assert_missing_key_hint(
        parse_measurements("home = [600.0, 601.0, 602.0, 603.0, 604.0, 605.0]").unwrap_err(),
        "pair",
        "at least one [[pair]] block",
    );
    assert_missing_key_hint(
        parse_measurements("home = [600.0, 601.0, 602.0, 603.0, 604.0, 605.0]\npair = []")
            .unwrap_err(),
        "pair",
        "at least one [[pair]] block",
    );
    assert_missing_key_hint(
        protocol_err("lengths = [600.0, 610.0]", ""),
        "pair[0].lengths",
        "`driven` needs the commanded `lengths`",
    );
    assert_missing_key_hint(
        protocol_err("driven = 4", ""),
        "pair[0].driven",
        "`lengths` needs `driven`",
    );
    assert_missing_key_hint(
        protocol_err("driven = 4\nlengths = [600.0, 610.0]", ""),
        "pair[0].angles",
        "or `driven` and `lengths`",
    );
    assert_missing_key_hint(
        protocol_err(", amplitude = 0.001", ""),
        "noise.amplitude",
        "kind = \"uniform\" needs the half-width",
    );
    assert_missing_key_hint(
        protocol_err(
            "kind = \"uniform\", amplitude = 0.001",
            "kind = \"gaussian\"",
        ),
        "noise.sigma",
        "standard deviation",
    );
    assert_missing_key_hint(
        parse_protocol("seed = 3").unwrap_err(),
        "pair",
        "at least one [[pair]] block",
    );
    // no key path contains prose
    for e in [
        parse_protocol("seed = 3").unwrap_err(),
        protocol_err("driven = 4\nlengths = [600.0, 610.0]", ""),
        parse_measurements("home = [600.0, 601.0, 602.0, 603.0, 604.0, 605.0]").unwrap_err(),
    ] {
        let key = e.key().unwrap();
        assert!(!key.contains(' ') && !key.contains('('), "{key}");
    }
}

#[test]
fn noise_parameters_must_match_their_kind() {
    assert_invalid_key(
        protocol_err("kind = \"uniform\"", "kind = \"none\""),
        "noise.amplitude",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "`amplitude` is not used with kind = \"none\"",
    );
    assert_invalid_key(
        protocol_err(
            "kind = \"uniform\", amplitude = 0.001",
            "kind = \"none\", sigma = 0.001",
        ),
        "noise.sigma",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "`sigma` is not used with kind = \"none\"",
    );
    assert_invalid_key(
        protocol_err("kind = \"uniform\", amplitude = 0.001", "amplitude = 0.001"),
        "noise.amplitude",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "not used with no `kind`",
    );
    assert_invalid_key(
        protocol_err("amplitude = 0.001", "sigma = 0.001"),
        "noise.sigma",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "`sigma` is not used with kind = \"uniform\": Gaussian noise of standard deviation sigma needs kind = \"gaussian\"",
    );
    assert_invalid_key(
        protocol_err("amplitude = 0.001", "amplitude = 0.001, sigma = 0.002"),
        "noise.sigma",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "not used with kind = \"uniform\"",
    );
    assert_invalid_key(
        protocol_err(
            "kind = \"uniform\", amplitude = 0.001",
            "kind = \"gaussian\", sigma = 0.001, amplitude = 0.001",
        ),
        "noise.amplitude",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "`amplitude` is not used with kind = \"gaussian\"",
    );
    // the right combinations are accepted
    for (from, to, noise) in [
        (
            "kind = \"uniform\", amplitude = 0.001",
            "kind = \"none\"",
            Noise::None,
        ),
        (
            "kind = \"uniform\", amplitude = 0.001",
            "kind = \"gaussian\", sigma = 0.5",
            Noise::Gaussian { sigma: 0.5 },
        ),
        (
            "amplitude = 0.001",
            "amplitude = 0.25",
            Noise::Uniform { amplitude: 0.25 },
        ),
    ] {
        assert_eq!(
            parse_protocol(&PROTOCOL.replace(from, to)).unwrap().noise,
            noise
        );
    }
}

#[test]
fn unknown_builtin() {
    for e in [
        builtin("no-such-robot").unwrap_err(),
        load_robot("builtin:no-such-robot").unwrap_err(),
    ] {
        assert!(
            matches!(&e, ModelError::UnknownBuiltin { name, known } if name == "no-such-robot" && known.contains("nategh-agheli-2009")),
            "{e:?}"
        );
    }
    for b in platform_model::BUILTINS {
        assert_eq!(
            load_robot(&format!("builtin:{}", b.name)).unwrap().value,
            builtin(b.name).unwrap()
        );
    }
}
