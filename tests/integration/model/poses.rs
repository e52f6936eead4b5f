//! Legs, pairs and poses: what a measurement file, a protocol or `simulate` refuses about which
//! legs are clamped or driven and where a pose is.

use super::*;

#[test]
fn leg_out_of_range() {
    assert_eq!(
        ClampedPair::new(0, 2).unwrap_err(),
        ModelError::LegOutOfRange { leg: 0 }
    );
    assert_eq!(
        ClampedPair::new(1, 7).unwrap_err(),
        ModelError::LegOutOfRange { leg: 7 }
    );
    assert_invalid_key(
        protocol_err("clamped = [1, 3]", "clamped = [1, -3]"),
        "pair[0].clamped",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::LegOutOfRange { .. })),
        "leg number -3 is outside 1..6",
    );
    assert_invalid_key(
        measurement_err("clamped = [1, 2]", "clamped = [8, 2]"),
        "pair[0].clamped",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::LegOutOfRange { .. })),
        "leg number 8",
    );
    assert_invalid_key(
        protocol_err("driven = 4", "driven = 7"),
        "pair[0].driven",
        |p| matches!(p, KeyProblem::LegOutOfRange { .. }),
        "leg number 7 is outside 1..6",
    );
    assert_invalid_key(
        measurement_err("driven = 3", "driven = 0"),
        "pair[0].driven",
        |p| matches!(p, KeyProblem::LegOutOfRange { .. }),
        "leg number 0 is outside 1..6",
    );
}

#[test]
fn same_leg_twice() {
    assert_eq!(
        ClampedPair::new(4, 4).unwrap_err(),
        ModelError::SameLegTwice { leg: leg(4) }
    );
    assert_invalid_key(
        protocol_err("clamped = [1, 3]", "clamped = [3, 3]"),
        "pair[0].clamped",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::SameLegTwice { .. })),
        "pair clamps leg 3 twice",
    );
    assert_invalid_key(
        measurement_err("clamped = [1, 2]", "clamped = [2, 2]"),
        "pair[0].clamped",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::SameLegTwice { .. })),
        "twice",
    );
}

#[test]
fn driven_leg_clamped() {
    let g = hexapod();
    let pair = ClampedPair::new(1, 3).unwrap();
    let e = g.driven_angles(pair, leg(3), 500.0).unwrap_err();
    assert_eq!(e, ModelError::DrivenLegClamped { leg: leg(3), pair });
    assert_invalid_key(
        protocol_err("driven = 4", "driven = 3"),
        "pair[0].driven",
        |p| matches!(p, KeyProblem::DrivenLegClamped { .. }),
        "leg 3 is clamped",
    );
    assert_invalid_key(
        measurement_err("driven = 3", "driven = 1"),
        "pair[0].driven",
        |p| matches!(p, KeyProblem::DrivenLegClamped { .. }),
        "leg 1 is clamped",
    );
}

#[test]
fn unreachable_driven_length() {
    let g = hexapod();
    let pair = ClampedPair::new(1, 3).unwrap();
    let [min, max] = g.leg_sinusoid(pair, leg(4)).length_range();
    for length in [max + 1.0, min - 1.0] {
        let e = g.driven_angles(pair, leg(4), length).unwrap_err();
        assert!(
            matches!(e, ModelError::Unreachable { leg: l, pair: p, .. } if l == leg(4) && p == pair),
            "{e:?}"
        );
    }
    // in a protocol, simulation names the length
    let protocol = parse_protocol(&PROTOCOL.replace("610.0]", &format!("{}]", max + 1.0))).unwrap();
    assert_invalid_key(
        simulate(&g, &protocol).unwrap_err(),
        "pair[0].lengths[1]",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::Unreachable { .. })),
        "leg 4 cannot reach",
    );
}

#[test]
fn zero_and_repeated_angles_are_refused_in_protocols() {
    let angles = |a: &str| parse_protocol(&format!("[[pair]]\nclamped = [1, 2]\nangles = {a}\n"));
    assert_invalid_key(
        angles("[-40.0, 0.0, 20.0]").unwrap_err(),
        "pair[0].angles[1]",
        |p| {
            matches!(
                p,
                KeyProblem::AngleAtHome { .. } | KeyProblem::PoseAtHome { .. }
            )
        },
        "home pose",
    );
    assert_invalid_key(
        angles("[-40.0, -0.0]").unwrap_err(),
        "pair[0].angles[1]",
        |p| {
            matches!(
                p,
                KeyProblem::AngleAtHome { .. } | KeyProblem::PoseAtHome { .. }
            )
        },
        "home pose",
    );
    assert_invalid_key(
        angles("[5e-7, 20.0]").unwrap_err(),
        "pair[0].angles[0]",
        |p| {
            matches!(
                p,
                KeyProblem::AngleAtHome { .. } | KeyProblem::PoseAtHome { .. }
            )
        },
        "home pose",
    );
    assert_invalid_key(
        angles("[10.0, 20.0, 10.0]").unwrap_err(),
        "pair[0].angles[2]",
        |p| {
            matches!(
                p,
                KeyProblem::AngleRepeats { .. } | KeyProblem::PoseRepeats { .. }
            )
        },
        "the same pose as pair[0].angles[0] = 10°",
    );
    assert_invalid_key(
        angles("[10.0, 10.0000005]").unwrap_err(),
        "pair[0].angles[1]",
        |p| {
            matches!(
                p,
                KeyProblem::AngleRepeats { .. } | KeyProblem::PoseRepeats { .. }
            )
        },
        "same pose",
    );
    // a half turn either way is one pose
    assert_invalid_key(
        angles("[180.0, 20.0, -180.0]").unwrap_err(),
        "pair[0].angles[2]",
        |p| {
            matches!(
                p,
                KeyProblem::AngleRepeats { .. } | KeyProblem::PoseRepeats { .. }
            )
        },
        "modulo 360",
    );
    // just outside the tolerance is fine, and so is the same angle in another pair
    angles("[2e-6, 10.0, 10.000002]").unwrap();
    parse_protocol(
        "[[pair]]\nclamped = [1, 2]\nangles = [10]\n[[pair]]\nclamped = [1, 3]\nangles = [10]\n",
    )
    .unwrap();
    // as hints of driven lengths, angles are not poses: 0 means "the angle nearer home"
    parse_protocol(
        "[[pair]]\nclamped = [1, 3]\ndriven = 4\nlengths = [600.0, 610.0]\nangles = [0.0, 0.0]\n",
    )
    .unwrap();
}

#[test]
fn zero_and_repeated_poses_are_refused_by_simulate() {
    let g = hexapod();
    let pair = ClampedPair::new(1, 3).unwrap();
    let home = g.home_lengths()[3];
    let l = g.pair_leg_lengths(pair, 0.3)[3];
    let driven = |lengths: Vec<f64>, hints: Option<Vec<f64>>| Protocol {
        noise: Noise::Uniform { amplitude: 0.001 },
        seed: 1,
        record: platform_model::Record::Lengths,
        pairs: vec![ProtocolPair {
            pair,
            motion: Motion::Driven {
                leg: leg(4),
                lengths,
                hints,
            },
        }],
    };
    // the home length resolves to the home pose (the smaller |θ| of its two angles)
    assert_invalid_key(
        simulate(&g, &driven(vec![l, home], None)).unwrap_err(),
        "pair[0].lengths[1]",
        |p| {
            matches!(
                p,
                KeyProblem::PoseAtHome {
                    pose: PoseSpec::Driven { .. },
                    ..
                } | KeyProblem::PoseRepeats {
                    pose: PoseSpec::Driven { .. },
                    ..
                }
            )
        },
        "of leg 4 gives the angle",
    );
    // the same length twice, or two lengths resolving to the same angle
    let e = simulate(&g, &driven(vec![l, 600.0, l], None)).unwrap_err();
    assert_invalid_key(
        e,
        "pair[0].lengths[2]",
        |p| {
            matches!(
                p,
                KeyProblem::AngleRepeats { .. } | KeyProblem::PoseRepeats { .. }
            )
        },
        "the same pose as pair[0].lengths[0]",
    );
    // the home length with a hint towards its other angle is a valid pose
    let [t1, t2] = g.driven_angles(pair, leg(4), home).unwrap();
    let far = if t1.abs() > t2.abs() { t1 } else { t2 };
    assert!(far.abs() > 0.01, "{t1} {t2}");
    let sim = simulate(&g, &driven(vec![l, home], Some(vec![0.3, far]))).unwrap();
    let text = write_measurements(&sim.measurements, &[]);
    parse_measurements(&text).unwrap();
    // angles built in code are checked too
    let angles = |a: Vec<f64>| Protocol {
        noise: Noise::None,
        seed: 0,
        record: platform_model::Record::Lengths,
        pairs: vec![
            ProtocolPair {
                pair,
                motion: Motion::Angles(vec![0.5]),
            },
            ProtocolPair {
                pair,
                motion: Motion::Angles(a),
            },
        ],
    };
    assert_invalid_key(
        simulate(&g, &angles(vec![0.2, 0.0])).unwrap_err(),
        "pair[1].angles[1]",
        |p| {
            matches!(
                p,
                KeyProblem::AngleAtHome { .. } | KeyProblem::PoseAtHome { .. }
            )
        },
        "home pose",
    );
    assert_invalid_key(
        simulate(&g, &angles(vec![0.2, 0.2 + 1e-10])).unwrap_err(),
        "pair[1].angles[1]",
        |p| {
            matches!(
                p,
                KeyProblem::AngleRepeats { .. } | KeyProblem::PoseRepeats { .. }
            )
        },
        "the same pose as pair[1].angles[0]",
    );
    assert_invalid_key(
        simulate(&g, &angles(vec![0.2, 0.2 + std::f64::consts::TAU])).unwrap_err(),
        "pair[1].angles[1]",
        |p| {
            matches!(
                p,
                KeyProblem::AngleRepeats { .. } | KeyProblem::PoseRepeats { .. }
            )
        },
        "same pose",
    );
    simulate(&g, &angles(vec![0.2, 0.3])).unwrap();
}

#[test]
fn out_of_stroke_errors_name_the_pose_key() {
    let g = hexapod();
    let home = g.home_lengths()[0];
    let g = g.with_stroke([home - 5.0, home + 5.0]).unwrap();
    let p = parse_protocol("[[pair]]\nclamped = [1, 2]\nangles = [0.5, -40.0]\n").unwrap();
    assert_invalid_key(
        simulate(&g, &p).unwrap_err(),
        "pair[0].angles[1]",
        |p| matches!(p, KeyProblem::OutsideStroke { .. }),
        "outside the stroke",
    );
    let pair = ClampedPair::new(1, 3).unwrap();
    let within = g.pair_leg_lengths(pair, 0.01)[3];
    let outside = g.pair_leg_lengths(pair, 0.7)[3];
    let text = format!(
        "[[pair]]\nclamped = [1, 2]\nangles = [1.0]\n[[pair]]\nclamped = [1, 3]\ndriven = 4\nlengths = [{within:?}, {outside:?}]\nangles = [0.5, 40]\n"
    );
    let p = parse_protocol(&text).unwrap();
    assert_invalid_key(
        simulate(&g, &p).unwrap_err(),
        "pair[1].lengths[1]",
        |p| matches!(p, KeyProblem::OutsideStroke { .. }),
        "outside the stroke",
    );
}
