//! Rigid motions: the one pose type of the workspace, and the Kabsch alignment beside it.
//!
//! A [`Pose`] is the map `x ↦ R x + p` with `R ∈ SO(3)`. As a platform pose it takes
//! platform-frame points to the base frame; as a change of frame it takes coordinates in one frame
//! to another. Poses compose like the maps they are:
//!
//! ```text
//! (A ∘ B)(x) = A(B(x)) = R_A R_B x + (R_A p_B + p_A),     A⁻¹(x) = R_Aᵀ (x − p_A).
//! ```
//!
//! The rotation angle of a rotation `R` is `atan2(|s|, (tr R − 1)/2)` with `s` the axial vector of
//! its skew part `(R − Rᵀ)/2`: unlike `acos((tr R − 1)/2)` it keeps full relative precision at
//! small angles and never sees a cosine that rounding pushed past ±1.
//!
//! [`kabsch`] finds the rigid motion that best maps one point set onto another (least squares,
//! `det R = +1`).

use nalgebra::{Matrix3, Unit, Vector3};

use crate::rotation::rodrigues;

/// A rigid pose: `x ↦ rotation · x + position` maps platform-frame points to the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation (platform frame to base frame).
    pub rotation: Matrix3<f64>,
    /// Position of the platform-frame origin in the base frame.
    pub position: Vector3<f64>,
}

impl Pose {
    /// A pose from its rotation and position (not checked; see [`crate::Geometry::new`]).
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use platform_model::Pose;
    /// let pose = Pose::new(Matrix3::identity(), Vector3::new(0.0, 0.0, 500.0));
    /// approx::assert_relative_eq!(pose.apply(&Vector3::x()), Vector3::new(1.0, 0.0, 500.0));
    /// ```
    pub fn new(rotation: Matrix3<f64>, position: Vector3<f64>) -> Self {
        Pose { rotation, position }
    }

    /// The identity pose.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let p = Vector3::new(1.0, 2.0, 3.0);
    /// approx::assert_relative_eq!(platform_model::Pose::identity().apply(&p), p);
    /// ```
    pub fn identity() -> Self {
        Pose::new(Matrix3::identity(), Vector3::zeros())
    }

    /// A pure translation.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let t = platform_model::Pose::translation(Vector3::new(0.0, 0.0, 5.0));
    /// approx::assert_relative_eq!(t.apply(&Vector3::x()), Vector3::new(1.0, 0.0, 5.0));
    /// ```
    pub fn translation(position: Vector3<f64>) -> Self {
        Pose::new(Matrix3::identity(), position)
    }

    /// The rotation by `angle` radians about the unit `axis` through the origin (right-hand
    /// rule), followed by the translation `position`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use platform_model::Pose;
    /// let q = Pose::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2, Vector3::zeros());
    /// approx::assert_relative_eq!(q.apply(&Vector3::x()), Vector3::y(), epsilon = 1e-15);
    /// ```
    pub fn from_axis_angle(axis: &Unit<Vector3<f64>>, angle: f64, position: Vector3<f64>) -> Self {
        Pose::new(rodrigues(axis, angle), position)
    }

    /// Maps a point (platform frame to base frame).
    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.position
    }

    /// Maps a direction (free vector): the rotation only.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use platform_model::Pose;
    /// let t = Pose::translation(Vector3::new(1.0, 2.0, 3.0));
    /// approx::assert_relative_eq!(t.apply_vector(&Vector3::x()), Vector3::x());
    /// ```
    pub fn apply_vector(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * v
    }

    /// `self ∘ other`: first `other`, then `self`.
    ///
    /// ```
    /// use nalgebra::{Unit, Vector3};
    /// use platform_model::Pose;
    /// let a = Pose::from_axis_angle(&Unit::new_normalize(Vector3::new(1.0, 2.0, 0.5)), 0.4, Vector3::new(1.0, 0.0, 2.0));
    /// let b = Pose::from_axis_angle(&Vector3::y_axis(), -1.1, Vector3::new(0.0, 3.0, -1.0));
    /// let x = Vector3::new(0.3, -0.2, 0.9);
    /// approx::assert_relative_eq!(a.compose(&b).apply(&x), a.apply(&b.apply(&x)), epsilon = 1e-14);
    /// ```
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose::new(
            self.rotation * other.rotation,
            self.rotation * other.position + self.position,
        )
    }

    /// The inverse map, `x ↦ Rᵀ (x − p)` (exact for a rotation: `R⁻¹ = Rᵀ`).
    ///
    /// ```
    /// use nalgebra::{Unit, Vector3};
    /// use platform_model::Pose;
    /// let a = Pose::from_axis_angle(&Unit::new_normalize(Vector3::new(1.0, 2.0, 0.5)), 0.4, Vector3::new(1.0, 0.0, 2.0));
    /// let x = Vector3::new(0.3, -0.2, 0.9);
    /// approx::assert_relative_eq!(a.inverse().apply(&a.apply(&x)), x, epsilon = 1e-14);
    /// approx::assert_relative_eq!(a.compose(&a.inverse()).position, Vector3::zeros(), epsilon = 1e-14);
    /// ```
    pub fn inverse(&self) -> Pose {
        let rt = self.rotation.transpose();
        Pose::new(rt, -(rt * self.position))
    }

    /// The motion taking `self` to `other`: `other ∘ self⁻¹` (so `delta.compose(self) == other`).
    pub fn delta_to(&self, other: &Pose) -> Pose {
        other.compose(&self.inverse())
    }

    /// Axis and angle (radians, in [0, π]) of the rotation: see [`axis_angle`].
    pub fn axis_angle(&self) -> (Unit<Vector3<f64>>, f64) {
        axis_angle(&self.rotation)
    }

    /// The angle (radians, in [0, π]) of the rotation from `self` to `other`: see
    /// [`rotation_angle`].
    pub fn angle_to(&self, other: &Pose) -> f64 {
        rotation_angle(&self.rotation, &other.rotation)
    }

    /// The distance of the positions (same units as the positions).
    pub fn position_distance(&self, other: &Pose) -> f64 {
        (self.position - other.position).norm()
    }

    /// One number for how far two poses are: the distance of the positions plus `size` times the
    /// angle between the rotations (`size` a length of the moving body, so that both terms are
    /// displacements of its points).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use platform_model::Pose;
    /// let a = Pose::identity();
    /// let b = Pose::from_axis_angle(&Vector3::z_axis(), 0.01, Vector3::new(3.0, 4.0, 0.0));
    /// approx::assert_relative_eq!(a.distance(&b, 100.0), 5.0 + 1.0, epsilon = 1e-12);
    /// ```
    pub fn distance(&self, other: &Pose, size: f64) -> f64 {
        self.position_distance(other) + size * self.angle_to(other)
    }

    /// The pose followed by a rotation of `theta` about the base-frame line through `pivot` along `axis`.
    ///
    /// ```
    /// use nalgebra::{Unit, Vector3};
    /// use platform_model::Pose;
    /// let turned = Pose::identity().rotated_about(&Vector3::zeros(), &Unit::new_normalize(Vector3::z()), 0.5);
    /// approx::assert_relative_eq!(turned.rotation.determinant(), 1.0, epsilon = 1e-14);
    /// ```
    pub fn rotated_about(
        &self,
        pivot: &Vector3<f64>,
        axis: &Unit<Vector3<f64>>,
        theta: f64,
    ) -> Pose {
        let r = rodrigues(axis, theta);
        Pose {
            rotation: r * self.rotation,
            position: pivot + r * (self.position - pivot),
        }
    }
}

/// The axial vector `s` of the skew part of `r`, `(r − rᵀ)/2 = [s]×`: `sin θ · n` for a rotation
/// by θ about n.
fn skew_axial(r: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) / 2.0
}

/// The angle (radians, in [0, π]) of the rotation `a bᵀ` (the rotation from `b` to `a`):
/// `atan2(|s|, (tr − 1)/2)`, accurate near 0 and π (not `acos` of the trace, which loses half the
/// digits at small angles).
///
/// ```
/// let r = platform_model::rodrigues(&nalgebra::Vector3::y_axis(), 1e-9);
/// let a = platform_model::rotation_angle(&r, &nalgebra::Matrix3::identity());
/// approx::assert_relative_eq!(a, 1e-9, max_relative = 1e-6);
/// ```
pub fn rotation_angle(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    let m = a * b.transpose();
    let c = (m.trace() - 1.0) / 2.0;
    skew_axial(&m).norm().atan2(c)
}

/// Axis and angle (radians, in [0, π]) of a rotation matrix. The angle is `atan2(|s|, (tr R −
/// 1)/2)` with `s` the axial vector of the skew part; the axis is `s/|s|` below 90°, and beyond,
/// where `s` shrinks to nothing at π, the largest column of the symmetric part's
/// `(R + Rᵀ)/2 − cos θ I = (1 − cos θ) n nᵀ`, signed like `s`.
/// The identity (angle below 1e-12) returns the z axis and 0.
///
/// ```
/// use nalgebra::{Unit, Vector3};
/// let n = Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5));
/// let (axis, angle) = platform_model::axis_angle(&platform_model::rodrigues(&n, 3.0));
/// approx::assert_relative_eq!(angle, 3.0, epsilon = 1e-12);
/// approx::assert_relative_eq!(axis.into_inner(), n.into_inner(), epsilon = 1e-10);
/// ```
pub fn axis_angle(r: &Matrix3<f64>) -> (Unit<Vector3<f64>>, f64) {
    let s = skew_axial(r);
    let c = ((r.trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
    let angle = s.norm().atan2(c);
    if angle < 1e-12 {
        return (Vector3::z_axis(), 0.0);
    }
    // s = sin θ · n loses relative precision as θ → π; there the symmetric part
    // (R + Rᵀ)/2 − cos θ·I = (1 − cos θ) n nᵀ gives n up to sign, and s gives the sign.
    let axis = if c > 0.0 {
        s / s.norm()
    } else {
        let m = (r + r.transpose()) / 2.0 - Matrix3::identity() * c;
        let k = (0..3)
            .max_by(|&a, &b| m.column(a).norm().total_cmp(&m.column(b).norm()))
            .unwrap_or(0);
        let n = m.column(k).normalize();
        if n.dot(&s) < 0.0 { -n } else { n }
    };
    (Unit::new_normalize(axis), angle)
}

/// The rigid motion `x ↦ R x + t` (det R = +1) minimising `Σ |R pᵢ + t − qᵢ|²` (Kabsch).
///
/// Returns `None` with fewer than 3 points, sets of different sizes, or collinear points (the
/// rotation about their line is then undetermined: the second singular value of the
/// cross-covariance below 1e-12 of the first).
///
/// ```
/// use nalgebra::{Unit, Vector3};
/// let r = platform_model::rodrigues(&Unit::new_normalize(Vector3::new(1.0, 2.0, 3.0)), 0.7);
/// let t = Vector3::new(5.0, -1.0, 2.0);
/// let p = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 2.0, 0.0), Vector3::new(0.0, 0.0, 3.0), Vector3::new(1.0, 1.0, 1.0)];
/// let q: Vec<_> = p.iter().map(|x| r * x + t).collect();
/// let fit = platform_model::kabsch(&p, &q).unwrap();
/// approx::assert_relative_eq!(fit.rotation, r, epsilon = 1e-12);
/// approx::assert_relative_eq!(fit.position, t, epsilon = 1e-12);
/// ```
pub fn kabsch(p: &[Vector3<f64>], q: &[Vector3<f64>]) -> Option<Pose> {
    if p.len() < 3 || p.len() != q.len() {
        return None;
    }
    let n = p.len() as f64;
    let cp = p.iter().sum::<Vector3<f64>>() / n;
    let cq = q.iter().sum::<Vector3<f64>>() / n;
    let mut h = Matrix3::zeros();
    for (a, b) in p.iter().zip(q) {
        h += (a - cp) * (b - cq).transpose();
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let mut s = svd.singular_values;
    // the order of nalgebra's singular values is not guaranteed: find the two largest
    let mut sv: Vec<f64> = s.iter().cloned().collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    if sv[1] <= 1e-12 * sv[0].max(f64::MIN_POSITIVE) {
        return None;
    }
    let d = (vt.transpose() * u.transpose()).determinant().signum();
    // correct a reflection by flipping the axis of the smallest singular value
    let imin = (0..3).min_by(|a, b| s[*a].total_cmp(&s[*b])).unwrap_or(2);
    s.fill(1.0);
    s[imin] = d;
    let r = vt.transpose() * Matrix3::from_diagonal(&s) * u.transpose();
    Some(Pose::new(r, cq - r * cp))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn pose(ax: [f64; 3], angle: f64, t: [f64; 3]) -> Pose {
        Pose::from_axis_angle(
            &Unit::new_normalize(Vector3::from(ax)),
            angle,
            Vector3::from(t),
        )
    }

    proptest! {
        #[test]
        fn compose_inverse_and_delta_are_the_maps_they_name(
            a in prop::array::uniform3(-1.0..1.0f64), ta in prop::array::uniform3(-500.0..500.0f64),
            b in prop::array::uniform3(-1.0..1.0f64), tb in prop::array::uniform3(-500.0..500.0f64),
            x in prop::array::uniform3(-100.0..100.0f64), angle_a in -3.1..3.1f64, angle_b in -3.1..3.1f64,
        ) {
            prop_assume!(Vector3::from(a).norm() > 0.1 && Vector3::from(b).norm() > 0.1);
            let (pa, pb, x) = (pose(a, angle_a, ta), pose(b, angle_b, tb), Vector3::from(x));
            prop_assert!((pa.compose(&pb).apply(&x) - pa.apply(&pb.apply(&x))).norm() < 1e-10);
            prop_assert!((pa.inverse().apply(&pa.apply(&x)) - x).norm() < 1e-10);
            let d = pa.delta_to(&pb);
            prop_assert!((d.compose(&pa).apply(&x) - pb.apply(&x)).norm() < 1e-10);
            prop_assert!((pa.inverse().rotation * pa.rotation - Matrix3::identity()).norm() < 1e-14);
        }

        #[test]
        fn axis_angle_recovers_planted_rotations(
            ax in prop::array::uniform3(-1.0..1.0f64), angle in 1e-6..std::f64::consts::PI,
        ) {
            let n = Vector3::from(ax);
            prop_assume!(n.norm() > 0.1);
            let n = Unit::new_normalize(n);
            let (axis, got) = axis_angle(&rodrigues(&n, angle));
            prop_assert!((got - angle).abs() < 1e-10, "angle {} vs {}", got, angle);
            // at π the axis is defined up to sign only
            let err = (axis.into_inner() - n.into_inner()).norm();
            let err = if angle > std::f64::consts::PI - 1e-6 { err.min((axis.into_inner() + n.into_inner()).norm()) } else { err };
            prop_assert!(err < 1e-7, "axis error {}", err);
            prop_assert!((rotation_angle(&rodrigues(&n, angle), &Matrix3::identity()) - angle).abs() < 1e-10);
        }
    }

    #[test]
    fn axis_angle_at_zero_and_near_pi_by_name() {
        let (axis, angle) = axis_angle(&Matrix3::identity());
        assert_eq!(angle, 0.0);
        assert_eq!(axis.into_inner(), Vector3::z());
        // exactly π about x: the skew part vanishes, the axis comes from R + I
        let r = rodrigues(&Vector3::x_axis(), std::f64::consts::PI);
        let (axis, angle) = axis_angle(&r);
        assert_relative_eq!(angle, std::f64::consts::PI, epsilon = 1e-12);
        assert_relative_eq!(axis.x.abs(), 1.0, epsilon = 1e-12);
        // a tiny angle keeps its relative precision
        let r = rodrigues(&Vector3::y_axis(), 1e-10);
        assert_relative_eq!(axis_angle(&r).1, 1e-10, max_relative = 1e-6);
    }

    /// Planted axes and angles, 180° and near it included, are recovered from their matrices.
    #[test]
    fn axis_angle_recovers_planted_rotations_up_to_180_degrees() {
        for (axis, deg) in [
            (Vector3::new(0.7057, 0.0, 0.7085), 180.0f64),
            (Vector3::new(-0.3822, -0.879, 0.285), 179.9999),
            (Vector3::new(1.0, 2.0, 3.0), 90.0),
            (Vector3::new(0.0, 0.0, 1.0), 1e-6),
            (Vector3::new(-1.0, 0.5, 0.2), 150.0),
        ] {
            let n = Unit::new_normalize(axis).into_inner();
            let (a, angle) = axis_angle(&rodrigues(&Unit::new_normalize(n), deg.to_radians()));
            let (a, d) = (a.into_inner(), angle.to_degrees());
            assert!((d - deg).abs() < 1e-6, "{deg}: {d}");
            // at 180° the axis is determined up to sign
            let err = if deg == 180.0 {
                (a - n).norm().min((a + n).norm())
            } else {
                (a - n).norm()
            };
            assert!(err < 1e-6, "{deg}°: axis {a:?} vs {n:?}");
        }
    }

    #[test]
    fn kabsch_refuses_collinear_and_mismatched_sets_and_never_reflects() {
        let line = [Vector3::x(), 2.0 * Vector3::x(), 3.0 * Vector3::x()];
        assert!(kabsch(&line, &line).is_none());
        assert!(kabsch(&line[..2], &line[..2]).is_none());
        assert!(kabsch(&line, &line[..2]).is_none());
        // a mirrored set is fitted by a proper rotation (det +1), not by the reflection
        let p = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(1.0, 1.0, 1.0),
        ];
        let q: Vec<_> = p.iter().map(|x| Vector3::new(x.x, x.y, -x.z)).collect();
        let fit = kabsch(&p, &q).unwrap();
        assert_relative_eq!(fit.rotation.determinant(), 1.0, epsilon = 1e-12);
    }

    #[test]
    fn rotation_about_a_line_is_a_pose() {
        let pivot = Vector3::new(1.0, 2.0, 3.0);
        let axis = Unit::new_normalize(Vector3::new(1.0, 1.0, 0.0));
        let p = Vector3::new(-4.0, 0.5, 7.0);
        let turned = Pose::identity().rotated_about(&pivot, &axis, 1.1);
        assert_relative_eq!(
            turned.apply(&p),
            crate::rotate_about_line(&p, &pivot, &axis, 1.1),
            epsilon = 1e-12
        );
        assert_relative_eq!(turned.apply(&pivot), pivot, epsilon = 1e-12);
    }
}
