use calib_solver::montecarlo::point_errors;
use calib_solver::{CalibrationOptions, calibrate_unchecked};
use platform_model::fixtures::{perturbed, with_perturbed_offsets};
use platform_model::strategies::{arb_geometry, arb_geometry_with_offsets};
use platform_model::{ClampedPair, Geometry, Noise, Protocol, REFERENCE_ANGLES_DEG, simulate};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
fn robot(seed: u64, offsets: bool) -> Geometry {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let mut runner = TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &bytes));
    if offsets { arb_geometry_with_offsets().new_tree(&mut runner).unwrap().current() } else { arb_geometry().new_tree(&mut runner).unwrap().current() }
}
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let kind = a[1].as_str(); let r: u64 = a[2].parse().unwrap(); let e: f64 = a[3].parse().unwrap();
    let readings = kind != "paper";
    let list: Vec<ClampedPair> = match kind { "paper" => (2..=5).map(|k| ClampedPair::new(1, k).unwrap()).collect(), "six" => Protocol::full_model_pairs(), _ => [(1,2),(2,3),(4,1),(5,6),(3,5)].iter().map(|&(x,y)| ClampedPair::new(x,y).unwrap()).collect() };
    let truth = robot(r, readings);
    let noise = if a.get(4).is_some_and(|s| s == "n") { Noise::Uniform { amplitude: 0.001 } } else { Noise::None };
    let mut p = Protocol::with_angles(&list, &REFERENCE_ANGLES_DEG, noise, r);
    if readings { p = p.recording_readings(); }
    let sim = simulate(&truth, &p).unwrap();
    let mut nominal = perturbed(&truth, e, 1000 + r);
    if readings { nominal = with_perturbed_offsets(&nominal, truth.offsets().unwrap(), e, 2000 + r); }
    let opts = CalibrationOptions { nominal_error_mm: e, ..Default::default() };
    let cal = calibrate_unchecked(&nominal, &sim.measurements, &opts).unwrap();
    let th = truth.in_home_frame().unwrap();
    println!("refusal: {:?}", cal.check().err().map(|e| e.to_string()));
    println!("warnings: {:?}", cal.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>());
    println!("branches {}", cal.branches.len());
    for st in &cal.stage1 {
        for e in &st.eliminations {
            let t: Vec<f64> = e.free.iter().map(|l| truth.offsets().map_or(0.0, |o| o[l.index()])).collect();
            for c in e.candidates() { println!("      cand angles {:?} (truth {:?}) resid {:.2e}", c.angles.iter().map(|a| (a.to_degrees()*100.0).round()/100.0).collect::<Vec<_>>(), sim.angles[cal.stage1.iter().position(|x| x.pair == st.pair).unwrap()].iter().map(|a| (a.to_degrees()*100.0).round()/100.0).collect::<Vec<_>>(), c.residual); }
            println!("  pair {} plane offsets {:?} truth {:?} cands {}", st.pair, e.offsets.map(|o| o.map(|x| (x * 10.0).round() / 10.0)), t.iter().map(|x| (x * 10.0).round() / 10.0).collect::<Vec<_>>(), e.candidates().len());
        }
    }
    let th0 = truth.in_home_frame().unwrap();
    for b in &cal.branches {
        let mut e: f64 = 0.0;
        for i in 1..6 { for j in 1..6 {
            let x = b.stage2.directions[i].dot(&b.stage2.directions[j]).abs();
            let y = th0.platform[i].normalize().dot(&th0.platform[j].normalize()).abs();
            e = e.max((x - y).abs());
        } }
        println!("  branch {:?} s2 rms {:.3e} evals {} refined {:.3e} gram err {e:.2e} radii {:?} offsets {:?}", b.choice, b.stage2.rms, b.stage2.evaluations, b.refined_rms, b.stage2.radii.iter().map(|r| r.is_some()).collect::<Vec<_>>(), b.stage2.offsets.map(|o| o.map(|x| x.round())));
    }
    let nh = nominal.in_home_frame().unwrap();
    let (_, _, nerr) = point_errors(&nh, &th, cal.model.identified_legs());
    println!("nominal max point error vs truth (home frames) {nerr:.1}");
    for i in cal.solutions() {
        let c = &cal.candidates[i];
        let (_, _, mx) = point_errors(&c.geometry, &th, cal.model.identified_legs());
        println!("  sol rank {i}: rms {:.3e} dist {:.1} rmsdist {:.1} err {mx:.3e} ties {} origin {:?} term {:?}", c.rms, c.distance_to_nominal, c.rms_distance_to_nominal, c.ties_best, c.origin, c.termination);
    }
    let c = &cal.candidates[0];
    let (_, _, mx) = point_errors(&c.geometry, &th, cal.model.identified_legs());
    println!("best: {:?} err {mx:.3e} dist {:.1}", c.origin, c.distance_to_nominal);
    // distance of the truth itself to the nominal (aligned)
    let d = calib_solver::frames::aligned_point_distances(&th, &nh, cal.model.identified_legs());
    println!("truth rss dist to nominal {:.1}", d.iter().map(|x| x*x).sum::<f64>().sqrt());
}
#[allow(dead_code)]
fn unused() {}
