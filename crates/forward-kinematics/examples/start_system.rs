//! Regenerates `src/homotopy/start_data.rs`: a random complex platform and all 40 roots of its Study
//! system, found by monodromy.
//!
//! ```text
//! cargo run --release -p forward-kinematics --example start_system -- [SEED] > crates/forward-kinematics/src/homotopy/start_data.rs
//! ```

fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("SEED must be an integer"))
        .unwrap_or(2026);
    let (start, report) = forward_kinematics::generate_start_system(seed, 200);
    eprintln!("{report:?}");
    if start.len() != forward_kinematics::ASSEMBLY_MODES {
        eprintln!("only {} roots found: not written", start.len());
        std::process::exit(1);
    }
    eprintln!(
        "max residual {:.2e}, min separation {:.2e}, all simple: {}",
        start.max_residual(),
        start.min_separation(),
        start.all_simple()
    );
    print!(
        "{}",
        start.to_source(&format!(
            "Start system of the parameter homotopy (generated, do not edit):\n\
             `cargo run --release -p forward-kinematics --example start_system -- {seed}`.\n\
             Monodromy: {} loops, {} paths, {} failed.",
            report.loops, report.paths, report.failed_paths
        ))
    );
}
