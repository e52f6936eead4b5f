//! The JSON the commands print with `--json`: every schema is a `#[derive(Serialize)]` type here,
//! so the contract of `shared/design/formats.md` (required keys, and the extensions we add) lives
//! in one place. Leg numbers are 1-based, lengths in mm, angles in degrees.

use std::collections::BTreeMap;

use calib_solver::diagnosis::{SigmaSource, Suspect};
use calib_solver::stage1::{PairRoots, PairSolution, PairStage1, RootKind, Stage1Root};
use calib_solver::stage3::{PointStd, Termination};
use calib_solver::{Calibration, Candidate, Origin, Plan};
use nalgebra::Vector3;
use platform_model::{Geometry, Leg, LegSet, Quantity};
use serde::Serialize;

/// A point as `[x, y, z]`.
pub type Point = [f64; 3];

fn p3(v: &Vector3<f64>) -> Point {
    [v.x, v.y, v.z]
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn degrees(a: &[f64]) -> Vec<f64> {
    a.iter().map(|x| x.to_degrees()).collect()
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

/// `calibrate --json`.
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

/// `roots --json`.
#[derive(Debug, Serialize)]
pub struct RootsReport {
    /// One entry per pair.
    pub pairs: Vec<PairRootsReport>,
}

/// The roots of one pair.
#[derive(Debug, Serialize)]
pub struct PairRootsReport {
    /// The clamped legs as written.
    pub clamped: [Leg; 2],
    /// The free legs.
    pub free_legs: [Leg; 4],
    /// `"length"` or `"reading"`.
    pub quantity: Quantity,
    /// Number of poses.
    pub poses: usize,
    /// Lengths: singular values of D.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub singular_values: Option<Vec<f64>>,
    /// Lengths: the two pivot poses (1-based).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pivot_poses: Option<[usize; 2]>,
    /// Lengths: the two eliminated poses (1-based).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eliminated_poses: Option<[usize; 2]>,
    /// Lengths: the elimination polynomial (ascending coefficients).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub polynomial: Option<Vec<f64>>,
    /// Readings: the two planes of the four-line problem, each with its elimination.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planes: Option<Vec<PlaneReport>>,
    /// Lengths: every root of the elimination polynomial, as many times as its multiplicity.
    /// Readings: the pair's four roots, each plane's ±τ (real or complex).
    pub roots: Vec<RootReport>,
    /// Largest angle difference to the closed-form route (radians).
    pub closed_form_agreement_rad: Option<f64>,
}

/// One plane of a pair of readings.
#[derive(Debug, Serialize)]
pub struct PlaneReport {
    /// The pencil parameter of the plane (complex for a complex plane).
    pub pencil: Complex,
    /// Whether the plane is real.
    pub real: bool,
    /// Offsets of the free legs where their lines meet the plane (mm).
    pub offsets_mm: Option<[f64; 4]>,
    /// Why a real plane gives no solution.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// Its Bézoutian elimination.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elimination: Option<EliminationReport>,
}

/// One Bézoutian elimination.
#[derive(Debug, Serialize)]
pub struct EliminationReport {
    /// Singular values of D(ρ).
    pub singular_values: Vec<f64>,
    /// The two pivot poses (1-based).
    pub pivot_poses: [usize; 2],
    /// The two eliminated poses (1-based).
    pub eliminated_poses: [usize; 2],
    /// The elimination polynomial (ascending coefficients).
    pub polynomial: Vec<f64>,
    /// Every root, as many times as its multiplicity.
    pub roots: Vec<RootReport>,
}

/// A complex number.
#[derive(Debug, Serialize)]
pub struct Complex {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// One root.
#[derive(Debug, Serialize)]
pub struct RootReport {
    /// tan(θ/2) of the pair's first pose (`null` for a root of a complex plane).
    pub t1: Option<Complex>,
    /// Candidate, spurious or complex.
    pub kind: RootKind,
    /// The multiplicity of the root this entry repeats.
    pub cluster_size: usize,
    /// Readings: the plane (0 or 1) it belongs to.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plane: Option<usize>,
    /// For candidates: every pose angle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angles_deg: Option<Vec<f64>>,
    /// For candidates: RMS of D − F H (mm²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual: Option<f64>,
    /// For candidates: the invariants X of the free legs (at the plane's offsets).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x: Option<[f64; 4]>,
    /// For candidates: the invariants Y.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y: Option<[f64; 4]>,
}

impl RootReport {
    fn of(r: &Stage1Root, plane: Option<usize>, rho: Option<[f64; 4]>) -> Self {
        let at = |sol: &PairSolution| sol.invariants_at(&rho.unwrap_or([0.0; 4]));
        RootReport {
            t1: Some(Complex {
                re: r.t1.re,
                im: r.t1.im,
            }),
            kind: r.kind,
            cluster_size: r.multiplicity,
            plane,
            angles_deg: r.solution.as_ref().map(|sol| degrees(&sol.angles)),
            residual: r.solution.as_ref().map(|sol| sol.residual),
            x: r.solution.as_ref().map(|sol| at(sol).0),
            y: r.solution.as_ref().map(|sol| at(sol).1),
        }
    }

    fn unsolved(kind: RootKind, plane: usize) -> Self {
        RootReport {
            t1: None,
            kind,
            cluster_size: 1,
            plane: Some(plane),
            angles_deg: None,
            residual: None,
            x: None,
            y: None,
        }
    }
}

/// Every root of an elimination, as many times as its multiplicity.
fn all_roots(s: &PairStage1, plane: Option<usize>) -> Vec<RootReport> {
    s.roots
        .iter()
        .flat_map(|r| (0..r.multiplicity).map(move |_| RootReport::of(r, plane, s.offsets)))
        .collect()
}

impl EliminationReport {
    fn new(s: &PairStage1, plane: Option<usize>) -> Self {
        EliminationReport {
            singular_values: s.singular_values.clone(),
            pivot_poses: [1, s.pivot + 1],
            eliminated_poses: s.curves.map(|c| c + 1),
            polynomial: s.polynomial.clone(),
            roots: all_roots(s, plane),
        }
    }
}

impl PairRootsReport {
    /// From one pair's stage 1.
    pub fn new(p: &PairRoots) -> Self {
        let poses = p.eliminations.first().map_or(0, |e| e.d.nrows());
        let base = PairRootsReport {
            clamped: p.pair.legs(),
            free_legs: p.pair.free_legs(),
            quantity: Quantity::Length,
            poses,
            singular_values: None,
            pivot_poses: None,
            eliminated_poses: None,
            polynomial: None,
            planes: None,
            roots: Vec::new(),
            closed_form_agreement_rad: p.closed_form_agreement,
        };
        if p.planes.is_empty() {
            let e = p.eliminations.first();
            return PairRootsReport {
                singular_values: e.map(|e| e.singular_values.clone()),
                pivot_poses: e.map(|e| [1, e.pivot + 1]),
                eliminated_poses: e.map(|e| e.curves.map(|c| c + 1)),
                polynomial: e.map(|e| e.polynomial.clone()),
                roots: e.map(|e| all_roots(e, None)).unwrap_or_default(),
                ..base
            };
        }
        // readings: each real plane's elimination belongs to it in order
        let mut elims = p.eliminations.iter();
        let mut planes = Vec::new();
        let mut roots = Vec::new();
        for (i, pl) in p.planes.iter().enumerate() {
            let e = (pl.offsets.is_some() && pl.failure.is_none())
                .then(|| elims.next())
                .flatten();
            match e {
                Some(e) => {
                    let own: Vec<RootReport> = all_roots(e, Some(i))
                        .into_iter()
                        .filter(|r| r.kind != RootKind::Spurious)
                        .collect();
                    roots.extend(own);
                }
                None => {
                    let kind = if pl.real {
                        RootKind::Spurious
                    } else {
                        RootKind::Complex
                    };
                    roots.extend([RootReport::unsolved(kind, i), RootReport::unsolved(kind, i)]);
                }
            }
            planes.push(PlaneReport {
                pencil: Complex {
                    re: pl.pencil.re,
                    im: pl.pencil.im,
                },
                real: pl.real,
                offsets_mm: pl.offsets,
                failure: pl.failure.as_ref().map(|f| f.to_string()),
                elimination: e.map(|e| EliminationReport::new(e, Some(i))),
            });
        }
        PairRootsReport {
            quantity: Quantity::Reading,
            planes: Some(planes),
            roots,
            ..base
        }
    }
}

/// `plan --json`.
#[derive(Debug, Serialize)]
pub struct PlanReport {
    /// Half-width of the uniform noise (mm).
    pub noise_amplitude_mm: f64,
    /// σ (mm).
    pub sigma_mm: f64,
    /// Per pair.
    pub pairs: Vec<PairPlanReport>,
    /// Predicted standard deviations (Cramér–Rao at the nominal).
    pub predicted_std_mm: PredictedReport,
    /// `"length"` or `"reading"`.
    pub quantity: Quantity,
    /// The stroke margin kept for the nominal's error (mm).
    pub stroke_margin_mm: f64,
    /// Robots within the nominal's error the plan was checked to run on.
    pub checked_robots: usize,
    /// What the user should know.
    pub warnings: Vec<String>,
}

/// One pair of a plan.
#[derive(Debug, Serialize)]
pub struct PairPlanReport {
    /// The clamped legs.
    pub clamped: [Leg; 2],
    /// Reachable angles (degrees).
    pub reachable_deg: [f64; 2],
    /// Which legs limit the reachable interval.
    pub limited_by_legs: [Option<Leg>; 2],
    /// Recommended angles (degrees).
    pub angles_deg: Vec<f64>,
    /// The leg to drive.
    pub driven: Leg,
    /// The lengths to command (mm).
    pub lengths_mm: Vec<f64>,
    /// Whether each length is one pose.
    pub monotonic: bool,
    /// Predicted σ of each pose angle (degrees).
    pub predicted_angle_std_deg: Option<Vec<f64>>,
}

/// Predicted standard deviations of a plan.
#[derive(Debug, Serialize)]
pub struct PredictedReport {
    /// σ of a₁..a₆.
    pub base: Vec<Option<Point>>,
    /// σ of b₁..b₆.
    pub platform: Vec<Point>,
    /// RMS σ of the base points.
    pub rms_base: f64,
    /// RMS σ of the platform points.
    pub rms_platform: f64,
    /// σ of the offsets (readings; `null` where not estimated).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offsets: Option<Vec<Option<f64>>>,
    /// RMS σ of the estimated offsets.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_offsets: Option<f64>,
}

impl PlanReport {
    /// From a plan.
    pub fn new(p: &Plan, noise: f64) -> Self {
        PlanReport {
            noise_amplitude_mm: noise,
            sigma_mm: p.sigma,
            pairs: p
                .pairs
                .iter()
                .enumerate()
                .map(|(i, pp)| PairPlanReport {
                    clamped: pp.pair.legs(),
                    reachable_deg: [pp.reachable.lo.to_degrees(), pp.reachable.hi.to_degrees()],
                    limited_by_legs: [pp.reachable.lo_leg, pp.reachable.hi_leg],
                    angles_deg: degrees(&pp.angles),
                    driven: pp.driven,
                    lengths_mm: pp.lengths.clone(),
                    monotonic: pp.monotonic,
                    predicted_angle_std_deg: p.predicted.angles.get(i).map(|a| degrees(a)),
                })
                .collect(),
            predicted_std_mm: PredictedReport {
                base: p
                    .predicted
                    .base
                    .iter()
                    .map(|b| b.as_ref().map(p3))
                    .collect(),
                platform: p.predicted.platform.iter().map(p3).collect(),
                rms_base: p.predicted.rms_base(),
                rms_platform: p.predicted.rms_platform(),
                offsets: (p.quantity == Quantity::Reading).then(|| p.predicted.offsets.to_vec()),
                rms_offsets: p.predicted.rms_offsets(),
            },
            quantity: p.quantity,
            stroke_margin_mm: p.stroke_margin_mm,
            checked_robots: p.checked_robots,
            warnings: p.warnings.clone(),
        }
    }
}

/// Pretty JSON text of a report, with a newline.
pub fn to_text<T: Serialize>(v: &T) -> String {
    // serialising these types cannot fail: every map key is a string and every value a plain
    // number, string, list or struct (non-finite floats become null)
    serde_json::to_string_pretty(v).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}")) + "\n"
}
