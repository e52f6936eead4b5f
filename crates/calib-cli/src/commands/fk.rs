//! `gough-calib fk`: the platform pose for six leg lengths (or sensor readings), the one near home
//! or every assembly mode (`--all`).

use std::io::Write;

use forward_kinematics::{
    Assembly, FkError, Route, SolveOptions, SolveTermination, TrackOptions, solve_all, track,
};
use num_complex::Complex64;
use platform_model::{Geometry, Pose};
use serde_json::{Value, json};

use crate::args::FkArgs;
use crate::error::CliError;
use crate::input::RobotSpec;

/// The six leg lengths of the request: `--lengths`, or `--readings` turned into lengths with the
/// robot's offsets.
pub fn lengths_of(args: &FkArgs, robot: &Geometry) -> Result<[f64; 6], CliError> {
    let six = |v: &[f64], flag: &str| -> Result<[f64; 6], CliError> {
        <[f64; 6]>::try_from(v).map_err(|_| {
            CliError::Usage(format!(
                "{flag} needs six comma-separated values, got {}",
                v.len()
            ))
        })
    };
    let (lengths, flag) = match (&args.lengths, &args.readings) {
        (Some(l), None) => (six(l, "--lengths")?, "--lengths"),
        (None, Some(r)) => {
            let r = six(r, "--readings")?;
            let l = robot.lengths_from_readings(&r).ok_or_else(|| CliError::Inconsistent {
                path: args.robot.clone(),
                problem: "--readings needs leg-sensor offsets (key `offsets`) and this robot has none; give --lengths".into(),
            })?;
            (l, "--readings")
        }
        _ => {
            return Err(CliError::Usage(
                "give either --lengths or --readings".into(),
            ));
        }
    };
    // the same limits as a measurement file's: positive, finite, and below 1e5 mm (a larger
    // value is a unit mistake)
    for (j, l) in lengths.iter().enumerate() {
        if !(l.is_finite() && *l > 0.0 && *l <= platform_model::MAX_LENGTH_MM) {
            return Err(CliError::Usage(format!(
                "{flag}: leg {} would be {} mm long: lengths must be positive and at most {} mm",
                j + 1,
                platform_model::Num(*l),
                platform_model::Num(platform_model::MAX_LENGTH_MM)
            )));
        }
    }
    Ok(lengths)
}

/// Legs outside the robot's stroke (`[limits]`), as one warning for stderr.
fn stroke_warning(robot: &Geometry, lengths: &[f64; 6]) -> Option<String> {
    let [lo, hi] = robot.stroke()?;
    let outside: Vec<String> = lengths
        .iter()
        .enumerate()
        .filter(|(_, l)| **l < lo || **l > hi)
        .map(|(j, l)| format!("leg {} {} mm", j + 1, platform_model::Num(*l)))
        .collect();
    (!outside.is_empty()).then(|| {
        format!(
            "{} outside the stroke {}..{} mm of the robot: it cannot reach such a pose",
            outside.join(", "),
            platform_model::Num(lo),
            platform_model::Num(hi)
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

/// The pose near home: tracking Newton from home, or the real mode nearest home.
pub fn pose_near_home(
    robot: &Geometry,
    lengths: &[f64; 6],
    name: &str,
) -> Result<(Pose, String), CliError> {
    match track(robot, lengths, robot.home(), &TrackOptions::default()) {
        Ok(t) => Ok((
            t.pose,
            format!("tracking Newton from home, {} iterations", t.iterations),
        )),
        Err(e @ FkError::InvalidLength { .. }) => Err(fk_error(name, e)),
        Err(_) => {
            let all = solve_all(robot, lengths, &SolveOptions::default())
                .map_err(|e| fk_error(name, e))?;
            let size = robot
                .platform()
                .iter()
                .map(|b| b.norm())
                .fold(0.0, f64::max);
            let pose =
                all.nearest_real(robot.home(), size)
                    .ok_or_else(|| CliError::NoSolution {
                        reason: format!(
                            "no real assembly mode for these lengths ({} complex ones)",
                            all.solutions.len()
                        ),
                    })?;
            Ok((
                pose,
                "the real assembly mode nearest home (all modes solved)".into(),
            ))
        }
    }
}

fn c(x: Complex64) -> Value {
    json!({"re": x.re, "im": x.im})
}

/// The JSON of `formats.md` ("Extension: forward kinematics").
pub fn solutions_json(all: &Assembly) -> Value {
    let list: Vec<Value> = all
        .solutions
        .iter()
        .map(|s| {
            if s.real {
                json!({
                    "real": true, "multiplicity": s.multiplicity,
                    "position": s.position.map(|x| x.re),
                    "rotation": s.rotation.map(|r| r.map(|x| x.re)),
                    "residual_mm": s.residual_mm,
                })
            } else {
                json!({
                    "real": false, "multiplicity": s.multiplicity,
                    "position": s.position.map(c).to_vec(),
                    "rotation": s.rotation.map(|r| r.map(c).to_vec()).to_vec(),
                    "residual_mm": s.residual_mm,
                })
            }
        })
        .collect();
    json!({ "solutions": list, "method": method_name(all.route) })
}

/// How `solve_all` found the modes, as formats.md names it.
fn method_name(route: Route) -> &'static str {
    match route {
        Route::Elimination => "elimination",
        _ => "homotopy",
    }
}

fn pose_json(pose: &Pose, residual: f64) -> Value {
    json!({"solutions": [{
        "real": true, "multiplicity": 1,
        "position": [pose.position.x, pose.position.y, pose.position.z],
        "rotation": (0..3).map(|i| (0..3).map(|j| pose.rotation[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "residual_mm": residual,
    }]})
}

fn residual(robot: &Geometry, pose: &Pose, lengths: &[f64; 6]) -> f64 {
    robot
        .leg_lengths(pose)
        .iter()
        .zip(lengths)
        .map(|(l, t)| (l - t).abs())
        .fold(0.0, f64::max)
}

/// Axis (unit) and angle (degrees) of a rotation, for the text report.
/// Axis and angle (degrees, in [0, 180]) of a rotation matrix ([`platform_model::axis_angle`]).
fn axis_angle(r: &nalgebra::Matrix3<f64>) -> (nalgebra::Vector3<f64>, f64) {
    let (axis, angle) = platform_model::axis_angle(r);
    (axis.into_inner(), angle.to_degrees())
}

/// Exit 1 (after the list is printed) when no assembly mode is real: the lengths are those of no
/// pose of this robot.
fn no_real_mode(all: &forward_kinematics::Assembly) -> Result<(), CliError> {
    if all.real().next().is_some() {
        return Ok(());
    }
    Err(CliError::NoSolution {
        reason: format!(
            "no real assembly mode for these lengths ({} complex ones, listed above)",
            all.solutions.len()
        ),
    })
}

/// Runs `fk`.
pub fn run(args: &FkArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let robot = RobotSpec::new(&args.robot).load()?;
    let lengths = lengths_of(args, &robot)?;
    if let Some(warning) = stroke_warning(&robot, &lengths) {
        eprintln!("gough-calib: warning: {warning}");
    }
    let w = |out: &mut dyn Write, s: String| writeln!(out, "{s}").map_err(CliError::Stdout);
    if !args.all {
        let (pose, how) = pose_near_home(&robot, &lengths, &args.robot)?;
        let res = residual(&robot, &pose, &lengths);
        if args.json {
            let text = serde_json::to_string_pretty(&pose_json(&pose, res))
                .map_err(|e| CliError::Usage(e.to_string()))?;
            return w(out, text);
        }
        let (axis, angle) = axis_angle(&pose.rotation);
        w(
            out,
            format!("Platform pose in the base frame of {} ({how}):", args.robot),
        )?;
        w(
            out,
            format!(
                "  position (mm)   {:>12.6} {:>12.6} {:>12.6}",
                pose.position.x, pose.position.y, pose.position.z
            ),
        )?;
        for i in 0..3 {
            let label = if i == 0 { "rotation (rows)" } else { "" };
            w(
                out,
                format!(
                    "  {label:<15} {:>12.9} {:>12.9} {:>12.9}",
                    pose.rotation[(i, 0)],
                    pose.rotation[(i, 1)],
                    pose.rotation[(i, 2)]
                ),
            )?;
        }
        w(
            out,
            format!(
                "  = {angle:.6}° about ({:.6}, {:.6}, {:.6})",
                axis.x, axis.y, axis.z
            ),
        )?;
        return w(out, format!("  largest leg-length error {res:.3e} mm"));
    }
    let all = solve_all(&robot, &lengths, &SolveOptions::default())
        .map_err(|e| fk_error(&args.robot, e))?;
    if args.json {
        let text = serde_json::to_string_pretty(&solutions_json(&all))
            .map_err(|e| CliError::Usage(e.to_string()))?;
        w(out, text)?;
        return no_real_mode(&all);
    }
    let real: Vec<_> = all.real().collect();
    w(
        out,
        format!(
            "Every assembly mode of {} for lengths {:?} mm:",
            args.robot, lengths
        ),
    )?;
    w(
        out,
        format!(
            "  {} real, {} complex; {}",
            real.len(),
            all.solutions.len() - real.len(),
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
                SolveTermination::Incomplete { found, lost } =>
                    format!("INCOMPLETE: {found} certified, {lost} homotopy paths lost"),
                _ => "unknown termination".into(),
            }
        ),
    )?;
    w(
        out,
        format!(
            "  {:>3} {:>12} {:>12} {:>12} {:>11}  {:<26} {:>10} {:>4}",
            "#", "x (mm)", "y (mm)", "z (mm)", "angle (°)", "axis", "residual", "mult"
        ),
    )?;
    for (k, s) in real.iter().enumerate() {
        let p = s.real_part();
        let (axis, angle) = axis_angle(&p.rotation);
        w(
            out,
            format!(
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
            ),
        )?;
    }
    if real.len() < all.solutions.len() {
        w(out, "  (complex modes: --json lists them)".into())?;
    }
    no_real_mode(&all)
}
