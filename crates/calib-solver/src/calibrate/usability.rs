//! Phase 5: is the best candidate a calibration of these data, and a usable one?

use platform_model::{LegSet, Measurements};

use crate::diagnosis::{Diagnosis, SigmaSource, diagnose};
use crate::error::{Search, SolveError, Warning};
use crate::frames::aligned_point_distances;
use crate::model::LengthModel;
use crate::stage3::Covariance;
use crate::systematic::Cause;

use super::{Alternative, CalibrationOptions, Candidate, CandidateId};

/// Condition numbers of the information matrix above this are warned about: a well-planned
/// session has 1e5..1e8, a nearly degenerate one (two legs alike, poses too close) 1e12 and more,
/// where some combination of parameters is determined only to millimetres even noise-free.
const ILL_CONDITIONED: f64 = 1e12;

/// What phase 5 concludes about the best candidate.
pub(super) struct Assessment {
    /// σ of one measurement (mm).
    pub sigma: f64,
    /// Whether σ was estimated from the residual.
    pub sigma_estimated: bool,
    /// The outlier and residual tests of the best fit.
    pub diagnosis: Diagnosis,
    /// The exact-fit alternative nearest the nominal after the best.
    pub nearest_alternative: Option<Alternative>,
    /// Why the best must not be used, if it must not.
    pub refusal: Option<SolveError>,
}

/// Phase 5 on the ranked `candidates`: σ, the diagnosis of the best fit, the warnings that stop
/// short of a refusal (pushed to `warnings`), and the verdict. `search` says whether the starts
/// covered every configuration (then a fit that leaves too large a residual says the data are
/// wrong) or came from the nominal alone (then the search may be to blame).
pub(super) fn assess(
    candidates: &[Candidate],
    covariances: &[(CandidateId, Covariance)],
    model: &LengthModel,
    m: &Measurements,
    search: Search,
    opts: &CalibrationOptions,
    warnings: &mut Vec<Warning>,
) -> Assessment {
    let best = &candidates[0];
    let (sigma, sigma_estimated) = self::sigma(best, model, opts);
    let best_cov = best_covariance(best, covariances, model);
    let source = if sigma_estimated {
        SigmaSource::Estimated
    } else {
        SigmaSource::Given
    };
    let mut diagnosis = diagnose(
        model,
        &best.params,
        &best_cov,
        sigma,
        source,
        &opts.diagnosis,
    );
    // the systematic-fault tests on the best fit (before any rejection: `fit` calls this first)
    diagnosis.systematic = crate::systematic::test(model, m, &best.params, sigma, &diagnosis);
    // a scale error the model absorbs gives a wrong robot no test can see: say so (a pattern the
    // offsets absorb, a step from the first reading, is only an offset and harmless)
    let legs: LegSet = (diagnosis.systematic.untestable.iter())
        .filter(|(cause, _)| *cause == Cause::Scale)
        .flat_map(|(_, legs)| legs.iter())
        .collect();
    if !legs.is_empty() {
        warnings.push(Warning::UntestableScale { legs });
    }
    if best_cov.condition > ILL_CONDITIONED {
        warnings.push(Warning::IllConditioned {
            condition: best_cov.condition,
        });
    }
    let nearest_alternative = nearest_alternative(candidates, model.identified_legs());
    let predicted = predicted_error(&best_cov, model, sigma);
    plausibility_warnings(best, nearest_alternative, predicted, opts, warnings);
    let refusal = verdict(best, predicted, sigma, &diagnosis, search, opts, warnings);
    Assessment {
        sigma,
        sigma_estimated,
        diagnosis,
        nearest_alternative,
        refusal,
    }
}

/// The covariance of the best candidate: its own for a distinct solution; an image's is its
/// source's mapped through the symmetry, computed directly here.
fn best_covariance(
    best: &Candidate,
    covariances: &[(CandidateId, Covariance)],
    model: &LengthModel,
) -> Covariance {
    if best.is_image() {
        Covariance::at(model, &best.params)
    } else {
        covariances
            .iter()
            .find(|(id, _)| *id == best.id)
            .expect("every distinct solution has a covariance")
            .1
            .clone()
    }
}

/// The warnings that stop short of a refusal (the limits of [`verdict`] are ten times the
/// nominal's stated error, and `max_std_mm`): an exact-fit alternative within 3·√3·e of the
/// nominal, a best fit beyond 3·√3·e of it, a predicted error not below the nominal's own √3·e.
fn plausibility_warnings(
    best: &Candidate,
    alternative: Option<Alternative>,
    predicted: f64,
    opts: &CalibrationOptions,
    warnings: &mut Vec<Warning>,
) {
    let nominal_point = 3f64.sqrt() * opts.nominal_error_mm;
    if let Some(alt) = alternative {
        if alt.rms_distance_to_nominal < 3.0 * nominal_point {
            warnings.push(Warning::CloseAlternative {
                position: alt.position,
                distance_mm: alt.rms_distance_to_nominal,
                best_mm: best.rms_distance_to_nominal,
                nominal_error_mm: opts.nominal_error_mm,
            });
        }
    }
    if best.rms_distance_to_nominal > 3.0 * nominal_point {
        warnings.push(Warning::FarFromNominal {
            distance_mm: best.rms_distance_to_nominal,
            nominal_error_mm: opts.nominal_error_mm,
        });
    }
    if predicted >= nominal_point {
        warnings.push(Warning::NoBetterThanNominal {
            predicted_mm: predicted,
            nominal_point_mm: nominal_point,
            nominal_error_mm: opts.nominal_error_mm,
        });
    }
}

/// The exact-fit alternative (a candidate tying with the best) nearest the nominal, other than
/// the best.
fn nearest_alternative(candidates: &[Candidate], identified: LegSet) -> Option<Alternative> {
    let best = &candidates[0];
    candidates
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(_, c)| c.ties_best)
        .min_by(|a, b| {
            a.1.rms_distance_to_nominal
                .total_cmp(&b.1.rms_distance_to_nominal)
        })
        .map(|(position, c)| {
            let d = aligned_point_distances(&c.geometry, &best.geometry, identified);
            Alternative {
                position,
                rms_distance_to_nominal: c.rms_distance_to_nominal,
                rms_distance_to_best: (d.iter().map(|x| x * x).sum::<f64>()
                    / d.len().max(1) as f64)
                    .sqrt(),
            }
        })
}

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
fn residual_limit(opts: &CalibrationOptions) -> f64 {
    match opts.sigma {
        Some(s) => 10.0 * s,
        None => opts.max_rms_mm,
    }
}

/// σ of one measurement: given, or estimated from the best fit, `σ̂² = SSR/(m − n)`.
fn sigma(best: &Candidate, model: &LengthModel, opts: &CalibrationOptions) -> (f64, bool) {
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
fn far_limit(opts: &CalibrationOptions) -> f64 {
    10.0 * 3f64.sqrt() * opts.nominal_error_mm
}

/// The predicted RMS error of the identified points (mm): the larger of the base points' and the
/// platform points' RMS standard deviations (an average of the two would let poorly determined
/// base points pass on the strength of well-determined platform points).
fn predicted_error(cov: &Covariance, model: &LengthModel, sigma: f64) -> f64 {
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
fn verdict(
    best: &Candidate,
    predicted: f64,
    sigma: f64,
    diagnosis: &Diagnosis,
    search: Search,
    opts: &CalibrationOptions,
    warnings: &[Warning],
) -> Option<SolveError> {
    let best_rms_distance = best.rms_distance_to_nominal;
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
            search,
            nominal_error_mm: opts.nominal_error_mm,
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
