//! Reading input files, with errors that name the file as the user wrote it.

use std::path::{Path, PathBuf};

use platform_model::{
    Faults, FaultyProtocol, FileWarning, Geometry, Measurements, ModelError, ParseOptions,
    Protocol, RobotFile, parse_faults_file, parse_measurements, parse_protocol,
    parse_protocol_with_faults, parse_robot_file,
};

use crate::error::CliError;

/// Where a robot comes from: `builtin:NAME` or a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct RobotSpec(String);

impl RobotSpec {
    /// The spec as the user wrote it.
    pub(crate) fn new(spec: impl Into<String>) -> Self {
        RobotSpec(spec.into())
    }

    /// The file this robot is read from, or `None` for a built-in.
    pub(crate) fn path(&self) -> Option<&Path> {
        match self.0.strip_prefix("builtin:") {
            Some(_) => None,
            None => Some(Path::new(&self.0)),
        }
    }

    /// Loads and validates the robot (unknown keys of a file are reported on stderr).
    pub(crate) fn load(&self) -> Result<Geometry, CliError> {
        self.load_file().map(|f| f.geometry)
    }

    /// Loads and validates the robot with its `not_identified` list and `[provenance]`.
    pub(crate) fn load_file(&self) -> Result<RobotFile, CliError> {
        match self.path() {
            None => platform_model::load_robot(&self.0)
                .map(|p| RobotFile::new(p.value))
                .map_err(|e| CliError::input(&self.0, e)),
            Some(p) => {
                let parsed = parse_robot_file(&read_text(p)?, &ParseOptions::default())
                    .map_err(|e| CliError::input(&self.0, e))?;
                warn(&self.0, &parsed.warnings);
                Ok(parsed.value)
            }
        }
    }
}

impl std::fmt::Display for RobotSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The text of an input file.
pub(crate) fn read_text(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|e| {
        let shown = path.display().to_string();
        CliError::input(
            &shown,
            ModelError::Io {
                path: shown.clone(),
                message: e.to_string(),
            },
        )
    })
}

/// Prints warnings about an input file on stderr.
fn warn(file: &str, warnings: &[FileWarning]) {
    for w in warnings {
        warn_about(&format!("{file}: {w}"));
    }
}

/// Prints a warning about the input on stderr (the one place the tool writes there besides its
/// error message: warnings must not mix with a report or JSON on stdout).
pub(crate) fn warn_about(warning: &str) {
    eprintln!("gough-calib: warning: {warning}");
}

/// Reads and validates a protocol file.
pub(crate) fn load_protocol(path: &Path) -> Result<Protocol, CliError> {
    let shown = path.display().to_string();
    let parsed = parse_protocol(&read_text(path)?, &ParseOptions::default())
        .map_err(|e| CliError::input(&shown, e))?;
    warn(&shown, &parsed.warnings);
    Ok(parsed.value)
}

/// Reads and validates a protocol file with its `[faults]` table (for `simulate`).
pub(crate) fn load_faulty_protocol(path: &Path) -> Result<FaultyProtocol, CliError> {
    let shown = path.display().to_string();
    let parsed = parse_protocol_with_faults(&read_text(path)?, &ParseOptions::default())
        .map_err(|e| CliError::input(&shown, e))?;
    warn(&shown, &parsed.warnings);
    Ok(parsed.value)
}

/// Reads a file of faults (`simulate --faults`), checked against the protocol.
pub(crate) fn load_faults(path: &Path, protocol: &Protocol) -> Result<Faults, CliError> {
    let shown = path.display().to_string();
    let parsed =
        parse_faults_file(&read_text(path)?, protocol).map_err(|e| CliError::input(&shown, e))?;
    warn(&shown, &parsed.warnings);
    Ok(parsed.value)
}

/// Reads and validates a measurement file.
pub(crate) fn load_measurements(
    path: &Path,
    opts: &ParseOptions,
) -> Result<Measurements, CliError> {
    let shown = path.display().to_string();
    let parsed =
        parse_measurements(&read_text(path)?, opts).map_err(|e| CliError::input(&shown, e))?;
    warn(&shown, &parsed.warnings);
    Ok(parsed.value)
}

/// The input files among `robots` and `paths`, for [`crate::output::ensure_not_input`].
pub(crate) fn input_files<'a>(
    robots: &'a [&'a RobotSpec],
    paths: &'a [&'a PathBuf],
) -> Vec<&'a Path> {
    robots
        .iter()
        .filter_map(|r| r.path())
        .chain(paths.iter().map(|p| p.as_path()))
        .collect()
}
