//! The report of a forward-kinematics request (`fk --json`, docs/formats.md "Extension: forward
//! kinematics"): the poses found, each as position and rotation rows of the platform frame in the
//! base frame, real or complex. (The report of a pose-accuracy evaluation is
//! [`crate::accuracy::AccuracyReport`].)
//!
//! Keys are in alphabetical order, the order every release printed. What a later version adds
//! about a pose — its conditioning, the sensitivity of the pose to the lengths — goes in
//! [`SolutionReport`] as a field skipped when absent, so that earlier readers see the same keys.

use platform_model::Pose;
use serde::Serialize;

use crate::solve::{Assembly, Route, Solution};

/// How [`crate::solve_all`] found the modes, as formats.md names it: `"elimination"` or
/// `"homotopy"`.
pub fn method_name(route: Route) -> &'static str {
    match route {
        Route::Elimination => "elimination",
        _ => "homotopy",
    }
}

/// A coordinate: a number, or `{"im", "re"}` for a complex mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Coordinate {
    /// Of a real mode.
    Real(f64),
    /// Of a complex mode.
    Complex {
        /// Imaginary part.
        im: f64,
        /// Real part.
        re: f64,
    },
}

/// One pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolutionReport {
    /// Paths that ended here (1 for a simple root, and for the pose near home).
    pub multiplicity: usize,
    /// Position of the platform-frame origin (mm).
    pub position: [Coordinate; 3],
    /// Whether the mode is real.
    pub real: bool,
    /// The largest leg-length error (mm).
    pub residual_mm: f64,
    /// Rotation (platform frame → base frame), rows.
    pub rotation: [[Coordinate; 3]; 3],
}

impl SolutionReport {
    /// A real pose with its residual.
    pub fn of_pose(pose: &Pose, residual_mm: f64) -> Self {
        SolutionReport {
            multiplicity: 1,
            position: [pose.position.x, pose.position.y, pose.position.z].map(Coordinate::Real),
            real: true,
            residual_mm,
            rotation: std::array::from_fn(|i| {
                std::array::from_fn(|j| Coordinate::Real(pose.rotation[(i, j)]))
            }),
        }
    }

    /// An assembly mode: real coordinates for a real mode, complex ones otherwise.
    pub fn of_mode(s: &Solution) -> Self {
        let c = |x: num_complex::Complex64| {
            if s.real {
                Coordinate::Real(x.re)
            } else {
                Coordinate::Complex { im: x.im, re: x.re }
            }
        };
        SolutionReport {
            multiplicity: s.multiplicity,
            position: s.position.map(c),
            real: s.real,
            residual_mm: s.residual_mm,
            rotation: s.rotation.map(|r| r.map(c)),
        }
    }
}

/// `fk --json`: the pose near home, or every assembly mode and how they were found.
///
/// ```
/// use forward_kinematics::{SolveOptions, solve_all, dietmaier_1998};
/// use forward_kinematics::report::PosesReport;
/// let (robot, lengths) = dietmaier_1998();
/// let all = solve_all(&robot, &lengths, &SolveOptions::default()).unwrap();
/// let report = PosesReport::all(&all);
/// assert_eq!(report.solutions.len(), 40);
/// assert_eq!(report.method, Some("elimination"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PosesReport {
    /// With every mode: `"elimination"` or `"homotopy"` ([`method_name`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<&'static str>,
    /// The poses.
    pub solutions: Vec<SolutionReport>,
}

impl PosesReport {
    /// The one pose near home, with its residual.
    pub fn near(pose: &Pose, residual_mm: f64) -> Self {
        PosesReport {
            method: None,
            solutions: vec![SolutionReport::of_pose(pose, residual_mm)],
        }
    }

    /// Every assembly mode.
    pub fn all(a: &Assembly) -> Self {
        PosesReport {
            method: Some(method_name(a.route)),
            solutions: a.solutions.iter().map(SolutionReport::of_mode).collect(),
        }
    }
}
