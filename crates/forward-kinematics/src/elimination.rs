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
//! basis over 𝔽₃₀₀₁₁ of a random instance: `vdim` 40, Singular; `research/template.py`).
//!
//! ## Templates
//!
//! `src/template*_data.rs` list the products `m·fᵢ` of each template, its basis (`1` and the six
//! unknowns among them) and the action variable `a`. They were found once, over the prime field
//! 𝔽₃₀₀₁₁, by `research/template.py`: all products of bidegree ≤ (4, 3) in (rotation,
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
//! `system.rs` (the same equations and rounding floor as the endpoints of the homotopy;
//! `solve.rs`). A parameter family has at most as many isolated roots as a
//! generic member (40), so 40 pairwise-distinct nonsingular roots are all of them. Anything
//! else — a singular elimination, fewer than 40 distinct simple roots (a special platform,
//! lengths at a singularity, roots at infinity) — is not certified here and the caller runs the
//! homotopy instead.

use std::sync::OnceLock;

use bezoutian::{EliminationTemplate, TemplateOptions};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use num_complex::Complex64 as C;

use crate::quat::{self, Quat};
use crate::system::{N, Params};
use crate::template_data as general;
use crate::template_planar_both_data as both;
use crate::template_planar_data as planar;

/// Which template: the general one; the one for a planar platform (`bᵢ = (x, y, 0)` in the
/// pre-rotated frames), for which the general template's elimination is singular; the one for
/// planar base and platform (`aᵢ = (x, y, 0)` too), the most common design, for which the
/// planar-platform template is singular in turn. (A planar base alone is generic enough for the
/// general template: `examples/stress.rs … planar-base`.)
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    General,
    PlanarPlatform,
    PlanarBoth,
}

/// A template's data as `research/template.py` writes it.
struct Data {
    support_quadric: &'static [[u8; 6]],
    support_cubic: &'static [[u8; 6]],
    rows: &'static [(u8, [u8; 6])],
    basis: &'static [[u8; 6]],
    redundant: &'static [[u8; 6]],
    action: usize,
}

/// The data of one of the generated modules.
macro_rules! data_of {
    ($m:ident) => {
        Data {
            support_quadric: &$m::SUPPORT_QUADRIC,
            support_cubic: &$m::SUPPORT_CUBIC,
            rows: &$m::ROWS,
            basis: &$m::BASIS,
            redundant: &$m::REDUNDANT,
            action: $m::ACTION,
        }
    };
}

fn data(kind: Kind) -> Data {
    match kind {
        Kind::General => data_of!(general),
        Kind::PlanarPlatform => data_of!(planar),
        Kind::PlanarBoth => data_of!(both),
    }
}

/// The template of `kind`, built once from its data.
pub(crate) fn template(kind: Kind) -> Result<&'static EliminationTemplate, String> {
    static TEMPLATES: [OnceLock<Result<EliminationTemplate, String>>; 3] =
        [const { OnceLock::new() }; 3];
    TEMPLATES[kind as usize]
        .get_or_init(|| {
            let d = data(kind);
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
                .map_err(|e| e.to_string())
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
pub(crate) fn attempts(target: &Params) -> Vec<(Kind, UnitQuaternion<f64>, UnitQuaternion<f64>)> {
    let (na, fa) = flatness(&target.a);
    let (nb, fb) = flatness(&target.b);
    let general = [
        (Kind::General, rotation(0), rotation(1)),
        (Kind::General, rotation(2), rotation(3)),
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
                Kind::PlanarBoth,
                onto_plane(&na, 0.37),
                onto_plane(&nb, 0.83),
            ),
            (
                Kind::PlanarBoth,
                onto_plane(&na, 1.91),
                onto_plane(&nb, 2.64),
            ),
        ]
    } else {
        vec![
            (Kind::PlanarPlatform, rotation(0), onto_plane(&nb, 0.83)),
            (Kind::PlanarPlatform, rotation(2), onto_plane(&nb, 2.64)),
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
    kind: Kind,
    a: &[Vector3<f64>; 6],
    b: &[Vector3<f64>; 6],
    l2: &[f64; 6],
) -> Vec<Vec<f64>> {
    let d = data(kind);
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
pub(crate) fn candidates(
    target: &Params,
    kind: Kind,
    p: UnitQuaternion<f64>,
    q: UnitQuaternion<f64>,
) -> Result<Vec<[C; N]>, String> {
    let t = template(kind)?;
    let (pm, qm): (Matrix3<f64>, Matrix3<f64>) = (
        p.to_rotation_matrix().into_inner(),
        q.to_rotation_matrix().into_inner(),
    );
    let re = |v: &[C; 3]| Vector3::new(v[0].re, v[1].re, v[2].re);
    let a: [Vector3<f64>; 6] = std::array::from_fn(|i| pm * re(&target.a[i]));
    let flat = |v: Vector3<f64>, yes: bool| if yes { Vector3::new(v.x, v.y, 0.0) } else { v };
    let a: [Vector3<f64>; 6] = std::array::from_fn(|i| flat(a[i], kind == Kind::PlanarBoth));
    let b: [Vector3<f64>; 6] =
        std::array::from_fn(|i| flat(qm * re(&target.b[i]), kind != Kind::General));
    let l2: [f64; 6] = std::array::from_fn(|i| target.l2[i].re);
    let coeffs = coefficients(kind, &a, &b, &l2);
    let refs: Vec<&[f64]> = coeffs.iter().map(Vec::as_slice).collect();
    let solve = t
        .solve(&refs, &TemplateOptions::default())
        .map_err(|e| e.to_string())?;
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
pub(crate) fn on_patch(w: &[C; N], patch: &[C; N]) -> Option<[C; N]> {
    let s: C = w.iter().zip(patch).map(|(x, c)| x * c).sum();
    if s.norm() <= 1e-300 {
        return None;
    }
    Some(w.map(|x| x / s))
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
        let x = [0.3, -0.7, 0.45, 0.2, -0.1, 0.9];
        let q = nalgebra::Quaternion::new(1.0, x[0], x[1], x[2]);
        let r = UnitQuaternion::from_quaternion(q)
            .to_rotation_matrix()
            .into_inner();
        let t = Vector3::new(x[3], x[4], x[5]);
        let l2 = std::array::from_fn(|i| (r * b[i] + t - a[i]).norm_squared());
        (a, b, l2, x)
    }

    const KINDS: [Kind; 3] = [Kind::General, Kind::PlanarPlatform, Kind::PlanarBoth];

    #[test]
    fn a_planted_pose_satisfies_the_six_equations() {
        for kind in KINDS {
            let (mut a, mut b, _, x) = sample();
            flatten(kind, &mut a, &mut b);
            let (a, b, l2, x) = with_lengths(a, b, x);
            let d = data(kind);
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

    fn flatten(kind: Kind, a: &mut [Vector3<f64>; 6], b: &mut [Vector3<f64>; 6]) {
        for v in b.iter_mut().filter(|_| kind != Kind::General) {
            v.z = 0.0;
        }
        for v in a.iter_mut().filter(|_| kind == Kind::PlanarBoth) {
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
            let d = data(kind);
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
            let d = data(kind);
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
        assert!(general.iter().all(|(k, _, _)| *k == Kind::General));
        // tilt the platform's plane: the planar attempt turns it back onto z = 0
        let tilt = rotation(2);
        for v in &mut b {
            v.z = 0.0;
            *v = tilt * *v;
        }
        let planar = attempts(&params(&b));
        assert_eq!(planar[0].0, Kind::PlanarPlatform);
        let q = planar[0].2;
        for v in &b {
            assert!((q * v).z.abs() < 1e-12);
        }
        assert!(planar.iter().all(|(k, _, _)| *k == Kind::PlanarPlatform));
        // the pre-rotations of the two general attempts differ
        let (g0, g1) = (&general[0], &general[1]);
        assert!(g0.1.angle_to(&g1.1) > 0.5 && g0.2.angle_to(&g1.2) > 0.5);
        let z = Unit::new_normalize(Vector3::z());
        assert!((g0.1 * z.into_inner()).z.abs() < 0.99);
    }
}
