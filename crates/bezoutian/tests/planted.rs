//! Property tests: planted roots of random dense systems (2, 3, 4 quadrics; mixed degrees)
//! are all recovered, each once, with backward error <= 1e-9, and the counts are the
//! Bézout numbers.
//!
//! Construction: in coordinates `y = M x + b` (random affine), `g_k(y) = prod_m (y_k -
//! r_km)` has the known roots `(r_{1 m_1}, .., r_{n m_n})` (conjugate pairs allowed, so
//! the coefficients stay real); the equations are then mixed triangularly,
//! `f_i = g_i + sum_{k < i} h_ik g_k` with random dense `h_ik` of degree `d_i - d_k`
//! (degrees sorted), which keeps the ideal, hence the roots, and makes every `f_i` a
//! dense polynomial of total degree `d_i` in `x`.

use bezoutian::{MultiPoly, SolveOptions, solve_system_report};
use num_complex::Complex64;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn all_monomials(n: usize, d: u32) -> Vec<Vec<u32>> {
    fn rec(v: usize, left: u32, e: &mut Vec<u32>, out: &mut Vec<Vec<u32>>) {
        if v == e.len() {
            out.push(e.clone());
            return;
        }
        for k in 0..=left {
            e[v] = k;
            rec(v + 1, left - k, e, out);
        }
        e[v] = 0;
    }
    let mut out = Vec::new();
    rec(0, d, &mut vec![0; n], &mut out);
    out
}

fn det(m: &[Vec<f64>]) -> f64 {
    let n = m.len();
    let mut a = m.to_vec();
    let mut d = 1.0;
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        if a[p][c] == 0.0 {
            return 0.0;
        }
        if p != c {
            a.swap(p, c);
            d = -d;
        }
        d *= a[c][c];
        for i in c + 1..n {
            let f = a[i][c] / a[c][c];
            for j in c..n {
                a[i][j] -= f * a[c][j];
            }
        }
    }
    d
}

/// Solves `m x = rhs` (complex right-hand side) by Cramer-free elimination.
fn solve(m: &[Vec<f64>], rhs: &[Complex64]) -> Vec<Complex64> {
    let n = m.len();
    let mut a: Vec<Vec<Complex64>> = m
        .iter()
        .map(|r| r.iter().map(|&x| Complex64::new(x, 0.0)).collect())
        .collect();
    let mut b = rhs.to_vec();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].norm().total_cmp(&a[j][c].norm()))
            .unwrap();
        a.swap(p, c);
        b.swap(p, c);
        for i in c + 1..n {
            let f = a[i][c] / a[c][c];
            for j in c..n {
                let t = a[c][j];
                a[i][j] -= f * t;
            }
            let t = b[c];
            b[i] -= f * t;
        }
    }
    let mut x = vec![Complex64::new(0.0, 0.0); n];
    for c in (0..n).rev() {
        let s: Complex64 = (c + 1..n).map(|j| a[c][j] * x[j]).sum();
        x[c] = (b[c] - s) / a[c][c];
    }
    x
}

/// A system and its planted roots.
type Planted = (Vec<MultiPoly<f64>>, Vec<Vec<Complex64>>);

/// A planted system of the given (sorted) degrees and its roots, `None` if the random
/// affine map is too close to singular.
fn planted(degrees: &[u32], seed: u64, complex: bool) -> Option<Planted> {
    let n = degrees.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
    let m: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| u(-1.0, 1.0) + if i == j { 1.5 } else { 0.0 })
                .collect()
        })
        .collect();
    if det(&m).abs() < 0.3 {
        return None;
    }
    let b: Vec<f64> = (0..n).map(|_| u(-0.5, 0.5)).collect();
    // roots of each g_k in y_k: real ones at least 0.3 apart, or one conjugate pair
    let mut r: Vec<Vec<Complex64>> = Vec::new();
    for (k, &d) in degrees.iter().enumerate() {
        let mut v = Vec::new();
        let mut start = u(-1.5, -0.5);
        let mut left = d;
        if complex && k == 0 && d >= 2 {
            let (re, im) = (u(-1.0, 1.0), u(0.3, 1.2));
            v.push(Complex64::new(re, im));
            v.push(Complex64::new(re, -im));
            left -= 2;
        }
        for _ in 0..left {
            v.push(Complex64::new(start, 0.0));
            start += u(0.3, 0.9);
        }
        r.push(v);
    }
    // y_k as a polynomial in x
    let y: Vec<MultiPoly<f64>> = (0..n)
        .map(|k| {
            let mut t: Vec<(Vec<u32>, f64)> = (0..n)
                .map(|j| {
                    let mut e = vec![0; n];
                    e[j] = 1;
                    (e, m[k][j])
                })
                .collect();
            t.push((vec![0; n], b[k]));
            MultiPoly::from_terms(n, t).unwrap()
        })
        .collect();
    let g: Vec<MultiPoly<f64>> = (0..n)
        .map(|k| {
            // prod (y_k - r) with conjugate pairs combined into real quadratics
            let mut p = MultiPoly::constant(n, 1.0);
            let mut i = 0;
            while i < r[k].len() {
                let z = r[k][i];
                if z.im != 0.0 {
                    let q = &(&y[k] * &y[k]) - &y[k].scale(&(2.0 * z.re));
                    let q = &q + &MultiPoly::constant(n, z.norm_sqr());
                    p = &p * &q;
                    i += 2;
                } else {
                    p = &p * &(&y[k] - &MultiPoly::constant(n, z.re));
                    i += 1;
                }
            }
            p
        })
        .collect();
    let mut f = Vec::new();
    for i in 0..n {
        let mut fi = g[i].clone();
        for k in 0..i {
            let dd = degrees[i] - degrees[k];
            let h = MultiPoly::from_terms(
                n,
                all_monomials(n, dd)
                    .into_iter()
                    .map(|e| (e, u(-1.0, 1.0)))
                    .collect(),
            )
            .unwrap();
            fi = &fi + &(&h * &g[k]);
        }
        f.push(fi);
    }
    // all combinations of the roots, mapped back: x = M^{-1} (y - b)
    let mut roots = vec![Vec::new()];
    for rk in &r {
        roots = roots
            .into_iter()
            .flat_map(|p: Vec<Complex64>| {
                rk.iter().map(move |z| {
                    let mut q = p.clone();
                    q.push(*z);
                    q
                })
            })
            .collect();
    }
    let xs = roots
        .into_iter()
        .map(|yv| {
            let rhs: Vec<Complex64> = yv.iter().zip(&b).map(|(a, c)| a - c).collect();
            solve(&m, &rhs)
        })
        .collect();
    Some((f, xs))
}

fn check(degrees: &[u32], seed: u64, complex: bool) -> Result<(), TestCaseError> {
    let Some((f, want)) = planted(degrees, seed, complex) else {
        return Ok(());
    };
    // dense: every monomial of degree <= d_i occurs in f_i (for n >= 2 mixing)
    let n = degrees.len();
    prop_assert_eq!(f[n - 1].len(), all_monomials(n, degrees[n - 1]).len());
    let r = solve_system_report(&f, &SolveOptions::default())
        .map_err(|e| TestCaseError::fail(format!("{e}")))?;
    let bezout: usize = degrees.iter().map(|&d| d as usize).product();
    let roots = r.solutions.roots();
    let total: usize = roots.iter().map(|x| x.multiplicity).sum();
    prop_assert_eq!(total, bezout, "{:?}", roots);
    prop_assert_eq!(roots.len(), bezout);
    for root in roots {
        prop_assert!(root.residual <= 1e-9, "residual {:e}", root.residual);
        prop_assert_eq!(root.multiplicity, 1);
    }
    for w in &want {
        let scale = w.iter().map(|z| z.norm()).fold(1.0f64, f64::max);
        let hit = roots.iter().find(|x| {
            x.coords
                .iter()
                .zip(w)
                .all(|(a, b)| (a - b).norm() <= 1e-7 * scale)
        });
        prop_assert!(hit.is_some(), "planted {:?} not found", w);
        let hit = hit.unwrap();
        prop_assert_eq!(hit.is_real, w.iter().all(|z| z.im == 0.0));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn two_quadrics(seed in any::<u64>(), complex in any::<bool>()) {
        check(&[2, 2], seed, complex)?;
    }
    #[test]
    fn three_quadrics(seed in any::<u64>(), complex in any::<bool>()) {
        check(&[2, 2, 2], seed, complex)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]
    #[test]
    fn four_quadrics(seed in any::<u64>(), complex in any::<bool>()) {
        check(&[2, 2, 2, 2], seed, complex)?;
    }
    #[test]
    fn mixed_degrees(seed in any::<u64>(), complex in any::<bool>()) {
        for degrees in [&[1, 3][..], &[2, 3], &[3, 4], &[1, 2, 3], &[2, 2, 3]] {
            check(degrees, seed, complex)?;
        }
    }
}
