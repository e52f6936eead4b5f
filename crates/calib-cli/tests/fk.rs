//! End-to-end tests of `gough-calib fk` and `gough-calib accuracy`: the real binary, real files.

use std::process::{Command, Output};

fn gough_calib(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gough-calib"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn assert_fails(o: &Output, code: i32) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(code), "stderr: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    assert!(err.starts_with("gough-calib: "), "{err}");
    err
}

/// `fk --all` on a built-in robot with the lengths of the `--all` tests, plus `extra` flags.
fn fk_all(robot: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "fk",
        "--robot",
        robot,
        "--lengths",
        "600,610,605,607,603,601",
        "--all",
    ];
    args.extend_from_slice(extra);
    gough_calib(&args)
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&stdout(o)).expect("valid JSON")
}

const DIETMAIER: &str = r#"
name = "dietmaier-1998"
units = "mm"
base = [[0, 0, 0], [1.107915, 0, 0], [0.549094, 0.756063, 0], [0.735077, -0.223935, 0.525991],
        [0.514188, -0.526063, -0.368418], [0.590473, 0.094733, -0.205018]]
platform = [[0, 0, 0], [0.542805, 0, 0], [0.956919, -0.528915, 0], [0.665885, -0.353482, 1.402538],
            [0.478359, 1.158742, 0.107672], [-0.137087, -0.235121, 0.353913]]
[home]
position = [0.0, 0.0, 1.0]
rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
"#;

/// Leg lengths from a pose, written here from scratch (not platform-model's).
fn lengths(
    base: &[[f64; 3]; 6],
    platform: &[[f64; 3]; 6],
    r: &[[f64; 3]; 3],
    p: [f64; 3],
) -> [f64; 6] {
    std::array::from_fn(|i| {
        let b = platform[i];
        let x: [f64; 3] = std::array::from_fn(|k| {
            r[k][0] * b[0] + r[k][1] * b[1] + r[k][2] * b[2] + p[k] - base[i][k]
        });
        (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt()
    })
}

const NOMINAL_BASE: [[f64; 3]; 6] = [
    [305.4001, 111.1565, 0.0],
    [-56.4357, 320.0625, 0.0],
    [-248.9644, 208.9060, 0.0],
    [-248.9644, -208.9060, 0.0],
    [-56.4357, -320.0625, 0.0],
    [305.4001, -111.1565, 0.0],
];
const NOMINAL_PLATFORM: [[f64; 3]; 6] = [
    [92.1597, 84.4488, 0.0],
    [27.055, 122.037, 0.0],
    [-119.2146, 37.5882, 0.0],
    [-119.2146, -37.5882, 0.0],
    [27.055, -122.037, 0.0],
    [92.1597, -84.4488, 0.0],
];

#[test]
fn fk_finds_the_pose_that_produced_the_lengths() {
    let (c, s) = (0.1f64.cos(), 0.1f64.sin());
    let r = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
    let p = [12.0, -7.0, 540.0];
    let l = lengths(&NOMINAL_BASE, &NOMINAL_PLATFORM, &r, p);
    let arg = l.map(|x| format!("{x:.12}")).join(",");
    let v = json(&gough_calib(&[
        "fk",
        "--robot",
        "builtin:nategh-agheli-2009",
        "--lengths",
        &arg,
        "--json",
    ]));
    let sol = &v["solutions"][0];
    assert_eq!(sol["real"], true);
    assert_eq!(sol["multiplicity"], 1);
    for k in 0..3 {
        assert!((sol["position"][k].as_f64().unwrap() - p[k]).abs() < 1e-8);
        for j in 0..3 {
            assert!((sol["rotation"][k][j].as_f64().unwrap() - r[k][j]).abs() < 1e-10);
        }
    }
    assert!(sol["residual_mm"].as_f64().unwrap() < 1e-9);
    // the text report says the same
    let o = gough_calib(&[
        "fk",
        "--robot",
        "builtin:nategh-agheli-2009",
        "--lengths",
        &arg,
    ]);
    assert!(o.status.success());
    assert!(stdout(&o).contains("540.0000"), "{}", stdout(&o));
}

#[test]
fn readings_are_offsets_plus_lengths_and_need_offsets() {
    // the nominal's offsets are 604.8652: readings 0 are the home lengths
    let v = json(&gough_calib(&[
        "fk",
        "--robot",
        "builtin:nategh-agheli-2009",
        "--readings",
        "0,0,0,0,0,0",
        "--json",
    ]));
    assert!((v["solutions"][0]["position"][2].as_f64().unwrap() - 565.39998).abs() < 1e-3);
    let dir = tempfile::tempdir().unwrap();
    let robot = dir.path().join("dietmaier.toml");
    std::fs::write(&robot, DIETMAIER).unwrap();
    let err = assert_fails(
        &gough_calib(&[
            "fk",
            "--robot",
            robot.to_str().unwrap(),
            "--readings",
            "1,1,1,1,1,1",
        ]),
        2,
    );
    assert!(
        err.contains("offsets") && err.contains("dietmaier.toml"),
        "{err}"
    );
    let err = assert_fails(
        &gough_calib(&[
            "fk",
            "--robot",
            "builtin:nategh-agheli-2009",
            "--lengths",
            "600,600",
        ]),
        2,
    );
    assert!(err.contains("six"), "{err}");
    let err = assert_fails(
        &gough_calib(&[
            "fk",
            "--robot",
            "builtin:nategh-agheli-2009",
            "--lengths",
            "600,600,600,-1,600,600",
        ]),
        2,
    );
    assert!(err.contains("leg 4"), "{err}");
}

#[test]
fn fk_all_lists_dietmaiers_forty_real_modes() {
    let dir = tempfile::tempdir().unwrap();
    let robot = dir.path().join("dietmaier.toml");
    std::fs::write(&robot, DIETMAIER).unwrap();
    let v = json(&gough_calib(&[
        "fk",
        "--robot",
        robot.to_str().unwrap(),
        "--lengths",
        "1,0.645275,1.086284,1.503439,1.281933,0.771071",
        "--all",
        "--json",
    ]));
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 40);
    assert_eq!(v["method"], "elimination");
    assert!(
        sols.iter()
            .all(|s| s["real"] == true && s["residual_mm"].as_f64().unwrap() <= 1e-9)
    );
    // each one reproduces the lengths, checked here from scratch
    let (g, target) = forward_kinematics::dietmaier_1998();
    let base: [[f64; 3]; 6] = g.base().map(|p| [p.x, p.y, p.z]);
    let platform: [[f64; 3]; 6] = g.platform().map(|p| [p.x, p.y, p.z]);
    for s in sols {
        let r: [[f64; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| s["rotation"][i][j].as_f64().unwrap()));
        let p: [f64; 3] = std::array::from_fn(|k| s["position"][k].as_f64().unwrap());
        for (l, t) in lengths(&base, &platform, &r, p).iter().zip(target) {
            assert!((l - t).abs() < 1e-9);
        }
    }
}

#[test]
fn fk_all_writes_complex_modes_as_re_im() {
    let v = json(&fk_all("builtin:nategh-agheli-2009-measured", &["--json"]));
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(
        sols.iter()
            .map(|s| s["multiplicity"].as_u64().unwrap())
            .sum::<u64>(),
        40
    );
    let complex: Vec<_> = sols.iter().filter(|s| s["real"] == false).collect();
    assert!(!complex.is_empty());
    for s in complex {
        assert!(s["position"][0]["re"].is_f64() && s["position"][0]["im"].is_f64());
        assert!(s["rotation"][2][1]["im"].is_f64());
    }
}

#[test]
fn accuracy_reports_models_side_by_side_and_writes_the_map() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("map.svg");
    let v = json(&gough_calib(&[
        "accuracy",
        "--truth",
        "builtin:nategh-agheli-2009-measured",
        "--model",
        "builtin:nategh-agheli-2009",
        "--model",
        "builtin:nategh-agheli-2009-measured",
        "--json",
        "--svg",
        svg.to_str().unwrap(),
    ]));
    let models = v["models"].as_array().unwrap();
    assert_eq!(models.len(), 2);
    assert_eq!(models[0]["commands"], "readings");
    let nominal = models[0]["position_error_mm"]["rms"].as_f64().unwrap();
    let exact = models[1]["position_error_mm"]["max"].as_f64().unwrap();
    assert!(nominal > 1.0 && exact < 1e-9, "{nominal} {exact}");
    assert!(v["poses"].as_u64().unwrap() > 100);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("builtin:nategh-agheli-2009"));
    // the map may not overwrite an input
    let robot = dir.path().join("robot.toml");
    std::fs::write(&robot, DIETMAIER).unwrap();
    let err = assert_fails(
        &gough_calib(&[
            "accuracy",
            "--truth",
            robot.to_str().unwrap(),
            "--model",
            "builtin:nategh-agheli-2009",
            "--svg",
            robot.to_str().unwrap(),
        ]),
        2,
    );
    assert!(err.contains("overwrite"), "{err}");
    assert_eq!(std::fs::read_to_string(&robot).unwrap(), DIETMAIER);
}

#[test]
fn fk_without_a_real_mode_exits_1() {
    // legs far too short for this robot: every assembly mode is complex
    let err = assert_fails(
        &gough_calib(&[
            "fk",
            "--robot",
            "builtin:nategh-agheli-2009-measured",
            "--lengths",
            "10,10,10,10,10,10",
        ]),
        1,
    );
    assert!(err.contains("no real assembly mode"), "{err}");
    // --all still lists the 40 complex modes, and exits 1 likewise
    let o = gough_calib(&[
        "fk",
        "--robot",
        "builtin:nategh-agheli-2009-measured",
        "--lengths",
        "10,10,10,10,10,10",
        "--all",
        "--json",
    ]);
    assert_fails(&o, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("valid JSON");
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 40);
    assert!(sols.iter().all(|s| s["real"] == false));
}

#[test]
fn absurd_lengths_are_refused_and_impossible_ones_say_so() {
    let robot = "builtin:nategh-agheli-2009-measured";
    // a length no robot has is invalid input, named by its flag (as a measurement file's would be)
    let e = assert_fails(
        &gough_calib(&[
            "fk",
            "--robot",
            robot,
            "--lengths",
            "1e300,600,600,600,600,600",
        ]),
        2,
    );
    assert!(e.contains("--lengths: leg 1 would be 1e300 mm long"), "{e}");
    // lengths of no real pose: exit 1, with --all after listing the complex modes
    let o = gough_calib(&[
        "fk",
        "--robot",
        robot,
        "--lengths",
        "6000,600,600,600,600,600",
        "--all",
    ]);
    let e = assert_fails(&o, 1);
    assert!(e.contains("no real assembly mode"), "{e}");
    assert!(stdout(&o).contains("0 real, 40 complex"), "{}", stdout(&o));
    // outside the stroke: a warning on stderr
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("stroke.toml");
    let mut text = stdout(&gough_calib(&["robots", "--export", "nategh-agheli-2009"]));
    text.push_str("\n[limits]\nleg_length = [450.0, 750.0]\n");
    std::fs::write(&file, text).unwrap();
    let o = gough_calib(&[
        "fk",
        "--robot",
        file.to_str().unwrap(),
        "--lengths",
        "760,600,600,600,600,600",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: leg 1 760 mm outside the stroke 450..750 mm"),
        "{err}"
    );
}

#[test]
fn fk_all_says_when_the_homotopy_had_to_run() {
    // the nominal design is planar and 3-fold symmetric: 12 of its 40 modes are at infinity, the
    // elimination cannot certify 40, and the homotopy lists the 28 finite ones
    let v = json(&fk_all("builtin:nategh-agheli-2009", &["--json"]));
    assert_eq!(v["method"], "homotopy");
    let count: u64 = v["solutions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["multiplicity"].as_u64().unwrap())
        .sum();
    assert_eq!(count, 28);
    let text = stdout(&fk_all("builtin:nategh-agheli-2009-measured", &[]));
    assert!(
        text.contains("all 40 certified") && text.contains("by elimination"),
        "{text}"
    );
}

/// The lengths of the built-in nominal turned by `deg` about the vertical through its home
/// position (90° is a singularity of this robot: forward-kinematics' `pose_condition` tests).
fn turned_lengths(deg: f64) -> String {
    let g = platform_model::builtin("nategh-agheli-2009").unwrap();
    let home = g.home();
    let pose = home.rotated_about(
        &home.position,
        &nalgebra::Vector3::z_axis(),
        deg.to_radians(),
    );
    g.leg_lengths(&pose).map(|x| format!("{x:.12}")).join(",")
}

#[test]
fn fk_reports_the_pose_condition_and_warns_near_a_singularity() {
    let robot = "builtin:nategh-agheli-2009";
    // 10° from home: a 1 µm leg error moves a platform point by a few µm, no warning
    let calm = turned_lengths(10.0);
    let v = json(&gough_calib(&[
        "fk",
        "--robot",
        robot,
        "--lengths",
        &calm,
        "--json",
    ]));
    let c = &v["solutions"][0]["condition"];
    let mm = c["mm_per_um"].as_f64().unwrap();
    assert!((1e-3..1e-2).contains(&mm), "{c}");
    assert!(c["deg_per_um"].as_f64().unwrap() > 0.0, "{c}");
    assert!((1..=6).contains(&c["worst_leg"].as_u64().unwrap()), "{c}");
    assert_eq!(c["near_singularity"], false);
    let text = stdout(&gough_calib(&["fk", "--robot", robot, "--lengths", &calm]));
    assert!(text.contains("sensitivity: 1 µm on leg"), "{text}");
    assert!(!text.contains("WARNING"), "{text}");
    // 0.01° from the singularity: the pose found is the planted one, and the report warns
    let close = turned_lengths(89.99);
    let v = json(&gough_calib(&[
        "fk",
        "--robot",
        robot,
        "--lengths",
        &close,
        "--json",
    ]));
    let c = &v["solutions"][0]["condition"];
    assert_eq!(c["near_singularity"], true, "{v}");
    assert!(c["mm_per_um"].as_f64().unwrap() > 0.1, "{c}");
    let text = stdout(&gough_calib(&["fk", "--robot", robot, "--lengths", &close]));
    assert!(text.contains("WARNING: near a singularity"), "{text}");
}
