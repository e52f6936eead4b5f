//! All complex roots of a univariate polynomial, with multiplicities and realness.

use crate::error::BezoutianError;
use crate::uni::UniPoly;
use faer::Mat;
use num_complex::Complex64;

/// How the root approximations are obtained before clustering.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum RootMethod {
    /// Aberth–Ehrlich simultaneous iteration started from the Newton-polygon radii
    /// (Bini's initialisation). Fast for small degrees (a few µs at degree 8), but on
    /// ill-conditioned real roots it can stop at complex pairs whose backward error is at
    /// rounding level (Wilkinson's polynomial of degree 20: 16 of its 20 integer roots reported
    /// non-real, errors up to 1.4).
    Aberth,
    /// Eigenvalues of the balanced companion matrix (faer's Hessenberg QR, real arithmetic for
    /// real coefficients, so real roots come out as real eigenvalues), then
    /// `polish_iterations` Aberth–Ehrlich steps on the original polynomial. The default.
    Companion,
}

/// Tolerances of [`univariate_roots`]. All are relative, so the results do not depend on
/// the scaling of the polynomial.
///
/// ```
/// use bezoutian::{RootMethod, RootOptions};
/// let o = RootOptions::default().with_method(RootMethod::Aberth).with_zero_coeff_tol(0.0);
/// assert_eq!(o.method, RootMethod::Aberth);
/// assert_eq!(RootOptions::default().method, RootMethod::Companion);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct RootOptions {
    /// Low-order coefficients `c_0..c_{k-1}` with `|c_i| <= zero_coeff_tol * max_j |c_j|`
    /// are taken as exact zeros, giving a root at 0 of multiplicity `k` exactly.
    /// Default `1e-12`: coefficients computed by determinant expansion carry rounding errors
    /// of a few ulps of the largest products (~1e-15 relative), a genuine coefficient this
    /// small relative to the largest one is rarely meaningful in double precision. Set to
    /// `0.0` to deflate only exact zeros.
    pub zero_coeff_tol: f64,
    /// Two root approximations are *candidates* for one cluster when their distance is at
    /// most `cluster_tol * max(|z_a|, |z_b|, mean |z|)`. Default `1e-3`: a root of
    /// multiplicity `m` perturbed by rounding spreads like `eps^(1/m)` (1.2e-4 for `m = 4`).
    pub cluster_tol: f64,
    /// A candidate merge is accepted only if the relative backward error
    /// `|p(c)| / sum |c_i| |c|^i` at the merged mean `c` is at most
    /// `max(cluster_residual_tol, 4 (d+1) eps)` (the second term is Horner's own rounding
    /// level at degree `d`). Default `1e-13`: at the mean of a true `m`-fold cluster `p` is
    /// at rounding level (the members sit at distance `r ~ eps^(1/m)` and `r^m ~ eps`), at
    /// the midpoint of two distinct roots a relative distance `δ` apart it is about `δ²`,
    /// so distinct roots closer than about `3e-7` relative are reported as one double root.
    pub cluster_residual_tol: f64,
    /// Realness, when the inclusion discs do not decide it (see [`univariate_roots`]): a root
    /// `z` is real when `|Im z| <= real_tol * max(1, |z|) + cluster radius`. Default `1e-8`
    /// (simple roots come out with `|Im| ~ 1e-16 |z|`; the margin covers ill-conditioned ones
    /// and the split of a multiple real root into a complex pair by rounding).
    pub real_tol: f64,
    /// Maximum Aberth–Ehrlich sweeps from the initial guesses. Default 200.
    pub max_iterations: usize,
    /// Aberth–Ehrlich sweeps applied after the companion eigenvalues. Default 3.
    pub polish_iterations: usize,
    /// Root approximation method. Default [`RootMethod::Companion`].
    pub method: RootMethod,
}

impl Default for RootOptions {
    fn default() -> Self {
        RootOptions {
            zero_coeff_tol: 1e-12,
            cluster_tol: 1e-3,
            cluster_residual_tol: 1e-13,
            real_tol: 1e-8,
            max_iterations: 200,
            polish_iterations: 3,
            method: RootMethod::Companion,
        }
    }
}

impl RootOptions {
    /// Sets [`RootOptions::zero_coeff_tol`].
    #[must_use]
    pub fn with_zero_coeff_tol(mut self, tol: f64) -> Self {
        self.zero_coeff_tol = tol;
        self
    }
    /// Sets [`RootOptions::cluster_tol`].
    #[must_use]
    pub fn with_cluster_tol(mut self, tol: f64) -> Self {
        self.cluster_tol = tol;
        self
    }
    /// Sets [`RootOptions::cluster_residual_tol`].
    #[must_use]
    pub fn with_cluster_residual_tol(mut self, tol: f64) -> Self {
        self.cluster_residual_tol = tol;
        self
    }
    /// Sets [`RootOptions::real_tol`].
    #[must_use]
    pub fn with_real_tol(mut self, tol: f64) -> Self {
        self.real_tol = tol;
        self
    }
    /// Sets [`RootOptions::max_iterations`].
    #[must_use]
    pub fn with_max_iterations(mut self, n: usize) -> Self {
        self.max_iterations = n;
        self
    }
    /// Sets [`RootOptions::polish_iterations`].
    #[must_use]
    pub fn with_polish_iterations(mut self, n: usize) -> Self {
        self.polish_iterations = n;
        self
    }
    /// Sets [`RootOptions::method`].
    #[must_use]
    pub fn with_method(mut self, method: RootMethod) -> Self {
        self.method = method;
        self
    }
}

/// One distinct root (a cluster of numerically coincident roots).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Root {
    /// The root (the cluster mean, Newton-polished on `p^(m-1)` for multiple roots).
    /// The imaginary part is set to exactly 0 when the root is classified real.
    pub value: Complex64,
    /// Number of roots in the cluster; multiplicities sum to the degree.
    pub multiplicity: usize,
    /// Relative backward error `|p(z)| / sum_i |c_i| |z|^i` at `value`.
    pub residual: f64,
    /// The tolerance on `|Im z|` used for the realness decision of this root (when the
    /// inclusion discs decided, `0.0` for real and `inf` for non-real).
    pub real_tolerance: f64,
    /// The root is real (see [`univariate_roots`] for the rule).
    pub is_real: bool,
}

/// Every complex root of `p` with multiplicities and realness.
///
/// Low-order coefficients negligible relative to the largest (see
/// [`RootOptions::zero_coeff_tol`]) are deflated as a root at 0; the rest is solved by the
/// eigenvalues of the balanced companion matrix (default) or by Aberth–Ehrlich iteration
/// (see [`RootMethod`]), then approximations are clustered
/// ([`RootOptions::cluster_tol`], [`RootOptions::cluster_residual_tol`]).
/// Roots are sorted by real part, then imaginary part.
///
/// **Realness.** For real coefficients each simple root is first decided by the inclusion
/// discs of Braess and Hadeler: with approximations `z_1..z_m` of all roots, the discs
/// `D_i = D(z_i, m |p(z_i)| / |c_m prod_{j != i} (z_i - z_j)|)` (`|p(z_i)|` enlarged by its
/// rounding bound) contain every root, and a component made of `k` discs holds `k` roots. A
/// disc that misses the real axis holds a non-real root; a disc whose mirror-symmetric hull
/// `D(Re z_i, r_i + |Im z_i|)` meets no other disc holds exactly one root, which is then real
/// (its conjugate is a root in the same hull). Only when the discs cannot decide (overlapping
/// discs: multiple or very close roots, or roots so ill-conditioned that rounding hides
/// them) is the tolerance rule of [`RootOptions::real_tol`] used. Wilkinson's polynomials
/// `prod_{k=1}^{n} (x - k)` with `n <= 20` come out with all roots real
/// (`tests/corpus.rs`).
///
/// ```
/// use bezoutian::{univariate_roots, RootOptions, UniPoly};
/// // x^2 (x - 1)^2 (x^2 + 4)
/// let p = UniPoly::new(vec![0.0, 0.0, 4.0, -8.0, 5.0, -2.0, 1.0]);
/// let roots = univariate_roots(&p, &RootOptions::default()).unwrap();
/// let m: Vec<_> = roots.iter().map(|r| (r.multiplicity, r.is_real)).collect();
/// assert_eq!(m.len(), 4);
/// assert_eq!(roots.iter().map(|r| r.multiplicity).sum::<usize>(), 6);
/// assert!(roots.iter().any(|r| r.multiplicity == 2 && (r.value.re - 1.0).abs() < 1e-12));
/// assert!(roots.iter().any(|r| !r.is_real && (r.value.im.abs() - 2.0).abs() < 1e-12));
/// ```
///
/// # Errors
/// [`BezoutianError::ZeroPolynomial`] for the zero polynomial,
/// [`BezoutianError::NonFinite`] for NaN or infinite coefficients,
/// [`BezoutianError::Linalg`] if faer's eigenvalue iteration fails (companion method).
pub fn univariate_roots(p: &UniPoly<f64>, opts: &RootOptions) -> Result<Vec<Root>, BezoutianError> {
    let c: Vec<Complex64> = p.coeffs().iter().map(|&x| Complex64::new(x, 0.0)).collect();
    complex_roots(&c, opts)
}

/// [`univariate_roots`] for complex coefficients (ascending).
///
/// ```
/// use bezoutian::{complex_roots, RootOptions};
/// use num_complex::Complex64 as C;
/// // (x - i)(x - 2) = x^2 - (2 + i) x + 2i
/// let r = complex_roots(&[C::new(0.0, 2.0), C::new(-2.0, -1.0), C::new(1.0, 0.0)],
///                       &RootOptions::default()).unwrap();
/// assert_eq!(r.len(), 2);
/// assert!((r[0].value - C::new(0.0, 1.0)).norm() < 1e-13);
/// assert!(r[1].is_real);
/// ```
///
/// # Errors
/// As [`univariate_roots`].
pub fn complex_roots(
    coeffs: &[Complex64],
    opts: &RootOptions,
) -> Result<Vec<Root>, BezoutianError> {
    if coeffs
        .iter()
        .any(|c| !c.re.is_finite() || !c.im.is_finite())
    {
        return Err(BezoutianError::NonFinite {
            what: "polynomial coefficients",
        });
    }
    let mut c: Vec<Complex64> = coeffs.to_vec();
    while c.last().is_some_and(|z| *z == Complex64::new(0.0, 0.0)) {
        c.pop();
    }
    if c.is_empty() {
        return Err(BezoutianError::ZeroPolynomial {
            what: "polynomial passed to the root finder",
        });
    }
    let scale = c.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mut k = 0;
    while k < c.len() - 1 && c[k].norm() <= opts.zero_coeff_tol * scale {
        k += 1;
    }
    let q = &c[k..];
    let m = q.len() - 1;
    let mut out = Vec::new();
    if k > 0 {
        out.push(Root {
            value: Complex64::new(0.0, 0.0),
            multiplicity: k,
            residual: 0.0,
            real_tolerance: 0.0,
            is_real: true,
        });
    }
    if m > 0 {
        let approx = match opts.method {
            RootMethod::Aberth => {
                let mut z = initial_guesses(q);
                aberth(q, &mut z, opts.max_iterations);
                z
            }
            RootMethod::Companion => {
                let mut z = companion_eigenvalues(q)?;
                aberth(q, &mut z, opts.polish_iterations);
                z
            }
        };
        let mut found = cluster(q, &approx, opts);
        if q.iter().all(|c| c.im == 0.0) {
            repair_real(q, &mut found);
        }
        out.extend(found);
    }
    out.sort_by(|a, b| {
        a.value
            .re
            .total_cmp(&b.value.re)
            .then(a.value.im.total_cmp(&b.value.im))
    });
    Ok(out)
}

/// Eigenvalues of the balanced companion matrix of `q` (ascending complex coefficients,
/// non-zero leading one), computed by faer. Unpolished; exposed for testing and for
/// callers who want the pure companion-matrix route.
///
/// ```
/// use bezoutian::companion_eigenvalues;
/// use num_complex::Complex64 as C;
/// let z = companion_eigenvalues(&[C::new(-2.0, 0.0), C::new(0.0, 0.0), C::new(1.0, 0.0)]).unwrap();
/// assert!(z.iter().all(|z| (z.norm() - 2f64.sqrt()).abs() < 1e-14));
/// ```
///
/// # Errors
/// [`BezoutianError::ZeroPolynomial`] if the leading coefficient is zero or the slice is
/// empty, [`BezoutianError::Linalg`] if faer fails.
pub fn companion_eigenvalues(q: &[Complex64]) -> Result<Vec<Complex64>, BezoutianError> {
    let Some(lead) = q.last().copied().filter(|l| l.norm() > 0.0) else {
        return Err(BezoutianError::ZeroPolynomial {
            what: "companion matrix leading coefficient",
        });
    };
    let m = q.len() - 1;
    if m == 0 {
        return Ok(Vec::new());
    }
    let real = q.iter().all(|z| z.im == 0.0);
    // Companion matrix: subdiagonal ones, last column -q_i/q_m.
    let mut a = vec![Complex64::new(0.0, 0.0); m * m];
    for i in 1..m {
        a[i * m + (i - 1)] = Complex64::new(1.0, 0.0);
    }
    for i in 0..m {
        a[i * m + (m - 1)] = -q[i] / lead;
    }
    balance(&mut a, m);
    let ev = if real {
        let mat = Mat::<f64>::from_fn(m, m, |i, j| a[i * m + j].re);
        mat.eigenvalues().map_err(|_| BezoutianError::Linalg {
            what: "companion eigenvalues",
        })?
    } else {
        let mat = Mat::<Complex64>::from_fn(m, m, |i, j| a[i * m + j]);
        mat.eigenvalues().map_err(|_| BezoutianError::Linalg {
            what: "companion eigenvalues",
        })?
    };
    Ok(ev.into_iter().map(|z| Complex64::new(z.re, z.im)).collect())
}

/// Parlett–Reinsch balancing with powers of two (row-major square matrix).
fn balance(a: &mut [Complex64], n: usize) {
    let radix = 2.0f64;
    for _ in 0..100 {
        let mut done = true;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += a[j * n + i].norm();
                    r += a[i * n + j].norm();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut cc = c;
            let g = r / radix;
            while cc < g {
                f *= radix;
                cc *= radix * radix;
            }
            let g = r * radix;
            while cc >= g {
                f /= radix;
                cc /= radix * radix;
            }
            if (cc + r / f) < 0.95 * s * f && f != 1.0 {
                // c*f + r/f < 0.95 (c + r): scale row i by 1/f, column i by f.
                done = false;
                for j in 0..n {
                    a[i * n + j] /= f;
                    a[j * n + i] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
}

/// `p(z)/p'(z)` and the relative backward error at `z`, evaluating the reversed
/// polynomial when `|z| > 1` (no overflow, better accuracy).
fn newton_ratio(q: &[Complex64], z: Complex64) -> (Complex64, f64) {
    let m = q.len() - 1;
    if z.norm() <= 1.0 {
        let mut p = q[m];
        let mut d = Complex64::new(0.0, 0.0);
        let mut bound = q[m].norm();
        let az = z.norm();
        for i in (0..m).rev() {
            d = d * z + p;
            p = p * z + q[i];
            bound = bound * az + q[i].norm();
        }
        let be = if bound > 0.0 { p.norm() / bound } else { 0.0 };
        if d.norm() == 0.0 {
            return (Complex64::new(0.0, 0.0), be);
        }
        (p / d, be)
    } else {
        let w = z.inv();
        let aw = w.norm();
        // R(w) = sum_j q_{m-j} w^j
        let mut r = q[0];
        let mut dr = Complex64::new(0.0, 0.0);
        let mut bound = q[0].norm();
        for j in (0..m).rev() {
            dr = dr * w + r;
            r = r * w + q[m - j];
            bound = bound * aw + q[m - j].norm();
        }
        let be = if bound > 0.0 { r.norm() / bound } else { 0.0 };
        let denom = Complex64::new(m as f64, 0.0) - w * dr / r;
        if r.norm() == 0.0 {
            return (Complex64::new(0.0, 0.0), 0.0);
        }
        if denom.norm() == 0.0 {
            return (Complex64::new(0.0, 0.0), be);
        }
        (z / denom, be)
    }
}

/// Relative backward error of `q` at `z`.
fn backward_error(q: &[Complex64], z: Complex64) -> f64 {
    newton_ratio(q, z).1
}

/// Bini's initial guesses: circles with the radii of the upper convex hull of
/// `(i, log|q_i|)` (the Newton polygon), angles spread and offset.
fn initial_guesses(q: &[Complex64]) -> Vec<Complex64> {
    let m = q.len() - 1;
    let pts: Vec<(f64, f64)> = q
        .iter()
        .enumerate()
        .filter(|(_, c)| c.norm() > 0.0)
        .map(|(i, c)| (i as f64, c.norm().ln()))
        .collect();
    // upper hull (monotone chain)
    let mut hull: Vec<(f64, f64)> = Vec::new();
    for &p in &pts {
        while hull.len() >= 2 {
            let a = hull[hull.len() - 2];
            let b = hull[hull.len() - 1];
            let cross = (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0);
            if cross >= 0.0 {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(p);
    }
    let mut z = Vec::with_capacity(m);
    let sigma = 0.7;
    for w in hull.windows(2) {
        let (i0, l0) = w[0];
        let (i1, l1) = w[1];
        let cnt = (i1 - i0) as usize;
        let r = ((l0 - l1) / (i1 - i0)).exp();
        for j in 0..cnt {
            let ang = 2.0 * std::f64::consts::PI * (j as f64) / (cnt as f64)
                + 2.0 * std::f64::consts::PI * (i0 / m as f64)
                + sigma;
            z.push(Complex64::from_polar(r, ang));
        }
    }
    z
}

/// Gauss–Seidel Aberth–Ehrlich sweeps; a root freezes once its backward error is at
/// rounding level (`4 m eps`) or its correction is below `eps |z|`.
fn aberth(q: &[Complex64], z: &mut [Complex64], max_iter: usize) {
    let m = z.len();
    let mut frozen = vec![false; m];
    let tol = 4.0 * (m as f64 + 1.0) * f64::EPSILON;
    for _ in 0..max_iter {
        let mut all = true;
        for i in 0..m {
            if frozen[i] {
                continue;
            }
            let (ratio, be) = newton_ratio(q, z[i]);
            if be <= tol || ratio.norm() == 0.0 {
                frozen[i] = true;
                continue;
            }
            let mut s = Complex64::new(0.0, 0.0);
            for j in 0..m {
                if j != i {
                    let d = z[i] - z[j];
                    if d.norm() > 0.0 {
                        s += d.inv();
                    }
                }
            }
            let denom = Complex64::new(1.0, 0.0) - ratio * s;
            let step = if denom.norm() > 0.0 {
                ratio / denom
            } else {
                ratio
            };
            if !(step.re.is_finite() && step.im.is_finite()) {
                frozen[i] = true;
                continue;
            }
            z[i] -= step;
            if step.norm() <= f64::EPSILON * z[i].norm() {
                frozen[i] = true;
            } else {
                all = false;
            }
        }
        if all {
            break;
        }
    }
}

/// Derivative of order `k` of ascending coefficients.
fn derive(q: &[Complex64], k: usize) -> Vec<Complex64> {
    let mut v = q.to_vec();
    for _ in 0..k {
        if v.len() <= 1 {
            return vec![Complex64::new(0.0, 0.0)];
        }
        v = v
            .iter()
            .enumerate()
            .skip(1)
            .map(|(i, c)| c * i as f64)
            .collect();
    }
    v
}

/// The Braess–Hadeler inclusion radii of the approximations `z` of all roots of `q`
/// (see [`univariate_roots`]); `inf` where a product vanishes.
fn inclusion_radii(q: &[Complex64], z: &[Complex64]) -> Vec<f64> {
    let m = z.len() as f64;
    let lead = q.last().map_or(0.0, |c| c.norm());
    z.iter()
        .enumerate()
        .map(|(i, &zi)| {
            // |q(z_i)| plus Horner's rounding bound 2 m eps sum |c_k| |z_i|^k, in a scaled form
            // safe from overflow: divide by |z_i|^m when |z_i| > 1
            let (val, bound, scale) = if zi.norm() <= 1.0 {
                let mut p = Complex64::new(0.0, 0.0);
                let mut a = 0.0;
                for c in q.iter().rev() {
                    p = p * zi + c;
                    a = a * zi.norm() + c.norm();
                }
                (p.norm(), a, 1.0)
            } else {
                let w = zi.inv();
                let mut p = Complex64::new(0.0, 0.0);
                let mut a = 0.0;
                for c in q.iter() {
                    p = p * w + c;
                    a = a * w.norm() + c.norm();
                }
                (p.norm(), a, zi.norm())
            };
            let num = val + 2.0 * (m + 1.0) * f64::EPSILON * bound;
            // |q(z_i)| = val |z_i|^m and prod |z_i - z_j| = |z_i|^(m-1) prod |z_i - z_j| / |z_i|
            // when |z_i| > 1: the radius is m val |z_i| / (|c_m| prod |z_i - z_j| / |z_i|)
            let mut den = lead;
            for (j, &zj) in z.iter().enumerate() {
                if j != i {
                    den *= (zi - zj).norm() / scale;
                }
            }
            if den > 0.0 && den.is_finite() {
                m * num * scale / den
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

/// Degree up to which the exact real-root isolation runs ([`crate::real_roots`]).
const MAX_STURM_DEGREE: usize = 200;

/// For a real polynomial whose inclusion discs left some simple root undecided (overlapping
/// discs: an ill-conditioned or a very close root), the distinct real roots are counted and
/// isolated exactly ([`crate::real_roots`]) and matched to the approximations: the real
/// roots the discs certified (and the multiple real roots) and the undecided simple roots,
/// the closest pair first, each exact root and each approximation used once. An undecided
/// root matched to an exact real root becomes that root (a pair of rounding-split conjugates
/// becomes the two real roots it hid; an inaccurate real approximation becomes the nearest
/// `f64` to its root). Closest-first, not exact-root order: the approximations of an
/// ill-conditioned polynomial (Wilkinson's) can be off by more than a fixed tolerance, and a
/// certified root must keep its own exact root rather than push the others along.
fn repair_real(q: &[Complex64], roots: &mut [Root]) {
    let undecided =
        |r: &Root| r.multiplicity == 1 && r.real_tolerance.is_finite() && r.real_tolerance > 0.0;
    if !roots.iter().any(undecided) {
        return;
    }
    let re: Vec<f64> = q.iter().map(|c| c.re).collect();
    let Some(exact) = crate::real_roots::real_roots(&re, MAX_STURM_DEGREE) else {
        return;
    };
    let candidates: Vec<usize> = (0..roots.len())
        .filter(|&i| undecided(&roots[i]) || roots[i].is_real)
        .collect();
    let mut pairs: Vec<(f64, usize, usize)> = exact
        .iter()
        .enumerate()
        .flat_map(|(e, &x)| {
            let roots = &*roots;
            candidates
                .iter()
                .map(move |&i| ((roots[i].value - x).norm(), e, i))
        })
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut used_exact = vec![false; exact.len()];
    let mut used_root = vec![false; roots.len()];
    for (_, e, i) in pairs {
        if used_exact[e] || used_root[i] {
            continue;
        }
        used_exact[e] = true;
        used_root[i] = true;
        if undecided(&roots[i]) {
            let v = Complex64::new(exact[e], 0.0);
            roots[i] = Root {
                value: v,
                multiplicity: 1,
                residual: backward_error(q, v),
                real_tolerance: 0.0,
                is_real: true,
            };
        }
    }
}

/// Realness of a simple root by the inclusion discs (`Some` when they decide).
fn disc_realness(i: usize, z: &[Complex64], radii: &[f64]) -> Option<bool> {
    let (zi, ri) = (z[i], radii[i]);
    if !ri.is_finite() {
        return None;
    }
    if zi.im.abs() > ri {
        return Some(false);
    }
    let hull = ri + zi.im.abs();
    let centre = Complex64::new(zi.re, 0.0);
    let alone = z
        .iter()
        .zip(radii)
        .enumerate()
        .all(|(j, (&zj, &rj))| j == i || (zj - centre).norm() > hull + rj);
    alone.then_some(true)
}

/// Two certified simple roots closer than this (relative to `max(1, |z|)`) may still be one
/// cluster (a multiple root is determined only to about `sqrt(eps)`, and rounding splits it);
/// the same resolution as [`crate::SolveOptions::resolution`].
const RESOLUTION: f64 = 1e-7;

/// Smale's α-test for a root approximation `z` of `q` (see `solve`'s certification): the
/// radius of a ball around `z` holding a simple root, `None` if not certified. Computed on
/// `q` rescaled to `|z| = 1` (the test does not depend on the scale of the variable).
fn certified_radius(q: &[Complex64], z: Complex64) -> Option<f64> {
    let d = q.len() - 1;
    let lam = z.norm().max(1.0);
    // q'_k = q_k lam^k, normalised to a largest modulus of 1 (logarithms: no overflow)
    let logs: Vec<f64> = q
        .iter()
        .enumerate()
        .map(|(k, c)| c.norm().ln() + k as f64 * lam.ln())
        .collect();
    let top = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return None;
    }
    let qs: Vec<Complex64> = q
        .iter()
        .zip(&logs)
        .map(|(c, l)| {
            if c.norm() == 0.0 {
                Complex64::new(0.0, 0.0)
            } else {
                c / c.norm() * (l - top).exp()
            }
        })
        .collect();
    let w = z / lam;
    // Taylor coefficients at w by repeated synthetic division
    let mut a = qs.clone();
    let mut t = Vec::with_capacity(d + 1);
    for _ in 0..=d {
        let mut acc = Complex64::new(0.0, 0.0);
        let mut next = vec![Complex64::new(0.0, 0.0); a.len().saturating_sub(1)];
        for j in (0..a.len()).rev() {
            acc = acc * w + a[j];
            if j > 0 {
                next[j - 1] = acc;
            }
        }
        t.push(acc);
        a = next;
        if a.is_empty() {
            break;
        }
    }
    let t1 = t.get(1)?.norm();
    if t1 == 0.0 {
        return None;
    }
    let round = 2.0 * (d as f64 + 1.0) * f64::EPSILON * qs.iter().map(|c| c.norm()).sum::<f64>();
    let beta = (t[0].norm() + round) / t1;
    let gamma = t
        .iter()
        .enumerate()
        .skip(2)
        .map(|(k, c)| (c.norm() / t1).powf(1.0 / (k as f64 - 1.0)))
        .fold(0.0, f64::max);
    (beta * gamma < 0.1).then_some(2.0 * beta * lam)
}

fn cluster(q: &[Complex64], z: &[Complex64], opts: &RootOptions) -> Vec<Root> {
    let real_poly = q.iter().all(|c| c.im == 0.0);
    let radii = inclusion_radii(q, z);
    let certified: Vec<Option<f64>> = z.iter().map(|&w| certified_radius(q, w)).collect();
    let simple_apart = |a: Complex64, b: Complex64| -> bool {
        let ra = z.iter().position(|w| *w == a).and_then(|i| certified[i]);
        let rb = z.iter().position(|w| *w == b).and_then(|i| certified[i]);
        let scale = a.norm().max(b.norm()).max(1.0);
        matches!((ra, rb), (Some(x), Some(y)) if (a - b).norm() > (x + y).max(RESOLUTION * scale))
    };
    let mean_mod = z.iter().map(|w| w.norm()).sum::<f64>() / z.len().max(1) as f64;
    // clusters: (members)
    let mut groups: Vec<Vec<Complex64>> = z.iter().map(|w| vec![*w]).collect();
    let mean = |g: &[Complex64]| g.iter().sum::<Complex64>() / g.len() as f64;
    let mut rejected: Vec<(Complex64, Complex64)> = Vec::new();
    let merge_tol = opts
        .cluster_residual_tol
        .max(4.0 * q.len() as f64 * f64::EPSILON);
    loop {
        let means: Vec<Complex64> = groups.iter().map(|g| mean(g)).collect();
        let mut best: Option<(f64, usize, usize)> = None;
        for a in 0..groups.len() {
            for b in a + 1..groups.len() {
                let d = (means[a] - means[b]).norm();
                let s = means[a].norm().max(means[b].norm()).max(mean_mod);
                if d > opts.cluster_tol * s {
                    continue;
                }
                if rejected.iter().any(|&(x, y)| {
                    (x == means[a] && y == means[b]) || (x == means[b] && y == means[a])
                }) {
                    continue;
                }
                let r = d / s.max(f64::MIN_POSITIVE);
                if best.is_none_or(|(br, _, _)| r < br) {
                    best = Some((r, a, b));
                }
            }
        }
        let Some((_, a, b)) = best else { break };
        if groups[a].len() == 1 && groups[b].len() == 1 && simple_apart(groups[a][0], groups[b][0])
        {
            // two certified simple roots with disjoint balls: distinct, however close
            rejected.push((means[a], means[b]));
            continue;
        }
        let mut merged = groups[a].clone();
        merged.extend_from_slice(&groups[b]);
        let c = mean(&merged);
        if backward_error(q, c) <= merge_tol {
            groups[a] = merged;
            groups.swap_remove(b);
            rejected.clear();
        } else {
            rejected.push((means[a], means[b]));
        }
    }
    groups
        .into_iter()
        .map(|g| {
            let mu = g.len();
            let disc = if real_poly && mu == 1 {
                z.iter()
                    .position(|w| *w == g[0])
                    .and_then(|i| disc_realness(i, z, &radii))
            } else {
                None
            };
            let mut c = mean(&g);
            let radius = g.iter().map(|w| (w - c).norm()).fold(0.0, f64::max);
            if mu > 1 {
                // Newton on p^(mu-1), which has a simple root at a mu-fold root of p.
                let d = derive(q, mu - 1);
                for _ in 0..3 {
                    let (ratio, be) = newton_ratio(&d, c);
                    let cand = c - ratio;
                    if !(cand.re.is_finite() && cand.im.is_finite()) {
                        break;
                    }
                    if backward_error(&d, cand) < be
                        && (cand - c).norm() <= radius.max(f64::EPSILON * c.norm())
                    {
                        c = cand;
                    } else {
                        break;
                    }
                }
            }
            let (real_tolerance, is_real) = match disc {
                Some(true) => (0.0, true),
                Some(false) => (f64::INFINITY, false),
                None => {
                    let t = opts.real_tol * c.norm().max(1.0) + radius;
                    (t, c.im.abs() <= t)
                }
            };
            if is_real {
                c.im = 0.0;
            }
            Root {
                value: c,
                multiplicity: mu,
                residual: backward_error(q, c),
                real_tolerance,
                is_real,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(r: &[Complex64]) -> Vec<Complex64> {
        let mut c = vec![Complex64::new(1.0, 0.0)];
        for &z in r {
            let mut n = vec![Complex64::new(0.0, 0.0); c.len() + 1];
            for (i, &a) in c.iter().enumerate() {
                n[i + 1] += a;
                n[i] -= a * z;
            }
            c = n;
        }
        c
    }

    #[test]
    fn both_methods_find_simple_roots() {
        let planted: Vec<Complex64> = (0..9)
            .map(|k| {
                Complex64::new(
                    0.3 * k as f64 - 1.1,
                    if k % 3 == 0 { 0.0 } else { 0.2 * k as f64 },
                )
            })
            .collect();
        let q = from_roots(&planted);
        for method in [RootMethod::Aberth, RootMethod::Companion] {
            let opts = RootOptions {
                method,
                ..Default::default()
            };
            let r = complex_roots(&q, &opts).unwrap();
            assert_eq!(r.len(), 9, "{method:?}");
            for p in &planted {
                let best = r
                    .iter()
                    .map(|x| (x.value - p).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(best < 1e-10, "{method:?} {p} {best}");
            }
        }
    }

    #[test]
    fn four_fold_nonzero_root_clusters() {
        let planted = [Complex64::new(2.0, 0.0); 4];
        let mut all = planted.to_vec();
        all.push(Complex64::new(-1.0, 0.0));
        let q = from_roots(&all);
        for method in [RootMethod::Aberth, RootMethod::Companion] {
            let r = complex_roots(
                &q,
                &RootOptions {
                    method,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(r.len(), 2, "{method:?} {r:?}");
            let four = r.iter().find(|x| x.multiplicity == 4).unwrap();
            assert!(
                (four.value - Complex64::new(2.0, 0.0)).norm() < 1e-9,
                "{four:?}"
            );
            assert!(four.is_real);
        }
    }

    #[test]
    fn close_distinct_roots_are_not_merged() {
        let q = from_roots(&[
            Complex64::new(1.0, 0.0),
            Complex64::new(1.0 + 1e-5, 0.0),
            Complex64::new(3.0, 0.0),
        ]);
        let r = complex_roots(&q, &RootOptions::default()).unwrap();
        assert_eq!(r.len(), 3, "{r:?}");
    }

    #[test]
    fn zero_polynomial_and_constants() {
        assert!(complex_roots(&[], &RootOptions::default()).is_err());
        assert!(complex_roots(&[Complex64::new(f64::NAN, 0.0)], &RootOptions::default()).is_err());
        assert!(
            complex_roots(&[Complex64::new(2.0, 0.0)], &RootOptions::default())
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn wide_dynamic_range() {
        let q = from_roots(&[
            Complex64::new(1e-6, 0.0),
            Complex64::new(1.0, 0.0),
            Complex64::new(1e6, 0.0),
        ]);
        let r = complex_roots(
            &q,
            &RootOptions {
                zero_coeff_tol: 0.0,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(r.len(), 3);
        for (x, want) in r.iter().zip([1e-6, 1.0, 1e6]) {
            assert!((x.value.re - want).abs() <= 1e-9 * want, "{x:?}");
        }
    }
}
