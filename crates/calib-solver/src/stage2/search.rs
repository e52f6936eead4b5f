//! The global search of stage 2: starts for the variable projection that do not come from the
//! nominal.
//!
//! **What the Y say about the axes.** For pairs (1,k) write `w_j = a_j × b_j`; then
//! `Y_j^k = v_k · w_j`, and for the clamped leg of its own pair `Y_k^k = 0` (`b_k ∥ v_k`). So the
//! 5 × p matrix of the Y (legs 2..6 × pairs, those zeros filled in) factors as `Y = W Vᵀ` (rows w_j
//! and v_k) and has rank 3: for p ≥ 4 pairs its null vectors n are the linear dependencies of the
//! axes, `Σ_k n_k v_k = 0`. With three *pivot* axes in a working frame — `v_a = e_x`,
//! `v_b = (cos α, sin α, 0)`, `v_c = (cos e cos φ, cos e sin φ, sin e)` — every other axis is a known
//! combination of them, and its unit length fixes φ from (α, e) (two branches). The 7 direction
//! parameters of the variable projection reduce to **6 − p** for the axes (2 for the paper's four
//! pairs; 3 angles for three pairs, where the Y say nothing).
//!
//! **The search.** On a grid over (α, e) (for three pairs (α, φ, e)) covering every configuration
//! of the axes, the least-squares residual of the legs whose directions are axes (their X, Y rows
//! with u_j solved, as in the variable projection) is evaluated; its lowest local minima are
//! polished by Gauss–Newton over (α, φ, e) with the unit lengths as residuals. For each, the legs
//! whose directions are not axes get theirs from a grid over the half sphere (v and −v fit alike:
//! the point reflection of a leg) polished likewise. Each set of directions is a start.
//!
//! **What it guarantees.** The grid spacing ([`GRID_STEP_DEG`]) is the only approximation: an
//! exact solution whose basin (for the polish, and then for the variable projection) contains a
//! grid point is found, whatever the nominal. It is not a proof of completeness: a solution with a
//! basin narrower than the grid, or more than [`MAX_AXES`] local minima below it, can be missed;
//! docs/method.md gives what was measured.

use nalgebra::{DMatrix, Matrix3, SMatrix, SVector, Vector3};

#[cfg(test)]
use super::PairInvariants;
use super::System;

/// Grid spacing of the angles (degrees). On 201 random robots (`arb_geometry` and the built-in
/// one, the paper's pairs, lengths and readings, noise-free and 1 µm) 5°, 10° and 15° find the
/// same solutions; 10° leaves a margin.
const GRID_STEP_DEG: f64 = 10.0;
/// Grid spacing of a free leg's direction on the half sphere (degrees).
const LEG_STEP_DEG: f64 = 15.0;
/// Lowest local minima of the axes' grid polished at most: on the same robots 2, 3 and 6 find
/// the same solutions on a 10° grid (on a 15° grid 2 misses one); 3 leaves a margin.
const MAX_AXES: usize = 3;
/// Gauss–Newton steps of a polish.
const POLISH_STEPS: usize = 8;

/// How the axes are parametrised: three pivots, and each other axis as a combination of them.
#[derive(Debug, Clone)]
struct Parametrisation {
    /// Leg index of each pair's axis, in pair order.
    axes: Vec<usize>,
    /// Pair indices of the pivots (a, b, c): v_a = e_x, v_b in the xy-plane, v_c free.
    pivots: [usize; 3],
    /// For each dependent pair (first: the one whose length fixes φ), its index and coefficients
    /// on (v_a, v_b, v_c).
    dependents: Vec<(usize, [f64; 3])>,
    /// Scale of the invariants (mm²), to weigh the unit-length conditions like them.
    scale: f64,
}

impl Parametrisation {
    fn new(sys: &System) -> Option<Parametrisation> {
        let pairs = sys.pairs();
        let p = pairs.len();
        if !(3..=5).contains(&p) {
            return None;
        }
        let axes: Vec<usize> = pairs.iter().map(|pr| pr.k.index()).collect();
        if (0..p).any(|a| (a + 1..p).any(|b| axes[a] == axes[b])) {
            return None;
        }
        let mut y = DMatrix::zeros(5, p);
        let (mut ss, mut n) = (0.0, 0usize);
        for (c, pr) in pairs.iter().enumerate() {
            for col in 0..4 {
                let j = pr.free[col].index();
                if j == 0 {
                    return None;
                }
                let v = sys.y_value(pr, col);
                y[(j - 1, c)] = v;
                ss += v * v + pr.x[col] * pr.x[col];
                n += 2;
            }
        }
        let scale = (ss / n.max(1) as f64).sqrt();
        if p == 3 {
            return Some(Parametrisation {
                axes,
                pivots: [0, 1, 2],
                dependents: Vec::new(),
                scale,
            });
        }
        // the null space of Y: the right singular vectors of the p − 3 smallest singular values
        let svd = y.svd(false, true);
        let vt = svd.v_t?;
        let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
        order.sort_by(|a, b| svd.singular_values[*a].total_cmp(&svd.singular_values[*b]));
        let nd = p - 3;
        // singular values of Y come with rows of Vᵀ; with p ≤ 5 ≤ rows of Y there are p of them
        let null: Vec<Vec<f64>> = order[..nd]
            .iter()
            .map(|&i| (0..p).map(|c| vt[(i, c)]).collect())
            .collect();
        // the dependent pairs: the best-conditioned nd × nd block of the null vectors
        let subsets: Vec<Vec<usize>> = match nd {
            1 => (0..p).map(|d| vec![d]).collect(),
            _ => (0..p)
                .flat_map(|a| (a + 1..p).map(move |b| vec![a, b]))
                .collect(),
        };
        let block = |d: &[usize]| DMatrix::from_fn(nd, nd, |r, c| null[c][d[r]]);
        let dep = subsets.into_iter().max_by(|a, b| {
            block(a)
                .determinant()
                .abs()
                .total_cmp(&block(b).determinant().abs())
        })?;
        let piv: Vec<usize> = (0..p).filter(|c| !dep.contains(c)).collect();
        // Σ_d B[d,c] v_d = −Σ_i C[i,c] v_i for every null vector c: v_dep = −B⁻ᵀ Cᵀ v_piv
        let b = block(&dep);
        let cm = DMatrix::from_fn(3, nd, |r, c| null[c][piv[r]]);
        let m = -(b.transpose().try_inverse()? * cm.transpose());
        // v_c: the pivot on which the first dependent leans most (φ is then well determined)
        let cpos = (0..3).max_by(|&x, &y| m[(0, x)].abs().total_cmp(&m[(0, y)].abs()))?;
        let others: Vec<usize> = (0..3).filter(|&i| i != cpos).collect();
        let order3 = [others[0], others[1], cpos];
        let pivots = order3.map(|i| piv[i]);
        let dependents = dep
            .iter()
            .enumerate()
            .map(|(r, &d)| (d, order3.map(|i| m[(r, i)])))
            .collect();
        Some(Parametrisation {
            axes,
            pivots,
            dependents,
            scale,
        })
    }

    /// The pivots from (α, φ, e).
    fn pivot_axes(alpha: f64, phi: f64, e: f64) -> [Vector3<f64>; 3] {
        [
            Vector3::x(),
            Vector3::new(alpha.cos(), alpha.sin(), 0.0),
            Vector3::new(e.cos() * phi.cos(), e.cos() * phi.sin(), e.sin()),
        ]
    }

    /// Every axis (pair order) from the pivots.
    fn all_axes(&self, piv: &[Vector3<f64>; 3]) -> [Vector3<f64>; 5] {
        let mut v = [Vector3::zeros(); 5];
        for (i, &c) in self.pivots.iter().enumerate() {
            v[c] = piv[i];
        }
        for (d, m) in &self.dependents {
            v[*d] = piv[0] * m[0] + piv[1] * m[1] + piv[2] * m[2];
        }
        v
    }

    /// φ from (α, e) and the unit length of the first dependent axis, on branch ±1.
    fn phi(&self, alpha: f64, e: f64, branch: f64) -> Option<f64> {
        let (_, m) = self.dependents.first()?;
        let h = Vector3::x() * m[0] + Vector3::new(alpha.cos(), alpha.sin(), 0.0) * m[1];
        let hn = (h.x * h.x + h.y * h.y).sqrt();
        if m[2] == 0.0 || hn == 0.0 || e.cos() <= 0.0 {
            return None;
        }
        let kappa = (1.0 - h.norm_squared() - m[2] * m[2]) / (2.0 * m[2]);
        let r = kappa / (e.cos() * hn);
        (r.abs() <= 1.0).then(|| h.y.atan2(h.x) + branch * r.acos())
    }

    /// The platform directions (legs by index, non-axis legs zero) for (α, φ, e).
    fn directions(&self, x: &[f64; 3]) -> [Vector3<f64>; 6] {
        let v = self.all_axes(&Self::pivot_axes(x[0], x[1], x[2]));
        let mut out = [Vector3::zeros(); 6];
        for (c, &j) in self.axes.iter().enumerate() {
            out[j] = v[c];
        }
        out
    }

    /// Residual rows at (α, φ, e): every axis leg's X, Y rows after its least-squares u_j, and
    /// each dependent axis's `|v|² − 1` times the scale.
    fn residuals(&self, sys: &System, x: &[f64; 3], out: &mut Vec<f64>) {
        out.clear();
        let dirs = self.directions(x);
        for &j in &self.axes {
            sys.leg_residuals(&dirs, j, out);
        }
        let v = self.all_axes(&Self::pivot_axes(x[0], x[1], x[2]));
        for (d, _) in &self.dependents {
            out.push((v[*d].norm_squared() - 1.0) * self.scale);
        }
    }

    /// The cost of the axes at (α, φ, e): the axis legs' residual, the unit lengths being exact
    /// for the first dependent (φ solved) and weighed for the others.
    fn cost(&self, sys: &System, x: &[f64; 3]) -> f64 {
        let dirs = self.directions(x);
        let mut c: f64 = self.axes.iter().map(|&j| sys.leg_cost(&dirs, j)).sum();
        let v = self.all_axes(&Self::pivot_axes(x[0], x[1], x[2]));
        for (d, _) in self.dependents.iter().skip(1) {
            c += ((v[*d].norm_squared() - 1.0) * self.scale).powi(2);
        }
        c
    }
}

/// Damped Gauss–Newton from x on the residual rows of `f` (forward differences), at most
/// [`POLISH_STEPS`] steps; returns the point and its cost.
fn polish<const N: usize>(
    mut x: [f64; N],
    f: impl Fn(&[f64; N], &mut Vec<f64>),
) -> ([f64; N], f64) {
    let mut r = Vec::new();
    let mut rp = Vec::new();
    f(&x, &mut r);
    let mut cost: f64 = r.iter().map(|v| v * v).sum();
    let mut lambda = 1e-3;
    let eps = 1e-7;
    for _ in 0..POLISH_STEPS {
        let m = r.len();
        let mut jac = vec![[0.0; N]; m];
        for k in 0..N {
            let mut xp = x;
            xp[k] += eps;
            f(&xp, &mut rp);
            if rp.len() != m {
                return (x, cost);
            }
            for i in 0..m {
                jac[i][k] = (rp[i] - r[i]) / eps;
            }
        }
        let mut jtj = SMatrix::<f64, N, N>::zeros();
        let mut jtr = SVector::<f64, N>::zeros();
        for i in 0..m {
            for a in 0..N {
                jtr[a] += jac[i][a] * r[i];
                for b in 0..N {
                    jtj[(a, b)] += jac[i][a] * jac[i][b];
                }
            }
        }
        let mut accepted = false;
        for _ in 0..10 {
            let mut damped = jtj;
            for a in 0..N {
                damped[(a, a)] = damped[(a, a)] * (1.0 + lambda) + 1e-300;
            }
            let Some(ch) = damped.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let step = ch.solve(&(-jtr));
            let xn: [f64; N] = std::array::from_fn(|k| x[k] + step[k]);
            f(&xn, &mut rp);
            let cn: f64 = rp.iter().map(|v| v * v).sum();
            if rp.len() == m && cn <= cost {
                let small = cost - cn <= 1e-14 * cost || step.norm() < 1e-13;
                x = xn;
                std::mem::swap(&mut r, &mut rp);
                cost = cn;
                lambda = (lambda / 3.0).max(1e-12);
                accepted = !small;
                break;
            }
            lambda *= 4.0;
        }
        if !accepted {
            break;
        }
    }
    (x, cost)
}

/// The lowest local minima of values on a grid of the given shape (first index fastest; the
/// indices in `cyclic` wrap around), lowest first.
fn local_minima(values: &[f64], shape: &[usize], cyclic: &[bool]) -> Vec<usize> {
    let d = shape.len();
    let strides: Vec<usize> = (0..d).map(|k| shape[..k].iter().product()).collect();
    let mut out: Vec<usize> = Vec::new();
    for (flat, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            continue;
        }
        let idx: Vec<usize> = (0..d).map(|k| (flat / strides[k]) % shape[k]).collect();
        let mut lowest = true;
        'all: for code in 0..3usize.pow(d as u32) {
            let mut c = code;
            let mut nb = 0usize;
            let mut centre = true;
            for k in 0..d {
                let o = (c % 3) as i64 - 1;
                c /= 3;
                centre &= o == 0;
                let mut m = idx[k] as i64 + o;
                if cyclic[k] {
                    m = m.rem_euclid(shape[k] as i64);
                } else if !(0..shape[k] as i64).contains(&m) {
                    continue 'all;
                }
                nb += m as usize * strides[k];
            }
            if !centre && values[nb] < v {
                lowest = false;
                break;
            }
        }
        if lowest {
            out.push(flat);
        }
    }
    out.sort_by(|a, b| values[*a].total_cmp(&values[*b]));
    out
}

/// Grid points of (α, e) (p ≥ 4) or (α, e, φ) (p = 3), and the costs of the axes there.
fn axes_grid(par: &Parametrisation, sys: &System) -> Vec<[f64; 3]> {
    let step = GRID_STEP_DEG.to_radians();
    let na = (180.0 / GRID_STEP_DEG).round() as usize;
    let ne = na;
    let angle = |i: usize| (i as f64 + 0.5) * step;
    let elevation = |k: usize| -std::f64::consts::FRAC_PI_2 + (k as f64 + 0.5) * step;
    let mut starts: Vec<(f64, [f64; 3])> = Vec::new();
    if par.dependents.is_empty() {
        let nf = 2 * na;
        let shape = [na, ne, nf];
        let mut values = vec![f64::INFINITY; na * ne * nf];
        let mut points = vec![[0.0; 3]; na * ne * nf];
        for f in 0..nf {
            for k in 0..ne {
                for i in 0..na {
                    let x = [angle(i), (f as f64) * step, elevation(k)];
                    let flat = i + na * (k + ne * f);
                    values[flat] = par.cost(sys, &x);
                    points[flat] = x;
                }
            }
        }
        for flat in local_minima(&values, &shape, &[false, false, true]) {
            starts.push((values[flat], points[flat]));
        }
    } else {
        for branch in [1.0, -1.0] {
            let shape = [na, ne];
            let mut values = vec![f64::INFINITY; na * ne];
            let mut points = vec![[0.0; 3]; na * ne];
            for k in 0..ne {
                for i in 0..na {
                    let (a, e) = (angle(i), elevation(k));
                    if let Some(phi) = par.phi(a, e, branch) {
                        let x = [a, phi, e];
                        values[i + na * k] = par.cost(sys, &x);
                        points[i + na * k] = x;
                    }
                }
            }
            for flat in local_minima(&values, &shape, &[false, false]) {
                starts.push((values[flat], points[flat]));
            }
        }
    }
    starts.sort_by(|a, b| a.0.total_cmp(&b.0));
    starts.into_iter().map(|(_, x)| x).collect()
}

/// The direction of a leg that is not an axis, given the axes (v and −v fit alike: the point
/// reflection of a leg).
///
/// Two candidates, each polished by Gauss–Newton on the leg's own rows, the better kept:
///
/// - **algebraic**: `w = a × b` from its Y (`v_k · w = Y^k`, least squares over the pairs), and
///   `S = sym(a bᵀ)` from its X (`X^k = tr S − v_kᵀ S v_k`, S in the plane ⟂ w: three unknowns);
///   the eigenvectors of S are the bisectors of â and b̂ ([`platform_direction`]);
/// - the best point of a grid over the half sphere.
fn free_leg_direction(sys: &System, dirs: &[Vector3<f64>; 6], j: usize) -> Vector3<f64> {
    let dir = |az: f64, el: f64| Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    let angles = |v: &Vector3<f64>| [v.y.atan2(v.x), v.z.clamp(-1.0, 1.0).asin()];
    let mut starts: Vec<[f64; 2]> = Vec::with_capacity(2);
    if let Some(v) = algebraic_direction(sys, dirs, j) {
        starts.push(angles(&v));
    }
    let step = LEG_STEP_DEG.to_radians();
    let n = (180.0 / LEG_STEP_DEG).round() as usize;
    let mut best = (f64::INFINITY, [0.0, 0.0]);
    let mut v = *dirs;
    for i in 0..n {
        for k in 0..n {
            let (az, el) = (
                i as f64 * step,
                -std::f64::consts::FRAC_PI_2 + (k as f64 + 0.5) * step,
            );
            v[j] = dir(az, el);
            let c = sys.leg_cost(&v, j);
            if c < best.0 {
                best = (c, [az, el]);
            }
        }
    }
    starts.push(best.1);
    starts
        .into_iter()
        .map(|x0| {
            polish(x0, |x, out| {
                let mut v = *dirs;
                v[j] = dir(x[0], x[1]);
                out.clear();
                sys.leg_residuals(&v, j, out);
            })
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(x, _)| dir(x[0], x[1]))
        .unwrap_or_else(Vector3::z)
}

/// The algebraic direction of a free leg j given the axes (see [`free_leg_direction`]).
fn algebraic_direction(sys: &System, dirs: &[Vector3<f64>; 6], j: usize) -> Option<Vector3<f64>> {
    let mut vtv = Matrix3::zeros();
    let mut vty = Vector3::zeros();
    let mut xs: Vec<(Vector3<f64>, f64)> = Vec::new();
    for pr in sys.pairs() {
        let Some(col) = pr.free.iter().position(|f| f.index() == j) else {
            continue;
        };
        let vk = dirs[pr.k.index()];
        vtv += vk * vk.transpose();
        vty += vk * sys.y_value(pr, col);
        xs.push((vk, sys.x_value(pr, col)));
    }
    let w = vtv.try_inverse()? * vty;
    let n = w.norm();
    if n.is_nan() || n <= 0.0 {
        return None;
    }
    let wh = w / n;
    let helper = if wh.x.abs() < 0.6 {
        Vector3::x()
    } else if wh.y.abs() < 0.6 {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let e1 = wh.cross(&helper).normalize();
    let e2 = wh.cross(&e1);
    let mut ata = Matrix3::zeros();
    let mut atb = Vector3::zeros();
    for (vk, x) in &xs {
        let (al, be) = (e1.dot(vk), e2.dot(vk));
        let r = Vector3::new(1.0 - al * al, 1.0 - be * be, -2.0 * al * be);
        ata += r * r.transpose();
        atb += r * *x;
    }
    let sigma = ata.try_inverse()? * atb;
    let s = nalgebra::Matrix2::new(sigma.x, sigma.z, sigma.z, sigma.y);
    Some(platform_direction(&s, &e1, &e2, &w))
}

/// The unit direction of b from `S = sym(a bᵀ)` (2 × 2 in the basis e₁, e₂ of the plane ⟂ w) and
/// `w = a × b`: the eigenvectors of S are the bisectors `p± ∝ â ± b̂` (eigenvalues
/// `|a||b|(cos ψ ± 1)/2`), so `b̂ = cos(ψ/2) p₊ − sin(ψ/2) p₋` with p₋'s sign chosen so that
/// `â × b̂ = −sin ψ (p₊ × p₋)` points along w.
fn platform_direction(
    s: &nalgebra::Matrix2<f64>,
    e1: &Vector3<f64>,
    e2: &Vector3<f64>,
    w: &Vector3<f64>,
) -> Vector3<f64> {
    let eig = s.symmetric_eigen();
    let (ip, im) = if eig.eigenvalues[0] >= eig.eigenvalues[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    let (lp, lm) = (eig.eigenvalues[ip], eig.eigenvalues[im]);
    let to3 = |k: usize| e1 * eig.eigenvectors[(0, k)] + e2 * eig.eigenvectors[(1, k)];
    let pp = to3(ip);
    let mut pm = to3(im);
    if pp.cross(&pm).dot(w) > 0.0 {
        pm = -pm;
    }
    let cos_psi = if lp - lm > 0.0 {
        ((lp + lm) / (lp - lm)).clamp(-1.0, 1.0)
    } else {
        1.0
    };
    let (ch, sh) = (
        (0.5 * (1.0 + cos_psi)).sqrt(),
        (0.5 * (1.0 - cos_psi)).sqrt(),
    );
    (pp * ch - pm * sh).normalize()
}

/// The starts of the global search (platform directions by leg index, in a working frame; see the
/// module documentation); empty when it does not apply.
pub(super) fn starts(sys: &System) -> Vec<[Vector3<f64>; 6]> {
    let Some(par) = Parametrisation::new(sys) else {
        return Vec::new();
    };
    let mut polished: Vec<([f64; 3], f64)> = Vec::new();
    for x0 in axes_grid(&par, sys).into_iter().take(MAX_AXES) {
        let (x, c) = polish(x0, |x, out| par.residuals(sys, x, out));
        if !c.is_finite() {
            continue;
        }
        let same = |y: &[f64; 3]| {
            let (a, b) = (par.directions(&x), par.directions(y));
            (1..6).all(|j| (a[j] - b[j]).norm() < 1e-6)
        };
        if !polished.iter().any(|(y, _)| same(y)) {
            polished.push((x, c));
        }
    }
    polished.sort_by(|a, b| a.1.total_cmp(&b.1));
    polished
        .into_iter()
        .map(|(x, _)| {
            let mut dirs = par.directions(&x);
            for j in 1..6 {
                if !par.axes.contains(&j) {
                    dirs[j] = free_leg_direction(sys, &dirs, j);
                }
            }
            dirs
        })
        .collect()
}

/// Rotates working-frame directions into the home frame: b₂ along +x, b₃ in the xy-plane with
/// y > 0 (a proper rotation: the working frame is right-handed).
pub(super) fn to_home_frame(dirs: &[Vector3<f64>; 6]) -> Option<[Vector3<f64>; 6]> {
    let ex = dirs[1].try_normalize(1e-12)?;
    let ey = (dirs[2] - ex * ex.dot(&dirs[2])).try_normalize(1e-9)?;
    let ez = ex.cross(&ey);
    let r = Matrix3::from_rows(&[ex.transpose(), ey.transpose(), ez.transpose()]);
    Some(std::array::from_fn(|j| {
        if j == 0 {
            Vector3::zeros()
        } else {
            r * dirs[j]
        }
    }))
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use platform_model::{ClampedPair, HomeGeometry, Leg};

    /// Exact invariants of pairs (1,k) of a home geometry.
    pub(crate) fn invariants(h: &HomeGeometry, ks: &[usize]) -> Vec<PairInvariants> {
        ks.iter()
            .map(|&k| {
                let pair = ClampedPair::new(1, k as i64).unwrap();
                let vk = h.platform[k - 1].normalize();
                let free = pair.free_legs();
                PairInvariants {
                    k: Leg::ALL[k - 1],
                    free,
                    x: free.map(|l| {
                        let j = l.index();
                        h.platform[j]
                            .dot(&((Matrix3::identity() - vk * vk.transpose()) * h.base[j]))
                    }),
                    y: free.map(|l| {
                        let j = l.index();
                        h.platform[j].dot(&vk.cross(&h.base[j]))
                    }),
                    dx: [0.0; 4],
                    dy: [0.0; 4],
                    offsets: None,
                }
            })
            .collect()
    }

    #[test]
    fn the_axes_satisfy_the_dependency_of_the_y() {
        let h = platform_model::builtin("nategh-agheli-2009-measured")
            .unwrap()
            .in_home_frame()
            .unwrap();
        let pairs = invariants(&h, &[2, 3, 4, 5]);
        let sys = System {
            pairs: &pairs,
            offsets: None,
            estimate_offsets: false,
        };
        let par = Parametrisation::new(&sys).unwrap();
        let v: Vec<Vector3<f64>> = [2usize, 3, 4, 5]
            .iter()
            .map(|&k| h.platform[k - 1].normalize())
            .collect();
        let (d, m) = &par.dependents[0];
        let p = par.pivots;
        let combo = v[p[0]] * m[0] + v[p[1]] * m[1] + v[p[2]] * m[2];
        assert!((combo - v[*d]).norm() < 1e-9, "{}", (combo - v[*d]).norm());
    }
}
