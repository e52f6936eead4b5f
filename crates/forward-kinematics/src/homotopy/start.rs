//! The start system of the parameter homotopy: one generic complex platform with its 40 roots.
//!
//! Made once by [`generate_start_system`] (monodromy, see the crate docs) and stored in
//! `start_data.rs` beside this file; `examples/start_system.rs` regenerates that file, and the
//! tests check every stored root by its residual, its distinctness and a nonsingular Jacobian.

use num_complex::Complex64 as C;

use super::path::{self, PathEnd, Steps};
use crate::quat;
use crate::study::{self, N, Params, root_distance};

/// Number of assembly modes of a general 6-6 platform (Ronga–Lazard–Mourrain).
pub const ASSEMBLY_MODES: usize = 40;

/// A complex platform with every root of its Study system.
#[derive(Debug, Clone, PartialEq)]
pub struct StartSystem {
    pub(crate) params: Params,
    pub(crate) patch: [C; N],
    pub(crate) roots: Vec<[C; N]>,
}

/// What [`generate_start_system`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct MonodromyReport {
    /// Distinct roots found (40 when it succeeded).
    pub roots: usize,
    /// Monodromy loops run.
    pub loops: usize,
    /// Paths tracked.
    pub paths: usize,
    /// Paths that failed.
    pub failed_paths: usize,
}

/// SplitMix64 with Box–Muller normals: a tiny, portable, seeded generator (the same stream
/// everywhere, no dependency).
#[derive(Debug, Clone)]
pub(crate) struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
    pub fn complex(&mut self) -> C {
        C::new(self.normal(), self.normal()) * std::f64::consts::FRAC_1_SQRT_2
    }
}

/// Random complex parameters with `a₁ = b₁ = 0` (squared lengths left at zero).
pub(crate) fn random_params(rng: &mut Rng) -> Params {
    let zero = [C::new(0.0, 0.0); 3];
    let mut pts = || -> [[C; 3]; 6] {
        std::array::from_fn(|i| {
            if i == 0 {
                zero
            } else {
                std::array::from_fn(|_| rng.complex())
            }
        })
    };
    let a = pts();
    let b = pts();
    Params {
        a,
        b,
        l2: [C::new(0.0, 0.0); 6],
    }
}

/// Random complex parameters and one planted root `(q, h)` (patch not applied).
fn planted(rng: &mut Rng) -> (Params, [C; N]) {
    let mut p = random_params(rng);
    let q: quat::Quat = std::array::from_fn(|_| rng.complex());
    let t: [C; 3] = std::array::from_fn(|_| rng.complex());
    let h = quat::pure_mul(&t, &q);
    let nq = quat::dot(&q, &q);
    for i in 0..6 {
        let qb = quat::mul_pure(&q, &p.b[i]);
        let aq = quat::pure_mul(&p.a[i], &q);
        let v: quat::Quat = std::array::from_fn(|k| qb[k] - aq[k] + h[k]);
        p.l2[i] = quat::dot(&v, &v) / nq;
    }
    (p, [q[0], q[1], q[2], q[3], h[0], h[1], h[2], h[3]])
}

/// Roots closer than this (relative) are the same root.
pub(crate) const SAME_ROOT: f64 = 1e-8;

/// Finds every root of a random complex platform by monodromy: from one planted root, loops
/// `P₀ → P₁ → P₂ → P₀` through random complex parameters permute the roots; new endpoints are
/// collected until [`ASSEMBLY_MODES`] are known (or `max_loops` loops ran).
pub fn generate_start_system(seed: u64, max_loops: usize) -> (StartSystem, MonodromyReport) {
    let mut rng = Rng::new(seed);
    let (params, w0) = planted(&mut rng);
    let patch: [C; N] = std::array::from_fn(|_| rng.complex());
    let s: C = patch.iter().zip(&w0).map(|(a, b)| a * b).sum();
    let mut roots = vec![w0.map(|x| x / s)];
    let steps = Steps::default();
    let mut report = MonodromyReport {
        roots: 1,
        loops: 0,
        paths: 0,
        failed_paths: 0,
    };
    while roots.len() < ASSEMBLY_MODES && report.loops < max_loops {
        report.loops += 1;
        let mut p1 = random_params(&mut rng);
        let mut p2 = random_params(&mut rng);
        for i in 0..6 {
            p1.l2[i] = rng.complex() * 2.0;
            p2.l2[i] = rng.complex() * 2.0;
        }
        let known = roots.clone();
        for w in known {
            report.paths += 1;
            let mut cur = w;
            let mut ok = true;
            for (a, b) in [(&params, &p1), (&p1, &p2), (&p2, &params)] {
                match path::track(a, b, &patch, cur, &steps) {
                    PathEnd::Reached {
                        w, converged: true, ..
                    } => cur = w,
                    _ => {
                        ok = false;
                        break;
                    }
                }
            }
            if !ok {
                report.failed_paths += 1;
                continue;
            }
            if roots.iter().all(|r| root_distance(r, &cur) > SAME_ROOT) {
                roots.push(cur);
            }
        }
    }
    report.roots = roots.len();
    (
        StartSystem {
            params,
            patch,
            roots,
        },
        report,
    )
}

impl StartSystem {
    /// The stored start system (see `start_data.rs`).
    pub fn stored() -> StartSystem {
        let d = &super::start_data::DATA;
        let mut k = 0;
        let mut next = || {
            let c = C::new(d[k], d[k + 1]);
            k += 2;
            c
        };
        let mut pts =
            || -> [[C; 3]; 6] { std::array::from_fn(|_| std::array::from_fn(|_| next())) };
        let a = pts();
        let b = pts();
        let mut next = || {
            let c = C::new(d[k], d[k + 1]);
            k += 2;
            c
        };
        let l2 = std::array::from_fn(|_| next());
        let patch = std::array::from_fn(|_| next());
        let roots = (0..ASSEMBLY_MODES)
            .map(|_| std::array::from_fn(|_| next()))
            .collect();
        StartSystem {
            params: Params { a, b, l2 },
            patch,
            roots,
        }
    }

    /// The stored start system, parsed once per process (every solve uses it: its patch, and
    /// its roots for the homotopy).
    pub(crate) fn shared() -> &'static StartSystem {
        static STORED: std::sync::OnceLock<StartSystem> = std::sync::OnceLock::new();
        STORED.get_or_init(StartSystem::stored)
    }

    /// Number of roots.
    pub fn len(&self) -> usize {
        self.roots.len()
    }

    /// Whether it has no root.
    pub fn is_empty(&self) -> bool {
        self.roots.is_empty()
    }

    /// The largest residual `max |f(w)|` over the roots (equations scaled as stored).
    pub fn max_residual(&self) -> f64 {
        self.roots
            .iter()
            .map(|w| study::norm_inf(&study::eval(&self.params, &self.patch, w, None).f))
            .fold(0.0, f64::max)
    }

    /// The smallest pairwise distance between roots (relative, in ℙ⁷).
    pub fn min_separation(&self) -> f64 {
        let mut m = f64::INFINITY;
        for i in 0..self.roots.len() {
            for j in 0..i {
                m = m.min(root_distance(&self.roots[i], &self.roots[j]));
            }
        }
        m
    }

    /// Whether every root has a nonsingular Jacobian (so each is simple).
    pub fn all_simple(&self) -> bool {
        self.roots.iter().all(|w| {
            let e = study::eval(&self.params, &self.patch, w, None);
            study::solve(e.jac, e.f).is_some()
        })
    }

    /// Rust source of `start_data.rs` for this start system: one line per point, one for the
    /// squared lengths, one for the patch, one per root (so that no two blocks of lines repeat).
    pub fn to_source(&self, header: &str) -> String {
        let row = |cs: &[C]| -> String {
            let v: Vec<String> = cs
                .iter()
                .flat_map(|c| [format!("{:e}", c.re), format!("{:e}", c.im)])
                .collect();
            format!("    {},\n", v.join(", "))
        };
        let mut rows: Vec<String> = Vec::new();
        rows.extend(self.params.a.iter().map(|p| row(p)));
        rows.extend(self.params.b.iter().map(|p| row(p)));
        rows.push(row(&self.params.l2));
        rows.push(row(&self.patch));
        rows.extend(self.roots.iter().map(|w| row(w)));
        let n = 2 * (36 + 6 + 8 + 8 * self.roots.len());
        let mut s = String::new();
        for line in header.lines() {
            s += &format!("//! {line}\n");
        }
        s += "\n/// a (6×3), b (6×3), squared lengths (6), patch (8), then 40 roots (8 each); complex\n";
        s += "/// numbers as (re, im), a line per point, per vector, per root.\n";
        s += "#[rustfmt::skip]\n";
        s += &format!("pub(crate) const DATA: [f64; {n}] = [\n");
        s += &rows.concat();
        s += "];\n";
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stored data are exactly what the generator writes for them: `to_source` of the
    /// loaded start system reproduces `start_data.rs` byte for byte (layout and every digit:
    /// `{:e}` of an f64 round-trips).
    #[test]
    fn stored_start_system_is_what_to_source_writes() {
        let file = include_str!("start_data.rs");
        let header: Vec<&str> = file
            .lines()
            .take_while(|l| l.starts_with("//!"))
            .map(|l| l.trim_start_matches("//! "))
            .collect();
        assert_eq!(StartSystem::stored().to_source(&header.join("\n")), file);
    }
}
