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
//! ## Template
//!
//! `src/template_data.rs` lists the products `m·fᵢ` of the template, its basis (45 monomials,
//! `1` and the six unknowns among them) and the action variable `u`. It was found once,
//! offline, over the prime field 𝔽₃₀₀₁₁ (`research/template.py`): all products of bidegree
//! ≤ (4, 4) in (rotation, translation) reduce `u·B \ B`; then every product whose removal keeps
//! that property was removed. The 45 eigenpairs of the action matrix contain the 40 roots
//! (see `bezoutian::EliminationTemplate`); the 5 others satisfy no equation.
//!
//! ## Certificate
//!
//! Each eigenpair is turned into Study parameters and refined by Newton on the Study system of
//! `system.rs` (the same equations, the same tolerances and the same classification as the
//! endpoints of the homotopy). A parameter family has at most as many isolated roots as a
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
use crate::template_data as data;

/// The template, built once from `template_data.rs`.
pub(crate) fn template() -> Result<&'static EliminationTemplate, String> {
    static T: OnceLock<Result<EliminationTemplate, String>> = OnceLock::new();
    T.get_or_init(|| {
        let ex = |m: &[u8; 6]| m.iter().map(|&e| u32::from(e)).collect::<Vec<u32>>();
        let cubic: Vec<Vec<u32>> = data::SUPPORT_CUBIC.iter().map(ex).collect();
        let mut supports = vec![data::SUPPORT_QUADRIC.iter().map(ex).collect::<Vec<_>>()];
        supports.extend(std::iter::repeat_n(cubic, 5));
        let rows = data::ROWS
            .iter()
            .map(|(i, m)| (usize::from(*i), ex(m)))
            .collect();
        let basis = data::BASIS.iter().map(ex).collect();
        let redundant: Vec<Vec<u32>> = data::REDUNDANT.iter().map(ex).collect();
        EliminationTemplate::new(6, supports, rows, basis, data::ACTION)
            .and_then(|t| t.with_redundant(&redundant))
            .map_err(|e| e.to_string())
    })
    .as_ref()
    .map_err(Clone::clone)
}

/// The two fixed pre-rotations (base, platform) of one attempt.
fn pre_rotations(attempt: usize) -> (UnitQuaternion<f64>, UnitQuaternion<f64>) {
    // arbitrary, far from any axis: a design's symmetry planes and zero coordinates are lost
    const AXES: [([f64; 3], f64, [f64; 3], f64); 3] = [
        ([0.37, -0.81, 0.45], 1.13, [-0.62, 0.29, 0.73], 2.07),
        ([0.91, 0.18, -0.37], 2.41, [0.13, -0.55, -0.82], 0.71),
        ([-0.24, 0.66, 0.71], 0.53, [0.58, 0.77, -0.27], 1.67),
    ];
    let (a, ta, b, tb) = AXES[attempt % AXES.len()];
    let axis = |v: [f64; 3]| nalgebra::Unit::new_normalize(Vector3::new(v[0], v[1], v[2]));
    (
        UnitQuaternion::from_axis_angle(&axis(a), ta),
        UnitQuaternion::from_axis_angle(&axis(b), tb),
    )
}

/// Number of pre-rotation pairs tried before the caller falls back to the homotopy.
pub(crate) const ATTEMPTS: usize = 2;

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

/// The coefficients of `f₀..f₅` on the template's supports, for pre-rotated data.
pub(crate) fn coefficients(
    a: &[Vector3<f64>; 6],
    b: &[Vector3<f64>; 6],
    l2: &[f64; 6],
) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(6);
    out.push(
        data::SUPPORT_QUADRIC
            .iter()
            .map(|m| if m[3..] == [0, 0, 0] { -l2[0] } else { 1.0 })
            .collect(),
    );
    for i in 1..6 {
        let d = cubic_dense(&a[i], &b[i], l2[0], l2[i]);
        out.push(
            data::SUPPORT_CUBIC
                .iter()
                .map(|m| dense_index(m).map_or(0.0, |k| d[k]))
                .collect(),
        );
    }
    out
}

/// Candidates (Study parameters of the normalised frames of `norm`, not yet on the patch) from
/// the template, for one pre-rotation attempt.
pub(crate) fn candidates(target: &Params, attempt: usize) -> Result<Vec<[C; N]>, String> {
    let t = template()?;
    let (p, q) = pre_rotations(attempt);
    let (pm, qm): (Matrix3<f64>, Matrix3<f64>) = (
        p.to_rotation_matrix().into_inner(),
        q.to_rotation_matrix().into_inner(),
    );
    let re = |v: &[C; 3]| Vector3::new(v[0].re, v[1].re, v[2].re);
    let a: [Vector3<f64>; 6] = std::array::from_fn(|i| pm * re(&target.a[i]));
    let b: [Vector3<f64>; 6] = std::array::from_fn(|i| qm * re(&target.b[i]));
    let l2: [f64; 6] = std::array::from_fn(|i| target.l2[i].re);
    let coeffs = coefficients(&a, &b, &l2);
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
