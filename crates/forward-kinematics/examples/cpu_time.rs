//! CPU time of `solve_all` on Dietmaier's platform (elimination, the default; homotopy), for a
//! machine shared with other jobs, where criterion's wall-clock figures measure the scheduler
//! more than the code: the process's user + system time (all threads) from `/proc/self/stat`
//! (Linux), the minimum over rounds.
//!
//! `cargo run --release -p forward-kinematics --example cpu_time -- [SOLVES] [ROUNDS]`
//! (defaults 300 and 5).

use forward_kinematics::{Method, SolveOptions, dietmaier_1998, solve_all};

/// User + system CPU time of the process in seconds (fields 14 and 15 of `/proc/self/stat`, in
/// clock ticks of 1/100 s, the fixed `USER_HZ` of Linux's `/proc`).
fn cpu_seconds() -> Result<f64, String> {
    let stat = std::fs::read_to_string("/proc/self/stat").map_err(|e| format!("/proc: {e}"))?;
    // the command name (field 2) is in parentheses and may hold spaces: count after it
    let after = stat
        .rsplit_once(')')
        .map(|(_, rest)| rest)
        .ok_or("unexpected /proc/self/stat")?;
    let fields: Vec<&str> = after.split_whitespace().collect();
    let tick = |i: usize| -> Result<f64, String> {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .ok_or_else(|| "unexpected /proc/self/stat".to_string())
    };
    // fields 14 and 15 of the line are 12 and 13 after the command name (field 3 is index 0)
    Ok((tick(11)? + tick(12)?) / 100.0)
}

fn main() -> Result<(), String> {
    let arg = |i: usize, default: usize| -> Result<usize, String> {
        std::env::args().nth(i).map_or(Ok(default), |s| {
            s.parse().map_err(|_| format!("not a count: {s}"))
        })
    };
    let (solves, rounds) = (arg(1, 300)?.max(1), arg(2, 5)?.max(1));
    let (g, lengths) = dietmaier_1998();
    for (name, method) in [
        ("elimination", Method::Auto),
        ("homotopy", Method::Homotopy),
    ] {
        let opts = SolveOptions {
            method,
            ..SolveOptions::default()
        };
        solve_all(&g, &lengths, &opts).map_err(|e| e.to_string())?;
        let mut best = f64::INFINITY;
        for _ in 0..rounds {
            let start = cpu_seconds()?;
            for _ in 0..solves {
                std::hint::black_box(solve_all(&g, &lengths, &opts).map_err(|e| e.to_string())?);
            }
            best = best.min((cpu_seconds()? - start) / solves as f64);
        }
        println!(
            "all 40 modes, Dietmaier ({name}): {:.2} ms CPU per solve (min of {rounds} rounds of {solves}; 10 ms ticks)",
            best * 1e3
        );
    }
    Ok(())
}
