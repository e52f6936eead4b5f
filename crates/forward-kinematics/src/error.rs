//! Typed errors of the forward kinematics.

use platform_model::Num;

/// Why a forward-kinematics request was refused or failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FkError {
    /// A leg length is not a positive finite number.
    #[error(
        "leg {leg}: length {} is not a positive finite number",
        Num(*.value)
    )]
    InvalidLength {
        /// Leg (1-based).
        leg: usize,
        /// The value given.
        value: f64,
    },
    /// The platform has no finite set of assembly modes (e.g. all platform or all base points on
    /// one line: the rotation about that line is free).
    #[error("degenerate platform: {reason}")]
    DegeneratePlatform {
        /// What is degenerate.
        reason: String,
    },
    /// The assembly modes are not isolated: `lone_singular` homotopy paths end at singular points
    /// that no other path reaches, which an isolated root of multiplicity m never does (exactly m
    /// paths end there). The solution set has a curve or surface (a self-motion, an architecture
    /// singularity), so no finite list of poses is returned.
    #[error(
        "the assembly modes are not isolated: {lone_singular} homotopy paths end at singular points no other path reaches (a self-motion or an architecturally singular platform)"
    )]
    NotIsolated {
        /// Paths ending alone at a singular point.
        lone_singular: usize,
    },
    /// Tracking Newton did not converge from the start pose.
    #[error(
        "tracking FK did not converge in {iterations} iterations (largest length error {residual_mm:.3e} mm)"
    )]
    NotConverged {
        /// Iterations run.
        iterations: usize,
        /// Largest |length − target| at the last iterate (mm).
        residual_mm: f64,
    },
    /// The pose is at (or numerically near) a singularity of the leg Jacobian, where the six
    /// lengths do not determine it locally.
    #[error(
        "the pose is near a singularity: condition number {condition:.3e} of the scaled leg Jacobian exceeds {limit:.1e}"
    )]
    NearSingular {
        /// 1-norm condition number of the scaled leg Jacobian.
        condition: f64,
        /// The limit set in the options.
        limit: f64,
    },
    /// [`crate::Method::Elimination`] was asked for and the elimination template did not certify
    /// 40 distinct simple roots (a special platform, lengths at a singularity, modes at
    /// infinity; [`crate::Method::Auto`] then runs the homotopy).
    #[error("the elimination did not certify every assembly mode: {reason}")]
    EliminationUncertified {
        /// What the template gave.
        reason: String,
    },
    /// The start system data is inconsistent (should never happen: it is checked by the tests).
    #[error("start system: {0}")]
    StartSystem(String),
}
