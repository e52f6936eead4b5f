//! The full model (offsets.md): sensor readings with unknown offsets, pairs that move leg 1, all
//! 36 parameters in the home frame; the four-line route of stage 1; the symmetries that pairs
//! without leg 1 break.

use calib_solver::model::LengthModel;
use calib_solver::montecarlo::{cramer_rao, point_errors};
use calib_solver::stage1::{RootKind, Stage1Options, plane_of_four_lines, stage1_readings};
use calib_solver::{CalibrationOptions, SolveError, calibrate, calibrate_unchecked, radial_dual};
use nalgebra::{Matrix4, SMatrix, Vector4};
use platform_model::fixtures::{perturbed, six_pair_protocol, six_pairs, with_perturbed_offsets};
use platform_model::strategies::{arb_full_protocol, arb_geometry_with_offsets};
use platform_model::{
    ClampedPair, Geometry, HomeGeometry, LegSet, Noise, Protocol, REFERENCE_ANGLES_DEG, simulate,
};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::support::leg;

/// Largest error over every identified coordinate and offset of `c` against `truth` (home
/// frame), and the number of identified parameters compared.
fn max_error(c: &HomeGeometry, truth: &HomeGeometry, model: &LengthModel) -> (f64, usize) {
    let (_, _, points) = point_errors(c, truth, model.identified_legs());
    let (co, to) = (c.offsets.unwrap(), truth.offsets.unwrap());
    let mut mx = points;
    for l in model.identified_legs().iter() {
        if model.offset_index(l).is_some() {
            mx = mx.max((co[l.index()] - to[l.index()]).abs());
        }
    }
    (mx, model.n_global())
}

/// The nominal of a planted truth: points off by up to 3 mm, offsets by up to 5 mm.
fn nominal_of(truth: &Geometry, seed: u64) -> Geometry {
    let g = perturbed(truth, 3.0, seed);
    with_perturbed_offsets(&g, truth.offsets().unwrap(), 5.0, seed + 1)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    /// Noise-free readings, six pairs: all 36 parameters (30 coordinates and 6 offsets) to 1e-8
    /// mm; the paper's pairs only: the 32 they identify (a₁ and ρ₁ stay the nominal's).
    #[test]
    fn noise_free_readings_recover_every_identifiable_parameter(
        g in arb_geometry_with_offsets(),
        p in arb_full_protocol(),
        seed in 0u64..1000,
    ) {
        let truth = g.in_home_frame().unwrap();
        let nominal = nominal_of(&g, seed);
        // recovery to 1e-8 mm is a property of identifiable sessions: a draw whose Fisher
        // information is singular to 1e-10 relative (e.g. two legs' offsets equal and their
        // platform points mirror images) determines some parameter only to ~1e-2 mm
        let paper = Protocol { pairs: p.pairs[..4].to_vec(), ..p.clone() };
        for protocol in [&p, &paper] {
            prop_assume!(cramer_rao(&g, protocol, 1.0).unwrap().condition < 1e10);
        }
        let sim = simulate(&g, &p).unwrap();
        let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
        let (mx, n) = max_error(&cal.best().geometry, &truth, &cal.model);
        prop_assert_eq!(n, 36);
        prop_assert!(mx < 1e-8, "six pairs: max error {:e}", mx);
        prop_assert!(cal.not_identified().is_empty());
        // the paper's pairs only: 32 identified, a1 and ρ1 from the nominal
        let sim = simulate(&g, &paper).unwrap();
        let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
        let (mx, n) = max_error(&cal.best().geometry, &truth, &cal.model);
        prop_assert_eq!(n, 32);
        prop_assert!(mx < 1e-8, "pairs (1,k): max error {:e}", mx);
        prop_assert_eq!(cal.not_identified(), vec!["base[0]".to_string(), "offsets[0]".to_string()]);
    }

    /// Stage 1 with unknown offsets on random data: the four-line quadratic gives the true plane
    /// and the true offsets to 1e-10 (relative; looser as 1/gap when the other real root of the
    /// pencil is closer than 0.2), and each pair has exactly 4 roots.
    #[test]
    fn four_lines_give_the_true_plane(
        u in prop::array::uniform4(-1.0..1.0f64),
        w in prop::array::uniform4(-1.0..1.0f64),
        dq in prop::array::uniform16(-1.0..1.0f64),
        rho in prop::array::uniform4(300.0..900.0f64),
        coords in prop::array::uniform8(-2.0..2.0f64),
    ) {
        let (u, w) = (Vector4::from(u), Vector4::from(w));
        prop_assume!(u.norm() > 0.3 && w.norm() > 0.3 && u.normalize().dot(&w.normalize()).abs() < 0.9);
        let dq = Matrix4::from_column_slice(&dq);
        prop_assume!(dq.determinant().abs() > 1e-2);
        let mut d0 = Matrix4::zeros();
        for j in 0..4 {
            let z = u * coords[2 * j] + w * coords[2 * j + 1];
            d0.set_column(j, &(z - dq.column(j) * rho[j]));
        }
        let planes = plane_of_four_lines(&d0, &dq).unwrap();
        let true_basis = SMatrix::<f64, 4, 2>::from_columns(&[u, w]);
        let proj = |b: &SMatrix<f64, 4, 2>| {
            let q = b.qr().q();
            q * q.transpose()
        };
        // the plane is an eigenvector of the pencil: its error grows as 1/gap to the nearest
        // other real pencil root (Davis–Kahan), so 1e-10 holds for roots at least 0.2 apart and
        // is scaled by 0.2/gap below that (a shrunk draw had roots 0.046 apart, error 2e-10)
        let found = planes.iter().any(|p| {
            let gap = (planes.iter())
                .filter(|q| !std::ptr::eq(*q, p))
                .map(|q| (q.pencil - p.pencil).norm())
                .fold(f64::INFINITY, f64::min);
            let tol = 1e-10 * (0.2 / gap).max(1.0);
            match (&p.basis, &p.offsets) {
                (Some(b), Some(r)) => {
                    (proj(b) - proj(&true_basis)).amax() < tol
                        && (0..4).all(|j| (r[j] - rho[j]).abs() < tol * rho[j])
                }
                _ => false,
            }
        });
        prop_assert!(found, "{:?}", planes);
    }
}

#[test]
fn each_pair_of_readings_has_four_roots_two_planes_with_their_mirrors() {
    let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
    let sim = simulate(
        &truth,
        &six_pair_protocol(&REFERENCE_ANGLES_DEG, Noise::None, 0),
    )
    .unwrap();
    let m = &sim.measurements;
    let true_offsets = truth.offsets().unwrap();
    for (pm, angles) in m.pairs.iter().zip(&sim.angles) {
        let (planes, elims) = stage1_readings(&m.home, pm, &Stage1Options::default()).unwrap();
        assert_eq!(planes.len(), 2);
        // the non-spurious roots of the planes' eliminations, with the complex planes' two each
        let roots: usize = elims
            .iter()
            .map(|e| {
                e.roots
                    .iter()
                    .filter(|r| r.kind != RootKind::Spurious)
                    .map(|r| r.multiplicity)
                    .sum::<usize>()
            })
            .sum::<usize>()
            + 2 * planes.iter().filter(|p| !p.real).count();
        assert_eq!(roots, 4, "pair {}", pm.pair);
        // the true plane, with the true offsets, and the true angles or their mirror
        let free = pm.pair.free_legs();
        let e = elims
            .iter()
            .find(|e| {
                let r = e.offsets.unwrap();
                (0..4).all(|c| (r[c] - true_offsets[free[c].index()]).abs() < 1e-6)
            })
            .expect("the true plane");
        let close = |a: &[f64], sign: f64| {
            a.iter()
                .zip(angles)
                .all(|(x, t)| (x - sign * t).abs() < 1e-9)
        };
        assert!(
            e.candidates()
                .iter()
                .any(|c| close(&c.angles, 1.0) || close(&c.angles, -1.0))
        );
    }
}

#[test]
fn radial_duals_fit_pairs_with_leg_one_exactly_and_miss_pairs_without_it() {
    // offsets.md §2: with every axis through b1 = 0 a radial dual changes no length; an axis
    // through b2 and b3 breaks it
    let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
    let h = truth.in_home_frame().unwrap();
    let dual = radial_dual(&h, LegSet::of(&[leg(4)]));
    let dual_g = dual.to_geometry("dual").unwrap();
    let h_g = h.to_geometry("truth").unwrap();
    for (pair, expect_equal) in [
        (ClampedPair::new(1, 2).unwrap(), true),
        (ClampedPair::new(3, 1).unwrap(), true),
        (ClampedPair::new(2, 3).unwrap(), false),
        (ClampedPair::new(5, 6).unwrap(), false),
    ] {
        let mut worst = 0.0f64;
        for deg in REFERENCE_ANGLES_DEG {
            let t = deg.to_radians();
            let (a, b) = (
                h_g.pair_leg_lengths(pair, t),
                dual_g.pair_leg_lengths(pair, t),
            );
            worst = worst.max((a[3] - b[3]).abs());
        }
        if expect_equal {
            assert!(worst < 1e-12 * 1000.0, "pair {pair}: {worst}");
        } else {
            assert!(
                worst > 1.0,
                "pair {pair}: the dual only misses by {worst} mm"
            );
        }
    }
}

#[test]
fn pairs_without_leg_one_remove_the_radial_duals_but_not_the_mirror() {
    let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = platform_model::builtin("nategh-agheli-2009").unwrap();
    let opts = CalibrationOptions::default();
    let paper = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0).recording_readings();
    let six = six_pair_protocol(&REFERENCE_ANGLES_DEG, Noise::None, 0);
    let with_duals = calibrate(
        &nominal,
        &simulate(&truth, &paper).unwrap().measurements,
        &opts,
    )
    .unwrap();
    let without = calibrate(
        &nominal,
        &simulate(&truth, &six).unwrap().measurements,
        &opts,
    )
    .unwrap();
    // every solution of the paper's pairs has 63 exact images; of the six pairs, only its mirror
    assert_eq!(
        with_duals.candidates.len(),
        64 * with_duals.solutions().len()
    );
    assert_eq!(without.ties(), 2, "the truth and its mirror");
    assert!(
        without.candidates.iter().filter(|c| c.is_image()).count() <= without.solutions().len()
    );
}

/// Monte Carlo of the six-pair readings session at 1 µm uniform noise, against the bound.
#[test]
fn full_model_estimator_is_efficient_at_one_micrometre() {
    let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = platform_model::builtin("nategh-agheli-2009").unwrap();
    let t = truth.in_home_frame().unwrap();
    let amp = 0.001;
    let crb = cramer_rao(
        &truth,
        &six_pair_protocol(&REFERENCE_ANGLES_DEG, Noise::None, 0),
        amp / 3f64.sqrt(),
    )
    .unwrap();
    let trials = 100;
    let (mut sb, mut sp, mut so) = (0.0, 0.0, 0.0);
    let to = truth.offsets().unwrap();
    for seed in 0..trials {
        let p = six_pair_protocol(
            &REFERENCE_ANGLES_DEG,
            Noise::Uniform { amplitude: amp },
            3000 + seed,
        );
        let sim = simulate(&truth, &p).unwrap();
        let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
        let b = &cal.best().geometry;
        let (eb, ep, _) = point_errors(b, &t, cal.model.identified_legs());
        let o = b.offsets.unwrap();
        sb += eb * eb;
        sp += ep * ep;
        so += (0..6).map(|j| (o[j] - to[j]).powi(2)).sum::<f64>() / 6.0;
    }
    let n = trials as f64;
    let (rb, rp, ro) = ((sb / n).sqrt(), (sp / n).sqrt(), (so / n).sqrt());
    let (cb, cp, co) = (
        crb.rms_base(),
        crb.rms_platform(),
        crb.rms_offsets().unwrap(),
    );
    // 100 trials: the RMS is known to about ±7 %; an efficient estimator is at 1.0
    assert!(rb < 1.15 * cb, "base {rb} vs bound {cb}");
    assert!(rp < 1.15 * cp, "platform {rp} vs bound {cp}");
    assert!(ro < 1.15 * co, "offsets {ro} vs bound {co}");
    assert!(
        rb > 0.8 * cb,
        "suspiciously better than the bound: {rb} vs {cb}"
    );
}

#[test]
fn offsets_taken_as_nominal_cost_millimetres_unknown_offsets_do_not() {
    // offsets.md §1: readings of the true robot turned into lengths with the nominal offsets and
    // calibrated as lengths fit to a few µm RMS, with base points millimetres wrong; the outlier
    // test sees that no noise explains the pattern and refuses the fit
    let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = platform_model::builtin("nategh-agheli-2009").unwrap();
    let t = truth.in_home_frame().unwrap();
    let paper = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0).recording_readings();
    let mut m = simulate(&truth, &paper).unwrap().measurements;
    let opts = CalibrationOptions::default();
    let right = calibrate(&nominal, &m, &opts).unwrap();
    let (eb, _, _) = point_errors(&right.best().geometry, &t, right.model.identified_legs());
    assert!(eb < 1e-8, "{eb}");
    let rho = nominal.offsets().unwrap();
    m.quantity = platform_model::Quantity::Length;
    m.home = std::array::from_fn(|j| m.home[j] + rho[j]);
    for pm in &mut m.pairs {
        for row in &mut pm.poses {
            for j in 0..6 {
                row[j] += rho[j];
            }
        }
    }
    let wrong = calibrate_unchecked(&nominal, &m, &opts).unwrap();
    let (eb, _, _) = point_errors(&wrong.best().geometry, &t, wrong.model.identified_legs());
    assert!(
        wrong.best().rms < 1e-2,
        "it fits like noise: {}",
        wrong.best().rms
    );
    assert!(eb > 1.0, "and is millimetres wrong: {eb}");
    assert!(
        matches!(wrong.check(), Err(SolveError::Outliers { .. })),
        "{:?}",
        wrong.check()
    );
}

#[test]
fn readings_need_a_nominal_with_offsets() {
    let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = platform_model::SymmetricHexapod::default().build().unwrap();
    let m = simulate(
        &truth,
        &six_pair_protocol(&REFERENCE_ANGLES_DEG, Noise::None, 0),
    )
    .unwrap()
    .measurements;
    let e = calibrate(&nominal, &m, &CalibrationOptions::default()).unwrap_err();
    assert!(e.is_invalid_input());
    assert!(matches!(
        e,
        calib_solver::SolveError::Nominal(platform_model::ModelError::NoOffsets { .. })
    ));
}

#[test]
fn five_poses_and_pairs_written_backwards() {
    // any clamped pair, in either order, more than 4 poses: still exact
    let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = platform_model::builtin("nategh-agheli-2009").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let pairs: Vec<ClampedPair> = [(1, 2), (3, 1), (1, 4), (5, 1), (3, 2), (4, 6)]
        .iter()
        .map(|&(p, k)| ClampedPair::new(p, k).unwrap())
        .collect();
    let mut p = Protocol::with_angles(&pairs, &[-62.0, -33.0, -9.0, 28.0, 64.0], Noise::None, 0)
        .recording_readings();
    for pp in &mut p.pairs {
        if let platform_model::Motion::Angles(a) = &mut pp.motion {
            for t in a.iter_mut() {
                *t += rng.random_range(-0.02..0.02);
            }
        }
    }
    let sim = simulate(&truth, &p).unwrap();
    let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default()).unwrap();
    let (mx, n) = max_error(
        &cal.best().geometry,
        &truth.in_home_frame().unwrap(),
        &cal.model,
    );
    assert_eq!(n, 36);
    assert!(mx < 1e-8, "{mx}");
    // and the six-pair fixture is what the docs call the six-pair protocol
    assert_eq!(six_pairs().len(), 6);
}

/// The RMS distance to the nominal is taken over the identified points and the *estimated*
/// offsets only: with lengths the offsets are copied from the nominal and must not dilute it
/// (RSS² = RMS² · n with n = identified base points + 6 platform points (+ estimated offsets)).
#[test]
fn rms_distance_to_nominal_counts_only_estimated_parameters() {
    let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = platform_model::builtin("nategh-agheli-2009").unwrap();
    assert!(nominal.offsets().is_some(), "the nominal carries offsets");
    let opts = CalibrationOptions::default();
    let lengths = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0);
    let readings = six_pair_protocol(&REFERENCE_ANGLES_DEG, Noise::None, 0);
    for (protocol, estimated) in [(&lengths, 0usize), (&readings, 6)] {
        let m = simulate(&truth, protocol).unwrap().measurements;
        let model = LengthModel::new(&m);
        assert_eq!(model.offset_legs().len(), estimated);
        let cal = calibrate(&nominal, &m, &opts).unwrap();
        let n = (model.identified_legs().len() + 6 + estimated) as f64;
        for c in &cal.candidates {
            let rss = c.rms_distance_to_nominal * n.sqrt();
            assert!(
                (rss - c.distance_to_nominal).abs() <= 1e-9 * c.distance_to_nominal.max(1.0),
                "{} points and offsets: RMS {} · √n = {rss} vs RSS {}",
                n,
                c.rms_distance_to_nominal,
                c.distance_to_nominal
            );
        }
    }
}

/// The robot written for the user reproduces every measured home length, the legs whose base
/// point the pairs do not identify included (a₁ under pairs (1,k): the nominal's point, moved
/// along its leg onto the measured length), with lengths and with readings.
#[test]
fn the_calibrated_robot_reproduces_every_measured_home_length() {
    let truth = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = platform_model::builtin("nategh-agheli-2009").unwrap();
    let opts = CalibrationOptions::default();
    for protocol in [
        Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0),
        Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0).recording_readings(),
    ] {
        let m = simulate(&truth, &protocol).unwrap().measurements;
        let cal = calibrate(&nominal, &m, &opts).unwrap();
        assert!(!cal.model.identified_legs().contains(leg(1)));
        let g = cal.best_in_user_frames(&nominal, "calibrated").unwrap();
        let lengths = g.leg_lengths(g.home());
        let offsets = g.offsets().unwrap();
        for j in 0..6 {
            let measured = match m.quantity {
                platform_model::Quantity::Length => m.home[j],
                platform_model::Quantity::Reading => m.home[j] + offsets[j],
            };
            assert!(
                (lengths[j] - measured).abs() < 1e-6,
                "leg {}: {} written, {measured} measured",
                j + 1,
                lengths[j]
            );
        }
        // a₁ stays on the nominal's side: its direction from b₁ is the nominal's
        let d = (g.base()[0] - nominal.base()[0]).norm();
        assert!(d < 10.0, "a1 moved {d} mm from the nominal's");
    }
}
