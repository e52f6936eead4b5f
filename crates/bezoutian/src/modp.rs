//! Exact determinants and ranks over the rationals through prime fields (multi-modular
//! arithmetic and the Chinese remainder theorem).
//!
//! A determinant of integers is found from its residues modulo enough primes: with
//! `|det| <= H` (Hadamard's bound) and primes whose product exceeds `2H`, the symmetric residue
//! modulo that product *is* the determinant. For a matrix of integer polynomials
//! `det M(x)` has degree at most `D` (the smallest of the sums of row and of column degrees), so
//! modulo each prime it is interpolated from its values at `D + 1` points, and its coefficients
//! are bounded by the Hadamard bound of the coefficient 1-norms,
//! `|coeff| <= max_{|x| = 1} |det M(x)| <= prod_i (sum_j ||m_ij||_1^2)^{1/2}`.
//! Rational matrices are first made integral row by row (each row times the least common
//! multiple of its denominators; the determinant is divided by their product at the end).
//! Everything in between is 64-bit arithmetic: this is what makes an exact 16x16 Sylvester
//! determinant take milliseconds instead of the seconds of fraction-free elimination on
//! rational polynomials (docs/bezoutian.md).

use num_bigint::BigInt;
#[cfg(test)]
use num_bigint::Sign;
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

/// Arithmetic modulo a prime `p < 2^62`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Field {
    pub(crate) p: u64,
}

impl Field {
    pub(crate) fn add(self, a: u64, b: u64) -> u64 {
        let s = a + b;
        if s >= self.p { s - self.p } else { s }
    }
    pub(crate) fn sub(self, a: u64, b: u64) -> u64 {
        if a >= b { a - b } else { a + self.p - b }
    }
    pub(crate) fn mul(self, a: u64, b: u64) -> u64 {
        ((u128::from(a) * u128::from(b)) % u128::from(self.p)) as u64
    }
    pub(crate) fn pow(self, mut a: u64, mut e: u64) -> u64 {
        let mut r = 1;
        while e > 0 {
            if e & 1 == 1 {
                r = self.mul(r, a);
            }
            a = self.mul(a, a);
            e >>= 1;
        }
        r
    }
    /// The inverse of a non-zero residue (Fermat).
    pub(crate) fn inv(self, a: u64) -> u64 {
        self.pow(a, self.p - 2)
    }
    /// The residue of an integer.
    pub(crate) fn reduce(self, a: &BigInt) -> u64 {
        let r = a.mod_floor(&BigInt::from(self.p));
        r.to_u64().unwrap_or(0)
    }
}

/// Deterministic Miller–Rabin for 64-bit integers (these bases are exact below 2^64).
fn is_prime(n: u64) -> bool {
    if n < 2 {
        return false;
    }
    for q in [2u64, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37] {
        if n % q == 0 {
            return n == q;
        }
    }
    let (mut d, mut s) = (n - 1, 0);
    while d % 2 == 0 {
        d /= 2;
        s += 1;
    }
    let f = Field { p: n };
    'bases: for a in [2u64, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37] {
        let mut x = f.pow(a, d);
        if x == 1 || x == n - 1 {
            continue;
        }
        for _ in 1..s {
            x = f.mul(x, x);
            if x == n - 1 {
                continue 'bases;
            }
        }
        return false;
    }
    true
}

/// The primes below `2^62`, largest first (an endless iterator for practical purposes).
pub(crate) fn primes() -> impl Iterator<Item = u64> {
    let mut n = (1u64 << 62) - 1;
    std::iter::from_fn(move || {
        while n > 3 {
            let c = n;
            n -= 2;
            if is_prime(c) {
                return Some(c);
            }
        }
        None
    })
}

/// `det` of a square matrix over a prime field by Gaussian elimination (row-major, consumed).
pub(crate) fn det_mod(mut a: Vec<u64>, n: usize, f: Field) -> u64 {
    let mut det = 1u64;
    for c in 0..n {
        let Some(p) = (c..n).find(|&i| a[i * n + c] != 0) else {
            return 0;
        };
        if p != c {
            for j in 0..n {
                a.swap(c * n + j, p * n + j);
            }
            det = f.sub(0, det);
        }
        let piv = a[c * n + c];
        det = f.mul(det, piv);
        let inv = f.inv(piv);
        for i in c + 1..n {
            let m = f.mul(a[i * n + c], inv);
            if m == 0 {
                continue;
            }
            for j in c + 1..n {
                let t = f.mul(m, a[c * n + j]);
                a[i * n + j] = f.sub(a[i * n + j], t);
            }
        }
    }
    det
}

/// Rank and the rows and columns of a non-singular maximal submatrix over a prime field
/// (Gaussian elimination with complete pivoting on the first non-zero entry).
fn rank_mod(a: &[Vec<u64>], f: Field) -> (usize, Vec<usize>, Vec<usize>) {
    let m = a.len();
    let n = a.first().map_or(0, |r| r.len());
    let mut w: Vec<Vec<u64>> = a.to_vec();
    let mut rows: Vec<usize> = (0..m).collect();
    let mut cols: Vec<usize> = (0..n).collect();
    let mut r = 0;
    while r < m.min(n) {
        let Some((pi, pj)) = (r..m)
            .flat_map(|i| (r..n).map(move |j| (i, j)))
            .find(|&(i, j)| w[i][j] != 0)
        else {
            break;
        };
        w.swap(r, pi);
        rows.swap(r, pi);
        for row in w.iter_mut() {
            row.swap(r, pj);
        }
        cols.swap(r, pj);
        let inv = f.inv(w[r][r]);
        for i in r + 1..m {
            let g = f.mul(w[i][r], inv);
            if g == 0 {
                continue;
            }
            for j in r..n {
                let t = f.mul(g, w[r][j]);
                w[i][j] = f.sub(w[i][j], t);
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

/// The least common multiple of the denominators of `row`, and the row times it (integers).
fn integral_row<'a>(row: impl Iterator<Item = &'a BigRational> + Clone) -> (BigInt, Vec<BigInt>) {
    let l = row.clone().fold(BigInt::one(), |l, c| l.lcm(c.denom()));
    let ints = row
        .map(|c| (c * BigRational::from_integer(l.clone())).to_integer())
        .collect();
    (l, ints)
}

/// Rank and a maximal non-singular submatrix (rows, columns) of a rational matrix, computed
/// modulo two 62-bit primes (the larger rank wins). A submatrix non-singular modulo a prime is
/// non-singular over the rationals; the rank modulo `p` is smaller than the rational one only
/// when `p` divides every maximal non-zero minor, which for two random-looking 62-bit primes
/// does not happen in practice.
pub(crate) fn rational_max_minor(a: &[Vec<BigRational>]) -> (usize, Vec<usize>, Vec<usize>) {
    let ints: Vec<Vec<BigInt>> = a.iter().map(|r| integral_row(r.iter()).1).collect();
    let mut best = (0, Vec::new(), Vec::new());
    for p in primes().take(2) {
        let f = Field { p };
        let red: Vec<Vec<u64>> = ints
            .iter()
            .map(|r| r.iter().map(|c| f.reduce(c)).collect())
            .collect();
        let sel = rank_mod(&red, f);
        if sel.0 > best.0 {
            best = sel;
        }
    }
    best
}

/// An upper bound of `log2 |a|` (`-inf` for zero), within a few ulps.
fn log2(a: &BigInt) -> f64 {
    let bits = a.bits();
    if bits == 0 {
        return f64::NEG_INFINITY;
    }
    // the leading 53 bits give the mantissa; the rest only shifts
    let shift = bits.saturating_sub(60);
    let top = (a.abs() >> shift).to_f64().unwrap_or(f64::MAX);
    top.log2() + shift as f64 + 1e-12
}

/// `log2(sum 2^v)` of an iterator of `log2` values (`-inf` when empty): a sum of magnitudes
/// given by their logarithms, without overflow.
fn log2_sum(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.collect();
    let m = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY {
        return m;
    }
    m + v.iter().map(|x| (x - m).exp2()).sum::<f64>().log2()
}

/// Garner's mixed-radix reconstruction of the integer in `(-M/2, M/2]` with the given
/// residues (`M` the product of the primes).
fn crt(residues: &[u64], primes: &[u64]) -> BigInt {
    // mixed radix digits v_k: x = v_0 + v_1 p_0 + v_2 p_0 p_1 + ...
    let k = primes.len();
    let mut v = vec![0u64; k];
    for i in 0..k {
        let f = Field { p: primes[i] };
        let mut t = residues[i] % primes[i];
        // subtract the previous digits, divide by the previous primes
        let mut prod = 1u64;
        let mut acc = 0u64;
        for j in 0..i {
            acc = f.add(acc, f.mul(v[j] % primes[i], prod));
            prod = f.mul(prod, primes[j] % primes[i]);
        }
        t = f.sub(t, acc);
        v[i] = f.mul(t, f.inv(prod));
    }
    let mut x = BigInt::zero();
    let mut m = BigInt::one();
    for i in 0..k {
        x += BigInt::from(v[i]) * &m;
        m *= primes[i];
    }
    let half: BigInt = &m >> 1usize;
    if x > half { x - m } else { x }
}

/// Values of an integer polynomial (residues of its ascending coefficients) at `t`.
fn horner(c: &[u64], t: u64, f: Field) -> u64 {
    c.iter().rev().fold(0, |acc, &x| f.add(f.mul(acc, t), x))
}

/// The coefficients (ascending, `d + 1` of them) of the polynomial of degree `<= d` taking the
/// values `vals[k]` at `t = k` (Newton's divided differences over the field).
fn interpolate(vals: &[u64], f: Field) -> Vec<u64> {
    let n = vals.len();
    let inv: Vec<u64> = (0..n as u64)
        .map(|j| if j == 0 { 0 } else { f.inv(j) })
        .collect();
    let mut dd = vals.to_vec();
    for j in 1..n {
        for i in (j..n).rev() {
            // (dd[i] - dd[i-1]) / (x_i - x_{i-j}) with x_k = k
            let num = f.sub(dd[i], dd[i - 1]);
            dd[i] = f.mul(num, inv[j]);
        }
    }
    // Newton form -> monomial coefficients: p = dd[0] + (x - 0)(dd[1] + (x - 1)(dd[2] + ...))
    let mut c = vec![0u64; n];
    for i in (0..n).rev() {
        // c = c * (x - i) + dd[i]
        let mut next = vec![0u64; n];
        for k in 0..n {
            if c[k] == 0 {
                continue;
            }
            if k + 1 < n {
                next[k + 1] = f.add(next[k + 1], c[k]);
            }
            next[k] = f.sub(next[k], f.mul(c[k], i as u64 % f.p));
        }
        next[0] = f.add(next[0], dd[i]);
        c = next;
    }
    c
}

/// The determinant of a square matrix of univariate polynomials with rational coefficients
/// (`entries[i * n + j]`, ascending coefficients), exactly (see the module docs). Returns the
/// ascending coefficients (empty for the zero polynomial).
/// `known`: the degree is known to be below this (fewer evaluation points).
pub(crate) fn rational_poly_det(
    entries: &[Vec<BigRational>],
    n: usize,
    known: Option<usize>,
) -> Vec<BigRational> {
    if n == 0 {
        return vec![BigRational::one()];
    }
    // integral rows
    let mut scale = BigInt::one();
    let mut ints: Vec<Vec<BigInt>> = Vec::with_capacity(n * n);
    for i in 0..n {
        let row = &entries[i * n..(i + 1) * n];
        let (l, _) = integral_row(row.iter().flatten());
        scale *= &l;
        let lr = BigRational::from_integer(l);
        for e in row {
            ints.push(e.iter().map(|c| (c * &lr).to_integer()).collect());
        }
    }
    let deg = |e: &Vec<BigInt>| e.iter().rposition(|c| !c.is_zero());
    let row_deg: Option<usize> = (0..n)
        .map(|i| (0..n).filter_map(|j| deg(&ints[i * n + j])).max())
        .sum();
    let col_deg: Option<usize> = (0..n)
        .map(|j| (0..n).filter_map(|i| deg(&ints[i * n + j])).max())
        .sum();
    let (Some(rd), Some(cd)) = (row_deg, col_deg) else {
        return Vec::new(); // a zero row or column
    };
    let d = known.map_or(rd.min(cd), |k| rd.min(cd).min(k.saturating_sub(1)));
    // Hadamard bound on the coefficients, in bits (log domain: entries can have many bits)
    let bits: f64 = (0..n)
        .map(|i| {
            let l1 = (0..n).map(|j| 2.0 * log2_sum(ints[i * n + j].iter().map(log2)));
            0.5 * log2_sum(l1)
        })
        .sum::<f64>()
        .max(0.0)
        + 2.0;
    let mut used = Vec::new();
    let mut residues: Vec<Vec<u64>> = Vec::new(); // per prime, d + 1 coefficients
    let mut have = 0.0;
    for p in primes() {
        if have > bits + 1.0 {
            break;
        }
        let f = Field { p };
        let red: Vec<Vec<u64>> = ints
            .iter()
            .map(|e| e.iter().map(|c| f.reduce(c)).collect())
            .collect();
        let vals: Vec<u64> = (0..=d as u64)
            .map(|t| {
                let m: Vec<u64> = red.iter().map(|e| horner(e, t, f)).collect();
                det_mod(m, n, f)
            })
            .collect();
        residues.push(interpolate(&vals, f));
        used.push(p);
        have += (p as f64).log2();
    }
    let scale = BigRational::from_integer(scale);
    let mut out: Vec<BigRational> = (0..=d)
        .map(|k| {
            let r: Vec<u64> = residues.iter().map(|c| c[k]).collect();
            BigRational::from_integer(crt(&r, &used)) / &scale
        })
        .collect();
    while out.last().is_some_and(Zero::is_zero) {
        out.pop();
    }
    out
}

/// Sign of a big integer as `-1, 0, 1` (re-exported helper for tests).
#[cfg(test)]
fn sign(a: &BigInt) -> i32 {
    match a.sign() {
        Sign::Minus => -1,
        Sign::NoSign => 0,
        Sign::Plus => 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    fn q(n: i64, d: i64) -> BigRational {
        BigRational::new(n.into(), d.into())
    }
    #[test]
    fn primes_are_prime_and_large() {
        let ps: Vec<u64> = primes().take(3).collect();
        assert!(ps.iter().all(|&p| p > (1 << 61) && is_prime(p)));
        assert!(ps[0] > ps[1] && ps[1] > ps[2]);
        assert!(!is_prime(561) && is_prime(1_000_000_007));
    }
    #[test]
    fn crt_reconstructs_signed_integers() {
        let ps: Vec<u64> = primes().take(3).collect();
        let x: BigInt = BigInt::from(-123_456_789_012_345_678_901_234_567_i128) * 1_000_003;
        let r: Vec<u64> = ps.iter().map(|&p| Field { p }.reduce(&x)).collect();
        assert_eq!(crt(&r, &ps), x);
        assert_eq!(sign(&crt(&[5, 5], &ps[..2])), 1);
    }
    #[test]
    fn interpolation_recovers_a_polynomial() {
        let f = Field { p: 1_000_000_007 };
        let c = [3u64, 0, 5, 7];
        let vals: Vec<u64> = (0..4).map(|t| horner(&c, t, f)).collect();
        assert_eq!(interpolate(&vals, f), c.to_vec());
    }
    #[test]
    fn rational_determinant_matches_cofactors() {
        // [[1/2 + x, 1/3], [3, 2x]] : (1/2 + x) 2x - 1 = -1 + x + 2x^2
        let e = vec![
            vec![q(1, 2), q(1, 1)],
            vec![q(1, 3)],
            vec![q(3, 1)],
            vec![q(0, 1), q(2, 1)],
        ];
        assert_eq!(
            rational_poly_det(&e, 2, None),
            vec![q(-1, 1), q(1, 1), q(2, 1)]
        );
        // a zero row
        let z = vec![vec![], vec![], vec![q(1, 1)], vec![q(1, 1)]];
        assert!(rational_poly_det(&z, 2, None).is_empty());
        let (r, rows, cols) = rational_max_minor(&[vec![q(1, 2), q(1, 1)], vec![q(1, 4), q(1, 2)]]);
        assert_eq!((r, rows.len(), cols.len()), (1, 1, 1));
    }
}
