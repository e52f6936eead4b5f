//! `cargo run --release -p bezoutian --example solve -- FILE [--exact] [--repeat N]`
//!
//! `--report` adds the figures of the run (`solve_system_report`: Dixon size, rank, finite
//! eigenvalues, sub-solves, blocks, unknowns found from linear equations, termination).
//! `--repeat N` solves `N` times in the process (warm) and adds the median wall time of
//! one solve, `"seconds"`, to the output (used by the peer comparison, `peers/peers.py`).
//! Reads one polynomial per line and prints the outcome as JSON:
//! `{"variables": [..], "status": "isolated" | "none" | "positive_dimensional",
//! "reason": .. (for "none"), "roots": [{"coords": [{"re": .., "im": ..}, ..], "residual": ..,
//! "multiplicity": .., "real": true, "error_bound": ..}]}`. With `--exact` prints the exact Dixon resultant:
//! for `n + 1` polynomials in `n` variables all variables are eliminated (a number, zero
//! iff — under the KSY condition — they have a common root); for `n` polynomials in `n`
//! variables the last variable is kept as the hidden one.
use bezoutian::{
    Coeff, Solutions, SolveOptions, dixon_resultant_exact, parse_system, solve_system,
    solve_system_report,
};
use serde_json::{Value, json};
use std::process::ExitCode;

fn run() -> Result<Value, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let exact = args.iter().any(|a| a == "--exact");
    let want_report = args.iter().any(|a| a == "--report");
    let mut repeat = None;
    let mut files: Vec<&String> = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--exact" | "--report" => {}
            "--repeat" => {
                let n: usize = it
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|&n| n > 0)
                    .ok_or("--repeat needs a positive count")?;
                repeat = Some(n);
            }
            bad if bad.starts_with("--") => return Err(format!("unknown option {bad}")),
            _ => files.push(a),
        }
    }
    let [file] = files.as_slice() else {
        return Err("usage: solve FILE [--exact]".into());
    };
    let text = std::fs::read_to_string(file).map_err(|e| format!("{file}: {e}"))?;
    let (vars, polys) = parse_system(&text).map_err(|e| format!("{file}: {e}"))?;
    if exact {
        let n = vars.len();
        let eliminate: Vec<usize> = if polys.len() == n + 1 {
            (0..n).collect()
        } else if polys.len() == n && n >= 1 {
            (0..n - 1).collect()
        } else {
            return Err(format!(
                "--exact needs n+1 or n polynomials in n variables; got {} in {n}",
                polys.len()
            ));
        };
        let r = dixon_resultant_exact(&polys, &eliminate).map_err(|e| e.to_string())?;
        let hidden = r.hidden.map(|h| vars[h].clone());
        return Ok(json!({
            "variables": vars,
            "eliminated": eliminate.iter().map(|&i| vars[i].clone()).collect::<Vec<_>>(),
            "hidden": hidden,
            "resultant": r.resultant.coeffs().iter().map(|c| c.to_string()).collect::<Vec<_>>(),
            "degree": r.resultant.degree(),
            "dixon_size": [r.dixon_size.0, r.dixon_size.1],
            "rank": r.rank,
        }));
    }
    let fpolys: Vec<_> = polys.iter().map(|p| p.map(f64::from_rational)).collect();
    let report =
        solve_system_report(&fpolys, &SolveOptions::default()).map_err(|e| e.to_string())?;
    let solutions = report.solutions.clone();
    let seconds = repeat.map(|n| {
        let mut t: Vec<f64> = (0..n)
            .map(|_| {
                let start = std::time::Instant::now();
                let r = solve_system(&fpolys, &SolveOptions::default());
                std::hint::black_box(r).ok();
                start.elapsed().as_secs_f64()
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t[n / 2]
    });
    let roots: Vec<Value> = solutions
        .roots()
        .iter()
        .map(|r| {
            json!({
                "coords": r.coords.iter().map(|z| json!({"re": z.re, "im": z.im})).collect::<Vec<_>>(),
                "residual": r.residual,
                "multiplicity": r.multiplicity,
                "real": r.is_real,
                "error_bound": r.error_bound,
            })
        })
        .collect();
    let status = match &solutions {
        Solutions::None(_) => "none",
        Solutions::PositiveDimensional { .. } => "positive_dimensional",
        _ => "isolated",
    };
    let mut out = json!({"variables": vars, "status": status, "roots": roots});
    if let Solutions::None(reason) = &solutions {
        out["reason"] = json!(reason.to_string());
    }
    if want_report {
        out["report"] = json!({
            "dixon_size": [report.dixon_size.0, report.dixon_size.1],
            "rank": report.rank,
            "finite_eigenvalues": report.finite_eigenvalues,
            "from_eigenvectors": report.from_eigenvectors,
            "sub_solves": report.sub_solves,
            "spurious": report.spurious,
            "worst_pencil_residual": report.worst_pencil_residual,
            "attempt": report.attempt,
            "linear_eliminated": report.linear_eliminated,
            "blocks": report.blocks,
            "variable_scales": report.variable_scales,
            "termination": format!("{:?}", report.termination),
        });
    }
    if let Some(s) = seconds {
        out["seconds"] = json!(s);
    }
    Ok(out)
}

fn main() -> ExitCode {
    match run() {
        Ok(v) => {
            println!("{v}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
