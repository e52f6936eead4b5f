//! `gough-calib study`: Monte-Carlo accuracy over noise levels (being written).

use std::io::Write;

use crate::args::StudyArgs;
use crate::error::CliError;

/// Runs `study`.
pub fn run(_args: &StudyArgs, _out: &mut dyn Write) -> Result<(), CliError> {
    Err(CliError::Usage("study is not available in this build".into()))
}
