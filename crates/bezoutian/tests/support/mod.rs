//! Test data shared by the tests and examples of bezoutian: a seeded pseudo-random number, planted
//! pencils, and the stage-1 system with unknown offsets. Examples include it with
//! `#[path = "../tests/support/mod.rs"] mod support;`.
#![allow(dead_code)] // each test binary uses part of it

use bezoutian::MultiPoly;
use faer::Mat;

/// A deterministic pseudo-random number in [-1, 1).
pub fn rnd(s: &mut u64) -> f64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// `det m` of a 4x4 matrix of polynomials by the permutation expansion.
pub fn det4(m: &[Vec<MultiPoly<f64>>]) -> MultiPoly<f64> {
    let n = m.len();
    let mut out = MultiPoly::zero(m[0][0].nvars());
    let mut perm: Vec<usize> = (0..n).collect();
    // Heap's algorithm over the 24 permutations, tracking the sign
    fn rec(
        k: usize,
        perm: &mut Vec<usize>,
        sign: f64,
        m: &[Vec<MultiPoly<f64>>],
        out: &mut MultiPoly<f64>,
    ) {
        if k == perm.len() {
            let mut t = MultiPoly::constant(m[0][0].nvars(), sign);
            for (i, &j) in perm.iter().enumerate() {
                t = &t * &m[i][j];
            }
            *out = &*out + &t;
            return;
        }
        for i in k..perm.len() {
            perm.swap(k, i);
            rec(k + 1, perm, if i == k { sign } else { -sign }, m, out);
            perm.swap(k, i);
        }
    }
    rec(0, &mut perm, 1.0, m, &mut out);
    out
}

/// Stage 1 with unknown offsets, four poses i and four free legs j: the columns
/// `z_j(ρ_j) = d⁰_j + ρ_j Δq_j` lie in the plane spanned by `(1 - cos θ_i)_i` and
/// `(sin θ_i)_i`, i.e. `det[1 - cos θ_i, sin θ_i, d⁰_ij, Δq_ij] = 0` for each leg. With
/// `t_i = tan(θ_i / 2)` and row `i` multiplied by `(1 + t_i²) / 2`:
/// `det[t_i², t_i, (1 + t_i²) d⁰_ij / 2, (1 + t_i²) Δq_ij / 2] = 0`, degree 2 in each
/// `t_i`. Planted: the data come from angles `θ_i`, offsets `ρ_j` and plane coordinates
/// `X_j, Y_j`, so `t_i = tan(θ_i / 2)` is a root. Spurious components: every term of the
/// Laplace expansion along the first two columns carries `t_a t_b (t_a - t_b)` times
/// `(1 + t_c²)(1 + t_d²)`, so e.g. `t_1 = t_2 = i` (any `t_3, t_4`) solves all four.
pub fn offsets_system(seed: u64) -> (Vec<MultiPoly<f64>>, Vec<f64>) {
    let mut s = seed;
    let theta: Vec<f64> = (0..4).map(|_| 0.9 * rnd(&mut s)).collect();
    let (x, y): (Vec<f64>, Vec<f64>) = (0..4).map(|_| (rnd(&mut s), rnd(&mut s))).unzip();
    let rho: Vec<f64> = (0..4).map(|_| 600.0 + 5.0 * rnd(&mut s)).collect();
    let dq: Vec<Vec<f64>> = (0..4)
        .map(|_| (0..4).map(|_| 0.01 * rnd(&mut s)).collect())
        .collect();
    let d0 = |i: usize, j: usize| {
        (1.0 - theta[i].cos()) * x[j] + theta[i].sin() * y[j] - rho[j] * dq[i][j]
    };
    let n = 4;
    let t = |i: usize, k: u32, c: f64| {
        let mut e = vec![0; n];
        e[i] = k;
        MultiPoly::from_terms(n, vec![(e, c)]).unwrap()
    };
    let one_plus = |i: usize, c: f64| &t(i, 0, c) + &t(i, 2, c);
    let polys = (0..4)
        .map(|j| {
            let m: Vec<Vec<MultiPoly<f64>>> = (0..4)
                .map(|i| {
                    vec![
                        t(i, 2, 1.0),
                        t(i, 1, 1.0),
                        one_plus(i, 0.5 * d0(i, j)),
                        one_plus(i, 0.5 * dq[i][j]),
                    ]
                })
                .collect();
            det4(&m)
        })
        .collect();
    (polys, theta.iter().map(|a| (a / 2.0).tan()).collect())
}

/// `A = X diag(λ) Y`, `B = X Y` with well-conditioned random `X`, `Y`: eigenvalues `λ`.
pub fn planted_pencil(n: usize, seed: u64) -> (Mat<f64>, Mat<f64>, Vec<f64>) {
    let mut s = seed;
    let x = Mat::<f64>::from_fn(n, n, |i, j| rnd(&mut s) + if i == j { 3.0 } else { 0.0 });
    let y = Mat::<f64>::from_fn(n, n, |i, j| rnd(&mut s) + if i == j { 3.0 } else { 0.0 });
    let l: Vec<f64> = (0..n).map(|k| -2.0 + 4.0 * k as f64 / n as f64).collect();
    let xl = Mat::<f64>::from_fn(n, n, |i, j| x[(i, j)] * l[j]);
    (&xl * &y, &x * &y, l)
}
