//! `gough-calib export`: a robot's geometry for a controller — LinuxCNC `genhexkins` HAL `setp`
//! lines, or a plain JSON document ([`platform_model::files::export`] writes both).

use std::io::Write;

use platform_model::files::export::{ExportFormat, export};

use crate::args::ExportArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;

/// Runs `export`: to standard output, or atomically to `-o` (never onto the robot file).
pub fn run(args: &ExportArgs, out: &mut dyn Write) -> Result<(), CliError> {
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
    let file = robot.load_file()?;
    let text = export(&file, &robot.to_string(), format);
    let Some(path) = &args.output else {
        return out.write_all(text.as_bytes()).map_err(CliError::Stdout);
    };
    output::write_atomic(path, text.as_bytes())?;
    let what = match format {
        ExportFormat::LinuxCnc => "genhexkins setp lines",
        ExportFormat::Json => "JSON geometry",
    };
    writeln!(out, "wrote {} ({what} of {robot})", path.display()).map_err(CliError::Stdout)?;
    if file.geometry.offsets().is_none() {
        writeln!(
            out,
            "note: {robot} has no offsets, so the controller needs strut lengths, not sensor \
             readings: each joint's HOME_OFFSET must be a strut length measured at its home \
             switch (see the file's comments)"
        )
        .map_err(CliError::Stdout)?;
    }
    Ok(())
}
