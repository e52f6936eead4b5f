use calib_solver::stage1::{stage1_pair, Stage1Options};
use calib_solver::stage2::{stage2_global, PairInvariants};
use platform_model::strategies::{arb_geometry, arb_geometry_with_offsets};
use platform_model::{Noise, Protocol, REFERENCE_ANGLES_DEG, simulate, Geometry};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::time::Instant;
fn robot(seed: u64, offsets: bool) -> Geometry {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let mut runner = TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &bytes));
    if offsets { arb_geometry_with_offsets().new_tree(&mut runner).unwrap().current() } else { arb_geometry().new_tree(&mut runner).unwrap().current() }
}
fn main() {
    let readings = std::env::args().nth(1).is_some_and(|s| s == "r");
    let noise: f64 = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(0.0);
    let mut worst: f64 = 0.0; let mut fails = 0;
    let mut builtin = vec![platform_model::builtin("nategh-agheli-2009-measured").unwrap()];
    for r in 0..200u64 { builtin.push(robot(r, readings)); }
    let only: Option<usize> = std::env::args().nth(3).and_then(|s| s.parse().ok());
    for (r, truth) in builtin.iter().enumerate() {
        if only.is_some_and(|o| o != r) { continue; }
        let mut p = if readings { Protocol::full_model(&REFERENCE_ANGLES_DEG, if noise > 0.0 { Noise::Uniform{amplitude: noise}} else {Noise::None}, r as u64) } else { Protocol::paper(&REFERENCE_ANGLES_DEG, if noise > 0.0 { Noise::Uniform{amplitude: noise}} else {Noise::None}, r as u64) };
        let _ = &mut p;
        let sim = simulate(truth, &p).unwrap();
        let m = sim.measurements;
        let h = truth.in_home_frame().unwrap();
        let nominal_off = truth.offsets();
        let mut inv = vec![];
        for pm in &m.pairs {
            if !pm.pair.clamps_leg_one() { continue; }
            let s = stage1_pair(&m.home, pm, m.quantity, nominal_off.as_ref(), &Stage1Options::default()).unwrap();
            // for readings pick the plane whose offsets are closest to truth
            let c = s.candidates();
            let best = c.iter().min_by(|a, b| {
                let d = |x: &&&calib_solver::stage1::PairSolution| x.offsets.map_or(0.0, |o| { let f = pm.pair.free_legs(); (0..4).map(|i| (o[i] - nominal_off.unwrap()[f[i].index()]).abs()).sum::<f64>() });
                d(a).total_cmp(&d(b))
            }).unwrap();
            inv.push(PairInvariants::new(pm.pair, best).unwrap());
            if only.is_some() {
                let k = pm.pair.second().index();
                let vk = h.platform[k].normalize();
                for (c, l) in pm.pair.free_legs().iter().enumerate() {
                    let j = l.index();
                    let xt = h.platform[j].dot(&((nalgebra::Matrix3::identity() - vk * vk.transpose()) * h.base[j]));
                    let yt = h.platform[j].dot(&vk.cross(&h.base[j]));
                    println!("pair {} leg {}: X {:.6} vs {:.6}, Y {:.6} vs {:.6}", pm.pair, l, best.x[c], xt, best.y[c], yt);
                }
            }
        }
        let t0 = Instant::now();
        let res = stage2_global(&inv, &m.home, nominal_off.map(|o| o.map(|x| x + 3.0)));
        let dt = t0.elapsed();
        // does some result match the truth directions up to sign and mirror?
        let mut best_err = f64::INFINITY;
        for s2 in &res {
            let mut e: f64 = 0.0;
            for i in 1..6 { for j in 1..6 {
                let a = s2.directions[i].dot(&s2.directions[j]).abs();
                let b = h.platform[i].normalize().dot(&h.platform[j].normalize()).abs();
                e = e.max((a - b).abs());
            } }
            best_err = best_err.min(e);
        }
        let tol = if noise > 0.0 { 1e-3 } else { 1e-6 };
        if !(best_err < tol) { fails += 1; println!("robot {r}: {} results, rms {:?}, best dir err {best_err:e}, {dt:?}", res.len(), res.iter().map(|s| s.rms).collect::<Vec<_>>()); }
        worst = worst.max(dt.as_secs_f64());
        if r < 5 { println!("robot {r}: {} results, rms {:?}, err {best_err:e}, {dt:?}", res.len(), res.iter().map(|s| s.rms).collect::<Vec<_>>()); }
    }
    println!("fails {fails}, slowest {worst}");
}
