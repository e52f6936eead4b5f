//! Square systems: planted roots (property tests), no isolated solutions, exact vs numeric.
use bezoutian::{
    BezoutianError, MultiPoly, Solutions, SolveOptions, UniPoly, cayley_bezout_matrix,
    dixon_resultant_exact, dixon_resultant_numeric, rational_from_f64, solve_system,
};
use num_complex::Complex64;
use num_rational::BigRational;
use proptest::prelude::*;

fn lin(n: usize, coef: &[f64], c0: f64) -> MultiPoly<f64> {
    let mut t: Vec<(Vec<u32>, f64)> = (0..n)
        .map(|j| {
            let mut e = vec![0; n];
            e[j] = 1;
            (e, coef[j])
        })
        .collect();
    t.push((vec![0; n], c0));
    MultiPoly::from_terms(n, t).unwrap()
}

/// Planted system in coordinates u = A x: the equations are products of affine factors
/// in u (known roots), then x-coordinates are recovered via A^{-1}.
/// equations: (u0 - a)(u0 - b) = 0, (u1 - c) + k (u0 - a) ... built from factors.
/// Every planted root is found with its multiplicity: a planted double root is one root of
/// multiplicity 2, or two certified simple roots within `1e-7` of it (the rounding of the
/// coefficients to `f64` can split a double root into two simple ones `~1e-8` apart, which the
/// α-test then proves distinct).
fn check_roots(found: &[bezoutian::SystemRoot], want: &[(Vec<Complex64>, usize)]) {
    let total: usize = found.iter().map(|r| r.multiplicity).sum();
    let want_total: usize = want.iter().map(|w| w.1).sum();
    assert_eq!(total, want_total, "found {found:?}");
    for (w, m) in want {
        let scale = w.iter().map(|z| z.norm()).fold(1.0f64, f64::max);
        let near: Vec<&bezoutian::SystemRoot> = found
            .iter()
            .filter(|r| {
                r.coords
                    .iter()
                    .zip(w)
                    .all(|(a, b)| (a - b).norm() <= 1e-7 * scale)
            })
            .collect();
        assert_eq!(
            near.iter().map(|r| r.multiplicity).sum::<usize>(),
            *m,
            "planted {w:?} in {found:?}"
        );
        let real = w.iter().all(|z| z.im == 0.0);
        for r in &near {
            assert_eq!(r.is_real, real, "{r:?}");
            assert!(r.multiplicity == *m || r.error_bound.is_some(), "{r:?}");
            for (a, b) in r.coords.iter().zip(w) {
                assert!(
                    (a - b).norm() <= if *m == 1 { 1e-9 } else { 1e-7 } * scale,
                    "{r:?}"
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// f = (l1 - a)(l1 - b), g = (l2 - c)(l2 - d) with l1, l2 random linear forms in (x, y):
    /// four planted roots (any of which may be complex when a,b are a conjugate pair).
    #[test]
    fn planted_bivariate(m in prop::array::uniform4(-2.0f64..2.0), r in prop::array::uniform4(-1.5f64..1.5), cplx in any::<bool>(), double in any::<bool>()) {
        let det = m[0] * m[3] - m[1] * m[2];
        prop_assume!(det.abs() > 0.3);
        let l1 = |c0: f64| lin(2, &[m[0], m[1]], c0);
        let l2 = |c0: f64| lin(2, &[m[2], m[3]], c0);
        // u-values of the roots
        let (a, b): (Complex64, Complex64) = if cplx {
            (Complex64::new(r[0], 0.5 + r[1].abs()), Complex64::new(r[0], -0.5 - r[1].abs()))
        } else {
            (Complex64::new(r[0], 0.0), Complex64::new(r[0] + 0.4 + r[1].abs(), 0.0))
        };
        // f = (l1)^2 - (a+b) l1 + ab  (real coefficients)
        let s = (a + b).re; let p = (a * b).re;
        let f = &(&l1(0.0) * &l1(0.0)) - &(&l1(0.0).scale(&s) - &MultiPoly::constant(2, p));
        let (c, d) = if double { (r[2], r[2]) } else { (r[2], r[2] + 0.3 + r[3].abs()) };
        let g = &l2(-c) * &l2(-d);
        let roots = solve_system(&[f, g], &SolveOptions::default()).unwrap().into_roots();
        // x = M^{-1} u
        let inv = |u0: Complex64, u1: f64| {
            let u1 = Complex64::new(u1, 0.0);
            vec![(u0 * m[3] - u1 * m[1]) / det, (u1 * m[0] - u0 * m[2]) / det]
        };
        let mut want = vec![];
        for &u0 in &[a, b] {
            if double { want.push((inv(u0, c), 2)); } else { want.push((inv(u0, c), 1)); want.push((inv(u0, d), 1)); }
        }
        check_roots(&roots, &want);
    }

    /// Exact and numeric resultants agree; the resultant vanishes at common roots.
    #[test]
    fn exact_and_numeric_resultants_agree(c in prop::array::uniform6(-3i32..4), x0 in -3i32..4, y0 in -3i32..4) {
        // f = c0 x^2 + c1 x y + c2 y^2 + ... shifted so that (x0, y0) is a common root
        let fx = |k: i32, e: [u32; 2]| (e.to_vec(), k as f64);
        let f0 = MultiPoly::from_terms(2, vec![fx(c[0] | 1, [2, 0]), fx(c[1], [1, 1]), fx(c[2], [0, 2]), fx(1, [1, 0])]).unwrap();
        let g0 = MultiPoly::from_terms(2, vec![fx(c[3], [2, 0]), fx(c[4] | 1, [1, 1]), fx(c[5], [0, 2]), fx(1, [0, 1])]).unwrap();
        let pt = [x0 as f64, y0 as f64];
        let f = &f0 - &MultiPoly::constant(2, f0.eval(&pt).unwrap());
        let g = &g0 - &MultiPoly::constant(2, g0.eval(&pt).unwrap());
        let fq = f.map(|v| rational_from_f64(*v).unwrap());
        let gq = g.map(|v| rational_from_f64(*v).unwrap());
        match (dixon_resultant_exact(&[fq, gq], &[0]), dixon_resultant_numeric(&[f, g], &[0], 1e-10)) {
            (Ok(e), Ok(n)) => {
                prop_assert_eq!(e.resultant.degree(), n.resultant.degree());
                let scale = n.resultant.coeffs().iter().fold(0.0f64, |a, v| a.max(v.abs()));
                for (a, b) in e.resultant.coeffs().iter().zip(n.resultant.coeffs()) {
                    prop_assert!((bezoutian::Coeff::to_c64(a).re - b).abs() <= 1e-9 * scale);
                }
                prop_assert_eq!(e.resultant.eval(&BigRational::from_integer(y0.into())), BigRational::from_integer(0.into()));
            }
            (Err(BezoutianError::IdenticallyVanishingResultant { .. }), Err(BezoutianError::IdenticallyVanishingResultant { .. })) => {}
            (a, b) => prop_assert!(false, "disagree: {:?} / {:?}", a.err(), b.err()),
        }
    }
}

#[test]
fn positive_dimensional_components_are_an_outcome_with_the_isolated_points() {
    // x y = 0, x (y - 1) = 0: the line x = 0 and nothing else
    let xy = MultiPoly::from_terms(2, vec![(vec![1, 1], 1.0)]).unwrap();
    let xy1 = MultiPoly::from_terms(2, vec![(vec![1, 1], 1.0), (vec![1, 0], -1.0)]).unwrap();
    for random in [true, false] {
        let opts = SolveOptions::default().with_random_linear_form(random);
        let r = solve_system(&[xy.clone(), xy1.clone()], &opts).unwrap();
        assert_eq!(
            r,
            Solutions::PositiveDimensional { isolated: vec![] },
            "{r:?}"
        );
    }
    // two polynomials sharing a curve: (x + y - 1)(x - 2), (x + y - 1)(y + 3)
    let l = MultiPoly::from_terms(
        2,
        vec![(vec![1, 0], 1.0), (vec![0, 1], 1.0), (vec![0, 0], -1.0)],
    )
    .unwrap();
    let a = MultiPoly::from_terms(2, vec![(vec![1, 0], 1.0), (vec![0, 0], -2.0)]).unwrap();
    let b = MultiPoly::from_terms(2, vec![(vec![0, 1], 1.0), (vec![0, 0], 3.0)]).unwrap();
    // the line x + y = 1 and the isolated point (2, -3)
    let r = solve_system(&[&l * &a, &l * &b], &SolveOptions::default()).unwrap();
    assert!(r.is_positive_dimensional(), "{r:?}");
    assert_eq!(r.roots().len(), 1, "{r:?}");
    let p = &r.roots()[0];
    assert!((p.coords[0].re - 2.0).abs() < 1e-12 && (p.coords[1].re + 3.0).abs() < 1e-12);
    assert!(p.multiplicity == 1 && p.is_real && p.error_bound.is_some());
    // the Bézoutian itself reports it: f = y x, g = (y - 1) x in x with coefficients in y
    let f = [UniPoly::<f64>::zero(), UniPoly::new(vec![0.0, 1.0])];
    let g = [UniPoly::<f64>::zero(), UniPoly::new(vec![-1.0, 1.0])];
    assert!(cayley_bezout_matrix(&f, &g).det().is_zero());
}

#[test]
fn three_quadrics_at_the_bezout_bound() {
    // (x-1)(x-2) = 0, (y-1)(y+1) = 0, (z-3)(z+2) = 0 mixed by a rational change of equations
    let q = |e: [u32; 3], c: f64| (e.to_vec(), c);
    let f1 = MultiPoly::from_terms(
        3,
        vec![q([2, 0, 0], 1.0), q([1, 0, 0], -3.0), q([0, 0, 0], 2.0)],
    )
    .unwrap();
    let f2 = MultiPoly::from_terms(3, vec![q([0, 2, 0], 1.0), q([0, 0, 0], -1.0)]).unwrap();
    let f3 = MultiPoly::from_terms(
        3,
        vec![q([0, 0, 2], 1.0), q([0, 0, 1], -1.0), q([0, 0, 0], -6.0)],
    )
    .unwrap();
    let g1 = &f1 + &f2.scale(&0.5);
    let g2 = &f2 - &f3.scale(&0.25);
    let g3 = &(&f3 + &f1.scale(&2.0)) + &f2;
    let roots = solve_system(&[g1, g2, g3], &SolveOptions::default())
        .unwrap()
        .into_roots();
    let mut want = vec![];
    for x in [1.0, 2.0] {
        for y in [1.0, -1.0] {
            for z in [3.0, -2.0] {
                want.push((
                    vec![
                        Complex64::new(x, 0.0),
                        Complex64::new(y, 0.0),
                        Complex64::new(z, 0.0),
                    ],
                    1,
                ));
            }
        }
    }
    check_roots(&roots, &want);
}

#[test]
fn dixon_three_variables_exact_resultant_vanishes_at_common_root() {
    // three polynomials in (x, y) with a parameter a, common root (x, y) = (1, 2) at a = 3
    let r = |n: i64| BigRational::from_integer(n.into());
    let t = |e: [u32; 3], c: i64| (e.to_vec(), r(c));
    // x + y - a, x y - 2 a + 4, x^2 + y - a
    let f =
        MultiPoly::from_terms(3, vec![t([1, 0, 0], 1), t([0, 1, 0], 1), t([0, 0, 1], -1)]).unwrap();
    let g =
        MultiPoly::from_terms(3, vec![t([1, 1, 0], 1), t([0, 0, 1], -2), t([0, 0, 0], 4)]).unwrap();
    let h =
        MultiPoly::from_terms(3, vec![t([2, 0, 0], 1), t([0, 1, 0], 1), t([0, 0, 1], -1)]).unwrap();
    let res = dixon_resultant_exact(&[f, g, h], &[0, 1]).unwrap();
    assert_eq!(res.hidden, Some(2));
    assert_eq!(res.resultant.eval(&r(3)), r(0));
    assert_ne!(res.resultant.eval(&r(5)), r(0));
}

#[test]
fn stage1_curves_through_the_solver() {
    // g(t1,t2) = A t1²(1+t2²) + B t2²(1+t1²) + C (t1² t2² + t1 t2), A = w1(w1+1), B = w2(w2+1), C = 2 w1 w2
    let g = |w1: f64, w2: f64| {
        let (a, b, c) = (w1 * (w1 + 1.0), w2 * (w2 + 1.0), 2.0 * w1 * w2);
        MultiPoly::from_terms(
            2,
            vec![
                (vec![2, 0], a),
                (vec![2, 2], a + b + c),
                (vec![0, 2], b),
                (vec![1, 1], c),
            ],
        )
        .unwrap()
    };
    let roots = solve_system(&[g(0.3, -0.6), g(-1.9, 0.52)], &SolveOptions::default())
        .unwrap()
        .into_roots();
    assert_eq!(
        roots.iter().map(|r| r.multiplicity).sum::<usize>(),
        8,
        "{roots:?}"
    );
    let origin = roots
        .iter()
        .find(|r| r.coords.iter().all(|z| z.norm() < 1e-9))
        .expect("origin");
    assert_eq!(origin.multiplicity, 4);
    for s in [1.0, -1.0] {
        let cyc = vec![Complex64::new(0.0, s), Complex64::new(0.0, s)];
        assert!(roots.iter().any(|r| {
            r.multiplicity == 1
                && r.coords
                    .iter()
                    .zip(&cyc)
                    .all(|(a, b)| (a - b).norm() < 1e-9)
        }));
    }
}
