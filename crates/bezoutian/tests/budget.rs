//! Systems outside the method fail fast with a typed error: the stage-1 system with
//! unknown offsets (shared/design/offsets.md §3) written as four 4x4 determinants in the
//! half-angle tangents, which has positive-dimensional spurious components.

use bezoutian::{BezoutianError, MultiPoly, SolveOptions, WorkBudget, solve_system};

mod support;

use support::{offsets_system, rnd};

#[test]
fn offsets_determinants_have_the_planted_root_and_a_spurious_plane() {
    let (p, t) = offsets_system(11);
    for f in &p {
        assert_eq!(f.total_degree(), Some(7));
        for v in 0..4 {
            assert_eq!(f.degree_in(v), Some(2));
        }
        let scale = f.max_coeff();
        assert!(f.eval(&t).unwrap().abs() <= 1e-12 * scale);
        // t_1 = t_2 = i, t_3, t_4 arbitrary
        use num_complex::Complex64 as C;
        let z = [
            C::new(0.0, 1.0),
            C::new(0.0, 1.0),
            C::new(0.3, -0.7),
            C::new(-1.1, 0.2),
        ];
        assert!(f.eval_c64(&z).unwrap().norm() <= 1e-12 * scale);
    }
}

#[test]
fn offsets_determinants_fail_fast_with_a_typed_error() {
    let (p, _) = offsets_system(11);
    match solve_system(&p, &SolveOptions::default()) {
        Err(BezoutianError::WorkBudgetExceeded { needed, budget, .. }) => {
            assert!(needed > budget, "{needed} {budget}");
        }
        other => panic!("expected a work-budget error, got {other:?}"),
    }
}

#[test]
fn a_product_budget_stops_the_determinant_expansion() {
    // 3 dense cubics: within the size budget, but not within 1000 products
    let mut s = 5u64;
    let n = 3;
    let mut polys = Vec::new();
    for _ in 0..n {
        let mut terms = Vec::new();
        for a in 0..=3u32 {
            for b in 0..=3 - a {
                for c in 0..=3 - a - b {
                    terms.push((vec![a, b, c], rnd(&mut s)));
                }
            }
        }
        polys.push(MultiPoly::from_terms(n, terms).unwrap());
    }
    let opts = SolveOptions::default().with_budget(WorkBudget::default().with_max_products(1000));
    let e = solve_system(&polys, &opts).unwrap_err();
    assert!(
        matches!(e, BezoutianError::WorkBudgetExceeded { budget: 1000, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("determinant"), "{e}");
}
