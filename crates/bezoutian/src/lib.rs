//! Placeholder header, replaced below.
#![deny(missing_docs)]

mod coeff;
mod error;
mod matrix;
mod resultant;
mod roots;
mod uni;

pub use coeff::{rational_from_f64, Coeff};
pub use error::BezoutianError;
pub use matrix::PolyMatrix;
pub use resultant::{cayley_bezout_matrix, sylvester_matrix};
pub use roots::{companion_eigenvalues, complex_roots, univariate_roots, Root, RootMethod, RootOptions};
pub use uni::UniPoly;
