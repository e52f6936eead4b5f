//! # platform-model
//!
//! The geometry of a Gough–Stewart platform (hexapod), its kinematics, and an exact simulation of
//! the clamped-pair self-calibration protocol (D. Daney, IFToMM 1999).
//!
//! ## The model
//!
//! Leg i joins base point Aᵢ (base frame) to platform point Bᵢ (platform frame). At a pose
//! `X = (R, p)` (platform frame → base frame) its length is the inverse kinematics
//!
//! ```text
//! Lᵢ(X) = | Aᵢ − (R Bᵢ + p) |.
//! ```
//!
//! **Clamped pair (p, k).** With legs p and k clamped at the home pose, their platform joints
//! cannot move and the platform turns by θ about the axis from b_p towards b_k (right-hand rule):
//! `B ↦ b_p + R(v, θ)(B − b_p)` with the Rodrigues matrix
//! `R(v, θ) = I + sin θ [v]× + (1 − cos θ)[v]×²`. Each free leg's squared length is then a
//! sinusoid `ℓ²(θ) = K − 2(P cos θ − Q sin θ)`, which gives the driven-leg angles in closed form
//! and the reachable angle interval within the leg strokes ([`Geometry::reachable_interval`]).
//!
//! **Legs.** Users number legs 1..6, arrays index them 0..5: a [`Leg`] is made from either and
//! gives back either, and a [`LegSet`] is a set of legs.
//!
//! **Offsets.** A leg sensor reads `q = L − ρ`: the offset ρ is the length at zero reading
//! ([`Geometry::with_offsets`]); measurement files hold lengths or readings ([`Quantity`]).
//!
//! **Home frame.** Origin b₁, +x towards b₂, b₃ in the xy-plane with y > 0 ([`HomeFrame`]); leg
//! lengths do not depend on the frame, and in this frame the 27 calibrated numbers are a₂..a₆,
//! x₂, x₃, y₃, b₄..b₆. Two robots compare in shape in their home frames ([`ShapeDifference`]).
//!
//! ## Example
//!
//! ```
//! use platform_model::{builtin, parse_protocol, simulate, ParseOptions};
//! let truth = builtin("nategh-agheli-2009-measured")?;
//! let protocol = parse_protocol(r#"
//!     noise = { kind = "uniform", amplitude = 0.001 }
//!     seed = 1
//!     [[pair]]
//!     clamped = [1, 2]
//!     angles = [-40.0, -15.0, 20.0, 45.0]
//! "#, &ParseOptions::default())?.value;
//! let sim = simulate(&truth, &protocol)?;
//! assert_eq!(sim.measurements.pairs[0].poses.len(), 4);
//! // every recorded length is within the noise amplitude of the exact one
//! let pair = sim.measurements.pairs[0].pair;
//! let exact = truth.pair_leg_lengths(pair, 20f64.to_radians());
//! assert!((sim.measurements.pairs[0].poses[2][3] - exact[3]).abs() <= 0.001);
//! # Ok::<(), platform_model::ModelError>(())
//! ```
//!
//! ## Dependencies
//!
//! - `nalgebra`: small fixed-size vectors and matrices (3-vectors, 3×3 rotations).
//! - `serde` + `toml`: the robot, measurement and protocol files (and `Serialize` for the small
//!   types a report shows: legs, leg sets, quantities; and the reports of this crate's own
//!   results, [`ShapeDifferenceReport`] and [`BuiltinList`]).
//! - `rand`, `rand_chacha`, `rand_distr`: seeded, portable, reproducible measurement noise
//!   (ChaCha8 gives the same stream on every platform).
//! - `thiserror`: the typed [`ModelError`].
//! - `sha2`: the SHA-256 of a calibration's input files, recorded in the `[provenance]` of a
//!   calibrated robot file (RustCrypto's implementation, checked against the FIPS vectors).
//! - `humantime`: RFC 3339 dates of the provenance, written and checked.
//! - `serde_json`: the JSON geometry document of [`files::export`].
//! - `proptest` (optional, feature `proptest-support`): strategies for random platforms.
#![deny(missing_docs)]

mod builtin;
mod compare;
mod error;
mod faults;
pub mod files;
#[cfg(feature = "proptest-support")]
pub mod fixtures;
mod frame;
mod geometry;
mod leg;
mod num;
mod pair;
mod pose;
mod rotation;
mod simulate;
#[cfg(feature = "proptest-support")]
pub mod strategies;

pub use builtin::{BUILTINS, Builtin, BuiltinEntry, BuiltinList, SymmetricHexapod, builtin};
pub use compare::{ShapeDifference, ShapeDifferenceReport, Side};
pub use error::{KeyProblem, ModelError, PoseSpec};
pub use faults::{
    Directions, Effect, Fault, Faults, FaultySimulation, JointEnd, Load, MAX_SCALE, MAX_TILT_DEG,
    Machine, SessionPoint, directions, simulate_with_faults,
};
pub use files::faults::{
    FaultyProtocol, parse_faults_file, parse_protocol_with_faults, write_faults,
};
pub use files::measurements::{
    Measurements, PairMeasurements, Quantity, parse_measurements, write_measurements,
};
pub use files::protocol::{
    MIN_ANGLE_SEPARATION_DEG, Motion, Noise, Protocol, ProtocolPair, REFERENCE_ANGLES_DEG, Record,
    parse_protocol, write_protocol,
};
pub use files::robot::{
    MAX_RFC3339_SECONDS, Provenance, ProvenanceInput, RobotFile, parse_robot, parse_robot_file,
    rfc3339_utc, sha256_hex, write_robot, write_robot_file,
};
pub use files::{FileWarning, MAX_LENGTH_MM, ParseOptions, Parsed};
pub use frame::{HomeFrame, HomeGeometry};
pub use geometry::{COINCIDENCE_TOLERANCE_MM, Geometry, ROTATION_TOLERANCE};
pub use leg::{Leg, LegSet};
pub use num::Num;
pub use pair::{AngleInterval, ClampedPair, LegSinusoid, wrap};
pub use pose::{Pose, axis_angle, kabsch, rotation_angle};
pub use rotation::{cross_matrix, rodrigues, rodrigues_dtheta, rotate_about_line};
pub use simulate::{Simulation, pair_angles, simulate};

/// Loads a robot from `builtin:NAME` or from a file path, with the file's warnings.
///
/// ```
/// let g = platform_model::load_robot("builtin:nategh-agheli-2009").unwrap().value;
/// assert_eq!(g.name(), "nategh-agheli-2009");
/// assert!(platform_model::load_robot("/no/such/file.toml").is_err());
/// ```
pub fn load_robot(spec: &str) -> Result<Parsed<Geometry>, ModelError> {
    match spec.strip_prefix("builtin:") {
        Some(name) => builtin(name).map(|value| Parsed {
            value,
            warnings: Vec::new(),
        }),
        None => parse_robot(&read_file(spec)?, &ParseOptions::default()),
    }
}

/// Reads a whole text file, with an error naming the path.
pub fn read_file(path: &str) -> Result<String, ModelError> {
    std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        path: path.to_string(),
        message: e.to_string(),
    })
}
