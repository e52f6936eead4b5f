//! Packed sparse polynomials for the Dixon construction.
//!
//! An exponent vector is bit-packed into one `u64`: variable `v` owns `bits[v]` bits at
//! `shift[v]`, wide enough for a known upper bound of its degree in every product the
//! construction forms. Multiplying monomials is then adding keys (no field can carry
//! into the next), and a polynomial is a flat list of `(key, coefficient)` pairs. Sums of
//! products are accumulated in a hash map keyed by the packed exponent.

use crate::coeff::Coeff;
use crate::error::{BezoutianError, BudgetStage};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A multiplicative hash for packed exponents (the keys are already well mixed in their
/// low bits; one odd multiplication spreads them over the table).
#[derive(Default, Clone, Copy)]
pub(crate) struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(5) ^ u64::from(b)).wrapping_mul(0x517c_c1b7_2722_0a95);
        }
    }
    fn write_u64(&mut self, k: u64) {
        self.0 = (k ^ (k >> 29)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

/// Hash map from packed exponents.
pub(crate) type KeyMap<V> = HashMap<u64, V, BuildHasherDefault<KeyHasher>>;

/// Bit layout of exponent vectors.
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    shift: Vec<u32>,
    bits: Vec<u32>,
}

impl Layout {
    /// A layout in which variable `v` can reach degree `bounds[v]`.
    ///
    /// # Errors
    /// [`BezoutianError::WorkBudgetExceeded`] when the fields need more than 64 bits.
    pub(crate) fn new(bounds: &[u32]) -> Result<Self, BezoutianError> {
        let bits: Vec<u32> = bounds.iter().map(|&b| 32 - b.leading_zeros()).collect();
        let total: u32 = bits.iter().sum();
        if total > 64 {
            return Err(BezoutianError::WorkBudgetExceeded {
                stage: BudgetStage::ExponentPacking,
                needed: total as usize,
                budget: 64,
            });
        }
        let mut shift = Vec::with_capacity(bits.len());
        let mut s = 0;
        for &b in &bits {
            shift.push(s);
            s += b;
        }
        Ok(Layout { shift, bits })
    }
    /// The key of an exponent vector (each exponent within its bound).
    pub(crate) fn pack(&self, e: &[u32]) -> u64 {
        e.iter()
            .zip(&self.shift)
            .map(|(&k, &s)| u64::from(k) << s)
            .sum()
    }
    /// Exponent of variable `v` in `key`.
    pub(crate) fn exp(&self, key: u64, v: usize) -> u32 {
        if self.bits[v] == 0 {
            return 0;
        }
        ((key >> self.shift[v]) & ((1u64 << self.bits[v]) - 1)) as u32
    }
    /// Mask of the fields of variables `vars`.
    pub(crate) fn mask(&self, vars: impl IntoIterator<Item = usize>) -> u64 {
        vars.into_iter()
            .filter(|&v| self.bits[v] > 0)
            .map(|v| ((1u64 << self.bits[v]) - 1) << self.shift[v])
            .fold(0, |a, m| a | m)
    }
}

/// A packed polynomial: `(key, coefficient)` pairs, keys distinct, no zero coefficient.
pub(crate) type Terms<T> = Vec<(u64, T)>;

/// Adds `sign * a * b` into `acc`.
pub(crate) fn mul_acc<T: Coeff>(acc: &mut KeyMap<T>, a: &Terms<T>, b: &Terms<T>, negate: bool) {
    for (ka, ca) in a {
        let ca = if negate { -ca.clone() } else { ca.clone() };
        for (kb, cb) in b {
            let t = ca.clone() * cb.clone();
            match acc.get_mut(&(ka + kb)) {
                Some(v) => *v = v.clone() + t,
                None => {
                    acc.insert(ka + kb, t);
                }
            }
        }
    }
}

/// The accumulated terms as a packed polynomial (exact zeros dropped).
pub(crate) fn collect<T: Coeff>(acc: KeyMap<T>) -> Terms<T> {
    acc.into_iter().filter(|(_, c)| !c.is_zero()).collect()
}

/// Determinant of a square matrix of packed polynomials by Laplace expansion along the
/// rows, bottom-up with memoisation on column sets: the minor of rows `k..n` on column set
/// `S` (`|S| = n - k`) is `sum_{j in S} ± m[k][j] minor(k + 1, S \ {j})`, each minor is
/// computed once (`2^n` minors in all). `budget` bounds the number of coefficient products.
///
/// # Errors
/// [`BezoutianError::WorkBudgetExceeded`] when more than `budget` products would be needed.
pub(crate) fn det<T: Coeff>(
    m: &[Vec<Terms<T>>],
    budget: usize,
) -> Result<Terms<T>, BezoutianError> {
    let n = m.len();
    if n == 0 {
        return Ok(vec![(0, T::one())]);
    }
    let mut level: KeyMap<Terms<T>> = KeyMap::default();
    level.insert(0, vec![(0, T::one())]);
    let mut work = 0usize;
    for k in (0..n).rev() {
        let mut acc: KeyMap<KeyMap<T>> = KeyMap::default();
        for (&t, minor) in &level {
            if minor.is_empty() {
                continue;
            }
            for j in 0..n {
                if t & (1 << j) != 0 || m[k][j].is_empty() {
                    continue;
                }
                work += m[k][j].len() * minor.len();
                if work > budget {
                    return Err(BezoutianError::WorkBudgetExceeded {
                        stage: BudgetStage::DeterminantExpansion { side: n },
                        needed: work,
                        budget,
                    });
                }
                let negate = (t & ((1u64 << j) - 1)).count_ones() % 2 == 1;
                mul_acc(
                    acc.entry(t | (1 << j)).or_default(),
                    &m[k][j],
                    minor,
                    negate,
                );
            }
        }
        level = acc.into_iter().map(|(s, a)| (s, collect(a))).collect();
    }
    Ok(level.remove(&((1u64 << n) - 1)).unwrap_or_default())
}
