//! The rough-nominal corpus: random robots, nominals 10–50 mm off per coordinate, the paper's
//! session (lengths), the full model (readings, six pairs) and a session whose pairs mostly do not
//! clamp leg 1, noise-free and at 1 µm. Per case: whether the calibration is accepted, whether its
//! best candidate is the planted truth, and the time it took.
//!
//! ```text
//! cargo run --release -p calib-solver --example rough_corpus -- [ROBOTS] [KINDS] [ERRORS] [STALL]
//! ```
//! KINDS is a comma list of `paper`, `six`, `noleg1` (default all), ERRORS a comma list of mm
//! (default 10,20,30,50), STALL the accepted steps after which stage 3 gives up a start still far
//! from any fit (`Stage3Options::stall_after_steps`, default 30).

use std::time::Instant;

use calib_solver::montecarlo::point_errors;
use calib_solver::{CalibrationOptions, calibrate};
use platform_model::fixtures::{perturbed, with_perturbed_offsets};
use platform_model::strategies::{arb_geometry, arb_geometry_with_offsets};
use platform_model::{ClampedPair, Geometry, Noise, Protocol, REFERENCE_ANGLES_DEG, simulate};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn robot(seed: u64, offsets: bool) -> Geometry {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &bytes),
    );
    if offsets {
        arb_geometry_with_offsets()
            .new_tree(&mut runner)
            .unwrap()
            .current()
    } else {
        arb_geometry().new_tree(&mut runner).unwrap().current()
    }
}

fn pairs(list: &[(i64, i64)]) -> Vec<ClampedPair> {
    list.iter()
        .map(|&(a, b)| ClampedPair::new(a, b).unwrap())
        .collect()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let robots: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let kinds: Vec<String> = args
        .next()
        .unwrap_or_else(|| "paper,six,noleg1".into())
        .split(',')
        .map(str::to_string)
        .collect();
    let errors: Vec<f64> = args
        .next()
        .unwrap_or_else(|| "10,20,30,50".into())
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    let stall: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(30);
    for kind in &kinds {
        let readings = kind != "paper";
        let list: Vec<ClampedPair> = match kind.as_str() {
            "paper" => pairs(&[(1, 2), (1, 3), (1, 4), (1, 5)]),
            "six" => Protocol::full_model_pairs(),
            _ => pairs(&[(1, 2), (2, 3), (4, 1), (5, 6), (3, 5)]),
        };
        for noise in [Noise::None, Noise::Uniform { amplitude: 0.001 }] {
            for &e in &errors {
                let (mut ok, mut first, mut refused, mut worst_t) = (0, 0, 0, 0.0f64);
                for r in 0..robots {
                    let truth = robot(r, readings);
                    let mut p = Protocol::with_angles(&list, &REFERENCE_ANGLES_DEG, noise, r);
                    if readings {
                        p = p.recording_readings();
                    }
                    let Ok(sim) = simulate(&truth, &p) else {
                        continue;
                    };
                    let mut nominal = perturbed(&truth, e, 1000 + r);
                    if readings {
                        nominal =
                            with_perturbed_offsets(&nominal, truth.offsets().unwrap(), e, 2000 + r);
                    }
                    let mut opts = CalibrationOptions {
                        nominal_error_mm: e,
                        ..Default::default()
                    };
                    opts.stage3.stall_after_steps = stall;
                    let t0 = Instant::now();
                    let res = calibrate(&nominal, &sim.measurements, &opts);
                    let dt = t0.elapsed().as_secs_f64();
                    worst_t = worst_t.max(dt);
                    let th = truth.in_home_frame().unwrap();
                    match res {
                        Ok(cal) => {
                            ok += 1;
                            let (_, _, mx) = point_errors(
                                &cal.best().geometry,
                                &th,
                                cal.model.identified_legs(),
                            );
                            let tol = if matches!(noise, Noise::None) {
                                1e-5
                            } else {
                                (10.0
                                    * cal.best_std().rms_base().max(cal.best_std().rms_platform()))
                                .max(1e-3)
                            };
                            if mx < tol {
                                first += 1;
                            } else {
                                eprintln!(
                                    "  {kind} {noise:?} e={e} robot {r}: best is {mx:.3} mm off (tol {tol:.3})"
                                );
                            }
                        }
                        Err(err) => {
                            refused += 1;
                            eprintln!("  {kind} {noise:?} e={e} robot {r}: refused: {err}");
                        }
                    }
                }
                println!(
                    "{kind:>7} {:>8} nominal ±{e:>4} mm: accepted {ok}/{robots}, truth first {first}, refused {refused}, slowest {worst_t:.3} s",
                    if matches!(noise, Noise::None) {
                        "exact"
                    } else {
                        "1 µm"
                    }
                );
            }
        }
    }
}
