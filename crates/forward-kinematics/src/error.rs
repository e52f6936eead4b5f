//! Typed errors of the forward kinematics.

use bezoutian::BezoutianError;
use platform_model::Num;

use crate::templates::Template;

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
    /// The platform has no finite set of assembly modes: all six base or all six platform points
    /// on one line, so the rotation about that line is free.
    #[error(
        "degenerate platform: all six {side} points lie on one line: the rotation about it is undetermined"
    )]
    DegeneratePlatform {
        /// Which points: `"base"` or `"platform"`.
        side: &'static str,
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
    #[error("the elimination did not certify every assembly mode: {failure}")]
    EliminationUncertified {
        /// What the templates gave.
        failure: EliminationFailure,
    },
    /// The stored start system does not hold 40 roots (should never happen: it is checked by the
    /// tests).
    #[error("start system: {stored} roots stored instead of {expected}")]
    StartSystem {
        /// Roots stored.
        stored: usize,
        /// Roots a start system must have.
        expected: usize,
    },
}

/// Why the elimination did not certify the 40 assembly modes (then [`crate::Method::Auto`] runs
/// the homotopy, and [`crate::Assembly::elimination_note`] keeps this).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EliminationFailure {
    /// Every attempt ran and fewer than 40 distinct simple roots were certified (a special
    /// platform, lengths at a singularity, modes at infinity, or roots lost to ill-conditioned
    /// eigenvectors).
    #[error(
        "the elimination certified {certified} of 40 roots ({})",
        list(attempts)
    )]
    TooFew {
        /// Distinct simple roots certified, pooled over the attempts.
        certified: usize,
        /// What each attempt gave, in order.
        attempts: Vec<Attempt>,
    },
    /// An attempt brought the count above 40: two distinct roots are closer than the grouping
    /// distance (so no count can be certified).
    #[error(
        "{found} distinct simple roots after the {template}, more than the 40 a platform can have: roots closer than the grouping distance"
    )]
    TooMany {
        /// Distinct simple roots counted.
        found: usize,
        /// The attempt that went above 40.
        template: Template,
    },
    /// Two certified roots are so close that they may be the spread of one multiple root
    /// (lengths at or near a singularity): the count cannot be certified by the elimination.
    #[error(
        "two roots of the {template} only {distance:.1e} apart: a multiple root (lengths at a singularity?) is left to the homotopy"
    )]
    Clustered {
        /// Their distance (relative, as points of ℙ⁷ on the patch).
        distance: f64,
        /// The attempt that found them.
        template: Template,
    },
}

/// One attempt of the elimination: a template with its pre-rotations.
#[derive(Debug, Clone, PartialEq)]
pub struct Attempt {
    /// The template tried.
    pub template: Template,
    /// What it gave.
    pub outcome: AttemptOutcome,
}

/// What one attempt of the elimination gave.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum AttemptOutcome {
    /// The template refused the instance (a singular elimination, every digit lost).
    Refused(BezoutianError),
    /// Its candidates, refined, gave `new` distinct simple roots not found before: `total`
    /// after it.
    Roots {
        /// Roots this attempt added.
        new: usize,
        /// Roots certified so far.
        total: usize,
    },
}

impl std::fmt::Display for Attempt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.outcome {
            AttemptOutcome::Refused(e) => write!(f, "{}: {e}", self.template),
            AttemptOutcome::Roots { new, total } => write!(
                f,
                "{}: {new} new distinct simple roots, {total} in all",
                self.template
            ),
        }
    }
}

fn list(attempts: &[Attempt]) -> String {
    attempts
        .iter()
        .map(Attempt::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}
