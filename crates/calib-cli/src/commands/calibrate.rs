//! `gough-calib calibrate`: the calibrated attachment points, their uncertainty, and every
//! alternative that fits the data.

use std::io::Write;
use std::path::PathBuf;

use calib_solver::{
    Calibration, CalibrationOptions, Candidate, Origin, PointStd, calibrate, to_user_frames,
};
use nalgebra::Vector3;
use platform_model::{Geometry, MeasurementChecks, Measurements, write_robot};
use serde_json::{Value, json};

use crate::args::CalibrateArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;

/// A checked `calibrate` invocation.
#[derive(Debug, Clone)]
pub struct Config {
    /// The nominal (design) robot.
    pub nominal: RobotSpec,
    /// The measurement file.
    pub measurements: PathBuf,
    /// JSON instead of the human report.
    pub json: bool,
    /// Where to write the best candidate as a robot file.
    pub output: Option<PathBuf>,
    /// Measurement-file checks.
    pub checks: MeasurementChecks,
    /// Solver options.
    pub options: CalibrationOptions,
    /// How many alternatives the human report lists.
    pub show: usize,
}

impl Config {
    /// Validates the arguments.
    pub fn from_args(args: &CalibrateArgs) -> Result<Self, CliError> {
        let nominal = RobotSpec::new(&args.nominal);
        if let Some(o) = &args.output {
            output::ensure_not_input(o, &input::input_files(&[&nominal], &[&args.measurements]))?;
        }
        let sigma = match (args.sigma, args.noise_amplitude) {
            (Some(_), Some(_)) => {
                return Err(CliError::Usage(
                    "give --sigma or --noise-amplitude, not both".into(),
                ));
            }
            (Some(s), None) => Some(s),
            (None, Some(a)) => Some(a / 3f64.sqrt()),
            (None, None) => None,
        };
        if let Some(s) = sigma
            && (!s.is_finite() || s <= 0.0)
        {
            return Err(CliError::Usage(format!(
                "the noise level must be a positive number of mm, got {s}"
            )));
        }
        if args.max_std.is_nan() || args.max_std <= 0.0 {
            return Err(CliError::Usage(format!(
                "--max-std must be a positive number of mm, got {}",
                args.max_std
            )));
        }
        if !args.clamp_tolerance.is_finite() || args.clamp_tolerance < 0.0 {
            return Err(CliError::Usage(format!(
                "--clamp-tolerance must be >= 0, got {}",
                args.clamp_tolerance
            )));
        }
        Ok(Config {
            nominal,
            measurements: args.measurements.clone(),
            json: args.json,
            output: args.output.clone(),
            checks: MeasurementChecks {
                clamp_tolerance: args.clamp_tolerance,
                ..Default::default()
            },
            options: CalibrationOptions {
                sigma,
                max_std_mm: args.max_std,
                ..Default::default()
            },
            show: args.show,
        })
    }
}

/// Reads the inputs and calibrates.
pub fn solve(config: &Config) -> Result<(Geometry, Measurements, Calibration), CliError> {
    let nominal = config.nominal.load()?;
    let m = input::load_measurements(&config.measurements, &config.checks)?;
    let path = config.measurements.display().to_string();
    let cal = calibrate(&nominal, &m, &config.options)
        .map_err(|e| CliError::Solve { path, source: e })?;
    Ok((nominal, m, cal))
}

fn v3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

fn origin_text(cal: &Calibration, o: &Origin) -> String {
    match o {
        Origin::Branch(c) => {
            let signs: Vec<String> = c.iter().map(|i| i.to_string()).collect();
            format!("stage 1-2 branch [{}]", signs.join(","))
        }
        Origin::Nominal => "stage 3 from the nominal".to_string(),
        Origin::Image { of, mirror, radial } => {
            let legs: Vec<String> = (0..6)
                .filter(|j| radial[*j])
                .map(|j| (j + 1).to_string())
                .collect();
            let mut parts = Vec::new();
            if *mirror {
                parts.push("mirror z→−z".to_string());
            }
            if !legs.is_empty() {
                parts.push(format!("radial dual of legs {}", legs.join(",")));
            }
            let rank = cal.solutions.get(*of).map_or(*of, |r| *r) + 1;
            format!("{} of the solution at rank {rank}", parts.join(" + "))
        }
    }
}

fn std_json(s: &PointStd) -> Value {
    json!({
        "base": s.base.iter().map(|b| b.as_ref().map_or(Value::Null, v3)).collect::<Vec<_>>(),
        "platform": s.platform.iter().map(v3).collect::<Vec<_>>(),
        "angles_deg": s.angles.iter().map(|a| a.iter().map(|x| x.to_degrees()).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "rank": s.rank,
        "parameters": s.n_params,
        "condition": if s.condition.is_finite() { json!(s.condition) } else { Value::Null },
    })
}

fn candidate_json(cal: &Calibration, i: usize, c: &Candidate, std: Option<PointStd>) -> Value {
    let ident = cal.model.identified_legs();
    let base: Vec<Value> = (0..6)
        .map(|j| {
            if ident[j] {
                v3(&c.geometry.base[j])
            } else {
                Value::Null
            }
        })
        .collect();
    let platform: Vec<Value> = c.geometry.platform.iter().map(v3).collect();
    let mut angles = serde_json::Map::new();
    for (pair, a) in cal.model.pairs().iter().zip(&c.angles) {
        angles.insert(
            pair.label(),
            json!(a.iter().map(|x| x.to_degrees()).collect::<Vec<_>>()),
        );
    }
    let mut v = json!({
        "rank": i + 1,
        "rms_residual_mm": c.rms,
        "max_residual_mm": c.max_residual,
        "distance_to_nominal_mm": c.distance_to_nominal,
        "max_point_distance_to_nominal_mm": c.max_point_distance,
        "ties_best": c.ties_best,
        "origin": origin_text(cal, &c.origin),
        "termination": format!("{:?}", c.termination),
        "home_frame": {"base": base, "platform": platform},
        "angles_deg": angles,
    });
    if let Some(s) = std {
        v["std_mm"] = std_json(&s);
    }
    v
}

fn user_frames_json(g: &Geometry) -> Value {
    let rot = &g.home().rotation;
    json!({
        "base": g.base().iter().map(v3).collect::<Vec<_>>(),
        "platform": g.platform().iter().map(v3).collect::<Vec<_>>(),
        "home": {
            "position": v3(&g.home().position),
            "rotation": (0..3).map(|r| json!([rot[(r, 0)], rot[(r, 1)], rot[(r, 2)]])).collect::<Vec<_>>(),
        },
        "not_identified": ["base[0]"],
    })
}

/// The JSON of `calibrate --json` (formats.md, with more keys).
pub fn to_json(cal: &Calibration, best_user: &Geometry) -> Value {
    let candidates: Vec<Value> = cal
        .candidates
        .iter()
        .enumerate()
        .map(|(i, c)| candidate_json(cal, i, c, Some(cal.std(i))))
        .collect();
    json!({
        "sigma_mm": cal.sigma,
        "sigma_estimated": cal.sigma_estimated,
        "degrees_of_freedom": cal.dof,
        "equations": cal.model.n_residuals(),
        "unknowns": cal.model.n_params(),
        "exact_fit_alternatives": cal.ties().saturating_sub(1),
        "distinct_solutions": cal.solutions.len(),
        "warnings": cal.warnings,
        "best_user_frames": user_frames_json(best_user),
        "candidates": candidates,
    })
}

fn fmt3(v: &Vector3<f64>) -> String {
    format!("{:>12.5} {:>12.5} {:>12.5}", v.x, v.y, v.z)
}

fn fmt_std(v: &Vector3<f64>) -> String {
    format!("{:>9.2e} {:>9.2e} {:>9.2e}", v.x, v.y, v.z)
}

/// The human report.
pub fn write_report(
    config: &Config,
    m: &Measurements,
    cal: &Calibration,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let poses: usize = m.pairs.iter().map(|p| p.poses.len()).sum();
    writeln!(
        out,
        "calibration of {} from {}",
        config.nominal,
        config.measurements.display()
    )?;
    writeln!(
        out,
        "{} clamped pairs, {} poses: {} length equations, {} unknowns ({} coordinates + {} angles)",
        m.pairs.len(),
        poses,
        cal.model.n_residuals(),
        cal.model.n_params(),
        cal.model.n_geometry(),
        poses
    )?;
    for s in &cal.stage1 {
        let [a, b] = s.pair.legs();
        let n = s.roots.iter().map(|r| r.multiplicity).sum::<usize>();
        writeln!(
            out,
            "stage 1 pair ({a},{b}): {n} roots, {} real candidates",
            s.candidates().len()
        )?;
    }
    if !cal.branches.is_empty() {
        let deficient = cal
            .branches
            .iter()
            .filter(|b| b.stage2.rank_deficient)
            .count();
        writeln!(
            out,
            "stage 2: {} branches ({} rank-deficient)",
            cal.branches.len(),
            deficient
        )?;
    }
    for w in &cal.warnings {
        writeln!(out, "warning: {w}")?;
    }
    writeln!(
        out,
        "candidates: {} ({} distinct solutions and their exact images: mirror z→−z, radial duals)",
        cal.candidates.len(),
        cal.solutions.len()
    )?;
    writeln!(
        out,
        "{} candidates fit within the noise: {} exact-fit alternatives to the best, ranked by distance to the nominal",
        cal.ties(),
        cal.ties().saturating_sub(1)
    )?;
    writeln!(
        out,
        "σ = {:.3e} mm ({}, {} degrees of freedom)",
        cal.sigma,
        if cal.sigma_estimated {
            "estimated from the residual"
        } else {
            "given"
        },
        cal.dof
    )?;
    let best = cal.best();
    let std = cal.std(0);
    writeln!(out)?;
    writeln!(
        out,
        "best candidate: rms residual {:.3e} mm, distance to nominal {:.3} mm ({})",
        best.rms,
        best.distance_to_nominal,
        origin_text(cal, &best.origin)
    )?;
    writeln!(
        out,
        "home frame (origin b1, x towards b2, b3 in the xy-plane), mm:"
    )?;
    writeln!(
        out,
        "  {:<4} {:>12} {:>12} {:>12}   {:>9} {:>9} {:>9}",
        "", "x", "y", "z", "σx", "σy", "σz"
    )?;
    for j in 0..6 {
        match (&std.base[j], cal.model.identified_legs()[j]) {
            (Some(s), true) => writeln!(
                out,
                "  a{:<3} {}   {}",
                j + 1,
                fmt3(&best.geometry.base[j]),
                fmt_std(s)
            )?,
            _ => writeln!(
                out,
                "  a{:<3} not identified (leg {} never moves)",
                j + 1,
                j + 1
            )?,
        }
    }
    for j in 0..6 {
        writeln!(
            out,
            "  b{:<3} {}   {}",
            j + 1,
            fmt3(&best.geometry.platform[j]),
            fmt_std(&std.platform[j])
        )?;
    }
    writeln!(
        out,
        "  rms σ: base {:.3e} mm, platform {:.3e} mm; Jacobian rank {}/{}",
        std.rms_base(),
        std.rms_platform(),
        std.rank,
        std.n_params
    )?;
    for (pair, a) in cal.model.pairs().iter().zip(&best.angles) {
        let deg: Vec<String> = a
            .iter()
            .map(|x| format!("{:+.4}", x.to_degrees()))
            .collect();
        writeln!(out, "  angles {} (deg): {}", pair.label(), deg.join(" "))?;
    }
    writeln!(out)?;
    writeln!(
        out,
        "distinct solutions (each with up to 63 exact images: the mirror z→−z and the radial duals):"
    )?;
    writeln!(
        out,
        "  {:>4}  {:>11}  {:>12}  {:<7}  origin",
        "rank", "rms (mm)", "to nominal", "fits"
    )?;
    let mut solutions = cal.solutions.clone();
    solutions.sort_unstable();
    for &i in solutions.iter().take(2 * config.show.max(1)) {
        let c = &cal.candidates[i];
        writeln!(
            out,
            "  {:>4}  {:>11.3e}  {:>9.1} mm  {:<7}  {}",
            i + 1,
            c.rms,
            c.distance_to_nominal,
            if c.ties_best { "exact" } else { "no" },
            origin_text(cal, &c.origin)
        )?;
    }
    let images: Vec<(usize, &Candidate)> = cal
        .candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| c.ties_best && matches!(c.origin, Origin::Image { .. }))
        .take(config.show)
        .collect();
    if !images.is_empty() {
        writeln!(out, "nearest exact images:")?;
        for (i, c) in images {
            writeln!(
                out,
                "  {:>4}  {:>11.3e}  {:>9.1} mm  {}",
                i + 1,
                c.rms,
                c.distance_to_nominal,
                origin_text(cal, &c.origin)
            )?;
        }
    }
    Ok(())
}

/// The best candidate as a robot file in the nominal's frames.
pub fn robot_file(
    cal: &Calibration,
    nominal: &Geometry,
    best_user: &Geometry,
    m_path: &str,
) -> String {
    let lines = [
        format!(
            "calibrated by gough-calib {} from {}",
            env!("CARGO_PKG_VERSION"),
            m_path
        ),
        format!(
            "rms length residual {:.3e} mm; distance to nominal {:.3} mm",
            cal.best().rms,
            cal.best().distance_to_nominal
        ),
        "base[0] (a1) is NOT identified by pairs (1,k): it is kept from the nominal".to_string(),
        format!(
            "frames: base points a2..a6 aligned to nominal `{}`, platform points to its platform frame",
            nominal.name()
        ),
    ];
    let refs: Vec<&str> = lines.iter().map(String::as_str).collect();
    let mut text = String::new();
    for l in &refs {
        text += &format!("# {l}\n");
    }
    text += "not_identified = [\"base[0]\"]\n";
    text + &write_robot(best_user, &[])
}

/// Runs `calibrate`.
pub fn run(args: &CalibrateArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let config = Config::from_args(args)?;
    let (nominal, m, cal) = solve(&config)?;
    let name = format!("{}-calibrated", nominal.name());
    let best_user = to_user_frames(&cal.best().geometry, &nominal, &name).map_err(|e| {
        CliError::NoSolution {
            reason: format!("the best candidate cannot be expressed in the nominal's frames: {e}"),
        }
    })?;
    if let Some(o) = &config.output {
        let text = robot_file(
            &cal,
            &nominal,
            &best_user,
            &config.measurements.display().to_string(),
        );
        output::write_atomic(o, text.as_bytes())?;
    }
    if config.json {
        let text = serde_json::to_string_pretty(&to_json(&cal, &best_user))
            .map_err(|e| CliError::Usage(e.to_string()))?;
        writeln!(out, "{text}").map_err(CliError::Stdout)?;
    } else {
        write_report(&config, &m, &cal, out).map_err(CliError::Stdout)?;
        if let Some(o) = &config.output {
            writeln!(
                out,
                "\nwrote {} (best candidate in the nominal's frames)",
                o.display()
            )
            .map_err(CliError::Stdout)?;
        }
    }
    Ok(())
}
