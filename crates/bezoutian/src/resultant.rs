//! Sylvester and Cayley–Bézout matrices of two polynomials in an eliminated variable.

use crate::coeff::Coeff;
use crate::matrix::PolyMatrix;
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
    fn resultant_vanishes_at_common_root() {
        // f = y - x, g = y^2 - 4 : common root when x = ±2
        let f = [up(&[0, -1]), up(&[1])];
        let g = [up(&[-4]), up(&[]), up(&[1])];
        let r = cayley_bezout_matrix(&f, &g).det();
        assert!(r.eval(&q(2)).is_zero() && r.eval(&q(-2)).is_zero());
        assert!(!r.eval(&q(1)).is_zero());
    }
}
