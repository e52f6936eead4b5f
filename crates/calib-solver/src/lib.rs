//! # calib-solver
//!
//! Self-calibration of a Gough–Stewart platform from its own leg lengths (after D. Daney,
//! *Self calibration of Gough platform using leg mobility constraints*, IFToMM 1999), with the
//! corrections of `docs/method.md`.
//!
//! ## The problem
//!
//! Legs 1 and k are clamped at a home pose, so the platform can only turn by θ about the axis
//! through b₁ and b_k; one free leg is driven to N_k ≥ 4 lengths and the four free lengths are
//! recorded. In the home frame (origin b₁, x towards b₂, b₃ in the xy-plane), free leg j at pose i:
//!
//! ```text
//! L_ij² = |a_j − R(v_k, θ_i) b_j|²,   v_k = b_k/|b_k|,
//! d_ij = (L_ij² − L_0j²)/2 = (1 − cos θ_i) X_j + sin θ_i Y_j,
//! X_j = b_jᵀ(I − v_k v_kᵀ) a_j,   Y_j = b_jᵀ [v_k]× a_j.
//! ```
//!
//! 1. **Stage 1** ([`stage1::stage1_bezoutian`]): per pair, D = F H has rank 2; the left null space gives
//!    bidegree-(2,2) curves in the half-angle tangents, and their Cayley–Bézout resultant is a
//!    degree-8 polynomial `c t⁴(t² + 1)(t² − τ²)`: every root is kept and classified (home,
//!    cyclic points, the mirror pair ±τ). [`stage1::stage1_linear`] is a closed-form cross-check.
//!    Three poses are not enough (the paper's claim is wrong: the angles then form a curve).
//! 2. **Stage 2** ([`stage2::stage2`]): `X = v_jᵀ(I − v_k v_kᵀ) u_j`, `Y = (v_j × v_k)·u_j` with
//!    `u_j = |b_j| a_j`: linear in u_j, variable projection over the 7 direction parameters by
//!    Levenberg–Marquardt, started from a global search over the pair axes
//!    ([`stage2::stage2_global`]: the Y have rank 3, so the axes depend on 6 − p angles, gridded)
//!    and from the nominal; |b_j| from the home equation (two roots).
//! 3. **Stage 3** ([`stage3::refine`]): maximum likelihood over every raw length, unknowns the 27
//!    coordinates and one angle per pose, analytic Jacobian ([`model::LengthModel::jacobian`]);
//!    covariance `σ²(JᵀJ)⁻¹` ([`stage3::Covariance`], through the Schur complement of the angle
//!    block: linear in the number of poses), which at the truth is the Cramér–Rao bound.
//! 4. **Ranking** ([`calibrate`]): every branch (stage-1 candidate per pair, one per class of
//!    exact point reflections) goes through stages 2–3, plus a start from the nominal; the exact symmetries — the mirror `z → −z` and the
//!    per-leg radial duals ([`radial_dual`]) — are added; candidates are ranked by residual
//!    (ties within the noise) and then by distance to the nominal.
//! 5. **Diagnosis** ([`diagnosis`]): normalised residuals of the best fit locate suspect
//!    readings (the w-test with σ given, Pope's τ-test with σ estimated, Bonferroni over the
//!    readings at a false-alarm rate of 0.001), a χ² test checks the residual against a given σ,
//!    and [`Calibration::check`] refuses a best fit the data contradict, one that determines the
//!    robot too poorly, or one implausibly far from the nominal; values that cannot be this
//!    robot's (unit slips, home lengths, strokes) are refused before solving.
//! 6. **Planning** ([`plan`]): pose angles within the leg strokes that minimise the Cramér–Rao
//!    bound at the nominal, the driven leg and the lengths to command, the predicted accuracy.
//!
//! ## Example
//!
//! ```
//! use platform_model::{builtin, simulate, Noise, Protocol, REFERENCE_ANGLES_DEG};
//! use calib_solver::{calibrate, CalibrationOptions};
//! let truth = builtin("nategh-agheli-2009-measured")?;
//! let nominal = builtin("nategh-agheli-2009")?;
//! let protocol = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::Uniform { amplitude: 0.001 }, 7);
//! let m = simulate(&truth, &protocol)?.measurements;
//! let cal = calibrate(&nominal, &m, &CalibrationOptions::default())?;
//! let best = cal.best();
//! let truth_h = truth.in_home_frame()?;
//! // the best candidate is the true robot to well under a millimetre at 1 µm noise …
//! assert!((best.geometry.base[3] - truth_h.base[3]).norm() < 1.0);
//! // … its residual is at the noise level, and the report says how sure it is
//! assert!(best.rms < 0.001);
//! let std = cal.best_std();
//! assert!(std.rms_base() > 0.0 && std.rms_base() < 1.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Layout
//!
//! The root holds what a user calls: [`calibrate`] (and [`calibrate_unchecked`], which keeps a
//! refused calibration for its report) and its [`Calibration`] of ranked [`Candidate`]s, [`plan`] and its [`Plan`], their options and errors. The stages are modules of
//! their own ([`stage1`], [`stage2`], [`stage3`], on the equations of [`model`]), as are the
//! outlier and residual tests ([`diagnosis`]), the user frames and the rigid alignment
//! ([`frames`]) and the Monte-Carlo studies ([`montecarlo`]). What a front end prints or
//! renders of these results — the `--json` schemas — are the types of [`report`].
//!
//! ## Dependencies
//!
//! - `bezoutian`: the Cayley–Bézout matrix, its determinant and all roots (stage 1).
//! - `platform-model`: geometry, frames, measurements.
//! - `nalgebra`: small dense linear algebra (SVDs of N×4 and 69×43 matrices).
//! - `levenberg-marquardt`: the MINPACK-style trust-region LM of stage 2, and the dense reference
//!   that stage 3's structured LM ([`stage3::refine`], a Schur complement of the angle block, 5–6× faster on
//!   this problem) is tested against ([`stage3::refine_dense`]).
//! - `num-complex`: complex roots; `serde`: the reports ([`report`], serialisable kinds);
//!   `thiserror`: [`SolveError`].
//! - `rand`, `rand_chacha`: the seeded robots near the nominal on which [`plan`] checks that a
//!   plan runs (ChaCha8: the same robots on every platform).
//! - `statrs`: the quantiles of the normal, Student-t and χ² distributions of the outlier and
//!   residual tests ([`diagnosis`]).
//! - `rayon`: stage 2 of the branches and stage 3 of the distinct starts run in parallel (they
//!   are independent); the result does not depend on the number of threads.
#![deny(missing_docs)]

mod calibrate;
pub mod diagnosis;
mod error;
pub mod frames;
pub mod model;
pub mod montecarlo;
mod plan;
pub mod report;
pub mod stage1;
pub mod stage2;
pub mod stage3;
pub mod systematic;

pub use calibrate::{
    Alternative, BranchReport, Calibration, CalibrationOptions, Candidate, CandidateId, Origin,
    calibrate, calibrate_unchecked, image, radial_dual, validate_pair_set, validate_pairs,
};
pub use error::{Degeneracy, PlanError, Search, SolveError, Warning};
pub use plan::{PairPlan, Plan, PlanOptions, exact_measurements, plan};
