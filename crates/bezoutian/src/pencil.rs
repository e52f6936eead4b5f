//! Generalized eigenproblems `A v = λ B v` with every eigenpair checked by its residual.
//!
//! faer 0.24's QZ has two defects that matter here (measured, see docs/bezoutian.md and
//! `examples/faer_qz_probe.rs`): the eigenvalues-only path returns `α = β = 0` for all but
//! four eigenvalues of any pencil larger than 32 rows, and the blocked multishift QZ
//! (used from 75 rows on by default) can take seconds on a 75–100-row pencil and loses
//! about two digits there. This module therefore always asks for eigenvectors and runs
//! faer's unblocked QZ (the `blocking_threshold` of [`faer::linalg::gevd::GevdParams`]
//! set beyond any size), then checks each eigenpair's backward error; if one fails, the
//! pencil is solved again in complex arithmetic, then with faer's default (blocked)
//! parameters, before giving up with [`BezoutianError::PencilResidual`].

use crate::error::{BezoutianError, ResidualCheck};
use crate::lu::Lu;
use faer::diag::{Diag, DiagMut};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::evd::ComputeEigenvectors;
use faer::linalg::gevd::{self, GevdParams};
use faer::{Auto, Mat, MatMut, MatRef, Par, Spec};
use num_complex::Complex64;

/// Tolerances of [`generalized_eigen_checked`] and [`polynomial_eigen_checked`].
///
/// ```
/// use bezoutian::PencilOptions;
/// let o = PencilOptions::default().with_residual_tol(1e-11);
/// assert_eq!(o.residual_tol, 1e-11);
/// assert_eq!(o.infinite_tol, PencilOptions::default().infinite_tol);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct PencilOptions {
    /// Every eigenpair must have backward error
    /// `‖(βA − αB)v‖ / ((|β|‖A‖ + |α|‖B‖)‖v‖) <= residual_tol` (Frobenius norms).
    /// Default `1e-9`: QZ is backward stable, its eigenpairs come out at `O(n ε)`
    /// (`≤ 1e-13` up to 400 rows, measured); four orders of margin, still far below
    /// anything that would change a root read from the vector.
    pub residual_tol: f64,
    /// An eigenvalue `α/β` with `|β| <= infinite_tol |α|` is infinite. Default `1e-12`.
    pub infinite_tol: f64,
}

impl Default for PencilOptions {
    fn default() -> Self {
        PencilOptions {
            residual_tol: 1e-9,
            infinite_tol: 1e-12,
        }
    }
}

impl PencilOptions {
    /// Sets [`PencilOptions::residual_tol`].
    #[must_use]
    pub fn with_residual_tol(mut self, tol: f64) -> Self {
        self.residual_tol = tol;
        self
    }
    /// Sets [`PencilOptions::infinite_tol`].
    #[must_use]
    pub fn with_infinite_tol(mut self, tol: f64) -> Self {
        self.infinite_tol = tol;
        self
    }
}

/// Which faer call produced an accepted decomposition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum QzRoute {
    /// Real QZ, unblocked (real input only).
    RealUnblocked,
    /// Complex QZ, unblocked.
    ComplexUnblocked,
    /// Complex QZ with faer's default (blocked multishift) parameters.
    ComplexDefault,
}

/// One eigenpair `(α, β, v)`: `β A v = α B v`.
#[derive(Clone, Debug, PartialEq)]
pub struct Eigenpair {
    /// `α` (the eigenvalue is `α/β`).
    pub alpha: Complex64,
    /// `β` (zero or tiny for an infinite eigenvalue).
    pub beta: Complex64,
    /// Right eigenvector (unit 2-norm).
    pub vector: Vec<Complex64>,
    /// Backward error `‖(βA − αB)v‖ / ((|β|‖A‖ + |α|‖B‖)‖v‖)`.
    pub residual: f64,
    /// `|β| <= infinite_tol |α|`.
    pub is_infinite: bool,
}

impl Eigenpair {
    /// The eigenvalue `α/β`, `None` when infinite.
    ///
    /// ```
    /// use bezoutian::{generalized_eigen_checked, PencilOptions};
    /// use faer::Mat;
    /// let a = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { (i + 1) as f64 } else { 0.0 });
    /// let b = Mat::<f64>::identity(2, 2);
    /// let e = generalized_eigen_checked(a.as_ref(), b.as_ref(), &PencilOptions::default()).unwrap();
    /// let mut v: Vec<f64> = e.pairs.iter().map(|p| p.value().unwrap().re).collect();
    /// v.sort_by(f64::total_cmp);
    /// assert!((v[0] - 1.0).abs() < 1e-14 && (v[1] - 2.0).abs() < 1e-14);
    /// ```
    pub fn value(&self) -> Option<Complex64> {
        (!self.is_infinite).then(|| self.alpha / self.beta)
    }
}

/// All eigenpairs of a pencil, each checked.
#[derive(Clone, Debug, PartialEq)]
pub struct PencilEigen {
    /// Eigenpairs, in faer's order.
    pub pairs: Vec<Eigenpair>,
    /// Largest backward error over the pairs.
    pub worst_residual: f64,
    /// The faer call that passed.
    pub route: QzRoute,
    /// Pencil size.
    pub size: usize,
}

/// Scalars faer can run QZ on (sealed: `f64`, [`Complex64`]).
pub trait PencilScalar: Copy + sealed::Sealed + 'static {
    /// As a complex number.
    fn c64(self) -> Complex64;
    /// `true` for `f64`.
    const REAL: bool;
}
impl PencilScalar for f64 {
    fn c64(self) -> Complex64 {
        Complex64::new(self, 0.0)
    }
    const REAL: bool = true;
}
impl PencilScalar for Complex64 {
    fn c64(self) -> Complex64 {
        self
    }
    const REAL: bool = false;
}
mod sealed {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for num_complex::Complex64 {}
}

fn params(unblocked: bool) -> GevdParams {
    let mut p: GevdParams = <GevdParams as Auto<f64>>::auto();
    if unblocked {
        p.schur.blocking_threshold = usize::MAX;
    }
    p
}

/// faer's `gevd_scratch` leaves out the workspace of the eigenvector back-substitution
/// (an `n x 2` block per eigenvalue, plus its matrix product) when QZ itself needs none,
/// as with the unblocked path: without this margin a pencil with a complex pair of
/// eigenvalues panics inside faer (measured on a 2x2 pencil).
fn eigvec_scratch<T>(n: usize) -> StackReq {
    StackReq::new_aligned::<T>(4 * n * n + 64, 128)
}

/// Parameters and workspace of one QZ call with right eigenvectors.
fn workspace<T: faer::traits::ComplexField>(n: usize, unblocked: bool) -> (GevdParams, MemBuffer) {
    let p = params(unblocked);
    let req = gevd::gevd_scratch::<T>(
        n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::Yes,
        Par::Seq,
        Spec::new(p),
    )
    .and(eigvec_scratch::<T>(n));
    (p, MemBuffer::new(req))
}

/// Leaves the vector unit in a state where scalar SSE code runs at full speed again.
///
/// Measured on this project's machine (Xeon with AVX-512, faer 0.24.4): after faer's
/// eigensolvers (`Mat::eigen`, QZ) return, ordinary scalar `f64` code of the same process —
/// and of threads spawned after it — runs about 3.3× slower (the homotopy of
/// `forward-kinematics`: 9.8 ms → 32.8 ms per solve) until some other faer kernel runs; a 4×4
/// product restores full speed (`examples/elim_probe3.rs` of `forward-kinematics`, docs/bezoutian.md).
/// The most likely cause is AVX-512 upper register state left dirty, which makes every later
/// legacy-SSE instruction pay a merge penalty; safe Rust cannot issue `vzeroupper` directly
/// (the workspace forbids `unsafe`), so a small faer product, whose kernel ends cleanly, does.
pub(crate) fn settle_vector_unit() {
    let a = Mat::<f64>::from_fn(4, 4, |i, j| (i + j) as f64);
    let b = &a * &a;
    std::hint::black_box(b[(0, 0)]);
}

fn linalg_error(what: &'static str, _: gevd::GevdError) -> BezoutianError {
    BezoutianError::Linalg { what }
}

type Raw = (Vec<Complex64>, Vec<Complex64>, Mat<Complex64>);

/// One faer QZ call, whatever its arithmetic: `qz` calls [`gevd::gevd_real`] or
/// [`gevd::gevd_cplx`] (sequential, right eigenvectors only) with, in this order, copies of `a`
/// and `b` to work on, the denominators β, the right eigenvectors, and the workspace and
/// parameters of [`workspace`]; the eigenvalue numerators are buffers it captures. Returns β and
/// the right eigenvectors; a failure is a [`BezoutianError::Linalg`] about `what`.
fn run_qz<T: faer::traits::ComplexField>(
    a: MatRef<'_, T>,
    b: MatRef<'_, T>,
    unblocked: bool,
    what: &'static str,
    qz: impl FnOnce(
        MatMut<'_, T>,
        MatMut<'_, T>,
        DiagMut<'_, T>,
        MatMut<'_, T>,
        &mut MemStack,
        Spec<GevdParams, T>,
    ) -> Result<(), gevd::GevdError>,
) -> Result<(Diag<T>, Mat<T>), BezoutianError> {
    let n = a.nrows();
    let (mut aa, mut bb) = (a.to_owned(), b.to_owned());
    let mut beta = Diag::<T>::zeros(n);
    let mut u = Mat::<T>::zeros(n, n);
    let (p, mut mem) = workspace::<T>(n, unblocked);
    qz(
        aa.as_mut(),
        bb.as_mut(),
        beta.as_mut(),
        u.as_mut(),
        MemStack::new(&mut mem),
        Spec::new(p),
    )
    .map_err(|e| linalg_error(what, e))?;
    Ok((beta, u))
}

fn qz_real(a: MatRef<'_, f64>, b: MatRef<'_, f64>, unblocked: bool) -> Result<Raw, BezoutianError> {
    let n = a.nrows();
    let mut sre = Diag::<f64>::zeros(n);
    let mut sim = Diag::<f64>::zeros(n);
    let (num_re, num_im) = (sre.as_mut(), sim.as_mut());
    let (beta, u) = run_qz(a, b, unblocked, "real QZ", |a, b, beta, u, mem, p| {
        gevd::gevd_real(a, b, num_re, num_im, beta, None, Some(u), Par::Seq, mem, p)
    })?;
    // complex pairs occupy two columns (re, im) of the real eigenvector matrix
    let (sre, sim, beta) = (
        sre.column_vector(),
        sim.column_vector(),
        beta.column_vector(),
    );
    let mut alpha = Vec::with_capacity(n);
    let mut bet = Vec::with_capacity(n);
    let mut v = Mat::<Complex64>::zeros(n, n);
    let mut k = 0;
    while k < n {
        if sim[k] != 0.0 && k + 1 < n {
            for i in 0..n {
                let (re, im) = (u[(i, k)], u[(i, k + 1)]);
                v[(i, k)] = Complex64::new(re, im);
                v[(i, k + 1)] = Complex64::new(re, -im);
            }
            // the pair is (α, β), (conj α, β): faer's (alphar, alphai) of the second
            // column are not the conjugate of the first (measured), the first's are right
            alpha.push(Complex64::new(sre[k], sim[k]));
            alpha.push(Complex64::new(sre[k], -sim[k]));
            bet.push(Complex64::new(beta[k], 0.0));
            bet.push(Complex64::new(beta[k], 0.0));
            k += 2;
        } else {
            for i in 0..n {
                v[(i, k)] = Complex64::new(u[(i, k)], 0.0);
            }
            alpha.push(Complex64::new(sre[k], sim[k]));
            bet.push(Complex64::new(beta[k], 0.0));
            k += 1;
        }
    }
    Ok((alpha, bet, v))
}

fn qz_cplx(
    a: MatRef<'_, Complex64>,
    b: MatRef<'_, Complex64>,
    unblocked: bool,
) -> Result<Raw, BezoutianError> {
    let mut s = Diag::<Complex64>::zeros(a.nrows());
    let num = s.as_mut();
    let (beta, u) = run_qz(a, b, unblocked, "complex QZ", |a, b, beta, u, mem, p| {
        gevd::gevd_cplx(a, b, num, beta, None, Some(u), Par::Seq, mem, p)
    })?;
    Ok((
        s.column_vector().iter().copied().collect(),
        beta.column_vector().iter().copied().collect(),
        u,
    ))
}

fn frob(m: MatRef<'_, Complex64>) -> f64 {
    let mut s = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            s += m[(i, j)].norm_sqr();
        }
    }
    s.sqrt()
}

/// A pencil `(A, B)` with its Frobenius norms, which scale every backward error.
#[derive(Clone, Copy)]
struct Normed<'a> {
    a: MatRef<'a, Complex64>,
    b: MatRef<'a, Complex64>,
    na: f64,
    nb: f64,
}

impl<'a> Normed<'a> {
    fn new(a: MatRef<'a, Complex64>, b: MatRef<'a, Complex64>) -> Self {
        Normed {
            a,
            b,
            na: frob(a),
            nb: frob(b),
        }
    }
}

/// Backward error of `(α, β, v)` (`v` of unit norm).
fn pair_residual(p: Normed<'_>, al: Complex64, be: Complex64, v: &[Complex64]) -> f64 {
    let Normed { a, b, na, nb } = p;
    let n = a.nrows();
    let mut num = 0.0;
    for i in 0..n {
        let mut s = Complex64::new(0.0, 0.0);
        for j in 0..n {
            s += (be * a[(i, j)] - al * b[(i, j)]) * v[j];
        }
        num += s.norm_sqr();
    }
    let den = be.norm() * na + al.norm() * nb;
    if den > 0.0 {
        num.sqrt() / den
    } else if num == 0.0 {
        // a zero pencil side met by a zero eigenvalue coordinate (e.g. `B = 0`, `β = 0`: every
        // eigenvalue infinite): the equation `(βA − αB)v = 0` holds exactly
        0.0
    } else {
        f64::INFINITY
    }
}

/// A kernel vector of `M = βA − αB`, for when faer's back-substitution breaks down (an
/// exactly defective or infinite eigenvalue gives it a zero pivot: NaN or infinite
/// vectors). Two steps of inverse iteration on a partially pivoted LU whose tiny pivots
/// are lifted to `ε ‖M‖` (the standard trick: the solution is then dominated by the
/// kernel direction); the right singular vector of the smallest singular value if that
/// does not converge.
fn kernel_vector(pencil: Normed<'_>, al: Complex64, be: Complex64) -> Option<Vec<Complex64>> {
    let Normed { a, b, na, nb } = pencil;
    let n = a.nrows();
    let m = Mat::<Complex64>::from_fn(n, n, |i, j| be * a[(i, j)] - al * b[(i, j)]);
    let mut x: Vec<Complex64> = (0..n)
        .map(|i| Complex64::new(1.0 + 0.37 * i as f64, 0.21 * (i % 5) as f64))
        .collect();
    let mn = frob(m.as_ref());
    if mn == 0.0 {
        // βA − αB vanishes (e.g. B = 0 and β = 0): every vector is a kernel vector
        return Some(x);
    }
    let _ = (na, nb);
    let lu = Lu::new(
        (0..n * n).map(|t| m[(t / n, t % n)]).collect(),
        n,
        f64::EPSILON * mn,
    );
    for _ in 0..2 {
        let Some(y) = lu.solve(&x) else { break };
        x = y;
        let xn = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if !(xn > 0.0 && xn.is_finite()) {
            break;
        }
        x.iter_mut().for_each(|z| *z /= xn);
    }
    let ok = x.iter().all(|z| z.re.is_finite() && z.im.is_finite())
        && pair_residual(pencil, al, be, &x) <= 1e-13;
    if ok {
        return Some(x);
    }
    let svd = m.svd().ok()?;
    let v = svd.V();
    let s = svd.S().column_vector();
    let k = (0..n).min_by(|&x, &y| s[x].re.total_cmp(&s[y].re))?;
    Some((0..n).map(|i| v[(i, k)]).collect())
}

/// Checks every pair of a raw decomposition (repairing broken vectors by SVD);
/// `Err(worst)` if one fails.
fn check(
    a: MatRef<'_, Complex64>,
    b: MatRef<'_, Complex64>,
    raw: Raw,
    opts: &PencilOptions,
) -> Result<(Vec<Eigenpair>, f64), f64> {
    let n = a.nrows();
    let pencil = Normed::new(a, b);
    let (alpha, beta, v) = raw;
    let mut pairs = Vec::with_capacity(n);
    let mut worst = 0.0f64;
    let finite = |z: &Complex64| z.re.is_finite() && z.im.is_finite();
    for k in 0..n {
        let (al, be) = (alpha[k], beta[k]);
        if !(finite(&al) && finite(&be)) || (al.norm() == 0.0 && be.norm() == 0.0) {
            return Err(f64::INFINITY);
        }
        let unit = |mut w: Vec<Complex64>| -> Option<Vec<Complex64>> {
            let wn = w.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            (wn > 0.0 && wn.is_finite()).then(|| {
                for z in w.iter_mut() {
                    *z /= wn;
                }
                w
            })
        };
        let mut vec = unit((0..n).map(|i| v[(i, k)]).collect());
        let mut residual = vec
            .as_ref()
            .map_or(f64::INFINITY, |w| pair_residual(pencil, al, be, w));
        if residual > opts.residual_tol {
            if let Some(w) = kernel_vector(pencil, al, be).and_then(unit) {
                let r = pair_residual(pencil, al, be, &w);
                if r < residual {
                    residual = r;
                    vec = Some(w);
                }
            }
        }
        let Some(vec) = vec else {
            return Err(f64::INFINITY);
        };
        worst = worst.max(residual);
        pairs.push(Eigenpair {
            alpha: al,
            beta: be,
            vector: vec,
            residual,
            is_infinite: be.norm() <= opts.infinite_tol * al.norm(),
        });
    }
    if worst <= opts.residual_tol {
        Ok((pairs, worst))
    } else {
        Err(worst)
    }
}

/// Every eigenpair of the square pencil `(A, B)` (`β A v = α B v`), each checked by its
/// backward error (see the module docs for the faer routes tried).
///
/// ```
/// use bezoutian::{generalized_eigen_checked, PencilOptions};
/// use faer::Mat;
/// // A = [[0, 1], [-2, 0]], B = I: eigenvalues ±i√2
/// let a = Mat::<f64>::from_fn(2, 2, |i, j| [[0.0, 1.0], [-2.0, 0.0]][i][j]);
/// let b = Mat::<f64>::identity(2, 2);
/// let e = generalized_eigen_checked(a.as_ref(), b.as_ref(), &PencilOptions::default()).unwrap();
/// assert!(e.worst_residual < 1e-15);
/// for p in &e.pairs {
///     assert!((p.value().unwrap().im.abs() - 2f64.sqrt()).abs() < 1e-14);
/// }
/// ```
///
/// # Errors
/// [`BezoutianError::DimensionMismatch`] for non-square or differently sized inputs,
/// [`BezoutianError::NonFinite`] for NaN/infinite entries,
/// [`BezoutianError::PencilResidual`] when no route passes the residual check,
/// [`BezoutianError::Linalg`] if faer fails to converge on every route.
pub fn generalized_eigen_checked<T: PencilScalar>(
    a: MatRef<'_, T>,
    b: MatRef<'_, T>,
    opts: &PencilOptions,
) -> Result<PencilEigen, BezoutianError> {
    let out = generalized_eigen_unsettled(a, b, opts);
    settle_vector_unit();
    out
}

fn generalized_eigen_unsettled<T: PencilScalar>(
    a: MatRef<'_, T>,
    b: MatRef<'_, T>,
    opts: &PencilOptions,
) -> Result<PencilEigen, BezoutianError> {
    let n = a.nrows();
    for (what, m) in [("pencil matrix A", a), ("pencil matrix B", b)] {
        if m.nrows() != n || m.ncols() != n {
            return Err(BezoutianError::DimensionMismatch {
                what,
                expected: n,
                found: if m.nrows() != n { m.nrows() } else { m.ncols() },
            });
        }
    }
    let ac = Mat::<Complex64>::from_fn(n, n, |i, j| a[(i, j)].c64());
    let bc = Mat::<Complex64>::from_fn(n, n, |i, j| b[(i, j)].c64());
    if (0..n).any(|j| {
        (0..n).any(|i| {
            let (x, y) = (ac[(i, j)], bc[(i, j)]);
            !(x.re.is_finite() && x.im.is_finite() && y.re.is_finite() && y.im.is_finite())
        })
    }) {
        return Err(BezoutianError::NonFinite {
            what: "pencil entries",
        });
    }
    let mut tried = 0;
    let mut best = f64::INFINITY;
    let mut last_linalg = None;
    let routes: &[QzRoute] = if T::REAL {
        &[
            QzRoute::RealUnblocked,
            QzRoute::ComplexUnblocked,
            QzRoute::ComplexDefault,
        ]
    } else {
        &[QzRoute::ComplexUnblocked, QzRoute::ComplexDefault]
    };
    for &route in routes {
        let raw = match route {
            QzRoute::RealUnblocked => {
                let ar = Mat::<f64>::from_fn(n, n, |i, j| ac[(i, j)].re);
                let br = Mat::<f64>::from_fn(n, n, |i, j| bc[(i, j)].re);
                qz_real(ar.as_ref(), br.as_ref(), true)
            }
            QzRoute::ComplexUnblocked => qz_cplx(ac.as_ref(), bc.as_ref(), true),
            QzRoute::ComplexDefault => qz_cplx(ac.as_ref(), bc.as_ref(), false),
        };
        tried += 1;
        let raw = match raw {
            Ok(r) => r,
            Err(e) => {
                last_linalg = Some(e);
                continue;
            }
        };
        let chk = check(ac.as_ref(), bc.as_ref(), raw, opts);
        match chk {
            Ok((pairs, worst)) => {
                return Ok(PencilEigen {
                    pairs,
                    worst_residual: worst,
                    route,
                    size: n,
                });
            }
            Err(worst) => best = best.min(worst),
        }
    }
    if best.is_infinite() {
        if let Some(e) = last_linalg {
            return Err(e);
        }
    }
    Err(BezoutianError::PencilResidual {
        size: n,
        residual: best,
        tolerance: opts.residual_tol,
        check: ResidualCheck::Eigenpairs { routes: tried },
    })
}

/// One finite eigenpair of a matrix polynomial: `M(λ) w = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct PolyEigenpair {
    /// The eigenvalue `λ`.
    pub value: Complex64,
    /// The kernel vector `w` of `M(λ)` (unit 2-norm), read from the block of the
    /// linearization's eigenvector that is best scaled for `|λ|`.
    pub vector: Vec<Complex64>,
    /// `‖M(λ) w‖ / (sum_k |λ|^k ‖M_k‖ ‖w‖)`.
    pub residual: f64,
}

/// Finite eigenpairs of the matrix polynomial `M(λ) = sum_k M_k λ^k`.
#[derive(Clone, Debug, PartialEq)]
pub struct PolyEigen {
    /// Finite eigenpairs.
    pub pairs: Vec<PolyEigenpair>,
    /// Number of infinite eigenvalues of the linearization (dropped).
    pub infinite: usize,
    /// The checked decomposition of the linearization.
    pub linearization: PencilEigen,
}

/// Finite eigenvalues and kernel vectors of the square matrix polynomial
/// `M(λ) = sum_{k=0}^{d} M_k λ^k` (`coeffs[k] = M_k`, all `r x r`), through the block
/// companion pencil `A - λB`, `A = [[0, I, ..], .., [-M_0, .., -M_{d-1}]]`,
/// `B = diag(I, .., I, M_d)` of size `r d`, solved by [`generalized_eigen_checked`].
/// Each returned pair is checked again on `M` itself: pairs whose polynomial residual
/// exceeds `opts.residual_tol` are refused as an error, never dropped.
///
/// ```
/// use bezoutian::{polynomial_eigen_checked, PencilOptions};
/// use faer::Mat;
/// // M(λ) = diag(λ^2 - 1, λ^2 - 4)
/// let m0 = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { [-1.0, -4.0][i] } else { 0.0 });
/// let m1 = Mat::<f64>::zeros(2, 2);
/// let m2 = Mat::<f64>::identity(2, 2);
/// let e = polynomial_eigen_checked(&[m0, m1, m2], &PencilOptions::default()).unwrap();
/// let mut v: Vec<f64> = e.pairs.iter().map(|p| p.value.re).collect();
/// v.sort_by(f64::total_cmp);
/// for (a, b) in v.iter().zip([-2.0, -1.0, 1.0, 2.0]) {
///     assert!((a - b).abs() < 1e-13);
/// }
/// assert!(e.pairs.iter().all(|p| p.residual < 1e-14));
/// ```
///
/// # Errors
/// [`BezoutianError::ZeroPolynomial`] for fewer than two coefficients,
/// [`BezoutianError::DimensionMismatch`] for coefficients of different sizes, and the
/// errors of [`generalized_eigen_checked`].
pub fn polynomial_eigen_checked<T: PencilScalar>(
    coeffs: &[Mat<T>],
    opts: &PencilOptions,
) -> Result<PolyEigen, BezoutianError> {
    let poly = MatrixPolynomial::new(coeffs)?;
    let (a, b) = poly.companion();
    let lin = if T::REAL {
        let ar = Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)].re);
        let br = Mat::<f64>::from_fn(b.nrows(), b.ncols(), |i, j| b[(i, j)].re);
        generalized_eigen_checked(ar.as_ref(), br.as_ref(), opts)?
    } else {
        generalized_eigen_checked(a.as_ref(), b.as_ref(), opts)?
    };
    let mut pairs = Vec::new();
    let mut infinite = 0;
    for p in &lin.pairs {
        let Some(lam) = p.value() else {
            infinite += 1;
            continue;
        };
        pairs.push(poly.checked_pair(lam, &p.vector, opts)?);
    }
    Ok(PolyEigen {
        pairs,
        infinite,
        linearization: lin,
    })
}

/// `M(λ) = sum_k M_k λ^k` in complex arithmetic, with the norms of its coefficients.
struct MatrixPolynomial {
    /// Coefficients `M_0..M_d` (each `r x r`).
    m: Vec<Mat<Complex64>>,
    /// Frobenius norms of the `M_k`.
    norms: Vec<f64>,
    r: usize,
}

impl MatrixPolynomial {
    fn new<T: PencilScalar>(coeffs: &[Mat<T>]) -> Result<Self, BezoutianError> {
        if coeffs.len() < 2 {
            return Err(BezoutianError::ZeroPolynomial {
                what: "matrix polynomial of degree >= 1",
            });
        }
        let r = coeffs[0].nrows();
        if let Some(m) = coeffs.iter().find(|m| m.nrows() != r || m.ncols() != r) {
            return Err(BezoutianError::DimensionMismatch {
                what: "matrix polynomial coefficient size",
                expected: r,
                found: m.nrows().max(m.ncols()),
            });
        }
        let m: Vec<Mat<Complex64>> = coeffs
            .iter()
            .map(|c| Mat::<Complex64>::from_fn(r, r, |i, j| c[(i, j)].c64()))
            .collect();
        let norms = m.iter().map(|c| frob(c.as_ref())).collect();
        Ok(MatrixPolynomial { m, norms, r })
    }

    /// The block companion pencil `(A, B)` of size `r d`, scaled by the largest coefficient
    /// norm: `A = [[0, I, ..], .., [-M_0, .., -M_{d-1}]]`, `B = diag(I, .., I, M_d)`.
    fn companion(&self) -> (Mat<Complex64>, Mat<Complex64>) {
        let (r, d) = (self.r, self.m.len() - 1);
        let size = r * d;
        let scale = self
            .norms
            .iter()
            .copied()
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let mut a = Mat::<Complex64>::zeros(size, size);
        let mut b = Mat::<Complex64>::zeros(size, size);
        for blk in 0..d - 1 {
            for i in 0..r {
                a[(blk * r + i, (blk + 1) * r + i)] = Complex64::new(1.0, 0.0);
                b[(blk * r + i, blk * r + i)] = Complex64::new(1.0, 0.0);
            }
        }
        for i in 0..r {
            for j in 0..r {
                for (blk, m) in self.m.iter().take(d).enumerate() {
                    a[((d - 1) * r + i, blk * r + j)] = -m[(i, j)] / scale;
                }
                b[((d - 1) * r + i, (d - 1) * r + j)] = self.m[d][(i, j)] / scale;
            }
        }
        (a, b)
    }

    /// The kernel vector of `M(λ)` read from the linearization's eigenvector
    /// `v = [w; λw; ..; λ^{d-1} w]` (first block for `|λ| <= 1`, the last otherwise), checked
    /// on `M` itself: `‖M(λ) w‖ / (sum_k |λ|^k ‖M_k‖ ‖w‖) <= residual_tol` or an error.
    fn checked_pair(
        &self,
        lam: Complex64,
        v: &[Complex64],
        opts: &PencilOptions,
    ) -> Result<PolyEigenpair, BezoutianError> {
        let (r, d) = (self.r, self.m.len() - 1);
        let size = r * d;
        let blk = if lam.norm() <= 1.0 { 0 } else { d - 1 };
        let mut w: Vec<Complex64> = v[blk * r..(blk + 1) * r].to_vec();
        let wn = w.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if wn == 0.0 {
            return Err(BezoutianError::PencilResidual {
                size,
                residual: f64::INFINITY,
                tolerance: opts.residual_tol,
                check: ResidualCheck::ZeroBlock,
            });
        }
        for z in w.iter_mut() {
            *z /= wn;
        }
        let mut mw = vec![Complex64::new(0.0, 0.0); r];
        let mut pow = Complex64::new(1.0, 0.0);
        let mut den = 0.0;
        for (k, m) in self.m.iter().enumerate() {
            for i in 0..r {
                let s: Complex64 = (0..r).map(|j| m[(i, j)] * w[j]).sum();
                mw[i] += pow * s;
            }
            den += pow.norm() * self.norms[k];
            pow *= lam;
        }
        let residual =
            mw.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt() / den.max(f64::MIN_POSITIVE);
        if residual > opts.residual_tol {
            return Err(BezoutianError::PencilResidual {
                size,
                residual,
                tolerance: opts.residual_tol,
                check: ResidualCheck::MatrixPolynomial { eigenvalue: lam },
            });
        }
        Ok(PolyEigenpair {
            value: lam,
            vector: w,
            residual,
        })
    }
}
