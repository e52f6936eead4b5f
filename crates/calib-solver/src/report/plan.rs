//! The report of an experiment plan (`plan --json`).

use platform_model::{Leg, Quantity};
use serde::Serialize;

use super::{Point, degrees, p3};
use crate::Plan;

/// `plan --json`: per pair the reachable angles, the recommended poses and the lengths to command,
/// and the predicted accuracy.
///
/// ```
/// use calib_solver::report::PlanReport;
/// use calib_solver::{PlanOptions, plan};
/// let nominal = platform_model::builtin("nategh-agheli-2009").unwrap();
/// let p = plan(&nominal, &PlanOptions { stroke: Some([450.0, 750.0]), ..Default::default() }).unwrap();
/// let report = PlanReport::new(&p, 0.001);
/// assert_eq!(report.pairs.len(), 4);
/// assert_eq!(report.pairs[0].clamped.map(|l| l.number()), [1, 2]);
/// assert!(report.predicted_std_mm.rms_base > 0.0);
/// ```
#[derive(Debug, Serialize)]
pub struct PlanReport {
    /// Half-width of the uniform noise (mm).
    pub noise_amplitude_mm: f64,
    /// σ (mm).
    pub sigma_mm: f64,
    /// Per pair.
    pub pairs: Vec<PairPlanReport>,
    /// Predicted standard deviations (Cramér–Rao at the nominal).
    pub predicted_std_mm: PredictedReport,
    /// `"length"` or `"reading"`.
    pub quantity: Quantity,
    /// The stroke margin kept for the nominal's error (mm).
    pub stroke_margin_mm: f64,
    /// Robots within the nominal's error the plan was checked to run on.
    pub checked_robots: usize,
    /// What the user should know.
    pub warnings: Vec<String>,
}

/// One pair of a plan.
#[derive(Debug, Serialize)]
pub struct PairPlanReport {
    /// The clamped legs.
    pub clamped: [Leg; 2],
    /// Reachable angles (degrees).
    pub reachable_deg: [f64; 2],
    /// Which legs limit the reachable interval.
    pub limited_by_legs: [Option<Leg>; 2],
    /// Recommended angles (degrees).
    pub angles_deg: Vec<f64>,
    /// The leg to drive.
    pub driven: Leg,
    /// The lengths to command (mm).
    pub lengths_mm: Vec<f64>,
    /// Whether each length is one pose.
    pub monotonic: bool,
    /// Predicted σ of each pose angle (degrees).
    pub predicted_angle_std_deg: Option<Vec<f64>>,
}

/// Predicted standard deviations of a plan.
#[derive(Debug, Serialize)]
pub struct PredictedReport {
    /// σ of a₁..a₆.
    pub base: Vec<Option<Point>>,
    /// σ of b₁..b₆.
    pub platform: Vec<Point>,
    /// RMS σ of the base points.
    pub rms_base: f64,
    /// RMS σ of the platform points.
    pub rms_platform: f64,
    /// σ of the offsets (readings; `null` where not estimated).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offsets: Option<Vec<Option<f64>>>,
    /// RMS σ of the estimated offsets.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_offsets: Option<f64>,
}

impl PlanReport {
    /// From a plan.
    pub fn new(p: &Plan, noise: f64) -> Self {
        PlanReport {
            noise_amplitude_mm: noise,
            sigma_mm: p.sigma,
            pairs: p
                .pairs
                .iter()
                .enumerate()
                .map(|(i, pp)| PairPlanReport {
                    clamped: pp.pair.legs(),
                    reachable_deg: [pp.reachable.lo.to_degrees(), pp.reachable.hi.to_degrees()],
                    limited_by_legs: [pp.reachable.lo_leg, pp.reachable.hi_leg],
                    angles_deg: degrees(&pp.angles),
                    driven: pp.driven,
                    lengths_mm: pp.lengths.clone(),
                    monotonic: pp.monotonic,
                    predicted_angle_std_deg: p.predicted.angles.get(i).map(|a| degrees(a)),
                })
                .collect(),
            predicted_std_mm: PredictedReport {
                base: p
                    .predicted
                    .base
                    .iter()
                    .map(|b| b.as_ref().map(p3))
                    .collect(),
                platform: p.predicted.platform.iter().map(p3).collect(),
                rms_base: p.predicted.rms_base(),
                rms_platform: p.predicted.rms_platform(),
                offsets: (p.quantity == Quantity::Reading).then(|| p.predicted.offsets.to_vec()),
                rms_offsets: p.predicted.rms_offsets(),
            },
            quantity: p.quantity,
            stroke_margin_mm: p.stroke_margin_mm,
            checked_robots: p.checked_robots,
            warnings: p.warnings.clone(),
        }
    }
}
