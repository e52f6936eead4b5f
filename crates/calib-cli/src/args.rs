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
