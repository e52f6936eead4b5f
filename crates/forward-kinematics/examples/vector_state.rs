//! Why `bezoutian` runs a 4×4 product after every faer eigensolver call.
//!
//! ```text
//! cargo run --release -p forward-kinematics --example vector_state
//! ```
//!
//! Times the homotopy on Dietmaier's platform (scalar complex arithmetic on two threads):
//! fresh; after a bare faer `Mat::eigen` of a 50×50 matrix; after that call followed by a 4×4
//! faer product; and after the elimination template (which makes the product itself). On the
//! project machine (Xeon with AVX-512): 9.8, 32.8, 9.8 and 9.8 ms — after the bare eigensolver,
//! scalar code of the whole process, threads spawned later included, runs 3.3× slower until
//! some other faer kernel runs.

use forward_kinematics::{Method, SolveOptions, dietmaier_1998, solve_all};

fn homotopy_ms(n: usize) -> f64 {
    let (g, l) = dietmaier_1998();
    let o = SolveOptions {
        method: Method::Homotopy,
        ..SolveOptions::default()
    };
    let t = std::time::Instant::now();
    for _ in 0..n {
        solve_all(&g, &l, &o).expect("Dietmaier's platform");
    }
    t.elapsed().as_secs_f64() / n as f64 * 1e3
}

fn bare_eigen() {
    let a = faer::Mat::<f64>::from_fn(50, 50, |i, j| ((i * 7 + j * 13) % 17) as f64);
    std::hint::black_box(a.eigen().is_ok());
}

fn small_product() {
    let b = faer::Mat::<f64>::from_fn(4, 4, |i, j| (i + j) as f64);
    std::hint::black_box((&b * &b)[(0, 0)]);
}

fn main() {
    let n = 10;
    println!(
        "homotopy, fresh:                        {:.2} ms",
        homotopy_ms(n)
    );
    bare_eigen();
    println!(
        "after a bare faer eigen():              {:.2} ms",
        homotopy_ms(n)
    );
    bare_eigen();
    small_product();
    println!(
        "after eigen() and a 4x4 faer product:   {:.2} ms",
        homotopy_ms(n)
    );
    let (g, l) = dietmaier_1998();
    let o = SolveOptions {
        method: Method::Elimination,
        ..SolveOptions::default()
    };
    solve_all(&g, &l, &o).expect("Dietmaier's platform");
    println!(
        "after the elimination template:         {:.2} ms",
        homotopy_ms(n)
    );
}
