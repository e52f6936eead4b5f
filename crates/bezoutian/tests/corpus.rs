//! The correctness corpus: every system of `tests/corpus/*.txt` solved with default options,
//! its outcome and counts compared with Singular's stored in `tests/corpus/counts.json`
//! (written by `python3 crates/bezoutian/peers/corpus.py counts`; CI does not need Singular),
//! and every returned root checked by its backward error on the equations as given.
//!
//! Counts compared: the status ("isolated", "none", "positive_dimensional"), the isolated roots
//! with multiplicity, the distinct ones, the distinct real ones and the real ones with
//! multiplicity.

use bezoutian::{Coeff, MultiPoly, Solutions, SolveOptions, parse_system, solve_system_report};
use num_complex::Complex64;
use serde_json::Value;
use std::path::Path;

/// `max_i |f_i(p)| / sum_e |c_e| prod_k max(1, |p_k|)^{e_k}` on the equations as given
/// (the formula of `peers/peers.py`, the same for every tool).
fn backward_error(polys: &[MultiPoly<f64>], p: &[Complex64]) -> f64 {
    polys
        .iter()
        .map(|f| {
            let v = f.eval_c64(p).unwrap().norm();
            let s: f64 = f
                .terms()
                .map(|(e, c)| {
                    c.abs()
                        * e.iter()
                            .zip(p)
                            .map(|(&k, x)| x.norm().max(1.0).powi(k as i32))
                            .product::<f64>()
                })
                .sum();
            if s > 0.0 { v / s } else { v }
        })
        .fold(0.0, f64::max)
}

#[test]
fn every_corpus_system_matches_singular() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let counts: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("counts.json")).unwrap()).unwrap();
    let counts = counts.as_object().unwrap();
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "txt"))
        .collect();
    files.sort();
    assert!(files.len() >= 70, "the corpus has {} systems", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let name = path.file_stem().unwrap().to_str().unwrap();
        let want = counts
            .get(name)
            .unwrap_or_else(|| panic!("{name}: no stored counts (run peers/corpus.py counts)"));
        let (vars, polys) = parse_system(&std::fs::read_to_string(path).unwrap()).unwrap();
        assert_eq!(
            want["variables"].as_array().unwrap().len(),
            vars.len(),
            "{name}"
        );
        let polys: Vec<MultiPoly<f64>> = polys.iter().map(|p| p.map(f64::from_rational)).collect();
        let report = match solve_system_report(&polys, &SolveOptions::default()) {
            Ok(r) => r,
            Err(e) => {
                failures.push(format!("{name}: error {e}"));
                continue;
            }
        };
        let s = &report.solutions;
        let status = match s {
            Solutions::None(_) => "none",
            Solutions::PositiveDimensional { .. } => "positive_dimensional",
            _ => "isolated",
        };
        let roots = s.roots();
        let got = (
            status,
            s.count(),
            roots.len(),
            roots.iter().filter(|r| r.is_real).count(),
            roots
                .iter()
                .filter(|r| r.is_real)
                .map(|r| r.multiplicity)
                .sum::<usize>(),
        );
        let n = |k: &str| want[k].as_u64().unwrap() as usize;
        let expected = (
            want["status"].as_str().unwrap(),
            n("roots"),
            n("distinct"),
            n("real_distinct"),
            n("real_roots"),
        );
        if got != expected {
            failures.push(format!(
                "{name}: (status, roots, distinct, real distinct, real) = {got:?}, Singular {expected:?}"
            ));
        }
        for r in roots {
            let be = backward_error(&polys, &r.coords);
            if !(be <= 1e-8 && r.residual <= 1e-8) {
                failures.push(format!(
                    "{name}: root {:?} backward error {be:.1e} (reported {:.1e})",
                    r.coords, r.residual
                ));
            }
            if let Some(b) = r.error_bound {
                assert!(b.is_finite() && b >= 0.0, "{name}: {r:?}");
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
