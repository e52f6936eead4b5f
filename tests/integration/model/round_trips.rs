//! Every file format written and read back: robots, measurements, protocols, angles to the bit.

use super::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn robot_file_round_trips_exactly(g in arb_geometry(), below in 0.0..50.0f64, above in 0.1..50.0f64) {
        prop_assert_eq!(&parse_robot(&write_robot(&g, &["a comment"])).unwrap(), &g);
        let l = g.home_lengths();
        let min = l.iter().cloned().fold(f64::INFINITY, f64::min) - below;
        let max = l.iter().cloned().fold(0.0, f64::max) + above;
        let limited = g.with_stroke([min.max(0.0), max]).unwrap();
        prop_assert_eq!(&parse_robot(&write_robot(&limited, &[])).unwrap(), &limited);
    }

    #[test]
    fn measurement_file_round_trips_exactly(
        g in arb_geometry(),
        protocol in arb_protocol(),
        driven_angles in arb_angles(),
        amplitude in 0.0..0.01f64,
        seed in 0..u64::MAX / 2,
    ) {
        let mut protocol = Protocol { noise: Noise::Uniform { amplitude }, seed, ..protocol };
        let pair = ClampedPair::new(2, 6).unwrap();
        let lengths = driven_angles.iter().map(|t| g.pair_leg_lengths(pair, *t)[3]).collect();
        protocol.pairs.push(ProtocolPair {
            pair,
            motion: Motion::Driven { leg: leg(4), lengths, hints: Some(driven_angles.clone()) },
        });
        let m = simulate(&g, &protocol).unwrap().measurements;
        prop_assert_eq!(m.pairs[4].driven, Some(leg(4)));
        prop_assert_eq!(&parse_measurements(&write_measurements(&m, &["x", "y"])).unwrap(), &m);
    }

    #[test]
    fn protocol_file_round_trips(
        protocol in arb_protocol(),
        sigma in 0.0..0.01f64,
        seed in 0..u64::MAX / 2,
        lengths in prop::collection::vec(400.0..800.0f64, 1..6),
        hinted in any::<bool>(),
    ) {
        let mut protocol = Protocol { noise: Noise::Gaussian { sigma }, seed, ..protocol };
        let hints = hinted.then(|| lengths.iter().enumerate().map(|(i, _)| (i as f64 * 7.0 - 20.0).to_radians()).collect());
        protocol.pairs.push(ProtocolPair {
            pair: ClampedPair::new(4, 1).unwrap(),
            motion: Motion::Driven { leg: leg(3), lengths, hints },
        });
        // Angles are radians in memory and degrees in the file. Every angle here is the
        // to_radians() of an f64 degree value (as every angle read from a file is), so even the
        // angles come back bit-identical (-6° used to come back 1 ulp off).
        let back = parse_protocol(&write_protocol(&protocol, &["comment"])).unwrap();
        prop_assert_eq!(&back, &protocol);
        // and writing what was read gives the same file
        prop_assert_eq!(write_protocol(&back, &["comment"]), write_protocol(&protocol, &["comment"]));
    }

    #[test]
    fn protocol_angles_round_trip_bit_exactly_when_they_come_from_degrees(
        degrees in prop::collection::vec(prop_oneof![-180.0..180.0f64, (-180i32..=180).prop_map(f64::from)], 1..8),
    ) {
        let mut degrees = degrees;
        degrees.retain(|d| d.abs() >= 1e-3);
        degrees.sort_by(f64::total_cmp);
        degrees.dedup_by(|a, b| (*a - *b).abs() < 1e-3 || (a.abs() == 180.0 && b.abs() == 180.0));
        prop_assume!(!degrees.is_empty());
        let text = format!("[[pair]]\nclamped = [2, 5]\nangles = {degrees:?}\n");
        let p = parse_protocol(&text).unwrap();
        let back = parse_protocol(&write_protocol(&p, &[])).unwrap();
        prop_assert_eq!(&back, &p);
    }

    #[test]
    fn arbitrary_radians_come_back_within_one_ulp(theta in -3.0..3.0f64) {
        prop_assume!(theta.abs() > 1e-6);
        let p = Protocol {
            noise: Noise::None,
            seed: 0,
            record: platform_model::Record::Lengths,
            pairs: vec![ProtocolPair { pair: ClampedPair::new(1, 2).unwrap(), motion: Motion::Angles(vec![theta]) }],
        };
        let back = parse_protocol(&write_protocol(&p, &[])).unwrap();
        let Motion::Angles(a) = &back.pairs[0].motion else { panic!("motion kind changed") };
        let ulps = (a[0].to_bits() as i64 - theta.to_bits() as i64).abs();
        prop_assert!(ulps <= 1, "{theta:?} came back as {:?} ({ulps} ulps)", a[0]);
        // exact whenever some f64 degree value maps to theta
        let d = theta.to_degrees();
        let representable = (-8i64..=8).any(|k| f64::from_bits((d.to_bits() as i64 + k) as u64).to_radians() == theta);
        if representable {
            prop_assert_eq!(a[0].to_bits(), theta.to_bits());
        }
    }
}

#[test]
fn the_angle_that_used_to_lose_an_ulp_round_trips_and_is_written_as_typed() {
    let p = parse_protocol("[[pair]]\nclamped = [1, 2]\nangles = [-6.0, 20, 45.5]\n").unwrap();
    let text = write_protocol(&p, &[]);
    assert!(text.contains("angles = [-6.0, 20.0, 45.5]"), "{text}");
    assert_eq!(parse_protocol(&text).unwrap(), p);
    let p = parse_protocol(
        "[[pair]]\nclamped = [1, 3]\ndriven = 4\nlengths = [600.0]\nangles = [-6]\n",
    )
    .unwrap();
    assert_eq!(parse_protocol(&write_protocol(&p, &[])).unwrap(), p);
}
