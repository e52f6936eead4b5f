//! The stage-1 system of method.md §2: two bidegree-(2,2) curves g_3, g_4 in (t1, t2).
//! Named acceptance test: the degree-8 resultant factors as c t^4 (t^2 + 1)(t^2 - τ^2).

use bezoutian::{RootOptions, UniPoly, cayley_bezout_matrix, univariate_roots};
use num_complex::Complex64;

/// Coefficients (ascending powers of t2) of
/// g(t1,t2) = w1(w1+1) t1²(1+t2²) + w2(w2+1) t2²(1+t1²) + 2 w1 w2 (t1² t2² + t1 t2).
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

fn eval2(g: &[UniPoly<f64>; 3], t1: f64, t2: f64) -> f64 {
    g[0].eval(&t1) + g[1].eval(&t1) * t2 + g[2].eval(&t1) * t2 * t2
}

/// w2 making g vanish at (t1, t2) for the given w1 (larger root of the quadratic in w2).
fn plant_w2(w1: f64, t1: f64, t2: f64) -> Option<f64> {
    let a = t1 * t1 * (1.0 + t2 * t2);
    let b = t2 * t2 * (1.0 + t1 * t1);
    let c = t1 * t1 * t2 * t2 + t1 * t2;
    // b w2^2 + (b + 2 c w1) w2 + a w1 (w1 + 1) = 0
    let (qa, qb, qc) = (b, b + 2.0 * c * w1, a * w1 * (w1 + 1.0));
    let disc = qb * qb - 4.0 * qa * qc;
    (disc >= 0.0).then(|| (-qb + disc.sqrt()) / (2.0 * qa))
}

fn planted_pair(t1: f64, t2: f64, w1a: f64, w1b: f64) -> ([UniPoly<f64>; 3], [UniPoly<f64>; 3]) {
    // first w1 on a grid from the given start with a real w2 (deterministic)
    let pick = |w0: f64| {
        (0..200)
            .map(|k| w0 - 0.0373 * k as f64)
            .find_map(|w1| plant_w2(w1, t1, t2).map(|w2| (w1, w2)))
            .expect("a real w2 exists on the grid")
    };
    let (a1, a2) = pick(w1a);
    let (b1, b2) = pick(w1b);
    let g3 = g_curve(a1, a2);
    let g4 = g_curve(b1, b2);
    assert!(eval2(&g3, t1, t2).abs() < 1e-12 && eval2(&g4, t1, t2).abs() < 1e-12);
    (g3, g4)
}

#[test]
fn stage1_resultant_factors_as_t4_t2p1_t2mtau2() {
    for &(t1, t2, wa, wb) in &[
        (0.45, -0.3, -0.4, -2.9),
        (1.3, 0.8, 0.3, -3.1),
        (-0.2, 0.6, 0.3, -1.7),
    ] {
        let (g3, g4) = planted_pair(t1, t2, wa, wb);
        let b = cayley_bezout_matrix(&g3, &g4);
        assert_eq!(b.size(), 2);
        let r = b.det();
        assert_eq!(r.degree(), Some(8));
        let c = r.coeffs();
        let c8 = c[8];
        let tau2 = t1 * t1;
        // c t^4 (t^2 + 1)(t^2 - τ^2) = c (t^8 + (1 - τ^2) t^6 - τ^2 t^4)
        let want = [
            0.0,
            0.0,
            0.0,
            0.0,
            -tau2 * c8,
            0.0,
            (1.0 - tau2) * c8,
            0.0,
            c8,
        ];
        let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (k, (got, w)) in c.iter().zip(want).enumerate() {
            assert!(
                (got - w).abs() <= 1e-12 * scale,
                "coefficient {k}: {got} vs {w} ({c:?})"
            );
        }
        // and by roots: 0 (x4), ±i, ±τ
        let roots = univariate_roots(&r, &RootOptions::default()).unwrap();
        assert_eq!(roots.len(), 5, "{roots:?}");
        assert_eq!(roots.iter().map(|r| r.multiplicity).sum::<usize>(), 8);
        let zero = roots
            .iter()
            .find(|r| r.value.norm() < 1e-12)
            .expect("root 0");
        assert_eq!(zero.multiplicity, 4);
        for want in [
            Complex64::new(0.0, 1.0),
            Complex64::new(0.0, -1.0),
            Complex64::new(t1, 0.0),
            Complex64::new(-t1, 0.0),
        ] {
            let hit = roots
                .iter()
                .find(|r| (r.value - want).norm() < 1e-10 * want.norm())
                .unwrap_or_else(|| panic!("{want} in {roots:?}"));
            assert_eq!(hit.multiplicity, 1);
            assert_eq!(hit.is_real, want.im == 0.0);
        }
        // back-substitution: kernel of B(τ) gives t2
        let m = b.eval(&t1);
        let t2_rec = -m[0] / m[1];
        assert!((t2_rec - t2).abs() < 1e-10, "{t2_rec} vs {t2}");
    }
}

#[test]
fn stage1_imaginary_tau() {
    // Curves through (i s, t2) are not real; instead check the symmetric family: the
    // resultant of any two such curves is even and has the factor t^4 (t^2+1).
    let g3 = g_curve(0.9, 0.35);
    let g4 = g_curve(-0.6, 1.4);
    let r = cayley_bezout_matrix(&g3, &g4).det();
    let c = r.coeffs();
    assert_eq!(r.degree(), Some(8));
    let scale = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for k in [0, 1, 2, 3, 5, 7] {
        assert!(c[k].abs() <= 1e-13 * scale, "coefficient {k} = {}", c[k]);
    }
    // divide by t^4 (t^2+1): quotient t^2 - τ^2 times c8, remainder zero
    let (q, rem) = r
        .div_rem(&UniPoly::new(vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0]))
        .unwrap();
    assert!(rem.coeffs().iter().all(|x| x.abs() <= 1e-12 * scale));
    assert_eq!(q.degree(), Some(2));
    let tau2 = -q.coeff(0) / q.coeff(2);
    let roots = univariate_roots(&r, &RootOptions::default()).unwrap();
    assert_eq!(roots.iter().map(|r| r.multiplicity).sum::<usize>(), 8);
    let tau = Complex64::new(tau2, 0.0).sqrt();
    for z in [tau, -tau] {
        let hit = roots
            .iter()
            .find(|r| (r.value - z).norm() < 1e-9 * z.norm().max(1.0))
            .unwrap();
        assert_eq!(hit.is_real, tau2 > 0.0);
    }
}
