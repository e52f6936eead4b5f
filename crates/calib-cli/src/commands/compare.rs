//! `gough-calib compare`: how far apart two robots are, in shape, each in its own home frame
//! ([`platform_model::ShapeDifference`]).

use std::io::{self, Write};

use platform_model::{ShapeDifference, ShapeDifferenceReport, Side};

use super::Command;
use crate::args::CompareArgs;
use crate::error::CliError;
use crate::input::RobotSpec;
use crate::render;

/// A checked `compare` invocation.
#[derive(Debug)]
pub(crate) struct Config {
    robot: RobotSpec,
    reference: RobotSpec,
    json: bool,
}

impl Command for Config {
    type Args = CompareArgs;
    type Report = ShapeDifference;

    fn from_args(args: &CompareArgs) -> Result<Self, CliError> {
        Ok(Config {
            robot: RobotSpec::new(&args.robot),
            reference: RobotSpec::new(&args.reference),
            json: args.json,
        })
    }

    fn compute(&self) -> Result<ShapeDifference, CliError> {
        let (a, b) = (self.robot.load()?, self.reference.load()?);
        ShapeDifference::between(&a, &b).map_err(|(side, e)| match side {
            Side::Robot => CliError::input(self.robot.to_string(), e),
            Side::Reference => CliError::input(self.reference.to_string(), e),
        })
    }

    fn print(&self, d: &ShapeDifference, out: &mut dyn Write) -> io::Result<()> {
        let (robot, reference) = (self.robot.to_string(), self.reference.to_string());
        if self.json {
            return render::json(out, &ShapeDifferenceReport::new(d, &robot, &reference));
        }
        writeln!(
            out,
            "{robot} against {reference} (home frames: shape only), mm"
        )?;
        write_legs(d, out)?;
        write_rms(d, out)
    }
}

/// One row per leg: |Δa|, |Δb|, Δρ, Δ home length.
fn write_legs(d: &ShapeDifference, out: &mut dyn Write) -> io::Result<()> {
    writeln!(
        out,
        "  {:<5} {:>12} {:>12} {:>12} {:>14}",
        "leg", "|Δa|", "|Δb|", "Δρ", "Δ home length"
    )?;
    for j in 0..6 {
        let o = d
            .offsets
            .map_or_else(|| "–".to_string(), |o| format!("{:.6}", o[j]));
        writeln!(
            out,
            "  {:<5} {:>12.6} {:>12.6} {:>12} {:>14.6}",
            j + 1,
            d.base[j],
            d.platform[j],
            o,
            d.home_length[j]
        )?;
    }
    Ok(())
}

/// The RMS figures, and what pairs (1,k) do not identify.
fn write_rms(d: &ShapeDifference, out: &mut dyn Write) -> io::Result<()> {
    let o = d
        .rms_offsets()
        .map_or_else(String::new, |o| format!(", offsets {o:.6} mm"));
    writeln!(
        out,
        "  RMS a1..a6 {:.6} mm, a2..a6 {:.6} mm, b2..b6 {:.6} mm{o}",
        d.rms_base(),
        d.rms_base_a2_a6(),
        d.rms_platform_b2_b6()
    )?;
    writeln!(
        out,
        "  (pairs (1,k) alone do not identify a1, nor lengths the offsets: a calibrated file lists in `not_identified` what it kept from the nominal)"
    )
}
