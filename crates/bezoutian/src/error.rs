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
}
