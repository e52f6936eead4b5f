//! Certification: endpoints (of homotopy paths, or template candidates refined by Newton)
//! grouped into roots with their multiplicity, read as poses, polished, classified and counted.
//!
//! The inputs that every certification of one request shares — the target system, its patch,
//! the frames and the request itself — are held by [`Certification`] (as HomotopyContinuation.jl's
//! `certification.jl` keeps its inputs in one cache), so each route hands over only what it
//! found: its endpoints, and how many paths and rounds it took.

use num_complex::Complex64 as C;
use platform_model::{Geometry, Pose};

use crate::solve::{Assembly, Route, Solution, SolveTermination};
use crate::study::root_distance;
use crate::study::{self, N, Normalisation, Params};
use crate::tracking::{self, TrackOptions};

/// Simple roots closer than this (relative, in ℙ⁷) are one root: simple roots are accurate to
/// ~1e-14, and distinct roots of the test platforms are ≥ 1e-4 apart.
pub(crate) const SIMPLE_GROUP: f64 = 1e-8;
/// Singular roots are only accurate to ~ε^(1/m) for multiplicity m (1e-8 for a double root, 1e-2
/// for m = 8: a pose where three motions are invisible to first order): singular endpoints within
/// 1e-2 (relative, in ℙ⁷) are one root. Two distinct singular roots that close would be a
/// degenerate platform in itself.
pub(crate) const SINGULAR_GROUP: f64 = 1e-2;

/// Where one homotopy path (or one refined template candidate) ended.
#[derive(Debug, Clone, Copy)]
pub(crate) enum End {
    /// At a nonsingular root (Newton converged quadratically).
    Simple([C; N]),
    /// At (or, the tracker having stopped just before `t = 1`, next to) a singular finite root.
    Singular([C; N]),
    /// At the spurious component `q = 0` at infinity: the target has fewer finite roots.
    AtInfinity,
    /// The tracker failed away from `t = 1`.
    Failed,
}

/// What a route found: its endpoints, the paths tracked and the re-tracking rounds (both 0 for
/// the elimination).
pub(crate) struct Found {
    pub ends: Vec<End>,
    pub route: Route,
    pub paths: usize,
    pub rounds: usize,
}

/// The inputs of one request's certification.
pub(crate) struct Certification<'a> {
    /// The Study system of the request (normalised frames).
    pub target: &'a Params,
    /// The affine patch of ℙ⁷ the endpoints lie on.
    pub patch: &'a [C; N],
    /// The map back to the geometry's frames.
    pub norm: &'a Normalisation,
    /// The platform.
    pub geometry: &'a Geometry,
    /// The leg lengths asked for (mm).
    pub lengths: &'a [f64; 6],
    /// [`crate::SolveOptions::real_tolerance`].
    pub real_tolerance: f64,
}

/// A root: a representative endpoint, how many endpoints it gathers, and whether it is singular.
struct Group {
    w: [C; N],
    multiplicity: usize,
    singular: bool,
}

impl Certification<'_> {
    /// Groups the endpoints into roots (with multiplicity), reads each as a pose (polished by real
    /// Newton when real), orders them (real ones nearest home first, then complex ones least
    /// imaginary first) and says whether the count is certified.
    pub fn certify(&self, found: Found) -> Assembly {
        let (groups, lost) = self.group(&found.ends);
        let at_infinity = found
            .ends
            .iter()
            .filter(|e| matches!(e, End::AtInfinity))
            .count();
        let mut solutions: Vec<Solution> = groups.iter().map(|g| self.solution(g)).collect();
        self.order(&mut solutions);
        let found_modes: usize = solutions.iter().map(|s| s.multiplicity).sum();
        let termination = if lost > 0 {
            SolveTermination::Incomplete {
                found: found_modes,
                lost,
            }
        } else if at_infinity > 0 {
            SolveTermination::AtInfinity {
                finite: found_modes,
                at_infinity,
            }
        } else {
            SolveTermination::Complete
        };
        Assembly {
            solutions,
            termination,
            paths: found.paths,
            rounds: found.rounds,
            route: found.route,
            elimination_note: None,
        }
    }

    /// Simple endpoints at one root are a jumped path that re-tracking did not repair (counted
    /// as lost); singular endpoints within [`SINGULAR_GROUP`] are one root of that multiplicity,
    /// represented by the endpoint with the smallest equations.
    fn group(&self, ends: &[End]) -> (Vec<Group>, usize) {
        let mut groups: Vec<Group> = Vec::new();
        let mut lost = 0;
        for e in ends {
            match e {
                End::Simple(w) => {
                    if groups
                        .iter()
                        .any(|g| !g.singular && root_distance(&g.w, w) < SIMPLE_GROUP)
                    {
                        lost += 1;
                    } else {
                        groups.push(Group {
                            w: *w,
                            multiplicity: 1,
                            singular: false,
                        });
                    }
                }
                End::Singular(w) => {
                    match groups
                        .iter_mut()
                        .find(|g| g.singular && root_distance(&g.w, w) < SINGULAR_GROUP)
                    {
                        Some(g) => {
                            g.multiplicity += 1;
                            if self.residual(w) < self.residual(&g.w) {
                                g.w = *w;
                            }
                        }
                        None => groups.push(Group {
                            w: *w,
                            multiplicity: 1,
                            singular: true,
                        }),
                    }
                }
                End::AtInfinity => {}
                End::Failed => lost += 1,
            }
        }
        (groups, lost)
    }

    fn residual(&self, w: &[C; N]) -> f64 {
        study::norm_inf(&study::eval(self.target, self.patch, w, None).f)
    }

    /// One root as a mode: its pose in the geometry's frames, real or not (a singular root's
    /// imaginary parts are only accurate to the square root of the tolerance), its residuals,
    /// and for a real mode the last rounding removed by real Newton.
    fn solution(&self, g: &Group) -> Solution {
        let size = self.norm.scale;
        let (rotation, position) = self.norm.pose_of(&g.w);
        let imag = rotation
            .iter()
            .flatten()
            .map(|x| x.im.abs())
            .chain(position.iter().map(|x| x.im.abs() / size))
            .fold(0.0, f64::max);
        let real_tol = if g.singular {
            self.real_tolerance.sqrt()
        } else {
            self.real_tolerance
        };
        let (residual_mm, relative_residual) =
            complex_residual(self.geometry, self.lengths, &rotation, &position);
        let mut s = Solution {
            rotation,
            position,
            real: imag <= real_tol,
            multiplicity: g.multiplicity,
            residual_mm,
            relative_residual,
            singular: g.singular,
        };
        if s.real {
            polish_real(&mut s, self.geometry, self.lengths, size);
        }
        s
    }

    /// Real modes first, nearest to the home pose first; then complex ones, least imaginary
    /// first.
    fn order(&self, solutions: &mut [Solution]) {
        let home = *self.geometry.home();
        let size = self.norm.scale;
        solutions.sort_by(|a, b| match (a.real, b.real) {
            (true, false) => std::cmp::Ordering::Less,
            (false, true) => std::cmp::Ordering::Greater,
            (true, true) => a
                .real_part()
                .distance(&home, size)
                .total_cmp(&b.real_part().distance(&home, size)),
            (false, false) => a.imaginary_size().total_cmp(&b.imaginary_size()),
        });
    }
}

/// `max |ℓᵢ² − Lᵢ²| / (2 Lᵢ)` for a complex pose (bilinear squares, no conjugation), and the same
/// relative to the size of the terms (see [`Solution::relative_residual`]).
fn complex_residual(g: &Geometry, lengths: &[f64; 6], r: &[[C; 3]; 3], t: &[C; 3]) -> (f64, f64) {
    let mut abs = 0.0f64;
    let mut rel = 0.0f64;
    for i in 0..6 {
        let b = g.platform()[i];
        let a = g.base()[i];
        let mut l2 = C::new(0.0, 0.0);
        let mut size = lengths[i] * lengths[i] + a.norm_squared();
        for k in 0..3 {
            let rb = r[k][0] * b[0] + r[k][1] * b[1] + r[k][2] * b[2];
            let x = rb + t[k] - a[k];
            l2 += x * x;
            size += rb.norm_sqr() + t[k].norm_sqr();
        }
        let e = (l2 - lengths[i] * lengths[i]).norm();
        abs = abs.max(e / (2.0 * lengths[i]));
        rel = rel.max(e / size);
    }
    (abs, rel)
}

/// Real Newton on the pose from the real part (to remove the last rounding of the complex
/// computation); kept only if it does not make the residual worse.
fn polish_real(s: &mut Solution, g: &Geometry, lengths: &[f64; 6], size: f64) {
    let start = s.real_part();
    let opts = TrackOptions {
        max_iterations: 6,
        tolerance_mm: 1e-13 * size,
        max_condition: f64::INFINITY,
    };
    let candidate = match tracking::track(g, lengths, &start, &opts) {
        Ok(t) => t.pose,
        Err(_) => start,
    };
    let residual = |p: &Pose| {
        g.leg_lengths(p)
            .iter()
            .zip(lengths)
            .map(|(l, t)| (l - t).abs())
            .fold(0.0, f64::max)
    };
    let (r0, r1) = (residual(&start), residual(&candidate));
    let best = if r1 <= r0 { candidate } else { start };
    s.rotation =
        std::array::from_fn(|i| std::array::from_fn(|j| C::new(best.rotation[(i, j)], 0.0)));
    s.position = std::array::from_fn(|k| C::new(best.position[k], 0.0));
    s.residual_mm = r0.min(r1);
    s.relative_residual = complex_residual(g, lengths, &s.rotation, &s.position).1;
}
