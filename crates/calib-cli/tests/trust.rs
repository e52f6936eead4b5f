//! Trust under real-world mistakes, end to end: the corpus of `tests/data/mistakes` (each mistake
//! refused with its exit status and a message naming what is wrong), outliers found and rejected,
//! plans the real robot can run, outputs that cannot destroy anything, messages that blame the
//! right file.

mod support;

use std::fs;
use std::path::Path;

use serde_json::Value;
use support::{assert_fails, data_dir, gough_calib, gough_calib_in, ok, read_robot, s, stdout};

#[derive(Debug, serde::Deserialize)]
struct Mistake {
    nominal: Option<String>,
    #[serde(default)]
    args: Vec<String>,
    exit: i32,
    fragments: Vec<String>,
    /// More runs of the same file with other arguments (e.g. `--reject-outliers`).
    #[serde(default)]
    also: Vec<Run>,
}

#[derive(Debug, Clone, serde::Deserialize)]
struct Run {
    #[serde(default)]
    args: Vec<String>,
    exit: i32,
    fragments: Vec<String>,
}

fn mistakes() -> std::path::PathBuf {
    data_dir().join("mistakes")
}

#[test]
fn every_mistake_in_the_corpus_is_refused_with_its_message() {
    let dir = mistakes();
    let expected: std::collections::BTreeMap<String, Mistake> =
        toml::from_str(&fs::read_to_string(dir.join("expected.toml")).unwrap())
            .expect("expected.toml parses");
    // every measurement file of the corpus is listed (nominal-*.toml are nominals)
    let mut on_disk: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n != "expected.toml" && !n.starts_with("nominal-"))
        .collect();
    on_disk.sort();
    assert_eq!(on_disk, expected.keys().cloned().collect::<Vec<_>>());
    let out_dir = tempfile::tempdir().unwrap();
    let runs = expected.iter().flat_map(|(name, m)| {
        let first = Run {
            args: m.args.clone(),
            exit: m.exit,
            fragments: m.fragments.clone(),
        };
        std::iter::once(first)
            .chain(m.also.iter().cloned())
            .map(move |r| (name, m, r))
    });
    for (name, m, run) in runs {
        let path = dir.join(name);
        let before = fs::read(&path).unwrap();
        let out = out_dir.path().join(format!("{name}.out.toml"));
        let nominal = m
            .nominal
            .as_ref()
            .map_or("builtin:nategh-agheli-2009".to_string(), |n| {
                s(&dir.join(n)).to_string()
            });
        let mut args = vec![
            "calibrate",
            "--nominal",
            &nominal,
            "--measurements",
            s(&path),
            "-o",
            s(&out),
        ];
        args.extend(run.args.iter().map(String::as_str));
        let o = gough_calib(&args);
        let err = assert_fails(&o, run.exit);
        if run.exit == 1 {
            // a refusal still prints the whole report, ending with why
            assert!(
                stdout(&o).contains("\nREFUSED: "),
                "{name}: refused without a report: {}",
                stdout(&o)
            );
        }
        for f in &run.fragments {
            assert!(
                err.contains(f.as_str()),
                "{name} {:?}: expected `{f}` in: {err}",
                run.args
            );
        }
        assert!(
            err.contains(name.as_str()),
            "{name}: the message names the file: {err}"
        );
        assert!(!out.exists(), "{name}: a refused calibration was written");
        assert_eq!(fs::read(&path).unwrap(), before, "{name}: input modified");
    }
}

/// `plan` on the built-in nominal with `extra` arguments, which must fail with exit 2: its message.
fn plan_fails(extra: &[&str]) -> String {
    let mut args = vec!["plan", "--nominal", "builtin:nategh-agheli-2009"];
    args.extend(extra);
    assert_fails(&gough_calib(&args), 2)
}

/// `calibrate` of `m` against the built-in nominal, with `extra` arguments.
fn calibrate_builtin(m: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "calibrate",
        "--nominal",
        "builtin:nategh-agheli-2009",
        "--measurements",
        s(m),
    ];
    args.extend(extra);
    gough_calib(&args)
}

fn json(o: &std::process::Output) -> Value {
    serde_json::from_str(&stdout(o)).expect("the JSON report parses")
}

#[test]
fn the_planted_outlier_is_the_first_suspect_and_the_report_says_why_it_is_refused() {
    let m = mistakes().join("outlier-50um.toml");
    let o = calibrate_builtin(&m, &["--json"]);
    assert_fails(&o, 1);
    let j = json(&o);
    assert_eq!(j["accepted"], false);
    assert!(
        j["refusal"].as_str().unwrap().contains("disagree"),
        "{}",
        j["refusal"]
    );
    let first = &j["suspect_readings"][0];
    assert_eq!(
        (
            first["pair"].as_str(),
            first["pose"].as_u64(),
            first["leg"].as_u64()
        ),
        (Some("1-3"), Some(3), Some(5)),
        "{first}"
    );
    assert_eq!(first["flagged"], true);
    assert!(
        first["normalized_residual"].as_f64().unwrap().abs()
            > j["outlier_test"]["threshold"].as_f64().unwrap()
    );
    assert_eq!(j["outlier_test"]["test"], "tau");
    assert!(j["rejected_readings"].as_array().unwrap().is_empty());
    // the text report names it too
    let o = calibrate_builtin(&m, &[]);
    assert_fails(&o, 1);
    let text = stdout(&o);
    assert!(
        text.contains("pair 1-3 pose 3 leg 5") && text.contains("FLAGGED"),
        "{text}"
    );
    assert!(text.contains("REFUSED:"), "{text}");
}

#[test]
fn rejecting_the_outlier_recovers_the_robot() {
    let dir = tempfile::tempdir().unwrap();
    let m = mistakes().join("outlier-50um.toml");
    let out = dir.path().join("robot.toml");
    let o = calibrate_builtin(&m, &["--reject-outliers", "--json", "-o", s(&out)]);
    let j: Value = serde_json::from_str(&ok(&o)).unwrap();
    assert_eq!(j["accepted"], true);
    let rejected = j["rejected_readings"].as_array().unwrap();
    assert_eq!(rejected.len(), 1, "{rejected:?}");
    assert_eq!(
        (
            rejected[0]["pair"].as_str(),
            rejected[0]["pose"].as_u64(),
            rejected[0]["leg"].as_u64()
        ),
        (Some("1-3"), Some(3), Some(5))
    );
    assert!(
        j["suspect_readings"]
            .as_array()
            .unwrap()
            .iter()
            .all(|s| s["flagged"] == false)
    );
    // the robot is the truth again, to its uncertainty (σ of a point ≈ 0.03 mm at 1 µm)
    let c = ok(&gough_calib(&[
        "compare",
        "--robot",
        s(&out),
        "--reference",
        "builtin:nategh-agheli-2009-measured",
        "--json",
    ]));
    let c: Value = serde_json::from_str(&c).unwrap();
    let rms_base = c["rms_base_a2_a6_mm"]
        .as_f64()
        .unwrap_or_else(|| panic!("{c}"));
    assert!(rms_base < 0.2, "{c}");
}

#[test]
fn a_correct_sigma_passes_the_chi_square_test() {
    let m = mistakes().join("sigma-understated.toml");
    // the true σ of uniform noise of half-width 1 µm
    let o = calibrate_builtin(&m, &["--noise-amplitude", "0.001", "--json"]);
    let j: Value = serde_json::from_str(&ok(&o)).unwrap();
    let chi = &j["chi_square"];
    assert_eq!(chi["contradicts"], false, "{chi}");
    assert!(chi["rms_over_sigma"].as_f64().unwrap() < 2.0, "{chi}");
    assert_eq!(j["outlier_test"]["test"], "w");
}

/// A robot file of the built-in robot `name` with a `[limits]` stroke.
fn with_stroke(dir: &Path, name: &str, stroke: [f64; 2]) -> std::path::PathBuf {
    let path = dir.join(format!("{name}.toml"));
    let text = stdout(&gough_calib(&["robots", "--export", name]));
    fs::write(
        &path,
        format!(
            "{text}\n[limits]\nleg_length = [{:?}, {:?}]\n",
            stroke[0], stroke[1]
        ),
    )
    .unwrap();
    path
}

#[test]
fn plans_run_on_the_real_robot_and_on_robots_near_the_nominal() {
    let dir = tempfile::tempdir().unwrap();
    for stroke in [
        [450.0, 750.0],
        [480.0, 760.0],
        [400.0, 800.0],
        [300.0, 900.0],
        [480.0, 720.0],
    ] {
        let nominal = with_stroke(dir.path(), "nategh-agheli-2009", stroke);
        let truth = with_stroke(dir.path(), "nategh-agheli-2009-measured", stroke);
        for readings in [false, true] {
            let protocol = dir.path().join("p.toml");
            let mut args = vec!["plan", "--nominal", s(&nominal), "-o", s(&protocol)];
            if readings {
                args.push("--readings");
            }
            ok(&gough_calib(&args));
            // the truth with the stroke in its file: every commanded pose within the stroke
            let m = dir.path().join("m.toml");
            let o = gough_calib(&[
                "simulate",
                "--robot",
                s(&truth),
                "--protocol",
                s(&protocol),
                "-o",
                s(&m),
            ]);
            assert!(
                o.status.success(),
                "stroke {stroke:?}, readings {readings}: {}",
                support::stderr(&o)
            );
            let cal = gough_calib(&[
                "calibrate",
                "--nominal",
                s(&nominal),
                "--measurements",
                s(&m),
            ]);
            assert!(
                cal.status.success(),
                "stroke {stroke:?}, readings {readings}: {}",
                support::stderr(&cal)
            );
        }
    }
}

#[test]
fn outputs_never_replace_devices_and_a_failed_report_writes_nothing() {
    let data = data_dir();
    let m = data.join("good/measurements.toml");
    let e = assert_fails(
        &gough_calib(&[
            "calibrate",
            "--nominal",
            s(&data.join("good/robot.toml")),
            "--measurements",
            s(&m),
            "-o",
            "/dev/null",
        ]),
        2,
    );
    assert!(
        e.contains("/dev/null") && e.contains("not a regular file"),
        "{e}"
    );
    assert!(Path::new("/dev/null").exists());
    let e = assert_fails(
        &gough_calib(&[
            "robots",
            "--export",
            "nategh-agheli-2009",
            "-o",
            "/dev/null",
        ]),
        2,
    );
    assert!(e.contains("not a regular file"), "{e}");
    // stdout full: the report fails, the robot file is not written (nor accuracy's SVG map)
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("robot.toml");
    let map = dir.path().join("map.svg");
    let good = mistakes().join("sigma-understated.toml");
    ok(&calibrate_builtin(&good, &[]));
    for (args, file) in [
        (
            // a session that calibrates (the file of good/ has too few poses to get that far)
            vec![
                "calibrate",
                "--nominal",
                "builtin:nategh-agheli-2009",
                "--measurements",
                s(&good),
                "-o",
                s(&out),
            ],
            &out,
        ),
        (
            vec![
                "accuracy",
                "--truth",
                "builtin:nategh-agheli-2009-measured",
                "--model",
                "builtin:nategh-agheli-2009",
                "--svg",
                s(&map),
            ],
            &map,
        ),
    ] {
        let Some(o) = into_full_stdout(&args) else {
            return; // no /dev/full on this system
        };
        assert_eq!(o.status.code(), Some(2), "{}", support::stderr(&o));
        assert!(
            support::stderr(&o).contains("standard output"),
            "{}",
            support::stderr(&o)
        );
        assert!(
            !file.exists(),
            "{} written although the report failed",
            args[0]
        );
    }
}

/// Runs the binary with its standard output on `/dev/full` (every write fails), if it exists.
fn into_full_stdout(args: &[&str]) -> Option<std::process::Output> {
    let full = fs::OpenOptions::new().write(true).open("/dev/full").ok()?;
    std::process::Command::new(env!("CARGO_BIN_EXE_gough-calib"))
        .args(args)
        .stdout(std::process::Stdio::from(full))
        .output()
        .ok()
}

#[test]
fn a_nominal_name_cannot_inject_keys_into_the_calibrated_file() {
    let dir = tempfile::tempdir().unwrap();
    let text = stdout(&gough_calib(&["robots", "--export", "nategh-agheli-2009"]));
    let evil = dir.path().join("evil.toml");
    fs::write(
        &evil,
        text.replace(
            "name = \"nategh-agheli-2009\"",
            "name = \"evil\\n[limits]\\nleg_length = [1.0, 2.0]\"",
        ),
    )
    .unwrap();
    let out = dir.path().join("out.toml");
    ok(&gough_calib(&[
        "calibrate",
        "--nominal",
        s(&evil),
        "--measurements",
        s(&mistakes().join("sigma-absurd.toml")),
        "-o",
        s(&out),
    ]));
    let written = fs::read_to_string(&out).unwrap();
    assert!(
        !written.lines().any(|l| l.trim() == "[limits]"),
        "{written}"
    );
    let g = read_robot(&out);
    assert_eq!(g.stroke(), None);
    assert!(g.name().starts_with("evil\n[limits]"), "{:?}", g.name());
}

#[test]
fn messages_blame_the_right_file_and_read_like_numbers() {
    let dir = tempfile::tempdir().unwrap();
    // readings of a robot without offsets: the robot is to blame, not the protocol
    let robot = dir.path().join("plain.toml");
    let text = stdout(&gough_calib(&["robots", "--export", "nategh-agheli-2009"]));
    let plain: String = text
        .lines()
        .filter(|l| !l.starts_with("offsets"))
        .map(|l| format!("{l}\n"))
        .collect();
    fs::write(&robot, plain).unwrap();
    let protocol = dir.path().join("p.toml");
    fs::write(
        &protocol,
        "record = \"readings\"\nseed = 1\n[[pair]]\nclamped = [1, 2]\nangles = [-40.0, -15.0, 20.0, 45.0]\n",
    )
    .unwrap();
    let e = assert_fails(
        &gough_calib_in(
            dir.path(),
            &[
                "simulate",
                "--robot",
                "plain.toml",
                "--protocol",
                "p.toml",
                "-o",
                "m.toml",
            ],
        ),
        2,
    );
    assert!(
        e.starts_with("gough-calib: plain.toml:") && e.contains("offsets"),
        "{e}"
    );
    // negative numbers are values, not unknown flags
    let e = plan_fails(&["--noise", "-1"]);
    assert!(
        e.contains("--noise must be a positive number of mm, got -1"),
        "{e}"
    );
    // huge numbers are written short
    let e = assert_fails(
        &gough_calib(&["study", "--noise", "1e300", "--trials", "1"]),
        2,
    );
    assert!(e.contains("1e300") && !e.contains("000000000"), "{e}");
    // a refused pair list is blamed on --pairs
    let e = plan_fails(&["--pairs", "1-2,1-3"]);
    assert!(e.starts_with("gough-calib: --pairs:"), "{e}");
    // an output into a missing directory is refused before any work (no report on stdout)
    let o = gough_calib(&[
        "plan",
        "--nominal",
        "builtin:nategh-agheli-2009",
        "-o",
        "no-such-directory/p.toml",
    ]);
    let e = assert_fails(&o, 2);
    assert!(
        e.contains("directory no-such-directory does not exist"),
        "{e}"
    );
    assert!(stdout(&o).is_empty(), "{}", stdout(&o));
    // a study whose every trial calibrate would refuse as invalid input is refused up front,
    // blaming the protocol, and writes nothing
    let dir = tempfile::tempdir().unwrap();
    fs::write(
        dir.path().join("two.toml"),
        "[[pair]]\nclamped = [1, 2]\nangles = [-60, -25, 30, 65]\n[[pair]]\nclamped = [1, 3]\nangles = [-60, -25, 30, 65]\n",
    )
    .unwrap();
    let e = assert_fails(
        &gough_calib_in(
            dir.path(),
            &[
                "study",
                "--protocol",
                "two.toml",
                "--trials",
                "2",
                "--quiet",
            ],
        ),
        2,
    );
    assert!(
        e.starts_with("gough-calib: two.toml: 2 clamped pair(s) given"),
        "{e}"
    );
    assert!(!dir.path().join("study.csv").exists() && !dir.path().join("study.svg").exists());
    // a demo of no trials would print statistics of nothing
    let e = assert_fails(&gough_calib(&["demo", "--trials", "0"]), 2);
    assert!(e.contains("--trials must be at least 1"), "{e}");
    // study's two outputs are compared as files, not as strings
    let dir = tempfile::tempdir().unwrap();
    let e = assert_fails(
        &gough_calib_in(
            dir.path(),
            &[
                "study", "--trials", "1", "--csv", "x.csv", "--svg", "./x.csv", "--quiet",
            ],
        ),
        2,
    );
    assert!(e.contains("--csv and --svg are the same file"), "{e}");
    // plan blames the flag to change: an angle limit too tight (not the stroke), a pair given
    // twice (refused by plan as by calibrate)
    for (extra, start, fragment) in [
        (
            &["--stroke", "450,750", "--max-angle", "5"][..],
            "gough-calib: --max-angle: pair (1,2) can only turn",
            "the angle limit (--max-angle) keeps it within ±5°",
        ),
        (
            &["--pairs", "1-2,2-1,1-3,1-4,1-5"][..],
            "gough-calib: --pairs: pair (2,1) is given twice",
            "one block per pair",
        ),
        // a large nominal error: the message says what the margins left of the interval
        (
            &["--stroke", "450,750", "--nominal-error", "25"][..],
            "gough-calib: builtin:nategh-agheli-2009: pair (1,3) can only turn",
            "less 50 mm at each end (for the nominal's error, --nominal-error); driving leg 6",
        ),
    ] {
        let e = plan_fails(extra);
        assert!(
            e.starts_with(start) && e.contains(fragment),
            "{extra:?}: {e}"
        );
    }
    // a pair count that would be ignored, or is out of range, is refused
    for extra in [
        vec!["--pair-count", "6"],
        vec![
            "--readings",
            "--pairs",
            "1-2,1-3,1-4,1-5",
            "--pair-count",
            "5",
        ],
        vec!["--readings", "--pair-count", "3"],
        vec!["--readings", "--pair-count", "16"],
    ] {
        let e = plan_fails(&extra);
        assert!(e.starts_with("gough-calib: --pair-count"), "{extra:?}: {e}");
    }
    // a thread count that would only exhaust the machine is refused before any thread starts
    let e = assert_fails(
        &gough_calib(&["study", "--trials", "1", "--threads", "100000", "--quiet"]),
        2,
    );
    assert!(
        e.starts_with("gough-calib: --threads 100000 is more than"),
        "{e}"
    );
}

#[test]
fn built_in_robots_export_to_files_that_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.toml");
    ok(&gough_calib(&[
        "robots",
        "--export",
        "builtin:nategh-agheli-2009-measured",
        "-o",
        s(&out),
    ]));
    let g = read_robot(&out);
    assert_eq!(
        g,
        platform_model::builtin("nategh-agheli-2009-measured").unwrap()
    );
    let e = assert_fails(&gough_calib(&["robots", "--export", "nope"]), 2);
    assert!(e.contains("unknown built-in robot `nope`"), "{e}");
}
