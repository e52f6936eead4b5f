//! Criterion benches of the calibration pipeline.
//!
//! Robot: truth `nategh-agheli-2009-measured` (with its identified offsets), nominal
//! `nategh-agheli-2009` (built-ins of `platform-model`). Two sessions, both with uniform noise of
//! amplitude 0.001 mm (seed 7) unless noise-free:
//!
//! - **the paper's**: lengths, pairs (1,2)..(1,5), four poses each at −60°, −25°, 30°, 65°;
//! - **the full model**: sensor readings (unknown offsets), six pairs (1,2)..(1,5), (2,3), (4,5),
//!   five poses each at −60°, −35°, −10°, 30°, 65°.
//!
//! Group names are stable (cited by `docs/performance.md`):
//!
//! - `stage1/bezoutian_pair`, `stage1/closed_form_pair`: one pair of lengths, (1,2);
//! - `stage1/four_lines_pair`: one pair of readings, (2,3): both planes and their eliminations;
//! - `stage2/one_branch`: stage 2 on the consistent branch of the paper's session;
//! - `stage3/refine`, `stage3/refine_dense`: stage 3 from that branch's stage-2 start;
//! - `stage3/covariance`: `covariance_std` at the refined optimum;
//! - `pipeline/calibrate_4x4/{noise_free,noisy}`: the whole `calibrate` of the paper's session;
//! - `pipeline/calibrate_readings_6x5/{noise_free,noisy}`: the whole `calibrate` of the full model;
//! - `pipeline/calibrate_many_poses/{1000,4000}`: the paper's pairs with 250 and 1000 poses each
//!   spread over −65°..65° (noisy): stage 3 and the diagnosis are linear in the poses;
//! - `pipeline/reject_outliers`: the noisy paper session with one reading 0.05 mm off, calibrated
//!   with `reject_outliers` (two calibrations: with and without the reading);
//! - `report/json`: the `--json` report of the noisy paper calibration.
//!
//! Run with
//!
//! ```text
//! cargo bench --bench pipeline -- --warm-up-time 1 --measurement-time 3
//! ```
//!
//! With `PIPELINE_PROFILE=1` in the environment the binary first prints where the time of one
//! calibration goes (the phase timings of `Calibration::timings`, branches and their fate) to
//! stderr.

use std::hint::black_box;

use calib_solver::model::LengthModel;
use calib_solver::stage1::{
    PairStage1, Stage1Options, stage1_bezoutian, stage1_linear, stage1_readings,
};
use calib_solver::stage2::{PairInvariants, Stage2Result, stage2};
use calib_solver::stage3::{Stage3Options, covariance_std, refine, refine_dense};
use calib_solver::{Calibration, CalibrationOptions, calibrate};
use criterion::{Criterion, criterion_group, criterion_main};
use platform_model::fixtures::six_pair_protocol;
use platform_model::{
    Geometry, HomeGeometry, Measurements, Noise, Protocol, REFERENCE_ANGLES_DEG, builtin, simulate,
};

/// Amplitude of the uniform noise (mm).
const NOISE_MM: f64 = 0.001;
/// Seed of the noise.
const SEED: u64 = 7;
/// The five poses per pair of the full-model session (degrees).
const FIVE_POSES_DEG: [f64; 5] = [-60.0, -35.0, -10.0, 30.0, 65.0];

fn noisy() -> Noise {
    Noise::Uniform {
        amplitude: NOISE_MM,
    }
}

/// Everything the benches need, built once.
struct Fixture {
    nominal: Geometry,
    nominal_h: HomeGeometry,
    noise_free: Measurements,
    noisy: Measurements,
    readings_noise_free: Measurements,
    readings_noisy: Measurements,
    invariants: Vec<PairInvariants>,
    stage2: Stage2Result,
    model: LengthModel,
    start: nalgebra::DVector<f64>,
}

fn wrap_diff(a: f64, b: f64) -> f64 {
    platform_model::wrap(a - b).abs()
}

fn fixture() -> Fixture {
    let truth = builtin("nategh-agheli-2009-measured").expect("built-in truth");
    let nominal = builtin("nategh-agheli-2009").expect("built-in nominal");
    let nominal_h = nominal.in_home_frame().expect("nominal home frame");
    let paper = |noise| Protocol::paper(&REFERENCE_ANGLES_DEG, noise, SEED);
    let noise_free = simulate(&truth, &paper(Noise::None)).unwrap().measurements;
    let sim = simulate(&truth, &paper(noisy())).unwrap();
    let full = |noise| six_pair_protocol(&FIVE_POSES_DEG, noise, SEED);
    let readings_noise_free = simulate(&truth, &full(Noise::None)).unwrap().measurements;
    let readings_noisy = simulate(&truth, &full(noisy())).unwrap().measurements;
    let noisy = sim.measurements;
    let opts = Stage1Options::default();
    let stage1: Vec<PairStage1> = noisy
        .pairs
        .iter()
        .map(|pm| stage1_bezoutian(&noisy.home, pm, &opts).unwrap())
        .collect();
    // per pair, the candidate whose angles match the simulated ones
    let invariants: Vec<PairInvariants> = stage1
        .iter()
        .zip(&sim.angles)
        .map(|(s, truth_angles)| {
            let c = s
                .candidates()
                .into_iter()
                .find(|c| {
                    c.angles
                        .iter()
                        .zip(truth_angles)
                        .all(|(a, t)| wrap_diff(*a, *t) < 1e-3)
                })
                .expect("a stage-1 candidate matches the simulated angles");
            PairInvariants::new(s.pair, c).expect("pairs (1,k)")
        })
        .collect();
    let s2 = stage2(&invariants, &nominal_h, &noisy.home, None);
    assert!(s2.rms < 10.0, "the consistent branch fits: {}", s2.rms);
    let model = LengthModel::new(&noisy);
    let g = s2
        .geometry(s2.nearest_choice(&nominal_h), &nominal_h)
        .expect("real radial roots");
    let start = model.pack(&g, &sim.angles);
    Fixture {
        nominal,
        nominal_h,
        noise_free,
        noisy,
        readings_noise_free,
        readings_noisy,
        invariants,
        stage2: s2,
        model,
        start,
    }
}

/// Where the time of one calibration goes (printed with `PIPELINE_PROFILE=1`).
fn profile(fx: &Fixture) {
    let opts = CalibrationOptions::default();
    eprintln!("== pipeline profile (one call each; the criterion benches are the reference) ==");
    let sessions = [
        ("paper, noise-free", &fx.noise_free),
        ("paper, noisy", &fx.noisy),
        ("readings 6x5, noise-free", &fx.readings_noise_free),
        ("readings 6x5, noisy", &fx.readings_noisy),
    ];
    for (name, m) in sessions {
        // the second call, so that the first's allocations do not count
        let _ = calibrate(&fx.nominal, m, &opts).unwrap();
        let cal: Calibration = calibrate(&fx.nominal, m, &opts).unwrap();
        let t = cal.timings;
        eprintln!(
            "-- {name}: stage 1 {:?}, stage 2 {:?}, stage 3 {:?}, images and ranking {:?}",
            t.stage1, t.stage2, t.stage3, t.ranking
        );
        let counts: Vec<usize> = cal.stage1.iter().map(|s| s.candidates().len()).collect();
        eprintln!(
            "   stage-1 candidates per pair {counts:?} -> {} branches explored",
            cal.branches.len()
        );
        for b in &cal.branches {
            eprintln!(
                "     branch {:?}: stage-2 rms {:.3e} mm², {} evaluations; refined rms {:.3e} mm",
                b.choice, b.stage2.rms, b.stage2.evaluations, b.refined_rms
            );
        }
        let mut terms: Vec<(String, usize)> = Vec::new();
        for c in &cal.candidates {
            let k = format!("{:?}", c.termination);
            match terms.iter_mut().find(|(t, _)| *t == k) {
                Some(e) => e.1 += 1,
                None => terms.push((k, 1)),
            }
        }
        eprintln!(
            "   {} candidates ({} distinct refined solutions + images), terminations {terms:?}",
            cal.candidates.len(),
            cal.solutions().len()
        );
    }
}

fn benches(c: &mut Criterion) {
    let fx = fixture();
    if std::env::var_os("PIPELINE_PROFILE").is_some() {
        profile(&fx);
    }
    let home = fx.noisy.home;
    let pm = &fx.noisy.pairs[0];
    let opts = Stage1Options::default();
    let mut g = c.benchmark_group("stage1");
    g.bench_function("bezoutian_pair", |b| {
        b.iter(|| stage1_bezoutian(black_box(&home), black_box(pm), &opts).unwrap())
    });
    g.bench_function("closed_form_pair", |b| {
        b.iter(|| stage1_linear(black_box(&home), black_box(pm)).unwrap())
    });
    let r = &fx.readings_noisy;
    g.bench_function("four_lines_pair", |b| {
        b.iter(|| stage1_readings(black_box(&r.home), black_box(&r.pairs[4]), &opts).unwrap())
    });
    g.finish();

    let mut g = c.benchmark_group("stage2");
    g.bench_function("one_branch", |b| {
        b.iter(|| {
            stage2(
                black_box(&fx.invariants),
                black_box(&fx.nominal_h),
                black_box(&fx.noisy.home),
                None,
            )
        })
    });
    g.finish();
    assert!(fx.stage2.evaluations > 0);

    let s3 = Stage3Options::default();
    let optimum = refine(&fx.model, fx.start.clone(), &s3);
    assert!(
        optimum.rms < NOISE_MM,
        "stage 3 from the consistent branch fits to the noise: {}",
        optimum.rms
    );
    let mut g = c.benchmark_group("stage3");
    g.sample_size(30);
    g.bench_function("refine", |b| {
        b.iter(|| refine(black_box(&fx.model), fx.start.clone(), &s3))
    });
    g.bench_function("refine_dense", |b| {
        b.iter(|| refine_dense(black_box(&fx.model), fx.start.clone(), &s3))
    });
    g.bench_function("covariance", |b| {
        b.iter(|| {
            covariance_std(
                black_box(&fx.model),
                black_box(&optimum.params),
                NOISE_MM / 3f64.sqrt(),
            )
        })
    });
    g.finish();

    let opts = CalibrationOptions::default();
    for (group, exact, noisy) in [
        ("pipeline/calibrate_4x4", &fx.noise_free, &fx.noisy),
        (
            "pipeline/calibrate_readings_6x5",
            &fx.readings_noise_free,
            &fx.readings_noisy,
        ),
    ] {
        let mut g = c.benchmark_group(group);
        g.sample_size(20);
        g.bench_function("noise_free", |b| {
            b.iter(|| calibrate(black_box(&fx.nominal), black_box(exact), &opts).unwrap())
        });
        g.bench_function("noisy", |b| {
            b.iter(|| calibrate(black_box(&fx.nominal), black_box(noisy), &opts).unwrap())
        });
        g.finish();
    }

    let truth = builtin("nategh-agheli-2009-measured").expect("built-in truth");
    let mut g = c.benchmark_group("pipeline/calibrate_many_poses");
    g.sample_size(10);
    for per_pair in [250usize, 1000] {
        let angles: Vec<f64> = (0..per_pair)
            .map(|i| -65.0 + 130.0 * (i as f64 + 0.5) / per_pair as f64)
            .filter(|a: &f64| a.abs() > 0.1)
            .collect();
        let m = simulate(&truth, &Protocol::paper(&angles, noisy(), SEED))
            .unwrap()
            .measurements;
        g.bench_function(format!("{}", 4 * per_pair), |b| {
            b.iter(|| calibrate(black_box(&fx.nominal), black_box(&m), &opts).unwrap())
        });
    }
    g.finish();

    let mut outlier = fx.noisy.clone();
    outlier.pairs[1].poses[2][4] += 0.05;
    let rejecting = CalibrationOptions {
        reject_outliers: true,
        ..opts.clone()
    };
    let mut g = c.benchmark_group("pipeline");
    g.sample_size(20);
    g.bench_function("reject_outliers", |b| {
        b.iter(|| calibrate(black_box(&fx.nominal), black_box(&outlier), &rejecting).unwrap())
    });
    g.finish();

    // the report of one (noisy) calibration: its `--json`, every candidate with its standard
    // deviations (the text report is the CLI's own: timed as a whole command in
    // docs/performance.md)
    let cal = calibrate(&fx.nominal, &fx.noisy, &opts).unwrap();
    let user = cal.best_in_user_frames(&fx.nominal, "bench").unwrap();
    let mut g = c.benchmark_group("report");
    g.sample_size(20);
    g.bench_function("json", |b| {
        b.iter(|| {
            serde_json::to_string_pretty(&calib_solver::report::CalibrationReport::new(
                black_box(&cal),
                Some(&user),
                None,
            ))
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(pipeline, benches);
criterion_main!(pipeline);
