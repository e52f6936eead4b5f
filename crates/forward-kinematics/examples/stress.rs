//! Certification rate of `solve_all` on random platforms with a planted pose.
//!
//! ```text
//! cargo run --release -p forward-kinematics --example stress -- [N] [SEED]
//! ```
//!
//! Random 6-6 platforms (base joints on a 300 mm circle, platform joints on a 150 mm circle,
//! angles, radii and heights jittered), a random pose near 500 mm height tilted up to 25°.
//! Prints how many solves were certified complete, how many found the planted pose, the worst
//! relative residual and the mean time per solve.

use forward_kinematics::{SolveOptions, SolveTermination, pose_distance, solve_all};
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
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut complete, mut planted, mut other) = (0, 0, Vec::new());
    let mut worst = 0.0f64;
    let mut rounds = 0;
    let t0 = std::time::Instant::now();
    for k in 0..n {
        let (g, pose) = common::random_platform(&mut rng);
        let Ok(g) = g else {
            continue;
        };
        let l = g.leg_lengths(&pose);
        let all = solve_all(&g, &l, &SolveOptions::default()).expect("valid input");
        rounds += all.rounds;
        if all.termination == SolveTermination::Complete && all.count_with_multiplicity() == 40 {
            complete += 1;
        } else {
            other.push((k, all.termination));
        }
        if all
            .real()
            .any(|s| pose_distance(&s.pose().unwrap(), &pose, 150.0) < 1e-6)
        {
            planted += 1;
        }
        worst = all
            .solutions
            .iter()
            .map(|s| s.relative_residual)
            .fold(worst, f64::max);
    }
    let dt = t0.elapsed().as_secs_f64() / n as f64;
    println!(
        "{n} random platforms (seed {seed}): {complete} certified complete (40 distinct roots), \
         planted pose found {planted} times, worst relative residual {worst:.1e}, \
         re-tracking rounds {rounds}, {:.1} ms per solve",
        dt * 1e3
    );
    if !other.is_empty() {
        println!("not complete (platform index, termination): {other:?}");
    }
}
