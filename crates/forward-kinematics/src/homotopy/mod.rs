//! Every assembly mode by the certified parameter homotopy (the fall-back of the elimination).
//!
//! Each of the 40 roots of the stored start system ([`StartSystem::stored`], `start.rs`, its data
//! in `start_data.rs` written by `examples/start_system.rs`) is continued along the straight
//! segment of parameters to the target by the predictor–corrector of `path.rs`. Failed paths,
//! simple endpoints that coincide (one of the paths jumped) and singular endpoints that no other
//! path reaches are re-tracked through a random complex detour, for up to
//! [`crate::SolveOptions::attempts`] rounds; `certify.rs` then counts what the paths found.

mod path;
mod start;
mod start_data;

pub use start::{ASSEMBLY_MODES, MonodromyReport, StartSystem, generate_start_system};

pub(crate) use path::{END_TOLERANCE, RESIDUAL_FLOOR};

use num_complex::Complex64 as C;

use crate::certify::{End, Found, SIMPLE_GROUP, SINGULAR_GROUP};
use crate::solve::Route;
use crate::study::{self, N, Params, is_finite_pose, root_distance};
use path::{PathEnd, Steps};
use start::Rng;

/// A root whose Jacobian has a pivot ratio (≈ 1/condition) below this is singular: at 1e-10 a
/// rounding error of 1e-16 moves the root by 1e-6, the distance at which roots are grouped.
pub(crate) const SINGULAR_PIVOT: f64 = 1e-10;

/// `t` beyond which a path that stops is at its endpoint (singular, or at infinity).
const END_ZONE: f64 = 1.0 - 1e-4;

/// Tracks the 40 paths from `start` to `target`, then re-tracks the suspicious ones through
/// random detours (seeded by `seed`) for at most `attempts` rounds.
pub(crate) fn track_all(start: &StartSystem, target: &Params, attempts: usize, seed: u64) -> Found {
    let mut ends: Vec<End> = parallel_map(&start.roots, |w| {
        run_path(
            &[(&start.params, target)],
            &start.patch,
            *w,
            &Steps::default(),
        )
    });
    let mut paths = ASSEMBLY_MODES;
    let mut rng = Rng::new(seed);
    let mut rounds = 0;
    loop {
        let bad = suspicious(&ends);
        if bad.is_empty() || rounds >= attempts {
            break;
        }
        rounds += 1;
        let mid = detour(&mut rng);
        paths += bad.len();
        let again = parallel_map(&bad, |&i| {
            run_path(
                &[(&start.params, &mid), (&mid, target)],
                &start.patch,
                start.roots[i],
                &Steps::careful(),
            )
        });
        for (i, e) in bad.into_iter().zip(again) {
            if improves(&ends, i, &e) {
                ends[i] = e;
            }
        }
    }
    Found {
        ends,
        route: Route::Homotopy,
        paths,
        rounds,
    }
}

/// Whether a re-tracked end `e` of path `i` is better than its earlier end: not a failure, not a
/// simple root that another path already holds, not singular where the end was simple. (Both
/// members of a coinciding pair are re-tracked, and one of them was right: letting it land on a
/// third path's root would only move the coincidence there, round after round.)
fn improves(ends: &[End], i: usize, e: &End) -> bool {
    match e {
        End::Failed => false,
        End::Simple(w) => !ends.iter().enumerate().any(|(j, o)| {
            j != i && matches!(o, End::Simple(x) if root_distance(x, w) < SIMPLE_GROUP)
        }),
        // a singular or infinite end only replaces a failure: a simple end (even a shared one) is
        // nearer to certification
        End::Singular(_) | End::AtInfinity => matches!(ends[i], End::Failed),
    }
}

/// Random complex parameters of a detour.
fn detour(rng: &mut Rng) -> Params {
    let mut p = start::random_params(rng);
    for l in p.l2.iter_mut() {
        *l = rng.complex() * 2.0;
    }
    p
}

/// `items.map(f)` on the available cores (scoped threads, one contiguous chunk each; the paths
/// are independent and take similar times).
fn parallel_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(items.len().max(1));
    if threads <= 1 {
        return items.iter().map(f).collect();
    }
    let chunk = items.len().div_ceil(threads);
    std::thread::scope(|s| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .map(|c| s.spawn(|| c.iter().map(&f).collect::<Vec<R>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    })
}

/// One path through the parameter `segments` from the start root `w0`, classified at its end.
fn run_path(segments: &[(&Params, &Params)], patch: &[C; N], w0: [C; N], steps: &Steps) -> End {
    let mut w = w0;
    let last = segments.len() - 1;
    for (k, (a, b)) in segments.iter().enumerate() {
        let end = path::track(a, b, patch, w, steps);
        if k < last {
            match end {
                PathEnd::Reached {
                    w: e,
                    converged: true,
                } => w = e,
                _ => return End::Failed,
            }
            continue;
        }
        return classify(b, patch, end);
    }
    End::Failed
}

/// The end of the last segment, at the target `b`: simple when Newton converged at a nonsingular
/// Jacobian, singular when it did not (or when the tracker stopped just before `t = 1`), at
/// infinity when the rotation part vanished.
fn classify(b: &Params, patch: &[C; N], end: PathEnd) -> End {
    match end {
        PathEnd::Reached { w, converged } => {
            if !is_finite_pose(&w) {
                End::AtInfinity
            } else if converged
                && study::pivot_ratio(study::eval(b, patch, &w, None).jac) >= SINGULAR_PIVOT
            {
                End::Simple(w)
            } else {
                End::Singular(w)
            }
        }
        PathEnd::Failed { w, t } if t >= END_ZONE => {
            if !is_finite_pose(&w) {
                End::AtInfinity
            } else {
                // Newton converges linearly to a multiple root: enough steps for ~√ε
                let w = path::newton(b, patch, w, 40, END_TOLERANCE).map_or(w, |(x, _)| x);
                End::Singular(w)
            }
        }
        PathEnd::Failed { .. } => End::Failed,
    }
}

/// Paths to re-track: failed ones, every member of a group of simple endpoints that coincide
/// (two paths cannot end at one simple root: one of them jumped), and singular endpoints that no
/// other path reaches (an isolated root of multiplicity m ends m paths, so a lone singular end is
/// either a path that stalled near an ill-conditioned simple root or a curve of solutions; a
/// detour tells them apart: the first ends simple, the second singular again).
fn suspicious(ends: &[End]) -> Vec<usize> {
    let near = |i: usize, w: &[C; N], singular: bool| {
        ends.iter().enumerate().any(|(j, o)| {
            j != i
                && match (o, singular) {
                    (End::Simple(x), false) => root_distance(x, w) < SIMPLE_GROUP,
                    (End::Singular(x), true) => root_distance(x, w) < SINGULAR_GROUP,
                    _ => false,
                }
        })
    };
    ends.iter()
        .enumerate()
        .filter(|(i, e)| match e {
            End::Failed => true,
            End::Simple(w) => near(*i, w, false),
            End::Singular(w) => !near(*i, w, true),
            End::AtInfinity => false,
        })
        .map(|(i, _)| i)
        .collect()
}
