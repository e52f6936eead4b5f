//! The paper's experiment reproduced, and the full model of a real hexapod beside it.
//!
//! The paper (Daney, IFToMM 1999) calibrates INRIA's "Left-Hand" robot, whose geometry is not
//! published, with poses it does not give. [`paper_experiment`] runs the same experiment — pairs
//! (1,2)..(1,5), four poses each, uniform length noise of amplitude 1 µm — on any truth and
//! nominal (`gough-calib demo`: the hexapod of Nategh & Agheli, IJMTM 2009, their identified
//! geometry as the truth, their design geometry as the nominal).
//!
//! [`full_model_experiment`] is the full model (method.md §7): the same truth with its leg
//! offsets, sensor readings, six pairs (the paper's and (2,3), (4,5)), every one of the 36
//! parameters — beside what the paper's protocol gives when the offsets are wrongly taken as the
//! nominal's.

use platform_model::{
    Geometry, ModelError, Noise, Protocol, Quantity, REFERENCE_ANGLES_DEG, simulate,
};
use serde::Serialize;

use super::{
    Errors, Parallelism, ParallelismError, Summary, TrialFailure, cramer_rao, point_errors,
    run_trials, trial,
};
use crate::calibrate::{CalibrationOptions, calibrate, calibrate_unchecked};
use crate::error::SolveError;

/// The pose angles of the demo (degrees): a four-pose spread like method.md's ±60° case. The paper
/// does not give its poses.
pub const DEMO_ANGLES: [f64; 4] = REFERENCE_ANGLES_DEG;
/// Noise amplitude of the paper's noisy case (mm).
pub const PAPER_NOISE: f64 = 0.001;
/// The paper's figures (mm): base and platform errors without noise and with 1 µm noise.
pub const PAPER_FIGURES: [[f64; 2]; 2] = [[1.2e-10, 1.8e-11], [0.191, 0.035]];
/// The first seed of the Monte-Carlo trials (seed 1 is the one run shown beside them).
const FIRST_TRIAL_SEED: u64 = 1000;

/// Options of [`demo`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DemoOptions {
    /// Monte-Carlo trials of each noisy experiment.
    pub trials: u64,
    /// Threads of the trials.
    pub parallelism: Parallelism,
}

impl Default for DemoOptions {
    fn default() -> Self {
        DemoOptions {
            trials: 200,
            parallelism: Parallelism::AllCores,
        }
    }
}

/// Why the demo could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DemoError {
    /// A simulation, or a robot's home frame.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A calibration that must succeed did not.
    #[error(transparent)]
    Calibration(#[from] SolveError),
    /// A single trial that must succeed did not.
    #[error(transparent)]
    Trial(#[from] TrialFailure),
    /// The full model needs the nominal's offsets.
    #[error("the nominal has no offsets")]
    NoOffsets,
    /// The full-model calibration left these robot-file keys at the nominal's values.
    #[error("the calibration did not identify {}", .0.join(", "))]
    NotIdentified(Vec<String>),
    /// The threads could not start.
    #[error(transparent)]
    Parallelism(#[from] ParallelismError),
}

/// The paper's experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
    pub monte_carlo: Summary,
    /// Cramér–Rao RMS σ of the same experiment.
    pub cramer_rao: Errors,
}

/// The full model of the real robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FullModelResult {
    /// Noise-free, six pairs of readings: RMS errors (all 36 parameters).
    pub noise_free: Errors,
    /// 1 µm: one run (seed 1).
    pub one_run: Errors,
    /// 1 µm: Monte Carlo.
    pub monte_carlo: Summary,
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
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Demo {
    /// The paper's experiment.
    pub paper: PaperResult,
    /// The full model.
    pub full_model: FullModelResult,
    /// The full model's calibration at 1 µm, seed 1 (the best candidate in the nominal's frames,
    /// named `calibrated`): the model whose pose accuracy the demo shows beside the nominal's.
    #[serde(skip)]
    pub calibrated: Geometry,
}

/// `demo --json` (docs/formats.md): the robots, the protocol, the paper's figures, [`Demo`], and
/// the pose accuracy of the nominal and the calibrated model (`P`: forward kinematics' report of
/// it; a parameter, so that this crate does not depend on forward kinematics).
#[derive(Debug, Clone, Serialize)]
pub struct DemoReport<'a, P> {
    /// The truth and the nominal, as named.
    pub robot: [&'a str; 2],
    /// [`DEMO_ANGLES`].
    pub angles_deg: [f64; 4],
    /// [`PAPER_NOISE`].
    pub noise_amplitude_mm: f64,
    /// [`PAPER_FIGURES`].
    pub paper_figures: [[f64; 2]; 2],
    /// What the demo measured.
    #[serde(flatten)]
    pub result: &'a Demo,
    /// The pose accuracy of the nominal and of [`Demo::calibrated`].
    pub pose_accuracy: P,
}

impl<'a, P> DemoReport<'a, P> {
    /// The report of `result` on the robots named `truth` and `nominal`.
    pub fn new(result: &'a Demo, truth: &'a str, nominal: &'a str, pose_accuracy: P) -> Self {
        DemoReport {
            robot: [truth, nominal],
            angles_deg: DEMO_ANGLES,
            noise_amplitude_mm: PAPER_NOISE,
            paper_figures: PAPER_FIGURES,
            result,
            pose_accuracy,
        }
    }
}

fn paper_noise() -> Noise {
    Noise::Uniform {
        amplitude: PAPER_NOISE,
    }
}

/// Monte Carlo of `protocol(seed)` over `trials` seeds from [`FIRST_TRIAL_SEED`], σ estimated.
fn monte_carlo(
    truth: &Geometry,
    nominal: &Geometry,
    protocol: impl Fn(u64) -> Protocol + Sync,
    opts: &DemoOptions,
) -> Result<Summary, ParallelismError> {
    let calibration = CalibrationOptions::default();
    let outcomes = run_trials(opts.trials as usize, opts.parallelism, &|| {}, |s| {
        trial(
            truth,
            nominal,
            &protocol(FIRST_TRIAL_SEED + s as u64),
            &calibration,
        )
    })?;
    Ok(Summary::of(&outcomes))
}

/// One trial, which must succeed.
fn one_run(truth: &Geometry, nominal: &Geometry, p: &Protocol) -> Result<Errors, DemoError> {
    let o = trial(truth, nominal, p, &CalibrationOptions::default());
    match o.failure {
        Some(f) => Err(f.into()),
        None => Ok(Errors::of(&o)),
    }
}

/// The paper's experiment on `truth` from `nominal`: noise-free (the errors, and the exact-fit
/// alternatives), one noisy run, Monte Carlo, and the Cramér–Rao bound.
pub fn paper_experiment(
    truth: &Geometry,
    nominal: &Geometry,
    opts: &DemoOptions,
) -> Result<PaperResult, DemoError> {
    let t = truth.in_home_frame()?;
    let sim = simulate(truth, &Protocol::paper(&DEMO_ANGLES, Noise::None, 0))?;
    let cal = calibrate(nominal, &sim.measurements, &CalibrationOptions::default())?;
    let (eb, ep, mx) = point_errors(&cal.best().geometry, &t, cal.model.identified_legs());
    let other = cal
        .solutions()
        .iter()
        .map(|&i| &cal.candidates[i])
        .filter(|c| c.ties_best)
        .map(|c| c.distance_to_nominal)
        .filter(|d| (d - cal.best().distance_to_nominal).abs() > 1.0)
        .reduce(f64::min);
    let noisy = Protocol::paper(&DEMO_ANGLES, paper_noise(), 1);
    let crb = cramer_rao(truth, &noisy, PAPER_NOISE / 3f64.sqrt())?;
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
            |s| Protocol::paper(&DEMO_ANGLES, paper_noise(), s),
            opts,
        )?,
        cramer_rao: Errors::bound(&crb),
    })
}

/// The full model on `truth` (which must carry offsets) from `nominal` (likewise): six pairs of
/// readings noise-free, one noisy run, Monte Carlo, the bound; and the paper's pairs with the
/// offsets wrongly taken as the nominal's.
pub fn full_model_experiment(
    truth: &Geometry,
    nominal: &Geometry,
    opts: &DemoOptions,
) -> Result<FullModelResult, DemoError> {
    let six = |noise, seed| Protocol::full_model(&DEMO_ANGLES, noise, seed);
    let exact = one_run(truth, nominal, &six(Noise::None, 0))?;
    let crb = cramer_rao(truth, &six(paper_noise(), 1), PAPER_NOISE / 3f64.sqrt())?;
    let wrong = offsets_taken_as_nominal(truth, nominal)?;
    let t = truth.in_home_frame()?;
    let (wb, wp, _) = point_errors(&wrong.best().geometry, &t, wrong.model.identified_legs());
    Ok(FullModelResult {
        noise_free: exact,
        one_run: one_run(truth, nominal, &six(paper_noise(), 1))?,
        monte_carlo: monte_carlo(truth, nominal, |s| six(paper_noise(), s), opts)?,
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

/// The paper's pairs recorded as readings, turned into lengths with the nominal's offsets
/// (offsets.md §1) and calibrated as lengths: the calibration is kept even when refused.
fn offsets_taken_as_nominal(
    truth: &Geometry,
    nominal: &Geometry,
) -> Result<crate::Calibration, DemoError> {
    let readings = Protocol::paper(&DEMO_ANGLES, Noise::None, 0).recording_readings();
    let mut m = simulate(truth, &readings)?.measurements;
    let rho = nominal.offsets().ok_or(DemoError::NoOffsets)?;
    m.quantity = Quantity::Length;
    m.home = std::array::from_fn(|j| m.home[j] + rho[j]);
    for pm in &mut m.pairs {
        for row in &mut pm.poses {
            *row = std::array::from_fn(|j| row[j] + rho[j]);
        }
    }
    Ok(calibrate_unchecked(
        nominal,
        &m,
        &CalibrationOptions::default(),
    )?)
}

/// The full model of `truth` — [`Protocol::full_model`] at `angles_deg`, sensor readings with
/// uniform noise of half-width `noise_mm` (none at 0) and `seed`, every offset an unknown —
/// calibrated from `nominal`: the best candidate in the nominal's frames, named `calibrated`.
/// Refused when it does not identify every point and offset (pairs that move leg 1 identify a₁,
/// offsets.md §2).
///
/// ```
/// use calib_solver::montecarlo::{DEMO_ANGLES, full_model_calibration};
/// let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
/// let nominal = platform_model::builtin("nategh-agheli-2009").unwrap();
/// let c = full_model_calibration(&truth, &nominal, &DEMO_ANGLES, 0.0, 1).unwrap();
/// let (t, n) = (truth.in_home_frame().unwrap(), c.in_home_frame().unwrap());
/// assert!((t.base[0] - n.base[0]).norm() < 1e-6);
/// assert!((truth.offsets().unwrap()[0] - c.offsets().unwrap()[0]).abs() < 1e-6);
/// ```
pub fn full_model_calibration(
    truth: &Geometry,
    nominal: &Geometry,
    angles_deg: &[f64],
    noise_mm: f64,
    seed: u64,
) -> Result<Geometry, DemoError> {
    let noise = if noise_mm > 0.0 {
        Noise::Uniform {
            amplitude: noise_mm,
        }
    } else {
        Noise::None
    };
    let sim = simulate(truth, &Protocol::full_model(angles_deg, noise, seed))?;
    let cal = calibrate(nominal, &sim.measurements, &CalibrationOptions::default())?;
    if !cal.not_identified().is_empty() {
        return Err(DemoError::NotIdentified(cal.not_identified()));
    }
    Ok(cal.best_in_user_frames(nominal, "calibrated")?)
}

/// Both experiments on `truth` from `nominal`, and the full model's calibrated model (1 µm,
/// seed 1).
pub fn demo(truth: &Geometry, nominal: &Geometry, opts: &DemoOptions) -> Result<Demo, DemoError> {
    Ok(Demo {
        paper: paper_experiment(truth, nominal, opts)?,
        full_model: full_model_experiment(truth, nominal, opts)?,
        calibrated: full_model_calibration(truth, nominal, &DEMO_ANGLES, PAPER_NOISE, 1)?,
    })
}
