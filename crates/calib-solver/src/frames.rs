//! Rigid alignment (Kabsch / Procrustes) and the transfer of a home-frame result to the user's
//! base and platform frames.

use nalgebra::{Matrix3, Vector3};
use platform_model::{Geometry, HomeGeometry, ModelError, Pose};

/// The rigid motion `x ↦ R x + t` (det R = +1) minimising `Σ |R pᵢ + t − qᵢ|²` (Kabsch).
///
/// Returns `None` with fewer than 3 points or when the points are collinear (the rotation about
/// their line is then undetermined).
///
/// ```
/// use nalgebra::{Unit, Vector3};
/// let r = platform_model::rodrigues(&Unit::new_normalize(Vector3::new(1.0, 2.0, 3.0)), 0.7);
/// let t = Vector3::new(5.0, -1.0, 2.0);
/// let p = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 2.0, 0.0), Vector3::new(0.0, 0.0, 3.0), Vector3::new(1.0, 1.0, 1.0)];
/// let q: Vec<_> = p.iter().map(|x| r * x + t).collect();
/// let (r2, t2) = calib_solver::kabsch(&p, &q).unwrap();
/// approx::assert_relative_eq!(r2, r, epsilon = 1e-12);
/// approx::assert_relative_eq!(t2, t, epsilon = 1e-12);
/// ```
pub fn kabsch(p: &[Vector3<f64>], q: &[Vector3<f64>]) -> Option<(Matrix3<f64>, Vector3<f64>)> {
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
    // sort is not guaranteed: find the two largest to test collinearity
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
    Some((r, cq - r * cp))
}

/// A calibrated home-frame geometry in the nominal's base and platform frames.
///
/// Base points a₂..a₆ are aligned to the nominal base points (a₁ is not identified and is kept from
/// the nominal); platform points b₁..b₆ are aligned to the nominal platform points; the home pose
/// follows.
pub fn to_user_frames(
    h: &HomeGeometry,
    nominal: &Geometry,
    name: &str,
) -> Result<Geometry, ModelError> {
    let src: Vec<Vector3<f64>> = h.base[1..].to_vec();
    let dst: Vec<Vector3<f64>> = nominal.base()[1..].to_vec();
    let (rb, tb) = kabsch(&src, &dst).ok_or(ModelError::DegenerateHomeFrame)?;
    let (rp, tp) =
        kabsch(&h.platform, nominal.platform()).ok_or(ModelError::DegenerateHomeFrame)?;
    let mut base: [Vector3<f64>; 6] = std::array::from_fn(|i| rb * h.base[i] + tb);
    base[0] = nominal.base()[0];
    let platform = std::array::from_fn(|i| rp * h.platform[i] + tp);
    // platform frame → home frame: x ↦ Rpᵀ(x − tp); home frame → base frame: y ↦ Rb y + tb
    let rot = rb * rp.transpose();
    let pos = tb - rot * tp;
    let g = Geometry::new(name, base, platform, Pose::new(rot, pos))?;
    match nominal.stroke() {
        Some(s) => g.clone().with_stroke(s).or(Ok(g)),
        None => Ok(g),
    }
}
