//! `gough-calib plan`: experiment design before anyone touches the robot.

use std::io::Write;

use calib_solver::{Plan, PlanOptions, plan};
use platform_model::{ClampedPair, Noise, Quantity, write_protocol};

use crate::args::PlanArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::json::{self, PlanReport};
use crate::output;

/// Parses `1-2` into a pair.
pub fn parse_pair(s: &str) -> Result<ClampedPair, CliError> {
    let bad = || CliError::Usage(format!("--pairs: `{s}` is not a pair like 1-2"));
    let (a, b) = s.trim().split_once('-').ok_or_else(bad)?;
    let a: i64 = a.trim().parse().map_err(|_| bad())?;
    let b: i64 = b.trim().parse().map_err(|_| bad())?;
    ClampedPair::new(a, b).map_err(|e| CliError::Usage(format!("--pairs: `{s}`: {e}")))
}

fn write_report(nominal: &str, p: &Plan, noise: f64, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        out,
        "experiment plan for {nominal} at {noise} mm uniform length noise (σ = {:.3e} mm)",
        p.sigma
    )?;
    for pp in &p.pairs {
        let lim =
            |l: Option<platform_model::Leg>| l.map_or("none".to_string(), |l| format!("leg {l}"));
        writeln!(
            out,
            "pair {}: reachable {:+.1}°..{:+.1}° (limited by {} / {})",
            pp.pair,
            pp.reachable.lo.to_degrees(),
            pp.reachable.hi.to_degrees(),
            lim(pp.reachable.lo_leg),
            lim(pp.reachable.hi_leg)
        )?;
        let ang: Vec<String> = pp
            .angles
            .iter()
            .map(|t| format!("{:+.2}°", t.to_degrees()))
            .collect();
        let len: Vec<String> = pp.lengths.iter().map(|l| format!("{l:.4}")).collect();
        writeln!(out, "  poses {}", ang.join("  "))?;
        writeln!(
            out,
            "  drive leg {} to {} mm{}",
            pp.driven,
            len.join(", "),
            if pp.monotonic {
                ""
            } else {
                " (not monotonic!)"
            }
        )?;
    }
    writeln!(
        out,
        "predicted accuracy (Cramér–Rao at the nominal): RMS σ of base points {:.3e} mm, platform points {:.3e} mm{}",
        p.predicted.rms_base(),
        p.predicted.rms_platform(),
        p.predicted
            .rms_offsets()
            .map_or(String::new(), |o| format!(", offsets {o:.3e} mm"))
    )?;
    match p.stroke {
        Some(_) => writeln!(
            out,
            "executable: checked on {} robots within the nominal's error (stroke margin {:.1} mm)",
            p.checked_robots, p.stroke_margin_mm
        )?,
        None => writeln!(
            out,
            "executable: checked on {} robots within the nominal's error (no stroke known: every commanded length reachable)",
            p.checked_robots
        )?,
    }
    for w in &p.warnings {
        writeln!(out, "warning: {w}")?;
    }
    Ok(())
}

/// Runs `plan`.
pub fn run(args: &PlanArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let nominal_spec = RobotSpec::new(&args.nominal);
    if let Some(o) = &args.output {
        output::ensure_not_input(o, &input::input_files(&[&nominal_spec], &[]))?;
    }
    if !(args.noise.is_finite() && args.noise > 0.0) {
        return Err(CliError::Usage(format!(
            "--noise must be a positive number of mm, got {}",
            platform_model::Num(args.noise)
        )));
    }
    let stroke = match &args.stroke {
        None => None,
        Some(v)
            if v.len() == 2
                && v[0].is_finite()
                && v[1].is_finite()
                && 0.0 <= v[0]
                && v[0] < v[1] =>
        {
            Some([v[0], v[1]])
        }
        Some(v) => {
            return Err(CliError::Usage(format!(
                "--stroke needs MIN,MAX with 0 <= MIN < MAX, got {v:?}"
            )));
        }
    };
    if !(args.nominal_error.is_finite() && args.nominal_error >= 0.0) {
        return Err(CliError::Usage(format!(
            "--nominal-error must be a number of mm >= 0, got {}",
            platform_model::Num(args.nominal_error)
        )));
    }
    let mut opts = PlanOptions {
        noise_amplitude: args.noise,
        stroke,
        max_angle_deg: args.max_angle,
        poses_per_pair: args.poses,
        nominal_error_mm: args.nominal_error,
        quantity: if args.readings {
            Quantity::Reading
        } else {
            Quantity::Length
        },
        ..Default::default()
    };
    if let Some(n) = args.pair_count {
        // the count only steers the choice of pairs for readings: anywhere else it would be
        // silently ignored
        if !args.readings || args.pairs.is_some() {
            return Err(CliError::Usage(
                "--pair-count chooses how many pairs to plan for --readings; it cannot be combined with --pairs or used for lengths".into(),
            ));
        }
        if !(4..=15).contains(&n) {
            return Err(CliError::Usage(format!(
                "--pair-count must be between 4 (the pairs (1,2)..(1,5) it starts from) and 15 (every pair of six legs), got {n}"
            )));
        }
        opts.pair_count = n;
    }
    if let Some(pairs) = &args.pairs {
        opts.pairs = Some(
            pairs
                .iter()
                .map(|s| parse_pair(s))
                .collect::<Result<_, _>>()?,
        );
    }
    let nominal = nominal_spec.load()?;
    let p = plan(&nominal, &opts).map_err(|e| CliError::Plan {
        // blame what the user must change: the option for a refused pair list or pose count,
        // the nominal (its geometry or stroke) otherwise
        path: match &e {
            calib_solver::PlanError::Pairs(_) => "--pairs".to_string(),
            calib_solver::PlanError::TooFewPoses { .. } => "--poses".to_string(),
            calib_solver::PlanError::Noise { .. } => "--noise".to_string(),
            calib_solver::PlanError::NominalError { .. } => "--nominal-error".to_string(),
            calib_solver::PlanError::PairCannotTurn {
                max_angle_deg: Some(_),
                ..
            } => "--max-angle".to_string(),
            _ => args.nominal.clone(),
        },
        source: Box::new(e),
    })?;
    // the report first, the protocol file last: nothing is written if the report cannot be
    if args.json {
        out.write_all(json::to_text(&PlanReport::new(&p, args.noise)).as_bytes())
            .map_err(CliError::Stdout)?;
    } else {
        write_report(&args.nominal, &p, args.noise, out).map_err(CliError::Stdout)?;
    }
    out.flush().map_err(CliError::Stdout)?;
    if let Some(o) = &args.output {
        let proto = p.protocol(
            Noise::Uniform {
                amplitude: args.noise,
            },
            1,
        );
        let header = [
            format!(
                "experiment plan by gough-calib {} for {}",
                env!("CARGO_PKG_VERSION"),
                args.nominal
            ),
            format!(
                "predicted RMS σ: base {:.3e} mm, platform {:.3e} mm at {} mm uniform noise",
                p.predicted.rms_base(),
                p.predicted.rms_platform(),
                args.noise
            ),
            format!(
                "checked to run on {} robots within {} mm of the nominal",
                p.checked_robots, args.nominal_error
            ),
        ];
        let refs: Vec<&str> = header.iter().map(String::as_str).collect();
        output::write_atomic(o, write_protocol(&proto, &refs).as_bytes())?;
        if !args.json {
            writeln!(
                out,
                "wrote {} (a protocol for `gough-calib simulate`)",
                o.display()
            )
            .map_err(CliError::Stdout)?;
        }
    }
    Ok(())
}
