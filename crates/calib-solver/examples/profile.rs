use calib_solver::*;
use platform_model::*;
use std::time::Instant;
fn main() {
    let truth = builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = builtin("nategh-agheli-2009").unwrap();
    let mut text = format!("noise = {{ kind = \"uniform\", amplitude = 0.001 }}\nseed = 3\n");
    for k in 2..=5 { text += &format!("[[pair]]\nclamped = [1, {k}]\nangles = [-60, -25, 30, 65]\n"); }
    let m = simulate(&truth, &parse_protocol(&text).unwrap()).unwrap().measurements;
    let n = 200;
    let t = Instant::now();
    for _ in 0..n { for pm in &m.pairs { std::hint::black_box(stage1_bezoutian(&m.home, pm, &Stage1Options::default()).unwrap()); } }
    println!("stage1 per pair {:?}", t.elapsed() / (n * 4) as u32);
    let t = Instant::now();
    for _ in 0..n { for pm in &m.pairs { std::hint::black_box(stage1_linear(&m.home, pm).unwrap()); } }
    println!("linear per pair {:?}", t.elapsed() / (n * 4) as u32);
    let s1: Vec<_> = m.pairs.iter().map(|pm| stage1_bezoutian(&m.home, pm, &Stage1Options::default()).unwrap()).collect();
    let nh = nominal.in_home_frame().unwrap();
    let inv: Vec<PairInvariants> = s1.iter().map(|s| PairInvariants::new(s.pair.second(), s.free, s.candidates()[0])).collect();
    let t = Instant::now();
    for _ in 0..n { std::hint::black_box(stage2(&inv, &nh, &m.home)); }
    println!("stage2 {:?}", t.elapsed() / n as u32);
    let s2 = stage2(&inv, &nh, &m.home);
    let g = s2.geometry(s2.nearest_choice(&nh), &nh).unwrap();
    let model = LengthModel::new(&m);
    let angles: Vec<Vec<f64>> = s1.iter().map(|s| s.candidates()[0].angles.clone()).collect();
    let x = model.pack(&g, &angles);
    let t = Instant::now();
    let mut r = None;
    for _ in 0..20 { r = Some(refine(&model, x.clone(), &Stage3Options::default())); }
    let r = r.unwrap();
    println!("stage3 good start {:?} evals {} {:?}", t.elapsed() / 20, r.evaluations, r.termination);
    let t = Instant::now();
    for _ in 0..n { std::hint::black_box(model.jacobian(&x)); }
    println!("jacobian {:?}", t.elapsed() / n as u32);
    let t = Instant::now();
    for _ in 0..n { std::hint::black_box(model.residuals(&x)); }
    println!("residuals {:?}", t.elapsed() / n as u32);
    let inv: Vec<PairInvariants> = s1.iter().enumerate().map(|(i, s)| PairInvariants::new(s.pair.second(), s.free, s.candidates()[if i < 2 {1} else {0}])).collect();
    let s2 = stage2(&inv, &nh, &m.home);
    let g = s2.geometry(s2.nearest_choice(&nh), &nh).unwrap();
    let angles: Vec<Vec<f64>> = s1.iter().enumerate().map(|(i, s)| s.candidates()[if i < 2 {1} else {0}].angles.clone()).collect();
    let x = model.pack(&g, &angles);
    let t = Instant::now();
    let r = refine(&model, x.clone(), &Stage3Options::default());
    println!("stage3 bad start {:?} evals {} {:?} rms {}", t.elapsed(), r.evaluations, r.termination, r.rms);
    let t = Instant::now();
    for _ in 0..20 { std::hint::black_box(fit_pose_angle(&nh, m.pairs[0].pair, &m.pairs[0].poses[0])); }
    println!("fit_pose_angle {:?}", t.elapsed() / 20);
    let cal = calibrate(&nominal, &m, &CalibrationOptions::default()).unwrap();
    let t = Instant::now();
    for _ in 0..20 { std::hint::black_box(cal.std(0)); }
    println!("std {:?}", t.elapsed() / 20);
}
