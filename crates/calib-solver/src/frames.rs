//! Frame-invariant comparison of robots (after the Kabsch alignment of [`platform_model::kabsch`])
//! and the transfer of a home-frame result to the user's base and platform frames.

use nalgebra::Vector3;
use platform_model::{Geometry, HomeGeometry, Leg, LegSet, ModelError, Pose, kabsch};

/// The distances between the identified points of `a` and `b` after the rigid motion that best
/// aligns `a` onto `b` (Kabsch over every identified point jointly: the base points of `identified`
/// and the six platform points, all in the home configuration), base points first in leg order,
/// then b₁..b₆. This is the frame-invariant comparison of two robots: a robot is only determined
/// up to one rigid motion of its whole home configuration, and the home frame a geometry is given
/// in is fixed by its own b₁, b₂, b₃ (b₂ is only 86 mm from b₁ on the built-in robot), so a rough
/// nominal's home frame is tilted against the truth's and a distance taken in the two home frames
/// grows with the lever arm. Falls back to the distances without alignment when the points are
/// collinear.
///
/// ```
/// use calib_solver::frames::aligned_point_distances;
/// use nalgebra::{Unit, Vector3};
/// use platform_model::LegSet;
/// let h = platform_model::builtin("nategh-agheli-2009").unwrap().in_home_frame().unwrap();
/// let r = platform_model::rodrigues(&Unit::new_normalize(Vector3::new(0.3, -1.0, 0.2)), 0.05);
/// let t = Vector3::new(3.0, -2.0, 1.0);
/// let mut moved = h;
/// for p in moved.base.iter_mut().chain(moved.platform.iter_mut()) {
///     *p = r * *p + t;
/// }
/// let d = aligned_point_distances(&moved, &h, LegSet::ALL);
/// assert_eq!(d.len(), 12);
/// assert!(d.iter().all(|x| *x < 1e-9));
/// ```
pub fn aligned_point_distances(a: &HomeGeometry, b: &HomeGeometry, identified: LegSet) -> Vec<f64> {
    let points = |g: &HomeGeometry| -> Vec<Vector3<f64>> {
        identified
            .iter()
            .map(|l| g.base[l.index()])
            .chain(g.platform.iter().copied())
            .collect()
    };
    let (p, q) = (points(a), points(b));
    let fit = kabsch(&p, &q).unwrap_or_else(Pose::identity);
    p.iter()
        .zip(&q)
        .map(|(x, y)| (fit.apply(x) - y).norm())
        .collect()
}

/// A calibrated home-frame geometry in the nominal's base and platform frames.
///
/// The identified base points are aligned to the nominal's base points; platform points b₁..b₆ are
/// aligned to the nominal platform points; the home pose follows. A base point that is not
/// identified (a₁ under pairs (1,k)) is the nominal's, moved along the line to its leg's platform
/// point at home until that leg has its measured home length `home_lengths[j]` (the point of that
/// sphere nearest the nominal's: the data say nothing else of it, and the file must reproduce every
/// measured length); `None` keeps the nominal's as it is. Offsets are the calibrated ones when
/// estimated, otherwise the nominal's; the stroke is the nominal's.
pub fn to_user_frames(
    h: &HomeGeometry,
    nominal: &Geometry,
    identified: LegSet,
    home_lengths: Option<&[f64; 6]>,
    name: &str,
) -> Result<Geometry, ModelError> {
    let legs: Vec<Leg> = identified.iter().collect();
    let src: Vec<Vector3<f64>> = legs.iter().map(|l| h.base[l.index()]).collect();
    let dst: Vec<Vector3<f64>> = legs.iter().map(|l| nominal.base()[l.index()]).collect();
    let Pose {
        rotation: rb,
        position: tb,
    } = kabsch(&src, &dst).ok_or(ModelError::DegenerateHomeFrame)?;
    let Pose {
        rotation: rp,
        position: tp,
    } = kabsch(&h.platform, nominal.platform()).ok_or(ModelError::DegenerateHomeFrame)?;
    let platform: [Vector3<f64>; 6] = std::array::from_fn(|i| rp * h.platform[i] + tp);
    // platform frame → home frame: x ↦ Rpᵀ(x − tp); home frame → base frame: y ↦ Rb y + tb
    let rot = rb * rp.transpose();
    let pos = tb - rot * tp;
    let base: [Vector3<f64>; 6] = std::array::from_fn(|i| {
        if identified.contains(Leg::ALL[i]) {
            return rb * h.base[i] + tb;
        }
        let a = nominal.base()[i];
        let b = rot * platform[i] + pos;
        match home_lengths {
            Some(l) if l[i] > 0.0 && (a - b).norm() > 0.0 => b + (a - b) * (l[i] / (a - b).norm()),
            _ => a,
        }
    });
    let mut g = Geometry::new(name, base, platform, Pose::new(rot, pos))?;
    if let Some(o) = h.offsets.or(nominal.offsets()) {
        g = g.with_offsets(o)?;
    }
    match nominal.stroke() {
        Some(s) => g.clone().with_stroke(s).or(Ok(g)),
        None => Ok(g),
    }
}
