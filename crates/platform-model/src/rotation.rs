//! Rodrigues rotations (the pose type is in [`crate::pose`]).
//!
//! For a unit axis v and an angle θ (right-hand rule),
//!
//! ```text
//! R(v, θ) = cos θ I + (1 − cos θ) v vᵀ + sin θ [v]×  =  I + sin θ [v]× + (1 − cos θ) [v]×²
//! ```
//!
//! The second form is the one evaluated, with `1 − cos θ = 2 sin²(θ/2)` so that small angles keep
//! full relative precision (no cancellation in `1 − cos θ`).

use nalgebra::{Matrix3, Unit, Vector3};

/// The cross-product matrix `[v]×`, such that `[v]× w = v × w`.
///
/// ```
/// use nalgebra::Vector3;
/// use platform_model::cross_matrix;
/// let v = Vector3::new(1.0, 2.0, 3.0);
/// let w = Vector3::new(-0.5, 0.25, 4.0);
/// approx::assert_relative_eq!(cross_matrix(&v) * w, v.cross(&w), epsilon = 1e-15);
/// ```
pub fn cross_matrix(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rodrigues rotation matrix by `theta` radians about the unit `axis` (right-hand rule).
///
/// ```
/// use nalgebra::{Unit, Vector3};
/// use platform_model::rodrigues;
/// let r = rodrigues(&Unit::new_normalize(Vector3::z()), std::f64::consts::FRAC_PI_2);
/// approx::assert_relative_eq!(r * Vector3::x(), Vector3::y(), epsilon = 1e-15);
/// ```
pub fn rodrigues(axis: &Unit<Vector3<f64>>, theta: f64) -> Matrix3<f64> {
    let k = cross_matrix(axis.as_ref());
    let half = (0.5 * theta).sin();
    let one_minus_cos = 2.0 * half * half;
    Matrix3::identity() + k * theta.sin() + k * k * one_minus_cos
}

/// Derivative of [`rodrigues`] with respect to `theta`: `cos θ [v]× + sin θ [v]×²`.
///
/// ```
/// use nalgebra::{Unit, Vector3};
/// use platform_model::{rodrigues, rodrigues_dtheta};
/// let v = Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5));
/// let h = 1e-6;
/// let fd = (rodrigues(&v, 0.3 + h) - rodrigues(&v, 0.3 - h)) / (2.0 * h);
/// approx::assert_relative_eq!(rodrigues_dtheta(&v, 0.3), fd, epsilon = 1e-9);
/// ```
pub fn rodrigues_dtheta(axis: &Unit<Vector3<f64>>, theta: f64) -> Matrix3<f64> {
    let k = cross_matrix(axis.as_ref());
    k * theta.cos() + k * k * theta.sin()
}

/// Rotates `point` by `theta` about the line through `pivot` with direction `axis`.
///
/// ```
/// use nalgebra::{Unit, Vector3};
/// use platform_model::rotate_about_line;
/// let p = rotate_about_line(&Vector3::new(2.0, 0.0, 0.0), &Vector3::new(1.0, 0.0, 0.0),
///                           &Unit::new_normalize(Vector3::z()), std::f64::consts::PI);
/// approx::assert_relative_eq!(p, Vector3::new(0.0, 0.0, 0.0), epsilon = 1e-15);
/// ```
pub fn rotate_about_line(
    point: &Vector3<f64>,
    pivot: &Vector3<f64>,
    axis: &Unit<Vector3<f64>>,
    theta: f64,
) -> Vector3<f64> {
    pivot + rodrigues(axis, theta) * (point - pivot)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn unit(x: f64, y: f64, z: f64) -> Unit<Vector3<f64>> {
        Unit::new_normalize(Vector3::new(x, y, z))
    }

    proptest! {
        #[test]
        fn orthogonal_with_unit_determinant_and_fixed_axis(
            x in -1.0..1.0f64, y in -1.0..1.0f64, z in 0.1..1.0f64, theta in -7.0..7.0f64
        ) {
            let v = unit(x, y, z);
            let r = rodrigues(&v, theta);
            prop_assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
            prop_assert!((r * v.into_inner() - v.into_inner()).norm() < 1e-15);
            // right-hand rule: a vector orthogonal to v turns towards v × w.
            let w = v.into_inner().cross(&Vector3::new(0.3, -0.7, 0.2)).normalize();
            let turned = r * w;
            prop_assert!((turned.dot(&w) - theta.cos()).abs() < 1e-13);
            prop_assert!((turned.dot(&v.cross(&w)) - theta.sin()).abs() < 1e-13);
        }
    }

    #[test]
    fn small_angle_matches_series() {
        // R = I + (θ − θ³/6) K + (θ²/2 − θ⁴/24) K² + O(θ⁵). Off-diagonal entries are O(θ) and must
        // keep full relative precision (a naive 1 − cos θ would lose the K² part entirely below
        // θ ≈ 1e-8); diagonal entries are 1 + O(θ²) and are correct to one rounding of 1.
        let v = unit(0.2, -0.4, 0.9);
        let k = cross_matrix(v.as_ref());
        for &theta in &[1e-9_f64, 1e-6, 1e-4, -3e-8, 1e-2] {
            let series = Matrix3::identity()
                + k * (theta - theta.powi(3) / 6.0 + theta.powi(5) / 120.0)
                + k * k * (theta * theta / 2.0 - theta.powi(4) / 24.0 + theta.powi(6) / 720.0);
            let r = rodrigues(&v, theta);
            for i in 0..3 {
                for j in 0..3 {
                    if i == j {
                        assert!(
                            (r[(i, j)] - series[(i, j)]).abs() <= 2.3e-16,
                            "theta {theta}"
                        );
                    } else {
                        assert_relative_eq!(r[(i, j)], series[(i, j)], max_relative = 1e-13);
                    }
                }
            }
            // symmetric part of the off-diagonal is the (1 − cos θ) v vᵀ term: O(θ²), still exact
            let sym = (r[(0, 1)] + r[(1, 0)]) / 2.0;
            assert_relative_eq!(
                sym,
                2.0 * (0.5 * theta).sin().powi(2) * v.x * v.y,
                max_relative = 1e-12
            );
        }
    }

    #[test]
    fn rotation_about_line_keeps_pivot_and_distance() {
        let pivot = Vector3::new(1.0, 2.0, 3.0);
        let axis = unit(1.0, 1.0, 0.0);
        let p = Vector3::new(-4.0, 0.5, 7.0);
        let q = rotate_about_line(&p, &pivot, &axis, 1.1);
        assert_relative_eq!((q - pivot).norm(), (p - pivot).norm(), epsilon = 1e-12);
        assert_relative_eq!(rotate_about_line(&pivot, &pivot, &axis, 1.1), pivot);
    }
}
