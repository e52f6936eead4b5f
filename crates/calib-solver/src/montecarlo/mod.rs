//! Monte-Carlo accuracy of the whole calibration against a planted truth, and the Cramér–Rao
//! bound of the same experiment.
//!
//! A **trial** ([`trial`]) simulates a session on a known truth with its noise and seed,
//! calibrates it from the nominal and compares the best candidate with the truth in the home
//! frame (RMS over the identified base points, over b₂..b₆, over the estimated offsets). Over
//! trials, the figure of merit is the RMS of the per-trial RMS errors ([`Errors::over`]), to set
//! against the Cramér–Rao RMS σ of the same experiment at the truth ([`cramer_rao`], [`Errors::bound`]):
//!
//! ```text
//! e_t = √(mean_j |â_j − a_j|²)   (trial t),     e = √(mean_t e_t²)   vs   √(mean_j tr Σ_j),
//! Σ = σ² (JᵀJ)⁻¹ at the truth.
//! ```
//!
//! An efficient estimator has e ≈ the bound. Trials are independent and run in parallel
//! ([`run_trials`], on rayon's pool or one of a given size: [`Parallelism`]); the result does not
//! depend on the number of threads. Two studies are built on them: over noise levels
//! ([`study()`]) and the paper's experiment with the full model beside it ([`demo()`]).

mod demo;
mod study;

pub use demo::{
    DEMO_ANGLES, Demo, DemoError, DemoOptions, DemoReport, FullModelResult, PAPER_FIGURES,
    PAPER_NOISE, PaperResult, demo, full_model_calibration,
};
pub use study::{
    ABSURD_NOISE_MM, Level, Study, StudyError, StudyOptions, StudyOptionsError, study,
};

use platform_model::{Geometry, HomeGeometry, Leg, LegSet, ModelError, Noise, Protocol, simulate};
use rayon::prelude::*;
use serde::Serialize;

use crate::calibrate::{CalibrationOptions, calibrate_unchecked};
use crate::error::SolveError;
use crate::model::LengthModel;
use crate::stage3::{PointStd, covariance_std};

/// The distance between corresponding identified points of two home-frame geometries: for every
/// identified base point `(true, |Δa_j|)`, for b₂..b₆ `(false, |Δb_j|)` (b₁ is the origin of both).
pub fn point_distances<'a>(
    a: &'a HomeGeometry,
    b: &'a HomeGeometry,
    identified: LegSet,
) -> impl Iterator<Item = (bool, f64)> + 'a {
    Leg::ALL.into_iter().flat_map(move |leg| {
        let j = leg.index();
        let base = identified
            .contains(leg)
            .then(|| (true, (a.base[j] - b.base[j]).norm()));
        let platform = (leg != Leg::ONE).then(|| (false, (a.platform[j] - b.platform[j]).norm()));
        base.into_iter().chain(platform)
    })
}

/// Errors of a candidate against a known truth (both in the home frame): RMS over the identified
/// base points and over b₂..b₆ of the 3-D point error, and the largest point error.
pub fn point_errors(c: &HomeGeometry, truth: &HomeGeometry, identified: LegSet) -> (f64, f64, f64) {
    let (mut sb, mut nb, mut sp, mut mx) = (0.0, 0, 0.0, 0.0f64);
    for (is_base, d) in point_distances(c, truth, identified) {
        if is_base {
            sb += d * d;
            nb += 1;
        } else {
            sp += d * d;
        }
        mx = mx.max(d);
    }
    ((sb / nb.max(1) as f64).sqrt(), (sp / 5.0).sqrt(), mx)
}

/// RMS error over the estimated offsets of a candidate against a known truth (NaN when no offset
/// is estimated).
pub fn offset_error(c: &HomeGeometry, truth: &HomeGeometry, model: &LengthModel) -> f64 {
    let (Some(co), Some(to)) = (c.offsets, truth.offsets) else {
        return f64::NAN;
    };
    let e: Vec<f64> = Leg::ALL
        .iter()
        .filter(|l| model.offset_index(**l).is_some())
        .map(|l| (co[l.index()] - to[l.index()]).powi(2))
        .collect();
    if e.is_empty() {
        f64::NAN
    } else {
        (e.iter().sum::<f64>() / e.len() as f64).sqrt()
    }
}

/// The outcome of one simulated calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialOutcome {
    /// Seed of the noise.
    pub seed: u64,
    /// Noise (as simulated).
    pub noise: Noise,
    /// RMS over the identified base points of the 3-D error of the best candidate (mm).
    pub rms_base_error: f64,
    /// Same over b₂..b₆ (mm).
    pub rms_platform_error: f64,
    /// Largest single-point error (mm).
    pub max_error: f64,
    /// RMS error over the estimated offsets (mm), for readings (NaN otherwise).
    pub rms_offset_error: f64,
    /// RMS length residual of the best candidate (mm).
    pub rms_residual: f64,
    /// Candidates tying with the best.
    pub ties: usize,
    /// Why the trial failed, if it did (the error fields are then NaN).
    pub failure: Option<TrialFailure>,
    /// Why the calibration refused its best candidate, if it did ([`crate::Calibration::check`]:
    /// with the stated noise, the outlier test refuses about 0.1 % of trials by design). The error
    /// fields are the best candidate's all the same: the accuracy of the estimator does not depend
    /// on the verdict.
    pub refused: Option<SolveError>,
}

/// Why a trial failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrialFailure {
    /// The truth cannot follow the protocol, or has no home frame.
    #[error(transparent)]
    Simulation(#[from] ModelError),
    /// The calibration found nothing (every refinement diverged, or the data were refused).
    #[error(transparent)]
    Calibration(#[from] SolveError),
}

/// Simulates `protocol` (with its noise and seed) on `truth`, calibrates from `nominal`, and
/// compares the best candidate with the truth in the home frame (refused or not: see
/// [`TrialOutcome::refused`]).
pub fn trial(
    truth: &Geometry,
    nominal: &Geometry,
    protocol: &Protocol,
    opts: &CalibrationOptions,
) -> TrialOutcome {
    let fail = |reason: TrialFailure| TrialOutcome {
        seed: protocol.seed,
        noise: protocol.noise,
        rms_base_error: f64::NAN,
        rms_platform_error: f64::NAN,
        max_error: f64::NAN,
        rms_offset_error: f64::NAN,
        rms_residual: f64::NAN,
        ties: 0,
        failure: Some(reason),
        refused: None,
    };
    let sim = match simulate(truth, protocol) {
        Ok(s) => s,
        Err(e) => return fail(e.into()),
    };
    let t = match truth.in_home_frame() {
        Ok(t) => t,
        Err(e) => return fail(e.into()),
    };
    match calibrate_unchecked(nominal, &sim.measurements, opts) {
        Ok(cal) => {
            let (b, p, mx) = point_errors(&cal.best().geometry, &t, cal.model.identified_legs());
            TrialOutcome {
                seed: protocol.seed,
                noise: protocol.noise,
                rms_base_error: b,
                rms_platform_error: p,
                max_error: mx,
                rms_offset_error: offset_error(&cal.best().geometry, &t, &cal.model),
                rms_residual: cal.best().rms,
                ties: cal.ties(),
                failure: None,
                refused: cal.check().err(),
            }
        }
        Err(e) => fail(e.into()),
    }
}

/// The Cramér–Rao standard deviations of the experiment `protocol` at the truth, for length
/// errors of standard deviation `sigma` (uniform noise of half-width a: σ = a/√3).
///
/// ```
/// use calib_solver::montecarlo::cramer_rao;
/// use platform_model::{Noise, Protocol, REFERENCE_ANGLES_DEG};
/// let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
/// let protocol = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0);
/// let crb = cramer_rao(&truth, &protocol, 0.001 / 3f64.sqrt()).unwrap();
/// assert!(crb.rms_base() > 0.01 && crb.rms_base() < 0.05);
/// ```
pub fn cramer_rao(
    truth: &Geometry,
    protocol: &Protocol,
    sigma: f64,
) -> Result<PointStd, ModelError> {
    let exact = Protocol {
        noise: Noise::None,
        ..protocol.clone()
    };
    let sim = simulate(truth, &exact)?;
    let t = truth.in_home_frame()?;
    let model = LengthModel::new(&sim.measurements);
    Ok(covariance_std(&model, &model.pack(&t, &sim.angles), sigma))
}

/// RMS errors of one calibration, over trials, or predicted (mm): base points, platform points,
/// offsets (`None` where not estimated).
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
    /// The errors of one trial.
    pub fn of(o: &TrialOutcome) -> Self {
        Errors {
            base: o.rms_base_error,
            platform: o.rms_platform_error,
            offsets: o.rms_offset_error.is_finite().then_some(o.rms_offset_error),
        }
    }

    /// The RMS standard deviations of a covariance (the Cramér–Rao bound at the truth).
    pub fn bound(s: &PointStd) -> Self {
        Errors {
            base: s.rms_base(),
            platform: s.rms_platform(),
            offsets: s.rms_offsets(),
        }
    }

    /// RMS over the successful trials of their RMS errors (NaN when none succeeded; offsets
    /// `None` unless every successful trial estimated them).
    ///
    /// ```
    /// use calib_solver::montecarlo::{Errors, TrialOutcome};
    /// use platform_model::Noise;
    /// let o = |e: f64| TrialOutcome { seed: 0, noise: Noise::None, rms_base_error: e,
    ///     rms_platform_error: e / 2.0, max_error: e, rms_offset_error: f64::NAN,
    ///     rms_residual: 0.0, ties: 1, failure: None, refused: None };
    /// let e = Errors::over(&[o(3.0), o(4.0)]);
    /// assert!((e.base - (12.5f64).sqrt()).abs() < 1e-12);
    /// assert_eq!(e.offsets, None);
    /// assert!(Errors::over(&[]).base.is_nan());
    /// ```
    pub fn over(outcomes: &[TrialOutcome]) -> Self {
        let ok: Vec<&TrialOutcome> = outcomes.iter().filter(|o| o.failure.is_none()).collect();
        let rms = |f: fn(&TrialOutcome) -> f64| {
            if ok.is_empty() {
                f64::NAN
            } else {
                (ok.iter().map(|o| f(o).powi(2)).sum::<f64>() / ok.len() as f64).sqrt()
            }
        };
        let offsets = rms(|o| o.rms_offset_error);
        Errors {
            base: rms(|o| o.rms_base_error),
            platform: rms(|o| o.rms_platform_error),
            offsets: offsets.is_finite().then_some(offsets),
        }
    }
}

/// A Monte-Carlo run summarised: the RMS errors, the trials and how many failed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// RMS over the successful trials of their RMS errors ([`Errors::over`]).
    pub errors: Errors,
    /// Trials run.
    pub trials: u64,
    /// Trials that failed.
    pub failed: usize,
}

impl Summary {
    /// The summary of `outcomes`.
    pub fn of(outcomes: &[TrialOutcome]) -> Self {
        Summary {
            errors: Errors::over(outcomes),
            trials: outcomes.len() as u64,
            failed: outcomes.iter().filter(|o| o.failure.is_some()).count(),
        }
    }
}

/// The most worker threads [`Parallelism::threads`] accepts, per core: one per core is the useful
/// most; a few times that is harmless, thousands would only exhaust the machine (each worker has
/// its own stack).
pub const MAX_THREADS_PER_CORE: usize = 4;

/// How many threads the trials run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Parallelism {
    /// Rayon's global pool: every core.
    #[default]
    AllCores,
    /// A pool of exactly this many threads (made with [`Parallelism::threads`]).
    Threads(usize),
}

/// A thread count that [`Parallelism::threads`] refuses, or a pool that could not start.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ParallelismError {
    /// Zero threads.
    #[error("at least one thread is needed")]
    Zero,
    /// More than [`MAX_THREADS_PER_CORE`] per core.
    #[error(
        "{requested} threads is more than {most} ({MAX_THREADS_PER_CORE} per core on this machine's {cores}); the trials use one core each"
    )]
    TooMany {
        /// Threads asked for.
        requested: usize,
        /// The most accepted.
        most: usize,
        /// Cores of this machine.
        cores: usize,
    },
    /// The operating system refused to start the threads.
    #[error("cannot start the worker threads: {message}")]
    Start {
        /// Rayon's message.
        message: String,
    },
}

impl Parallelism {
    /// A pool of `n` threads: 1 to [`MAX_THREADS_PER_CORE`] per core of this machine.
    ///
    /// ```
    /// use calib_solver::montecarlo::{Parallelism, ParallelismError};
    /// assert_eq!(Parallelism::threads(1), Ok(Parallelism::Threads(1)));
    /// assert_eq!(Parallelism::threads(0), Err(ParallelismError::Zero));
    /// assert!(matches!(Parallelism::threads(1 << 20), Err(ParallelismError::TooMany { .. })));
    /// ```
    pub fn threads(n: usize) -> Result<Self, ParallelismError> {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let most = MAX_THREADS_PER_CORE * cores;
        match n {
            0 => Err(ParallelismError::Zero),
            n if n > most => Err(ParallelismError::TooMany {
                requested: n,
                most,
                cores,
            }),
            n => Ok(Parallelism::Threads(n)),
        }
    }

    /// The number of threads the trials run on.
    pub fn count(&self) -> usize {
        match self {
            Parallelism::AllCores => rayon::current_num_threads(),
            Parallelism::Threads(n) => *n,
        }
    }
}

/// Runs `trial(0..count)` in parallel, in index order, calling `progress` after each trial.
///
/// ```
/// use calib_solver::montecarlo::{Parallelism, run_trials, trial};
/// use calib_solver::CalibrationOptions;
/// use platform_model::{Noise, Protocol, REFERENCE_ANGLES_DEG, builtin};
/// let truth = builtin("nategh-agheli-2009-measured").unwrap();
/// let nominal = builtin("nategh-agheli-2009").unwrap();
/// let noise = Noise::Uniform { amplitude: 0.001 };
/// let run = |i: usize| trial(&truth, &nominal, &Protocol::paper(&REFERENCE_ANGLES_DEG, noise, i as u64),
///     &CalibrationOptions::default());
/// let outcomes = run_trials(3, Parallelism::Threads(2), &|| {}, run).unwrap();
/// assert_eq!(outcomes.iter().map(|o| o.seed).collect::<Vec<_>>(), [0, 1, 2]);
/// assert!(outcomes.iter().all(|o| o.failure.is_none() && o.rms_base_error < 0.2));
/// ```
pub fn run_trials<F>(
    count: usize,
    parallelism: Parallelism,
    progress: &(dyn Fn() + Sync),
    trial: F,
) -> Result<Vec<TrialOutcome>, ParallelismError>
where
    F: Fn(usize) -> TrialOutcome + Sync,
{
    let run = || {
        (0..count)
            .into_par_iter()
            .map(|i| {
                let outcome = trial(i);
                progress();
                outcome
            })
            .collect()
    };
    match parallelism {
        Parallelism::AllCores => Ok(run()),
        Parallelism::Threads(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(|pool| pool.install(run))
            .map_err(|e| ParallelismError::Start {
                message: e.to_string(),
            }),
    }
}
