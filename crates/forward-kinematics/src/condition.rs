//! The condition of a pose: how far the platform moves when one leg length is off by 1 µm.
//!
//! At a pose with leg Jacobian `J` (rows `[nᵢᵀ, ((R Bᵢ) × nᵢ)ᵀ]`, `nᵢ` the unit leg vector, as
//! in [`track`](crate::track)), a small length error `δℓ` moves the pose by the twist
//! `(δp, δω) = J⁻¹ δℓ` to first order: the platform frame's origin by `δp`, its orientation by the
//! rotation vector `δω`, and platform point `Bᵢ` by `δp + δω × (R Bᵢ)`. The figures here are
//! those of an error of 1 µm on one leg at a time (one encoder off, the usual fault), for the
//! worst leg: the largest displacement of a platform attachment point (frame-independent) and the
//! rotation angle. Near a singularity `J` is nearly singular and both grow without bound; at a
//! singular pose they are infinite, or huge when rounding leaves `J` invertible.

use nalgebra::{Matrix6, Vector3};
use platform_model::{Geometry, Pose};

use crate::tracking::{condition as condition_number, lengths_and_jacobian, platform_radius};

/// The length-to-pose sensitivity at which [`PoseCondition::near_singularity`] warns by
/// default: a 1 µm leg error moving a platform point by 0.1 mm (amplification 100).
///
/// Why 100: inside a hexapod's designed workspace a leg error moves a platform point by
/// about 1–10 times as much (the built-in robot: 2.5 at home, 8 turned 80° about the vertical); at 100 a pose measured with
/// micrometre encoders is known to a tenth of a millimetre only, and half a degree of rotation
/// away from there the lengths may determine no pose at all.
pub const NEAR_SINGULAR_MM_PER_UM: f64 = 0.1;

/// How the pose responds to a 1 µm error on one leg ([`pose_condition`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct PoseCondition {
    /// Largest displacement of a platform attachment point (mm) caused by a 1 µm error on the
    /// worst leg.
    pub mm_per_um: f64,
    /// Largest rotation of the platform (degrees) caused by a 1 µm error on one leg.
    pub deg_per_um: f64,
    /// Per leg `i` (0-based): the largest point displacement (mm) and the rotation (degrees)
    /// caused by a 1 µm error on leg `i` alone.
    pub per_leg: [(f64, f64); 6],
    /// The leg (0-based) whose error moves the platform most.
    pub worst_leg: usize,
    /// 1-norm condition number of the scaled leg Jacobian (as [`Tracked::condition`](crate::Tracked::condition)).
    pub condition: f64,
}

impl PoseCondition {
    /// Whether a 1 µm leg error moves a platform point by more than `limit_mm_per_um` mm
    /// (e.g. [`NEAR_SINGULAR_MM_PER_UM`]); always true at a singular pose.
    pub fn near_singularity(&self, limit_mm_per_um: f64) -> bool {
        self.mm_per_um.is_nan() || self.mm_per_um > limit_mm_per_um
    }
}

/// The length-to-pose sensitivity of `geometry` at `pose` (see the module documentation).
/// Infinite figures at a singular pose (or one where a leg has zero length); nothing panics.
///
/// ```
/// use forward_kinematics::{pose_condition, NEAR_SINGULAR_MM_PER_UM};
/// let g = platform_model::builtin("nategh-agheli-2009")?;
/// let c = pose_condition(&g, g.home());
/// // at home a 1 µm leg error moves a platform point by about 2 µm
/// assert!(c.mm_per_um > 0.001 && c.mm_per_um < 0.003);
/// assert!(!c.near_singularity(NEAR_SINGULAR_MM_PER_UM));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn pose_condition(geometry: &Geometry, pose: &Pose) -> PoseCondition {
    // unit-free rotation columns, as in tracking: the condition number means something
    let scale = platform_radius(geometry);
    let (_, j) = lengths_and_jacobian(geometry, pose, scale);
    let inverse = j.try_inverse().filter(|m| m.iter().all(|x| x.is_finite()));
    let per_leg = std::array::from_fn(|leg| match &inverse {
        Some(inv) => leg_sensitivity(geometry, pose, inv, scale, leg),
        None => (f64::INFINITY, f64::INFINITY),
    });
    let worst_leg = (0..6)
        .max_by(|&a, &b| per_leg[a].0.total_cmp(&per_leg[b].0))
        .unwrap_or(0);
    PoseCondition {
        mm_per_um: per_leg.iter().map(|s| s.0).fold(0.0, f64::max),
        deg_per_um: per_leg.iter().map(|s| s.1).fold(0.0, f64::max),
        per_leg,
        worst_leg,
        condition: condition_number(&j),
    }
}

/// Point displacement (mm) and rotation (degrees) for 1 µm on `leg`: column `leg` of `J⁻¹`.
fn leg_sensitivity(
    g: &Geometry,
    pose: &Pose,
    inv: &Matrix6<f64>,
    scale: f64,
    leg: usize,
) -> (f64, f64) {
    const UM: f64 = 1e-3;
    let col = inv.column(leg) * UM;
    let dp = Vector3::new(col[0], col[1], col[2]);
    // the Jacobian's rotation columns are divided by `scale`, so its unknowns are `scale · δω`
    let dw = Vector3::new(col[3], col[4], col[5]) / scale;
    let moved = g
        .platform()
        .iter()
        .map(|b| (dp + dw.cross(&(pose.rotation * b))).norm())
        .fold(0.0, f64::max);
    (moved, dw.norm().to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{TrackOptions, track};
    use nalgebra::Unit;

    /// The planted truth: lengths of a pose, one leg lengthened by a small δ, the pose
    /// recovered by tracking Newton. The platform points move by δ times the predicted
    /// sensitivity, to first order (δ = 1 µm: the second-order term is ~1e-6 relative).
    #[test]
    fn sensitivity_matches_the_pose_moved_by_tracking() {
        let g = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
        let axis = Unit::new_normalize(Vector3::new(0.4, -1.0, 0.3));
        let pose = g
            .home()
            .rotated_about(&Vector3::new(10.0, -5.0, 520.0), &axis, 0.2);
        let c = pose_condition(&g, &pose);
        let lengths = g.leg_lengths(&pose);
        let opts = TrackOptions {
            tolerance_mm: 1e-12,
            ..TrackOptions::default()
        };
        for leg in 0..6 {
            let mut l = lengths;
            l[leg] += 1e-3;
            let moved = track(&g, &l, &pose, &opts).unwrap().pose;
            let displacement = g
                .platform()
                .iter()
                .map(|b| (moved.apply(b) - pose.apply(b)).norm())
                .fold(0.0, f64::max);
            let angle = pose.angle_to(&moved).to_degrees();
            let (mm, deg) = c.per_leg[leg];
            approx::assert_relative_eq!(displacement, mm, max_relative = 1e-4);
            approx::assert_relative_eq!(angle, deg, max_relative = 1e-4);
        }
        let worst = c.per_leg[c.worst_leg].0;
        assert_eq!(worst, c.mm_per_um);
        assert!(c.condition.is_finite() && c.condition > 1.0);
    }

    /// The built-in design (3-fold symmetric) turned about the vertical through its home
    /// position: at ±90° the leg Jacobian loses rank (condition 4e16, measured), at home a 1 µm
    /// error moves a point by 2.5 µm.
    fn turned(g: &Geometry, deg: f64) -> Pose {
        g.home()
            .rotated_about(&g.home().position, &Vector3::z_axis(), deg.to_radians())
    }

    #[test]
    fn singular_pose_is_flagged() {
        let g = platform_model::builtin("nategh-agheli-2009").unwrap();
        let home = pose_condition(&g, g.home());
        assert!(!home.near_singularity(NEAR_SINGULAR_MM_PER_UM), "{home:?}");
        approx::assert_relative_eq!(home.mm_per_um, 2.49e-3, max_relative = 1e-2);
        // exactly singular up to rounding: the figures are huge (or infinite), never small
        let c = pose_condition(&g, &turned(&g, 90.0));
        assert!(c.near_singularity(NEAR_SINGULAR_MM_PER_UM));
        assert!(
            c.mm_per_um > 1e6 && c.deg_per_um > 1e6 && c.condition > 1e12,
            "{c:?}"
        );
    }

    /// Approaching the singularity the sensitivity grows as the inverse distance to it; 0.01°
    /// away it is flagged.
    #[test]
    fn sensitivity_grows_towards_a_singularity() {
        let g = platform_model::builtin("nategh-agheli-2009").unwrap();
        let figures: Vec<PoseCondition> = [80.0, 85.0, 89.0, 89.9, 89.99]
            .iter()
            .map(|&deg| pose_condition(&g, &turned(&g, deg)))
            .collect();
        assert!(
            figures.windows(2).all(|w| w[0].mm_per_um < w[1].mm_per_um),
            "{figures:?}"
        );
        // inverse distance: 10x closer, about 10x more sensitive
        let ratio = figures[4].mm_per_um / figures[3].mm_per_um;
        assert!((8.0..12.0).contains(&ratio), "{ratio}");
        assert!(figures[4].near_singularity(NEAR_SINGULAR_MM_PER_UM));
        assert!(!figures[0].near_singularity(NEAR_SINGULAR_MM_PER_UM));
    }
}
