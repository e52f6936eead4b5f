//! Predictor–corrector continuation of one root of the Study system along a segment of
//! parameters `P(t) = P_s + t (P_e − P_s)`, `t: 0 → 1`.
//!
//! Predictor: classical Runge–Kutta (order 4) on the Davidenko equation `J_w ẇ = −∂f/∂t`, its
//! step chosen from the size of the last first Newton correction (error O(h⁵)).
//! Corrector: Newton at the new `t`, at most [`CORRECTOR_ITERATIONS`] steps, accepted only if it
//! contracts (each correction at most a quarter of the previous one) and ends below
//! [`PATH_TOLERANCE`]: a predictor that lands near another path would need a large, slowly
//! contracting correction, so that step is refused and halved (the guard against path jumping).

use num_complex::Complex64 as C;

use crate::study::{self, N, Params};

/// Relative size of the last Newton correction at which a point is on the path: 1e-8 keeps every
/// point far closer to its own path than to any other (roots of the test platforms are ≥ 1e-4
/// apart), and the endpoint is refined to rounding level anyway.
pub(crate) const PATH_TOLERANCE: f64 = 1e-8;
/// Relative predictor error (first Newton correction) the step-size control aims at: small enough
/// that Newton converges in two or three steps, far below the distance between paths (≥ 1e-4 on
/// the test platforms, and the contraction test refuses a step that lands elsewhere). Measured
/// on Dietmaier's platform: 1e-5, 1e-4, 1e-3 cost 16 300, 13 500, 14 200 linear solves for the
/// 40 paths; the halving-doubling control it replaced, 15 600.
const PREDICTOR_TARGET: f64 = 1e-4;
/// Newton steps allowed per corrector.
pub(crate) const CORRECTOR_ITERATIONS: usize = 3;
/// Relative size of the last Newton correction at which an endpoint is converged: Newton
/// converges quadratically there, so the point is then at rounding level (1e-12² ≪ 1 ulp).
pub(crate) const END_TOLERANCE: f64 = 1e-12;

/// Largest `max |f(w)| / max(1, |w|²)` of a converged endpoint: the equations are quadrics with
/// O(1) coefficients after the normalisation, so 1e-13 is a few hundred ulp of their terms.
pub(crate) const RESIDUAL_FLOOR: f64 = 1e-13;

/// Step-size limits of the tracker.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Steps {
    pub initial: f64,
    pub max: f64,
    pub min: f64,
    pub max_steps: usize,
    /// Relative size of the last corrector step at which a point is on the path.
    pub tolerance: f64,
    /// Relative predictor error the step-size control aims at.
    pub target: f64,
}

impl Default for Steps {
    fn default() -> Self {
        Steps {
            initial: 0.1,
            max: 0.25,
            min: 1e-10,
            max_steps: 5000,
            tolerance: PATH_TOLERANCE,
            target: PREDICTOR_TARGET,
        }
    }
}

impl Steps {
    /// For re-tracking a path that jumped or failed: a predictor error aimed 100 times lower
    /// and steps at most 0.05 (about 2.5× the linear solves of a default path).
    pub(crate) fn careful() -> Steps {
        Steps {
            max: 0.05,
            target: PREDICTOR_TARGET / 100.0,
            max_steps: 20_000,
            ..Steps::default()
        }
    }
}

/// How a path ended.
#[derive(Debug, Clone, Copy)]
pub(crate) enum PathEnd {
    /// Reached `t = 1`; `converged` is false if the final Newton did not reach [`END_TOLERANCE`]
    /// (a singular endpoint).
    Reached { w: [C; N], converged: bool },
    /// Stopped before `t = 1`, at `w`.
    Failed { w: [C; N], t: f64 },
}

fn velocity(p: &Params, d: &Params, c: &[C; N], w: &[C; N]) -> Option<[C; N]> {
    let e = study::eval(p, c, w, Some(d));
    study::solve(e.jac, e.ft.map(|x| -x))
}

fn axpy(w: &[C; N], s: f64, k: &[C; N]) -> [C; N] {
    std::array::from_fn(|i| w[i] + k[i] * s)
}

/// Newton at fixed parameters; returns the point and whether it met `tol` with contraction.
pub(crate) fn newton(
    p: &Params,
    c: &[C; N],
    w: [C; N],
    iterations: usize,
    tol: f64,
) -> Option<([C; N], bool)> {
    newton_first(p, c, w, iterations, tol).map(|(w, ok, _)| (w, ok))
}

/// [`newton`], also returning the relative size of the first correction (the predictor's error).
fn newton_first(
    p: &Params,
    c: &[C; N],
    mut w: [C; N],
    iterations: usize,
    tol: f64,
) -> Option<([C; N], bool, f64)> {
    let mut last = f64::INFINITY;
    let mut first = None;
    for _ in 0..iterations {
        let e = study::eval(p, c, &w, None);
        let dx = study::solve(e.jac, e.f.map(|x| -x))?;
        w = axpy(&w, 1.0, &dx);
        let size = study::norm_inf(&dx) / (1.0 + study::norm_inf(&w));
        if !size.is_finite() {
            return None;
        }
        let s1 = *first.get_or_insert(size);
        if size <= tol {
            return Some((w, true, s1));
        }
        if size > 0.25 * last {
            return Some((w, false, s1));
        }
        last = size;
    }
    Some((w, false, first.unwrap_or(0.0)))
}

/// Tracks `w0` (a root at `P_s`) to `P_e`.
pub(crate) fn track(ps: &Params, pe: &Params, c: &[C; N], w0: [C; N], steps: &Steps) -> PathEnd {
    let d = ps.delta(pe);
    let mut t = 0.0f64;
    let mut w = w0;
    let mut dt = steps.initial;
    let mut n = 0;
    // the velocity at the current point, kept across rejected steps
    let mut k1: Option<[C; N]> = None;
    while t < 1.0 {
        n += 1;
        if n > steps.max_steps || dt < steps.min {
            return PathEnd::Failed { w, t };
        }
        let h = dt.min(1.0 - t);
        if k1.is_none() {
            k1 = velocity(&ps.lerp(pe, t), &d, c, &w);
        }
        let step = k1.and_then(|k1| {
            let k2 = velocity(&ps.lerp(pe, t + h / 2.0), &d, c, &axpy(&w, h / 2.0, &k1))?;
            let k3 = velocity(&ps.lerp(pe, t + h / 2.0), &d, c, &axpy(&w, h / 2.0, &k2))?;
            let k4 = velocity(&ps.lerp(pe, t + h), &d, c, &axpy(&w, h, &k3))?;
            let pred: [C; N] = std::array::from_fn(|i| {
                w[i] + (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * (h / 6.0)
            });
            let (wc, ok, first) = newton_first(
                &ps.lerp(pe, t + h),
                c,
                pred,
                CORRECTOR_ITERATIONS,
                steps.tolerance,
            )?;
            ok.then_some((wc, first))
        });
        match step {
            Some((wc, first)) => {
                w = wc;
                t = if h >= 1.0 - t { 1.0 } else { t + h };
                k1 = None;
                // RK4's error is O(h⁵): aim the next predictor error at PREDICTOR_TARGET
                let factor = (steps.target / first.max(1e-300)).powf(0.2).clamp(0.5, 2.0);
                dt = (h * factor).min(steps.max);
            }
            None => dt = h / 2.0,
        }
    }
    match newton(pe, c, w, 8, END_TOLERANCE) {
        Some((wf, converged)) => {
            // Newton may stop on its contraction test at rounding level: accept a point whose
            // equations vanish to rounding. The equations are quadrics with O(1) coefficients
            // (the normalisation), so their rounding level grows like |w|²: a root with
            // coordinates of 100 (complex modes far from the robot) has residuals of ~1e-11.
            let scale = study::norm_inf(&wf).max(1.0).powi(2);
            let small = study::norm_inf(&study::eval(pe, c, &wf, None).f) <= RESIDUAL_FLOOR * scale;
            PathEnd::Reached {
                w: if converged || small { wf } else { w },
                converged: converged || small,
            }
        }
        None => PathEnd::Reached {
            w,
            converged: false,
        },
    }
}
