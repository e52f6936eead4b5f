//! `cargo run --release -p bezoutian --example faer_qz_probe`
//!
//! What faer 0.24's generalized eigensolver does at the sizes bezoutian's pencils reach
//! (figures of docs/bezoutian.md). Four probes:
//! 1. the eigenvalues-only path (`gevd_real` without eigenvectors): how many `α = β = 0`;
//! 2. the default parameters (blocked multishift QZ from 75 rows) against the unblocked
//!    path bezoutian uses, with eigenvectors: time, worst eigenpair backward error
//!    `‖(βA − αB)v‖ / ((|β|‖A‖ + |α|‖B‖)‖v‖)`, and for planted pencils the worst
//!    eigenvalue error;
//! 3. the `(alphar, alphai)` that `gevd_real` reports for the second member of a complex
//!    pair (compared with the conjugate of the first);
//! 4. bezoutian's own pencils through `generalized_eigen_checked`.
use bezoutian::{MultiPoly, SolveOptions, solve_system_report};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::evd::ComputeEigenvectors;
use faer::linalg::gevd::{self, GevdParams};
use faer::{Auto, Mat, Par, Spec, diag::Diag};
use num_complex::Complex64;
use std::time::{Duration, Instant};

#[path = "../tests/support/mod.rs"]
mod support;
use support::{planted_pencil, rnd};

struct Out {
    time: Duration,
    zeros: usize,
    worst: f64,
    alpha: Vec<Complex64>,
    beta: Vec<f64>,
    pair_mismatch: usize,
}

fn run(a: &Mat<f64>, b: &Mat<f64>, vectors: bool, unblocked: bool) -> Out {
    let n = a.nrows();
    let mut p: GevdParams = <GevdParams as Auto<f64>>::auto();
    if unblocked {
        p.schur.blocking_threshold = usize::MAX;
    }
    let (mut aa, mut bb) = (a.clone(), b.clone());
    let (mut sre, mut sim, mut be) = (
        Diag::<f64>::zeros(n),
        Diag::<f64>::zeros(n),
        Diag::<f64>::zeros(n),
    );
    let mut u = Mat::<f64>::zeros(n, n);
    let cv = if vectors {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    let mut mem = MemBuffer::new(
        gevd::gevd_scratch::<f64>(n, ComputeEigenvectors::No, cv, Par::Seq, Spec::new(p))
            .and(StackReq::new_aligned::<f64>(4 * n * n + 64, 128)),
    );
    let t = Instant::now();
    gevd::gevd_real(
        aa.as_mut(),
        bb.as_mut(),
        sre.as_mut(),
        sim.as_mut(),
        be.as_mut(),
        None,
        if vectors { Some(u.as_mut()) } else { None },
        Par::Seq,
        MemStack::new(&mut mem),
        Spec::new(p),
    )
    .expect("faer QZ converges on these pencils");
    let time = t.elapsed();
    let (sre, sim, be) = (sre.column_vector(), sim.column_vector(), be.column_vector());
    let zeros = (0..n)
        .filter(|&i| sre[i] == 0.0 && sim[i] == 0.0 && be[i] == 0.0)
        .count();
    let mut alpha = Vec::new();
    let mut beta = Vec::new();
    let mut worst = 0.0f64;
    let mut pair_mismatch = 0;
    let mut k = 0;
    while k < n {
        let pair = sim[k] != 0.0 && k + 1 < n;
        let members: Vec<(Complex64, Vec<Complex64>)> = if pair {
            // eigenvalue of the second member as reported vs the conjugate of the first
            let z1 = Complex64::new(sre[k], sim[k]) / be[k];
            let z2 = Complex64::new(sre[k + 1], sim[k + 1]) / be[k + 1];
            if (z2 - z1.conj()).norm() > 1e-8 * z1.norm() {
                pair_mismatch += 1;
            }
            let v: Vec<Complex64> = (0..n)
                .map(|i| Complex64::new(u[(i, k)], u[(i, k + 1)]))
                .collect();
            let vc: Vec<Complex64> = v.iter().map(|z| z.conj()).collect();
            vec![
                (Complex64::new(sre[k], sim[k]), v),
                (Complex64::new(sre[k], -sim[k]), vc),
            ]
        } else {
            vec![(
                Complex64::new(sre[k], 0.0),
                (0..n).map(|i| Complex64::new(u[(i, k)], 0.0)).collect(),
            )]
        };
        for (al, v) in members {
            alpha.push(al);
            beta.push(be[k]);
            if vectors {
                let bt = Complex64::new(be[k], 0.0);
                let mut num = 0.0;
                for i in 0..n {
                    let mut s = Complex64::new(0.0, 0.0);
                    for j in 0..n {
                        s += (bt * a[(i, j)] - al * b[(i, j)]) * v[j];
                    }
                    num += s.norm_sqr();
                }
                let vn = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
                let den = (bt.norm() * a.norm_l2() + al.norm() * b.norm_l2()) * vn;
                worst = worst.max(if den > 0.0 {
                    num.sqrt() / den
                } else {
                    f64::INFINITY
                });
            }
        }
        k += if pair { 2 } else { 1 };
    }
    Out {
        time,
        zeros,
        worst,
        alpha,
        beta,
        pair_mismatch,
    }
}

fn random_pencil(n: usize, seed: u64) -> (Mat<f64>, Mat<f64>) {
    let mut s = seed;
    (
        Mat::from_fn(n, n, |_, _| rnd(&mut s)),
        Mat::from_fn(n, n, |_, _| rnd(&mut s)),
    )
}

fn eig_error(o: &Out, l: &[f64]) -> f64 {
    let mut got: Vec<f64> = o.alpha.iter().zip(&o.beta).map(|(a, b)| a.re / b).collect();
    got.sort_by(f64::total_cmp);
    got.iter()
        .zip(l)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

fn dense2(d: u32, s: &mut u64) -> MultiPoly<f64> {
    let mut terms = Vec::new();
    for a in 0..=d {
        for b in 0..=d - a {
            terms.push((vec![a, b], rnd(s)));
        }
    }
    MultiPoly::from_terms(2, terms).unwrap()
}

fn main() {
    println!("## 1. eigenvalues only (gevd_real without eigenvectors), random real pencils");
    println!("| n | pairs with α = β = 0 |");
    println!("|---|---|");
    for n in [16, 32, 33, 48, 64, 100, 200] {
        let (a, b) = random_pencil(n, n as u64);
        let o = run(&a, &b, false, false);
        println!("| {n} | {} |", o.zeros);
    }
    println!();
    println!("## 2. with eigenvectors: faer default (blocked from 75 rows) vs unblocked");
    println!(
        "| pencil | n | default: time | default: worst backward error | default: eigenvalue error | unblocked: time | unblocked: worst backward error | unblocked: eigenvalue error |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for n in [64, 74, 75, 100] {
        let (a, b) = random_pencil(n, 7 + n as u64);
        let d = run(&a, &b, true, false);
        let u = run(&a, &b, true, true);
        println!(
            "| random | {n} | {:.1?} | {:.1e} | – | {:.1?} | {:.1e} | – |",
            d.time, d.worst, u.time, u.worst
        );
    }
    for n in [100, 150, 300] {
        let (a, b, l) = planted_pencil(n, n as u64);
        let d = run(&a, &b, true, false);
        let u = run(&a, &b, true, true);
        println!(
            "| planted real spectrum | {n} | {:.1?} | {:.1e} | {:.1e} | {:.1?} | {:.1e} | {:.1e} |",
            d.time,
            d.worst,
            eig_error(&d, &l),
            u.time,
            u.worst,
            eig_error(&u, &l)
        );
    }
    println!();
    println!(
        "## 3. complex pairs whose second member (alphar + i alphai)/beta at k+1 is not the conjugate of the first"
    );
    for n in [10, 40, 90] {
        let (a, b) = random_pencil(n, 100 + n as u64);
        let o = run(&a, &b, true, true);
        let pairs = o.alpha.iter().filter(|z| z.im > 0.0).count();
        println!("- n = {n}: {} of {pairs} complex pairs", o.pair_mismatch);
    }
    println!();
    println!(
        "## 4. bezoutian's own pencils (generalized_eigen_checked through solve_system_report)"
    );
    println!(
        "| system | Dixon matrix | pencil | roots | worst eigenpair backward error | route | solve time |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (d, seed) in [(10u32, 99u64), (12, 7), (14, 5)] {
        let mut s = seed;
        let sys = vec![dense2(d, &mut s), dense2(d, &mut s)];
        let t = Instant::now();
        let r = solve_system_report(&sys, &SolveOptions::default()).unwrap();
        let el = t.elapsed();
        println!(
            "| 2 dense curves of degree {d} | {}x{} | {} | {} | {:.1e} | {:?} | {:.1?} |",
            r.dixon_size.0,
            r.dixon_size.1,
            r.rank,
            r.solutions.count(),
            r.worst_pencil_residual,
            r.qz_route,
            el
        );
    }
}
