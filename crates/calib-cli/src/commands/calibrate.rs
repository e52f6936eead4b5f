//! `gough-calib calibrate`: the calibrated attachment points, their uncertainty, and every
//! alternative that fits the data ([`calib_solver::calibrate_unchecked`]); the report of a refused
//! calibration says why, and nothing is written.

use std::io::{self, Write};
use std::path::PathBuf;

use calib_solver::diagnosis::{SigmaSource, Suspect};
use calib_solver::report::{CalibrationReport, origin_text};
use calib_solver::{Calibration, CalibrationOptions, Candidate, SolveError, calibrate_unchecked};
use nalgebra::Vector3;
use platform_model::{Geometry, Leg, Measurements, ParseOptions, Provenance, Quantity};

use super::{Command, OutputFile};
use crate::args::CalibrateArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;
use crate::provenance::{self, Pending, Plan};
use crate::render;

/// A checked `calibrate` invocation.
#[derive(Debug, Clone)]
pub(crate) struct Config {
    /// The nominal (design) robot.
    nominal: RobotSpec,
    /// The measurement file.
    measurements: PathBuf,
    /// JSON instead of the human report.
    json: bool,
    /// Where to write the best candidate as a robot file.
    output: Option<PathBuf>,
    /// What that file's `[provenance]` will say (with `output` only).
    provenance: Option<Plan>,
    /// Measurement-file checks.
    parse: ParseOptions,
    /// Solver options.
    options: CalibrationOptions,
    /// How many alternatives the human report lists.
    show: usize,
}

/// A calibration, kept even when its best candidate must not be used, and what it was made from.
#[derive(Debug)]
pub(crate) struct Report {
    nominal: Geometry,
    measurements: Measurements,
    calibration: Calibration,
    /// The best candidate in the nominal's frames, or why it cannot be put there.
    user: Result<Geometry, String>,
    /// The solver's verdict on the best candidate ([`Calibration::check`]).
    verdict: Result<(), SolveError>,
    /// The inputs as hashed before the calibration read them (with `-o` only).
    provenance: Option<Pending>,
}

impl Report {
    /// Why the best candidate must not be used: the solver's refusal, or the frames.
    fn refusal(&self) -> Option<String> {
        match (&self.verdict, &self.user) {
            (Err(e), _) => Some(e.to_string()),
            (Ok(()), Err(reason)) => Some(reason.clone()),
            (Ok(()), Ok(_)) => None,
        }
    }
}

impl Command for Config {
    type Args = CalibrateArgs;
    type Report = Report;

    fn from_args(args: &CalibrateArgs) -> Result<Self, CliError> {
        let nominal = RobotSpec::new(&args.nominal);
        if let Some(o) = &args.output {
            output::ensure_not_input(o, &input::input_files(&[&nominal], &[&args.measurements]))?;
        }
        // a bad SOURCE_DATE_EPOCH is a usage error, found before any file is read
        let epoch = std::env::var(provenance::SOURCE_DATE_EPOCH).ok();
        let provenance = (args.output.as_ref())
            .map(|_| Plan::new(args, epoch.as_deref()))
            .transpose()?;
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
                "the noise level must be a positive number of mm, got {}",
                platform_model::Num(s)
            )));
        }
        if args.max_std.is_nan() || args.max_std <= 0.0 {
            return Err(CliError::Usage(format!(
                "--max-std must be a positive number of mm, got {}",
                platform_model::Num(args.max_std)
            )));
        }
        if !args.nominal_error.is_finite() || args.nominal_error <= 0.0 {
            return Err(CliError::Usage(format!(
                "--nominal-error must be a positive number of mm, got {}",
                platform_model::Num(args.nominal_error)
            )));
        }
        if !args.clamp_tolerance.is_finite() || args.clamp_tolerance < 0.0 {
            return Err(CliError::Usage(format!(
                "--clamp-tolerance must be a finite number of mm >= 0, got {}",
                platform_model::Num(args.clamp_tolerance)
            )));
        }
        Ok(Config {
            nominal,
            measurements: args.measurements.clone(),
            json: args.json,
            output: args.output.clone(),
            provenance,
            parse: ParseOptions {
                clamp_tolerance: args.clamp_tolerance,
                ..Default::default()
            },
            options: CalibrationOptions {
                sigma,
                max_std_mm: args.max_std,
                nominal_error_mm: args.nominal_error,
                reject_outliers: args.reject_outliers,
                ..Default::default()
            },
            show: args.show,
        })
    }

    fn compute(&self) -> Result<Report, CliError> {
        // the inputs hashed before the calibration reads them
        let provenance = self.provenance.as_ref().map(Plan::gather).transpose()?;
        let nominal = self.nominal.load()?;
        let measurements = input::load_measurements(&self.measurements, &self.parse)?;
        let path = self.measurements.display().to_string();
        let calibration = calibrate_unchecked(&nominal, &measurements, &self.options)
            .map_err(|e| CliError::solve(&self.nominal.to_string(), &path, e))?;
        let name = format!("{}-calibrated", nominal.name());
        // a best candidate that cannot be put in the nominal's frames (e.g. an absurd offset) is
        // a refusal like the solver's own: reported in full, never written
        let user = calibration
            .best_in_user_frames(&nominal, &name)
            .map_err(|e| {
                format!("the best candidate cannot be expressed in the nominal's frames: {e}")
            });
        let verdict = calibration.check();
        Ok(Report {
            nominal,
            measurements,
            calibration,
            user,
            verdict,
            provenance,
        })
    }

    fn print(&self, r: &Report, out: &mut dyn Write) -> io::Result<()> {
        if self.json {
            let report = CalibrationReport::new(&r.calibration, r.user.as_ref().ok(), r.refusal());
            return render::json(out, &report);
        }
        write_report(self, &r.measurements, &r.calibration, out)?;
        if let Some(reason) = r.refusal() {
            writeln!(out, "\nREFUSED: {reason}")?;
        }
        Ok(())
    }

    fn files(&self, r: &Report) -> Result<Vec<OutputFile>, CliError> {
        let (Some(path), Ok(best_user)) = (&self.output, &r.user) else {
            return Ok(Vec::new());
        };
        let m_path = self.measurements.display().to_string();
        // the inputs hashed again: a file changed during the calibration refuses the output
        let provenance = (r.provenance.clone())
            .map(|p| p.finish(r.calibration.sigma, r.calibration.sigma_estimated))
            .transpose()?;
        let text = robot_file(&r.calibration, &r.nominal, best_user, &m_path, provenance);
        Ok(vec![OutputFile {
            path: path.clone(),
            contents: text.into_bytes(),
            note: (!self.json).then(|| {
                format!(
                    "\nwrote {} (best candidate in the nominal's frames)",
                    path.display()
                )
            }),
        }])
    }

    /// A refused calibration is reported, never written.
    fn verdict(&self, r: &Report) -> Result<(), CliError> {
        r.verdict.clone().map_err(|e| refusal(self, e))?;
        match &r.user {
            Ok(_) => Ok(()),
            Err(reason) => Err(CliError::NoSolution {
                reason: reason.clone(),
            }),
        }
    }
}

/// Why the calibration is refused, as the CLI error (with the flag that helps, if one does).
fn refusal(config: &Config, e: SolveError) -> CliError {
    let hint = match &e {
        SolveError::Outliers { .. } if !config.options.reject_outliers => {
            Some("rerun with --reject-outliers to leave them out".to_string())
        }
        SolveError::FarFromNominal { .. } => Some(format!(
            "if the nominal is known to be rougher than ±{} mm per coordinate, say so with --nominal-error",
            platform_model::Num(config.options.nominal_error_mm)
        )),
        _ => None,
    };
    CliError::Solve {
        path: config.measurements.display().to_string(),
        source: Box::new(e),
        hint,
    }
}

fn fmt3(v: &Vector3<f64>) -> String {
    format!("{:>12.5} {:>12.5} {:>12.5}", v.x, v.y, v.z)
}

fn fmt_std(v: &Vector3<f64>) -> String {
    format!("{:>9.2e} {:>9.2e} {:>9.2e}", v.x, v.y, v.z)
}

/// How many exact images each distinct solution has (the mirror, and with pairs (1,k) only the
/// radial duals of legs 2..6 and their combinations with the mirror).
fn images_per_solution(cal: &Calibration) -> usize {
    let images = cal.candidates.iter().filter(|c| c.is_image()).count();
    images / cal.solutions().len().max(1)
}

fn plural(n: usize, one: &'static str, many: &'static str) -> &'static str {
    if n == 1 { one } else { many }
}

/// The human report, section by section.
fn write_report(
    config: &Config,
    m: &Measurements,
    cal: &Calibration,
    out: &mut dyn Write,
) -> io::Result<()> {
    write_problem(config, m, cal, out)?;
    write_stages(cal, out)?;
    write_candidates(cal, out)?;
    write_diagnosis(cal, out)?;
    writeln!(out)?;
    write_best(cal, out)?;
    write_points(cal, out)?;
    writeln!(out)?;
    write_solutions(cal, config.show, out)
}

/// What was calibrated from what: the equations and the unknowns.
fn write_problem(
    config: &Config,
    m: &Measurements,
    cal: &Calibration,
    out: &mut dyn Write,
) -> io::Result<()> {
    writeln!(
        out,
        "calibration of {} from {}",
        config.nominal,
        config.measurements.display()
    )?;
    let offsets = cal.model.n_offsets();
    writeln!(
        out,
        "{} clamped pairs, {} poses: {} {} equations, {} unknowns ({} coordinates{} + {} angles)",
        m.pairs.len(),
        m.n_poses(),
        cal.model.n_residuals(),
        match m.quantity {
            Quantity::Length => "length",
            Quantity::Reading => "reading",
        },
        cal.model.n_params(),
        cal.model.n_coordinates(),
        if offsets > 0 {
            format!(" + {offsets} offsets")
        } else {
            String::new()
        },
        m.n_poses()
    )
}

/// Stage 1 pair by pair, and the branches of stage 2.
fn write_stages(cal: &Calibration, out: &mut dyn Write) -> io::Result<()> {
    for s in &cal.stage1 {
        if s.planes.is_empty() {
            let n: usize = s
                .eliminations
                .iter()
                .flat_map(|e| &e.roots)
                .map(|r| r.multiplicity)
                .sum();
            writeln!(
                out,
                "stage 1 pair {}: {n} roots, {} real candidates",
                s.pair,
                s.candidates().len()
            )?;
        } else {
            writeln!(
                out,
                "stage 1 pair {}: 4 roots on 2 planes ({} real), {} real candidates",
                s.pair,
                s.planes.iter().filter(|p| p.real).count(),
                s.candidates().len()
            )?;
        }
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
    Ok(())
}

/// The warnings, how many candidates there are and how many fit, and σ.
fn write_candidates(cal: &Calibration, out: &mut dyn Write) -> io::Result<()> {
    for w in &cal.warnings {
        writeln!(out, "warning: {w}")?;
    }
    let solutions = cal.solutions().len();
    writeln!(
        out,
        "candidates: {} ({} distinct solution{} and {} exact images: mirror z→−z{})",
        cal.candidates.len(),
        solutions,
        plural(solutions, "", "s"),
        plural(solutions, "its", "their"),
        if images_per_solution(cal) > 1 {
            ", radial duals"
        } else {
            ""
        }
    )?;
    let (ties, alternatives) = (cal.ties(), cal.ties().saturating_sub(1));
    writeln!(
        out,
        "{ties} candidate{} within the noise: {alternatives} exact-fit alternative{} to the best, ranked by distance to the nominal",
        plural(ties, " fits", "s fit"),
        plural(alternatives, "", "s"),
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
    )
}

/// The best candidate: its fit, distance to the nominal, and the nearest different exact fit.
fn write_best(cal: &Calibration, out: &mut dyn Write) -> io::Result<()> {
    let best = cal.best();
    writeln!(
        out,
        "best candidate: rms residual {:.3e} mm, distance to nominal {:.3} mm (RMS {:.3} mm per point, rigidly aligned; {})",
        best.rms,
        best.distance_to_nominal,
        best.rms_distance_to_nominal,
        origin_text(cal, &best.origin)
    )?;
    if let Some(alt) = cal.nearest_alternative {
        writeln!(
            out,
            "nearest different exact fit: rank {}, {:.1} mm (RMS per point) from the nominal and {:.1} mm from the best",
            alt.position + 1,
            alt.rms_distance_to_nominal,
            alt.rms_distance_to_best
        )?;
    }
    Ok(())
}

/// The best candidate's points (and offsets) in the home frame with their σ, and its angles.
fn write_points(cal: &Calibration, out: &mut dyn Write) -> io::Result<()> {
    let best = cal.best();
    let std = cal.best_std();
    writeln!(
        out,
        "home frame (origin b1, x towards b2, b3 in the xy-plane), mm:"
    )?;
    writeln!(
        out,
        "  {:<4} {:>12} {:>12} {:>12}   {:>9} {:>9} {:>9}",
        "", "x", "y", "z", "σx", "σy", "σz"
    )?;
    for leg in Leg::ALL {
        let j = leg.index();
        match &std.base[j] {
            Some(s) => writeln!(
                out,
                "  a{:<3} {}   {}",
                leg,
                fmt3(&best.geometry.base[j]),
                fmt_std(s)
            )?,
            None => writeln!(out, "  a{leg:<3} not identified (leg {leg} never moves)")?,
        }
    }
    for leg in Leg::ALL {
        let j = leg.index();
        writeln!(
            out,
            "  b{:<3} {}   {}",
            leg,
            fmt3(&best.geometry.platform[j]),
            fmt_std(&std.platform[j])
        )?;
    }
    if cal.model.n_offsets() > 0 {
        for leg in Leg::ALL {
            let j = leg.index();
            match (std.offsets[j], best.geometry.offsets) {
                (Some(s), Some(o)) => writeln!(out, "  ρ{leg:<3} {:>12.5}   σ {s:.2e}", o[j])?,
                _ => writeln!(out, "  ρ{leg:<3} not identified (leg {leg} never moves)")?,
            }
        }
    }
    writeln!(
        out,
        "  rms σ: base {:.3e} mm, platform {:.3e} mm{}; Jacobian rank {}/{}",
        std.rms_base(),
        std.rms_platform(),
        std.rms_offsets()
            .map_or(String::new(), |s| format!(", offsets {s:.3e} mm")),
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
    Ok(())
}

/// The distinct solutions (up to `2 show`) and the nearest exact images (up to `show`).
fn write_solutions(cal: &Calibration, show: usize, out: &mut dyn Write) -> io::Result<()> {
    let n_images = images_per_solution(cal);
    if n_images > 1 {
        writeln!(
            out,
            "distinct solutions (each with {n_images} exact images: the mirror z→−z and the radial duals):"
        )?;
    } else {
        writeln!(
            out,
            "distinct solutions (each with its exact image: the mirror z→−z):"
        )?;
    }
    writeln!(
        out,
        "  {:>4}  {:>11}  {:>12}  {:<7}  origin",
        "rank", "rms (mm)", "to nominal", "fits"
    )?;
    for &i in cal.solutions().iter().take(2 * show.max(1)) {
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
        .filter(|(_, c)| c.ties_best && c.is_image())
        .take(show)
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

/// One reading in the report's words.
fn reading_text(s: &Suspect) -> String {
    match (s.pair, s.pose) {
        (Some(p), Some(i)) => format!("pair {} pose {} leg {}", p.label(), i + 1, s.leg),
        _ => format!("home leg {}", s.leg),
    }
}

/// The outlier test, the χ² test and the readings the fit agrees with least.
fn write_diagnosis(cal: &Calibration, out: &mut dyn Write) -> io::Result<()> {
    let d = &cal.diagnosis;
    let t = &d.outlier_test;
    writeln!(
        out,
        "outlier test ({}): a reading is flagged when |normalised residual| > {:.2} (false-alarm rate {} per calibration over {} readings)",
        match t.sigma {
            SigmaSource::Given => "w-test, σ given",
            SigmaSource::Estimated => "τ-test, σ estimated",
        },
        t.threshold,
        t.false_alarm_rate,
        t.tested
    )?;
    if let Some(chi) = &d.chi_square {
        writeln!(
            out,
            "χ² test of the residual against σ: SSR/σ² = {} with {} degrees of freedom (RMS residual {:.2}σ), limit {} ({})",
            platform_model::Num(chi.statistic),
            chi.dof,
            chi.ratio(),
            platform_model::Num(chi.limit),
            if chi.contradicts() {
                "CONTRADICTS σ"
            } else if chi.statistic < chi.lower {
                "far below: σ looks overstated, the uncertainty below is pessimistic"
            } else {
                "consistent"
            }
        )?;
    }
    let sys = &d.systematic;
    writeln!(
        out,
        "systematic-fault tests: {} patterns (steps, scale, backlash, drift), |statistic| > {:.2} significant (false-alarm rate {} per calibration){}",
        sys.tests,
        sys.threshold,
        sys.false_alarm_rate,
        if sys.patterns.is_empty() {
            ": none found"
        } else {
            ":"
        }
    )?;
    for p in &sys.patterns {
        writeln!(out, "  SYSTEMATIC: {p}")?;
    }
    for s in &cal.rejected {
        writeln!(
            out,
            "  rejected: {:<24} residual {:+.3e} mm, normalised {:+.1}",
            reading_text(s),
            s.residual_mm,
            s.normalized
        )?;
    }
    writeln!(out, "suspect readings (largest normalised residuals):")?;
    for s in d.suspects.iter().take(5.max(d.outliers().len())) {
        writeln!(
            out,
            "  {:<24} residual {:+.3e} mm, normalised {:+6.1}{}",
            reading_text(s),
            s.residual_mm,
            s.normalized,
            if s.normalized.abs() > t.threshold {
                "  FLAGGED"
            } else {
                ""
            }
        )?;
    }
    Ok(())
}

/// The best candidate as a robot file in the nominal's frames.
fn robot_file(
    cal: &Calibration,
    nominal: &Geometry,
    best_user: &Geometry,
    m_path: &str,
    provenance: Option<Provenance>,
) -> String {
    let not_identified = cal.not_identified();
    let mut lines = vec![
        format!(
            "calibrated by gough-calib {} from {}",
            env!("CARGO_PKG_VERSION"),
            m_path
        ),
        format!(
            "rms residual {:.3e} mm; distance to nominal {:.3} mm",
            cal.best().rms,
            cal.best().distance_to_nominal
        ),
    ];
    if !not_identified.is_empty() {
        lines.push(format!(
            "{} NOT identified by these pairs: kept from the nominal",
            not_identified.join(", ")
        ));
        if not_identified.iter().any(|k| k.starts_with("base")) {
            lines.push(
                "(a base point kept from the nominal is moved along its leg onto the measured home length)"
                    .to_string(),
            );
        }
    }
    lines.push(format!(
        "frames: identified base points aligned to nominal `{}`, platform points to its platform frame",
        nominal.name()
    ));
    let refs: Vec<&str> = lines.iter().map(String::as_str).collect();
    let file = platform_model::RobotFile {
        geometry: best_user.clone(),
        not_identified,
        provenance,
    };
    platform_model::write_robot_file(&file, &refs)
}
