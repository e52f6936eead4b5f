//! The least-squares fit `D ≈ F(θ) H` of one pair over every pose, and the solution it gives.
//!
//! Residuals `r_i = d_i − (p_i X + q_i Y)` per pose i (p = 1 − cos θ_i, q = sin θ_i, d_i the
//! pose's row of D), unknowns the 8 numbers of H and one angle per pose. Each angle enters only
//! its own pose's four residuals, so `JᵀJ = [[A, B], [Bᵀ, diag(D)]]` with A 8×8: every Gauss–Newton
//! step is solved through the 8×8 Schur complement, in time linear in the number of poses.

use nalgebra::{DMatrix, Matrix2, SMatrix, SVector, Vector4};

use super::{PairData, PairSolution};

/// F(θ): rows `(1 − cos θ, sin θ)`, with `1 − cos θ = 2 sin²(θ/2)` for accuracy at small angles.
pub(super) fn f_matrix(angles: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(angles.len(), 2, |i, c| {
        let t = angles[i];
        if c == 0 {
            let h = (0.5 * t).sin();
            2.0 * h * h
        } else {
            t.sin()
        }
    })
}

/// `(FᵀF)⁻¹` and `F⁺ M` for a matrix M of the pair's rows (F has two columns).
fn pseudo_solve(angles: &[f64], m: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let f = f_matrix(angles);
    let ftf = f.transpose() * &f;
    let ftf = Matrix2::new(ftf[(0, 0)], ftf[(0, 1)], ftf[(1, 0)], ftf[(1, 1)]);
    let inv = ftf.try_inverse()?;
    let ftm = f.transpose() * m;
    Some(DMatrix::from_fn(2, m.ncols(), |r, c| {
        inv[(r, 0)] * ftm[(0, c)] + inv[(r, 1)] * ftm[(1, c)]
    }))
}

/// H = F⁺ D and the RMS of D − F H.
fn fit_h(angles: &[f64], d: &DMatrix<f64>) -> Option<(DMatrix<f64>, f64)> {
    let h = pseudo_solve(angles, d)?;
    let res = d - f_matrix(angles) * &h;
    Some((h, (res.norm_squared() / res.len() as f64).sqrt()))
}

/// `(1 − cos θ, sin θ)` with the first in the form that keeps precision at small angles.
fn pq(t: f64) -> (f64, f64) {
    (2.0 * (0.5 * t).sin().powi(2), t.sin())
}

/// The global unknowns of the fit: `vec(H) = (X₀..X₃, Y₀..Y₃)`, then the offsets ρ₀..ρ₃ (fixed, and
/// their block decoupled, when they are not estimated).
type Global = SVector<f64, 12>;

/// The Gauss–Newton system of one step: the global block `a` and its gradient, and per pose its
/// coupling column `b_i`, diagonal `d_i` and angle gradient.
struct Normal {
    a: SMatrix<f64, 12, 12>,
    g: Global,
    b: Vec<Global>,
    d: Vec<f64>,
    gt: Vec<f64>,
}

/// The fit of one pair: the data rows at the current offsets (or the fixed D), and whether the
/// offsets are unknowns.
struct PairFit<'a> {
    data: &'a PairData,
    d: &'a DMatrix<f64>,
    free_rho: bool,
}

impl PairFit<'_> {
    /// The data row of pose i at offsets `rho`: `d⁰ + ρ∘Δq`, or the fixed D.
    fn row(&self, i: usize, rho: &[f64; 4]) -> Vector4<f64> {
        if self.free_rho {
            Vector4::from_fn(|k, _| self.data.d0[(i, k)] + rho[k] * self.data.dq[(i, k)])
        } else {
            Vector4::from_fn(|k, _| self.d[(i, k)])
        }
    }

    fn cost(&self, angles: &[f64], x: &Global) -> f64 {
        let (hx, hy, rho) = split(x);
        angles
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let (p, q) = pq(t);
                (self.row(i, &rho) - hx * p - hy * q).norm_squared()
            })
            .sum()
    }

    /// `JᵀJ` and `Jᵀr` in block form. Residual `r = row − p X − q Y`: `∂r/∂X = −p`,
    /// `∂r/∂Y = −q`, `∂r/∂ρ_k = Δq_k`, `∂r/∂θ = −(X sin θ + Y cos θ)`.
    fn normal_equations(&self, angles: &[f64], x: &Global) -> Normal {
        let n = angles.len();
        let (hx, hy, rho) = split(x);
        let mut out = Normal {
            a: SMatrix::zeros(),
            g: Global::zeros(),
            b: Vec::with_capacity(n),
            d: Vec::with_capacity(n),
            gt: Vec::with_capacity(n),
        };
        for (i, &t) in angles.iter().enumerate() {
            let (s, c) = t.sin_cos();
            let (p, q) = pq(t);
            let r = self.row(i, &rho) - hx * p - hy * q;
            let g = hx * s + hy * c;
            let mut bi = Global::zeros();
            for k in 0..4 {
                let e = if self.free_rho {
                    self.data.dq[(i, k)]
                } else {
                    0.0
                };
                let jk = [(k, -p), (4 + k, -q), (8 + k, e)];
                for &(u, vu) in &jk {
                    out.g[u] += vu * r[k];
                    for &(w, vw) in &jk {
                        out.a[(u, w)] += vu * vw;
                    }
                }
                bi[k] = p * g[k];
                bi[4 + k] = q * g[k];
                bi[8 + k] = -e * g[k];
            }
            out.b.push(bi);
            out.d.push(g.norm_squared());
            out.gt.push(-g.dot(&r));
        }
        if !self.free_rho {
            for k in 8..12 {
                out.a[(k, k)] = 1.0;
            }
        }
        out
    }
}

/// The columns of H and the offsets from the global unknowns.
fn split(x: &Global) -> (Vector4<f64>, Vector4<f64>, [f64; 4]) {
    (
        x.fixed_rows::<4>(0).into_owned(),
        x.fixed_rows::<4>(4).into_owned(),
        std::array::from_fn(|k| x[8 + k]),
    )
}

/// The Gauss–Newton step through the Schur complement of the diagonal angle block:
/// `(A − Σ bᵢbᵢᵀ/dᵢ) δ_g = −(g − Σ bᵢ gtᵢ/dᵢ)`, then `δθᵢ = −(gtᵢ + bᵢ·δ_g)/dᵢ`.
fn schur_step(ne: &Normal) -> Option<(Global, Vec<f64>)> {
    let mut sm = ne.a;
    let mut rhs = ne.g;
    for ((bi, &di), &gi) in ne.b.iter().zip(&ne.d).zip(&ne.gt) {
        if di > 0.0 {
            // in place: no 12 × 12 temporary per pose
            sm.ger(-1.0 / di, bi, bi, 1.0);
            rhs.axpy(-gi / di, bi, 1.0);
        }
    }
    let step_g = -sm.cholesky()?.solve(&rhs);
    let step_t =
        ne.b.iter()
            .zip(&ne.d)
            .zip(&ne.gt)
            .map(|((bi, &di), &gi)| {
                if di > 0.0 {
                    -(gi + bi.dot(&step_g)) / di
                } else {
                    0.0
                }
            })
            .collect();
    Some((step_g, step_t))
}

/// Step halvings tried before a Gauss–Newton step is given up: a step that lowers the cost at
/// none of 1, 1/2, 1/4, 1/8 of its length is at the minimum within rounding (with noise), and each
/// try is a pass over every pose.
const HALVINGS: usize = 4;

/// The step, halved until it lowers the cost (at most [`HALVINGS`] times): the new angles,
/// unknowns and cost, or `None` if no fraction of it lowers the cost.
fn line_search(
    fit: &PairFit,
    angles: &[f64],
    x: &Global,
    current: f64,
    (step_g, step_t): &(Global, Vec<f64>),
) -> Option<(Vec<f64>, Global, f64)> {
    let mut scale = 1.0;
    for _ in 0..HALVINGS {
        let trial: Vec<f64> = angles
            .iter()
            .zip(step_t)
            .map(|(a, s)| a + scale * s)
            .collect();
        let tx = x + step_g * scale;
        let tc = fit.cost(&trial, &tx);
        if tc.is_finite() && tc <= current {
            return Some((trial, tx, tc));
        }
        scale *= 0.5;
    }
    None
}

/// Gauss–Newton on `min ‖D⁰ + ΔQ diag(ρ) − F(θ) H‖²` over θ and H, and over the offsets ρ of the
/// free legs when `rho` is given (readings; otherwise D = `d` is fixed), `steps` steps (each
/// accepted only if it lowers the cost; otherwise halved, up to [`HALVINGS`] times). The global block (H,
/// and ρ) is 8 or 12 numbers; the angle block is diagonal.
fn refine_angles(
    angles: &mut [f64],
    data: &PairData,
    d: &DMatrix<f64>,
    rho: Option<&mut [f64; 4]>,
    steps: usize,
) {
    let Some((h0, _)) = fit_h(angles, d) else {
        return;
    };
    let r0: [f64; 4] = rho.as_deref().copied().unwrap_or([0.0; 4]);
    let mut x = Global::from_fn(|i, _| match i {
        0..=3 => h0[(0, i)],
        4..=7 => h0[(1, i - 4)],
        _ => r0[i - 8],
    });
    let fit = PairFit {
        data,
        d,
        free_rho: rho.is_some(),
    };
    let mut current = fit.cost(angles, &x);
    for _ in 0..steps {
        let Some(step) = schur_step(&fit.normal_equations(angles, &x)) else {
            break;
        };
        let Some((trial, tx, tc)) = line_search(&fit, angles, &x, current, &step) else {
            break;
        };
        angles.copy_from_slice(&trial);
        x = tx;
        let done = current - tc <= 1e-15 * current;
        current = tc;
        if done {
            break;
        }
    }
    if let Some(rho) = rho {
        *rho = split(&x).2;
    }
}

/// The pair's solution at these angles: refined over every pose (`refine` steps) on the rank-2
/// matrix `d` (D, or for readings D(ρ) with the offsets `rho` refined jointly), then the
/// invariants at zero offsets `F⁺D⁰` and their offset slopes `F⁺ΔQ`.
pub(super) fn solution_from_angles(
    mut angles: Vec<f64>,
    data: &PairData,
    d: &DMatrix<f64>,
    rho: Option<[f64; 4]>,
    refine: usize,
) -> Option<PairSolution> {
    let mut rho = rho;
    if refine > 0 {
        refine_angles(&mut angles, data, d, rho.as_mut(), refine);
    }
    let d = match &rho {
        Some(r) => data.d_at(r),
        None => d.clone(),
    };
    let (_, rms) = fit_h(&angles, &d)?;
    let h0 = pseudo_solve(&angles, &data.d0)?;
    let dh = pseudo_solve(&angles, &data.dq)?;
    if !rms.is_finite() || angles.iter().any(|a| !a.is_finite()) {
        return None;
    }
    Some(PairSolution {
        angles: angles.iter().map(|a| platform_model::wrap(*a)).collect(),
        x: std::array::from_fn(|c| h0[(0, c)]),
        y: std::array::from_fn(|c| h0[(1, c)]),
        dx: std::array::from_fn(|c| dh[(0, c)]),
        dy: std::array::from_fn(|c| dh[(1, c)]),
        residual: rms,
        offsets: rho,
    })
}

/// A solution found on a subset of a pair's poses extended to every pose: each pose's
/// `(1 − cos θ, sin θ)` by least squares from its row and the subset's X, Y (`d_i ≈ p X + q Y`,
/// four equations, two unknowns), its angle `atan2(q, 1 − p)`, then the fit over every pose
/// ([`solution_from_angles`], with the offsets for readings).
pub(super) fn extend_to_all_poses(
    sub: &PairSolution,
    data: &PairData,
    refine: usize,
) -> Option<PairSolution> {
    let rho = sub.offsets;
    let (x, y) = sub.invariants_at(&rho.unwrap_or([0.0; 4]));
    let (hx, hy) = (Vector4::from(x), Vector4::from(y));
    let m = Matrix2::new(hx.dot(&hx), hx.dot(&hy), hy.dot(&hx), hy.dot(&hy)).try_inverse()?;
    let d = data.d_at(&rho.unwrap_or([0.0; 4]));
    let angles: Vec<f64> = (0..d.nrows())
        .map(|i| {
            let r = Vector4::from_fn(|k, _| d[(i, k)]);
            let pq = m * nalgebra::Vector2::new(hx.dot(&r), hy.dot(&r));
            pq.y.atan2(1.0 - pq.x)
        })
        .collect();
    solution_from_angles(angles, data, &d, rho, refine)
}
