//! Typed errors of the calibration.

use thiserror::Error;

/// Why a calibration step could not be carried out.
///
/// [`SolveError::is_invalid_input`] tells input that is wrong (the user must fix the file) from
/// valid input that has no solution.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolveError {
    /// A pair has fewer than 4 poses.
    #[error(
        "pair ({p},{k}) has {got} poses, but at least 4 poses per pair are needed: with 3 the angles form a one-parameter family (the 4 equations of the pair give only 2 independent conditions on 3 angles), so the pair's attachment-point invariants are not determined"
    )]
    TooFewPoses {
        /// First clamped leg (1-based).
        p: usize,
        /// Second clamped leg (1-based).
        k: usize,
        /// Number of poses given.
        got: usize,
    },
    /// The algebraic stages need pairs (1, k).
    #[error(
        "pair ({p},{k}) does not clamp leg 1: stages 1-2 need pairs (1,k); such a pair can only be used by stage 3"
    )]
    PairWithoutLegOne {
        /// First clamped leg (1-based).
        p: usize,
        /// Second clamped leg (1-based).
        k: usize,
    },
    /// Two blocks clamp the same pair.
    #[error("pair ({p},{k}) appears twice in the measurements; merge its poses into one block")]
    DuplicatePair {
        /// First clamped leg (1-based).
        p: usize,
        /// Second clamped leg (1-based).
        k: usize,
    },
    /// Not enough pairs to identify every attachment point.
    #[error("{problem}")]
    NotEnoughPairs {
        /// What is missing.
        problem: String,
    },
    /// The leg-length data of a pair are not those of a rotation about a fixed axis.
    #[error("pair ({p},{k}): {problem}")]
    DegeneratePair {
        /// First clamped leg (1-based).
        p: usize,
        /// Second clamped leg (1-based).
        k: usize,
        /// What went wrong.
        problem: String,
    },
    /// The elimination step failed numerically.
    #[error("pair ({p},{k}): elimination failed: {message}")]
    Elimination {
        /// First clamped leg (1-based).
        p: usize,
        /// Second clamped leg (1-based).
        k: usize,
        /// The polynomial library's message.
        message: String,
    },
    /// No real candidate solution for a pair.
    #[error(
        "pair ({p},{k}): no real solution of the elimination (the two candidate roots are complex: tan²(θ/2) = {tau_sq:.3e}); the noise is far too large for these poses, or the data are not from a Gough platform with legs {p} and {k} clamped"
    )]
    NoRealCandidate {
        /// First clamped leg (1-based).
        p: usize,
        /// Second clamped leg (1-based).
        k: usize,
        /// τ² of the root pair ±τ (negative).
        tau_sq: f64,
    },
    /// Nothing survived to the end.
    #[error("no candidate calibration: {reason}")]
    NoSolution {
        /// Why.
        reason: String,
    },
    /// The nominal geometry cannot serve as a start.
    #[error("nominal geometry: {message}")]
    Nominal {
        /// What is wrong.
        message: String,
    },
}

impl SolveError {
    /// Whether the input itself is invalid (exit 2), rather than valid without a solution (exit 1).
    pub fn is_invalid_input(&self) -> bool {
        matches!(
            self,
            SolveError::TooFewPoses { .. }
                | SolveError::PairWithoutLegOne { .. }
                | SolveError::DuplicatePair { .. }
                | SolveError::NotEnoughPairs { .. }
                | SolveError::Nominal { .. }
        )
    }
}
