//! Square matrices of univariate polynomials and their determinants.

use crate::coeff::Coeff;
use crate::error::BezoutianError;
use crate::lu::Lu;
use crate::uni::UniPoly;
use num_complex::Complex64;
use num_rational::BigRational;

/// A square matrix whose entries are [`UniPoly`] in one (hidden) variable, row-major.
///
/// ```
/// use bezoutian::{PolyMatrix, UniPoly};
/// let x = UniPoly::new(vec![0.0, 1.0]);
/// let one = UniPoly::constant(1.0);
/// let m = PolyMatrix::from_rows(vec![vec![x.clone(), one.clone()], vec![one, x]]).unwrap();
/// assert_eq!(m.det().coeffs(), &[-1.0, 0.0, 1.0]); // x^2 - 1
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct PolyMatrix<T> {
    n: usize,
    entries: Vec<UniPoly<T>>,
}

impl<T: Coeff> PolyMatrix<T> {
    /// The `n x n` zero matrix.
    ///
    /// ```
    /// # use bezoutian::PolyMatrix;
    /// assert_eq!(PolyMatrix::<f64>::zeros(3).size(), 3);
    /// ```
    pub fn zeros(n: usize) -> Self {
        PolyMatrix {
            n,
            entries: vec![UniPoly::zero(); n * n],
        }
    }
    /// Builds the matrix from its rows.
    ///
    /// ```
    /// # use bezoutian::{PolyMatrix, UniPoly};
    /// assert!(PolyMatrix::from_rows(vec![vec![UniPoly::constant(1.0)], vec![]]).is_err());
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::DimensionMismatch`] if a row's length differs from the number of rows.
    pub fn from_rows(rows: Vec<Vec<UniPoly<T>>>) -> Result<Self, BezoutianError> {
        let n = rows.len();
        let mut entries = Vec::with_capacity(n * n);
        for r in rows {
            if r.len() != n {
                return Err(BezoutianError::DimensionMismatch {
                    what: "polynomial matrix row length",
                    expected: n,
                    found: r.len(),
                });
            }
            entries.extend(r);
        }
        Ok(PolyMatrix { n, entries })
    }
    /// Number of rows (= columns).
    ///
    /// ```
    /// # use bezoutian::PolyMatrix;
    /// assert_eq!(PolyMatrix::<f64>::zeros(2).size(), 2);
    /// ```
    pub fn size(&self) -> usize {
        self.n
    }
    /// Entry `(i, j)`; panics if out of range (indices are the caller's, not user input).
    ///
    /// ```
    /// # use bezoutian::PolyMatrix;
    /// assert!(PolyMatrix::<f64>::zeros(2).get(1, 1).is_zero());
    /// ```
    pub fn get(&self, i: usize, j: usize) -> &UniPoly<T> {
        &self.entries[i * self.n + j]
    }
    /// Mutable entry `(i, j)`.
    ///
    /// ```
    /// # use bezoutian::{PolyMatrix, UniPoly};
    /// let mut m = PolyMatrix::<f64>::zeros(1);
    /// *m.get_mut(0, 0) = UniPoly::constant(2.0);
    /// assert_eq!(m.det().coeffs(), &[2.0]);
    /// ```
    pub fn get_mut(&mut self, i: usize, j: usize) -> &mut UniPoly<T> {
        &mut self.entries[i * self.n + j]
    }
    /// Largest entry degree (`None` if the matrix is zero).
    ///
    /// ```
    /// # use bezoutian::{PolyMatrix, UniPoly};
    /// let m = PolyMatrix::from_rows(vec![vec![UniPoly::new(vec![0.0, 0.0, 1.0])]]).unwrap();
    /// assert_eq!(m.max_degree(), Some(2));
    /// ```
    pub fn max_degree(&self) -> Option<usize> {
        self.entries.iter().filter_map(|e| e.degree()).max()
    }
    /// The numeric matrix `M(x)` (row-major).
    ///
    /// ```
    /// # use bezoutian::{PolyMatrix, UniPoly};
    /// let m = PolyMatrix::from_rows(vec![vec![UniPoly::new(vec![1.0, 1.0])]]).unwrap();
    /// assert_eq!(m.eval(&2.0), vec![3.0]);
    /// ```
    pub fn eval(&self, x: &T) -> Vec<T> {
        self.entries.iter().map(|e| e.eval(x)).collect()
    }
    /// The coefficient matrices `M_k` of `M(x) = sum_k M_k x^k`, `k = 0..=max_degree`,
    /// each row-major (empty if the matrix is zero).
    ///
    /// ```
    /// # use bezoutian::{PolyMatrix, UniPoly};
    /// let m = PolyMatrix::from_rows(vec![vec![UniPoly::new(vec![1.0, 2.0])]]).unwrap();
    /// assert_eq!(m.coefficient_matrices(), vec![vec![1.0], vec![2.0]]);
    /// ```
    pub fn coefficient_matrices(&self) -> Vec<Vec<T>> {
        let Some(d) = self.max_degree() else {
            return Vec::new();
        };
        (0..=d)
            .map(|k| self.entries.iter().map(|e| e.coeff(k)).collect())
            .collect()
    }
    /// Converts every coefficient with `f`.
    ///
    /// ```
    /// # use bezoutian::{PolyMatrix, UniPoly};
    /// let m = PolyMatrix::from_rows(vec![vec![UniPoly::new(vec![1.0, 2.0])]]).unwrap();
    /// let c = m.map(|x| num_complex::Complex64::new(*x, 0.0));
    /// assert_eq!(c.size(), 1);
    /// ```
    pub fn map<U: Coeff>(&self, f: impl Fn(&T) -> U + Copy) -> PolyMatrix<U> {
        PolyMatrix {
            n: self.n,
            entries: self.entries.iter().map(|e| e.map(f)).collect(),
        }
    }
    /// Fraction-free Bareiss determinant over the polynomial ring: every division is exact.
    /// Use it with exact coefficients; over floats it is correct algebra but can lose
    /// accuracy through cancellation (prefer [`PolyMatrix::<f64>::det`]).
    ///
    /// ```
    /// # use bezoutian::{PolyMatrix, UniPoly};
    /// use num_rational::BigRational;
    /// let q = |n: i64| BigRational::from_integer(n.into());
    /// let x = UniPoly::new(vec![q(0), q(1)]);
    /// let m = PolyMatrix::from_rows(vec![
    ///     vec![x.clone(), UniPoly::constant(q(1)), UniPoly::zero()],
    ///     vec![UniPoly::constant(q(1)), x.clone(), UniPoly::constant(q(1))],
    ///     vec![UniPoly::zero(), UniPoly::constant(q(1)), x.clone()]]).unwrap();
    /// // x^3 - 2x
    /// assert_eq!(m.det_bareiss().unwrap().coeffs(), &[q(0), q(-2), q(0), q(1)]);
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::InexactDivision`] can only occur with floating-point coefficients
    /// (rounding breaks the exactness of the Bareiss quotients).
    pub fn det_bareiss(&self) -> Result<UniPoly<T>, BezoutianError> {
        let n = self.n;
        if n == 0 {
            return Ok(UniPoly::constant(T::one()));
        }
        let mut a: Vec<UniPoly<T>> = self.entries.clone();
        let mut prev = UniPoly::constant(T::one());
        let mut sign_neg = false;
        for k in 0..n - 1 {
            // pivot: the non-zero entry of lowest degree in column k (keeps degrees small)
            let piv = (k..n)
                .filter(|&i| !a[i * n + k].is_zero())
                .min_by_key(|&i| a[i * n + k].degree());
            let Some(p) = piv else {
                return Ok(UniPoly::zero());
            };
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
                sign_neg = !sign_neg;
            }
            for i in k + 1..n {
                for j in k + 1..n {
                    let num = &a[k * n + k] * &a[i * n + j] - &a[i * n + k] * &a[k * n + j];
                    a[i * n + j] = num.exact_div(&prev)?;
                }
                a[i * n + k] = UniPoly::zero();
            }
            prev = a[k * n + k].clone();
        }
        let d = a[n * n - 1].clone();
        Ok(if sign_neg { -d } else { d })
    }
}

impl PolyMatrix<BigRational> {
    /// Exact determinant, multi-modular: the rows made integral, `det` modulo 62-bit primes
    /// by evaluation at `D + 1` points (`D` the degree bound from the row and column degrees),
    /// Gaussian elimination and interpolation in each prime field, then the Chinese remainder
    /// theorem with as many primes as Hadamard's bound on the coefficients needs. No step is
    /// probabilistic. A 16x16 Sylvester matrix of two degree-8 polynomials with degree-8
    /// coefficients takes milliseconds (docs/bezoutian.md), where fraction-free elimination on
    /// rational polynomials ([`PolyMatrix::det_bareiss`]) took 38 s.
    ///
    /// ```
    /// # use bezoutian::{PolyMatrix, UniPoly};
    /// use num_rational::BigRational;
    /// let q = |n: i64, d: i64| BigRational::new(n.into(), d.into());
    /// let m = PolyMatrix::from_rows(vec![
    ///     vec![UniPoly::new(vec![q(1, 2), q(1, 1)]), UniPoly::constant(q(1, 3))],
    ///     vec![UniPoly::constant(q(3, 1)), UniPoly::new(vec![q(0, 1), q(2, 1)])]]).unwrap();
    /// // (1/2 + x) 2x - 1 = -1 + x + 2x^2
    /// assert_eq!(m.det().coeffs(), &[q(-1, 1), q(1, 1), q(2, 1)]);
    /// ```
    pub fn det(&self) -> UniPoly<BigRational> {
        self.det_with_degree_bound(None)
    }
}

impl PolyMatrix<f64> {
    /// Numeric determinant polynomial.
    ///
    /// For `n <= 3` by exact algebra on the entries (cofactor expansion: products and sums
    /// of the coefficient polynomials, no cancellation control needed). For larger `n` by
    /// evaluation–interpolation: `det M(ω^k)` at `D + 1` roots of unity (`D` = sum of the
    /// row degrees bounds the degree) by partially pivoted complex LU, then an inverse DFT.
    /// Interpolated coefficients below `8 (D+1) eps max_k |det M(ω^k)|` — the rounding
    /// level of the evaluations — are set to zero, so the degree is not inflated by noise.
    ///
    /// ```
    /// # use bezoutian::{PolyMatrix, UniPoly};
    /// let x = UniPoly::new(vec![0.0, 1.0]);
    /// let e = |i: usize, j: usize| if i == j { x.clone() } else { UniPoly::constant(0.5) };
    /// let m = PolyMatrix::from_rows((0..4).map(|i| (0..4).map(|j| e(i, j)).collect()).collect()).unwrap();
    /// let d = m.det();
    /// assert_eq!(d.degree(), Some(4));
    /// assert!((d.eval(&1.5) - 1.0 * 1.0 * 1.0 * 3.0).abs() < 1e-12); // eigenvalues of I + 0.5 (J - I) shifted
    /// ```
    pub fn det(&self) -> UniPoly<f64> {
        self.det_with_degree_bound(None)
    }
}

impl PolyMatrix<Complex64> {
    /// Numeric determinant polynomial (as for `PolyMatrix<f64>`).
    ///
    /// ```
    /// # use bezoutian::{PolyMatrix, UniPoly};
    /// use num_complex::Complex64 as C;
    /// let m = PolyMatrix::from_rows(vec![vec![UniPoly::new(vec![C::new(0.0, 1.0), C::new(1.0, 0.0)])]]).unwrap();
    /// assert_eq!(m.det().coeffs(), &[C::new(0.0, 1.0), C::new(1.0, 0.0)]);
    /// ```
    pub fn det(&self) -> UniPoly<Complex64> {
        self.det_with_degree_bound(None)
    }
}

/// Coefficient types whose polynomial matrices have a determinant here: exact (multi-modular)
/// for [`BigRational`], numeric (evaluation at roots of unity) for `f64` and [`Complex64`].
/// Sealed.
pub trait PolyDet: Coeff + sealed::Sealed {
    /// `det m`, knowing (when `Some`) that its degree is below `bound`: then `bound`
    /// evaluations suffice whatever the entries' degrees (used by the Kronecker substitution
    /// of [`crate::resultant`]).
    fn poly_det(m: &PolyMatrix<Self>, bound: Option<usize>) -> UniPoly<Self>;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for num_complex::Complex64 {}
    impl Sealed for num_rational::BigRational {}
}

impl PolyDet for BigRational {
    fn poly_det(m: &PolyMatrix<Self>, bound: Option<usize>) -> UniPoly<Self> {
        let e: Vec<Vec<BigRational>> = m.entries.iter().map(|p| p.coeffs().to_vec()).collect();
        UniPoly::new(crate::modp::rational_poly_det(&e, m.n, bound))
    }
}

impl PolyDet for f64 {
    fn poly_det(m: &PolyMatrix<Self>, bound: Option<usize>) -> UniPoly<Self> {
        if m.n <= 3 {
            return cofactor_det(m);
        }
        let c = m.map(|x| Complex64::new(*x, 0.0));
        let d = interpolated_det(&c, bound);
        UniPoly::new(d.iter().map(|z| z.re).collect())
    }
}

impl PolyDet for Complex64 {
    fn poly_det(m: &PolyMatrix<Self>, bound: Option<usize>) -> UniPoly<Self> {
        if m.n <= 3 {
            return cofactor_det(m);
        }
        UniPoly::new(interpolated_det(m, bound))
    }
}

impl<T: PolyDet> PolyMatrix<T> {
    /// The determinant ([`PolyDet::poly_det`]) when its degree is known to be below `bound`.
    pub(crate) fn det_with_degree_bound(&self, bound: Option<usize>) -> UniPoly<T> {
        T::poly_det(self, bound)
    }
}

fn cofactor_det<T: Coeff>(m: &PolyMatrix<T>) -> UniPoly<T> {
    let g = |i, j| m.get(i, j);
    match m.n {
        0 => UniPoly::constant(T::one()),
        1 => g(0, 0).clone(),
        2 => g(0, 0) * g(1, 1) - g(0, 1) * g(1, 0),
        _ => {
            let m0 = g(1, 1) * g(2, 2) - g(1, 2) * g(2, 1);
            let m1 = g(1, 0) * g(2, 2) - g(1, 2) * g(2, 0);
            let m2 = g(1, 0) * g(2, 1) - g(1, 1) * g(2, 0);
            g(0, 0) * m0 - g(0, 1) * m1 + g(0, 2) * m2
        }
    }
}

fn interpolated_det(m: &PolyMatrix<Complex64>, known: Option<usize>) -> Vec<Complex64> {
    let n = m.n;
    let bound: usize = (0..n)
        .map(|i| {
            (0..n)
                .filter_map(|j| m.get(i, j).degree())
                .max()
                .unwrap_or(0)
        })
        .sum();
    let npts = known.map_or(bound + 1, |k| k.min(bound + 1)).max(1);
    let mut vals = Vec::with_capacity(npts);
    for k in 0..npts {
        let w = Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * k as f64 / npts as f64);
        vals.push(Lu::new(m.eval(&w), n, 0.0).det());
    }
    let vmax = vals.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let thresh = 8.0 * npts as f64 * f64::EPSILON * vmax;
    (0..npts)
        .map(|j| {
            let mut s = Complex64::new(0.0, 0.0);
            for (k, v) in vals.iter().enumerate() {
                let ang = -2.0 * std::f64::consts::PI * ((j * k) % npts) as f64 / npts as f64;
                s += v * Complex64::from_polar(1.0, ang);
            }
            let c = s / npts as f64;
            let re = if c.re.abs() <= thresh { 0.0 } else { c.re };
            let im = if c.im.abs() <= thresh { 0.0 } else { c.im };
            Complex64::new(re, im)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    fn rat(n: i64) -> BigRational {
        BigRational::from_integer(n.into())
    }
    #[test]
    fn numeric_and_exact_determinants_agree_5x5() {
        // entries (i + 2j + 1) + (i*j - 2) x + (i == j) x^2
        let e = |i: i64, j: i64| vec![i + 2 * j + 1, i * j - 2, if i == j { 1 } else { 0 }];
        let rows_q: Vec<Vec<UniPoly<BigRational>>> = (0..5)
            .map(|i| {
                (0..5)
                    .map(|j| UniPoly::new(e(i, j).into_iter().map(rat).collect()))
                    .collect()
            })
            .collect();
        let rows_f: Vec<Vec<UniPoly<f64>>> = (0..5)
            .map(|i| {
                (0..5)
                    .map(|j| UniPoly::new(e(i, j).into_iter().map(|v| v as f64).collect()))
                    .collect()
            })
            .collect();
        let dq = PolyMatrix::from_rows(rows_q).unwrap().det();
        let df = PolyMatrix::from_rows(rows_f).unwrap().det();
        assert_eq!(dq.degree(), df.degree());
        let scale = df.coeffs().iter().fold(0.0f64, |a, c| a.max(c.abs()));
        for (a, b) in dq.coeffs().iter().zip(df.coeffs()) {
            assert!(
                (f64::from_rational(a) - b).abs() <= 1e-12 * scale,
                "{a} {b}"
            );
        }
        assert_eq!(dq.leading(), Some(&rat(1)));
    }
    #[test]
    fn singular_and_empty() {
        let z = PolyMatrix::<BigRational>::zeros(3);
        assert!(z.det().is_zero());
        assert_eq!(PolyMatrix::<f64>::zeros(0).det().coeffs(), &[1.0]);
        assert!(PolyMatrix::<f64>::zeros(5).det().is_zero());
    }
}
