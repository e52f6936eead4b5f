//! The single integration-test binary of the workspace: one module per area.

mod model;
mod solver;
mod fuzz;
