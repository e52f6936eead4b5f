//! The protocol file: what to simulate (noise, seed, and the poses of each clamped pair).

use std::fmt::Write as _;

use serde::Deserialize;

use crate::error::{KeyProblem, ModelError};
use crate::leg::Leg;
use crate::pair::ClampedPair;

use super::keys::{Keys, diagnose_failure, unknown_keys};
use super::values::{
    MAX_LENGTH_MM, check_units, degrees_for, driven_leg, first_repeat, fmt_list, invalid, length,
    pair_blocks, syntax, too_large, write_comments,
};
use super::{ParseOptions, Parsed};

pub(crate) const PROTOCOL_KEYS: &[(&str, Keys)] = &[
    ("units", Keys::Value),
    (
        "noise",
        Keys::Table(&[
            ("kind", Keys::Value),
            ("amplitude", Keys::Value),
            ("sigma", Keys::Value),
        ]),
    ),
    ("seed", Keys::Value),
    ("record", Keys::Value),
    (
        "pair",
        Keys::Tables(&[
            ("clamped", Keys::Value),
            ("angles", Keys::Value),
            ("driven", Keys::Value),
            ("lengths", Keys::Value),
        ]),
    ),
];

/// The four-pose spread used by the demo, the benches and the tests (degrees): about ±60°, like
/// the conditioning case of `shared/design/method.md` §2 (the paper gives no poses).
pub const REFERENCE_ANGLES_DEG: [f64; 4] = [-60.0, -25.0, 30.0, 65.0];

/// Measurement noise added by the simulator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Noise {
    /// Exact values.
    None,
    /// Uniform on [−amplitude, amplitude] (mm).
    Uniform {
        /// Half-width a (mm).
        amplitude: f64,
    },
    /// Gaussian with standard deviation sigma (mm).
    Gaussian {
        /// Standard deviation (mm).
        sigma: f64,
    },
}

impl Noise {
    /// Standard deviation of one error: a/√3 for uniform noise.
    ///
    /// ```
    /// use platform_model::Noise;
    /// approx::assert_relative_eq!(Noise::Uniform { amplitude: 3f64.sqrt() }.sigma(), 1.0);
    /// ```
    pub fn sigma(&self) -> f64 {
        match *self {
            Noise::None => 0.0,
            Noise::Uniform { amplitude } => amplitude / 3f64.sqrt(),
            Noise::Gaussian { sigma } => sigma,
        }
    }
}

/// What `simulate` records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Record {
    /// Absolute leg lengths.
    #[default]
    Lengths,
    /// Sensor readings, `true length − true offset` (the robot must have offsets).
    Readings,
}

/// How one pair's poses are specified in a protocol.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// Rotation angles (radians) about the pair's axis.
    Angles(Vec<f64>),
    /// Commanded lengths of a driven leg; the angle follows in closed form.
    Driven {
        /// Driven leg.
        leg: Leg,
        /// Commanded lengths (mm).
        lengths: Vec<f64>,
        /// Optional approximate angles (radians) choosing, for each length, which of its two
        /// closed-form angles is meant (the nearer one). Without them the smaller |θ| is taken.
        hints: Option<Vec<f64>>,
    },
}

/// One pair of a protocol.
#[derive(Debug, Clone, PartialEq)]
pub struct ProtocolPair {
    /// The clamped legs.
    pub pair: ClampedPair,
    /// The poses.
    pub motion: Motion,
}

/// A simulation protocol: noise, seed and the poses of each pair.
#[derive(Debug, Clone, PartialEq)]
pub struct Protocol {
    /// Noise added to every recorded value.
    pub noise: Noise,
    /// Seed of the noise generator (same seed, same noise).
    pub seed: u64,
    /// What is recorded.
    pub record: Record,
    /// Pairs in measurement order.
    pub pairs: Vec<ProtocolPair>,
}

impl Protocol {
    /// The protocol of the paper: pairs (1,2)..(1,5), the same pose angles (degrees) for each,
    /// recording lengths.
    ///
    /// ```
    /// use platform_model::{Noise, Protocol, REFERENCE_ANGLES_DEG};
    /// let p = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0);
    /// assert_eq!(p.pairs.len(), 4);
    /// assert_eq!(p.pairs[3].pair.label(), "1-5");
    /// ```
    pub fn paper(angles_deg: &[f64], noise: Noise, seed: u64) -> Protocol {
        let pairs: Vec<ClampedPair> = (2..=5)
            .map(|k| ClampedPair::new(1, k).expect("legs 1..5 are valid"))
            .collect();
        Protocol::with_angles(&pairs, angles_deg, noise, seed)
    }

    /// The six pairs of the full model (offsets.md §2): the paper's (1,2)..(1,5), and (2,3), (4,5)
    /// which move leg 1 (identifying a₁ and ρ₁) and break the radial duals.
    pub fn full_model_pairs() -> Vec<ClampedPair> {
        [(1, 2), (1, 3), (1, 4), (1, 5), (2, 3), (4, 5)]
            .iter()
            .map(|&(p, k)| ClampedPair::new(p, k).expect("valid legs"))
            .collect()
    }

    /// The full-model protocol: the six pairs of [`Protocol::full_model_pairs`] at the same pose
    /// angles (degrees), recording sensor readings.
    ///
    /// ```
    /// use platform_model::{Noise, Protocol, Record, REFERENCE_ANGLES_DEG};
    /// let p = Protocol::full_model(&REFERENCE_ANGLES_DEG, Noise::None, 0);
    /// assert_eq!(p.pairs.len(), 6);
    /// assert_eq!(p.record, Record::Readings);
    /// ```
    pub fn full_model(angles_deg: &[f64], noise: Noise, seed: u64) -> Protocol {
        Protocol::with_angles(&Protocol::full_model_pairs(), angles_deg, noise, seed)
            .recording_readings()
    }

    /// A protocol turning every pair to the same pose angles (degrees), recording lengths.
    pub fn with_angles(
        pairs: &[ClampedPair],
        angles_deg: &[f64],
        noise: Noise,
        seed: u64,
    ) -> Protocol {
        Protocol {
            noise,
            seed,
            record: Record::Lengths,
            pairs: pairs
                .iter()
                .map(|&pair| ProtocolPair {
                    pair,
                    motion: Motion::Angles(angles_deg.iter().map(|a| a.to_radians()).collect()),
                })
                .collect(),
        }
    }

    /// The same protocol recording sensor readings.
    pub fn recording_readings(self) -> Protocol {
        Protocol {
            record: Record::Readings,
            ..self
        }
    }
}

#[derive(Debug, Deserialize)]
struct RawNoise {
    kind: Option<String>,
    amplitude: Option<f64>,
    sigma: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct RawProtocolPair {
    clamped: Option<Vec<i64>>,
    angles: Option<Vec<f64>>,
    driven: Option<i64>,
    lengths: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
struct RawProtocol {
    units: Option<String>,
    noise: Option<RawNoise>,
    seed: Option<i64>,
    record: Option<String>,
    pair: Option<Vec<RawProtocolPair>>,
}

/// Angles of one pair closer than this (degrees), or an angle closer than this to 0, are the same
/// pose (or the home pose): such a pose adds no information, and its measurement file would be
/// refused ([`crate::parse_measurements`] refuses poses that repeat home or another pose).
pub const MIN_ANGLE_SEPARATION_DEG: f64 = 1e-6;

/// Distance between two angles (degrees) on the circle, in [0, 180].
fn angular_distance_deg(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// The first pose angle (degrees) of a pair that cannot be measured, and why: it is (nearly) the
/// home pose, or (nearly) repeats an earlier angle of the pair (its index is returned).
pub(crate) fn pose_angle_problem(degrees: &[f64]) -> Option<(usize, PoseAngleProblem)> {
    let home = degrees
        .iter()
        .position(|&t| angular_distance_deg(t, 0.0) < MIN_ANGLE_SEPARATION_DEG)
        .map(|i| (i, PoseAngleProblem::Home));
    let points: Vec<[f64; 1]> = degrees.iter().map(|&t| [t]).collect();
    // `first_repeat` accepts ≤ tol; strictly closer than the separation is a repeat
    let tol = MIN_ANGLE_SEPARATION_DEG * (1.0 - f64::EPSILON);
    let repeat = first_repeat(&points, tol, Some(360.0))
        .map(|(later, earlier)| (later, PoseAngleProblem::Repeats(earlier)));
    match (home, repeat) {
        (Some(h), Some(r)) => Some(if r.0 < h.0 { r } else { h }),
        (h, r) => h.or(r),
    }
}

/// See [`pose_angle_problem`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PoseAngleProblem {
    /// The angle is (nearly) 0: the pose is home.
    Home,
    /// The angle is (nearly) the one at this index of the same pair.
    Repeats(usize),
}

/// A noise parameter: finite, ≥ 0, and at most [`MAX_LENGTH_MM`] (more is a unit mistake and
/// would overflow the generator's range).
fn noise_parameter(key: &str, x: Option<f64>, hint: &'static str) -> Result<f64, ModelError> {
    let x = x.ok_or_else(|| ModelError::missing_with_hint(key, hint))?;
    if !x.is_finite() || x < 0.0 {
        return Err(invalid(key, KeyProblem::NoiseParameter { value: x }));
    }
    if x > MAX_LENGTH_MM {
        return Err(too_large(key, x));
    }
    Ok(x)
}

fn parse_noise(n: &RawNoise) -> Result<Noise, ModelError> {
    let shown = match &n.kind {
        Some(k) => format!("kind = \"{k}\""),
        None => "no `kind` (which means no noise)".to_string(),
    };
    let stray = |parameter: &'static str, fix: &'static str| {
        invalid(
            format!("noise.{parameter}"),
            KeyProblem::StrayNoiseParameter {
                parameter,
                kind: shown.clone(),
                fix,
            },
        )
    };
    const AMPLITUDE_FIX: &str = "uniform noise on [-amplitude, amplitude] needs kind = \"uniform\"; otherwise remove `amplitude`";
    const SIGMA_FIX: &str = "Gaussian noise of standard deviation sigma needs kind = \"gaussian\"; otherwise remove `sigma`";
    match n.kind.as_deref() {
        None | Some("none") => {
            if n.amplitude.is_some() {
                return Err(stray("amplitude", AMPLITUDE_FIX));
            }
            if n.sigma.is_some() {
                return Err(stray("sigma", SIGMA_FIX));
            }
            Ok(Noise::None)
        }
        Some("uniform") => {
            if n.sigma.is_some() {
                return Err(stray("sigma", SIGMA_FIX));
            }
            let amplitude = noise_parameter(
                "noise.amplitude",
                n.amplitude,
                "kind = \"uniform\" needs the half-width `amplitude` (mm) of the noise interval",
            )?;
            Ok(Noise::Uniform { amplitude })
        }
        Some("gaussian") => {
            if n.amplitude.is_some() {
                return Err(stray("amplitude", AMPLITUDE_FIX));
            }
            let sigma = noise_parameter(
                "noise.sigma",
                n.sigma,
                "kind = \"gaussian\" needs the standard deviation `sigma` (mm)",
            )?;
            Ok(Noise::Gaussian { sigma })
        }
        Some(other) => Err(invalid(
            "noise.kind",
            KeyProblem::UnknownNoiseKind {
                kind: other.to_string(),
            },
        )),
    }
}

/// The pose angles of one `[[pair]]` as written (degrees), checked to be distinct poses.
fn check_angles(key: &str, deg: &[f64]) -> Result<(), ModelError> {
    if let Some((i, problem)) = pose_angle_problem(deg) {
        let (at, x) = (format!("{key}.angles[{i}]"), deg[i]);
        match problem {
            PoseAngleProblem::Home => {
                return Err(invalid(
                    at,
                    KeyProblem::AngleAtHome {
                        degrees: x,
                        tolerance: MIN_ANGLE_SEPARATION_DEG,
                    },
                ));
            }
            PoseAngleProblem::Repeats(j) => {
                return Err(invalid(
                    at,
                    KeyProblem::AngleRepeats {
                        degrees: x,
                        other_key: format!("{key}.angles[{j}]"),
                        other_degrees: deg[j],
                        tolerance: MIN_ANGLE_SEPARATION_DEG,
                    },
                ));
            }
        }
    }
    Ok(())
}

fn parse_motion(key: &str, pair: ClampedPair, rp: &RawProtocolPair) -> Result<Motion, ModelError> {
    if let Some(a) = &rp.angles {
        if a.is_empty() {
            return Err(invalid(
                format!("{key}.angles"),
                KeyProblem::Empty { what: "angles" },
            ));
        }
        for (i, x) in a.iter().enumerate() {
            if !x.is_finite() || x.abs() > 180.0 {
                return Err(invalid(
                    format!("{key}.angles[{i}]"),
                    KeyProblem::AngleOutOfRange { degrees: *x },
                ));
            }
        }
    }
    let angles: Option<Vec<f64>> = rp
        .angles
        .as_ref()
        .map(|a| a.iter().map(|x| x.to_radians()).collect());
    match (rp.driven, &rp.lengths) {
        (Some(d), Some(lengths)) => {
            let leg = driven_leg(&format!("{key}.driven"), d, pair)?;
            if lengths.is_empty() {
                return Err(invalid(
                    format!("{key}.lengths"),
                    KeyProblem::Empty { what: "lengths" },
                ));
            }
            for (i, x) in lengths.iter().enumerate() {
                length(format!("{key}.lengths[{i}]"), *x)?;
            }
            if let Some(a) = &angles
                && a.len() != lengths.len()
            {
                return Err(invalid(
                    format!("{key}.angles"),
                    KeyProblem::HintCount {
                        hints: a.len(),
                        lengths: lengths.len(),
                    },
                ));
            }
            Ok(Motion::Driven {
                leg,
                lengths: lengths.clone(),
                hints: angles,
            })
        }
        (Some(_), None) => Err(ModelError::missing_with_hint(
            format!("{key}.lengths"),
            "`driven` needs the commanded `lengths` (mm) of the driven leg",
        )),
        (None, Some(_)) => Err(ModelError::missing_with_hint(
            format!("{key}.driven"),
            "`lengths` needs `driven`, the number of the leg they command",
        )),
        (None, None) => match angles {
            Some(a) => {
                check_angles(key, rp.angles.as_deref().unwrap_or_default())?;
                Ok(Motion::Angles(a))
            }
            None => Err(ModelError::missing_with_hint(
                format!("{key}.angles"),
                "give the pose angles (degrees), or `driven` and `lengths`",
            )),
        },
    }
}

/// Parses and validates a protocol file, with one warning per unknown key (a misspelt `nosie`
/// table would otherwise silently simulate without noise).
///
/// Pose angles must be different poses: an angle within [`MIN_ANGLE_SEPARATION_DEG`] of 0 (the
/// home pose) or of another angle of the same pair (modulo 360°) is refused.
///
/// ```
/// use platform_model::{parse_protocol, KeyProblem, Noise, ParseOptions};
/// let o = ParseOptions::default();
/// let p = parse_protocol("seed = 3\nnoise = { kind = \"uniform\", amplitude = 0.001 }\n[[pair]]\nclamped = [1, 2]\nangles = [-40, -15, 20, 45]\n", &o).unwrap();
/// assert_eq!(p.value.seed, 3);
/// let err = parse_protocol("noise = { kind = \"pink\" }\n[[pair]]\nclamped = [1, 2]\nangles = [10]\n", &o).unwrap_err();
/// assert_eq!(err.key(), Some("noise.kind"));
/// let err = parse_protocol("[[pair]]\nclamped = [1, 2]\nangles = [10, 0]\n", &o).unwrap_err();
/// assert_eq!(err.key(), Some("pair[0].angles[1]"));
/// assert!(matches!(err.key_problem(), Some(KeyProblem::AngleAtHome { .. })));
/// let typo = parse_protocol("nosie = { kind = \"uniform\", amplitude = 0.001 }\n[[pair]]\nclamped = [1, 2]\nangles = [10, 20]\n", &o).unwrap();
/// assert_eq!(typo.value.noise, Noise::None);
/// assert_eq!(typo.warnings[0].to_string(), "unknown key `nosie` ignored (known: units, noise, seed, record, pair)");
/// ```
pub fn parse_protocol(text: &str, opts: &ParseOptions) -> Result<Parsed<Protocol>, ModelError> {
    parse_protocol_unchecked(text, opts).map_err(|e| diagnose_failure(e, text, "protocol"))
}

/// [`parse_protocol`] without the diagnosis of a failure (a file of another kind, a misplaced key).
fn parse_protocol_unchecked(
    text: &str,
    _opts: &ParseOptions,
) -> Result<Parsed<Protocol>, ModelError> {
    let raw: RawProtocol = toml::from_str(text).map_err(|e| syntax(e, text))?;
    let warnings = unknown_keys(text, PROTOCOL_KEYS)?;
    // the noise and the driven lengths are lengths: millimetres, as in every file
    check_units(&raw.units)?;
    let noise = match &raw.noise {
        None => Noise::None,
        Some(n) => parse_noise(n)?,
    };
    let seed = match raw.seed {
        None => 0,
        Some(s) if s >= 0 => s as u64,
        Some(s) => {
            return Err(invalid("seed", KeyProblem::Negative { value: s as f64 }));
        }
    };
    let record = match raw.record.as_deref() {
        None | Some("lengths") => Record::Lengths,
        Some("readings") => Record::Readings,
        Some(other) => {
            return Err(invalid(
                "record",
                KeyProblem::UnknownValue {
                    value: other.to_string(),
                    expected: "\"lengths\" or \"readings\"",
                },
            ));
        }
    };
    let mut pairs = Vec::new();
    for (key, pair, rp) in pair_blocks(&raw.pair, |p| p.clamped.as_deref())? {
        let motion = parse_motion(&key, pair, rp)?;
        pairs.push(ProtocolPair { pair, motion });
    }
    Ok(Parsed {
        value: Protocol {
            noise,
            seed,
            record,
            pairs,
        },
        warnings,
    })
}

/// Writes a protocol file (angles in degrees); `comment` lines go at the top.
///
/// Reading it back gives the same protocol: lengths, noise and seed bit-identical, and angles
/// bit-identical radians whenever they are the `to_radians()` of an `f64` degree value (as every
/// angle read from a file is), otherwise within one ulp (see the module documentation).
///
/// ```
/// use platform_model::{parse_protocol, write_protocol, ParseOptions};
/// let o = ParseOptions::default();
/// let p = parse_protocol("seed = 3\n[[pair]]\nclamped = [1, 4]\ndriven = 2\nlengths = [610.5, 590.0]\nangles = [30, -30]\n", &o).unwrap().value;
/// let back = parse_protocol(&write_protocol(&p, &["x"]), &o).unwrap().value;
/// assert_eq!(back, p); // bit-identical, angles included
/// ```
pub fn write_protocol(p: &Protocol, comment: &[&str]) -> String {
    let mut s = String::new();
    write_comments(&mut s, comment);
    let _ = match p.noise {
        Noise::None => writeln!(s, "noise = {{ kind = \"none\" }}"),
        Noise::Uniform { amplitude } => writeln!(
            s,
            "noise = {{ kind = \"uniform\", amplitude = {amplitude:?} }}"
        ),
        Noise::Gaussian { sigma } => {
            writeln!(s, "noise = {{ kind = \"gaussian\", sigma = {sigma:?} }}")
        }
    };
    let _ = writeln!(s, "seed = {}", p.seed);
    if p.record == Record::Readings {
        let _ = writeln!(s, "record = \"readings\"");
    }
    for pp in &p.pairs {
        let [a, b] = pp.pair.legs();
        let _ = writeln!(s, "\n[[pair]]\nclamped = [{a}, {b}]");
        match &pp.motion {
            Motion::Angles(a) => {
                let deg: Vec<f64> = a.iter().map(|x| degrees_for(*x)).collect();
                let _ = writeln!(s, "angles = {}", fmt_list(&deg));
            }
            Motion::Driven {
                leg,
                lengths,
                hints,
            } => {
                let _ = writeln!(s, "driven = {leg}\nlengths = {}", fmt_list(lengths));
                if let Some(h) = hints {
                    let deg: Vec<f64> = h.iter().map(|x| degrees_for(*x)).collect();
                    let _ = writeln!(
                        s,
                        "# approximate angles: for each length, the nearer of its two angles is meant"
                    );
                    let _ = writeln!(s, "angles = {}", fmt_list(&deg));
                }
            }
        }
    }
    s
}
