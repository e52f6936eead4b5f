//! The `gough-calib` binary: everything lives in the library; this only maps the outcome to an
//! exit status.

use std::process::ExitCode;

fn main() -> ExitCode {
    match calib_cli::run(std::env::args_os()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gough-calib: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
