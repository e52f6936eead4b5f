//! `gough-calib plan`: experiment design before anyone touches the robot
//! ([`calib_solver::plan`]).

use std::io::{self, Write};
use std::path::PathBuf;

use calib_solver::report::PlanReport;
use calib_solver::{Plan, PlanError, PlanOptions, plan};
use platform_model::{ClampedPair, Leg, Noise, Num, Quantity, write_protocol};

use super::{Command, OutputFile};
use crate::args::PlanArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;
use crate::render;

/// A checked `plan` invocation.
#[derive(Debug)]
pub(crate) struct Config {
    nominal: RobotSpec,
    options: PlanOptions,
    json: bool,
    /// Where to write the plan as a protocol file.
    output: Option<PathBuf>,
}

impl Command for Config {
    type Args = PlanArgs;
    type Report = Plan;

    fn from_args(args: &PlanArgs) -> Result<Self, CliError> {
        let nominal = RobotSpec::new(&args.nominal);
        if let Some(o) = &args.output {
            output::ensure_not_input(o, &input::input_files(&[&nominal], &[]))?;
        }
        if !(args.noise.is_finite() && args.noise > 0.0) {
            return Err(CliError::Usage(format!(
                "--noise must be a positive number of mm, got {}",
                Num(args.noise)
            )));
        }
        let stroke = stroke(args.stroke.as_deref())?;
        if !(args.nominal_error.is_finite() && args.nominal_error >= 0.0) {
            return Err(CliError::Usage(format!(
                "--nominal-error must be a number of mm >= 0, got {}",
                Num(args.nominal_error)
            )));
        }
        let mut options = PlanOptions {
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
        if let Some(n) = pair_count(args)? {
            options.pair_count = n;
        }
        if let Some(pairs) = &args.pairs {
            options.pairs = Some(
                pairs
                    .iter()
                    .map(|s| parse_pair(s))
                    .collect::<Result<_, _>>()?,
            );
        }
        Ok(Config {
            nominal,
            options,
            json: args.json,
            output: args.output.clone(),
        })
    }

    fn compute(&self) -> Result<Plan, CliError> {
        let nominal = self.nominal.load()?;
        plan(&nominal, &self.options).map_err(|e| CliError::Plan {
            path: blame(&e, &self.nominal),
            source: Box::new(e),
        })
    }

    fn print(&self, p: &Plan, out: &mut dyn Write) -> io::Result<()> {
        let noise = self.options.noise_amplitude;
        if self.json {
            return render::json(out, &PlanReport::new(p, noise));
        }
        writeln!(
            out,
            "experiment plan for {} at {noise} mm uniform length noise (σ = {:.3e} mm)",
            self.nominal, p.sigma
        )?;
        write_pairs(p, out)?;
        write_prediction(p, out)
    }

    fn files(&self, p: &Plan) -> Result<Vec<OutputFile>, CliError> {
        let Some(path) = &self.output else {
            return Ok(Vec::new());
        };
        let noise = self.options.noise_amplitude;
        let proto = p.protocol(Noise::Uniform { amplitude: noise }, 1);
        let header = [
            format!(
                "experiment plan by gough-calib {} for {}",
                env!("CARGO_PKG_VERSION"),
                self.nominal
            ),
            format!(
                "predicted RMS σ: base {:.3e} mm, platform {:.3e} mm at {} mm uniform noise",
                p.predicted.rms_base(),
                p.predicted.rms_platform(),
                noise
            ),
            format!(
                "checked to run on {} robots within {} mm of the nominal",
                p.checked_robots, self.options.nominal_error_mm
            ),
        ];
        let refs: Vec<&str> = header.iter().map(String::as_str).collect();
        Ok(vec![OutputFile {
            path: path.clone(),
            contents: write_protocol(&proto, &refs).into_bytes(),
            note: (!self.json).then(|| {
                format!(
                    "wrote {} (a protocol for `gough-calib simulate`)",
                    path.display()
                )
            }),
        }])
    }
}

/// `--stroke MIN,MAX`, with 0 <= MIN < MAX.
fn stroke(v: Option<&[f64]>) -> Result<Option<[f64; 2]>, CliError> {
    match v {
        None => Ok(None),
        Some(&[lo, hi]) if lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi => {
            Ok(Some([lo, hi]))
        }
        Some(v) => Err(CliError::Usage(format!(
            "--stroke needs MIN,MAX with 0 <= MIN < MAX, got {v:?}"
        ))),
    }
}

/// `--pair-count`: only with `--readings` and without `--pairs` (anywhere else it would be
/// silently ignored), 4 to 15.
fn pair_count(args: &PlanArgs) -> Result<Option<usize>, CliError> {
    let Some(n) = args.pair_count else {
        return Ok(None);
    };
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
    Ok(Some(n))
}

/// What the user must change for a planning error: the option for a refused pair list, pose
/// count, noise, nominal error or angle cap; the nominal (its geometry or stroke) otherwise.
fn blame(e: &PlanError, nominal: &RobotSpec) -> String {
    match e {
        PlanError::Pairs(_) => "--pairs".to_string(),
        PlanError::TooFewPoses { .. } => "--poses".to_string(),
        PlanError::Noise { .. } => "--noise".to_string(),
        PlanError::NominalError { .. } => "--nominal-error".to_string(),
        PlanError::PairCannotTurn {
            max_angle_deg: Some(_),
            ..
        } => "--max-angle".to_string(),
        _ => nominal.to_string(),
    }
}

/// Parses `1-2` into a pair.
fn parse_pair(s: &str) -> Result<ClampedPair, CliError> {
    let bad = || CliError::Usage(format!("--pairs: `{s}` is not a pair like 1-2"));
    let (a, b) = s.trim().split_once('-').ok_or_else(bad)?;
    let a: i64 = a.trim().parse().map_err(|_| bad())?;
    let b: i64 = b.trim().parse().map_err(|_| bad())?;
    ClampedPair::new(a, b).map_err(|e| CliError::Usage(format!("--pairs: `{s}`: {e}")))
}

/// Per pair: the reachable interval, the recommended poses, the driven leg's lengths.
fn write_pairs(p: &Plan, out: &mut dyn Write) -> io::Result<()> {
    let limit = |l: Option<Leg>| l.map_or("none".to_string(), |l| format!("leg {l}"));
    for pp in &p.pairs {
        writeln!(
            out,
            "pair {}: reachable {:+.1}°..{:+.1}° (limited by {} / {})",
            pp.pair,
            pp.reachable.lo.to_degrees(),
            pp.reachable.hi.to_degrees(),
            limit(pp.reachable.lo_leg),
            limit(pp.reachable.hi_leg)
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
    Ok(())
}

/// The predicted accuracy, what the plan was checked on, and the warnings.
fn write_prediction(p: &Plan, out: &mut dyn Write) -> io::Result<()> {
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
