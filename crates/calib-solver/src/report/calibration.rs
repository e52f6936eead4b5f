//! The report of a calibration (`calibrate --json`).

use std::collections::BTreeMap;

use platform_model::{Geometry, Leg, LegSet, Quantity};
use serde::Serialize;

use super::{Point, degrees, p3};
use crate::diagnosis::{SigmaSource, Suspect};
use crate::stage3::{PointStd, Termination};
use crate::systematic::{Cause, Pattern, Systematic};
use crate::{Calibration, Candidate, Origin};

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Pose angles (degrees) keyed by pair label `"i-k"` as written in the measurement file.
fn angles_by_pair(cal: &Calibration, angles: &[Vec<f64>]) -> BTreeMap<String, Vec<f64>> {
    cal.model
        .pairs()
        .iter()
        .zip(angles)
        .map(|(p, a)| (p.label(), degrees(a)))
        .collect()
}

/// `calibrate --json`: the verdict, the diagnosis and every candidate with its standard
/// deviations.
///
/// ```
/// use calib_solver::report::CalibrationReport;
/// use calib_solver::{CalibrationOptions, calibrate};
/// use platform_model::{Noise, Protocol, REFERENCE_ANGLES_DEG, builtin, simulate};
/// let truth = builtin("nategh-agheli-2009-measured").unwrap();
/// let nominal = builtin("nategh-agheli-2009").unwrap();
/// let noise = Noise::Uniform { amplitude: 0.001 };
/// let m = simulate(&truth, &Protocol::paper(&REFERENCE_ANGLES_DEG, noise, 1)).unwrap().measurements;
/// let cal = calibrate(&nominal, &m, &CalibrationOptions::default()).unwrap();
/// let user = cal.best_in_user_frames(&nominal, "calibrated").unwrap();
/// let report = CalibrationReport::new(&cal, Some(&user), None);
/// assert!(report.accepted && report.refusal.is_none());
/// assert_eq!(report.candidates.len(), cal.candidates.len());
/// assert_eq!(report.candidates[0].rank, 1);
/// // pairs (1,k) do not identify a₁: null in the home frame, kept from the nominal
/// assert!(report.candidates[0].home_frame.base[0].is_none());
/// assert_eq!(report.not_identified[0], "base[0]");
/// ```
#[derive(Debug, Serialize)]
pub struct CalibrationReport {
    /// σ of one measurement (mm).
    pub sigma_mm: f64,
    /// Whether σ was estimated from the residual.
    pub sigma_estimated: bool,
    /// `"length"` or `"reading"`.
    pub quantity: Quantity,
    /// m − n.
    pub degrees_of_freedom: usize,
    /// m.
    pub equations: usize,
    /// n.
    pub unknowns: usize,
    /// Candidates tying with the best, less the best.
    pub exact_fit_alternatives: usize,
    /// Candidates that are not images.
    pub distinct_solutions: usize,
    /// What the user should know.
    pub warnings: Vec<String>,
    /// What the data did not determine (robot-file keys, kept from the nominal).
    pub not_identified: Vec<String>,
    /// The best candidate in the nominal's frames.
    pub best_user_frames: Option<UserFrames>,
    /// Whether the best candidate may be used (exit 0); if not, `refusal` says why (exit 1).
    pub accepted: bool,
    /// Why the best candidate must not be used (`null` when accepted).
    pub refusal: Option<String>,
    /// The readings of largest normalised residual, largest first: every flagged one and at
    /// least five.
    pub suspect_readings: Vec<ReadingReport>,
    /// Readings rejected as outliers (`--reject-outliers`), in the order rejected.
    pub rejected_readings: Vec<ReadingReport>,
    /// The outlier test.
    pub outlier_test: OutlierTestReport,
    /// The χ² test of the residual against σ, when σ is given.
    pub chi_square: Option<ChiSquareReport>,
    /// The significant systematic patterns of the fit, strongest first ([`crate::systematic`]);
    /// absent when there is none (so that earlier readers see the same keys).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub systematic_faults: Vec<SystematicReport>,
    /// The exact-fit alternative nearest the nominal after the best.
    pub nearest_alternative: Option<AlternativeReport>,
    /// Every candidate, best first.
    pub candidates: Vec<CandidateReport>,
}

/// One reading and the best fit's agreement with it.
#[derive(Debug, Serialize)]
pub struct ReadingReport {
    /// `"i-k"` as written in the measurement file, or `"home"`.
    pub pair: String,
    /// Pose within its pair block, from 1 (0 for a home reading).
    pub pose: usize,
    /// Leg, 1..6.
    pub leg: Leg,
    /// Residual, model − measured (mm).
    pub residual_mm: f64,
    /// `residual / (σ √(1 − h))`.
    pub normalized_residual: f64,
    /// `1 − h`, the share of an error in this reading that shows in its residual.
    pub redundancy: f64,
    /// Above the outlier test's threshold.
    pub flagged: bool,
}

impl ReadingReport {
    fn new(s: &Suspect, threshold: f64) -> Self {
        ReadingReport {
            pair: s.pair.map_or("home".to_string(), |p| p.label()),
            pose: s.pose.map_or(0, |i| i + 1),
            leg: s.leg,
            residual_mm: s.residual_mm,
            normalized_residual: s.normalized,
            redundancy: s.redundancy,
            flagged: s.normalized.abs() > threshold,
        }
    }
}

/// One significant systematic pattern ([`crate::systematic::Pattern`]).
#[derive(Debug, Serialize)]
pub struct SystematicReport {
    /// `"rehome"`, `"common_step"`, `"scale"`, `"backlash"` or `"drift"`.
    pub cause: Cause,
    /// The legs it affects, 1..6.
    pub legs: Vec<Leg>,
    /// Its estimated size, in `unit`.
    pub size: f64,
    /// The standard deviation of the size.
    pub size_std: f64,
    /// `"mm"` (steps, backlash), `"relative"` (scale) or `"mm per pose"` (drift).
    pub unit: &'static str,
    /// Where it starts (steps): the pair `"i-k"` and the pose from 1; `null` otherwise.
    pub start: Option<StartReport>,
    /// Its test statistic (z with σ given, τ with σ estimated).
    pub statistic: f64,
    /// |statistic| above which a pattern is significant.
    pub threshold: f64,
    /// The family-wise false-alarm rate per calibration.
    pub false_alarm_rate: f64,
    /// Patterns tested (the Bonferroni count).
    pub patterns_tested: usize,
    /// The pattern in words.
    pub message: String,
}

/// Where a systematic pattern starts.
#[derive(Debug, Serialize)]
pub struct StartReport {
    /// `"i-k"` as written in the measurement file.
    pub pair: String,
    /// The pose within its block, from 1.
    pub pose: usize,
}

impl SystematicReport {
    fn new(p: &Pattern, s: &Systematic) -> Self {
        SystematicReport {
            cause: p.cause,
            legs: p.legs.iter().collect(),
            size: p.size,
            size_std: p.size_std,
            unit: match p.cause {
                Cause::Scale => "relative",
                Cause::Drift => "mm per pose",
                _ => "mm",
            },
            start: p.start.map(|st| StartReport {
                pair: st.pair.label(),
                pose: st.pose + 1,
            }),
            statistic: p.statistic,
            threshold: s.threshold,
            false_alarm_rate: s.false_alarm_rate,
            patterns_tested: s.tests,
            message: p.to_string(),
        }
    }
}

/// The outlier test.
#[derive(Debug, Serialize)]
pub struct OutlierTestReport {
    /// `"w"` (σ given) or `"tau"` (σ estimated).
    pub test: &'static str,
    /// |normalised residual| above which a reading is flagged.
    pub threshold: f64,
    /// Family-wise false-alarm rate per calibration.
    pub false_alarm_rate: f64,
    /// Readings tested.
    pub readings_tested: usize,
}

/// The χ² test.
#[derive(Debug, Serialize)]
pub struct ChiSquareReport {
    /// SSR/σ².
    pub statistic: f64,
    /// Degrees of freedom.
    pub degrees_of_freedom: usize,
    /// The 1 − α quantile.
    pub limit: f64,
    /// P(χ² ≥ statistic).
    pub p_value: f64,
    /// RMS residual over σ.
    pub rms_over_sigma: f64,
    /// Whether the residual contradicts σ.
    pub contradicts: bool,
}

/// The nearest different exact fit.
#[derive(Debug, Serialize)]
pub struct AlternativeReport {
    /// Its 1-based rank.
    pub rank: usize,
    /// RMS point distance to the nominal, rigidly aligned (mm).
    pub rms_distance_to_nominal_mm: f64,
    /// RMS point distance to the best, rigidly aligned (mm).
    pub rms_distance_to_best_mm: f64,
}

/// A robot in its user frames.
#[derive(Debug, Serialize)]
pub struct UserFrames {
    /// Base points (base frame).
    pub base: Vec<Point>,
    /// Platform points (platform frame).
    pub platform: Vec<Point>,
    /// Offsets (mm), when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offsets: Option<Vec<f64>>,
    /// Home pose.
    pub home: PoseReport,
    /// What was kept from the nominal.
    pub not_identified: Vec<String>,
}

/// A pose: position and rotation rows.
#[derive(Debug, Serialize)]
pub struct PoseReport {
    /// Position (mm).
    pub position: Point,
    /// Rotation matrix, rows.
    pub rotation: [Point; 3],
}

impl UserFrames {
    /// From a geometry and what it did not identify.
    pub fn new(g: &Geometry, not_identified: Vec<String>) -> Self {
        let rot = &g.home().rotation;
        UserFrames {
            base: g.base().iter().map(p3).collect(),
            platform: g.platform().iter().map(p3).collect(),
            offsets: g.offsets().map(|o| o.to_vec()),
            home: PoseReport {
                position: p3(&g.home().position),
                rotation: std::array::from_fn(|r| [rot[(r, 0)], rot[(r, 1)], rot[(r, 2)]]),
            },
            not_identified,
        }
    }
}

/// One candidate.
#[derive(Debug, Serialize)]
pub struct CandidateReport {
    /// 1-based rank.
    pub rank: usize,
    /// Stable id.
    pub id: usize,
    /// RMS residual (mm).
    pub rms_residual_mm: f64,
    /// Largest residual (mm).
    pub max_residual_mm: f64,
    /// Root-sum-square distance to the nominal over the identified points (mm).
    pub distance_to_nominal_mm: f64,
    /// Largest point distance to the nominal (mm).
    pub max_point_distance_to_nominal_mm: f64,
    /// RMS point distance to the nominal (mm); every distance after rigid alignment.
    pub rms_distance_to_nominal_mm: f64,
    /// Whether it fits as well as the best.
    pub ties_best: bool,
    /// Where it comes from, in words.
    pub origin: String,
    /// Where it comes from.
    pub source: Source,
    /// How its refinement ended.
    pub termination: Termination,
    /// Points in the home frame (`null` where not identified).
    pub home_frame: HomeFrameReport,
    /// Offsets (mm), `null` where not identified; only for readings.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offsets_mm: Option<Vec<Option<f64>>>,
    /// Pose angles by pair.
    pub angles_deg: BTreeMap<String, Vec<f64>>,
    /// Standard deviations.
    pub std_mm: StdReport,
}

/// Points in the home frame.
#[derive(Debug, Serialize)]
pub struct HomeFrameReport {
    /// a₁..a₆ (`null` where not identified).
    pub base: Vec<Option<Point>>,
    /// b₁..b₆.
    pub platform: Vec<Point>,
}

/// Where a candidate comes from.
#[derive(Debug, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Source {
    /// Stages 1–2 with this stage-1 candidate per pair.
    Branch {
        /// Candidate index per pair.
        choice: Vec<usize>,
    },
    /// Stage 3 from the nominal.
    Nominal,
    /// An exact image.
    Image {
        /// Id of the solution it is an image of.
        of_id: usize,
        /// Its 1-based rank.
        of_rank: usize,
        /// Mirrored z → −z.
        mirror: bool,
        /// Legs whose radial dual is taken.
        radial_duals: LegSet,
    },
}

/// Standard deviations of one candidate.
#[derive(Debug, Serialize)]
pub struct StdReport {
    /// σ of a₁..a₆ (`null` where not identified).
    pub base: Vec<Option<Point>>,
    /// σ of b₁..b₆.
    pub platform: Vec<Point>,
    /// σ of the offsets (`null` where not estimated); only for readings.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offsets: Option<Vec<Option<f64>>>,
    /// σ of the pose angles (degrees), pair by pair.
    pub angles_deg: Vec<Vec<f64>>,
    /// Numerical rank of the Jacobian.
    pub rank: usize,
    /// Number of parameters.
    pub parameters: usize,
    /// Condition number of the global block (`null` if infinite).
    pub condition: Option<f64>,
}

impl StdReport {
    /// From standard deviations.
    pub fn new(s: &PointStd, readings: bool) -> Self {
        StdReport {
            base: s.base.iter().map(|b| b.as_ref().map(p3)).collect(),
            platform: s.platform.iter().map(p3).collect(),
            offsets: readings.then(|| s.offsets.to_vec()),
            angles_deg: s.angles.iter().map(|a| degrees(a)).collect(),
            rank: s.rank,
            parameters: s.n_params,
            condition: finite(s.condition),
        }
    }
}

/// The origin of a candidate in words.
pub fn origin_text(cal: &Calibration, o: &Origin) -> String {
    match o {
        Origin::Branch(c) => {
            let signs: Vec<String> = c.iter().map(|i| i.to_string()).collect();
            format!("stage 1-2 branch [{}]", signs.join(","))
        }
        Origin::Nominal => "stage 3 from the nominal".to_string(),
        Origin::Image { of, mirror, radial } => {
            let mut parts = Vec::new();
            if *mirror {
                parts.push("mirror z→−z".to_string());
            }
            if !radial.is_empty() {
                let legs = if radial.len() == 1 { "leg" } else { "legs" };
                parts.push(format!("radial dual of {legs} {radial}"));
            }
            let rank = cal.position(*of).map_or(0, |r| r + 1);
            format!("{} of the solution at rank {rank}", parts.join(" + "))
        }
    }
}

fn source(cal: &Calibration, o: &Origin) -> Source {
    match o {
        Origin::Branch(c) => Source::Branch { choice: c.clone() },
        Origin::Nominal => Source::Nominal,
        Origin::Image { of, mirror, radial } => Source::Image {
            of_id: of.0,
            of_rank: cal.position(*of).map_or(0, |r| r + 1),
            mirror: *mirror,
            radial_duals: *radial,
        },
    }
}

impl CandidateReport {
    /// The candidate at rank position `i`.
    pub fn new(cal: &Calibration, i: usize, c: &Candidate) -> Self {
        let ident = cal.model.identified_legs();
        let readings = cal.model.quantity() == Quantity::Reading;
        CandidateReport {
            rank: i + 1,
            id: c.id.0,
            rms_residual_mm: c.rms,
            max_residual_mm: c.max_residual,
            distance_to_nominal_mm: c.distance_to_nominal,
            max_point_distance_to_nominal_mm: c.max_point_distance,
            rms_distance_to_nominal_mm: c.rms_distance_to_nominal,
            ties_best: c.ties_best,
            origin: origin_text(cal, &c.origin),
            source: source(cal, &c.origin),
            termination: c.termination.clone(),
            home_frame: HomeFrameReport {
                base: Leg::ALL
                    .iter()
                    .map(|l| ident.contains(*l).then(|| p3(&c.geometry.base[l.index()])))
                    .collect(),
                platform: c.geometry.platform.iter().map(p3).collect(),
            },
            offsets_mm: readings.then(|| {
                Leg::ALL
                    .iter()
                    .map(|l| {
                        cal.model
                            .offset_index(*l)
                            .and_then(|_| c.geometry.offsets.map(|o| o[l.index()]))
                    })
                    .collect()
            }),
            angles_deg: angles_by_pair(cal, &c.angles),
            std_mm: StdReport::new(&cal.std(i), readings),
        }
    }
}

impl CalibrationReport {
    /// The report of a calibration whose best candidate is `best_user` in the user's frames
    /// (`None` when it cannot be put there), refused for `refused` (`None`: accepted).
    pub fn new(cal: &Calibration, best_user: Option<&Geometry>, refused: Option<String>) -> Self {
        let test = cal.diagnosis.outlier_test;
        let threshold = test.threshold;
        CalibrationReport {
            sigma_mm: cal.sigma,
            sigma_estimated: cal.sigma_estimated,
            quantity: cal.model.quantity(),
            degrees_of_freedom: cal.dof,
            equations: cal.model.n_residuals(),
            unknowns: cal.model.n_params(),
            exact_fit_alternatives: cal.ties().saturating_sub(1),
            distinct_solutions: cal.solutions().len(),
            warnings: cal.warnings.iter().map(|w| w.to_string()).collect(),
            not_identified: cal.not_identified(),
            best_user_frames: best_user.map(|g| UserFrames::new(g, cal.not_identified())),
            accepted: refused.is_none(),
            refusal: refused,
            suspect_readings: cal
                .diagnosis
                .suspects
                .iter()
                .map(|s| ReadingReport::new(s, threshold))
                .collect(),
            rejected_readings: cal
                .rejected
                .iter()
                .map(|s| ReadingReport::new(s, threshold))
                .collect(),
            outlier_test: OutlierTestReport {
                test: match test.sigma {
                    SigmaSource::Given => "w",
                    SigmaSource::Estimated => "tau",
                },
                threshold,
                false_alarm_rate: test.false_alarm_rate,
                readings_tested: test.tested,
            },
            chi_square: cal.diagnosis.chi_square.map(|c| ChiSquareReport {
                statistic: c.statistic,
                degrees_of_freedom: c.dof,
                limit: c.limit,
                p_value: c.p_value,
                rms_over_sigma: c.ratio(),
                contradicts: c.contradicts(),
            }),
            systematic_faults: cal
                .diagnosis
                .systematic
                .patterns
                .iter()
                .map(|p| SystematicReport::new(p, &cal.diagnosis.systematic))
                .collect(),
            nearest_alternative: cal.nearest_alternative.map(|a| AlternativeReport {
                rank: a.position + 1,
                rms_distance_to_nominal_mm: a.rms_distance_to_nominal,
                rms_distance_to_best_mm: a.rms_distance_to_best,
            }),
            candidates: cal
                .candidates
                .iter()
                .enumerate()
                .map(|(i, c)| CandidateReport::new(cal, i, c))
                .collect(),
        }
    }
}
