//! Forward kinematics benchmarks: every assembly mode of Dietmaier's platform (elimination, the
//! default; homotopy), of a planar design (the planar template), and tracking Newton.
//!
//! `cargo bench -p forward-kinematics --bench fk`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use forward_kinematics::{
    Method, Route, SolveOptions, TrackOptions, dietmaier_1998, solve_all, track,
};
use nalgebra::{Unit, Vector3};
use platform_model::{Pose, builtin};

fn bench(c: &mut Criterion) {
    let (g, lengths) = dietmaier_1998();
    for (name, method, route) in [
        (
            "all 40 modes, Dietmaier (elimination)",
            Method::Auto,
            Route::Elimination,
        ),
        (
            "all 40 modes, Dietmaier (homotopy)",
            Method::Homotopy,
            Route::Homotopy,
        ),
    ] {
        let opts = SolveOptions {
            method,
            ..SolveOptions::default()
        };
        let all = solve_all(&g, &lengths, &opts).unwrap();
        assert_eq!(all.real().count(), 40);
        assert_eq!(all.route, route);
        c.bench_function(name, |b| {
            b.iter(|| solve_all(black_box(&g), black_box(&lengths), &opts).unwrap())
        });
    }
    // a planar design without symmetry: the nominal built-in robot with its joints moved
    // within their planes
    let g0 = builtin("nategh-agheli-2009").unwrap();
    let jiggle = |p: &Vector3<f64>, i: usize, s: f64| {
        p + Vector3::new(
            10.0 * (s * i as f64).sin(),
            10.0 * (1.3 * s * i as f64).cos(),
            0.0,
        )
    };
    let planar = platform_model::Geometry::new(
        "planar",
        std::array::from_fn(|i| jiggle(&g0.base()[i], i, 1.7)),
        std::array::from_fn(|i| jiggle(&g0.platform()[i], i, 0.7)),
        *g0.home(),
    )
    .unwrap();
    let pl = planar.leg_lengths(&planar.home().rotated_about(
        &Vector3::new(20.0, 0.0, 500.0),
        &Unit::new_normalize(Vector3::new(0.3, -0.2, 1.0)),
        0.15,
    ));
    let opts = SolveOptions::default();
    let all = solve_all(&planar, &pl, &opts).unwrap();
    assert_eq!(all.route, Route::Elimination, "{:?}", all.elimination_note);
    c.bench_function("all 40 modes, planar design (elimination)", |b| {
        b.iter(|| solve_all(black_box(&planar), black_box(&pl), &opts).unwrap())
    });

    let robot = builtin("nategh-agheli-2009-measured").unwrap();
    let axis = Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5));
    let target = robot
        .home()
        .rotated_about(&Vector3::new(10.0, 5.0, 540.0), &axis, 0.12);
    let lengths = robot.leg_lengths(&target);
    let topts = TrackOptions::default();
    // a controller step: the previous pose 0.1 mm / 0.1° away
    let near = target.rotated_about(&target.position, &Vector3::z_axis(), 0.1f64.to_radians());
    let near = Pose::new(near.rotation, near.position + Vector3::new(0.1, 0.0, 0.0));
    c.bench_function("tracking Newton, 0.1 mm / 0.1° start", |b| {
        b.iter(|| {
            track(
                black_box(&robot),
                black_box(&lengths),
                black_box(&near),
                &topts,
            )
            .unwrap()
        })
    });
    let far = target.rotated_about(&target.position, &Vector3::x_axis(), 5f64.to_radians());
    let far = Pose::new(far.rotation, far.position + Vector3::new(0.0, 5.0, 0.0));
    c.bench_function("tracking Newton, 5 mm / 5° start", |b| {
        b.iter(|| {
            track(
                black_box(&robot),
                black_box(&lengths),
                black_box(&far),
                &topts,
            )
            .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
