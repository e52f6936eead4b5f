//! One module per subcommand. Each exposes `run(args, out)`: it validates its arguments, does the
//! work, writes its report to `out` (never to the terminal directly) and returns a [`CliError`]
//! on failure.

use std::io::Write;

use crate::args::Command;
use crate::error::CliError;

pub mod accuracy;
pub mod calibrate;
pub mod compare;
pub mod demo;
pub mod export;
pub mod fk;
pub mod plan;
pub mod robots;
pub mod roots;
pub mod simulate;
pub mod study;

/// Runs one subcommand.
pub fn dispatch(command: &Command, out: &mut dyn Write) -> Result<(), CliError> {
    match command {
        Command::Robots(args) => robots::run(args, out),
        Command::Simulate(args) => simulate::run(args, out),
        Command::Calibrate(args) => calibrate::run(args, out),
        Command::Roots(args) => roots::run(args, out),
        Command::Plan(args) => plan::run(args, out),
        Command::Demo(args) => demo::run(args, out),
        Command::Study(args) => study::run(args, out),
        Command::Compare(args) => compare::run(args, out),
        Command::Fk(args) => fk::run(args, out),
        Command::Accuracy(args) => accuracy::run(args, out),
        Command::Export(args) => export::run(args, out),
    }
}
