//! The example program `solve` on small systems with known roots: every root and multiplicity.
//!
//! `cargo test` builds the examples next to the test binaries (`target/<profile>/examples/`).

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

fn example() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let dir = exe.parent()?.parent()?.join("examples");
    let p = dir.join(format!("solve{}", std::env::consts::EXE_SUFFIX));
    p.exists().then_some(p)
}

fn solve(system: &str) -> (Option<i32>, Value, String) {
    let bin = example().expect("cargo test builds the `solve` example");
    let dir = tempfile_dir();
    // one file per call: the tests run in parallel threads of one process
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let file = dir.join(format!("sys-{n}.txt"));
    std::fs::write(&file, system).unwrap();
    let o = Command::new(bin).arg(&file).output().unwrap();
    let v = serde_json::from_slice(&o.stdout).unwrap_or(Value::Null);
    (
        o.status.code(),
        v,
        String::from_utf8_lossy(&o.stderr).to_string(),
    )
}

fn tempfile_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("bezoutian-example-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// (coordinates as (re, im) pairs, multiplicity) of every reported root.
fn roots(v: &Value) -> Vec<(Vec<(f64, f64)>, u64)> {
    v["roots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let c = r["coords"]
                .as_array()
                .unwrap()
                .iter()
                .map(|z| (z["re"].as_f64().unwrap(), z["im"].as_f64().unwrap()))
                .collect();
            (c, r["multiplicity"].as_u64().unwrap())
        })
        .collect()
}

fn has(rs: &[(Vec<(f64, f64)>, u64)], want: &[(f64, f64)], mult: u64) -> bool {
    rs.iter().any(|(c, m)| {
        *m == mult
            && c.iter()
                .zip(want)
                .all(|(a, b)| (a.0 - b.0).abs() < 1e-7 && (a.1 - b.1).abs() < 1e-7)
    })
}

#[test]
fn two_conics_give_their_four_intersections() {
    // x² + y² = 5, x y = 2: (1,2), (2,1), (−1,−2), (−2,−1)
    let (code, v, err) = solve("x^2 + y^2 - 5\nx*y - 2\n");
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["variables"], serde_json::json!(["x", "y"]));
    let rs = roots(&v);
    assert_eq!(rs.iter().map(|r| r.1).sum::<u64>(), 4);
    for p in [(1.0, 2.0), (2.0, 1.0), (-1.0, -2.0), (-2.0, -1.0)] {
        assert!(has(&rs, &[(p.0, 0.0), (p.1, 0.0)], 1), "{p:?} in {rs:?}");
    }
}

#[test]
fn a_tangency_is_a_double_root() {
    // the parabola y = x² touches y = 0 at the origin: one root of multiplicity 2
    let (code, v, err) = solve("y - x^2\ny\n");
    assert_eq!(code, Some(0), "{err}");
    let rs = roots(&v);
    assert!(has(&rs, &[(0.0, 0.0), (0.0, 0.0)], 2), "{rs:?}");
    assert_eq!(rs.iter().map(|r| r.1).sum::<u64>(), 2);
}

#[test]
fn complex_only_roots_are_reported_as_not_real() {
    // x² + 1 = 0, y − x = 0: (±i, ±i)
    let (code, v, err) = solve("x^2 + 1\ny - x\n");
    assert_eq!(code, Some(0), "{err}");
    let rs = roots(&v);
    assert!(
        has(&rs, &[(0.0, 1.0), (0.0, 1.0)], 1) && has(&rs, &[(0.0, -1.0), (0.0, -1.0)], 1),
        "{rs:?}"
    );
    assert!(
        v["roots"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r["real"] == false)
    );
}

#[test]
fn outcomes_without_isolated_solutions_are_reported() {
    // the line x = 0 only
    let (code, v, err) = solve("x*y\nx*(y - 1)\n");
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["status"], "positive_dimensional");
    assert!(roots(&v).is_empty());
    // two concentric circles: no solution, said so
    let (code, v, err) = solve("x^2 + y^2 - 1\nx^2 + y^2 - 4\n");
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["status"], "none");
    assert!(v["reason"].as_str().unwrap().contains("infinity"), "{v}");
}

#[test]
fn bad_input_names_the_line() {
    let (code, _, err) = solve("x^2 + y\nx * * y\n");
    assert_ne!(code, Some(0));
    assert!(err.contains('2'), "the message names line 2: {err}");
}
