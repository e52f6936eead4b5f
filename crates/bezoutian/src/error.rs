//! The crate's error type: every field says what failed and where, no free-text messages.
//!
//! A system with no solution or with a positive-dimensional component is not an error: the
//! solver reports it as a [`crate::Solutions`] outcome. Errors are for malformed input, for
//! work beyond the [`crate::WorkBudget`], and for numerical checks that failed (then nothing
//! is returned rather than something unchecked).

use num_complex::Complex64;
use std::fmt;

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
    /// A resultant (Bézoutian, Sylvester or Dixon projection) vanishes identically in the
    /// hidden variable: the polynomials share a common factor or a positive-dimensional set of
    /// solutions, so there is no finite list of roots to report.
    #[error(
        "the resultant vanishes identically ({cause}): the polynomials share a common factor or a positive-dimensional component"
    )]
    IdenticallyVanishingResultant {
        /// How it was detected.
        cause: VanishingCause,
    },
    /// The Dixon matrix is rank deficient and the Kapur–Saxena–Yang condition (the row or the
    /// column of the constant monomial is independent of the others) fails, so a maximal minor
    /// is not guaranteed to vanish at the common roots.
    #[error(
        "Kapur-Saxena-Yang condition fails: Dixon matrix {rows}x{cols} has rank {rank} and its constant-monomial row and column are dependent"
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
    /// handles in reasonable time.
    #[error("work budget exceeded at {stage}: needs {needed}, budget {budget}")]
    WorkBudgetExceeded {
        /// The step that was refused (and what to change).
        stage: BudgetStage,
        /// What it would need (matrix side, products, sub-solves, bits, ... see `stage`).
        needed: usize,
        /// The budget's limit for it.
        budget: usize,
    },
    /// An eigenpair of a pencil (or of a matrix polynomial) failed its residual check even
    /// after the fall-backs (complex QZ, faer's default parameters): the decomposition cannot
    /// be trusted.
    #[error(
        "eigenpair check failed on a {size}x{size} pencil: backward error {residual:.3e} > tolerance {tolerance:.1e} ({check})"
    )]
    PencilResidual {
        /// Pencil size.
        size: usize,
        /// Worst relative residual `‖(βA − αB)v‖ / ((|β|‖A‖ + |α|‖B‖)‖v‖)` found.
        residual: f64,
        /// The tolerance it was checked against.
        tolerance: f64,
        /// Which check failed.
        check: ResidualCheck,
    },
    /// An eigenvalue or SVD computation of faer failed to converge.
    #[error("{what}: faer's iteration did not converge")]
    Linalg {
        /// Which decomposition.
        what: &'static str,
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
    #[error("line {line}, column {column}: {kind}")]
    Parse {
        /// 1-based line number.
        line: usize,
        /// 1-based column (character) number.
        column: usize,
        /// What is wrong.
        kind: ParseErrorKind,
    },
    /// An elimination template is malformed, or does not reduce this instance.
    #[error("elimination template: {reason}")]
    Template {
        /// What is wrong.
        reason: String,
    },
    /// The solver's accounting failed on every attempt: the roots it certified do not explain
    /// the eigenvalues of the pencil (or a multiple root's local structure disagrees with the
    /// number of eigenvalues clustered there), so the list could be incomplete and is refused.
    #[error(
        "inconsistent root count on every attempt: {found} roots (with multiplicity) found for {expected} eigenvalues of the pencil"
    )]
    Unverified {
        /// Roots found, with multiplicity (last attempt).
        found: usize,
        /// Finite, non-spurious eigenvalues they should account for.
        expected: usize,
    },
}

/// How a vanishing resultant was detected ([`BezoutianError::IdenticallyVanishingResultant`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum VanishingCause {
    /// The Dixon (or Bézout) matrix is zero.
    ZeroMatrix {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
    },
    /// A Bézout matrix (one eliminated variable) has lower rank than its size for every value
    /// of the hidden variable: a common factor in the eliminated variable.
    RankDeficientBezout {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
        /// Its generic rank.
        rank: usize,
    },
    /// The chosen maximal minor's determinant is (numerically) zero.
    ZeroMinor,
}

impl fmt::Display for VanishingCause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VanishingCause::ZeroMatrix { rows, cols } => {
                write!(f, "the {rows}x{cols} Dixon matrix is zero")
            }
            VanishingCause::RankDeficientBezout { rows, cols, rank } => write!(
                f,
                "the {rows}x{cols} Bézout matrix has rank {rank} for every value of the hidden variable"
            ),
            VanishingCause::ZeroMinor => write!(f, "the maximal minor is identically zero"),
        }
    }
}

/// The step refused by a [`crate::WorkBudget`] ([`BezoutianError::WorkBudgetExceeded`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum BudgetStage {
    /// The Dixon matrix side, bounded from the supports before anything is built
    /// ([`crate::WorkBudget::max_dixon_side`]).
    DixonSizeBound {
        /// Eliminated variables.
        variables: usize,
        /// Bound on the rows.
        rows: usize,
        /// Bound on the columns.
        cols: usize,
    },
    /// The Dixon matrix side, as built.
    DixonSize {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
    },
    /// Coefficient products of the cancellation determinant
    /// ([`crate::WorkBudget::max_products`]).
    DeterminantExpansion {
        /// Side of the cancellation matrix.
        side: usize,
    },
    /// Bits of the packed exponents of the Dixon polynomial (at most 64).
    ExponentPacking,
    /// The pencil handed to QZ ([`crate::WorkBudget::max_pencil_size`]).
    PencilSize {
        /// Rows of the Dixon matrix.
        rows: usize,
        /// Columns.
        cols: usize,
    },
    /// Fall-back sub-solves on the hyperplanes of eigenvalues
    /// ([`crate::WorkBudget::max_sub_solves`]).
    SubSolves,
}

impl fmt::Display for BudgetStage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BudgetStage::DixonSizeBound {
                variables,
                rows,
                cols,
            } => write!(
                f,
                "Dixon matrix size (bound from the supports before construction: {rows}x{cols} for {variables} eliminated variables; raise WorkBudget::max_dixon_side to try anyway)"
            ),
            BudgetStage::DixonSize { rows, cols } => {
                write!(f, "Dixon matrix size (the Dixon matrix is {rows}x{cols})")
            }
            BudgetStage::DeterminantExpansion { side } => write!(
                f,
                "Dixon polynomial (coefficient products of the {side}x{side} cancellation determinant; WorkBudget::max_products)"
            ),
            BudgetStage::ExponentPacking => write!(
                f,
                "Dixon polynomial exponent packing (more than 64 bits of exponent: far too large for this method)"
            ),
            BudgetStage::PencilSize { rows, cols } => write!(
                f,
                "pencil size (the rank of the {rows}x{cols} Dixon matrix; WorkBudget::max_pencil_size)"
            ),
            BudgetStage::SubSolves => write!(
                f,
                "fall-back sub-solves (eigenvalues whose eigenvector gives no root; WorkBudget::max_sub_solves)"
            ),
        }
    }
}

/// Which residual check failed ([`BezoutianError::PencilResidual`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ResidualCheck {
    /// The eigenpairs of the pencil, after every QZ route was tried (`routes`, in order:
    /// real unblocked, complex unblocked, complex with faer's defaults; real input only tries
    /// the first).
    Eigenpairs {
        /// Routes tried.
        routes: usize,
    },
    /// An eigenpair of a matrix polynomial, checked on the polynomial itself.
    MatrixPolynomial {
        /// The eigenvalue.
        eigenvalue: Complex64,
    },
    /// A companion eigenvector of a matrix polynomial has a zero block.
    ZeroBlock,
}

impl fmt::Display for ResidualCheck {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ResidualCheck::Eigenpairs { routes } => write!(f, "{routes} QZ route(s) tried"),
            ResidualCheck::MatrixPolynomial { eigenvalue } => {
                write!(f, "matrix polynomial residual at λ = {eigenvalue}")
            }
            ResidualCheck::ZeroBlock => write!(f, "a companion eigenvector has a zero block"),
        }
    }
}

/// What is wrong with a line of text ([`BezoutianError::Parse`]).
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum ParseErrorKind {
    /// A character that is not part of the grammar.
    UnexpectedCharacter(char),
    /// A number that does not read (`2..3`).
    MalformedNumber(String),
    /// A decimal exponent (`1e5000`) beyond ±4000.
    ExponentTooLarge,
    /// An identifier that is not a declared variable ([`crate::parse_system_with`]).
    UnknownVariable(String),
    /// A declared variable name that is not an identifier, or declared twice.
    BadVariableName(String),
    /// A `(` without its `)`.
    ExpectedClosingParenthesis,
    /// An operator where an operand is needed.
    UnexpectedOperator(char),
    /// The line ends inside an expression.
    UnexpectedEnd,
    /// Something after a complete polynomial.
    TrailingInput,
    /// A division by something other than a non-zero constant.
    DivisionByNonConstant,
    /// A power whose exponent is not an integer literal in `0..=64`.
    BadPower,
    /// Parentheses nested more than 200 deep.
    NestedTooDeeply,
    /// No polynomial in the whole input.
    Empty,
}

impl fmt::Display for ParseErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParseErrorKind::UnexpectedCharacter(c) => write!(f, "unexpected character '{c}'"),
            ParseErrorKind::MalformedNumber(t) => write!(f, "malformed number '{t}'"),
            ParseErrorKind::ExponentTooLarge => write!(f, "decimal exponent too large"),
            ParseErrorKind::UnknownVariable(v) => write!(f, "unknown variable '{v}'"),
            ParseErrorKind::BadVariableName(v) => {
                write!(
                    f,
                    "'{v}' is not a valid variable name, or is declared twice"
                )
            }
            ParseErrorKind::ExpectedClosingParenthesis => write!(f, "expected ')'"),
            ParseErrorKind::UnexpectedOperator(c) => write!(f, "unexpected '{c}'"),
            ParseErrorKind::UnexpectedEnd => write!(f, "unexpected end of line"),
            ParseErrorKind::TrailingInput => write!(f, "unexpected token after the polynomial"),
            ParseErrorKind::DivisionByNonConstant => {
                write!(f, "can only divide by a non-zero constant")
            }
            ParseErrorKind::BadPower => {
                write!(f, "exponent must be an integer literal between 0 and 64")
            }
            ParseErrorKind::NestedTooDeeply => write!(f, "expression nested too deeply"),
            ParseErrorKind::Empty => write!(f, "no polynomial in the input"),
        }
    }
}
