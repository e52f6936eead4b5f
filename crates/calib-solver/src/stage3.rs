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
    /// Evaluation limit factor (the crate's `patience`: evaluations ≤ patience·(n+1)). Default 4.
    pub patience: usize,
}

impl Default for Stage3Options {
    fn default() -> Self {
        Stage3Options { patience: 4 }
    }
}

/// Levenberg–Marquardt from `start` with the analytic Jacobian.
pub fn refine(model: &LengthModel, start: DVector<f64>, opts: &Stage3Options) -> Refinement {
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
        let v: Vec<f64> = self.base.iter().flatten().map(|s| s.norm_squared()).collect();
        (v.iter().sum::<f64>() / v.len().max(1) as f64).sqrt()
    }
    /// RMS over b₂..b₆ of the 3-D standard deviation.
    pub fn rms_platform(&self) -> f64 {
        (self.platform[1..].iter().map(|s| s.norm_squared()).sum::<f64>() / 5.0).sqrt()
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
    let smin = svd.singular_values.iter().cloned().fold(f64::INFINITY, f64::min);
    let vt = svd.v_t.expect("requested");
    let n = model.n_params();
    // diag of V Σ⁻² Vᵀ
    let mut var = vec![0.0; n];
    for (k, s) in svd.singular_values.iter().enumerate() {
        let w = if *s > cut { 1.0 / (s * s) } else { f64::INFINITY };
        for (i, v) in var.iter_mut().enumerate() {
            let e = vt[(k, i)];
            if e != 0.0 {
                *v += if w.is_finite() { w * e * e } else if e.abs() > 1e-8 { f64::INFINITY } else { 0.0 };
            }
        }
    }
    let sd = |i: Option<usize>| i.map_or(0.0, |i| sigma * var[i].sqrt());
    let ident = model.identified_legs();
    let base = std::array::from_fn(|p| {
        ident[p].then(|| Vector3::from_fn(|c, _| sd(model.param_index(p, c))))
    });
    let platform = std::array::from_fn(|p| Vector3::from_fn(|c, _| sd(model.param_index(6 + p, c))));
    let dummy = HomeGeometry { base: [Vector3::zeros(); 6], platform: [Vector3::zeros(); 6] };
    let angle_sd = DVector::from_iterator(n, (0..n).map(|i| sigma * var[i].sqrt()));
    let (_, angles) = model.unpack(&angle_sd, &dummy);
    PointStd {
        base,
        platform,
        angles,
        rank,
        n_params: n,
        condition: if smin > 0.0 { smax / smin } else { f64::INFINITY },
    }
}
