//! Reading input files, with errors that name the file as the user wrote it.

use std::path::{Path, PathBuf};

use platform_model::{
    Geometry, MeasurementChecks, Measurements, ModelError, Protocol, parse_measurements_with,
    parse_protocol,
};

use crate::error::CliError;

/// Where a robot comes from: `builtin:NAME` or a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RobotSpec(String);

impl RobotSpec {
    /// The spec as the user wrote it.
    pub fn new(spec: impl Into<String>) -> Self {
        RobotSpec(spec.into())
    }

    /// The file this robot is read from, or `None` for a built-in.
    pub fn path(&self) -> Option<&Path> {
        match self.0.strip_prefix("builtin:") {
            Some(_) => None,
            None => Some(Path::new(&self.0)),
        }
    }

    /// Loads and validates the robot.
    pub fn load(&self) -> Result<Geometry, CliError> {
        platform_model::load_robot(&self.0).map_err(|e| CliError::input(&self.0, e))
    }
}

impl std::fmt::Display for RobotSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The text of an input file.
pub fn read_text(path: &Path) -> Result<String, CliError> {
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

/// Reads and validates a protocol file.
pub fn load_protocol(path: &Path) -> Result<Protocol, CliError> {
    parse_protocol(&read_text(path)?).map_err(|e| CliError::input(path.display().to_string(), e))
}

/// Reads and validates a measurement file.
pub fn load_measurements(
    path: &Path,
    checks: &MeasurementChecks,
) -> Result<Measurements, CliError> {
    parse_measurements_with(&read_text(path)?, checks)
        .map_err(|e| CliError::input(path.display().to_string(), e))
}

/// The input files among `robots` and `paths`, for [`crate::output::ensure_not_input`].
pub fn input_files<'a>(robots: &'a [&'a RobotSpec], paths: &'a [&'a PathBuf]) -> Vec<&'a Path> {
    robots
        .iter()
        .filter_map(|r| r.path())
        .chain(paths.iter().map(|p| p.as_path()))
        .collect()
}
