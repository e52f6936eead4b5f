//! The crate's error type.

/// Every failure of the crate, with fields saying what failed and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BezoutianError {
    /// A division by a zero polynomial or a zero coefficient was requested.
    #[error("division by zero in {what}")]
    DivisionByZero {
        /// The operation.
        what: &'static str,
    },
    /// An exact division left a non-zero remainder.
    #[error("inexact division in {what}")]
    InexactDivision {
        /// The operation.
        what: &'static str,
    },
    /// Sizes that must agree do not.
    #[error("{what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was being checked.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// The input polynomial (or system) is zero or empty where a non-zero one is needed.
    #[error("{what} is zero or empty")]
    ZeroPolynomial {
        /// Which input.
        what: &'static str,
    },
    /// A coefficient or intermediate value is NaN or infinite.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Where it was found.
        what: &'static str,
    },
    /// The resultant (Bézoutian / Dixon projection) vanishes identically in the hidden
    /// variable: the polynomials share a common factor / a positive-dimensional set of
    /// solutions, so there is no finite list of isolated roots to report.
    #[error(
        "the resultant vanishes identically ({detail}): the polynomials share a common factor or a positive-dimensional component, so there are no isolated roots to list"
    )]
    IdenticallyVanishingResultant {
        /// How it was detected (matrix rank, identically zero polynomials, ...).
        detail: String,
    },
    /// The Dixon matrix is rank deficient and the Kapur–Saxena–Yang condition (the row of
    /// the constant monomial is independent of the others) fails, so a maximal minor is not
    /// guaranteed to vanish at the common roots.
    #[error(
        "Kapur-Saxena-Yang condition fails: Dixon matrix {rows}x{cols} has rank {rank} and its constant-monomial row is dependent"
    )]
    KsyConditionFailed {
        /// Numerical or exact rank found.
        rank: usize,
        /// Rows of the Dixon matrix.
        rows: usize,
        /// Columns of the Dixon matrix.
        cols: usize,
    },
    /// A step would exceed the [`crate::WorkBudget`]: the system is outside what the method
    /// handles in reasonable time (typically a positive-dimensional spurious component that
    /// makes the Dixon matrix huge and rank deficient).
    #[error("work budget exceeded at {stage}: needs {needed}, budget {budget} ({detail})")]
    WorkBudgetExceeded {
        /// The step that was refused.
        stage: &'static str,
        /// What it would need (matrix side, products, sub-solves, bits, ... see `stage`).
        needed: usize,
        /// The budget's limit for it.
        budget: usize,
        /// Why, and what to change.
        detail: String,
    },
    /// An eigenpair of a pencil failed its residual check even after the fall-backs
    /// (complex QZ): the eigen-decomposition cannot be trusted.
    #[error(
        "eigenpair check failed on a {size}x{size} pencil: backward error {residual:.3e} > tolerance {tolerance:.1e} ({detail})"
    )]
    PencilResidual {
        /// Pencil size.
        size: usize,
        /// Worst relative residual `‖(βA − αB)v‖ / ((|β|‖A‖ + |α|‖B‖)‖v‖)` found.
        residual: f64,
        /// The tolerance it was checked against.
        tolerance: f64,
        /// Which solver calls were tried.
        detail: String,
    },
    /// An eigenvalue or SVD computation of faer failed to converge.
    #[error("{what}: {detail}")]
    Linalg {
        /// Which decomposition.
        what: &'static str,
        /// faer's message.
        detail: String,
    },
    /// A variable index is out of range or used twice.
    #[error("variable index {index} invalid: {detail}")]
    BadVariable {
        /// The index.
        index: usize,
        /// Why.
        detail: &'static str,
    },
    /// Text input could not be parsed.
    #[error("line {line}, column {column}: {message}")]
    Parse {
        /// 1-based line number.
        line: usize,
        /// 1-based column (character) number.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// An elimination template is malformed, or does not reduce this instance.
    #[error("elimination template: {reason}")]
    Template {
        /// What is wrong.
        reason: String,
    },
}
