//! `gough-calib roots`: every algebraic root branch of stage 1, pair by pair
//! ([`calib_solver::stage1::stage1_pair`]).

use std::io::{self, Write};
use std::path::PathBuf;

use calib_solver::report::RootsReport;
use calib_solver::stage1::{PairRoots, PairStage1, RootKind, Stage1Options, stage1_pair};
use platform_model::ParseOptions;

use super::Command;
use crate::args::RootsArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::render;

/// A checked `roots` invocation.
#[derive(Debug)]
pub(crate) struct Config {
    measurements: PathBuf,
    parse: ParseOptions,
    /// A robot whose offsets serve pairs whose four-line problem is degenerate.
    nominal: Option<RobotSpec>,
    json: bool,
}

impl Command for Config {
    type Args = RootsArgs;
    /// Stage 1 of every pair (for readings, the four-line route), with the closed-form
    /// cross-check.
    type Report = Vec<PairRoots>;

    fn from_args(args: &RootsArgs) -> Result<Self, CliError> {
        Ok(Config {
            measurements: args.measurements.clone(),
            parse: ParseOptions {
                clamp_tolerance: args.clamp_tolerance,
                ..Default::default()
            },
            nominal: args.nominal.as_ref().map(RobotSpec::new),
            json: args.json,
        })
    }

    fn compute(&self) -> Result<Vec<PairRoots>, CliError> {
        let m = input::load_measurements(&self.measurements, &self.parse)?;
        let prior = match &self.nominal {
            Some(n) => n.load()?.offsets(),
            None => None,
        };
        let path = self.measurements.display().to_string();
        m.pairs
            .iter()
            .map(|pm| {
                stage1_pair(
                    &m.home,
                    pm,
                    m.quantity,
                    prior.as_ref(),
                    &Stage1Options::default(),
                )
                .map_err(|e| CliError::solve(&path, &path, e))
            })
            .collect()
    }

    fn print(&self, pairs: &Vec<PairRoots>, out: &mut dyn Write) -> io::Result<()> {
        if self.json {
            render::json(out, &RootsReport::new(pairs))
        } else {
            write_table(pairs, out)
        }
    }
}

fn kind_name(k: RootKind) -> &'static str {
    match k {
        RootKind::Candidate => "candidate",
        RootKind::Spurious => "spurious",
        RootKind::Complex => "complex",
    }
}

/// Why a spurious root (of modulus `modulus`) is one.
fn spurious_reason(modulus: f64) -> &'static str {
    if modulus < 1e-3 {
        "home pose (t = 0)"
    } else {
        "cyclic point (t = ±i)"
    }
}

fn write_elimination(s: &PairStage1, indent: &str, out: &mut dyn Write) -> io::Result<()> {
    let sv: Vec<String> = s
        .singular_values
        .iter()
        .map(|v| format!("{v:.3e}"))
        .collect();
    writeln!(
        out,
        "{indent}singular values of D: {} (rank 2 expected)",
        sv.join(" ")
    )?;
    writeln!(
        out,
        "{indent}elimination in t1 = tan(θ1/2), pivot poses 1 and {}; degree-{} polynomial, {} roots with multiplicity",
        s.pivot + 1,
        s.polynomial.len().saturating_sub(1),
        s.roots.iter().map(|r| r.multiplicity).sum::<usize>()
    )?;
    writeln!(
        out,
        "{indent}{:<28} {:>4}  {:<10} angles (deg) / residual (mm²)",
        "t1", "mult", "kind"
    )?;
    for r in &s.roots {
        let t = if r.t1.im == 0.0 {
            format!("{:+.10}", r.t1.re)
        } else {
            format!("{:+.6} {:+.6}i", r.t1.re, r.t1.im)
        };
        let detail = match (&r.solution, r.kind) {
            (Some(sol), _) => {
                let a: Vec<String> = sol
                    .angles
                    .iter()
                    .map(|x| format!("{:+.6}", x.to_degrees()))
                    .collect();
                format!("{}   residual {:.2e}", a.join(" "), sol.residual)
            }
            (None, RootKind::Spurious) => spurious_reason(r.t1.norm()).to_string(),
            (None, _) => "no real angles".to_string(),
        };
        writeln!(
            out,
            "{indent}{:<28} {:>4}  {:<10} {}",
            t,
            r.multiplicity,
            kind_name(r.kind),
            detail
        )?;
    }
    Ok(())
}

/// The human report.
fn write_table(pairs: &[PairRoots], out: &mut dyn Write) -> io::Result<()> {
    for p in pairs {
        let free: Vec<String> = p.pair.free_legs().iter().map(|j| j.to_string()).collect();
        let poses = p.eliminations.first().map_or(0, |e| e.d.nrows());
        writeln!(
            out,
            "pair {}: free legs {}, {} poses",
            p.pair,
            free.join(" "),
            poses
        )?;
        if p.planes.is_empty() {
            for e in &p.eliminations {
                write_elimination(e, "  ", out)?;
            }
        } else {
            writeln!(
                out,
                "  readings with unknown offsets: the planes meeting the four lines of the free legs ({} real)",
                p.planes.iter().filter(|pl| pl.real).count()
            )?;
            if let Some(f) = &p.four_lines_failure {
                writeln!(
                    out,
                    "  four-line problem degenerate ({f}): eliminated at the nominal's offsets"
                )?;
            }
            let mut elims = p.eliminations.iter();
            for (i, plane) in p.planes.iter().enumerate() {
                let head = format!("  plane {}:", i + 1);
                match (&plane.offsets, &plane.failure) {
                    (Some(rho), None) => {
                        let r: Vec<String> = rho.iter().map(|x| format!("{x:.4}")).collect();
                        writeln!(out, "{head} offsets of the free legs {} mm", r.join(" "))?;
                        if let Some(e) = elims.next() {
                            write_elimination(e, "    ", out)?;
                        }
                    }
                    (_, Some(f)) => writeln!(out, "{head} no solution: {f}")?,
                    (None, None) => writeln!(
                        out,
                        "{head} complex (pencil parameter {:.4e} {:+.4e}i): no real angles",
                        plane.pencil.re, plane.pencil.im
                    )?,
                }
            }
        }
        match p.closed_form_agreement {
            Some(d) => writeln!(out, "  closed-form route agrees to {d:.1e} rad")?,
            None => writeln!(out, "  closed-form route: no solution")?,
        }
        writeln!(out)?;
    }
    Ok(())
}
