//! The validated geometry of a Gough–Stewart platform and its inverse kinematics.

use nalgebra::{Matrix3, Vector3};

use crate::error::ModelError;
use crate::leg::Leg;
use crate::pose::Pose;

/// Distance below which two attachment points are taken to coincide, in mm.
///
/// Real joints are tens of millimetres apart; 1e-6 mm is far below any machining tolerance and far
/// above rounding (1e-13 mm at a 1 m scale), so only genuinely repeated points are refused.
pub const COINCIDENCE_TOLERANCE_MM: f64 = 1e-6;

/// Tolerance on `|RᵀR − I|` (Frobenius) for a home rotation read from a file.
///
/// A rotation typed with six significant digits is orthonormal to about 1e-6; anything worse is a
/// typing error, not rounding.
pub const ROTATION_TOLERANCE: f64 = 1e-5;

/// Six base points, six platform points and the home pose of a Gough–Stewart platform.
///
/// Leg `i` joins `base[i]` (base frame) to `platform[i]` (platform frame); at a pose `X`, its length
/// is `|base[i] − X(platform[i])|`. Indices here are 0-based; users see legs 1..6.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    name: String,
    base: [Vector3<f64>; 6],
    platform: [Vector3<f64>; 6],
    home: Pose,
    stroke: Option<[f64; 2]>,
    offsets: Option<[f64; 6]>,
}

fn check_finite(what: &str, v: &Vector3<f64>) -> Result<(), ModelError> {
    for (c, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(ModelError::NonFinite {
                what: format!("{what}[{c}]"),
                value: *x,
            });
        }
    }
    Ok(())
}

impl Geometry {
    /// Validates and builds a geometry.
    ///
    /// Refuses non-finite values, coincident base or platform points, a home rotation that is not
    /// a rotation and legs of (nearly) zero length at home.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use platform_model::{Geometry, Pose, SymmetricHexapod};
    /// let g = SymmetricHexapod::default().build().unwrap();
    /// let same = Geometry::new("copy", *g.base(), *g.platform(), *g.home()).unwrap();
    /// approx::assert_relative_eq!(same.home_lengths()[0], g.home_lengths()[0]);
    /// let mut bad = *g.base();
    /// bad[1] = bad[0];
    /// assert!(Geometry::new("bad", bad, *g.platform(), *g.home()).is_err());
    /// ```
    pub fn new(
        name: impl Into<String>,
        base: [Vector3<f64>; 6],
        platform: [Vector3<f64>; 6],
        home: Pose,
    ) -> Result<Self, ModelError> {
        for i in 0..6 {
            check_finite(&format!("base[{i}]"), &base[i])?;
            check_finite(&format!("platform[{i}]"), &platform[i])?;
        }
        check_finite("home.position", &home.position)?;
        for (idx, x) in home.rotation.iter().enumerate() {
            if !x.is_finite() {
                return Err(ModelError::NonFinite {
                    what: format!("home.rotation[{}][{}]", idx % 3, idx / 3),
                    value: *x,
                });
            }
        }
        let deviation = (home.rotation.transpose() * home.rotation - Matrix3::identity()).norm();
        let det = home.rotation.determinant();
        if deviation > ROTATION_TOLERANCE || det <= 0.0 {
            return Err(ModelError::NotARotation { deviation, det });
        }
        for i in 0..6 {
            for j in i + 1..6 {
                let d = (base[i] - base[j]).norm();
                if d < COINCIDENCE_TOLERANCE_MM {
                    return Err(ModelError::CoincidentBase {
                        first: Leg::ALL[i],
                        second: Leg::ALL[j],
                        distance: d,
                    });
                }
                let d = (platform[i] - platform[j]).norm();
                if d < COINCIDENCE_TOLERANCE_MM {
                    return Err(ModelError::CoincidentPlatform {
                        first: Leg::ALL[i],
                        second: Leg::ALL[j],
                        distance: d,
                    });
                }
            }
        }
        let g = Geometry {
            name: name.into(),
            base,
            platform,
            home,
            stroke: None,
            offsets: None,
        };
        for (i, l) in g.home_lengths().iter().enumerate() {
            if *l < COINCIDENCE_TOLERANCE_MM {
                return Err(ModelError::ZeroLengthLeg {
                    leg: Leg::ALL[i],
                    length: *l,
                });
            }
        }
        Ok(g)
    }

    /// The same geometry with leg stroke limits `[min, max]` (mm).
    ///
    /// ```
    /// let g = platform_model::SymmetricHexapod::default().build().unwrap();
    /// assert!(g.clone().with_stroke([0.0, 1.0]).is_err()); // home lengths are longer than 1 mm
    /// let g = g.with_stroke([100.0, 2000.0]).unwrap();
    /// assert_eq!(g.stroke(), Some([100.0, 2000.0]));
    /// ```
    pub fn with_stroke(mut self, stroke: [f64; 2]) -> Result<Self, ModelError> {
        let [min, max] = stroke;
        if !min.is_finite() || !max.is_finite() || min < 0.0 || max <= min {
            return Err(ModelError::InvalidStroke { min, max });
        }
        self.check_home_in_stroke(stroke)?;
        self.stroke = Some(stroke);
        Ok(self)
    }

    /// The same geometry with leg-sensor offsets (mm): `length = offset + reading` for each leg
    /// (`shared/design/offsets.md`).
    ///
    /// Offsets must be finite; they may be of any sign (a sensor may read from any datum), but an
    /// offset larger than [`crate::MAX_LENGTH_MM`] in magnitude is a unit mistake and is refused.
    ///
    /// ```
    /// let g = platform_model::SymmetricHexapod::default().build().unwrap();
    /// let g = g.with_offsets([500.0; 6]).unwrap();
    /// assert_eq!(g.offsets(), Some([500.0; 6]));
    /// let l = g.home_lengths();
    /// approx::assert_relative_eq!(g.lengths_from_readings(&g.readings(&l).unwrap()).unwrap()[2], l[2]);
    /// assert!(g.with_offsets([f64::NAN; 6]).is_err());
    /// ```
    pub fn with_offsets(mut self, offsets: [f64; 6]) -> Result<Self, ModelError> {
        for (i, o) in offsets.iter().enumerate() {
            if !o.is_finite() {
                return Err(ModelError::NonFinite {
                    what: format!("offsets[{i}]"),
                    value: *o,
                });
            }
            if o.abs() > crate::MAX_LENGTH_MM {
                return Err(ModelError::AbsurdOffset {
                    leg: Leg::ALL[i],
                    offset: *o,
                    max: crate::MAX_LENGTH_MM,
                });
            }
        }
        self.offsets = Some(offsets);
        Ok(self)
    }

    /// Leg-sensor offsets (mm), if known: `length = offset + reading`.
    pub fn offsets(&self) -> Option<[f64; 6]> {
        self.offsets
    }

    /// Sensor readings for six leg lengths (`reading = length − offset`); `None` without offsets.
    pub fn readings(&self, lengths: &[f64; 6]) -> Option<[f64; 6]> {
        self.offsets
            .map(|o| std::array::from_fn(|i| lengths[i] - o[i]))
    }

    /// Leg lengths for six sensor readings (`length = offset + reading`); `None` without offsets.
    pub fn lengths_from_readings(&self, readings: &[f64; 6]) -> Option<[f64; 6]> {
        self.offsets
            .map(|o| std::array::from_fn(|i| o[i] + readings[i]))
    }

    /// Refuses a stroke that the home pose violates.
    pub(crate) fn check_home_in_stroke(&self, [min, max]: [f64; 2]) -> Result<(), ModelError> {
        for (i, l) in self.home_lengths().iter().enumerate() {
            if *l < min || *l > max {
                return Err(ModelError::HomeOutsideStroke {
                    leg: Leg::ALL[i],
                    length: *l,
                    min,
                    max,
                });
            }
        }
        Ok(())
    }

    /// The same geometry under another name.
    pub fn renamed(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// Name of the robot.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Base attachment points (base frame).
    pub fn base(&self) -> &[Vector3<f64>; 6] {
        &self.base
    }
    /// Platform attachment points (platform frame).
    pub fn platform(&self) -> &[Vector3<f64>; 6] {
        &self.platform
    }
    /// Home pose of the platform in the base frame.
    pub fn home(&self) -> &Pose {
        &self.home
    }
    /// Leg stroke limits, if known.
    pub fn stroke(&self) -> Option<[f64; 2]> {
        self.stroke
    }

    /// Platform points in the base frame at `pose`.
    pub fn platform_in_base(&self, pose: &Pose) -> [Vector3<f64>; 6] {
        std::array::from_fn(|i| pose.apply(&self.platform[i]))
    }

    /// Inverse kinematics: the six leg lengths at `pose`.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use platform_model::{Geometry, Pose};
    /// let base = std::array::from_fn(|i| Vector3::new(i as f64 * 100.0, 0.0, 0.0));
    /// let platform = std::array::from_fn(|i| Vector3::new(i as f64 * 100.0, 1.0, 0.0));
    /// let g = Geometry::new("flat", base, platform, Pose::new(Matrix3::identity(), Vector3::new(0.0, -1.0, 300.0))).unwrap();
    /// for l in g.home_lengths() { approx::assert_relative_eq!(l, 300.0, epsilon = 1e-12); }
    /// ```
    pub fn leg_lengths(&self, pose: &Pose) -> [f64; 6] {
        std::array::from_fn(|i| (self.base[i] - pose.apply(&self.platform[i])).norm())
    }

    /// Leg lengths at the home pose.
    pub fn home_lengths(&self) -> [f64; 6] {
        self.leg_lengths(&self.home)
    }

    /// The largest distance between corresponding attachment points of two geometries, after
    /// expressing both in their own home frames (so that it compares shapes, not frames).
    pub fn max_point_distance_home_frame(&self, other: &Geometry) -> Result<f64, ModelError> {
        let a = self.in_home_frame()?;
        let b = other.in_home_frame()?;
        Ok((0..6)
            .map(|i| {
                (a.base[i] - b.base[i])
                    .norm()
                    .max((a.platform[i] - b.platform[i]).norm())
            })
            .fold(0.0, f64::max))
    }
}
