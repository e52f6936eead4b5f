//! `gough-calib plan`: experiment design before anyone touches the robot.

use std::io::Write;

use calib_solver::{Plan, PlanOptions, plan};
use platform_model::{ClampedPair, Noise, write_protocol};
use serde_json::{Value, json};

use crate::args::PlanArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;

/// Parses `1-2` into a pair.
pub fn parse_pair(s: &str) -> Result<ClampedPair, CliError> {
    let bad = || CliError::Usage(format!("--pairs: `{s}` is not a pair like 1-2"));
    let (a, b) = s.trim().split_once('-').ok_or_else(bad)?;
    let a: i64 = a.trim().parse().map_err(|_| bad())?;
    let b: i64 = b.trim().parse().map_err(|_| bad())?;
    ClampedPair::new(a, b).map_err(|e| CliError::Usage(format!("--pairs: `{s}`: {e}")))
}

/// The JSON of `plan --json`.
pub fn to_json(p: &Plan, noise: f64) -> Value {
    let v3 = |v: &nalgebra::Vector3<f64>| json!([v.x, v.y, v.z]);
    json!({
        "noise_amplitude_mm": noise,
        "sigma_mm": p.sigma,
        "pairs": p.pairs.iter().enumerate().map(|(i, pp)| json!({
            "clamped": pp.pair.legs(),
            "reachable_deg": [pp.reachable.lo.to_degrees(), pp.reachable.hi.to_degrees()],
            "limited_by_legs": [pp.reachable.lo_leg.map(|l| l + 1), pp.reachable.hi_leg.map(|l| l + 1)],
            "angles_deg": pp.angles.iter().map(|a| a.to_degrees()).collect::<Vec<_>>(),
            "driven": pp.driven + 1,
            "lengths_mm": pp.lengths,
            "monotonic": pp.monotonic,
            "predicted_angle_std_deg": p.predicted.angles.get(i).map(|a| a.iter().map(|x| x.to_degrees()).collect::<Vec<_>>()),
        })).collect::<Vec<_>>(),
        "predicted_std_mm": {
            "base": p.predicted.base.iter().map(|b| b.as_ref().map_or(Value::Null, v3)).collect::<Vec<_>>(),
            "platform": p.predicted.platform.iter().map(v3).collect::<Vec<_>>(),
            "rms_base": p.predicted.rms_base(),
            "rms_platform": p.predicted.rms_platform(),
        },
        "warnings": p.warnings,
    })
}

fn write_report(nominal: &str, p: &Plan, noise: f64, out: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        out,
        "experiment plan for {nominal} at {noise} mm uniform length noise (σ = {:.3e} mm)",
        p.sigma
    )?;
    for pp in &p.pairs {
        let [a, b] = pp.pair.legs();
        let lim = |l: Option<usize>| l.map_or("none".to_string(), |l| format!("leg {}", l + 1));
        writeln!(
            out,
            "pair ({a},{b}): reachable {:+.1}°..{:+.1}° (limited by {} / {})",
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
            pp.driven + 1,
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
        "predicted accuracy (Cramér–Rao at the nominal): RMS σ of base points {:.3e} mm, platform points {:.3e} mm",
        p.predicted.rms_base(),
        p.predicted.rms_platform()
    )?;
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
            args.noise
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
    let mut opts = PlanOptions {
        noise_amplitude: args.noise,
        stroke,
        max_angle_deg: args.max_angle,
        poses_per_pair: args.poses,
        ..Default::default()
    };
    if let Some(pairs) = &args.pairs {
        opts.pairs = pairs
            .iter()
            .map(|s| parse_pair(s))
            .collect::<Result<_, _>>()?;
    }
    let nominal = nominal_spec.load()?;
    let p = plan(&nominal, &opts).map_err(|e| CliError::Solve {
        path: args.nominal.clone(),
        source: e,
    })?;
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
        ];
        let refs: Vec<&str> = header.iter().map(String::as_str).collect();
        output::write_atomic(o, write_protocol(&proto, &refs).as_bytes())?;
    }
    if args.json {
        let text = serde_json::to_string_pretty(&to_json(&p, args.noise))
            .map_err(|e| CliError::Usage(e.to_string()))?;
        writeln!(out, "{text}").map_err(CliError::Stdout)
    } else {
        write_report(&args.nominal, &p, args.noise, out).map_err(CliError::Stdout)?;
        if let Some(o) = &args.output {
            writeln!(
                out,
                "wrote {} (a protocol for `gough-calib simulate`)",
                o.display()
            )
            .map_err(CliError::Stdout)?;
        }
        Ok(())
    }
}
