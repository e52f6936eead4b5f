use super::*;
use crate::builtin::builtin;
use crate::files::protocol::REFERENCE_ANGLES_DEG;
use crate::geometry::Geometry;

fn truth() -> Geometry {
    builtin("nategh-agheli-2009-measured").unwrap()
}

fn leg(n: i64) -> Leg {
    Leg::from_number(n).unwrap()
}

fn noisy(seed: u64) -> Protocol {
    Protocol::full_model(
        &REFERENCE_ANGLES_DEG,
        Noise::Uniform { amplitude: 0.001 },
        seed,
    )
}

fn exact() -> Protocol {
    Protocol::full_model(&REFERENCE_ANGLES_DEG, Noise::None, 0)
}

/// Every recorded value of a session with its block, pose (`None` at home), and session index.
/// One recorded value: (block, pose) (`None` at home), session index, leg, value.
type Value = (Option<(usize, usize)>, usize, Leg, f64);

fn values(m: &Measurements) -> Vec<Value> {
    let mut out: Vec<_> = Leg::ALL
        .iter()
        .map(|l| (None, 0, *l, m.home[l.index()]))
        .collect();
    let mut t = 1;
    for (b, pm) in m.pairs.iter().enumerate() {
        for (i, row) in pm.poses.iter().enumerate() {
            for l in pm.pair.free_legs() {
                out.push((Some((b, i)), t, l, row[l.index()]));
            }
            t += 1;
        }
    }
    out
}

/// `faulty − ideal` for every free value, with where it is.
fn differences(s: &FaultySimulation) -> Vec<Value> {
    values(&s.simulation.measurements)
        .into_iter()
        .zip(values(&s.ideal))
        .map(|((w, t, l, a), (_, _, _, b))| (w, t, l, a - b))
        .collect()
}

#[test]
fn no_fault_is_bit_identical_to_the_plain_simulation() {
    let p = noisy(3);
    let s = simulate_with_faults(&truth(), &p, &Faults::default()).unwrap();
    assert_eq!(s.simulation, simulate(&truth(), &p).unwrap());
    assert_eq!(s.ideal, s.simulation.measurements);
    // a joint fault on one leg leaves the others' values bit-identical
    let f = Faults::of(vec![Fault::TiltedSensor {
        leg: leg(3),
        tilt_deg: 3.0,
    }]);
    let s = simulate_with_faults(&truth(), &p, &f).unwrap();
    for (_, _, l, d) in differences(&s) {
        if l != leg(3) {
            assert_eq!(d, 0.0, "leg {l}");
        }
    }
}

#[test]
fn a_rehomed_encoder_reads_exactly_its_size_more_from_its_point_on() {
    let from = SessionPoint { block: 2, pose: 1 };
    let f = Faults::of(vec![Fault::Rehome {
        leg: leg(5),
        from,
        size_mm: 0.1,
    }]);
    let s = simulate_with_faults(&truth(), &noisy(1), &f).unwrap();
    let t0 = from.index(&[4, 4, 4, 4, 4, 4]);
    assert_eq!(t0, 10);
    let mut after = 0;
    for (_, t, l, d) in differences(&s) {
        if l == leg(5) && t >= t0 {
            // the ideal value plus 0.1 mm: exact to the rounding of a 1e2 mm sum
            assert!((d - 0.1).abs() < 1e-13, "t {t}: {d}");
            after += 1;
        } else {
            assert_eq!(d, 0.0, "t {t} leg {l}");
        }
    }
    // leg 5 is free in blocks 2 (poses 2..4) and 4 (four poses)
    assert_eq!(after, 7);
    // clamped entries repeat the home value as recorded
    let m = &s.simulation.measurements;
    for pm in &m.pairs {
        for row in &pm.poses {
            for c in pm.pair.legs() {
                assert_eq!(row[c.index()], m.home[c.index()]);
            }
        }
    }
}

#[test]
fn a_scale_error_multiplies_the_noise_free_readings() {
    let s = 1e-3;
    let f = Faults::of(vec![Fault::Scale {
        leg: leg(2),
        error: s,
    }]);
    let sim = simulate_with_faults(&truth(), &exact(), &f).unwrap();
    let mut checked = 0;
    for ((_, _, l, a), (_, _, _, b)) in values(&sim.simulation.measurements)
        .into_iter()
        .zip(values(&sim.ideal))
    {
        if l == leg(2) {
            assert!(b.abs() > 1.0, "readings away from zero: {b}");
            assert!((a / b - (1.0 + s)).abs() < 1e-14, "{a} / {b}");
            checked += 1;
        } else {
            assert_eq!(a, b);
        }
    }
    assert_eq!(checked, 1 + 4 * 4);
}

#[test]
fn backlash_follows_the_direction_of_motion() {
    let b = 0.02;
    let f = Faults::of(vec![Fault::Backlash {
        legs: LegSet::ALL,
        size_mm: b,
    }]);
    let sim = simulate_with_faults(&truth(), &noisy(2), &f).unwrap();
    let exact = simulate(&truth(), &exact()).unwrap().measurements;
    let mut signs = [0, 0];
    for l in Leg::ALL {
        let dirs = directions(&exact, l);
        let j = l.index();
        assert_eq!(sim.effect.home[j], 0.5 * b);
        let mut prev = exact.home[j];
        for (bl, pm) in exact.pairs.iter().enumerate() {
            if pm.pair.is_clamped(l) {
                continue;
            }
            for (i, row) in pm.poses.iter().enumerate() {
                let e = sim.effect.poses[bl][i][j];
                assert_eq!(e.abs(), 0.5 * b);
                // the sign is the direction from the leg's previous position
                assert_eq!(
                    e.signum(),
                    (row[j] - prev).signum(),
                    "leg {l} block {bl} pose {i}"
                );
                assert_eq!(e.signum(), dirs.poses[bl][i]);
                signs[usize::from(e > 0.0)] += 1;
                prev = row[j];
            }
            prev = exact.home[j];
        }
    }
    // both directions occur: readings approached from the two sides differ by b
    assert!(signs[0] > 10 && signs[1] > 10, "{signs:?}");
}

#[test]
fn drift_and_temperature_steps_follow_session_order() {
    let rate = 1e-3;
    let from = SessionPoint { block: 3, pose: 0 };
    let f = Faults::of(vec![
        Fault::Drift {
            legs: LegSet::of(&[leg(1)]),
            mm_per_pose: rate,
        },
        Fault::TemperatureStep {
            legs: LegSet::ALL,
            from,
            size_mm: 0.03,
        },
    ]);
    let sim = simulate_with_faults(&truth(), &noisy(4), &f).unwrap();
    let t0 = from.index(&[4; 6]);
    for (_, t, l, d) in differences(&sim) {
        let drift = if l == leg(1) { rate * t as f64 } else { 0.0 };
        let step = if t >= t0 { 0.03 } else { 0.0 };
        assert!((d - drift - step).abs() < 1e-13, "t {t} leg {l}: {d}");
    }
}

/// A load that puts some legs in tension at some poses of the full-model session: a payload
/// pushed sideways (N, base frame) at a point off the platform's centre.
fn sideways_load() -> Load {
    Load {
        force: Vector3::new(1500.0, -400.0, -1000.0),
        point: Vector3::new(80.0, 40.0, 100.0),
    }
}

#[test]
fn leg_forces_balance_the_load() {
    let g = truth();
    let load = sideways_load();
    let m = Machine::new(&g, &Faults::default().with_load(load)).unwrap();
    let pose = g.pair_pose(crate::ClampedPair::new(1, 3).unwrap(), 0.7);
    let f = m.forces(&pose, "test").unwrap();
    let (mut force, mut moment) = (load.force, pose.apply(&load.point).cross(&load.force));
    for j in 0..6 {
        let b = pose.apply(&g.platform()[j]);
        let l = (b - g.base()[j]).normalize();
        force += f[j] * l;
        moment += b.cross(&(f[j] * l));
    }
    // thousands of newtons balanced to rounding (moments of ~1e6 N·mm)
    assert!(
        force.norm() < 1e-8 && moment.norm() < 1e-5,
        "{force} {moment}"
    );
    // gravity alone on the centre of a level platform compresses every leg
    let down = Load {
        force: Vector3::new(0.0, 0.0, -1000.0),
        point: Vector3::zeros(),
    };
    let m = Machine::new(&g, &Faults::default().with_load(down)).unwrap();
    assert!(m.forces(g.home(), "home").unwrap().iter().all(|f| *f > 0.0));
}

#[test]
fn clearance_jumps_with_the_sign_of_the_force_and_is_bounded_by_the_radius() {
    let c = 0.005;
    let f = Faults::of(vec![Fault::Clearance {
        legs: LegSet::ALL,
        end: JointEnd::Both,
        radius_mm: c,
    }])
    .with_load(sideways_load());
    let g = truth();
    let sim = simulate_with_faults(&g, &exact(), &f).unwrap();
    let machine = Machine::new(&g, &f).unwrap();
    let mut signs = [0, 0];
    for (b, (pm, angles)) in sim
        .simulation
        .measurements
        .pairs
        .iter()
        .zip(&sim.simulation.angles)
        .enumerate()
    {
        for (i, theta) in angles.iter().enumerate() {
            let forces = machine.forces(&g.pair_pose(pm.pair, *theta), "").unwrap();
            for l in pm.pair.free_legs() {
                let e = sim.effect.poses[b][i][l.index()];
                // two joints, each c along the force: ±2c exactly, never more
                assert!(e.abs() <= 2.0 * c + 1e-12);
                assert!(
                    (e - 2.0 * c * forces[l.index()].signum()).abs() < 1e-12,
                    "{e}"
                );
                signs[usize::from(e > 0.0)] += 1;
            }
        }
    }
    assert!(
        signs[0] > 0 && signs[1] > 0,
        "the load must change sign: {signs:?}"
    );
}

#[test]
fn deflection_is_the_compliance_times_the_force() {
    let k = 2e-5;
    let f = Faults::of(vec![Fault::Deflection {
        legs: LegSet::of(&[leg(4), leg(6)]),
        mm_per_newton: k,
    }])
    .with_load(sideways_load());
    let g = truth();
    let sim = simulate_with_faults(&g, &exact(), &f).unwrap();
    let machine = Machine::new(&g, &f).unwrap();
    let home = machine.forces(g.home(), "").unwrap();
    for j in 0..6 {
        let want = if j == 3 || j == 5 { k * home[j] } else { 0.0 };
        assert!((sim.effect.home[j] - want).abs() < 1e-13, "{j}");
    }
    let pm = &sim.simulation.measurements.pairs[1];
    let theta = sim.simulation.angles[1][2];
    let forces = machine.forces(&g.pair_pose(pm.pair, theta), "").unwrap();
    let e = sim.effect.poses[1][2][3];
    assert!(e != 0.0 && (e - k * forces[3]).abs() < 1e-13, "{e}");
}

#[test]
fn a_tilted_sensor_measures_its_own_length() {
    let phi: f64 = 4.0;
    let f = Faults::of(vec![Fault::TiltedSensor {
        leg: leg(3),
        tilt_deg: phi,
    }]);
    let g = truth();
    let sim = simulate_with_faults(&g, &exact(), &f).unwrap();
    assert_eq!(sim.effect.home[2], 0.0);
    let l0 = g.home_lengths()[2];
    let (s, c) = phi.to_radians().sin_cos();
    let mut largest: f64 = 0.0;
    let m = &sim.simulation.measurements;
    for (p, (pm, angles)) in m.pairs.iter().zip(&sim.simulation.angles).enumerate() {
        if pm.pair.is_clamped(leg(3)) {
            continue;
        }
        for (i, theta) in angles.iter().enumerate() {
            let l = g.pair_leg_lengths(pm.pair, *theta)[2];
            // the sensor's ends: axial l0·cos φ + (l − l0), lateral l0·sin φ apart
            let want = ((l0 * c + l - l0).powi(2) + (l0 * s).powi(2)).sqrt() - l;
            let e = sim.effect.poses[p][i][2];
            assert!((e - want).abs() < 1e-10, "{e} vs {want}");
            // to second order in Δ = l − l0: (cos φ − 1)Δ + sin²φ Δ²/(2 l0), a scale error
            // of cos φ − 1 and a curvature
            let d = l - l0;
            let second = s * s * d * d / (2.0 * l0);
            let third = s * s * (d / l0).abs().powi(3) * l0;
            assert!((e - (c - 1.0) * d - second).abs() < third + 1e-9, "{e}");
            largest = largest.max(e.abs());
        }
    }
    assert!(largest > 0.01, "{largest}");
}

#[test]
fn universal_joint_offsets_satisfy_the_joint_constraints() {
    let g = truth();
    let e = 0.5;
    for end in [JointEnd::Base, JointEnd::Platform, JointEnd::Both] {
        let f = Faults::of(vec![Fault::UJointOffset {
            legs: LegSet::ALL,
            end,
            offset_mm: e,
            axis: None,
        }]);
        let m = Machine::new(&g, &f).unwrap();
        let sim = simulate_with_faults(&g, &exact(), &f).unwrap();
        let mut spread = (f64::INFINITY, f64::NEG_INFINITY);
        for (pm, angles) in sim
            .simulation
            .measurements
            .pairs
            .iter()
            .zip(&sim.simulation.angles)
        {
            for theta in angles {
                let pose = g.pair_pose(pm.pair, *theta);
                for j in 0..6 {
                    let (len, w) = m.ujoint_length(j, &pose, Some(&m.home_w[j]), "").unwrap();
                    let a = g.base()[j];
                    let b = pose.apply(&g.platform()[j]);
                    // rebuild the joint points from the second axes and check every constraint
                    let ub = m.legs[j].ujoint[0].map(|(u, _)| u);
                    let up = m.legs[j].ujoint[1].map(|(u, _)| pose.rotation * u);
                    let cb = match (ub, w[0]) {
                        (Some(u), Some(w)) => a + e * u.cross(&w),
                        _ => a,
                    };
                    let cp = match (up, w[1]) {
                        (Some(u), Some(w)) => b + e * u.cross(&w),
                        _ => b,
                    };
                    let d = cp - cb;
                    assert!((d.norm() - len).abs() < 1e-12);
                    for (u, w) in [(ub, w[0]), (up, w[1])] {
                        if let (Some(u), Some(w)) = (u, w) {
                            assert!(u.dot(&w).abs() < 1e-14, "axes perpendicular");
                            assert!(d.dot(&w).abs() < 1e-9 * len, "leg ⟂ second axis");
                        }
                    }
                    // the joint points are within e of the ideal ones: the length within 2e
                    let err = len - (b - a).norm();
                    assert!(err.abs() <= 2.0 * e + 1e-12);
                    spread = (spread.0.min(err), spread.1.max(err));
                }
            }
        }
        // it depends on the pose: not an offset the 42-parameter model absorbs
        assert!(spread.1 - spread.0 > 0.01 * e, "{end:?}: {spread:?}");
    }
}

#[test]
fn faults_that_do_not_fit_the_protocol_name_their_key() {
    let g = truth();
    let late = Faults::of(vec![
        Fault::Scale {
            leg: leg(2),
            error: 1e-3,
        },
        Fault::Rehome {
            leg: leg(2),
            from: SessionPoint { block: 6, pose: 0 },
            size_mm: 0.1,
        },
    ]);
    let err = simulate_with_faults(&g, &exact(), &late).unwrap_err();
    assert_eq!(err.key(), Some("faults.rehome[0].block"), "{err}");
    let pose = Faults::of(vec![Fault::TemperatureStep {
        legs: LegSet::ALL,
        from: SessionPoint { block: 0, pose: 4 },
        size_mm: 0.1,
    }]);
    let err = simulate_with_faults(&g, &exact(), &pose).unwrap_err();
    assert_eq!(err.key(), Some("faults.temperature_step[0].pose"));
    assert!(err.to_string().contains("there are 4"), "{err}");
    let unloaded = Faults::of(vec![Fault::Deflection {
        legs: LegSet::ALL,
        mm_per_newton: 1e-5,
    }]);
    let err = simulate_with_faults(&g, &exact(), &unloaded).unwrap_err();
    assert_eq!(err.key(), Some("faults.load"));
    let absurd = Faults::of(vec![Fault::Scale {
        leg: leg(2),
        error: 2.0,
    }]);
    assert!(matches!(
        simulate_with_faults(&g, &exact(), &absurd)
            .unwrap_err()
            .key_problem(),
        Some(KeyProblem::OutOfRange { .. })
    ));
    // a joint axis along the leg is the joint's singularity, named as such
    let a = g.base()[0];
    let b = g.home().apply(&g.platform()[0]);
    let along = Faults::of(vec![Fault::UJointOffset {
        legs: LegSet::of(&[leg(1)]),
        end: JointEnd::Base,
        offset_mm: 0.1,
        axis: Some(b - a),
    }]);
    assert!(matches!(
        simulate_with_faults(&g, &exact(), &along),
        Err(ModelError::UJointSingular { .. })
    ));
}

#[test]
fn the_same_faults_and_seed_give_the_same_session() {
    let f = Faults::of(vec![
        Fault::Backlash {
            legs: LegSet::ALL,
            size_mm: 0.01,
        },
        Fault::UJointOffset {
            legs: LegSet::ALL,
            end: JointEnd::Platform,
            offset_mm: 0.2,
            axis: None,
        },
    ]);
    let a = simulate_with_faults(&truth(), &noisy(9), &f).unwrap();
    assert_eq!(a, simulate_with_faults(&truth(), &noisy(9), &f).unwrap());
    assert_ne!(
        a.simulation,
        simulate_with_faults(&truth(), &noisy(10), &f)
            .unwrap()
            .simulation
    );
}
