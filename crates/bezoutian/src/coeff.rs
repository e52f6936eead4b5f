//! The coefficient trait shared by every polynomial type of the crate.

use num_complex::Complex64;
use num_rational::BigRational;
use num_traits::{One, ToPrimitive, Zero};
use std::fmt::{Debug, Display};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A coefficient field: `f64`, [`Complex64`] or exact [`BigRational`].
///
/// All three are fields, so division by a non-zero element is available; callers must
/// check [`Zero::is_zero`] first (dividing a `BigRational` by zero panics, so every division
/// in this crate is guarded).
pub trait Coeff:
    Clone
    + Debug
    + Display
    + PartialEq
    + Send
    + Sync
    + 'static
    + Zero
    + One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// `true` when arithmetic is exact (rationals), `false` for floating point.
    const EXACT: bool;
    /// The value as a complex double (rounded for rationals).
    fn to_c64(&self) -> Complex64;
    /// `|self|` as an `f64` (rounded for rationals; used for pivoting and tolerances only).
    fn magnitude(&self) -> f64 {
        self.to_c64().norm()
    }
    /// The nearest value to an exact rational.
    fn from_rational(r: &BigRational) -> Self;
    /// The value of a small integer.
    fn from_i64(v: i64) -> Self;
    /// The nearest value to a finite `f64` (exact for rationals; zero for NaN or infinities).
    fn from_f64(v: f64) -> Self {
        Self::from_rational(&BigRational::from_float(v).unwrap_or_else(BigRational::zero))
    }
}

impl Coeff for f64 {
    const EXACT: bool = false;
    fn to_c64(&self) -> Complex64 {
        Complex64::new(*self, 0.0)
    }
    fn magnitude(&self) -> f64 {
        self.abs()
    }
    fn from_rational(r: &BigRational) -> Self {
        r.to_f64().unwrap_or(f64::NAN)
    }
    fn from_i64(v: i64) -> Self {
        v as f64
    }
    fn from_f64(v: f64) -> Self {
        v
    }
}

impl Coeff for Complex64 {
    const EXACT: bool = false;
    fn to_c64(&self) -> Complex64 {
        *self
    }
    fn from_rational(r: &BigRational) -> Self {
        Complex64::new(r.to_f64().unwrap_or(f64::NAN), 0.0)
    }
    fn from_i64(v: i64) -> Self {
        Complex64::new(v as f64, 0.0)
    }
    fn from_f64(v: f64) -> Self {
        Complex64::new(v, 0.0)
    }
}

impl Coeff for BigRational {
    const EXACT: bool = true;
    fn to_c64(&self) -> Complex64 {
        Complex64::new(self.to_f64().unwrap_or(f64::NAN), 0.0)
    }
    fn from_rational(r: &BigRational) -> Self {
        r.clone()
    }
    fn from_i64(v: i64) -> Self {
        BigRational::from_integer(v.into())
    }
}

/// The exact binary value of a finite `f64` as a rational
/// (`None` for NaN or infinities).
pub fn rational_from_f64(x: f64) -> Option<BigRational> {
    BigRational::from_float(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn conversions() {
        let r = BigRational::new(3.into(), 4.into());
        assert_eq!(f64::from_rational(&r), 0.75);
        assert_eq!(
            <BigRational as Coeff>::from_i64(-2).to_c64(),
            Complex64::new(-2.0, 0.0)
        );
        assert_eq!(
            rational_from_f64(0.5),
            Some(BigRational::new(1.into(), 2.into()))
        );
        assert!(rational_from_f64(f64::NAN).is_none());
        assert_eq!(Complex64::new(3.0, 4.0).magnitude(), 5.0);
    }
}
