//! proptest strategies for random non-degenerate platforms and protocols (feature
//! `proptest-support`), so that solvers built on this crate can plant a known geometry and check
//! it is recovered.

use nalgebra::{Unit, Vector3};
use proptest::prelude::*;

use crate::files::protocol::{Motion, Noise, Protocol, ProtocolPair, Record};
use crate::geometry::Geometry;
use crate::pair::ClampedPair;
use crate::pose::Pose;
use crate::rotation::rodrigues;

/// A random 6-6 hexapod: base joints in three pairs on a circle of radius 200..500 mm, platform
/// joints in three pairs (offset by 60°) on a circle of 80..250 mm, every joint jittered by up to
/// ±8° along its circle and ±25 mm in height (so joints are not coplanar), home height 350..700
/// mm, home orientation tilted up to ±8° about a random axis and offset up to ±30 mm sideways.
///
/// Every generated geometry is valid (distinct points, non-collinear b₁ b₂ b₃).
pub fn arb_geometry() -> impl Strategy<Value = Geometry> {
    (
        200.0..500.0f64,
        80.0..250.0f64,
        8.0..40.0f64,
        10.0..50.0f64,
        prop::array::uniform6((-8.0..8.0f64, -25.0..25.0f64)),
        prop::array::uniform6((-8.0..8.0f64, -25.0..25.0f64)),
        350.0..700.0f64,
        (-1.0..1.0f64, -1.0..1.0f64, 0.2..1.0f64, -8.0..8.0f64),
        (-30.0..30.0f64, -30.0..30.0f64),
    )
        .prop_filter_map(
            "degenerate geometry",
            |(rb, rp, sb, sp, jb, jp, h, (ax, ay, az, tilt), (ox, oy))| {
                let base = std::array::from_fn(|i| {
                    let half = if i % 2 == 1 { 0.5 } else { -0.5 };
                    let ang = (120.0 * (i / 2) as f64 + half * sb + jb[i].0).to_radians();
                    Vector3::new(rb * ang.cos(), rb * ang.sin(), jb[i].1)
                });
                let platform = std::array::from_fn(|i| {
                    let half = if i % 2 == 1 { -0.5 } else { 0.5 };
                    let ang =
                        (120.0 * i.div_ceil(2) as f64 - 60.0 + half * sp + jp[i].0).to_radians();
                    Vector3::new(rp * ang.cos(), rp * ang.sin(), jp[i].1)
                });
                let axis = Unit::new_normalize(Vector3::new(ax, ay, az));
                let home = Pose::new(rodrigues(&axis, tilt.to_radians()), Vector3::new(ox, oy, h));
                Geometry::new("random", base, platform, home)
                    .ok()
                    .filter(|g| g.home_frame().is_ok())
            },
        )
}

/// Four well-spread pose angles (radians): two negative, two positive, between 10° and 75° in
/// magnitude and at least 10° apart.
pub fn arb_angles() -> impl Strategy<Value = Vec<f64>> {
    (40.0..75.0f64, 10.0..28.0f64, 10.0..28.0f64, 40.0..75.0f64).prop_map(|(a, b, c, d)| {
        vec![-a, -b, c, d]
            .into_iter()
            .map(f64::to_radians)
            .collect()
    })
}

/// The paper's protocol: pairs (1,2)..(1,5), four poses each from [`arb_angles`], no noise.
pub fn arb_protocol() -> impl Strategy<Value = Protocol> {
    prop::array::uniform4(arb_angles()).prop_map(|angles| Protocol {
        noise: Noise::None,
        seed: 0,
        record: Record::Lengths,
        pairs: angles
            .into_iter()
            .enumerate()
            .map(|(i, a)| ProtocolPair {
                pair: ClampedPair::new(1, i as i64 + 2).expect("legs 1..5 are valid"),
                motion: Motion::Angles(a),
            })
            .collect(),
    })
}

/// A random hexapod of [`arb_geometry`] with leg-sensor offsets: each the leg's home length less
/// a home reading of −60..60 mm (a sensor zeroed somewhere in the stroke).
pub fn arb_geometry_with_offsets() -> impl Strategy<Value = Geometry> {
    (arb_geometry(), prop::array::uniform6(-60.0..60.0f64)).prop_map(|(g, q)| {
        let l = g.home_lengths();
        g.with_offsets(std::array::from_fn(|i| l[i] - q[i]))
            .expect("finite offsets")
    })
}

/// The six pairs of the full model ((1,2)..(1,5), (2,3), (4,5)), four poses each from
/// [`arb_angles`], recording readings, no noise.
pub fn arb_full_protocol() -> impl Strategy<Value = Protocol> {
    prop::array::uniform6(arb_angles()).prop_map(|angles| Protocol {
        noise: Noise::None,
        seed: 0,
        record: Record::Readings,
        pairs: crate::fixtures::six_pairs()
            .into_iter()
            .zip(angles)
            .map(|(pair, a)| ProtocolPair {
                pair,
                motion: Motion::Angles(a),
            })
            .collect(),
    })
}
