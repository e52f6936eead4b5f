//! Every assembly mode: planted poses on random platforms, the planar case, degenerate inputs.

mod common;

use forward_kinematics::{
    Assembly, FkError, Method, Route, SolveOptions, SolveTermination, StartSystem,
    generate_start_system, solve_all,
};
use nalgebra::{Matrix3, Unit, Vector3};
use platform_model::{Geometry, Pose, builtin, rodrigues, strategies::arb_geometry};
use proptest::prelude::*;

fn platform_size(g: &Geometry) -> f64 {
    g.platform().iter().map(|b| b.norm()).fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    /// Every solution found is a solution, the count with multiplicity is 40, and the planted
    /// pose is among the real ones.
    #[test]
    fn random_platform_planted_pose_is_found(
        g in arb_geometry(),
        (dx, dy, dz) in (-60.0..60.0f64, -60.0..60.0f64, -60.0..60.0f64),
        (ax, ay, az, deg) in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -25.0..25.0f64),
    ) {
        let axis = Unit::new_normalize(Vector3::new(ax, ay, az + 1e-3));
        let pose = g.home().rotated_about(&g.home().position, &axis, deg.to_radians());
        let pose = Pose::new(pose.rotation, pose.position + Vector3::new(dx, dy, dz));
        let lengths = g.leg_lengths(&pose);
        let all = solve_all(&g, &lengths, &SolveOptions::default()).unwrap();
        prop_assert_eq!(all.termination, SolveTermination::Complete);
        prop_assert_eq!(all.count_with_multiplicity(), 40);
        // a generic platform is solved by the elimination (3000 of 3000 in examples/stress.rs)
        prop_assert_eq!(all.route, Route::Elimination, "{:?}", all.elimination_note);
        let scale = lengths.iter().fold(0.0f64, |m, l| m.max(*l));
        for s in &all.solutions {
            // rounding level: the equations hold to 1e-13 of the size of their terms …
            prop_assert!(s.relative_residual <= 1e-13, "relative residual {:e} of {:?}", s.relative_residual, s);
            // … and a real mode's lengths to 1e-12 of the longest leg
            if s.real {
                prop_assert!(s.residual_mm <= 1e-12 * scale, "residual {} mm", s.residual_mm);
            }
        }
        let size = platform_size(&g);
        let nearest = all.real().map(|s| s.pose().unwrap().distance(&pose, size)).fold(f64::INFINITY, f64::min);
        prop_assert!(nearest < 1e-7 * scale, "planted pose missed by {nearest}");
        // simple roots are pairwise distinct
        for i in 0..all.solutions.len() {
            for j in 0..i {
                let (a, b) = (&all.solutions[i], &all.solutions[j]);
                let d: f64 = (0..3).flat_map(|r| (0..3).map(move |c| (r, c)))
                    .map(|(r, c)| (a.rotation[r][c] - b.rotation[r][c]).norm())
                    .fold(0.0, f64::max);
                let dp = (0..3).map(|k| (a.position[k] - b.position[k]).norm()).fold(0.0, f64::max);
                prop_assert!(d + dp / scale > 1e-6, "solutions {i} and {j} coincide");
            }
        }
    }
}

#[test]
fn dietmaier_by_homotopy_with_several_seeds_is_certified_every_time() {
    let (g, lengths) = common::dietmaier();
    for seed in [2, 3] {
        let all = solve_all(
            &g,
            &lengths,
            &SolveOptions {
                seed,
                method: Method::Homotopy,
                ..SolveOptions::default()
            },
        )
        .unwrap();
        assert_eq!(all.termination, SolveTermination::Complete);
        assert_eq!(all.route, Route::Homotopy);
        assert_eq!(all.real().count(), 40);
    }
}

/// Largest distance from a mode of `a` to the nearest mode of `b` (rotation entries and
/// position over `scale`, complex moduli).
fn farthest_unmatched(a: &Assembly, b: &Assembly, scale: f64) -> f64 {
    a.solutions
        .iter()
        .map(|s| {
            b.solutions
                .iter()
                .map(|t| {
                    let dr = (0..9)
                        .map(|k| (s.rotation[k / 3][k % 3] - t.rotation[k / 3][k % 3]).norm())
                        .fold(0.0, f64::max);
                    let dp = (0..3)
                        .map(|k| (s.position[k] - t.position[k]).norm())
                        .fold(0.0, f64::max);
                    dr + dp / scale
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

#[test]
fn elimination_and_homotopy_find_the_same_forty_modes() {
    let (dg, dl) = common::dietmaier();
    let random = {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (g, pose) = common::random_platform(&mut rng);
        let g = g.unwrap();
        let l = g.leg_lengths(&pose);
        (g, l)
    };
    for (g, l) in [(dg, dl), random] {
        let by = |method| {
            solve_all(
                &g,
                &l,
                &SolveOptions {
                    method,
                    ..SolveOptions::default()
                },
            )
            .unwrap()
        };
        let (e, h) = (by(Method::Elimination), by(Method::Homotopy));
        assert_eq!((e.route, h.route), (Route::Elimination, Route::Homotopy));
        assert_eq!(e.termination, SolveTermination::Complete);
        assert_eq!(h.termination, SolveTermination::Complete);
        assert_eq!(e.solutions.len(), 40);
        assert_eq!(e.real().count(), h.real().count());
        let scale = l.iter().fold(0.0f64, |m, x| m.max(*x));
        assert!(farthest_unmatched(&e, &h, scale) < 1e-9);
        assert!(farthest_unmatched(&h, &e, scale) < 1e-9);
    }
}

/// The nominal built-in robot with its joints moved within their planes (no symmetry left).
fn planar_unsymmetric() -> Geometry {
    let g0 = builtin("nategh-agheli-2009").unwrap();
    let base = std::array::from_fn(|i| {
        g0.base()[i]
            + Vector3::new(
                10.0 * (1.7 * i as f64).sin(),
                10.0 * (2.3 * i as f64).cos(),
                0.0,
            )
    });
    let platform = std::array::from_fn(|i| {
        g0.platform()[i]
            + Vector3::new(
                10.0 * (0.7 * i as f64).cos(),
                10.0 * (3.1 * i as f64).sin(),
                0.0,
            )
    });
    Geometry::new("planar", base, platform, *g0.home()).unwrap()
}

#[test]
fn planar_base_and_platform_modes_come_in_mirror_pairs() {
    let g = planar_unsymmetric();
    assert!(g.base().iter().chain(g.platform()).all(|p| p.z == 0.0));
    let axis = Unit::new_normalize(Vector3::new(0.3, -0.2, 1.0));
    let pose = g
        .home()
        .rotated_about(&Vector3::new(20.0, 0.0, 500.0), &axis, 0.15);
    let lengths = g.leg_lengths(&pose);
    let all = solve_all(&g, &lengths, &SolveOptions::default()).unwrap();
    assert_eq!(all.termination, SolveTermination::Complete);
    assert_eq!(all.count_with_multiplicity(), 40);
    // planar, but without symmetry: generic enough for the template (pre-rotated frames)
    assert_eq!(all.route, Route::Elimination, "{:?}", all.elimination_note);
    let m = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
    let real: Vec<Pose> = all.real().map(|s| s.pose().unwrap()).collect();
    assert!(
        !real.is_empty() && real.len() % 2 == 0,
        "{} real modes",
        real.len()
    );
    for p in &real {
        // the mirror through the base plane: (M R M, M p), a proper motion since the platform is planar
        let mirror = Pose::new(m * p.rotation * m, m * p.position);
        let d = real
            .iter()
            .map(|q| q.distance(&mirror, 100.0))
            .fold(f64::INFINITY, f64::min);
        // 1e-4 (mm + 100 mm × rad): some modes are ill-conditioned (a length error of 1e-13 mm
        // moves them by 1e-6), distinct modes are millimetres apart
        assert!(d < 1e-4, "mirror missing: {d}");
    }
}

#[test]
fn symmetric_planar_design_has_modes_at_infinity_and_says_so() {
    // the nominal design is planar and 3-fold symmetric: for these lengths 12 of the 40 paths
    // go to the spurious component q = 0 at infinity; the 28 finite modes are all listed
    let g = builtin("nategh-agheli-2009").unwrap();
    let axis = Unit::new_normalize(Vector3::new(0.3, -0.2, 1.0));
    let pose = g
        .home()
        .rotated_about(&Vector3::new(20.0, 0.0, 500.0), &axis, 0.15);
    let lengths = g.leg_lengths(&pose);
    let all = solve_all(&g, &lengths, &SolveOptions::default()).unwrap();
    // the elimination cannot certify fewer than 40 modes: the homotopy ran, and says why
    assert_eq!(all.route, Route::Homotopy);
    assert!(all.elimination_note.is_some());
    let only = SolveOptions {
        method: Method::Elimination,
        ..SolveOptions::default()
    };
    assert!(matches!(
        solve_all(&g, &lengths, &only),
        Err(FkError::EliminationUncertified { .. })
    ));
    match all.termination {
        SolveTermination::AtInfinity {
            finite,
            at_infinity,
        } => {
            assert_eq!(finite + at_infinity, 40);
            assert_eq!(finite, all.count_with_multiplicity());
            assert!(at_infinity > 0);
        }
        other => panic!("{other:?}"),
    }
    for s in &all.solutions {
        assert!(s.relative_residual < 1e-13, "{}", s.relative_residual);
    }
    let found = all.nearest_real(&pose, 100.0).unwrap();
    assert!(found.distance(&pose, 100.0) < 1e-7);
}

#[test]
fn collinear_platform_is_refused() {
    let base = std::array::from_fn(|i| {
        let a = (60.0 * i as f64).to_radians();
        Vector3::new(300.0 * a.cos(), 300.0 * a.sin(), 0.0)
    });
    let platform = std::array::from_fn(|i| Vector3::new(-100.0 + 40.0 * i as f64, 0.0, 0.0));
    let g = Geometry::new(
        "line",
        base,
        platform,
        Pose::new(Matrix3::identity(), Vector3::new(0.0, 0.0, 400.0)),
    )
    .unwrap();
    let err = solve_all(&g, &g.home_lengths(), &SolveOptions::default()).unwrap_err();
    assert!(matches!(err, FkError::DegeneratePlatform { .. }), "{err}");
}

#[test]
fn invalid_lengths_are_refused() {
    let g = builtin("nategh-agheli-2009").unwrap();
    let mut l = g.home_lengths();
    l[3] = -1.0;
    assert_eq!(
        solve_all(&g, &l, &SolveOptions::default()).unwrap_err(),
        FkError::InvalidLength {
            leg: 4,
            value: -1.0
        }
    );
    l[3] = f64::NAN;
    assert!(matches!(
        solve_all(&g, &l, &SolveOptions::default()),
        Err(FkError::InvalidLength { leg: 4, .. })
    ));
}

#[test]
fn unreachable_lengths_have_only_complex_modes() {
    // legs far too short to reach any pose of this platform: all 40 modes complex
    let g = builtin("nategh-agheli-2009-measured").unwrap();
    let all = solve_all(
        &g,
        &[10.0, 10.0, 10.0, 10.0, 10.0, 10.0],
        &SolveOptions::default(),
    )
    .unwrap();
    assert_eq!(all.termination, SolveTermination::Complete);
    assert_eq!(all.route, Route::Elimination);
    assert_eq!(all.real().count(), 0);
    assert_eq!(all.count_with_multiplicity(), 40);
    for s in &all.solutions {
        assert!(s.relative_residual < 1e-13, "{}", s.relative_residual);
    }
}

#[test]
fn stored_start_system_is_forty_simple_distinct_roots() {
    let s = StartSystem::stored();
    assert_eq!(s.len(), 40);
    assert!(s.max_residual() < 1e-12, "{}", s.max_residual());
    assert!(s.min_separation() > 1e-3, "{}", s.min_separation());
    assert!(s.all_simple());
}

#[test]
fn monodromy_finds_forty_roots_from_one() {
    let (s, report) = generate_start_system(7, 60);
    assert_eq!(report.roots, 40, "{report:?}");
    assert!(s.max_residual() < 1e-12);
    assert!(s.min_separation() > 1e-6);
}

#[test]
fn tilted_rotation_checks_use_proper_rotations() {
    // small-angle case: a planted pose 1e-6 rad from home is found to the same precision
    let g = builtin("nategh-agheli-2009-measured").unwrap();
    let pose = g
        .home()
        .rotated_about(&g.home().position, &Vector3::x_axis(), 1e-6);
    let all = solve_all(&g, &g.leg_lengths(&pose), &SolveOptions::default()).unwrap();
    let found = all.nearest_real(&pose, 100.0).unwrap();
    assert!((found.rotation - pose.rotation).norm() < 1e-10);
    let r = rodrigues(&Vector3::x_axis(), 1e-6);
    assert!((found.rotation - r * g.home().rotation).norm() < 1e-10);
}

#[test]
fn lengths_at_a_singularity_give_a_double_mode() {
    // the planar platform lowered into the base plane: every leg lies in that plane, so the
    // vertical translation and both tilts are invisible to first order (a 3-dimensional kernel
    // of the leg Jacobian): a root of multiplicity 2³ = 8 of the FK
    let g = planar_unsymmetric();
    let pose = Pose::new(
        rodrigues(&Vector3::z_axis(), 0.3),
        Vector3::new(15.0, -10.0, 0.0),
    );
    let all = solve_all(&g, &g.leg_lengths(&pose), &SolveOptions::default()).unwrap();
    let double = all
        .solutions
        .iter()
        .find(|s| s.real && s.pose().unwrap().distance(&pose, 100.0) < 1e-2)
        .unwrap_or_else(|| {
            let near: Vec<_> = all
                .solutions
                .iter()
                .map(|s| {
                    (
                        s.real,
                        s.singular,
                        s.multiplicity,
                        s.real_part().distance(&pose, 100.0),
                        s.imaginary_size(),
                    )
                })
                .filter(|x| x.3 < 1.0)
                .collect();
            panic!("not found: {near:?} {:?}", all.termination)
        });
    assert!(double.singular);
    assert_eq!(double.multiplicity, 8, "{double:?}");
    // a root of multiplicity 8 is only determined to ~ε^(1/8) in the pose, but its lengths fit
    assert!(double.residual_mm < 1e-6, "{}", double.residual_mm);
    assert_eq!(all.count_with_multiplicity(), 40, "{:?}", all.termination);
}

#[test]
fn a_platform_with_a_continuum_of_poses_is_refused() {
    // planar base and platform related by an affine map: architecturally singular, the lengths
    // of a pose do not determine finitely many poses
    let base: [Vector3<f64>; 6] = std::array::from_fn(|i| {
        let a = (60.0 * i as f64 + 7.0 * (i as f64 * 1.3).sin()).to_radians();
        Vector3::new(300.0 * a.cos(), 280.0 * a.sin(), 0.0)
    });
    let m = Matrix3::new(0.4, 0.1, 0.0, -0.05, 0.3, 0.0, 0.0, 0.0, 0.0);
    let platform = std::array::from_fn(|i| m * base[i]);
    let home = Pose::new(Matrix3::identity(), Vector3::new(5.0, 3.0, 500.0));
    let g = Geometry::new("affine", base, platform, home).unwrap();
    let err = solve_all(&g, &g.home_lengths(), &SolveOptions::default()).unwrap_err();
    assert!(
        matches!(err, FkError::NotIsolated { lone_singular } if lone_singular > 0),
        "{err}"
    );
}

/// Platform 382 of the stress example (seed 1): one of its complex modes has Study coordinates
/// of about 170, where the equations' rounding level is ~1e-11, not 1e-13; its path used to end
/// "singular" and alone, and the solve was refused as `NotIsolated`. Every mode is simple.
#[test]
fn a_mode_with_large_coordinates_is_certified_simple() {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for _ in 0..382 {
        let _ = common::random_platform(&mut rng);
    }
    let (g, pose) = common::random_platform(&mut rng);
    let g = g.unwrap();
    // the homotopy (where the bug was) and the elimination
    for method in [Method::Homotopy, Method::Elimination] {
        let opts = SolveOptions {
            method,
            ..SolveOptions::default()
        };
        let all = solve_all(&g, &g.leg_lengths(&pose), &opts).unwrap();
        assert_eq!(all.termination, SolveTermination::Complete);
        assert_eq!(all.count_with_multiplicity(), 40);
        assert!(
            all.solutions
                .iter()
                .all(|s| !s.singular && s.multiplicity == 1)
        );
        assert!(all.nearest_real(&pose, 150.0).is_some());
    }
}
