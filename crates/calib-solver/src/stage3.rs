//! Stage 3: maximum-likelihood refinement over all raw equations, and the covariance.
//!
//! With independent errors of standard deviation σ, the maximum-likelihood estimate (Gaussian
//! errors; the least-squares estimate for any errors) minimises `Σ rᵢ²` over the residuals of
//! [`LengthModel`]. At the optimum `Cov ≈ σ² (JᵀJ)⁻¹`; evaluated at the truth it is the Cramér–Rao
//! bound of the experiment.
//!
//! **Structure.** Each pose angle enters only the four residuals of its pose, so
//! `JᵀJ = [[A, B], [Bᵀ, D]]` with `A` the global block (coordinates and offsets, 27–36 square), `B`
//! one column per pose and `D` diagonal ([`NormalEquations`]). Every solve and every covariance goes
//! through the Schur complement `S = A − B D⁻¹ Bᵀ`, so time and memory are linear in the number of
//! poses:
//!
//! ```text
//! (JᵀJ)⁻¹ = [[S⁻¹, −S⁻¹ B D⁻¹], [−D⁻¹ Bᵀ S⁻¹, D⁻¹ + D⁻¹ Bᵀ S⁻¹ B D⁻¹]].
//! ```

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn, Vector3};
use platform_model::Leg;
use serde::Serialize;

use crate::model::{LengthModel, SparseRow};

/// The normal equations `JᵀJ`, `Jᵀr` of the model at some parameters, kept in their block form.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalEquations {
    /// `A = J_gᵀ J_g` (global × global).
    pub a: DMatrix<f64>,
    /// `B = J_gᵀ J_θ`, one column per pose.
    pub b: DMatrix<f64>,
    /// The diagonal of `D = J_θᵀ J_θ`.
    pub d: DVector<f64>,
    /// `J_gᵀ r` (zero when assembled without residuals).
    pub g_global: DVector<f64>,
    /// `J_θᵀ r`.
    pub g_angles: DVector<f64>,
}

impl NormalEquations {
    /// Assembles the blocks from the sparse Jacobian rows and (optionally) the residuals.
    pub fn assemble(model: &LengthModel, rows: &[SparseRow], r: Option<&DVector<f64>>) -> Self {
        let ng = model.n_global();
        let np = model.n_poses();
        let mut out = NormalEquations {
            a: DMatrix::zeros(ng, ng),
            b: DMatrix::zeros(ng, np),
            d: DVector::zeros(np),
            g_global: DVector::zeros(ng),
            g_angles: DVector::zeros(np),
        };
        for (row, jr) in rows.iter().enumerate() {
            let e = jr.global();
            let res = r.map_or(0.0, |r| r[row]);
            for &(i1, v1) in e {
                out.g_global[i1] += v1 * res;
                for &(i2, v2) in e {
                    out.a[(i1, i2)] += v1 * v2;
                }
            }
            if let Some((p, v)) = jr.angle {
                out.d[p] += v * v;
                out.g_angles[p] += v * res;
                for &(i1, v1) in e {
                    out.b[(i1, p)] += v1 * v;
                }
            }
        }
        out
    }

    /// The Schur complement `A_λ − B D_λ⁻¹ Bᵀ` of the damped system (`A_λ = A + λ diag A`,
    /// `D_λ = (1 + λ) D`), and `D_λ`. λ = 0 gives the undamped complement.
    pub fn schur(&self, lambda: f64) -> (DMatrix<f64>, DVector<f64>) {
        let ng = self.a.nrows();
        let mut s = self.a.clone();
        for c in 0..ng {
            s[(c, c)] += lambda * self.a[(c, c)].max(1e-300);
        }
        let dl: DVector<f64> = self.d.map(|v| v * (1.0 + lambda) + 1e-300);
        for i in 0..self.d.len() {
            let bi = self.b.column(i);
            let w = 1.0 / dl[i];
            for c2 in 0..ng {
                let f = bi[c2] * w;
                if f != 0.0 {
                    for c1 in 0..ng {
                        s[(c1, c2)] -= bi[c1] * f;
                    }
                }
            }
        }
        (s, dl)
    }
}

/// Why the refinement stopped.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// Converged (ftol/xtol/gtol or zero residuals).
    Converged,
    /// Hit the evaluation or iteration limit.
    MaxEvaluations,
    /// Progress stalled far from any fit of the data (RMS above the stall threshold and less than
    /// 10 % cost decrease over 6 steps, or still above it after 30 accepted steps): a wrong
    /// branch's basin, kept and ranked as it is.
    Stalled,
    /// Numerical failure (non-finite start, damped system never positive definite, …).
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
    /// Iteration limit of [`refine`]. Default 5000: ill-conditioned valleys (small angles, nearly
    /// symmetric robots) converge slowly — a symmetric, coplanar-base robot at ±40° needs about 2000
    /// steps from a nominal 3 mm off — and a start stopped early leaves a fit that looks like noise.
    /// Starts far from any fit are cut much earlier by the stall rule.
    pub max_iterations: usize,
    /// [`refine`] stops when a step changes the cost by less than this relative amount or the
    /// parameters by less than `xtol` relative. Default 1e-10: each residual is a difference of
    /// two ~1 m lengths, rounded to ~1e-13 mm, so the cost itself is only known to about 1e-10
    /// relative at the noise level of real data; stopping there moves the estimate by nanometres.
    pub ftol: f64,
    /// Relative step tolerance of [`refine`]. Default 1e-12.
    pub xtol: f64,
    /// [`refine`] gives up on a start whose RMS residual stays above this (mm) while the cost
    /// decreases by less than 10 % over 6 accepted steps, or after `stall_after_steps` accepted
    /// steps. Default ∞ (never); the calibration sets it to its "not a fit" threshold, so that
    /// wrong branches cost little.
    pub stall_above_rms: f64,
    /// Accepted steps after which a start still above `stall_above_rms` is given up. Default 30:
    /// on the rough-nominal corpus (`examples/rough_corpus.rs`, 40 random robots, nominals 20 and
    /// 50 mm off, lengths and readings, noise-free and 1 µm) 20 loses no session and 12 loses 6 of
    /// 320 (starts from a spurious minimum of stage 2 that crawl to the truth).
    pub stall_after_steps: usize,
}

impl Default for Stage3Options {
    fn default() -> Self {
        Stage3Options {
            patience: 4,
            max_iterations: 5000,
            ftol: 1e-10,
            xtol: 1e-12,
            stall_above_rms: f64::INFINITY,
            stall_after_steps: STALL_AFTER_STEPS,
        }
    }
}

/// Stall rule of [`refine`]: accepted steps looked back over, the cost decrease expected over them,
/// and the accepted steps after which a start still far from any fit is given up.
const STALL_WINDOW: usize = 6;
const STALL_DECREASE: f64 = 0.9;
const STALL_AFTER_STEPS: usize = 30;
/// Levenberg–Marquardt damping: start, division after an accepted step, multiplication after a
/// rejected one, and the bounds (beyond 1e16 the step is below rounding: a minimum at machine
/// precision).
const LAMBDA_START: f64 = 1e-3;
const LAMBDA_DOWN: f64 = 3.0;
const LAMBDA_UP: f64 = 4.0;
const LAMBDA_MIN: f64 = 1e-12;
const LAMBDA_MAX: f64 = 1e16;

/// Levenberg–Marquardt from `start`, exploiting the structure of the problem.
///
/// Each damped step `(JᵀJ + λ diag(JᵀJ)) δ = −Jᵀr` is solved through the Schur complement
/// `(A_λ − B D_λ⁻¹ Bᵀ) δ_g = −(g_g − B D_λ⁻¹ g_θ)`, a system of the size of the global block, then
/// `δ_θ = −D_λ⁻¹ (g_θ + Bᵀ δ_g)`: linear in the number of poses. Marquardt's diagonal scaling; λ
/// is divided by 3 after an accepted step and multiplied by 4 after a rejected one. The dense
/// reference is [`refine_dense`]; both reach the same optimum (tested).
pub fn refine(model: &LengthModel, start: DVector<f64>, opts: &Stage3Options) -> Refinement {
    let ng = model.n_global();
    let n = model.n_params();
    let np = n - ng;
    let mut x = start;
    let mut r = model.residuals(&x);
    let mut cost = r.norm_squared();
    let mut evaluations = 1;
    let mut lambda = LAMBDA_START;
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
    let m = model.n_used().max(1) as f64;
    let mut history: Vec<f64> = vec![cost];
    'outer: for _ in 0..opts.max_iterations {
        let far = (cost / m).sqrt() > opts.stall_above_rms;
        if far
            && (history.len() > opts.stall_after_steps
                || (history.len() > STALL_WINDOW
                    && cost > STALL_DECREASE * history[history.len() - 1 - STALL_WINDOW]))
        {
            termination = Termination::Stalled;
            break;
        }
        let ne = NormalEquations::assemble(model, &model.jacobian_rows(&x), Some(&r));
        if ne.g_global.amax().max(ne.g_angles.amax()) == 0.0 {
            termination = Termination::Converged;
            break;
        }
        loop {
            let (s, dl) = ne.schur(lambda);
            let mut rhs = ne.g_global.clone();
            for i in 0..np {
                rhs.axpy(-ne.g_angles[i] / dl[i], &ne.b.column(i), 1.0);
            }
            let Some(ch) = s.cholesky() else {
                lambda *= LAMBDA_UP;
                if lambda > LAMBDA_MAX {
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
                step[ng + i] = -(ne.g_angles[i] + ne.b.column(i).dot(&dg)) / dl[i];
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
                lambda = (lambda / LAMBDA_DOWN).max(LAMBDA_MIN);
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
            lambda *= LAMBDA_UP;
            if lambda > LAMBDA_MAX {
                // no downhill step at machine precision: a minimum
                termination = Termination::Converged;
                break 'outer;
            }
        }
    }
    if termination == Termination::Converged {
        (x, _, cost) = polish(model, x, r, cost);
    }
    Refinement {
        rms: (cost / model.n_used().max(1) as f64).sqrt(),
        ssr: cost,
        params: x,
        evaluations,
        termination,
    }
}

/// Undamped Gauss–Newton steps after Levenberg–Marquardt has converged, while they lower the cost
/// by more than [`POLISH_DECREASE`] relative (at most [`POLISH_STEPS`]). Near a zero-residual
/// optimum Gauss–Newton converges quadratically however ill-conditioned the valley, where damped
/// steps crawl and the relative stopping rules fire early: a noise-free session of a nearly
/// degenerate robot can stop at residuals of 1e-8 mm with parameters 1e-2 mm off, and one or two
/// undamped steps take it to rounding. With noise they change nothing (the cost is at its
/// minimum).
fn polish(
    model: &LengthModel,
    mut x: DVector<f64>,
    mut r: DVector<f64>,
    mut cost: f64,
) -> (DVector<f64>, DVector<f64>, f64) {
    let ng = model.n_global();
    let np = model.n_params() - ng;
    for _ in 0..POLISH_STEPS {
        let ne = NormalEquations::assemble(model, &model.jacobian_rows(&x), Some(&r));
        let (s, dl) = ne.schur(0.0);
        let mut rhs = ne.g_global.clone();
        for i in 0..np {
            rhs.axpy(-ne.g_angles[i] / dl[i], &ne.b.column(i), 1.0);
        }
        let Some(ch) = s.cholesky() else {
            break;
        };
        let dg = -ch.solve(&rhs);
        let mut xn = x.clone();
        for c in 0..ng {
            xn[c] += dg[c];
        }
        for i in 0..np {
            xn[ng + i] -= (ne.g_angles[i] + ne.b.column(i).dot(&dg)) / dl[i];
        }
        let rn = model.residuals(&xn);
        let cn = rn.norm_squared();
        if !(cn.is_finite() && cn < cost) {
            break;
        }
        let decrease = (cost - cn) / cost;
        (x, r, cost) = (xn, rn, cn);
        if decrease < POLISH_DECREASE {
            break;
        }
    }
    (x, r, cost)
}

/// At most this many polishing steps ([`polish`]).
const POLISH_STEPS: usize = 6;
/// A polishing step that lowers the cost by less than this (relative) is the last.
const POLISH_DECREASE: f64 = 1e-3;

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
        rms: model.rms(&r),
        ssr,
        params: problem.x,
        evaluations: report.number_of_evaluations,
        termination,
    }
}

/// Eigenvalues of the Schur complement below this fraction of the largest diagonal entry of JᵀJ
/// count as zero: the parameter combination is not identified. The Jacobian's entries are O(1)
/// for coordinates and offsets and O(100 mm) for angles, rounded at 1e-16 relative; 1e-20 in JᵀJ
/// is a singular value of J at 1e-10 relative, six orders above rounding.
const RANK_CUT: f64 = 1e-20;

/// The covariance `(JᵀJ)⁻¹` per unit σ² at some parameters, through the Schur complement: the
/// full global block and the variance of every angle. Parameters the data cannot see have infinite
/// variance, never garbage.
#[derive(Debug, Clone)]
pub struct Covariance {
    /// `S⁻¹`, the covariance of the global parameters per unit σ² (mm², mm·mm, …); rows and columns
    /// of unidentified directions are infinite.
    pub global: DMatrix<f64>,
    /// Variance of each pose angle per unit σ² (rad²/mm²).
    pub angles: DVector<f64>,
    /// Numerical rank of `JᵀJ`.
    pub rank: usize,
    /// Number of parameters.
    pub n_params: usize,
    /// Condition number of the Schur complement (`λ_max/λ_min` of S): how well the global
    /// parameters are determined once the angles are eliminated.
    pub condition: f64,
    /// Eigenvalues (and their vectors, as columns) of the Schur complement.
    eigenvalues: DVector<f64>,
    eigenvectors: DMatrix<f64>,
    cut: f64,
    ne: NormalEquations,
}

impl Covariance {
    /// The covariance of the model at `x`.
    pub fn at(model: &LengthModel, x: &DVector<f64>) -> Covariance {
        let ne = NormalEquations::assemble(model, &model.jacobian_rows(x), None);
        Covariance::from_normal(ne)
    }

    /// The covariance of assembled normal equations.
    pub fn from_normal(ne: NormalEquations) -> Covariance {
        let (s, _) = ne.schur(0.0);
        let ng = s.nrows();
        let scale =
            ne.a.diagonal()
                .iter()
                .chain(ne.d.iter())
                .fold(0.0f64, |m, v| m.max(v.abs()));
        let cut = RANK_CUT * scale;
        let eig = s.symmetric_eigen();
        let mut global = DMatrix::zeros(ng, ng);
        let mut null = vec![false; ng];
        for k in 0..ng {
            let l = eig.eigenvalues[k];
            let q = eig.eigenvectors.column(k);
            if l > cut {
                global += q * q.transpose() / l;
            } else {
                for i in 0..ng {
                    if q[i].abs() > 1e-8 {
                        null[i] = true;
                    }
                }
            }
        }
        for i in 0..ng {
            if null[i] {
                global.row_mut(i).fill(f64::INFINITY);
                global.column_mut(i).fill(f64::INFINITY);
            }
        }
        let rank_s = eig.eigenvalues.iter().filter(|l| **l > cut).count();
        let np = ne.d.len();
        let mut angles = DVector::zeros(np);
        let mut rank_d = 0;
        for p in 0..np {
            let d = ne.d[p];
            if d <= cut {
                angles[p] = f64::INFINITY;
                continue;
            }
            rank_d += 1;
            let w = ne.b.column(p) / d;
            let mut v = 1.0 / d;
            for k in 0..ng {
                let l = eig.eigenvalues[k];
                let proj = eig.eigenvectors.column(k).dot(&w);
                if l > cut {
                    v += proj * proj / l;
                } else if proj.abs() > 1e-8 * (1.0 + w.norm()) {
                    v = f64::INFINITY;
                }
            }
            angles[p] = v;
        }
        let lmax = eig.eigenvalues.iter().cloned().fold(0.0f64, f64::max);
        let lmin = eig
            .eigenvalues
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        Covariance {
            global,
            angles,
            rank: rank_s + rank_d,
            n_params: ng + np,
            condition: if lmin > 0.0 {
                lmax / lmin
            } else {
                f64::INFINITY
            },
            eigenvalues: eig.eigenvalues,
            eigenvectors: eig.eigenvectors,
            cut,
            ne,
        }
    }

    /// Leverage `h = Jᵢ (JᵀJ)⁻¹ Jᵢᵀ` of one residual row (its share of the fit, 0..1): the
    /// diagonal of the hat matrix, for normalised residuals `rᵢ/(σ√(1 − hᵢᵢ))`.
    pub fn leverage(&self, row: &SparseRow) -> f64 {
        let ng = self.global.nrows();
        let mut w = DVector::zeros(ng);
        for &(i, v) in row.global() {
            w[i] += v;
        }
        let mut h = 0.0;
        if let Some((p, t)) = row.angle {
            let d = self.ne.d[p];
            if d > self.cut {
                w.axpy(-t / d, &self.ne.b.column(p), 1.0);
                h += t * t / d;
            }
        }
        for k in 0..ng {
            let l = self.eigenvalues[k];
            if l > self.cut {
                let proj = self.eigenvectors.column(k).dot(&w);
                h += proj * proj / l;
            }
        }
        h
    }

    /// Trace of the coordinate block (mm² per unit σ²): the sum of the variances of every
    /// identified coordinate.
    pub fn coordinate_trace(&self, model: &LengthModel) -> f64 {
        (0..model.n_coordinates())
            .map(|i| self.global[(i, i)])
            .sum()
    }

    /// Per-coordinate standard deviations at noise σ.
    pub fn point_std(&self, model: &LengthModel, sigma: f64) -> PointStd {
        let sd = |i: Option<usize>| i.map_or(0.0, |i| sigma * self.global[(i, i)].sqrt());
        let ident = model.identified_legs();
        let base = std::array::from_fn(|j| {
            let leg = Leg::ALL[j];
            ident
                .contains(leg)
                .then(|| Vector3::from_fn(|c, _| sd(model.base_index(leg, c))))
        });
        let platform = std::array::from_fn(|j| {
            Vector3::from_fn(|c, _| sd(model.platform_index(Leg::ALL[j], c)))
        });
        let offsets = std::array::from_fn(|j| {
            model
                .offset_index(Leg::ALL[j])
                .map(|i| sigma * self.global[(i, i)].sqrt())
        });
        let angle_sd = DVector::from_iterator(
            model.n_params(),
            (0..model.n_global())
                .map(|_| 0.0)
                .chain(self.angles.iter().map(|v| sigma * v.sqrt())),
        );
        PointStd {
            base,
            platform,
            offsets,
            angles: model.angles(&angle_sd),
            rank: self.rank,
            n_params: self.n_params,
            condition: self.condition,
        }
    }
}

/// Standard deviations of every identified coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct PointStd {
    /// σ of a₁..a₆ per coordinate (None where not identified).
    pub base: [Option<Vector3<f64>>; 6],
    /// σ of b₁..b₆ per coordinate (zero for coordinates fixed by the frame).
    pub platform: [Vector3<f64>; 6],
    /// σ of each offset (None where not estimated: lengths, or a leg that never moves).
    pub offsets: [Option<f64>; 6],
    /// σ of each pose angle (radians), pair by pair.
    pub angles: Vec<Vec<f64>>,
    /// Numerical rank of the Jacobian and its size (rank < columns: not every parameter is
    /// identified).
    pub rank: usize,
    /// Number of parameters.
    pub n_params: usize,
    /// Condition number of the Schur complement of the global block (see [`Covariance`]).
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
    /// RMS over the estimated offsets (`None` if none is estimated).
    pub fn rms_offsets(&self) -> Option<f64> {
        let v: Vec<f64> = self.offsets.iter().flatten().map(|s| s * s).collect();
        (!v.is_empty()).then(|| (v.iter().sum::<f64>() / v.len() as f64).sqrt())
    }
}

/// `σ² (JᵀJ)⁻¹` at parameters `x`, as per-coordinate standard deviations (see [`Covariance`]).
pub fn covariance_std(model: &LengthModel, x: &DVector<f64>, sigma: f64) -> PointStd {
    Covariance::at(model, x).point_std(model, sigma)
}
