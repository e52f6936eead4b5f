//! The reports of this crate's results: what `gough-calib … --json` prints
//! ([docs/formats.md](../../../docs/formats.md) is their contract) and what any other front end
//! (an HTML report, a Python module) shows. Each is a `#[derive(Serialize)]` value built from a
//! result of the library — [`CalibrationReport`] from a [`Calibration`](crate::Calibration),
//! [`RootsReport`] from stage 1 ([`crate::stage1::PairRoots`]), [`PlanReport`] from a
//! [`Plan`](crate::Plan) — so the schema lives beside what it reports and no front end rebuilds
//! it. Leg numbers are 1-based, lengths in mm, angles in degrees.

mod calibration;
mod plan;
mod roots;

pub use calibration::{
    AlternativeReport, CalibrationReport, CandidateReport, ChiSquareReport, HomeFrameReport,
    OutlierTestReport, PoseReport, ReadingReport, Source, StdReport, UserFrames, origin_text,
};
pub use plan::{PairPlanReport, PlanReport, PredictedReport};
pub use roots::{
    Complex, EliminationReport, PairRootsReport, PlaneReport, RootReport, RootsReport,
};

use nalgebra::Vector3;

/// A point as `[x, y, z]`.
pub type Point = [f64; 3];

fn p3(v: &Vector3<f64>) -> Point {
    [v.x, v.y, v.z]
}

fn degrees(a: &[f64]) -> Vec<f64> {
    a.iter().map(|x| x.to_degrees()).collect()
}
