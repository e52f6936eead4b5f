use calib_solver::*;
use platform_model::*;
fn main() {
    let truth = builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = builtin("nategh-agheli-2009").unwrap();
    let m = simulate(&truth, &paper_protocol(&[-60.0, -25.0, 30.0, 65.0], Noise::Uniform { amplitude: 0.001 }, 3)).unwrap().measurements;
    let n: u32 = std::env::var("N").ok().and_then(|s| s.parse().ok()).unwrap_or(200);
    let mut best = std::time::Duration::MAX;
    for _ in 0..n { let t = std::time::Instant::now(); std::hint::black_box(calibrate(&nominal, &m, &CalibrationOptions::default()).unwrap()); best = best.min(t.elapsed()); }
    println!("calibrate min {:?}", best);
    let cal = calibrate(&nominal, &m, &CalibrationOptions::default()).unwrap();
    let s2: usize = cal.branches.iter().map(|b| b.stage2.evaluations).sum();
    println!("stage2 evals total {s2}; solutions {}", cal.solutions.len());
    for &i in &cal.solutions { println!("  {:?} {:?}", cal.candidates[i].origin, cal.candidates[i].termination); }
}
