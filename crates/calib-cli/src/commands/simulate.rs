//! `gough-calib simulate`: the leg lengths a robot records under a protocol
//! ([`platform_model::simulate`]), as a measurement file.

use std::io::{self, Write};
use std::path::PathBuf;

use platform_model::{
    Faults, Measurements, ModelError, Noise, ParseOptions, Simulation, parse_measurements,
    simulate_with_faults, write_faults, write_measurements,
};

use super::{Command, OutputFile};
use crate::args::SimulateArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;

/// A checked `simulate` invocation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Config {
    /// The true robot.
    robot: RobotSpec,
    /// The protocol file.
    protocol: PathBuf,
    /// A file of faults to plant, besides the protocol's `[faults]`.
    faults: Option<PathBuf>,
    /// The measurement file to write.
    output: PathBuf,
}

/// The measurement file a simulation gives: its text, checked to read back, and its content.
#[derive(Debug)]
pub(crate) struct Report {
    text: String,
    measurements: Measurements,
}

impl Command for Config {
    type Args = SimulateArgs;
    type Report = Report;

    /// The output must not be one of the inputs.
    fn from_args(args: &SimulateArgs) -> Result<Self, CliError> {
        let config = Config {
            robot: RobotSpec::new(&args.robot),
            protocol: args.protocol.clone(),
            faults: args.faults.clone(),
            output: args.output.clone(),
        };
        let mut inputs = vec![&config.protocol];
        inputs.extend(config.faults.as_ref());
        output::ensure_not_input(
            &config.output,
            &input::input_files(&[&config.robot], &inputs),
        )?;
        Ok(config)
    }

    /// The text of the measurement file, checked to be a valid measurement file (a protocol
    /// with a zero angle or a repeated pose would not give one).
    fn compute(&self) -> Result<Report, CliError> {
        let robot = self.robot.load()?;
        let faulty = input::load_faulty_protocol(&self.protocol)?;
        let protocol = &faulty.protocol;
        let mut faults = faulty.faults.clone();
        let mut faults_path = self.protocol.display().to_string();
        if let Some(path) = &self.faults {
            let more = input::load_faults(path, protocol)?;
            faults_path = path.display().to_string();
            faults.faults.extend(more.faults);
            faults.load = more.load.or(faults.load);
            faults
                .validate(protocol)
                .map_err(|e| CliError::input(&faults_path, e))?;
        }
        let sim = simulate_with_faults(&robot, protocol, &faults)
            .map_err(|e| match e {
                // a joint at its singularity or singular statics come from the faults planted
                ModelError::UJointSingular { .. } | ModelError::SingularStatics { .. } => {
                    CliError::input(&faults_path, e)
                }
                _ => blame_simulation(
                    &self.robot.to_string(),
                    &self.protocol.display().to_string(),
                    e,
                ),
            })?
            .simulation;
        let mut header = header(self, robot.name(), protocol.noise, protocol.seed, &sim);
        header.extend(planted(&faults));
        let lines: Vec<&str> = header.iter().map(String::as_str).collect();
        let text = write_measurements(&sim.measurements, &lines);
        let measurements = parse_measurements(&text, &ParseOptions::default())
            .map_err(|e| inconsistent(self, e))?
            .value;
        Ok(Report { text, measurements })
    }

    /// Nothing but the line naming the file, once it is written.
    fn print(&self, _: &Report, _: &mut dyn Write) -> io::Result<()> {
        Ok(())
    }

    fn files(&self, r: &Report) -> Result<Vec<OutputFile>, CliError> {
        let m = &r.measurements;
        Ok(vec![OutputFile {
            path: self.output.clone(),
            contents: r.text.clone().into_bytes(),
            note: Some(format!(
                "wrote {}: {} clamped pairs, {} measurement poses",
                self.output.display(),
                m.pairs.len(),
                m.n_poses()
            )),
        }])
    }
}

/// A simulation error blamed on the robot (what only a robot can cause: readings of a robot
/// without offsets) or the protocol (the rest).
pub(crate) fn blame_simulation(robot_name: &str, protocol_name: &str, e: ModelError) -> CliError {
    match e {
        ModelError::NoOffsets { .. } => CliError::input(robot_name, e),
        _ => CliError::input(protocol_name, e),
    }
}

fn inconsistent(config: &Config, e: ModelError) -> CliError {
    use platform_model::KeyProblem;
    // lengths beyond any hexapod come from the robot (its coordinates), not from the poses
    let absurd_robot = matches!(
        e.key_problem(),
        Some(KeyProblem::LengthTooLarge { .. } | KeyProblem::LengthNotFinite { .. })
    );
    if absurd_robot {
        return CliError::Inconsistent {
            path: config.robot.to_string(),
            problem: format!(
                "the robot's legs would record lengths no hexapod has (pair[i].poses[j] is pose j of pair block i): {e}; check its coordinates and units"
            ),
        };
    }
    CliError::Inconsistent {
        path: config.protocol.display().to_string(),
        problem: format!(
            "the protocol does not give a valid measurement file (pair[i].poses[j] is pose j of pair block i): {e}"
        ),
    }
}

/// The header lines that say what faults were planted (none without faults).
fn planted(faults: &Faults) -> Vec<String> {
    if faults.is_empty() {
        return Vec::new();
    }
    let mut lines = vec!["planted faults (as simulated):".to_string()];
    let table = write_faults(faults);
    lines.extend(
        table
            .lines()
            .filter(|l| !l.is_empty())
            .map(|l| format!("  {l}")),
    );
    lines
}

fn header(config: &Config, name: &str, noise: Noise, seed: u64, sim: &Simulation) -> Vec<String> {
    let noise = match noise {
        Noise::None => "none (exact lengths)".to_string(),
        Noise::Uniform { amplitude } => format!("uniform on [-{amplitude:?}, {amplitude:?}] mm"),
        Noise::Gaussian { sigma } => format!("gaussian, sigma = {sigma:?} mm"),
    };
    let mut lines = vec![
        format!(
            "simulated by gough-calib {} simulate",
            env!("CARGO_PKG_VERSION")
        ),
        format!("robot: {} (name {name:?})", config.robot),
        format!("protocol: {}", config.protocol.display()),
        format!("noise: {noise}"),
        format!("seed: {seed}"),
        "true angles (degrees), one list per [[pair]] block:".to_string(),
    ];
    for (pm, angles) in sim.measurements.pairs.iter().zip(&sim.angles) {
        let deg: Vec<String> = angles
            .iter()
            .map(|a| format!("{:?}", a.to_degrees()))
            .collect();
        lines.push(format!("  {}: [{}]", pm.pair.label(), deg.join(", ")));
    }
    // a comment must stay one line, whatever the paths contain
    lines
        .into_iter()
        .map(|l| {
            l.chars()
                .map(|c| if c.is_control() { '?' } else { c })
                .collect()
        })
        .collect()
}
