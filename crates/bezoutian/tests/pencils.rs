//! Checked generalized eigenproblems at the sizes the solver reaches (>= 100 rows): every
//! eigenpair's backward error, eigenvalues against planted ones, the pencils of real
//! systems, the repair of defective eigenvalues.

use bezoutian::{
    MultiPoly, PencilOptions, SolveOptions, generalized_eigen_checked, polynomial_eigen_checked,
    solve_system_report,
};
use faer::Mat;
use num_complex::Complex64;

mod support;

use support::{planted_pencil, rnd};

#[test]
fn planted_pencils_of_100_and_250_rows_every_pair_checked() {
    for (n, seed) in [(100, 1), (250, 2)] {
        let (a, b, l) = planted_pencil(n, seed);
        let e =
            generalized_eigen_checked(a.as_ref(), b.as_ref(), &PencilOptions::default()).unwrap();
        assert_eq!(e.pairs.len(), n);
        assert!(e.worst_residual <= 1e-12, "{n}: {:e}", e.worst_residual);
        let mut got: Vec<f64> = e.pairs.iter().map(|p| p.value().unwrap().re).collect();
        got.sort_by(f64::total_cmp);
        for (g, w) in got.iter().zip(&l) {
            assert!((g - w).abs() <= 1e-9, "{n}: {g} vs {w}");
        }
        // the residual is recomputed here, independently of the helper
        for p in &e.pairs {
            let mut num = 0.0;
            for i in 0..n {
                let mut s = Complex64::new(0.0, 0.0);
                for j in 0..n {
                    s += (p.beta * a[(i, j)] - p.alpha * b[(i, j)]) * p.vector[j];
                }
                num += s.norm_sqr();
            }
            assert!(
                num.sqrt() <= 1e-10 * (p.beta.norm() * a.norm_l2() + p.alpha.norm() * b.norm_l2())
            );
        }
    }
}

#[test]
fn random_real_pencil_with_complex_pairs() {
    let mut s = 3u64;
    let n = 90;
    let a = Mat::<f64>::from_fn(n, n, |_, _| rnd(&mut s));
    let b = Mat::<f64>::from_fn(n, n, |_, _| rnd(&mut s));
    let e = generalized_eigen_checked(a.as_ref(), b.as_ref(), &PencilOptions::default()).unwrap();
    assert!(e.worst_residual <= 1e-12, "{:e}", e.worst_residual);
    let complex = e
        .pairs
        .iter()
        .filter(|p| p.value().is_some_and(|z| z.im.abs() > 1e-6))
        .count();
    assert!(complex >= 2, "a random real pencil has complex pairs");
    // conjugate pairs come together
    for p in e.pairs.iter().filter_map(|p| p.value()) {
        assert!(
            e.pairs
                .iter()
                .filter_map(|q| q.value())
                .any(|q| (q - p.conj()).norm() <= 1e-9 * p.norm().max(1.0))
        );
    }
}

#[test]
fn defective_and_infinite_eigenvalues_get_checked_vectors() {
    // det(A - λB) = -λ² with B singular in the other direction: a Jordan block at 0
    let a = Mat::<f64>::from_fn(2, 2, |i, j| [[0.0, 0.0], [0.0, 0.5]][i][j]);
    let b = Mat::<f64>::from_fn(2, 2, |i, j| [[0.0, -1.0], [-1.0, 0.0]][i][j]);
    let e = generalized_eigen_checked(a.as_ref(), b.as_ref(), &PencilOptions::default()).unwrap();
    assert!(e.worst_residual <= 1e-14, "{e:?}");
    assert!(
        e.pairs
            .iter()
            .all(|p| p.value().is_some_and(|z| z.norm() < 1e-7))
    );
    // B = diag(1, 0): one infinite eigenvalue
    let a = Mat::<f64>::from_fn(2, 2, |i, j| [[2.0, 1.0], [0.0, 3.0]][i][j]);
    let b = Mat::<f64>::from_fn(2, 2, |i, j| [[1.0, 0.0], [0.0, 0.0]][i][j]);
    let e = generalized_eigen_checked(a.as_ref(), b.as_ref(), &PencilOptions::default()).unwrap();
    assert_eq!(e.pairs.iter().filter(|p| p.is_infinite).count(), 1);
    assert!(e.worst_residual <= 1e-14);
}

#[test]
fn bad_input_is_a_typed_error() {
    let a = Mat::<f64>::zeros(3, 3);
    let b = Mat::<f64>::zeros(2, 2);
    assert!(generalized_eigen_checked(a.as_ref(), b.as_ref(), &PencilOptions::default()).is_err());
    let a = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { f64::NAN } else { 0.0 });
    let b = Mat::<f64>::identity(2, 2);
    assert!(matches!(
        generalized_eigen_checked(a.as_ref(), b.as_ref(), &PencilOptions::default()),
        Err(bezoutian::BezoutianError::NonFinite { .. })
    ));
}

#[test]
fn matrix_polynomial_of_120_row_linearization() {
    // M(λ) = M0 + λ M1 + λ² M2 + λ³ M3, 40 x 40: 120 eigenvalues
    let mut s = 9u64;
    let r = 40;
    let m: Vec<Mat<f64>> = (0..4)
        .map(|_| Mat::<f64>::from_fn(r, r, |_, _| rnd(&mut s)))
        .collect();
    let e = polynomial_eigen_checked(&m, &PencilOptions::default()).unwrap();
    assert_eq!(e.pairs.len() + e.infinite, 120);
    assert_eq!(e.infinite, 0);
    assert!(e.linearization.worst_residual <= 1e-12);
    assert!(e.pairs.iter().all(|p| p.residual <= 1e-10));
}

fn dense(n: usize, d: u32, s: &mut u64) -> MultiPoly<f64> {
    let mut terms = Vec::new();
    for a in 0..=d {
        for b in 0..=d - a {
            let mut e = vec![a, b];
            e.truncate(n);
            terms.push((e, rnd(s)));
        }
    }
    MultiPoly::from_terms(n, terms).unwrap()
}

#[test]
fn the_solvers_own_pencils_at_100_and_144_rows() {
    // two dense bivariate curves of degree d: d² roots, a d²-row pencil
    for (d, seed) in [(10u32, 99u64), (12, 7)] {
        let mut s = seed;
        let sys = vec![dense(2, d, &mut s), dense(2, d, &mut s)];
        let r = solve_system_report(&sys, &SolveOptions::default()).unwrap();
        let want = (d * d) as usize;
        assert!(r.rank >= want, "pencil {} rows", r.rank);
        assert!(
            r.worst_pencil_residual <= 1e-12,
            "{:e}",
            r.worst_pencil_residual
        );
        assert_eq!(r.solutions.count(), want);
        assert!(r.solutions.roots().iter().all(|x| x.residual <= 1e-9));
    }
}
