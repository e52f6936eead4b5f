//! The cost of a calibration against the number of poses, with a good and with a rough nominal.
//!
//! ```text
//! /usr/bin/time -v cargo run --release -p calib-solver --example scale -- POSES [NOMINAL_MM] [SEED]
//! ```
//!
//! The paper's pairs (1,2)..(1,5) on the built-in robot (truth `nategh-agheli-2009-measured`),
//! POSES/4 poses per pair evenly spread over −65°..65° (home excluded), 1 µm uniform noise
//! (seed 7). The nominal is the built-in design `nategh-agheli-2009` (NOMINAL_MM = 0, the
//! default), or the truth with every coordinate moved by up to ±NOMINAL_MM (seeded by SEED), stated
//! as the nominal's error. Prints the time of `calibrate` alone (the simulation excluded), whether
//! the calibration is accepted, how far its best candidate is from the truth, and the work done;
//! `/usr/bin/time -v` adds the peak memory (maximum resident set size) of the whole run.

use std::time::Instant;

use calib_solver::montecarlo::point_errors;
use calib_solver::{CalibrationOptions, calibrate_unchecked};
use platform_model::fixtures::{builtin_robot, perturbed};
use platform_model::{ClampedPair, Motion, Noise, Protocol, ProtocolPair, Record, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let poses: usize = args
        .next()
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(10_000);
    let rough: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(0.0);
    let seed: u64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1);
    let (truth, design) = builtin_robot();
    let per_pair = (poses / 4).max(4);
    let angles: Vec<f64> = (0..per_pair)
        .map(|i| (-65.0 + 130.0 * (i as f64 + 0.5) / per_pair as f64).to_radians())
        .collect();
    let protocol = Protocol {
        noise: Noise::Uniform { amplitude: 0.001 },
        seed: 7,
        record: Record::Lengths,
        pairs: (2..=5)
            .map(|k| ProtocolPair {
                pair: ClampedPair::new(1, k).expect("legs 1..5"),
                motion: Motion::Angles(angles.clone()),
            })
            .collect(),
    };
    let m = simulate(&truth, &protocol)?.measurements;
    let (nominal, opts) = if rough > 0.0 {
        (
            perturbed(&truth, rough, seed),
            CalibrationOptions {
                nominal_error_mm: rough,
                ..Default::default()
            },
        )
    } else {
        (design, CalibrationOptions::default())
    };
    let t0 = Instant::now();
    let cal = calibrate_unchecked(&nominal, &m, &opts)?;
    let dt = t0.elapsed();
    let th = truth.in_home_frame()?;
    let (_, _, err) = point_errors(&cal.best().geometry, &th, cal.model.identified_legs());
    println!(
        "{} poses, nominal {}: calibrate {:.3} s (stage 1 {:.3} s, stage 2 {:.3} s, stage 3 {:.3} s, rest {:.3} s); {}; best {:.3} mm from the truth (largest point error), σ {:.3} mm; {} candidates, {} branches",
        4 * per_pair,
        if rough > 0.0 {
            format!("±{rough} mm")
        } else {
            "design".to_string()
        },
        dt.as_secs_f64(),
        cal.timings.stage1.as_secs_f64(),
        cal.timings.stage2.as_secs_f64(),
        cal.timings.stage3.as_secs_f64(),
        cal.timings.ranking.as_secs_f64(),
        match cal.check() {
            Ok(()) => "accepted".to_string(),
            Err(e) => format!("refused: {e}"),
        },
        err,
        cal.best_std().rms_base().max(cal.best_std().rms_platform()),
        cal.candidates.len(),
        cal.branches.len(),
    );
    Ok(())
}
