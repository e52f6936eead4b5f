use calib_solver::*;
use platform_model::*;
fn main() {
    let truth = builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = builtin("nategh-agheli-2009").unwrap();
    let amp: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(0.0);
    let mut text = format!("noise = {{ kind = \"uniform\", amplitude = {amp} }}\nseed = 3\n");
    for k in 2..=5 { text += &format!("[[pair]]\nclamped = [1, {k}]\nangles = [-60, -25, 30, 65]\n"); }
    let m = simulate(&truth, &parse_protocol(&text).unwrap()).unwrap().measurements;
    let t0 = std::time::Instant::now();
    let n = 20;
    let mut cal = None;
    for _ in 0..n { cal = Some(calibrate(&nominal, &m, &CalibrationOptions::default()).unwrap()); }
    let cal = cal.unwrap();
    println!("time per calibration {:?}", t0.elapsed() / n);
    let th = truth.in_home_frame().unwrap();
    println!("candidates {} solutions {} ties {} branches {}", cal.candidates.len(), cal.solutions.len(), cal.ties(), cal.branches.len());
    for (i, c) in cal.candidates.iter().take(12).enumerate() {
        let (eb, ep, mx) = point_errors(&c.geometry, &th, cal.model.identified_legs());
        println!("{i}: rms {:.3e} dist {:.2} err base {:.3e} plat {:.3e} max {:.3e} {:?} tie {}", c.rms, c.distance_to_nominal, eb, ep, mx, c.origin, c.ties_best);
    }
    for &s in &cal.solutions { let c = &cal.candidates[s]; println!("solution {s}: rms {:.3e} dist {:.1} {:?}", c.rms, c.distance_to_nominal, c.origin); }
    for b in &cal.branches { println!("branch {:?} s2 rms {:.3e} rankdef {} sv {:.2e} refined {:.3e} evals {}", b.choice, b.stage2.rms, b.stage2.rank_deficient, b.stage2.singular_values[6]/b.stage2.singular_values[0], b.refined_rms, b.stage2.evaluations); }
    println!("lin agreement {:?}", cal.linear_agreement);
    let sd = cal.std(0);
    println!("std base {:.4} plat {:.4} rank {}/{} cond {:.2e}", sd.rms_base(), sd.rms_platform(), sd.rank, sd.n_params, sd.condition);
    println!("warnings {:?}", cal.warnings);
}
