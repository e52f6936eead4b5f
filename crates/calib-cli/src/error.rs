//! The errors of the command-line tool and their exit statuses (docs/formats.md): 1 when valid
//! input has no solution, 2 for invalid usage or invalid input. The libraries' typed errors
//! become one of these with the file, key or flag they are about.

use std::io;

use platform_model::ModelError;
use thiserror::Error;

/// Exit status for valid input that admits no solution.
pub const EXIT_NO_SOLUTION: u8 = 1;
/// Exit status for invalid usage or invalid input.
pub const EXIT_INVALID: u8 = 2;

/// Everything that makes a command fail. The message is complete: it names the file, the key or
/// line, and the problem, and `main` prints it after `gough-calib: `.
#[derive(Debug, Error)]
pub enum CliError {
    /// The command line itself is wrong (unknown flag, missing argument, bad value).
    #[error("{0}")]
    Usage(String),
    /// An input file (or `builtin:NAME`) cannot be read or is invalid.
    #[error("{}", input_message(.path, .source))]
    Input {
        /// The path (or `builtin:NAME`) as the user wrote it.
        path: String,
        /// What is wrong with it.
        source: ModelError,
    },
    /// The inputs are individually valid but make no sense together (e.g. a protocol whose poses
    /// cannot be reached by the robot); `path` is the file to change.
    #[error("{path}: {problem}")]
    Inconsistent {
        /// The file to change.
        path: String,
        /// What is wrong, with the key it concerns.
        problem: String,
    },
    /// The output path is one of the input files.
    #[error("{output}: would overwrite input {input}; choose another output file")]
    WouldOverwriteInput {
        /// The output path as given.
        output: String,
        /// The input it designates.
        input: String,
    },
    /// The output file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The output path.
        path: String,
        /// The operating-system error.
        source: io::Error,
    },
    /// Standard output could not be written.
    #[error("cannot write to standard output: {0}")]
    Stdout(#[source] io::Error),
    /// The solver refused the data (invalid for calibration: exit 2) or found no solution (exit 1).
    #[error("{path}: {source}{}", .hint.as_ref().map_or(String::new(), |h| format!(" ({h})")))]
    Solve {
        /// The file the problem is about: the nominal robot for a degenerate nominal, the
        /// measurement file otherwise.
        path: String,
        /// What the solver said.
        #[source]
        source: Box<calib_solver::SolveError>,
        /// What the user can do about it on the command line, if anything.
        hint: Option<String>,
    },
    /// The experiment could not be planned.
    #[error("{path}: {source}")]
    Plan {
        /// The nominal robot (or the option) the problem is about.
        path: String,
        /// What the planner said.
        #[source]
        source: Box<calib_solver::PlanError>,
    },
    /// The input was valid but no result could be produced; the reason says why.
    #[error("no solution: {reason}")]
    NoSolution {
        /// Why there is no solution, in the user's terms.
        reason: String,
    },
}

fn input_message(path: &str, source: &ModelError) -> String {
    match source {
        // the model's message already names the path
        ModelError::Io { .. } => source.to_string(),
        _ => format!("{path}: {source}"),
    }
}

impl CliError {
    /// The process exit status for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::NoSolution { .. } => EXIT_NO_SOLUTION,
            CliError::Solve { source, .. } => {
                if source.is_invalid_input() {
                    EXIT_INVALID
                } else {
                    EXIT_NO_SOLUTION
                }
            }
            CliError::Plan { .. } => EXIT_INVALID,
            CliError::Usage(_)
            | CliError::Input { .. }
            | CliError::Inconsistent { .. }
            | CliError::WouldOverwriteInput { .. }
            | CliError::Write { .. }
            | CliError::Stdout(_) => EXIT_INVALID,
        }
    }

    /// A solver error, blamed on the file it is about: the nominal for a degenerate nominal, the
    /// measurements otherwise.
    pub(crate) fn solve(
        nominal: &str,
        measurements: &str,
        source: calib_solver::SolveError,
    ) -> Self {
        let path = match source {
            calib_solver::SolveError::Nominal(_) => nominal,
            _ => measurements,
        };
        CliError::Solve {
            path: path.to_string(),
            source: Box::new(source),
            hint: None,
        }
    }

    /// An input error for `path`.
    pub(crate) fn input(path: impl Into<String>, source: ModelError) -> Self {
        CliError::Input {
            path: path.into(),
            source,
        }
    }

    /// Valid input without a result: the library's reason, as it says it.
    pub(crate) fn no_solution(reason: &dyn std::fmt::Display) -> Self {
        CliError::NoSolution {
            reason: reason.to_string(),
        }
    }

    /// A plot for `path` that could not be drawn.
    pub(crate) fn plot(path: &std::path::Path, e: &dyn std::fmt::Display) -> Self {
        CliError::Write {
            path: path.display().to_string(),
            source: io::Error::other(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_file_and_key() {
        let e = CliError::input(
            "measurements.toml",
            ModelError::InvalidKey {
                key: "pair[1].poses[2][3]".into(),
                problem: platform_model::KeyProblem::LengthNotPositive { value: -3.0 },
            },
        );
        assert_eq!(
            e.to_string(),
            "measurements.toml: key `pair[1].poses[2][3]`: length must be positive, got -3 mm"
        );
        assert_eq!(e.exit_code(), 2);
        let io = CliError::input(
            "r.toml",
            ModelError::Io {
                path: "r.toml".into(),
                message: "gone".into(),
            },
        );
        assert_eq!(io.to_string(), "cannot read r.toml: gone");
        assert_eq!(CliError::NoSolution { reason: "x".into() }.exit_code(), 1);
    }
}
