//! Every assembly mode by elimination: an action-matrix template (`bezoutian`).
//!
//! ## Equations
//!
//! In the normalised frames of `system::Normalisation` (a₁ = b₁ = 0, unit scale), pre-rotated by two
//! fixed rotations `P` (base) and `Q` (platform) so that no coordinate of the data is zero by
//! design (a zero coefficient can make a template pivot vanish), write the rotation as the
//! quaternion `(1, a, b, c)`, `v = (a, b, c)`, and the position of b₁ as `t = (u, v, w)`. With
//! `R̃ = N R = (1 − |v|²) I + 2 v vᵀ + 2 [v]×` and `N = 1 + |v|²`, leg 1 reads `|t|² = ℓ₁²` and
//! leg i, multiplied by `N` and with `|t|²` replaced by `ℓ₁²`,
//!
//! ```text
//! f₀ = u² + v² + w² − ℓ₁²
//! fᵢ = 2 t·(R̃ bᵢ − N aᵢ) + N (|aᵢ|² + |bᵢ|² + ℓ₁² − ℓᵢ²) − 2 aᵢ·R̃ bᵢ,   i = 2..6:
//! ```
//!
//! six equations in six unknowns, of degrees 2 and 3 (quadratic in the rotation, linear in the
//! translation). For generic data this affine system has exactly 40 roots (an exact Gröbner
//! basis over 𝔽₃₀₀₁₁ of a random instance: `vdim` 40, Singular; `tools/template.py`).
//!
//! ## Templates
//!
//! `src/templates/` lists the products `m·fᵢ` of each template, its basis (`1` and the six
//! unknowns among them) and the action variable `a`. They were found once, over the prime field
//! 𝔽₃₀₀₁₁, by `tools/template.py`: all products of bidegree ≤ (4, 3) in (rotation,
//! translation); the basis by the fixpoint of Byröd et al. (permissible monomials whose
//! `a`-multiple is not reduced are removed); then every product whose removal keeps `a·B \ B`
//! reduced was removed, and the eliminated columns that are combinations of the others dropped.
//!
//! | template | for | rows | basis (spurious eigenpairs) |
//! |---|---|---|---|
//! | general | a platform that is not planar | 485 | 50 (10) |
//! | planar platform | `bᵢ` coplanar, base not | 477 | 53 (13) |
//! | planar base and platform | both coplanar | 423 | 53 (13) |
//!
//! Coplanar platform points make the general template's elimination singular, and coplanar base
//! points then make the planar-platform one singular; a planar base alone is generic enough for
//! the general template. The rotations of a planar attempt turn the planes onto z = 0; the data
//! are flattened there exactly (a platform counts as planar within [`FLAT`]), and the refinement
//! on the exact equations removes the flattening.
//!
//! ## Certificate
//!
//! Each eigenpair is turned into Study parameters and refined by Newton on the Study system of
//! `study.rs` (the same equations and rounding floor as the endpoints of the homotopy;
//! `homotopy/`). A parameter family has at most as many isolated roots as a
//! generic member (40), so 40 pairwise-distinct nonsingular roots are all of them. Anything
//! else — a singular elimination, fewer than 40 distinct simple roots (a special platform,
//! lengths at a singularity, roots at infinity) — is not certified here and the caller runs the
//! homotopy instead.

use std::sync::OnceLock;

use bezoutian::{BezoutianError, EliminationTemplate, TemplateOptions};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use num_complex::Complex64 as C;

use crate::certify::{End, Found, SIMPLE_GROUP};
use crate::error::{Attempt, AttemptOutcome, EliminationFailure};
use crate::homotopy::{ASSEMBLY_MODES, END_TOLERANCE, RESIDUAL_FLOOR, SINGULAR_PIVOT};
use crate::quat::{self, Quat};
use crate::solve::Route;
use crate::study::{self, Eval, N, Params, is_finite_pose, root_distance};
use crate::templates::Template;

/// The template of `kind`, built once from its data.
pub(crate) fn template(kind: Template) -> Result<&'static EliminationTemplate, BezoutianError> {
    static TEMPLATES: [OnceLock<Result<EliminationTemplate, BezoutianError>>; 3] =
        [const { OnceLock::new() }; 3];
    TEMPLATES[kind.index()]
        .get_or_init(|| {
            let d = kind.data();
            let ex = |m: &[u8; 6]| m.iter().map(|&e| u32::from(e)).collect::<Vec<u32>>();
            let cubic: Vec<Vec<u32>> = d.support_cubic.iter().map(ex).collect();
            let mut supports = vec![d.support_quadric.iter().map(ex).collect::<Vec<_>>()];
            supports.extend(std::iter::repeat_n(cubic, 5));
            let rows = d
                .rows
                .iter()
                .map(|(i, m)| (usize::from(*i), ex(m)))
                .collect();
            let basis = d.basis.iter().map(ex).collect();
            let redundant: Vec<Vec<u32>> = d.redundant.iter().map(ex).collect();
            EliminationTemplate::new(6, supports, rows, basis, d.action)
                .and_then(|t| t.with_redundant(&redundant))
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// Fixed pre-rotations: arbitrary, far from any axis, so that a design's symmetry planes and
/// zero coordinates are lost. `(axis, angle)` pairs.
const ROTATIONS: [([f64; 3], f64); 4] = [
    ([0.37, -0.81, 0.45], 1.13),
    ([-0.62, 0.29, 0.73], 2.07),
    ([0.91, 0.18, -0.37], 2.41),
    ([0.13, -0.55, -0.82], 0.71),
];

fn rotation(k: usize) -> UnitQuaternion<f64> {
    let (v, angle) = ROTATIONS[k % ROTATIONS.len()];
    let axis = nalgebra::Unit::new_normalize(Vector3::new(v[0], v[1], v[2]));
    UnitQuaternion::from_axis_angle(&axis, angle)
}

/// A platform is treated as planar when the smallest singular value of its points (relative to
/// b₁) is below this fraction of the largest: the planar template then solves the flattened
/// platform and Newton on the exact equations removes the flattening (measured: platforms 0.1 mm
/// off-plane, `examples/stress.rs … nearly-planar`).
pub(crate) const FLAT: f64 = 1e-3;

/// The plane (through the origin) nearest to five points: its normal, and how far the points
/// are from it (smallest singular value over the largest).
fn flatness(points: &[[C; 3]; 6]) -> (Vector3<f64>, f64) {
    let m = nalgebra::Matrix3x5::from_fn(|k, i| points[i + 1][k].re);
    let svd = m.svd(true, false);
    let (mut lo, mut hi, mut normal) = (f64::INFINITY, 0.0f64, Vector3::z());
    if let Some(u) = svd.u {
        for k in 0..3 {
            let s = svd.singular_values[k];
            hi = hi.max(s);
            if s < lo {
                lo = s;
                normal = u.column(k).into_owned();
            }
        }
    }
    (normal, if hi > 0.0 { lo / hi } else { 0.0 })
}

/// Below this flatness a plane is planar to rounding: the general template is singular there
/// and is not tried.
const EXACTLY_FLAT: f64 = 1e-12;

/// A rotation taking the plane of normal `n` onto z = 0, then a fixed turn about z.
fn onto_plane(n: &Vector3<f64>, turn: f64) -> UnitQuaternion<f64> {
    let onto = UnitQuaternion::rotation_between(n, &Vector3::z()).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turn) * onto
}

/// The attempts for a platform: (template, base pre-rotation, platform pre-rotation). A planar
/// attempt's rotations first turn the planes onto z = 0.
pub(crate) fn attempts(
    target: &Params,
) -> Vec<(Template, UnitQuaternion<f64>, UnitQuaternion<f64>)> {
    let (na, fa) = flatness(&target.a);
    let (nb, fb) = flatness(&target.b);
    let general = [
        (Template::General, rotation(0), rotation(1)),
        (Template::General, rotation(2), rotation(3)),
    ];
    // two attempts of the template that fits, with other rotations: the second finds roots the
    // first lost to an ill-conditioned eigenvector (the attempts pool their roots). For a
    // platform planar only to within FLAT, the flattened problem's roots are off by about that
    // much and Newton occasionally loses one; the general template (ill-conditioned there, but
    // not singular) follows. For an exactly planar platform it is singular and not tried.
    let mut v = if fb > FLAT {
        return general.to_vec();
    } else if fa <= FLAT {
        vec![
            (
                Template::PlanarBoth,
                onto_plane(&na, 0.37),
                onto_plane(&nb, 0.83),
            ),
            (
                Template::PlanarBoth,
                onto_plane(&na, 1.91),
                onto_plane(&nb, 2.64),
            ),
        ]
    } else {
        vec![
            (Template::PlanarPlatform, rotation(0), onto_plane(&nb, 0.83)),
            (Template::PlanarPlatform, rotation(2), onto_plane(&nb, 2.64)),
        ]
    };
    if fb > EXACTLY_FLAT {
        v.extend(general);
    }
    v
}

/// Index of the q-monomial `a^i b^j c^k` (total degree ≤ 2) in `1, a, b, c, a², ab, ac, b², bc, c²`.
fn qmono(e: [u8; 3]) -> Option<usize> {
    Some(match e {
        [0, 0, 0] => 0,
        [1, 0, 0] => 1,
        [0, 1, 0] => 2,
        [0, 0, 1] => 3,
        [2, 0, 0] => 4,
        [1, 1, 0] => 5,
        [1, 0, 1] => 6,
        [0, 2, 0] => 7,
        [0, 1, 1] => 8,
        [0, 0, 2] => 9,
        _ => return None,
    })
}

/// Dense coefficients of `fᵢ` on (q-monomial, t-monomial): index `4·qmono + t` with
/// `t = 0` (no translation) or `1 + r` (`t_r`).
fn cubic_dense(a: &Vector3<f64>, b: &Vector3<f64>, l1sq: f64, lisq: f64) -> [f64; 40] {
    let mut d = [0.0; 40];
    let sq = |j: usize| 4 + [0, 3, 5][j]; // v_j²
    let pair = |j: usize, r: usize| {
        // v_j v_r
        let (lo, hi) = (j.min(r), j.max(r));
        4 + match (lo, hi) {
            (0, 0) => 0,
            (0, 1) => 1,
            (0, 2) => 2,
            (1, 1) => 3,
            (1, 2) => 4,
            _ => 5,
        }
    };
    let lin = |j: usize| 1 + j; // v_j
    let c0 = b.norm_squared() + a.norm_squared() + l1sq - lisq;
    let cross_ba = b.cross(a);
    for r in 0..3 {
        // 2 t·(b − a)
        d[1 + r] += 2.0 * (b[r] - a[r]);
        for j in 0..3 {
            // 4 (v·b)(v·t)
            d[4 * pair(j, r) + 1 + r] += 4.0 * b[j];
            // −2 |v|² t·(b + a)
            d[4 * sq(j) + 1 + r] -= 2.0 * (b[r] + a[r]);
        }
    }
    // 4 t·(v × b): u (b_v b₃ − c b₂) + v (c b₁ − a b₃) + w (a b₂ − b_v b₁)
    d[4 * lin(1) + 1] += 4.0 * b[2];
    d[4 * lin(2) + 1] -= 4.0 * b[1];
    d[4 * lin(2) + 2] += 4.0 * b[0];
    d[4 * lin(0) + 2] -= 4.0 * b[2];
    d[4 * lin(0) + 3] += 4.0 * b[1];
    d[4 * lin(1) + 3] -= 4.0 * b[0];
    // N c₀ − 2 (1 − |v|²) a·b − 4 (v·b)(v·a) − 4 v·(b × a)
    let ab = a.dot(b);
    d[0] += c0 - 2.0 * ab;
    for j in 0..3 {
        d[4 * sq(j)] += c0 + 2.0 * ab;
        d[4 * lin(j)] -= 4.0 * cross_ba[j];
        for r in 0..3 {
            d[4 * pair(j, r)] -= 4.0 * b[j] * a[r];
        }
    }
    d
}

fn dense_index(m: &[u8; 6]) -> Option<usize> {
    let t = match [m[3], m[4], m[5]] {
        [0, 0, 0] => 0,
        [1, 0, 0] => 1,
        [0, 1, 0] => 2,
        [0, 0, 1] => 3,
        _ => return None,
    };
    Some(4 * qmono([m[0], m[1], m[2]])? + t)
}

/// The coefficients of `f₀..f₅` on the supports of template `kind`, for pre-rotated data.
pub(crate) fn coefficients(
    kind: Template,
    a: &[Vector3<f64>; 6],
    b: &[Vector3<f64>; 6],
    l2: &[f64; 6],
) -> Vec<Vec<f64>> {
    let d = kind.data();
    let mut out = Vec::with_capacity(6);
    out.push(
        d.support_quadric
            .iter()
            .map(|m| if m[3..] == [0, 0, 0] { -l2[0] } else { 1.0 })
            .collect(),
    );
    for i in 1..6 {
        let dense = cubic_dense(&a[i], &b[i], l2[0], l2[i]);
        out.push(
            d.support_cubic
                .iter()
                .map(|m| dense_index(m).map_or(0.0, |k| dense[k]))
                .collect(),
        );
    }
    out
}

/// Candidates (Study parameters of the normalised frames, not yet on the patch) from template
/// `kind` with base and platform pre-rotations `p` and `q`. For the planar template the
/// rotated platform is flattened onto z = 0 (the caller refines on the exact equations).
fn candidates(
    target: &Params,
    kind: Template,
    p: UnitQuaternion<f64>,
    q: UnitQuaternion<f64>,
) -> Result<Vec<[C; N]>, BezoutianError> {
    let t = template(kind)?;
    let (pm, qm): (Matrix3<f64>, Matrix3<f64>) = (
        p.to_rotation_matrix().into_inner(),
        q.to_rotation_matrix().into_inner(),
    );
    let re = |v: &[C; 3]| Vector3::new(v[0].re, v[1].re, v[2].re);
    let a: [Vector3<f64>; 6] = std::array::from_fn(|i| pm * re(&target.a[i]));
    let flat = |v: Vector3<f64>, yes: bool| if yes { Vector3::new(v.x, v.y, 0.0) } else { v };
    let a: [Vector3<f64>; 6] = std::array::from_fn(|i| flat(a[i], kind == Template::PlanarBoth));
    let b: [Vector3<f64>; 6] =
        std::array::from_fn(|i| flat(qm * re(&target.b[i]), kind != Template::General));
    let l2: [f64; 6] = std::array::from_fn(|i| target.l2[i].re);
    let coeffs = coefficients(kind, &a, &b, &l2);
    let refs: Vec<&[f64]> = coeffs.iter().map(Vec::as_slice).collect();
    // the candidates are refined on the Study system by the caller: no polishing here
    let opts = TemplateOptions::default().newton_steps(0).residuals(false);
    let solve = t.solve(&refs, &opts)?;
    // R' = P R Qᵀ in the pre-rotated frames: R = Pᵀ R' Q, position Pᵀ t'
    let cq = |u: &UnitQuaternion<f64>| -> Quat { [u.w, u.i, u.j, u.k].map(|x| C::new(x, 0.0)) };
    let (pq, qq) = (cq(&p), cq(&q));
    let ptm = pm.transpose();
    Ok(solve
        .candidates
        .iter()
        .filter(|c| c.point.iter().all(|x| x.re.is_finite() && x.im.is_finite()))
        .map(|c| {
            let x = &c.point;
            let qr: Quat = [C::new(1.0, 0.0), x[0], x[1], x[2]];
            let rot = quat::mul(&quat::mul(&quat::conj(&pq), &qr), &qq);
            let pos: [C; 3] = std::array::from_fn(|k| {
                ptm[(k, 0)] * x[3] + ptm[(k, 1)] * x[4] + ptm[(k, 2)] * x[5]
            });
            let h = quat::pure_mul(&pos, &rot);
            [rot[0], rot[1], rot[2], rot[3], h[0], h[1], h[2], h[3]]
        })
        .collect())
}

/// Study parameters `w` scaled onto the patch `c·w = 1` (`None` when `c·w` vanishes).
fn on_patch(w: &[C; N], patch: &[C; N]) -> Option<[C; N]> {
    let s: C = w.iter().zip(patch).map(|(x, c)| x * c).sum();
    if s.norm() <= 1e-300 {
        return None;
    }
    Some(w.map(|x| x / s))
}

/// Newton steps from an eigenpair of the template. Most candidates are accurate to ~1e-8 and
/// are at rounding level after two or three steps; a few start far off (a root with large
/// coordinates, read from an ill-conditioned eigenvector) and wander before converging
/// quadratically: with 12 steps, 2 of 150 random platforms kept a root at 1e-12 relative
/// residual instead of 1e-14 (`examples/stress.rs`); with 30, none. Spurious candidates stop
/// early (a singular Jacobian) or end unconverged and are dropped.
const ELIMINATION_NEWTON: usize = 30;

/// Plain Newton on the Study system from a template candidate `w`, whose evaluation `e` the
/// caller has (no contraction test: a candidate that converges to a root found already is a
/// duplicate, removed by the caller, and the count then falls short of 40 — never a false
/// certificate). Accepted when the end point is finite, nonsingular and at the equations'
/// rounding floor.
fn refine(target: &Params, patch: &[C; N], mut w: [C; N], mut e: Eval) -> Option<[C; N]> {
    // the iterate with the smallest residual (and its Jacobian, for the singularity test): at
    // the rounding floor Newton's last steps jitter
    let mut best: Option<(f64, [C; N], [[C; N]; N])> = None;
    let mut converged = false;
    for step in 0..=ELIMINATION_NEWTON {
        if step > 0 {
            e = study::eval(target, patch, &w, None);
        }
        let r = study::norm_inf(&e.f);
        if !r.is_finite() {
            break;
        }
        if best.as_ref().is_none_or(|(b, _, _)| r < *b) {
            best = Some((r, w, e.jac));
        }
        if converged {
            break;
        }
        let dx = study::solve(e.jac, e.f.map(|x| -x))?;
        for (wi, d) in w.iter_mut().zip(&dx) {
            *wi += d;
        }
        let size = study::norm_inf(&dx) / (1.0 + study::norm_inf(&w));
        converged = size <= END_TOLERANCE;
    }
    let (r, w, jac) = best?;
    let floor = RESIDUAL_FLOOR * study::norm_inf(&w).powi(2).max(1.0);
    (is_finite_pose(&w) && r <= floor && study::pivot_ratio(jac) >= SINGULAR_PIVOT).then_some(w)
}

/// The candidates of one attempt on the patch, each with its Study system evaluated there,
/// most promising first: by residual relative to the rounding level `max(1, |w|²)`. Roots read
/// from the eigenvectors are within ~1e-8 of the equations; spurious eigenpairs are far off
/// (order one), so they come last and are usually never refined (see [`solve`]).
fn ranked(target: &Params, patch: &[C; N], candidates: &[[C; N]]) -> Vec<(f64, [C; N], Eval)> {
    let mut v: Vec<(f64, [C; N], Eval)> = candidates
        .iter()
        .filter_map(|w| on_patch(w, patch))
        .map(|w| {
            let e = study::eval(target, patch, &w, None);
            let r = study::norm_inf(&e.f) / study::norm_inf(&w).powi(2).max(1.0);
            (if r.is_nan() { f64::INFINITY } else { r }, w, e)
        })
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// Relative residual ([`ranked`]) above which a candidate is taken for a spurious eigenpair
/// once 40 roots are certified, and not refined.
const SPURIOUS: f64 = 1e-4;

/// Two accepted roots closer than this ([`root_distance`]) are taken for the spread of a
/// multiple root, not for two simple ones: Newton ends within about `floor^(1/m)` of a root of
/// multiplicity `m` (the residual floor 1e-13: 3e-7 for a double root, 5e-5 for a triple one),
/// where the Jacobian's pivots are still above [`SINGULAR_PIVOT`]. Measured on the planar platform
/// lowered into its base plane (a root of multiplicity 8, three double directions): eight
/// "simple" roots within 1e-7..5e-7 of each other, pivot ratios 4e-9..9e-9, completing a false
/// count of 40. Distinct simple roots this close are left to the homotopy, which sees the
/// multiplicity.
const CLUSTER: f64 = 1e-4;

/// The 40 roots by the elimination template, as certified simple endpoints, or why not (then
/// the homotopy runs). Tries the [`attempts`] in turn; every root kept is a certified simple root
/// of the exact equations, whichever attempt found it, so the attempts pool their roots.
///
/// Candidates are refined in the order of [`ranked`]; once 40 distinct simple roots are
/// certified, the candidates whose relative residual is above [`SPURIOUS`] (the spurious
/// eigenpairs, of order one) are not refined, while those below it still are, so that a 41st
/// root-like candidate is caught ([`EliminationFailure::TooMany`]). Measured on Dietmaier's
/// platform: 329 Newton steps per solve for all 50 candidates, of which the 10 spurious ones
/// took half (9–26 steps each, most ending at a root found already). Roots closer than
/// [`CLUSTER`] refuse the certificate ([`EliminationFailure::Clustered`]).
pub(crate) fn solve(target: &Params, patch: &[C; N]) -> Result<Found, EliminationFailure> {
    let mut roots: Vec<[C; N]> = Vec::with_capacity(ASSEMBLY_MODES);
    let mut tried = Vec::new();
    for (kind, p, q) in attempts(target) {
        let candidates = match candidates(target, kind, p, q) {
            Ok(c) => c,
            Err(e) => {
                tried.push(Attempt {
                    template: kind,
                    outcome: AttemptOutcome::Refused(e),
                });
                continue;
            }
        };
        let before = roots.len();
        for (r, w, e) in ranked(target, patch, &candidates) {
            if roots.len() >= ASSEMBLY_MODES && r > SPURIOUS {
                break;
            }
            let Some(w) = refine(target, patch, w, e) else {
                continue;
            };
            let nearest = roots
                .iter()
                .map(|r| root_distance(r, &w))
                .fold(f64::INFINITY, f64::min);
            if nearest < SIMPLE_GROUP {
                continue;
            }
            if nearest < CLUSTER {
                return Err(EliminationFailure::Clustered {
                    distance: nearest,
                    template: kind,
                });
            }
            roots.push(w);
        }
        if roots.len() > ASSEMBLY_MODES {
            return Err(EliminationFailure::TooMany {
                found: roots.len(),
                template: kind,
            });
        }
        if roots.len() == ASSEMBLY_MODES {
            return Ok(Found {
                ends: roots.into_iter().map(End::Simple).collect(),
                route: Route::Elimination,
                paths: 0,
                rounds: 0,
            });
        }
        tried.push(Attempt {
            template: kind,
            outcome: AttemptOutcome::Roots {
                new: roots.len() - before,
                total: roots.len(),
            },
        });
    }
    Err(EliminationFailure::TooFew {
        certified: roots.len(),
        attempts: tried,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Unit;

    fn eval(support: &[[u8; 6]], coeffs: &[f64], x: &[f64; 6]) -> (f64, f64) {
        let mut sum = 0.0;
        let mut size = 0.0;
        for (m, c) in support.iter().zip(coeffs) {
            let t = c * (0..6).map(|k| x[k].powi(i32::from(m[k]))).product::<f64>();
            sum += t;
            size += t.abs();
        }
        (sum, size)
    }

    /// Base and platform points, squared lengths, and the unknowns `(a, b, c, u, v, w)`.
    type Sample = ([Vector3<f64>; 6], [Vector3<f64>; 6], [f64; 6], [f64; 6]);

    fn sample() -> Sample {
        let a: [Vector3<f64>; 6] = std::array::from_fn(|i| {
            let s = i as f64;
            if i == 0 {
                Vector3::zeros()
            } else {
                Vector3::new((1.3 * s).sin(), (2.1 * s).cos(), 0.3 * (0.7 * s).sin())
            }
        });
        let b: [Vector3<f64>; 6] = std::array::from_fn(|i| {
            let s = i as f64;
            if i == 0 {
                Vector3::zeros()
            } else {
                Vector3::new(
                    0.5 * (0.9 * s).cos(),
                    0.5 * (1.7 * s).sin(),
                    0.2 * (1.1 * s).cos(),
                )
            }
        });
        // quaternion (1, a, b, c) and translation t
        with_lengths(a, b, [0.3, -0.7, 0.45, 0.2, -0.1, 0.9])
    }

    const KINDS: [Template; 3] = Template::ALL;

    #[test]
    fn a_planted_pose_satisfies_the_six_equations() {
        for kind in KINDS {
            let (mut a, mut b, _, x) = sample();
            flatten(kind, &mut a, &mut b);
            let (a, b, l2, x) = with_lengths(a, b, x);
            let d = kind.data();
            let c = coefficients(kind, &a, &b, &l2);
            let (f0, s0) = eval(d.support_quadric, &c[0], &x);
            assert!(f0.abs() <= 1e-14 * s0, "f0 = {f0}");
            for (i, ci) in c.iter().enumerate().skip(1) {
                let (f, s) = eval(d.support_cubic, ci, &x);
                assert!(f.abs() <= 1e-14 * s, "{kind:?}: f{i} = {f} of terms {s}");
            }
            // and a pose with other lengths does not
            let mut l2x = l2;
            l2x[3] += 0.1;
            let c = coefficients(kind, &a, &b, &l2x);
            let (f, s) = eval(d.support_cubic, &c[3], &x);
            assert!(f.abs() > 1e-3 * s);
        }
    }

    fn flatten(kind: Template, a: &mut [Vector3<f64>; 6], b: &mut [Vector3<f64>; 6]) {
        for v in b.iter_mut().filter(|_| kind != Template::General) {
            v.z = 0.0;
        }
        for v in a.iter_mut().filter(|_| kind == Template::PlanarBoth) {
            v.z = 0.0;
        }
    }

    fn with_lengths(a: [Vector3<f64>; 6], b: [Vector3<f64>; 6], x: [f64; 6]) -> Sample {
        let q = nalgebra::Quaternion::new(1.0, x[0], x[1], x[2]);
        let r = UnitQuaternion::from_quaternion(q)
            .to_rotation_matrix()
            .into_inner();
        let t = Vector3::new(x[3], x[4], x[5]);
        let l2 = std::array::from_fn(|i| (r * b[i] + t - a[i]).norm_squared());
        (a, b, l2, x)
    }

    #[test]
    fn every_coefficient_lies_on_the_support() {
        for kind in KINDS {
            let (mut a, mut b, l2, _) = sample();
            flatten(kind, &mut a, &mut b);
            let d = kind.data();
            for i in 1..6 {
                let dense = cubic_dense(&a[i], &b[i], l2[0], l2[i]);
                for (k, v) in dense.iter().enumerate() {
                    let on = d.support_cubic.iter().any(|m| dense_index(m) == Some(k));
                    assert!(
                        on || *v == 0.0,
                        "{kind:?}: term {k} = {v} is off the support"
                    );
                }
            }
        }
    }

    #[test]
    fn the_templates_are_square_after_dropping_their_redundant_columns() {
        for kind in KINDS {
            let t = template(kind).unwrap();
            let d = kind.data();
            let (rows, cols) = t.shape();
            assert_eq!(rows, d.rows.len());
            assert_eq!(cols - t.basis_size(), rows);
            assert_eq!(t.basis_size(), d.basis.len());
            assert_eq!(t.action(), d.action);
        }
    }

    #[test]
    fn a_planar_platform_gets_a_planar_template_first() {
        let (a, mut b, l2, _) = sample();
        let c3 = |v: &Vector3<f64>| [v.x, v.y, v.z].map(|x| C::new(x, 0.0));
        let params = |b: &[Vector3<f64>; 6]| Params {
            a: std::array::from_fn(|i| c3(&a[i])),
            b: std::array::from_fn(|i| c3(&b[i])),
            l2: l2.map(|x| C::new(x, 0.0)),
        };
        let general = attempts(&params(&b));
        assert!(general.iter().all(|(k, _, _)| *k == Template::General));
        // tilt the platform's plane: the planar attempt turns it back onto z = 0
        let tilt = rotation(2);
        for v in &mut b {
            v.z = 0.0;
            *v = tilt * *v;
        }
        let planar = attempts(&params(&b));
        assert_eq!(planar[0].0, Template::PlanarPlatform);
        let q = planar[0].2;
        for v in &b {
            assert!((q * v).z.abs() < 1e-12);
        }
        assert!(
            planar
                .iter()
                .all(|(k, _, _)| *k == Template::PlanarPlatform)
        );
        // the pre-rotations of the two general attempts differ
        let (g0, g1) = (&general[0], &general[1]);
        assert!(g0.1.angle_to(&g1.1) > 0.5 && g0.2.angle_to(&g1.2) > 0.5);
        let z = Unit::new_normalize(Vector3::z());
        assert!((g0.1 * z.into_inner()).z.abs() < 0.99);
    }
}
