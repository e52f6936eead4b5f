//! `gough-calib fk`: the platform pose for six leg lengths (or sensor readings): the one near
//! home ([`forward_kinematics::accuracy::reach`]) or every assembly mode (`--all`,
//! [`forward_kinematics::solve_all`]).

use std::io::{self, Write};

use forward_kinematics::accuracy::{ReachError, Reached, ReachedBy, reach};
use forward_kinematics::report::{PosesReport, method_name};
use forward_kinematics::{
    Assembly, FkError, SolveOptions, SolveTermination, TrackOptions, solve_all,
};
use platform_model::{Geometry, Num};

use super::Command;
use crate::args::FkArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::render;

/// What the six values of the request are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Values {
    /// `--lengths`.
    Lengths,
    /// `--readings`: lengths = offsets + readings.
    Readings,
}

impl Values {
    fn flag(self) -> &'static str {
        match self {
            Values::Lengths => "--lengths",
            Values::Readings => "--readings",
        }
    }
}

/// A checked `fk` invocation.
#[derive(Debug)]
pub(crate) struct Config {
    robot: RobotSpec,
    values: [f64; 6],
    kind: Values,
    all: bool,
    json: bool,
}

/// The pose near home, or every assembly mode; with the lengths asked for.
#[derive(Debug)]
pub(crate) enum Report {
    /// The pose near home.
    Near(Reached),
    /// Every assembly mode.
    All {
        /// The lengths.
        lengths: [f64; 6],
        /// The modes.
        assembly: Assembly,
    },
}

impl Command for Config {
    type Args = FkArgs;
    type Report = Report;

    fn from_args(args: &FkArgs) -> Result<Self, CliError> {
        let six = |v: &[f64], kind: Values| -> Result<[f64; 6], CliError> {
            <[f64; 6]>::try_from(v).map_err(|_| {
                CliError::Usage(format!(
                    "{} needs six comma-separated values, got {}",
                    kind.flag(),
                    v.len()
                ))
            })
        };
        let (values, kind) = match (&args.lengths, &args.readings) {
            (Some(l), None) => (six(l, Values::Lengths)?, Values::Lengths),
            (None, Some(r)) => (six(r, Values::Readings)?, Values::Readings),
            _ => {
                return Err(CliError::Usage(
                    "give either --lengths or --readings".into(),
                ));
            }
        };
        Ok(Config {
            robot: RobotSpec::new(&args.robot),
            values,
            kind,
            all: args.all,
            json: args.json,
        })
    }

    fn compute(&self) -> Result<Report, CliError> {
        let robot = self.robot.load()?;
        let lengths = self.lengths(&robot)?;
        if let Some(warning) = stroke_warning(&robot, &lengths) {
            input::warn_about(&warning);
        }
        let name = self.robot.to_string();
        if self.all {
            let assembly = solve_all(&robot, &lengths, &SolveOptions::default())
                .map_err(|e| fk_error(&name, e))?;
            return Ok(Report::All { lengths, assembly });
        }
        // the real mode nearest home weighs rotations by the platform's size
        let size = robot
            .platform()
            .iter()
            .map(|b| b.norm())
            .fold(0.0, f64::max);
        let track = TrackOptions::default();
        reach(
            &robot,
            &lengths,
            robot.home(),
            size,
            &track,
            &SolveOptions::default(),
        )
        .map(Report::Near)
        .map_err(|e| match e {
            ReachError::Fk(e) => fk_error(&name, e),
            other => CliError::no_solution(&other),
        })
    }

    fn print(&self, r: &Report, out: &mut dyn Write) -> io::Result<()> {
        match (r, self.json) {
            (Report::Near(near), true) => {
                render::json(out, &PosesReport::near(&near.pose, near.residual_mm))
            }
            (Report::Near(near), false) => write_pose(&self.robot, near, out),
            (Report::All { assembly, .. }, true) => render::json(out, &PosesReport::all(assembly)),
            (Report::All { lengths, assembly }, false) => {
                write_modes(&self.robot, lengths, assembly, out)
            }
        }
    }

    /// Exit 1 (after the list is printed) when no assembly mode is real: the lengths are those
    /// of no pose of this robot.
    fn verdict(&self, r: &Report) -> Result<(), CliError> {
        match r {
            Report::All { assembly, .. } if assembly.real().next().is_none() => {
                Err(CliError::NoSolution {
                    reason: format!(
                        "no real assembly mode for these lengths ({} complex ones, listed above)",
                        assembly.solutions.len()
                    ),
                })
            }
            _ => Ok(()),
        }
    }
}

impl Config {
    /// The six leg lengths of the request: `--lengths`, or `--readings` turned into lengths with
    /// the robot's offsets; each positive and at most [`platform_model::MAX_LENGTH_MM`], the
    /// limits of a measurement file (a larger value is a unit mistake).
    fn lengths(&self, robot: &Geometry) -> Result<[f64; 6], CliError> {
        let lengths = match self.kind {
            Values::Lengths => self.values,
            Values::Readings => robot.lengths_from_readings(&self.values).ok_or_else(|| {
                CliError::Inconsistent {
                    path: self.robot.to_string(),
                    problem: "--readings needs leg-sensor offsets (key `offsets`) and this robot has none; give --lengths".into(),
                }
            })?,
        };
        for (j, l) in lengths.iter().enumerate() {
            if !(l.is_finite() && *l > 0.0 && *l <= platform_model::MAX_LENGTH_MM) {
                return Err(CliError::Usage(format!(
                    "{}: leg {} would be {} mm long: lengths must be positive and at most {} mm",
                    self.kind.flag(),
                    j + 1,
                    Num(*l),
                    Num(platform_model::MAX_LENGTH_MM)
                )));
            }
        }
        Ok(lengths)
    }
}

/// Legs outside the robot's stroke (`[limits]`), as one warning for stderr.
fn stroke_warning(robot: &Geometry, lengths: &[f64; 6]) -> Option<String> {
    let [lo, hi] = robot.stroke()?;
    let outside: Vec<String> = lengths
        .iter()
        .enumerate()
        .filter(|(_, l)| **l < lo || **l > hi)
        .map(|(j, l)| format!("leg {} {} mm", j + 1, Num(*l)))
        .collect();
    (!outside.is_empty()).then(|| {
        format!(
            "{} outside the stroke {}..{} mm of the robot: it cannot reach such a pose",
            outside.join(", "),
            Num(lo),
            Num(hi)
        )
    })
}

fn fk_error(robot: &str, e: FkError) -> CliError {
    match e {
        FkError::InvalidLength { .. } | FkError::DegeneratePlatform { .. } => {
            CliError::Inconsistent {
                path: robot.to_string(),
                problem: e.to_string(),
            }
        }
        _ => CliError::NoSolution {
            reason: e.to_string(),
        },
    }
}

/// Axis (unit) and angle (degrees, in [0, 180]) of a rotation, for the text report.
fn axis_angle(r: &nalgebra::Matrix3<f64>) -> (nalgebra::Vector3<f64>, f64) {
    let (axis, angle) = platform_model::axis_angle(r);
    (axis.into_inner(), angle.to_degrees())
}

/// The pose near home: how it was found, position, rotation rows and axis–angle, residual.
fn write_pose(robot: &RobotSpec, near: &Reached, out: &mut dyn Write) -> io::Result<()> {
    let how = match near.by {
        ReachedBy::Tracking { iterations } => {
            format!("tracking Newton from home, {iterations} iterations")
        }
        ReachedBy::NearestMode => "the real assembly mode nearest home (all modes solved)".into(),
    };
    let pose = &near.pose;
    writeln!(out, "Platform pose in the base frame of {robot} ({how}):")?;
    writeln!(
        out,
        "  position (mm)   {:>12.6} {:>12.6} {:>12.6}",
        pose.position.x, pose.position.y, pose.position.z
    )?;
    for i in 0..3 {
        let label = if i == 0 { "rotation (rows)" } else { "" };
        writeln!(
            out,
            "  {label:<15} {:>12.9} {:>12.9} {:>12.9}",
            pose.rotation[(i, 0)],
            pose.rotation[(i, 1)],
            pose.rotation[(i, 2)]
        )?;
    }
    let (axis, angle) = axis_angle(&pose.rotation);
    writeln!(
        out,
        "  = {angle:.6}° about ({:.6}, {:.6}, {:.6})",
        axis.x, axis.y, axis.z
    )?;
    writeln!(
        out,
        "  largest leg-length error {:.3e} mm",
        near.residual_mm
    )
}

/// How the count of modes ended, in words.
fn termination_text(all: &Assembly) -> String {
    match all.termination {
        SolveTermination::Complete => format!(
            "all {} certified (40 distinct roots, each checked by its residual), by {}",
            all.count_with_multiplicity(),
            method_name(all.route)
        ),
        SolveTermination::AtInfinity {
            finite,
            at_infinity,
        } => format!(
            "{finite} finite modes, all listed; {at_infinity} of the 40 go to infinity for this special platform"
        ),
        SolveTermination::Incomplete { found, lost } => {
            format!("INCOMPLETE: {found} certified, {lost} homotopy paths lost")
        }
        _ => "unknown termination".into(),
    }
}

/// Every assembly mode: the count, then one row per real mode.
fn write_modes(
    robot: &RobotSpec,
    lengths: &[f64; 6],
    all: &Assembly,
    out: &mut dyn Write,
) -> io::Result<()> {
    let real: Vec<_> = all.real().collect();
    writeln!(
        out,
        "Every assembly mode of {robot} for lengths {lengths:?} mm:"
    )?;
    writeln!(
        out,
        "  {} real, {} complex; {}",
        real.len(),
        all.solutions.len() - real.len(),
        termination_text(all)
    )?;
    writeln!(
        out,
        "  {:>3} {:>12} {:>12} {:>12} {:>11}  {:<26} {:>10} {:>4}",
        "#", "x (mm)", "y (mm)", "z (mm)", "angle (°)", "axis", "residual", "mult"
    )?;
    for (k, s) in real.iter().enumerate() {
        let p = s.real_part();
        let (axis, angle) = axis_angle(&p.rotation);
        writeln!(
            out,
            "  {:>3} {:>12.4} {:>12.4} {:>12.4} {:>11.4}  ({:>7.4}, {:>7.4}, {:>7.4}) {:>10.1e} {:>4}{}",
            k + 1,
            p.position.x,
            p.position.y,
            p.position.z,
            angle,
            axis.x,
            axis.y,
            axis.z,
            s.residual_mm,
            s.multiplicity,
            if s.singular { "  singular" } else { "" }
        )?;
    }
    if real.len() < all.solutions.len() {
        writeln!(out, "  (complex modes: --json lists them)")?;
    }
    Ok(())
}
