//! Stage 2: attachment points from the stage-1 invariants X, Y.
//!
//! With `v_j = b_j/|b_j|` and `u_j = |b_j| a_j`, for every pair (1,k) and free leg j
//!
//! ```text
//! X_j^k = v_jᵀ (I − v_k v_kᵀ) u_j,      Y_j^k = v_jᵀ [v_k]× u_j = (v_j × v_k)·u_j,
//! ```
//!
//! linear in u_j for fixed directions. Variable projection: for given directions, every u_j is the
//! least-squares solution of its own ≥ 4 equations, and Levenberg–Marquardt minimises what remains
//! over the 7 direction parameters (v₂ = e_x; v₃ = (cos α, sin α, 0); v₄..v₆ by azimuth and
//! elevation), started from the nominal geometry. Then `r_j = |b_j|` solves the home equation
//! `|u_j/r − r v_j|² = L₀ⱼ²`, i.e. `r⁴ − (L₀ⱼ² + 2 u_j·v_j) r² + |u_j|² = 0`: two roots in r², both
//! kept. Their product is |u_j|², so the second root swaps |a_j| and |b_j|; see
//! [`crate::radial_dual`] for why both fit all the data exactly.
//!
//! **Unknown offsets.** With sensor readings the invariants are affine in the leg's offset,
//! `X_j^k = x + ρ_j dx`, `Y_j^k = y + ρ_j dy` ([`crate::stage1::PairSolution`]), so ρ_j joins u_j
//! as a fourth linear unknown of leg j (solved as `δ_j = ρ_j − ρ_j^nominal`, so that a leg whose
//! offset the equations cannot see keeps the nominal's), and the home equation uses
//! `L₀ⱼ = ρ_j + q₀ⱼ`.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::storage::Owned;
use nalgebra::{DVector, Dyn, Matrix3, Matrix4, U7, Vector3, Vector4};
use platform_model::{ClampedPair, HomeGeometry, Leg};

use crate::stage1::PairSolution;

mod search;

/// One pair's stage-1 invariants, as stage 2 consumes them.
#[derive(Debug, Clone, PartialEq)]
pub struct PairInvariants {
    /// The clamped leg k other than leg 1.
    pub k: Leg,
    /// Free legs, in the order of `x` and `y`.
    pub free: [Leg; 4],
    /// X_j^k.
    pub x: [f64; 4],
    /// Y_j^k.
    pub y: [f64; 4],
    /// ∂X_j^k/∂ρ_j.
    pub dx: [f64; 4],
    /// ∂Y_j^k/∂ρ_j.
    pub dy: [f64; 4],
    /// For readings, the free legs' offsets fitted by stage 1 on this pair alone (poorly
    /// determined with noise, but on the right plane and near the truth).
    pub offsets: Option<[f64; 4]>,
}

impl PairInvariants {
    /// From a stage-1 solution of a pair (1, k) (in either order); `None` if the pair does not
    /// clamp leg 1.
    pub fn new(pair: ClampedPair, s: &PairSolution) -> Option<Self> {
        let k = pair.legs().into_iter().find(|l| *l != Leg::ONE)?;
        pair.clamps_leg_one().then(|| PairInvariants {
            k,
            free: pair.free_legs(),
            x: s.x,
            y: s.y,
            dx: s.dx,
            dy: s.dy,
            offsets: s.offsets,
        })
    }
}

/// The stage-2 result for one choice of stage-1 branches.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage2Result {
    /// Directions v_j (index 0 unused, zero).
    pub directions: [Vector3<f64>; 6],
    /// u_j = |b_j| a_j (index 0 unused).
    pub u: [Vector3<f64>; 6],
    /// The offsets ρ_j (estimated for readings, index 0 unused; `None` for lengths).
    pub offsets: Option<[f64; 6]>,
    /// RMS of the remaining residual of the X, Y equations (mm²).
    pub rms: f64,
    /// Singular values of the Jacobian with respect to the 7 direction parameters, descending.
    pub singular_values: [f64; 7],
    /// Whether that Jacobian is rank-deficient (ratio below 1e-7): stage 2 is under-constrained,
    /// as happens with coplanar platform joints.
    pub rank_deficient: bool,
    /// For each leg 2..6 the two roots r = |b_j| of the home equation (index 0 unused); `None` if
    /// they are not real and positive.
    pub radii: [Option<[f64; 2]>; 6],
    /// Residual evaluations used by Levenberg–Marquardt.
    pub evaluations: usize,
}

fn dir_from_params(p: &[f64]) -> [Vector3<f64>; 6] {
    let mut v = [Vector3::zeros(); 6];
    v[1] = Vector3::x();
    v[2] = Vector3::new(p[0].cos(), p[0].sin(), 0.0);
    for (n, j) in (3..6).enumerate() {
        let (az, el) = (p[1 + 2 * n], p[2 + 2 * n]);
        v[j] = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    }
    v
}

fn params_from_dirs(v: &[Vector3<f64>; 6]) -> [f64; 7] {
    let mut p = [0.0; 7];
    p[0] = v[2].y.atan2(v[2].x);
    for (n, j) in (3..6).enumerate() {
        p[1 + 2 * n] = v[j].y.atan2(v[j].x);
        p[2 + 2 * n] = v[j].z.clamp(-1.0, 1.0).asin();
    }
    p
}

/// Rows per leg: two per pair (1,k), k = 2..6.
const MAX_ROWS: usize = 10;

/// The linear system of one leg j for fixed directions: rows `[aᵀ, e]` acting on `(u_j, δ_j)`
/// (e = −dx or −dy for readings, 0 for lengths) and right-hand sides.
struct Rows {
    a: [Vector4<f64>; MAX_ROWS],
    y: [f64; MAX_ROWS],
    n: usize,
}

impl Rows {
    fn slices(&self) -> (&[Vector4<f64>], &[f64]) {
        (&self.a[..self.n], &self.y[..self.n])
    }
}

/// `(AᵀA)⁻¹` of one leg's rows: Cholesky, or a pseudo-inverse when rank-deficient. Without
/// offsets the fourth unknown is decoupled (its diagonal set to 1, its right-hand side 0).
fn normal_inverse(rows: &[Vector4<f64>], offsets: bool) -> Matrix4<f64> {
    let mut ata = Matrix4::zeros();
    for r in rows {
        ata += r * r.transpose();
    }
    if !offsets {
        ata[(3, 3)] = 1.0;
    }
    let smax = ata.diagonal().amax();
    if let Some(ch) = ata.cholesky() {
        let l = ch.l();
        let dmin = l.diagonal().iter().fold(f64::INFINITY, |m, v| m.min(v * v));
        if dmin > 1e-12 * smax {
            return ch.inverse();
        }
    }
    let e = ata.symmetric_eigen();
    let mut inv = Matrix4::zeros();
    for i in 0..4 {
        let l = e.eigenvalues[i];
        if l > 1e-12 * smax {
            let q = e.eigenvectors.column(i);
            inv += q * q.transpose() / l;
        }
    }
    inv
}

fn solve_z(rows: &[Vector4<f64>], rhs: &[f64], inv: &Matrix4<f64>) -> Vector4<f64> {
    let mut atb = Vector4::zeros();
    for (r, y) in rows.iter().zip(rhs) {
        atb += r * *y;
    }
    inv * atb
}

pub(super) struct System<'a> {
    pairs: &'a [PairInvariants],
    /// For readings, the reference of δ (the offsets are `reference + δ`), or `None` for lengths.
    offsets: Option<[f64; 6]>,
    /// Whether δ is an unknown; if not, the offsets are the reference (lengths, or the first step
    /// of readings).
    estimate_offsets: bool,
}

impl System<'_> {
    /// The X and Y rows of leg j (two per pair that leaves it free) and their right-hand sides.
    /// At most 5 pairs (1,k) exist, so at most 10 rows: fixed arrays, no allocation.
    fn rows(&self, v: &[Vector3<f64>; 6], j: usize) -> Rows {
        let mut out = Rows {
            a: [Vector4::zeros(); MAX_ROWS],
            y: [0.0; MAX_ROWS],
            n: 0,
        };
        let rho0 = self.offsets.map_or(0.0, |o| o[j]);
        let with = self.estimate_offsets;
        for p in self.pairs {
            if let Some(c) = p.free.iter().position(|f| f.index() == j) {
                if out.n + 2 > MAX_ROWS {
                    break;
                }
                let vk = v[p.k.index()];
                let ax = (Matrix3::identity() - vk * vk.transpose()) * v[j];
                let ay = v[j].cross(&vk);
                let (ex, ey) = if with {
                    (-p.dx[c], -p.dy[c])
                } else {
                    (0.0, 0.0)
                };
                out.a[out.n] = Vector4::new(ax.x, ax.y, ax.z, ex);
                out.y[out.n] = p.x[c] + rho0 * p.dx[c];
                out.a[out.n + 1] = Vector4::new(ay.x, ay.y, ay.z, ey);
                out.y[out.n + 1] = p.y[c] + rho0 * p.dy[c];
                out.n += 2;
            }
        }
        out
    }

    /// The sum of squared residuals of leg j's rows at directions v (with u_j, and ρ_j when
    /// estimated, at their least-squares values); 0 without rows.
    pub(super) fn leg_cost(&self, v: &[Vector3<f64>; 6], j: usize) -> f64 {
        if !self.estimate_offsets {
            if let Some(c) = self.leg_cost_fixed_offsets(v, j) {
                return c;
            }
        }
        let rw = self.rows(v, j);
        let Some((_, z)) = self.solve(&rw) else {
            return 0.0;
        };
        let (rows, rhs) = rw.slices();
        rows.iter()
            .zip(rhs)
            .map(|(r, y)| (y - r.dot(&z)).powi(2))
            .sum()
    }

    /// [`System::leg_cost`] with the offsets held (three unknowns): from the normal equations,
    /// `yᵀy − (Aᵀy)ᵀ(AᵀA)⁻¹(Aᵀy)`, accumulated row by row without forming the rows (the search's
    /// grid evaluates it thousands of times). `None` if AᵀA is not positive definite.
    fn leg_cost_fixed_offsets(&self, v: &[Vector3<f64>; 6], j: usize) -> Option<f64> {
        let rho0 = self.offsets.map_or(0.0, |o| o[j]);
        let (mut ata, mut aty, mut yty) = (Matrix3::zeros(), Vector3::zeros(), 0.0);
        let vj = v[j];
        for p in self.pairs {
            let Some(c) = p.free.iter().position(|f| f.index() == j) else {
                continue;
            };
            let vk = v[p.k.index()];
            let ax = vj - vk * vk.dot(&vj);
            let ay = vj.cross(&vk);
            let (x, y) = (p.x[c] + rho0 * p.dx[c], p.y[c] + rho0 * p.dy[c]);
            ata += ax * ax.transpose() + ay * ay.transpose();
            aty += ax * x + ay * y;
            yty += x * x + y * y;
        }
        let ch = ata.cholesky()?;
        Some((yty - aty.dot(&ch.solve(&aty))).max(0.0))
    }

    /// The residual rows of leg j at directions v (after its least-squares u_j), appended to
    /// `out`.
    pub(super) fn leg_residuals(&self, v: &[Vector3<f64>; 6], j: usize, out: &mut Vec<f64>) {
        let rw = self.rows(v, j);
        if let Some((_, z)) = self.solve(&rw) {
            let (rows, rhs) = rw.slices();
            out.extend(rows.iter().zip(rhs).map(|(r, y)| y - r.dot(&z)));
        }
    }

    /// The pairs.
    pub(super) fn pairs(&self) -> &[PairInvariants] {
        self.pairs
    }

    /// The value of X_j^k at the reference offsets (for readings).
    pub(super) fn x_value(&self, pair: &PairInvariants, column: usize) -> f64 {
        let j = pair.free[column].index();
        pair.x[column] + self.offsets.map_or(0.0, |o| o[j]) * pair.dx[column]
    }

    /// The value of Y_j^k at the reference offsets (for readings).
    pub(super) fn y_value(&self, pair: &PairInvariants, column: usize) -> f64 {
        let j = pair.free[column].index();
        pair.y[column] + self.offsets.map_or(0.0, |o| o[j]) * pair.dy[column]
    }

    /// `(AᵀA)⁻¹` and the least-squares `(u, δ)` of leg j's rows; `None` without rows.
    fn solve(&self, rw: &Rows) -> Option<(Matrix4<f64>, Vector4<f64>)> {
        let (rows, rhs) = rw.slices();
        if rows.is_empty() {
            return None;
        }
        let inv = normal_inverse(rows, self.estimate_offsets);
        Some((inv, solve_z(rows, rhs, &inv)))
    }

    /// Residuals of every leg's rows, u_j and (readings) ρ_j.
    fn residuals(&self, p: &[f64]) -> (DVector<f64>, [Vector3<f64>; 6], [f64; 6]) {
        let v = dir_from_params(p);
        let mut out = Vec::with_capacity(8 * self.pairs.len());
        let mut us = [Vector3::zeros(); 6];
        let mut rho = self.offsets.unwrap_or([0.0; 6]);
        for j in 1..6 {
            let r = self.rows(&v, j);
            let Some((_, z)) = self.solve(&r) else {
                continue;
            };
            let (rows, rhs) = r.slices();
            us[j] = z.xyz();
            rho[j] += z.w;
            for (r, y) in rows.iter().zip(rhs) {
                out.push(y - r.dot(&z));
            }
        }
        (DVector::from_vec(out), us, rho)
    }

    /// Derivatives of v_j with respect to the direction parameters: (parameter index, ∂v_j/∂p).
    fn dir_derivatives(p: &[f64], j: usize) -> Vec<(usize, Vector3<f64>)> {
        match j {
            2 => vec![(0, Vector3::new(-p[0].sin(), p[0].cos(), 0.0))],
            3..=5 => {
                let i = 1 + 2 * (j - 3);
                let (a, e) = (p[i], p[i + 1]);
                vec![
                    (i, Vector3::new(-e.cos() * a.sin(), e.cos() * a.cos(), 0.0)),
                    (
                        i + 1,
                        Vector3::new(-e.sin() * a.cos(), -e.sin() * a.sin(), e.cos()),
                    ),
                ]
            }
            _ => Vec::new(),
        }
    }

    /// The exact Jacobian of the variable-projection residual `r = y − A u(p)`, `u = A⁺y`:
    /// `∂r/∂p = −(P⊥ (∂A/∂p) u + A (AᵀA)⁻¹ (∂A/∂p)ᵀ r)` with `P⊥ = I − A(AᵀA)⁻¹Aᵀ` (Golub–Pereyra).
    /// Kaufman's cheaper approximation drops the second term; far from a consistent branch the
    /// residual is large and the approximation then misleads Levenberg–Marquardt, so the exact
    /// form is used.
    fn jacobian(&self, p: &[f64]) -> nalgebra::OMatrix<f64, Dyn, U7> {
        let v = dir_from_params(p);
        let n_rows: usize = (1..6)
            .map(|j| {
                2 * self
                    .pairs
                    .iter()
                    .filter(|pr| pr.free.iter().any(|f| f.index() == j))
                    .count()
            })
            .sum();
        let mut jac = nalgebra::OMatrix::<f64, Dyn, U7>::zeros(n_rows);
        let mut r0 = 0;
        let derivs: [Vec<(usize, Vector3<f64>)>; 6] =
            std::array::from_fn(|j| Self::dir_derivatives(p, j));
        for j in 1..6 {
            let rw = self.rows(&v, j);
            let Some((inv, z)) = self.solve(&rw) else {
                continue;
            };
            let (rows, rhs) = rw.slices();
            let u = z.xyz();
            let vj = v[j];
            // dau[r][c] = ((∂A/∂p_c) z)_r and g[c] = (∂A/∂p_c)ᵀ r, with r the residual (the
            // offset column of A does not depend on the directions)
            let mut dau = [[0.0f64; 7]; MAX_ROWS];
            let mut g = [Vector4::<f64>::zeros(); 7];
            let mut r = 0;
            for pr in self.pairs {
                if !pr.free.iter().any(|f| f.index() == j) {
                    continue;
                }
                let vk = v[pr.k.index()];
                let (res_x, res_y) = (rhs[r] - rows[r].dot(&z), rhs[r + 1] - rows[r + 1].dot(&z));
                let mut add = |pi: usize, dx: Vector3<f64>, dy: Vector3<f64>| {
                    dau[r][pi] += dx.dot(&u);
                    dau[r + 1][pi] += dy.dot(&u);
                    g[pi] += (dx * res_x + dy * res_y).push(0.0);
                };
                for (pi, dv) in &derivs[j] {
                    // X row (I − v_k v_kᵀ) v_j, Y row v_j × v_k
                    add(*pi, dv - vk * vk.dot(dv), dv.cross(&vk));
                }
                for (pi, dv) in &derivs[pr.k.index()] {
                    add(*pi, -(dv * vk.dot(&vj) + vk * dv.dot(&vj)), vj.cross(dv));
                }
                r += 2;
            }
            // column c: A (AᵀA)⁻¹ (Aᵀ dau_c − g_c) − dau_c
            for c in 0..7 {
                let mut atd = Vector4::zeros();
                for (row, d) in rows.iter().zip(&dau[..rows.len()]) {
                    atd += row * d[c];
                }
                let w = inv * (atd - g[c]);
                for (i, row) in rows.iter().enumerate() {
                    jac[(r0 + i, c)] = row.dot(&w) - dau[i][c];
                }
            }
            r0 += rows.len();
        }
        jac
    }

    #[cfg(test)]
    fn jacobian_fd(&self, p: &[f64]) -> nalgebra::OMatrix<f64, Dyn, U7> {
        let base = self.residuals(p).0;
        let mut jac = nalgebra::OMatrix::<f64, Dyn, U7>::zeros(base.len());
        for c in 0..7 {
            let h = 1e-7;
            let mut pp = p.to_vec();
            let mut pm = p.to_vec();
            pp[c] += h;
            pm[c] -= h;
            let d = (self.residuals(&pp).0 - self.residuals(&pm).0) / (2.0 * h);
            jac.set_column(c, &d);
        }
        jac
    }
}

struct Problem<'a> {
    sys: System<'a>,
    p: nalgebra::SVector<f64, 7>,
}

impl LeastSquaresProblem<f64, Dyn, U7> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, U7>;
    type ParameterStorage = Owned<f64, U7>;
    fn set_params(&mut self, x: &nalgebra::SVector<f64, 7>) {
        self.p = *x;
    }
    fn params(&self) -> nalgebra::SVector<f64, 7> {
        self.p
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.sys.residuals(self.p.as_slice()).0;
        r.iter().all(|x| x.is_finite()).then_some(r)
    }
    fn jacobian(&self) -> Option<nalgebra::OMatrix<f64, Dyn, U7>> {
        let j = self.sys.jacobian(self.p.as_slice());
        j.iter().all(|x| x.is_finite()).then_some(j)
    }
}

/// Levenberg–Marquardt over the 7 direction parameters from `start`: the problem at its optimum,
/// the evaluations used, and the norm of the remaining residual.
fn minimise<'a>(sys: System<'a>, start: [f64; 7]) -> (Problem<'a>, usize, f64) {
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(STAGE2_PATIENCE)
        .minimize(Problem {
            sys,
            p: nalgebra::SVector::<f64, 7>::from(start),
        });
    let norm = problem.sys.residuals(problem.p.as_slice()).0.norm();
    (problem, report.number_of_evaluations, norm)
}

/// For readings, each leg's offset from the stage-1 fits of the pairs that leave it free: their
/// median (the reference offset where no pair carries one); `None` for lengths or when no pair
/// carries offsets.
///
/// The median, not the mean: one pair determines its offsets poorly (offsets.md §3), and on a
/// short axis (b₁ b₂ a few cm apart) a micrometre of noise can put one pair's offsets metres off
/// while its angles stay within a degree; with three pairs or more per leg the median ignores it.
fn stage1_offsets(pairs: &[PairInvariants], reference: Option<[f64; 6]>) -> Option<[f64; 6]> {
    let reference = reference?;
    let mut values: [Vec<f64>; 6] = std::array::from_fn(|_| Vec::new());
    for p in pairs {
        if let Some(o) = p.offsets {
            for (c, leg) in p.free.iter().enumerate() {
                values[leg.index()].push(o[c]);
            }
        }
    }
    values.iter().any(|v| !v.is_empty()).then(|| {
        std::array::from_fn(|j| {
            let v = &mut values[j].clone();
            v.sort_by(f64::total_cmp);
            match v.len() {
                0 => reference[j],
                n if n % 2 == 1 => v[n / 2],
                n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
            }
        })
    })
}

/// The two roots r > 0 of `r⁴ − (L² + 2 u·v) r² + |u|² = 0`, larger first.
pub fn radial_roots(u: &Vector3<f64>, v: &Vector3<f64>, home_length: f64) -> Option<[f64; 2]> {
    let beta = home_length * home_length + 2.0 * u.dot(v);
    let gamma = u.norm_squared();
    let mut disc = beta * beta - 4.0 * gamma;
    if disc < 0.0 {
        // a double root (|a| = |b|) blurred by noise: accept a tiny negative discriminant
        if disc > -1e-9 * beta * beta {
            disc = 0.0;
        } else {
            return None;
        }
    }
    let s1 = 0.5 * (beta + disc.sqrt());
    if s1 <= 0.0 {
        return None;
    }
    let s2 = gamma / s1; // product of the roots, without cancellation
    if s2 <= 0.0 {
        return None;
    }
    Some([s1.sqrt(), s2.sqrt()])
}

/// Evaluation budget of stage 2 (the crate's `patience`: at most 2·(7+1) = 16 residual
/// evaluations). A consistent branch converges in under 10 from the nominal; an inconsistent one
/// (wrong mirror choice for some pair) has no exact solution and is handed to stage 3 wherever its
/// budget ends, since stage 3 decides on the raw lengths.
const STAGE2_PATIENCE: usize = 2;

/// The nominal's platform directions as the 7 direction parameters.
fn nominal_start(nominal: &HomeGeometry) -> [f64; 7] {
    let nominal_dirs: [Vector3<f64>; 6] = std::array::from_fn(|j| {
        let b = nominal.platform[j];
        if j == 0 || b.norm() == 0.0 {
            Vector3::zeros()
        } else {
            b / b.norm()
        }
    });
    params_from_dirs(&nominal_dirs)
}

/// Stage 2 from the nominal directions.
///
/// `home` are the measured home values; `pairs` one invariant set per pair (1,k); `offsets` the
/// nominal offsets when the values are sensor readings (then estimated, leg by leg), `None` for
/// lengths.
///
/// With readings it runs in two steps ([`stage2_first_step`], then [`stage2_from`]): the
/// directions first at the offsets stage 1 found (a problem of the shape of lengths, which
/// converges from far: three unknowns per leg, not four), then the offsets freed from those
/// directions. (Freeing them from the nominal's directions at once converges only from nominals
/// within about 2 mm; from the first step's, from nominals 30 mm off.)
pub fn stage2(
    pairs: &[PairInvariants],
    nominal: &HomeGeometry,
    home: &[f64; 6],
    offsets: Option<[f64; 6]>,
) -> Stage2Result {
    let first = stage2_first_step(pairs, nominal, home, offsets);
    second_step(pairs, first, home, offsets)
}

/// An offset freed by the second step of stage 2 that moves further than this from where the
/// first step held it (mm) has run off along a direction the invariants barely see (a poorly
/// determined pair): the first step's result is kept. The first step holds the median of the
/// pairs' stage-1 offsets, within about 10 mm of the truth at 1 µm noise and 100 mm at 10 µm
/// (offsets.md §3); 300 mm is well beyond either.
const OFFSET_RUNAWAY_MM: f64 = 300.0;

/// The second step of stage 2 for readings (the offsets freed from the first step's directions),
/// unless it runs away ([`OFFSET_RUNAWAY_MM`]) or loses real radial roots; lengths: `first`.
fn second_step(
    pairs: &[PairInvariants],
    first: Stage2Result,
    home: &[f64; 6],
    offsets: Option<[f64; 6]>,
) -> Stage2Result {
    if stage1_offsets(pairs, offsets).is_none() || offsets.is_none() {
        return first;
    }
    let second = stage2_from(pairs, &first, home, offsets);
    let real = |r: &Stage2Result| r.radii.iter().skip(1).filter(|x| x.is_some()).count();
    let ran_away = match (first.offsets, second.offsets) {
        (Some(a), Some(b)) => (1..6).any(|j| {
            let d = (a[j] - b[j]).abs();
            d.is_nan() || d > OFFSET_RUNAWAY_MM
        }),
        _ => true,
    };
    if ran_away || real(&second) < real(&first) {
        first
    } else {
        second
    }
}

/// The first step of [`stage2`]: for readings, the directions with the offsets held at stage 1's
/// (leg by leg, the median over the pairs that leave the leg free; the result carries them); for
/// lengths (or without stage-1 offsets) the whole of stage 2.
pub fn stage2_first_step(
    pairs: &[PairInvariants],
    nominal: &HomeGeometry,
    home: &[f64; 6],
    offsets: Option<[f64; 6]>,
) -> Stage2Result {
    first_step_from(pairs, nominal_start(nominal), home, offsets)
}

/// [`stage2_first_step`] from the 7 direction parameters `start`.
fn first_step_from(
    pairs: &[PairInvariants],
    start: [f64; 7],
    home: &[f64; 6],
    offsets: Option<[f64; 6]>,
) -> Stage2Result {
    let system = match (stage1_offsets(pairs, offsets), offsets) {
        (Some(prior), Some(_)) => System {
            pairs,
            offsets: Some(prior),
            estimate_offsets: false,
        },
        _ => System {
            pairs,
            offsets,
            estimate_offsets: offsets.is_some(),
        },
    };
    let (problem, evaluations, _) = minimise(system, start);
    finish(&problem, evaluations, home)
}

/// The second step of [`stage2`] for readings: the offsets (relative to the nominal's `offsets`)
/// estimated with the directions, from the directions of `from`.
pub fn stage2_from(
    pairs: &[PairInvariants],
    from: &Stage2Result,
    home: &[f64; 6],
    offsets: Option<[f64; 6]>,
) -> Stage2Result {
    let (problem, evaluations, _) = minimise(
        System {
            pairs,
            offsets,
            estimate_offsets: offsets.is_some(),
        },
        params_from_dirs(&from.directions),
    );
    finish(&problem, from.evaluations + evaluations, home)
}

/// Stage 2 (both steps for readings) from the platform directions `directions` (index 0 unused)
/// instead of the nominal's.
pub fn stage2_from_directions(
    pairs: &[PairInvariants],
    directions: &[Vector3<f64>; 6],
    home: &[f64; 6],
    offsets: Option<[f64; 6]>,
) -> Stage2Result {
    let first = first_step_from(pairs, params_from_dirs(directions), home, offsets);
    second_step(pairs, first, home, offsets)
}

/// Stage 2 without a nominal: every start of the global search over the pair axes (`stage2/search.rs`),
/// each polished by the variable projection of [`stage2_from_directions`], distinct results (up to
/// the mirror and the sign of each direction) best first. Empty when the search does not apply
/// (fewer than 3 or more than 5 pairs (1,k)).
pub fn stage2_global(
    pairs: &[PairInvariants],
    home: &[f64; 6],
    offsets: Option<[f64; 6]>,
) -> Vec<Stage2Result> {
    let prior = stage1_offsets(pairs, offsets).or(offsets);
    let system = System {
        pairs,
        offsets: prior,
        estimate_offsets: false,
    };
    let mut out: Vec<Stage2Result> = Vec::new();
    for start in search::starts(&system) {
        let Some(dirs) = search::to_home_frame(&start) else {
            continue;
        };
        let r = stage2_from_directions(pairs, &dirs, home, offsets);
        if !r.rms.is_finite() || out.iter().any(|o| same_directions(o, &r)) {
            continue;
        }
        out.push(r);
    }
    out.sort_by(|a, b| a.rms.total_cmp(&b.rms));
    out
}

/// Whether two stage-2 results have the same platform directions up to the sign of each (the point
/// reflection of a leg) and the mirror z → −z.
fn same_directions(a: &Stage2Result, b: &Stage2Result) -> bool {
    /// 1 − |cos| below this: the same direction (1e-8 is about 0.01° apart).
    const SAME: f64 = 1e-8;
    [false, true].iter().any(|&mirror| {
        (1..6).all(|j| {
            let mut v = b.directions[j];
            if mirror {
                v.z = -v.z;
            }
            1.0 - a.directions[j].dot(&v).abs() < SAME
        })
    })
}

/// The result at the optimum of `problem`.
fn finish(problem: &Problem<'_>, evaluations: usize, home: &[f64; 6]) -> Stage2Result {
    let p = problem.p;
    let (r, u, rho) = problem.sys.residuals(p.as_slice());
    let jac = problem.sys.jacobian(p.as_slice());
    let sv = jac.singular_values();
    let mut svs: Vec<f64> = sv.iter().cloned().collect();
    svs.sort_by(|a, b| b.total_cmp(a));
    svs.resize(7, 0.0);
    let singular_values: [f64; 7] = std::array::from_fn(|i| svs[i]);
    let rank_deficient = singular_values[6] <= 1e-7 * singular_values[0];
    let directions = dir_from_params(p.as_slice());
    let radii = std::array::from_fn(|j| {
        if j == 0 {
            None
        } else {
            radial_roots(&u[j], &directions[j], rho[j] + home[j])
        }
    });
    Stage2Result {
        directions,
        u,
        offsets: problem.sys.offsets.map(|_| rho),
        rms: (r.norm_squared() / r.len().max(1) as f64).sqrt(),
        singular_values,
        rank_deficient,
        radii,
        evaluations,
    }
}

impl Stage2Result {
    /// The geometry for a choice of radial root per leg (`choice[j]` = 0 or 1; index 0 ignored);
    /// a₁ (and ρ₁) are taken from `fill` (stage 2 does not see them), and the other offsets too
    /// for lengths. `None` if a chosen root does not exist.
    pub fn geometry(&self, choice: [usize; 6], fill: &HomeGeometry) -> Option<HomeGeometry> {
        let offsets = match (self.offsets, fill.offsets) {
            (Some(o), Some(f)) => Some(std::array::from_fn(|j| if j == 0 { f[0] } else { o[j] })),
            (Some(o), None) => Some(o),
            (None, f) => f,
        };
        let mut g = HomeGeometry {
            offsets,
            base: fill.base,
            platform: [Vector3::zeros(); 6],
        };
        for j in 1..6 {
            let r = self.radii[j]?[choice[j]];
            g.platform[j] = self.directions[j] * r;
            g.base[j] = self.u[j] / r;
        }
        g.platform[1].y = 0.0;
        g.platform[1].z = 0.0;
        g.platform[2].z = 0.0;
        Some(g)
    }

    /// [`Stage2Result::geometry`] with the first root of every leg, except that a leg whose home
    /// equation has no real root (noisy invariants) takes `fill`'s |b_j| along its direction: a
    /// start for stage 3 rather than none.
    pub fn geometry_or_fill(&self, fill: &HomeGeometry) -> HomeGeometry {
        let mut r = self.clone();
        for j in 1..6 {
            if r.radii[j].is_none() {
                let n = fill.platform[j].norm();
                r.radii[j] = Some([n, n]);
            }
        }
        r.geometry([0; 6], fill).expect("every root is set")
    }

    /// The mirror image `z → −z` of this result: the exact stage-2 solution of the invariants
    /// with every Y negated (no evaluation needed).
    pub fn mirrored(&self) -> Stage2Result {
        let m = |v: &Vector3<f64>| Vector3::new(v.x, v.y, -v.z);
        Stage2Result {
            directions: self.directions.map(|v| m(&v)),
            u: self.u.map(|v| m(&v)),
            evaluations: 0,
            ..self.clone()
        }
    }

    /// The root per leg closest to the nominal |b_j|.
    pub fn nearest_choice(&self, nominal: &HomeGeometry) -> [usize; 6] {
        std::array::from_fn(|j| match (j, self.radii[j]) {
            (0, _) | (_, None) => 0,
            (_, Some([r0, r1])) => {
                let n = nominal.platform[j].norm();
                if (r0 - n).abs() <= (r1 - n).abs() {
                    0
                } else {
                    1
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use platform_model::SymmetricHexapod;

    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        let g = SymmetricHexapod::default().build().unwrap();
        let (mut base, mut platform) = (*g.base(), *g.platform());
        for i in 0..6 {
            base[i].z += 4.0 * i as f64 - 9.0;
            platform[i].z += 3.0 * (i as f64 - 2.0);
        }
        let g = platform_model::Geometry::new("t", base, platform, *g.home()).unwrap();
        let h = g.in_home_frame().unwrap();
        // exact invariants X, Y of the true geometry
        let pairs = search::tests::invariants(&h, &[2, 3, 4, 5]);
        let sys = System {
            pairs: &pairs,
            offsets: None,
            estimate_offsets: false,
        };
        let dirs: [Vector3<f64>; 6] = std::array::from_fn(|j| {
            if j == 0 {
                Vector3::zeros()
            } else {
                h.platform[j].normalize()
            }
        });
        let p = params_from_dirs(&dirs);
        let (r, u, _) = sys.residuals(&p);
        assert!(r.amax() < 1e-8, "{}", r.amax());
        for j in 1..6 {
            assert!((u[j] - h.base[j] * h.platform[j].norm()).norm() < 1e-8);
        }
        let ja = sys.jacobian(&p);
        let jf = sys.jacobian_fd(&p);
        let scale = jf.amax();
        assert!((ja - &jf).amax() < 1e-6 * scale, "{}", scale);
        // away from the solution, with a large residual, the exact (Golub–Pereyra) form still holds
        let q: Vec<f64> = p
            .iter()
            .enumerate()
            .map(|(i, x)| x + 0.05 * (i as f64 - 3.0))
            .collect();
        assert!(sys.residuals(&q).0.amax() > 100.0);
        let (ja, jf) = (sys.jacobian(&q), sys.jacobian_fd(&q));
        assert!((ja - &jf).amax() < 1e-6 * jf.amax(), "{}", jf.amax());
        // and stage 2 recovers the geometry from the nominal start, both radial roots included
        let nominal = SymmetricHexapod::default()
            .build()
            .unwrap()
            .in_home_frame()
            .unwrap();
        let s2 = stage2(&pairs, &nominal, &g.home_lengths(), None);
        assert!(s2.rms < 1e-6, "{}", s2.rms);
        let geo = s2.geometry([0, 0, 0, 0, 0, 0], &nominal).unwrap();
        let choice = s2.nearest_choice(&h);
        let best = s2.geometry(choice, &h).unwrap();
        for j in 1..6 {
            assert!((best.base[j] - h.base[j]).norm() < 1e-6);
            assert!((best.platform[j] - h.platform[j]).norm() < 1e-6);
            let [r0, r1] = s2.radii[j].unwrap();
            assert!((r0 * r1 - (h.base[j].norm() * h.platform[j].norm())).abs() < 1e-6 * r0 * r1);
        }
        assert!(geo.platform[1].x > 0.0);
    }
}
