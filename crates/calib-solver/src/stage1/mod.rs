//! Stage 1: eliminate the rotation angles of one clamped pair.
//!
//! For a pair clamped at home and its free legs j, poses i, with recorded values `q` (lengths, or
//! sensor readings with `L = ρ + q`), `d⁰_ij = (q_ij² − q_0j²)/2` and `Δq_ij = q_ij − q_0j`,
//!
//! ```text
//! d_ij(ρ_j) = d⁰_ij + ρ_j Δq_ij = (1 − cos θ_i) X_j + sin θ_i Y_j,
//! ```
//!
//! i.e. `D(ρ) = D⁰ + ΔQ diag(ρ) = F H` with `F` the N×2 matrix of rows `(1 − cos θ_i, sin θ_i)`
//! and `H` the 2×4 matrix of rows X, Y: D has rank 2. In coordinates centred on the pair's first
//! clamped joint b_p (`a' = a − b_p`, `b' = b − b_p`, `v` the unit axis towards b_k),
//! `X_j = b'_jᵀ(I − v vᵀ) a'_j` and `Y_j = b'_jᵀ [v]× a'_j`, for any clamped pair
//! (`shared/design/offsets.md` §4). Lengths are readings with known zero offsets.
//!
//! **Bézoutian route** ([`stage1_bezoutian`]). Let U₂ be the two leading left
//! singular vectors of a rank-2 D. A vector n ⟂ U₂ supported on poses {1, b, m}
//! (`n_S = U₂[S,0] × U₂[S,1]`) satisfies `nᵀ(1 − cos θ) = 0`, `nᵀ sin θ = 0`; with
//! `t_i = tan(θ_i/2)`, `w_i = n_i/n_m` and eliminating pose m,
//!
//! ```text
//! g_m(t₁, t_b) = w₁(w₁+1) t₁²(1+t_b²) + w_b(w_b+1) t_b²(1+t₁²) + 2 w₁ w_b (t₁² t_b² + t₁ t_b) = 0.
//! ```
//!
//! Two such curves (two choices of m) have a Cayley–Bézout resultant in t₁ of degree 8,
//! `c · t₁⁴ (t₁² + 1)(t₁² − τ²)`: t₁ = 0 (home, multiplicity 4) and ±i (cyclic points) are
//! spurious, ±τ are the solution and its mirror. Every root is kept and classified. For a
//! candidate, t_b is the common root of the two curves, every other pose's (cos θ, sin θ) follows
//! linearly, H = F⁺D, and a few Gauss–Newton steps on `min ‖D − F(θ) H‖` over the angles and H
//! (the angle block is diagonal: linear in the number of poses) use every pose.
//!
//! **Closed-form route** ([`stage1_linear`]). `F = U₂ G` for an unknown 2×2 G; every row of F lies
//! on the circle `p² − 2p + q² = 0`, so `u_i S u_iᵀ − 2 u_i·g = 0` with `S = G Gᵀ`, `g = G e₁`: one
//! linear homogeneous equation per pose in the 5 numbers (S, g), null vector of an N×5 matrix,
//! scaled by `gᵀ S⁻¹ g = 1`; then `S − g gᵀ = g₂ g₂ᵀ` gives G's second column up to sign (the
//! mirror).
//!
//! **Unknown offsets: four lines** ([`stage1_readings`], [`plane_of_four_lines`]). Each column of D(ρ)
//! runs along a known line `d⁰_j + ρ_j Δq_j` of R^N, so the column space of F is a plane meeting
//! four lines: for N = 4, Schubert's problem of the lines of P³ meeting four lines, with exactly
//! 2 solutions. In Plücker coordinates `p ∈ R⁶` of the plane, the four conditions
//! `⟨p, w_j⟩ = 0` (w_j the Plücker vector of span(d⁰_j, Δq_j), ⟨·,·⟩ the reciprocal product) leave
//! a pencil `p = s k₁ + t k₂`, and the Plücker relation `p₀₁p₂₃ − p₀₂p₁₃ + p₀₃p₁₂ = 0` is a
//! quadratic in (s : t). Each real plane gives ρ_j (where line j meets it), a rank-2 D(ρ), and the
//! Bézoutian route on it: **four roots per pair** (two planes, each with its mirror). For N > 4
//! the four-pose problem starts an alternating least-squares fit of ρ to rank 2 over every pose.

mod bezout;
mod closed_form;
mod four_lines;
mod refine;

use nalgebra::DMatrix;
use num_complex::Complex64;
use platform_model::{ClampedPair, Leg, PairMeasurements, Quantity};
use serde::Serialize;

use crate::error::{Degeneracy, SolveError};

pub use bezout::stage1_bezoutian;
pub use closed_form::stage1_linear;
pub use four_lines::{FourLinePlane, Plane, plane_of_four_lines, stage1_readings};

/// What a root of the elimination polynomial is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RootKind {
    /// Real, and gives angles for every pose.
    Candidate,
    /// A root no geometry produces: the home pose (t = 0) or a cyclic point (t = ±i).
    Spurious,
    /// Non-real and not spurious.
    Complex,
}

/// A solution of one pair: every pose angle and the invariants X, Y of its four free legs.
///
/// The invariants are affine in the free legs' offsets: `X_j(ρ_j) = x_j + ρ_j dx_j`,
/// `Y_j(ρ_j) = y_j + ρ_j dy_j` (`x, y` = F⁺D⁰, `dx, dy` = F⁺ΔQ); for lengths ρ = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct PairSolution {
    /// Pose angles (radians), in measurement order.
    pub angles: Vec<f64>,
    /// `X_j` at zero offsets, for the free legs in increasing leg order.
    pub x: [f64; 4],
    /// `Y_j` at zero offsets.
    pub y: [f64; 4],
    /// `∂X_j/∂ρ_j`.
    pub dx: [f64; 4],
    /// `∂Y_j/∂ρ_j`.
    pub dy: [f64; 4],
    /// RMS of `D(ρ) − F H` (mm²) at the offsets of the solution: how well the pair's
    /// equations are met.
    pub residual: f64,
    /// For readings, the offsets ρ of the free legs fitted with these angles (one pair
    /// determines them poorly: stages 2–3 fix the offsets jointly).
    pub offsets: Option<[f64; 4]>,
}

impl PairSolution {
    /// The mirror solution (θ, X, Y) → (−θ, X, −Y), which fits the pair's data equally well.
    pub fn mirrored(&self) -> PairSolution {
        PairSolution {
            angles: self.angles.iter().map(|t| -t).collect(),
            x: self.x,
            y: self.y.map(|v| -v),
            dx: self.dx,
            dy: self.dy.map(|v| -v),
            residual: self.residual,
            offsets: self.offsets,
        }
    }

    /// `(X_j, Y_j)` at offsets `rho` of the free legs.
    pub fn invariants_at(&self, rho: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
        (
            std::array::from_fn(|c| self.x[c] + rho[c] * self.dx[c]),
            std::array::from_fn(|c| self.y[c] + rho[c] * self.dy[c]),
        )
    }
}

/// One root of a pair's elimination polynomial.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage1Root {
    /// The root: tan(θ/2) of the pair's first pose.
    pub t1: Complex64,
    /// Its multiplicity as a root of the elimination polynomial.
    pub multiplicity: usize,
    /// Candidate, spurious or complex.
    pub kind: RootKind,
    /// The pair's solution, for candidates.
    pub solution: Option<PairSolution>,
}

/// One Bézoutian elimination of a pair (of its D, or for readings of D(ρ) on one plane).
#[derive(Debug, Clone, PartialEq)]
pub struct PairStage1 {
    /// The clamped legs.
    pub pair: ClampedPair,
    /// Free legs, in the column order of D, X and Y.
    pub free: [Leg; 4],
    /// For readings, the offsets ρ of the free legs that make D(ρ) rank 2 on this plane.
    pub offsets: Option<[f64; 4]>,
    /// The matrix D that was eliminated: N × 4, or for a pair of more than
    /// [`ELIMINATION_POSES`] poses the rows of its elimination subset
    /// ([`PairData::elimination_subset`]).
    pub d: DMatrix<f64>,
    /// Singular values of the eliminated D (their decay shows the rank-2 structure).
    pub singular_values: Vec<f64>,
    /// Index of the second pivot pose (the first is pose 0), chosen for conditioning.
    pub pivot: usize,
    /// The two poses eliminated by the two curves.
    pub curves: [usize; 2],
    /// Elimination polynomial in t₁ (ascending coefficients, normalised to unit max).
    pub polynomial: Vec<f64>,
    /// Every root, with multiplicity.
    pub roots: Vec<Stage1Root>,
}

impl PairStage1 {
    /// The candidate solutions (real roots that give angles), in root order.
    pub fn candidates(&self) -> Vec<&PairSolution> {
        self.roots
            .iter()
            .filter_map(|r| r.solution.as_ref())
            .collect()
    }

    /// How well the closed-form route agrees: over the candidates, the largest angle difference
    /// (radians) to the nearer of the two closed-form solutions; `None` without candidates.
    pub fn agreement_with(&self, closed_form: &[PairSolution; 2]) -> Option<f64> {
        self.candidates()
            .iter()
            .map(|c| {
                closed_form
                    .iter()
                    .map(|l| {
                        l.angles
                            .iter()
                            .zip(&c.angles)
                            .map(|(a, b)| platform_model::wrap(a - b).abs())
                            .fold(0.0, f64::max)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .reduce(f64::max)
    }
}

/// Stage 1 of one pair, whatever the file records: one elimination for lengths; for readings
/// the two planes of the four-line problem and one elimination per real plane (or, when the
/// four-line problem is degenerate, one elimination at the prior offsets).
#[derive(Debug, Clone, PartialEq)]
pub struct PairRoots {
    /// The clamped legs.
    pub pair: ClampedPair,
    /// For readings, both planes (real or complex); empty for lengths.
    pub planes: Vec<Plane>,
    /// One elimination per real plane (for lengths, the one of D).
    pub eliminations: Vec<PairStage1>,
    /// Largest angle difference (radians) between the Bézoutian and the closed-form route over
    /// the eliminations, if both succeeded.
    pub closed_form_agreement: Option<f64>,
    /// For readings whose four-line problem is degenerate (symmetric legs move alike, so a family
    /// of planes meets the lines): why, the elimination then being at the prior offsets (angles
    /// biased by the offsets' error, offsets.md §3).
    pub four_lines_failure: Option<SolveError>,
}

impl PairRoots {
    /// Every candidate solution of the pair (all planes), in order.
    pub fn candidates(&self) -> Vec<&PairSolution> {
        self.eliminations
            .iter()
            .flat_map(|e| e.candidates())
            .collect()
    }
}

/// Options of stage 1.
#[derive(Debug, Clone)]
pub struct Stage1Options {
    /// Root finding of the elimination polynomial.
    pub roots: bezoutian::RootOptions,
    /// Distance (relative to 1 + |t|) within which a root is the home pose (0) or a cyclic point
    /// (±i). Default 1e-6: a 4-fold numerical root at 0 spreads like ε^(1/4) ≈ 1e-4 before
    /// clustering; after clustering the mean is within 1e-8, and a true pose at tan(θ/2) = 1e-6
    /// (θ = 1e-4°) is useless anyway.
    pub spurious_tolerance: f64,
    /// Gauss–Newton refinement steps over all poses after elimination. Default 3.
    pub refine_steps: usize,
    /// For readings with more than 4 poses, iterations of the alternating fit of the offsets to
    /// rank 2 before elimination. Default 10: each iteration is one N×4 SVD and converges
    /// linearly; it only conditions D(ρ) for the elimination, whose candidates then refine the
    /// offsets jointly with the angles by Gauss–Newton (`refine_steps`).
    pub offset_iterations: usize,
}

impl Default for Stage1Options {
    fn default() -> Self {
        Stage1Options {
            roots: bezoutian::RootOptions::default(),
            spurious_tolerance: 1e-6,
            refine_steps: 3,
            offset_iterations: 10,
        }
    }
}

/// Poses per pair the elimination runs on at most; a pair with more is eliminated on a subset
/// spread over its angle range ([`PairData::elimination_subset`]), and every pose joins in the
/// least-squares fit that follows. Sixteen well-spread poses determine the two curves as well as
/// thousands (the fit over all of them carries the accuracy), and keep the elimination's cost
/// independent of the number of poses: with every pose, the pivots were chosen among poses next
/// to home at 10⁵ poses (the division by n_m is best conditioned there) and the noise turned
/// ±τ complex.
pub const ELIMINATION_POSES: usize = 16;

/// The second singular value of D below this fraction of the first: D has rank < 2 (the poses do
/// not turn the platform). Rounding in D is ~1e-16 relative; genuine poses a degree apart give
/// ratios above 1e-6.
const RANK_TWO_TOLERANCE: f64 = 1e-12;

/// A pair's data for stage 1: `D⁰` and `ΔQ` (N × 4, free legs in increasing order).
#[derive(Debug, Clone, PartialEq)]
pub struct PairData {
    /// The clamped legs.
    pub pair: ClampedPair,
    /// The free legs, in column order.
    pub free: [Leg; 4],
    /// `d⁰_ij = (q_ij² − q_0j²)/2`.
    pub d0: DMatrix<f64>,
    /// `Δq_ij = q_ij − q_0j`.
    pub dq: DMatrix<f64>,
}

impl PairData {
    /// The data of one pair block; refuses fewer than 4 poses.
    pub fn new(home: &[f64; 6], pm: &PairMeasurements) -> Result<Self, SolveError> {
        if pm.poses.len() < 4 {
            return Err(SolveError::TooFewPoses {
                pair: pm.pair,
                got: pm.poses.len(),
            });
        }
        let free = pm.pair.free_legs();
        let col = |f: fn(f64, f64) -> f64| {
            DMatrix::from_fn(pm.poses.len(), 4, |i, c| {
                let j = free[c].index();
                f(pm.poses[i][j], home[j])
            })
        };
        Ok(PairData {
            pair: pm.pair,
            free,
            d0: col(|q, q0| 0.5 * (q - q0) * (q + q0)),
            dq: col(|q, q0| q - q0),
        })
    }

    /// The data of the poses `rows` only, in that order.
    pub fn select(&self, rows: &[usize]) -> PairData {
        let pick = |m: &DMatrix<f64>| DMatrix::from_fn(rows.len(), 4, |r, c| m[(rows[r], c)]);
        PairData {
            pair: self.pair,
            free: self.free,
            d0: pick(&self.d0),
            dq: pick(&self.dq),
        }
    }

    /// The poses the elimination runs on when a pair has more than [`ELIMINATION_POSES`]:
    /// farthest-point sampling of the rows of `[D⁰ | ΔQ]`, the home pose (the zero row) counting as
    /// chosen, so that the subset spreads over the angle range and keeps away from home. (Each
    /// row is a linear image of the pose's `(1 − cos θ, sin θ)` and, for readings, of its
    /// reading changes: poses far apart in angle are far apart here.) `None` when every pose is
    /// used. Sorted, in pose order.
    pub fn elimination_subset(&self) -> Option<Vec<usize>> {
        let n = self.d0.nrows();
        if n <= ELIMINATION_POSES {
            return None;
        }
        let rows: Vec<nalgebra::SVector<f64, 8>> = (0..n)
            .map(|i| {
                nalgebra::SVector::<f64, 8>::from_fn(|c, _| {
                    if c < 4 {
                        self.d0[(i, c)]
                    } else {
                        self.dq[(i, c - 4)]
                    }
                })
            })
            .collect();
        // distance of every row to the nearest chosen one, home included
        let mut nearest: Vec<f64> = rows.iter().map(|r| r.norm()).collect();
        let mut chosen = Vec::with_capacity(ELIMINATION_POSES);
        for _ in 0..ELIMINATION_POSES {
            let (far, _) = nearest
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .expect("more rows than the subset");
            chosen.push(far);
            let r = rows[far];
            for (d, row) in nearest.iter_mut().zip(&rows) {
                *d = d.min((row - r).norm());
            }
        }
        chosen.sort_unstable();
        Some(chosen)
    }

    /// `D(ρ) = D⁰ + ΔQ diag(ρ)`.
    pub fn d_at(&self, rho: &[f64; 4]) -> DMatrix<f64> {
        let mut d = self.d0.clone();
        for c in 0..4 {
            d.column_mut(c).axpy(rho[c], &self.dq.column(c), 1.0);
        }
        d
    }

    fn degenerate(&self, reason: Degeneracy) -> SolveError {
        SolveError::DegeneratePair {
            pair: self.pair,
            reason,
        }
    }
}

/// The D matrix of a pair: `((q_ij)² − (q_0j)²)/2` for the four free legs (for lengths, D itself;
/// for readings, D at zero offsets).
pub fn d_matrix(home: &[f64; 6], pm: &PairMeasurements) -> DMatrix<f64> {
    let free = pm.pair.free_legs();
    DMatrix::from_fn(pm.poses.len(), 4, |i, c| {
        let j = free[c].index();
        0.5 * (pm.poses[i][j] - home[j]) * (pm.poses[i][j] + home[j])
    })
}

/// Stage 1 of one pair: for lengths the Bézoutian route (and the closed form as a cross-check);
/// for readings the four-line route, then both on each real plane. `prior` offsets (the nominal's)
/// serve only when the four-line problem is degenerate: D is then eliminated at them.
pub fn stage1_pair(
    home: &[f64; 6],
    pm: &PairMeasurements,
    quantity: Quantity,
    prior: Option<&[f64; 6]>,
    opts: &Stage1Options,
) -> Result<PairRoots, SolveError> {
    let full = PairData::new(home, pm)?;
    let subset = full.elimination_subset();
    let data = match &subset {
        Some(rows) => full.select(rows),
        None => full.clone(),
    };
    let mut four_lines_failure = None;
    let (planes, mut eliminations) = match quantity {
        Quantity::Length => (Vec::new(), vec![bezout::eliminate(&data, None, opts)?]),
        Quantity::Reading => match (four_lines::eliminate_planes(&data, opts), prior) {
            (Ok(r), _) => r,
            (
                Err(
                    e @ SolveError::DegeneratePair {
                        reason: Degeneracy::PlaneFamily | Degeneracy::DegenerateLine { .. },
                        ..
                    },
                ),
                Some(prior),
            ) => {
                let rho: [f64; 4] = std::array::from_fn(|c| prior[data.free[c].index()]);
                four_lines_failure = Some(e);
                (Vec::new(), vec![bezout::eliminate(&data, Some(rho), opts)?])
            }
            (Err(e), _) => return Err(e),
        },
    };
    let agreements: Option<Vec<f64>> = eliminations
        .iter()
        .map(|e| {
            closed_form::circle_fit(&data, &e.d)
                .ok()
                .and_then(|lin| e.agreement_with(&lin))
        })
        .collect();
    let closed_form_agreement = agreements
        .filter(|a| !a.is_empty())
        .map(|a| a.into_iter().fold(0.0, f64::max));
    if let Some(rows) = &subset {
        for e in eliminations.iter_mut() {
            extend_elimination(e, &full, rows, opts);
        }
    }
    Ok(PairRoots {
        pair: pm.pair,
        planes,
        eliminations,
        closed_form_agreement,
        four_lines_failure,
    })
}

/// An elimination run on the poses `rows` of `full`, its candidates extended to every pose
/// ([`refine::extend_to_all_poses`]; a candidate that does not extend becomes a complex root) and
/// its pivot poses renumbered in `full`.
fn extend_elimination(e: &mut PairStage1, full: &PairData, rows: &[usize], opts: &Stage1Options) {
    for root in e.roots.iter_mut() {
        if let Some(sub) = root.solution.take() {
            root.solution = refine::extend_to_all_poses(&sub, full, opts.refine_steps);
            if root.solution.is_none() {
                root.kind = RootKind::Complex;
            }
        }
    }
    e.pivot = rows[e.pivot];
    e.curves = e.curves.map(|c| rows[c]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use platform_model::{Motion, Noise, Protocol, ProtocolPair, SymmetricHexapod, simulate};

    fn measurements(angles_deg: &[f64], k: i64) -> platform_model::Measurements {
        let (mut base, mut platform) = SymmetricHexapod::default().points();
        // break the symmetry a little, out of plane too
        for i in 0..6 {
            base[i].z += 3.0 * i as f64 - 7.0;
            platform[i].z += 2.0 * (i as f64 - 2.5);
            platform[i].x += i as f64;
        }
        let g = platform_model::Geometry::new(
            "t",
            base,
            platform,
            platform_model::Pose::new(
                nalgebra::Matrix3::identity(),
                nalgebra::Vector3::new(0.0, 0.0, 500.0),
            ),
        )
        .unwrap();
        let p = Protocol {
            noise: Noise::None,
            seed: 0,
            record: platform_model::Record::Lengths,
            pairs: vec![ProtocolPair {
                pair: ClampedPair::new(1, k).unwrap(),
                motion: Motion::Angles(angles_deg.iter().map(|a| a.to_radians()).collect()),
            }],
        };
        simulate(&g, &p).unwrap().measurements
    }

    #[test]
    fn roots_factor_as_home_cyclic_and_mirror_pair() {
        let m = measurements(&[-50.0, -20.0, 25.0, 60.0], 2);
        let s = stage1_bezoutian(&m.home, &m.pairs[0], &Stage1Options::default()).unwrap();
        assert_eq!(s.roots.iter().map(|r| r.multiplicity).sum::<usize>(), 8);
        let zero = s.roots.iter().find(|r| r.t1.norm() < 1e-6).unwrap();
        assert_eq!(zero.multiplicity, 4);
        assert_eq!(zero.kind, RootKind::Spurious);
        let cands = s.candidates();
        assert_eq!(cands.len(), 2);
        let tau = (25f64.to_radians() / 2.0).tan();
        let _ = tau;
        let t_true = (-50f64.to_radians() / 2.0).tan();
        assert!(
            s.roots
                .iter()
                .any(|r| (r.t1.re - t_true).abs() < 1e-9 && r.kind == RootKind::Candidate)
        );
        assert!(
            s.roots
                .iter()
                .any(|r| (r.t1.re + t_true).abs() < 1e-9 && r.kind == RootKind::Candidate)
        );
        for c in cands {
            assert!(c.residual < 1e-8, "{}", c.residual);
        }
    }

    #[test]
    fn three_poses_refused() {
        let m = measurements(&[-50.0, 20.0, 60.0], 3);
        let e = stage1_bezoutian(&m.home, &m.pairs[0], &Stage1Options::default()).unwrap_err();
        assert!(matches!(e, SolveError::TooFewPoses { got: 3, .. }));
        assert!(e.to_string().contains("at least 4 poses"));
        assert!(matches!(
            stage1_linear(&m.home, &m.pairs[0]),
            Err(SolveError::TooFewPoses { .. })
        ));
    }

    #[test]
    fn five_poses_use_all_and_agree_with_linear() {
        let truth = [-55.0, -30.0, -10.0, 20.0, 45.0];
        let m = measurements(&truth, 4);
        let s = stage1_bezoutian(&m.home, &m.pairs[0], &Stage1Options::default()).unwrap();
        let lin = stage1_linear(&m.home, &m.pairs[0]).unwrap();
        let c = s
            .candidates()
            .into_iter()
            .find(|c| (c.angles[0].to_degrees() - truth[0]).abs() < 1e-6)
            .cloned()
            .unwrap();
        for (a, t) in c.angles.iter().zip(truth) {
            assert!((a.to_degrees() - t).abs() < 1e-7);
        }
        let l = lin
            .iter()
            .find(|l| (l.angles[0] - c.angles[0]).abs() < 1e-6)
            .unwrap();
        for (a, b) in l.angles.iter().zip(&c.angles) {
            assert!((a - b).abs() < 1e-9);
        }
    }
}
