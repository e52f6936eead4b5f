//! How rough may the nominal be? For nominal errors of 5..30 mm per coordinate (seeded, uniform)
//! on the built-in robot, calibrates the paper's protocol (absolute lengths) and the full model
//! (readings, six pairs) at 1 µm and reports, per error level, how often the best candidate is
//! the truth (within 1 mm after rigid alignment), how often the truth is among the candidates,
//! and the worst error of the best.
//!
//! ```text
//! cargo run --release -p calib-solver --example rough_nominals -- [SEEDS]
//! ```

use calib_solver::{CalibrationOptions, calibrate};
use nalgebra::Vector3;
use platform_model::fixtures::{
    builtin_robot, paper_protocol, perturbed, six_pair_protocol, with_perturbed_offsets,
};
use platform_model::{HomeGeometry, Noise, REFERENCE_ANGLES_DEG, simulate};

fn aligned_error(a: &HomeGeometry, b: &HomeGeometry, with_a1: bool) -> f64 {
    let mut p = Vec::new();
    let mut q = Vec::new();
    for j in 0..6 {
        if j > 0 || with_a1 {
            p.push(a.base[j]);
            q.push(b.base[j]);
        }
        p.push(a.platform[j]);
        q.push(b.platform[j]);
    }
    let fit = platform_model::kabsch(&p, &q).unwrap();
    p.iter()
        .zip(&q)
        .map(|(x, y): (&Vector3<f64>, &Vector3<f64>)| (fit.apply(x) - y).norm())
        .fold(0.0, f64::max)
}

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let (truth, nominal) = builtin_robot();
    let th = truth.in_home_frame().unwrap();
    for (label, readings) in [("paper, lengths", false), ("six pairs, readings", true)] {
        let protocol = if readings {
            six_pair_protocol(
                &REFERENCE_ANGLES_DEG,
                Noise::Uniform { amplitude: 0.001 },
                1,
            )
        } else {
            paper_protocol(Noise::Uniform { amplitude: 0.001 }, 1)
        };
        let m = simulate(&truth, &protocol).unwrap().measurements;
        for e in [5.0, 10.0, 20.0, 30.0] {
            let (mut first, mut among, mut worst, mut failed) = (0, 0, 0.0f64, 0);
            for seed in 0..seeds {
                let mut n = perturbed(&nominal, e, seed);
                if readings {
                    n = with_perturbed_offsets(&n, nominal.offsets().unwrap(), e, seed + 1000);
                }
                match calibrate(&n, &m, &CalibrationOptions::default()) {
                    Ok(cal) => {
                        let a1 = cal
                            .model
                            .identified_legs()
                            .contains(platform_model::Leg::ONE);
                        let errs: Vec<f64> = cal
                            .candidates
                            .iter()
                            .map(|c| aligned_error(&c.geometry, &th, a1))
                            .collect();
                        if errs[0] < 1.0 {
                            first += 1;
                        } else {
                            eprintln!("  {label} e={e} seed={seed}: best {:.1} mm off", errs[0]);
                        }
                        if errs.iter().any(|x| *x < 1.0) {
                            among += 1;
                        }
                        worst = worst.max(errs[0]);
                    }
                    Err(err) => {
                        failed += 1;
                        eprintln!("  {label} e={e} seed={seed}: {err}");
                    }
                }
            }
            println!(
                "{label:>20}  nominal ±{e:>4} mm: truth first {first}/{seeds}, among candidates {among}/{seeds}, refused {failed}, worst best {worst:.3} mm"
            );
        }
    }
}
