use platform_model::{
    Fault, Faults, Geometry, Noise, Protocol, REFERENCE_ANGLES_DEG, SessionPoint, builtin,
    simulate_with_faults,
};

use super::*;
use crate::{Calibration, CalibrationOptions, SolveError, calibrate_unchecked};

fn truth() -> Geometry {
    builtin("nategh-agheli-2009-measured").unwrap()
}

fn nominal() -> Geometry {
    builtin("nategh-agheli-2009").unwrap()
}

fn leg(n: i64) -> Leg {
    Leg::from_number(n).unwrap()
}

fn one(n: i64) -> LegSet {
    LegSet::of(&[leg(n)])
}

const NOISE: Noise = Noise::Uniform { amplitude: 0.001 };

/// The full-model protocol (six pairs, readings) or the paper's (pairs (1,k), lengths).
fn protocol(full: bool, seed: u64) -> Protocol {
    if full {
        Protocol::full_model(&REFERENCE_ANGLES_DEG, NOISE, seed)
    } else {
        Protocol::paper(&REFERENCE_ANGLES_DEG, NOISE, seed)
    }
}

fn session(p: &Protocol, faults: Vec<Fault>) -> Measurements {
    simulate_with_faults(&truth(), p, &Faults::of(faults))
        .unwrap()
        .simulation
        .measurements
}

fn calibrated(m: &Measurements, reject: bool) -> Calibration {
    let opts = CalibrationOptions {
        reject_outliers: reject,
        ..Default::default()
    };
    calibrate_unchecked(&nominal(), m, &opts).unwrap()
}

#[test]
fn the_projection_is_the_dense_least_squares_residual() {
    let m = session(&protocol(true, 2), vec![]);
    let cal = calibrated(&m, false);
    let model = &cal.model;
    let x = &cal.best().params;
    let rows = model.jacobian_rows(x);
    let projector = Projector::new(model, &rows);
    let info = row_info(model);
    // a pattern with a part in the column space and a part outside it
    let g = DVector::from_iterator(
        info.len(),
        info.iter()
            .map(|i| (i.t as f64).sin() + 0.01 * i.t as f64 + i.leg.number() as f64),
    );
    let u = projector.residual_part(&g);
    let j = model.jacobian(x);
    // Jᵀu = 0 to the rounding of the columns' scale
    let jtu = j.transpose() * &u;
    let scale = j.norm() * g.norm();
    assert!(jtu.amax() < 1e-12 * scale, "{:e}", jtu.amax() / scale);
    // and it is g less its dense least-squares fit (SVD, tolerance 1e-12 of the largest value)
    let svd = j.clone().svd(true, true);
    let fit = &j * svd.solve(&g, 1e-12 * svd.singular_values.max()).unwrap();
    let dense = &g - fit;
    assert!(
        (&u - &dense).norm() < 1e-9 * g.norm(),
        "{:e}",
        (&u - &dense).norm() / g.norm()
    );
    assert!(u.norm() > 0.1 * g.norm() * 1e-3);
}

/// The systematic refusal of a calibration, with its pattern.
fn refusal(cal: &Calibration) -> (Pattern, String) {
    match cal.check() {
        Err(e @ SolveError::Systematic { .. }) => {
            let SolveError::Systematic { pattern, .. } = &e else {
                unreachable!()
            };
            ((**pattern).clone(), e.to_string())
        }
        other => panic!("expected a systematic refusal, got {other:?}"),
    }
}

#[test]
fn a_rehomed_encoder_is_named_with_its_leg_size_and_start_with_or_without_rejection() {
    // leg 4's encoder re-homed by 0.1 mm at the first pose of pair block 4, (1,5)
    let from = SessionPoint { block: 3, pose: 0 };
    let fault = Fault::Rehome {
        leg: leg(4),
        from,
        size_mm: 0.1,
    };
    for full in [true, false] {
        let m = session(&protocol(full, 5), vec![fault.clone()]);
        for reject in [false, true] {
            let cal = calibrated(&m, reject);
            let (p, message) = refusal(&cal);
            assert_eq!((p.cause, p.legs), (Cause::Rehome, one(4)), "{message}");
            let start = p.start.unwrap();
            assert_eq!((start.block, start.pose), (3, 0), "{message}");
            // the size is estimated without bias: within 4 of its σ (inflated, σ estimated)
            assert!((p.size - 0.1).abs() < 4.0 * p.size_std, "{message}");
            assert!(message.contains("leg 4 reads 0.1"), "{message}");
            assert!(
                message.contains(" mm more from pair (1,5) on: an encoder re-homed?"),
                "{message}"
            );
            // nothing was rejected: the good readings before the jump stay
            assert!(cal.rejected.is_empty(), "{:?}", cal.rejected);
        }
    }
}

#[test]
fn scale_backlash_drift_and_temperature_steps_are_named_with_their_size() {
    let cases = [
        (
            Fault::Scale {
                leg: leg(2),
                error: 1e-3,
            },
            Cause::Scale,
            one(2),
            1e-3,
        ),
        (
            Fault::Backlash {
                legs: one(3),
                size_mm: 0.02,
            },
            Cause::Backlash,
            one(3),
            0.02,
        ),
        (
            Fault::Backlash {
                legs: LegSet::ALL,
                size_mm: 0.02,
            },
            Cause::Backlash,
            LegSet::ALL,
            0.02,
        ),
        (
            Fault::Drift {
                legs: one(5),
                mm_per_pose: 0.03 / 24.0,
            },
            Cause::Drift,
            one(5),
            0.03 / 24.0,
        ),
        (
            Fault::Drift {
                legs: LegSet::ALL,
                mm_per_pose: -0.03 / 24.0,
            },
            Cause::Drift,
            LegSet::ALL,
            -0.03 / 24.0,
        ),
        (
            Fault::TemperatureStep {
                legs: LegSet::ALL,
                from: SessionPoint { block: 2, pose: 1 },
                size_mm: 0.02,
            },
            Cause::CommonStep,
            LegSet::ALL,
            0.02,
        ),
    ];
    for (fault, cause, legs, size) in cases {
        let m = session(&protocol(true, 11), vec![fault.clone()]);
        for reject in [false, true] {
            let cal = calibrated(&m, reject);
            let (p, message) = refusal(&cal);
            assert_eq!((p.cause, p.legs), (cause, legs), "{fault:?}: {message}");
            assert!(
                (p.size - size).abs() < 4.0 * p.size_std,
                "{fault:?}: {message}"
            );
            assert!(cal.rejected.is_empty());
        }
    }
}

#[test]
fn clean_sessions_report_no_pattern_at_the_stated_rate() {
    // 0.001 per calibration (Bonferroni over the patterns): 12 clean sessions of each protocol,
    // a false alarm among them has probability below 0.03
    for full in [true, false] {
        for seed in 1..=12 {
            let m = session(&protocol(full, seed), vec![]);
            let cal = calibrated(&m, false);
            let s = &cal.diagnosis.systematic;
            assert!(s.patterns.is_empty(), "seed {seed}: {:?}", s.patterns);
            assert!(cal.check().is_ok(), "seed {seed}: {:?}", cal.check());
            // every leg has a change point at each of its pose readings, plus scale, backlash
            // and drift; the common patterns at each pose
            assert!(s.tests > 6 * 3, "{}", s.tests);
            let k = threshold(1e-3 / s.tests as f64, Some(cal.dof));
            assert_eq!(s.threshold, k);
            assert_eq!(s.false_alarm_rate, 1e-3);
        }
    }
}

#[test]
fn a_scale_error_is_untestable_with_lengths_of_pairs_1_k() {
    // the 27 coordinates absorb a per-leg scale of lengths exactly: the data cannot show it
    let m = session(&protocol(false, 4), vec![]);
    let cal = calibrated(&m, false);
    let s = &cal.diagnosis.systematic;
    for n in 2..=6 {
        assert!(
            s.untestable.contains(&(Cause::Scale, one(n))),
            "{:?}",
            s.untestable
        );
    }
    // and the calibration says so, naming the legs, instead of passing over it in silence
    let warned = cal.warnings.iter().find_map(|w| match w {
        crate::Warning::UntestableScale { legs } => Some(*legs),
        _ => None,
    });
    let legs = warned.expect("a warning that the scale is not tested");
    assert!((2..=6).all(|n| legs.contains(leg(n))), "{legs}");
    // with readings and pairs moving leg 1 it is tested
    let m = session(&protocol(true, 4), vec![]);
    let cal = calibrated(&m, false);
    assert!(
        !cal.warnings
            .iter()
            .any(|w| matches!(w, crate::Warning::UntestableScale { .. })),
        "{:?}",
        cal.warnings
    );
    assert!(
        !cal.diagnosis
            .systematic
            .untestable
            .iter()
            .any(|(c, _)| *c == Cause::Scale),
        "{:?}",
        cal.diagnosis.systematic.untestable
    );
}

#[test]
fn an_isolated_outlier_is_no_pattern_and_is_still_rejected() {
    let truth_h = truth().in_home_frame().unwrap();
    for full in [true, false] {
        let mut m = session(&protocol(full, 3), vec![]);
        m.pairs[1].poses[2][4] += 0.05; // leg 5 at pose 3 of pair (1,3)
        let cal = calibrated(&m, false);
        assert!(cal.diagnosis.systematic.patterns.is_empty());
        let worst = &cal.diagnosis.suspects[0];
        assert_eq!(
            (worst.block, worst.pose, worst.leg),
            (Some(1), Some(2), leg(5))
        );
        assert!(matches!(cal.check(), Err(SolveError::Outliers { .. })));
        let cal = calibrated(&m, true);
        assert!(cal.check().is_ok(), "{:?}", cal.check());
        assert_eq!(cal.rejected.len(), 1);
        assert_eq!(cal.rejected[0].row, worst.row);
        // the truth recovered within 4σ per coordinate
        let std = cal.best_std();
        let g = &cal.best().geometry;
        for j in 0..6 {
            if let Some(s) = std.base[j] {
                for c in 0..3 {
                    let e = (g.base[j][c] - truth_h.base[j][c]).abs();
                    assert!(e < 4.0 * s[c] + 1e-9, "a{} {c}: {e} vs σ {}", j + 1, s[c]);
                }
            }
        }
    }
}

fn suspect(leg_n: i64, block: Option<usize>, residual_mm: f64) -> Suspect {
    let pair = block.map(|b| ClampedPair::new(1, b as i64 + 2).unwrap());
    Suspect {
        row: 0,
        pair,
        block,
        pose: block.map(|_| 0),
        leg: leg(leg_n),
        residual_mm,
        normalized: residual_mm / 1e-3,
        redundancy: 0.8,
    }
}

#[test]
fn readings_of_one_leg_or_one_block_and_one_sign_cluster() {
    let (a, b) = (suspect(4, Some(0), -0.05), suspect(4, Some(2), -0.03));
    assert_eq!(
        cluster(&[a.clone(), b.clone()]),
        Some(Cluster::Leg {
            leg: leg(4),
            more: true
        })
    );
    // one reading is no cluster, nor two of opposite signs, nor two legs in two blocks
    assert_eq!(cluster(std::slice::from_ref(&a)), None);
    assert_eq!(cluster(&[a.clone(), suspect(4, Some(2), 0.03)]), None);
    assert_eq!(cluster(&[a.clone(), suspect(5, Some(2), -0.03)]), None);
    // one block: legs 3 and 5 of pair (1,3), both reading less than the fit
    let c = cluster(&[suspect(3, Some(1), 0.02), suspect(5, Some(1), 0.04)]).unwrap();
    assert_eq!(
        c.to_string(),
        "are in the block of pair (1,3) and read less than the fit"
    );
    // a home reading belongs to no block
    assert_eq!(
        cluster(&[suspect(3, None, 0.02), suspect(5, Some(1), 0.04)]),
        None
    );
}

#[test]
fn outliers_clustered_on_one_leg_are_refused_not_rejected() {
    // two 0.05 mm errors on leg 3 in different blocks, same sign: rejecting them one by one
    // would hide a fault of that leg, so the second is refused as a cluster
    let mut m = session(&protocol(false, 6), vec![]);
    m.pairs[0].poses[1][2] += 0.05;
    m.pairs[2].poses[3][2] += 0.04;
    let cal = calibrated(&m, true);
    match cal.check() {
        Err(SolveError::ClusteredOutliers {
            cluster, outliers, ..
        }) => {
            assert_eq!(
                cluster,
                Cluster::Leg {
                    leg: leg(3),
                    more: true
                }
            );
            assert_eq!(outliers.len(), 2);
        }
        other => panic!("{other:?}"),
    }
    assert!(cal.rejected.len() <= 1);
}
