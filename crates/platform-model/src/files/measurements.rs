//! The measurement file: what the leg sensors recorded, at home and at every pose of every
//! clamped pair.

use std::fmt::Write as _;

use serde::Deserialize;

use crate::error::{KeyProblem, ModelError};
use crate::leg::Leg;
use crate::pair::ClampedPair;

use super::keys::{Keys, diagnose_failure, unknown_keys};
use super::values::{
    Check, check_units, driven_leg, first_repeat, fmt_list, invalid, length, pair_blocks, reading,
    six_values, syntax, write_comments,
};
use super::{ParseOptions, Parsed};

pub(crate) const MEASUREMENT_KEYS: &[(&str, Keys)] = &[
    ("units", Keys::Value),
    ("quantity", Keys::Value),
    ("home", Keys::Value),
    (
        "pair",
        Keys::Tables(&[
            ("clamped", Keys::Value),
            ("driven", Keys::Value),
            ("poses", Keys::Value),
        ]),
    ),
];

/// What the numbers of a measurement file are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Quantity {
    /// Absolute leg lengths (mm), positive.
    #[default]
    Length,
    /// Sensor readings (mm, any sign): `length = offset + reading`, the offsets unknown.
    Reading,
}

impl Quantity {
    /// The key value of the file format (`"length"` or `"reading"`).
    pub fn as_str(self) -> &'static str {
        match self {
            Quantity::Length => "length",
            Quantity::Reading => "reading",
        }
    }
}

/// Measurements of one clamped pair: one row of six values per pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PairMeasurements {
    /// The clamped legs.
    pub pair: ClampedPair,
    /// The free leg that was driven, if recorded.
    pub driven: Option<Leg>,
    /// Six values per measurement pose, in leg order (clamped entries repeat their home value).
    pub poses: Vec<[f64; 6]>,
}

/// A measurement session: the home values and one block per clamped pair.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurements {
    /// Lengths or sensor readings.
    pub quantity: Quantity,
    /// The six values at home.
    pub home: [f64; 6],
    /// The clamped-pair blocks, in file order.
    pub pairs: Vec<PairMeasurements>,
}

impl Measurements {
    /// Leg lengths (`quantity = length`) with these values.
    pub fn lengths(home: [f64; 6], pairs: Vec<PairMeasurements>) -> Self {
        Measurements {
            quantity: Quantity::Length,
            home,
            pairs,
        }
    }

    /// Number of measurement poses over all pairs.
    pub fn n_poses(&self) -> usize {
        self.pairs.iter().map(|p| p.poses.len()).sum()
    }
}

#[derive(Debug, Deserialize)]
struct RawPair {
    clamped: Option<Vec<i64>>,
    driven: Option<i64>,
    poses: Option<Vec<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
struct RawMeasurements {
    units: Option<String>,
    quantity: Option<String>,
    home: Option<Vec<f64>>,
    pair: Option<Vec<RawPair>>,
}

/// Parses and validates a measurement file.
///
/// Refused: a clamped leg whose value drifts from home by more than
/// [`ParseOptions::clamp_tolerance`] (the clamp slipped), a pose that repeats home or an earlier
/// pose of its pair (within [`ParseOptions::identical_tolerance`]), non-finite or absurd values.
///
/// ```
/// use platform_model::{parse_measurements, KeyProblem, ParseOptions};
/// let text = "home = [600, 601, 602, 603, 604, 605]\n[[pair]]\nclamped = [1, 2]\nposes = [[600, 601, 610, 603, 604, 605]]\n";
/// let m = parse_measurements(text, &ParseOptions::default()).unwrap().value;
/// assert_eq!(m.pairs[0].poses[0][2], 610.0);
/// let slipped = text.replace("[[600, 601,", "[[600, 601.5,");
/// let err = parse_measurements(&slipped, &ParseOptions::default()).unwrap_err();
/// assert_eq!(err.key(), Some("pair[0].poses[0][1]"));
/// assert!(matches!(err.key_problem(), Some(KeyProblem::ClampSlipped { .. })));
/// ```
pub fn parse_measurements(
    text: &str,
    opts: &ParseOptions,
) -> Result<Parsed<Measurements>, ModelError> {
    parse_measurements_unchecked(text, opts).map_err(|e| diagnose_failure(e, text, "measurement"))
}

/// [`parse_measurements`] without the diagnosis of a failure (a file of another kind, a misplaced key).
fn parse_measurements_unchecked(
    text: &str,
    opts: &ParseOptions,
) -> Result<Parsed<Measurements>, ModelError> {
    let raw: RawMeasurements = toml::from_str(text).map_err(|e| syntax(e, text))?;
    let warnings = unknown_keys(text, MEASUREMENT_KEYS)?;
    check_units(&raw.units)?;
    let values = Values::of(parse_quantity(raw.quantity.as_deref())?);
    let home = values.six(
        "home",
        raw.home
            .as_deref()
            .ok_or_else(|| ModelError::missing("home"))?,
    )?;
    let mut pairs = Vec::new();
    for (key, pair, rp) in pair_blocks(&raw.pair, |p| p.clamped.as_deref())? {
        pairs.push(parse_pair_block(&key, pair, rp, &home, &values, opts)?);
    }
    Ok(Parsed {
        value: Measurements {
            quantity: values.quantity,
            home,
            pairs,
        },
        warnings,
    })
}

/// The key `quantity`: `"length"` (the default) or `"reading"`.
fn parse_quantity(value: Option<&str>) -> Result<Quantity, ModelError> {
    match value {
        None | Some("length") => Ok(Quantity::Length),
        Some("reading") => Ok(Quantity::Reading),
        Some(other) => Err(invalid(
            "quantity",
            KeyProblem::UnknownValue {
                value: other.to_string(),
                expected: "\"length\" or \"reading\"",
            },
        )),
    }
}

/// How the six values of a row are read: what they are, and the check of each.
struct Values {
    quantity: Quantity,
    what: &'static str,
    check: Check,
}

impl Values {
    fn of(quantity: Quantity) -> Self {
        let (what, check): (&'static str, Check) = match quantity {
            Quantity::Length => ("leg lengths (legs 1..6)", measured_length),
            Quantity::Reading => ("sensor readings (legs 1..6)", reading),
        };
        Values {
            quantity,
            what,
            check,
        }
    }
    fn six(&self, key: &str, row: &[f64]) -> Result<[f64; 6], ModelError> {
        six_values(key, row, self.what, self.check)
    }
}

/// One `[[pair]]` block: its driven leg and poses, each pose checked against home (clamped legs
/// within [`ParseOptions::clamp_tolerance`], free legs not all at home) and against the earlier
/// poses of the block.
fn parse_pair_block(
    key: &str,
    pair: ClampedPair,
    rp: &RawPair,
    home: &[f64; 6],
    values: &Values,
    opts: &ParseOptions,
) -> Result<PairMeasurements, ModelError> {
    let driven = rp
        .driven
        .map(|d| driven_leg(&format!("{key}.driven"), d, pair))
        .transpose()?;
    let raw_poses = rp
        .poses
        .as_ref()
        .ok_or_else(|| ModelError::missing(format!("{key}.poses")))?;
    if raw_poses.is_empty() {
        return Err(invalid(
            format!("{key}.poses"),
            KeyProblem::Empty { what: "poses" },
        ));
    }
    let free = pair.free_legs();
    let poses = raw_poses
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let pkey = format!("{key}.poses[{i}]");
            let l = values.six(&pkey, row)?;
            check_clamped(&pkey, pair, &l, home, opts.clamp_tolerance)?;
            let at_home = free
                .iter()
                .all(|leg| (l[leg.index()] - home[leg.index()]).abs() <= opts.identical_tolerance);
            if at_home {
                return Err(invalid(pkey, KeyProblem::PoseRepeatsHome));
            }
            Ok(l)
        })
        .collect::<Result<Vec<[f64; 6]>, ModelError>>()?;
    let free_values: Vec<[f64; 4]> = poses
        .iter()
        .map(|l| free.map(|leg| l[leg.index()]))
        .collect();
    if let Some((later, other)) = first_repeat(&free_values, opts.identical_tolerance, None) {
        return Err(invalid(
            format!("{key}.poses[{later}]"),
            KeyProblem::PoseRepeatsPose { other },
        ));
    }
    Ok(PairMeasurements {
        pair,
        driven,
        poses,
    })
}

/// A clamped leg's value at a pose (`row`, key `pkey`) may differ from home by at most
/// `tolerance`: more means the clamp slipped.
fn check_clamped(
    pkey: &str,
    pair: ClampedPair,
    row: &[f64; 6],
    home: &[f64; 6],
    tolerance: f64,
) -> Result<(), ModelError> {
    for c in pair.legs() {
        let (value, home) = (row[c.index()], home[c.index()]);
        let slip = (value - home).abs();
        if slip > tolerance {
            return Err(invalid(
                format!("{pkey}[{}]", c.index()),
                KeyProblem::ClampSlipped {
                    leg: c,
                    value,
                    home,
                    slip,
                    tolerance,
                },
            ));
        }
    }
    Ok(())
}

/// A recorded length: as [`length`], but a value ≤ 0 hints at sensor readings without
/// `quantity = "reading"`.
fn measured_length(key: String, x: f64) -> Result<f64, ModelError> {
    if x <= 0.0 {
        return Err(invalid(
            key,
            KeyProblem::RecordedLengthNotPositive { value: x },
        ));
    }
    length(key, x)
}

/// Writes a measurement file; `comment` lines go at the top.
///
/// ```
/// use platform_model::{ClampedPair, Leg, Measurements, PairMeasurements, ParseOptions};
/// let m = Measurements::lengths([600.0; 6], vec![PairMeasurements {
///     pair: ClampedPair::new(1, 2).unwrap(), driven: Leg::from_index(2),
///     poses: vec![[600.0, 600.0, 612.5, 598.25, 601.0, 603.0]] }]);
/// let text = platform_model::write_measurements(&m, &[]);
/// assert_eq!(platform_model::parse_measurements(&text, &ParseOptions::default()).unwrap().value, m);
/// ```
pub fn write_measurements(m: &Measurements, comment: &[&str]) -> String {
    let mut s = String::new();
    write_comments(&mut s, comment);
    let _ = writeln!(s, "units = \"mm\"");
    if m.quantity != Quantity::Length {
        let _ = writeln!(
            s,
            "# sensor readings: length = offset + reading, the offsets unknown"
        );
        let _ = writeln!(s, "quantity = \"{}\"", m.quantity.as_str());
    }
    let _ = writeln!(s, "home = {}", fmt_list(&m.home));
    for p in &m.pairs {
        let [a, b] = p.pair.legs();
        let _ = writeln!(s, "\n[[pair]]\nclamped = [{a}, {b}]");
        if let Some(d) = p.driven {
            let _ = writeln!(s, "driven = {d}");
        }
        let rows: Vec<String> = p.poses.iter().map(|r| fmt_list(r)).collect();
        let _ = writeln!(s, "poses = [\n    {},\n]", rows.join(",\n    "));
    }
    s
}
