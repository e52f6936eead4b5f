//! Square polynomial systems by hidden-variable Dixon resultants and linearization.

use crate::dixon::numeric_dixon_minor;
use crate::error::BezoutianError;
use crate::multi::MultiPoly;
use crate::roots::{RootOptions, complex_roots};
use faer::Mat;
use num_complex::Complex64;

/// Options of [`solve_system`].
#[derive(Clone, Debug, PartialEq)]
pub struct SolveOptions {
    /// Options of the univariate root finder used at the last level.
    pub roots: RootOptions,
    /// Numerical rank tolerance of the Dixon matrix (relative to its largest pivot).
    /// Default `1e-10`.
    pub rank_tol: f64,
    /// Generalized eigenvalues `α/β` with `|β| <= infinite_tol |α|` are infinite and dropped.
    /// Default `1e-12`.
    pub infinite_tol: f64,
    /// A candidate point of a sub-system is kept when every equation's relative residual
    /// `|f(p)| / sum |c| |p|^e` is at most this. Default `1e-6` (candidates from spurious
    /// eigenvalues have residuals of order 1e-2..1; a double root perturbed by
    /// `sqrt(eps)` still passes).
    pub accept_tol: f64,
    /// Final points whose relative residual after polishing exceeds this are dropped.
    /// Default `1e-8`.
    pub final_tol: f64,
    /// Points closer than `merge_tol * max(1, |p|)` are one root (their count is its
    /// multiplicity). Default `1e-5` (a triple root perturbed by rounding spreads ~6e-6).
    pub merge_tol: f64,
    /// A root is real when every `|Im x_i| <= real_tol * max(1, |x|)` + cluster radius.
    /// Default `1e-8`.
    pub real_tol: f64,
    /// Newton iterations on the original system (steps accepted only if they reduce the
    /// residual). Default 8.
    pub newton_iterations: usize,
    /// Seed of the deterministic random linear change of variables.
    pub seed: u64,
    /// Number of random changes of variables tried when the Kapur–Saxena–Yang condition
    /// fails. Default 3.
    pub attempts: usize,
    /// `true` (default): hide a random linear form (random orthogonal change of
    /// variables), which makes projections generic. `false`: hide the last variable as given.
    pub random_linear_form: bool,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            roots: RootOptions::default(),
            rank_tol: 1e-10,
            infinite_tol: 1e-12,
            accept_tol: 1e-6,
            final_tol: 1e-8,
            merge_tol: 1e-5,
            real_tol: 1e-8,
            newton_iterations: 8,
            seed: 0x5eed_b0e2,
            attempts: 3,
            random_linear_form: true,
        }
    }
}

/// One isolated solution of a square system.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemRoot {
    /// Coordinates (cluster mean for a multiple root); imaginary parts set to 0 when real.
    pub coords: Vec<Complex64>,
    /// Largest relative residual `|f_i(p)| / sum |c| |p|^e` over the equations.
    pub residual: f64,
    /// Multiplicity (intersection multiplicity, from the multiplicity of the hidden root).
    pub multiplicity: usize,
    /// Tolerance used for the realness decision.
    pub real_tolerance: f64,
    /// All coordinates real within `real_tolerance`.
    pub is_real: bool,
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        // splitmix64
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn c(&mut self) -> Complex64 {
        Complex64::new(self.next(), self.next())
    }
}

fn rel_residual(p: &MultiPoly<Complex64>, x: &[Complex64]) -> f64 {
    let v = p.eval_c64(x).map(|v| v.norm()).unwrap_or(f64::INFINITY);
    let s = p.abs_eval_c64(x).unwrap_or(0.0);
    if s > 0.0 { v / s } else { v }
}

fn max_residual(ps: &[MultiPoly<Complex64>], x: &[Complex64]) -> f64 {
    ps.iter().map(|p| rel_residual(p, x)).fold(0.0, f64::max)
}

fn dist(a: &[Complex64], b: &[Complex64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm_sqr())
        .sum::<f64>()
        .sqrt()
}
fn norm(a: &[Complex64]) -> f64 {
    a.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt()
}

/// Every isolated complex solution of `n` polynomials in `n` variables.
///
/// Method: a random orthogonal change of variables `x = Q u` (unless
/// [`SolveOptions::random_linear_form`] is off), hide `u_n`, build the Dixon matrix of the
/// system in `u_1..u_{n-1}` with entries polynomial in `u_n`, keep a maximal-rank minor
/// `M(u_n) = sum_k M_k u_n^k` (Kapur–Saxena–Yang), linearize it to the companion pencil
/// `A - λ B` and solve it with faer's QZ (`generalized_eigen`), drop infinite eigenvalues;
/// for each finite eigenvalue substitute it and solve the remaining overdetermined system
/// recursively (random square combinations, filtered on all equations); map back, polish
/// with Newton on the original system, merge coincident points into multiple roots.
///
/// ```
/// use bezoutian::{solve_system, MultiPoly, SolveOptions};
/// // x^2 + y^2 - 5 = 0, x y - 2 = 0 : (±1, ±2), (±2, ±1)
/// let f = MultiPoly::from_terms(2, vec![(vec![2, 0], 1.0), (vec![0, 2], 1.0), (vec![0, 0], -5.0)]).unwrap();
/// let g = MultiPoly::from_terms(2, vec![(vec![1, 1], 1.0), (vec![0, 0], -2.0)]).unwrap();
/// let roots = solve_system(&[f, g], &SolveOptions::default()).unwrap();
/// assert_eq!(roots.len(), 4);
/// assert!(roots.iter().all(|r| r.is_real && r.multiplicity == 1 && r.residual < 1e-14));
/// ```
///
/// # Errors
/// [`BezoutianError::IdenticallyVanishingResultant`] when the system has no finite set of
/// isolated solutions (e.g. `x y = 0, x (y - 1) = 0`), [`BezoutianError::KsyConditionFailed`]
/// if every attempted change of variables gives a degenerate Dixon matrix,
/// [`BezoutianError::DimensionMismatch`] / [`BezoutianError::ZeroPolynomial`] /
/// [`BezoutianError::NonFinite`] for malformed input, [`BezoutianError::Linalg`] if faer fails.
pub fn solve_system(
    polys: &[MultiPoly<f64>],
    opts: &SolveOptions,
) -> Result<Vec<SystemRoot>, BezoutianError> {
    let n = polys.first().map_or(0, |p| p.nvars());
    if polys.is_empty() {
        return Err(BezoutianError::ZeroPolynomial {
            what: "polynomial system",
        });
    }
    if polys.len() != n {
        return Err(BezoutianError::DimensionMismatch {
            what: "number of polynomials of a square system (= number of variables)",
            expected: n,
            found: polys.len(),
        });
    }
    if let Some(p) = polys.iter().find(|p| p.nvars() != n) {
        return Err(BezoutianError::DimensionMismatch {
            what: "variable count of the polynomials",
            expected: n,
            found: p.nvars(),
        });
    }
    if polys.iter().any(|p| p.is_zero()) {
        return Err(BezoutianError::ZeroPolynomial {
            what: "an equation of the system",
        });
    }
    if polys.iter().any(|p| p.terms().any(|(_, c)| !c.is_finite())) {
        return Err(BezoutianError::NonFinite {
            what: "system coefficients",
        });
    }
    let orig: Vec<MultiPoly<Complex64>> = polys
        .iter()
        .map(|p| {
            let s = p.max_coeff();
            p.map(|c| Complex64::new(c / s, 0.0))
        })
        .collect();
    let mut rng = Rng(opts.seed);
    let mut last_err = None;
    for _ in 0..opts.attempts.max(1) {
        let q = if opts.random_linear_form {
            random_orthogonal(n, &mut rng)
        } else {
            identity(n)
        };
        let subs: Vec<MultiPoly<Complex64>> = (0..n)
            .map(|i| {
                let terms = (0..n)
                    .map(|j| {
                        let mut e = vec![0; n];
                        e[j] = 1;
                        (e, Complex64::new(q[i][j], 0.0))
                    })
                    .collect();
                MultiPoly::from_terms(n, terms)
            })
            .collect::<Result<_, _>>()?;
        let g: Vec<MultiPoly<Complex64>> = orig
            .iter()
            .map(|p| p.compose(&subs))
            .collect::<Result<_, _>>()?;
        match solve_square(&g, opts, &mut rng, 0) {
            Ok(pts) => {
                let mapped: Vec<(Vec<Complex64>, usize)> = pts
                    .into_iter()
                    .map(|(u, m)| {
                        (
                            (0..n)
                                .map(|i| (0..n).map(|j| u[j] * q[i][j]).sum())
                                .collect(),
                            m,
                        )
                    })
                    .collect();
                return Ok(finish(&orig, mapped, opts));
            }
            Err(e @ BezoutianError::KsyConditionFailed { .. }) => last_err = Some(e),
            Err(e) => return Err(e),
        }
        if !opts.random_linear_form {
            break;
        }
    }
    Err(last_err.unwrap_or(BezoutianError::ZeroPolynomial {
        what: "polynomial system",
    }))
}

fn identity(n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect()
}

fn random_orthogonal(n: usize, rng: &mut Rng) -> Vec<Vec<f64>> {
    // Gram–Schmidt of a random matrix (columns), re-drawn on degeneracy.
    let mut cols: Vec<Vec<f64>> = Vec::new();
    while cols.len() < n {
        let mut v: Vec<f64> = (0..n).map(|_| rng.next()).collect();
        for c in &cols {
            let d: f64 = v.iter().zip(c).map(|(a, b)| a * b).sum();
            for (vi, ci) in v.iter_mut().zip(c) {
                *vi -= d * ci;
            }
        }
        let nv = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if nv > 1e-3 {
            cols.push(v.into_iter().map(|x| x / nv).collect());
        }
    }
    (0..n)
        .map(|i| (0..n).map(|j| cols[j][i]).collect())
        .collect()
}

/// Solves `k` polynomials in `k` variables; points with multiplicities.
fn solve_square(
    g: &[MultiPoly<Complex64>],
    opts: &SolveOptions,
    rng: &mut Rng,
    depth: usize,
) -> Result<Vec<(Vec<Complex64>, usize)>, BezoutianError> {
    let k = g.len();
    if k == 1 {
        let p = g[0].to_univariate(0)?;
        if p.degree().unwrap_or(0) == 0 {
            return Ok(Vec::new());
        }
        let r = complex_roots(p.coeffs(), &opts.roots)?;
        return Ok(r
            .into_iter()
            .map(|r| (vec![r.value], r.multiplicity))
            .collect());
    }
    let hidden = k - 1;
    let elim: Vec<usize> = (0..hidden).collect();
    let (m, h) = numeric_dixon_minor(g, &elim, opts.rank_tol)?;
    let eig = if h == Some(hidden) {
        hidden_eigenvalues(&m.coefficient_matrices(), m.size(), opts)?
    } else {
        Vec::new()
    };
    // cluster eigenvalues
    let mut clusters: Vec<Vec<Complex64>> = Vec::new();
    for z in eig {
        match clusters
            .iter_mut()
            .find(|c| (c[0] - z).norm() <= opts.merge_tol * z.norm().max(1.0))
        {
            Some(c) => c.push(z),
            None => clusters.push(vec![z]),
        }
    }
    let mut out = Vec::new();
    for c in clusters {
        // (sum of the points found, number of them): the cluster mean is far more accurate
        // than its members for a multiple root.
        let mut found: Vec<(Vec<Complex64>, usize)> = Vec::new();
        for &z in &c {
            let sub: Vec<MultiPoly<Complex64>> = g
                .iter()
                .map(|p| {
                    p.substitute_value(hidden, &z)
                        .and_then(|q| q.drop_var(hidden))
                })
                .collect::<Result<_, _>>()?;
            // Below the top level a degenerate sub-system belongs to a spurious eigenvalue
            // (an extraneous factor of the Dixon minor or a random combination sharing a
            // component): it yields no isolated point. At the top level it is reported.
            let pts = match solve_over(&sub, opts, rng, depth + 1) {
                Ok(p) => p,
                Err(
                    BezoutianError::IdenticallyVanishingResultant { .. }
                    | BezoutianError::KsyConditionFailed { .. },
                ) if depth > 0 => Vec::new(),
                Err(e) => return Err(e),
            };
            for mut pt in pts {
                pt.push(z);
                let hit = found.iter_mut().find(|(q, cnt)| {
                    let mean: Vec<Complex64> = q.iter().map(|v| v / *cnt as f64).collect();
                    dist(&mean, &pt) <= opts.merge_tol * norm(&pt).max(1.0)
                });
                match hit {
                    Some(f) => {
                        for (a, b) in f.0.iter_mut().zip(&pt) {
                            *a += b;
                        }
                        f.1 += 1;
                    }
                    None => found.push((pt, 1)),
                }
            }
        }
        if found.is_empty() {
            continue;
        }
        let per = (c.len() / found.len()).max(1);
        out.extend(
            found
                .into_iter()
                .map(|(p, cnt)| (p.iter().map(|v| v / cnt as f64).collect(), per)),
        );
    }
    Ok(out)
}

/// Distinct common solutions of `m >= k` polynomials in `k` variables.
fn solve_over(
    h: &[MultiPoly<Complex64>],
    opts: &SolveOptions,
    rng: &mut Rng,
    depth: usize,
) -> Result<Vec<Vec<Complex64>>, BezoutianError> {
    let k = h.first().map_or(0, |p| p.nvars());
    if h.iter().all(|p| p.max_coeff() <= 1e-10) {
        return Err(BezoutianError::IdenticallyVanishingResultant {
            detail:
                "at a root of the hidden variable every equation vanishes identically in the others"
                    .into(),
        });
    }
    if k == 0 {
        let ok = h
            .iter()
            .all(|p| p.eval_c64(&[]).map(|v| v.norm()).unwrap_or(f64::INFINITY) <= opts.accept_tol);
        return Ok(if ok { vec![Vec::new()] } else { Vec::new() });
    }
    let square: Vec<MultiPoly<Complex64>> = if h.len() == k {
        h.to_vec()
    } else {
        (0..k)
            .map(|_| {
                h.iter()
                    .fold(MultiPoly::zero(k), |acc, p| &acc + &p.scale(&rng.c()))
            })
            .collect()
    };
    let pts = solve_square(&square, opts, rng, depth)?;
    let mut out: Vec<Vec<Complex64>> = Vec::new();
    for (p, _) in pts {
        if max_residual(h, &p) <= opts.accept_tol
            && !out
                .iter()
                .any(|q| dist(q, &p) <= opts.merge_tol * norm(&p).max(1.0))
        {
            out.push(p);
        }
    }
    Ok(out)
}

/// Finite eigenvalues of the matrix polynomial `sum_k M_k x^k` (row-major `r x r`
/// coefficient matrices) via the block companion pencil and faer's QZ.
fn hidden_eigenvalues(
    mk: &[Vec<Complex64>],
    r: usize,
    opts: &SolveOptions,
) -> Result<Vec<Complex64>, BezoutianError> {
    if mk.len() < 2 {
        return Ok(Vec::new());
    }
    let d = mk.len() - 1;
    let scale = mk
        .iter()
        .flatten()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let size = r * d;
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
            for (blk, m) in mk.iter().take(d).enumerate() {
                a[((d - 1) * r + i, blk * r + j)] = -m[i * r + j] / scale;
            }
            b[((d - 1) * r + i, (d - 1) * r + j)] = mk[d][i * r + j] / scale;
        }
    }
    let ge = a
        .generalized_eigen(&b)
        .map_err(|e| BezoutianError::Linalg {
            what: "generalized eigenproblem (QZ)",
            detail: format!("{e:?}"),
        })?;
    let sa = ge.S_a().column_vector();
    let sb = ge.S_b().column_vector();
    let mut out = Vec::new();
    for i in 0..size {
        let (al, be) = (sa[i], sb[i]);
        if be.norm() > opts.infinite_tol * al.norm() && be.norm() > 0.0 {
            let z = al / be;
            if z.re.is_finite() && z.im.is_finite() {
                out.push(z);
            }
        }
    }
    Ok(out)
}

fn newton(
    f: &[MultiPoly<Complex64>],
    jac: &[Vec<MultiPoly<Complex64>>],
    x: &mut Vec<Complex64>,
    iters: usize,
) {
    let n = x.len();
    let mut res = max_residual(f, x);
    for _ in 0..iters {
        if res <= f64::EPSILON {
            break;
        }
        let fx: Vec<Complex64> = f
            .iter()
            .map(|p| p.eval_c64(x).unwrap_or_default())
            .collect();
        let mut a: Vec<Vec<Complex64>> = jac
            .iter()
            .map(|row| {
                row.iter()
                    .map(|p| p.eval_c64(x).unwrap_or_default())
                    .collect()
            })
            .collect();
        let mut rhs = fx;
        // Gaussian elimination with partial pivoting
        let mut ok = true;
        for c in 0..n {
            let p = (c..n)
                .max_by(|&i, &j| a[i][c].norm().total_cmp(&a[j][c].norm()))
                .unwrap_or(c);
            if a[p][c].norm() == 0.0 {
                ok = false;
                break;
            }
            a.swap(c, p);
            rhs.swap(c, p);
            for i in c + 1..n {
                let fct = a[i][c] / a[c][c];
                for j in c..n {
                    let t = a[c][j];
                    a[i][j] -= fct * t;
                }
                let t = rhs[c];
                rhs[i] -= fct * t;
            }
        }
        if !ok {
            break;
        }
        let mut dx = vec![Complex64::new(0.0, 0.0); n];
        for c in (0..n).rev() {
            let s: Complex64 = (c + 1..n).map(|j| a[c][j] * dx[j]).sum();
            dx[c] = (rhs[c] - s) / a[c][c];
        }
        let cand: Vec<Complex64> = x.iter().zip(&dx).map(|(a, b)| a - b).collect();
        let r2 = max_residual(f, &cand);
        if r2 < res && cand.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            *x = cand;
            res = r2;
        } else {
            break;
        }
    }
}

fn finish(
    orig: &[MultiPoly<Complex64>],
    pts: Vec<(Vec<Complex64>, usize)>,
    opts: &SolveOptions,
) -> Vec<SystemRoot> {
    let n = orig.len();
    let jac: Vec<Vec<MultiPoly<Complex64>>> = orig
        .iter()
        .map(|p| {
            (0..n)
                .map(|j| p.partial(j).unwrap_or_else(|_| MultiPoly::zero(n)))
                .collect()
        })
        .collect();
    // polish each, then merge coincident ones
    let mut groups: Vec<(Vec<Vec<Complex64>>, usize)> = Vec::new();
    for (mut p, m) in pts {
        newton(orig, &jac, &mut p, opts.newton_iterations);
        match groups
            .iter_mut()
            .find(|(g, _)| dist(&g[0], &p) <= opts.merge_tol * norm(&p).max(1.0))
        {
            Some(g) => {
                g.0.push(p);
                g.1 += m;
            }
            None => groups.push((vec![p], m)),
        }
    }
    let mut out = Vec::new();
    for (members, mult) in groups {
        let k = members.len() as f64;
        let mut c: Vec<Complex64> = (0..n)
            .map(|i| members.iter().map(|p| p[i]).sum::<Complex64>() / k)
            .collect();
        let radius = members.iter().map(|p| dist(p, &c)).fold(0.0, f64::max);
        if mult == 1 {
            newton(orig, &jac, &mut c, opts.newton_iterations);
        }
        let residual = max_residual(orig, &c);
        if residual > opts.final_tol {
            continue;
        }
        let real_tolerance = opts.real_tol * norm(&c).max(1.0) + radius;
        let is_real = c.iter().all(|z| z.im.abs() <= real_tolerance);
        if is_real {
            for z in c.iter_mut() {
                z.im = 0.0;
            }
        }
        out.push(SystemRoot {
            coords: c,
            residual,
            multiplicity: mult,
            real_tolerance,
            is_real,
        });
    }
    out.sort_by(|a, b| {
        for (x, y) in a.coords.iter().zip(&b.coords) {
            let o = x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im));
            if o != std::cmp::Ordering::Equal {
                return o;
            }
        }
        std::cmp::Ordering::Equal
    });
    out
}
