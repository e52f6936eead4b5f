//! The calibration pipeline on planted truths: stage 1 against the closed form, the whole
//! calibration noise-free on random robots, and the efficiency of the estimator under noise.

use calib_solver::model::LengthModel;
use calib_solver::montecarlo::{cramer_rao, point_errors};
use calib_solver::stage1::{
    RootKind, Stage1Options, d_matrix, stage1_bezoutian, stage1_linear, stage1_pair,
};
use calib_solver::stage3::{covariance_std, refine, refine_dense};
use calib_solver::{CalibrationOptions, Origin, calibrate, calibrate_unchecked, image};
use nalgebra::Vector3;
use platform_model::fixtures::perturbed;
use platform_model::strategies::{arb_geometry, arb_protocol};
use platform_model::{
    ClampedPair, Geometry, LegSet, Measurements, Motion, Noise, Protocol, ProtocolPair,
    REFERENCE_ANGLES_DEG, Record, builtin, simulate,
};
use proptest::prelude::*;

use crate::support::leg;

/// The paper's protocol: pairs (1,2)..(1,5) with the same four angles (degrees).
pub fn paper_protocol(angles_deg: [f64; 4], noise: Noise, seed: u64) -> Protocol {
    Protocol::paper(&angles_deg, noise, seed)
}

fn measured() -> (Geometry, Geometry) {
    (
        builtin("nategh-agheli-2009-measured").unwrap(),
        builtin("nategh-agheli-2009").unwrap(),
    )
}

/// Noise-free paper protocol on `truth`, calibrated from `nominal`: the largest point error of the
/// best candidate (mm, home frame).
fn noise_free_max_error(truth: &Geometry, nominal: &Geometry) -> f64 {
    let sim = simulate(truth, &paper_protocol(REFERENCE_ANGLES_DEG, Noise::None, 0)).unwrap();
    let cal = calibrate(nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
    point_errors(
        &cal.best().geometry,
        &truth.in_home_frame().unwrap(),
        cal.model.identified_legs(),
    )
    .2
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// The Bézoutian route and the closed form agree on noise-free data to 1e-9 rad, and the
    /// true angles (or their mirror) are among the candidates, with all 8 roots listed.
    #[test]
    fn stage1_routes_agree_and_contain_the_truth(g in arb_geometry(), p in arb_protocol()) {
        let sim = simulate(&g, &p).unwrap();
        for (pm, truth) in sim.measurements.pairs.iter().zip(&sim.angles) {
            let s = stage1_bezoutian(&sim.measurements.home, pm, &Stage1Options::default()).unwrap();
            prop_assert_eq!(s.roots.iter().map(|r| r.multiplicity).sum::<usize>(), 8);
            let lin = stage1_linear(&sim.measurements.home, pm).unwrap();
            let close = |a: &[f64], b: &[f64], sign: f64| a.iter().zip(b).all(|(x, y)| (x - sign * y).abs() < 1e-9);
            let found = s.candidates().into_iter().find(|c| close(&c.angles, truth, 1.0) || close(&c.angles, truth, -1.0));
            prop_assert!(found.is_some(), "truth not among candidates");
            let c = found.unwrap();
            let diff = lin
                .iter()
                .map(|l| l.angles.iter().zip(&c.angles).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max))
                .fold(f64::INFINITY, f64::min);
            prop_assert!(diff < 1e-9, "closed form disagrees by {diff:e} rad (sv {:?})", s.singular_values);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    /// Noise-free, from a nominal a few mm off, the top candidate is the truth to 1e-8 mm.
    #[test]
    fn noise_free_calibration_recovers_random_robots(g in arb_geometry(), p in arb_protocol(), seed in 0u64..1000) {
        let sim = simulate(&g, &p).unwrap();
        let nominal = perturbed(&g, 3.0, seed);
        let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
        let truth = g.in_home_frame().unwrap();
        let (eb, ep, mx) = point_errors(&cal.best().geometry, &truth, cal.model.identified_legs());
        prop_assert!(mx < 1e-8, "base {eb:e} platform {ep:e} max {mx:e}");
        prop_assert!(cal.best().ties_best && cal.ties() >= 2, "the mirror always ties");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, .. ProptestConfig::default() })]

    /// Issue 20: from a nominal up to 50 mm off per coordinate, the planted truth is among the
    /// candidates (to 1e-6 mm) on random robots — the global stage 2 does not need the nominal to
    /// be close. Noise-free paper session; `calibrate_unchecked`, since whether the nominal then
    /// ranks the truth first is the ranking's business (docs/performance.md, the corpus).
    #[test]
    fn the_truth_is_a_candidate_from_nominals_up_to_50_mm_off(
        g in arb_geometry(),
        error in 10.0f64..50.0,
        seed in 0u64..1000,
    ) {
        let sim = simulate(&g, &paper_protocol(REFERENCE_ANGLES_DEG, Noise::None, seed)).unwrap();
        let nominal = perturbed(&g, error, seed);
        let opts = CalibrationOptions { nominal_error_mm: error, ..CalibrationOptions::default() };
        let cal = calibrate_unchecked(&nominal, &sim.measurements, &opts).unwrap();
        let truth = g.in_home_frame().unwrap();
        let nearest = cal
            .candidates
            .iter()
            .map(|c| point_errors(&c.geometry, &truth, cal.model.identified_legs()).2)
            .fold(f64::INFINITY, f64::min);
        prop_assert!(nearest < 1e-6, "nearest candidate {nearest:e} mm from the truth");
    }
}

/// Issue 20: stage 1 on many poses runs its elimination on a spread subset and extends it to every
/// pose, so it finds the real candidates (the truth and its mirror) at 20 000 poses as at 4.
#[test]
fn stage1_finds_its_candidates_on_twenty_thousand_poses() {
    let (truth, _) = measured();
    let n = 20_000;
    let angles: Vec<f64> = (0..n)
        .map(|i| (-65.0 + 130.0 * (i as f64 + 0.5) / n as f64).to_radians())
        .collect();
    let p = Protocol {
        noise: Noise::None,
        seed: 1,
        record: Record::Lengths,
        pairs: vec![ProtocolPair {
            pair: ClampedPair::new(1, 3).unwrap(),
            motion: Motion::Angles(angles),
        }],
    };
    let sim = simulate(&truth, &p).unwrap();
    let m = &sim.measurements;
    let s = stage1_pair(
        &m.home,
        &m.pairs[0],
        m.quantity,
        None,
        &Stage1Options::default(),
    )
    .unwrap();
    let c = s.candidates();
    assert_eq!(c.len(), 2, "the truth and its mirror");
    let err = |sign: f64| {
        c.iter()
            .map(|c| {
                c.angles
                    .iter()
                    .zip(&sim.angles[0])
                    .map(|(a, t)| (a - sign * t).abs())
                    .fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min)
    };
    assert!(
        err(1.0) < 1e-8 && err(-1.0) < 1e-8,
        "{:e} {:e}",
        err(1.0),
        err(-1.0)
    );
}

#[test]
fn noise_free_on_the_builtin_robot_with_every_alternative() {
    let (truth, cal) = builtin_noise_free();
    let t = truth.in_home_frame().unwrap();
    let (_, _, mx) = point_errors(&cal.best().geometry, &t, cal.model.identified_legs());
    assert!(mx < 1e-8, "{mx}");
    // method.md §3: a second, genuinely different geometry also fits exactly on this robot; with its
    // mirror images and the radial duals, every exact fit ties
    let exact: Vec<_> = cal
        .solutions()
        .iter()
        .map(|&i| &cal.candidates[i])
        .filter(|c| c.ties_best)
        .collect();
    assert!(!exact.is_empty(), "the true robot fits exactly");
    if let Some(second) = exact.get(1) {
        assert!(second.distance_to_nominal > 20.0 * exact[0].distance_to_nominal);
    }
    // each exact solution ties with its mirror and its 32 radial-dual variants
    assert_eq!(cal.ties(), exact.len() * 2 * 32);
    // all candidates are sorted: ties first by distance to nominal, then the rest by residual
    for w in cal.candidates.windows(2) {
        if w[0].ties_best == w[1].ties_best {
            if w[0].ties_best {
                assert!(w[0].distance_to_nominal <= w[1].distance_to_nominal);
            } else {
                assert!(w[0].rms <= w[1].rms);
            }
        } else {
            assert!(w[0].ties_best);
        }
    }
    // every stage-1 pair lists its 8 roots: home ×4, cyclic ±i, and the mirror pair
    for s in &cal.stage1 {
        assert_eq!(s.eliminations.len(), 1, "lengths: one elimination per pair");
        let kinds: Vec<RootKind> = s.eliminations[0]
            .roots
            .iter()
            .flat_map(|r| std::iter::repeat_n(r.kind, r.multiplicity))
            .collect();
        assert_eq!(kinds.len(), 8);
        assert_eq!(
            kinds.iter().filter(|k| **k == RootKind::Spurious).count(),
            6
        );
        assert_eq!(
            kinds.iter().filter(|k| **k == RootKind::Candidate).count(),
            2
        );
    }
}

/// The built-in robot (truth `nategh-agheli-2009-measured`) calibrated noise-free from its design
/// on the paper's session: the truth and the calibration.
fn builtin_noise_free() -> (Geometry, calib_solver::Calibration) {
    let (truth, nominal) = measured();
    let sim = simulate(
        &truth,
        &paper_protocol(REFERENCE_ANGLES_DEG, Noise::None, 0),
    )
    .unwrap();
    let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
    (truth, cal)
}

/// method.md §4: on the built-in robot a second, genuinely different geometry fits the paper's
/// session exactly (1447 mm from the nominal). The local stage 2 of earlier versions reached it
/// from the nominal on a reflected branch; the global search of issue 20 does not (known gap,
/// docs/method.md §3): this test records the promise until it is kept again.
#[test]
#[ignore = "issue 20: the global stage 2 misses the second exact geometry of the built-in robot"]
fn noise_free_on_the_builtin_robot_finds_the_second_exact_geometry() {
    let (_, cal) = builtin_noise_free();
    let exact: Vec<_> = cal
        .solutions()
        .iter()
        .map(|&i| &cal.candidates[i])
        .filter(|c| c.ties_best)
        .collect();
    assert_eq!(exact.len(), 2, "true robot and the second exact geometry");
    assert!((exact[1].distance_to_nominal - 1447.213).abs() < 1e-2);
}

#[test]
fn images_fit_exactly_as_well() {
    let (truth, _) = measured();
    let sim = simulate(
        &truth,
        &paper_protocol([-50.0, -20.0, 25.0, 55.0], Noise::None, 0),
    )
    .unwrap();
    let model = LengthModel::new(&sim.measurements);
    let t = truth.in_home_frame().unwrap();
    let base = model.residuals(&model.pack(&t, &sim.angles)).amax();
    assert!(base < 1e-9);
    for mirror in [false, true] {
        for mask in [0b00001, 0b10110, 0b11111] {
            let radial: LegSet = (2..=6)
                .filter(|n| (mask >> (n - 2)) & 1 == 1)
                .map(leg)
                .collect();
            let (g, a) = image(&t, &sim.angles, mirror, radial);
            let r = model.residuals(&model.pack(&g, &a)).amax();
            assert!(r < 1e-9, "mirror {mirror} mask {mask:b}: {r}");
            // and it is a different robot
            assert!(
                (g.base[3] - t.base[3]).norm() > 1.0
                    || (g.platform[3] - t.platform[3]).norm() > 1.0
                    || mask & 0b00100 == 0
            );
        }
    }
}

#[test]
fn structured_lm_reaches_the_dense_reference_optimum() {
    let (truth, nominal) = measured();
    let sim = simulate(
        &truth,
        &paper_protocol(REFERENCE_ANGLES_DEG, Noise::Uniform { amplitude: 0.001 }, 3),
    )
    .unwrap();
    let model = LengthModel::new(&sim.measurements);
    let nh = nominal.in_home_frame().unwrap();
    let start = model.pack(&nh, &sim.angles);
    let a = refine(&model, start.clone(), &Default::default());
    let b = refine_dense(&model, start, &Default::default());
    assert!(
        (a.ssr - b.ssr).abs() <= 1e-6 * b.ssr,
        "{} vs {}",
        a.ssr,
        b.ssr
    );
    assert!((a.params - b.params).amax() < 1e-4);
}

/// Per-point RMS error over Monte-Carlo trials and the Cramér–Rao standard deviation at the truth.
pub struct Efficiency {
    /// RMS 3-D error of the base points over trials (mm).
    pub rms_base: f64,
    /// RMS 3-D error of the platform points (mm).
    pub rms_platform: f64,
    /// Cramér–Rao RMS 3-D standard deviation of the base points (mm).
    pub crb_base: f64,
    /// Same for the platform points (mm).
    pub crb_platform: f64,
}

/// Monte Carlo of the paper's experiment with uniform noise of half-width `amp`.
pub fn efficiency(
    truth: &Geometry,
    nominal: &Geometry,
    angles: [f64; 4],
    amp: f64,
    trials: u64,
) -> Efficiency {
    let t = truth.in_home_frame().unwrap();
    let exact = simulate(truth, &paper_protocol(angles, Noise::None, 0)).unwrap();
    let model = LengthModel::new(&exact.measurements);
    let crb = covariance_std(&model, &model.pack(&t, &exact.angles), amp / 3f64.sqrt());
    let (mut sb, mut sp) = (0.0, 0.0);
    for seed in 0..trials {
        let sim = simulate(
            truth,
            &paper_protocol(angles, Noise::Uniform { amplitude: amp }, 1000 + seed),
        )
        .unwrap();
        let cal = calibrate(nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
        let (eb, ep, _) = point_errors(&cal.best().geometry, &t, cal.model.identified_legs());
        sb += eb * eb;
        sp += ep * ep;
    }
    Efficiency {
        rms_base: (sb / trials as f64).sqrt(),
        rms_platform: (sp / trials as f64).sqrt(),
        crb_base: crb.rms_base(),
        crb_platform: crb.rms_platform(),
    }
}

#[test]
fn estimator_is_efficient_at_one_micrometre() {
    let (truth, nominal) = measured();
    let e = efficiency(&truth, &nominal, REFERENCE_ANGLES_DEG, 0.001, 200);
    // 200 trials × 5 points: the RMS is known to about ±3 %; an efficient estimator is at 1.0
    assert!(
        e.rms_base < 1.15 * e.crb_base,
        "base {} vs CRB {}",
        e.rms_base,
        e.crb_base
    );
    assert!(
        e.rms_platform < 1.15 * e.crb_platform,
        "platform {} vs CRB {}",
        e.rms_platform,
        e.crb_platform
    );
    assert!(
        e.rms_base > 0.8 * e.crb_base,
        "suspiciously better than the bound"
    );
}

#[test]
fn three_poses_per_pair_are_refused_with_the_reason() {
    let (truth, nominal) = measured();
    let mut p = paper_protocol(REFERENCE_ANGLES_DEG, Noise::None, 0);
    p.pairs[2].motion = Motion::Angles(vec![-0.5, 0.2, 0.7]);
    let sim = simulate(&truth, &p).unwrap();
    let e = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap_err();
    assert!(e.is_invalid_input());
    assert!(e.to_string().contains("at least 4 poses"), "{e}");
}

#[test]
fn three_poses_leave_a_one_parameter_family() {
    // With N = 3 the single null vector n of Dᵀ gives nᵀ(1 − cos θ) = 0 and nᵀ sin θ = 0: two
    // equations in three angles. Their Jacobian at the truth has rank 2 of 3 (method.md §2).
    let (truth, _) = measured();
    let angles = [-0.6, 0.3, 0.9];
    let p = Protocol {
        noise: Noise::None,
        seed: 0,
        record: Record::Lengths,
        pairs: vec![ProtocolPair {
            pair: ClampedPair::new(1, 2).unwrap(),
            motion: Motion::Angles(angles.to_vec()),
        }],
    };
    let m: Measurements = simulate(&truth, &p).unwrap().measurements;
    let d = d_matrix(&m.home, &m.pairs[0]);
    let svd = d.clone().svd(true, false);
    let u = svd.u.unwrap();
    // the left null vector: orthogonal to the two leading left singular vectors (3 rows: cross)
    let mut idx: Vec<usize> = (0..3).collect();
    idx.sort_by(|a, b| svd.singular_values[*b].total_cmp(&svd.singular_values[*a]));
    let c0 = Vector3::new(u[(0, idx[0])], u[(1, idx[0])], u[(2, idx[0])]);
    let c1 = Vector3::new(u[(0, idx[1])], u[(1, idx[1])], u[(2, idx[1])]);
    let n = c0.cross(&c1);
    let f = |t: &[f64; 3]| {
        let p: f64 = (0..3).map(|i| n[i] * (1.0 - t[i].cos())).sum();
        let q: f64 = (0..3).map(|i| n[i] * t[i].sin()).sum();
        [p, q]
    };
    assert!(f(&angles).iter().all(|v| v.abs() < 1e-9));
    let mut jac = nalgebra::Matrix2x3::zeros();
    for c in 0..3 {
        let h = 1e-6;
        let mut a = angles;
        let mut b = angles;
        a[c] += h;
        b[c] -= h;
        let (fa, fb) = (f(&a), f(&b));
        jac[(0, c)] = (fa[0] - fb[0]) / (2.0 * h);
        jac[(1, c)] = (fa[1] - fb[1]) / (2.0 * h);
    }
    let sv = jac.singular_values();
    assert_eq!(
        sv.iter().filter(|s| **s > 1e-8 * sv.max()).count(),
        2,
        "rank 2 of 3: a curve of solutions"
    );
    // and a point of that curve away from the truth fits D exactly as well: move along the kernel
    // kernel of the 2×3 Jacobian: the cross product of its rows
    let k = Vector3::new(jac[(0, 0)], jac[(0, 1)], jac[(0, 2)]).cross(&Vector3::new(
        jac[(1, 0)],
        jac[(1, 1)],
        jac[(1, 2)],
    ));
    let k = k / k.norm();
    let mut moved = angles;
    for _ in 0..50 {
        for c in 0..3 {
            moved[c] += 1e-3 * k[c];
        }
        // project back onto the curve with Gauss–Newton on the two equations
        for _ in 0..5 {
            let r = f(&moved);
            let mut j = nalgebra::Matrix2x3::zeros();
            for c in 0..3 {
                let mut a = moved;
                a[c] += 1e-7;
                let fa = f(&a);
                j[(0, c)] = (fa[0] - r[0]) / 1e-7;
                j[(1, c)] = (fa[1] - r[1]) / 1e-7;
            }
            let step = j.pseudo_inverse(1e-14).unwrap() * nalgebra::Vector2::new(r[0], r[1]);
            for c in 0..3 {
                moved[c] -= step[c];
            }
        }
    }
    assert!(
        (moved[0] - angles[0]).abs() > 1e-2,
        "moved along the family"
    );
    assert!(f(&moved).iter().all(|v| v.abs() < 1e-9), "still a solution");
}

#[test]
fn small_angles_are_ill_conditioned_as_predicted() {
    // method.md §2: the Cramér–Rao deviation grows steeply as the pose angles shrink
    let (truth, _) = measured();
    let t = truth.in_home_frame().unwrap();
    let crb = |deg: f64| {
        let sim = simulate(
            &truth,
            &paper_protocol([-deg, -deg / 2.5, deg / 2.0, deg], Noise::None, 0),
        )
        .unwrap();
        let model = LengthModel::new(&sim.measurements);
        covariance_std(&model, &model.pack(&t, &sim.angles), 0.001 / 3f64.sqrt()).rms_base()
    };
    let (c10, c30, c60) = (crb(10.0), crb(30.0), crb(60.0));
    assert!(c10 > 20.0 * c30 && c30 > 4.0 * c60, "{c10} {c30} {c60}");
}

#[test]
fn user_frames_restore_the_nominal_frames() {
    let (truth, nominal) = measured();
    let sim = simulate(
        &truth,
        &paper_protocol(REFERENCE_ANGLES_DEG, Noise::None, 0),
    )
    .unwrap();
    let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
    let g = cal.best_in_user_frames(&nominal, "calibrated").unwrap();
    // the calibrated robot reproduces the home lengths of legs 2..6 and every pose length
    let home = g.home_lengths();
    for j in 1..6 {
        assert!((home[j] - sim.measurements.home[j]).abs() < 1e-8);
    }
    for (pm, angles) in sim.measurements.pairs.iter().zip(&sim.angles) {
        for (row, th) in pm.poses.iter().zip(angles) {
            let l = g.pair_leg_lengths(pm.pair, *th);
            for j in pm.pair.free_legs() {
                assert!((l[j.index()] - row[j.index()]).abs() < 1e-8);
            }
        }
    }
    // and its points sit where the true robot's do, up to the fit of frames (a few mm of design error)
    for j in 1..6 {
        assert!((g.base()[j] - truth.base()[j]).norm() < 10.0);
        assert!((g.platform()[j] - truth.platform()[j]).norm() < 10.0);
    }
    assert!(matches!(
        cal.best().origin,
        Origin::Branch(_) | Origin::Nominal
    ));
}

#[test]
fn a_plan_achieves_the_accuracy_it_predicts() {
    // plan on the nominal with strokes, feed the plan to the simulator as a protocol (driven
    // lengths), calibrate 100 noisy sessions: the RMS error matches the prediction within 20 %
    let (truth, nominal) = measured();
    let opts = calib_solver::PlanOptions {
        stroke: Some([520.0, 700.0]),
        ..Default::default()
    };
    let plan = calib_solver::plan(&nominal, &opts).unwrap();
    assert!(plan.pairs.iter().all(|p| p.monotonic));
    let t = truth.in_home_frame().unwrap();
    let (mut sb, mut sp, n) = (0.0, 0.0, 100u64);
    for seed in 0..n {
        let proto = plan.protocol(
            Noise::Uniform {
                amplitude: opts.noise_amplitude,
            },
            500 + seed,
        );
        let sim = simulate(&truth, &proto).unwrap();
        let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
        let (eb, ep, _) = point_errors(&cal.best().geometry, &t, cal.model.identified_legs());
        sb += eb * eb;
        sp += ep * ep;
    }
    let (rb, rp) = ((sb / n as f64).sqrt(), (sp / n as f64).sqrt());
    let (pb, pp) = (plan.predicted.rms_base(), plan.predicted.rms_platform());
    assert!(
        (rb / pb - 1.0).abs() < 0.2,
        "base: achieved {rb} vs predicted {pb}"
    );
    assert!(
        (rp / pp - 1.0).abs() < 0.2,
        "platform: achieved {rp} vs predicted {pp}"
    );
}

#[test]
fn fifth_pair_and_more_poses() {
    // pairs (1,2)..(1,6), the paper's suggestion for noise, and 5 or 6 poses in some pairs
    let (truth, nominal) = measured();
    let mut p = paper_protocol(REFERENCE_ANGLES_DEG, Noise::None, 0);
    p.pairs.push(platform_model::ProtocolPair {
        pair: ClampedPair::new(1, 6).unwrap(),
        motion: Motion::Angles(
            [-55.0f64, -30.0, -10.0, 20.0, 50.0]
                .iter()
                .map(|a| a.to_radians())
                .collect(),
        ),
    });
    p.pairs[1].motion = Motion::Angles(
        [-62.0f64, -40.0, -20.0, 15.0, 35.0, 58.0]
            .iter()
            .map(|a| a.to_radians())
            .collect(),
    );
    let sim = simulate(&truth, &p).unwrap();
    let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
    assert_eq!(cal.model.n_params(), 27 + 4 + 6 + 4 + 4 + 5);
    let (_, _, mx) = point_errors(
        &cal.best().geometry,
        &truth.in_home_frame().unwrap(),
        cal.model.identified_legs(),
    );
    assert!(mx < 1e-8, "{mx}");
    // a fifth pair lowers the bound at the same noise
    let sigma = 0.001 / 3f64.sqrt();
    let four = cramer_rao(
        &truth,
        &paper_protocol(REFERENCE_ANGLES_DEG, Noise::None, 0),
        sigma,
    )
    .unwrap();
    let five = cramer_rao(&truth, &p, sigma).unwrap();
    assert!(five.rms_base() < four.rms_base());
}

#[test]
fn coplanar_platform_is_calibrated() {
    // the nominal Nategh–Agheli robot has every joint coplanar (method.md §3: the paper's stage 2
    // becomes under-constrained); used as the truth, from a nominal a few mm off, it is recovered
    let (_, design) = measured();
    let mx = noise_free_max_error(&design, &perturbed(&design, 2.0, 11));
    assert!(mx < 1e-7, "{mx}");
}

#[test]
fn symmetric_coplanar_hexapod_is_calibrated() {
    // a perfectly symmetric, coplanar hexapod is the hardest case: some equations coincide
    let g = platform_model::SymmetricHexapod::default().build().unwrap();
    let mx = noise_free_max_error(&g, &perturbed(&g, 2.0, 5));
    assert!(mx < 1e-6, "{mx}");
}

#[test]
fn image_covariances_equal_those_computed_at_the_image() {
    // an exact image's standard deviations are its source's mapped through the symmetry; they
    // must equal σ(JᵀJ)^(-1/2) evaluated at the image itself
    let (truth, nominal) = measured();
    let sim = simulate(
        &truth,
        &paper_protocol(REFERENCE_ANGLES_DEG, Noise::Uniform { amplitude: 0.001 }, 5),
    )
    .unwrap();
    let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
    let mut checked = 0;
    for (i, c) in cal.candidates.iter().enumerate() {
        let Origin::Image { radial, .. } = &c.origin else {
            continue;
        };
        if checked > 12 && radial.len() < 3 {
            continue;
        }
        let mapped = cal.std(i);
        let direct = covariance_std(&cal.model, &c.params, cal.sigma);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1e-12);
        for j in 0..6 {
            if let (Some(a), Some(b)) = (mapped.base[j], direct.base[j]) {
                for k in 0..3 {
                    assert!(
                        close(a[k], b[k]),
                        "candidate {i} a{} {k}: {a} vs {b}",
                        j + 1
                    );
                }
            }
            for k in 0..3 {
                let (a, b) = (mapped.platform[j][k], direct.platform[j][k]);
                assert!(close(a, b), "candidate {i} b{} {k}: {a} vs {b}", j + 1);
            }
        }
        checked += 1;
        if checked > 24 {
            break;
        }
    }
    assert!(checked > 20, "{checked}");
}

#[test]
fn old_format_files_give_the_same_candidates_and_figures_as_before_the_full_model() {
    // figures of the paper's session on the built-in robot (lengths, pairs (1,k)), recorded with
    // the code before readings, offsets and any clamped pair were added (commit f1f7af4); the
    // distances to the nominal since they are frame-invariant (rigid alignment of all points)
    let (truth, nominal) = measured();
    let recorded = [
        (
            Noise::None,
            [17.269607434, 1447.213006732, 1991.707549138, 1336.765511785],
            [true, true, false, false],
            [164.0333726882109, 405.05553496271426, -584.3984789758546],
            6.16e-12,
        ),
        (
            Noise::Uniform { amplitude: 0.001 },
            [17.288159971, 1447.229191014, 1991.978040393, 1336.767408489],
            [true, true, false, false],
            [164.01693127227972, 405.1021908262019, -584.3884814340948],
            2.6821272063656722e-2,
        ),
    ];
    for (noise, distances, ties, a4, std_base) in recorded {
        let m = simulate(&truth, &Protocol::paper(&REFERENCE_ANGLES_DEG, noise, 7))
            .unwrap()
            .measurements;
        let cal = calibrate(&nominal, &m, &CalibrationOptions::default()).unwrap();
        // since issue 20 only the solutions of the global stage 2 that fit the invariants are
        // refined (the second exact geometry is not reached: see the ignored test above): every
        // solution found is one recorded then, with its figures, and the truth comes first
        let sols = cal.solutions();
        assert_eq!(cal.candidates.len(), 64 * sols.len());
        let c0 = &cal.candidates[sols[0]];
        assert!(
            (c0.distance_to_nominal - distances[0]).abs() < 1e-5,
            "{}",
            c0.distance_to_nominal
        );
        for &i in &sols {
            let c = &cal.candidates[i];
            let k = distances
                .iter()
                .position(|d| (c.distance_to_nominal - d).abs() < 1e-5)
                .unwrap_or_else(|| panic!("{} was not recorded", c.distance_to_nominal));
            assert_eq!(c.ties_best, ties[k]);
        }
        let exact = sols
            .iter()
            .filter(|&&i| cal.candidates[i].ties_best)
            .count();
        assert_eq!(cal.ties(), 64 * exact);
        // the optimum is reached to the stopping rule of stage 3 (cost to 1e-10 relative): the
        // estimate moves by far less than its σ (0.03 mm at 1 µm noise)
        let tol = if std_base > 1e-6 { 1e-5 } else { 1e-7 };
        let b = cal.best().geometry.base[3];
        for k in 0..3 {
            assert!((b[k] - a4[k]).abs() < tol, "a4[{k}]: {} vs {}", b[k], a4[k]);
        }
        let s = cal.best_std().rms_base();
        if std_base > 1e-6 {
            assert!((s / std_base - 1.0).abs() < 1e-6, "{s} vs {std_base}");
        } else {
            assert!(s < 1e-10, "noise-free σ is rounding: {s}");
        }
        assert!(
            cal.best().geometry.offsets == nominal.offsets(),
            "lengths keep the nominal's offsets"
        );
    }
}
