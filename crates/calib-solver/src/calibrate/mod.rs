//! The whole calibration, in named phases:
//!
//! 1. [`branches`]: stage 1 of every pair, then every combination of stage-1 candidates (a
//!    *branch*) through stage 2, each giving a start for stage 3; plus a start from the nominal.
//! 2. [`refinement`]: stage 3 from every start that is not an exact image of an earlier one,
//!    and the distinct solutions it reaches.
//! 3. [`images`]: the exact symmetric images of every distinct solution (the mirror z → −z and
//!    the per-leg radial duals), with their covariances mapped from their source's.
//! 4. [`ranking`]: ties by a likelihood-ratio rule, then distance to the nominal.
//! 5. [`usability`]: the best fit must fit the data (residual, χ² against a given σ, no reading
//!    an outlier: [`crate::diagnosis`]), determine the robot usefully, and be plausible.
//!
//! Before phase 1, [`plausibility`] refuses values that cannot be this robot's (units, home
//! lengths, strokes); around the phases, outlier rejection refits without the worst flagged
//! reading until none is flagged.

mod branches;
mod images;
mod plausibility;
mod ranking;
mod refinement;
mod usability;

use std::time::{Duration, Instant};

use nalgebra::DVector;
use platform_model::{Geometry, HomeGeometry, Leg, LegSet, Measurements, Quantity};
use serde::Serialize;

use crate::diagnosis::{Diagnosis, DiagnosisOptions, Suspect};
use crate::error::{SolveError, Warning};
use crate::frames::to_user_frames;
use crate::model::LengthModel;
use crate::stage1::{PairRoots, Stage1Options};
use crate::stage2::Stage2Result;
use crate::stage3::{Covariance, PointStd, Stage3Options, Termination};

pub use images::{image, radial_dual};

/// Options of the calibration.
#[derive(Debug, Clone)]
pub struct CalibrationOptions {
    /// Stage 1.
    pub stage1: Stage1Options,
    /// Stage 3.
    pub stage3: Stage3Options,
    /// Known standard deviation of one measurement (mm); if `None` it is estimated from the best
    /// candidate's residual, `σ² = SSR/(m − n)`.
    pub sigma: Option<f64>,
    /// Ties: a candidate whose sum of squared residuals exceeds the best one's by less than
    /// `tie_sigmas²·σ̂²` (σ̂² = SSR_best/(m − n), a likelihood-ratio test at that many standard
    /// deviations) fits the data as well as the best, and ties are ranked by distance to the
    /// nominal. Default 3: a genuinely worse local minimum leaves far more; noise alone, less.
    pub tie_sigmas: f64,
    /// Absolute part of the tie rule (mm). Default 1e-7 mm: noise-free fits reach 1e-12 mm.
    pub tie_floor_mm: f64,
    /// A fit whose RMS residual exceeds this (mm) is not a solution of the data. Default 0.1 mm, or
    /// 10σ if a larger σ is given.
    pub max_rms_mm: f64,
    /// Add the exact symmetric images of every refined solution (mirror z → −z and the per-leg
    /// radial duals). Default true.
    pub symmetric_images: bool,
    /// Refined solutions closer than this (mm, largest point distance) are one candidate.
    /// Default 1e-3 mm: a thousand times the noise-free accuracy, a fraction of the noisy one.
    pub dedup_mm: f64,
    /// A best candidate whose predicted RMS standard deviation over the identified points exceeds
    /// this (mm) is not a usable calibration (typically: pose angles too small, method.md §2).
    /// Default 25 mm: several times the design errors of any hexapod, so the calibration would
    /// say nothing beyond the nominal (a ±10° plan predicts 50–300 mm, ±20° 5–20 mm).
    pub max_std_mm: f64,
    /// How far the nominal may be from the robot: every coordinate within ±this (mm). It bounds
    /// the strokes' margin of the plausibility checks (2e, 3e with readings), the distance
    /// beyond which a best fit is implausible (RMS over the points above 10·√3·e), and an
    /// exact-fit alternative within 3·√3·e of the nominal is warned about (the nominal cannot
    /// tell it from the best). Default 5 mm.
    pub nominal_error_mm: f64,
    /// The outlier and χ² tests.
    pub diagnosis: DiagnosisOptions,
    /// Refit without the reading of largest normalised residual while some reading is flagged,
    /// up to [`CalibrationOptions::max_rejections`] readings. Default false: a flagged reading
    /// refuses the calibration.
    pub reject_outliers: bool,
    /// Readings rejected at most (then a flagged reading refuses the calibration). Default 10.
    pub max_rejections: usize,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        CalibrationOptions {
            stage1: Stage1Options::default(),
            stage3: Stage3Options::default(),
            sigma: None,
            tie_sigmas: 3.0,
            tie_floor_mm: 1e-7,
            max_rms_mm: 0.1,
            symmetric_images: true,
            dedup_mm: 1e-3,
            max_std_mm: 25.0,
            nominal_error_mm: 5.0,
            diagnosis: DiagnosisOptions::default(),
            reject_outliers: false,
            max_rejections: 10,
        }
    }
}

/// A candidate's stable identity: assigned when it is created (refined solutions first, in the
/// order their starts were refined, then their images), unchanged by the ranking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct CandidateId(pub usize);

/// Where a candidate comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// Stages 1–2 with this stage-1 candidate index per pair, then stage 3.
    Branch(Vec<usize>),
    /// Stage 3 started from the nominal geometry (the fall-back that always runs).
    Nominal,
    /// An exact image of another candidate: mirror `z → −z` (`mirror`) and/or the radial dual of
    /// the legs in `radial` (see [`radial_dual`]).
    Image {
        /// The refined solution it is an image of.
        of: CandidateId,
        /// Mirrored.
        mirror: bool,
        /// Legs whose |a_j| and |b_j| are swapped.
        radial: LegSet,
    },
}

/// One candidate calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Stable identity.
    pub id: CandidateId,
    /// Attachment points in the home frame, and the offsets (estimated ones for readings, the
    /// nominal's otherwise); what is not identified (a₁ with pairs (1,k)) is the nominal's.
    pub geometry: HomeGeometry,
    /// Pose angles (radians), pair by pair.
    pub angles: Vec<Vec<f64>>,
    /// Parameter vector of [`LengthModel`].
    pub params: DVector<f64>,
    /// RMS of the residuals (mm).
    pub rms: f64,
    /// Largest |residual| (mm).
    pub max_residual: f64,
    /// Root-sum-square distance to the nominal over every identified point (and offset), after
    /// the rigid motion that best aligns the candidate's points onto the nominal's (mm).
    pub distance_to_nominal: f64,
    /// Largest single-point (or offset) distance to the nominal, aligned likewise (mm).
    pub max_point_distance: f64,
    /// RMS of those distances (mm).
    pub rms_distance_to_nominal: f64,
    /// Where it comes from.
    pub origin: Origin,
    /// Whether it ties with the best residual (an exact-fit alternative when noise-free).
    pub ties_best: bool,
    /// How its refinement ended (images inherit their source's).
    pub termination: Termination,
}

impl Candidate {
    /// Whether this candidate is an exact image of another.
    pub fn is_image(&self) -> bool {
        matches!(self.origin, Origin::Image { .. })
    }
}

/// Stage-2 summary of one branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchReport {
    /// Stage-1 candidate index per pair.
    pub choice: Vec<usize>,
    /// The stage-2 result.
    pub stage2: Stage2Result,
    /// Stage-3 RMS (mm) from this branch's start (NaN if it gave no start).
    pub refined_rms: f64,
}

/// The exact-fit alternative nearest the nominal after the best: how well the nominal tells the
/// best from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alternative {
    /// Its rank position (0 = best).
    pub position: usize,
    /// Its RMS point distance to the nominal after rigid alignment (mm).
    pub rms_distance_to_nominal: f64,
    /// Its RMS point distance to the best after rigid alignment (mm).
    pub rms_distance_to_best: f64,
}

/// Where the time of a calibration went (wall clock of each phase).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timings {
    /// Stage 1 of every pair, with the closed-form cross-check.
    pub stage1: Duration,
    /// Stage 2 of every branch.
    pub stage2: Duration,
    /// Stage 3 from every distinct start, and the covariance of every distinct solution.
    pub stage3: Duration,
    /// The symmetric images, the ranking and the checks.
    pub ranking: Duration,
}

/// The result of a calibration.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The nominal in its home frame.
    pub nominal: HomeGeometry,
    /// The estimation problem.
    pub model: LengthModel,
    /// Stage 1 per pair (its eliminations, and for readings its planes), with the closed-form
    /// cross-check.
    pub stage1: Vec<PairRoots>,
    /// Every branch through stage 2.
    pub branches: Vec<BranchReport>,
    /// All candidates, best first.
    pub candidates: Vec<Candidate>,
    /// σ used for the uncertainty (mm).
    pub sigma: f64,
    /// Whether σ was estimated from the residual.
    pub sigma_estimated: bool,
    /// Degrees of freedom m − n.
    pub dof: usize,
    /// What the user should know (degenerate stages, fall-backs).
    pub warnings: Vec<Warning>,
    /// Where the time went.
    pub timings: Timings,
    /// Normalised residuals of the best fit, the outlier test and (σ given) the χ² test.
    pub diagnosis: Diagnosis,
    /// Readings rejected as outliers, in the order they were rejected (each as it was diagnosed
    /// when rejected).
    pub rejected: Vec<Suspect>,
    /// The exact-fit alternative nearest the nominal after the best, if any.
    pub nearest_alternative: Option<Alternative>,
    /// Why the best candidate must not be used, if it must not ([`Calibration::check`]).
    refusal: Option<SolveError>,
    /// Per unit σ², the covariance of every distinct solution.
    covariances: Vec<(CandidateId, Covariance)>,
}

impl Calibration {
    /// Whether the best candidate may be used: `Err` with the reason when the data contradict it
    /// (residual, χ² against a given σ, outliers), when it does not determine the robot usefully,
    /// or when it is implausibly far from the nominal. [`calibrate`] returns this error;
    /// [`calibrate_unchecked`] leaves it here, with the calibration for a report.
    pub fn check(&self) -> Result<(), SolveError> {
        match &self.refusal {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }

    /// The best candidate.
    pub fn best(&self) -> &Candidate {
        &self.candidates[0]
    }

    /// Standard deviations of the best candidate's parameters.
    pub fn best_std(&self) -> PointStd {
        self.std(0)
    }

    /// Per-coordinate standard deviations of the candidate at rank position `i` (0 = best),
    /// `σ (JᵀJ)^(-1/2)` at its parameters. An exact image's are its source's mapped through the
    /// symmetry (the mirror flips signs only; a radial dual is a known map of its leg's
    /// coordinates), which equals the covariance computed at the image itself.
    pub fn std(&self, i: usize) -> PointStd {
        let c = &self.candidates[i];
        match &c.origin {
            Origin::Image { of, radial, .. } => {
                let (src, cov) = self.source(*of);
                images::image_std(&self.model, cov, &src.geometry, *radial, self.sigma)
            }
            _ => self.covariance(c.id).point_std(&self.model, self.sigma),
        }
    }

    /// The covariance (per unit σ²) of a distinct solution.
    pub fn covariance(&self, id: CandidateId) -> &Covariance {
        &self
            .covariances
            .iter()
            .find(|(i, _)| *i == id)
            .expect("every distinct solution has a covariance")
            .1
    }

    fn source(&self, id: CandidateId) -> (&Candidate, &Covariance) {
        let c = self
            .candidates
            .iter()
            .find(|c| c.id == id)
            .expect("an image's source is a candidate");
        (c, self.covariance(id))
    }

    /// Rank position (0 = best) of the candidate `id`.
    pub fn position(&self, id: CandidateId) -> Option<usize> {
        self.candidates.iter().position(|c| c.id == id)
    }

    /// Rank positions of the distinct solutions (candidates that are not images), best first.
    pub fn solutions(&self) -> Vec<usize> {
        (0..self.candidates.len())
            .filter(|&i| !self.candidates[i].is_image())
            .collect()
    }

    /// Number of candidates tying with the best (exact-fit alternatives when noise-free).
    pub fn ties(&self) -> usize {
        self.candidates.iter().filter(|c| c.ties_best).count()
    }

    /// What the data did not determine (kept from the nominal), as robot-file keys: `base[0]`
    /// (and `offsets[0]` for readings) when no pair moves leg 1; every offset for lengths.
    pub fn not_identified(&self) -> Vec<String> {
        let ident = self.model.identified_legs();
        let mut out: Vec<String> = Leg::ALL
            .iter()
            .filter(|l| !ident.contains(**l))
            .map(|l| format!("base[{}]", l.index()))
            .collect();
        if self.nominal.offsets.is_some() {
            out.extend(
                Leg::ALL
                    .iter()
                    .filter(|l| self.model.offset_index(**l).is_none())
                    .map(|l| format!("offsets[{}]", l.index())),
            );
        }
        out
    }

    /// The best candidate in the nominal's base and platform frames (see
    /// [`crate::frames::to_user_frames`]), named `name`.
    pub fn best_in_user_frames(
        &self,
        nominal: &Geometry,
        name: &str,
    ) -> Result<Geometry, platform_model::ModelError> {
        let g = &self.best().geometry;
        // the measured home lengths: lengths as recorded, readings through the offsets used
        let values = self.model.home_values();
        let lengths: [f64; 6] = match (self.model.quantity(), g.offsets.or(nominal.offsets())) {
            (Quantity::Length, _) => *values,
            (Quantity::Reading, Some(o)) => std::array::from_fn(|j| values[j] + o[j]),
            (Quantity::Reading, None) => [0.0; 6],
        };
        to_user_frames(
            g,
            nominal,
            self.model.identified_legs(),
            Some(&lengths),
            name,
        )
    }
}

/// Calibrates: every real branch of stages 1–2 plus a start from the nominal, refined by stage 3,
/// with their exact symmetric images, ranked by residual (ties within the noise) then by distance
/// to the nominal; refused (`Err`) unless the best fit agrees with the data and the nominal
/// ([`Calibration::check`]).
///
/// ```
/// use platform_model::{builtin, simulate, Noise, Protocol, REFERENCE_ANGLES_DEG};
/// use calib_solver::{calibrate, CalibrationOptions};
/// let truth = builtin("nategh-agheli-2009-measured").unwrap();
/// let nominal = builtin("nategh-agheli-2009").unwrap();
/// let protocol = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0);
/// let m = simulate(&truth, &protocol).unwrap().measurements;
/// let cal = calibrate(&nominal, &m, &CalibrationOptions::default()).unwrap();
/// let t = truth.in_home_frame().unwrap();
/// for j in 1..6 {
///     assert!((cal.best().geometry.base[j] - t.base[j]).norm() < 1e-8);
///     assert!((cal.best().geometry.platform[j] - t.platform[j]).norm() < 1e-8);
/// }
/// assert!(cal.ties() >= 2); // the mirror image always fits exactly
/// ```
pub fn calibrate(
    nominal: &Geometry,
    m: &Measurements,
    opts: &CalibrationOptions,
) -> Result<Calibration, SolveError> {
    let cal = calibrate_unchecked(nominal, m, opts)?;
    cal.check()?;
    Ok(cal)
}

/// [`calibrate`], but a best candidate that must not be used is returned with the reason kept in
/// [`Calibration::check`], so that a report can show the fit, its suspect readings and why it is
/// refused. `Err` only for input that cannot be calibrated at all (invalid pairs, an unusable
/// nominal, values that cannot be this robot's) or when every refinement diverged.
///
/// With [`CalibrationOptions::reject_outliers`], while the outlier test flags a reading, the
/// reading of largest normalised residual is left out and the calibration redone (every phase;
/// stage 3 without the reading), up to [`CalibrationOptions::max_rejections`] readings.
///
/// ```
/// use platform_model::{builtin, simulate, Noise, Protocol, REFERENCE_ANGLES_DEG};
/// use calib_solver::{calibrate_unchecked, CalibrationOptions, SolveError};
/// let truth = builtin("nategh-agheli-2009-measured").unwrap();
/// let nominal = builtin("nategh-agheli-2009").unwrap();
/// let protocol = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::Uniform { amplitude: 0.001 }, 3);
/// let mut m = simulate(&truth, &protocol).unwrap().measurements;
/// m.pairs[1].poses[2][4] += 0.05; // leg 5 at pose 3 of pair (1,3): 50 µm off
/// let cal = calibrate_unchecked(&nominal, &m, &CalibrationOptions::default()).unwrap();
/// let worst = &cal.diagnosis.suspects[0];
/// assert_eq!((worst.block, worst.pose, worst.leg.number()), (Some(1), Some(2), 5));
/// assert!(matches!(cal.check(), Err(SolveError::Outliers { .. })));
/// // rejected, the rest calibrates
/// let opts = CalibrationOptions { reject_outliers: true, ..Default::default() };
/// let cal = calibrate_unchecked(&nominal, &m, &opts).unwrap();
/// assert_eq!(cal.rejected.len(), 1);
/// assert!(cal.check().is_ok());
/// ```
pub fn calibrate_unchecked(
    nominal: &Geometry,
    m: &Measurements,
    opts: &CalibrationOptions,
) -> Result<Calibration, SolveError> {
    validate_pairs(m)?;
    let nominal_h = nominal_home_frame(nominal, m)?;
    plausibility::check(nominal, m, opts)?;
    let model = LengthModel::new(m);
    let mut cal = fit(&nominal_h, m, model.clone(), opts)?;
    if opts.reject_outliers {
        let mut rejected: Vec<Suspect> = Vec::new();
        while rejected.len() < opts.max_rejections {
            let Some(worst) = cal.diagnosis.outliers().first().map(|s| (*s).clone()) else {
                break;
            };
            // only isolated readings are rejected: never a systematic pattern or a cluster
            if let Some(e) = systematic_refusal(&cal, &rejected, &worst) {
                cal.refusal = Some(e);
                break;
            }
            rejected.push(worst);
            let rows: Vec<usize> = rejected.iter().map(|s| s.row).collect();
            cal = fit(&nominal_h, m, model.excluding(&rows), opts)?;
        }
        cal.rejected = rejected;
    }
    Ok(cal)
}

/// Why the reading `worst` must not be rejected after `rejected`: the fit carries a systematic
/// pattern (the refusal already says so, or the residual test took precedence), or `worst` and
/// the readings rejected before it cluster ([`crate::systematic::cluster`]).
fn systematic_refusal(
    cal: &Calibration,
    rejected: &[Suspect],
    worst: &Suspect,
) -> Option<SolveError> {
    if !cal.diagnosis.systematic.patterns.is_empty()
        || matches!(cal.refusal, Some(SolveError::ClusteredOutliers { .. }))
    {
        return cal.refusal.clone();
    }
    let mut all = rejected.to_vec();
    all.push(worst.clone());
    let cluster = crate::systematic::cluster(&all)?;
    Some(SolveError::ClusteredOutliers {
        outliers: all,
        cluster,
        threshold: cal.diagnosis.outlier_test.threshold,
        alpha: cal.diagnosis.outlier_test.false_alarm_rate,
    })
}

/// Phases 1–5 on `model` (which may leave rejected readings out).
fn fit(
    nominal_h: &HomeGeometry,
    m: &Measurements,
    model: LengthModel,
    opts: &CalibrationOptions,
) -> Result<Calibration, SolveError> {
    let nominal_h = *nominal_h;
    let mut warnings = Vec::new();

    // phase 1: stage 1 per pair, every branch through stage 2, and the nominal start
    let mut explored = branches::explore(m, &model, &nominal_h, &opts.stage1, &mut warnings);
    let nominal_starts = branches::nominal_starts(m, &model, &nominal_h, &explored.stage1);
    explored.starts.extend(nominal_starts);

    // phase 2: stage 3 from every distinct start; the distinct solutions and their covariances
    let t3 = Instant::now();
    let symmetric = images::Symmetries::of(m);
    let stage3 = Stage3Options {
        stall_above_rms: usability::stall_limit(opts),
        ..opts.stage3
    };
    let solutions = refinement::refine_starts(
        &model,
        &nominal_h,
        &mut explored,
        symmetric,
        &stage3,
        opts.dedup_mm,
    );
    if solutions.is_empty() {
        return Err(SolveError::Diverged);
    }
    let covariances: Vec<(CandidateId, Covariance)> = solutions
        .iter()
        .map(|c| (c.id, Covariance::at(&model, &c.params)))
        .collect();
    let stage3_time = t3.elapsed();

    // phases 3–4: the exact symmetric images, and the ranking of every candidate
    let t4 = Instant::now();
    let mut candidates = solutions;
    if opts.symmetric_images {
        let imgs = images::symmetric_images(&model, &nominal_h, &candidates, symmetric, opts);
        candidates.extend(imgs);
    }
    ranking::rank(&mut candidates, &model, opts);

    // phase 5: is the best a usable calibration of these data?
    let verdict = usability::assess(
        &candidates,
        &covariances,
        &model,
        m,
        explored.search,
        opts,
        &mut warnings,
    );
    let timings = Timings {
        stage1: explored.stage1_time,
        stage2: explored.stage2_time,
        stage3: stage3_time,
        ranking: t4.elapsed(),
    };
    Ok(Calibration {
        timings,
        nominal: nominal_h,
        dof: model.dof(),
        model,
        stage1: explored.stage1,
        branches: explored.branches,
        candidates,
        sigma: verdict.sigma,
        sigma_estimated: verdict.sigma_estimated,
        warnings,
        diagnosis: verdict.diagnosis,
        rejected: Vec::new(),
        nearest_alternative: verdict.nearest_alternative,
        refusal: verdict.refusal,
        covariances,
    })
}

/// The nominal in its home frame, with offsets for readings (a nominal without offsets starts
/// from zero offsets, which is refused: readings are lengths less offsets of hundreds of mm, so a
/// start at zero is no start).
fn nominal_home_frame(nominal: &Geometry, m: &Measurements) -> Result<HomeGeometry, SolveError> {
    let h = nominal.in_home_frame().map_err(SolveError::Nominal)?;
    if m.quantity == platform_model::Quantity::Reading && h.offsets.is_none() {
        return Err(SolveError::Nominal(platform_model::ModelError::NoOffsets {
            robot: nominal.name().to_string(),
        }));
    }
    Ok(h)
}

/// Checks the pairs of a session: at least 4 poses each, no pair twice, at least 3 pairs, every
/// leg 2..6 free in at least 2 pairs.
pub fn validate_pairs(m: &Measurements) -> Result<(), SolveError> {
    for pm in &m.pairs {
        if pm.poses.len() < 4 {
            return Err(SolveError::TooFewPoses {
                pair: pm.pair,
                got: pm.poses.len(),
            });
        }
    }
    validate_pair_set(&m.pairs.iter().map(|p| p.pair).collect::<Vec<_>>())
}

/// The pair-set part of [`validate_pairs`] (what `plan --pairs` must satisfy too): no pair twice
/// (in either order), at least 3 pairs, every leg 2..6 free in at least 2.
pub fn validate_pair_set(pairs: &[platform_model::ClampedPair]) -> Result<(), SolveError> {
    let mut seen: Vec<LegSet> = Vec::new();
    for pair in pairs {
        let key = LegSet::of(&pair.legs());
        if seen.contains(&key) {
            return Err(SolveError::DuplicatePair { pair: *pair });
        }
        seen.push(key);
    }
    /// Fewest pairs that determine the attachment points: each gives 2 invariants per free leg
    /// (method.md §3), and every leg needs at least 4 equations.
    const MIN_PAIRS: usize = 3;
    const MIN_PAIRS_FREE: usize = 2;
    if pairs.len() < MIN_PAIRS {
        return Err(SolveError::TooFewPairs { got: pairs.len() });
    }
    for leg in &Leg::ALL[1..] {
        let n = pairs.iter().filter(|p| !p.is_clamped(*leg)).count();
        if n < MIN_PAIRS_FREE {
            return Err(SolveError::LegRarelyFree {
                leg: *leg,
                pairs: n,
            });
        }
    }
    Ok(())
}
