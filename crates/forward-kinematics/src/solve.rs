//! Every assembly mode: the elimination template first, the parameter homotopy from the stored
//! start system when the template cannot certify its result, then Newton polishing of the real
//! modes.

use nalgebra::{Matrix3, Vector3};
use num_complex::Complex64 as C;
use platform_model::{Geometry, Pose};

use crate::elimination;
use crate::error::FkError;
use crate::newton::{self, TrackOptions};
use crate::start::{self, ASSEMBLY_MODES, Rng, StartSystem};
use crate::system::{self, N, Normalisation, Params};

use crate::track::{self, PathEnd, Steps};

/// A root whose Jacobian has a pivot ratio (≈ 1/condition) below this is singular: at 1e-10 a
/// rounding error of 1e-16 moves the root by 1e-6, the distance at which roots are grouped.
const SINGULAR_PIVOT: f64 = 1e-10;

/// Options of [`solve_all`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// Re-tracking rounds for failed or coinciding paths (each through a new random complex
    /// detour). 3 is ample: a single round almost always certifies all 40.
    pub attempts: usize,
    /// Seed of the detours (results do not depend on it when certified).
    pub seed: u64,
    /// A mode is real when every imaginary part of its rotation and of its position divided by
    /// the platform size is below this. Simple roots are polished to ~1e-15, so 1e-8 separates
    /// rounding from genuinely complex modes (whose imaginary parts are O(1) except near a
    /// real/complex transition, where the mode is nearly double and reported as such).
    pub real_tolerance: f64,
    /// Which method: elimination with the homotopy as fall-back (the default), or one of them.
    pub method: Method,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            attempts: 3,
            seed: 1,
            real_tolerance: 1e-8,
            method: Method::Auto,
        }
    }
}

/// How [`solve_all`] finds the modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Method {
    /// The elimination template; when it does not certify 40 distinct simple roots (a special
    /// platform, lengths at a singularity, modes at infinity), the homotopy.
    #[default]
    Auto,
    /// The elimination template only: [`FkError::EliminationUncertified`] when it does not
    /// certify 40 distinct simple roots.
    Elimination,
    /// The certified parameter homotopy only.
    Homotopy,
}

/// Which method produced an [`Assembly`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Route {
    /// The elimination template (its action matrix's eigenpairs, refined by Newton).
    Elimination,
    /// The parameter homotopy (40 paths, re-tracked where needed).
    Homotopy,
}

/// One assembly mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// Rotation (platform frame → base frame), complex in general.
    pub rotation: [[C; 3]; 3],
    /// Position of the platform-frame origin in the base frame, complex in general.
    pub position: [C; 3],
    /// Whether the mode is real (then [`Solution::pose`] is it).
    pub real: bool,
    /// How many homotopy paths ended here (1 for a simple root; 2 or more at a singular pose).
    pub multiplicity: usize,
    /// Largest leg-length error `|ℓᵢ² − Lᵢ²| / (2 Lᵢ)` (mm; for a real mode exactly `|ℓᵢ − Lᵢ|`).
    pub residual_mm: f64,
    /// Largest `|ℓᵢ² − Lᵢ²|` relative to the size of the terms it sums, `|R Bᵢ|² + |t|² + |Aᵢ|² +
    /// Lᵢ²` (moduli): the residual at the scale of rounding (≈ 1e-16 when exact). Complex modes
    /// can have coordinates far larger than the robot, where `residual_mm` grows with them.
    pub relative_residual: f64,
    /// Whether the Study system is singular there (a double root: the lengths are at a
    /// singularity of the platform).
    pub singular: bool,
}

impl Solution {
    /// The pose, if the mode is real.
    pub fn pose(&self) -> Option<Pose> {
        self.real
            .then(|| system::real_pose(&self.rotation, &self.position))
    }
    /// The real part of the pose (meaningful only as an approximation for a complex mode).
    pub fn real_part(&self) -> Pose {
        system::real_pose(&self.rotation, &self.position)
    }
    /// Largest imaginary part of the rotation entries.
    pub fn imaginary_size(&self) -> f64 {
        self.rotation
            .iter()
            .flatten()
            .fold(0.0, |m, x| m.max(x.im.abs()))
    }
}

/// Whether the count was certified.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SolveTermination {
    /// Every one of the 40 paths ended at a finite root, and the roots are pairwise distinct (or
    /// coincide at a singular root, counted with multiplicity): all 40 modes.
    Complete,
    /// Every path is accounted for, but `at_infinity` of them ended on the spurious component
    /// `q = 0` at infinity: this (special) platform has only `finite` finite modes for these
    /// lengths, and all of them are listed (a parameter homotopy from a generic start reaches
    /// every isolated root of the target).
    AtInfinity {
        /// Finite modes, with multiplicity.
        finite: usize,
        /// Paths that went to infinity.
        at_infinity: usize,
    },
    /// `lost` paths failed even after re-tracking: the `found` modes are certified by their
    /// residuals, but the list may miss some.
    Incomplete {
        /// Modes found, with multiplicity.
        found: usize,
        /// Paths that failed or jumped onto another root.
        lost: usize,
    },
}

/// Every assembly mode found, with the certification.
#[derive(Debug, Clone, PartialEq)]
pub struct Assembly {
    /// The modes: real ones first (nearest to the home pose first), then complex ones.
    pub solutions: Vec<Solution>,
    /// Certified complete or not.
    pub termination: SolveTermination,
    /// Homotopy paths tracked, detours included (0 when the elimination certified the modes).
    pub paths: usize,
    /// Rounds of re-tracking used (0 by elimination).
    pub rounds: usize,
    /// Which method produced the modes.
    pub route: Route,
    /// Why the elimination was not used, when the homotopy ran under [`Method::Auto`].
    pub elimination_note: Option<String>,
}

impl Assembly {
    /// The real modes.
    pub fn real(&self) -> impl Iterator<Item = &Solution> {
        self.solutions.iter().filter(|s| s.real)
    }
    /// Number of modes counted with multiplicity (40 when complete).
    pub fn count_with_multiplicity(&self) -> usize {
        self.solutions.iter().map(|s| s.multiplicity).sum()
    }
    /// The real mode nearest to `pose` (position distance plus rotation angle times `size`).
    pub fn nearest_real(&self, pose: &Pose, size: f64) -> Option<Pose> {
        self.real()
            .filter_map(|s| s.pose())
            .min_by(|a, b| a.distance(pose, size).total_cmp(&b.distance(pose, size)))
    }
}

pub(crate) fn check_lengths(lengths: &[f64; 6]) -> Result<(), FkError> {
    for (i, l) in lengths.iter().enumerate() {
        if !l.is_finite() || *l <= 0.0 {
            return Err(FkError::InvalidLength {
                leg: i + 1,
                value: *l,
            });
        }
    }
    Ok(())
}

/// Refuses platforms without finitely many modes: all base (or all platform) points on a line.
fn check_platform(g: &Geometry) -> Result<(), FkError> {
    for (what, pts) in [("base", g.base()), ("platform", g.platform())] {
        let c = pts.iter().sum::<Vector3<f64>>() / 6.0;
        let mut m = Matrix3::zeros();
        for p in pts {
            m += (p - c) * (p - c).transpose();
        }
        let mut s: Vec<f64> = m.symmetric_eigenvalues().iter().map(|x| x.abs()).collect();
        s.sort_by(|a, b| b.total_cmp(a));
        // relative 1e-18 on squared spreads: 1e-9 on distances, far below any real design
        if s[1] <= 1e-18 * s[0] {
            return Err(FkError::DegeneratePlatform {
                reason: format!(
                    "all six {what} points lie on one line: the rotation about it is undetermined"
                ),
            });
        }
    }
    Ok(())
}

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

/// Where one homotopy path ended.
#[derive(Debug, Clone, Copy)]
enum End {
    /// At a nonsingular root (Newton converged quadratically).
    Simple([C; N]),
    /// At (or, the tracker having stopped just before `t = 1`, next to) a singular finite root.
    Singular([C; N]),
    /// At the spurious component `q = 0` at infinity: the target has fewer finite roots.
    AtInfinity,
    /// The tracker failed away from `t = 1`.
    Failed,
}

/// `t` beyond which a path that stops is at its endpoint (singular, or at infinity).
const END_ZONE: f64 = 1.0 - 1e-4;

fn run_path(segments: &[(&Params, &Params)], patch: &[C; N], w0: [C; N], steps: &Steps) -> End {
    let mut w = w0;
    let last = segments.len() - 1;
    for (k, (a, b)) in segments.iter().enumerate() {
        let end = track::track(a, b, patch, w, steps);
        if k < last {
            match end {
                PathEnd::Reached {
                    w: e,
                    converged: true,
                    ..
                } => w = e,
                _ => return End::Failed,
            }
            continue;
        }
        return match end {
            PathEnd::Reached { w, converged, .. } => {
                if !is_finite_pose(&w) {
                    End::AtInfinity
                } else if converged
                    && system::pivot_ratio(system::eval(b, patch, &w, None).jac) >= SINGULAR_PIVOT
                {
                    End::Simple(w)
                } else {
                    End::Singular(w)
                }
            }
            PathEnd::Failed { w, t, .. } if t >= END_ZONE => {
                if !is_finite_pose(&w) {
                    End::AtInfinity
                } else {
                    // Newton converges linearly to a multiple root: enough steps for ~√ε
                    let w =
                        track::newton(b, patch, w, 40, track::END_TOLERANCE).map_or(w, |(x, _)| x);
                    End::Singular(w)
                }
            }
            PathEnd::Failed { .. } => End::Failed,
        };
    }
    End::Failed
}

/// Whether `w` is a finite pose: the rotation part does not vanish (the Study system has a
/// spurious component `q = 0, h·h = 0` at infinity). Paths towards it are stopped by the tracker
/// with |q|/|h| ≈ 1e-7; finite modes of a platform of unit size have |q|/|h| of order 1.
fn is_finite_pose(w: &[C; N]) -> bool {
    let q = w[..4].iter().fold(0.0f64, |m, x| m.max(x.norm()));
    let h = w[4..].iter().fold(0.0f64, |m, x| m.max(x.norm()));
    q.is_finite() && h.is_finite() && q > 1e-4 * h
}

/// Every assembly mode of `geometry` with leg `lengths` (mm): 40 with multiplicity, real and
/// complex, each with its residual.
///
/// ```
/// use forward_kinematics::{solve_all, SolveOptions, SolveTermination};
/// let g = platform_model::builtin("nategh-agheli-2009-measured")?;
/// let pose = g.home().rotated_about(&g.home().position, &nalgebra::Vector3::z_axis(), 0.2);
/// let all = solve_all(&g, &g.leg_lengths(&pose), &SolveOptions::default())?;
/// assert_eq!(all.termination, SolveTermination::Complete);
/// assert_eq!(all.count_with_multiplicity(), 40);
/// // the planted pose is one of the real modes
/// let found = all.nearest_real(&pose, 100.0).unwrap();
/// approx::assert_relative_eq!(found.position, pose.position, epsilon = 1e-8);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn solve_all(
    geometry: &Geometry,
    lengths: &[f64; 6],
    opts: &SolveOptions,
) -> Result<Assembly, FkError> {
    check_lengths(lengths)?;
    check_platform(geometry)?;
    let (norm, target) = Normalisation::of(geometry, lengths);
    let start = StartSystem::stored();
    if start.roots.len() != ASSEMBLY_MODES {
        return Err(FkError::StartSystem(format!(
            "{} roots stored instead of {ASSEMBLY_MODES}",
            start.roots.len()
        )));
    }
    let mut elimination_note = None;
    if opts.method != Method::Homotopy {
        match by_elimination(&target, &start.patch) {
            Ok(ends) => {
                let mut a = certify(
                    &ends,
                    &target,
                    &start.patch,
                    &norm,
                    geometry,
                    lengths,
                    opts,
                    0,
                    0,
                );
                a.route = Route::Elimination;
                return Ok(a);
            }
            Err(reason) if opts.method == Method::Elimination => {
                return Err(FkError::EliminationUncertified { reason });
            }
            Err(reason) => elimination_note = Some(reason),
        }
    }
    let mut ends: Vec<End> = parallel_map(&start.roots, |w| {
        run_path(
            &[(&start.params, &target)],
            &start.patch,
            *w,
            &Steps::default(),
        )
    });
    let mut paths = ASSEMBLY_MODES;
    let mut rng = Rng::new(opts.seed);
    let mut rounds = 0;
    loop {
        let bad = suspicious(&ends);
        if bad.is_empty() || rounds >= opts.attempts {
            break;
        }
        rounds += 1;
        let mid = detour(&mut rng);
        paths += bad.len();
        let again = parallel_map(&bad, |&i| {
            run_path(
                &[(&start.params, &mid), (&mid, &target)],
                &start.patch,
                start.roots[i],
                &Steps::careful(),
            )
        });
        // a re-tracked end replaces the earlier one only if it is better: not a failure, not a
        // simple root that another path already holds, not singular where the end was simple. (Both members of a coinciding pair
        // are re-tracked, and one of them was right: letting it land on a third path's root
        // would only move the coincidence there, round after round.)
        for (i, e) in bad.into_iter().zip(again) {
            let better = match &e {
                End::Failed => false,
                End::Simple(w) => !ends.iter().enumerate().any(|(j, o)| {
                    j != i
                        && matches!(o, End::Simple(x) if start::root_distance(x, w) < SIMPLE_GROUP)
                }),
                // a singular or infinite end only replaces a failure: a simple end (even a
                // shared one) is nearer to certification
                End::Singular(_) | End::AtInfinity => matches!(ends[i], End::Failed),
            };
            if better {
                ends[i] = e;
            }
        }
    }
    let assembly = certify(
        &ends,
        &target,
        &start.patch,
        &norm,
        geometry,
        lengths,
        opts,
        paths,
        rounds,
    );
    // an isolated root of multiplicity m is the endpoint of exactly m paths: a singular endpoint
    // that no other path reaches lies on a curve or surface of solutions
    let lone_singular = assembly
        .solutions
        .iter()
        .filter(|s| s.singular && s.multiplicity == 1)
        .count();
    if lone_singular > 0 {
        return Err(FkError::NotIsolated { lone_singular });
    }
    Ok(Assembly {
        elimination_note,
        ..assembly
    })
}

/// Newton steps from an eigenpair of the template. Most candidates are accurate to ~1e-8 and
/// are at rounding level after two or three steps; a few start far off (a root with large
/// coordinates, read from an ill-conditioned eigenvector) and wander before converging
/// quadratically: with 12 steps, 2 of 150 random platforms kept a root at 1e-12 relative
/// residual instead of 1e-14 (`examples/stress.rs`); with 30, none. Spurious candidates stop
/// early (a singular Jacobian) or end unconverged and are dropped.
const ELIMINATION_NEWTON: usize = 30;

/// Plain Newton on the Study system from a template candidate (no contraction test: a
/// candidate that converges to a root found already is a duplicate, removed by the caller, and
/// the count then falls short of 40 — never a false certificate). Accepted when the end point is
/// finite, nonsingular and at the equations' rounding floor.
fn refine(target: &Params, patch: &[C; N], mut w: [C; N]) -> Option<[C; N]> {
    // the iterate with the smallest residual: at the rounding floor Newton's last steps jitter
    let mut best: Option<(f64, [C; N])> = None;
    let mut converged = false;
    for _ in 0..=ELIMINATION_NEWTON {
        let e = system::eval(target, patch, &w, None);
        let r = system::norm_inf(&e.f);
        if !r.is_finite() {
            break;
        }
        if best.is_none_or(|(b, _)| r < b) {
            best = Some((r, w));
        }
        if converged {
            break;
        }
        let dx = system::solve(e.jac, e.f.map(|x| -x))?;
        for (wi, d) in w.iter_mut().zip(&dx) {
            *wi += d;
        }
        let size = system::norm_inf(&dx) / (1.0 + system::norm_inf(&w));
        converged = size <= track::END_TOLERANCE;
    }
    let (r, w) = best?;
    let floor = track::RESIDUAL_FLOOR * system::norm_inf(&w).powi(2).max(1.0);
    (is_finite_pose(&w)
        && r <= floor
        && system::pivot_ratio(system::eval(target, patch, &w, None).jac) >= SINGULAR_PIVOT)
        .then_some(w)
}

/// The 40 roots by the elimination template, as certified simple endpoints; `Err` says why not
/// (then the homotopy runs). Tries the attempts of [`elimination::attempts`] in turn.
fn by_elimination(target: &Params, patch: &[C; N]) -> Result<Vec<End>, String> {
    // every root kept is a certified simple root of the exact equations, whichever attempt
    // found it: the attempts pool their roots
    let mut roots: Vec<[C; N]> = Vec::with_capacity(ASSEMBLY_MODES);
    let mut notes = Vec::new();
    for (kind, p, q) in elimination::attempts(target) {
        let candidates = match elimination::candidates(target, kind, p, q) {
            Ok(c) => c,
            Err(e) => {
                notes.push(format!("{kind:?} template: {e}"));
                continue;
            }
        };
        let before = roots.len();
        let refined = candidates
            .iter()
            .filter_map(|w| elimination::on_patch(w, patch).and_then(|w| refine(target, patch, w)));
        for w in refined {
            if roots
                .iter()
                .all(|r| start::root_distance(r, &w) >= SIMPLE_GROUP)
            {
                roots.push(w);
            }
        }
        match roots.len() {
            ASSEMBLY_MODES => return Ok(roots.into_iter().map(End::Simple).collect()),
            n if n > ASSEMBLY_MODES => {
                return Err(format!(
                    "{n} distinct simple roots, more than the {ASSEMBLY_MODES} a platform can \
                     have: roots closer than the grouping distance"
                ));
            }
            n => notes.push(format!(
                "{kind:?} template: {} new distinct simple roots, {n} in all",
                n - before
            )),
        }
    }
    Err(format!(
        "the elimination certified {} of {ASSEMBLY_MODES} roots ({})",
        roots.len(),
        notes.join("; ")
    ))
}

/// Paths to re-track: failed ones, every member of a group of simple endpoints that coincide
/// (two paths cannot end at one simple root: one of them jumped), and singular endpoints that no
/// other path reaches (an isolated root of multiplicity m ends m paths, so a lone singular end is
/// either a path that stalled near an ill-conditioned simple root or a curve of solutions; a
/// detour tells them apart: the first ends simple, the second singular again).
fn suspicious(ends: &[End]) -> Vec<usize> {
    let mut bad = Vec::new();
    for (i, e) in ends.iter().enumerate() {
        match e {
            End::Failed => bad.push(i),
            End::Simple(w) => {
                let twin = ends.iter().enumerate().any(|(j, o)| {
                    j != i
                        && matches!(o, End::Simple(x) if start::root_distance(x, w) < SIMPLE_GROUP)
                });
                if twin {
                    bad.push(i);
                }
            }
            End::Singular(w) => {
                let company = ends.iter().enumerate().any(|(j, o)| {
                    j != i
                        && matches!(o, End::Singular(x) if start::root_distance(x, w) < SINGULAR_GROUP)
                });
                if !company {
                    bad.push(i);
                }
            }
            End::AtInfinity => {}
        }
    }
    bad
}

/// Simple roots closer than this (relative, in ℙ⁷) are one root: simple roots are accurate to
/// ~1e-14, and distinct roots of the test platforms are ≥ 1e-4 apart.
const SIMPLE_GROUP: f64 = 1e-8;
/// Singular roots are only accurate to ~ε^(1/m) for multiplicity m (1e-8 for a double root, 1e-2
/// for m = 8: a pose where three motions are invisible to first order): singular endpoints within
/// 1e-2 (relative, in ℙ⁷) are one root. Two distinct singular roots that close would be a
/// degenerate platform in itself.
const SINGULAR_GROUP: f64 = 1e-2;

fn residual_of(p: &Params, patch: &[C; N], w: &[C; N]) -> f64 {
    system::norm_inf(&system::eval(p, patch, w, None).f)
}

/// Groups endpoints into roots (with multiplicity), polishes and classifies them.
#[allow(clippy::too_many_arguments)]
fn certify(
    ends: &[End],
    target: &Params,
    patch: &[C; N],
    norm: &Normalisation,
    geometry: &Geometry,
    lengths: &[f64; 6],
    opts: &SolveOptions,
    paths: usize,
    rounds: usize,
) -> Assembly {
    let mut groups: Vec<([C; N], usize, bool)> = Vec::new();
    let mut lost = 0;
    for e in ends {
        match e {
            End::Simple(w) => {
                if groups
                    .iter()
                    .any(|(g, _, s)| !s && start::root_distance(g, w) < SIMPLE_GROUP)
                {
                    lost += 1; // a jumped path that re-tracking did not repair
                } else {
                    groups.push((*w, 1, false));
                }
            }
            End::Singular(w) => {
                match groups
                    .iter_mut()
                    .find(|(g, _, s)| *s && start::root_distance(g, w) < SINGULAR_GROUP)
                {
                    Some((g, m, _)) => {
                        *m += 1;
                        // keep the member closest to a root (smallest equations)
                        if residual_of(target, patch, w) < residual_of(target, patch, g) {
                            *g = *w;
                        }
                    }
                    None => groups.push((*w, 1, true)),
                }
            }
            End::AtInfinity => {}
            End::Failed => lost += 1,
        }
    }
    let at_infinity = ends.iter().filter(|e| matches!(e, End::AtInfinity)).count();
    let size = norm.scale;
    let mut solutions: Vec<Solution> = groups
        .iter()
        .map(|(w, m, singular)| {
            let (rotation, position) = norm.pose_of(w);
            let imag = rotation
                .iter()
                .flatten()
                .map(|x| x.im.abs())
                .chain(position.iter().map(|x| x.im.abs() / size))
                .fold(0.0, f64::max);
            let real_tol = if *singular {
                opts.real_tolerance.sqrt()
            } else {
                opts.real_tolerance
            };
            let (residual_mm, relative_residual) =
                complex_residual(geometry, lengths, &rotation, &position);
            let mut s = Solution {
                rotation,
                position,
                real: imag <= real_tol,
                multiplicity: *m,
                residual_mm,
                relative_residual,
                singular: *singular,
            };
            if s.real {
                polish_real(&mut s, geometry, lengths, size);
            }
            s
        })
        .collect();
    let home = *geometry.home();
    solutions.sort_by(|a, b| match (a.real, b.real) {
        (true, false) => std::cmp::Ordering::Less,
        (false, true) => std::cmp::Ordering::Greater,
        (true, true) => a
            .real_part()
            .distance(&home, size)
            .total_cmp(&b.real_part().distance(&home, size)),
        (false, false) => a.imaginary_size().total_cmp(&b.imaginary_size()),
    });
    let found: usize = solutions.iter().map(|s| s.multiplicity).sum();
    let termination = if lost > 0 {
        SolveTermination::Incomplete { found, lost }
    } else if at_infinity > 0 {
        SolveTermination::AtInfinity {
            finite: found,
            at_infinity,
        }
    } else {
        SolveTermination::Complete
    };
    Assembly {
        solutions,
        termination,
        paths,
        rounds,
        route: Route::Homotopy,
        elimination_note: None,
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
/// homotopy); kept only if it does not make the residual worse.
fn polish_real(s: &mut Solution, g: &Geometry, lengths: &[f64; 6], size: f64) {
    let start = s.real_part();
    let opts = TrackOptions {
        max_iterations: 6,
        tolerance_mm: 1e-13 * size,
        max_condition: f64::INFINITY,
    };
    let candidate = match newton::track(g, lengths, &start, &opts) {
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
