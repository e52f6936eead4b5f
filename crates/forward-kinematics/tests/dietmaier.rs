//! Dietmaier's platform: 40 real assembly modes.

mod common;

use forward_kinematics::{Method, Route, SolveOptions, SolveTermination, solve_all};

#[test]
fn dietmaier_has_forty_real_distinct_modes() {
    let (g, lengths) = common::dietmaier();
    // the elimination alone: no fall-back to the homotopy
    let opts = SolveOptions {
        method: Method::Elimination,
        ..SolveOptions::default()
    };
    let all = solve_all(&g, &lengths, &opts).unwrap();
    assert_eq!(all.route, Route::Elimination);
    assert_eq!(all.termination, SolveTermination::Complete);
    assert_eq!(all.solutions.len(), 40);
    assert_eq!(all.count_with_multiplicity(), 40);
    let real: Vec<_> = all.real().collect();
    assert_eq!(real.len(), 40, "real modes: {}", real.len());
    for s in &real {
        assert!(s.residual_mm <= 1e-9, "residual {}", s.residual_mm);
        assert!(!s.singular);
        let p = s.pose().unwrap();
        // a proper rotation
        assert!(
            (p.rotation.transpose() * p.rotation - nalgebra::Matrix3::identity()).norm() < 1e-12
        );
        assert!((p.rotation.determinant() - 1.0).abs() < 1e-12);
        // the lengths are the given ones
        for (l, t) in g.leg_lengths(&p).iter().zip(&lengths) {
            assert!((l - t).abs() <= 1e-9);
        }
    }
    // pairwise distinct: the closest two modes are far apart compared with the residuals
    let mut closest = f64::INFINITY;
    for i in 0..real.len() {
        for j in 0..i {
            let d = real[i]
                .pose()
                .unwrap()
                .distance(&real[j].pose().unwrap(), 1.0);
            closest = closest.min(d);
        }
    }
    assert!(closest > 1e-4, "closest pair {closest}");
}
