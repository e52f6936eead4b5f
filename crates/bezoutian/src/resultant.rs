//! Sylvester and Cayley–Bézout matrices of two polynomials in an eliminated variable.

use crate::coeff::Coeff;
use crate::error::BezoutianError;
use crate::matrix::{PolyDet, PolyMatrix};
use crate::multi::MultiPoly;
use crate::uni::UniPoly;

fn trimmed<T: Coeff>(f: &[UniPoly<T>]) -> &[UniPoly<T>] {
    let mut n = f.len();
    while n > 0 && f[n - 1].is_zero() {
        n -= 1;
    }
    &f[..n]
}

/// Cayley–Bézout matrix of `f = sum_i f_i(x) y^i` and `g = sum_j g_j(x) y^j`
/// (slices in ascending powers of the eliminated variable `y`; entries polynomials in the
/// hidden variable `x`).
///
/// With `n = max(deg_y f, deg_y g)`, the Bézoutian
/// `(f(y) g(z) - f(z) g(y)) / (y - z) = sum_{i,j<n} B_ij y^i z^j`
/// gives the symmetric `n x n` matrix `B`; `det B = ± lc · Res_y(f, g)` (exactly the
/// resultant up to sign when both have degree `n`), so it vanishes at every `x` where
/// `f` and `g` have a common root `y`, and `B(x) (1, y, .., y^{n-1})ᵀ = 0` there.
/// Trailing zero coefficients are ignored; if both are constant in `y` the matrix is 0x0.
///
/// ```
/// use bezoutian::{cayley_bezout_matrix, UniPoly};
/// // f = y^2 - x, g = y - 1 : common root iff x = 1
/// let f = [UniPoly::new(vec![0.0, -1.0]), UniPoly::zero(), UniPoly::constant(1.0)];
/// let g = [UniPoly::constant(-1.0), UniPoly::constant(1.0)];
/// let b = cayley_bezout_matrix(&f, &g);
/// assert_eq!(b.size(), 2);
/// let d = b.det();
/// assert_eq!(d.eval(&1.0), 0.0);
/// assert_eq!(d.degree(), Some(1));
/// ```
pub fn cayley_bezout_matrix<T: Coeff>(f: &[UniPoly<T>], g: &[UniPoly<T>]) -> PolyMatrix<T> {
    let f = trimmed(f);
    let g = trimmed(g);
    let n = f.len().max(g.len()).saturating_sub(1);
    let mut b = PolyMatrix::zeros(n);
    let zero = UniPoly::zero();
    let fa = |a: usize| f.get(a).unwrap_or(&zero);
    let gb = |a: usize| g.get(a).unwrap_or(&zero);
    for a in 1..=n {
        for c in 0..a {
            // (f_a g_c - f_c g_a)(y^a z^c - y^c z^a)/(y - z)
            //   = (f_a g_c - f_c g_a) sum_{k=0}^{a-c-1} y^{c+k} z^{a-1-k}
            let coef = fa(a) * gb(c) - fa(c) * gb(a);
            if coef.is_zero() {
                continue;
            }
            for k in 0..a - c {
                let e = b.get_mut(c + k, a - 1 - k);
                *e = &*e + &coef;
            }
        }
    }
    b
}

/// Sylvester matrix of `f` (degree `m` in `y`) and `g` (degree `n`), size `m + n`:
/// `n` shifted rows of `f`'s coefficients followed by `m` shifted rows of `g`'s, in
/// descending powers of `y`; its determinant is `Res_y(f, g)` exactly.
///
/// ```
/// use bezoutian::{sylvester_matrix, UniPoly};
/// let f = [UniPoly::new(vec![0.0, -1.0]), UniPoly::zero(), UniPoly::constant(1.0)];
/// let g = [UniPoly::constant(-1.0), UniPoly::constant(1.0)];
/// let s = sylvester_matrix(&f, &g);
/// assert_eq!(s.size(), 3);
/// assert_eq!(s.det().coeffs(), &[1.0, -1.0]); // Res = 1 - x
/// ```
pub fn sylvester_matrix<T: Coeff>(f: &[UniPoly<T>], g: &[UniPoly<T>]) -> PolyMatrix<T> {
    let f = trimmed(f);
    let g = trimmed(g);
    let m = f.len().saturating_sub(1);
    let n = g.len().saturating_sub(1);
    let size = m + n;
    let mut s = PolyMatrix::zeros(size);
    for i in 0..n {
        for j in 0..=m {
            *s.get_mut(i, i + j) = f[m - j].clone();
        }
    }
    for i in 0..m {
        for j in 0..=n {
            *s.get_mut(n + i, i + j) = g[n - j].clone();
        }
    }
    s
}

/// The resultant `Res_var(f, g)` of two multivariate polynomials: the determinant of their
/// Sylvester matrix in the variable `var`, a polynomial in the other variables (same
/// `nvars`, `var` absent). It vanishes exactly where `f` and `g`, as polynomials in `var`,
/// have a common root or both leading coefficients vanish.
///
/// The Sylvester entries are polynomials in the other variables; they are mapped to one
/// variable `t` by the Kronecker substitution `x_v = t^{w_v}`, `w_v = prod_{u < v} (D_u + 1)`
/// with `D_v = deg_var(g) deg_v(f) + deg_var(f) deg_v(g)` bounding the resultant's degree in
/// `x_v` (so the substitution is one-to-one on its monomials), and the univariate determinant
/// is computed with `prod (D_v + 1)` evaluations: exactly over the rationals (multi-modular,
/// [`PolyMatrix::<BigRational>::det`](crate::PolyMatrix)), numerically at roots of unity over
/// `f64` and complex numbers. Conventions: `Res(c, g) = c^{deg g}` for `f = c` free of `var`,
/// `Res(0, g) = 0`, and 1 when both are free of `var`.
///
/// ```
/// use bezoutian::{parse_system_with, resultant};
/// // x^2 + y^2 - 1 and x - y: eliminating x leaves 2 y^2 - 1
/// let p = parse_system_with(&["x", "y"], "x^2 + y^2 - 1\nx - y").unwrap();
/// let r = resultant(&p[0], &p[1], 0).unwrap();
/// assert_eq!(r.display_with(&["x", "y"]).to_string(), "2*y^2 - 1");
/// // three variables: Res_z(z^2 - x y, z - x - y) = (x + y)^2 - x y
/// let q = parse_system_with(&["x", "y", "z"], "z^2 - x*y\nz - x - y").unwrap();
/// let r = resultant(&q[0], &q[1], 2).unwrap();
/// assert_eq!(r.display_with(&["x", "y", "z"]).to_string(), "x^2 + x*y + y^2");
/// ```
///
/// # Errors
/// [`BezoutianError::BadVariable`] if `var` is out of range,
/// [`BezoutianError::DimensionMismatch`] if `f` and `g` have different variable counts,
/// [`BezoutianError::WorkBudgetExceeded`] is not used: the cost is the Sylvester size cubed
/// times `prod (D_v + 1)`.
pub fn resultant<T: PolyDet>(
    f: &MultiPoly<T>,
    g: &MultiPoly<T>,
    var: usize,
) -> Result<MultiPoly<T>, BezoutianError> {
    let nvars = f.nvars();
    if g.nvars() != nvars {
        return Err(BezoutianError::DimensionMismatch {
            what: "variable count of the two polynomials",
            expected: nvars,
            found: g.nvars(),
        });
    }
    if var >= nvars {
        return Err(BezoutianError::BadVariable {
            index: var,
            detail: "resultant variable out of range",
        });
    }
    if f.is_zero() || g.is_zero() {
        return Ok(MultiPoly::zero(nvars));
    }
    let fc = f.as_univariate_in(var)?;
    let gc = g.as_univariate_in(var)?;
    let (m, n) = (fc.len() - 1, gc.len() - 1);
    // degree bounds of the resultant in the other variables, and the Kronecker weights
    let deg =
        |c: &[MultiPoly<T>], v: usize| c.iter().filter_map(|p| p.degree_in(v)).max().unwrap_or(0);
    let mut weights = vec![0u64; nvars];
    let mut radix = vec![0u64; nvars];
    let mut w: u64 = 1;
    for v in (0..nvars).filter(|&v| v != var) {
        let d = n as u64 * u64::from(deg(&fc, v)) + m as u64 * u64::from(deg(&gc, v));
        weights[v] = w;
        radix[v] = d + 1;
        w = w.checked_mul(d + 1).ok_or(BezoutianError::BadVariable {
            index: v,
            detail: "resultant degrees too large for the Kronecker substitution",
        })?;
    }
    let total = usize::try_from(w).map_err(|_| BezoutianError::BadVariable {
        index: var,
        detail: "resultant degrees too large for the Kronecker substitution",
    })?;
    let kron = |p: &MultiPoly<T>| -> UniPoly<T> {
        let mut c: Vec<T> = Vec::new();
        for (e, a) in p.terms() {
            let k: u64 = e
                .iter()
                .zip(&weights)
                .map(|(&x, &wv)| u64::from(x) * wv)
                .sum();
            let k = k as usize;
            if c.len() <= k {
                c.resize(k + 1, T::zero());
            }
            c[k] = c[k].clone() + a.clone();
        }
        UniPoly::new(c)
    };
    let fu: Vec<UniPoly<T>> = fc.iter().map(kron).collect();
    let gu: Vec<UniPoly<T>> = gc.iter().map(kron).collect();
    let det = sylvester_matrix(&fu, &gu).det_with_degree_bound(Some(total));
    // decode t^k -> prod x_v^{e_v} (mixed radix)
    let mut out = MultiPoly::zero(nvars);
    for (k, c) in det.coeffs().iter().enumerate() {
        if c.is_zero() || k >= total {
            continue;
        }
        let mut rest = k as u64;
        let mut e = vec![0u32; nvars];
        for v in (0..nvars).filter(|&v| v != var) {
            e[v] = (rest % radix[v]) as u32;
            rest /= radix[v];
        }
        out.add_term(e, c.clone());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;
    use num_traits::Zero;
    fn q(n: i64) -> BigRational {
        BigRational::from_integer(n.into())
    }
    fn up(v: &[i64]) -> UniPoly<BigRational> {
        UniPoly::new(v.iter().map(|&x| q(x)).collect())
    }
    #[test]
    fn bezout_and_sylvester_agree_up_to_sign() {
        // f = (x+1) y^2 + (x^2 - 3) y + 2, g = (2x - 1) y^2 + y + x^2  (both degree 2 in y)
        let f = [up(&[2]), up(&[-3, 0, 1]), up(&[1, 1])];
        let g = [up(&[0, 0, 1]), up(&[1]), up(&[-1, 2])];
        let b = cayley_bezout_matrix(&f, &g).det();
        let s = sylvester_matrix(&f, &g).det();
        assert!(b == s || b == -s.clone(), "{b} vs {s}");
        assert_eq!(s.degree(), Some(7));
        // symmetric
        let bm = cayley_bezout_matrix(&f, &g);
        assert_eq!(bm.get(0, 1), bm.get(1, 0));
    }
    #[test]
    fn multivariate_resultant_exact_and_numeric() {
        // f = x y z - 1, g = x + y + z - 3 eliminating z: x y (3 - x - y) - 1
        let t = |e: [u32; 3], c: i64| (e.to_vec(), q(c));
        let f = MultiPoly::from_terms(3, vec![t([1, 1, 1], 1), t([0, 0, 0], -1)]).unwrap();
        let g = MultiPoly::from_terms(
            3,
            vec![
                t([1, 0, 0], 1),
                t([0, 1, 0], 1),
                t([0, 0, 1], 1),
                t([0, 0, 0], -3),
            ],
        )
        .unwrap();
        let r = resultant(&f, &g, 2).unwrap();
        let want = MultiPoly::from_terms(
            3,
            vec![
                t([1, 1, 0], 3),
                t([2, 1, 0], -1),
                t([1, 2, 0], -1),
                t([0, 0, 0], -1),
            ],
        )
        .unwrap();
        assert!(r == want || r == -want.clone(), "{r}");
        let rf = resultant(
            &f.map(|c| crate::Coeff::to_c64(c).re),
            &g.map(|c| crate::Coeff::to_c64(c).re),
            2,
        )
        .unwrap();
        for (e, c) in want.terms() {
            let got = rf
                .terms()
                .find(|(f, _)| *f == e)
                .map_or(0.0, |(_, v)| v.abs());
            assert!(
                (got - crate::Coeff::to_c64(c).re.abs()).abs() < 1e-12,
                "{rf}"
            );
        }
        // conventions
        let c = MultiPoly::constant(3, q(2));
        assert_eq!(resultant(&c, &g, 2).unwrap(), MultiPoly::constant(3, q(2)));
        assert!(resultant(&MultiPoly::zero(3), &g, 2).unwrap().is_zero());
        assert!(resultant(&f, &g, 3).is_err());
    }
    #[test]
    fn resultant_vanishes_at_common_root() {
        // f = y - x, g = y^2 - 4 : common root when x = ±2
        let f = [up(&[0, -1]), up(&[1])];
        let g = [up(&[-4]), up(&[]), up(&[1])];
        let r = cayley_bezout_matrix(&f, &g).det();
        assert!(r.eval(&q(2)).is_zero() && r.eval(&q(-2)).is_zero());
        assert!(!r.eval(&q(1)).is_zero());
    }
}
