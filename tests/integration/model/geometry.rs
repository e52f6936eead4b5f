//! A robot's geometry: what a constructor or a robot file refuses, each with its key.

use super::*;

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
