//! Phase 3: the exact symmetric images of a solution, which fit every measurement exactly as well,
//! and their covariances.
//!
//! - **Mirror** `z → −z` (every angle negated): a reflection keeps every distance, so it always
//!   fits.
//! - **Radial dual** of leg j: `(a_j, b_j) ↦ (|b_j|/|a_j| · a_j, |a_j|/|b_j| · b_j)`. With every
//!   rotation axis through b₁ = 0 (pairs (1,k) only), `L² = |a|² + |b|² − 2 aᵀR b` and `aᵀRb`
//!   depends only on `|a||b|` and the directions, so swapping the two lengths changes no leg length
//!   at any pose. It is the second root of the stage-2 home equation.
//!
//! An image `y = φ(x)` of an exact symmetry has residuals `r(φ(x)) = r(x)`, so
//! `J(y) Jφ(x) = J(x)` and its covariance is `Jφ Cov(x) Jφᵀ` exactly: the mirror only flips signs
//! (standard deviations unchanged), a radial dual maps its leg's six coordinates linearly.

use nalgebra::{DVector, Matrix3, Matrix6, Vector3};
use platform_model::{HomeGeometry, Leg, LegSet, Measurements};

use crate::frames::aligned_point_distances;
use crate::model::LengthModel;
use crate::montecarlo::point_distances;
use crate::stage3::{Covariance, PointStd};

use super::{CalibrationOptions, Candidate, CandidateId, Origin};

/// Which exact symmetries the session has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Symmetries {
    /// Radial duals exist (every rotation axis passes through b₁).
    pub radial: bool,
}

impl Symmetries {
    /// The symmetries of a session: radial duals when every pair clamps leg 1 (every axis then
    /// passes through b₁); a pair without leg 1 turns about an axis off the origin and breaks them
    /// (offsets.md §2). The mirror always remains.
    pub fn of(m: &Measurements) -> Self {
        Symmetries {
            radial: m.pairs.iter().all(|p| p.pair.clamps_leg_one()),
        }
    }
}

/// The legs a radial dual may swap: every leg but 1, whose platform point is the origin.
fn dual_legs() -> LegSet {
    LegSet::ALL.iter().filter(|l| *l != Leg::ONE).collect()
}

/// The radial dual of the legs in `legs` (see the module documentation).
///
/// ```
/// use calib_solver::radial_dual;
/// use platform_model::{Leg, LegSet};
/// let h = platform_model::builtin("nategh-agheli-2009-measured").unwrap().in_home_frame().unwrap();
/// let leg4 = Leg::from_number(4).unwrap();
/// let d = radial_dual(&h, LegSet::of(&[leg4]));
/// let j = leg4.index();
/// approx::assert_relative_eq!(d.base[j].norm(), h.platform[j].norm(), epsilon = 1e-9);
/// approx::assert_relative_eq!(d.platform[j].norm(), h.base[j].norm(), epsilon = 1e-9);
/// approx::assert_relative_eq!(d.home_lengths()[j], h.home_lengths()[j], epsilon = 1e-9);
/// ```
pub fn radial_dual(g: &HomeGeometry, legs: LegSet) -> HomeGeometry {
    let mut out = *g;
    for leg in legs.iter().filter(|l| *l != Leg::ONE) {
        let j = leg.index();
        let (na, nb) = (g.base[j].norm(), g.platform[j].norm());
        if na > 0.0 && nb > 0.0 {
            out.base[j] = g.base[j] * (nb / na);
            out.platform[j] = g.platform[j] * (na / nb);
        }
    }
    out
}

/// Every angle negated.
pub(super) fn negate(angles: &[Vec<f64>]) -> Vec<Vec<f64>> {
    angles
        .iter()
        .map(|a| a.iter().map(|t| -t).collect())
        .collect()
}

/// The image of a solution under the mirror `z → −z` (angles negated) and radial duals.
pub fn image(
    g: &HomeGeometry,
    angles: &[Vec<f64>],
    mirror: bool,
    radial: LegSet,
) -> (HomeGeometry, Vec<Vec<f64>>) {
    let d = radial_dual(g, radial);
    if mirror {
        (d.mirrored(), negate(angles))
    } else {
        (d, angles.to_vec())
    }
}

/// The offsets' differences (mm) of the legs in `legs` between two geometries that both carry
/// offsets. An offset that was not estimated (lengths, or a leg that never moves) is copied from
/// the nominal, so its difference is zero: harmless to a sum or a maximum, but it would dilute an
/// RMS, which is why [`distances`] asks only for the estimated ones.
fn offset_differences(
    a: &HomeGeometry,
    b: &HomeGeometry,
    legs: LegSet,
) -> impl Iterator<Item = f64> {
    let pairs = a.offsets.zip(b.offsets);
    legs.iter()
        .filter_map(move |leg| pairs.map(|(x, y)| (x[leg.index()] - y[leg.index()]).abs()))
}

/// Root-sum-square, largest and RMS distance to the nominal over every identified point (base
/// points of identified legs, platform points) after the best rigid alignment of the candidate
/// onto the nominal ([`aligned_point_distances`]: the nominal's own home frame is tilted by its
/// errors), and over the estimated offsets (`offsets`; [`LengthModel::offset_legs`]).
pub(super) fn distances(
    g: &HomeGeometry,
    nominal: &HomeGeometry,
    identified: LegSet,
    offsets: LegSet,
) -> (f64, f64, f64) {
    let (mut ss, mut mx, mut n) = (0.0, 0.0f64, 0usize);
    let points = aligned_point_distances(g, nominal, identified);
    for d in points
        .into_iter()
        .chain(offset_differences(g, nominal, offsets))
    {
        ss += d * d;
        mx = mx.max(d);
        n += 1;
    }
    (ss.sqrt(), mx, (ss / n.max(1) as f64).sqrt())
}

/// The largest point (or offset) difference between two geometries over the identified points.
pub(super) fn max_diff(a: &HomeGeometry, b: &HomeGeometry, identified: LegSet) -> f64 {
    point_distances(a, b, identified)
        .map(|(_, d)| d)
        .chain(offset_differences(a, b, LegSet::ALL))
        .fold(0.0, f64::max)
}

/// Which member of its symmetry class a geometry was mapped to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Variant {
    pub mirror: bool,
    pub radial: LegSet,
    /// Legs reflected through b₁ (their pair's angles negated).
    pub reflected: LegSet,
}

/// The point reflection of the legs in `legs` through b₁, `(a_j, b_j) → (−a_j, −b_j)`, the result
/// expressed in its home frame again (b₂ on +x, b₃ in the xy-plane with y > 0: a rotation of
/// every point, a₁ included); `None` if b₂ and b₃ are degenerate.
///
/// With every rotation axis through b₁ it is an exact symmetry: `L² = |a|² + |b|² − 2aᵀRb` and
/// `(−a)ᵀR(−b) = aᵀRb`, the axis of pair (1,j) turning around (its angles negated, [`reflect`]).
/// Reflecting every leg is the mirror composed with a rotation.
pub fn point_reflection(g: &HomeGeometry, legs: LegSet) -> Option<HomeGeometry> {
    let mut out = *g;
    for leg in legs.iter().filter(|l| *l != Leg::ONE) {
        let j = leg.index();
        out.base[j] = -g.base[j];
        out.platform[j] = -g.platform[j];
    }
    let frame = platform_model::HomeFrame::from_points(
        &Vector3::zeros(),
        &out.platform[1],
        &out.platform[2],
    )
    .ok()?;
    for j in 0..6 {
        out.base[j] = frame.to_home(&out.base[j]);
        out.platform[j] = frame.to_home(&out.platform[j]);
    }
    out.platform[0] = Vector3::zeros();
    out.platform[1].y = 0.0;
    out.platform[1].z = 0.0;
    out.platform[2].z = 0.0;
    Some(out)
}

/// The angles after the point reflection of `legs`: a pair whose axis leg (the clamped leg other
/// than 1) is reflected turns the other way.
pub(super) fn reflect_angles(
    angles: &[Vec<f64>],
    pairs: &[platform_model::ClampedPair],
    legs: LegSet,
) -> Vec<Vec<f64>> {
    angles
        .iter()
        .zip(pairs)
        .map(|(a, p)| {
            let axis = p.legs().into_iter().find(|l| *l != Leg::ONE);
            if axis.is_some_and(|l| legs.contains(l)) {
                a.iter().map(|t| -t).collect()
            } else {
                a.clone()
            }
        })
        .collect()
}

/// The member of a solution's symmetry class nearest the nominal (with `symmetric` false only the
/// mirror is chosen). Each choice is made on quantities that do not depend on the frame, since
/// the nominal's own home frame may be far off (a b₂ 50 mm off on a platform whose b₁b₂ is 40 mm
/// long turns it by tens of degrees):
///
/// 1. per leg the radial root whose lengths `(|a_j|, |b_j|)` are nearer the nominal's;
/// 2. the point reflections (legs 3..6; reflecting leg 2 too is the mirror) whose Gram matrix of
///    the points a₂..a₆, b₂..b₆ is nearest the nominal's (a reflection of leg j flips the sign of
///    every product with its two points);
/// 3. the mirror by the distance after rigid alignment.
pub(super) fn canonical(
    g: &HomeGeometry,
    nominal: &HomeGeometry,
    identified: LegSet,
    symmetric: Symmetries,
) -> (HomeGeometry, Variant) {
    nearest_variant(g, nominal, identified, symmetric.radial)
}

/// [`canonical`], the reflections and radial duals chosen when `duals_and_reflections`.
pub(super) fn nearest_variant(
    g: &HomeGeometry,
    nominal: &HomeGeometry,
    identified: LegSet,
    duals_and_reflections: bool,
) -> (HomeGeometry, Variant) {
    let mut radial = LegSet::EMPTY;
    let mut reflected = LegSet::EMPTY;
    let mut x = *g;
    if duals_and_reflections {
        for leg in dual_legs().iter() {
            let (kept, dual) = radial_choice_distance(&x, nominal, leg);
            if dual < kept {
                radial.insert(leg);
            }
        }
        x = radial_dual(&x, radial);
        reflected = nearest_reflections(&x, nominal);
    }
    // (with no leg reflected this only turns the geometry into its home frame: stage 3 may end
    // with x₂ < 0 or y₃ < 0, the home frame turned by π, when the nominal's own is that far off)
    let framed = point_reflection(&x, reflected).unwrap_or(x);
    let identity = Variant {
        mirror: false,
        radial,
        reflected,
    };
    let mirrored = framed.mirrored();
    // Only the root-sum-square is used: copied offsets add zero to it.
    let d0 = distances(&framed, nominal, identified, LegSet::ALL).0;
    let d1 = distances(&mirrored, nominal, identified, LegSet::ALL).0;
    if d1 < d0 {
        (
            mirrored,
            Variant {
                mirror: true,
                ..identity
            },
        )
    } else {
        (framed, identity)
    }
}

/// For one leg, how far its lengths `(|a_j|, |b_j|)` are from the nominal's as they are and after
/// the radial dual (which swaps them): `(as is, dual)`, mm² (frame-invariant).
pub(super) fn radial_choice_distance(
    g: &HomeGeometry,
    nominal: &HomeGeometry,
    leg: Leg,
) -> (f64, f64) {
    let j = leg.index();
    let (na, nb) = (nominal.base[j].norm(), nominal.platform[j].norm());
    let (a, b) = (g.base[j].norm(), g.platform[j].norm());
    (
        (a - na).powi(2) + (b - nb).powi(2),
        (b - na).powi(2) + (a - nb).powi(2),
    )
}

/// The legs (among 3..6) whose point reflection brings the Gram matrix of a₂..a₆, b₂..b₆ nearest
/// the nominal's.
fn nearest_reflections(g: &HomeGeometry, nominal: &HomeGeometry) -> LegSet {
    let points = |h: &HomeGeometry| -> [(usize, Vector3<f64>); 10] {
        std::array::from_fn(|i| {
            let j = 1 + i % 5;
            (j, if i < 5 { h.platform[j] } else { h.base[j] })
        })
    };
    let (p, q) = (points(g), points(nominal));
    let mut best = (f64::INFINITY, 0u32);
    for mask in 0u32..16 {
        // bit m: leg m + 3 (index m + 2)
        let sign = |j: usize| {
            if j >= 2 && mask >> (j - 2) & 1 == 1 {
                -1.0
            } else {
                1.0
            }
        };
        let mut cost = 0.0;
        for a in 0..10 {
            for b in a + 1..10 {
                let gp = sign(p[a].0) * sign(p[b].0) * p[a].1.dot(&p[b].1);
                cost += (gp - q[a].1.dot(&q[b].1)).powi(2);
            }
        }
        if cost < best.0 {
            best = (cost, mask);
        }
    }
    (0..4)
        .filter(|m| best.1 >> m & 1 == 1)
        .map(|m| Leg::ALL[m + 2])
        .collect()
}

/// Every exact image of every solution (mirror and radial duals), except images that coincide with
/// their source (a symmetric robot is its own image). Ids continue after the solutions'.
pub(super) fn symmetric_images(
    model: &LengthModel,
    nominal: &HomeGeometry,
    solutions: &[Candidate],
    symmetric: Symmetries,
    opts: &CalibrationOptions,
) -> Vec<Candidate> {
    let identified = model.identified_legs();
    let offsets = model.offset_legs();
    let radial_sets: Vec<LegSet> = if symmetric.radial {
        dual_legs().subsets().collect()
    } else {
        vec![LegSet::EMPTY]
    };
    let mut out = Vec::new();
    let mut next = solutions.len();
    for src in solutions {
        for mirror in [false, true] {
            for &radial in &radial_sets {
                if !mirror && radial.is_empty() {
                    continue;
                }
                let (g, angles) = image(&src.geometry, &src.angles, mirror, radial);
                if max_diff(&g, &src.geometry, identified) < opts.dedup_mm {
                    continue;
                }
                let (distance_to_nominal, max_point_distance, rms_distance_to_nominal) =
                    distances(&g, nominal, identified, offsets);
                out.push(Candidate {
                    id: CandidateId(next),
                    params: model.pack(&g, &angles),
                    geometry: g,
                    angles,
                    distance_to_nominal,
                    max_point_distance,
                    rms_distance_to_nominal,
                    origin: Origin::Image {
                        of: src.id,
                        mirror,
                        radial,
                    },
                    ..src.clone()
                });
                next += 1;
            }
        }
    }
    out
}

/// Jacobian of the radial dual of one leg, `(a, b) ↦ (|b| â, |a| b̂)`, with respect to `(a, b)`:
///
/// ```text
/// ∂a'/∂a = |b|/|a| (I − â âᵀ),  ∂a'/∂b = â b̂ᵀ,  ∂b'/∂a = b̂ âᵀ,  ∂b'/∂b = |a|/|b| (I − b̂ b̂ᵀ).
/// ```
fn dual_jacobian(a: &Vector3<f64>, b: &Vector3<f64>) -> Matrix6<f64> {
    let (na, nb) = (a.norm(), b.norm());
    let (ah, bh) = (a / na, b / nb);
    let i = Matrix3::identity();
    let mut j = Matrix6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&((i - ah * ah.transpose()) * (nb / na)));
    j.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(ah * bh.transpose()));
    j.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(bh * ah.transpose()));
    j.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&((i - bh * bh.transpose()) * (na / nb)));
    j
}

/// Standard deviations of the image of `src` with the radial duals of `radial` (and any mirror,
/// which changes no standard deviation), from the source's covariance.
pub(super) fn image_std(
    model: &LengthModel,
    cov: &Covariance,
    src: &HomeGeometry,
    radial: LegSet,
    sigma: f64,
) -> PointStd {
    let mut std = cov.point_std(model, sigma);
    for leg in radial.iter().filter(|l| *l != Leg::ONE) {
        let j = leg.index();
        // the leg's six coordinates, those that are parameters
        let idx: [Option<usize>; 6] = std::array::from_fn(|k| {
            if k < 3 {
                model.base_index(leg, k)
            } else {
                model.platform_index(leg, k - 3)
            }
        });
        let jac = dual_jacobian(&src.base[j], &src.platform[j]);
        let mut var = [0.0; 6];
        for (r, v) in var.iter_mut().enumerate() {
            if idx[r].is_none() {
                continue;
            }
            let mut row = DVector::zeros(6);
            for c in 0..6 {
                if idx[c].is_some() {
                    row[c] = jac[(r, c)];
                }
            }
            let mut s = 0.0;
            for c1 in 0..6 {
                for c2 in 0..6 {
                    if let (Some(i1), Some(i2)) = (idx[c1], idx[c2]) {
                        s += row[c1] * cov.global[(i1, i2)] * row[c2];
                    }
                }
            }
            *v = s;
        }
        if let Some(b) = std.base[j].as_mut() {
            *b = Vector3::from_fn(|c, _| sigma * var[c].sqrt());
        }
        std.platform[j] = Vector3::from_fn(|c, _| sigma * var[3 + c].sqrt());
    }
    std
}
