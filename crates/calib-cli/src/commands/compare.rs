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
    // offsets when both robots carry them: ρ_A − ρ_B per leg
    let offsets: Option<Vec<f64>> = a
        .offsets()
        .zip(b.offsets())
        .map(|(x, y)| (0..6).map(|j| x[j] - y[j]).collect());
    if args.json {
        let v = json!({
            "robot": args.robot, "reference": args.reference,
            "base_mm": base, "platform_mm": platform, "home_length_difference_mm": legs,
            "offset_difference_mm": offsets,
            "rms_base_mm": rms(&base),
            "rms_base_a2_a6_mm": rms(&base[1..]), "rms_platform_b2_b6_mm": rms(&platform[1..]),
            "rms_offsets_mm": offsets.as_deref().map(rms),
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
            "  {:<5} {:>12} {:>12} {:>12} {:>14}",
            "leg", "|Δa|", "|Δb|", "Δρ", "Δ home length"
        ),
    )?;
    for j in 0..6 {
        let o = offsets
            .as_ref()
            .map_or_else(|| "–".to_string(), |o| format!("{:.6}", o[j]));
        w(
            out,
            format!(
                "  {:<5} {:>12.6} {:>12.6} {:>12} {:>14.6}",
                j + 1,
                base[j],
                platform[j],
                o,
                legs[j]
            ),
        )?;
    }
    let o = offsets
        .as_deref()
        .map_or_else(String::new, |o| format!(", offsets {:.6} mm", rms(o)));
    w(
        out,
        format!(
            "  RMS a1..a6 {:.6} mm, a2..a6 {:.6} mm, b2..b6 {:.6} mm{o}",
            rms(&base),
            rms(&base[1..]),
            rms(&platform[1..])
        ),
    )?;
    w(
        out,
        "  (pairs (1,k) alone do not identify a1, nor lengths the offsets: a calibrated file lists in `not_identified` what it kept from the nominal)".into(),
    )
}
