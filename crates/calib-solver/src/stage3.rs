//! Stage 3: maximum-likelihood refinement over all raw length equations, and the covariance.
//!
//! With independent length errors of standard deviation σ, the maximum-likelihood estimate
//! (Gaussian errors; the least-squares estimate for any errors) minimises `Σ rᵢ²` over the
//! residuals of [`LengthModel`]. At the optimum `Cov ≈ σ² (JᵀJ)⁻¹`; evaluated at the truth it is
//! the Cramér–Rao bound of the experiment.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn, Vector3};
use platform_model::HomeGeometry;

use crate::model::LengthModel;

struct Problem<'a> {
    model: &'a LengthModel,
    x: DVector<f64>,
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
    }
    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.model.residuals(&self.x);
        r.iter().all(|v| v.is_finite()).then_some(r)
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let j = self.model.jacobian(&self.x);
        j.iter().all(|v| v.is_finite()).then_some(j)
    }
}

/// Why the refinement stopped (the `levenberg-marquardt` termination reason, simplified).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// Converged (ftol/xtol/gtol or zero residuals).
    Converged,
    /// Hit the evaluation limit.
    MaxEvaluations,
    /// Progress stalled far from any fit of the data (RMS above the stall threshold and less than
    /// 10 % cost decrease over 6 steps, or still above it after 30 accepted steps): a wrong
    /// branch's basin, kept and ranked as it is.
    Stalled,
    /// Numerical failure (NaN, singular Jacobian at machine precision, …).
    Failed(String),
}

/// The outcome of one refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    /// Parameters at the optimum (see [`LengthModel::pack`]).
    pub params: DVector<f64>,
    /// RMS of the residuals (mm).
    pub rms: f64,
    /// Sum of squared residuals (mm²).
    pub ssr: f64,
    /// Residual evaluations used.
    pub evaluations: usize,
    /// Why it stopped.
    pub termination: Termination,
}

/// Options of stage 3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stage3Options {
    /// Evaluation limit factor for [`refine_dense`] (the crate's `patience`). Default 4.
    pub patience: usize,
    /// Iteration limit of [`refine`]. Default 400 (ill-conditioned valleys at small angles converge slowly).
    pub max_iterations: usize,
    /// [`refine`] stops when a step changes the cost by less than this relative amount or the
    /// parameters by less than `xtol` relative. Default 1e-10: each residual is a difference of
    /// two ~1 m lengths, rounded to ~1e-13 mm, so the cost itself is only known to about 1e-10
    /// relative at the noise level of real data; stopping there moves the estimate by nanometres.
    pub ftol: f64,
    /// Relative step tolerance of [`refine`]. Default 1e-12.
    pub xtol: f64,
    /// [`refine`] gives up on a start whose RMS residual stays above this (mm) while the cost
    /// decreases by less than 10 % over 6 accepted steps, or after 30 accepted steps. Default ∞ (never); the calibration
    /// sets it to its "not a fit" threshold, so that wrong branches cost little.
    pub stall_above_rms: f64,
}

impl Default for Stage3Options {
    fn default() -> Self {
        Stage3Options {
            patience: 4,
            max_iterations: 400,
            ftol: 1e-10,
            xtol: 1e-12,
            stall_above_rms: f64::INFINITY,
        }
    }
}

/// Levenberg–Marquardt from `start`, exploiting the structure of the problem.
///
/// Each pose angle enters only the four residuals of its pose, so `JᵀJ = [[A, B], [Bᵀ, D]]` with
/// D diagonal. Each damped step `(JᵀJ + λ diag(JᵀJ)) δ = −Jᵀr` is solved through the Schur
/// complement `(A_λ − B D_λ⁻¹ Bᵀ) δ_g = −(g_g − B D_λ⁻¹ g_θ)`, a system of the size of the
/// geometry (27), then `δ_θ = −D_λ⁻¹ (g_θ + Bᵀ δ_g)`. Marquardt's diagonal scaling; λ is divided by
/// 3 after an accepted step and multiplied by 4 after a rejected one. The dense reference is
/// [`refine_dense`]; both reach the same optimum (tested).
pub fn refine(model: &LengthModel, start: DVector<f64>, opts: &Stage3Options) -> Refinement {
    let ng = model.n_geometry();
    let n = model.n_params();
    let mut x = start;
    let mut r = model.residuals(&x);
    let mut cost = r.norm_squared();
    let mut evaluations = 1;
    let mut lambda = 1e-3;
    let mut termination = Termination::MaxEvaluations;
    if !cost.is_finite() {
        return Refinement {
            rms: f64::NAN,
            ssr: f64::NAN,
            params: x,
            evaluations,
            termination: Termination::Failed("non-finite start".into()),
        };
    }
    let m = r.len() as f64;
    let mut history: Vec<f64> = vec![cost];
    'outer: for _ in 0..opts.max_iterations {
        let far = (cost / m).sqrt() > opts.stall_above_rms;
        // far from any fit: no progress over 6 steps, or still far after 30
        if far
            && (history.len() > 30
                || (history.len() > 6 && cost > 0.9 * history[history.len() - 7]))
        {
            termination = Termination::Stalled;
            break;
        }
        // normal equations from the sparse rows: A = J_gᵀJ_g, B = J_gᵀJ_θ, D = diag(J_θᵀJ_θ)
        let np = n - ng;
        let mut a = DMatrix::<f64>::zeros(ng, ng);
        let mut gg = DVector::<f64>::zeros(ng);
        let mut bcols = DMatrix::<f64>::zeros(ng, np);
        let mut d = DVector::<f64>::zeros(np);
        let mut gt = DVector::<f64>::zeros(np);
        for (row, jr) in model.jacobian_rows(&x).iter().enumerate() {
            let e = jr.geometry();
            let res = r[row];
            for &(i1, v1) in e {
                gg[i1] += v1 * res;
                for &(i2, v2) in e {
                    a[(i1, i2)] += v1 * v2;
                }
            }
            if let Some((p, v)) = jr.angle {
                d[p] += v * v;
                gt[p] += v * res;
                for &(i1, v1) in e {
                    bcols[(i1, p)] += v1 * v;
                }
            }
        }
        if gg.amax().max(gt.amax()) == 0.0 {
            termination = Termination::Converged;
            break;
        }
        loop {
            let mut s = a.clone();
            for c in 0..ng {
                s[(c, c)] += lambda * a[(c, c)].max(1e-300);
            }
            let dl: DVector<f64> = d.map(|v| v * (1.0 + lambda) + 1e-300);
            let mut rhs = gg.clone();
            for i in 0..np {
                let bi = bcols.column(i);
                let w = 1.0 / dl[i];
                rhs.axpy(-gt[i] * w, &bi, 1.0);
                // S −= b bᵀ / d
                for c2 in 0..ng {
                    let f = bi[c2] * w;
                    if f != 0.0 {
                        for c1 in 0..ng {
                            s[(c1, c2)] -= bi[c1] * f;
                        }
                    }
                }
            }
            let Some(ch) = s.cholesky() else {
                lambda *= 4.0;
                if lambda > 1e16 {
                    termination =
                        Termination::Failed("damped normal equations not positive definite".into());
                    break 'outer;
                }
                continue;
            };
            let dg = -ch.solve(&rhs);
            let mut step = DVector::zeros(n);
            step.rows_mut(0, ng).copy_from(&dg);
            for i in 0..np {
                step[ng + i] = -(gt[i] + bcols.column(i).dot(&dg)) / dl[i];
            }
            let xn = &x + &step;
            let rn = model.residuals(&xn);
            evaluations += 1;
            let cn = rn.norm_squared();
            if cn.is_finite() && cn <= cost {
                let small_f = cost - cn <= opts.ftol * cost;
                let small_x = step.norm() <= opts.xtol * (1.0 + x.norm());
                x = xn;
                r = rn;
                cost = cn;
                history.push(cost);
                lambda = (lambda / 3.0).max(1e-12);
                if small_f || small_x || cost == 0.0 {
                    termination = Termination::Converged;
                    break 'outer;
                }
                break;
            }
            if cn.is_finite() && cn - cost <= opts.ftol * cost {
                // the step changes the cost only by rounding: a minimum at machine precision
                termination = Termination::Converged;
                break 'outer;
            }
            lambda *= 4.0;
            if lambda > 1e16 {
                // no downhill step at machine precision: a minimum
                termination = Termination::Converged;
                break 'outer;
            }
        }
    }
    Refinement {
        rms: (cost / r.len() as f64).sqrt(),
        ssr: cost,
        params: x,
        evaluations,
        termination,
    }
}

/// Levenberg–Marquardt of the `levenberg-marquardt` crate (dense QR of the whole Jacobian) from
/// `start`: the reference implementation that [`refine`] is tested against.
pub fn refine_dense(model: &LengthModel, start: DVector<f64>, opts: &Stage3Options) -> Refinement {
    let lm = LevenbergMarquardt::new().with_patience(opts.patience);
    let (problem, report) = lm.minimize(Problem { model, x: start });
    let r = model.residuals(&problem.x);
    let ssr = r.norm_squared();
    let termination = match report.termination {
        t if t.was_successful() => Termination::Converged,
        TerminationReason::LostPatience => Termination::MaxEvaluations,
        // at machine precision the crate may report that no further improvement is possible:
        // that is convergence when the residuals are tiny
        TerminationReason::NoImprovementPossible(_) => Termination::Converged,
        other => Termination::Failed(format!("{other:?}")),
    };
    Refinement {
        rms: (ssr / r.len() as f64).sqrt(),
        ssr,
        params: problem.x,
        evaluations: report.number_of_evaluations,
        termination,
    }
}

/// Standard deviations of every identified coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct PointStd {
    /// σ of a₁..a₆ per coordinate (None where not identified).
    pub base: [Option<Vector3<f64>>; 6],
    /// σ of b₁..b₆ per coordinate (zero for coordinates fixed by the frame).
    pub platform: [Vector3<f64>; 6],
    /// σ of each pose angle (radians), pair by pair.
    pub angles: Vec<Vec<f64>>,
    /// Numerical rank of the Jacobian and its size (rank < columns: not every parameter is identified).
    pub rank: usize,
    /// Number of parameters.
    pub n_params: usize,
    /// Condition number of J (ratio of extreme singular values).
    pub condition: f64,
}

impl PointStd {
    /// RMS over the identified base points of the 3-D standard deviation `√(σx² + σy² + σz²)`.
    pub fn rms_base(&self) -> f64 {
        let v: Vec<f64> = self
            .base
            .iter()
            .flatten()
            .map(|s| s.norm_squared())
            .collect();
        (v.iter().sum::<f64>() / v.len().max(1) as f64).sqrt()
    }
    /// RMS over b₂..b₆ of the 3-D standard deviation.
    pub fn rms_platform(&self) -> f64 {
        (self.platform[1..]
            .iter()
            .map(|s| s.norm_squared())
            .sum::<f64>()
            / 5.0)
            .sqrt()
    }
}

/// `σ² (JᵀJ)⁻¹` at parameters `x`, as per-coordinate standard deviations.
///
/// The inverse is taken through the SVD of J, so a rank-deficient J (a parameter the data cannot
/// see) gives a reported rank below the parameter count instead of garbage; singular values below
/// `1e-10·σ_max` count as zero (a relative 1e-10 is six orders above rounding in J, whose entries
/// are O(1) for lengths and O(100 mm) for angles).
pub fn covariance_std(model: &LengthModel, x: &DVector<f64>, sigma: f64) -> PointStd {
    let j = model.jacobian(x);
    let svd = j.svd(false, true);
    let smax = svd.singular_values.max();
    let cut = 1e-10 * smax;
    let rank = svd.singular_values.iter().filter(|s| **s > cut).count();
    let smin = svd
        .singular_values
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let vt = svd.v_t.expect("requested");
    let n = model.n_params();
    // diag of V Σ⁻² Vᵀ
    let mut var = vec![0.0; n];
    for (k, s) in svd.singular_values.iter().enumerate() {
        let w = if *s > cut {
            1.0 / (s * s)
        } else {
            f64::INFINITY
        };
        for (i, v) in var.iter_mut().enumerate() {
            let e = vt[(k, i)];
            if e != 0.0 {
                *v += if w.is_finite() {
                    w * e * e
                } else if e.abs() > 1e-8 {
                    f64::INFINITY
                } else {
                    0.0
                };
            }
        }
    }
    let sd = |i: Option<usize>| i.map_or(0.0, |i| sigma * var[i].sqrt());
    let ident = model.identified_legs();
    let base = std::array::from_fn(|p| {
        ident[p].then(|| Vector3::from_fn(|c, _| sd(model.param_index(p, c))))
    });
    let platform =
        std::array::from_fn(|p| Vector3::from_fn(|c, _| sd(model.param_index(6 + p, c))));
    let dummy = HomeGeometry {
        base: [Vector3::zeros(); 6],
        platform: [Vector3::zeros(); 6],
    };
    let angle_sd = DVector::from_iterator(n, (0..n).map(|i| sigma * var[i].sqrt()));
    let (_, angles) = model.unpack(&angle_sd, &dummy);
    PointStd {
        base,
        platform,
        angles,
        rank,
        n_params: n,
        condition: if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        },
    }
}

/// Trace of the geometry block of `(JᵀJ)⁻¹` (mm² per unit σ²), through the Schur complement.
pub(crate) fn geometry_variance(model: &LengthModel, x: &DVector<f64>) -> f64 {
    let j = model.jacobian(x);
    let ng = model.n_geometry();
    let jg = j.columns(0, ng);
    let mut s = jg.transpose() * jg;
    for (i, rows) in model.pose_rows().iter().enumerate() {
        let col = ng + i;
        let mut d = 0.0;
        let mut b = DVector::<f64>::zeros(ng);
        for r in rows.clone() {
            let v = j[(r, col)];
            d += v * v;
            for c in 0..ng {
                b[c] += j[(r, c)] * v;
            }
        }
        if d > 0.0 {
            s -= &b * b.transpose() / d;
        }
    }
    match s.cholesky() {
        Some(ch) => {
            let inv: DMatrix<f64> = ch.inverse();
            inv.trace()
        }
        None => f64::INFINITY,
    }
}
