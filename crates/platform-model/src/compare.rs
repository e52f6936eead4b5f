//! How far apart two robots are in shape: each in its own home frame, point by point.
//!
//! Leg lengths only determine the shape of a robot: where its base frame sits is a convention.
//! Comparing two robots point by point in their base frames mixes frame choices into the result;
//! in the home frame (origin b₁, x towards b₂, b₃ in the xy-plane, [`crate::HomeFrame`]) only the
//! shape remains.

use serde::Serialize;

use crate::error::ModelError;
use crate::geometry::Geometry;

/// Which of the two robots of a comparison an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The robot compared.
    Robot,
    /// The reference it is compared with.
    Reference,
}

/// The difference in shape between a robot and a reference, leg by leg (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeDifference {
    /// `|a_j − a_j'|` in the home frames.
    pub base: [f64; 6],
    /// `|b_j − b_j'|` in the home frames (b₁ is the origin of both: 0).
    pub platform: [f64; 6],
    /// Home length of the robot less that of the reference.
    pub home_length: [f64; 6],
    /// `ρ_j − ρ_j'` when both robots carry offsets.
    pub offsets: Option<[f64; 6]>,
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

impl ShapeDifference {
    /// Compares `robot` with `reference`, each in its own home frame; an error says which robot
    /// has no home frame.
    ///
    /// ```
    /// use platform_model::{ShapeDifference, builtin};
    /// let truth = builtin("nategh-agheli-2009-measured").unwrap();
    /// let nominal = builtin("nategh-agheli-2009").unwrap();
    /// let d = ShapeDifference::between(&nominal, &truth).unwrap();
    /// // the identified points are up to ~5 mm from the design, and the home frame follows
    /// // b₁..b₃: in it the base points of the two differ by about 30 mm
    /// assert!(d.rms_base() > 20.0 && d.rms_base() < 40.0);
    /// assert_eq!(d.platform[0], 0.0);
    /// // a robot against itself: no difference
    /// let same = ShapeDifference::between(&truth, &truth).unwrap();
    /// assert!(same.rms_base() < 1e-12 && same.rms_offsets() == Some(0.0));
    /// ```
    pub fn between(robot: &Geometry, reference: &Geometry) -> Result<Self, (Side, ModelError)> {
        let ha = robot.in_home_frame().map_err(|e| (Side::Robot, e))?;
        let hb = reference
            .in_home_frame()
            .map_err(|e| (Side::Reference, e))?;
        let (la, lb) = (robot.home_lengths(), reference.home_lengths());
        Ok(ShapeDifference {
            base: std::array::from_fn(|j| (ha.base[j] - hb.base[j]).norm()),
            platform: std::array::from_fn(|j| (ha.platform[j] - hb.platform[j]).norm()),
            home_length: std::array::from_fn(|j| la[j] - lb[j]),
            offsets: robot
                .offsets()
                .zip(reference.offsets())
                .map(|(x, y)| std::array::from_fn(|j| x[j] - y[j])),
        })
    }

    /// RMS over a₁..a₆.
    pub fn rms_base(&self) -> f64 {
        rms(&self.base)
    }
    /// RMS over a₂..a₆ (what pairs (1,k) identify).
    pub fn rms_base_a2_a6(&self) -> f64 {
        rms(&self.base[1..])
    }
    /// RMS over b₂..b₆.
    pub fn rms_platform_b2_b6(&self) -> f64 {
        rms(&self.platform[1..])
    }
    /// RMS of the offset differences, when both robots carry offsets.
    pub fn rms_offsets(&self) -> Option<f64> {
        self.offsets.as_ref().map(|o| rms(o))
    }
}

/// The JSON of a comparison (`compare --json`, docs/formats.md): the two robots as named, and
/// the differences. Keys in alphabetical order (the order every release printed).
#[derive(Debug, Clone, Serialize)]
pub struct ShapeDifferenceReport<'a> {
    /// `|Δa_j|`, six.
    pub base_mm: [f64; 6],
    /// Δ home length, six.
    pub home_length_difference_mm: [f64; 6],
    /// `ρ_A − ρ_B`, six, or `null` unless both carry offsets.
    pub offset_difference_mm: Option<[f64; 6]>,
    /// `|Δb_j|`, six.
    pub platform_mm: [f64; 6],
    /// The reference as named.
    pub reference: &'a str,
    /// RMS over a₂..a₆.
    pub rms_base_a2_a6_mm: f64,
    /// RMS over a₁..a₆.
    pub rms_base_mm: f64,
    /// RMS of the offset differences (or `null`).
    pub rms_offsets_mm: Option<f64>,
    /// RMS over b₂..b₆.
    pub rms_platform_b2_b6_mm: f64,
    /// The robot as named.
    pub robot: &'a str,
}

impl<'a> ShapeDifferenceReport<'a> {
    /// The report of `d`, the robot named `robot` against the one named `reference`.
    pub fn new(d: &ShapeDifference, robot: &'a str, reference: &'a str) -> Self {
        ShapeDifferenceReport {
            base_mm: d.base,
            home_length_difference_mm: d.home_length,
            offset_difference_mm: d.offsets,
            platform_mm: d.platform,
            reference,
            rms_base_a2_a6_mm: d.rms_base_a2_a6(),
            rms_base_mm: d.rms_base(),
            rms_offsets_mm: d.rms_offsets(),
            rms_platform_b2_b6_mm: d.rms_platform_b2_b6(),
            robot,
        }
    }
}
