//! Certification rate of `solve_all` on random platforms with a planted pose.
//!
//! ```text
//! cargo run --release -p forward-kinematics --example stress -- [N] [SEED] [auto|elimination|homotopy] [general|planar-base|planar-platform|planar|nearly-planar]
//! ```
//!
//! The last argument flattens the base joints, the platform joints or both onto their planes
//! (z = 0): the common designs, special for the elimination (see `src/elimination.rs`);
//! `nearly-planar` scales both joints' heights (±30 mm) by 0.003, a platform within 0.1 mm of
//! planar (about 6e-4 of its size), solved by the planar template and refined.
//!
//! Random 6-6 platforms (base joints on a 300 mm circle, platform joints on a 150 mm circle,
//! angles, radii and heights jittered), a random pose near 500 mm height tilted up to 25°.
//! Prints how many solves were certified complete, by which route, how many found the planted
//! pose, the worst relative residual and the mean time per solve.

use forward_kinematics::{Method, Route, SolveOptions, SolveTermination, solve_all};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(200, |s| s.parse().expect("N"));
    let seed: u64 = std::env::args()
        .nth(2)
        .map_or(1, |s| s.parse().expect("SEED"));
    let method = match std::env::args().nth(3).as_deref() {
        None | Some("auto") => Method::Auto,
        Some("elimination") => Method::Elimination,
        Some("homotopy") => Method::Homotopy,
        Some(m) => panic!("method {m}: auto, elimination or homotopy"),
    };
    let opts = SolveOptions {
        method,
        ..SolveOptions::default()
    };
    // factors on the joints' heights (base, platform): 0 flattens them onto their planes
    let (flat_base, flat_platform) = match std::env::args().nth(4).as_deref() {
        None | Some("general") => (1.0, 1.0),
        Some("planar-base") => (0.0, 1.0),
        Some("planar-platform") => (1.0, 0.0),
        Some("planar") => (0.0, 0.0),
        Some("nearly-planar") => (0.003, 0.003),
        Some(s) => {
            panic!("shape {s}: general, planar-base, planar-platform, planar or nearly-planar")
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut by_elimination, mut notes) = (0, Vec::new());
    let mut loose = Vec::new();
    let (mut complete, mut planted, mut other) = (0, 0, Vec::new());
    let mut worst = 0.0f64;
    let mut rounds = 0;
    let t0 = std::time::Instant::now();
    for k in 0..n {
        let (g, pose) = common::random_platform(&mut rng);
        let Ok(g) = g else {
            continue;
        };
        let flat = |p: &nalgebra::Vector3<f64>, f: f64| nalgebra::Vector3::new(p.x, p.y, f * p.z);
        let Ok(g) = platform_model::Geometry::new(
            "random",
            std::array::from_fn(|i| flat(&g.base()[i], flat_base)),
            std::array::from_fn(|i| flat(&g.platform()[i], flat_platform)),
            *g.home(),
        ) else {
            continue;
        };
        let l = g.leg_lengths(&pose);
        let all = match solve_all(&g, &l, &opts) {
            Ok(a) => a,
            Err(e) => {
                notes.push((k, e.to_string()));
                continue;
            }
        };
        rounds += all.rounds;
        if all.route == Route::Elimination {
            by_elimination += 1;
        }
        if let Some(n) = &all.elimination_note {
            notes.push((k, n.to_string()));
        }
        if all.termination == SolveTermination::Complete && all.count_with_multiplicity() == 40 {
            complete += 1;
        } else {
            other.push((k, all.termination));
        }
        if all
            .real()
            .any(|s| s.pose().unwrap().distance(&pose, 150.0) < 1e-6)
        {
            planted += 1;
        }
        let this = all
            .solutions
            .iter()
            .map(|s| s.relative_residual)
            .fold(0.0, f64::max);
        if this > 1e-13 {
            loose.push((k, this));
        }
        worst = worst.max(this);
    }
    let dt = t0.elapsed().as_secs_f64() / n as f64;
    println!(
        "{n} random platforms (seed {seed}): {complete} certified complete (40 distinct roots), \
         planted pose found {planted} times, worst relative residual {worst:.1e}, \
         re-tracking rounds {rounds}, {:.2} ms per solve; {by_elimination} by elimination",
        dt * 1e3
    );
    if !loose.is_empty() {
        println!("relative residual above 1e-13 (platform index, residual): {loose:?}");
    }
    for (k, n) in notes.iter().take(10) {
        println!("platform {k}: {n}");
    }
    if notes.len() > 10 {
        println!("... {} platforms with a note", notes.len());
    }
    if !other.is_empty() {
        println!("not complete (platform index, termination): {other:?}");
    }
}
