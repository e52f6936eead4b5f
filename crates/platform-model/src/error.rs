//! Typed errors of the platform model and of its file formats.
//!
//! [`ModelError`] says what is wrong; for a file, [`ModelError::InvalidKey`] names the key
//! (`pair[2].poses[0][3]`) and carries a [`KeyProblem`], so that a program (or a test) can match on
//! what went wrong and a person reads one sentence naming the key and the problem. Legs are
//! numbered 1..6 in every message, as users number them.

use thiserror::Error;

use crate::leg::Leg;
use crate::num::Num;
use crate::pair::ClampedPair;

/// Everything that can be wrong with a geometry, a pose request, a protocol or a file.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A number that must be finite is NaN or infinite.
    #[error(
        "{what} is not a finite number ({})",
        Num(*.value)
    )]
    NonFinite {
        /// Which quantity (e.g. `base[2][0]`).
        what: String,
        /// The offending value.
        value: f64,
    },
    /// Two base attachment points are the same point.
    #[error("base points of legs {first} and {second} coincide (distance {distance:.3e} mm)")]
    CoincidentBase {
        /// First leg.
        first: Leg,
        /// Second leg.
        second: Leg,
        /// Their distance.
        distance: f64,
    },
    /// Two platform attachment points are the same point.
    #[error("platform points of legs {first} and {second} coincide (distance {distance:.3e} mm)")]
    CoincidentPlatform {
        /// First leg.
        first: Leg,
        /// Second leg.
        second: Leg,
        /// Their distance.
        distance: f64,
    },
    /// A leg has (nearly) zero length at the home pose.
    #[error("leg {leg} has zero length at the home pose ({length:.3e} mm)")]
    ZeroLengthLeg {
        /// The leg.
        leg: Leg,
        /// Its home length.
        length: f64,
    },
    /// The home rotation matrix is not orthonormal with determinant +1.
    #[error("home rotation is not a rotation matrix (|RᵀR − I| = {deviation:.3e}, det = {det:.6})")]
    NotARotation {
        /// Frobenius norm of RᵀR − I.
        deviation: f64,
        /// Determinant.
        det: f64,
    },
    /// Platform points 1, 2, 3 do not define the home frame.
    #[error(
        "platform points of legs 1, 2 and 3 are (nearly) collinear: the home frame (origin b1, x towards b2, b3 in the xy-plane) is undefined"
    )]
    DegenerateHomeFrame,
    /// A leg number outside 1..6.
    #[error("leg number {leg} is outside 1..6")]
    LegOutOfRange {
        /// The number given.
        leg: i64,
    },
    /// A pair clamps the same leg twice.
    #[error("pair clamps leg {leg} twice")]
    SameLegTwice {
        /// The leg.
        leg: Leg,
    },
    /// A leg that must be free is one of the clamped legs.
    #[error("leg {leg} is clamped in pair {pair} and cannot be driven")]
    DrivenLegClamped {
        /// Driven leg.
        leg: Leg,
        /// The pair.
        pair: ClampedPair,
    },
    /// A commanded driven-leg length is out of reach of the one-degree-of-freedom motion.
    #[error(
        "leg {leg} cannot reach {} mm while legs {} and {} are clamped (reachable {min:.4}..{max:.4} mm)",
        Num(*.length), .pair.first(), .pair.second()
    )]
    Unreachable {
        /// Driven leg.
        leg: Leg,
        /// Commanded length.
        length: f64,
        /// The clamped pair.
        pair: ClampedPair,
        /// Smallest length of that leg over a full turn.
        min: f64,
        /// Largest length of that leg over a full turn.
        max: f64,
    },
    /// The home pose violates the stroke limits.
    #[error(
        "leg {leg} is {length:.4} mm at home, outside the stroke {}..{} mm",
        Num(*.min), Num(*.max)
    )]
    HomeOutsideStroke {
        /// The leg.
        leg: Leg,
        /// Home length.
        length: f64,
        /// Stroke minimum.
        min: f64,
        /// Stroke maximum.
        max: f64,
    },
    /// A stroke that is not `0 <= min < max`.
    #[error(
        "stroke must be 0 <= min < max, got [{}, {}]",
        Num(*.min), Num(*.max)
    )]
    InvalidStroke {
        /// Given minimum.
        min: f64,
        /// Given maximum.
        max: f64,
    },
    /// An offset so large it must be a unit mistake.
    #[error(
        "absurd offset {} mm for leg {leg} (more than {} mm): offsets are in millimetres",
        Num(*.offset), Num(*.max)
    )]
    AbsurdOffset {
        /// The leg.
        leg: Leg,
        /// The offset given.
        offset: f64,
        /// The largest accepted magnitude.
        max: f64,
    },
    /// Readings were asked of a robot that has no offsets.
    #[error(
        "robot `{robot}` has no `offsets`: readings (length = offset + reading) need the offset of every leg"
    )]
    NoOffsets {
        /// The robot's name.
        robot: String,
    },
    /// Simulation noise that is not a finite number in [0, max] mm.
    #[error(
        "noise parameter {} mm is not a finite number in [0, {}] mm",
        Num(*.value), Num(*.max)
    )]
    AbsurdNoise {
        /// The amplitude or σ given.
        value: f64,
        /// The largest accepted value.
        max: f64,
    },
    /// A file could not be read.
    #[error("cannot read {path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The operating-system message.
        message: String,
    },
    /// A file is not valid TOML, or a value has the wrong type.
    #[error("not valid TOML: {message}")]
    Syntax {
        /// The parser's message (it names line and column).
        message: String,
        /// The 1-based line of the problem, when the parser says where it is.
        line: Option<usize>,
    },
    /// A key has a value that is well-typed but invalid.
    #[error("key `{key}`: {problem}")]
    InvalidKey {
        /// Path of the key, e.g. `pair[2].poses[0][3]`.
        key: String,
        /// What is wrong.
        #[source]
        problem: KeyProblem,
    },
    /// A required key is missing.
    #[error("missing key `{key}`{}", hint_suffix(.hint))]
    MissingKey {
        /// Path of the key, e.g. `pair[0].angles` (only the path: never prose).
        key: String,
        /// What the key is for or what to write instead, if there is more to say than its name
        /// (e.g. "give the pose angles in degrees, or `driven` and `lengths`").
        hint: Option<&'static str>,
    },
    /// A required key is missing, and a key of that name stands elsewhere in the file (typically
    /// below a table header that captured it: every key after `[name]` belongs to that table).
    #[error(
        "missing key `{key}`; the file has `{found}`: a table header above it (`[...]`) makes it part of that table; move it above the first table header or into the right one"
    )]
    MisplacedKey {
        /// Path of the missing key.
        key: String,
        /// Path of the key of the same name that was found.
        found: String,
    },
    /// The file is of another kind than expected (a measurement file given as a robot, ...).
    #[error("this is not a {expected} file: it looks like a {found} file ({why})")]
    WrongKind {
        /// The kind of file expected (`robot`, `measurement`, `protocol`).
        expected: &'static str,
        /// The kind it looks like.
        found: &'static str,
        /// The keys that tell.
        why: &'static str,
    },
    /// A simulated universal joint whose leg lies along its first axis: the joint is at its
    /// singularity and the second axis is undefined (`faults.ujoint`).
    #[error(
        "the {end} universal joint of leg {leg} is at its singularity at {at}: the leg is {degrees:.3e}° from the joint's first axis"
    )]
    UJointSingular {
        /// The leg.
        leg: Leg,
        /// `base` or `platform`.
        end: &'static str,
        /// Where in the session (`home`, or `pair[b].angles[i]`).
        at: String,
        /// Angle between the leg and the first axis (degrees).
        degrees: f64,
    },
    /// The static equilibrium of the six legs under the simulated load has no unique solution
    /// (the pose is at or near a singularity of the platform): `faults.load`.
    #[error(
        "the legs cannot carry the load at {at}: the static equilibrium is singular there (condition number {condition:.3e})"
    )]
    SingularStatics {
        /// Where in the session (`home`, or `pair[b].angles[i]`).
        at: String,
        /// Condition number of the 6×6 statics matrix.
        condition: f64,
    },
    /// Unknown built-in robot name.
    #[error("unknown built-in robot `{name}` (known: {known})")]
    UnknownBuiltin {
        /// Requested name.
        name: String,
        /// Comma-separated list of known names.
        known: String,
    },
}

fn hint_suffix(hint: &Option<&'static str>) -> String {
    hint.map(|h| format!(": {h}")).unwrap_or_default()
}

/// What is wrong with the value of a key.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum KeyProblem {
    /// A number that must be finite is not.
    #[error(
        "not a finite number ({})",
        Num(*.value)
    )]
    NotFinite {
        /// The value.
        value: f64,
    },
    /// A length that must be finite is not.
    #[error(
        "length is not a finite number ({})",
        Num(*.value)
    )]
    LengthNotFinite {
        /// The value.
        value: f64,
    },
    /// A length that must be positive is not.
    #[error(
        "length must be positive, got {} mm",
        Num(*.value)
    )]
    LengthNotPositive {
        /// The value.
        value: f64,
    },
    /// A recorded length that is not positive: perhaps sensor readings in a file that does not
    /// say so.
    #[error(
        "length must be positive, got {} mm (if the file holds sensor readings, which may be zero or negative, say so with quantity = \"reading\")",
        Num(*.value)
    )]
    RecordedLengthNotPositive {
        /// The value.
        value: f64,
    },
    /// A length beyond any hexapod: a unit mistake.
    #[error(
        "absurd length {} mm (more than {} mm): lengths are in millimetres",
        Num(*.value), Num(*.max)
    )]
    LengthTooLarge {
        /// The value.
        value: f64,
        /// The largest accepted length.
        max: f64,
    },
    /// A list has the wrong number of entries.
    #[error("expected {expected} {what}, got {got}")]
    WrongCount {
        /// How many are needed.
        expected: usize,
        /// How many were given.
        got: usize,
        /// Of what (e.g. "points (one per leg)").
        what: &'static str,
    },
    /// A point that does not have 3 coordinates.
    #[error("a point has 3 coordinates, got {got}")]
    PointSize {
        /// How many were given.
        got: usize,
    },
    /// A pair that does not clamp exactly 2 legs.
    #[error("a pair clamps 2 legs, got {got}")]
    PairSize {
        /// How many were given.
        got: usize,
    },
    /// Units other than millimetres.
    #[error("unknown units \"{units}\": only \"mm\" is supported (convert lengths to millimetres)")]
    UnknownUnits {
        /// The units given.
        units: String,
    },
    /// An empty list where entries are needed.
    #[error("no {what}")]
    Empty {
        /// What is missing (e.g. "poses").
        what: &'static str,
    },
    /// A leg number outside 1..6.
    #[error("leg number {leg} is outside 1..6")]
    LegOutOfRange {
        /// The number given.
        leg: i64,
    },
    /// The driven leg is one of the clamped legs.
    #[error("leg {leg} is clamped in this pair and cannot be driven")]
    DrivenLegClamped {
        /// The leg.
        leg: Leg,
    },
    /// A clamped leg's recorded value drifted from its home value.
    #[error(
        "clamped leg {leg} reads {} mm but {} mm at home: the clamp slipped ({slip:.4} mm > tolerance {} mm)",
        Num(*.value), Num(*.home), Num(*.tolerance)
    )]
    ClampSlipped {
        /// The clamped leg.
        leg: Leg,
        /// Its recorded value at this pose.
        value: f64,
        /// Its home value.
        home: f64,
        /// |value − home|.
        slip: f64,
        /// The accepted drift.
        tolerance: f64,
    },
    /// A pose whose free legs repeat their home values.
    #[error(
        "pose repeats the home lengths: a measurement pose must turn the platform away from home"
    )]
    PoseRepeatsHome,
    /// A pose identical to an earlier one of its pair.
    #[error("pose is identical to pose {other} of this pair: each pose must be a different angle")]
    PoseRepeatsPose {
        /// Index of the earlier pose (0-based, as in the key path).
        other: usize,
    },
    /// A protocol angle outside [−180°, 180°] or not finite.
    #[error(
        "angle must be finite degrees in [-180, 180], got {}",
        Num(*.degrees)
    )]
    AngleOutOfRange {
        /// The value given.
        degrees: f64,
    },
    /// A protocol angle that is (nearly) the home pose.
    #[error(
        "angle {}° is within {}° of 0: that pose is the home pose, and a measurement pose must turn the platform away from home",
        Num(*.degrees), Num(*.tolerance)
    )]
    AngleAtHome {
        /// The angle as written (degrees).
        degrees: f64,
        /// The separation below which a pose is home (degrees).
        tolerance: f64,
    },
    /// A protocol angle that repeats an earlier angle of its pair.
    #[error(
        "angle {}° is the same pose as {other_key} = {}° (within {}°, modulo 360°): each pose of a pair must be a different angle",
        Num(*.degrees), Num(*.other_degrees), Num(*.tolerance)
    )]
    AngleRepeats {
        /// The angle as written (degrees).
        degrees: f64,
        /// Key of the earlier angle.
        other_key: String,
        /// The earlier angle as written (degrees).
        other_degrees: f64,
        /// The separation below which two poses are the same (degrees).
        tolerance: f64,
    },
    /// A simulated pose that is (nearly) the home pose.
    #[error(
        "{pose}, within {}° of the home pose: a measurement pose must turn the platform away from home",
        Num(*.tolerance)
    )]
    PoseAtHome {
        /// The pose.
        pose: PoseSpec,
        /// The separation below which a pose is home (degrees).
        tolerance: f64,
    },
    /// A simulated pose that repeats an earlier pose of its pair.
    #[error(
        "{pose}, the same pose as {other_key} (within {}°): each pose of a pair must be a different angle",
        Num(*.tolerance)
    )]
    PoseRepeats {
        /// The pose.
        pose: PoseSpec,
        /// Key of the earlier pose.
        other_key: String,
        /// The separation below which two poses are the same (degrees).
        tolerance: f64,
    },
    /// A pose would take a leg out of its stroke.
    #[error(
        "at {degrees:.4}° leg {leg} would be {length:.4} mm, outside the stroke {}..{} mm",
        Num(*.min), Num(*.max)
    )]
    OutsideStroke {
        /// The pose angle (degrees).
        degrees: f64,
        /// The leg.
        leg: Leg,
        /// Its length there.
        length: f64,
        /// Stroke minimum.
        min: f64,
        /// Stroke maximum.
        max: f64,
    },
    /// A pose angle that is not a finite number.
    #[error(
        "angle is not a finite number ({})",
        Num(*.value)
    )]
    AngleNotFinite {
        /// The value.
        value: f64,
    },
    /// A number that must be ≥ 0.
    #[error(
        "must be >= 0, got {}",
        Num(*.value)
    )]
    Negative {
        /// The value.
        value: f64,
    },
    /// A noise parameter that the noise kind does not use.
    #[error("`{parameter}` is not used with {kind}: {fix}")]
    StrayNoiseParameter {
        /// `amplitude` or `sigma`.
        parameter: &'static str,
        /// The kind as written (e.g. `kind = "gaussian"`).
        kind: String,
        /// What to write instead.
        fix: &'static str,
    },
    /// A noise parameter that must be a finite number ≥ 0.
    #[error(
        "must be a finite number >= 0, got {}",
        Num(*.value)
    )]
    NoiseParameter {
        /// The value.
        value: f64,
    },
    /// Unknown noise kind.
    #[error("unknown noise kind \"{kind}\" (expected \"uniform\", \"gaussian\" or \"none\")")]
    UnknownNoiseKind {
        /// The kind given.
        kind: String,
    },
    /// Angle hints that do not match the lengths one to one.
    #[error("{hints} angles given as hints for {lengths} lengths")]
    HintCount {
        /// Number of hint angles.
        hints: usize,
        /// Number of lengths.
        lengths: usize,
    },
    /// A string value that is not one of the accepted ones.
    #[error("unknown value \"{value}\" (expected {expected})")]
    UnknownValue {
        /// The value given.
        value: String,
        /// The accepted values, as a phrase.
        expected: &'static str,
    },
    /// A string that does not have the required form (a date, a hash).
    #[error("\"{value}\" is not {expected}")]
    Malformed {
        /// The value given.
        value: String,
        /// The form required, as a phrase (e.g. "an RFC 3339 UTC date").
        expected: &'static str,
    },
    /// A number outside the range a key accepts.
    #[error(
        "{} is outside {what} [{}, {}]",
        Num(*.value), Num(*.min), Num(*.max)
    )]
    OutOfRange {
        /// The value given.
        value: f64,
        /// Smallest accepted value.
        min: f64,
        /// Largest accepted value.
        max: f64,
        /// What the range is, as a phrase (e.g. "the accepted relative scale errors").
        what: &'static str,
    },
    /// An index (1-based, as written) beyond the entries it refers to.
    #[error("{what} {index} does not exist: there are {count}")]
    IndexOutOfRange {
        /// The index as written (1-based).
        index: i64,
        /// How many entries there are.
        count: usize,
        /// Of what (e.g. "`[[pair]]` block", "pose of `[[pair]]` block 2").
        what: String,
    },
    /// The value is invalid for a reason the model states.
    #[error("{0}")]
    Invalid(#[source] Box<ModelError>),
}

/// How a simulated pose was specified, for messages: an angle, or a driven-leg length and the
/// angle it gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoseSpec {
    /// A pose angle (radians).
    Angle {
        /// The angle (radians).
        radians: f64,
    },
    /// A commanded length of a driven leg and the angle it gives.
    Driven {
        /// The commanded length (mm).
        length: f64,
        /// The driven leg.
        leg: Leg,
        /// The angle it gives (radians).
        radians: f64,
    },
}

/// An angle (radians) in degrees for messages: six decimals, or three significant digits when
/// that would show only zeros.
fn fmt_degrees(theta: f64) -> String {
    let d = theta.to_degrees();
    if d != 0.0 && d.abs() < 1e-3 {
        format!("{d:.3e}°")
    } else {
        format!("{d:.6}°")
    }
}

impl std::fmt::Display for PoseSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PoseSpec::Angle { radians } => write!(f, "angle {}", fmt_degrees(*radians)),
            PoseSpec::Driven {
                length,
                leg,
                radians,
            } => write!(
                f,
                "length {length} mm of leg {leg} gives the angle {}",
                fmt_degrees(*radians)
            ),
        }
    }
}

impl ModelError {
    /// A [`ModelError::MissingKey`] at `key`, without a hint.
    pub fn missing(key: impl Into<String>) -> ModelError {
        ModelError::MissingKey {
            key: key.into(),
            hint: None,
        }
    }

    /// A [`ModelError::MissingKey`] at `key` with an explanation.
    pub fn missing_with_hint(key: impl Into<String>, hint: &'static str) -> ModelError {
        ModelError::MissingKey {
            key: key.into(),
            hint: Some(hint),
        }
    }

    /// A [`ModelError::InvalidKey`] at `key`.
    pub fn invalid(key: impl Into<String>, problem: KeyProblem) -> ModelError {
        ModelError::InvalidKey {
            key: key.into(),
            problem,
        }
    }

    /// The key path this error is about, if it is about a key of a file.
    ///
    /// ```
    /// let e = platform_model::ModelError::missing("home.position");
    /// assert_eq!(e.key(), Some("home.position"));
    /// ```
    pub fn key(&self) -> Option<&str> {
        match self {
            ModelError::InvalidKey { key, .. }
            | ModelError::MissingKey { key, .. }
            | ModelError::MisplacedKey { key, .. } => Some(key),
            _ => None,
        }
    }

    /// The problem of an [`ModelError::InvalidKey`], if this is one.
    pub fn key_problem(&self) -> Option<&KeyProblem> {
        match self {
            ModelError::InvalidKey { problem, .. } => Some(problem),
            _ => None,
        }
    }

    /// Wraps a validation error with the key path it came from (errors already about a key, a
    /// file or the syntax are returned unchanged).
    pub fn at_key(self, key: impl Into<String>) -> ModelError {
        match self {
            ModelError::InvalidKey { .. }
            | ModelError::MissingKey { .. }
            | ModelError::MisplacedKey { .. }
            | ModelError::Syntax { .. }
            | ModelError::Io { .. } => self,
            other => ModelError::InvalidKey {
                key: key.into(),
                problem: KeyProblem::Invalid(Box::new(other)),
            },
        }
    }
}
