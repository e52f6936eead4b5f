//! The robot, measurement and protocol files (TOML) of `shared/design/formats.md`.
//!
//! One module per format ([`robot`], [`measurements`], [`protocol`]), each with one parser
//! `parse_*(text, &ParseOptions) -> Result<Parsed<T>, ModelError>` and one writer; the validators
//! and number formatting they share live in `values`, the unknown-key walker in `keys`.
//!
//! Parsing is two-step: serde reads the TOML into loosely typed records (type errors carry the
//! parser's line and column), then validation turns them into checked types, with errors that
//! name the key (`pair[2].poses[0][3]`) and a typed [`crate::KeyProblem`].
//!
//! Keys a format does not know are not errors (formats may be extended with more keys), but a
//! typo (`rotaton`, `[limit]`, `nosie`) would silently change a file's meaning, so every parser
//! returns one [`FileWarning`] per unknown key, naming its path and the keys known at that level.
//! (The text is read twice: once by serde into the typed records, whose errors carry line and
//! column, and once into a plain [`toml::Table`] that is walked against the known key lists.)
//!
//! **Round trips.** Writers emit lengths and coordinates with Rust's shortest round-trip
//! formatting, so they read back bit-identical. Protocol angles are radians in memory and degrees
//! in the file; the writer picks, among the `f64` degree values next to `θ.to_degrees()`, the
//! shortest one whose `to_radians()` is exactly θ, so `parse_protocol(write_protocol(p))` gives
//! back bit-identical radians whenever θ is `d.to_radians()` of some `f64` d, in particular for
//! every protocol read from a file. A few radian values are not the image of any `f64` degree
//! value; those are written as the degree value that reads back nearest, within one ulp.

pub mod export;
pub mod faults;
mod keys;
pub mod measurements;
pub mod protocol;
pub mod robot;
mod values;

pub use keys::FileWarning;
pub use values::MAX_LENGTH_MM;

/// A parsed file: its validated content and the warnings about it (unknown keys).
#[derive(Debug, Clone, PartialEq)]
pub struct Parsed<T> {
    /// The validated content.
    pub value: T,
    /// One warning per key the format does not know (likely a typo), in file order.
    pub warnings: Vec<FileWarning>,
}

impl<T> Parsed<T> {
    /// The content, dropping the warnings.
    pub fn into_value(self) -> T {
        self.value
    }
}

/// Options of the parsers. Only the measurement parser uses the tolerances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParseOptions {
    /// Largest accepted difference between a clamped leg's recorded value and its home value
    /// (mm). Larger means the clamp slipped. Default 0.01 mm: ten times a 1 µm encoder's noise.
    pub clamp_tolerance: f64,
    /// Two poses of a pair whose free legs all agree within this (mm) are the same pose, which
    /// adds no information and makes stage 1 singular. Default 1e-6 mm.
    pub identical_tolerance: f64,
}

impl Default for ParseOptions {
    fn default() -> Self {
        ParseOptions {
            clamp_tolerance: 0.01,
            identical_tolerance: 1e-6,
        }
    }
}
