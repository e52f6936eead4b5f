//! platform-model: frame invariance, the home frame, file round trips, and every validation
//! error that a file or a constructor can produce, one module per topic (each `use super::*`:
//! the imports and the fixtures every validation test edits are here).

mod file_errors;
mod frames;
mod geometry;
mod poses;
mod round_trips;
mod warnings;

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
