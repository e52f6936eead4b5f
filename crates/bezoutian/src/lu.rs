//! The crate's one dense LU: `P A = L U` with partial (row) pivoting, for the small complex
//! systems of Newton steps, determinants, inverse iteration and singularity tests.
//!
//! The matrices here are small (a Jacobian of at most 15 unknowns, a pencil slice of a few
//! hundred rows evaluated once), and several callers need what faer's `PartialPivLu` does not
//! expose directly: the pivots themselves (a cheap singularity estimate), a determinant with its
//! sign, or pivots lifted to a floor so that inverse iteration on an exactly singular matrix
//! still runs (the standard trick: the solution is then dominated by the kernel direction).

use num_complex::Complex64;

/// `P A = L U` of a square complex matrix, row-major, `L` unit lower (below the diagonal of
/// `lu`), `U` on and above it.
#[derive(Clone, Debug)]
pub(crate) struct Lu {
    n: usize,
    lu: Vec<Complex64>,
    /// `perm[i]`: the row of `A` that became row `i`.
    perm: Vec<usize>,
    /// `true` when an odd number of row swaps was made.
    odd: bool,
    /// `|U_ii|` before any lifting.
    pivots: Vec<f64>,
}

impl Lu {
    /// Factors the row-major `n x n` matrix `a`; pivots of modulus below `floor` are replaced
    /// by `floor` (pass `0.0` for a plain factorisation, in which a zero pivot stays zero and
    /// [`Lu::solve`] then returns `None`).
    pub(crate) fn new(mut a: Vec<Complex64>, n: usize, floor: f64) -> Self {
        debug_assert_eq!(a.len(), n * n);
        let mut perm: Vec<usize> = (0..n).collect();
        let mut odd = false;
        let mut pivots = Vec::with_capacity(n);
        for c in 0..n {
            let p = (c..n)
                .max_by(|&x, &y| a[x * n + c].norm().total_cmp(&a[y * n + c].norm()))
                .unwrap_or(c);
            if p != c {
                for j in 0..n {
                    a.swap(c * n + j, p * n + j);
                }
                perm.swap(c, p);
                odd = !odd;
            }
            pivots.push(a[c * n + c].norm());
            if a[c * n + c].norm() < floor {
                a[c * n + c] = Complex64::new(floor, 0.0);
            }
            let piv = a[c * n + c];
            if piv.norm() == 0.0 {
                continue;
            }
            for i in c + 1..n {
                let f = a[i * n + c] / piv;
                a[i * n + c] = f;
                if f.norm() == 0.0 {
                    continue;
                }
                for j in c + 1..n {
                    let t = a[c * n + j];
                    a[i * n + j] -= f * t;
                }
            }
        }
        Lu {
            n,
            lu: a,
            perm,
            odd,
            pivots,
        }
    }

    /// `x` with `A x = b`; `None` when a pivot is exactly zero or the result is not finite.
    pub(crate) fn solve(&self, b: &[Complex64]) -> Option<Vec<Complex64>> {
        let n = self.n;
        let lu = &self.lu;
        let mut y: Vec<Complex64> = self.perm.iter().map(|&p| b[p]).collect();
        for i in 0..n {
            for j in 0..i {
                let t = lu[i * n + j] * y[j];
                y[i] -= t;
            }
        }
        for i in (0..n).rev() {
            for j in i + 1..n {
                let t = lu[i * n + j] * y[j];
                y[i] -= t;
            }
            let d = lu[i * n + i];
            if d.norm() == 0.0 {
                return None;
            }
            y[i] /= d;
        }
        y.iter()
            .all(|z| z.re.is_finite() && z.im.is_finite())
            .then_some(y)
    }

    /// `det A` (from the unlifted factorisation; zero if a pivot was zero).
    pub(crate) fn det(&self) -> Complex64 {
        let n = self.n;
        let mut d = Complex64::new(if self.odd { -1.0 } else { 1.0 }, 0.0);
        for i in 0..n {
            if self.pivots[i] == 0.0 {
                return Complex64::new(0.0, 0.0);
            }
            d *= self.lu[i * n + i];
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    fn c(re: f64) -> Complex64 {
        Complex64::new(re, 0.0)
    }
    #[test]
    fn solves_and_determinant_with_pivoting() {
        // [[0, 2], [3, 1]]: needs a row swap; det = -6
        let lu = Lu::new(vec![c(0.0), c(2.0), c(3.0), c(1.0)], 2, 0.0);
        assert!((lu.det() - c(-6.0)).norm() < 1e-15);
        let x = lu.solve(&[c(4.0), c(5.0)]).unwrap();
        assert!((x[0] - c(1.0)).norm() < 1e-15 && (x[1] - c(2.0)).norm() < 1e-15);
    }
    #[test]
    fn singular_matrix() {
        let lu = Lu::new(vec![c(1.0), c(2.0), c(2.0), c(4.0)], 2, 0.0);
        assert_eq!(lu.det(), c(0.0));
        assert!(lu.solve(&[c(1.0), c(1.0)]).is_none());
        // lifted pivots: inverse iteration gives the kernel direction (2, -1)
        let lifted = Lu::new(vec![c(1.0), c(2.0), c(2.0), c(4.0)], 2, 1e-14);
        let v = lifted.solve(&[c(1.0), c(0.3)]).unwrap();
        assert!((v[0] / v[1] - c(-2.0)).norm() < 1e-9, "{v:?}");
    }
}
