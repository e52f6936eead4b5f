//! Systematic faults: patterns in the residuals of the best fit that no isolated reading explains
//! and the 42-parameter model does not carry.
//!
//! **The test** (Baarda's data snooping generalised from one reading to a pattern). A fault that
//! adds `∇ g` to the readings (`g` a known pattern over the residual rows, `∇` its unknown size)
//! leaves at the least-squares optimum the residual `r = −∇ (I − H) g + (I − H) e`, with the hat
//! matrix `H = J (JᵀJ)⁺ Jᵀ` and the noise e (as in [`crate::diagnosis`]). With
//! `u = (I − H) g` (what the model cannot absorb of the pattern: `g` less its least-squares fit by
//! the Jacobian's columns),
//!
//! ```text
//! z = uᵀ r / (σ ‖u‖),     ∇̂ = −uᵀ r / ‖u‖²,     σ(∇̂) = σ / ‖u‖.
//! ```
//!
//! Without the fault `z ~ N(0, 1)` with σ given, and is Pope's τ with `f = m − n` degrees of
//! freedom with σ estimated (u/‖u‖ is a unit direction of the residual space, as `(I − H) eᵢ` is
//! for one reading), so the thresholds are those of the outlier test. The single-reading w-test
//! is the case `g = eᵢ`; a pattern spread over many readings concentrates a fault that each
//! reading shows only faintly. A pattern is *testable* when the model leaves a share of it,
//! `‖u‖² / ‖g‖² > 1e-8` (a pattern the parameters absorb, such as a constant on one leg of
//! readings, which its offset takes, cannot be seen in the residuals and is not tested).
//!
//! **The patterns** (session order t as in `platform_model::simulate_with_faults`: the home readings
//! at t = 0, then the poses of the blocks in file order, one t per pose):
//!
//! | cause | legs | `g` on a reading of those legs (0 elsewhere) | size ∇ |
//! |---|---|---|---|
//! | [`Cause::Rehome`] | each leg | 1 from the leg's reading at `t₀` on, for every `t₀` | step (mm) |
//! | [`Cause::CommonStep`] | all | 1 from `t₀` on, for every `t₀` | step (mm) |
//! | [`Cause::Scale`] | each leg | the recorded value itself | relative error s |
//! | [`Cause::Backlash`] | each leg, all | `d/2`, d = ±1 the direction of the leg's last motion | dead band (mm) |
//! | [`Cause::Drift`] | each leg, all | `t` | mm per pose |
//!
//! The direction of motion is known from consecutive recorded values (the platform goes home
//! between blocks; `platform_model::directions`). A re-homing with `t₀` at a leg's first pose
//! reading compares its home reading with its poses.
//!
//! **False alarms.** Every testable pattern is one test; with K of them, each is run at the
//! two-sided level `α/K` (Bonferroni), so the chance that a calibration whose readings carry only
//! the stated noise reports any pattern is at most α, the outlier test's
//! ([`crate::diagnosis::DiagnosisOptions::false_alarm_rate`], 0.001 by default). The many
//! change points of one leg are strongly correlated, so the test is conservative.
//!
//! **A pattern or an outlier?** One gross error in reading i gives `r ∝ (I − H) eᵢ`, whose
//! projection on any unit direction of the residual space is at most its projection on
//! `(I − H) eᵢ/‖…‖` (Cauchy–Schwarz): noise-free, no pattern's |z| exceeds the largest |w|. A
//! significant pattern is therefore reported as systematic only when its |z| exceeds the largest
//! normalised residual of one reading (it explains more of the residual than any single reading)
//! and its direction is not that reading's (|cos| < 0.95 between `u` and `(I − H) eᵢ`: the last
//! reading of a leg is also a "step" of one reading).

use nalgebra::{DMatrix, DVector};
use platform_model::{ClampedPair, Leg, LegSet, Measurements, directions};
use serde::Serialize;

use crate::diagnosis::{Diagnosis, ROUNDING_FLOOR_MM, SigmaSource, Suspect, threshold};
use crate::model::{LengthModel, Reading, SparseRow};
use crate::stage3::NormalEquations;

/// What a pattern looks like (and what usually causes it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Cause {
    /// One leg reads a constant more from a point of the session on: its encoder re-homed (or
    /// lost counts).
    Rehome,
    /// Every leg reads a constant more from a point of the session on: a temperature step, or the
    /// base or platform moved.
    CommonStep,
    /// One leg's readings are off in proportion to themselves: a counts-per-mm or screw-lead error.
    Scale,
    /// Readings depend on the direction of the leg's last motion: backlash.
    Backlash,
    /// Readings drift linearly in session order: thermal drift.
    Drift,
}

/// Where a pattern starts: the first reading it affects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Start {
    /// The pair block (file order, from 0).
    pub block: usize,
    /// Its clamped pair.
    pub pair: ClampedPair,
    /// The pose within the block, from 0.
    pub pose: usize,
}

impl std::fmt::Display for Start {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.pose == 0 {
            write!(f, "pair {}", self.pair)
        } else {
            write!(f, "pose {} of pair {}", self.pose + 1, self.pair)
        }
    }
}

/// A significant systematic pattern.
#[derive(Debug, Clone, PartialEq)]
pub struct Pattern {
    /// What it looks like.
    pub cause: Cause,
    /// The legs it affects (all six for the common patterns).
    pub legs: LegSet,
    /// Its estimated size ∇̂: mm for steps and backlash, a relative error for scale, mm per pose
    /// for drift (readings are `∇ g` more than the model says).
    pub size: f64,
    /// The standard deviation of the size, `σ/‖u‖`.
    pub size_std: f64,
    /// Where it starts (steps); `None` for the whole session.
    pub start: Option<Start>,
    /// Its test statistic z (or τ).
    pub statistic: f64,
    /// How many readings the pattern touches.
    pub readings: usize,
    /// Session poses (for drift: the largest t, to state the drift over the session).
    pub poses: usize,
    /// The RMS residual (mm) the fit would leave with the pattern modelled (to first order: the
    /// sum of squares less `(uᵀr)²/‖u‖²`).
    pub rms_after_mm: f64,
}

fn legs_phrase(legs: LegSet) -> String {
    if legs == LegSet::ALL {
        "every leg".to_string()
    } else if legs.len() == 1 {
        format!("leg {legs}")
    } else {
        format!("legs {legs}")
    }
}

fn more_or_less(x: f64) -> &'static str {
    if x >= 0.0 { "more" } else { "less" }
}

impl std::fmt::Display for Pattern {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let who = legs_phrase(self.legs);
        let (reads, drifts) = if self.legs.len() == 1 || self.legs == LegSet::ALL {
            ("reads", "drifts")
        } else {
            ("read", "drift")
        };
        let from = self
            .start
            .map_or("from the start".to_string(), |s| format!("from {s} on"));
        match self.cause {
            Cause::Rehome => write!(
                f,
                "{who} {reads} {:.3} mm {} {from}: an encoder re-homed?",
                self.size.abs(),
                more_or_less(self.size)
            ),
            Cause::CommonStep => write!(
                f,
                "{who} {reads} {:.3} mm {} {from}: a temperature step, or the base or platform moved?",
                self.size.abs(),
                more_or_less(self.size)
            ),
            Cause::Scale => write!(
                f,
                "{who} {reads} {:.4} % {} than its length implies, in proportion to the reading: a counts-per-mm or screw-lead error?",
                100.0 * self.size.abs(),
                more_or_less(self.size)
            ),
            Cause::Backlash => write!(
                f,
                "{who} {reads} {:.4} mm {} after extending than after retracting: backlash?",
                self.size.abs(),
                more_or_less(self.size)
            ),
            Cause::Drift => write!(
                f,
                "{who} {drifts} by {:+.3e} mm per pose ({:+.3} mm over the {} poses of the session): thermal drift?",
                self.size,
                self.size * self.poses as f64,
                self.poses
            ),
        }?;
        write!(
            f,
            " (±{:.2e}, statistic {:+.1})",
            self.size_std, self.statistic
        )
    }
}

/// The systematic tests that were applied, and what they found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Systematic {
    /// Patterns tested (K).
    pub tests: usize,
    /// |z| above which a pattern is significant: the two-sided `α/K` quantile of the w- or
    /// τ-test.
    pub threshold: f64,
    /// The family-wise false-alarm rate α.
    pub false_alarm_rate: f64,
    /// The significant patterns that no single reading explains, strongest first, the strongest
    /// of each cause and set of legs.
    pub patterns: Vec<Pattern>,
    /// Causes and legs of which some pattern could not be tested: the model absorbs it (share
    /// below 1e-8), so these data cannot show it. Pairs (1,k) recording lengths absorb a per-leg
    /// scale error entirely, for instance (`docs/method.md`, systematic faults).
    pub untestable: Vec<(Cause, LegSet)>,
}

impl Systematic {
    /// The strongest significant pattern, if any.
    pub fn strongest(&self) -> Option<&Pattern> {
        self.patterns.first()
    }
}

/// A pattern's share of itself that the model must leave for it to be tested (‖u‖²/‖g‖²): far
/// above the rounding of the projection (condition numbers ≤ 1e12 times 1e-16, squared scale
/// 1e-8 at most… the projection is refined once, see [`Projector::residual_part`]) and below any
/// pattern a session can tell apart.
const MIN_SHARE: f64 = 1e-8;

/// |cos| between a pattern's direction and the strongest single reading's above which the
/// pattern is that reading (an outlier), not a systematic fault.
const SAME_DIRECTION: f64 = 0.95;

/// Eigenvalues of the Schur complement below this times the largest are rank deficiency
/// (rounding of a symmetric eigen-decomposition is about 1e-16 of the largest; well-planned
/// sessions have condition numbers 1e5..1e8, see `ILL_CONDITIONED` in `calibrate`).
const RANK_CUT: f64 = 1e-14;

/// Projects patterns onto the residual space: `u = (I − H) g` through the block structure of
/// `JᵀJ` (the angles eliminated, as in [`crate::stage3::Covariance`]).
struct Projector<'a> {
    rows: &'a [SparseRow],
    ne: NormalEquations,
    /// (A − B D⁻¹ Bᵀ)⁺.
    pinv: DMatrix<f64>,
}

impl<'a> Projector<'a> {
    fn new(model: &LengthModel, rows: &'a [SparseRow]) -> Self {
        let ne = NormalEquations::assemble(model, rows, None);
        let (s, _) = ne.schur(0.0);
        let n = s.nrows();
        let eig = s.symmetric_eigen();
        let lmax = eig.eigenvalues.iter().fold(0.0f64, |m, v| m.max(*v));
        let mut pinv = DMatrix::zeros(n, n);
        for (k, l) in eig.eigenvalues.iter().enumerate() {
            if *l > RANK_CUT * lmax {
                let q = eig.eigenvectors.column(k);
                pinv += q * q.transpose() / *l;
            }
        }
        Projector { rows, ne, pinv }
    }

    /// `Jᵀ g`, split into its global and angle parts.
    fn jt(&self, g: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let mut w = DVector::zeros(self.ne.a.nrows());
        let mut t = DVector::zeros(self.ne.d.len());
        for (jr, gi) in self.rows.iter().zip(g.iter()) {
            for &(i, v) in jr.global() {
                w[i] += v * gi;
            }
            if let Some((p, v)) = jr.angle {
                t[p] += v * gi;
            }
        }
        (w, t)
    }

    /// `J δ` for the least-squares δ of `J δ ≈ g`.
    fn fit(&self, g: &DVector<f64>) -> DVector<f64> {
        let (w, t) = self.jt(g);
        let d = &self.ne.d;
        let dinv = |p: usize| if d[p] > 0.0 { 1.0 / d[p] } else { 0.0 };
        let mut rhs = w;
        for p in 0..t.len() {
            rhs.axpy(-t[p] * dinv(p), &self.ne.b.column(p), 1.0);
        }
        let dg = &self.pinv * rhs;
        let dt: Vec<f64> = (0..t.len())
            .map(|p| (t[p] - self.ne.b.column(p).dot(&dg)) * dinv(p))
            .collect();
        DVector::from_iterator(
            self.rows.len(),
            self.rows.iter().map(|jr| {
                let mut v: f64 = jr.global().iter().map(|&(i, x)| x * dg[i]).sum();
                if let Some((p, x)) = jr.angle {
                    v += x * dt[p];
                }
                v
            }),
        )
    }

    /// `(I − H) g`, refined once (the second pass removes what rounding left of the fit).
    fn residual_part(&self, g: &DVector<f64>) -> DVector<f64> {
        let mut u = g - self.fit(g);
        u -= self.fit(&u);
        u
    }
}

/// One candidate pattern.
struct Candidate {
    cause: Cause,
    legs: LegSet,
    start: Option<Start>,
    g: DVector<f64>,
}

/// Where each residual row sits: its leg, session index, block and pose.
#[derive(Clone, Copy)]
struct RowInfo {
    leg: Leg,
    t: usize,
    block: Option<usize>,
    pose: usize,
    used: bool,
}

fn row_info(model: &LengthModel) -> Vec<RowInfo> {
    let sizes = model.pair_sizes();
    let offsets: Vec<usize> = sizes
        .iter()
        .scan(1, |acc, n| {
            let start = *acc;
            *acc += n;
            Some(start)
        })
        .collect();
    model
        .readings()
        .iter()
        .enumerate()
        .map(|(row, r)| {
            let used = !model.is_excluded(row);
            match *r {
                Reading::Home { leg } => RowInfo {
                    leg,
                    t: 0,
                    block: None,
                    pose: 0,
                    used,
                },
                Reading::Pose { pair, pose, leg } => RowInfo {
                    leg,
                    t: offsets[pair] + pose,
                    block: Some(pair),
                    pose,
                    used,
                },
            }
        })
        .collect()
}

/// The candidate patterns of a session (module documentation).
fn candidates(model: &LengthModel, m: &Measurements, info: &[RowInfo]) -> Vec<Candidate> {
    let n = info.len();
    let mut out = Vec::new();
    let pattern = |f: &dyn Fn(&RowInfo) -> f64| -> DVector<f64> {
        DVector::from_iterator(n, info.iter().map(|i| if i.used { f(i) } else { 0.0 }))
    };
    let value = |i: &RowInfo| match i.block {
        None => m.home[i.leg.index()],
        Some(b) => m.pairs[b].poses[i.pose][i.leg.index()],
    };
    let dirs: Vec<_> = Leg::ALL.iter().map(|&l| directions(m, l)).collect();
    let direction = |i: &RowInfo| {
        let d = &dirs[i.leg.index()];
        match i.block {
            None => d.home,
            Some(b) => d.poses[b][i.pose],
        }
    };
    let start_of = |i: &RowInfo| {
        i.block.map(|b| Start {
            block: b,
            pair: model.pairs()[b],
            pose: i.pose,
        })
    };
    // change points: every pose reading's session index, per leg and for all legs
    let mut starts: Vec<&RowInfo> = info
        .iter()
        .filter(|i| i.used && i.block.is_some())
        .collect();
    starts.sort_by_key(|i| i.t);
    for leg in model.identified_legs().iter() {
        let set = LegSet::of(&[leg]);
        for s in starts.iter().filter(|i| i.leg == leg) {
            let t0 = s.t;
            out.push(Candidate {
                cause: Cause::Rehome,
                legs: set,
                start: start_of(s),
                g: pattern(&|i| f64::from(u8::from(i.leg == leg && i.t >= t0))),
            });
        }
        out.push(Candidate {
            cause: Cause::Scale,
            legs: set,
            start: None,
            g: pattern(&|i| if i.leg == leg { value(i) } else { 0.0 }),
        });
        out.push(Candidate {
            cause: Cause::Backlash,
            legs: set,
            start: None,
            g: pattern(&|i| {
                if i.leg == leg {
                    0.5 * direction(i)
                } else {
                    0.0
                }
            }),
        });
        out.push(Candidate {
            cause: Cause::Drift,
            legs: set,
            start: None,
            g: pattern(&|i| if i.leg == leg { i.t as f64 } else { 0.0 }),
        });
    }
    let mut last = None;
    for s in &starts {
        if last == Some(s.t) {
            continue;
        }
        last = Some(s.t);
        let t0 = s.t;
        out.push(Candidate {
            cause: Cause::CommonStep,
            legs: LegSet::ALL,
            start: start_of(s),
            g: pattern(&|i| f64::from(u8::from(i.t >= t0))),
        });
    }
    out.push(Candidate {
        cause: Cause::Backlash,
        legs: LegSet::ALL,
        start: None,
        g: pattern(&|i| 0.5 * direction(i)),
    });
    out.push(Candidate {
        cause: Cause::Drift,
        legs: LegSet::ALL,
        start: None,
        g: pattern(&|i| i.t as f64),
    });
    out
}

/// Runs the systematic tests on the fit at `x` of `model` (the session `m`), with σ as used by
/// the outlier test (given, or estimated) and its false-alarm rate; `diagnosis` is that fit's
/// outlier test, whose strongest reading a pattern must out-explain.
pub fn test(
    model: &LengthModel,
    m: &Measurements,
    x: &DVector<f64>,
    sigma: f64,
    diagnosis: &Diagnosis,
) -> Systematic {
    let alpha = diagnosis.outlier_test.false_alarm_rate;
    let rows = model.jacobian_rows(x);
    let r = model.residuals(x);
    let info = row_info(model);
    let projector = Projector::new(model, &rows);
    let sigma = sigma.max(ROUNDING_FLOOR_MM);
    let session_poses = info.iter().map(|i| i.t).max().unwrap_or(0);
    let ssr = r.norm_squared();
    let used = model.n_used().max(1) as f64;
    // the strongest single reading, as a direction of the residual space
    let worst = diagnosis.suspects.first().map(|s| {
        let mut e = DVector::zeros(info.len());
        e[s.row] = 1.0;
        let u = projector.residual_part(&e);
        let norm = u.norm();
        (s.normalized.abs(), u / norm.max(f64::MIN_POSITIVE))
    });
    let mut tested: Vec<(Candidate, DVector<f64>)> = Vec::new();
    let mut untestable: Vec<(Cause, LegSet)> = Vec::new();
    for c in candidates(model, m, &info) {
        let gn = c.g.norm_squared();
        if gn == 0.0 {
            continue;
        }
        let u = projector.residual_part(&c.g);
        if u.norm_squared() > MIN_SHARE * gn {
            tested.push((c, u));
        } else if !untestable.contains(&(c.cause, c.legs)) {
            untestable.push((c.cause, c.legs));
        }
    }
    let k = tested.len();
    let tau_dof = match diagnosis.outlier_test.sigma {
        SigmaSource::Given => None,
        SigmaSource::Estimated => Some(model.dof()),
    };
    let limit = threshold(alpha / k.max(1) as f64, tau_dof);
    let mut patterns: Vec<Pattern> = Vec::new();
    for (c, u) in &tested {
        let norm = u.norm();
        let z = u.dot(&r) / (sigma * norm);
        if z.is_nan() || z.abs() <= limit {
            continue;
        }
        if let Some((w, dir)) = &worst
            && (z.abs() <= *w || (u.dot(dir) / norm).abs() >= SAME_DIRECTION)
        {
            continue;
        }
        patterns.push(Pattern {
            cause: c.cause,
            legs: c.legs,
            size: -u.dot(&r) / (norm * norm),
            size_std: sigma / norm,
            start: c.start,
            statistic: z,
            readings: c.g.iter().filter(|v| **v != 0.0).count(),
            poses: session_poses,
            rms_after_mm: ((ssr - (u.dot(&r) / norm).powi(2)).max(0.0) / used).sqrt(),
        });
    }
    patterns.sort_by(|a, b| b.statistic.abs().total_cmp(&a.statistic.abs()));
    let mut seen: Vec<(Cause, LegSet)> = Vec::new();
    patterns.retain(|p| {
        let key = (p.cause, p.legs);
        let new = !seen.contains(&key);
        seen.push(key);
        new
    });
    Systematic {
        tests: k,
        threshold: limit,
        false_alarm_rate: alpha,
        patterns,
        untestable,
    }
}

/// What flagged readings share when they are not isolated ([`cluster`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cluster {
    /// All of one leg, all reading more (or all less) than the fit.
    Leg {
        /// The leg.
        leg: Leg,
        /// Whether they read more than the fit (residual model − measured negative).
        more: bool,
    },
    /// All in one pair block, all reading more (or all less) than the fit.
    Block {
        /// The block (file order, from 0).
        block: usize,
        /// Its clamped pair.
        pair: ClampedPair,
        /// Whether they read more than the fit.
        more: bool,
    },
}

impl Cluster {
    /// The faults such a cluster points to, as a phrase.
    pub fn cause(&self) -> &'static str {
        match self {
            Cluster::Leg { .. } => {
                "a re-homed encoder, a scale error, backlash or drift of that leg?"
            }
            Cluster::Block { .. } => {
                "the clamp, the platform or the temperature changed during that pair?"
            }
        }
    }
}

impl std::fmt::Display for Cluster {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sign = |more: bool| more_or_less(if more { 1.0 } else { -1.0 });
        match self {
            Cluster::Leg { leg, more } => {
                write!(f, "are of leg {leg} and read {} than the fit", sign(*more))
            }
            Cluster::Block { pair, more, .. } => write!(
                f,
                "are in the block of pair {pair} and read {} than the fit",
                sign(*more)
            ),
        }
    }
}

/// Whether readings (flagged as outliers, at least two) are not isolated: all of one leg, or all
/// in one pair block, and all of one sign. Two isolated outliers do this by chance with
/// probability about (1/6 + 1/blocks)/2; the answer is then a refusal that asks to re-measure,
/// never a wrong calibration.
pub fn cluster(readings: &[Suspect]) -> Option<Cluster> {
    let (first, rest) = readings.split_first()?;
    if rest.is_empty() {
        return None;
    }
    let more = first.residual_mm < 0.0;
    if readings.iter().any(|s| (s.residual_mm < 0.0) != more) {
        return None;
    }
    if rest.iter().all(|s| s.leg == first.leg) {
        return Some(Cluster::Leg {
            leg: first.leg,
            more,
        });
    }
    match (first.block, first.pair) {
        (Some(block), Some(pair)) if rest.iter().all(|s| s.block == Some(block)) => {
            Some(Cluster::Block { block, pair, more })
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests;
