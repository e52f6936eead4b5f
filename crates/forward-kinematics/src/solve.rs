//! Every assembly mode: the elimination template first, the parameter homotopy from the stored
//! start system when the template cannot certify its result, then Newton polishing of the real
//! modes.

use nalgebra::{Matrix3, Vector3};
use num_complex::Complex64 as C;
use platform_model::{Geometry, Pose};

use crate::certify::Certification;
use crate::elimination;
use crate::error::{EliminationFailure, FkError};
use crate::homotopy::{self, ASSEMBLY_MODES, StartSystem};
use crate::study::{self, Normalisation};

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
            .then(|| study::real_pose(&self.rotation, &self.position))
    }
    /// The real part of the pose (meaningful only as an approximation for a complex mode).
    pub fn real_part(&self) -> Pose {
        study::real_pose(&self.rotation, &self.position)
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
    pub elimination_note: Option<EliminationFailure>,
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
    for (side, pts) in [("base", g.base()), ("platform", g.platform())] {
        let c = pts.iter().sum::<Vector3<f64>>() / 6.0;
        let mut m = Matrix3::zeros();
        for p in pts {
            m += (p - c) * (p - c).transpose();
        }
        let mut s: Vec<f64> = m.symmetric_eigenvalues().iter().map(|x| x.abs()).collect();
        s.sort_by(|a, b| b.total_cmp(a));
        // relative 1e-18 on squared spreads: 1e-9 on distances, far below any real design
        if s[1] <= 1e-18 * s[0] {
            return Err(FkError::DegeneratePlatform { side });
        }
    }
    Ok(())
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
    let start = StartSystem::shared();
    if start.roots.len() != ASSEMBLY_MODES {
        return Err(FkError::StartSystem {
            stored: start.roots.len(),
            expected: ASSEMBLY_MODES,
        });
    }
    let certification = Certification {
        target: &target,
        patch: &start.patch,
        norm: &norm,
        geometry,
        lengths,
        real_tolerance: opts.real_tolerance,
    };
    let mut elimination_note = None;
    if opts.method != Method::Homotopy {
        match elimination::solve(&target, &start.patch) {
            Ok(found) => return Ok(certification.certify(found)),
            Err(failure) if opts.method == Method::Elimination => {
                return Err(FkError::EliminationUncertified { failure });
            }
            Err(failure) => elimination_note = Some(failure),
        }
    }
    let found = homotopy::track_all(start, &target, opts.attempts, opts.seed);
    let assembly = certification.certify(found);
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
