//! Sparse multivariate polynomials.

use crate::coeff::Coeff;
use crate::error::BezoutianError;
use crate::uni::UniPoly;
use num_complex::Complex64;
use std::collections::BTreeMap;
use std::ops::{Add, Mul, Neg, Sub};

/// A sparse polynomial in `nvars` variables: a map from exponent vectors to non-zero
/// coefficients.
///
/// ```
/// use bezoutian::MultiPoly;
/// // p = 2 x^2 y - 3 y + 1 in variables (x, y)
/// let p = MultiPoly::from_terms(2, vec![(vec![2, 1], 2.0), (vec![0, 1], -3.0), (vec![0, 0], 1.0)]).unwrap();
/// assert_eq!(p.eval(&[1.0, 2.0]).unwrap(), 4.0 - 6.0 + 1.0);
/// assert_eq!(p.partial(0).unwrap().eval(&[1.0, 2.0]).unwrap(), 8.0);
/// let coeffs = p.as_univariate_in(1).unwrap(); // in y: (1) + (2x^2 - 3) y
/// assert_eq!(coeffs.len(), 2);
/// assert_eq!(coeffs[1].eval(&[1.0, 0.0]).unwrap(), -1.0);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct MultiPoly<T> {
    nvars: usize,
    terms: BTreeMap<Vec<u32>, T>,
}

/// Checks that `i` names one of `nvars` variables.
///
/// # Errors
/// [`BezoutianError::BadVariable`] ("variable index out of range") if `i >= nvars`.
fn check_variable(i: usize, nvars: usize) -> Result<(), BezoutianError> {
    if i >= nvars {
        return Err(BezoutianError::BadVariable {
            index: i,
            detail: "variable index out of range",
        });
    }
    Ok(())
}

impl<T: Coeff> MultiPoly<T> {
    /// The zero polynomial in `nvars` variables.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert!(MultiPoly::<f64>::zero(3).is_zero());
    /// ```
    pub fn zero(nvars: usize) -> Self {
        MultiPoly {
            nvars,
            terms: BTreeMap::new(),
        }
    }
    /// The constant `c`.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert_eq!(MultiPoly::constant(2, 5.0).eval(&[1.0, 1.0]).unwrap(), 5.0);
    /// ```
    pub fn constant(nvars: usize, c: T) -> Self {
        let mut p = Self::zero(nvars);
        p.add_term(vec![0; nvars], c);
        p
    }
    /// The variable `x_i`.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert_eq!(MultiPoly::<f64>::var(2, 1).unwrap().eval(&[3.0, 4.0]).unwrap(), 4.0);
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::BadVariable`] if `i >= nvars`.
    pub fn var(nvars: usize, i: usize) -> Result<Self, BezoutianError> {
        check_variable(i, nvars)?;
        let mut e = vec![0; nvars];
        e[i] = 1;
        let mut p = Self::zero(nvars);
        p.add_term(e, T::one());
        Ok(p)
    }
    /// Builds a polynomial from `(exponents, coefficient)` pairs (repeated exponents add up).
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert!(MultiPoly::from_terms(2, vec![(vec![1], 1.0)]).is_err());
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::DimensionMismatch`] if an exponent vector has the wrong length.
    pub fn from_terms(nvars: usize, terms: Vec<(Vec<u32>, T)>) -> Result<Self, BezoutianError> {
        let mut p = Self::zero(nvars);
        for (e, c) in terms {
            if e.len() != nvars {
                return Err(BezoutianError::DimensionMismatch {
                    what: "exponent vector length",
                    expected: nvars,
                    found: e.len(),
                });
            }
            p.add_term(e, c);
        }
        Ok(p)
    }
    /// Adds `c x^e` (length of `e` must be `nvars`; a mismatch is a caller bug and panics).
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// let mut p = MultiPoly::zero(1);
    /// p.add_term(vec![2], 1.0);
    /// p.add_term(vec![2], -1.0);
    /// assert!(p.is_zero());
    /// ```
    pub fn add_term(&mut self, e: Vec<u32>, c: T) {
        assert_eq!(e.len(), self.nvars, "exponent vector length");
        if c.is_zero() {
            return;
        }
        match self.terms.get_mut(&e) {
            Some(v) => {
                let s = v.clone() + c;
                if s.is_zero() {
                    self.terms.remove(&e);
                } else {
                    *v = s;
                }
            }
            None => {
                self.terms.insert(e, c);
            }
        }
    }
    /// Number of variables.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert_eq!(MultiPoly::<f64>::zero(3).nvars(), 3);
    /// ```
    pub fn nvars(&self) -> usize {
        self.nvars
    }
    /// The terms, in lexicographic order of exponents.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert_eq!(MultiPoly::constant(1, 2.0).terms().count(), 1);
    /// ```
    pub fn terms(&self) -> impl Iterator<Item = (&Vec<u32>, &T)> {
        self.terms.iter()
    }
    /// The coefficient of `x^e` (`None` when absent).
    pub(crate) fn coeff_of(&self, e: &[u32]) -> Option<&T> {
        self.terms.get(e)
    }
    /// Number of non-zero terms.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert_eq!(MultiPoly::<f64>::zero(1).len(), 0);
    /// ```
    pub fn len(&self) -> usize {
        self.terms.len()
    }
    /// `true` for the zero polynomial.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert!(MultiPoly::<f64>::zero(1).is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }
    /// `true` for the zero polynomial.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert!(!MultiPoly::constant(1, 1.0).is_zero());
    /// ```
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }
    /// Total degree (`None` for zero).
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// let p = MultiPoly::from_terms(2, vec![(vec![2, 1], 1.0)]).unwrap();
    /// assert_eq!(p.total_degree(), Some(3));
    /// ```
    pub fn total_degree(&self) -> Option<u32> {
        self.terms.keys().map(|e| e.iter().sum()).max()
    }
    /// Degree in variable `i` (`None` for zero or out of range).
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// let p = MultiPoly::from_terms(2, vec![(vec![2, 1], 1.0)]).unwrap();
    /// assert_eq!(p.degree_in(1), Some(1));
    /// ```
    pub fn degree_in(&self, i: usize) -> Option<u32> {
        if i >= self.nvars {
            return None;
        }
        self.terms.keys().map(|e| e[i]).max()
    }
    /// Largest coefficient magnitude (0 for the zero polynomial).
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert_eq!(MultiPoly::constant(1, -3.0).max_coeff(), 3.0);
    /// ```
    pub fn max_coeff(&self) -> f64 {
        self.terms
            .values()
            .map(|c| c.magnitude())
            .fold(0.0, f64::max)
    }
    fn check_point(&self, x_len: usize) -> Result<(), BezoutianError> {
        if x_len != self.nvars {
            return Err(BezoutianError::DimensionMismatch {
                what: "evaluation point length",
                expected: self.nvars,
                found: x_len,
            });
        }
        Ok(())
    }
    /// Evaluates at a point.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert!(MultiPoly::constant(2, 1.0).eval(&[1.0]).is_err());
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::DimensionMismatch`] if `x.len() != nvars`.
    pub fn eval(&self, x: &[T]) -> Result<T, BezoutianError> {
        self.check_point(x.len())?;
        let mut s = T::zero();
        for (e, c) in &self.terms {
            let mut t = c.clone();
            for (xi, &k) in x.iter().zip(e) {
                for _ in 0..k {
                    t = t * xi.clone();
                }
            }
            s = s + t;
        }
        Ok(s)
    }
    /// Evaluates at a complex point (coefficients converted with [`Coeff::to_c64`]).
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// use num_complex::Complex64 as C;
    /// let p = MultiPoly::from_terms(1, vec![(vec![2], 1.0), (vec![0], 1.0)]).unwrap();
    /// assert!(p.eval_c64(&[C::new(0.0, 1.0)]).unwrap().norm() < 1e-15);
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::DimensionMismatch`] if `x.len() != nvars`.
    pub fn eval_c64(&self, x: &[Complex64]) -> Result<Complex64, BezoutianError> {
        self.check_point(x.len())?;
        let mut s = Complex64::new(0.0, 0.0);
        for (e, c) in &self.terms {
            let mut t = c.to_c64();
            for (xi, &k) in x.iter().zip(e) {
                if k > 0 {
                    t *= xi.powu(k);
                }
            }
            s += t;
        }
        Ok(s)
    }
    /// `sum |c_e| |x|^e`: the rounding scale of an evaluation at `x` (used for relative
    /// residuals).
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// use num_complex::Complex64 as C;
    /// let p = MultiPoly::from_terms(1, vec![(vec![1], -2.0), (vec![0], 1.0)]).unwrap();
    /// assert_eq!(p.abs_eval_c64(&[C::new(3.0, 0.0)]).unwrap(), 7.0);
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::DimensionMismatch`] if `x.len() != nvars`.
    pub fn abs_eval_c64(&self, x: &[Complex64]) -> Result<f64, BezoutianError> {
        self.check_point(x.len())?;
        Ok(self
            .terms
            .iter()
            .map(|(e, c)| {
                c.magnitude()
                    * x.iter()
                        .zip(e)
                        .map(|(xi, &k)| xi.norm().powi(k as i32))
                        .product::<f64>()
            })
            .sum())
    }
    /// Partial derivative in variable `i`.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// let p = MultiPoly::from_terms(2, vec![(vec![3, 1], 1.0)]).unwrap();
    /// assert_eq!(p.partial(0).unwrap(), MultiPoly::from_terms(2, vec![(vec![2, 1], 3.0)]).unwrap());
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::BadVariable`] if `i >= nvars`.
    pub fn partial(&self, i: usize) -> Result<Self, BezoutianError> {
        check_variable(i, self.nvars)?;
        let mut p = Self::zero(self.nvars);
        for (e, c) in &self.terms {
            if e[i] > 0 {
                let mut f = e.clone();
                f[i] -= 1;
                p.add_term(f, c.clone() * T::from_i64(e[i] as i64));
            }
        }
        Ok(p)
    }
    /// Substitutes the value `v` for variable `i`, keeping `nvars` (the variable no longer
    /// appears).
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// let p = MultiPoly::from_terms(2, vec![(vec![1, 1], 2.0)]).unwrap();
    /// assert_eq!(p.substitute_value(0, &3.0).unwrap(), MultiPoly::from_terms(2, vec![(vec![0, 1], 6.0)]).unwrap());
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::BadVariable`] if `i >= nvars`.
    pub fn substitute_value(&self, i: usize, v: &T) -> Result<Self, BezoutianError> {
        check_variable(i, self.nvars)?;
        let mut p = Self::zero(self.nvars);
        for (e, c) in &self.terms {
            let mut t = c.clone();
            for _ in 0..e[i] {
                t = t * v.clone();
            }
            let mut f = e.clone();
            f[i] = 0;
            p.add_term(f, t);
        }
        Ok(p)
    }
    /// Removes variable `i` (which must not occur), giving a polynomial in `nvars - 1`
    /// variables.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// let p = MultiPoly::from_terms(2, vec![(vec![0, 2], 1.0)]).unwrap();
    /// assert_eq!(p.drop_var(0).unwrap().nvars(), 1);
    /// assert!(p.drop_var(1).is_err());
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::BadVariable`] if `i` is out of range or occurs.
    pub fn drop_var(&self, i: usize) -> Result<Self, BezoutianError> {
        if i >= self.nvars || self.degree_in(i).unwrap_or(0) > 0 {
            return Err(BezoutianError::BadVariable {
                index: i,
                detail: "variable out of range or still present",
            });
        }
        let mut p = Self::zero(self.nvars - 1);
        for (e, c) in &self.terms {
            let mut f = e.clone();
            f.remove(i);
            p.add_term(f, c.clone());
        }
        Ok(p)
    }
    /// Renames into `new_nvars` variables: variable `i` becomes `map[i]`.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// let p = MultiPoly::from_terms(1, vec![(vec![2], 1.0)]).unwrap();
    /// let q = p.embed(3, &[2]).unwrap();
    /// assert_eq!(q.degree_in(2), Some(2));
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::DimensionMismatch`] / [`BezoutianError::BadVariable`] for a bad map.
    pub fn embed(&self, new_nvars: usize, map: &[usize]) -> Result<Self, BezoutianError> {
        if map.len() != self.nvars {
            return Err(BezoutianError::DimensionMismatch {
                what: "variable map length",
                expected: self.nvars,
                found: map.len(),
            });
        }
        if let Some(&bad) = map.iter().find(|&&m| m >= new_nvars) {
            return Err(BezoutianError::BadVariable {
                index: bad,
                detail: "target variable out of range",
            });
        }
        let mut p = Self::zero(new_nvars);
        for (e, c) in &self.terms {
            let mut f = vec![0; new_nvars];
            for (k, &m) in e.iter().zip(map) {
                f[m] += k;
            }
            p.add_term(f, c.clone());
        }
        Ok(p)
    }
    /// Substitutes polynomials for every variable: `p(q_0, .., q_{n-1})`, all `q_i` in the
    /// same number of variables.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// // p = x^2, x -> y + 1
    /// let p = MultiPoly::from_terms(1, vec![(vec![2], 1.0)]).unwrap();
    /// let q = MultiPoly::from_terms(1, vec![(vec![1], 1.0), (vec![0], 1.0)]).unwrap();
    /// assert_eq!(p.compose(&[q]).unwrap().eval(&[2.0]).unwrap(), 9.0);
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::DimensionMismatch`] if the number of substitutes differs from
    /// `nvars` or they do not share one variable count.
    pub fn compose(&self, subs: &[MultiPoly<T>]) -> Result<Self, BezoutianError> {
        if subs.len() != self.nvars {
            return Err(BezoutianError::DimensionMismatch {
                what: "number of substituted polynomials",
                expected: self.nvars,
                found: subs.len(),
            });
        }
        let m = subs.first().map_or(0, |s| s.nvars);
        if let Some(s) = subs.iter().find(|s| s.nvars != m) {
            return Err(BezoutianError::DimensionMismatch {
                what: "substituted polynomial variable count",
                expected: m,
                found: s.nvars,
            });
        }
        // powers cache
        let mut powers: Vec<Vec<MultiPoly<T>>> = subs
            .iter()
            .map(|s| vec![MultiPoly::constant(m, T::one()), s.clone()])
            .collect();
        let mut out = Self::zero(m);
        for (e, c) in &self.terms {
            let mut t = MultiPoly::constant(m, c.clone());
            for (i, &k) in e.iter().enumerate() {
                let k = k as usize;
                while powers[i].len() <= k {
                    let next = &powers[i][powers[i].len() - 1] * &subs[i];
                    powers[i].push(next);
                }
                if k > 0 {
                    t = &t * &powers[i][k];
                }
            }
            out = &out + &t;
        }
        Ok(out)
    }
    /// View as a univariate polynomial in variable `i`: coefficients `c_k` (ascending
    /// powers of `x_i`), polynomials in the other variables (same `nvars`, `x_i` absent).
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// let p = MultiPoly::from_terms(2, vec![(vec![1, 2], 1.0), (vec![3, 0], 2.0)]).unwrap();
    /// let c = p.as_univariate_in(1).unwrap();
    /// assert_eq!(c.len(), 3);
    /// assert!(c[1].is_zero());
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::BadVariable`] if `i >= nvars`.
    pub fn as_univariate_in(&self, i: usize) -> Result<Vec<MultiPoly<T>>, BezoutianError> {
        check_variable(i, self.nvars)?;
        let d = self.degree_in(i).map_or(0, |d| d as usize + 1);
        let mut out = vec![Self::zero(self.nvars); d];
        for (e, c) in &self.terms {
            let mut f = e.clone();
            f[i] = 0;
            out[e[i] as usize].add_term(f, c.clone());
        }
        Ok(out)
    }
    /// Converts a polynomial in which only variable `i` occurs into a [`UniPoly`].
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// let p = MultiPoly::from_terms(2, vec![(vec![0, 2], 1.0), (vec![0, 0], -1.0)]).unwrap();
    /// assert_eq!(p.to_univariate(1).unwrap().coeffs(), &[-1.0, 0.0, 1.0]);
    /// assert!(p.to_univariate(0).is_err());
    /// ```
    ///
    /// # Errors
    /// [`BezoutianError::BadVariable`] if `i` is out of range or another variable occurs.
    pub fn to_univariate(&self, i: usize) -> Result<UniPoly<T>, BezoutianError> {
        check_variable(i, self.nvars)?;
        let d = self.degree_in(i).map_or(0, |d| d as usize + 1);
        let mut v = vec![T::zero(); d];
        for (e, c) in &self.terms {
            if e.iter().enumerate().any(|(j, &k)| j != i && k > 0) {
                return Err(BezoutianError::BadVariable {
                    index: i,
                    detail: "other variables occur",
                });
            }
            v[e[i] as usize] = c.clone();
        }
        Ok(UniPoly::new(v))
    }
    /// Multiplies every coefficient by `s`.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// assert_eq!(MultiPoly::constant(1, 2.0).scale(&0.5), MultiPoly::constant(1, 1.0));
    /// ```
    pub fn scale(&self, s: &T) -> Self {
        let mut p = Self::zero(self.nvars);
        for (e, c) in &self.terms {
            p.add_term(e.clone(), c.clone() * s.clone());
        }
        p
    }
    /// Converts every coefficient with `f`.
    ///
    /// ```
    /// # use bezoutian::MultiPoly;
    /// let p = MultiPoly::constant(1, 2.0).map(|c| num_complex::Complex64::new(*c, 0.0));
    /// assert_eq!(p.len(), 1);
    /// ```
    pub fn map<U: Coeff>(&self, f: impl Fn(&T) -> U) -> MultiPoly<U> {
        let mut p = MultiPoly::zero(self.nvars);
        for (e, c) in &self.terms {
            p.add_term(e.clone(), f(c));
        }
        p
    }
}

impl<T: Coeff> Add for &MultiPoly<T> {
    type Output = MultiPoly<T>;
    fn add(self, o: &MultiPoly<T>) -> MultiPoly<T> {
        assert_eq!(self.nvars, o.nvars, "variable counts differ");
        let mut p = self.clone();
        for (e, c) in &o.terms {
            p.add_term(e.clone(), c.clone());
        }
        p
    }
}
impl<T: Coeff> Sub for &MultiPoly<T> {
    type Output = MultiPoly<T>;
    fn sub(self, o: &MultiPoly<T>) -> MultiPoly<T> {
        assert_eq!(self.nvars, o.nvars, "variable counts differ");
        let mut p = self.clone();
        for (e, c) in &o.terms {
            p.add_term(e.clone(), -c.clone());
        }
        p
    }
}
impl<T: Coeff> Mul for &MultiPoly<T> {
    type Output = MultiPoly<T>;
    fn mul(self, o: &MultiPoly<T>) -> MultiPoly<T> {
        assert_eq!(self.nvars, o.nvars, "variable counts differ");
        let mut p = MultiPoly::zero(self.nvars);
        for (e1, c1) in &self.terms {
            for (e2, c2) in &o.terms {
                let e: Vec<u32> = e1.iter().zip(e2).map(|(a, b)| a + b).collect();
                p.add_term(e, c1.clone() * c2.clone());
            }
        }
        p
    }
}
impl<T: Coeff> Neg for &MultiPoly<T> {
    type Output = MultiPoly<T>;
    fn neg(self) -> MultiPoly<T> {
        self.scale(&(-T::one()))
    }
}
macro_rules! owned_ops {
    ($tr:ident, $m:ident) => {
        impl<T: Coeff> $tr for MultiPoly<T> {
            type Output = MultiPoly<T>;
            fn $m(self, o: MultiPoly<T>) -> MultiPoly<T> {
                (&self).$m(&o)
            }
        }
    };
}
owned_ops!(Add, add);
owned_ops!(Sub, sub);
owned_ops!(Mul, mul);
impl<T: Coeff> Neg for MultiPoly<T> {
    type Output = MultiPoly<T>;
    fn neg(self) -> MultiPoly<T> {
        -&self
    }
}

/// `p` written with the given variable names, as [`parse_system`](crate::parse_system)
/// reads it ([`MultiPoly::display_with`]).
#[derive(Debug)]
pub struct DisplayWith<'a, T, S> {
    poly: &'a MultiPoly<T>,
    names: &'a [S],
}

impl<T: Coeff> MultiPoly<T> {
    /// The polynomial written with `names[i]` for variable `i` (`x{i}` beyond the slice):
    /// terms by decreasing total degree, `3*x^2*y - 1/2*y + 2`; complex coefficients in
    /// parentheses. For real and rational coefficients the text parses back to the same
    /// polynomial ([`parse_system_with`](crate::parse_system_with)).
    ///
    /// ```
    /// use bezoutian::{parse_system_with, MultiPoly};
    /// let p = MultiPoly::from_terms(2, vec![(vec![2, 1], 3.0), (vec![0, 1], -0.5), (vec![0, 0], 2.0)]).unwrap();
    /// assert_eq!(p.display_with(&["x", "y"]).to_string(), "3*x^2*y - 0.5*y + 2");
    /// assert_eq!(p.to_string(), "3*x0^2*x1 - 0.5*x1 + 2");
    /// let q = parse_system_with(&["x", "y"], &p.display_with(&["x", "y"]).to_string()).unwrap();
    /// assert_eq!(q[0].map(|c| bezoutian::Coeff::to_c64(c).re), p);
    /// ```
    pub fn display_with<'a, S: AsRef<str>>(&'a self, names: &'a [S]) -> DisplayWith<'a, T, S> {
        DisplayWith { poly: self, names }
    }
}

impl<T: Coeff, S: AsRef<str>> std::fmt::Display for DisplayWith<'_, T, S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = self.poly;
        if p.is_zero() {
            return write!(f, "0");
        }
        let mut terms: Vec<(&Vec<u32>, &T)> = p.terms().collect();
        // decreasing total degree, then decreasing lexicographic
        terms.sort_by(|a, b| {
            let (da, db): (u32, u32) = (a.0.iter().sum(), b.0.iter().sum());
            db.cmp(&da).then(b.0.cmp(a.0))
        });
        for (k, (e, c)) in terms.into_iter().enumerate() {
            let z = c.to_c64();
            let real = z.im == 0.0;
            let negative = real && z.re < 0.0;
            let mag = if negative { -c.clone() } else { c.clone() };
            match (k, negative) {
                (0, true) => write!(f, "-")?,
                (0, false) => {}
                (_, true) => write!(f, " - ")?,
                (_, false) => write!(f, " + ")?,
            }
            let mono: Vec<String> = e
                .iter()
                .enumerate()
                .filter(|(_, d)| **d > 0)
                .map(|(v, &d)| {
                    let name = self
                        .names
                        .get(v)
                        .map_or_else(|| format!("x{v}"), |s| s.as_ref().to_string());
                    if d == 1 { name } else { format!("{name}^{d}") }
                })
                .collect();
            let coef = if real {
                format!("{mag}")
            } else {
                format!("({mag})")
            };
            if mono.is_empty() {
                write!(f, "{coef}")?;
            } else if mag == T::one() {
                write!(f, "{}", mono.join("*"))?;
            } else {
                write!(f, "{coef}*{}", mono.join("*"))?;
            }
        }
        Ok(())
    }
}

impl<T: Coeff> std::fmt::Display for MultiPoly<T> {
    /// Written with the variable names `x0, x1, ..` ([`MultiPoly::display_with`]).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: [&str; 0] = [];
        self.display_with(&names).fmt(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn compose_linear_change_and_derivatives() {
        // p = x^2 y - y^3 ; x = u + v, y = u - v
        let p = MultiPoly::from_terms(2, vec![(vec![2, 1], 1.0), (vec![0, 3], -1.0)]).unwrap();
        let x = MultiPoly::from_terms(2, vec![(vec![1, 0], 1.0), (vec![0, 1], 1.0)]).unwrap();
        let y = MultiPoly::from_terms(2, vec![(vec![1, 0], 1.0), (vec![0, 1], -1.0)]).unwrap();
        let q = p.compose(&[x, y]).unwrap();
        let (u, v) = (0.7, -1.3);
        assert!((q.eval(&[u, v]).unwrap() - p.eval(&[u + v, u - v]).unwrap()).abs() < 1e-12);
        let dp = p.partial(1).unwrap();
        assert_eq!(
            dp,
            MultiPoly::from_terms(2, vec![(vec![2, 0], 1.0), (vec![0, 2], -3.0)]).unwrap()
        );
        assert!(p.partial(2).is_err());
        let back: MultiPoly<f64> = p.as_univariate_in(0).unwrap().iter().enumerate().fold(
            MultiPoly::zero(2),
            |acc, (k, c)| {
                let xk = MultiPoly::from_terms(2, vec![(vec![k as u32, 0], 1.0)]).unwrap();
                &acc + &(c * &xk)
            },
        );
        assert_eq!(back, p);
    }
}
