//! `gough-calib export`: a robot's geometry for a controller — LinuxCNC `genhexkins` HAL `setp`
//! lines, or a plain JSON document ([`platform_model::files::export`] writes both).

use std::io::{self, Write};
use std::path::PathBuf;

use platform_model::files::export::{ExportFormat, export};

use super::{Command, OutputFile};
use crate::args::ExportArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;

/// A checked `export` invocation.
#[derive(Debug)]
pub(crate) struct Config {
    robot: RobotSpec,
    format: ExportFormat,
    /// Where to write (standard output if `None`; never onto the robot file).
    output: Option<PathBuf>,
}

/// The exported text, and whether the robot has sensor offsets.
#[derive(Debug)]
pub(crate) struct Report {
    text: String,
    has_offsets: bool,
}

impl Command for Config {
    type Args = ExportArgs;
    type Report = Report;

    fn from_args(args: &ExportArgs) -> Result<Self, CliError> {
        let robot = RobotSpec::new(&args.robot);
        let format = match args.format.as_str() {
            "linuxcnc" => ExportFormat::LinuxCnc,
            "json" => ExportFormat::Json,
            other => {
                return Err(CliError::Usage(format!(
                    "unknown --format `{other}` (expected linuxcnc or json)"
                )));
            }
        };
        if let Some(o) = &args.output {
            output::ensure_not_input(o, &input::input_files(&[&robot], &[]))?;
        }
        Ok(Config {
            robot,
            format,
            output: args.output.clone(),
        })
    }

    fn compute(&self) -> Result<Report, CliError> {
        let file = self.robot.load_file()?;
        Ok(Report {
            text: export(&file, &self.robot.to_string(), self.format),
            has_offsets: file.geometry.offsets().is_some(),
        })
    }

    /// The text itself without `-o`; with `-o` the file's note says what was written.
    fn print(&self, r: &Report, out: &mut dyn Write) -> io::Result<()> {
        match self.output {
            None => out.write_all(r.text.as_bytes()),
            Some(_) => Ok(()),
        }
    }

    fn files(&self, r: &Report) -> Result<Vec<OutputFile>, CliError> {
        let Some(path) = &self.output else {
            return Ok(Vec::new());
        };
        let robot = &self.robot;
        let what = match self.format {
            ExportFormat::LinuxCnc => "genhexkins setp lines",
            ExportFormat::Json => "JSON geometry",
        };
        let mut note = format!("wrote {} ({what} of {robot})", path.display());
        if !r.has_offsets {
            note.push_str(&format!(
                "\nnote: {robot} has no offsets, so the controller needs strut lengths, not sensor \
                 readings: each joint's HOME_OFFSET must be a strut length measured at its home \
                 switch (see the file's comments)"
            ));
        }
        Ok(vec![OutputFile {
            path: path.clone(),
            contents: r.text.clone().into_bytes(),
            note: Some(note),
        }])
    }
}
