//! `gough-calib demo`: the paper's experiment reproduced on the built-in robot, and the full
//! model of a real hexapod, in one command.
//!
//! The paper (Daney, IFToMM 1999) calibrates INRIA's "Left-Hand" robot, whose geometry is not
//! published, with poses it does not give. The demo runs the same experiment — pairs (1,2)..(1,5),
//! four poses each, uniform length noise of amplitude 1 µm — on the hexapod of Nategh & Agheli
//! (IJMTM 2009): their identified geometry is the truth, their design geometry the nominal.
//!
//! Then the full model (`shared/design/offsets.md`): the same truth with its identified leg
//! offsets, sensor readings, six pairs (the paper's and (2,3), (4,5)), every one of the 36
//! parameters — beside what the paper's protocol gives when the offsets are wrongly taken as the
//! nominal's.

use std::io::Write;

use calib_solver::montecarlo::{TrialOutcome, cramer_rao, point_errors, trial};
use calib_solver::stage3::PointStd;
use calib_solver::{CalibrationOptions, calibrate};
use platform_model::{
    Geometry, Noise, Protocol, Quantity, REFERENCE_ANGLES_DEG, builtin, simulate,
};
use rayon::prelude::*;
use serde::Serialize;

use crate::args::DemoArgs;
use crate::error::CliError;
use crate::json;

/// The pose angles of the demo (degrees): a four-pose spread like method.md's ±60° case. The paper
/// does not give its poses.
pub const DEMO_ANGLES: [f64; 4] = REFERENCE_ANGLES_DEG;
/// Noise amplitude of the paper's noisy case (mm).
pub const PAPER_NOISE: f64 = 0.001;
/// The paper's figures (mm): base and platform errors without noise and with 1 µm noise.
pub const PAPER: [[f64; 2]; 2] = [[1.2e-10, 1.8e-11], [0.191, 0.035]];

/// RMS errors of one calibration or over trials (mm): base points, platform points, offsets
/// (`None` where not estimated).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Errors {
    /// RMS over the identified base points.
    pub base: f64,
    /// RMS over b₂..b₆.
    pub platform: f64,
    /// RMS over the estimated offsets.
    pub offsets: Option<f64>,
}

impl Errors {
    fn of(o: &TrialOutcome) -> Self {
        Errors {
            base: o.rms_base_error,
            platform: o.rms_platform_error,
            offsets: o.rms_offset_error.is_finite().then_some(o.rms_offset_error),
        }
    }
    fn bound(s: &PointStd) -> Self {
        Errors {
            base: s.rms_base(),
            platform: s.rms_platform(),
            offsets: s.rms_offsets(),
        }
    }
    /// RMS over trials of the per-trial RMS errors.
    fn monte_carlo(ok: &[&TrialOutcome]) -> Self {
        let n = ok.len().max(1) as f64;
        let rms = |f: &dyn Fn(&TrialOutcome) -> f64| {
            (ok.iter().map(|o| f(o).powi(2)).sum::<f64>() / n).sqrt()
        };
        let offsets = rms(&|o| o.rms_offset_error);
        Errors {
            base: rms(&|o| o.rms_base_error),
            platform: rms(&|o| o.rms_platform_error),
            offsets: offsets.is_finite().then_some(offsets),
        }
    }
}

/// A Monte-Carlo run: the RMS errors, the trials and how many failed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MonteCarlo {
    /// RMS over the successful trials of their RMS errors.
    pub errors: Errors,
    /// Trials run.
    pub trials: u64,
    /// Trials that failed.
    pub failed: usize,
}

/// The paper's experiment.
#[derive(Debug, Clone, Serialize)]
pub struct PaperResult {
    /// Noise-free: RMS base and platform errors (mm).
    pub noise_free: Errors,
    /// Noise-free: the largest point error (mm).
    pub noise_free_max_mm: f64,
    /// Noise-free: exact-fit alternatives to the best.
    pub exact_fit_alternatives: usize,
    /// Noise-free: distance of the best to the nominal (mm).
    pub best_distance_to_nominal_mm: f64,
    /// Noise-free: distance to the nominal of the next genuinely different exact fit (mm).
    pub next_different_exact_fit_distance_mm: Option<f64>,
    /// 1 µm: one run (seed 1).
    pub one_run: Errors,
    /// 1 µm: Monte Carlo.
    pub monte_carlo: MonteCarlo,
    /// Cramér–Rao RMS σ of the same experiment.
    pub cramer_rao: Errors,
}

/// The full model of the real robot.
#[derive(Debug, Clone, Serialize)]
pub struct FullModelResult {
    /// Noise-free, six pairs of readings: RMS errors (all 36 parameters).
    pub noise_free: Errors,
    /// 1 µm: one run (seed 1).
    pub one_run: Errors,
    /// 1 µm: Monte Carlo.
    pub monte_carlo: MonteCarlo,
    /// Cramér–Rao RMS σ of the six-pair experiment.
    pub cramer_rao: Errors,
    /// The paper's pairs with the offsets wrongly taken as the nominal's (readings turned into
    /// lengths with them), noise-free: what unknown offsets cost when ignored.
    pub offsets_taken_as_nominal: Errors,
    /// Its RMS residual (mm): it looks like noise.
    pub offsets_taken_as_nominal_rms_residual_mm: f64,
    /// Whether the calibration refuses that fit (the outlier test sees the model error), and why.
    pub offsets_taken_as_nominal_refused: Option<String>,
}

/// Everything the demo measured.
#[derive(Debug, Clone, Serialize)]
pub struct DemoResult {
    /// The paper's experiment.
    pub paper: PaperResult,
    /// The full model.
    pub full_model: FullModelResult,
}

fn no_solution(e: &dyn std::fmt::Display) -> CliError {
    CliError::NoSolution {
        reason: e.to_string(),
    }
}

/// Monte Carlo of `protocol(seed)` over `trials` seeds, in parallel.
fn monte_carlo(
    truth: &Geometry,
    nominal: &Geometry,
    protocol: impl Fn(u64) -> Protocol + Sync,
    trials: u64,
) -> MonteCarlo {
    let opts = CalibrationOptions::default();
    let outcomes: Vec<TrialOutcome> = (0..trials)
        .into_par_iter()
        .map(|s| trial(truth, nominal, &protocol(1000 + s), &opts))
        .collect();
    let ok: Vec<&TrialOutcome> = outcomes.iter().filter(|o| o.failure.is_none()).collect();
    MonteCarlo {
        errors: Errors::monte_carlo(&ok),
        trials,
        failed: outcomes.len() - ok.len(),
    }
}

/// One noisy run (seed 1), which must succeed.
fn one_run(truth: &Geometry, nominal: &Geometry, p: &Protocol) -> Result<Errors, CliError> {
    let o = trial(truth, nominal, p, &CalibrationOptions::default());
    match &o.failure {
        Some(f) => Err(CliError::NoSolution {
            reason: f.to_string(),
        }),
        None => Ok(Errors::of(&o)),
    }
}

fn paper(truth: &Geometry, nominal: &Geometry, trials: u64) -> Result<PaperResult, CliError> {
    let t = truth.in_home_frame().map_err(|e| no_solution(&e))?;
    let opts = CalibrationOptions::default();
    let sim = simulate(truth, &Protocol::paper(&DEMO_ANGLES, Noise::None, 0))
        .map_err(|e| no_solution(&e))?;
    let cal = calibrate(nominal, &sim.measurements, &opts).map_err(|e| no_solution(&e))?;
    let (eb, ep, mx) = point_errors(&cal.best().geometry, &t, cal.model.identified_legs());
    let other = cal
        .solutions()
        .iter()
        .map(|&i| &cal.candidates[i])
        .filter(|c| c.ties_best)
        .map(|c| c.distance_to_nominal)
        .filter(|d| (d - cal.best().distance_to_nominal).abs() > 1.0)
        .reduce(f64::min);
    let noise = Noise::Uniform {
        amplitude: PAPER_NOISE,
    };
    let noisy = Protocol::paper(&DEMO_ANGLES, noise, 1);
    let crb = cramer_rao(truth, &noisy, PAPER_NOISE / 3f64.sqrt()).map_err(|e| no_solution(&e))?;
    Ok(PaperResult {
        noise_free: Errors {
            base: eb,
            platform: ep,
            offsets: None,
        },
        noise_free_max_mm: mx,
        exact_fit_alternatives: cal.ties().saturating_sub(1),
        best_distance_to_nominal_mm: cal.best().distance_to_nominal,
        next_different_exact_fit_distance_mm: other,
        one_run: one_run(truth, nominal, &noisy)?,
        monte_carlo: monte_carlo(
            truth,
            nominal,
            |s| Protocol::paper(&DEMO_ANGLES, noise, s),
            trials,
        ),
        cramer_rao: Errors::bound(&crb),
    })
}

fn full_model(
    truth: &Geometry,
    nominal: &Geometry,
    trials: u64,
) -> Result<FullModelResult, CliError> {
    let noise = Noise::Uniform {
        amplitude: PAPER_NOISE,
    };
    let six = |noise, seed| Protocol::full_model(&DEMO_ANGLES, noise, seed);
    let exact = one_run(truth, nominal, &six(Noise::None, 0))?;
    let crb = cramer_rao(truth, &six(noise, 1), PAPER_NOISE / 3f64.sqrt())
        .map_err(|e| no_solution(&e))?;
    // the paper's pairs, readings turned into lengths with the nominal offsets (offsets.md §1)
    let readings = Protocol::paper(&DEMO_ANGLES, Noise::None, 0).recording_readings();
    let mut m = simulate(truth, &readings)
        .map_err(|e| no_solution(&e))?
        .measurements;
    let rho = nominal.offsets().ok_or_else(|| CliError::NoSolution {
        reason: "the built-in nominal has no offsets".into(),
    })?;
    m.quantity = Quantity::Length;
    m.home = std::array::from_fn(|j| m.home[j] + rho[j]);
    for pm in &mut m.pairs {
        for row in &mut pm.poses {
            *row = std::array::from_fn(|j| row[j] + rho[j]);
        }
    }
    let wrong = calib_solver::calibrate_unchecked(nominal, &m, &CalibrationOptions::default())
        .map_err(|e| no_solution(&e))?;
    let t = truth.in_home_frame().map_err(|e| no_solution(&e))?;
    let (wb, wp, _) = point_errors(&wrong.best().geometry, &t, wrong.model.identified_legs());
    Ok(FullModelResult {
        noise_free: exact,
        one_run: one_run(truth, nominal, &six(noise, 1))?,
        monte_carlo: monte_carlo(truth, nominal, |s| six(noise, s), trials),
        cramer_rao: Errors::bound(&crb),
        offsets_taken_as_nominal: Errors {
            base: wb,
            platform: wp,
            offsets: None,
        },
        offsets_taken_as_nominal_rms_residual_mm: wrong.best().rms,
        offsets_taken_as_nominal_refused: wrong.check().err().map(|e| e.to_string()),
    })
}

/// Runs both experiments.
pub fn compute(trials: u64) -> Result<DemoResult, CliError> {
    let truth = builtin("nategh-agheli-2009-measured")
        .map_err(|e| CliError::input("builtin:nategh-agheli-2009-measured", e))?;
    let nominal = builtin("nategh-agheli-2009")
        .map_err(|e| CliError::input("builtin:nategh-agheli-2009", e))?;
    Ok(DemoResult {
        paper: paper(&truth, &nominal, trials)?,
        full_model: full_model(&truth, &nominal, trials)?,
    })
}

/// The JSON of `demo --json`.
#[derive(Debug, Serialize)]
struct DemoReport<'a> {
    robot: [&'static str; 2],
    angles_deg: [f64; 4],
    noise_amplitude_mm: f64,
    paper_figures: [[f64; 2]; 2],
    #[serde(flatten)]
    result: &'a DemoResult,
    /// `accuracy --json` of the nominal and the full-model calibration (the text's last lines).
    pose_accuracy: serde_json::Value,
}

/// A table of errors: a label column and base, platform, offsets.
struct Table<'a> {
    out: &'a mut dyn Write,
}

impl Table<'_> {
    fn line(&mut self, s: &str) -> Result<(), CliError> {
        writeln!(self.out, "{s}").map_err(CliError::Stdout)
    }
    fn head(&mut self, title: &str, offsets: bool) -> Result<(), CliError> {
        let last = if offsets { "offsets" } else { "" };
        self.line(&format!(
            "{title:<52} {:>12} {:>12} {:>10}",
            "base", "platform", last
        ))
    }
    fn row(&mut self, label: &str, e: Errors, digits: usize) -> Result<(), CliError> {
        let f = |x: f64| {
            if x != 0.0 && x.abs() < 1e-3 {
                format!("{x:.1e}")
            } else {
                format!("{x:.digits$}")
            }
        };
        let o = e.offsets.map_or(String::from("–"), f);
        self.line(&format!(
            "{label:<52} {:>12} {:>12} {:>10}",
            f(e.base),
            f(e.platform),
            o
        ))
    }
}

fn paper_errors(p: [f64; 2]) -> Errors {
    Errors {
        base: p[0],
        platform: p[1],
        offsets: None,
    }
}

/// Runs `demo`.
pub fn run(args: &DemoArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if args.trials == 0 {
        // the Monte-Carlo rows would be statistics of nothing
        return Err(CliError::Usage("--trials must be at least 1".into()));
    }
    let start = std::time::Instant::now();
    let r = compute(args.trials)?;
    let accuracy = crate::commands::accuracy::calibrated_vs_nominal(&DEMO_ANGLES, PAPER_NOISE, 1)?;
    if args.json {
        let v = DemoReport {
            robot: [
                "builtin:nategh-agheli-2009-measured",
                "builtin:nategh-agheli-2009",
            ],
            angles_deg: DEMO_ANGLES,
            noise_amplitude_mm: PAPER_NOISE,
            paper_figures: PAPER,
            result: &r,
            pose_accuracy: crate::commands::accuracy::report_json(
                &accuracy,
                "builtin:nategh-agheli-2009-measured",
            ),
        };
        return out
            .write_all(json::to_text(&v).as_bytes())
            .map_err(CliError::Stdout);
    }
    let (p, f) = (&r.paper, &r.full_model);
    let mut t = Table { out };
    t.line("Self-calibration of a Gough platform from its leg lengths (Daney, IFToMM 1999), reproduced.")?;
    t.line("The paper's robot (INRIA's Left-Hand) has no published geometry and the paper gives no poses, so this")?;
    t.line("comparison is on another robot: the hexapod machine tool of Nategh & Agheli (IJMTM 2009), their")?;
    t.line("identified geometry as the truth and their design geometry as the nominal (errors up to ~5 mm).")?;
    t.line(&format!(
        "Protocol: clamped pairs (1,2)..(1,5), 4 poses each at {DEMO_ANGLES:?} degrees; 5 home + 64 pose lengths."
    ))?;
    t.line("")?;
    t.head("error on attachment points (mm)", false)?;
    t.row("paper, no noise (Left-Hand)", paper_errors(PAPER[0]), 1)?;
    t.row("ours, no noise (RMS over points)", p.noise_free, 1)?;
    t.row(
        "paper, 1 µm uniform noise (Left-Hand)",
        paper_errors(PAPER[1]),
        3,
    )?;
    t.row(
        "ours, 1 µm, one run (seed 1, RMS over points)",
        p.one_run,
        4,
    )?;
    let mc = format!(
        "ours, 1 µm, RMS over {} Monte-Carlo trials",
        p.monte_carlo.trials
    );
    t.row(&mc, p.monte_carlo.errors, 4)?;
    t.row("Cramér–Rao bound, same experiment (RMS σ)", p.cramer_rao, 4)?;
    t.line("")?;
    t.line(&format!(
        "Efficiency: our Monte-Carlo error is {:.2}× (base) and {:.2}× (platform) the Cramér–Rao bound.",
        p.monte_carlo.errors.base / p.cramer_rao.base,
        p.monte_carlo.errors.platform / p.cramer_rao.platform
    ))?;
    t.line(&format!(
        "Ambiguity: noise-free, {} other candidates fit the lengths exactly (mirror images, radial duals{}); the",
        p.exact_fit_alternatives,
        if p.next_different_exact_fit_distance_mm.is_some() {
            " and a second genuinely different robot"
        } else {
            ""
        }
    ))?;
    t.line(&format!(
        "nominal picks the truth: {:.1} mm from it{}.",
        p.best_distance_to_nominal_mm,
        p.next_different_exact_fit_distance_mm
            .map_or(String::new(), |d| format!(
                ", the next different exact fit {d:.0} mm"
            ))
    ))?;
    t.line("The paper's noisy figures are within a factor of a few of our bound on a different robot and unknown")?;
    t.line("poses: consistent with an efficient estimator at wide angles (docs/results.md §4, the bound against the angles).")?;
    t.line("")?;
    t.line("The real robot: its sensors read length − offset, and its offsets (Nategh & Agheli's identified values,")?;
    t.line("up to 4.4 mm from the nominal 604.8652 mm) are unknowns too. Six pairs, (1,2)..(1,5), (2,3), (4,5), four")?;
    t.line(&format!(
        "poses each at {DEMO_ANGLES:?} degrees, readings: every one of the 36 parameters in the home frame."
    ))?;
    t.line("")?;
    t.head("error (mm, RMS)", true)?;
    t.row("six pairs of readings, no noise", f.noise_free, 1)?;
    t.row(
        "six pairs of readings, 1 µm, one run (seed 1)",
        f.one_run,
        4,
    )?;
    let mc = format!(
        "six pairs of readings, 1 µm, RMS over {} trials",
        f.monte_carlo.trials
    );
    t.row(&mc, f.monte_carlo.errors, 4)?;
    t.row("Cramér–Rao bound, six pairs (RMS σ)", f.cramer_rao, 4)?;
    t.row(
        "paper's pairs, offsets taken as nominal, no noise",
        f.offsets_taken_as_nominal,
        3,
    )?;
    t.line("")?;
    t.line(&format!(
        "Taking the offsets as nominal leaves an RMS residual of {:.1e} mm, which would pass for sensor noise,",
        f.offsets_taken_as_nominal_rms_residual_mm
    ))?;
    t.line(&format!(
        "while the base points are {:.2} mm wrong: that is what unknown offsets cost{}",
        f.offsets_taken_as_nominal.base,
        if f.offsets_taken_as_nominal_refused.is_some() {
            " (calibrate refuses that"
        } else {
            "."
        }
    ))?;
    if f.offsets_taken_as_nominal_refused.is_some() {
        t.line("fit: its normalised residuals flag readings that no noise explains).")?;
    }
    t.line(&format!(
        "Calibrated as unknowns, the offsets are found to {:.3} mm ({:.2}× the bound).",
        f.monte_carlo.errors.offsets.unwrap_or(f64::NAN),
        f.monte_carlo.errors.offsets.unwrap_or(f64::NAN) / f.cramer_rao.offsets.unwrap_or(f64::NAN)
    ))?;
    for (name, m) in [("paper", &p.monte_carlo), ("full-model", &f.monte_carlo)] {
        if m.failed > 0 {
            t.line(&format!(
                "warning: {} of {} {name} trials failed",
                m.failed, m.trials
            ))?;
        }
    }
    for line in crate::commands::accuracy::demo_lines(&accuracy) {
        t.line(&line)?;
    }
    t.line(&format!("({:.1} s)", start.elapsed().as_secs_f64()))
}
