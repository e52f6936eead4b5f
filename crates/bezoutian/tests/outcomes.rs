//! Planted truths of every kind issue 24 named, over many seeds: linear systems, roots of any
//! magnitude, close simple roots, exact multiple roots, no solution, a positive-dimensional
//! component beside an isolated point, Wilkinson's polynomials, the 6R structure, all-infinite
//! pencils, and exact resultants against a product formula.

use bezoutian::{
    BigRational, MultiPoly, NoSolution, PencilOptions, RootOptions, Solutions, SolveOptions,
    UniPoly, faer::Mat, generalized_eigen_checked, resultant, solve_system, univariate_roots,
};
use num_complex::Complex64;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn poly(n: usize, t: &[(Vec<u32>, f64)]) -> MultiPoly<f64> {
    MultiPoly::from_terms(n, t.to_vec()).unwrap()
}

/// `c·x + c0` in `n` unknowns.
fn linear(c: &[f64], c0: f64) -> MultiPoly<f64> {
    let n = c.len();
    let mut t: Vec<(Vec<u32>, f64)> = (0..n)
        .map(|j| {
            let mut e = vec![0; n];
            e[j] = 1;
            (e, c[j])
        })
        .collect();
    t.push((vec![0; n], c0));
    poly(n, &t)
}

fn close(a: &[Complex64], b: &[f64], tol: f64) -> bool {
    let s = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - Complex64::new(*y, 0.0)).norm() <= tol * s)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// A random linear system with a planted solution: exactly that root, real, certified.
    #[test]
    fn random_linear_systems_have_their_one_root(n in 2usize..=15, seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let x0: Vec<f64> = (0..n).map(|_| rng.random_range(-5.0..5.0)).collect();
        let polys: Vec<MultiPoly<f64>> = (0..n)
            .map(|_| {
                let c: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
                let c0 = -c.iter().zip(&x0).map(|(a, b)| a * b).sum::<f64>();
                linear(&c, c0)
            })
            .collect();
        let s = solve_system(&polys, &SolveOptions::default()).unwrap();
        let Solutions::Isolated(r) = s else { panic!("{s:?}") };
        prop_assert_eq!(r.len(), 1);
        prop_assert!(r[0].is_real && r[0].multiplicity == 1);
        prop_assert!(close(&r[0].coords, &x0, 1e-8), "{:?} vs {:?}", r[0].coords, x0);
    }

    /// Two conics whose four roots have size `10^k`: all four, with their realness.
    #[test]
    fn roots_of_any_magnitude(k in -6i32..=6, a in 0.2f64..0.9, seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let r = 10f64.powi(k);
        let (cx, cy) = (rng.random_range(-0.5..0.5) * r, rng.random_range(-0.5..0.5) * r);
        // (x - cx)^2 + (y - cy)^2 = r^2 and (x - cx)(y - cy) = a r^2 / 2: 4 real roots
        let u = |c: f64| linear(&[1.0, 0.0], -c);
        let v = |c: f64| linear(&[0.0, 1.0], -c);
        let circle = &(&(&u(cx) * &u(cx)) + &(&v(cy) * &v(cy))) - &MultiPoly::constant(2, r * r);
        let hyper = &(&u(cx) * &v(cy)) - &MultiPoly::constant(2, 0.5 * a * r * r);
        let s = solve_system(&[circle.clone(), hyper.clone()], &SolveOptions::default()).unwrap();
        prop_assert_eq!(s.count(), 4, "{:?}", s);
        prop_assert!(s.roots().iter().all(|x| x.is_real && x.multiplicity == 1), "{:?}", s);
        for x in s.roots() {
            let p = &x.coords;
            let e = circle.eval_c64(p).unwrap().norm() / (r * r);
            prop_assert!(e < 1e-10, "{:?} {e}", p);
        }
    }

    /// Two simple roots `d` apart (1e-6 <= d <= 1e-4) on a random line: two roots, not one
    /// double root.
    #[test]
    fn close_simple_roots_stay_apart(e in -6.0f64..-4.0, t in 0.0f64..3.0, a in -2.0f64..2.0, b in -2.0f64..2.0) {
        let d = 10f64.powf(e);
        let (c, s) = (t.cos(), t.sin());
        // l1 = c x + s y, l2 = -s x + c y: (l1 - a)(l1 - a - d) = 0, l2 = b
        let l1 = |k: f64| linear(&[c, s], -k);
        let f = &l1(a) * &l1(a + d);
        let g = linear(&[-s, c], -b);
        let r = solve_system(&[f, g], &SolveOptions::default()).unwrap();
        prop_assert_eq!(r.roots().len(), 2, "d = {}: {:?}", d, r);
        for (k, x) in [a, a + d].into_iter().enumerate() {
            let want = [c * x - s * b, s * x + c * b];
            prop_assert!(r.roots().iter().any(|q| q.multiplicity == 1 && close(&q.coords, &want, 1e-9)), "{k}: {:?}", r);
        }
    }

    /// A circle and a tangent line with integer data (an exact double root) and a random
    /// second pair (two more roots): the double root has multiplicity 2.
    #[test]
    fn exact_tangency_is_a_double_root(p in -5i32..=5, q in 1i32..=5) {
        let (a, b) = (f64::from(p), f64::from(q));
        let r2 = a * a + b * b;
        let circle = poly(2, &[(vec![2, 0], 1.0), (vec![0, 2], 1.0), (vec![0, 0], -r2)]);
        let tangent = linear(&[a, b], -r2);
        let s = solve_system(&[circle, tangent], &SolveOptions::default()).unwrap();
        let Solutions::Isolated(r) = s else { panic!("{s:?}") };
        prop_assert_eq!(r.len(), 1, "{:?}", r);
        prop_assert_eq!(r[0].multiplicity, 2);
        prop_assert!(r[0].is_real && close(&r[0].coords, &[a, b], 1e-7), "{:?}", r);
    }

    /// No solution, said so: concentric circles, parallel lines, `x y = c1, x y = c2`.
    #[test]
    fn inconsistent_systems_have_no_solution(c in -3.0f64..3.0, d in -3.0f64..3.0, r1 in 0.5f64..2.0, dr in 0.1f64..2.0, k in 0.5f64..3.0) {
        let u = linear(&[1.0, 0.0], -c);
        let v = linear(&[0.0, 1.0], -d);
        let sq = &(&u * &u) + &(&v * &v);
        let circles = [&sq - &MultiPoly::constant(2, r1 * r1), &sq - &MultiPoly::constant(2, (r1 + dr) * (r1 + dr))];
        let s = solve_system(&circles, &SolveOptions::default()).unwrap();
        prop_assert_eq!(s, Solutions::None(NoSolution::AtInfinity));
        let lines = [linear(&[1.0, k], -c), linear(&[2.0, 2.0 * k], -c - dr)];
        let s = solve_system(&lines, &SolveOptions::default()).unwrap();
        prop_assert_eq!(s, Solutions::None(NoSolution::InconsistentLinear));
        let xy = poly(2, &[(vec![1, 1], 1.0)]);
        let hyp = [&xy - &MultiPoly::constant(2, k), &xy - &MultiPoly::constant(2, k + dr)];
        prop_assert!(matches!(solve_system(&hyp, &SolveOptions::default()).unwrap(), Solutions::None(_)));
    }

    /// `l (x - p1) = 0, l (y - p2) = 0` with `l` a random line: the line is a component, and
    /// the point `p` (off the line) is the one isolated root.
    #[test]
    fn a_line_and_an_isolated_point(a in -2.0f64..2.0, b in 0.5f64..2.0, c in -2.0f64..2.0, p1 in -3.0f64..3.0, p2 in -3.0f64..3.0) {
        prop_assume!((a * p1 + b * p2 + c).abs() > 0.3);
        let l = linear(&[a, b], c);
        let f = &l * &linear(&[1.0, 0.0], -p1);
        let g = &l * &linear(&[0.0, 1.0], -p2);
        let s = solve_system(&[f, g], &SolveOptions::default()).unwrap();
        prop_assert!(s.is_positive_dimensional(), "{:?}", s);
        prop_assert_eq!(s.roots().len(), 1, "{:?}", s);
        prop_assert!(close(&s.roots()[0].coords, &[p1, p2], 1e-9), "{:?}", s);
    }

    /// The 6R inverse-position structure (ipp) with random coefficients: 16 roots
    /// with default options, each certified.
    #[test]
    fn six_r_structure_with_random_coefficients(seed in any::<u64>()) {
        let s = solve_system(&six_r(seed), &SolveOptions::default()).unwrap();
        prop_assert_eq!(s.count(), 16, "{:?}", s);
        prop_assert!(s.roots().iter().all(|x| x.multiplicity == 1 && x.residual < 1e-12));
    }
}

/// The 6R inverse-position structure (ipp) with coefficients drawn from `seed`.
fn six_r(seed: u64) -> Vec<MultiPoly<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut r = || rng.random_range(-1.0..1.0);
    let n = 8;
    let m = |vars: &[usize], c: f64| {
        let mut e = vec![0u32; n];
        for &v in vars {
            e[v] += 1;
        }
        (e, c)
    };
    vec![
        poly(
            n,
            &[
                m(&[0, 2], r()),
                m(&[1, 2], r()),
                m(&[0], r()),
                m(&[1], r()),
                m(&[3], r()),
                m(&[6], 1.0),
                m(&[], r()),
            ],
        ),
        poly(
            n,
            &[
                m(&[0, 2], r()),
                m(&[1, 2], r()),
                m(&[0], r()),
                m(&[1], r()),
                m(&[3], r()),
                m(&[], r()),
            ],
        ),
        poly(n, &[m(&[5, 7], 1.0), m(&[0], r()), m(&[1], r())]),
        poly(n, &[m(&[0], r()), m(&[1], r()), m(&[], 0.2 * r())]),
        poly(n, &[m(&[0, 0], 1.0), m(&[1, 1], 1.0), m(&[], -1.0)]),
        poly(n, &[m(&[2, 2], 1.0), m(&[3, 3], 1.0), m(&[], -1.0)]),
        poly(n, &[m(&[4, 4], 1.0), m(&[5, 5], 1.0), m(&[], -1.0)]),
        poly(n, &[m(&[6, 6], 1.0), m(&[7, 7], 1.0), m(&[], -1.0)]),
    ]
}

/// A 6R instance (found by the proptest above) where, over one branch of `(x1, x2)`, the
/// block in `(x3, x4)` has a complex-conjugate pair whose values of the random linear form
/// nearly coincide: the pair is one eigenvalue cluster, and substituting its mean (a real
/// point that is no root) into the later blocks lost 8 of the 16 roots.
#[test]
fn six_r_conjugate_pair_in_one_cluster_keeps_both_roots() {
    let s = solve_system(&six_r(6954293717410456419), &SolveOptions::default()).unwrap();
    assert_eq!(s.count(), 16, "{s:?}");
    assert_eq!(s.roots().iter().filter(|x| x.is_real).count(), 8, "{s:?}");
    assert!(
        s.roots()
            .iter()
            .all(|x| x.multiplicity == 1 && x.residual < 1e-12)
    );
}

/// Wilkinson's polynomials `prod (x - k)`, `k = 1..n`: every root real (issue 24: the
/// Aberth default called up to 16 of 20 non-real), each within the perturbation the `f64`
/// rounding of the coefficients causes.
#[test]
fn wilkinson_polynomials_have_all_roots_real() {
    for n in [8, 10, 12, 14, 16, 18, 20] {
        let mut p = UniPoly::constant(1.0);
        for k in 1..=n {
            p = &p * &UniPoly::new(vec![-f64::from(k), 1.0]);
        }
        let r = univariate_roots(&p, &RootOptions::default()).unwrap();
        assert_eq!(r.len(), n as usize, "n = {n}: {r:?}");
        for (k, x) in r.iter().enumerate() {
            assert!(x.is_real && x.multiplicity == 1, "n = {n}: {x:?}");
            assert!((x.value.re - (k + 1) as f64).abs() < 1e-3, "n = {n}: {x:?}");
        }
    }
}

/// A pencil whose eigenvalues are all infinite (`B = 0`) is an answer, not an error.
#[test]
fn all_infinite_pencil_is_checked_not_refused() {
    let a = Mat::<f64>::from_fn(3, 3, |i, j| if i == j { 1.0 + i as f64 } else { 0.1 });
    let b = Mat::<f64>::zeros(3, 3);
    let e = generalized_eigen_checked(a.as_ref(), b.as_ref(), &PencilOptions::default()).unwrap();
    assert_eq!(e.pairs.len(), 3);
    assert!(e.pairs.iter().all(|p| p.is_infinite && p.value().is_none()));
    assert!(e.worst_residual <= 1e-15);
}

/// `Res_y(f, g) = prod_i g(x, r_i(x))` for `f = prod_i (y - r_i(x))` monic: a 16x16 Sylvester
/// matrix over the rationals with degree-8 coefficients, exactly.
#[test]
fn exact_sylvester_resultant_matches_the_product_formula() {
    let q = |n: i64| BigRational::from_integer(n.into());
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    // f = prod_{i=1..8} (y - i x - i)
    let lin = |i: i64| {
        MultiPoly::from_terms(
            2,
            vec![(vec![0, 1], q(1)), (vec![1, 0], q(-i)), (vec![0, 0], q(-i))],
        )
        .unwrap()
    };
    let f = (1..=8).fold(MultiPoly::constant(2, q(1)), |acc, i| &acc * &lin(i));
    // g: degree 8 in y, coefficients of degree 8 in x, integers in -9..9
    let mut terms = Vec::new();
    for a in 0..=8u32 {
        for b in 0..=8u32 {
            terms.push((vec![a, b], q(rng.random_range(-9..=9))));
        }
    }
    let g = MultiPoly::from_terms(2, terms).unwrap();
    let res = resultant(&f, &g, 1).unwrap();
    // prod_i g(x, i x + i), as a polynomial in x
    let mut want = MultiPoly::constant(2, q(1));
    for i in 1..=8 {
        let subs = [
            MultiPoly::var(2, 0).unwrap(),
            MultiPoly::from_terms(2, vec![(vec![1, 0], q(i)), (vec![0, 0], q(i))]).unwrap(),
        ];
        want = &want * &g.compose(&subs).unwrap();
    }
    assert_eq!(res, want);
}
