//! Typed errors of the platform model and of its file formats.

use thiserror::Error;

/// Everything that can be wrong with a geometry, a pose request, a protocol or a file.
///
/// Legs are numbered 1..6 in every message, as users number them.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// A number that must be finite is NaN or infinite.
    #[error("{what} is not a finite number ({value})")]
    NonFinite {
        /// Which quantity (e.g. `base[2][0]`).
        what: String,
        /// The offending value.
        value: f64,
    },
    /// Two base attachment points are the same point.
    #[error("base points of legs {first} and {second} coincide (distance {distance:.3e} mm)")]
    CoincidentBase {
        /// First leg (1-based).
        first: usize,
        /// Second leg (1-based).
        second: usize,
        /// Their distance.
        distance: f64,
    },
    /// Two platform attachment points are the same point.
    #[error("platform points of legs {first} and {second} coincide (distance {distance:.3e} mm)")]
    CoincidentPlatform {
        /// First leg (1-based).
        first: usize,
        /// Second leg (1-based).
        second: usize,
        /// Their distance.
        distance: f64,
    },
    /// A leg has (nearly) zero length at the home pose.
    #[error("leg {leg} has zero length at the home pose ({length:.3e} mm)")]
    ZeroLengthLeg {
        /// Leg (1-based).
        leg: usize,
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
        /// The leg (1-based).
        leg: usize,
    },
    /// A leg that must be free is one of the clamped legs.
    #[error("leg {leg} is clamped in pair ({p},{k}) and cannot be driven")]
    DrivenLegClamped {
        /// Driven leg.
        leg: usize,
        /// First clamped leg.
        p: usize,
        /// Second clamped leg.
        k: usize,
    },
    /// A commanded driven-leg length is out of reach of the one-degree-of-freedom motion.
    #[error(
        "leg {leg} cannot reach {length} mm while legs {p} and {k} are clamped (reachable {min:.4}..{max:.4} mm)"
    )]
    Unreachable {
        /// Driven leg.
        leg: usize,
        /// Commanded length.
        length: f64,
        /// First clamped leg.
        p: usize,
        /// Second clamped leg.
        k: usize,
        /// Smallest length of that leg over a full turn.
        min: f64,
        /// Largest length of that leg over a full turn.
        max: f64,
    },
    /// The home pose violates the stroke limits.
    #[error("leg {leg} is {length:.4} mm at home, outside the stroke {min}..{max} mm")]
    HomeOutsideStroke {
        /// Leg (1-based).
        leg: usize,
        /// Home length.
        length: f64,
        /// Stroke minimum.
        min: f64,
        /// Stroke maximum.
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
    },
    /// A key has a value that is well-typed but invalid.
    #[error("key `{key}`: {problem}")]
    InvalidKey {
        /// Path of the key, e.g. `pair[2].poses[0][3]`.
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// A required key is missing.
    #[error("missing key `{key}`{}", hint_suffix(.hint))]
    MissingKey {
        /// Path of the key, e.g. `pair[0].angles` (only the path: never prose).
        key: String,
        /// What the key is for or what to write instead, if there is more to say than its name
        /// (e.g. "give the pose angles in degrees, or `driven` and `lengths`").
        hint: Option<String>,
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

fn hint_suffix(hint: &Option<String>) -> String {
    hint.as_ref().map(|h| format!(": {h}")).unwrap_or_default()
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
    pub fn missing_with_hint(key: impl Into<String>, hint: impl Into<String>) -> ModelError {
        ModelError::MissingKey {
            key: key.into(),
            hint: Some(hint.into()),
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
            ModelError::InvalidKey { key, .. } | ModelError::MissingKey { key, .. } => Some(key),
            _ => None,
        }
    }

    /// Wraps a validation error with the key path it came from.
    pub fn at_key(self, key: impl Into<String>) -> ModelError {
        match self {
            ModelError::InvalidKey { .. }
            | ModelError::MissingKey { .. }
            | ModelError::Syntax { .. }
            | ModelError::Io { .. } => self,
            other => ModelError::InvalidKey {
                key: key.into(),
                problem: other.to_string(),
            },
        }
    }
}
