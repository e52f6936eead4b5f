//! Experiment design: which pairs and poses to measure, before anyone touches the robot.
//!
//! - **Reachability.** For each pair the reachable angle interval follows from the leg strokes
//!   (`platform_model::Geometry::reachable_interval`), narrowed by a margin for the nominal's
//!   error: the real robot differs from the nominal by up to [`PlanOptions::nominal_error_mm`]
//!   per point, which moves every leg's length by up to about twice that.
//! - **Pose angles** minimise the predicted error — the Cramér–Rao bound `σ²(JᵀJ)⁻¹` of the whole
//!   experiment at the nominal (through the Schur complement of the angle block) — by coordinate
//!   descent over a grid of each angle's interval. The objective is the trace over the attachment
//!   points, and over the offsets for sensor readings.
//! - **Pairs.** With readings (unknown offsets) the pairs are chosen too: from the paper's
//!   (1,2)..(1,5), the pair that lowers the bound most is added until
//!   [`PlanOptions::pair_count`] (offsets.md §2: pairs without leg 1 identify a₁ and ρ₁ and buy
//!   back the accuracy that unknown offsets cost). `pairs` imposes them.
//! - **Driven leg.** Each pair's poses lie where one free leg's length changes monotonically,
//!   with margins (angle and length) from its turning points, so that each commanded length is one
//!   pose and is reachable on the nominal and on the real robot; the free leg leaving the widest
//!   such interval is driven.
//! - **Executable.** The plan is simulated on [`PlanOptions::robustness_trials`] robots within the
//!   nominal's error (seeded): every commanded length must be reachable and every free leg stay
//!   within the stroke. If one fails, the margins grow and the plan is made again; a plan that
//!   still fails is refused.

use platform_model::{
    AngleInterval, ClampedPair, Geometry, Leg, Measurements, Motion, Noise, PairMeasurements,
    Protocol, ProtocolPair, Quantity, Record, simulate,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::calibrate::validate_pair_set;
use crate::error::PlanError;
use crate::model::LengthModel;
use crate::stage3::{Covariance, PointStd};

/// Options of [`plan`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// Half-width of the uniform noise (mm); σ = a/√3. Default 0.001 mm.
    pub noise_amplitude: f64,
    /// Leg stroke `[min, max]` (mm); default: the nominal's `[limits]`.
    pub stroke: Option<[f64; 2]>,
    /// Pose angles are kept within ±this (degrees): the only limit without a stroke, a cap on the
    /// reachable interval with one. Default 60°.
    pub max_angle_deg: f64,
    /// Distance kept from the ends of the reachable interval (degrees). Default 2°.
    pub margin_deg: f64,
    /// Smallest angle from home and between two poses of a pair (degrees). Default 5°.
    pub min_separation_deg: f64,
    /// What the sensors record: lengths (offsets known) or readings (offsets unknown, the full
    /// model). Default lengths.
    pub quantity: Quantity,
    /// The pairs; `None`: the paper's (1,2)..(1,5) for lengths, chosen for readings.
    pub pairs: Option<Vec<ClampedPair>>,
    /// How many pairs to choose when `pairs` is `None` and the sensors record readings. Default 6.
    pub pair_count: usize,
    /// Poses per pair (≥ 4). Default 4.
    pub poses_per_pair: usize,
    /// A plan whose predicted RMS base-point deviation exceeds this (mm) is flagged. Default 1 mm.
    pub useful_mm: f64,
    /// How far (mm) the real robot may be from the nominal: every coordinate of every attachment
    /// point, and every offset, within ±this (as [`crate::CalibrationOptions::nominal_error_mm`]).
    /// Default 5 mm: the design errors of the built-in robot are up to 4.9 mm per coordinate.
    pub nominal_error_mm: f64,
    /// Robots within the nominal error on which the plan must run. Default 32.
    pub robustness_trials: usize,
    /// Seed of those robots. Default 1.
    pub seed: u64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            noise_amplitude: 0.001,
            stroke: None,
            max_angle_deg: 60.0,
            margin_deg: 2.0,
            min_separation_deg: 5.0,
            quantity: Quantity::Length,
            pairs: None,
            pair_count: 6,
            poses_per_pair: 4,
            useful_mm: 1.0,
            nominal_error_mm: 5.0,
            robustness_trials: 32,
            seed: 1,
        }
    }
}

/// The plan of one pair.
#[derive(Debug, Clone, PartialEq)]
pub struct PairPlan {
    /// The clamped legs.
    pub pair: ClampedPair,
    /// Reachable angles (radians) within the stroke (less the margin for the nominal's error),
    /// around home.
    pub reachable: AngleInterval,
    /// Recommended pose angles (radians).
    pub angles: Vec<f64>,
    /// The leg to drive.
    pub driven: Leg,
    /// The lengths to command on the driven leg (mm), one per pose.
    pub lengths: Vec<f64>,
    /// Whether the driven leg's length is monotonic over the poses with a margin from its turning
    /// points (each length is one pose). Always true of a plan: the poses are chosen within the
    /// driven leg's monotonic interval.
    pub monotonic: bool,
}

/// An experiment plan and its predicted accuracy.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Per pair.
    pub pairs: Vec<PairPlan>,
    /// What the sensors record.
    pub quantity: Quantity,
    /// σ of one measurement (mm).
    pub sigma: f64,
    /// Predicted per-coordinate standard deviations at the nominal (Cramér–Rao).
    pub predicted: PointStd,
    /// The stroke margin (mm) the plan keeps for the nominal's error.
    pub stroke_margin_mm: f64,
    /// The leg stroke the plan was made for (`None`: none known, only the angle limit).
    pub stroke: Option<[f64; 2]>,
    /// Robots within the nominal's error the plan was checked to run on.
    pub checked_robots: usize,
    /// What the user should know.
    pub warnings: Vec<String>,
}

impl Plan {
    /// The plan as a simulation protocol (driven lengths, with the angles as hints), recording
    /// lengths or readings as planned.
    pub fn protocol(&self, noise: Noise, seed: u64) -> Protocol {
        Protocol {
            noise,
            seed,
            record: match self.quantity {
                Quantity::Length => Record::Lengths,
                Quantity::Reading => Record::Readings,
            },
            pairs: self
                .pairs
                .iter()
                .map(|p| ProtocolPair {
                    pair: p.pair,
                    motion: Motion::Driven {
                        leg: p.driven,
                        lengths: p.lengths.clone(),
                        hints: Some(p.angles.clone()),
                    },
                })
                .collect(),
        }
    }
}

/// The exact lengths a geometry produces at the given angles (per pair).
pub fn exact_measurements(
    g: &Geometry,
    pairs: &[ClampedPair],
    angles: &[Vec<f64>],
) -> Measurements {
    Measurements::lengths(
        g.home_lengths(),
        pairs
            .iter()
            .zip(angles)
            .map(|(p, a)| PairMeasurements {
                pair: *p,
                driven: None,
                poses: a.iter().map(|t| g.pair_leg_lengths(*p, *t)).collect(),
            })
            .collect(),
    )
}

/// The predicted variance (per unit σ²) of an experiment: the trace of the covariance over the
/// attachment points, and over the offsets for readings (the values then are lengths less the
/// nominal's offsets, and the offsets unknowns).
fn predicted_variance(
    g: &Geometry,
    pairs: &[ClampedPair],
    angles: &[Vec<f64>],
    quantity: Quantity,
) -> Result<f64, PlanError> {
    let (model, x) = model_at(g, pairs, angles, quantity)?;
    let cov = Covariance::at(&model, &x);
    Ok(match quantity {
        Quantity::Length => cov.coordinate_trace(&model),
        Quantity::Reading => (0..model.n_global()).map(|i| cov.global[(i, i)]).sum(),
    })
}

/// The estimation problem of an experiment at the nominal, and the nominal's parameters.
fn model_at(
    g: &Geometry,
    pairs: &[ClampedPair],
    angles: &[Vec<f64>],
    quantity: Quantity,
) -> Result<(LengthModel, nalgebra::DVector<f64>), PlanError> {
    let mut m = exact_measurements(g, pairs, angles);
    let mut h = g.in_home_frame().map_err(PlanError::Nominal)?;
    if quantity == Quantity::Reading {
        let o = h.offsets.unwrap_or(g.home_lengths());
        h.offsets = Some(o);
        m.quantity = Quantity::Reading;
        m.home = std::array::from_fn(|j| m.home[j] - o[j]);
        for pm in &mut m.pairs {
            for row in &mut pm.poses {
                *row = std::array::from_fn(|j| row[j] - o[j]);
            }
        }
    }
    let model = LengthModel::new(&m);
    let x = model.pack(&h, angles);
    Ok((model, x))
}

/// The angles around home over which driving `leg` is unambiguous and robust: from 0 outwards
/// (steps of 0.1°, up to ±180°) while the leg's length keeps changing the same way, stays at least
/// `length_margin` (mm) from its extreme lengths over a turn, and the turning point is more than
/// `turn_margin` (radians) away. `None` if the leg cannot be driven at home.
fn drivable_interval(
    g: &Geometry,
    pair: ClampedPair,
    leg: Leg,
    turn_margin: f64,
    length_margin: f64,
) -> Option<(f64, f64)> {
    let s = g.leg_sinusoid(pair, leg);
    let [lmin, lmax] = s.length_range();
    // d(ℓ²)/dθ = 2 (P sin θ + Q cos θ) = 2ρ sin(θ + atan2(Q, P)): turning points at θ = −φ + nπ
    let phi = s.q.atan2(s.p);
    let slope = |t: f64| s.p * t.sin() + s.q * t.cos();
    let ok = |t: f64| {
        let l = s.length_sq(t).sqrt();
        let turning = (-3..=3).all(|n| {
            let z = -phi + n as f64 * std::f64::consts::PI;
            (z - t).abs() > turn_margin
        });
        turning && l - lmin >= length_margin && lmax - l >= length_margin
    };
    if !ok(0.0) {
        return None;
    }
    let sign0 = slope(0.0).signum();
    let step = 0.1f64.to_radians();
    let walk = |dir: f64| {
        let mut t = 0.0f64;
        while t.abs() < std::f64::consts::PI - step {
            let next = t + dir * step;
            if !ok(next) || slope(next).signum() != sign0 {
                break;
            }
            t = next;
        }
        t
    };
    Some((walk(-1.0), walk(1.0)))
}

/// Every unordered pair of legs, as (i, k) with i < k.
fn all_pairs() -> Vec<ClampedPair> {
    let mut out = Vec::new();
    for i in 1..=6 {
        for k in i + 1..=6 {
            out.push(ClampedPair::new(i, k).expect("valid legs"));
        }
    }
    out
}

/// The paper's pairs (1,2)..(1,5).
fn paper_pairs() -> Vec<ClampedPair> {
    (2..=5)
        .map(|k| ClampedPair::new(1, k).expect("valid legs"))
        .collect()
}

/// The work of one round of planning with given margins.
struct Round<'a> {
    nominal: &'a Geometry,
    opts: &'a PlanOptions,
    stroke: Option<[f64; 2]>,
    margin_mm: f64,
    margin_deg: f64,
}

impl Round<'_> {
    /// The usable angle interval of a pair and the leg to drive: reachable within the stroke
    /// narrowed by the margin, less the angular margin, capped, and within the drivable interval
    /// of the driven leg (the free leg that leaves the widest interval).
    fn interval(&self, pair: ClampedPair) -> Result<(AngleInterval, f64, f64, Leg), PlanError> {
        let cap = self.opts.max_angle_deg.to_radians();
        let margin = self.margin_deg.to_radians();
        let sep = self.opts.min_separation_deg.to_radians();
        let iv = match self.stroke {
            Some([min, max]) => {
                let narrowed = [min + self.margin_mm, max - self.margin_mm];
                let s = if narrowed[0] < narrowed[1] {
                    narrowed
                } else {
                    [min, max]
                };
                self.nominal
                    .reachable_interval(pair, s)
                    .map_err(PlanError::Nominal)?
            }
            None => AngleInterval {
                lo: -cap,
                hi: cap,
                lo_leg: None,
                hi_leg: None,
            },
        };
        let lo = (iv.lo + margin).max(-cap);
        let hi = (iv.hi - margin).min(cap);
        let length_margin = 2.0 * self.opts.nominal_error_mm + self.margin_mm;
        let best = pair
            .free_legs()
            .into_iter()
            .filter_map(|leg| {
                let (dlo, dhi) = drivable_interval(self.nominal, pair, leg, margin, length_margin)?;
                let (l, h) = (lo.max(dlo), hi.min(dhi));
                // the widest interval that still has room on both sides of home
                let width = l.abs().min(h) * (h - l);
                Some((width, l, h, leg))
            })
            .max_by(|a, b| a.0.total_cmp(&b.0));
        match best {
            Some((_, l, h, leg)) if h - l >= 4.0 * sep && h >= sep && l <= -sep => {
                Ok((iv, l, h, leg))
            }
            _ => Err(PlanError::PairCannotTurn {
                pair,
                lo_deg: iv.lo.to_degrees(),
                hi_deg: iv.hi.to_degrees(),
                poses: self.opts.poses_per_pair,
                max_angle_deg: (cap < -iv.lo || cap < iv.hi).then_some(self.opts.max_angle_deg),
                separation_deg: self.opts.min_separation_deg,
                stroke_margin_mm: if self.stroke.is_some() {
                    self.margin_mm
                } else {
                    0.0
                },
                driven: best.map(|(_, l, h, leg)| (leg, l.to_degrees(), h.to_degrees())),
                travel_margin_mm: length_margin,
            }),
        }
    }

    /// The paper-style spread (−1, −0.4, 0.45, 1 of the interval, generalised to n poses).
    fn spread(&self, lo: f64, hi: f64) -> Vec<f64> {
        let n = self.opts.poses_per_pair;
        (0..n)
            .map(|i| {
                let f = -1.0 + 2.0 * i as f64 / (n - 1) as f64;
                let f = f.signum() * (0.4 + 0.6 * f.abs());
                if f < 0.0 { -f * lo } else { f * hi }
            })
            .collect()
    }

    /// Chooses `count` pairs greedily, from the paper's, by the bound at spread angles.
    fn choose_pairs(&self, count: usize) -> Result<Vec<ClampedPair>, PlanError> {
        let mut chosen = paper_pairs();
        let mut angles: Vec<Vec<f64>> = Vec::new();
        for p in &chosen {
            let (_, lo, hi, _) = self.interval(*p)?;
            angles.push(self.spread(lo, hi));
        }
        while chosen.len() < count {
            let mut best: Option<(f64, ClampedPair, Vec<f64>)> = None;
            for cand in all_pairs() {
                if chosen
                    .iter()
                    .any(|c| c.legs().iter().all(|l| cand.is_clamped(*l)))
                {
                    continue;
                }
                let Ok((_, lo, hi, _)) = self.interval(cand) else {
                    continue;
                };
                let a = self.spread(lo, hi);
                let mut pairs = chosen.clone();
                pairs.push(cand);
                let mut all = angles.clone();
                all.push(a.clone());
                let v = predicted_variance(self.nominal, &pairs, &all, self.opts.quantity)?;
                if best.as_ref().is_none_or(|b| v < b.0) {
                    best = Some((v, cand, a));
                }
            }
            let Some((_, p, a)) = best else {
                break;
            };
            chosen.push(p);
            angles.push(a);
        }
        Ok(chosen)
    }

    /// The plan of this round.
    fn plan(&self, pairs: &[ClampedPair]) -> Result<(Vec<PairPlan>, Vec<String>), PlanError> {
        let opts = self.opts;
        let sep = opts.min_separation_deg.to_radians();
        let intervals: Vec<(AngleInterval, f64, f64, Leg)> = pairs
            .iter()
            .map(|p| self.interval(*p))
            .collect::<Result<_, _>>()?;
        let mut angles: Vec<Vec<f64>> = intervals
            .iter()
            .map(|(_, lo, hi, _)| self.spread(*lo, *hi))
            .collect();
        let n = opts.poses_per_pair;
        let feasible = |a: &[f64], i: usize, t: f64| {
            t.abs() >= sep
                && a.iter()
                    .enumerate()
                    .all(|(k, o)| k == i || (o - t).abs() >= sep)
        };
        let q = opts.quantity;
        let mut best = predicted_variance(self.nominal, pairs, &angles, q)?;
        let grid = 24;
        for _sweep in 0..3 {
            let before = best;
            for p in 0..angles.len() {
                let (_, lo, hi, _) = intervals[p];
                for i in 0..n {
                    let mut choice = angles[p][i];
                    for g in 0..=grid {
                        let t = lo + (hi - lo) * g as f64 / grid as f64;
                        if !feasible(&angles[p], i, t) {
                            continue;
                        }
                        let old = angles[p][i];
                        angles[p][i] = t;
                        let v = predicted_variance(self.nominal, pairs, &angles, q)?;
                        angles[p][i] = old;
                        if v < best {
                            best = v;
                            choice = t;
                        }
                    }
                    angles[p][i] = choice;
                }
            }
            if best > 0.999 * before {
                break;
            }
        }
        let mut out = Vec::new();
        for ((pair, (iv, _, _, driven)), a) in pairs.iter().zip(&intervals).zip(angles.iter_mut()) {
            a.sort_by(f64::total_cmp);
            let lengths = a
                .iter()
                .map(|t| self.nominal.pair_leg_lengths(*pair, *t)[driven.index()])
                .collect();
            out.push(PairPlan {
                pair: *pair,
                reachable: *iv,
                angles: a.clone(),
                driven: *driven,
                lengths,
                monotonic: true,
            });
        }
        Ok((out, Vec::new()))
    }
}

/// A robot within `error` mm of `g`: every coordinate of every point moved uniformly within
/// ±`error` (a point by up to √3·`error`), offsets (if any) by up to `error`; `None` if that makes
/// no valid geometry.
fn nearby_robot(g: &Geometry, error: f64, rng: &mut ChaCha8Rng) -> Option<Geometry> {
    let h = error;
    let mut d = || {
        nalgebra::Vector3::new(
            rng.random_range(-h..=h),
            rng.random_range(-h..=h),
            rng.random_range(-h..=h),
        )
    };
    let base = std::array::from_fn(|i| g.base()[i] + d());
    let platform = std::array::from_fn(|i| g.platform()[i] + d());
    let out = Geometry::new(g.name(), base, platform, *g.home()).ok()?;
    let out = match g.stroke() {
        Some(s) => out.with_stroke(s).ok()?,
        None => out,
    };
    match g.offsets() {
        Some(o) => {
            let o: [f64; 6] = std::array::from_fn(|j| o[j] + rng.random_range(-error..=error));
            out.with_offsets(o).ok()
        }
        None => Some(out),
    }
}

/// The first failure of the plan on robots within the nominal's error, if any.
fn check_executable(
    nominal: &Geometry,
    pairs: &[PairPlan],
    quantity: Quantity,
    opts: &PlanOptions,
) -> Option<String> {
    let plan = Plan {
        pairs: pairs.to_vec(),
        quantity,
        sigma: 0.0,
        predicted: PointStd {
            base: [None; 6],
            platform: [nalgebra::Vector3::zeros(); 6],
            offsets: [None; 6],
            angles: Vec::new(),
            rank: 0,
            n_params: 0,
            condition: 0.0,
        },
        stroke_margin_mm: 0.0,
        stroke: None,
        checked_robots: 0,
        warnings: Vec::new(),
    };
    let mut protocol = plan.protocol(Noise::None, 0);
    protocol.record = Record::Lengths;
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let stroke = opts.stroke.or(nominal.stroke());
    for _ in 0..opts.robustness_trials {
        let Some(r) = nearby_robot(nominal, opts.nominal_error_mm, &mut rng) else {
            continue;
        };
        let r = match stroke {
            Some(s) => match r.clone().with_stroke(s) {
                Ok(r) => r,
                Err(_) => continue, // its home pose is outside the stroke: not this plan's fault
            },
            None => r,
        };
        if let Err(e) = simulate(&r, &protocol) {
            return Some(pose_failure(&protocol, e));
        }
    }
    None
}

/// A simulation failure of a plan's protocol in the plan's terms: `pair (1,2), pose 4: …` rather
/// than the protocol key `pair[0].lengths[3]` (there is no protocol file yet).
fn pose_failure(protocol: &Protocol, e: platform_model::ModelError) -> String {
    if let platform_model::ModelError::InvalidKey { key, problem } = &e {
        let index = |s: &str| -> Option<usize> { s.split(']').next()?.parse().ok() };
        let mut parts = key.split('[').skip(1);
        if let (Some(i), Some(j)) = (parts.next().and_then(index), parts.next().and_then(index))
            && let Some(pair) = protocol.pairs.get(i)
        {
            return format!("pair {}, pose {}: {problem}", pair.pair, j + 1);
        }
    }
    e.to_string()
}

/// Designs the experiment on the nominal geometry.
///
/// ```
/// use calib_solver::{plan, PlanOptions};
/// let nominal = platform_model::builtin("nategh-agheli-2009").unwrap();
/// let p = plan(&nominal, &PlanOptions::default()).unwrap();
/// assert_eq!(p.pairs.len(), 4);
/// for pp in &p.pairs {
///     assert_eq!(pp.angles.len(), 4);
///     assert!(pp.angles.iter().all(|a| a.abs() <= 60f64.to_radians() + 1e-12));
/// }
/// assert!(p.predicted.rms_base() < 0.1); // 1 µm noise, wide angles: well under 0.1 mm
/// ```
pub fn plan(nominal: &Geometry, opts: &PlanOptions) -> Result<Plan, PlanError> {
    if opts.poses_per_pair < 4 {
        return Err(PlanError::TooFewPoses {
            requested: opts.poses_per_pair,
        });
    }
    if !(opts.noise_amplitude.is_finite() && opts.noise_amplitude > 0.0) {
        return Err(PlanError::Noise {
            value: opts.noise_amplitude,
        });
    }
    if !(opts.nominal_error_mm.is_finite() && opts.nominal_error_mm >= 0.0) {
        return Err(PlanError::NominalError {
            value: opts.nominal_error_mm,
        });
    }
    if let Some(p) = &opts.pairs {
        validate_pair_set(p).map_err(PlanError::Pairs)?;
    }
    let sigma = opts.noise_amplitude / 3f64.sqrt();
    let stroke = opts.stroke.or(nominal.stroke());
    if let Some(s) = stroke {
        nominal.clone().with_stroke(s).map_err(PlanError::Nominal)?;
    }
    /// Rounds of growing margins before a plan that some nearby robot cannot run is refused.
    const ROUNDS: usize = 5;
    let mut failure = String::new();
    for round in 0..ROUNDS {
        // each round widens the margins by the nominal error (and 2°)
        let r = Round {
            nominal,
            opts,
            stroke,
            margin_mm: (2 + round) as f64 * opts.nominal_error_mm,
            margin_deg: opts.margin_deg + 2.0 * round as f64,
        };
        let pairs = match (&opts.pairs, opts.quantity) {
            (Some(p), _) => p.clone(),
            (None, Quantity::Length) => paper_pairs(),
            (None, Quantity::Reading) => r.choose_pairs(opts.pair_count.max(4))?,
        };
        validate_pair_set(&pairs).map_err(PlanError::Pairs)?;
        let (pairs_plan, mut warnings) = match r.plan(&pairs) {
            Ok(p) => p,
            Err(e) if round > 0 => {
                failure = format!("{failure}; with wider margins: {e}");
                break;
            }
            Err(e) => return Err(e),
        };
        if let Some(f) = check_executable(nominal, &pairs_plan, opts.quantity, opts) {
            failure = f;
            continue;
        }
        let angles: Vec<Vec<f64>> = pairs_plan.iter().map(|p| p.angles.clone()).collect();
        let (model, x) = model_at(nominal, &pairs, &angles, opts.quantity)?;
        let predicted = Covariance::at(&model, &x).point_std(&model, sigma);
        if stroke.is_none() {
            warnings.push(format!(
                "no leg stroke known (give --stroke or [limits] in the nominal): angles kept within ±{}°",
                opts.max_angle_deg
            ));
        }
        if predicted.rms_base() > opts.useful_mm {
            // what drives the error, so that the user can see which lever is theirs
            let narrowest = pairs_plan
                .iter()
                .map(|p| p.angles.iter().fold(0.0f64, |m, a| m.max(a.abs())))
                .fold(f64::INFINITY, f64::min)
                .to_degrees();
            warnings.push(format!(
                "predicted RMS error of the base points is {:.3} mm at {} mm noise: this plan cannot reach a useful accuracy ({} mm). The error is proportional to the noise ({:.3} mm at 0.001 mm), falls roughly like 1/θ⁴ with the pose angles (the narrowest pair here turns at most {:.1}°) and with more pairs ({} here): lower the noise, widen the stroke or the angles, or add pairs",
                predicted.rms_base(),
                platform_model::Num(opts.noise_amplitude),
                platform_model::Num(opts.useful_mm),
                predicted.rms_base() * 0.001 / opts.noise_amplitude,
                narrowest,
                pairs_plan.len()
            ));
        }
        return Ok(Plan {
            pairs: pairs_plan,
            quantity: opts.quantity,
            sigma,
            predicted,
            stroke_margin_mm: r.margin_mm,
            stroke,
            checked_robots: opts.robustness_trials,
            warnings,
        });
    }
    Err(PlanError::NotExecutable {
        nominal_error: opts.nominal_error_mm,
        failure,
    })
}
