//! Criterion benches of the bezoutian crate.
use bezoutian::{
    Coeff, MultiPoly, RootMethod, RootOptions, SolveOptions, UniPoly, cayley_bezout_matrix,
    parse_system, solve_system, univariate_roots,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn g_curve(w1: f64, w2: f64) -> [UniPoly<f64>; 3] {
    let a = w1 * (w1 + 1.0);
    let b = w2 * (w2 + 1.0);
    let c = 2.0 * w1 * w2;
    [
        UniPoly::new(vec![0.0, 0.0, a]),
        UniPoly::new(vec![0.0, c]),
        UniPoly::new(vec![b, 0.0, a + b + c]),
    ]
}

fn bench_univariate(c: &mut Criterion) {
    // degree 8 with 8 simple roots (real and complex)
    let roots = [-2.0, -0.7, 0.4, 1.9];
    let mut p = UniPoly::new(vec![1.0]);
    for r in roots {
        p = &p * &UniPoly::new(vec![-r, 1.0]);
    }
    for (a, b) in [(0.3, 1.1), (-1.2, 0.5)] {
        p = &p * &UniPoly::new(vec![a * a + b * b, -2.0 * a, 1.0]);
    }
    let aberth = RootOptions::default().with_method(RootMethod::Aberth);
    let companion = RootOptions::default();
    c.bench_function("univariate_roots_deg8_aberth", |b| {
        b.iter(|| univariate_roots(black_box(&p), &aberth).unwrap())
    });
    c.bench_function("univariate_roots_deg8_companion", |b| {
        b.iter(|| univariate_roots(black_box(&p), &companion).unwrap())
    });
}

fn bench_stage1(c: &mut Criterion) {
    let g3 = g_curve(0.7, -0.35);
    let g4 = g_curve(-1.9, 0.52);
    let opts = RootOptions::default();
    c.bench_function("stage1_pair_bezout_det_roots_t2", |b| {
        b.iter(|| {
            let m = cayley_bezout_matrix(black_box(&g3), black_box(&g4));
            let r = m.det();
            let roots = univariate_roots(&r, &opts).unwrap();
            let mut t2 = Vec::with_capacity(roots.len());
            for root in &roots {
                let z = root.value;
                let e = |i, j| {
                    let p: &UniPoly<f64> = m.get(i, j);
                    p.coeffs()
                        .iter()
                        .rev()
                        .fold(num_complex::Complex64::new(0.0, 0.0), |acc, c| acc * z + c)
                };
                let (a, bb) = (e(0, 0), e(0, 1));
                t2.push(if bb.norm() > 0.0 {
                    -a / bb
                } else {
                    -e(1, 0) / e(1, 1)
                });
            }
            t2
        })
    });
}

/// Dense random-looking quadric in `n` variables (deterministic coefficients).
fn quadric(n: usize, seed: u64) -> MultiPoly<f64> {
    let mut s = seed;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut terms = Vec::new();
    for i in 0..n {
        for j in i..n {
            let mut e = vec![0; n];
            e[i] += 1;
            e[j] += 1;
            terms.push((e, next()));
        }
        let mut e = vec![0; n];
        e[i] = 1;
        terms.push((e, next()));
    }
    terms.push((vec![0; n], next()));
    MultiPoly::from_terms(n, terms).unwrap()
}

fn bench_systems(c: &mut Criterion) {
    let opts = SolveOptions::default();
    for n in [3usize, 4] {
        let sys: Vec<MultiPoly<f64>> = (0..n).map(|k| quadric(n, 17 + k as u64)).collect();
        let total = solve_system(&sys, &opts).unwrap().count();
        assert_eq!(total, 1 << n, "Bezout bound for {n} quadrics");
        c.bench_function(&format!("solve_{n}_quadrics_{n}_vars"), |b| {
            b.iter(|| solve_system(black_box(&sys), &opts).unwrap())
        });
    }
}

/// The systems of the peer table (crates/bezoutian/peers/systems), as `solve_peer_<name>`.
fn bench_peer_systems(c: &mut Criterion) {
    let opts = SolveOptions::default();
    for (name, text, want) in [
        ("conics", include_str!("../peers/systems/conics.txt"), 4),
        (
            "quadrics3",
            include_str!("../peers/systems/quadrics3.txt"),
            8,
        ),
        (
            "quadrics4",
            include_str!("../peers/systems/quadrics4.txt"),
            16,
        ),
        (
            "quadrics5",
            include_str!("../peers/systems/quadrics5.txt"),
            32,
        ),
        ("ipp", include_str!("../peers/systems/ipp.txt"), 16),
        ("stage1", include_str!("../peers/systems/stage1.txt"), 8),
        (
            "double_root",
            include_str!("../peers/systems/double_root.txt"),
            2,
        ),
        (
            "complex_only",
            include_str!("../peers/systems/complex_only.txt"),
            4,
        ),
    ] {
        let (_, polys) = parse_system(text).unwrap();
        let sys: Vec<MultiPoly<f64>> = polys.iter().map(|p| p.map(f64::from_rational)).collect();
        assert_eq!(solve_system(&sys, &opts).unwrap().count(), want, "{name}");
        c.bench_function(&format!("solve_peer_{name}"), |b| {
            b.iter(|| solve_system(black_box(&sys), &opts).unwrap())
        });
    }
}

criterion_group!(
    benches,
    bench_univariate,
    bench_stage1,
    bench_systems,
    bench_peer_systems
);
criterion_main!(benches);
