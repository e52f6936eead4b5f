//! The `gough-calib` command-line tool as a library: [`run_with`] parses a command line, runs it
//! and writes its report to a given writer, so that the binary stays a thin wrapper and tests can
//! capture the output. Nothing here prints to the terminal on its own.
//!
//! Layout: [`args`] (raw clap arguments and the subcommand enum), [`commands`] (one module per
//! subcommand), [`input`] (reading files and `builtin:NAME`), [`json`] (the schema of every
//! `--json` output), [`output`] (atomic output files
//! that never overwrite an input), [`provenance`] (what `calibrate -o` records), [`error`]
//! (messages and exit statuses).

pub mod args;
pub mod commands;
pub mod error;
pub mod input;
pub mod json;
pub mod output;
pub mod provenance;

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
