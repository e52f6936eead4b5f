//! `cargo run --release -p bezoutian --example exact_resultants -- [--repeat N]`
//!
//! Times the exact resultants of issue 24 over the rationals and prints them as JSON (used by
//! `peers/resultants.py`, which runs the same resultant in Singular and sympy and compares):
//!
//! - `sylvester16`: `Res_y(f, g)` for `f = prod_{i=1..8} (y - i x - i)` and
//!   `g = sum_{a, b <= 8} c(a, b) x^a y^b`, `c(a, b) = ((7 a + 3 b^2 + 5) mod 19) - 9`: a 16×16
//!   Sylvester matrix whose entries are polynomials of degree 8 in `x` ([`resultant`]);
//!   printed: its degree in `x`, its number of terms and its value at `x = 1`.
//! - `dixon_quadrics3`: the exact Dixon resultant of three dense quadrics in `x, y, z`
//!   (coefficients `((5 i + 11 k + 3) mod 17) - 8` for equation `i`, monomial `k`), `x, y`
//!   eliminated, `z` hidden ([`dixon_resultant_exact`]); printed: its degree.
//!
//! The time is the median of `N` (default 5) runs in the process.
use bezoutian::{BigRational, MultiPoly, dixon_resultant_exact, resultant};
use serde_json::json;
use std::time::Instant;

fn q(n: i64) -> BigRational {
    BigRational::from_integer(n.into())
}

fn median_seconds(repeat: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..repeat)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// `f` and `g` of `sylvester16` in `(x, y)`.
fn sylvester_pair() -> (MultiPoly<BigRational>, MultiPoly<BigRational>) {
    let lin = |i: i64| {
        MultiPoly::from_terms(
            2,
            vec![(vec![0, 1], q(1)), (vec![1, 0], q(-i)), (vec![0, 0], q(-i))],
        )
        .expect("two variables")
    };
    let f = (1..=8).fold(MultiPoly::constant(2, q(1)), |acc, i| &acc * &lin(i));
    let mut terms = Vec::new();
    for a in 0..=8i64 {
        for b in 0..=8i64 {
            terms.push((
                vec![a as u32, b as u32],
                q((7 * a + 3 * b * b + 5) % 19 - 9),
            ));
        }
    }
    let g = MultiPoly::from_terms(2, terms).expect("two variables");
    (f, g)
}

/// The three dense quadrics of `dixon_quadrics3`.
fn quadrics() -> Vec<MultiPoly<BigRational>> {
    let mut mons = Vec::new();
    for a in 0..=2u32 {
        for b in 0..=2 - a {
            for c in 0..=2 - a - b {
                mons.push(vec![a, b, c]);
            }
        }
    }
    (0..3i64)
        .map(|i| {
            let terms = mons
                .iter()
                .enumerate()
                .map(|(k, e)| (e.clone(), q((5 * i + 11 * k as i64 + 3) % 17 - 8)))
                .collect();
            MultiPoly::from_terms(3, terms).expect("three variables")
        })
        .collect()
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let repeat = match args.as_slice() {
        [] => 5,
        [flag, n] if flag == "--repeat" => n
            .parse::<usize>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or("--repeat needs a positive count")?,
        _ => return Err("usage: exact_resultants [--repeat N]".into()),
    };
    let (f, g) = sylvester_pair();
    let r = resultant(&f, &g, 1).map_err(|e| e.to_string())?;
    let syl = median_seconds(repeat, || {
        std::hint::black_box(resultant(&f, &g, 1).expect("computed above"));
    });
    let at_one = r
        .eval(&[q(1), q(0)])
        .map_err(|e| e.to_string())?
        .to_string();
    let quads = quadrics();
    let d = dixon_resultant_exact(&quads, &[0, 1]).map_err(|e| e.to_string())?;
    let dix = median_seconds(repeat, || {
        std::hint::black_box(dixon_resultant_exact(&quads, &[0, 1]).expect("computed above"));
    });
    let out = json!({
        "sylvester16": {
            "seconds": syl,
            "degree_x": r.total_degree(),
            "terms": r.terms().count(),
            "value_at_x_1": at_one,
        },
        "dixon_quadrics3": {
            "seconds": dix,
            "degree": d.resultant.degree(),
            "hidden": d.hidden,
        },
        "repeat": repeat,
    });
    println!("{out:#}");
    Ok(())
}
