//! One module per subcommand, each of one shape ([`Command`]):
//!
//! ```text
//! XxxArgs (clap, raw; args.rs)
//!   → Config::from_args    checked configuration: every usage error, outputs that would
//!                          overwrite an input; no file read, no work
//!   → Config::compute      reads the inputs, makes the library call: the report value
//!   → Config::files        the output files, rendered from the report before anything is printed
//!   → Config::print        the report on stdout: text (named sections) or --json (the library's
//!                          report type, serialised)
//!   → Config::verdict      whether the command succeeds now that the report is out (exit 1 for
//!                          a refused calibration; nothing is written then)
//!   → the files, written atomically, and a line naming each
//! ```
//!
//! [`execute`] runs these steps in this order for every command, so that a failure at any step
//! leaves no file behind, and nothing is written when the report cannot be printed.

use std::io::{self, Write};
use std::path::PathBuf;

use crate::args::Command as Subcommand;
use crate::error::CliError;
use crate::output;

mod accuracy;
mod calibrate;
mod compare;
mod demo;
mod export;
mod fk;
mod plan;
mod robots;
mod roots;
mod simulate;
mod study;

/// A file a command writes, rendered from its report.
#[derive(Debug)]
pub(crate) struct OutputFile {
    /// Where (checked against the inputs by `from_args`).
    pub path: PathBuf,
    /// What.
    pub contents: Vec<u8>,
    /// The line printed once every file is written (`None`: nothing, e.g. with `--json`).
    pub note: Option<String>,
}

/// The shape of a command: see the module documentation.
pub(crate) trait Command: Sized {
    /// The raw arguments (`args.rs`).
    type Args;
    /// What the library call returns, as every renderer reads it.
    type Report;
    /// Checks the arguments.
    fn from_args(args: &Self::Args) -> Result<Self, CliError>;
    /// Reads the inputs and calls the library.
    fn compute(&self) -> Result<Self::Report, CliError>;
    /// Prints the report (text or JSON, as asked).
    fn print(&self, report: &Self::Report, out: &mut dyn Write) -> io::Result<()>;
    /// The files to write, rendered before the report is printed.
    fn files(&self, _report: &Self::Report) -> Result<Vec<OutputFile>, CliError> {
        Ok(Vec::new())
    }
    /// Whether the command succeeds, once its report is printed; files are written only if so.
    fn verdict(&self, _report: &Self::Report) -> Result<(), CliError> {
        Ok(())
    }
}

/// Runs one command through the steps of [`Command`].
pub(crate) fn execute<C: Command>(args: &C::Args, out: &mut dyn Write) -> Result<(), CliError> {
    let command = C::from_args(args)?;
    let report = command.compute()?;
    let files = command.files(&report)?;
    command.print(&report, out).map_err(CliError::Stdout)?;
    // the files last: nothing is written when the report cannot be printed
    out.flush().map_err(CliError::Stdout)?;
    command.verdict(&report)?;
    for f in &files {
        output::write_atomic(&f.path, &f.contents)?;
    }
    for note in files.iter().filter_map(|f| f.note.as_deref()) {
        writeln!(out, "{note}").map_err(CliError::Stdout)?;
    }
    Ok(())
}

/// Runs one subcommand.
pub(crate) fn dispatch(command: &Subcommand, out: &mut dyn Write) -> Result<(), CliError> {
    match command {
        Subcommand::Robots(args) => execute::<robots::Config>(args, out),
        Subcommand::Simulate(args) => execute::<simulate::Config>(args, out),
        Subcommand::Calibrate(args) => execute::<calibrate::Config>(args, out),
        Subcommand::Roots(args) => execute::<roots::Config>(args, out),
        Subcommand::Plan(args) => execute::<plan::Config>(args, out),
        Subcommand::Demo(args) => execute::<demo::Config>(args, out),
        Subcommand::Study(args) => execute::<study::Config>(args, out),
        Subcommand::Compare(args) => execute::<compare::Config>(args, out),
        Subcommand::Fk(args) => execute::<fk::Config>(args, out),
        Subcommand::Accuracy(args) => execute::<accuracy::Config>(args, out),
        Subcommand::Export(args) => execute::<export::Config>(args, out),
    }
}
