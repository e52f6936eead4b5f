//! A Monte-Carlo study over noise levels: at each uniform noise half-width a, `trials` sessions
//! with seeds `seed, seed + 1, …` (the same seeds at every level), each calibrated with the known
//! σ = a/√3 and compared with the truth, beside the Cramér–Rao bound at the truth.

use platform_model::{Geometry, ModelError, Noise, Protocol, simulate};

use super::{
    Errors, Parallelism, ParallelismError, PointStd, TrialOutcome, cramer_rao, run_trials, trial,
};
use crate::calibrate::{CalibrationOptions, calibrate_unchecked};
use crate::error::SolveError;

/// Noise at or above this (mm) is no sensor noise but the size of the robot: a study of it only
/// fails every trial.
pub const ABSURD_NOISE_MM: f64 = 100.0;

/// The levels, trials and seeds of a study (checked by [`StudyOptions::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyOptions {
    /// Noise half-widths (mm): finite, positive, below [`ABSURD_NOISE_MM`], ascending, without
    /// repeats.
    pub noise: Vec<f64>,
    /// Trials per level (at least 1).
    pub trials: u64,
    /// Seed of the first trial (`seed + trials − 1` does not overflow).
    pub seed: u64,
    /// Threads.
    pub parallelism: Parallelism,
}

/// Study options that [`StudyOptions::new`] refuses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StudyOptionsError {
    /// A level is not a finite amplitude > 0.
    #[error("every level must be a finite amplitude > 0 mm, got {}", platform_model::Num(*.value))]
    NoiseNotPositive {
        /// The level.
        value: f64,
    },
    /// A level is at least [`ABSURD_NOISE_MM`].
    #[error(
        "{} mm is not sensor noise (levels must be below {ABSURD_NOISE_MM} mm; they are half-widths in mm)",
        platform_model::Num(*.value)
    )]
    NoiseAbsurd {
        /// The level.
        value: f64,
    },
    /// No level.
    #[error("give at least one level")]
    NoLevels,
    /// No trial.
    #[error("at least one trial per level is needed")]
    NoTrials,
    /// More trials than this machine can count.
    #[error("{trials} trials per level are too many")]
    TooManyTrials {
        /// Trials per level.
        trials: u64,
    },
    /// The last seed overflows.
    #[error("seed {seed} + {trials} trials overflows a 64-bit seed")]
    SeedOverflow {
        /// First seed.
        seed: u64,
        /// Trials per level.
        trials: u64,
    },
}

impl StudyOptions {
    /// Checks the options; the levels are sorted and repeats dropped.
    ///
    /// ```
    /// use calib_solver::montecarlo::{Parallelism, StudyOptions, StudyOptionsError};
    /// let o = StudyOptions::new(vec![0.01, 0.001, 0.01], 10, 1, Parallelism::AllCores).unwrap();
    /// assert_eq!(o.noise, [0.001, 0.01]);
    /// assert!(matches!(StudyOptions::new(vec![-1.0], 10, 1, Parallelism::AllCores),
    ///     Err(StudyOptionsError::NoiseNotPositive { .. })));
    /// assert!(matches!(StudyOptions::new(vec![0.001], 2, u64::MAX, Parallelism::AllCores),
    ///     Err(StudyOptionsError::SeedOverflow { .. })));
    /// ```
    pub fn new(
        mut noise: Vec<f64>,
        trials: u64,
        seed: u64,
        parallelism: Parallelism,
    ) -> Result<Self, StudyOptionsError> {
        if let Some(&value) = noise.iter().find(|a| !(a.is_finite() && **a > 0.0)) {
            return Err(StudyOptionsError::NoiseNotPositive { value });
        }
        if let Some(&value) = noise.iter().find(|a| **a >= ABSURD_NOISE_MM) {
            return Err(StudyOptionsError::NoiseAbsurd { value });
        }
        noise.sort_by(f64::total_cmp);
        noise.dedup();
        if noise.is_empty() {
            return Err(StudyOptionsError::NoLevels);
        }
        if trials == 0 {
            return Err(StudyOptionsError::NoTrials);
        }
        if usize::try_from(trials)
            .ok()
            .and_then(|t| t.checked_mul(noise.len()))
            .is_none()
        {
            return Err(StudyOptionsError::TooManyTrials { trials });
        }
        if seed.checked_add(trials - 1).is_none() {
            return Err(StudyOptionsError::SeedOverflow { seed, trials });
        }
        Ok(StudyOptions {
            noise,
            trials,
            seed,
            parallelism,
        })
    }
}

/// Why a study could not run: what would fail every trial is refused before the long run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// The truth cannot follow the protocol (a robot without offsets cannot record readings; a
    /// pose out of reach, …).
    #[error(transparent)]
    Simulation(ModelError),
    /// The session the protocol gives is one calibrate refuses as invalid input (pair rules, a
    /// nominal without offsets for readings, …).
    #[error(transparent)]
    Calibration(SolveError),
    /// The Cramér–Rao bound of the protocol at the truth cannot be computed.
    #[error("the truth cannot follow this protocol: {0}")]
    Bound(ModelError),
    /// The threads could not start.
    #[error(transparent)]
    Parallelism(#[from] ParallelismError),
}

/// The results at one noise level.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    /// Noise half-width a (mm).
    pub amplitude: f64,
    /// Every trial, in seed order.
    pub outcomes: Vec<TrialOutcome>,
    /// RMS over the successful trials of their RMS errors ([`Errors::over`]; NaN if none).
    pub monte_carlo: Errors,
    /// Cramér–Rao RMS σ at the truth.
    pub crb: Errors,
}

impl Level {
    /// σ = a/√3 of the uniform noise.
    pub fn sigma(&self) -> f64 {
        self.amplitude / 3f64.sqrt()
    }
    /// Trials that failed.
    pub fn failed(&self) -> usize {
        self.outcomes.iter().filter(|o| o.failure.is_some()).count()
    }
    /// Trials whose calibration refused its best candidate (counted in the statistics all the
    /// same: see [`TrialOutcome::refused`]).
    pub fn refused(&self) -> usize {
        self.outcomes.iter().filter(|o| o.refused.is_some()).count()
    }
}

/// A study: every level, and the threads it ran on.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// One per noise level, ascending.
    pub levels: Vec<Level>,
    /// Threads the trials ran on.
    pub threads: usize,
}

impl Study {
    /// Trials run, failed and refused over every level.
    pub fn counts(&self) -> (usize, usize, usize) {
        let total = self.levels.iter().map(|l| l.outcomes.len()).sum();
        let failed = self.levels.iter().map(Level::failed).sum();
        let refused = self.levels.iter().map(Level::refused).sum();
        (total, failed, refused)
    }
}

/// The protocol of one trial: `base` with uniform noise of half-width `amplitude` and `seed`.
fn with_noise(base: &Protocol, amplitude: f64, seed: u64) -> Protocol {
    Protocol {
        noise: Noise::Uniform { amplitude },
        seed,
        ..base.clone()
    }
}

/// Runs the study of `protocol` (its noise and seed replaced by each level's and each trial's)
/// on `truth`, calibrating from `nominal`; `progress` is called after each trial.
///
/// Before the long run, the truth must follow the protocol and the session it gives must be one
/// calibrate accepts: what would fail every trial is an error.
///
/// ```
/// use calib_solver::montecarlo::{Parallelism, StudyOptions, study};
/// use platform_model::{Noise, Protocol, REFERENCE_ANGLES_DEG, builtin};
/// let truth = builtin("nategh-agheli-2009-measured").unwrap();
/// let nominal = builtin("nategh-agheli-2009").unwrap();
/// let protocol = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 1);
/// let opts = StudyOptions::new(vec![0.0001, 0.001], 4, 1, Parallelism::AllCores).unwrap();
/// let s = study(&truth, &nominal, &protocol, &opts, &|| {}).unwrap();
/// // the error grows with the noise, and stays within a small factor of the bound
/// let (lo, hi) = (&s.levels[0], &s.levels[1]);
/// assert!(hi.monte_carlo.base > 5.0 * lo.monte_carlo.base);
/// assert!(hi.monte_carlo.base < 3.0 * hi.crb.base);
/// ```
pub fn study(
    truth: &Geometry,
    nominal: &Geometry,
    protocol: &Protocol,
    opts: &StudyOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Study, StudyError> {
    refuse_what_fails_every_trial(truth, nominal, protocol)?;
    let crbs = opts
        .noise
        .iter()
        .map(|&a| {
            cramer_rao(truth, &with_noise(protocol, a, opts.seed), a / 3f64.sqrt())
                .map(|s: PointStd| Errors::bound(&s))
                .map_err(StudyError::Bound)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let trials = opts.trials as usize;
    let outcomes = run_trials(opts.noise.len() * trials, opts.parallelism, progress, |j| {
        let a = opts.noise[j / trials];
        let calibration = CalibrationOptions {
            sigma: Some(a / 3f64.sqrt()),
            ..Default::default()
        };
        let seed = opts.seed + (j % trials) as u64;
        trial(truth, nominal, &with_noise(protocol, a, seed), &calibration)
    })?;
    let levels = opts
        .noise
        .iter()
        .zip(crbs)
        .zip(outcomes.chunks(trials))
        .map(|((&amplitude, crb), chunk)| Level {
            amplitude,
            monte_carlo: Errors::over(chunk),
            crb,
            outcomes: chunk.to_vec(),
        })
        .collect();
    Ok(Study {
        levels,
        threads: opts.parallelism.count(),
    })
}

/// The truth must follow the protocol (as given, with its own noise and seed), and the session it
/// gives must be one calibrate accepts as input: otherwise every trial would fail.
fn refuse_what_fails_every_trial(
    truth: &Geometry,
    nominal: &Geometry,
    protocol: &Protocol,
) -> Result<(), StudyError> {
    let sim = simulate(truth, protocol).map_err(StudyError::Simulation)?;
    match calibrate_unchecked(nominal, &sim.measurements, &CalibrationOptions::default()) {
        Err(e) if e.is_invalid_input() => Err(StudyError::Calibration(e)),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use platform_model::{REFERENCE_ANGLES_DEG, builtin};

    #[test]
    fn a_robot_without_offsets_cannot_study_readings() {
        let truth = builtin("nategh-agheli-2009-measured").unwrap();
        let plain =
            Geometry::new("plain", *truth.base(), *truth.platform(), *truth.home()).unwrap();
        let nominal = builtin("nategh-agheli-2009").unwrap();
        let readings = Protocol::full_model(&REFERENCE_ANGLES_DEG, Noise::None, 1);
        let opts = StudyOptions::new(vec![0.001], 2, 1, Parallelism::AllCores).unwrap();
        let e = study(&plain, &nominal, &readings, &opts, &|| {}).unwrap_err();
        assert!(
            matches!(e, StudyError::Simulation(ModelError::NoOffsets { .. })),
            "{e}"
        );
    }

    #[test]
    fn the_same_seeds_give_the_same_study_on_any_number_of_threads() {
        let truth = builtin("nategh-agheli-2009-measured").unwrap();
        let nominal = builtin("nategh-agheli-2009").unwrap();
        let protocol = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 1);
        let run = |p| {
            let opts = StudyOptions::new(vec![0.001], 3, 5, p).unwrap();
            study(&truth, &nominal, &protocol, &opts, &|| {}).unwrap()
        };
        let (one, all) = (run(Parallelism::Threads(1)), run(Parallelism::AllCores));
        // (compared as text: the offset errors of lengths are NaN, which equals nothing)
        assert_eq!(format!("{:?}", one.levels), format!("{:?}", all.levels));
        assert_eq!(one.threads, 1);
        let seeds: Vec<u64> = one.levels[0].outcomes.iter().map(|o| o.seed).collect();
        assert_eq!(seeds, [5, 6, 7]);
    }
}
