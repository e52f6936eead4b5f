//! The raw command line, as clap parses it. Nothing here is validated beyond types: each command
//! module turns its arguments into a checked configuration before doing anything.
//!
//! To add a subcommand: add a variant with its `XxxArgs` struct here, a module
//! `commands/xxx.rs` with `pub fn run(args: &XxxArgs, out: &mut dyn Write) -> Result<(), CliError>`,
//! and one arm in [`crate::commands::dispatch`]. The contract of `shared/design/formats.md` lists
//! the ones still to come: `calibrate`, `roots`, `plan`, `demo`, `study`.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

/// Self-calibration of Gough–Stewart hexapods from leg lengths (clamped-pair method).
///
/// Robot files can be given as `builtin:NAME` wherever a file is expected (see `robots`).
/// Exit status: 0 success, 1 valid input but no solution, 2 invalid usage or input.
#[derive(Debug, Parser)]
#[command(name = "gough-calib", version, propagate_version = true)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the built-in robots (usable as `builtin:NAME`).
    Robots(RobotsArgs),
    /// Simulate a measurement session: write the leg lengths a robot would record.
    Simulate(SimulateArgs),
    /// Calibrate: attachment points, their uncertainty and every alternative that fits.
    Calibrate(CalibrateArgs),
    /// List every algebraic root branch of stage 1, pair by pair.
    Roots(RootsArgs),
}

/// Arguments of `gough-calib calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// The nominal (design) robot: a robot file or `builtin:NAME`; stage 2 starts from it and it
    /// decides between exact-fit alternatives.
    #[arg(long, value_name = "ROBOT")]
    pub nominal: String,
    /// The measurement file.
    #[arg(long, value_name = "MEASUREMENTS")]
    pub measurements: PathBuf,
    /// Print JSON instead of the report.
    #[arg(long)]
    pub json: bool,
    /// Write the best candidate as a robot file (in the nominal's frames; only on success).
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// Known standard deviation of one length measurement (mm); default: estimated from the residual.
    #[arg(long, value_name = "MM")]
    pub sigma: Option<f64>,
    /// Known half-width of uniform length noise (mm): σ = a/√3.
    #[arg(long, value_name = "MM")]
    pub noise_amplitude: Option<f64>,
    /// Largest accepted drift of a clamped leg's recorded length from its home length (mm).
    #[arg(long, value_name = "MM", default_value_t = 0.01)]
    pub clamp_tolerance: f64,
    /// How many alternative candidates the report lists.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub show: usize,
}

/// Arguments of `gough-calib roots`.
#[derive(Debug, clap::Args)]
pub struct RootsArgs {
    /// The measurement file.
    #[arg(long, value_name = "MEASUREMENTS")]
    pub measurements: PathBuf,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Largest accepted drift of a clamped leg's recorded length from its home length (mm).
    #[arg(long, value_name = "MM", default_value_t = 0.01)]
    pub clamp_tolerance: f64,
}

/// Arguments of `gough-calib robots`.
#[derive(Debug, clap::Args)]
pub struct RobotsArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `gough-calib simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// The true robot: a robot file or `builtin:NAME`.
    #[arg(long, value_name = "ROBOT")]
    pub robot: String,
    /// The protocol file: noise, seed and the poses of each clamped pair.
    #[arg(long, value_name = "PROTOCOL")]
    pub protocol: PathBuf,
    /// Where to write the measurement file (written only if the simulation succeeds).
    #[arg(short = 'o', long = "output", value_name = "MEASUREMENTS")]
    pub output: PathBuf,
}
