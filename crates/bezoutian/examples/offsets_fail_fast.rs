//! `cargo run --release -p bezoutian --example offsets_fail_fast`
//!
//! The stage-1 system with unknown offsets (shared/design/offsets.md §3) as four 4x4
//! determinants in the half-angle tangents (degree 2 in each): it has positive-dimensional
//! spurious components, so the Dixon method cannot apply; prints the typed error and how
//! long it took to get it (docs/bezoutian.md). The system is built in
//! `tests/support/mod.rs`, shared with `tests/budget.rs`.
use bezoutian::{SolveOptions, solve_system};
use std::time::Instant;

#[path = "../tests/support/mod.rs"]
mod support;
use support::offsets_system;

fn main() {
    let (p, _) = offsets_system(11);
    let t = Instant::now();
    let r = solve_system(&p, &SolveOptions::default());
    let el = t.elapsed();
    match r {
        Ok(s) => println!("unexpected: {} roots in {el:?}", s.count()),
        Err(e) => println!("error after {el:?}: {e}"),
    }
}
