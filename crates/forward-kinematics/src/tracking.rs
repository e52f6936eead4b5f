//! Tracking FK: Newton's method on the pose from a nearby start, for a controller loop.
//!
//! Unknowns: a position increment δp and a rotation increment δω (`R ← exp([δω]×) R`); lengths
//! `ℓᵢ = |R Bᵢ + p − Aᵢ|`, Jacobian rows `[nᵢᵀ, ((R Bᵢ) × nᵢ)ᵀ]`, `nᵢ` the unit leg vector.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use platform_model::{Geometry, Pose, rodrigues};

use crate::error::FkError;

/// Options of [`track`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackOptions {
    /// Largest number of Newton iterations.
    pub max_iterations: usize,
    /// Convergence: every |length − target| below this (mm). The default 1e-9 mm is ~1e-12
    /// relative at a 1 m leg: a few ulp of the length computation, far below any sensor.
    pub tolerance_mm: f64,
    /// Refuse a pose whose scaled leg Jacobian (translation columns unit-free, rotation columns
    /// times the platform radius) has a 1-norm condition number above this: a relative length
    /// error ε moves the pose by up to `condition · ε` relative, and near a singularity Newton
    /// converges only linearly to a point the lengths barely determine. Well-designed hexapods
    /// have condition numbers of 10–100 in their workspace; at the default 1e5 a 1 µm length error
    /// on 600 mm legs may move the pose by ~0.2 mm, which is no longer a measurement.
    pub max_condition: f64,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            max_iterations: 20,
            tolerance_mm: 1e-9,
            max_condition: 1e5,
        }
    }
}

/// Why tracking Newton stopped successfully.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum TrackTermination {
    /// Every length matches within the tolerance.
    Converged,
}

/// The report of a successful [`track`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracked {
    /// The pose found.
    pub pose: Pose,
    /// Newton iterations used.
    pub iterations: usize,
    /// Largest |length − target| at the pose (mm).
    pub residual_mm: f64,
    /// 1-norm condition number of the scaled leg Jacobian at the pose.
    pub condition: f64,
    /// Why it stopped.
    pub termination: TrackTermination,
}

/// Leg lengths and the leg Jacobian (rotation columns scaled by `scale`, so both halves are
/// unit-free and the condition number means something).
pub(crate) fn lengths_and_jacobian(
    g: &Geometry,
    pose: &Pose,
    scale: f64,
) -> ([f64; 6], Matrix6<f64>) {
    let mut l = [0.0; 6];
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let rb = pose.rotation * g.platform()[i];
        let leg = rb + pose.position - g.base()[i];
        let n = leg.norm();
        l[i] = n;
        let u = if n > 0.0 { leg / n } else { Vector3::zeros() };
        let m = rb.cross(&u) / scale;
        for k in 0..3 {
            j[(i, k)] = u[k];
            j[(i, 3 + k)] = m[k];
        }
    }
    (l, j)
}

/// The platform radius: the largest distance of a platform point from their centroid (mm).
///
/// ```
/// let g = platform_model::builtin("nategh-agheli-2009").unwrap();
/// approx::assert_relative_eq!(forward_kinematics::platform_radius(&g), 125.0, epsilon = 0.1);
/// ```
pub fn platform_radius(g: &Geometry) -> f64 {
    let c = g.platform().iter().sum::<Vector3<f64>>() / 6.0;
    g.platform()
        .iter()
        .map(|b| (b - c).norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE)
}

/// 1-norm condition number of `j` (infinite when singular).
pub(crate) fn condition(j: &Matrix6<f64>) -> f64 {
    let norm1 = |m: &Matrix6<f64>| {
        (0..6)
            .map(|c| m.column(c).iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    match j.try_inverse() {
        Some(inv) => norm1(j) * norm1(&inv),
        None => f64::INFINITY,
    }
}

fn reorthonormalise(r: &Matrix3<f64>) -> Matrix3<f64> {
    let u = nalgebra::UnitQuaternion::from_matrix(r);
    *u.to_rotation_matrix().matrix()
}

/// Newton's method from `start` to the pose with leg lengths `lengths`.
///
/// ```
/// use platform_model::builtin;
/// use forward_kinematics::{track, TrackOptions};
/// let g = builtin("nategh-agheli-2009")?;
/// let target = g.home().rotated_about(&g.home().position, &nalgebra::Vector3::x_axis(), 0.05);
/// let lengths = g.leg_lengths(&target);
/// let found = track(&g, &lengths, g.home(), &TrackOptions::default())?;
/// approx::assert_relative_eq!(found.pose.position, target.position, epsilon = 1e-9);
/// assert!(found.residual_mm < 1e-9 && found.iterations < 8);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn track(
    geometry: &Geometry,
    lengths: &[f64; 6],
    start: &Pose,
    opts: &TrackOptions,
) -> Result<Tracked, FkError> {
    crate::solve::check_lengths(lengths)?;
    let scale = platform_radius(geometry);
    let mut pose = *start;
    let mut residual = f64::INFINITY;
    for it in 0..=opts.max_iterations {
        let (l, j) = lengths_and_jacobian(geometry, &pose, scale);
        let err = Vector6::from_fn(|i, _| lengths[i] - l[i]);
        residual = err.amax();
        if !residual.is_finite() {
            break;
        }
        if residual <= opts.tolerance_mm {
            let cond = condition(&j);
            if cond > opts.max_condition {
                return Err(FkError::NearSingular {
                    condition: cond,
                    limit: opts.max_condition,
                });
            }
            return Ok(Tracked {
                pose: Pose::new(reorthonormalise(&pose.rotation), pose.position),
                iterations: it,
                residual_mm: residual,
                condition: cond,
                termination: TrackTermination::Converged,
            });
        }
        if it == opts.max_iterations {
            break;
        }
        let Some(d) = j.lu().solve(&err) else {
            return Err(FkError::NearSingular {
                condition: f64::INFINITY,
                limit: opts.max_condition,
            });
        };
        let dp = Vector3::new(d[0], d[1], d[2]);
        let dw = Vector3::new(d[3], d[4], d[5]) / scale;
        let angle = dw.norm();
        let r = if angle > 0.0 {
            rodrigues(&nalgebra::Unit::new_unchecked(dw / angle), angle) * pose.rotation
        } else {
            pose.rotation
        };
        pose = Pose::new(r, pose.position + dp);
    }
    Err(FkError::NotConverged {
        iterations: opts.max_iterations,
        residual_mm: residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_finite_differences() {
        let g = platform_model::builtin("nategh-agheli-2009").unwrap();
        let pose = g
            .home()
            .rotated_about(&Vector3::new(5.0, 0.0, 0.0), &Vector3::y_axis(), 0.1);
        let s = platform_radius(&g);
        let (_, j) = lengths_and_jacobian(&g, &pose, s);
        let h = 1e-6;
        for k in 0..6 {
            let perturbed = |sign: f64| {
                let mut d = Vector6::zeros();
                d[k] = sign * h;
                let dw = Vector3::new(d[3], d[4], d[5]) / s;
                let r = if dw.norm() > 0.0 {
                    rodrigues(&nalgebra::Unit::new_normalize(dw), dw.norm()) * pose.rotation
                } else {
                    pose.rotation
                };
                let p = Pose::new(r, pose.position + Vector3::new(d[0], d[1], d[2]));
                g.leg_lengths(&p)
            };
            let (lp, lm) = (perturbed(1.0), perturbed(-1.0));
            for i in 0..6 {
                let fd = (lp[i] - lm[i]) / (2.0 * h);
                assert!(
                    (fd - j[(i, k)]).abs() < 1e-6,
                    "leg {i} column {k}: {fd} vs {}",
                    j[(i, k)]
                );
            }
        }
    }
}
