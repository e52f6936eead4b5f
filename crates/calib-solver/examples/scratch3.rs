use calib_solver::stage1::{stage1_pair, Stage1Options};
use platform_model::{ClampedPair, Motion, Noise, Protocol, ProtocolPair, Record, builtin, simulate};
use std::time::Instant;
fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(25000);
    let noise: f64 = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(0.0);
    let readings = std::env::args().nth(3).is_some_and(|s| s == "r");
    let truth = builtin("nategh-agheli-2009-measured").unwrap();
    let angles: Vec<f64> = (0..n).map(|i| (-65.0 + 130.0 * i as f64 / (n - 1) as f64).to_radians()).filter(|a: &f64| a.abs() > 1e-3).collect();
    let p = Protocol { noise: if noise > 0.0 { Noise::Uniform { amplitude: noise } } else { Noise::None }, seed: 1, record: if readings { Record::Readings } else { Record::Lengths },
        pairs: vec![ProtocolPair { pair: ClampedPair::new(1, 3).unwrap(), motion: Motion::Angles(angles) }] };
    let m = simulate(&truth, &p).unwrap().measurements;
    let t0 = Instant::now();
    let r = stage1_pair(&m.home, &m.pairs[0], m.quantity, truth.offsets().as_ref(), &Stage1Options::default());
    println!("{:?}", t0.elapsed());
    match r {
        Ok(r) => for e in &r.eliminations {
            println!("roots {:?}", e.roots.iter().map(|x| (x.t1, x.multiplicity, x.kind)).collect::<Vec<_>>());
            println!("candidates {} sv {:?} pivot {} curves {:?}", e.candidates().len(), &e.singular_values, e.pivot, e.curves);
        },
        Err(e) => println!("err {e}"),
    }
}
