//! Shared test data (also included by `examples/stress.rs`).
#![allow(dead_code)]

use nalgebra::{Unit, Vector3};
use platform_model::{Geometry, ModelError, Pose, rodrigues};
use rand::Rng;

/// Dietmaier's platform and its lengths (the library's reference data).
pub fn dietmaier() -> (Geometry, [f64; 6]) {
    forward_kinematics::dietmaier_1998()
}

/// A random 6-6 platform of the stress example: base joints on a 300 mm circle, platform joints on
/// a 150 mm circle, angles, radii and heights jittered, and a random pose near 500 mm height
/// tilted up to 25°. Draws the same numbers whether or not the geometry is valid.
pub fn random_platform(rng: &mut impl Rng) -> (Result<Geometry, ModelError>, Pose) {
    let mut pt = |r: f64, k: usize| {
        let a = (60.0 * k as f64 + rng.random_range(-25.0..25.0f64)).to_radians();
        let rr = r * rng.random_range(0.8..1.2);
        Vector3::new(rr * a.cos(), rr * a.sin(), rng.random_range(-30.0..30.0))
    };
    let base = std::array::from_fn(|k| pt(300.0, k));
    let platform = std::array::from_fn(|k| pt(150.0, k));
    let axis = Unit::new_normalize(Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    ));
    let rot = rodrigues(&axis, rng.random_range(-25.0..25.0f64).to_radians());
    let pos = Vector3::new(
        rng.random_range(-50.0..50.0),
        rng.random_range(-50.0..50.0),
        rng.random_range(400.0..600.0),
    );
    let pose = Pose::new(rot, pos);
    (Geometry::new("random", base, platform, pose), pose)
}
