//! `gough-calib simulate` with a protocol's `[faults]` table: the faulty session it writes is the
//! library's, and a bad table is refused naming its key.

mod support;

use std::fs;
use std::path::Path;

use platform_model::{ParseOptions, parse_protocol_with_faults, simulate, simulate_with_faults};
use support::{assert_fails, gough_calib, ok, read_measurements, s};

const PROTOCOL: &str = "noise = { kind = \"uniform\", amplitude = 0.001 }\nseed = 5\n\
    [[pair]]\nclamped = [1, 2]\nangles = [-60, -25, 30, 65]\n\
    [[pair]]\nclamped = [1, 3]\nangles = [-60, -25, 30, 65]\n\
    [[pair]]\nclamped = [1, 4]\nangles = [-60, -25, 30, 65]\n\
    [[pair]]\nclamped = [1, 5]\nangles = [-60, -25, 30, 65]\n";

#[test]
fn simulate_plants_the_faults_of_the_protocol() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "{PROTOCOL}\n[[faults.rehome]]\nleg = 4\nblock = 3\nsize = 0.1\n\n[[faults.scale]]\nleg = 2\nerror = 0.001\n"
    );
    let path = dir.path().join("p.toml");
    fs::write(&path, &text).unwrap();
    let out = dir.path().join("m.toml");
    let robot = "builtin:nategh-agheli-2009-measured";
    ok(&gough_calib(&[
        "simulate",
        "--robot",
        robot,
        "--protocol",
        s(&path),
        "-o",
        s(&out),
    ]));
    let m = read_measurements(&out);
    let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
    let p = parse_protocol_with_faults(&text, &ParseOptions::default())
        .unwrap()
        .value;
    let sim = simulate_with_faults(&truth, &p.protocol, &p.faults).unwrap();
    assert_eq!(m, sim.simulation.measurements);
    // and it differs from the fault-free session exactly where the faults are
    let clean = simulate(&truth, &p.protocol).unwrap().measurements;
    let d = m.pairs[3].poses[0][3] - clean.pairs[3].poses[0][3];
    assert!((d - 0.1).abs() < 1e-9, "{d}");
    assert_eq!(m.pairs[1].poses[0][3], clean.pairs[1].poses[0][3]);
    assert_ne!(m.pairs[1].poses[0][1], clean.pairs[1].poses[0][1]);
    // the file says what was planted
    let written = fs::read_to_string(&out).unwrap();
    assert!(written.contains("# planted faults"), "{written}");
    assert!(written.contains("#   [[faults.rehome]]"), "{written}");
}

#[test]
fn a_bad_fault_table_is_refused_naming_its_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.toml");
    fs::write(
        &path,
        format!("{PROTOCOL}\n[[faults.rehome]]\nleg = 4\nblock = 9\nsize = 0.1\n"),
    )
    .unwrap();
    let out = dir.path().join("m.toml");
    let err = assert_fails(
        &gough_calib(&[
            "simulate",
            "--robot",
            "builtin:nategh-agheli-2009-measured",
            "--protocol",
            s(&path),
            "-o",
            s(&out),
        ]),
        2,
    );
    assert!(err.contains("faults.rehome[0].block"), "{err}");
    assert!(err.contains("there are 4"), "{err}");
    assert!(!out.exists());
}

#[test]
fn a_faults_file_plants_the_same_faults_and_its_errors_name_it() {
    let dir = tempfile::tempdir().unwrap();
    let protocol = dir.path().join("p.toml");
    fs::write(&protocol, PROTOCOL).unwrap();
    let embedded = dir.path().join("pf.toml");
    let table = "[[faults.rehome]]\nleg = 4\nblock = 3\nsize = 0.1\n";
    fs::write(&embedded, format!("{PROTOCOL}\n{table}")).unwrap();
    let faults = dir.path().join("f.toml");
    fs::write(&faults, table).unwrap();
    // `simulate` of the measured robot under `protocol`, with a faults file or not, into `out`
    let run = |protocol: &Path, faults: Option<&Path>, out: &Path| {
        let mut args = vec![
            "simulate",
            "--robot",
            "builtin:nategh-agheli-2009-measured",
            "--protocol",
            s(protocol),
            "-o",
            s(out),
        ];
        if let Some(f) = faults {
            args.extend(["--faults", s(f)]);
        }
        gough_calib(&args)
    };
    let (a, b) = (dir.path().join("a.toml"), dir.path().join("b.toml"));
    ok(&run(&embedded, None, &a));
    ok(&run(&protocol, Some(&faults), &b));
    assert_eq!(read_measurements(&a), read_measurements(&b));
    // a block the protocol does not have: exit 2, naming the faults file and the key
    fs::write(&faults, table.replace("block = 3", "block = 7")).unwrap();
    let out = dir.path().join("c.toml");
    let err = assert_fails(&run(&protocol, Some(&faults), &out), 2);
    assert!(
        err.contains("f.toml") && err.contains("faults.rehome[0].block"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn the_json_report_names_a_systematic_fault_and_omits_the_key_without_one() {
    let dir = support::data_dir().join("mistakes");
    let json = |file: &str| -> serde_json::Value {
        let o = gough_calib(&[
            "calibrate",
            "--nominal",
            "builtin:nategh-agheli-2009",
            "--measurements",
            s(&dir.join(file)),
            "--json",
        ]);
        serde_json::from_str(&support::stdout(&o)).unwrap()
    };
    let v = json("rehome-leg-4-100um.toml");
    assert_eq!(v["accepted"], false);
    let f = &v["systematic_faults"][0];
    assert_eq!(f["cause"], "rehome");
    assert_eq!(f["legs"], serde_json::json!([4]));
    assert_eq!(f["start"]["pair"], "1-5");
    assert_eq!(f["start"]["pose"], 1);
    assert_eq!(f["unit"], "mm");
    assert!((f["size"].as_f64().unwrap() - 0.1).abs() < 4.0 * f["size_std"].as_f64().unwrap());
    assert_eq!(f["false_alarm_rate"], 0.001);
    // an isolated outlier is no systematic fault: the key is absent
    let v = json("outlier-50um.toml");
    assert!(v.get("systematic_faults").is_none(), "{v}");
}
