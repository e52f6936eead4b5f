//! Typed errors and warnings of the calibration and of the experiment design.

use bezoutian::BezoutianError;
use platform_model::{ClampedPair, Leg, LegSet, ModelError, Num};

use crate::diagnosis::Suspect;
use crate::systematic::{Cluster, Pattern};
use serde::Serialize;
use thiserror::Error;

/// Why a calibration could not be carried out.
///
/// [`SolveError::is_invalid_input`] tells input that is wrong (the user must fix the file) from
/// valid input that has no solution.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SolveError {
    /// A pair has fewer than 4 poses.
    #[error(
        "pair {pair} has {got} poses, but at least 4 poses per pair are needed: with 3 the angles form a one-parameter family (the 4 equations of the pair give only 2 independent conditions on 3 angles), so the pair's attachment-point invariants are not determined"
    )]
    TooFewPoses {
        /// The pair.
        pair: ClampedPair,
        /// Number of poses given.
        got: usize,
    },
    /// Two blocks clamp the same two legs.
    #[error(
        "pair {pair} is given twice (the same two legs, in either order): one block per pair, with all its poses"
    )]
    DuplicatePair {
        /// The pair (as written in the second block).
        pair: ClampedPair,
    },
    /// Fewer pairs than the attachment points need.
    #[error(
        "{got} clamped pair(s) given; at least 3 are needed to identify the attachment points (the paper uses (1,2)..(1,5))"
    )]
    TooFewPairs {
        /// Number of pairs given.
        got: usize,
    },
    /// A leg that is free in too few pairs for its points to be determined.
    #[error("leg {leg} is free in only {pairs} pair(s); it must be free in at least 2")]
    LegRarelyFree {
        /// The leg.
        leg: Leg,
        /// In how many pairs it is free.
        pairs: usize,
    },
    /// The data of a pair are not those of a rotation about a fixed axis.
    #[error("pair {pair}: {reason}")]
    DegeneratePair {
        /// The pair.
        pair: ClampedPair,
        /// What is degenerate.
        reason: Degeneracy,
    },
    /// The elimination step failed numerically.
    #[error("pair {pair}: elimination failed: {source}")]
    Elimination {
        /// The pair.
        pair: ClampedPair,
        /// The polynomial library's error.
        #[source]
        source: BezoutianError,
    },
    /// No real candidate solution for a pair.
    #[error(
        "pair {pair}: no real solution of the elimination (the two candidate roots are complex: tan²(θ/2) = {tau_sq:.3e}); the noise is far too large for these poses, or the data are not from a Gough platform with legs {} and {} clamped",
        .pair.first(), .pair.second()
    )]
    NoRealCandidate {
        /// The pair.
        pair: ClampedPair,
        /// τ² of the root pair ±τ (negative).
        tau_sq: f64,
    },
    /// Every refinement diverged.
    #[error("no candidate calibration: every refinement diverged (non-finite residuals)")]
    Diverged,
    /// The best fit leaves a residual the data cannot come from.
    #[error(
        "no candidate calibration: the best fit leaves an RMS residual of {} mm (limit {} mm{}): {}{}{}",
        Num(*.rms), Num(*.limit),
        if .sigma_given.is_some() { ", ten times the σ given" } else { "" },
        blame(*.search, .sigma_given.is_some(), *.nominal_error_mm),
        suspects_suffix(.suspects), warnings_suffix(.warnings)
    )]
    NoFit {
        /// RMS residual of the best fit (mm).
        rms: f64,
        /// The limit (mm).
        limit: f64,
        /// The σ given (mm), if one was: the limit is then 10σ.
        sigma_given: Option<f64>,
        /// Whether the starts covered every configuration (then the data are to blame) or came
        /// from the nominal alone (then the search may be).
        search: Search,
        /// The nominal's stated error (mm per coordinate) the search assumed.
        nominal_error_mm: f64,
        /// The readings the best fit agrees with least, worst first.
        suspects: Vec<Suspect>,
        /// What went wrong on the way, if anything.
        warnings: Vec<Warning>,
    },
    /// The residual contradicts the σ given (χ² test).
    #[error(
        "the residual contradicts the noise given: the RMS residual is {} times σ = {} mm (χ² = {} with {dof} degrees of freedom, limit {} at a false-alarm rate of {}){}; the noise is larger than stated, or some readings are wrong",
        Num(*.ratio), Num(*.sigma), Num(*.statistic), Num(*.limit), Num(*.alpha), suspects_suffix(.suspects)
    )]
    NoiseContradicted {
        /// σ given (mm).
        sigma: f64,
        /// RMS residual over σ.
        ratio: f64,
        /// SSR/σ².
        statistic: f64,
        /// Degrees of freedom.
        dof: usize,
        /// The χ² quantile exceeded.
        limit: f64,
        /// The false-alarm rate of the test.
        alpha: f64,
        /// The readings with the largest normalised residuals, worst first.
        suspects: Vec<Suspect>,
    },
    /// Some readings disagree with all the others beyond what the noise explains.
    #[error(
        "{} reading(s) disagree with the others beyond the noise (normalised residual above {:.2}, a false-alarm rate of {} per calibration): {}; re-measure them, or reject them as outliers",
        .outliers.len(), .threshold, Num(*.alpha), list(.outliers)
    )]
    Outliers {
        /// The flagged readings, worst first.
        outliers: Vec<Suspect>,
        /// The threshold of the normalised residual.
        threshold: f64,
        /// The false-alarm rate.
        alpha: f64,
    },
    /// The residuals of the best fit carry a systematic pattern (a re-homed encoder, a scale
    /// error, backlash, drift) that the model does not: [`crate::systematic`].
    #[error(
        "the readings carry a systematic fault that the model does not: {pattern} (significant at a false-alarm rate of {} per calibration: |statistic| above {:.2} over {tests} patterns tested){}; re-measure the pairs it affects (rejecting readings as outliers would hide it, not remove it)",
        Num(*.alpha), .threshold, patterns_suffix(.others)
    )]
    Systematic {
        /// The strongest pattern: its cause, leg(s), size and where it starts.
        pattern: Box<Pattern>,
        /// The other significant patterns (other causes or legs), strongest first.
        others: Vec<Pattern>,
        /// |statistic| above which a pattern is significant.
        threshold: f64,
        /// The family-wise false-alarm rate.
        alpha: f64,
        /// Patterns tested.
        tests: usize,
    },
    /// The readings flagged as outliers are not isolated: they share one leg, or one pair block,
    /// and one sign, as a systematic fault's would.
    #[error(
        "{} readings disagree with the others beyond the noise (normalised residual above {:.2}, a false-alarm rate of {} per calibration), but they are not isolated: all {}: {}; a systematic fault ({}), which rejecting them as outliers would hide, not remove: re-measure",
        .outliers.len(), .threshold, Num(*.alpha), .cluster, list(.outliers), .cluster.cause()
    )]
    ClusteredOutliers {
        /// The readings, worst first (with `--reject-outliers`: those rejected, in order, and the
        /// next one).
        outliers: Vec<Suspect>,
        /// What they share.
        cluster: Cluster,
        /// The threshold of the normalised residual.
        threshold: f64,
        /// The false-alarm rate.
        alpha: f64,
    },
    /// The best fit is implausibly far from the nominal.
    #[error(
        "the best fit is {} mm (RMS over the points, after rigid alignment) from the nominal, more than {} mm: it is not a plausible calibration of this robot (wrong nominal, or a nominal far rougher than stated: give its error)",
        Num(*.rms_mm), Num(*.limit_mm)
    )]
    FarFromNominal {
        /// RMS point distance to the nominal after alignment (mm).
        rms_mm: f64,
        /// The limit (mm).
        limit_mm: f64,
    },
    /// The recorded values are not on the nominal's scale.
    #[error(
        "the home {what} are {} times the nominal's (median {} vs {} mm){}",
        Num(*.ratio), Num(*.measured_mm), Num(*.nominal_mm), unit_hint(*.factor, *.looks_like_readings)
    )]
    UnitMismatch {
        /// "lengths" or "lengths (readings plus the nominal's offsets)".
        what: &'static str,
        /// Median measured home length (mm).
        measured_mm: f64,
        /// Median nominal home length (mm).
        nominal_mm: f64,
        /// Their ratio.
        ratio: f64,
        /// The unit conversion the ratio looks like, and its name.
        factor: Option<(f64, &'static str)>,
        /// Whether the values plus the nominal's offsets match the nominal (the file holds
        /// readings but does not say `quantity = "reading"`).
        looks_like_readings: bool,
    },
    /// One leg's home length is far from the nominal's.
    #[error(
        "the home length of leg {leg} is {} mm but the nominal's is {} mm: not a leg of this robot (wrong nominal, or legs in the wrong order?)",
        Num(*.measured_mm), Num(*.nominal_mm)
    )]
    ImplausibleHome {
        /// The leg.
        leg: Leg,
        /// Measured (mm; readings plus the nominal's offset).
        measured_mm: f64,
        /// Nominal (mm).
        nominal_mm: f64,
    },
    /// A recorded length is outside the nominal's stroke.
    #[error(
        "{} leg {leg} is {} mm, outside the nominal's stroke {}..{} mm (by more than {} mm): the robot cannot have recorded it (wrong units, wrong nominal or stroke, or a wrong reading)",
        match (.pair, .pose) { (Some(p), Some(i)) => format!("at pose {} of pair {p},", i + 1), _ => "at home,".to_string() },
        Num(*.length_mm), Num(*.min_mm), Num(*.max_mm), Num(*.margin_mm)
    )]
    OutsideStroke {
        /// The pair (`None` for home).
        pair: Option<ClampedPair>,
        /// Pose index within the pair block, from 0 (`None` for home).
        pose: Option<usize>,
        /// The leg.
        leg: Leg,
        /// The length (mm; readings plus the nominal's offset).
        length_mm: f64,
        /// Stroke minimum (mm).
        min_mm: f64,
        /// Stroke maximum (mm).
        max_mm: f64,
        /// Margin allowed for the nominal's error (mm).
        margin_mm: f64,
    },
    /// The data do not determine the robot usefully.
    #[error(
        "no candidate calibration: the data do not determine the robot usefully: the predicted RMS error of the attachment points is {predicted:.3} mm (limit {} mm) at σ = {sigma:.2e} mm; {}",
        Num(*.limit),
        if *.sigma_overstated {
            "but the residual is far below that σ (χ² test): the σ given looks overstated; give the sensors' real σ, or none to estimate it from the residual"
        } else {
            "the pose angles are probably too small (the error grows roughly like 1/θ⁴): spread the poses wider (see `gough-calib plan`)"
        }
    )]
    Unusable {
        /// Predicted RMS standard deviation of the identified points (mm).
        predicted: f64,
        /// The limit (mm).
        limit: f64,
        /// σ of one measurement (mm).
        sigma: f64,
        /// Whether σ was given and the residual is far below it (the χ² test's lower limit): then
        /// the σ, not the poses, is the likely cause.
        sigma_overstated: bool,
    },
    /// The nominal geometry cannot serve as a start.
    #[error("nominal geometry: {0}")]
    Nominal(#[source] ModelError),
}

/// Where the starts of stage 3 came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Search {
    /// Stages 1–2 solved globally (every exact solution of the pairs' invariants, whatever the
    /// nominal, docs/method.md §3): a fit that leaves too large a residual says the data are wrong.
    Global,
    /// The starts came from the nominal alone (stages 1–2 did not apply, or found no start): an
    /// exact fit far from the nominal can be missed, so the search may be to blame.
    #[default]
    FromNominal,
}

/// Whom a residual that is too large blames.
fn blame(search: Search, sigma_given: bool, nominal_error_mm: f64) -> String {
    match (search, sigma_given) {
        (Search::Global, true) => "the noise is far larger than stated, or the data are not those of this robot under the clamped-pair protocol".into(),
        (Search::Global, false) => "the data are not those of this robot under the clamped-pair protocol, or the noise is far too large".into(),
        (Search::FromNominal, _) => format!(
            "no start reached an exact fit, and the starts came from the nominal alone (stages 1-2 need three pairs clamping leg 1, four with readings): the nominal may be too far (±{} mm per coordinate is assumed, --nominal-error), or the data are not those of this robot under the clamped-pair protocol{}",
            Num(nominal_error_mm),
            if sigma_given { ", or the noise is far larger than stated" } else { ", or the noise is far too large" }
        ),
    }
}

fn list(s: &[Suspect]) -> String {
    let v: Vec<String> = s.iter().take(MAX_NAMED).map(|s| s.to_string()).collect();
    let more = s.len().saturating_sub(MAX_NAMED);
    if more > 0 {
        format!("{} and {more} more", v.join("; "))
    } else {
        v.join("; ")
    }
}

/// Readings named in a message at most.
const MAX_NAMED: usize = 3;

fn suspects_suffix(s: &[Suspect]) -> String {
    if s.is_empty() {
        String::new()
    } else {
        format!("; the readings it agrees with least: {}", list(s))
    }
}

fn patterns_suffix(p: &[Pattern]) -> String {
    if p.is_empty() {
        return String::new();
    }
    let v: Vec<String> = p.iter().take(MAX_NAMED).map(|p| p.to_string()).collect();
    let more = p.len().saturating_sub(MAX_NAMED);
    let more = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    format!("; also: {}{more}", v.join("; "))
}

fn unit_hint(factor: Option<(f64, &'static str)>, readings: bool) -> String {
    if readings {
        return ": the file looks like it holds sensor readings; say so with quantity = \"reading\"".into();
    }
    match factor {
        Some((_, name)) => format!(": the file looks like it is in {name}, not mm"),
        None => ": not this robot's lengths (wrong nominal, or wrong units)".into(),
    }
}

fn warnings_suffix(w: &[Warning]) -> String {
    if w.is_empty() {
        String::new()
    } else {
        let v: Vec<String> = w.iter().map(|w| w.to_string()).collect();
        format!(" ({})", v.join("; "))
    }
}

impl SolveError {
    /// Whether the input itself is invalid (exit 2), rather than valid without a solution (exit 1).
    pub fn is_invalid_input(&self) -> bool {
        matches!(
            self,
            SolveError::TooFewPoses { .. }
                | SolveError::DuplicatePair { .. }
                | SolveError::TooFewPairs { .. }
                | SolveError::LegRarelyFree { .. }
                | SolveError::Nominal(_)
                | SolveError::UnitMismatch { .. }
                | SolveError::ImplausibleHome { .. }
                | SolveError::OutsideStroke { .. }
        )
    }
}

/// What is degenerate about a pair's data.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Degeneracy {
    /// The length changes do not have rank 2.
    #[error(
        "the length changes have rank {rank} instead of 2 (singular values {singular_values:?}): the poses do not turn the platform, or all free legs move alike"
    )]
    RankBelowTwo {
        /// The numerical rank.
        rank: usize,
        /// The singular values of D.
        singular_values: Vec<f64>,
    },
    /// No pair of pivot poses divides well.
    #[error("no well-conditioned choice of pivot poses (two poses are at the same angle)")]
    PivotPoses,
    /// The elimination polynomial is identically zero.
    #[error("the elimination polynomial vanishes identically: the two curves share a component")]
    VanishingPolynomial,
    /// A singular value decomposition did not converge.
    #[error("a singular value decomposition did not converge")]
    Svd,
    /// The closed-form circle fit is singular.
    #[error("the circle fit is singular (S not invertible)")]
    CircleFitSingular,
    /// The closed-form circle fit cannot be scaled.
    #[error("the circle fit cannot be scaled (gᵀS⁻¹g = 0)")]
    CircleFitScale,
    /// The closed-form circle fit has no real solution.
    #[error("no real solution of the circle fit (S − g gᵀ is not positive)")]
    CircleFitNotPositive,
    /// A line of the four-line problem is degenerate (a leg's readings change like their squares).
    #[error(
        "the readings of the free leg in column {column} do not define a line (d⁰ ∥ Δq): the four-line problem is degenerate"
    )]
    DegenerateLine {
        /// Column (0..3) of the free leg.
        column: usize,
    },
    /// Infinitely many planes meet the four lines.
    #[error(
        "infinitely many planes meet the four lines of the readings: the offsets of this pair are not determined (poses too alike?)"
    )]
    PlaneFamily,
    /// A real plane meets some line only at infinity.
    #[error(
        "a plane of the four-line problem meets a leg's line only at infinity: its offset is undetermined"
    )]
    PlaneAtInfinity,
    /// The angles found do not determine X and Y.
    #[error("the fitted angles do not determine X and Y")]
    AnglesUndetermined,
}

/// Something the user should know about a calibration that nevertheless succeeded (or about why it
/// did not).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Warning {
    /// A scale error on these legs would be absorbed into the calibrated geometry without a
    /// trace in the residuals (pairs (1,k) recording lengths: a leg's scale is one with its
    /// geometry), so the systematic-fault tests cannot catch it.
    #[error(
        "these data cannot test the scale (counts per mm) of leg(s) {legs}: a scale error there would be absorbed into the calibrated geometry without a trace in the residuals (check the encoders' scale independently, or record sensor readings with pairs that move every leg, which test it)"
    )]
    UntestableScale {
        /// The legs.
        legs: LegSet,
    },
    /// Stage 1 failed for a pair: the algebraic start is skipped, stage 3 runs from the nominal.
    #[error("stage 1 failed, falling back to stage 3 from the nominal: {0}")]
    Stage1Failed(Box<SolveError>),
    /// Stage 1 failed for a pair that does not clamp leg 1: its angles are fitted to each start.
    #[error("stage 1 failed for a pair without leg 1, its angles are fitted to each start: {0}")]
    Stage1FailedPair(Box<SolveError>),
    /// Some pair has no real stage-1 candidate.
    #[error("{0}")]
    NoRealCandidate(Box<SolveError>),
    /// Stage 2 is rank-deficient on every branch.
    #[error(
        "stage 2 is rank-deficient (coplanar or symmetric platform joints make the X equations dependent): its start is unreliable; stage 3 from the nominal also runs"
    )]
    Stage2RankDeficient,
    /// An exact-fit alternative is not far beyond the nominal's stated accuracy: the nominal may
    /// not tell it from the best.
    #[error(
        "the exact-fit alternative at rank {} is only {} mm (RMS over the points) from the nominal, the best {} mm: with a nominal within ±{} mm per coordinate the choice between them is not safe; check the calibrated robot against an independent measurement",
        .position + 1, Num(*.distance_mm), Num(*.best_mm), Num(*.nominal_error_mm)
    )]
    CloseAlternative {
        /// Its rank position (0 = best).
        position: usize,
        /// Its RMS distance to the nominal (mm).
        distance_mm: f64,
        /// The best's RMS distance to the nominal (mm).
        best_mm: f64,
        /// The nominal's stated error (mm).
        nominal_error_mm: f64,
    },
    /// The data barely determine some combination of the parameters.
    #[error(
        "the data barely determine some combination of the parameters (condition number {} of the information matrix, against 1e5..1e8 for a well-planned session): the standard deviations are unreliable and the estimate may be far off along that combination; widen the pose angles or add pairs (see `gough-calib plan`)",
        Num(*.condition)
    )]
    IllConditioned {
        /// Condition number of the Schur complement of the global block.
        condition: f64,
    },
    /// The best fit is far from the nominal, though within the refusal limit: a nominal of
    /// another robot, another leg numbering or other frames looks like this.
    #[error(
        "the best fit is {} mm (RMS over the points, aligned) from the nominal, more than three times the error it is said to have (±{} mm per coordinate, --nominal-error): check that the nominal is this robot, with the same leg numbering"
        , Num(*.distance_mm), Num(*.nominal_error_mm)
    )]
    FarFromNominal {
        /// RMS distance per point of the best fit to the nominal (mm).
        distance_mm: f64,
        /// The nominal's stated error (mm per coordinate).
        nominal_error_mm: f64,
    },
    /// The calibration is predicted to be no more accurate than the nominal is said to be.
    #[error(
        "the predicted RMS error of the attachment points ({} mm) is not below the nominal's stated error ({} mm per point, from ±{} mm per coordinate): this calibration may be no better than the nominal; spread the poses wider or lower the noise (see `gough-calib plan`)"
        , Num(*.predicted_mm), Num(*.nominal_point_mm), Num(*.nominal_error_mm)
    )]
    NoBetterThanNominal {
        /// Predicted RMS standard deviation of the identified points (mm).
        predicted_mm: f64,
        /// The nominal's stated error per point, √3·e (mm).
        nominal_point_mm: f64,
        /// The nominal's stated error per coordinate, e (mm).
        nominal_error_mm: f64,
    },
    /// The algebraic stages need pairs (1,k); with other pairs only stage 3 from the nominal runs.
    #[error("some pairs do not clamp leg 1: stages 1-2 skipped, stage 3 from the nominal only")]
    AlgebraicStagesSkipped,
}

/// Why an experiment could not be planned.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// Fewer than 4 poses per pair requested.
    #[error("{requested} poses per pair requested: at least 4 are needed")]
    TooFewPoses {
        /// Poses per pair requested.
        requested: usize,
    },
    /// A noise amplitude that is not a positive number.
    #[error(
        "noise amplitude must be > 0, got {}",
        Num(*.value)
    )]
    Noise {
        /// The value given.
        value: f64,
    },
    /// The nominal geometry (or its stroke) is unusable.
    #[error("nominal geometry: {0}")]
    Nominal(#[source] ModelError),
    /// A pair cannot turn far enough within the stroke.
    #[error(
        "pair {pair} can only turn {lo_deg:.1}°..{hi_deg:.1}° within the stroke{}{}{}: too little for {poses} distinct poses at least {separation_deg}° from home and from each other",
        if *.stroke_margin_mm > 0.0 {
            format!(" less {} mm at each end (for the nominal's error, --nominal-error)", Num(*.stroke_margin_mm))
        } else {
            String::new()
        },
        match .max_angle_deg {
            Some(a) => format!(", and the angle limit (--max-angle) keeps it within ±{}°", Num(*a)),
            None => String::new(),
        },
        match .driven {
            Some((leg, l, h)) => format!(
                "; driving leg {leg}, the free leg that goes furthest, covers only {l:.1}°..{h:.1}° while keeping {} mm from the ends of its travel and away from its turning points",
                Num(*.travel_margin_mm)
            ),
            None => format!(
                "; no free leg can drive it from home while keeping {} mm from the ends of its travel",
                Num(*.travel_margin_mm)
            ),
        }
    )]
    PairCannotTurn {
        /// The pair.
        pair: ClampedPair,
        /// Lower end of the reachable interval (degrees).
        lo_deg: f64,
        /// Upper end (degrees).
        hi_deg: f64,
        /// Poses requested.
        poses: usize,
        /// The angle cap, when it is narrower than the reachable interval (degrees).
        max_angle_deg: Option<f64>,
        /// How far inside the stroke ends every leg was kept (mm).
        stroke_margin_mm: f64,
        /// The best leg to drive and the interval it covers (degrees), if any.
        driven: Option<(Leg, f64, f64)>,
        /// How far from the ends of the driven leg's travel it was kept (mm).
        travel_margin_mm: f64,
        /// Smallest angle from home and between poses (degrees).
        separation_deg: f64,
    },
    /// The pairs would be refused by the calibration.
    #[error("{0}")]
    Pairs(#[source] SolveError),
    /// A nominal error that is not a number ≥ 0.
    #[error(
        "nominal error must be a number of mm >= 0, got {}",
        Num(*.value)
    )]
    NominalError {
        /// The value given.
        value: f64,
    },
    /// No plan runs on every robot within the nominal's error.
    #[error(
        "no plan runs on every robot within {} mm of the nominal, even with wider margins ({failure}); widen the stroke, or give a smaller nominal error if the robot is known better",
        Num(*.nominal_error)
    )]
    NotExecutable {
        /// The nominal error (mm).
        nominal_error: f64,
        /// What failed on one of those robots.
        failure: String,
    },
}
