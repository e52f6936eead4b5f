//! calib-solver (in progress)
#![deny(missing_docs)]
mod error;
mod stage1;
pub use error::SolveError;
pub use stage1::{PairSolution, PairStage1, RootKind, Stage1Options, Stage1Root, d_matrix, stage1_bezoutian, stage1_linear};
