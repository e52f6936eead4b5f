//! # forward-kinematics — where is the platform, given six leg lengths?
//!
//! ## The problem
//!
//! Leg i joins base point Aᵢ to platform point Bᵢ; find every pose `(R, t)` with
//! `|R Bᵢ + t − Aᵢ| = Lᵢ`, i = 1..6. A general 6-6 platform has **40** complex solutions
//! (assembly modes), real or complex (Ronga–Lazard–Mourrain, 1995; Husty 1996 reduces the
//! problem to a degree-40 univariate polynomial; Dietmaier 1998 found a platform with 40 real
//! modes).
//!
//! **Study parameters.** In frames with A₁ = B₁ = 0 and lengths scaled to O(1), write the
//! rotation as a quaternion q (`R v = q v q̄ / N(q)`) and the position of B₁ as `p = h q̄ / N(q)`.
//! Then `|R Bᵢ + p − Aᵢ|² N(q) = N(q Bᵢ − Aᵢ q + h)` and the FK is seven quadrics in
//! `w = (q, h) ∈ ℙ⁷`:
//!
//! ```text
//! h·h − L₁² q·q = 0                                   (leg 1)
//! h·q = 0                                             (Study quadric)
//! vᵢ·vᵢ + 2 h·vᵢ − (Lᵢ² − L₁²) q·q = 0,  vᵢ = q Bᵢ − Aᵢ q    (legs 2..6 minus leg 1:
//!                                                      linear in h)
//! ```
//!
//! plus a random affine patch `c·w = 1`. Its 40 isolated roots are the modes; it also has a
//! spurious component `q = 0, h·h = 0` at infinity, which is why a total-degree count (2⁷ = 128)
//! is far too high.
//!
//! **How all 40 are found: an elimination template first.** In the same frames, with the
//! rotation as the quaternion `(1, a, b, c)` and `t` the position of b₁, leg 1 is
//! `|t|² = ℓ₁²` and legs 2..6 (times `N = 1 + a² + b² + c²`, with `|t|²` replaced by `ℓ₁²`)
//! are cubics, linear in `t`: six equations in six unknowns with exactly 40 affine roots. A
//! `bezoutian::EliminationTemplate` — 485 products `m·fᵢ` of the equations, found once over a
//! prime field (`research/template.py`) — reduces them by one sparse LU to a 50×50 action
//! matrix for the multiplication by `a`, whose eigenvectors hold the 40 roots (10 eigenpairs
//! are spurious). Planar platforms and planar base-and-platform designs make that elimination
//! singular; they get templates of their own (477 and 423 rows). Frames are pre-rotated by fixed
//! rotations so that no coefficient vanishes by design. Each eigenpair is refined by Newton on
//! the Study system (`src/elimination.rs`).
//!
//! **Certificate.** A parameter family has at most as many isolated roots as its generic member
//! (40), so 40 pairwise-distinct nonsingular roots of the exact equations are all of them: the
//! result is then `Complete`. Anything less — a special platform (the symmetric planar nominal
//! design, whose 12 modes at infinity no affine chart sees), lengths at a singularity — falls back
//! to the homotopy, which says what it found ([`SolveOptions::method`] selects one route).
//!
//! **The fall-back: parameter homotopy, certified.** A generic *complex* platform with all
//! 40 roots is stored ([`StartSystem::stored`]; made once by monodromy,
//! [`generate_start_system`]: from one planted root, loops through random complex parameters
//! permute the roots until 40 are known). For a real platform, each stored root is continued
//! along the straight segment of parameters from the stored platform to the target (the
//! discriminant is a complex hypersurface, so a segment from a random complex point misses it
//! with probability one), by a Runge–Kutta predictor and a contracting Newton corrector
//! (`track.rs`), then polished by Newton. **Certification:** every endpoint's residual is
//! computed on the original length equations; endpoints that coincide at a *nonsingular* root
//! (a path jumped) or paths that failed are re-tracked through a random complex detour; the
//! result is `Complete` only when 40 paths end at 40 pairwise-distinct roots (or at singular
//! roots, counted with multiplicity). A singular endpoint reached by a single path means the
//! solution set is not finite (an isolated root of multiplicity m ends exactly m paths): refused
//! with [`FkError::NotIsolated`]. Real modes are polished once more by real Newton on the pose.
//!
//! **Speed** (docs/forward-kinematics.md §8): all 40 modes of Dietmaier's platform take about
//! 3.7 ms by elimination (the sparse LU and its solve about 40 %, the 50×50 eigenproblem a
//! quarter) and 9.9 ms by homotopy. Eliminations tried before this template and the sizes they needed are in §3 there.
//!
//! **Tracking FK** ([`track`]): Newton on the pose from a nearby one (a controller's previous
//! pose), with a report (iterations, residual, conditioning) and typed errors when it does not
//! converge or the pose is near a singularity.
//!
//! **Pose accuracy** ([`accuracy`]): where the true robot goes when a model of it commands a
//! grid of poses — both FKs above at work ([`accuracy::reach`]: tracking, the full solve as
//! fall-back), each model first aligned onto the truth by Kabsch.
//!
//! ## Example
//!
//! ```
//! use forward_kinematics::{solve_all, track, SolveOptions, TrackOptions};
//! let g = platform_model::builtin("nategh-agheli-2009-measured")?;
//! let target = g.home().rotated_about(&g.home().position, &nalgebra::Vector3::y_axis(), 0.1);
//! let lengths = g.leg_lengths(&target);
//! // the controller's question: the pose near the previous one
//! let near = track(&g, &lengths, g.home(), &TrackOptions::default())?;
//! approx::assert_relative_eq!(near.pose.rotation, target.rotation, epsilon = 1e-10);
//! // the classical question: every assembly mode
//! let all = solve_all(&g, &lengths, &SolveOptions::default())?;
//! assert_eq!(all.count_with_multiplicity(), 40);
//! assert!(all.solutions.iter().all(|s| s.residual_mm < 1e-6));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Sources
//!
//! - C. W. Wampler, *Forward displacement analysis of general six-in-parallel SPS (Stewart)
//!   platform manipulators using soma coordinates*, MMT 31 (1996): the Study/soma formulation as
//!   quadrics and the count 40 by continuation.
//! - M. L. Husty, *An algorithm for solving the direct kinematics of general Stewart–Gough
//!   platforms*, MMT 31 (1996): Study parameters, the equations linear in the dual part.
//! - P. Dietmaier, *The Stewart–Gough platform of general geometry can have 40 real postures*,
//!   ARK 1998: the test platform.
//! - E. Martyushev, *Forward kinematics of a general Stewart–Gough platform by elimination
//!   templates*, Mechanism and Machine Theory (2025): that an elimination template of a few hundred rows exists for this
//!   problem (his: 293 × 362, a 69×69 action matrix) and the quaternion-and-translation
//!   unknowns; our templates were found independently (`research/template.py`).
//! - M. Byröd, K. Josephson, K. Åström, *Fast and stable polynomial equation solving and its
//!   application to computer vision*, IJCV 84 (2009): the action-matrix template with a basis
//!   chosen from the permissible monomials.
//! - T.-Y. Lee, J.-K. Shim, *Improved dialytic elimination algorithm for the forward kinematics
//!   of the general Stewart–Gough platform*, MMT 38 (2003): a 15×15 dialytic route, not tried.
//! - A. J. Sommese, C. W. Wampler, *The Numerical Solution of Systems of Polynomials* (2005):
//!   parameter homotopy and monodromy.
//!
//! ## Dependencies and why
//!
//! - `platform-model`: [`Geometry`](platform_model::Geometry) and
//!   [`Pose`](platform_model::Pose).
//! - `bezoutian`: the elimination template (sparse LU, checked eigenpairs).
//! - `nalgebra`: 3×3 and 6×6 linear algebra of the pose Newton.
//! - `num-complex`: complex roots.
//! - `thiserror`: the typed [`FkError`].
//! - `serde`: the reports ([`report`], [`accuracy::AccuracyReport`]: what `--json` prints).
//!
//! The 8×8 complex solves of the tracker and of the refinement are a hand-written partially
//! pivoted elimination on stack arrays (no allocation in the inner loop).
#![deny(missing_docs)]

pub mod accuracy;
mod elimination;
mod error;
mod newton;
mod quat;
mod reference;
pub mod report;
mod solve;
mod start;
mod start_data;
mod system;
#[rustfmt::skip]
mod template_data;
#[rustfmt::skip]
mod template_planar_both_data;
#[rustfmt::skip]
mod template_planar_data;
mod track;

pub use error::FkError;
pub use newton::{TrackOptions, TrackTermination, Tracked, platform_radius, track};
pub use reference::dietmaier_1998;
pub use solve::{Assembly, Method, Route, Solution, SolveOptions, SolveTermination, solve_all};
pub use start::{ASSEMBLY_MODES, MonodromyReport, StartSystem, generate_start_system};
