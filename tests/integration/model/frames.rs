//! Frames: leg lengths do not depend on the base and platform frames, and the home frame is
//! intrinsic and has its defining shape.

use super::*;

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
}
