//! platform-model: frame invariance, the home frame, file round trips, and every validation
//! error that a file or a constructor can produce.

use approx::assert_relative_eq;
use nalgebra::{Matrix3, Unit, Vector3};
use platform_model::strategies::{arb_angles, arb_geometry, arb_protocol};
use platform_model::{
    ClampedPair, Geometry, HomeFrame, KeyProblem, Measurements, ModelError, Motion, Noise,
    ParseOptions, Pose, PoseSpec, Protocol, ProtocolPair, SymmetricHexapod, builtin, load_robot,
    read_file, rodrigues, simulate, write_measurements, write_protocol,
};
use proptest::prelude::*;

use crate::support::{
    leg, parse_measurements, parse_measurements_with, parse_measurements_with_warnings,
    parse_protocol, parse_protocol_with_warnings, parse_robot, parse_robot_with_warnings,
    write_robot,
};

/// A rigid motion with any rotation and a translation of up to a metre.
fn arb_rigid() -> impl Strategy<Value = Pose> {
    (
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
        -3.1..3.1f64,
        prop::array::uniform3(-1000.0..1000.0f64),
    )
        .prop_filter_map("axis too short", |((x, y, z), angle, t)| {
            let v = Vector3::new(x, y, z);
            (v.norm() > 0.1)
                .then(|| Pose::new(rodrigues(&Unit::new_normalize(v), angle), Vector3::from(t)))
        })
}

/// The same robot described in other base and platform frames: `new = frame(old)`.
fn reframed(g: &Geometry, base_frame: &Pose, platform_frame: &Pose) -> Geometry {
    Geometry::new(
        "reframed",
        std::array::from_fn(|i| base_frame.apply(&g.base()[i])),
        std::array::from_fn(|i| platform_frame.apply(&g.platform()[i])),
        base_frame
            .compose(g.home())
            .compose(&platform_frame.inverse()),
    )
    .expect("a rigid change of frames keeps a geometry valid")
}

/// Pairs of the paper's protocol and two others, including one listed "backwards".
fn pairs() -> Vec<ClampedPair> {
    [(1, 2), (1, 3), (1, 4), (1, 5), (3, 6), (5, 2)]
        .into_iter()
        .map(|(p, k)| ClampedPair::new(p, k).unwrap())
        .collect()
}

fn assert_lengths_eq(a: &[f64; 6], b: &[f64; 6]) {
    for i in 0..6 {
        assert_relative_eq!(a[i], b[i], max_relative = 1e-10);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn leg_lengths_do_not_depend_on_the_frames(
        g in arb_geometry(),
        base_frame in arb_rigid(),
        platform_frame in arb_rigid(),
        angles in arb_angles(),
    ) {
        let moved = reframed(&g, &base_frame, &platform_frame);
        let home = g.in_home_frame().unwrap().to_geometry("home frame").unwrap();
        assert_lengths_eq(&moved.home_lengths(), &g.home_lengths());
        assert_lengths_eq(&home.home_lengths(), &g.home_lengths());
        for pair in pairs() {
            for &theta in &angles {
                let l = g.pair_leg_lengths(pair, theta);
                assert_lengths_eq(&moved.pair_leg_lengths(pair, theta), &l);
                assert_lengths_eq(&home.pair_leg_lengths(pair, theta), &l);
            }
        }
        // the home frame is intrinsic: both descriptions give the same home-frame coordinates
        let (a, b) = (g.in_home_frame().unwrap(), moved.in_home_frame().unwrap());
        for i in 0..6 {
            assert_relative_eq!(a.base[i], b.base[i], epsilon = 1e-8);
            assert_relative_eq!(a.platform[i], b.platform[i], epsilon = 1e-8);
        }
    }

    #[test]
    fn home_frame_round_trips_and_has_its_defining_shape(
        g in arb_geometry(),
        p in prop::array::uniform3(-2000.0..2000.0f64),
    ) {
        let f = g.home_frame().unwrap();
        let p = Vector3::from(p);
        assert_relative_eq!(f.to_home(&f.to_base(&p)), p, epsilon = 1e-9);
        assert_relative_eq!(f.to_base(&f.to_home(&p)), p, epsilon = 1e-9);
        assert_relative_eq!(f.axes.transpose() * f.axes, Matrix3::identity(), epsilon = 1e-12);
        assert_relative_eq!(f.axes.determinant(), 1.0, epsilon = 1e-12);
        let b = g.platform_in_base(g.home());
        let (b1, b2, b3) = (f.to_home(&b[0]), f.to_home(&b[1]), f.to_home(&b[2]));
        assert!(b1.norm() < 1e-9);
        assert!(b2.x > 0.0 && b2.y.abs() < 1e-9 && b2.z.abs() < 1e-9);
        assert!(b3.y > 0.0 && b3.z.abs() < 1e-9);
        let h = g.in_home_frame().unwrap();
        for (i, bi) in b.iter().enumerate() {
            assert_relative_eq!(f.to_base(&h.base[i]), g.base()[i], epsilon = 1e-9);
            assert_relative_eq!(f.to_base(&h.platform[i]), *bi, epsilon = 1e-9);
        }
    }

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

// ---------------------------------------------------------------------------------------------
// every validation error

fn hexapod() -> Geometry {
    SymmetricHexapod::default().build().unwrap()
}

fn rebuilt(
    edit: impl FnOnce(&mut [Vector3<f64>; 6], &mut [Vector3<f64>; 6], &mut Pose),
) -> Result<Geometry, ModelError> {
    let g = hexapod();
    let (mut base, mut platform, mut home) = (*g.base(), *g.platform(), *g.home());
    edit(&mut base, &mut platform, &mut home);
    Geometry::new("edited", base, platform, home)
}

const ROBOT: &str = r#"
name = "flat"
base = [[300,0,0],[150,260,0],[-150,260,0],[-300,0,0],[-150,-260,0],[150,-260,0]]
platform = [[100,50,0],[-10,110,0],[-90,60,0],[-90,-60,0],[-10,-110,0],[100,-50,0]]
[home]
position = [0, 0, 500]
"#;

fn robot_err(from: &str, to: &str) -> ModelError {
    let text = ROBOT.replace(from, to);
    assert_ne!(text, ROBOT, "the edit `{from}` applies");
    parse_robot(&text).expect_err("invalid robot")
}

const MEASUREMENTS: &str = "units = \"mm\"
home = [600.0, 601.0, 602.0, 603.0, 604.0, 605.0]
[[pair]]
clamped = [1, 2]
driven = 3
poses = [[600.0, 601.0, 610.0, 603.5, 604.5, 605.5], [600.0, 601.0, 590.0, 602.5, 603.5, 604.5]]
";

fn measurement_err(from: &str, to: &str) -> ModelError {
    let text = MEASUREMENTS.replace(from, to);
    assert_ne!(text, MEASUREMENTS, "the edit `{from}` applies");
    parse_measurements(&text).expect_err("invalid measurements")
}

const PROTOCOL: &str = "seed = 1
noise = { kind = \"uniform\", amplitude = 0.001 }
[[pair]]
clamped = [1, 3]
driven = 4
lengths = [600.0, 610.0]
";

fn protocol_err(from: &str, to: &str) -> ModelError {
    let text = PROTOCOL.replace(from, to);
    assert_ne!(text, PROTOCOL, "the edit `{from}` applies");
    parse_protocol(&text).expect_err("invalid protocol")
}

/// Asserts an `InvalidKey` error at `key` whose problem is the expected variant and whose message
/// (what the user reads) contains `fragment`.
#[track_caller]
fn assert_invalid_key(
    e: ModelError,
    key: &str,
    expected: impl Fn(&KeyProblem) -> bool,
    fragment: &str,
) {
    match &e {
        ModelError::InvalidKey { key: k, problem } => {
            assert_eq!(k, key, "{e}");
            assert!(expected(problem), "unexpected problem {problem:?}");
            assert!(problem.to_string().contains(fragment), "{e}");
        }
        other => panic!("expected InvalidKey at `{key}`, got {other:?}"),
    }
}

#[track_caller]
fn assert_missing_key(e: ModelError, key: &str) {
    assert!(
        matches!(&e, ModelError::MissingKey { key: k, .. } if k == key),
        "expected MissingKey at `{key}`, got {e:?}"
    );
}

/// Asserts a `MissingKey` error at exactly `key` whose hint contains `fragment`.
#[track_caller]
fn assert_missing_key_hint(e: ModelError, key: &str, fragment: &str) {
    match &e {
        ModelError::MissingKey {
            key: k,
            hint: Some(h),
        } => {
            assert_eq!(k, key, "{e}");
            assert!(h.contains(fragment), "{e}");
            assert!(
                e.to_string().starts_with(&format!("missing key `{key}`: ")),
                "{e}"
            );
        }
        other => panic!("expected MissingKey at `{key}` with a hint, got {other:?}"),
    }
}

#[test]
fn the_fixtures_are_valid() {
    parse_robot(ROBOT).unwrap();
    parse_measurements(MEASUREMENTS).unwrap();
    parse_protocol(PROTOCOL).unwrap();
    simulate(
        &parse_robot(ROBOT).unwrap(),
        &parse_protocol(PROTOCOL).unwrap(),
    )
    .unwrap();
}

#[test]
fn non_finite_numbers() {
    let e = rebuilt(|b, _, _| b[2].y = f64::NAN).unwrap_err();
    assert!(
        matches!(&e, ModelError::NonFinite { what, value } if what == "base[2][1]" && value.is_nan()),
        "{e:?}"
    );
    let e = rebuilt(|_, p, _| p[5].z = f64::INFINITY).unwrap_err();
    assert!(
        matches!(&e, ModelError::NonFinite { what, .. } if what == "platform[5][2]"),
        "{e:?}"
    );
    let e = rebuilt(|_, _, h| h.position.x = f64::NEG_INFINITY).unwrap_err();
    assert!(
        matches!(&e, ModelError::NonFinite { what, .. } if what == "home.position[0]"),
        "{e:?}"
    );
    let e = rebuilt(|_, _, h| h.rotation[(1, 2)] = f64::NAN).unwrap_err();
    assert!(
        matches!(&e, ModelError::NonFinite { what, .. } if what == "home.rotation[1][2]"),
        "{e:?}"
    );
    // in a file the key names the coordinate
    assert_invalid_key(
        robot_err("[-150,260,0],[-300", "[-150,nan,0],[-300"),
        "base[2][1]",
        |p| {
            matches!(
                p,
                KeyProblem::NotFinite { .. } | KeyProblem::LengthNotFinite { .. }
            )
        },
        "not a finite number",
    );
    assert_invalid_key(
        robot_err("position = [0, 0, 500]", "position = [0, inf, 500]"),
        "home.position[1]",
        |p| {
            matches!(
                p,
                KeyProblem::NotFinite { .. } | KeyProblem::LengthNotFinite { .. }
            )
        },
        "not a finite",
    );
}

#[test]
fn coincident_base_points() {
    let e = rebuilt(|b, _, _| b[3] = b[1]).unwrap_err();
    assert!(
        matches!(e, ModelError::CoincidentBase { first, second, .. } if first == leg(2) && second == leg(4)),
        "{e:?}"
    );
    assert_invalid_key(
        robot_err(
            "[150,260,0],[-150,260,0],[-300",
            "[150,260,0],[150,260,0],[-300",
        ),
        "base",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::CoincidentBase { .. })),
        "legs 2 and 3 coincide",
    );
}

#[test]
fn coincident_platform_points() {
    let e = rebuilt(|_, p, _| p[5] = p[0]).unwrap_err();
    assert!(
        matches!(e, ModelError::CoincidentPlatform { first, second, .. } if first == leg(1) && second == leg(6)),
        "{e:?}"
    );
    assert_invalid_key(
        robot_err("[-90,-60,0],[-10,-110,0]", "[-90,-60,0],[-90,-60,0]"),
        "platform",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::CoincidentPlatform { .. })),
        "legs 4 and 5 coincide",
    );
}

#[test]
fn zero_length_leg() {
    let e = rebuilt(|b, p, h| b[4] = h.apply(&p[4])).unwrap_err();
    assert!(
        matches!(e, ModelError::ZeroLengthLeg { leg: l, .. } if l == leg(5)),
        "{e:?}"
    );
    assert_invalid_key(
        robot_err("[[300,0,0],", "[[100,50,500],"),
        "home",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::ZeroLengthLeg { .. })),
        "leg 1 has zero length",
    );
}

#[test]
fn not_a_rotation() {
    let e = rebuilt(|_, _, h| h.rotation = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)))
        .unwrap_err();
    assert!(
        matches!(e, ModelError::NotARotation { det, .. } if det < 0.0),
        "{e:?}"
    );
    let e = rebuilt(|_, _, h| h.rotation *= 1.001).unwrap_err();
    assert!(
        matches!(e, ModelError::NotARotation { deviation, .. } if deviation > 1e-3),
        "{e:?}"
    );
    // typed to six digits, a rotation is accepted
    let c = 30f64.to_radians().cos();
    let ok = rebuilt(|_, _, h| {
        h.rotation = Matrix3::new(
            1.0,
            0.0,
            0.0,
            0.0,
            (c * 1e6).round() / 1e6,
            -0.5,
            0.0,
            0.5,
            (c * 1e6).round() / 1e6,
        )
    });
    assert!(ok.is_ok(), "{ok:?}");
    assert_invalid_key(
        robot_err(
            "position = [0, 0, 500]",
            "position = [0, 0, 500]\nrotation = [[0, 1, 0], [1, 0, 0], [0, 0, 1]]",
        ),
        "home.rotation",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::NotARotation { .. })),
        "not a rotation",
    );
}

#[test]
fn degenerate_home_frame() {
    let collinear = rebuilt(|_, p, _| p[2] = p[0] + (p[1] - p[0]) * 2.5).unwrap();
    assert_eq!(
        collinear.home_frame().unwrap_err(),
        ModelError::DegenerateHomeFrame
    );
    assert_eq!(
        collinear.in_home_frame().unwrap_err(),
        ModelError::DegenerateHomeFrame
    );
    let a = Vector3::new(1.0, 2.0, 3.0);
    assert_eq!(
        HomeFrame::from_points(&a, &a, &Vector3::x()).unwrap_err(),
        ModelError::DegenerateHomeFrame
    );
    assert_eq!(
        HomeFrame::from_points(&a, &(a * 2.0), &(a * 3.0)).unwrap_err(),
        ModelError::DegenerateHomeFrame
    );
}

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
fn home_outside_stroke() {
    let g = hexapod();
    let l = g.home_lengths()[0];
    let e = g.clone().with_stroke([l + 1.0, l + 100.0]).unwrap_err();
    assert!(
        matches!(e, ModelError::HomeOutsideStroke { leg: l, .. } if l == leg(1)),
        "{e:?}"
    );
    let e = g
        .reachable_interval(ClampedPair::new(1, 2).unwrap(), [0.0, l - 1.0])
        .unwrap_err();
    assert!(
        matches!(e, ModelError::HomeOutsideStroke { leg: l, .. } if l == leg(1)),
        "{e:?}"
    );
    let robot = format!("{ROBOT}\n[limits]\nleg_length = [100.0, 200.0]\n");
    assert_invalid_key(
        parse_robot(&robot).unwrap_err(),
        "limits.leg_length",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::HomeOutsideStroke { .. })),
        "at home, outside the stroke",
    );
}

#[test]
fn io_errors_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.toml");
    let missing = missing.to_str().unwrap();
    for e in [
        load_robot(missing).unwrap_err(),
        read_file(missing).unwrap_err(),
    ] {
        assert!(
            matches!(&e, ModelError::Io { path, .. } if path == missing),
            "{e:?}"
        );
        assert!(e.to_string().contains(missing));
    }
    let e = load_robot(dir.path().to_str().unwrap()).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }), "{e:?}");
}

#[test]
fn syntax_errors_name_the_line() {
    for e in [
        parse_robot("name = \"x\"\nbase = [[1, 2, 3]").unwrap_err(),
        parse_measurements("units = \"mm\"\nhome = [1, 2, 3, 4, 5, 6,]]").unwrap_err(),
        parse_protocol("seed = 1\n[[pair]\n").unwrap_err(),
    ] {
        assert!(
            matches!(&e, ModelError::Syntax { message, line: Some(2) } if message.contains("line 2")),
            "{e:?}"
        );
    }
    // a value of the wrong type is a syntax error too, with its line
    let e = parse_protocol("seed = 1\nnoise = \"loud\"\n").unwrap_err();
    assert!(
        matches!(&e, ModelError::Syntax { message, line: Some(2) } if message.contains("line 2")),
        "{e:?}"
    );
    let e = robot_err("name = \"flat\"", "name = 3");
    assert!(matches!(&e, ModelError::Syntax { .. }), "{e:?}");
}

#[test]
fn invalid_key_wrong_count() {
    assert_invalid_key(
        robot_err("[[300,0,0],", "[[300,0,0],[1,1,1],"),
        "base",
        |p| matches!(p, KeyProblem::WrongCount { .. }),
        "expected 6 points (one per leg), got 7",
    );
    assert_invalid_key(
        robot_err("[[100,50,0],", "[[100,50],"),
        "platform[0]",
        |p| matches!(p, KeyProblem::PointSize { got: 2 }),
        "a point has 3 coordinates, got 2",
    );
    assert_invalid_key(
        robot_err("position = [0, 0, 500]", "position = [0, 500]"),
        "home.position",
        |p| matches!(p, KeyProblem::PointSize { got: 2 }),
        "3 coordinates",
    );
    assert_invalid_key(
        robot_err(
            "position = [0, 0, 500]",
            "position = [0, 0, 500]\nrotation = [[1, 0, 0]]",
        ),
        "home.rotation",
        |p| matches!(p, KeyProblem::WrongCount { .. }),
        "expected 3 rows, got 1",
    );
    assert_invalid_key(
        measurement_err("home = [600.0, ", "home = ["),
        "home",
        |p| matches!(p, KeyProblem::WrongCount { .. }),
        "expected 6 leg lengths (legs 1..6), got 5",
    );
    assert_invalid_key(
        measurement_err(", 605.5]", "]"),
        "pair[0].poses[0]",
        |p| matches!(p, KeyProblem::WrongCount { .. }),
        "got 5",
    );
    assert_invalid_key(
        measurement_err("clamped = [1, 2]", "clamped = [1]"),
        "pair[0].clamped",
        |p| matches!(p, KeyProblem::PairSize { got: 1 }),
        "a pair clamps 2 legs, got 1",
    );
    assert_invalid_key(
        protocol_err("lengths = [600.0, 610.0]", "lengths = []"),
        "pair[0].lengths",
        |p| matches!(p, KeyProblem::Empty { .. }),
        "no lengths",
    );
    assert_invalid_key(
        protocol_err(
            "lengths = [600.0, 610.0]",
            "lengths = [600.0, 610.0]\nangles = [1.0, 2.0, 3.0]",
        ),
        "pair[0].angles",
        |p| matches!(p, KeyProblem::HintCount { .. }),
        "3 angles given as hints for 2 lengths",
    );
}

#[test]
fn invalid_key_negative_length() {
    let text = format!(
        "{MEASUREMENTS}\n[[pair]]\nclamped = [1, 3]\nposes = [[600.0, 611.0, 602.0, 613.0, 614.0, 615.0], [600.0, 591.0, 602.0, 593.0, 594.0, 595.0], [600.0, 612.0, 602.0, -3.0, 615.0, 616.0]]\n"
    );
    let e = parse_measurements(&text).unwrap_err();
    assert_eq!(
        e.to_string(),
        "key `pair[1].poses[2][3]`: length must be positive, got -3 mm (if the file holds sensor readings, which may be zero or negative, say so with quantity = \"reading\")"
    );
    assert_invalid_key(
        measurement_err("home = [600.0,", "home = [0.0,"),
        "home[0]",
        |p| matches!(p, KeyProblem::RecordedLengthNotPositive { .. }),
        "must be positive, got 0 mm",
    );
    assert_invalid_key(
        protocol_err("[600.0, 610.0]", "[600.0, -610.0]"),
        "pair[0].lengths[1]",
        |p| matches!(p, KeyProblem::LengthNotPositive { .. }),
        "must be positive",
    );
}

#[test]
fn invalid_key_absurd_length() {
    assert_invalid_key(
        measurement_err("604.5, 605.5]", "604.5, 605500.0]"),
        "pair[0].poses[0][5]",
        |p| matches!(p, KeyProblem::LengthTooLarge { .. }),
        "absurd length 605500 mm",
    );
    assert_invalid_key(
        measurement_err("601.0, 602.0", "601.0, inf"),
        "home[2]",
        |p| {
            matches!(
                p,
                KeyProblem::NotFinite { .. } | KeyProblem::LengthNotFinite { .. }
            )
        },
        "not a finite number",
    );
    assert_invalid_key(
        protocol_err("[600.0, 610.0]", "[6e6, 610.0]"),
        "pair[0].lengths[0]",
        |p| matches!(p, KeyProblem::LengthTooLarge { .. }),
        "absurd length",
    );
    assert_invalid_key(
        protocol_err("amplitude = 0.001", "amplitude = nan"),
        "noise.amplitude",
        |p| matches!(p, KeyProblem::NoiseParameter { .. }),
        "finite number >= 0",
    );
}

#[test]
fn invalid_key_unknown_units() {
    assert_invalid_key(
        measurement_err("units = \"mm\"", "units = \"in\""),
        "units",
        |p| matches!(p, KeyProblem::UnknownUnits { .. }),
        "unknown units \"in\"",
    );
    assert_invalid_key(
        robot_err("name = \"flat\"", "name = \"flat\"\nunits = \"m\""),
        "units",
        |p| matches!(p, KeyProblem::UnknownUnits { .. }),
        "only \"mm\" is supported",
    );
}

#[test]
fn invalid_key_clamp_slipped() {
    assert_invalid_key(
        measurement_err("[600.0, 601.0, 590.0", "[600.0, 601.02, 590.0"),
        "pair[0].poses[1][1]",
        |p| matches!(p, KeyProblem::ClampSlipped { .. }),
        "the clamp slipped",
    );
    // within the tolerance it is accepted, and the tolerance is a parameter
    let text = MEASUREMENTS.replace("[600.0, 601.0, 590.0", "[600.0, 601.005, 590.0");
    parse_measurements(&text).unwrap();
    let strict = ParseOptions {
        clamp_tolerance: 0.001,
        ..ParseOptions::default()
    };
    assert_invalid_key(
        parse_measurements_with(&text, &strict).unwrap_err(),
        "pair[0].poses[1][1]",
        |p| matches!(p, KeyProblem::ClampSlipped { .. }),
        "slipped",
    );
}

#[test]
fn invalid_key_identical_poses() {
    assert_invalid_key(
        measurement_err(
            "[600.0, 601.0, 590.0, 602.5, 603.5, 604.5]",
            "[600.0, 601.0, 610.0, 603.5, 604.5, 605.5]",
        ),
        "pair[0].poses[1]",
        |p| matches!(p, KeyProblem::PoseRepeatsPose { .. }),
        "identical to pose 0",
    );
    // identical pose measurements are still recognised when written by hand
    let g = hexapod();
    let pair = ClampedPair::new(1, 2).unwrap();
    let m = Measurements::lengths(
        g.home_lengths(),
        vec![platform_model::PairMeasurements {
            pair,
            driven: None,
            poses: [0.2, 0.4, 0.2]
                .iter()
                .map(|t| g.pair_leg_lengths(pair, *t))
                .collect(),
        }],
    );
    assert_invalid_key(
        parse_measurements(&write_measurements(&m, &[])).unwrap_err(),
        "pair[0].poses[2]",
        |p| matches!(p, KeyProblem::PoseRepeatsPose { .. }),
        "identical to pose 0",
    );
}

#[test]
fn invalid_key_pose_equal_to_home() {
    assert_invalid_key(
        measurement_err(
            "[600.0, 601.0, 590.0, 602.5, 603.5, 604.5]",
            "[600.0, 601.0, 602.0, 603.0, 604.0, 605.0]",
        ),
        "pair[0].poses[1]",
        |p| matches!(p, KeyProblem::PoseRepeatsHome),
        "pose repeats the home lengths",
    );
}

#[test]
fn invalid_key_other_values() {
    assert_invalid_key(
        protocol_err("seed = 1", "seed = -4"),
        "seed",
        |p| matches!(p, KeyProblem::Negative { .. }),
        "must be >= 0, got -4",
    );
    assert_invalid_key(
        protocol_err("kind = \"uniform\"", "kind = \"brown\""),
        "noise.kind",
        |p| matches!(p, KeyProblem::UnknownNoiseKind { .. }),
        "unknown noise kind",
    );
    assert_invalid_key(
        protocol_err(
            "driven = 4\nlengths = [600.0, 610.0]",
            "angles = [10.0, 190.0]",
        ),
        "pair[0].angles[1]",
        |p| matches!(p, KeyProblem::AngleOutOfRange { .. }),
        "[-180, 180], got 190",
    );
    assert_invalid_key(
        measurement_err(
            "poses = [[600.0, 601.0, 610.0, 603.5, 604.5, 605.5], [600.0, 601.0, 590.0, 602.5, 603.5, 604.5]]",
            "poses = []",
        ),
        "pair[0].poses",
        |p| matches!(p, KeyProblem::Empty { .. }),
        "no poses",
    );
    assert_invalid_key(
        robot_err(
            "position = [0, 0, 500]",
            "position = [0, 0, 500]\n[limits]\nleg_length = [9, 3]",
        ),
        "limits.leg_length",
        |p| matches!(p, KeyProblem::Invalid(e) if matches!(**e, ModelError::InvalidStroke { .. })),
        "0 <= min < max",
    );
    let e = hexapod().with_stroke([f64::NAN, 1000.0]).unwrap_err();
    assert!(matches!(&e, ModelError::InvalidStroke { .. }), "{e:?}");
}

#[test]
fn missing_keys() {
    assert_missing_key(robot_err("[home]\nposition = [0, 0, 500]", ""), "home");
    assert_missing_key(robot_err("position = [0, 0, 500]", ""), "home.position");
    assert_missing_key(parse_robot("").unwrap_err(), "base");
    assert_missing_key(robot_err("platform =", "platfrom ="), "platform");
    assert_missing_key(
        measurement_err("home = [600.0, 601.0, 602.0, 603.0, 604.0, 605.0]", ""),
        "home",
    );
    assert_missing_key(measurement_err("clamped = [1, 2]", ""), "pair[0].clamped");
    assert_missing_key(
        measurement_err(
            "poses = [[600.0, 601.0, 610.0, 603.5, 604.5, 605.5], [600.0, 601.0, 590.0, 602.5, 603.5, 604.5]]",
            "",
        ),
        "pair[0].poses",
    );
    // the key is the real path; the explanation is in the hint
    assert_missing_key_hint(
        parse_measurements("home = [600.0, 601.0, 602.0, 603.0, 604.0, 605.0]").unwrap_err(),
        "pair",
        "at least one [[pair]] block",
    );
    assert_missing_key_hint(
        parse_measurements("home = [600.0, 601.0, 602.0, 603.0, 604.0, 605.0]\npair = []")
            .unwrap_err(),
        "pair",
        "at least one [[pair]] block",
    );
    assert_missing_key_hint(
        protocol_err("lengths = [600.0, 610.0]", ""),
        "pair[0].lengths",
        "`driven` needs the commanded `lengths`",
    );
    assert_missing_key_hint(
        protocol_err("driven = 4", ""),
        "pair[0].driven",
        "`lengths` needs `driven`",
    );
    assert_missing_key_hint(
        protocol_err("driven = 4\nlengths = [600.0, 610.0]", ""),
        "pair[0].angles",
        "or `driven` and `lengths`",
    );
    assert_missing_key_hint(
        protocol_err(", amplitude = 0.001", ""),
        "noise.amplitude",
        "kind = \"uniform\" needs the half-width",
    );
    assert_missing_key_hint(
        protocol_err(
            "kind = \"uniform\", amplitude = 0.001",
            "kind = \"gaussian\"",
        ),
        "noise.sigma",
        "standard deviation",
    );
    assert_missing_key_hint(
        parse_protocol("seed = 3").unwrap_err(),
        "pair",
        "at least one [[pair]] block",
    );
    // no key path contains prose
    for e in [
        parse_protocol("seed = 3").unwrap_err(),
        protocol_err("driven = 4\nlengths = [600.0, 610.0]", ""),
        parse_measurements("home = [600.0, 601.0, 602.0, 603.0, 604.0, 605.0]").unwrap_err(),
    ] {
        let key = e.key().unwrap();
        assert!(!key.contains(' ') && !key.contains('('), "{key}");
    }
}

#[test]
fn noise_parameters_must_match_their_kind() {
    assert_invalid_key(
        protocol_err("kind = \"uniform\"", "kind = \"none\""),
        "noise.amplitude",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "`amplitude` is not used with kind = \"none\"",
    );
    assert_invalid_key(
        protocol_err(
            "kind = \"uniform\", amplitude = 0.001",
            "kind = \"none\", sigma = 0.001",
        ),
        "noise.sigma",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "`sigma` is not used with kind = \"none\"",
    );
    assert_invalid_key(
        protocol_err("kind = \"uniform\", amplitude = 0.001", "amplitude = 0.001"),
        "noise.amplitude",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "not used with no `kind`",
    );
    assert_invalid_key(
        protocol_err("amplitude = 0.001", "sigma = 0.001"),
        "noise.sigma",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "`sigma` is not used with kind = \"uniform\": Gaussian noise of standard deviation sigma needs kind = \"gaussian\"",
    );
    assert_invalid_key(
        protocol_err("amplitude = 0.001", "amplitude = 0.001, sigma = 0.002"),
        "noise.sigma",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "not used with kind = \"uniform\"",
    );
    assert_invalid_key(
        protocol_err(
            "kind = \"uniform\", amplitude = 0.001",
            "kind = \"gaussian\", sigma = 0.001, amplitude = 0.001",
        ),
        "noise.amplitude",
        |p| matches!(p, KeyProblem::StrayNoiseParameter { .. }),
        "`amplitude` is not used with kind = \"gaussian\"",
    );
    // the right combinations are accepted
    for (from, to, noise) in [
        (
            "kind = \"uniform\", amplitude = 0.001",
            "kind = \"none\"",
            Noise::None,
        ),
        (
            "kind = \"uniform\", amplitude = 0.001",
            "kind = \"gaussian\", sigma = 0.5",
            Noise::Gaussian { sigma: 0.5 },
        ),
        (
            "amplitude = 0.001",
            "amplitude = 0.25",
            Noise::Uniform { amplitude: 0.25 },
        ),
    ] {
        assert_eq!(
            parse_protocol(&PROTOCOL.replace(from, to)).unwrap().noise,
            noise
        );
    }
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

const TYPO_ROBOT: &str = r#"
name = "flat"
nmae = "typo"
base = [[300,0,0],[150,260,0],[-150,260,0],[-300,0,0],[-150,-260,0],[150,-260,0]]
platform = [[100,50,0],[-10,110,0],[-90,60,0],[-90,-60,0],[-10,-110,0],[100,-50,0]]
[home]
position = [0, 0, 500]
rotaton = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
[limit]
leg_length = [100.0, 900.0]
"#;

#[test]
fn unknown_keys_are_warnings_naming_path_and_known_keys() {
    let (g, warnings) = parse_robot_with_warnings(TYPO_ROBOT).unwrap();
    assert_eq!(g, parse_robot(TYPO_ROBOT).unwrap());
    assert_eq!(g.stroke(), None, "[limit] is not [limits]");
    assert_eq!(
        warnings,
        [
            "unknown key `home.rotaton` ignored (known: position, rotation)",
            "unknown key `limit` ignored (known: name, units, base, platform, home, limits, offsets, not_identified, provenance)",
            "unknown key `nmae` ignored (known: name, units, base, platform, home, limits, offsets, not_identified, provenance)",
        ]
    );
    let robot = format!(
        "{ROBOT}
[limits]
leg_length = [100.0, 900.0]
stroke = 3
"
    );
    assert_eq!(
        parse_robot_with_warnings(&robot).unwrap().1,
        ["unknown key `limits.stroke` ignored (known: leg_length)"]
    );

    let text = format!(
        "{MEASUREMENTS}comment = \"x\"\n[[pair]]\nclamped = [1, 3]\nposes = [[600.0, 611.0, 602.0, 613.0, 614.0, 615.0]]\npose = 1\n"
    );
    let (m, warnings) = parse_measurements_with_warnings(&text, &ParseOptions::default()).unwrap();
    assert_eq!(m, parse_measurements(&text).unwrap());
    assert_eq!(
        warnings,
        [
            "unknown key `pair[0].comment` ignored (known: clamped, driven, poses)",
            "unknown key `pair[1].pose` ignored (known: clamped, driven, poses)",
        ]
    );
    let text = MEASUREMENTS.replace("units", "unit");
    assert_eq!(
        parse_measurements_with_warnings(&text, &ParseOptions::default())
            .unwrap()
            .1,
        ["unknown key `unit` ignored (known: units, quantity, home, pair)"]
    );

    let text = PROTOCOL.replace("noise = { kind = \"uniform\", amplitude = 0.001 }", "nosie = { kind = \"uniform\", amplitude = 0.001 }\nnoise = { kind = \"uniform\", amplitude = 0.001, sigam = 2 }");
    let (p, warnings) = parse_protocol_with_warnings(&format!("{text}lenghts = [1.0]\n")).unwrap();
    assert_eq!(p.noise, Noise::Uniform { amplitude: 0.001 });
    assert_eq!(
        warnings,
        [
            "unknown key `noise.sigam` ignored (known: kind, amplitude, sigma)",
            "unknown key `nosie` ignored (known: units, noise, seed, record, pair)",
            "unknown key `pair[0].lenghts` ignored (known: clamped, angles, driven, lengths)",
        ]
    );
    // errors still win over warnings
    assert!(
        parse_protocol_with_warnings(
            "nosie = 1\nseed = -1\n[[pair]]\nclamped = [1, 2]\nangles = [3]\n"
        )
        .is_err()
    );
}

#[test]
fn known_files_give_no_warnings() {
    assert_eq!(
        parse_robot_with_warnings(ROBOT).unwrap().1,
        Vec::<String>::new()
    );
    assert_eq!(
        parse_protocol_with_warnings(PROTOCOL).unwrap().1,
        Vec::<String>::new()
    );
    let checks = ParseOptions::default();
    assert_eq!(
        parse_measurements_with_warnings(MEASUREMENTS, &checks)
            .unwrap()
            .1,
        Vec::<String>::new()
    );
    // everything the writers write is known
    let g = builtin("nategh-agheli-2009-measured")
        .unwrap()
        .with_stroke([400.0, 800.0])
        .unwrap();
    assert_eq!(
        parse_robot_with_warnings(&write_robot(&g, &["c"]))
            .unwrap()
            .1,
        Vec::<String>::new()
    );
    let p = parse_protocol("noise = { kind = \"gaussian\", sigma = 0.001 }\nseed = 2\n[[pair]]\nclamped = [1, 2]\nangles = [-40, 20]\n[[pair]]\nclamped = [1, 3]\ndriven = 4\nlengths = [600.0, 610.0]\nangles = [-10, 10]\n").unwrap();
    assert_eq!(
        parse_protocol_with_warnings(&write_protocol(&p, &["c"]))
            .unwrap()
            .1,
        Vec::<String>::new()
    );
    let m = simulate(&g, &p).unwrap().measurements;
    assert_eq!(
        parse_measurements_with_warnings(&write_measurements(&m, &["c"]), &checks)
            .unwrap()
            .1,
        Vec::<String>::new()
    );
    // and so is every good file of the corpus
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/good");
    for name in ["robot.toml", "robot-stroke.toml"] {
        assert_eq!(
            parse_robot_with_warnings(&read_file(data.join(name).to_str().unwrap()).unwrap())
                .unwrap()
                .1,
            Vec::<String>::new(),
            "{name}"
        );
    }
    assert_eq!(
        parse_protocol_with_warnings(
            &read_file(data.join("protocol.toml").to_str().unwrap()).unwrap()
        )
        .unwrap()
        .1,
        Vec::<String>::new()
    );
    assert_eq!(
        parse_measurements_with_warnings(
            &read_file(data.join("measurements.toml").to_str().unwrap()).unwrap(),
            &checks
        )
        .unwrap()
        .1,
        Vec::<String>::new()
    );
}

#[test]
fn unknown_builtin() {
    for e in [
        builtin("no-such-robot").unwrap_err(),
        load_robot("builtin:no-such-robot").unwrap_err(),
    ] {
        assert!(
            matches!(&e, ModelError::UnknownBuiltin { name, known } if name == "no-such-robot" && known.contains("nategh-agheli-2009")),
            "{e:?}"
        );
    }
    for b in platform_model::BUILTINS {
        assert_eq!(
            load_robot(&format!("builtin:{}", b.name)).unwrap().value,
            builtin(b.name).unwrap()
        );
    }
}
