//! The whole calibration: stage 1 per pair, every branch through stages 2 and 3, exact
//! symmetries, ranking.

use nalgebra::DVector;
use platform_model::{ClampedPair, Geometry, HomeGeometry, Measurements};

use crate::error::SolveError;
use crate::model::LengthModel;
use crate::stage1::{PairStage1, Stage1Options, stage1_bezoutian, stage1_linear};
use crate::stage2::{PairInvariants, Stage2Result, stage2};
use crate::stage3::{
    PointStd, Refinement, Stage3Options, Termination, covariance_std, geometry_variance, refine,
};

/// Options of the calibration.
#[derive(Debug, Clone)]
pub struct CalibrationOptions {
    /// Stage 1.
    pub stage1: Stage1Options,
    /// Stage 3.
    pub stage3: Stage3Options,
    /// Known standard deviation of one length measurement (mm); if `None` it is estimated from the
    /// best candidate's residual, `σ² = SSR/(m − n)`.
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
    /// Refined solutions closer than this (mm, largest point distance) are one candidate. Default 1e-3.
    pub dedup_mm: f64,
    /// A best candidate whose predicted RMS standard deviation over the identified points exceeds
    /// this (mm) is not a usable calibration (typically: pose angles too small, method.md §2).
    /// Default 25 mm: several times the design errors of any hexapod, so the calibration would
    /// say nothing beyond the nominal (a ±10° plan predicts 50–300 mm, ±20° 5–20 mm).
    pub max_std_mm: f64,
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
        }
    }
}

/// Where a candidate comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// Stages 1–2 with this stage-1 candidate index per pair, then stage 3.
    Branch(Vec<usize>),
    /// Stage 3 started from the nominal geometry (the fall-back that always runs).
    Nominal,
    /// An exact image of another candidate: mirror `z → −z` (`mirror`) and/or the radial dual of
    /// the legs flagged in `radial` (see [`radial_dual`]).
    Image {
        /// Index of the refined solution it is an image of, in [`Calibration::solutions`].
        of: usize,
        /// Mirrored.
        mirror: bool,
        /// Legs (0-based) whose |a_j| and |b_j| are swapped.
        radial: [bool; 6],
    },
}

/// One candidate calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Attachment points in the home frame (a₁ is not identified: copied from the nominal).
    pub geometry: HomeGeometry,
    /// Pose angles (radians), pair by pair.
    pub angles: Vec<Vec<f64>>,
    /// Parameter vector of [`LengthModel`].
    pub params: DVector<f64>,
    /// RMS of the length residuals (mm).
    pub rms: f64,
    /// Largest |residual| (mm).
    pub max_residual: f64,
    /// Root-sum-square distance to the nominal over every identified point (mm).
    pub distance_to_nominal: f64,
    /// Largest single-point distance to the nominal (mm).
    pub max_point_distance: f64,
    /// Where it comes from.
    pub origin: Origin,
    /// Whether it ties with the best residual (an exact-fit alternative when noise-free).
    pub ties_best: bool,
    /// How its refinement ended (images inherit their source's).
    pub termination: Termination,
}

/// Stage-2 summary of one branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchReport {
    /// Stage-1 candidate index per pair.
    pub choice: Vec<usize>,
    /// The stage-2 result.
    pub stage2: Stage2Result,
    /// Stage-3 RMS (mm) from this branch's start.
    pub refined_rms: f64,
}

/// The result of a calibration.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The nominal in its home frame.
    pub nominal: HomeGeometry,
    /// The estimation problem.
    pub model: LengthModel,
    /// Stage 1 per pair (empty if the algebraic stages were skipped).
    pub stage1: Vec<PairStage1>,
    /// Largest angle difference (radians) between the Bézoutian and the closed-form route, per pair.
    pub linear_agreement: Vec<Option<f64>>,
    /// Every branch through stage 2.
    pub branches: Vec<BranchReport>,
    /// Distinct refined solutions (before symmetric images), as indices into `candidates`.
    pub solutions: Vec<usize>,
    /// All candidates, best first.
    pub candidates: Vec<Candidate>,
    /// σ used for the uncertainty (mm).
    pub sigma: f64,
    /// Whether σ was estimated from the residual.
    pub sigma_estimated: bool,
    /// Degrees of freedom m − n.
    pub dof: usize,
    /// What the user should know (degenerate stages, fall-backs).
    pub warnings: Vec<String>,
}

impl Calibration {
    /// The best candidate.
    pub fn best(&self) -> &Candidate {
        &self.candidates[0]
    }
    /// Per-coordinate standard deviations of candidate `i`, `σ (JᵀJ)^(-1/2)` at its parameters.
    pub fn std(&self, i: usize) -> PointStd {
        covariance_std(&self.model, &self.candidates[i].params, self.sigma)
    }
    /// Number of candidates tying with the best (exact-fit alternatives when noise-free).
    pub fn ties(&self) -> usize {
        self.candidates.iter().filter(|c| c.ties_best).count()
    }
}

/// The radial dual of leg j: `(a_j, b_j) ↦ (|b_j|/|a_j| · a_j, |a_j|/|b_j| · b_j)`.
///
/// With every rotation axis through b₁ = 0, `L² = |a|² + |b|² − 2 aᵀR b` and `aᵀRb` depends only on
/// `|a||b|` and the directions: swapping the two lengths changes no leg length at any pose, so the
/// dual fits every measurement exactly as well. It is the second root of the stage-2 home equation.
pub fn radial_dual(g: &HomeGeometry, legs: [bool; 6]) -> HomeGeometry {
    let mut out = *g;
    for j in 1..6 {
        if legs[j] {
            let (na, nb) = (g.base[j].norm(), g.platform[j].norm());
            if na > 0.0 && nb > 0.0 {
                out.base[j] = g.base[j] * (nb / na);
                out.platform[j] = g.platform[j] * (na / nb);
            }
        }
    }
    out
}

fn distances(g: &HomeGeometry, nominal: &HomeGeometry, identified: [bool; 6]) -> (f64, f64) {
    let mut ss = 0.0;
    let mut mx = 0.0f64;
    for j in 0..6 {
        if identified[j] {
            let d = (g.base[j] - nominal.base[j]).norm();
            ss += d * d;
            mx = mx.max(d);
        }
        if j > 0 {
            let d = (g.platform[j] - nominal.platform[j]).norm();
            ss += d * d;
            mx = mx.max(d);
        }
    }
    (ss.sqrt(), mx)
}

/// The angle (radians) of one pose that best fits its free lengths on a given geometry.
///
/// Each free leg's squared length is a sinusoid `K − 2(P cos θ − Q sin θ)` of the angle (see
/// `platform_model::LegSinusoid`), so the least-squares cost is cheap to scan over the whole
/// turn (a 1° grid, built by rotating (cos, sin) incrementally), then a few Newton steps polish
/// the best grid point.
pub fn fit_pose_angle(g: &HomeGeometry, pair: ClampedPair, lengths: &[f64; 6]) -> f64 {
    let c = g.platform[pair.first()];
    let e = g.platform[pair.second()] - c;
    if e.norm() == 0.0 {
        return 0.0;
    }
    let v = e / e.norm();
    let free = pair.free_legs();
    let sin: [[f64; 3]; 4] = std::array::from_fn(|n| {
        let j = free[n];
        let a = g.base[j] - c;
        let b = g.platform[j] - c;
        let (va, vb) = (v.dot(&a), v.dot(&b));
        [
            a.norm_squared() + b.norm_squared() - 2.0 * va * vb,
            b.dot(&a) - va * vb,
            b.dot(&v.cross(&a)),
        ]
    });
    let target: [f64; 4] = std::array::from_fn(|n| lengths[free[n]]);
    // cost and its first two derivatives in θ
    let eval = |co: f64, si: f64| {
        let mut f = 0.0;
        let mut d1 = 0.0;
        let mut d2 = 0.0;
        for n in 0..4 {
            let [k, p, q] = sin[n];
            let l2 = (k - 2.0 * (p * co - q * si)).max(1e-300);
            let l = l2.sqrt();
            let dl2 = 2.0 * (p * si + q * co);
            let ddl2 = 2.0 * (p * co - q * si);
            let dl = dl2 / (2.0 * l);
            let ddl = ddl2 / (2.0 * l) - dl2 * dl2 / (4.0 * l2 * l);
            let r = l - target[n];
            f += r * r;
            d1 += 2.0 * r * dl;
            d2 += 2.0 * (dl * dl + r * ddl);
        }
        (f, d1, d2)
    };
    let steps = 360;
    let (dc, ds) = (std::f64::consts::TAU / steps as f64).sin_cos();
    let (mut co, mut si) = (-1.0f64, 0.0f64); // θ = −π
    let mut best = (f64::INFINITY, 0usize);
    for i in 0..steps {
        let (f, _, _) = eval(co, si);
        if f < best.0 {
            best = (f, i);
        }
        (co, si) = (co * ds - si * dc, si * ds + co * dc);
    }
    let mut t = -std::f64::consts::PI + std::f64::consts::TAU * best.1 as f64 / steps as f64;
    for _ in 0..20 {
        let (f, d1, d2) = eval(t.cos(), t.sin());
        let step = if d2 > 0.0 {
            d1 / d2
        } else {
            d1.signum() * 1e-3
        };
        let step = step.clamp(-0.02, 0.02);
        // only accept steps that do not increase the cost
        let tn = t - step;
        if eval(tn.cos(), tn.sin()).0 > f {
            break;
        }
        t = tn;
        if step.abs() < 1e-14 {
            break;
        }
    }
    platform_model::wrap(t)
}

fn validate(m: &Measurements) -> Result<bool, SolveError> {
    let mut seen: Vec<[usize; 2]> = Vec::new();
    let mut all_with_leg1 = true;
    for pm in &m.pairs {
        let [p, k] = pm.pair.legs();
        if pm.poses.len() < 4 {
            return Err(SolveError::TooFewPoses {
                p,
                k,
                got: pm.poses.len(),
            });
        }
        let key = if p < k { [p, k] } else { [k, p] };
        if seen.contains(&key) {
            return Err(SolveError::DuplicatePair { p, k });
        }
        seen.push(key);
        if p != 1 {
            all_with_leg1 = false;
        }
    }
    // every platform point b2..b6 needs an axis or enough free-leg equations: require that every
    // leg 2..6 is free in at least two pairs and that there are at least 3 pairs
    if m.pairs.len() < 3 {
        return Err(SolveError::NotEnoughPairs {
            problem: format!(
                "{} clamped pair(s) given; at least 3 are needed to identify the attachment points (the paper uses (1,2)..(1,5))",
                m.pairs.len()
            ),
        });
    }
    for j in 1..6 {
        let n = m.pairs.iter().filter(|pm| !pm.pair.is_clamped(j)).count();
        if n < 2 {
            return Err(SolveError::NotEnoughPairs {
                problem: format!(
                    "leg {} is free in only {n} pair(s); it must be free in at least 2",
                    j + 1
                ),
            });
        }
    }
    Ok(all_with_leg1)
}

struct Start {
    origin: Origin,
    params: DVector<f64>,
}

/// Calibrates: every real branch of stages 1–2 plus a start from the nominal, refined by stage 3,
/// with their exact symmetric images, ranked by residual (ties within the noise) then by distance
/// to the nominal.
///
/// ```
/// use platform_model::{builtin, parse_protocol, simulate};
/// use calib_solver::{calibrate, CalibrationOptions};
/// let truth = builtin("nategh-agheli-2009-measured").unwrap();
/// let nominal = builtin("nategh-agheli-2009").unwrap();
/// let mut text = String::new();
/// for k in 2..=5 { text += &format!("[[pair]]\nclamped = [1, {k}]\nangles = [-60, -25, 30, 65]\n"); }
/// let m = simulate(&truth, &parse_protocol(&text).unwrap()).unwrap().measurements;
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
    let algebraic = validate(m)?;
    let nominal_h = nominal.in_home_frame().map_err(|e| SolveError::Nominal {
        message: e.to_string(),
    })?;
    let model = LengthModel::new(m);
    let identified = model.identified_legs();
    let mut warnings = Vec::new();
    let mut starts: Vec<Start> = Vec::new();
    let mut stage1_results = Vec::new();
    let mut linear_agreement = Vec::new();
    let mut branches = Vec::new();
    let mut branch_starts = Vec::new();

    if algebraic {
        let mut ok = true;
        for pm in &m.pairs {
            match stage1_bezoutian(&m.home, pm, &opts.stage1) {
                Ok(s) => {
                    if s.candidates().is_empty() {
                        let tau_sq = s
                            .roots
                            .iter()
                            .filter(|r| r.kind == crate::RootKind::Complex)
                            .map(|r| (r.t1 * r.t1).re)
                            .next()
                            .unwrap_or(f64::NAN);
                        let [p, k] = pm.pair.legs();
                        warnings.push(SolveError::NoRealCandidate { p, k, tau_sq }.to_string());
                        ok = false;
                    }
                    let agree = stage1_linear(&m.home, pm)
                        .ok()
                        .and_then(|lin| s.agreement_with(&lin));
                    linear_agreement.push(agree);
                    stage1_results.push(s);
                }
                Err(e) => {
                    warnings.push(format!(
                        "stage 1 failed, falling back to stage 3 from the nominal: {e}"
                    ));
                    ok = false;
                }
            }
        }
        if ok {
            let counts: Vec<usize> = stage1_results
                .iter()
                .map(|s| s.candidates().len())
                .collect();
            let total: usize = counts.iter().product();
            // every pair has exactly the mirror pair (θ, X, Y) / (−θ, X, −Y) as its candidates
            let mirror_pairs = stage1_results.iter().all(|s| {
                let c = s.candidates();
                c.len() == 2
                    && c[0]
                        .angles
                        .iter()
                        .zip(&c[1].angles)
                        .all(|(a, b)| (a + b).abs() <= 1e-9 * (1.0 + a.abs()))
            });
            let mut choice = vec![0usize; counts.len()];
            for _ in 0..total.min(4096) {
                let inv: Vec<PairInvariants> = stage1_results
                    .iter()
                    .zip(&choice)
                    .map(|(s, &c)| PairInvariants::new(s.pair.second(), s.free, s.candidates()[c]))
                    .collect();
                // a branch and its complement (every pair's mirror choice flipped) are exact
                // mirror images (X unchanged, Y negated): stage 2 of one, mirrored z → −z, is the
                // other's, with the same residual
                let mirrored = if mirror_pairs {
                    // with two candidates per pair, choices are 0 or 1
                    let complement: Vec<usize> = choice.iter().map(|c| 1 - c).collect();
                    branches
                        .iter()
                        .find(|b: &&BranchReport| b.choice == complement)
                        .map(|b| b.stage2.mirrored())
                } else {
                    None
                };
                let s2 = match mirrored {
                    Some(s2) => s2,
                    None => stage2(&inv, &nominal_h, &m.home),
                };
                let pick = s2.nearest_choice(&nominal_h);
                if let Some(g) = s2.geometry(pick, &nominal_h) {
                    let angles: Vec<Vec<f64>> = stage1_results
                        .iter()
                        .zip(&choice)
                        .map(|(s, &c)| s.candidates()[c].angles.clone())
                        .collect();
                    branch_starts.push(branches.len());
                    starts.push(Start {
                        origin: Origin::Branch(choice.clone()),
                        params: model.pack(&g, &angles),
                    });
                }
                branches.push(BranchReport {
                    choice: choice.clone(),
                    stage2: s2,
                    refined_rms: f64::NAN,
                });
                // next combination (odometer)
                for (c, n) in choice.iter_mut().zip(&counts) {
                    *c += 1;
                    if *c < *n {
                        break;
                    }
                    *c = 0;
                }
            }
            if branches.iter().all(|b| b.stage2.rank_deficient) {
                warnings.push(
                    "stage 2 is rank-deficient (coplanar or symmetric platform joints make the X equations dependent): its start is unreliable; stage 3 from the nominal also runs".into(),
                );
            }
        }
    } else {
        warnings.push(
            "some pairs do not clamp leg 1: stages 1-2 skipped, stage 3 from the nominal only"
                .into(),
        );
    }
    // the nominal start always runs: angles fitted to the nominal geometry
    let nominal_angles: Vec<Vec<f64>> = m
        .pairs
        .iter()
        .map(|pm| {
            pm.poses
                .iter()
                .map(|l| fit_pose_angle(&nominal_h, pm.pair, l))
                .collect()
        })
        .collect();
    starts.push(Start {
        origin: Origin::Nominal,
        params: model.pack(&nominal_h, &nominal_angles),
    });

    // Stage 3 from every start. Starts that are the same up to an exact symmetry (a mirror pair
    // of branches converges to mirror images) are refined once: their images come back below.
    let radial_ok = algebraic;
    let max_rms = match opts.sigma {
        Some(s) => opts.max_rms_mm.max(10.0 * s),
        None => opts.max_rms_mm,
    };
    let stage3_opts = Stage3Options {
        stall_above_rms: max_rms,
        ..opts.stage3
    };
    let mut canon_starts: Vec<HomeGeometry> = Vec::new();
    let mut refined: Vec<(Origin, Refinement)> = Vec::with_capacity(starts.len());
    for (si, s) in starts.into_iter().enumerate() {
        let (g, _) = model.unpack(&s.params, &nominal_h);
        let (cg, _, _) = canonical(&g, &nominal_h, identified, radial_ok);
        if let Some(prev) = canon_starts
            .iter()
            .position(|c| max_diff(c, &cg, identified) < opts.dedup_mm)
        {
            if let (Some(&b), Some(&pb)) = (branch_starts.get(si), branch_starts.get(prev)) {
                branches[b].refined_rms = branches[pb].refined_rms;
            }
            canon_starts.push(cg);
            continue;
        }
        canon_starts.push(cg);
        let r = refine(&model, s.params, &stage3_opts);
        if let Some(&b) = branch_starts.get(si) {
            branches[b].refined_rms = r.rms;
        }
        refined.push((s.origin, r));
    }
    // distinct solutions, each in the canonical form of its symmetry class (mirror and radial
    // variant nearest the nominal)
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut solutions = Vec::new();
    for (origin, r) in refined {
        if !r.rms.is_finite() {
            continue;
        }
        let (g, angles) = model.unpack(&r.params, &nominal_h);
        let (g, mirror, _) = canonical(&g, &nominal_h, identified, radial_ok);
        let angles = if mirror { negate(&angles) } else { angles };
        let params = model.pack(&g, &angles);
        let c = make_candidate(&model, &nominal_h, g, angles, params, origin, r.termination);
        match candidates
            .iter()
            .position(|x| max_diff(&x.geometry, &c.geometry, identified) < opts.dedup_mm)
        {
            Some(i) => {
                // the same solution from two starts: keep the earlier (branches come before the
                // nominal start) unless the later fits clearly better
                if c.rms < 0.999 * candidates[i].rms {
                    candidates[i] = c;
                }
            }
            None => {
                solutions.push(candidates.len());
                candidates.push(c);
            }
        }
    }
    if candidates.is_empty() {
        return Err(SolveError::NoSolution {
            reason: "every refinement diverged (non-finite residuals)".into(),
        });
    }
    // exact symmetric images: they fit every length exactly as well as their source, so they
    // carry its residual (tested in `images_fit_exactly_as_well`)
    if opts.symmetric_images {
        let n_sol = candidates.len();
        let masks = if radial_ok { 32 } else { 1 };
        for of in 0..n_sol {
            let src = candidates[of].clone();
            for mirror in [false, true] {
                for mask in 0..masks {
                    if !mirror && mask == 0 {
                        continue;
                    }
                    let radial: [bool; 6] =
                        std::array::from_fn(|j| j > 0 && (mask >> (j - 1)) & 1 == 1);
                    let (g, angles) = image(&src.geometry, &src.angles, mirror, radial);
                    if max_diff(&g, &src.geometry, identified) < opts.dedup_mm {
                        continue; // a symmetric robot is its own image
                    }
                    let (distance_to_nominal, max_point_distance) =
                        distances(&g, &nominal_h, identified);
                    candidates.push(Candidate {
                        params: model.pack(&g, &angles),
                        geometry: g,
                        angles,
                        distance_to_nominal,
                        max_point_distance,
                        origin: Origin::Image { of, mirror, radial },
                        ..src.clone()
                    });
                }
            }
        }
    }
    // ranking
    let best_rms = candidates
        .iter()
        .map(|c| c.rms)
        .fold(f64::INFINITY, f64::min);
    let dof_f = (model.n_residuals().saturating_sub(model.n_params())).max(1) as f64;
    // rms² · m = SSR: SSR_i ≤ SSR_best (1 + k²/dof)
    let tie =
        best_rms * (1.0 + opts.tie_sigmas * opts.tie_sigmas / dof_f).sqrt() + opts.tie_floor_mm;
    for c in &mut candidates {
        c.ties_best = c.rms <= tie;
    }
    let mut order: Vec<usize> = (0..candidates.len()).collect();
    order.sort_by(|&a, &b| {
        let (ca, cb) = (&candidates[a], &candidates[b]);
        cb.ties_best
            .cmp(&ca.ties_best)
            .then_with(|| {
                if ca.ties_best {
                    ca.distance_to_nominal.total_cmp(&cb.distance_to_nominal)
                } else {
                    ca.rms.total_cmp(&cb.rms)
                }
            })
            .then_with(|| ca.distance_to_nominal.total_cmp(&cb.distance_to_nominal))
    });
    let mut new_pos = vec![0; candidates.len()];
    for (pos, &old) in order.iter().enumerate() {
        new_pos[old] = pos;
    }
    let mut sorted: Vec<Candidate> = order.iter().map(|&i| candidates[i].clone()).collect();
    for c in &mut sorted {
        if let Origin::Image { of, .. } = &mut c.origin {
            *of = solutions.iter().position(|&s| s == *of).unwrap_or(*of);
        }
    }
    let solutions: Vec<usize> = solutions.iter().map(|&s| new_pos[s]).collect();
    let dof = model.n_residuals().saturating_sub(model.n_params());
    let (sigma, sigma_estimated) = match opts.sigma {
        Some(s) => (s, false),
        None => {
            let ssr = sorted[0].rms * sorted[0].rms * model.n_residuals() as f64;
            ((ssr / dof.max(1) as f64).sqrt(), true)
        }
    };
    if sorted[0].rms > max_rms {
        let mut reason = format!(
            "the best fit leaves an RMS residual of {:.4} mm (limit {max_rms} mm): the data are not those of this robot under the clamped-pair protocol, or the noise is far too large",
            sorted[0].rms
        );
        if !warnings.is_empty() {
            reason += &format!(" ({})", warnings.join("; "));
        }
        return Err(SolveError::NoSolution { reason });
    }
    let points = identified.iter().filter(|x| **x).count() + 5;
    let predicted = sigma * (geometry_variance(&model, &sorted[0].params) / points as f64).sqrt();
    if predicted.is_nan() || predicted > opts.max_std_mm {
        return Err(SolveError::NoSolution {
            reason: format!(
                "the data do not determine the robot usefully: the predicted RMS error of the attachment points is {predicted:.3} mm (limit {} mm) at σ = {sigma:.2e} mm; the pose angles are probably too small (the error grows roughly like 1/θ⁴): spread the poses wider (see `gough-calib plan`)",
                opts.max_std_mm
            ),
        });
    }
    Ok(Calibration {
        nominal: nominal_h,
        model,
        stage1: stage1_results,
        linear_agreement,
        branches,
        solutions,
        candidates: sorted,
        sigma,
        sigma_estimated,
        dof,
        warnings,
    })
}

fn negate(angles: &[Vec<f64>]) -> Vec<Vec<f64>> {
    angles
        .iter()
        .map(|a| a.iter().map(|t| -t).collect())
        .collect()
}

/// The image of a solution under the mirror `z → −z` (angles negated) and radial duals.
pub fn image(
    g: &HomeGeometry,
    angles: &[Vec<f64>],
    mirror: bool,
    radial: [bool; 6],
) -> (HomeGeometry, Vec<Vec<f64>>) {
    let d = radial_dual(g, radial);
    if mirror {
        (d.mirrored(), negate(angles))
    } else {
        (d, angles.to_vec())
    }
}

/// The member of a solution's symmetry class nearest the nominal: per leg the radial variant
/// nearer the nominal, and the mirror choice with the smaller total distance.
fn canonical(
    g: &HomeGeometry,
    nominal: &HomeGeometry,
    identified: [bool; 6],
    radial_ok: bool,
) -> (HomeGeometry, bool, [bool; 6]) {
    let mut best: Option<(f64, HomeGeometry, bool, [bool; 6])> = None;
    for mirror in [false, true] {
        let base = if mirror { g.mirrored() } else { *g };
        let mut radial = [false; 6];
        if radial_ok {
            let dual = radial_dual(&base, [true; 6]);
            for j in 1..6 {
                let d0 = (base.base[j] - nominal.base[j]).norm_squared()
                    + (base.platform[j] - nominal.platform[j]).norm_squared();
                let d1 = (dual.base[j] - nominal.base[j]).norm_squared()
                    + (dual.platform[j] - nominal.platform[j]).norm_squared();
                radial[j] = d1 < d0;
            }
        }
        let c = radial_dual(&base, radial);
        let d = distances(&c, nominal, identified).0;
        if best.as_ref().is_none_or(|b| d < b.0) {
            best = Some((d, c, mirror, radial));
        }
    }
    let (_, c, mirror, radial) = best.expect("two options were tried");
    (c, mirror, radial)
}

fn max_diff(a: &HomeGeometry, b: &HomeGeometry, identified: [bool; 6]) -> f64 {
    let mut m = 0.0f64;
    for j in 0..6 {
        if identified[j] {
            m = m.max((a.base[j] - b.base[j]).norm());
        }
        m = m.max((a.platform[j] - b.platform[j]).norm());
    }
    m
}

fn make_candidate(
    model: &LengthModel,
    nominal: &HomeGeometry,
    geometry: HomeGeometry,
    angles: Vec<Vec<f64>>,
    params: DVector<f64>,
    origin: Origin,
    termination: Termination,
) -> Candidate {
    let r = model.residuals(&params);
    let (distance_to_nominal, max_point_distance) =
        distances(&geometry, nominal, model.identified_legs());
    Candidate {
        geometry,
        angles,
        rms: (r.norm_squared() / r.len() as f64).sqrt(),
        max_residual: r.amax(),
        params,
        distance_to_nominal,
        max_point_distance,
        origin,
        ties_best: false,
        termination,
    }
}

/// Errors of a candidate against a known truth (both in the home frame): RMS over the identified
/// base points and over b₂..b₆ of the 3-D point error, and the largest point error.
pub fn point_errors(
    c: &HomeGeometry,
    truth: &HomeGeometry,
    identified: [bool; 6],
) -> (f64, f64, f64) {
    let mut sb = 0.0;
    let mut nb = 0;
    let mut sp = 0.0;
    let mut mx = 0.0f64;
    for j in 0..6 {
        if identified[j] {
            let d = (c.base[j] - truth.base[j]).norm();
            sb += d * d;
            nb += 1;
            mx = mx.max(d);
        }
        if j > 0 {
            let d = (c.platform[j] - truth.platform[j]).norm();
            sp += d * d;
            mx = mx.max(d);
        }
    }
    ((sb / nb.max(1) as f64).sqrt(), (sp / 5.0).sqrt(), mx)
}
