//! `gough-calib simulate`: the leg lengths a robot records under a protocol, as a measurement file.

use std::io::Write;
use std::path::PathBuf;

use platform_model::{
    Measurements, Noise, ParseOptions, Simulation, parse_measurements, simulate, write_measurements,
};

use crate::args::SimulateArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;

/// A checked `simulate` invocation.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// The true robot.
    pub robot: RobotSpec,
    /// The protocol file.
    pub protocol: PathBuf,
    /// The measurement file to write.
    pub output: PathBuf,
}

impl Config {
    /// Validates the arguments: the output must not be one of the inputs.
    pub fn from_args(args: &SimulateArgs) -> Result<Self, CliError> {
        let config = Config {
            robot: RobotSpec::new(&args.robot),
            protocol: args.protocol.clone(),
            output: args.output.clone(),
        };
        output::ensure_not_input(
            &config.output,
            &input::input_files(&[&config.robot], &[&config.protocol]),
        )?;
        Ok(config)
    }
}

/// Runs `simulate`: reads the robot and protocol, simulates, writes the measurement file and a
/// one-line summary on `out`.
pub fn run(args: &SimulateArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let config = Config::from_args(args)?;
    let (text, m) = measurement_file(&config)?;
    output::write_atomic(&config.output, text.as_bytes())?;
    let poses: usize = m.pairs.iter().map(|p| p.poses.len()).sum();
    writeln!(
        out,
        "wrote {}: {} clamped pairs, {} measurement poses",
        config.output.display(),
        m.pairs.len(),
        poses
    )
    .map_err(CliError::Stdout)
}

/// [`simulate`], its errors blamed on the file that can fix them: the robot (`robot_name`) for
/// what only a robot can cause (readings of a robot without offsets), the protocol
/// (`protocol_name`) for the rest (its noise, its poses, its keys).
pub fn simulate_blaming(
    robot: &platform_model::Geometry,
    robot_name: &str,
    protocol: &platform_model::Protocol,
    protocol_name: &str,
) -> Result<platform_model::Simulation, CliError> {
    simulate(robot, protocol).map_err(|e| match e {
        platform_model::ModelError::NoOffsets { .. } => CliError::input(robot_name, e),
        _ => CliError::input(protocol_name, e),
    })
}

/// The text of the measurement file that `config` produces, checked to be a valid measurement
/// file (a protocol with a zero angle or a repeated pose would not give one), and its content.
pub fn measurement_file(config: &Config) -> Result<(String, Measurements), CliError> {
    let robot = config.robot.load()?;
    let protocol = input::load_protocol(&config.protocol)?;
    let protocol_path = config.protocol.display().to_string();
    let sim = simulate_blaming(&robot, &config.robot.to_string(), &protocol, &protocol_path)?;
    let header = header(config, robot.name(), protocol.noise, protocol.seed, &sim);
    let lines: Vec<&str> = header.iter().map(String::as_str).collect();
    let text = write_measurements(&sim.measurements, &lines);
    let m = parse_measurements(&text, &ParseOptions::default())
        .map_err(|e| inconsistent(config, e))?
        .value;
    Ok((text, m))
}

fn inconsistent(config: &Config, e: platform_model::ModelError) -> CliError {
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
