//! The raw command line, as clap parses it. Nothing here is validated beyond types: each command
//! module turns its arguments into a checked configuration before doing anything. Every numeric
//! argument accepts a leading minus (`allow_negative_numbers`): `--noise -1` or `--show -1` is then
//! read as a value and refused with its reason, not taken for an unknown flag.
//!
//! To add a subcommand: a variant with its `XxxArgs` struct here, a module `commands/xxx.rs`
//! whose `Config` implements [`crate::commands::Command`] for it, and one arm in
//! [`crate::commands::dispatch`] (docs/architecture.md, "Adding a command"). Every command of
//! docs/formats.md is implemented.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

/// Self-calibration of Gough–Stewart hexapods from leg lengths (clamped-pair method).
///
/// Robot files can be given as `builtin:NAME` wherever a file is expected (see `robots`).
/// Exit status: 0 success, 1 valid input but no solution, 2 invalid usage or input.
#[derive(Debug, Parser)]
#[command(name = "gough-calib", version, propagate_version = true)]
pub(crate) struct Args {
    /// What to do.
    #[command(subcommand)]
    pub(crate) command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// List the built-in robots (usable as `builtin:NAME`).
    Robots(RobotsArgs),
    /// Simulate a measurement session: write the leg lengths a robot would record.
    Simulate(SimulateArgs),
    /// Calibrate: attachment points, their uncertainty and every alternative that fits.
    Calibrate(CalibrateArgs),
    /// List every algebraic root branch of stage 1, pair by pair.
    Roots(RootsArgs),
    /// Design the experiment: reachable angles, recommended poses, lengths to command, predicted accuracy.
    Plan(PlanArgs),
    /// Reproduce the paper's experiment on the built-in robot (no arguments needed).
    Demo(DemoArgs),
    /// Monte-Carlo accuracy study over noise levels: CSV of every trial and an SVG plot.
    Study(StudyArgs),
    /// Compare two robots point by point in their home frames (shape only).
    Compare(CompareArgs),
    /// Forward kinematics: the platform pose for six leg lengths (or readings); --all for every mode.
    Fk(FkArgs),
    /// Pose accuracy of models of a robot: command poses through each model, see where the truth goes.
    Accuracy(AccuracyArgs),
    /// Export a robot's geometry for a controller: LinuxCNC genhexkins HAL, or plain JSON.
    Export(ExportArgs),
}

/// Arguments of `gough-calib export`.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The robot: a robot file (e.g. written by `calibrate -o`) or `builtin:NAME`.
    #[arg(long, value_name = "ROBOT")]
    pub robot: String,
    /// `linuxcnc`: `setp` lines of genhexkins's pins, to `source` after `loadrt genhexkins`;
    /// `json`: a plain geometry document.
    #[arg(long, value_name = "FORMAT", value_parser = ["linuxcnc", "json"])]
    pub format: String,
    /// Write here (atomically, only on success) instead of to standard output.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Arguments of `gough-calib compare`.
#[derive(Debug, clap::Args)]
pub(crate) struct CompareArgs {
    /// The robot to compare: a robot file or `builtin:NAME`.
    #[arg(long, value_name = "ROBOT")]
    pub(crate) robot: String,
    /// The reference robot.
    #[arg(long, value_name = "ROBOT")]
    pub(crate) reference: String,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub(crate) json: bool,
}

/// Arguments of `gough-calib plan`.
#[derive(Debug, clap::Args)]
pub(crate) struct PlanArgs {
    /// The nominal (design) robot: a robot file or `builtin:NAME`.
    #[arg(long, value_name = "ROBOT")]
    pub(crate) nominal: String,
    /// Half-width of the uniform length noise (mm).
    #[arg(long, value_name = "MM", default_value_t = 0.001)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) noise: f64,
    /// Leg stroke `MIN,MAX` (mm); default: the nominal's `[limits]`.
    #[arg(long, value_name = "MIN,MAX", value_delimiter = ',')]
    #[arg(allow_negative_numbers = true)]
    pub(crate) stroke: Option<Vec<f64>>,
    /// Keep pose angles within ±this (degrees): the only limit without a stroke, a cap with one.
    #[arg(long, value_name = "DEG", default_value_t = 60.0)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) max_angle: f64,
    /// Clamped pairs as `1-2,1-3,...` (default 1-2,1-3,1-4,1-5 for lengths; chosen for
    /// readings).
    #[arg(long, value_name = "PAIRS", value_delimiter = ',')]
    pub(crate) pairs: Option<Vec<String>>,
    /// Plan for sensor readings with unknown offsets (the full model): the pairs are chosen too.
    #[arg(long)]
    pub(crate) readings: bool,
    /// With --readings and no --pairs: how many pairs to choose (default 6).
    #[arg(long, value_name = "N")]
    #[arg(allow_negative_numbers = true)]
    pub(crate) pair_count: Option<usize>,
    /// How far (mm) the real robot may be from the nominal: every commanded length must be
    /// reachable, and every leg stay within the stroke, on any robot that close.
    #[arg(long, value_name = "MM", default_value_t = 5.0)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) nominal_error: f64,
    /// Poses per pair (at least 4).
    #[arg(long, value_name = "N", default_value_t = 4)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) poses: usize,
    /// Print JSON instead of the report.
    #[arg(long)]
    pub(crate) json: bool,
    /// Write the plan as a protocol file for `simulate` (noise as given, seed 1).
    #[arg(short = 'o', long = "output", value_name = "PROTOCOL")]
    pub(crate) output: Option<PathBuf>,
}

/// Arguments of `gough-calib demo`.
#[derive(Debug, clap::Args)]
pub(crate) struct DemoArgs {
    /// Monte-Carlo trials for the noisy case.
    #[arg(long, value_name = "N", default_value_t = 200)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) trials: u64,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub(crate) json: bool,
}

/// Arguments of `gough-calib study`.
#[derive(Debug, clap::Args)]
pub(crate) struct StudyArgs {
    /// The true robot (default: the built-in measured robot).
    #[arg(
        long,
        value_name = "ROBOT",
        default_value = "builtin:nategh-agheli-2009-measured"
    )]
    pub(crate) truth: String,
    /// The nominal robot (default: the built-in nominal).
    #[arg(
        long,
        value_name = "ROBOT",
        default_value = "builtin:nategh-agheli-2009"
    )]
    pub(crate) nominal: String,
    /// A protocol file for the poses (its noise is replaced by each studied level); default: the
    /// paper's pairs (1,2)..(1,5) at −60, −25, 30, 65 degrees.
    #[arg(long, value_name = "PROTOCOL")]
    pub(crate) protocol: Option<PathBuf>,
    /// Uniform noise half-widths to study (mm), comma-separated.
    #[arg(
        long,
        value_name = "MM,...",
        value_delimiter = ',',
        default_value = "0.0001,0.0003,0.001,0.003,0.01"
    )]
    #[arg(allow_negative_numbers = true)]
    pub(crate) noise: Vec<f64>,
    /// Trials per noise level.
    #[arg(long, value_name = "N", default_value_t = 100)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) trials: u64,
    /// Seed of the first trial.
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) seed: u64,
    /// CSV of every trial.
    #[arg(long, value_name = "CSV", default_value = "study.csv")]
    pub(crate) csv: PathBuf,
    /// SVG plot of error against noise with the Cramér–Rao line.
    #[arg(long, value_name = "SVG", default_value = "study.svg")]
    pub(crate) svg: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    #[arg(allow_negative_numbers = true)]
    pub(crate) threads: Option<usize>,
    /// No progress bar even on a terminal.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// Arguments of `gough-calib calibrate`.
#[derive(Debug, clap::Args)]
pub(crate) struct CalibrateArgs {
    /// The nominal (design) robot: a robot file or `builtin:NAME`; stage 2 starts from it and it
    /// decides between exact-fit alternatives.
    #[arg(long, value_name = "ROBOT")]
    pub(crate) nominal: String,
    /// The measurement file.
    #[arg(long, value_name = "MEASUREMENTS")]
    pub(crate) measurements: PathBuf,
    /// Print JSON instead of the report.
    #[arg(long)]
    pub(crate) json: bool,
    /// Write the best candidate as a robot file (in the nominal's frames; only on success).
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub(crate) output: Option<PathBuf>,
    /// Known standard deviation of one length measurement (mm); default: estimated from the residual.
    #[arg(long, allow_negative_numbers = true, value_name = "MM")]
    pub(crate) sigma: Option<f64>,
    /// Known half-width of uniform length noise (mm): σ = a/√3.
    #[arg(long, allow_negative_numbers = true, value_name = "MM")]
    pub(crate) noise_amplitude: Option<f64>,
    /// Largest accepted drift of a clamped leg's recorded length from its home length (mm).
    #[arg(long, value_name = "MM", default_value_t = 0.01)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) clamp_tolerance: f64,
    /// How many alternative candidates the report lists.
    #[arg(long, value_name = "N", default_value_t = 5)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) show: usize,
    /// Refuse (exit 1) a calibration whose predicted RMS error of the points exceeds this (mm).
    #[arg(long, value_name = "MM", default_value_t = 25.0)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) max_std: f64,
    /// How far the nominal may be from the robot (mm, per coordinate): the margin of the stroke
    /// checks, the distance beyond which a fit is implausible (10·√3 times this, RMS), and the
    /// warning about exact-fit alternatives near the nominal.
    #[arg(long, value_name = "MM", default_value_t = 5.0)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) nominal_error: f64,
    /// Reject readings the outlier test flags, one at a time (largest normalised residual first,
    /// refitting each time, at most 10), and list them; without it a flagged reading refuses the
    /// calibration (exit 1).
    #[arg(long)]
    pub(crate) reject_outliers: bool,
}

/// Arguments of `gough-calib roots`.
#[derive(Debug, clap::Args)]
pub(crate) struct RootsArgs {
    /// The measurement file.
    #[arg(long, value_name = "MEASUREMENTS")]
    pub(crate) measurements: PathBuf,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub(crate) json: bool,
    /// Largest accepted drift of a clamped leg's recorded length from its home length (mm).
    #[arg(long, value_name = "MM", default_value_t = 0.01)]
    #[arg(allow_negative_numbers = true)]
    pub(crate) clamp_tolerance: f64,
    /// For readings: a nominal robot whose offsets serve pairs whose four-line problem is
    /// degenerate (legs that move alike).
    #[arg(long, value_name = "ROBOT")]
    pub(crate) nominal: Option<String>,
}

/// Arguments of `gough-calib robots`.
#[derive(Debug, clap::Args)]
pub(crate) struct RobotsArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub(crate) json: bool,
    /// Export the built-in robot NAME as a robot file (to standard output, or to `-o`).
    #[arg(long, value_name = "NAME", conflicts_with = "json")]
    pub(crate) export: Option<String>,
    /// With `--export`: write the robot file here (atomically; refused onto anything but a regular
    /// file or a new path).
    #[arg(short = 'o', long = "output", value_name = "FILE", requires = "export")]
    pub(crate) output: Option<PathBuf>,
}

/// Arguments of `gough-calib simulate`.
#[derive(Debug, clap::Args)]
pub(crate) struct SimulateArgs {
    /// The true robot: a robot file or `builtin:NAME`.
    #[arg(long, value_name = "ROBOT")]
    pub(crate) robot: String,
    /// The protocol file: noise, seed and the poses of each clamped pair (and the faults of its
    /// `[faults]` table, if any).
    #[arg(long, value_name = "PROTOCOL")]
    pub(crate) protocol: PathBuf,
    /// Faults to plant (a file with a `[faults]` table: re-homing, scale, backlash, drift,
    /// temperature steps, unmodelled joints; docs/formats.md), added to the protocol's.
    #[arg(long, value_name = "FILE")]
    pub(crate) faults: Option<PathBuf>,
    /// Where to write the measurement file (written only if the simulation succeeds).
    #[arg(short = 'o', long = "output", value_name = "MEASUREMENTS")]
    pub(crate) output: PathBuf,
}

/// Arguments of `gough-calib fk`.
#[derive(Debug, clap::Args)]
pub(crate) struct FkArgs {
    /// The robot: a robot file or `builtin:NAME`.
    #[arg(long, value_name = "ROBOT")]
    pub(crate) robot: String,
    /// The six leg lengths (mm), comma-separated.
    #[arg(
        long,
        value_name = "L1,..,L6",
        value_delimiter = ',',
        allow_hyphen_values = true,
        conflicts_with = "readings",
        required_unless_present = "readings"
    )]
    pub(crate) lengths: Option<Vec<f64>>,
    /// The six leg-sensor readings (mm), comma-separated: lengths = offsets + readings (the robot
    /// file must give `offsets`).
    #[arg(
        long,
        value_name = "Q1,..,Q6",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub(crate) readings: Option<Vec<f64>>,
    /// Every assembly mode (40 with multiplicity, real and complex), not only the pose near home.
    #[arg(long)]
    pub(crate) all: bool,
    /// Print JSON instead of the report.
    #[arg(long)]
    pub(crate) json: bool,
}

/// Arguments of `gough-calib accuracy`.
#[derive(Debug, clap::Args)]
pub(crate) struct AccuracyArgs {
    /// The true robot: a robot file or `builtin:NAME`.
    #[arg(long, value_name = "ROBOT")]
    pub(crate) truth: String,
    /// A model of it (nominal, calibrated, …): repeat for several, reported side by side.
    #[arg(long = "model", value_name = "ROBOT", required = true)]
    pub(crate) models: Vec<String>,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub(crate) json: bool,
    /// Write a map of the position errors over the grid as SVG (only on success).
    #[arg(long, value_name = "FILE")]
    pub(crate) svg: Option<PathBuf>,
}
