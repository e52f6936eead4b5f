//! The `gough-calib` command-line tool: [`run_with`] parses a command line, runs it and writes
//! its report to a given writer, so that the binary stays a thin wrapper and tests can capture
//! the output; [`CliError`] says why a command failed and with which exit status. Nothing else is
//! public: the computations are the libraries' (`platform-model`, `calib-solver`,
//! `forward-kinematics`), and this crate only parses, calls and prints.
//!
//! Layout: `args` (raw clap arguments and the subcommand enum), `commands` (one module per
//! subcommand, each of the shape of `commands::Command`: raw arguments → checked configuration →
//! one library call → a report value → its renderers → output files), `render` (JSON and SVG
//! plots), `input` (reading files and `builtin:NAME`), `output` (atomic output files that never
//! overwrite an input), `provenance` (what `calibrate -o` records), `error` (messages and exit
//! statuses). docs/architecture.md says where a
//! new command, report or renderer goes.
//!
//! ## Dependencies
//!
//! - `platform-model`, `calib-solver`, `forward-kinematics`: every computation, and the report
//!   types the JSON serialises.
//! - `clap`: the command line (derive). `serde` + `serde_json`: the JSON of the report types.
//! - `nalgebra`: the points and rotations the text reports print.
//! - `plotters`: the SVG plots (`study`, `accuracy --svg`). `indicatif`: `study`'s progress bar.
//! - `tempfile`: atomic outputs (a temporary file beside the target, renamed onto it).
//! - `thiserror`: [`CliError`].

mod args;
mod commands;
mod error;
mod input;
mod output;
mod provenance;
mod render;

use std::ffi::OsString;
use std::io::{self, Write};

use clap::Parser;

pub use error::CliError;

/// Runs a command line (program name first), writing its report to standard output.
pub fn run<I, T>(args: I) -> Result<(), CliError>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let stdout = io::stdout();
    let mut out = stdout.lock();
    run_with(args, &mut out)
}

/// Runs a command line (program name first), writing its report (and `--help`/`--version`) to
/// `out`.
///
/// A closed standard output (`gough-calib robots | head -1`) is not an error.
pub fn run_with<I, T>(args: I, out: &mut dyn Write) -> Result<(), CliError>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let result = match args::Args::try_parse_from(args) {
        Ok(parsed) => commands::dispatch(&parsed.command, out),
        // --help and --version "fail" in clap's terms, but are successes for the user
        Err(e) if !e.use_stderr() => write!(out, "{}", e.render()).map_err(CliError::Stdout),
        Err(e) => Err(usage(&e)),
    };
    match result.and_then(|()| out.flush().map_err(CliError::Stdout)) {
        Err(CliError::Stdout(e)) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}

fn usage(e: &clap::Error) -> CliError {
    let text = e.render().to_string();
    let text = text.trim_end();
    if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        return CliError::Usage(format!("a command is required\n\n{text}"));
    }
    CliError::Usage(text.strip_prefix("error: ").unwrap_or(text).to_string())
}
