//! Dixon (Cayley–Bézoutian) matrices of `n + 1` polynomials in `n` eliminated variables,
//! and the resultant as a maximal minor (Kapur–Saxena–Yang).

use crate::coeff::Coeff;
use crate::error::BezoutianError;
use crate::matrix::PolyMatrix;
use crate::multi::MultiPoly;
use crate::uni::UniPoly;
use faer::Mat;
use num_complex::Complex64;
use num_rational::BigRational;
use std::collections::{BTreeMap, HashMap};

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

fn det_multi<T: Coeff>(m: &[Vec<MultiPoly<T>>], nvars: usize) -> MultiPoly<T> {
    // Laplace expansion along rows with memoisation on the set of used columns.
    fn rec<T: Coeff>(
        m: &[Vec<MultiPoly<T>>],
        row: usize,
        used: u32,
        nvars: usize,
        memo: &mut HashMap<u32, MultiPoly<T>>,
    ) -> MultiPoly<T> {
        let n = m.len();
        if row == n {
            return MultiPoly::constant(nvars, T::one());
        }
        if let Some(v) = memo.get(&used) {
            return v.clone();
        }
        let mut acc = MultiPoly::zero(nvars);
        let mut sign_pos = true;
        for j in 0..n {
            if used & (1 << j) != 0 {
                continue;
            }
            if !m[row][j].is_zero() {
                let sub = rec(m, row + 1, used | (1 << j), nvars, memo);
                let t = &m[row][j] * &sub;
                acc = if sign_pos { &acc + &t } else { &acc - &t };
            }
            sign_pos = !sign_pos;
        }
        memo.insert(used, acc.clone());
        acc
    }
    rec(m, 0, 0, nvars, &mut HashMap::new())
}

/// Builds the Dixon matrix of `polys` (`eliminate.len() + 1` polynomials, all in the same
/// variables) eliminating the variables `eliminate`.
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
/// (at most 31 eliminated variables).
pub fn dixon_matrix<T: Coeff>(
    polys: &[MultiPoly<T>],
    eliminate: &[usize],
) -> Result<DixonMatrix<T>, BezoutianError> {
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
        if v >= nvars || eliminate[..k].contains(&v) || n > 31 {
            return Err(BezoutianError::BadVariable {
                index: v,
                detail: "eliminated variable out of range or repeated",
            });
        }
    }
    let big = nvars + n;
    let map: Vec<usize> = (0..nvars).collect();
    let mut cur: Vec<MultiPoly<T>> = polys
        .iter()
        .map(|p| p.embed(big, &map))
        .collect::<Result<_, _>>()?;
    let mut rows = vec![cur.clone()];
    for (k, &x) in eliminate.iter().enumerate() {
        let a = nvars + k;
        rows.push(cur.iter().map(|p| divided_difference(p, x, a)).collect());
        cur = cur.iter().map(|p| rename(p, x, a)).collect();
    }
    let delta = det_multi(&rows, big);
    // Floating point: the cancellation det C = Π(x_k - α_k) δ leaves rounding debris
    // (terms that cancel exactly in exact arithmetic, e.g. f(x) g(x) - g(x) f(x)); terms
    // below 1e-12 of the largest coefficient are dropped (rounding of the products is
    // ~1e-16 relative to the largest products, the margin covers their number).
    let cut = if T::EXACT {
        0.0
    } else {
        1e-12 * delta.max_coeff()
    };
    let mut table: BTreeMap<Vec<u32>, BTreeMap<Vec<u32>, MultiPoly<T>>> = BTreeMap::new();
    let mut cols_set: BTreeMap<Vec<u32>, ()> = BTreeMap::new();
    for (e, c) in delta.terms() {
        if c.magnitude() <= cut {
            continue;
        }
        let beta: Vec<u32> = eliminate.iter().map(|&v| e[v]).collect();
        let gamma: Vec<u32> = (0..n).map(|k| e[nvars + k]).collect();
        let mut param = e[..nvars].to_vec();
        for &v in eliminate {
            param[v] = 0;
        }
        cols_set.insert(gamma.clone(), ());
        table
            .entry(beta)
            .or_default()
            .entry(gamma)
            .or_insert_with(|| MultiPoly::zero(nvars))
            .add_term(param, c.clone());
    }
    // the constant monomial row/column are always listed (needed by the KSY test)
    table.entry(vec![0; n]).or_default();
    cols_set.insert(vec![0; n], ());
    let col_monomials: Vec<Vec<u32>> = cols_set.into_keys().collect();
    let mut row_monomials = Vec::new();
    let mut entries = Vec::new();
    for (beta, row) in table {
        entries.push(
            col_monomials
                .iter()
                .map(|g| {
                    row.get(g)
                        .cloned()
                        .unwrap_or_else(|| MultiPoly::zero(nvars))
                })
                .collect(),
        );
        row_monomials.push(beta);
    }
    Ok(DixonMatrix {
        eliminated: eliminate.to_vec(),
        row_monomials,
        col_monomials,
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

/// Rank of `a` without row `skip` (numeric), for the KSY test.
fn numeric_rank(a: &[Vec<Complex64>], rank_tol: f64) -> usize {
    numeric_max_minor(a, rank_tol).0
}

fn exact_max_minor(a: &[Vec<BigRational>]) -> (usize, Vec<usize>, Vec<usize>) {
    use num_traits::Zero;
    let m = a.len();
    let n = a.first().map_or(0, |r| r.len());
    let mut w: Vec<Vec<BigRational>> = a.to_vec();
    let mut rows: Vec<usize> = (0..m).collect();
    let mut cols: Vec<usize> = (0..n).collect();
    let mut r = 0;
    while r < m.min(n) {
        let Some((pi, pj)) = (r..m)
            .flat_map(|i| (r..n).map(move |j| (i, j)))
            .find(|&(i, j)| !w[i][j].is_zero())
        else {
            break;
        };
        w.swap(r, pi);
        rows.swap(r, pi);
        for row in w.iter_mut() {
            row.swap(r, pj);
        }
        cols.swap(r, pj);
        let piv = w[r][r].clone();
        for i in r + 1..m {
            if w[i][r].is_zero() {
                continue;
            }
            let f = w[i][r].clone() / piv.clone();
            for j in r..n {
                let t = w[r][j].clone() * f.clone();
                w[i][j] = w[i][j].clone() - t;
            }
        }
        r += 1;
    }
    let mut rs = rows[..r].to_vec();
    let mut cs = cols[..r].to_vec();
    rs.sort_unstable();
    cs.sort_unstable();
    (r, rs, cs)
}

/// Sample values of the hidden variable used to find the generic rank (deterministic,
/// "random-looking" numbers; the rank at a generic value is the maximum over samples).
const SAMPLES: [(i64, i64); 3] = [(7919, 3371), (-5227, 1999), (3581, 7411)];

fn check_and_build<T: Coeff>(
    d: &DixonMatrix<T>,
    m: Vec<Vec<UniPoly<T>>>,
    hidden: Option<usize>,
    rank: usize,
    rows: Vec<usize>,
    cols: Vec<usize>,
    ksy: bool,
) -> Result<(PolyMatrix<T>, DixonResultant<T>), BezoutianError> {
    let nr = m.len();
    let nc = m.first().map_or(0, |r| r.len());
    if rank == 0 {
        return Err(BezoutianError::IdenticallyVanishingResultant {
            detail: format!("the {nr}x{nc} Dixon matrix is zero"),
        });
    }
    if d.eliminated.len() == 1 && rank < nr.max(nc) {
        return Err(BezoutianError::IdenticallyVanishingResultant {
            detail: format!(
                "the {nr}x{nc} Bézout matrix has rank {rank}: the polynomials have a common factor in the eliminated variable for every value of the hidden one"
            ),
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
    let info = DixonResultant {
        resultant: UniPoly::zero(),
        hidden,
        dixon_size: (nr, nc),
        rank,
        rows,
        cols,
    };
    Ok((sub, info))
}

/// Exact Dixon resultant over the rationals: the determinant (fraction-free Bareiss) of a
/// maximal-rank submatrix of the Dixon matrix (rank found by exact elimination at sample
/// values of the hidden variable).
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
    let const_row = d
        .row_monomials
        .iter()
        .position(|b| b.iter().all(|&k| k == 0))
        .unwrap_or(0);
    let mut best = (0, Vec::new(), Vec::new());
    let mut ksy = false;
    for (a, b) in SAMPLES {
        let c = BigRational::new(a.into(), b.into());
        let num: Vec<Vec<BigRational>> = m
            .iter()
            .map(|r| r.iter().map(|p| p.eval(&c)).collect())
            .collect();
        let sel = exact_max_minor(&num);
        let without: Vec<Vec<BigRational>> = num
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != const_row)
            .map(|(_, r)| r.clone())
            .collect();
        let r_without = exact_max_minor(&without).0;
        if sel.0 > best.0 {
            ksy = r_without < sel.0;
            best = sel;
        }
        if hidden.is_none() {
            break;
        }
    }
    let (rank, rows, cols) = best;
    let (sub, mut info) = check_and_build(&d, m, hidden, rank, rows, cols, ksy)?;
    info.resultant = sub.det();
    if info.resultant.is_zero() {
        return Err(BezoutianError::IdenticallyVanishingResultant {
            detail: "the maximal minor is identically zero".into(),
        });
    }
    Ok(info)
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
    let (rank, rows, cols, ksy) = numeric_selection(&d, &m, hidden.is_some(), rank_tol, |p, x| {
        p.eval(&x.re).to_c64()
    });
    let (sub, mut info) = check_and_build(&d, m, hidden, rank, rows, cols, ksy)?;
    info.resultant = sub.det();
    if info.resultant.is_zero() {
        return Err(BezoutianError::IdenticallyVanishingResultant {
            detail: "the maximal minor is numerically zero".into(),
        });
    }
    Ok(info)
}

/// Numeric rank / minor selection / KSY test at sample hidden values.
pub(crate) fn numeric_selection<T: Coeff>(
    d: &DixonMatrix<T>,
    m: &[Vec<UniPoly<T>>],
    has_hidden: bool,
    rank_tol: f64,
    eval: impl Fn(&UniPoly<T>, Complex64) -> Complex64,
) -> (usize, Vec<usize>, Vec<usize>, bool) {
    let const_row = d
        .row_monomials
        .iter()
        .position(|b| b.iter().all(|&k| k == 0))
        .unwrap_or(0);
    let mut best = (0, Vec::new(), Vec::new());
    let mut ksy = false;
    for (a, b) in SAMPLES {
        let c = Complex64::new(a as f64 / b as f64, 0.0);
        let num: Vec<Vec<Complex64>> = m
            .iter()
            .map(|r| r.iter().map(|p| eval(p, c)).collect())
            .collect();
        let sel = numeric_max_minor(&num, rank_tol);
        let without: Vec<Vec<Complex64>> = num
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != const_row)
            .map(|(_, r)| r.clone())
            .collect();
        let r_without = numeric_rank(&without, rank_tol);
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

/// Dixon matrix in the hidden variable as a rectangular array of [`UniPoly`] plus the
/// selected maximal minor (crate-internal helper of the solver).
pub(crate) fn numeric_dixon_minor(
    polys: &[MultiPoly<Complex64>],
    eliminate: &[usize],
    rank_tol: f64,
) -> Result<(PolyMatrix<Complex64>, Option<usize>), BezoutianError> {
    let d = dixon_matrix(polys, eliminate)?;
    let (m, hidden) = uni_entries(&d)?;
    let (rank, rows, cols, ksy) =
        numeric_selection(&d, &m, hidden.is_some(), rank_tol, |p, x| p.eval(&x));
    let (sub, _) = check_and_build(&d, m, hidden, rank, rows, cols, ksy)?;
    Ok((sub, hidden))
}
