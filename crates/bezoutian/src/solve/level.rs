//! One level of the elimination: `k` equations in `k` unknowns solved by the Dixon matrix of
//! a random linear form (u-resultant), its linear pencil, and coordinates read from the
//! eigenvectors; eigenvalues whose vector gives no point are solved again on their hyperplane
//! (one unknown fewer, the same method).

use super::SolveOptions;
use crate::coeff::Coeff;
use crate::dixon::{DixonCore, dixon_core};
use crate::error::{BezoutianError, BudgetStage, VanishingCause};
use crate::eval::System;
use crate::lu::Lu;
use crate::multi::MultiPoly;
use crate::pencil::{PencilEigen, PencilOptions, PencilScalar, QzRoute, generalized_eigen_checked};
use crate::roots::complex_roots;
use faer::Mat;
use num_complex::Complex64;

/// A deterministic generator (splitmix64) for the random choices of the solver: linear forms,
/// changes of variables, sample points, combinations.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    /// Uniform in `[-1, 1)`.
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    /// Real and imaginary parts uniform in `[-1, 1)`.
    pub(crate) fn c(&mut self) -> Complex64 {
        Complex64::new(self.next(), self.next())
    }
}

/// Coefficient types of a level: real at the top, complex in sub-solves and in blocks solved
/// after others were substituted.
pub(crate) trait Scalar: Coeff + PencilScalar {
    fn random(rng: &mut Rng) -> Self;
}
impl Scalar for f64 {
    fn random(rng: &mut Rng) -> Self {
        rng.next()
    }
}
impl Scalar for Complex64 {
    fn random(rng: &mut Rng) -> Self {
        rng.c()
    }
}

pub(crate) fn dist(a: &[Complex64], b: &[Complex64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm_sqr())
        .sum::<f64>()
        .sqrt()
}

pub(crate) fn norm(a: &[Complex64]) -> f64 {
    a.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt()
}

/// Figures of the top-level pencil of the run (the first block's depth-0 level).
#[derive(Default, Clone)]
pub(crate) struct Stats {
    pub(crate) dixon_size: (usize, usize),
    pub(crate) rank: usize,
    pub(crate) finite: usize,
    pub(crate) from_eigenvectors: usize,
    pub(crate) worst: f64,
    pub(crate) route: Option<QzRoute>,
    pub(crate) spurious: usize,
    pub(crate) recorded: bool,
}

/// What a whole solve shares: options, random numbers, counters.
pub(crate) struct Ctx<'a> {
    pub(crate) opts: &'a SolveOptions,
    pub(crate) rng: Rng,
    pub(crate) sub_solves: usize,
    pub(crate) stats: Stats,
}

/// A point found at a level: its coordinates, how many eigenvalues it accounts for, and the
/// points read from each of those eigenvectors (the members of a cluster).
#[derive(Clone, Debug)]
pub(crate) struct Point {
    pub(crate) coords: Vec<Complex64>,
    pub(crate) multiplicity: usize,
    pub(crate) members: Vec<Vec<Complex64>>,
}

impl Point {
    pub(crate) fn simple(coords: Vec<Complex64>) -> Self {
        Point {
            members: vec![coords.clone()],
            coords,
            multiplicity: 1,
        }
    }
}

/// Why a level gave no list of points.
#[derive(Debug)]
pub(crate) enum LevelFailure {
    /// The Dixon matrix is zero.
    Zero { rows: usize, cols: usize },
    /// The Kapur–Saxena–Yang condition fails.
    Ksy {
        rank: usize,
        rows: usize,
        cols: usize,
    },
    /// Any other error (budget, eigensolver, input): final.
    Error(BezoutianError),
}

impl From<BezoutianError> for LevelFailure {
    fn from(e: BezoutianError) -> Self {
        LevelFailure::Error(e)
    }
}

impl LevelFailure {
    pub(crate) fn into_error(self) -> BezoutianError {
        match self {
            LevelFailure::Zero { rows, cols } => BezoutianError::IdenticallyVanishingResultant {
                cause: VanishingCause::ZeroMatrix { rows, cols },
            },
            LevelFailure::Ksy { rank, rows, cols } => {
                BezoutianError::KsyConditionFailed { rank, rows, cols }
            }
            LevelFailure::Error(e) => e,
        }
    }
}

/// The points of a level (none: its pencil had no finite eigenvalue).
#[derive(Debug)]
pub(crate) struct LevelPoints {
    pub(crate) points: Vec<Point>,
}

/// Rows and columns of a maximal-rank square submatrix, and the KSY verdict.
struct Selection {
    rows: Vec<usize>,
    cols: Vec<usize>,
    row_scale: Vec<f64>,
    col_scale: Vec<f64>,
    ksy: bool,
}

/// Pivoted Gram–Schmidt on the columns of `vecs` (each of length `m`), after taking the
/// `forced` ones first (kept when independent: component above `1e-8` of their norm);
/// the rest by largest remaining component while it exceeds `tol` times the largest
/// column norm. Returns the chosen indices in order.
fn pivoted_columns(vecs: &[Vec<Complex64>], forced: &[usize], tol: f64) -> Vec<usize> {
    let maxn = vecs.iter().map(|v| norm(v)).fold(0.0, f64::max);
    if maxn == 0.0 {
        return Vec::new();
    }
    let mut q: Vec<Vec<Complex64>> = Vec::new();
    let mut chosen = Vec::new();
    let project = |v: &mut Vec<Complex64>, q: &[Vec<Complex64>]| {
        for _ in 0..2 {
            for b in q {
                let d: Complex64 = b.iter().zip(v.iter()).map(|(x, y)| x.conj() * y).sum();
                for (vi, bi) in v.iter_mut().zip(b) {
                    *vi -= d * bi;
                }
            }
        }
    };
    for &j in forced {
        let mut v = vecs[j].clone();
        let n0 = norm(&v);
        project(&mut v, &q);
        let n1 = norm(&v);
        if n0 > 0.0 && n1 > 1e-8 * n0 && n1 > tol * maxn {
            chosen.push(j);
            q.push(v.into_iter().map(|z| z / n1).collect());
        }
    }
    let mut rest: Vec<(usize, Vec<Complex64>)> = (0..vecs.len())
        .filter(|j| !chosen.contains(j))
        .map(|j| {
            let mut v = vecs[j].clone();
            project(&mut v, &q);
            (j, v)
        })
        .collect();
    while let Some((pos, nrm)) = rest
        .iter()
        .enumerate()
        .map(|(i, (_, v))| (i, norm(v)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
    {
        if nrm <= tol * maxn {
            break;
        }
        let (j, v) = rest.swap_remove(pos);
        let b: Vec<Complex64> = v.into_iter().map(|z| z / nrm).collect();
        for (_, w) in rest.iter_mut() {
            let d: Complex64 = b.iter().zip(w.iter()).map(|(x, y)| x.conj() * y).sum();
            for (wi, bi) in w.iter_mut().zip(&b) {
                *wi -= d * bi;
            }
        }
        chosen.push(j);
        q.push(b);
    }
    chosen
}

/// A maximal-rank square submatrix of the Dixon matrix sampled at a random `u`, after
/// equilibration (rows, then columns scaled to unit max-norm): columns of the monomials of
/// degree `<= 1` first, the rest by pivoting; rows by pivoting with the constant row last.
/// KSY holds when the constant row is independent of the other selected rows, or the constant
/// column of the other selected columns (either makes every maximal minor vanish at the roots:
/// the monomial vector of a root has a 1 where the generic kernel vectors have a 0).
fn select(
    n: &Mat<Complex64>,
    row_monos: &[Vec<u32>],
    col_monos: &[Vec<u32>],
    tol: f64,
) -> Selection {
    let (m, c) = (n.nrows(), n.ncols());
    let mut row_scale = vec![1.0; m];
    for (i, s) in row_scale.iter_mut().enumerate() {
        let mx = (0..c).map(|j| n[(i, j)].norm()).fold(0.0, f64::max);
        if mx > 0.0 {
            *s = 1.0 / mx;
        }
    }
    let mut col_scale = vec![1.0; c];
    for (j, s) in col_scale.iter_mut().enumerate() {
        let mx = (0..m)
            .map(|i| n[(i, j)].norm() * row_scale[i])
            .fold(0.0, f64::max);
        if mx > 0.0 {
            *s = 1.0 / mx;
        }
    }
    let e = |i: usize, j: usize| n[(i, j)] * (row_scale[i] * col_scale[j]);
    let deg = |g: &Vec<u32>| g.iter().sum::<u32>();
    let forced: Vec<usize> = (0..c).filter(|&j| deg(&col_monos[j]) <= 1).collect();
    let colv: Vec<Vec<Complex64>> = (0..c).map(|j| (0..m).map(|i| e(i, j)).collect()).collect();
    let mut cols = pivoted_columns(&colv, &forced, tol);
    cols.sort_unstable();
    let r = cols.len();
    let const_row = row_monos.iter().position(|b| deg(b) == 0);
    let const_col = col_monos.iter().position(|b| deg(b) == 0);
    let rowv: Vec<Vec<Complex64>> = (0..m)
        .map(|i| cols.iter().map(|&j| e(i, j)).collect())
        .collect();
    let Some(k0) = const_row else {
        return Selection {
            rows: Vec::new(),
            cols,
            row_scale,
            col_scale,
            ksy: false,
        };
    };
    let idx: Vec<usize> = (0..m).filter(|&i| i != k0).collect();
    let others: Vec<Vec<Complex64>> = idx.iter().map(|&i| rowv[i].clone()).collect();
    let sel = pivoted_columns(&others, &[], tol);
    let mut rows: Vec<usize>;
    let ksy = if sel.len() + 1 == r {
        // the constant row is independent of the others
        rows = sel.into_iter().map(|s| idx[s]).collect();
        rows.push(k0);
        true
    } else {
        // the constant column independent of the other columns, and any r independent rows
        rows = pivoted_columns(&rowv, &[], tol);
        match const_col {
            Some(c0) if cols.contains(&c0) => {
                let rest: Vec<Vec<Complex64>> = (0..c)
                    .filter(|&j| j != c0)
                    .map(|j| colv[j].clone())
                    .collect();
                pivoted_columns(&rest, &[], tol).len() + 1 == r
            }
            _ => false,
        }
    };
    rows.sort_unstable();
    Selection {
        rows,
        cols,
        row_scale,
        col_scale,
        ksy,
    }
}

/// How to read coordinate `k` from a monomial vector: `v[num] / v[den]`.
#[derive(Clone, Copy)]
struct Reading {
    num: usize,
    den: usize,
}

fn readings(col_monos: &[Vec<u32>], cols: &[usize], k: usize) -> Vec<Option<Reading>> {
    // positions (in the selected columns) of each monomial
    let pos = |g: &[u32]| cols.iter().position(|&j| col_monos[j] == g);
    (0..k)
        .map(|v| {
            // the pair (γ, γ + e_v) of lowest degree present among the columns
            let mut best: Option<(u32, Reading)> = None;
            for (pi, &j) in cols.iter().enumerate() {
                let g = &col_monos[j];
                let mut h = g.clone();
                h[v] += 1;
                if let Some(pn) = pos(&h) {
                    let d: u32 = g.iter().sum();
                    if best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, Reading { num: pn, den: pi }));
                    }
                }
            }
            best.map(|(_, r)| r)
        })
        .collect()
}

/// One eigenvalue of the pencil with the point read from its vector.
struct Candidate {
    /// `u = α/β`, `None` for an infinite eigenvalue.
    u: Option<Complex64>,
    point: Option<Vec<Complex64>>,
    residual: f64,
    /// `|β| <= near_infinite_tol |α|`: a perturbed eigenvalue at infinity if its vector
    /// gives no point.
    near_infinite: bool,
}

/// The u-resultant pencil of one level and what was read from it.
struct Pencil {
    d0: Mat<Complex64>,
    d1: Mat<Complex64>,
    sel: Selection,
    eig: PencilEigen,
}

/// Points (coordinates, multiplicity, members) of `g` (`k` polynomials in `k` variables).
pub(crate) fn solve_level<T: Scalar>(
    g: &[MultiPoly<T>],
    ctx: &mut Ctx<'_>,
    depth: usize,
) -> Result<LevelPoints, LevelFailure> {
    let k = g.len();
    if k == 1 {
        return univariate_level(&g[0], ctx);
    }
    let c = linear_form::<T>(ctx, k);
    let core = u_resultant_dixon(g, &c, ctx.opts)?;
    let Some(pencil) = maximal_pencil(&core, ctx)? else {
        // no finite eigenvalue: the projection operator is a non-zero constant in u
        return Ok(LevelPoints { points: Vec::new() });
    };
    let sys = System::new(g);
    let cc: Vec<Complex64> = c.iter().map(|z| z.to_c64()).collect();
    let cands = read_candidates(&pencil, &core, &sys, &cc, ctx.opts);
    let finite = cands.iter().filter(|x| x.u.is_some()).count();
    if depth == 0 && !ctx.stats.recorded {
        ctx.stats = Stats {
            dixon_size: (core.row_monomials.len(), core.col_monomials.len()),
            rank: pencil.sel.cols.len(),
            finite,
            from_eigenvectors: 0,
            worst: pencil.eig.worst_residual,
            route: Some(pencil.eig.route),
            spurious: 0,
            recorded: true,
        };
    }
    let (mut points, unresolved) = resolve_clusters(&cands, &sys, ctx.opts);
    if depth == 0 {
        ctx.stats.from_eigenvectors += points.iter().map(|p| p.multiplicity).sum::<usize>();
    }
    let spurious_test = SpuriousTest::new(&pencil.d0, &pencil.d1, &pencil.sel, &mut ctx.rng);
    let mut spurious = 0;
    for (u0, mult) in unresolved {
        if mult == 1 && spurious_test.is_spurious(u0) {
            spurious += 1;
            continue;
        }
        let gc: Vec<MultiPoly<Complex64>> = g.iter().map(|p| p.map(|z| z.to_c64())).collect();
        let found = on_hyperplane(&gc, &cc, u0, ctx, depth + 1)?;
        if found.is_empty() {
            continue;
        }
        let per = (mult / found.len()).max(1);
        points.extend(found.into_iter().map(|p| Point {
            members: vec![p.clone()],
            coords: p,
            multiplicity: per,
        }));
    }
    if depth == 0 {
        ctx.stats.spurious += spurious;
    }
    Ok(LevelPoints { points })
}

/// One equation in one unknown: its roots with multiplicities.
fn univariate_level<T: Scalar>(
    p: &MultiPoly<T>,
    ctx: &Ctx<'_>,
) -> Result<LevelPoints, LevelFailure> {
    let p = p.to_univariate(0)?;
    if p.degree().unwrap_or(0) == 0 {
        return Ok(LevelPoints { points: Vec::new() });
    }
    let c: Vec<Complex64> = p.coeffs().iter().map(|z| z.to_c64()).collect();
    let r = complex_roots(&c, &ctx.opts.roots)?;
    Ok(LevelPoints {
        points: r
            .into_iter()
            .map(|r| Point {
                coords: vec![r.value],
                multiplicity: r.multiplicity,
                members: vec![vec![r.value]; r.multiplicity],
            })
            .collect(),
    })
}

/// The coefficients `c` of the eliminating form `u + c·x`: random, or `x_k` alone when
/// [`SolveOptions::random_linear_form`] is off.
fn linear_form<T: Scalar>(ctx: &mut Ctx<'_>, k: usize) -> Vec<T> {
    if ctx.opts.random_linear_form {
        (0..k).map(|_| T::random(&mut ctx.rng)).collect()
    } else {
        (0..k)
            .map(|j| if j + 1 == k { T::one() } else { T::zero() })
            .collect()
    }
}

/// The Dixon matrix of `u + c·x, g_1, .., g_k` eliminating `x` (`u` the parameter, the last
/// variable), within the budget.
fn u_resultant_dixon<T: Scalar>(
    g: &[MultiPoly<T>],
    c: &[T],
    opts: &SolveOptions,
) -> Result<DixonCore<T>, LevelFailure> {
    let k = g.len();
    let mut terms: Vec<(Vec<u32>, T)> = (0..k)
        .map(|j| {
            let mut e = vec![0; k + 1];
            e[j] = 1;
            (e, c[j])
        })
        .collect();
    let mut eu = vec![0; k + 1];
    eu[k] = 1;
    terms.push((eu, T::one()));
    let mut polys = vec![MultiPoly::from_terms(k + 1, terms)?];
    let map: Vec<usize> = (0..k).collect();
    for p in g {
        polys.push(p.embed(k + 1, &map)?);
    }
    let elim: Vec<usize> = (0..k).collect();
    let core = dixon_core(&polys, &elim, &opts.budget)?;
    let (m, nc) = (core.row_monomials.len(), core.col_monomials.len());
    if m.max(nc) > opts.budget.max_dixon_side {
        return Err(BezoutianError::WorkBudgetExceeded {
            stage: BudgetStage::DixonSize { rows: m, cols: nc },
            needed: m.max(nc),
            budget: opts.budget.max_dixon_side,
        }
        .into());
    }
    Ok(core)
}

/// `D(u) = D_0 + u D_1`, a maximal-rank square submatrix with the KSY test, and its checked
/// eigen-decomposition; `None` when `u` does not occur in the minor (no finite eigenvalue).
fn maximal_pencil<T: Scalar>(
    core: &DixonCore<T>,
    ctx: &mut Ctx<'_>,
) -> Result<Option<Pencil>, LevelFailure> {
    let opts = ctx.opts;
    let (m, nc) = (core.row_monomials.len(), core.col_monomials.len());
    let mut d0 = Mat::<Complex64>::zeros(m, nc);
    let mut d1 = Mat::<Complex64>::zeros(m, nc);
    for (i, j, pe, v) in &core.terms {
        match pe.first().copied().unwrap_or(0) {
            0 => d0[(*i, *j)] += v.to_c64(),
            _ => d1[(*i, *j)] += v.to_c64(),
        }
    }
    let us = 1.0 + 0.5 * ctx.rng.next();
    let sample = Mat::<Complex64>::from_fn(m, nc, |i, j| d0[(i, j)] + d1[(i, j)] * us);
    let sel = select(
        &sample,
        &core.row_monomials,
        &core.col_monomials,
        opts.rank_tol,
    );
    let r = sel.cols.len();
    if r == 0 {
        return Err(LevelFailure::Zero { rows: m, cols: nc });
    }
    if !sel.ksy || sel.rows.len() != r {
        return Err(LevelFailure::Ksy {
            rank: r,
            rows: m,
            cols: nc,
        });
    }
    if r > opts.budget.max_pencil_size {
        return Err(BezoutianError::WorkBudgetExceeded {
            stage: BudgetStage::PencilSize { rows: m, cols: nc },
            needed: r,
            budget: opts.budget.max_pencil_size,
        }
        .into());
    }
    // the equilibrated square pencil (M_0, -M_1): (M_0 + u M_1) v = 0
    let sc = |mat: &Mat<Complex64>, a: usize, b: usize, sign: f64| {
        let (i, j) = (sel.rows[a], sel.cols[b]);
        mat[(i, j)] * (sign * sel.row_scale[i] * sel.col_scale[j])
    };
    let b_zero = (0..r).all(|a| (0..r).all(|b| sc(&d1, a, b, 1.0).norm() == 0.0));
    if b_zero {
        return Ok(None);
    }
    let pencil_opts = PencilOptions {
        residual_tol: opts.pencil_residual_tol,
        infinite_tol: opts.infinite_tol,
    };
    let eig = if T::REAL {
        let a = Mat::<f64>::from_fn(r, r, |a, b| sc(&d0, a, b, 1.0).re);
        let b = Mat::<f64>::from_fn(r, r, |a, b| sc(&d1, a, b, -1.0).re);
        generalized_eigen_checked(a.as_ref(), b.as_ref(), &pencil_opts)?
    } else {
        let a = Mat::<Complex64>::from_fn(r, r, |a, b| sc(&d0, a, b, 1.0));
        let b = Mat::<Complex64>::from_fn(r, r, |a, b| sc(&d1, a, b, -1.0));
        generalized_eigen_checked(a.as_ref(), b.as_ref(), &pencil_opts)?
    };
    Ok(Some(Pencil { d0, d1, sel, eig }))
}

/// Every eigenpair with the point read from its vector (`x_v = v[γ + e_v] / v[γ]`; one
/// unreadable coordinate follows from the linear form). Infinite eigenvalues are read too: a
/// root far beyond the others' scale can come out there, and is kept if its point checks.
fn read_candidates<T: Coeff>(
    pencil: &Pencil,
    core: &DixonCore<T>,
    sys: &System,
    c: &[Complex64],
    opts: &SolveOptions,
) -> Vec<Candidate> {
    let k = c.len();
    let sel = &pencil.sel;
    let read = readings(&core.col_monomials, &sel.cols, k);
    let mut out = Vec::new();
    for p in &pencil.eig.pairs {
        let u = p.value().filter(|u| u.re.is_finite() && u.im.is_finite());
        let v: Vec<Complex64> = p
            .vector
            .iter()
            .zip(&sel.cols)
            .map(|(z, &j)| z * sel.col_scale[j])
            .collect();
        let mut pt = Vec::with_capacity(k);
        let mut missing = None;
        for (var, rd) in read.iter().enumerate() {
            match rd {
                Some(rd) if v[rd.den].norm() > 0.0 => pt.push(v[rd.num] / v[rd.den]),
                _ => {
                    pt.push(Complex64::new(0.0, 0.0));
                    missing = match missing {
                        None => Some(Some(var)),
                        Some(_) => Some(None),
                    };
                }
            }
        }
        let point = match (missing, u) {
            (None, _) => Some(pt),
            (Some(Some(var)), Some(u)) if c[var].norm() > 0.0 => {
                let s: Complex64 = (0..k).filter(|&j| j != var).map(|j| c[j] * pt[j]).sum();
                pt[var] = (-u - s) / c[var];
                Some(pt)
            }
            _ => None,
        }
        .filter(|q| q.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
        let residual = point.as_ref().map_or(f64::INFINITY, |q| sys.residual(q));
        if u.is_none() && residual > opts.accept_tol {
            continue;
        }
        out.push(Candidate {
            u,
            point,
            residual,
            near_infinite: p.beta.norm() <= opts.near_infinite_tol * p.alpha.norm(),
        });
    }
    out
}

/// Groups of eigenvalues closer than [`crate::RootOptions::cluster_tol`] (single linkage,
/// relative to the larger modulus or the median modulus). Infinite ones stay alone.
fn eigenvalue_groups(cands: &[Candidate], opts: &SolveOptions) -> Vec<Vec<usize>> {
    let mut mods: Vec<f64> = cands.iter().filter_map(|x| x.u.map(|u| u.norm())).collect();
    mods.sort_by(f64::total_cmp);
    let median = mods.get(mods.len() / 2).copied().unwrap_or(1.0);
    let n = cands.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(g: &mut [usize], i: usize) -> usize {
        let mut i = i;
        while g[i] != i {
            g[i] = g[g[i]];
            i = g[i];
        }
        i
    }
    for a in 0..n {
        for b in a + 1..n {
            let (Some(ua), Some(ub)) = (cands[a].u, cands[b].u) else {
                continue;
            };
            let s = ua.norm().max(ub.norm()).max(median);
            if (ua - ub).norm() <= opts.roots.cluster_tol * s {
                let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                parent[ra] = rb;
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut gid: Vec<Option<usize>> = vec![None; n];
    for i in 0..n {
        let root = find(&mut parent, i);
        match gid[root] {
            Some(gi) => groups[gi].push(i),
            None => {
                gid[root] = Some(groups.len());
                groups.push(vec![i]);
            }
        }
    }
    groups
}

/// Points from the eigenvalue groups: a single eigenvalue whose point checks
/// ([`SolveOptions::accept_tol`]) is a point; a group whose points' mean checks
/// ([`SolveOptions::cluster_residual_tol`]) is one multiple point (the members kept for the
/// final multiplicity test); otherwise members whose point checks are points and the rest an
/// unresolved cluster `(mean u, count)` for a sub-solve. Perturbed eigenvalues at infinity
/// whose vector gives nothing are dropped.
fn resolve_clusters(
    cands: &[Candidate],
    sys: &System,
    opts: &SolveOptions,
) -> (Vec<Point>, Vec<(Complex64, usize)>) {
    let k = sys.nvars();
    let mut out: Vec<Point> = Vec::new();
    let mut unresolved: Vec<(Complex64, usize)> = Vec::new();
    for grp in eigenvalue_groups(cands, opts) {
        let readable: Vec<&Vec<Complex64>> = grp
            .iter()
            .filter(|&&i| cands[i].residual <= opts.accept_tol)
            .filter_map(|&i| cands[i].point.as_ref())
            .collect();
        if grp.len() > 1 {
            let all: Option<Vec<&Vec<Complex64>>> =
                grp.iter().map(|&i| cands[i].point.as_ref()).collect();
            if let Some(pts) = all {
                let mm = grp.len();
                let mean: Vec<Complex64> = (0..k)
                    .map(|v| pts.iter().map(|p| p[v]).sum::<Complex64>() / mm as f64)
                    .collect();
                if sys.residual(&mean) <= opts.cluster_residual_tol || readable.len() == mm {
                    // one candidate multiple point, or several close simple ones: the
                    // final certification of the members decides
                    out.push(Point {
                        coords: mean,
                        multiplicity: mm,
                        members: pts.into_iter().cloned().collect(),
                    });
                    continue;
                }
            }
        }
        let mut rest = Vec::new();
        for &i in &grp {
            match &cands[i].point {
                Some(p) if cands[i].residual <= opts.accept_tol => {
                    out.push(Point::simple(p.clone()))
                }
                _ if cands[i].near_infinite || cands[i].u.is_none() => {}
                _ => rest.push(i),
            }
        }
        if !rest.is_empty() {
            let u_mean =
                rest.iter().filter_map(|&i| cands[i].u).sum::<Complex64>() / rest.len() as f64;
            unresolved.push((u_mean, rest.len()));
        }
    }
    (out, unresolved)
}

/// Singularity test of the selected Dixon rows at an eigenvalue: a single unresolved
/// eigenvalue is spurious (an extraneous factor of the chosen minor) when the full Dixon rows
/// stay of rank `r` there: then `D_R(u) W` with a random `c x r` matrix `W` is far from
/// singular, while at a root every `r`-subset of columns is singular.
struct SpuriousTest {
    /// `D_0[R, :] W` and `D_1[R, :] W` (row-major `r x r`, equilibrated rows).
    a: Vec<Complex64>,
    b: Vec<Complex64>,
    r: usize,
    rhs: Vec<Complex64>,
}

impl SpuriousTest {
    fn new(d0: &Mat<Complex64>, d1: &Mat<Complex64>, sel: &Selection, rng: &mut Rng) -> Self {
        let r = sel.rows.len();
        let c = d0.ncols();
        let w: Vec<Complex64> = (0..c * r).map(|_| rng.c()).collect();
        let mut a = vec![Complex64::new(0.0, 0.0); r * r];
        let mut b = vec![Complex64::new(0.0, 0.0); r * r];
        for (ai, &i) in sel.rows.iter().enumerate() {
            for j in 0..c {
                let s = sel.row_scale[i] * sel.col_scale[j];
                let (x, y) = (d0[(i, j)] * s, d1[(i, j)] * s);
                if x.norm() == 0.0 && y.norm() == 0.0 {
                    continue;
                }
                for t in 0..r {
                    a[ai * r + t] += x * w[j * r + t];
                    b[ai * r + t] += y * w[j * r + t];
                }
            }
        }
        let rhs = (0..r).map(|_| rng.c()).collect();
        SpuriousTest { a, b, r, rhs }
    }
    /// `‖b‖ / (‖M‖ ‖M^{-1} b‖)` (an estimate of `σ_min / ‖M‖`) above `1e-6`: at a root it
    /// is at the level of the eigenvalue's error (`~1e-14` for a simple root).
    fn is_spurious(&self, u: Complex64) -> bool {
        let m: Vec<Complex64> = self.a.iter().zip(&self.b).map(|(x, y)| x + u * y).collect();
        let mn = norm(&m);
        let bn = norm(&self.rhs);
        match Lu::new(m, self.r, 0.0).solve(&self.rhs) {
            Some(x) => {
                let xn = norm(&x);
                xn.is_finite() && mn > 0.0 && bn / (mn * xn) > 1e-6
            }
            None => false,
        }
    }
}

/// Equations restricted to a hyperplane, and the coordinate eliminated.
type Restricted = (Vec<MultiPoly<Complex64>>, usize);

/// `g` restricted to the hyperplane `c·x = -u0`: the coordinate with the largest `|c_s|` is
/// eliminated, leaving the equations in the other `k - 1` (`None` when every equation vanishes
/// there). Returns the equations, normalised, and the eliminated coordinate.
fn restrict_to_hyperplane(
    g: &[MultiPoly<Complex64>],
    c: &[Complex64],
    u0: Complex64,
) -> Result<Option<Restricted>, BezoutianError> {
    let k = g.len();
    let s = (0..k)
        .max_by(|&a, &b| c[a].norm().total_cmp(&c[b].norm()))
        .unwrap_or(0);
    // x_s = (-u0 - sum_{j != s} c_j x_j) / c_s, as a polynomial in the other k - 1
    let others: Vec<usize> = (0..k).filter(|&j| j != s).collect();
    let km = k - 1;
    let subs: Vec<MultiPoly<Complex64>> = (0..k)
        .map(|j| {
            if j == s {
                let mut t: Vec<(Vec<u32>, Complex64)> = others
                    .iter()
                    .enumerate()
                    .map(|(pos, &o)| {
                        let mut e = vec![0; km];
                        e[pos] = 1;
                        (e, -c[o] / c[s])
                    })
                    .collect();
                t.push((vec![0; km], -u0 / c[s]));
                MultiPoly::from_terms(km, t)
            } else {
                let pos = others.iter().position(|&o| o == j).unwrap_or(0);
                MultiPoly::var(km, pos)
            }
        })
        .collect::<Result<_, _>>()?;
    let h: Vec<MultiPoly<Complex64>> = g
        .iter()
        .map(|p| p.compose(&subs))
        .collect::<Result<_, _>>()?;
    let scale = h.iter().map(|p| p.max_coeff()).fold(0.0, f64::max);
    if scale <= 1e-12 {
        return Ok(None);
    }
    let hs = h
        .iter()
        .filter(|p| p.max_coeff() > 1e-12 * scale)
        .map(|p| {
            let m = p.max_coeff();
            p.scale(&Complex64::new(1.0 / m, 0.0))
        })
        .collect();
    Ok(Some((hs, s)))
}

/// Solutions of `g` on the hyperplane `c·x = -u0` (the fall-back of one eigenvalue): random
/// square combinations of the restricted equations in `k - 1` variables are solved, and the
/// common solutions of all restricted equations kept. An empty list also when every equation
/// vanishes on the hyperplane (a positive-dimensional component through it: no isolated
/// point to add from this eigenvalue).
pub(crate) fn on_hyperplane(
    g: &[MultiPoly<Complex64>],
    c: &[Complex64],
    u0: Complex64,
    ctx: &mut Ctx<'_>,
    depth: usize,
) -> Result<Vec<Vec<Complex64>>, BezoutianError> {
    ctx.sub_solves += 1;
    let budget = ctx.opts.budget.max_sub_solves;
    if ctx.sub_solves > budget {
        return Err(BezoutianError::WorkBudgetExceeded {
            stage: BudgetStage::SubSolves,
            needed: ctx.sub_solves,
            budget,
        });
    }
    let k = g.len();
    let Some((hs, s)) = restrict_to_hyperplane(g, c, u0)? else {
        return Ok(Vec::new());
    };
    let km = k - 1;
    let others: Vec<usize> = (0..k).filter(|&j| j != s).collect();
    let hsys = System::new(&hs);
    let square: Vec<MultiPoly<Complex64>> = (0..km)
        .map(|_| {
            hs.iter()
                .fold(MultiPoly::zero(km), |acc, p| &acc + &p.scale(&ctx.rng.c()))
        })
        .collect();
    let pts = match solve_level(&square, ctx, depth) {
        Ok(p) => p.points,
        Err(LevelFailure::Zero { .. } | LevelFailure::Ksy { .. }) => Vec::new(),
        Err(LevelFailure::Error(e)) => return Err(e),
    };
    let mut out: Vec<Vec<Complex64>> = Vec::new();
    for mut p in pts.into_iter().map(|p| p.coords) {
        if hsys.len() == km {
            hsys.newton(&mut p, 3);
        }
        if hsys.residual(&p) > ctx.opts.accept_tol {
            continue;
        }
        // back to k coordinates
        let mut full = vec![Complex64::new(0.0, 0.0); k];
        for (pos, &o) in others.iter().enumerate() {
            full[o] = p[pos];
        }
        let sdot: Complex64 = others.iter().map(|&o| c[o] * full[o]).sum();
        full[s] = (-u0 - sdot) / c[s];
        if !out
            .iter()
            .any(|q| dist(q, &full) <= ctx.opts.merge_tol * norm(&full).max(1.0))
        {
            out.push(full);
        }
    }
    Ok(out)
}

/// The polynomials in new coordinates `x = Q y` (`q` row-major `n x n`).
pub(crate) fn change_variables<T: Coeff>(
    g: &[MultiPoly<T>],
    q: &[Vec<T>],
) -> Result<Vec<MultiPoly<T>>, BezoutianError> {
    let n = g.first().map_or(0, |p| p.nvars());
    let subs: Vec<MultiPoly<T>> = (0..n)
        .map(|i| {
            let terms = (0..n)
                .map(|j| {
                    let mut e = vec![0; n];
                    e[j] = 1;
                    (e, q[i][j].clone())
                })
                .collect();
            MultiPoly::from_terms(n, terms)
        })
        .collect::<Result<_, _>>()?;
    g.iter().map(|p| p.compose(&subs)).collect()
}

/// A random orthogonal matrix (Gram–Schmidt of a random one, re-drawn on degeneracy).
pub(crate) fn random_orthogonal(n: usize, rng: &mut Rng) -> Vec<Vec<f64>> {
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

/// [`solve_level`] over [`SolveOptions::attempts`] attempts: the first in the given
/// coordinates (keeps their sparsity), the others after a random orthogonal change of
/// variables (points mapped back). Returns the last KSY or zero-matrix failure if every
/// attempt fails that way.
pub(crate) fn solve_square<T: Scalar>(
    g: &[MultiPoly<T>],
    ctx: &mut Ctx<'_>,
) -> Result<(LevelPoints, usize), LevelFailure> {
    let n = g.len();
    let attempts = if ctx.opts.random_linear_form {
        ctx.opts.attempts.max(1)
    } else {
        1
    };
    let mut last = None;
    for attempt in 0..attempts {
        let q = (attempt > 0).then(|| random_orthogonal(n, &mut ctx.rng));
        let gq = match &q {
            None => g.to_vec(),
            Some(q) => {
                let qt: Vec<Vec<T>> = q
                    .iter()
                    .map(|r| r.iter().map(|&x| T::from_f64(x)).collect())
                    .collect();
                change_variables(g, &qt)?
            }
        };
        match solve_level(&gq, ctx, 0) {
            Ok(mut lp) => {
                if let Some(q) = &q {
                    let map = |u: &Vec<Complex64>| -> Vec<Complex64> {
                        (0..n)
                            .map(|i| (0..n).map(|j| u[j] * q[i][j]).sum())
                            .collect()
                    };
                    for p in &mut lp.points {
                        p.coords = map(&p.coords);
                        p.members = p.members.iter().map(map).collect();
                    }
                }
                return Ok((lp, attempt));
            }
            Err(e @ (LevelFailure::Ksy { .. } | LevelFailure::Zero { .. })) => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or(LevelFailure::Zero { rows: 0, cols: 0 }))
}
