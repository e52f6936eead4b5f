//! `gough-calib compare`: how far apart two robots are, in shape (each in its own home frame).
//!
//! Leg lengths only determine the shape of the robot: where its base frame sits is a convention.
//! Comparing two robots point by point in their base frames mixes frame choices into the result;
//! in the home frame (origin b1, x towards b2, b3 in the xy-plane) only the shape remains.

use std::io::Write;

use serde_json::json;

use crate::args::CompareArgs;
use crate::error::CliError;
use crate::input::RobotSpec;

/// Runs `compare`.
pub fn run(args: &CompareArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let (spec_a, spec_b) = (RobotSpec::new(&args.robot), RobotSpec::new(&args.reference));
    let (a, b) = (spec_a.load()?, spec_b.load()?);
    let ha = a
        .in_home_frame()
        .map_err(|e| CliError::input(&args.robot, e))?;
    let hb = b
        .in_home_frame()
        .map_err(|e| CliError::input(&args.reference, e))?;
    let base: Vec<f64> = (0..6).map(|j| (ha.base[j] - hb.base[j]).norm()).collect();
    let platform: Vec<f64> = (0..6)
        .map(|j| (ha.platform[j] - hb.platform[j]).norm())
        .collect();
    let (la, lb) = (a.home_lengths(), b.home_lengths());
    let legs: Vec<f64> = (0..6).map(|j| la[j] - lb[j]).collect();
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    if args.json {
        let v = json!({
            "robot": args.robot, "reference": args.reference,
            "base_mm": base, "platform_mm": platform, "home_length_difference_mm": legs,
            "rms_base_a2_a6_mm": rms(&base[1..]), "rms_platform_b2_b6_mm": rms(&platform[1..]),
        });
        let text = serde_json::to_string_pretty(&v).map_err(|e| CliError::Usage(e.to_string()))?;
        return writeln!(out, "{text}").map_err(CliError::Stdout);
    }
    let w = |out: &mut dyn Write, s: String| writeln!(out, "{s}").map_err(CliError::Stdout);
    w(
        out,
        format!(
            "{} against {} (home frames: shape only), mm",
            args.robot, args.reference
        ),
    )?;
    w(
        out,
        format!(
            "  {:<5} {:>12} {:>12} {:>14}",
            "leg", "|Δa|", "|Δb|", "Δ home length"
        ),
    )?;
    for j in 0..6 {
        w(
            out,
            format!(
                "  {:<5} {:>12.6} {:>12.6} {:>14.6}",
                j + 1,
                base[j],
                platform[j],
                legs[j]
            ),
        )?;
    }
    w(
        out,
        format!(
            "  RMS a2..a6 {:.6} mm, b2..b6 {:.6} mm",
            rms(&base[1..]),
            rms(&platform[1..])
        ),
    )?;
    w(
        out,
        "  (a1 is not identified by pairs (1,k): its row compares whatever both files hold)".into(),
    )
}
