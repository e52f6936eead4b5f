//! End-to-end tests of `calibrate`, `roots`, `plan` and `demo` through the real binary.

mod support;

use std::fs;

use serde_json::Value;
use support::{gough_calib, ok, read_measurements, read_robot, s, session, vec3};

#[test]
fn calibrate_json_recovers_the_truth_and_lists_every_alternative() {
    let dir = tempfile::tempdir().unwrap();
    let (truth, nominal, m) = session(
        dir.path(),
        3.0,
        "{ kind = \"none\" }",
        "[-55, -20, 25, 60]",
        None,
    );
    let out = dir.path().join("calibrated.toml");
    let text = ok(&gough_calib(&[
        "calibrate",
        "--nominal",
        s(&nominal),
        "--measurements",
        s(&m),
        "--json",
        "-o",
        s(&out),
    ]));
    let v: Value = serde_json::from_str(&text).expect("valid JSON");
    let cands = v["candidates"].as_array().unwrap();
    assert!(cands.len() >= 64, "mirror and radial images are listed");
    for (i, c) in cands.iter().enumerate() {
        assert_eq!(c["rank"].as_u64().unwrap(), i as u64 + 1);
        for key in [
            "rms_residual_mm",
            "distance_to_nominal_mm",
            "home_frame",
            "angles_deg",
            "std_mm",
        ] {
            assert!(!c[key].is_null(), "candidate {i} lacks {key}");
        }
    }
    let best = &cands[0];
    assert!(
        best["home_frame"]["base"][0].is_null(),
        "a1 is not identified"
    );
    assert!(best["std_mm"]["base"][0].is_null());
    assert_eq!(vec3(&best["home_frame"]["platform"][0]), [0.0, 0.0, 0.0]);
    assert_eq!(best["angles_deg"]["1-2"].as_array().unwrap().len(), 4);
    // the true robot in its home frame, computed independently from the truth file
    let g = read_robot(&truth).in_home_frame().unwrap();
    for j in 1..6 {
        let a = vec3(&best["home_frame"]["base"][j]);
        let b = vec3(&best["home_frame"]["platform"][j]);
        for c in 0..3 {
            assert!((a[c] - g.base[j][c]).abs() < 1e-6, "a{} {c}", j + 1);
            assert!((b[c] - g.platform[j][c]).abs() < 1e-6, "b{} {c}", j + 1);
        }
    }
    for (a, t) in best["angles_deg"]["1-3"]
        .as_array()
        .unwrap()
        .iter()
        .zip([-55.0, -20.0, 25.0, 60.0])
    {
        assert!((a.as_f64().unwrap() - t).abs() < 1e-7);
    }
    assert!(v["exact_fit_alternatives"].as_u64().unwrap() >= 63);
    // the robot file: valid, a1 from the nominal (moved along leg 1 onto its measured home
    // length), and it reproduces every measured length
    let written = fs::read_to_string(&out).unwrap();
    assert!(written.contains("not_identified = [\"base[0]\"]"));
    let cal = read_robot(&out);
    let nom = read_robot(&nominal);
    let moved = cal.base()[0] - nom.base()[0];
    let leg = nom.base()[0] - (cal.home().rotation * cal.platform()[0] + cal.home().position);
    assert!(moved.norm() < 10.0, "a1 moved {} mm", moved.norm());
    assert!(moved.cross(&leg).norm() < 1e-6 * moved.norm().max(1.0) * leg.norm());
    let meas = read_measurements(&m);
    let home = cal.home_lengths();
    for j in 0..6 {
        assert!((home[j] - meas.home[j]).abs() < 1e-6);
    }
}

#[test]
fn calibrate_report_names_the_best_and_the_alternatives() {
    let dir = tempfile::tempdir().unwrap();
    let (_, nominal, m) = session(
        dir.path(),
        2.0,
        "{ kind = \"uniform\", amplitude = 0.001 }",
        "[-55, -20, 25, 60]",
        None,
    );
    let text = ok(&gough_calib(&[
        "calibrate",
        "--nominal",
        s(&nominal),
        "--measurements",
        s(&m),
        "--noise-amplitude",
        "0.001",
    ]));
    assert!(text.contains("best candidate"), "{text}");
    assert!(text.contains("not identified"));
    assert!(text.contains("distinct solutions"));
    assert!(text.contains("σ = 5.774e-4 mm (given"));
}

#[test]
fn roots_json_lists_eight_roots_per_pair_with_the_true_angles() {
    let dir = tempfile::tempdir().unwrap();
    let (_, _, m) = session(
        dir.path(),
        0.0,
        "{ kind = \"none\" }",
        "[-50, -15, 20, 70]",
        None,
    );
    let v: Value = serde_json::from_str(&ok(&gough_calib(&[
        "roots",
        "--measurements",
        s(&m),
        "--json",
    ])))
    .unwrap();
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 4);
    for pair in pairs {
        let roots = pair["roots"].as_array().unwrap();
        assert_eq!(roots.len(), 8, "every root listed with multiplicity");
        let count = |k: &str| roots.iter().filter(|r| r["kind"] == k).count();
        assert_eq!(count("spurious"), 6);
        assert_eq!(count("candidate"), 2);
        let found = roots.iter().filter(|r| r["kind"] == "candidate").any(|r| {
            let a: Vec<f64> = r["angles_deg"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let t = [-50.0, -15.0, 20.0, 70.0];
            a.iter().zip(t).all(|(x, y)| (x - y).abs() < 1e-7)
                || a.iter().zip(t).all(|(x, y)| (x + y).abs() < 1e-7)
        });
        assert!(found, "true angles (or their mirror) among the candidates");
        assert!(
            roots
                .iter()
                .all(|r| r["t1"]["re"].is_f64() && r["t1"]["im"].is_f64())
        );
    }
    let table = ok(&gough_calib(&["roots", "--measurements", s(&m)]));
    assert!(
        table.contains("home pose")
            && table.contains("cyclic point")
            && table.contains("candidate")
    );
}

#[test]
fn three_poses_per_pair_are_refused_by_roots_and_calibrate() {
    let dir = tempfile::tempdir().unwrap();
    let (_, nominal, m) = session(
        dir.path(),
        1.0,
        "{ kind = \"none\" }",
        "[-50, -15, 20, 70]",
        Some("[-40, 10, 50]"),
    );
    let out = dir.path().join("out.toml");
    for args in [
        vec!["roots", "--measurements", s(&m)],
        vec![
            "calibrate",
            "--nominal",
            s(&nominal),
            "--measurements",
            s(&m),
            "-o",
            s(&out),
        ],
    ] {
        let o = gough_calib(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("at least 4 poses"), "{err}");
        assert!(!err.contains("panicked"));
    }
    assert!(!out.exists());
}

#[test]
fn plan_json_feeds_simulate_and_calibrate() {
    let dir = tempfile::tempdir().unwrap();
    let proto = dir.path().join("plan.toml");
    let text = ok(&gough_calib(&[
        "plan",
        "--nominal",
        "builtin:nategh-agheli-2009",
        "--stroke",
        "520,700",
        "--json",
        "-o",
        s(&proto),
    ]));
    let v: Value = serde_json::from_str(&text).unwrap();
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 4);
    for p in pairs {
        assert_eq!(p["angles_deg"].as_array().unwrap().len(), 4);
        assert_eq!(p["lengths_mm"].as_array().unwrap().len(), 4);
        let driven = p["driven"].as_u64().unwrap();
        assert!(
            (1..=6).contains(&driven)
                && !p["clamped"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|c| c.as_u64() == Some(driven))
        );
        for l in p["lengths_mm"].as_array().unwrap() {
            let l = l.as_f64().unwrap();
            assert!(
                (520.0..=700.0).contains(&l),
                "commanded length {l} within the stroke"
            );
        }
    }
    assert!(v["predicted_std_mm"]["rms_base"].as_f64().unwrap() > 0.0);
    let m = dir.path().join("m.toml");
    ok(&gough_calib(&[
        "simulate",
        "--robot",
        "builtin:nategh-agheli-2009-measured",
        "--protocol",
        s(&proto),
        "-o",
        s(&m),
    ]));
    ok(&gough_calib(&[
        "calibrate",
        "--nominal",
        "builtin:nategh-agheli-2009",
        "--measurements",
        s(&m),
    ]));
}

#[test]
fn demo_prints_the_paper_table() {
    let text = ok(&gough_calib(&["demo", "--trials", "10"]));
    for needle in [
        "0.191",
        "0.035",
        "1.2e-10",
        "Cramér–Rao",
        "Left-Hand",
        "no published geometry",
        "six pairs of readings",
        "offsets taken as nominal",
    ] {
        assert!(text.contains(needle), "demo output lacks {needle}: {text}");
    }
    let v: Value =
        serde_json::from_str(&ok(&gough_calib(&["demo", "--trials", "4", "--json"]))).unwrap();
    assert!(v["paper"]["noise_free"]["base"].as_f64().unwrap() < 1e-8);
    assert!(v["paper"]["cramer_rao"]["base"].as_f64().unwrap() > 0.0);
    // the full model: all 36 parameters noise-free, offsets bounded, and what ignoring them costs
    let f = &v["full_model"];
    assert!(f["noise_free"]["offsets"].as_f64().unwrap() < 1e-8);
    assert!(f["cramer_rao"]["offsets"].as_f64().unwrap() > 0.0);
    assert!(f["offsets_taken_as_nominal"]["base"].as_f64().unwrap() > 1.0);
    // the pose accuracy bought: the calibrated model positions at least ten times better
    let models = v["pose_accuracy"]["models"].as_array().unwrap();
    assert_eq!(models.len(), 2);
    let rms = |m: &Value| m["position_error_mm"]["rms"].as_f64().unwrap();
    assert!(rms(&models[1]) * 10.0 < rms(&models[0]), "{models:?}");
}

#[test]
fn readings_with_unknown_offsets_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let mut protocol = String::from("record = \"readings\"\nseed = 2\n");
    for (p, k) in [(1, 2), (1, 3), (1, 4), (1, 5), (2, 3), (4, 5)] {
        protocol += &format!("[[pair]]\nclamped = [{p}, {k}]\nangles = [-58, -22, 27, 63]\n");
    }
    let proto = dir.path().join("protocol.toml");
    fs::write(&proto, protocol).unwrap();
    let m = dir.path().join("readings.toml");
    ok(&gough_calib(&[
        "simulate",
        "--robot",
        "builtin:nategh-agheli-2009-measured",
        "--protocol",
        s(&proto),
        "-o",
        s(&m),
    ]));
    let text = fs::read_to_string(&m).unwrap();
    assert!(text.contains("quantity = \"reading\""), "{text}");
    // stage 1: two planes and four roots per pair
    let v: Value = serde_json::from_str(&ok(&gough_calib(&[
        "roots",
        "--measurements",
        s(&m),
        "--json",
    ])))
    .unwrap();
    for pair in v["pairs"].as_array().unwrap() {
        assert_eq!(pair["quantity"], "reading");
        assert_eq!(pair["planes"].as_array().unwrap().len(), 2);
        assert_eq!(pair["roots"].as_array().unwrap().len(), 4, "{pair}");
    }
    // calibrate: every offset and a1, with σ; the robot file carries the offsets
    let out = dir.path().join("calibrated.toml");
    let v: Value = serde_json::from_str(&ok(&gough_calib(&[
        "calibrate",
        "--nominal",
        "builtin:nategh-agheli-2009",
        "--measurements",
        s(&m),
        "--json",
        "-o",
        s(&out),
    ])))
    .unwrap();
    assert_eq!(v["quantity"], "reading");
    assert_eq!(v["not_identified"].as_array().unwrap().len(), 0);
    let best = &v["candidates"][0];
    let truth = [604.4299, 607.2473, 600.4441, 605.9031, 604.5251, 600.0616];
    for (j, t) in truth.iter().enumerate() {
        let o = best["offsets_mm"][j].as_f64().unwrap();
        assert!((o - t).abs() < 1e-6, "offset {}: {o} vs {t}", j + 1);
        assert!(best["std_mm"]["offsets"][j].as_f64().is_some());
    }
    assert!(!best["home_frame"]["base"][0].is_null(), "a1 is identified");
    let g = read_robot(&out);
    let o = g.offsets().unwrap();
    for (j, t) in truth.iter().enumerate() {
        assert!((o[j] - t).abs() < 1e-6);
    }
    assert!(!fs::read_to_string(&out).unwrap().contains("not_identified"));
    // a nominal without offsets cannot start a calibration of readings: the nominal is blamed
    let bare = dir.path().join("bare.toml");
    let robot = fs::read_to_string(support::data_dir().join("good/robot.toml")).unwrap();
    fs::write(&bare, robot).unwrap();
    let o = gough_calib(&["calibrate", "--nominal", s(&bare), "--measurements", s(&m)]);
    let err = support::assert_fails(&o, 2);
    assert!(
        err.contains("bare.toml") && err.contains("offsets"),
        "{err}"
    );
}

#[test]
fn plan_for_the_full_model_feeds_simulate_and_calibrate() {
    let dir = tempfile::tempdir().unwrap();
    let proto = dir.path().join("plan.toml");
    let v: Value = serde_json::from_str(&ok(&gough_calib(&[
        "plan",
        "--nominal",
        "builtin:nategh-agheli-2009",
        "--stroke",
        "450,750",
        "--readings",
        "--json",
        "-o",
        s(&proto),
    ])))
    .unwrap();
    assert_eq!(v["quantity"], "reading");
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 6);
    assert!(
        pairs
            .iter()
            .any(|p| !p["clamped"].as_array().unwrap().contains(&Value::from(1))),
        "a pair moves leg 1"
    );
    assert!(v["predicted_std_mm"]["rms_offsets"].as_f64().unwrap() > 0.0);
    let m = dir.path().join("m.toml");
    ok(&gough_calib(&[
        "simulate",
        "--robot",
        "builtin:nategh-agheli-2009-measured",
        "--protocol",
        s(&proto),
        "-o",
        s(&m),
    ]));
    let text = ok(&gough_calib(&[
        "calibrate",
        "--nominal",
        "builtin:nategh-agheli-2009",
        "--measurements",
        s(&m),
    ]));
    assert!(text.contains("ρ1"), "{text}");
}
