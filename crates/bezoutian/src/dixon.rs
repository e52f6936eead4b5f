//! Dixon (Cayley–Bézoutian) matrices of `n + 1` polynomials in `n` eliminated variables,
//! and the resultant as a maximal minor (Kapur–Saxena–Yang).

use crate::coeff::Coeff;
use crate::error::{BezoutianError, BudgetStage, VanishingCause};
use crate::matrix::PolyMatrix;
use crate::multi::MultiPoly;
use crate::packed::{KeyMap, Layout, Terms, det};
use crate::uni::UniPoly;
use faer::Mat;
use num_complex::Complex64;
use num_rational::BigRational;

/// The Dixon matrix `D`: the Dixon polynomial
/// `δ(x, α) = det C(x, α) / prod_k (x_k - α_k) = sum_{β,γ} D_{βγ} x^β α^γ`,
/// rows indexed by monomials `x^β` of the eliminated variables, columns by monomials `α^γ`
/// of their copies; entries are polynomials in the remaining (parameter) variables.
#[derive(Clone, Debug, PartialEq)]
pub struct DixonMatrix<T> {
    /// Indices of the eliminated variables, in elimination order.
    pub eliminated: Vec<usize>,
    /// Row monomials: exponents of the eliminated variables (same order as `eliminated`).
    pub row_monomials: Vec<Vec<u32>>,
    /// Column monomials: exponents of the copies `α_k`.
    pub col_monomials: Vec<Vec<u32>>,
    /// Entries `D[row][col]`, polynomials in the original `nvars` variables in which only
    /// the parameters occur.
    pub entries: Vec<Vec<MultiPoly<T>>>,
}

fn divided_difference<T: Coeff>(p: &MultiPoly<T>, x: usize, a: usize) -> MultiPoly<T> {
    // (p|_{x->a} - p) / (a - x), monomialwise: (a^k - x^k)/(a - x) = sum_j a^j x^{k-1-j}
    let mut out = MultiPoly::zero(p.nvars());
    for (e, c) in p.terms() {
        let k = e[x];
        for j in 0..k {
            let mut f = e.clone();
            f[x] = k - 1 - j;
            f[a] += j;
            out.add_term(f, c.clone());
        }
    }
    out
}

fn rename<T: Coeff>(p: &MultiPoly<T>, x: usize, a: usize) -> MultiPoly<T> {
    let mut out = MultiPoly::zero(p.nvars());
    for (e, c) in p.terms() {
        let mut f = e.clone();
        f[a] += f[x];
        f[x] = 0;
        out.add_term(f, c.clone());
    }
    out
}

/// Limits on the work of one elimination, checked before the expensive steps so that a
/// system outside the method fails in milliseconds with
/// [`BezoutianError::WorkBudgetExceeded`] instead of running for minutes.
///
/// ```
/// use bezoutian::WorkBudget;
/// let b = WorkBudget::default().with_max_dixon_side(50);
/// assert_eq!(b.max_dixon_side, 50);
/// assert_eq!(b.max_pencil_size, WorkBudget::default().max_pencil_size);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct WorkBudget {
    /// Largest Dixon matrix side (rows or columns). Checked first on an upper bound
    /// computed before anything is built (the Minkowski sum of the supports of the
    /// cancellation rows, within the degree bounds: milliseconds), then on the actual size.
    /// Default 700: a 700-row pencil costs about half a second of QZ on this project's
    /// 2-core machine (docs/bezoutian.md), the dense systems of the peer table stay below 60.
    pub max_dixon_side: usize,
    /// Largest number of coefficient products in the expansion of the Dixon cancellation
    /// determinant. Default 30 000 000 (about 0.3 s).
    pub max_products: usize,
    /// Largest pencil handed to QZ (rows). Default 700.
    pub max_pencil_size: usize,
    /// Largest number of fall-back sub-solves (eigenvalues whose eigenvector does not give
    /// a root, solved again on their hyperplane). Default 200.
    pub max_sub_solves: usize,
}

impl Default for WorkBudget {
    fn default() -> Self {
        WorkBudget {
            max_dixon_side: 700,
            max_products: 30_000_000,
            max_pencil_size: 700,
            max_sub_solves: 200,
        }
    }
}

impl WorkBudget {
    /// Sets [`WorkBudget::max_dixon_side`].
    #[must_use]
    pub fn with_max_dixon_side(mut self, n: usize) -> Self {
        self.max_dixon_side = n;
        self
    }
    /// Sets [`WorkBudget::max_products`].
    #[must_use]
    pub fn with_max_products(mut self, n: usize) -> Self {
        self.max_products = n;
        self
    }
    /// Sets [`WorkBudget::max_pencil_size`].
    #[must_use]
    pub fn with_max_pencil_size(mut self, n: usize) -> Self {
        self.max_pencil_size = n;
        self
    }
    /// Sets [`WorkBudget::max_sub_solves`].
    #[must_use]
    pub fn with_max_sub_solves(mut self, n: usize) -> Self {
        self.max_sub_solves = n;
        self
    }
}

/// The Dixon polynomial split into matrix form, with sparse entries: the numeric core
/// shared by [`dixon_matrix`] and the solver.
#[derive(Clone, Debug)]
pub(crate) struct DixonCore<T> {
    /// Eliminated variables (original indices).
    pub eliminated: Vec<usize>,
    /// Non-eliminated variables that occur (original indices, increasing).
    pub params: Vec<usize>,
    /// Row monomials (exponents of the eliminated variables), lexicographic.
    pub row_monomials: Vec<Vec<u32>>,
    /// Column monomials (exponents of the copies), lexicographic.
    pub col_monomials: Vec<Vec<u32>>,
    /// Non-zero terms `(row, column, exponents of params, coefficient)`.
    pub terms: Vec<(usize, usize, Vec<u32>, T)>,
}

/// Maximum over assignments of rows to distinct columns of the summed weights
/// (`None` entries cannot be used): the degree bound of a determinant.
fn assignment_max(w: &[Vec<Option<u32>>]) -> Option<u32> {
    let n = w.len();
    let mut dp: Vec<Option<u32>> = vec![None; 1 << n];
    dp[0] = Some(0);
    for mask in 0usize..(1 << n) {
        let Some(base) = dp[mask] else { continue };
        let row = mask.count_ones() as usize;
        if row == n {
            continue;
        }
        for j in 0..n {
            if mask & (1 << j) == 0 {
                if let Some(x) = w[row][j] {
                    let t = &mut dp[mask | (1 << j)];
                    *t = Some(t.map_or(base + x, |v| v.max(base + x)));
                }
            }
        }
    }
    dp[(1 << n) - 1]
}

/// Number of exponent vectors `e` with `e_k <= bounds[k]` and `sum e <= total`.
fn count_monomials(bounds: &[u32], total: u32) -> usize {
    // dp over variables: ways[s] = number of prefixes with sum s
    let mut ways = vec![0usize; total as usize + 1];
    ways[0] = 1;
    for &b in bounds {
        let mut next = vec![0usize; total as usize + 1];
        for (s, &w) in ways.iter().enumerate() {
            if w == 0 {
                continue;
            }
            for k in 0..=b as usize {
                if s + k > total as usize {
                    break;
                }
                next[s + k] = next[s + k].saturating_add(w);
            }
        }
        ways = next;
    }
    ways.iter().fold(0usize, |a, &w| a.saturating_add(w))
}

fn check_dixon_input<T: Coeff>(
    polys: &[MultiPoly<T>],
    eliminate: &[usize],
) -> Result<usize, BezoutianError> {
    let n = eliminate.len();
    if polys.len() != n + 1 {
        return Err(BezoutianError::DimensionMismatch {
            what: "number of polynomials (eliminated variables + 1)",
            expected: n + 1,
            found: polys.len(),
        });
    }
    let nvars = polys[0].nvars();
    if let Some(p) = polys.iter().find(|p| p.nvars() != nvars) {
        return Err(BezoutianError::DimensionMismatch {
            what: "variable count of the polynomials",
            expected: nvars,
            found: p.nvars(),
        });
    }
    for (k, &v) in eliminate.iter().enumerate() {
        if v >= nvars || eliminate[..k].contains(&v) || n > MAX_ELIMINATED {
            return Err(BezoutianError::BadVariable {
                index: v,
                detail: "eliminated variable out of range or repeated (at most 15 eliminated variables)",
            });
        }
    }
    Ok(nvars)
}

/// At most this many eliminated variables (the determinant expansion visits `2^(n+1)`
/// column sets).
const MAX_ELIMINATED: usize = 15;

/// The cancellation matrix of `polys` for the eliminated variables, as rows of polynomials
/// in the original variables and the copies `α_k` (variables `nvars..nvars + n`).
struct Cancellation<T> {
    nvars: usize,
    eliminated: Vec<usize>,
    /// The divided-difference rows, whose determinant is `δ`.
    rows: Vec<Vec<MultiPoly<T>>>,
    /// The rows of `C` itself (`det C = δ prod (x_k - α_k)`), whose degrees give the sharp
    /// bounds of `δ` (a product of divided rows can exceed them before cancelling).
    crows: Vec<Vec<MultiPoly<T>>>,
}

impl<T: Coeff> Cancellation<T> {
    fn new(
        polys: &[MultiPoly<T>],
        eliminate: &[usize],
        nvars: usize,
    ) -> Result<Self, BezoutianError> {
        let n = eliminate.len();
        let big = nvars + n;
        let map: Vec<usize> = (0..nvars).collect();
        let mut cur: Vec<MultiPoly<T>> = polys
            .iter()
            .map(|p| p.embed(big, &map))
            .collect::<Result<_, _>>()?;
        let mut rows = vec![cur.clone()];
        let mut crows = vec![cur.clone()];
        for (k, &x) in eliminate.iter().enumerate() {
            let a = nvars + k;
            rows.push(cur.iter().map(|p| divided_difference(p, x, a)).collect());
            cur = cur.iter().map(|p| rename(p, x, a)).collect();
            crows.push(cur.clone());
        }
        Ok(Cancellation {
            nvars,
            eliminated: eliminate.to_vec(),
            rows,
            crows,
        })
    }

    fn alpha(&self) -> Vec<usize> {
        (self.nvars..self.nvars + self.eliminated.len()).collect()
    }

    /// Maximum-weight assignment of the entries' degrees under `f` (the degree bound of a
    /// determinant).
    fn degree_bound(m: &[Vec<MultiPoly<T>>], f: &dyn Fn(&[u32]) -> u32) -> u32 {
        let w: Vec<Vec<Option<u32>>> = m
            .iter()
            .map(|r| {
                r.iter()
                    .map(|p| p.terms().map(|(e, _)| f(e)).max())
                    .collect()
            })
            .collect();
        assignment_max(&w).unwrap_or(0)
    }

    /// Packing bounds: every partial product of the divided rows fits.
    fn packing_bounds(&self) -> Vec<u32> {
        (0..self.nvars + self.eliminated.len())
            .map(|v| Self::degree_bound(&self.rows, &|e: &[u32]| e[v]))
            .collect()
    }

    /// Upper bounds of the number of rows and columns of the Dixon matrix, before anything is
    /// built: the monomials of `δ` in the `x` (in the `α`) lie in the Minkowski sum of the
    /// supports of the rows' entries (`δ` is a sum of products of one entry per row), within
    /// the sharp degree bounds (`deg_{x_k} δ = deg_{x_k} det C - 1`, the same for `α_k`, and
    /// the total degree in the `x` (the `α`) that of `det C` less `n`). Counting stops past
    /// `cap`.
    fn size_bound(&self, cap: usize) -> (usize, usize) {
        let n = self.eliminated.len() as u32;
        let sharp = |v: usize| Self::degree_bound(&self.crows, &|e: &[u32]| e[v]).saturating_sub(1);
        let group = |vars: &[usize]| {
            Self::degree_bound(&self.crows, &|e: &[u32]| vars.iter().map(|&v| e[v]).sum())
                .saturating_sub(n)
        };
        let side = |vars: &[usize]| -> usize {
            let bounds: Vec<u32> = vars.iter().map(|&v| sharp(v)).collect();
            let total = group(vars);
            let by_degree = count_monomials(&bounds, total);
            let by_support = minkowski_count(&self.rows, vars, &bounds, total, cap.min(by_degree));
            by_degree.min(by_support)
        };
        (side(&self.eliminated), side(&self.alpha()))
    }
}

/// The size of the Minkowski sum over the rows of `m` of the union of the supports of the
/// row's entries, restricted to the exponents of `vars`, keeping only partial sums within
/// `bounds` and `total` (exponents only grow along the sum). Stops at `cap + 1`.
fn minkowski_count<T: Coeff>(
    m: &[Vec<MultiPoly<T>>],
    vars: &[usize],
    bounds: &[u32],
    total: u32,
    cap: usize,
) -> usize {
    use std::collections::HashSet;
    let mut acc: HashSet<Vec<u32>> = HashSet::from([vec![0; vars.len()]]);
    for row in m {
        let union: HashSet<Vec<u32>> = row
            .iter()
            .flat_map(|p| {
                p.terms()
                    .map(|(e, _)| vars.iter().map(|&v| e[v]).collect::<Vec<u32>>())
            })
            .collect();
        let mut next: HashSet<Vec<u32>> = HashSet::new();
        for a in &acc {
            for u in &union {
                let s: Vec<u32> = a.iter().zip(u).map(|(x, y)| x + y).collect();
                if s.iter().zip(bounds).all(|(x, b)| x <= b) && s.iter().sum::<u32>() <= total {
                    next.insert(s);
                }
            }
            if next.len() > cap {
                return cap + 1;
            }
        }
        acc = next;
    }
    acc.len()
}

/// Builds the Dixon polynomial of `polys` eliminating `eliminate` and splits it into
/// matrix form: the cancellation rows (divided differences, as in [`dixon_matrix`]); the
/// [`WorkBudget`] size check on the bound of [`Cancellation::size_bound`]; the determinant
/// expanded on packed sparse polynomials ([`crate::packed`]), whose layout comes from the
/// degree bounds of every variable (maximum-weight assignments of the entries' degrees); in
/// floating point, terms below `1e-12` of the largest coefficient are cancellation debris
/// (terms that cancel exactly in exact arithmetic, rounded at ~1e-16 relative to the largest
/// products; the margin covers their number) and dropped; then the terms sorted into rows
/// (monomials in the `x`) and columns (monomials in the `α`).
pub(crate) fn dixon_core<T: Coeff>(
    polys: &[MultiPoly<T>],
    eliminate: &[usize],
    budget: &WorkBudget,
) -> Result<DixonCore<T>, BezoutianError> {
    let nvars = check_dixon_input(polys, eliminate)?;
    let c = Cancellation::new(polys, eliminate, nvars)?;
    let (rows, cols) = c.size_bound(budget.max_dixon_side);
    if rows.max(cols) > budget.max_dixon_side {
        return Err(BezoutianError::WorkBudgetExceeded {
            stage: BudgetStage::DixonSizeBound {
                variables: eliminate.len(),
                rows,
                cols,
            },
            needed: rows.max(cols),
            budget: budget.max_dixon_side,
        });
    }
    let bounds = c.packing_bounds();
    let layout = Layout::new(&bounds)?;
    let packed: Vec<Vec<Terms<T>>> = c
        .rows
        .iter()
        .map(|r| {
            r.iter()
                .map(|p| {
                    p.terms()
                        .map(|(e, c)| (layout.pack(e), c.clone()))
                        .collect()
                })
                .collect()
        })
        .collect();
    let mut delta = det(&packed, budget.max_products)?;
    if !T::EXACT {
        let max = delta.iter().map(|(_, c)| c.magnitude()).fold(0.0, f64::max);
        delta.retain(|(_, c)| c.magnitude() > 1e-12 * max);
    }
    Ok(split_dixon_polynomial(delta, &layout, &c, &bounds))
}

/// The packed Dixon polynomial `δ` as `(row, column, parameter exponents, coefficient)`
/// terms: rows indexed by its monomials in the `x`, columns by those in the `α`, both
/// sorted, the constant monomial always present (the KSY test needs it).
fn split_dixon_polynomial<T: Coeff>(
    delta: Terms<T>,
    layout: &Layout,
    c: &Cancellation<T>,
    bounds: &[u32],
) -> DixonCore<T> {
    let eliminate = &c.eliminated;
    let alpha = c.alpha();
    let params: Vec<usize> = (0..c.nvars)
        .filter(|v| !eliminate.contains(v) && bounds[*v] > 0)
        .collect();
    let xmask = layout.mask(eliminate.iter().copied());
    let amask = layout.mask(alpha.iter().copied());
    let mut row_keys: Vec<u64> = delta.iter().map(|(k, _)| k & xmask).collect();
    let mut col_keys: Vec<u64> = delta.iter().map(|(k, _)| k & amask).collect();
    row_keys.push(0);
    col_keys.push(0);
    let monos = |keys: &mut Vec<u64>, vars: &[usize]| -> (Vec<Vec<u32>>, KeyMap<usize>) {
        keys.sort_unstable();
        keys.dedup();
        let mut m: Vec<(Vec<u32>, u64)> = keys
            .iter()
            .map(|&k| (vars.iter().map(|&v| layout.exp(k, v)).collect(), k))
            .collect();
        m.sort();
        let index = m.iter().enumerate().map(|(i, (_, k))| (*k, i)).collect();
        (m.into_iter().map(|(e, _)| e).collect(), index)
    };
    let (row_monomials, row_index) = monos(&mut row_keys, eliminate);
    let (col_monomials, col_index) = monos(&mut col_keys, &alpha);
    let terms = delta
        .into_iter()
        .map(|(k, c)| {
            (
                row_index[&(k & xmask)],
                col_index[&(k & amask)],
                params.iter().map(|&v| layout.exp(k, v)).collect(),
                c,
            )
        })
        .collect();
    DixonCore {
        eliminated: eliminate.clone(),
        params,
        row_monomials,
        col_monomials,
        terms,
    }
}

/// Builds the Dixon matrix of `polys` (`eliminate.len() + 1` polynomials, all in the same
/// variables) eliminating the variables `eliminate`, within the default [`WorkBudget`].
///
/// ```
/// use bezoutian::{dixon_matrix, MultiPoly};
/// // x - a = 0, x^2 - 1 = 0 in variables (x, a): eliminate x.
/// let f = MultiPoly::from_terms(2, vec![(vec![1, 0], 1.0), (vec![0, 1], -1.0)]).unwrap();
/// let g = MultiPoly::from_terms(2, vec![(vec![2, 0], 1.0), (vec![0, 0], -1.0)]).unwrap();
/// let d = dixon_matrix(&[f, g], &[0]).unwrap();
/// assert_eq!((d.row_monomials.len(), d.col_monomials.len()), (2, 2));
/// // at a = 1 (common root x = 1) the 2x2 Dixon (= Bézout) matrix is singular
/// let e = |i: usize, j: usize| d.entries[i][j].eval(&[0.0, 1.0]).unwrap();
/// assert_eq!(e(0, 0) * e(1, 1) - e(0, 1) * e(1, 0), 0.0);
/// ```
///
/// # Errors
/// [`BezoutianError::DimensionMismatch`] for a wrong number of polynomials or differing
/// variable counts, [`BezoutianError::BadVariable`] for repeated or out-of-range variables
/// (at most 15 eliminated variables), [`BezoutianError::WorkBudgetExceeded`] beyond the
/// default [`WorkBudget`] (see [`dixon_matrix_with_budget`]).
pub fn dixon_matrix<T: Coeff>(
    polys: &[MultiPoly<T>],
    eliminate: &[usize],
) -> Result<DixonMatrix<T>, BezoutianError> {
    dixon_matrix_with_budget(polys, eliminate, &WorkBudget::default())
}

/// [`dixon_matrix`] within an explicit [`WorkBudget`].
///
/// ```
/// use bezoutian::{dixon_matrix_with_budget, BezoutianError, MultiPoly, WorkBudget};
/// let f = MultiPoly::from_terms(2, vec![(vec![3, 0], 1.0), (vec![0, 1], -1.0)]).unwrap();
/// let g = MultiPoly::from_terms(2, vec![(vec![3, 0], 1.0), (vec![0, 0], -1.0)]).unwrap();
/// let tiny = WorkBudget::default().with_max_dixon_side(2);
/// let e = dixon_matrix_with_budget(&[f, g], &[0], &tiny).unwrap_err();
/// assert!(matches!(e, BezoutianError::WorkBudgetExceeded { needed: 3, budget: 2, .. }));
/// ```
///
/// # Errors
/// As [`dixon_matrix`], against `budget`.
pub fn dixon_matrix_with_budget<T: Coeff>(
    polys: &[MultiPoly<T>],
    eliminate: &[usize],
    budget: &WorkBudget,
) -> Result<DixonMatrix<T>, BezoutianError> {
    let core = dixon_core(polys, eliminate, budget)?;
    let nvars = polys[0].nvars();
    let (nr, nc) = (core.row_monomials.len(), core.col_monomials.len());
    let mut entries = vec![vec![MultiPoly::zero(nvars); nc]; nr];
    for (i, j, pe, c) in core.terms {
        let mut e = vec![0; nvars];
        for (&v, &k) in core.params.iter().zip(&pe) {
            e[v] = k;
        }
        entries[i][j].add_term(e, c);
    }
    Ok(DixonMatrix {
        eliminated: core.eliminated,
        row_monomials: core.row_monomials,
        col_monomials: core.col_monomials,
        entries,
    })
}

/// The resultant obtained from a Dixon matrix: the determinant of a maximal-rank square
/// submatrix (Kapur–Saxena–Yang), as a polynomial in the hidden variable.
#[derive(Clone, Debug, PartialEq)]
pub struct DixonResultant<T> {
    /// The projection operator (a multiple of the resultant; equal to it up to a constant in
    /// generic cases), in the hidden variable (constant if none).
    pub resultant: UniPoly<T>,
    /// The parameter (hidden) variable, if any occurs.
    pub hidden: Option<usize>,
    /// Size of the full Dixon matrix (rows, columns).
    pub dixon_size: (usize, usize),
    /// Its rank at a generic value of the hidden variable.
    pub rank: usize,
    /// Rows of the maximal minor (indices into the Dixon matrix's rows).
    pub rows: Vec<usize>,
    /// Columns of the maximal minor.
    pub cols: Vec<usize>,
}

/// Entries of a Dixon matrix as univariate polynomials in the hidden variable, and that variable.
type UniEntries<T> = (Vec<Vec<UniPoly<T>>>, Option<usize>);

fn uni_entries<T: Coeff>(d: &DixonMatrix<T>) -> Result<UniEntries<T>, BezoutianError> {
    let nvars = d
        .entries
        .first()
        .and_then(|r| r.first())
        .map_or(0, |p| p.nvars());
    let mut params: Vec<usize> = Vec::new();
    for p in d.entries.iter().flatten() {
        for v in 0..nvars {
            if p.degree_in(v).unwrap_or(0) > 0 && !params.contains(&v) {
                params.push(v);
            }
        }
    }
    if params.len() > 1 {
        return Err(BezoutianError::BadVariable {
            index: params[1],
            detail: "more than one non-eliminated variable: the resultant would be multivariate",
        });
    }
    let hidden = params.first().copied();
    let conv = |p: &MultiPoly<T>| -> Result<UniPoly<T>, BezoutianError> {
        match hidden {
            Some(h) => p.to_univariate(h),
            None => Ok(UniPoly::new(p.terms().map(|(_, c)| c.clone()).collect())),
        }
    };
    let m = d
        .entries
        .iter()
        .map(|r| r.iter().map(conv).collect::<Result<Vec<_>, _>>())
        .collect::<Result<Vec<_>, _>>()?;
    Ok((m, hidden))
}

/// Row and column indices of a maximal nonsingular submatrix of a numeric matrix (rows
/// given as complex rows) by column-pivoted QR (faer): columns from QR of `A`, rows from
/// QR of the selected columns transposed. Rank: `|R_ii| > rank_tol |R_00|`.
pub(crate) fn numeric_max_minor(
    a: &[Vec<Complex64>],
    rank_tol: f64,
) -> (usize, Vec<usize>, Vec<usize>) {
    let m = a.len();
    let n = a.first().map_or(0, |r| r.len());
    if m == 0 || n == 0 {
        return (0, Vec::new(), Vec::new());
    }
    let rank_and_perm = |mat: Mat<Complex64>| -> (usize, Vec<usize>) {
        let qr = mat.col_piv_qr();
        let r = qr.R();
        let k = r.nrows().min(r.ncols());
        let r00 = if k > 0 { r[(0, 0)].norm() } else { 0.0 };
        let mut rank = 0;
        while rank < k && r[(rank, rank)].norm() > rank_tol * r00 && r00 > 0.0 {
            rank += 1;
        }
        let perm = qr.P().arrays().0.to_vec();
        (rank, perm)
    };
    let (rank, perm) = rank_and_perm(Mat::from_fn(m, n, |i, j| a[i][j]));
    if rank == 0 {
        return (0, Vec::new(), Vec::new());
    }
    let mut cols: Vec<usize> = perm[..rank].to_vec();
    cols.sort_unstable();
    let (rank2, perm_r) = rank_and_perm(Mat::from_fn(rank, m, |i, j| a[j][cols[i]]));
    let rank = rank.min(rank2);
    let mut rows: Vec<usize> = perm_r[..rank].to_vec();
    rows.sort_unstable();
    cols.truncate(rank);
    (rank, rows, cols)
}

/// Sample values of the hidden variable used to find the generic rank (deterministic,
/// "random-looking" numbers; the rank at a generic value is the maximum over samples).
const SAMPLES: [(i64, i64); 3] = [(7919, 3371), (-5227, 1999), (3581, 7411)];

/// A maximal minor of the Dixon matrix: its rank, rows and columns, and whether the KSY
/// condition holds (the constant-monomial row is needed for that rank).
type Selection = (usize, Vec<usize>, Vec<usize>, bool);

/// Rank, maximal minor and KSY test of the Dixon matrix `d` at the [`SAMPLES`] of the hidden
/// variable (only the first when there is none), whatever the arithmetic: `sample(a, b)` gives
/// the entries at the hidden value `a / b`, `max_minor` the rank, rows and columns of a maximal
/// nonsingular submatrix. The sample of largest rank wins; the KSY condition holds there when the
/// matrix without the constant-monomial row has a lower rank.
fn select_minor<T, V: Clone>(
    d: &DixonMatrix<T>,
    has_hidden: bool,
    sample: impl Fn(i64, i64) -> Vec<Vec<V>>,
    max_minor: impl Fn(&[Vec<V>]) -> (usize, Vec<usize>, Vec<usize>),
) -> Selection {
    let const_row = d
        .row_monomials
        .iter()
        .position(|b| b.iter().all(|&k| k == 0))
        .unwrap_or(0);
    let mut best = (0, Vec::new(), Vec::new());
    let mut ksy = false;
    for (a, b) in SAMPLES {
        let num = sample(a, b);
        let sel = max_minor(&num);
        let without: Vec<Vec<V>> = num
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != const_row)
            .map(|(_, r)| r.clone())
            .collect();
        let r_without = max_minor(&without).0;
        if sel.0 > best.0 {
            ksy = r_without < sel.0;
            best = sel;
        }
        if !has_hidden {
            break;
        }
    }
    (best.0, best.1, best.2, ksy)
}

/// The resultant of the Dixon matrix `d` (entries `m` in the hidden variable) from the maximal
/// minor `selection`: refused when the matrix is zero, when a Bézout matrix (one eliminated
/// variable) is rank deficient, or when the KSY condition fails; otherwise `det` of the minor,
/// refused when that vanishes.
fn resultant_of_minor<T: Coeff>(
    d: &DixonMatrix<T>,
    m: Vec<Vec<UniPoly<T>>>,
    hidden: Option<usize>,
    selection: Selection,
    det: impl Fn(&PolyMatrix<T>) -> UniPoly<T>,
) -> Result<DixonResultant<T>, BezoutianError> {
    let (rank, rows, cols, ksy) = selection;
    let nr = m.len();
    let nc = m.first().map_or(0, |r| r.len());
    if rank == 0 {
        return Err(BezoutianError::IdenticallyVanishingResultant {
            cause: VanishingCause::ZeroMatrix { rows: nr, cols: nc },
        });
    }
    if d.eliminated.len() == 1 && rank < nr.max(nc) {
        return Err(BezoutianError::IdenticallyVanishingResultant {
            cause: VanishingCause::RankDeficientBezout {
                rows: nr,
                cols: nc,
                rank,
            },
        });
    }
    if !ksy {
        return Err(BezoutianError::KsyConditionFailed {
            rank,
            rows: nr,
            cols: nc,
        });
    }
    let sub = PolyMatrix::from_rows(
        rows.iter()
            .map(|&i| cols.iter().map(|&j| m[i][j].clone()).collect())
            .collect(),
    )?;
    let resultant = det(&sub);
    if resultant.is_zero() {
        return Err(BezoutianError::IdenticallyVanishingResultant {
            cause: VanishingCause::ZeroMinor,
        });
    }
    Ok(DixonResultant {
        resultant,
        hidden,
        dixon_size: (nr, nc),
        rank,
        rows,
        cols,
    })
}

/// Exact Dixon resultant over the rationals: the determinant (multi-modular, see
/// [`PolyMatrix::<BigRational>::det`]) of a maximal-rank submatrix of the Dixon matrix (rank
/// and minor found modulo two 62-bit primes at sample values of the hidden variable).
///
/// ```
/// use bezoutian::{dixon_resultant_exact, MultiPoly};
/// use num_rational::BigRational;
/// let q = |n: i64| BigRational::from_integer(n.into());
/// // x - a, x^2 - 1 : eliminating x leaves a^2 - 1 (up to a constant)
/// let f = MultiPoly::from_terms(2, vec![(vec![1, 0], q(1)), (vec![0, 1], q(-1))]).unwrap();
/// let g = MultiPoly::from_terms(2, vec![(vec![2, 0], q(1)), (vec![0, 0], q(-1))]).unwrap();
/// let r = dixon_resultant_exact(&[f, g], &[0]).unwrap();
/// assert_eq!(r.hidden, Some(1));
/// assert_eq!(r.resultant.degree(), Some(2));
/// assert!(r.resultant.eval(&q(1)) == q(0) && r.resultant.eval(&q(-1)) == q(0));
/// ```
///
/// # Errors
/// [`BezoutianError::IdenticallyVanishingResultant`] when the resultant vanishes
/// identically (zero Dixon matrix, or a rank-deficient Bézout matrix for one eliminated
/// variable), [`BezoutianError::KsyConditionFailed`] when the matrix is rank deficient and
/// the constant-monomial row depends on the others, and the errors of [`dixon_matrix`].
pub fn dixon_resultant_exact(
    polys: &[MultiPoly<BigRational>],
    eliminate: &[usize],
) -> Result<DixonResultant<BigRational>, BezoutianError> {
    let d = dixon_matrix(polys, eliminate)?;
    let (m, hidden) = uni_entries(&d)?;
    let selection = select_minor(
        &d,
        hidden.is_some(),
        |a, b| {
            let c = BigRational::new(a.into(), b.into());
            m.iter()
                .map(|r| r.iter().map(|p| p.eval(&c)).collect())
                .collect()
        },
        crate::modp::rational_max_minor,
    );
    resultant_of_minor(&d, m, hidden, selection, PolyMatrix::<BigRational>::det)
}

/// Numeric Dixon resultant: the maximal-rank submatrix is chosen by column-pivoted QR (faer)
/// at sample values of the hidden variable, numerical rank `|R_ii| > rank_tol |R_00|`
/// (a sensible `rank_tol` is `1e-10`: well above the `~1e-15` relative rounding of the
/// entries, well below the conditioning of small systems), and its determinant computed
/// numerically ([`PolyMatrix::<f64>::det`]).
///
/// ```
/// use bezoutian::{dixon_resultant_numeric, MultiPoly};
/// let f = MultiPoly::from_terms(2, vec![(vec![1, 0], 1.0), (vec![0, 1], -1.0)]).unwrap();
/// let g = MultiPoly::from_terms(2, vec![(vec![2, 0], 1.0), (vec![0, 0], -1.0)]).unwrap();
/// let r = dixon_resultant_numeric(&[f, g], &[0], 1e-10).unwrap();
/// assert!(r.resultant.eval(&1.0).abs() < 1e-14);
/// ```
///
/// # Errors
/// As [`dixon_resultant_exact`].
pub fn dixon_resultant_numeric(
    polys: &[MultiPoly<f64>],
    eliminate: &[usize],
    rank_tol: f64,
) -> Result<DixonResultant<f64>, BezoutianError> {
    let d = dixon_matrix(polys, eliminate)?;
    let (m, hidden) = uni_entries(&d)?;
    let selection = numeric_selection(&d, &m, hidden.is_some(), rank_tol, |p, x| {
        p.eval(&x.re).to_c64()
    });
    resultant_of_minor(&d, m, hidden, selection, PolyMatrix::<f64>::det)
}

/// Numeric rank / minor selection / KSY test at sample hidden values.
pub(crate) fn numeric_selection<T: Coeff>(
    d: &DixonMatrix<T>,
    m: &[Vec<UniPoly<T>>],
    has_hidden: bool,
    rank_tol: f64,
    eval: impl Fn(&UniPoly<T>, Complex64) -> Complex64,
) -> Selection {
    select_minor(
        d,
        has_hidden,
        |a, b| {
            let c = Complex64::new(a as f64 / b as f64, 0.0);
            m.iter()
                .map(|r| r.iter().map(|p| eval(p, c)).collect())
                .collect()
        },
        |num| numeric_max_minor(num, rank_tol),
    )
}
