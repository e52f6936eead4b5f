//! The real roots of a polynomial with real (`f64`, hence exactly dyadic) coefficients,
//! counted and isolated exactly in integer arithmetic: Descartes' rule of signs with
//! bisection (Collins and Akritas): the number of sign variations of the coefficients of
//! `(x + 1)^d P(1 / (x + 1))` bounds the number of roots of `P` in `(0, 1)`, with the same
//! parity, and is exact when it is 0 or 1; halving the interval (`2^d P(x / 2)` and its shift
//! by one) until every piece has 0 or 1 isolates the roots. Each isolated root is then refined
//! by bisection on the exact sign of `P` at dyadic points to the nearest `f64`. An interval
//! narrower than `2^-80` of the root bound that still shows two or more variations is a
//! multiple (or numerically coincident) real root, counted once. Used by
//! [`crate::univariate_roots`] when the inclusion discs cannot decide realness: a real root
//! is then never reported non-real.

use num_bigint::BigInt;
use num_traits::{Signed, ToPrimitive, Zero};

/// Integer coefficients `c_i` with `p(x) = 2^e sum c_i x^i` for dyadic `f64` coefficients.
fn to_integers(coeffs: &[f64]) -> Vec<BigInt> {
    // every finite f64 is m 2^k with |m| < 2^53; bring all to the smallest k
    let parts: Vec<(i64, i32)> = coeffs
        .iter()
        .map(|&c| {
            if c == 0.0 {
                return (0, 0);
            }
            let bits = c.to_bits();
            let sign = if bits >> 63 == 1 { -1 } else { 1 };
            let exp = ((bits >> 52) & 0x7ff) as i32;
            let frac = (bits & ((1u64 << 52) - 1)) as i64;
            let (m, e) = if exp == 0 {
                (frac, -1074)
            } else {
                (frac | (1i64 << 52), exp - 1075)
            };
            (sign * m, e)
        })
        .collect();
    let emin = parts
        .iter()
        .filter(|p| p.0 != 0)
        .map(|p| p.1)
        .min()
        .unwrap_or(0);
    parts
        .into_iter()
        .map(|(m, e)| BigInt::from(m) << ((e - emin) as usize))
        .collect()
}

fn variations(c: &[BigInt]) -> usize {
    let signs: Vec<bool> = c
        .iter()
        .filter(|x| !x.is_zero())
        .map(|x| x.is_positive())
        .collect();
    signs.windows(2).filter(|w| w[0] != w[1]).count()
}

/// `p(x + 1)` (Taylor shift by one, `O(d^2)` additions).
fn shift_one(p: &[BigInt]) -> Vec<BigInt> {
    let mut a = p.to_vec();
    let n = a.len();
    for i in 0..n {
        for j in (i..n - 1).rev() {
            let t = a[j + 1].clone();
            a[j] += t;
        }
    }
    a
}

/// Sign variations of `(x + 1)^d p(1 / (x + 1))`: Descartes' bound for the roots in `(0, 1)`.
fn descartes_01(p: &[BigInt]) -> usize {
    let rev: Vec<BigInt> = p.iter().rev().cloned().collect();
    variations(&shift_one(&rev))
}

/// `2^d p(x / 2)`: the left half of `(0, 1)` mapped onto `(0, 1)`.
fn halve(p: &[BigInt]) -> Vec<BigInt> {
    let d = p.len() - 1;
    p.iter().enumerate().map(|(i, c)| c << (d - i)).collect()
}

/// Sign of `p(m / 2^k)` times `2^{k d}`, exactly.
fn sign_at(p: &[BigInt], m: &BigInt, k: usize) -> i32 {
    let d = p.len() - 1;
    let mut v = BigInt::zero();
    let mut mp = BigInt::from(1);
    for (i, c) in p.iter().enumerate() {
        v += (c * &mp) << (k * (d - i));
        mp *= m;
    }
    match v.sign() {
        num_bigint::Sign::Minus => -1,
        num_bigint::Sign::NoSign => 0,
        num_bigint::Sign::Plus => 1,
    }
}

/// One piece of `(0, 1)` holding exactly one root (or a cluster, or an exact root at its
/// left end): `(a / 2^k, (a + 1) / 2^k)` and the polynomial whose roots in `(0, 1)` are those
/// of the piece.
struct Piece {
    poly: Vec<BigInt>,
    a: BigInt,
    k: usize,
    exact: bool,
}

/// Isolating pieces of the roots of `p` in `(0, 1)` (Collins–Akritas bisection).
fn isolate_01(p: Vec<BigInt>, out: &mut Vec<Piece>) {
    let mut stack = vec![(p, BigInt::zero(), 0usize)];
    while let Some((q, a, k)) = stack.pop() {
        let v = descartes_01(&q);
        if v == 0 {
            continue;
        }
        if v == 1 || k >= 80 {
            out.push(Piece {
                poly: q,
                a,
                k,
                exact: false,
            });
            continue;
        }
        let left = halve(&q);
        let right = shift_one(&left);
        let mid: BigInt = BigInt::from(2) * &a + 1u32;
        let right = if right[0].is_zero() {
            // a root exactly at the midpoint: recorded, and deflated from the right piece
            out.push(Piece {
                poly: Vec::new(),
                a: mid.clone(),
                k: k + 1,
                exact: true,
            });
            right[1..].to_vec()
        } else {
            right
        };
        stack.push((left, BigInt::from(2) * &a, k + 1));
        if right.len() > 1 {
            stack.push((right, mid, k + 1));
        }
    }
}

/// `p / (x - 1)` for `p(1) = 0` (synthetic division, exact over the integers).
fn deflate_one(p: &[BigInt]) -> Vec<BigInt> {
    let d = p.len() - 1;
    let mut q = vec![BigInt::zero(); d];
    let mut acc = BigInt::zero();
    for i in (1..=d).rev() {
        acc += &p[i];
        q[i - 1] = acc.clone();
    }
    q
}

/// The distinct real roots of the polynomial with these ascending coefficients (non-zero
/// constant term expected: roots at zero are deflated before), each as the nearest `f64`,
/// increasing; `None` for a degree above `max_degree`.
pub(crate) fn real_roots(coeffs: &[f64], max_degree: usize) -> Option<Vec<f64>> {
    let mut c = coeffs.to_vec();
    while c.last().is_some_and(|x| *x == 0.0) {
        c.pop();
    }
    if c.len() < 2 {
        return Some(Vec::new());
    }
    if c.len() - 1 > max_degree || c.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let p = to_integers(&c);
    let d = p.len() - 1;
    // a power-of-two bound on |roots|: 2 max |c_i / c_d|^(1/(d-i)) (Fujiwara)
    let lead = p[d].abs().to_f64().unwrap_or(f64::MAX).log2();
    let b = (0..d)
        .filter(|&i| !p[i].is_zero())
        .map(|i| (p[i].abs().to_f64().unwrap_or(f64::MAX).log2() - lead) / (d - i) as f64)
        .fold(f64::NEG_INFINITY, f64::max);
    let bexp = (b.ceil() as i64 + 2).max(0) as usize;
    let mut roots = Vec::new();
    for sign in [1i32, -1] {
        // roots of p(sign 2^bexp x) in (0, 1)
        let q: Vec<BigInt> = p
            .iter()
            .enumerate()
            .map(|(i, ci)| {
                let v = ci << (bexp * i);
                if sign < 0 && i % 2 == 1 { -v } else { v }
            })
            .collect();
        let mut pieces = Vec::new();
        isolate_01(q, &mut pieces);
        for piece in pieces {
            let (num, e) = if piece.exact {
                (piece.a, piece.k)
            } else {
                let (m, j) = refine(piece.poly);
                ((piece.a << j) + m, piece.k + j)
            };
            roots.push(f64::from(sign) * ratio(&num, e) * 2f64.powi(bexp as i32));
        }
    }
    roots.sort_by(f64::total_cmp);
    Some(roots)
}

fn ratio(a: &BigInt, k: usize) -> f64 {
    // a / 2^k without overflow
    let bits = a.bits() as usize;
    let shift = bits.saturating_sub(60);
    let top = (a >> shift).to_f64().unwrap_or(f64::NAN);
    top * 2f64.powi(shift as i32 - k as i32)
}

/// The root of `q` in `(0, 1)` as `m / 2^j`, by bisection on the exact sign of `q` at dyadic
/// points (roots at the ends, which belong to the neighbouring pieces, deflated first); the
/// midpoint when `q` keeps its sign (a multiple root).
fn refine(mut q: Vec<BigInt>) -> (BigInt, usize) {
    while q.len() > 1 && q[0].is_zero() {
        q.remove(0);
    }
    while q.len() > 1 && q.iter().fold(BigInt::zero(), |s, c| s + c).is_zero() {
        q = deflate_one(&q);
    }
    let (mut lo, mut hi, mut j) = (BigInt::zero(), BigInt::from(1), 0usize);
    let s_lo = sign_at(&q, &lo, j);
    let s_hi = sign_at(&q, &hi, j);
    if s_lo == s_hi || s_lo == 0 || s_hi == 0 {
        return (BigInt::from(1), 1);
    }
    // 70 halvings of the isolating piece: below an ulp of the root whatever its magnitude
    // within the piece (the piece already resolves the root from the others)
    for _ in 0..70 {
        let mid = &lo + &hi;
        let (l2, h2) = (lo * 2, hi * 2);
        j += 1;
        let sm = sign_at(&q, &mid, j);
        if sm == 0 {
            return (mid, j);
        }
        if sm == s_lo {
            lo = mid;
            hi = h2;
        } else {
            lo = l2;
            hi = mid;
        }
    }
    (&lo + &hi, j + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    fn from_roots(r: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &x in r {
            let mut n = vec![0.0; c.len() + 1];
            for (i, &a) in c.iter().enumerate() {
                n[i + 1] += a;
                n[i] -= a * x;
            }
            c = n;
        }
        c
    }
    #[test]
    fn counts_and_isolates_real_roots() {
        // (x - 1)^2 (x + 2) (x^2 + 1)
        let c = from_roots(&[1.0, 1.0, -2.0]);
        let mut d = vec![0.0; c.len() + 2];
        for (i, &a) in c.iter().enumerate() {
            d[i] += a;
            d[i + 2] += a;
        }
        let r = real_roots(&d, 50).unwrap();
        assert_eq!(r.len(), 2, "{r:?}");
        assert!(
            (r[0] + 2.0).abs() < 1e-15 && (r[1] - 1.0).abs() < 1e-6,
            "{r:?}"
        );
        let w = from_roots(&(1..=20).map(f64::from).collect::<Vec<_>>());
        let r = real_roots(&w, 50).unwrap();
        assert_eq!(r.len(), 20);
        for (k, x) in r.iter().enumerate() {
            assert!((x - (k + 1) as f64).abs() < 0.1, "{r:?}");
        }
        assert!(real_roots(&[1.0, 0.0, 1.0], 50).unwrap().is_empty());
        let r = real_roots(&from_roots(&[0.5, -3.25, 1e-3]), 50).unwrap();
        assert_eq!(r, vec![-3.25, 1e-3, 0.5]);
        // exact integer roots that fall on bisection points: each once
        let w = from_roots(&(1..=18).map(f64::from).collect::<Vec<_>>());
        let r = real_roots(&w, 50).unwrap();
        assert_eq!(r, (1..=18).map(f64::from).collect::<Vec<_>>());
    }
}
