//! The FK equations in Study parameters, in normalised frames (a₁ = b₁ = 0, unit scale).
//!
//! Unknowns `w = (q, h) ∈ ℂ⁸` (rotation quaternion `q`, `h = p q` with `p` the position of b₁):
//!
//! ```text
//! f₀ = h·h − ℓ₁² q·q                          (leg 1: |p| = ℓ₁)
//! f₁ = h·q                                    (Study quadric)
//! fᵢ = vᵢ·vᵢ + 2 h·vᵢ − (ℓᵢ² − ℓ₁²) q·q,     vᵢ = q bᵢ − aᵢ q   (legs 2..6, minus leg 1)
//! f₇ = c·w − 1                                (a random affine patch of ℙ⁷)
//! ```
//!
//! (`|R bᵢ + p − aᵢ|² N(q) = N(q bᵢ − aᵢ q + h)` with `R v = q v q̄ / N(q)`, `p = h q̄ / N(q)`.)

use nalgebra::{Matrix3, Vector3};
use num_complex::Complex64 as C;
use platform_model::{Geometry, Pose};

use crate::quat::{self, Quat};

/// Number of unknowns (and equations, the patch included).
pub(crate) const N: usize = 8;

/// Complex parameters of the normalised system: `a[0] = b[0] = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Params {
    pub a: [[C; 3]; 6],
    pub b: [[C; 3]; 6],
    pub l2: [C; 6],
}

impl Params {
    /// `self + t (other − self)`.
    pub fn lerp(&self, other: &Params, t: f64) -> Params {
        let l = |x: C, y: C| x + (y - x) * t;
        Params {
            a: std::array::from_fn(|i| std::array::from_fn(|k| l(self.a[i][k], other.a[i][k]))),
            b: std::array::from_fn(|i| std::array::from_fn(|k| l(self.b[i][k], other.b[i][k]))),
            l2: std::array::from_fn(|i| l(self.l2[i], other.l2[i])),
        }
    }

    /// `other − self` (the derivative of [`Params::lerp`] in `t`).
    pub fn delta(&self, other: &Params) -> Params {
        Params {
            a: std::array::from_fn(|i| std::array::from_fn(|k| other.a[i][k] - self.a[i][k])),
            b: std::array::from_fn(|i| std::array::from_fn(|k| other.b[i][k] - self.b[i][k])),
            l2: std::array::from_fn(|i| other.l2[i] - self.l2[i]),
        }
    }
}

/// The map between a geometry's frames and the normalised frames of [`Params`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Normalisation {
    /// Base point of leg 1 (origin of the normalised base frame).
    pub a1: Vector3<f64>,
    /// Platform point of leg 1 (origin of the normalised platform frame).
    pub b1: Vector3<f64>,
    /// Length unit of the normalised frames.
    pub scale: f64,
}

impl Normalisation {
    /// Real parameters of `geometry` with leg `lengths`.
    pub fn of(geometry: &Geometry, lengths: &[f64; 6]) -> (Normalisation, Params) {
        let a1 = geometry.base()[0];
        let b1 = geometry.platform()[0];
        let mut scale = lengths.iter().fold(0.0f64, |m, l| m.max(*l));
        for i in 0..6 {
            scale = scale
                .max((geometry.base()[i] - a1).norm())
                .max((geometry.platform()[i] - b1).norm());
        }
        let n = Normalisation { a1, b1, scale };
        let c3 = |v: Vector3<f64>| std::array::from_fn(|k| C::new(v[k] / scale, 0.0));
        let p = Params {
            a: std::array::from_fn(|i| c3(geometry.base()[i] - a1)),
            b: std::array::from_fn(|i| c3(geometry.platform()[i] - b1)),
            l2: std::array::from_fn(|i| C::new((lengths[i] / scale).powi(2), 0.0)),
        };
        (n, p)
    }

    /// The unknowns `w` of a real pose (patch not applied).
    #[cfg(test)]
    pub fn study_of(&self, pose: &Pose) -> [C; N] {
        let uq = nalgebra::UnitQuaternion::from_matrix(&pose.rotation);
        let q: Quat = [uq.w, uq.i, uq.j, uq.k].map(|x| C::new(x, 0.0));
        let p = (pose.rotation * self.b1 + pose.position - self.a1) / self.scale;
        let h = quat::pure_mul(&p.map(|x| C::new(x, 0.0)).into(), &q);
        [q[0], q[1], q[2], q[3], h[0], h[1], h[2], h[3]]
    }

    /// Complex rotation and position (original frames) of a solution `w`.
    pub fn pose_of(&self, w: &[C; N]) -> ([[C; 3]; 3], [C; 3]) {
        let q: Quat = [w[0], w[1], w[2], w[3]];
        let h: Quat = [w[4], w[5], w[6], w[7]];
        let n = quat::dot(&q, &q);
        let r = quat::rotation_unnormalised(&q).map(|row| row.map(|x| x / n));
        let ph = quat::mul(&h, &quat::conj(&q));
        let p: [C; 3] = std::array::from_fn(|k| ph[k + 1] / n * self.scale);
        // t = s p + a₁ − R b₁
        let t = std::array::from_fn(|k| {
            p[k] + self.a1[k] - (r[k][0] * self.b1[0] + r[k][1] * self.b1[1] + r[k][2] * self.b1[2])
        });
        (r, t)
    }
}

/// Real part of a complex pose.
pub(crate) fn real_pose(r: &[[C; 3]; 3], t: &[C; 3]) -> Pose {
    Pose::new(
        Matrix3::from_fn(|i, j| r[i][j].re),
        Vector3::new(t[0].re, t[1].re, t[2].re),
    )
}

/// Values `f(w)`, Jacobian `∂f/∂w` (rows) and, with `dp = Some(Δparams)`, `∂f/∂t`.
pub(crate) struct Eval {
    pub f: [C; N],
    pub jac: [[C; N]; N],
    pub ft: [C; N],
}

/// Evaluates the system at `w` with parameters `p` and patch `c`.
pub(crate) fn eval(p: &Params, c: &[C; N], w: &[C; N], dp: Option<&Params>) -> Eval {
    let zero = C::new(0.0, 0.0);
    let q: Quat = [w[0], w[1], w[2], w[3]];
    let h: Quat = [w[4], w[5], w[6], w[7]];
    let qq = quat::dot(&q, &q);
    let hh = quat::dot(&h, &h);
    let mut f = [zero; N];
    let mut jac = [[zero; N]; N];
    let mut ft = [zero; N];
    f[0] = hh - p.l2[0] * qq;
    for k in 0..4 {
        jac[0][k] = -p.l2[0] * q[k] * 2.0;
        jac[0][4 + k] = h[k] * 2.0;
        jac[1][k] = h[k];
        jac[1][4 + k] = q[k];
    }
    f[1] = quat::dot(&h, &q);
    if let Some(d) = dp {
        ft[0] = -d.l2[0] * qq;
    }
    for i in 1..6 {
        let row = i + 1;
        // v = q b − a q
        let qb = quat::mul_pure(&q, &p.b[i]);
        let aq = quat::pure_mul(&p.a[i], &q);
        let v: Quat = std::array::from_fn(|k| qb[k] - aq[k]);
        let delta = p.l2[i] - p.l2[0];
        let vh: Quat = std::array::from_fn(|k| v[k] + h[k]);
        f[row] = quat::dot(&v, &v) + quat::dot(&h, &v) * 2.0 - delta * qq;
        // ∂/∂q: 2 Kᵀ(v + h) − 2δ q with Kᵀx = a x − x b
        let ax = quat::pure_mul(&p.a[i], &vh);
        let xb = quat::mul_pure(&vh, &p.b[i]);
        for k in 0..4 {
            jac[row][k] = (ax[k] - xb[k]) * 2.0 - delta * q[k] * 2.0;
            jac[row][4 + k] = v[k] * 2.0;
        }
        if let Some(d) = dp {
            let qb = quat::mul_pure(&q, &d.b[i]);
            let aq = quat::pure_mul(&d.a[i], &q);
            let dv: Quat = std::array::from_fn(|k| qb[k] - aq[k]);
            ft[row] = quat::dot(&vh, &dv) * 2.0 - (d.l2[i] - d.l2[0]) * qq;
        }
    }
    f[7] = c.iter().zip(w).map(|(a, b)| a * b).sum::<C>() - 1.0;
    jac[7] = *c;
    Eval { f, jac, ft }
}

/// `|re| + |im|`: a norm equivalent to the modulus within √2, without a square root (pivoting
/// and scaling only need comparisons).
fn l1(x: C) -> f64 {
    x.re.abs() + x.im.abs()
}

/// Gaussian elimination with partial pivoting in place (the crate's one LU: the 8×8 complex
/// solves of the path tracker, the refinement of template candidates and the singularity test
/// of endpoints); returns the smallest pivot over the largest entry (`l1` norms), 0 for a
/// singular or non-finite matrix.
///
/// Written out on stack arrays rather than nalgebra's `LU` of an `SMatrix<Complex64, 8, 8>`:
/// measured (release, 2 × 10⁵ solves of a Study Jacobian) nalgebra's factorisation and solve
/// alone take 1.1× as long, and 1.7× once the pivots are read back (its packed factors are only
/// reachable through a copy, `LU::u`), which the tracker needs at every step; the homotopy makes
/// 13 500 such solves per request.
fn eliminate(a: &mut [[C; N]; N], mut b: Option<&mut [C; N]>) -> f64 {
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(l1(*x)));
    if scale == 0.0 || !scale.is_finite() {
        return 0.0;
    }
    let mut smallest = f64::INFINITY;
    for col in 0..N {
        let mut piv = col;
        let mut best = l1(a[col][col]);
        for r in col + 1..N {
            let v = l1(a[r][col]);
            if v > best {
                best = v;
                piv = r;
            }
        }
        smallest = smallest.min(best);
        if best == 0.0 {
            return 0.0;
        }
        a.swap(col, piv);
        if let Some(b) = b.as_deref_mut() {
            b.swap(col, piv);
        }
        let inv = 1.0 / a[col][col];
        for r in col + 1..N {
            let m = a[r][col] * inv;
            if m.re == 0.0 && m.im == 0.0 {
                continue;
            }
            for k in col + 1..N {
                let v = a[col][k];
                a[r][k] -= m * v;
            }
            if let Some(b) = b.as_deref_mut() {
                let v = b[col];
                b[r] -= m * v;
            }
        }
    }
    smallest / scale
}

/// Solves `A x = b` (8×8, complex) by Gaussian elimination with partial pivoting.
///
/// Returns `None` when a pivot is below `1e-14` times the largest entry of `A` (numerically
/// singular: the path or the root is at a singular point).
pub(crate) fn solve(mut a: [[C; N]; N], mut b: [C; N]) -> Option<[C; N]> {
    if eliminate(&mut a, Some(&mut b)) <= 1e-14 {
        return None;
    }
    let mut x = [C::new(0.0, 0.0); N];
    for r in (0..N).rev() {
        let mut s = b[r];
        for k in r + 1..N {
            s -= a[r][k] * x[k];
        }
        x[r] = s / a[r][r];
    }
    Some(x)
}

/// An estimate of `1/cond(A)`: the smallest pivot of the partially pivoted elimination over the
/// largest entry (0 when singular).
pub(crate) fn pivot_ratio(mut a: [[C; N]; N]) -> f64 {
    eliminate(&mut a, None)
}

/// `max |xᵢ|`.
pub(crate) fn norm_inf(x: &[C; N]) -> f64 {
    // max |xᵢ| as √(max |xᵢ|²): one square root instead of eight `hypot` calls (the roots'
    // coordinates are far from overflowing a square)
    x.iter().fold(0.0f64, |m, v| m.max(v.norm_sqr())).sqrt()
}

/// Distance between two roots as points of ℙ⁷ (both on the same patch).
pub(crate) fn root_distance(x: &[C; N], y: &[C; N]) -> f64 {
    let d: [C; N] = std::array::from_fn(|i| x[i] - y[i]);
    norm_inf(&d) / (1.0 + norm_inf(x).max(norm_inf(y)))
}

/// Whether `w` is a finite pose: the rotation part does not vanish (the Study system has a
/// spurious component `q = 0, h·h = 0` at infinity). Paths towards it are stopped by the tracker
/// with |q|/|h| ≈ 1e-7; finite modes of a platform of unit size have |q|/|h| of order 1.
pub(crate) fn is_finite_pose(w: &[C; N]) -> bool {
    let q = w[..4].iter().fold(0.0f64, |m, x| m.max(x.norm()));
    let h = w[4..].iter().fold(0.0f64, |m, x| m.max(x.norm()));
    q.is_finite() && h.is_finite() && q > 1e-4 * h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(x: f64) -> C {
        C::new(x, 0.0)
    }

    fn sample() -> (Params, [C; N], [C; N]) {
        let pts = |s: f64| -> [[C; 3]; 6] {
            std::array::from_fn(|i| {
                if i == 0 {
                    [c(0.0); 3]
                } else {
                    std::array::from_fn(|k| C::new((s * (i * 3 + k) as f64).sin(), 0.1 * k as f64))
                }
            })
        };
        let p = Params {
            a: pts(1.3),
            b: pts(0.7),
            l2: std::array::from_fn(|i| C::new(1.0 + 0.1 * i as f64, -0.05 * i as f64)),
        };
        let cpatch = std::array::from_fn(|k| C::new(0.3 + 0.1 * k as f64, 0.2 - 0.05 * k as f64));
        let w = std::array::from_fn(|k| C::new((k as f64 * 0.9).cos(), (k as f64 * 0.4).sin()));
        (p, cpatch, w)
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let (p, cp, w) = sample();
        let e = eval(&p, &cp, &w, None);
        let h = 1e-6;
        for k in 0..N {
            let mut wp = w;
            wp[k] += h;
            let mut wm = w;
            wm[k] -= h;
            let (fp, fm) = (eval(&p, &cp, &wp, None).f, eval(&p, &cp, &wm, None).f);
            for r in 0..N {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                assert!(
                    (fd - e.jac[r][k]).norm() < 1e-7 * (1.0 + fd.norm()),
                    "row {r} col {k}"
                );
            }
        }
    }

    #[test]
    fn parameter_derivative_matches_finite_differences() {
        let (p, cp, w) = sample();
        let mut other = p;
        for i in 1..6 {
            for k in 0..3 {
                other.a[i][k] += C::new(0.1 * k as f64, 0.2);
                other.b[i][k] -= C::new(0.3, 0.05 * i as f64);
            }
        }
        other.l2[2] += c(0.4);
        other.l2[0] -= C::new(0.1, 0.3);
        let d = p.delta(&other);
        let t = 0.3;
        let e = eval(&p.lerp(&other, t), &cp, &w, Some(&d));
        let h = 1e-6;
        let (fp, fm) = (
            eval(&p.lerp(&other, t + h), &cp, &w, None).f,
            eval(&p.lerp(&other, t - h), &cp, &w, None).f,
        );
        for r in 0..N {
            let fd = (fp[r] - fm[r]) / (2.0 * h);
            assert!((fd - e.ft[r]).norm() < 1e-7 * (1.0 + fd.norm()), "row {r}");
        }
    }

    #[test]
    fn a_planted_pose_solves_the_system() {
        let g = platform_model::SymmetricHexapod::default().build().unwrap();
        let pose = g.home().rotated_about(
            &Vector3::new(10.0, -20.0, 30.0),
            &nalgebra::Unit::new_normalize(Vector3::new(0.2, 1.0, -0.3)),
            0.4,
        );
        let lengths = g.leg_lengths(&pose);
        let (n, p) = Normalisation::of(&g, &lengths);
        let w = n.study_of(&pose);
        let cp = [c(0.0); N];
        let e = eval(&p, &cp, &w, None);
        for r in 0..7 {
            assert!(e.f[r].norm() < 1e-13, "equation {r}: {}", e.f[r]);
        }
        let (r, t) = n.pose_of(&w);
        let back = real_pose(&r, &t);
        assert!((back.rotation - pose.rotation).norm() < 1e-12);
        assert!((back.position - pose.position).norm() < 1e-9);
    }

    #[test]
    fn solve_inverts_and_refuses_singular() {
        let (p, cp, w) = sample();
        let e = eval(&p, &cp, &w, None);
        let x = solve(e.jac, e.f).unwrap();
        for r in 0..N {
            let s: C = (0..N).map(|k| e.jac[r][k] * x[k]).sum();
            assert!((s - e.f[r]).norm() < 1e-10);
        }
        let mut a = e.jac;
        a[3] = a[2];
        assert!(solve(a, e.f).is_none());
    }
}
