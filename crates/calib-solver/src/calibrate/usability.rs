//! Phase 5: is the best candidate a calibration of these data, and a usable one?

use crate::diagnosis::Diagnosis;
use crate::error::{SolveError, Warning};
use crate::model::LengthModel;
use crate::stage3::Covariance;

use super::{CalibrationOptions, Candidate};

/// Readings named in a refusal at most.
const NAMED_SUSPECTS: usize = 3;

/// The RMS residual above which stage 3 gives up a start that stalls (far from any fit): the
/// option, or 10σ if a larger σ is given. A pruning rule only: the acceptance test is
/// [`residual_limit`] and, with σ given, the χ² test.
pub(super) fn stall_limit(opts: &CalibrationOptions) -> f64 {
    match opts.sigma {
        Some(s) => opts.max_rms_mm.max(10.0 * s),
        None => opts.max_rms_mm,
    }
}

/// The RMS residual above which a fit is not a solution of the data: 10σ when σ is given (a fit
/// at ten times the stated noise contradicts it), otherwise the option (0.1 mm).
pub(super) fn residual_limit(opts: &CalibrationOptions) -> f64 {
    match opts.sigma {
        Some(s) => 10.0 * s,
        None => opts.max_rms_mm,
    }
}

/// σ of one measurement: given, or estimated from the best fit, `σ̂² = SSR/(m − n)`.
pub(super) fn sigma(
    best: &Candidate,
    model: &LengthModel,
    opts: &CalibrationOptions,
) -> (f64, bool) {
    match opts.sigma {
        Some(s) => (s, false),
        None => {
            let ssr = best.rms * best.rms * model.n_used() as f64;
            ((ssr / model.dof().max(1) as f64).sqrt(), true)
        }
    }
}

/// The RMS distance (mm) to the nominal beyond which a best fit is not a plausible calibration of
/// this robot: ten times the largest point error of a nominal within ±e per coordinate (√3·e).
pub(super) fn far_limit(opts: &CalibrationOptions) -> f64 {
    10.0 * 3f64.sqrt() * opts.nominal_error_mm
}

/// The predicted RMS error of the identified points (mm): the larger of the base points' and the
/// platform points' RMS standard deviations (an average of the two would let poorly determined
/// base points pass on the strength of well-determined platform points).
pub(super) fn predicted_error(cov: &Covariance, model: &LengthModel, sigma: f64) -> f64 {
    let s = cov.point_std(model, sigma);
    s.rms_base().max(s.rms_platform())
}

/// What the best fit says about the data, in order of precedence: a systematic pattern
/// ([`crate::systematic`]; before the residual test when the pattern explains the excess); a
/// residual the data cannot come from; with σ given, a residual that contradicts σ (χ²);
/// readings that disagree with the others (the outlier test; clustered on one leg or block with
/// one sign, a systematic fault) unless they were rejected; a fit that does not determine the
/// robot usefully (`predicted`, its [`predicted_error`], above [`CalibrationOptions::max_std_mm`]); a fit
/// implausibly far from the nominal. `None` if the calibration can be used.
#[allow(clippy::too_many_arguments)]
pub(super) fn verdict(
    best: &Candidate,
    best_rms_distance: f64,
    predicted: f64,
    sigma: f64,
    diagnosis: &Diagnosis,
    opts: &CalibrationOptions,
    warnings: &[Warning],
) -> Option<SolveError> {
    let named = || -> Vec<_> {
        diagnosis
            .suspects
            .iter()
            .take(NAMED_SUSPECTS)
            .cloned()
            .collect()
    };
    let limit = residual_limit(opts);
    // a systematic pattern first, unless the misfit is more than it explains
    if let Some((p, others)) = diagnosis.systematic.patterns.split_first()
        && !best.rms.is_nan()
        && (best.rms <= limit || p.rms_after_mm <= limit)
    {
        return Some(SolveError::Systematic {
            pattern: Box::new(p.clone()),
            others: others.to_vec(),
            threshold: diagnosis.systematic.threshold,
            alpha: diagnosis.systematic.false_alarm_rate,
            tests: diagnosis.systematic.tests,
        });
    }
    if best.rms.is_nan() || best.rms > limit {
        return Some(SolveError::NoFit {
            rms: best.rms,
            limit,
            sigma_given: opts.sigma,
            suspects: named(),
            warnings: warnings.to_vec(),
        });
    }
    if let Some(chi) = diagnosis.chi_square.filter(|c| c.contradicts()) {
        return Some(SolveError::NoiseContradicted {
            sigma,
            ratio: chi.ratio(),
            statistic: chi.statistic,
            dof: chi.dof,
            limit: chi.limit,
            alpha: opts.diagnosis.false_alarm_rate,
            suspects: named(),
        });
    }
    let outliers = diagnosis.outliers();
    if !outliers.is_empty() {
        let outliers: Vec<_> = outliers.into_iter().cloned().collect();
        if let Some(cluster) = crate::systematic::cluster(&outliers) {
            return Some(SolveError::ClusteredOutliers {
                outliers,
                cluster,
                threshold: diagnosis.outlier_test.threshold,
                alpha: diagnosis.outlier_test.false_alarm_rate,
            });
        }
        return Some(SolveError::Outliers {
            outliers,
            threshold: diagnosis.outlier_test.threshold,
            alpha: diagnosis.outlier_test.false_alarm_rate,
        });
    }
    if predicted.is_nan() || predicted > opts.max_std_mm {
        return Some(SolveError::Unusable {
            predicted,
            limit: opts.max_std_mm,
            sigma,
            sigma_overstated: diagnosis.chi_square.is_some_and(|c| c.statistic < c.lower),
        });
    }
    let far = far_limit(opts);
    if best_rms_distance > far {
        return Some(SolveError::FarFromNominal {
            rms_mm: best_rms_distance,
            limit_mm: far,
        });
    }
    None
}
