//! The home frame of the calibration.
//!
//! Fixed in space at the home pose, with origin at b₁ (platform point of leg 1), +x towards b₂
//! and b₃ in the xy-plane with y > 0, z = x × y. In it `b₁ = 0`, `b₂ = (x₂, 0, 0)` with `x₂ > 0`
//! and `b₃ = (x₃, y₃, 0)` with `y₃ > 0`: 27 numbers (a₂..a₆, x₂, x₃, y₃, b₄..b₆) describe everything
//! the clamped pairs (1, k) can see.

use nalgebra::{Matrix3, Vector3};

use crate::error::ModelError;
use crate::geometry::Geometry;
use crate::pose::Pose;

/// Relative size below which b₁, b₂, b₃ are treated as collinear.
const COLLINEAR_TOLERANCE: f64 = 1e-9;

/// A rigid frame: `to_home(p) = axesᵀ (p − origin)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HomeFrame {
    /// Origin (b₁ at home) in the base frame.
    pub origin: Vector3<f64>,
    /// Columns: the home frame's x, y, z axes in the base frame.
    pub axes: Matrix3<f64>,
}

impl HomeFrame {
    /// The home frame defined by three points (b₁, b₂, b₃ in any frame).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use platform_model::HomeFrame;
    /// let f = HomeFrame::from_points(&Vector3::new(1.0, 1.0, 1.0), &Vector3::new(1.0, 3.0, 1.0), &Vector3::new(0.0, 2.0, 1.0)).unwrap();
    /// approx::assert_relative_eq!(f.to_home(&Vector3::new(1.0, 3.0, 1.0)), Vector3::new(2.0, 0.0, 0.0), epsilon = 1e-15);
    /// approx::assert_relative_eq!(f.to_home(&Vector3::new(0.0, 2.0, 1.0)), Vector3::new(1.0, 1.0, 0.0), epsilon = 1e-15);
    /// ```
    pub fn from_points(
        b1: &Vector3<f64>,
        b2: &Vector3<f64>,
        b3: &Vector3<f64>,
    ) -> Result<Self, ModelError> {
        let e12 = b2 - b1;
        let e13 = b3 - b1;
        let scale = e12.norm().max(e13.norm());
        if scale == 0.0 || e12.norm() < COLLINEAR_TOLERANCE * scale {
            return Err(ModelError::DegenerateHomeFrame);
        }
        let x = e12.normalize();
        let perp = e13 - x * x.dot(&e13);
        if perp.norm() < COLLINEAR_TOLERANCE * scale {
            return Err(ModelError::DegenerateHomeFrame);
        }
        let y = perp.normalize();
        let z = x.cross(&y);
        Ok(HomeFrame {
            origin: *b1,
            axes: Matrix3::from_columns(&[x, y, z]),
        })
    }

    /// Base-frame point to home-frame coordinates.
    pub fn to_home(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.axes.transpose() * (p - self.origin)
    }

    /// Home-frame coordinates to a base-frame point.
    pub fn to_base(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.axes * p + self.origin
    }
}

/// A geometry expressed in its home frame: `base[i] = aᵢ`, `platform[i] = bᵢ`, home pose identity;
/// with the leg-sensor offsets when known (they do not depend on any frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HomeGeometry {
    /// Base points a₁..a₆ in the home frame.
    pub base: [Vector3<f64>; 6],
    /// Platform points b₁..b₆ at home, in the home frame (b₁ = 0, b₂ on +x, b₃ in the xy-plane).
    pub platform: [Vector3<f64>; 6],
    /// Leg-sensor offsets (mm), `length = offset + reading`, if known.
    pub offsets: Option<[f64; 6]>,
}

impl HomeGeometry {
    /// Leg lengths at home.
    pub fn home_lengths(&self) -> [f64; 6] {
        std::array::from_fn(|i| (self.base[i] - self.platform[i]).norm())
    }

    /// As a [`Geometry`] whose base and platform frames are both the home frame.
    pub fn to_geometry(&self, name: &str) -> Result<Geometry, ModelError> {
        let g = Geometry::new(name, self.base, self.platform, Pose::identity())?;
        match self.offsets {
            Some(o) => g.with_offsets(o),
            None => Ok(g),
        }
    }

    /// The mirror image `z ↦ −z`: it produces exactly the same leg lengths (with every angle negated).
    pub fn mirrored(&self) -> HomeGeometry {
        let m = |v: &Vector3<f64>| Vector3::new(v.x, v.y, -v.z);
        HomeGeometry {
            base: std::array::from_fn(|i| m(&self.base[i])),
            platform: std::array::from_fn(|i| m(&self.platform[i])),
            offsets: self.offsets,
        }
    }
}

impl Geometry {
    /// The home frame of this geometry (from its platform points 1, 2, 3 at the home pose).
    pub fn home_frame(&self) -> Result<HomeFrame, ModelError> {
        let b = self.platform_in_base(self.home());
        HomeFrame::from_points(&b[0], &b[1], &b[2])
    }

    /// This geometry in its home frame.
    ///
    /// ```
    /// let g = platform_model::SymmetricHexapod::default().build().unwrap();
    /// let h = g.in_home_frame().unwrap();
    /// approx::assert_relative_eq!(h.platform[0].norm(), 0.0);
    /// approx::assert_relative_eq!(h.platform[1].y, 0.0, epsilon = 1e-12);
    /// approx::assert_relative_eq!(h.platform[2].z, 0.0, epsilon = 1e-12);
    /// for (x, y) in h.home_lengths().iter().zip(g.home_lengths()) { approx::assert_relative_eq!(*x, y, epsilon = 1e-9); }
    /// ```
    pub fn in_home_frame(&self) -> Result<HomeGeometry, ModelError> {
        let f = self.home_frame()?;
        let b = self.platform_in_base(self.home());
        let mut platform: [Vector3<f64>; 6] = std::array::from_fn(|i| f.to_home(&b[i]));
        // exact zeros where the frame's definition puts them
        platform[0] = Vector3::zeros();
        platform[1].y = 0.0;
        platform[1].z = 0.0;
        platform[2].z = 0.0;
        Ok(HomeGeometry {
            base: std::array::from_fn(|i| f.to_home(&self.base()[i])),
            platform,
            offsets: self.offsets(),
        })
    }
}
