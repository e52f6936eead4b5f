//! Dense univariate polynomials with ascending coefficients.

use crate::coeff::Coeff;
use crate::error::BezoutianError;
use std::fmt;
use std::ops::{Add, Mul, Neg, Sub};

/// A dense univariate polynomial `c_0 + c_1 x + ... + c_d x^d` (ascending coefficients).
///
/// The coefficient vector never ends in an exact zero, so the zero polynomial has no
/// coefficients and [`UniPoly::degree`] is `None` for it.
///
/// ```
/// use bezoutian::UniPoly;
/// let p = UniPoly::new(vec![1.0, 0.0, 2.0, 0.0]); // 1 + 2x^2, trailing zero trimmed
/// assert_eq!(p.degree(), Some(2));
/// assert_eq!(p.eval(&3.0), 19.0);
/// let q = &p * &p - UniPoly::new(vec![1.0]);
/// assert_eq!(q.coeffs(), &[0.0, 0.0, 4.0, 0.0, 4.0]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct UniPoly<T> {
    coeffs: Vec<T>,
}

impl<T: Coeff> UniPoly<T> {
    /// Builds a polynomial from ascending coefficients, trimming trailing exact zeros.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert_eq!(UniPoly::new(vec![0.0, 0.0]).degree(), None);
    /// ```
    pub fn new(mut coeffs: Vec<T>) -> Self {
        while coeffs.last().is_some_and(|c| c.is_zero()) {
            coeffs.pop();
        }
        UniPoly { coeffs }
    }
    /// The zero polynomial.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert!(UniPoly::<f64>::zero().is_zero());
    /// ```
    pub fn zero() -> Self {
        UniPoly { coeffs: Vec::new() }
    }
    /// The constant polynomial `c`.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert_eq!(UniPoly::constant(2.0).coeffs(), &[2.0]);
    /// ```
    pub fn constant(c: T) -> Self {
        Self::new(vec![c])
    }
    /// The monomial `c x^k`.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert_eq!(UniPoly::monomial(3.0, 2).coeffs(), &[0.0, 0.0, 3.0]);
    /// ```
    pub fn monomial(c: T, k: usize) -> Self {
        let mut v = vec![T::zero(); k + 1];
        v[k] = c;
        Self::new(v)
    }
    /// The ascending coefficients (empty for the zero polynomial).
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert_eq!(UniPoly::new(vec![1.0, 2.0]).coeffs(), &[1.0, 2.0]);
    /// ```
    pub fn coeffs(&self) -> &[T] {
        &self.coeffs
    }
    /// The coefficient of `x^k` (zero beyond the degree).
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert_eq!(UniPoly::new(vec![1.0, 2.0]).coeff(5), 0.0);
    /// ```
    pub fn coeff(&self, k: usize) -> T {
        self.coeffs.get(k).cloned().unwrap_or_else(T::zero)
    }
    /// The degree, `None` for the zero polynomial.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert_eq!(UniPoly::new(vec![1.0, 2.0]).degree(), Some(1));
    /// ```
    pub fn degree(&self) -> Option<usize> {
        self.coeffs.len().checked_sub(1)
    }
    /// `true` for the zero polynomial.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert!(!UniPoly::new(vec![1.0]).is_zero());
    /// ```
    pub fn is_zero(&self) -> bool {
        self.coeffs.is_empty()
    }
    /// The leading coefficient (`None` for zero).
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert_eq!(UniPoly::new(vec![1.0, 2.0]).leading(), Some(&2.0));
    /// ```
    pub fn leading(&self) -> Option<&T> {
        self.coeffs.last()
    }
    /// Horner evaluation at `x`.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert_eq!(UniPoly::new(vec![1.0, -3.0, 2.0]).eval(&1.0), 0.0);
    /// ```
    pub fn eval(&self, x: &T) -> T {
        let mut acc = T::zero();
        for c in self.coeffs.iter().rev() {
            acc = acc * x.clone() + c.clone();
        }
        acc
    }
    /// The derivative.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert_eq!(UniPoly::new(vec![1.0, 1.0, 1.0]).derivative().coeffs(), &[1.0, 2.0]);
    /// ```
    pub fn derivative(&self) -> Self {
        let v = self
            .coeffs
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, c)| c.clone() * T::from_i64(k as i64))
            .collect();
        Self::new(v)
    }
    /// Every coefficient multiplied by `s`.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// assert_eq!(UniPoly::new(vec![1.0, 2.0]).scale(&2.0).coeffs(), &[2.0, 4.0]);
    /// ```
    pub fn scale(&self, s: &T) -> Self {
        Self::new(self.coeffs.iter().map(|c| c.clone() * s.clone()).collect())
    }
    /// Converts the coefficients with `f`.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// let p = UniPoly::new(vec![1.0, 2.0]).map(|c| num_complex::Complex64::new(*c, 0.0));
    /// assert_eq!(p.degree(), Some(1));
    /// ```
    pub fn map<U: Coeff>(&self, f: impl Fn(&T) -> U) -> UniPoly<U> {
        UniPoly::new(self.coeffs.iter().map(f).collect())
    }
    /// Euclidean division: `self = q * d + r` with `deg r < deg d`.
    ///
    /// Exact over rationals; for floating point it is ordinary long division (no
    /// cancellation control). Errors with [`BezoutianError::DivisionByZero`] when `d` is zero.
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// let p = UniPoly::new(vec![-1.0, 0.0, 1.0]);
    /// let (q, r) = p.div_rem(&UniPoly::new(vec![-1.0, 1.0])).unwrap();
    /// assert_eq!(q.coeffs(), &[1.0, 1.0]);
    /// assert!(r.is_zero());
    /// ```
    pub fn div_rem(&self, d: &UniPoly<T>) -> Result<(Self, Self), BezoutianError> {
        let dd = d.degree().ok_or(BezoutianError::DivisionByZero {
            what: "polynomial division",
        })?;
        let lead = d.coeffs[dd].clone();
        let Some(nd) = self.degree() else {
            return Ok((Self::zero(), Self::zero()));
        };
        if nd < dd {
            return Ok((Self::zero(), self.clone()));
        }
        let mut r = self.coeffs.clone();
        let mut q = vec![T::zero(); nd - dd + 1];
        for k in (0..=nd - dd).rev() {
            let c = r[k + dd].clone() / lead.clone();
            if !c.is_zero() {
                for (j, dj) in d.coeffs.iter().enumerate() {
                    r[k + j] = r[k + j].clone() - c.clone() * dj.clone();
                }
            }
            r[k + dd] = T::zero();
            q[k] = c;
        }
        r.truncate(dd);
        Ok((Self::new(q), Self::new(r)))
    }
    /// Exact quotient `self / d`; errors with [`BezoutianError::InexactDivision`] when the
    /// remainder is not zero (meaningful for exact coefficients).
    ///
    /// ```
    /// # use bezoutian::UniPoly;
    /// let p = UniPoly::new(vec![-1.0, 0.0, 1.0]);
    /// assert!(p.exact_div(&UniPoly::new(vec![0.0, 1.0])).is_err());
    /// ```
    pub fn exact_div(&self, d: &UniPoly<T>) -> Result<Self, BezoutianError> {
        let (q, r) = self.div_rem(d)?;
        if r.is_zero() {
            Ok(q)
        } else {
            Err(BezoutianError::InexactDivision {
                what: "polynomial exact division",
            })
        }
    }
}

impl<T: Coeff> Add for &UniPoly<T> {
    type Output = UniPoly<T>;
    fn add(self, o: &UniPoly<T>) -> UniPoly<T> {
        let n = self.coeffs.len().max(o.coeffs.len());
        UniPoly::new((0..n).map(|k| self.coeff(k) + o.coeff(k)).collect())
    }
}
impl<T: Coeff> Sub for &UniPoly<T> {
    type Output = UniPoly<T>;
    fn sub(self, o: &UniPoly<T>) -> UniPoly<T> {
        let n = self.coeffs.len().max(o.coeffs.len());
        UniPoly::new((0..n).map(|k| self.coeff(k) - o.coeff(k)).collect())
    }
}
impl<T: Coeff> Mul for &UniPoly<T> {
    type Output = UniPoly<T>;
    fn mul(self, o: &UniPoly<T>) -> UniPoly<T> {
        if self.is_zero() || o.is_zero() {
            return UniPoly::zero();
        }
        let mut v = vec![T::zero(); self.coeffs.len() + o.coeffs.len() - 1];
        for (i, a) in self.coeffs.iter().enumerate() {
            if a.is_zero() {
                continue;
            }
            for (j, b) in o.coeffs.iter().enumerate() {
                v[i + j] = v[i + j].clone() + a.clone() * b.clone();
            }
        }
        UniPoly::new(v)
    }
}
impl<T: Coeff> Neg for &UniPoly<T> {
    type Output = UniPoly<T>;
    fn neg(self) -> UniPoly<T> {
        UniPoly::new(self.coeffs.iter().map(|c| -c.clone()).collect())
    }
}
macro_rules! owned_ops {
    ($tr:ident, $m:ident) => {
        impl<T: Coeff> $tr for UniPoly<T> {
            type Output = UniPoly<T>;
            fn $m(self, o: UniPoly<T>) -> UniPoly<T> {
                (&self).$m(&o)
            }
        }
        impl<T: Coeff> $tr<&UniPoly<T>> for UniPoly<T> {
            type Output = UniPoly<T>;
            fn $m(self, o: &UniPoly<T>) -> UniPoly<T> {
                (&self).$m(o)
            }
        }
        impl<T: Coeff> $tr<UniPoly<T>> for &UniPoly<T> {
            type Output = UniPoly<T>;
            fn $m(self, o: UniPoly<T>) -> UniPoly<T> {
                self.$m(&o)
            }
        }
    };
}
owned_ops!(Add, add);
owned_ops!(Sub, sub);
owned_ops!(Mul, mul);
impl<T: Coeff> Neg for UniPoly<T> {
    type Output = UniPoly<T>;
    fn neg(self) -> UniPoly<T> {
        -&self
    }
}

impl<T: Coeff> fmt::Display for UniPoly<T> {
    /// Writes `c0 + c1*x + c2*x^2 ...` with each coefficient in parentheses.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_zero() {
            return write!(f, "0");
        }
        let mut first = true;
        for (k, c) in self.coeffs.iter().enumerate() {
            if c.is_zero() {
                continue;
            }
            if !first {
                write!(f, " + ")?;
            }
            first = false;
            match k {
                0 => write!(f, "({c})")?,
                1 => write!(f, "({c})*x")?,
                _ => write!(f, "({c})*x^{k}")?,
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;
    fn q(n: i64, d: i64) -> BigRational {
        BigRational::new(n.into(), d.into())
    }
    #[test]
    fn arithmetic_and_division_exact() {
        let a = UniPoly::new(vec![q(1, 2), q(-3, 1), q(2, 3)]);
        let b = UniPoly::new(vec![q(5, 1), q(1, 7)]);
        let p = &a * &b + UniPoly::constant(q(1, 1));
        let (qq, r) = p.div_rem(&b).unwrap();
        assert_eq!(qq, a);
        assert_eq!(r, UniPoly::constant(q(1, 1)));
        assert_eq!((&p - &p).degree(), None);
        assert_eq!((-&a + a.clone()).degree(), None);
        assert!(a.div_rem(&UniPoly::zero()).is_err());
    }
    #[test]
    fn display() {
        let p = UniPoly::new(vec![1.0, 0.0, -2.0]);
        assert_eq!(p.to_string(), "(1) + (-2)*x^2");
    }
}
