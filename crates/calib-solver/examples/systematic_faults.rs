//! Detection and false-alarm rates of the systematic-fault tests (`calib_solver::systematic`):
//! sessions of the full-model protocol (six pairs, sensor readings, 1 µm uniform noise) on the
//! measured robot, calibrated from the paper's nominal with σ estimated, with and without
//! `reject_outliers`; a fault of each kind planted by `platform_model::simulate_with_faults`.
//!
//! ```text
//! cargo run --release -p calib-solver --example systematic_faults [SEEDS]
//! PAPER=1 cargo run --release -p calib-solver --example systematic_faults [SEEDS]
//! ```
//!
//! (`PAPER=1`: the paper's protocol instead, pairs (1,2)..(1,5) recording lengths; the drifts
//! are then per pose of its 16; `SHOW=1` prints every refusal.)
//!
//! For each case: how many sessions were refused, how many of them named the planted cause and
//! leg, how many were accepted (exit 0), and the worst point error of an accepted one in units of
//! its own printed σ.

use calib_solver::systematic::Cause;
use calib_solver::{CalibrationOptions, SolveError, calibrate_unchecked};
use platform_model::{
    Fault, Faults, Leg, LegSet, Noise, Protocol, REFERENCE_ANGLES_DEG, SessionPoint, builtin,
    simulate_with_faults,
};

struct Case {
    name: &'static str,
    faults: Vec<Fault>,
    /// The cause and legs a refusal must name (`None`: no systematic fault).
    expect: Option<(Cause, LegSet)>,
    /// An isolated gross error added to one reading: (block, pose, leg, mm).
    outlier: Option<(usize, usize, usize, f64)>,
}

fn leg(n: i64) -> Leg {
    Leg::from_number(n).expect("a leg number")
}

fn cases() -> Vec<Case> {
    let one = |n| LegSet::of(&[leg(n)]);
    vec![
        Case {
            name: "no fault",
            faults: vec![],
            expect: None,
            outlier: None,
        },
        Case {
            name: "isolated outlier 0.05 mm, leg 5 at pose 3 of block 2",
            faults: vec![],
            expect: None,
            outlier: Some((1, 2, 4, 0.05)),
        },
        Case {
            name: "re-homing 0.1 mm, leg 4 from pair block 3",
            faults: vec![Fault::Rehome {
                leg: leg(4),
                from: SessionPoint { block: 2, pose: 0 },
                size_mm: 0.1,
            }],
            outlier: None,
            expect: Some((Cause::Rehome, one(4))),
        },
        Case {
            name: "re-homing 0.01 mm, leg 2 from pose 3 of block 4",
            faults: vec![Fault::Rehome {
                leg: leg(2),
                from: SessionPoint { block: 3, pose: 2 },
                size_mm: 0.01,
            }],
            outlier: None,
            expect: Some((Cause::Rehome, one(2))),
        },
        Case {
            name: "scale 0.1 %, leg 2",
            faults: vec![Fault::Scale {
                leg: leg(2),
                error: 1e-3,
            }],
            outlier: None,
            expect: Some((Cause::Scale, one(2))),
        },
        Case {
            name: "backlash 0.02 mm, leg 3",
            faults: vec![Fault::Backlash {
                legs: one(3),
                size_mm: 0.02,
            }],
            outlier: None,
            expect: Some((Cause::Backlash, one(3))),
        },
        Case {
            name: "backlash 0.02 mm, every leg",
            faults: vec![Fault::Backlash {
                legs: LegSet::ALL,
                size_mm: 0.02,
            }],
            outlier: None,
            expect: Some((Cause::Backlash, LegSet::ALL)),
        },
        Case {
            name: "drift 0.03 mm over the session, every leg",
            faults: vec![Fault::Drift {
                legs: LegSet::ALL,
                mm_per_pose: 0.03 / 24.0,
            }],
            outlier: None,
            expect: Some((Cause::Drift, LegSet::ALL)),
        },
        Case {
            name: "drift 0.03 mm over the session, leg 5",
            faults: vec![Fault::Drift {
                legs: one(5),
                mm_per_pose: 0.03 / 24.0,
            }],
            outlier: None,
            expect: Some((Cause::Drift, one(5))),
        },
        Case {
            name: "temperature step 0.02 mm, every leg from block 4",
            faults: vec![Fault::TemperatureStep {
                legs: LegSet::ALL,
                from: SessionPoint { block: 3, pose: 0 },
                size_mm: 0.02,
            }],
            outlier: None,
            expect: Some((Cause::CommonStep, LegSet::ALL)),
        },
    ]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seeds: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(10);
    let truth = builtin("nategh-agheli-2009-measured")?;
    let nominal = builtin("nategh-agheli-2009")?;
    let truth_h = truth.in_home_frame()?;
    let paper = std::env::var_os("PAPER").is_some();
    println!(
        "{} protocol, {seeds} seeds",
        if paper {
            "paper (4 pairs (1,k), lengths)"
        } else {
            "full-model (6 pairs, readings)"
        }
    );
    println!(
        "{:<52} {:>7} {:>8} {:>7} {:>8} {:>7} {:>8}",
        "case (σ estimated; R = --reject-outliers)",
        "refused",
        "named",
        "R ref.",
        "R named",
        "R ok",
        "worst/σ"
    );
    for case in cases() {
        let mut row = [0usize; 5];
        let mut worst = 0.0f64;
        for seed in 1..=seeds {
            let p = Protocol::full_model(
                &REFERENCE_ANGLES_DEG,
                Noise::Uniform { amplitude: 0.001 },
                seed,
            );
            let p = if paper {
                Protocol::paper(&REFERENCE_ANGLES_DEG, p.noise, seed)
            } else {
                p
            };
            let mut m = simulate_with_faults(&truth, &p, &Faults::of(case.faults.clone()))?
                .simulation
                .measurements;
            if let Some((b, i, j, d)) = case.outlier {
                m.pairs[b].poses[i][j] += d;
            }
            for (k, reject) in [false, true].into_iter().enumerate() {
                let opts = CalibrationOptions {
                    reject_outliers: reject,
                    ..Default::default()
                };
                let cal = calibrate_unchecked(&nominal, &m, &opts)?;
                match cal.check() {
                    Ok(()) => {
                        if reject {
                            row[4] += 1;
                        }
                        let std = cal.best_std();
                        let g = &cal.best().geometry;
                        for j in 0..6 {
                            let mut pts =
                                vec![(g.platform[j], truth_h.platform[j], std.platform[j])];
                            if let Some(s) = std.base[j] {
                                pts.push((g.base[j], truth_h.base[j], s));
                            }
                            for (p, t, s) in pts {
                                for c in 0..3 {
                                    if s[c] > 0.0 {
                                        worst = worst.max((p[c] - t[c]).abs() / s[c]);
                                    }
                                }
                            }
                        }
                    }
                    Err(e) => {
                        row[2 * k] += 1;
                        let named = match (&e, case.expect) {
                            (SolveError::Systematic { pattern, .. }, Some((cause, legs))) => {
                                pattern.cause == cause && pattern.legs == legs
                            }
                            _ => false,
                        };
                        if named {
                            row[2 * k + 1] += 1;
                        }
                        if std::env::var_os("SHOW").is_some() {
                            println!("  seed {seed} reject {reject}: {e}");
                        }
                    }
                }
            }
        }
        println!(
            "{:<52} {:>4}/{seeds} {:>5}/{seeds} {:>4}/{seeds} {:>5}/{seeds} {:>4}/{seeds} {:>8.1}",
            case.name, row[0], row[1], row[2], row[3], row[4], worst
        );
    }
    Ok(())
}
