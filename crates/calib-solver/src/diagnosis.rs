//! Does the best fit agree with the noise, and which readings look wrong?
//!
//! **Normalised residuals** (Baarda's data snooping, the outlier test of geodesy). At the
//! least-squares optimum the residuals are `r = −(I − H) e` for the errors `e`, with the hat matrix
//! `H = J (JᵀJ)⁻¹ Jᵀ`; the variance of `rᵢ` is `σ² (1 − hᵢᵢ)`, where `1 − hᵢᵢ` is the reading's
//! *redundancy* (how much of an error in it shows in its own residual). The normalised residual is
//!
//! ```text
//! wᵢ = rᵢ / (σ √(1 − hᵢᵢ)).
//! ```
//!
//! - **σ known** (given by the user): under the null hypothesis wᵢ ~ N(0, 1) (the *w-test*).
//! - **σ estimated** from the same residuals, `σ̂² = SSR/f` with `f = m − n` degrees of freedom:
//!   wᵢ is then Pope's τ (1976), bounded by √f, with `τ = √f · t / √(f − 1 + t²)` for a Student
//!   t with `f − 1` degrees of freedom (the *τ-test*).
//!
//! One reading is flagged when |wᵢ| exceeds the threshold of its test at the per-reading level
//! `α/m'` (two-sided), `m'` the readings that can be tested (redundancy above 1e-8): by Bonferroni,
//! the chance that a calibration of error-free readings flags any reading is at most `α`
//! (default 0.001, [`DiagnosisOptions::false_alarm_rate`]).
//!
//! **Which reading.** With one gross error ∇ in reading i and no noise, `r = ∇ (I − H) eᵢ`, so
//! `wⱼ ∝ (I − H)ⱼᵢ / √(1 − hⱼⱼ)`; `I − H` is symmetric and idempotent, so
//! `(I − H)ⱼᵢ² ≤ (1 − hᵢᵢ)(1 − hⱼⱼ)` (Cauchy–Schwarz) and |wⱼ| ≤ |wᵢ|: the faulty reading has the
//! largest normalised residual, whatever σ. With noise this holds while the error is well above
//! σ/√(1 − hᵢᵢ); readings of small redundancy (a leg seen at few poses) hide their errors.
//!
//! **The residual against a given σ.** With σ given, `T = SSR/σ²` follows χ² with `f` degrees of
//! freedom; the fit contradicts σ when `T` exceeds the `1 − α` quantile (α = 0.001 again). (Uniform
//! noise, as in the simulations, has lighter tails than Gaussian noise: the test is then
//! conservative.) A `T` below the `α` quantile says σ is overstated: the uncertainty reported is
//! pessimistic, which is not a reason to refuse.

use nalgebra::DVector;
use platform_model::{ClampedPair, Leg};
use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal, StudentsT};

use crate::model::{LengthModel, Reading};
use crate::stage3::Covariance;
use crate::systematic::Systematic;

/// Options of the diagnosis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiagnosisOptions {
    /// Family-wise false-alarm rate α: the largest chance that a calibration whose readings carry
    /// only the stated noise flags any reading (or, with σ given, fails the χ² test). Default 0.001.
    pub false_alarm_rate: f64,
    /// Readings listed at least (the largest normalised residuals), besides every flagged one.
    /// Default 5.
    pub listed: usize,
}

impl Default for DiagnosisOptions {
    fn default() -> Self {
        DiagnosisOptions {
            false_alarm_rate: 1e-3,
            listed: 5,
        }
    }
}

/// Readings whose redundancy `1 − hᵢᵢ` is below this cannot be tested: their residual is zero
/// whatever their error (the fit passes through them). 1e-8 is far above the rounding of the
/// leverage (about 1e-13 for this problem's conditioning) and far below any useful redundancy.
const MIN_REDUNDANCY: f64 = 1e-8;

/// σ below this (mm) is not noise but rounding: lengths of about 1 m are stored to about 1e-13 mm,
/// and noise-free data leave residuals of 1e-13..1e-12 mm, which are not Gaussian. The outlier
/// test divides by at least this, so that noise-free data flag nothing; 1e-9 mm (a picometre) is
/// three orders above rounding and five below the noise of any length sensor.
pub const ROUNDING_FLOOR_MM: f64 = 1e-9;

/// One reading and how well the best fit agrees with it.
#[derive(Debug, Clone, PartialEq)]
pub struct Suspect {
    /// Residual row (see [`LengthModel::readings`]).
    pub row: usize,
    /// The clamped pair of its block (`None` for a home reading).
    pub pair: Option<ClampedPair>,
    /// Index of its pair block in the file (`None` for a home reading).
    pub block: Option<usize>,
    /// Index of its pose within the block, from 0 (`None` for a home reading).
    pub pose: Option<usize>,
    /// The leg.
    pub leg: Leg,
    /// Residual, model − measured (mm).
    pub residual_mm: f64,
    /// Normalised residual `rᵢ / (σ √(1 − hᵢᵢ))`.
    pub normalized: f64,
    /// Redundancy `1 − hᵢᵢ`.
    pub redundancy: f64,
}

impl std::fmt::Display for Suspect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.pair, self.pose) {
            (Some(p), Some(i)) => write!(f, "leg {} at pose {} of pair {p}", self.leg, i + 1)?,
            _ => write!(f, "the home reading of leg {}", self.leg)?,
        }
        write!(
            f,
            " (residual {:+.3e} mm, normalised {:+.1})",
            self.residual_mm, self.normalized
        )
    }
}

/// How σ entered the test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SigmaSource {
    /// Given by the user: the w-test.
    Given,
    /// Estimated from the residual: the τ-test.
    Estimated,
}

/// The outlier test that was applied.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OutlierTest {
    /// w-test (σ given) or τ-test (σ estimated).
    pub sigma: SigmaSource,
    /// |normalised residual| above which a reading is flagged.
    pub threshold: f64,
    /// The family-wise false-alarm rate α.
    pub false_alarm_rate: f64,
    /// Readings that could be tested (redundancy above 1e-8).
    pub tested: usize,
}

/// The χ² test of the residual against a given σ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChiSquareTest {
    /// `SSR/σ²`.
    pub statistic: f64,
    /// Degrees of freedom f.
    pub dof: usize,
    /// The `1 − α` quantile of χ²(f): above it the residual contradicts σ.
    pub limit: f64,
    /// The `α` quantile: below it σ looks overstated.
    pub lower: f64,
    /// The chance of a statistic at least this large if σ is right.
    pub p_value: f64,
}

impl ChiSquareTest {
    /// Whether the residual contradicts σ (too large).
    pub fn contradicts(&self) -> bool {
        self.statistic > self.limit
    }
    /// RMS residual over σ: √(T/f) (≈ 1 when σ is right).
    pub fn ratio(&self) -> f64 {
        (self.statistic / self.dof.max(1) as f64).sqrt()
    }
}

/// The diagnosis of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    /// The readings with the largest |normalised residual|, largest first: every flagged one and
    /// at least [`DiagnosisOptions::listed`].
    pub suspects: Vec<Suspect>,
    /// The outlier test.
    pub outlier_test: OutlierTest,
    /// The χ² test, when σ is given.
    pub chi_square: Option<ChiSquareTest>,
    /// The systematic-fault tests of the same fit ([`crate::systematic`]); filled in by the
    /// calibration (empty from [`diagnose`], which does not see the session's order).
    pub systematic: Systematic,
}

impl Diagnosis {
    /// The flagged readings (|normalised residual| above the threshold), largest first.
    pub fn outliers(&self) -> Vec<&Suspect> {
        self.suspects
            .iter()
            .filter(|s| s.normalized.abs() > self.outlier_test.threshold)
            .collect()
    }
}

/// The threshold of the w-test (`tau_dof = None`) or of the τ-test with `f` degrees of freedom, at
/// two-sided level `p` per reading.
pub(crate) fn threshold(p: f64, tau_dof: Option<usize>) -> f64 {
    let q = 1.0 - p / 2.0;
    match tau_dof {
        None => Normal::standard().inverse_cdf(q),
        Some(f) if f >= 2 => {
            let f = f as f64;
            match StudentsT::new(0.0, 1.0, f - 1.0) {
                Ok(t) => {
                    let t = t.inverse_cdf(q);
                    f.sqrt() * t / (f - 1.0 + t * t).sqrt()
                }
                Err(_) => f64::INFINITY,
            }
        }
        // one degree of freedom: every |τ| is 1, nothing can be told apart
        Some(_) => f64::INFINITY,
    }
}

/// The χ² test of `ssr` against σ with `dof` degrees of freedom at level `alpha`.
pub fn chi_square_test(ssr: f64, sigma: f64, dof: usize, alpha: f64) -> Option<ChiSquareTest> {
    let chi = ChiSquared::new(dof as f64).ok()?;
    let statistic = ssr / (sigma * sigma);
    Some(ChiSquareTest {
        statistic,
        dof,
        limit: chi.inverse_cdf(1.0 - alpha),
        lower: chi.inverse_cdf(alpha),
        p_value: if statistic.is_finite() {
            chi.sf(statistic)
        } else {
            0.0
        },
    })
}

/// Diagnoses the fit at parameters `x` with covariance `cov` (per unit σ², at `x`): normalised
/// residuals of every reading that takes part in the fit (σ at least [`ROUNDING_FLOOR_MM`]), and
/// with σ given the χ² test (with σ as given: a σ of 1e-300 mm contradicts any real residual).
pub fn diagnose(
    model: &LengthModel,
    x: &DVector<f64>,
    cov: &Covariance,
    sigma: f64,
    source: SigmaSource,
    opts: &DiagnosisOptions,
) -> Diagnosis {
    let r = model.residuals(x);
    let rows = model.jacobian_rows(x);
    let readings = model.readings();
    let mut all: Vec<Suspect> = Vec::new();
    for (row, (jr, reading)) in rows.iter().zip(&readings).enumerate() {
        if model.is_excluded(row) {
            continue;
        }
        let redundancy = 1.0 - cov.leverage(jr);
        if redundancy <= MIN_REDUNDANCY {
            continue;
        }
        let (pair, block, pose, leg) = match *reading {
            Reading::Home { leg } => (None, None, None, leg),
            Reading::Pose { pair, pose, leg } => {
                (Some(model.pairs()[pair]), Some(pair), Some(pose), leg)
            }
        };
        all.push(Suspect {
            row,
            pair,
            block,
            pose,
            leg,
            residual_mm: r[row],
            normalized: r[row] / (sigma.max(ROUNDING_FLOOR_MM) * redundancy.sqrt()),
            redundancy,
        });
    }
    let tested = all.len();
    let alpha = opts.false_alarm_rate;
    let tau_dof = match source {
        SigmaSource::Given => None,
        SigmaSource::Estimated => Some(model.dof()),
    };
    let k = threshold(alpha / tested.max(1) as f64, tau_dof);
    all.sort_by(|a, b| b.normalized.abs().total_cmp(&a.normalized.abs()));
    let flagged = all.iter().filter(|s| s.normalized.abs() > k).count();
    all.truncate(flagged.max(opts.listed));
    let chi_square = match source {
        SigmaSource::Given => chi_square_test(r.norm_squared(), sigma, model.dof(), alpha),
        SigmaSource::Estimated => None,
    };
    Diagnosis {
        suspects: all,
        outlier_test: OutlierTest {
            sigma: source,
            threshold: k,
            false_alarm_rate: alpha,
            tested,
        },
        chi_square,
        systematic: Systematic::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_are_the_known_quantiles() {
        // Φ⁻¹(0.975) = 1.959964, Φ⁻¹(0.9995) = 3.290527 (standard tables)
        assert!((threshold(0.05, None) - 1.959964).abs() < 1e-5);
        assert!((threshold(0.001, None) - 3.290527).abs() < 1e-5);
        // τ with f = 10 from t₉(0.975) = 2.262157: √10·t/√(9 + t²)
        let t: f64 = 2.262157;
        let tau = 10f64.sqrt() * t / (9.0 + t * t).sqrt();
        assert!((threshold(0.05, Some(10)) - tau).abs() < 1e-5);
        // τ is bounded by √f, and approaches the normal quantile for many degrees of freedom
        assert!(threshold(1e-9, Some(10)) < 10f64.sqrt());
        assert!((threshold(0.001, Some(100_000)) - 3.290527).abs() < 1e-3);
        assert_eq!(threshold(0.01, Some(1)), f64::INFINITY);
    }

    #[test]
    fn chi_square_quantiles() {
        // χ²₁₀(0.999) = 29.588, χ²₁₀(0.001) = 1.479 (standard tables)
        let t = chi_square_test(10.0, 1.0, 10, 1e-3).unwrap();
        assert!((t.limit - 29.588).abs() < 1e-3, "{}", t.limit);
        assert!((t.lower - 1.479).abs() < 1e-3, "{}", t.lower);
        assert!(!t.contradicts());
        // the median of χ²₁₀ is 9.342: p ≈ 0.44 at T = 10
        assert!((t.p_value - 0.4405).abs() < 1e-3, "{}", t.p_value);
        let bad = chi_square_test(100.0, 1.0, 10, 1e-3).unwrap();
        assert!(bad.contradicts() && bad.p_value < 1e-10);
        // a σ of 1e-300 makes any residual infinitely unlikely
        let tiny = chi_square_test(1e-8, 1e-300, 10, 1e-3).unwrap();
        assert!(tiny.contradicts());
    }
}
