//! End-to-end tests of the `gough-calib` binary: the real executable, real files.
//!
//! The simulated leg lengths are checked against kinematics written here from scratch (plain
//! arrays, Rodrigues' formula), not against platform-model's.

mod support;

use std::fs;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use support::{assert_fails, data_dir, gough_calib, ok, s, stderr, stdout};

// ---------------------------------------------------------------------------------------------
// independent kinematics

type V = [f64; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V, k: f64) -> V {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: V) -> f64 {
    dot(a, a).sqrt()
}
fn unit(a: V) -> V {
    scale(a, 1.0 / norm(a))
}
/// Rodrigues: `w` turned by `theta` about the unit vector `v`, right-hand rule.
fn rotate(v: V, theta: f64, w: V) -> V {
    let (sn, cs) = theta.sin_cos();
    add(
        add(scale(w, cs), scale(cross(v, w), sn)),
        scale(v, dot(v, w) * (1.0 - cs)),
    )
}
/// Rows times a vector.
fn mat_vec(m: [V; 3], x: V) -> V {
    [dot(m[0], x), dot(m[1], x), dot(m[2], x)]
}

#[derive(Debug, Clone)]
struct Robot {
    base: [V; 6],
    platform: [V; 6],
    rotation: [V; 3],
    position: V,
}

impl Robot {
    /// Platform points in the base frame at home.
    fn home_points(&self) -> [V; 6] {
        std::array::from_fn(|j| add(mat_vec(self.rotation, self.platform[j]), self.position))
    }

    fn home_lengths(&self) -> [f64; 6] {
        let b = self.home_points();
        std::array::from_fn(|j| norm(sub(self.base[j], b[j])))
    }

    /// All six lengths after turning by `theta` about the axis from B_p towards B_k (0-based legs).
    fn pair_lengths(&self, p: usize, k: usize, theta: f64) -> [f64; 6] {
        let b = self.home_points();
        let axis = unit(sub(b[k], b[p]));
        std::array::from_fn(|j| {
            let moved = add(b[p], rotate(axis, theta, sub(b[j], b[p])));
            norm(sub(self.base[j], moved))
        })
    }

    fn random(rng: &mut StdRng) -> Robot {
        let rb = rng.random_range(250.0..400.0);
        let rp = rng.random_range(100.0..200.0);
        let base = std::array::from_fn(|i| {
            let half = if i % 2 == 1 { 10.0 } else { -10.0 };
            let ang = (120.0 * (i / 2) as f64 + half + rng.random_range(-5.0..5.0)).to_radians();
            [
                rb * ang.cos(),
                rb * ang.sin(),
                rng.random_range(-20.0..20.0),
            ]
        });
        let platform = std::array::from_fn(|i| {
            let half = if i % 2 == 1 { -15.0 } else { 15.0 };
            let ang = (120.0 * i.div_ceil(2) as f64 - 60.0 + half + rng.random_range(-5.0..5.0))
                .to_radians();
            [
                rp * ang.cos(),
                rp * ang.sin(),
                rng.random_range(-20.0..20.0),
            ]
        });
        // a home rotation well away from the identity, about a random axis
        let axis = unit([
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(0.3..1.0),
        ]);
        let angle = rng.random_range(0.1..0.4);
        let cols =
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].map(|e| rotate(axis, angle, e));
        let rotation = std::array::from_fn(|r| [cols[0][r], cols[1][r], cols[2][r]]);
        let position = [
            rng.random_range(-30.0..30.0),
            rng.random_range(-30.0..30.0),
            rng.random_range(450.0..650.0),
        ];
        Robot {
            base,
            platform,
            rotation,
            position,
        }
    }

    fn toml(&self) -> String {
        let pts = |v: &[V]| {
            v.iter()
                .map(|p| format!("[{:?}, {:?}, {:?}]", p[0], p[1], p[2]))
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!(
            "name = \"random\"\nunits = \"mm\"\nbase = [{}]\nplatform = [{}]\n\n[home]\nposition = {}\nrotation = [{}]\n",
            pts(&self.base),
            pts(&self.platform),
            pts(&[self.position]),
            pts(&self.rotation)
        )
    }
}

/// Every angle in (−π, π] where leg `leg` of pair (p, k) has `length`, by scanning and bisection.
fn angles_for_length(r: &Robot, p: usize, k: usize, leg: usize, length: f64) -> Vec<f64> {
    use std::f64::consts::PI;
    let f = |t: f64| r.pair_lengths(p, k, t)[leg] - length;
    let n = 7200;
    let mut roots = Vec::new();
    for i in 0..n {
        let (mut lo, mut hi) = (
            -PI + 2.0 * PI * i as f64 / n as f64,
            -PI + 2.0 * PI * (i + 1) as f64 / n as f64,
        );
        if f(lo) == 0.0 {
            roots.push(lo);
            continue;
        }
        if f(lo).signum() == f(hi).signum() {
            continue;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid).signum() == f(lo).signum() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        roots.push(0.5 * (lo + hi));
    }
    roots
}

fn fmt_list(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// An angle whose magnitude is in 8°..50°, in radians, of random sign.
fn random_angle(rng: &mut StdRng) -> f64 {
    let a: f64 = rng.random_range(8.0..50.0);
    if rng.random_bool(0.5) {
        a.to_radians()
    } else {
        -a.to_radians()
    }
}

/// What the test expects of one `[[pair]]` block of the output.
struct ExpectedPair {
    legs: [usize; 2],
    driven: Option<usize>,
    rows: Vec<[f64; 6]>,
}

fn as_f64s(v: &toml::Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_float().expect("a float"))
        .collect()
}

// ---------------------------------------------------------------------------------------------
// commands

#[test]
fn robots_lists_every_builtin_as_text_and_json() {
    let o = gough_calib(&["robots"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert_eq!(text.lines().count(), platform_model::BUILTINS.len());
    for b in platform_model::BUILTINS {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("builtin:{} ", b.name)))
            .expect("listed");
        assert!(line.ends_with(b.description), "{line}");
    }
    let o = gough_calib(&["robots", "--json"]);
    assert!(o.status.success());
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("valid JSON");
    let robots = json["robots"].as_array().expect("robots array");
    assert_eq!(robots.len(), platform_model::BUILTINS.len());
    for (r, b) in robots.iter().zip(platform_model::BUILTINS) {
        assert_eq!(r["name"], b.name);
        assert_eq!(r["spec"], format!("builtin:{}", b.name));
        assert_eq!(r["description"], b.description);
    }
}

#[test]
fn help_and_version_succeed_and_usage_errors_exit_2() {
    for args in [
        &["--help"][..],
        &["--version"],
        &["simulate", "--help"],
        &["help", "simulate"],
    ] {
        let o = gough_calib(args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(!o.stdout.is_empty() && o.stderr.is_empty(), "{args:?}");
    }
    assert!(stdout(&gough_calib(&["--version"])).contains(env!("CARGO_PKG_VERSION")));
    assert!(stdout(&gough_calib(&["--help"])).contains("simulate"));
    let err = assert_fails(&gough_calib(&["robots", "--frobnicate"]), 2);
    assert!(err.contains("--frobnicate"), "{err}");
    let err = assert_fails(
        &gough_calib(&["simulate", "--robot", "builtin:nategh-agheli-2009"]),
        2,
    );
    assert!(err.contains("--protocol"), "{err}");
    let err = assert_fails(&gough_calib(&[]), 2);
    assert!(err.contains("command"), "{err}");
    assert_fails(&gough_calib(&["no-such-command"]), 2);
}

#[test]
fn simulated_lengths_match_independent_kinematics() {
    let mut rng = StdRng::seed_from_u64(20240611);
    let dir = tempfile::tempdir().unwrap();
    for case in 0..4 {
        let robot = Robot::random(&mut rng);
        let home = robot.home_lengths();
        let mut protocol = String::from(if case % 2 == 0 {
            "noise = { kind = \"uniform\", amplitude = 0.0 }\nseed = 7\n"
        } else {
            "" // no noise table at all: exact lengths too
        });
        let mut expected = Vec::new();
        // angle poses, including a pair listed "backwards" (axis from b4 towards b2)
        for (p, k) in [(0, 1), (0, 2), (0, 3), (0, 4), (3, 1)] {
            let angles: Vec<f64> = (0..4).map(|_| random_angle(&mut rng)).collect();
            let deg: Vec<f64> = angles.iter().map(|a| a.to_degrees()).collect();
            protocol += &format!(
                "\n[[pair]]\nclamped = [{}, {}]\nangles = {}\n",
                p + 1,
                k + 1,
                fmt_list(&deg)
            );
            // the file holds degrees: the angle used is the one the degrees stand for
            let rows = deg
                .iter()
                .map(|d| robot.pair_lengths(p, k, d.to_radians()))
                .collect();
            expected.push(ExpectedPair {
                legs: [p + 1, k + 1],
                driven: None,
                rows,
            });
        }
        // driven legs: lengths commanded at known angles, with and without angle hints
        for (p, k, hinted) in [(0, 5, true), (0, 2, false)] {
            let free: Vec<usize> = (0..6).filter(|&j| j != p && j != k).collect();
            let leg = free[rng.random_range(0..4)];
            let mut lengths = Vec::new();
            let mut hints = Vec::new();
            let mut rows = Vec::new();
            while lengths.len() < 3 {
                let theta = random_angle(&mut rng);
                let length = robot.pair_lengths(p, k, theta)[leg];
                let roots = angles_for_length(&robot, p, k, leg, length);
                assert_eq!(
                    roots.len(),
                    2,
                    "a sinusoid crosses a level between its extremes twice"
                );
                let far = roots
                    .iter()
                    .all(|r| (r - theta).abs() < 1e-9 || (r - theta).abs() > 10f64.to_radians());
                if !far {
                    continue; // near an extremum the two angles are too close for a fair test
                }
                let chosen = if hinted {
                    theta
                } else {
                    // without hints, the angle of smaller magnitude is meant
                    *roots
                        .iter()
                        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
                        .unwrap()
                };
                lengths.push(length);
                hints.push((theta + 2f64.to_radians()).to_degrees());
                rows.push(robot.pair_lengths(p, k, chosen));
            }
            protocol += &format!(
                "\n[[pair]]\nclamped = [{}, {}]\ndriven = {}\nlengths = {}\n",
                p + 1,
                k + 1,
                leg + 1,
                fmt_list(&lengths)
            );
            if hinted {
                protocol += &format!("angles = {}\n", fmt_list(&hints));
            }
            for (row, l) in rows.iter().zip(&lengths) {
                assert!((row[leg] - l).abs() < 1e-9, "test's own root finding");
            }
            expected.push(ExpectedPair {
                legs: [p + 1, k + 1],
                driven: Some(leg + 1),
                rows,
            });
        }

        let robot_path = dir.path().join(format!("robot-{case}.toml"));
        let protocol_path = dir.path().join(format!("protocol-{case}.toml"));
        let out_path = dir.path().join(format!("measurements-{case}.toml"));
        fs::write(&robot_path, robot.toml()).unwrap();
        fs::write(&protocol_path, &protocol).unwrap();
        let o = gough_calib(&[
            "simulate",
            "--robot",
            s(&robot_path),
            "--protocol",
            s(&protocol_path),
            "-o",
            s(&out_path),
        ]);
        assert!(
            o.status.success(),
            "case {case}: {}\n{protocol}",
            stderr(&o)
        );
        assert!(stdout(&o).contains(s(&out_path)), "{}", stdout(&o));

        let text = fs::read_to_string(&out_path).unwrap();
        assert!(
            text.contains(&format!("# robot: {}", s(&robot_path))),
            "{text}"
        );
        assert!(
            text.contains(&format!("# protocol: {}", s(&protocol_path))),
            "{text}"
        );
        assert!(
            text.contains(&format!("# seed: {}", if case % 2 == 0 { 7 } else { 0 })),
            "{text}"
        );
        assert!(text.contains("# noise: "), "{text}");
        let file: toml::Value = toml::from_str(&text).expect("valid TOML");
        assert_eq!(file["units"].as_str(), Some("mm"));
        let file_home = as_f64s(&file["home"]);
        for j in 0..6 {
            assert!(
                (file_home[j] - home[j]).abs() < 1e-9,
                "case {case} home leg {}: {} vs {}",
                j + 1,
                file_home[j],
                home[j]
            );
        }
        let blocks = file["pair"].as_array().expect("[[pair]] blocks");
        assert_eq!(blocks.len(), expected.len());
        for (b, (block, want)) in blocks.iter().zip(&expected).enumerate() {
            let legs: Vec<i64> = block["clamped"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_integer().unwrap())
                .collect();
            assert_eq!(legs, want.legs.map(|l| l as i64));
            assert_eq!(
                block
                    .get("driven")
                    .map(|d| d.as_integer().unwrap() as usize),
                want.driven
            );
            let poses = block["poses"].as_array().unwrap();
            assert_eq!(poses.len(), want.rows.len());
            for (i, (row, exact)) in poses.iter().zip(&want.rows).enumerate() {
                let row = as_f64s(row);
                for j in 0..6 {
                    if want.legs.contains(&(j + 1)) {
                        assert_eq!(
                            row[j], file_home[j],
                            "clamped legs repeat their home length"
                        );
                    } else {
                        assert!(
                            (row[j] - exact[j]).abs() < 1e-9,
                            "case {case} pair[{b}] pose {i} leg {}: {} vs {}",
                            j + 1,
                            row[j],
                            exact[j]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn noise_is_bounded_seeded_and_reproducible() {
    let dir = tempfile::tempdir().unwrap();
    let protocol = fs::read_to_string(data_dir().join("good/protocol.toml")).unwrap();
    let variants = [
        (
            "exact",
            protocol.replace(
                "noise = { kind = \"uniform\", amplitude = 0.001 }",
                "noise = { kind = \"none\" }",
            ),
        ),
        ("a", protocol.clone()),
        ("b", protocol.clone()),
        ("seed2", protocol.replace("seed = 1", "seed = 2")),
    ];
    let mut files = Vec::new();
    for (name, text) in &variants {
        assert!(
            name == &"a" || name == &"b" || text != &protocol,
            "replacement applied"
        );
        let p = dir.path().join(format!("{name}.protocol.toml"));
        let out = dir.path().join(format!("{name}.m.toml"));
        fs::write(&p, text).unwrap();
        let o = gough_calib(&[
            "simulate",
            "--robot",
            "builtin:nategh-agheli-2009-measured",
            "--protocol",
            s(&p),
            "-o",
            s(&out),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        files.push(fs::read_to_string(&out).unwrap());
    }
    let body = |t: &str| {
        t.lines()
            .filter(|l| !l.starts_with('#'))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(
        body(&files[1]),
        body(&files[2]),
        "same seed, same measurements"
    );
    assert_ne!(
        body(&files[1]),
        body(&files[3]),
        "another seed, other noise"
    );
    assert!(files[1].contains("# noise: uniform") && files[1].contains("# seed: 1"));
    let numbers = |t: &str| -> Vec<f64> {
        let v: toml::Value = toml::from_str(t).unwrap();
        let mut out = as_f64s(&v["home"]);
        for b in v["pair"].as_array().unwrap() {
            for row in b["poses"].as_array().unwrap() {
                out.extend(as_f64s(row));
            }
        }
        out
    };
    let exact = numbers(&files[0]);
    let noisy = numbers(&files[1]);
    assert_eq!(exact.len(), 6 + 16 * 6);
    let worst = exact
        .iter()
        .zip(&noisy)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // clamped entries repeat the noisy home length, so every entry is within one amplitude
    assert!(
        worst <= 0.001 + 1e-12 && worst > 0.0005,
        "largest deviation {worst}"
    );
}

#[test]
fn builtin_robots_are_accepted_by_simulate() {
    let dir = tempfile::tempdir().unwrap();
    for b in platform_model::BUILTINS {
        let out = dir.path().join(format!("{}.toml", b.name));
        let spec = format!("builtin:{}", b.name);
        let protocol = data_dir().join("good/protocol.toml");
        let o = gough_calib(&[
            "simulate",
            "--robot",
            &spec,
            "--protocol",
            s(&protocol),
            "-o",
            s(&out),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            fs::read_to_string(&out)
                .unwrap()
                .contains(&format!("# robot: {spec}"))
        );
    }
    let out = dir.path().join("x.toml");
    let protocol = data_dir().join("good/protocol.toml");
    let err = assert_fails(
        &gough_calib(&[
            "simulate",
            "--robot",
            "builtin:no-such",
            "--protocol",
            s(&protocol),
            "-o",
            s(&out),
        ]),
        2,
    );
    assert!(
        err.contains("builtin:no-such") && err.contains("nategh-agheli-2009"),
        "{err}"
    );
    assert!(!out.exists());
}

// ---------------------------------------------------------------------------------------------
// failures: the message, the exit status, nothing written, inputs untouched

#[derive(Debug, serde::Deserialize)]
struct CorpusEntry {
    kind: String,
    fragment: String,
    exit: i32,
    robot: Option<String>,
}

#[test]
fn every_bad_input_in_the_corpus_fails_cleanly_with_its_message() {
    let data = data_dir();
    let bad = data.join("bad");
    let expected: std::collections::BTreeMap<String, CorpusEntry> =
        toml::from_str(&fs::read_to_string(bad.join("expected.toml")).unwrap())
            .expect("expected.toml parses");
    // every corpus file is listed, and every entry has its file
    let mut on_disk: Vec<String> = fs::read_dir(&bad)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n != "expected.toml")
        .collect();
    on_disk.sort();
    assert_eq!(on_disk, expected.keys().cloned().collect::<Vec<_>>());

    let dir = tempfile::tempdir().unwrap();
    let good_protocol = data.join("good/protocol.toml");
    let mut ran = 0;
    for (name, entry) in &expected {
        let path = bad.join(name);
        let before = fs::read(&path).unwrap();
        let out = dir.path().join(format!("{name}.out.toml"));
        let o = match entry.kind.as_str() {
            "robot" => {
                // the same file as the nominal of a calibration: same status, same message
                let good_measurements = data.join("good/measurements.toml");
                let cal_out = dir.path().join(format!("{name}.calibrated.toml"));
                let c = gough_calib(&[
                    "calibrate",
                    "--nominal",
                    s(&path),
                    "--measurements",
                    s(&good_measurements),
                    "-o",
                    s(&cal_out),
                ]);
                let err = assert_fails(&c, entry.exit);
                assert!(
                    err.contains(&entry.fragment) && err.contains(name),
                    "{name} as nominal: {err}"
                );
                assert!(
                    !cal_out.exists(),
                    "{name}: calibrate wrote its output on failure"
                );
                gough_calib(&[
                    "simulate",
                    "--robot",
                    s(&path),
                    "--protocol",
                    s(&good_protocol),
                    "-o",
                    s(&out),
                ])
            }
            "protocol" => {
                let robot = entry
                    .robot
                    .as_ref()
                    .map_or("builtin:nategh-agheli-2009-measured".to_string(), |r| {
                        data.join(r).to_str().unwrap().to_string()
                    });
                gough_calib(&[
                    "simulate",
                    "--robot",
                    &robot,
                    "--protocol",
                    s(&path),
                    "-o",
                    s(&out),
                ])
            }
            "measurements" => {
                let nominal = entry
                    .robot
                    .as_ref()
                    .map_or("builtin:nategh-agheli-2009".to_string(), |r| {
                        data.join(r).to_str().unwrap().to_string()
                    });
                gough_calib(&[
                    "calibrate",
                    "--nominal",
                    &nominal,
                    "--measurements",
                    s(&path),
                    "-o",
                    s(&out),
                ])
            }
            other => panic!("{name}: unknown kind {other}"),
        };
        ran += 1;
        let err = assert_fails(&o, entry.exit);
        assert!(
            err.contains(&entry.fragment),
            "{name}: expected `{}` in: {err}",
            entry.fragment
        );
        assert!(
            err.contains(name),
            "{name}: the message names the file: {err}"
        );
        assert!(!out.exists(), "{name}: output written on failure");
        assert_eq!(fs::read(&path).unwrap(), before, "{name}: input modified");
    }
    assert!(ran >= 60, "only {ran} corpus entries ran");
}

#[test]
fn missing_input_files_are_reported_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.toml");
    let missing = dir.path().join("no-such-robot.toml");
    let protocol = data_dir().join("good/protocol.toml");
    let err = assert_fails(
        &gough_calib(&[
            "simulate",
            "--robot",
            s(&missing),
            "--protocol",
            s(&protocol),
            "-o",
            s(&out),
        ]),
        2,
    );
    assert!(
        err.contains(s(&missing)) && err.contains("cannot read"),
        "{err}"
    );
    let missing = dir.path().join("no-such-protocol.toml");
    let err = assert_fails(
        &gough_calib(&[
            "simulate",
            "--robot",
            "builtin:nategh-agheli-2009",
            "--protocol",
            s(&missing),
            "-o",
            s(&out),
        ]),
        2,
    );
    assert!(
        err.contains(s(&missing)) && err.contains("cannot read"),
        "{err}"
    );
    // a directory is not a file
    let err = assert_fails(
        &gough_calib(&[
            "simulate",
            "--robot",
            s(dir.path()),
            "--protocol",
            s(&protocol),
            "-o",
            s(&out),
        ]),
        2,
    );
    assert!(err.contains(s(dir.path())), "{err}");
    assert!(!out.exists());
}

#[test]
fn a_failing_run_leaves_an_existing_output_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.toml");
    fs::write(&out, "previous contents\n").unwrap();
    let bad = data_dir().join("bad/protocol-unreachable-length.toml");
    assert_fails(
        &gough_calib(&[
            "simulate",
            "--robot",
            "builtin:nategh-agheli-2009",
            "--protocol",
            s(&bad),
            "-o",
            s(&out),
        ]),
        2,
    );
    assert_eq!(fs::read_to_string(&out).unwrap(), "previous contents\n");
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary file left behind"
    );
    // and a successful one replaces it
    let good = data_dir().join("good/protocol.toml");
    let o = gough_calib(&[
        "simulate",
        "--robot",
        "builtin:nategh-agheli-2009",
        "--protocol",
        s(&good),
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fs::read_to_string(&out).unwrap().contains("[[pair]]"));
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary file left behind"
    );
}

#[test]
fn output_onto_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let robot = dir.path().join("robot.toml");
    let protocol = dir.path().join("protocol.toml");
    fs::copy(data_dir().join("good/robot.toml"), &robot).unwrap();
    fs::copy(data_dir().join("good/protocol.toml"), &protocol).unwrap();
    let robot_bytes = fs::read(&robot).unwrap();
    let protocol_bytes = fs::read(&protocol).unwrap();
    fs::create_dir(dir.path().join("sub")).unwrap();
    let sneaky = dir.path().join("sub/../robot.toml");
    for target in [protocol.clone(), sneaky] {
        let err = assert_fails(
            &gough_calib(&[
                "simulate",
                "--robot",
                s(&robot),
                "--protocol",
                s(&protocol),
                "-o",
                s(&target),
            ]),
            2,
        );
        assert!(err.contains("would overwrite input"), "{err}");
    }
    assert_eq!(fs::read(&robot).unwrap(), robot_bytes);
    assert_eq!(fs::read(&protocol).unwrap(), protocol_bytes);
}

#[test]
fn output_into_a_missing_directory_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("no-such-dir/m.toml");
    let protocol = data_dir().join("good/protocol.toml");
    let err = assert_fails(
        &gough_calib(&[
            "simulate",
            "--robot",
            "builtin:nategh-agheli-2009",
            "--protocol",
            s(&protocol),
            "-o",
            s(&out),
        ]),
        2,
    );
    assert!(
        err.contains("cannot write") && err.contains("no-such-dir"),
        "{err}"
    );
    assert!(!dir.path().join("no-such-dir").exists());
}

#[test]
fn inputs_are_not_modified_by_a_successful_run() {
    let dir = tempfile::tempdir().unwrap();
    let robot = data_dir().join("good/robot.toml");
    let protocol = data_dir().join("good/protocol.toml");
    let before = (fs::read(&robot).unwrap(), fs::read(&protocol).unwrap());
    let out = dir.path().join("m.toml");
    let o = gough_calib(&[
        "simulate",
        "--robot",
        s(&robot),
        "--protocol",
        s(&protocol),
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        (fs::read(&robot).unwrap(), fs::read(&protocol).unwrap()),
        before
    );
    // the output is a valid measurement file for the robot it came from
    let m = support::read_measurements(&out);
    assert_eq!(m.pairs.len(), 4);
}

#[test]
fn compare_lists_the_offsets_when_both_robots_carry_them() {
    let v: serde_json::Value = serde_json::from_str(&ok(&gough_calib(&[
        "compare",
        "--robot",
        "builtin:nategh-agheli-2009-measured",
        "--reference",
        "builtin:nategh-agheli-2009",
        "--json",
    ])))
    .unwrap();
    // the published identified offsets against the design value 604.8652 mm on every leg
    let measured = [604.4299, 607.2473, 600.4441, 605.9031, 604.5251, 600.0616];
    let d = v["offset_difference_mm"].as_array().unwrap();
    for (j, m) in measured.iter().enumerate() {
        assert!(
            (d[j].as_f64().unwrap() - (m - 604.8652)).abs() < 1e-9,
            "{v}"
        );
    }
    let rms = (measured
        .iter()
        .map(|m| (m - 604.8652f64).powi(2))
        .sum::<f64>()
        / 6.0)
        .sqrt();
    assert!((v["rms_offsets_mm"].as_f64().unwrap() - rms).abs() < 1e-9);
    // a robot without offsets: nothing to compare, said as null
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain.toml");
    let text = stdout(&gough_calib(&["robots", "--export", "nategh-agheli-2009"]));
    let without: String = text
        .lines()
        .filter(|l| !l.starts_with("offsets"))
        .map(|l| format!("{l}\n"))
        .collect();
    fs::write(&plain, without).unwrap();
    let v: serde_json::Value = serde_json::from_str(&ok(&gough_calib(&[
        "compare",
        "--robot",
        s(&plain),
        "--reference",
        "builtin:nategh-agheli-2009",
        "--json",
    ])))
    .unwrap();
    assert!(
        v["offset_difference_mm"].is_null() && v["rms_offsets_mm"].is_null(),
        "{v}"
    );
    assert!(v["rms_base_mm"].as_f64().unwrap() < 1e-9);
}
