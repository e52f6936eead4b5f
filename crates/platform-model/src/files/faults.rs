//! The `[faults]` table of a protocol file: the faults [`crate::simulate_with_faults`] plants
//! (`docs/formats.md`, "Extension: simulated faults").
//!
//! Blocks and poses are 1-based in the file, as users count them (`block = 3, pose = 1`: the first
//! pose of the third `[[pair]]` block); `leg` is a leg number, a list of them, or absent for every
//! leg (faults of one leg require it). [`crate::parse_protocol`] does not know the table: a command
//! that simulates no faults warns that it ignores it.

use std::fmt::Write as _;

use nalgebra::Vector3;
use serde::Deserialize;

use crate::error::{KeyProblem, ModelError};
use crate::faults::{Fault, Faults, JointEnd, Load, SessionPoint, poses};
use crate::leg::{Leg, LegSet};

use super::keys::{Keys, unknown_keys};
use super::protocol::{PROTOCOL_KEYS, Protocol, parse_protocol};
use super::values::{fmt_list, invalid, point, syntax};
use super::{ParseOptions, Parsed};

const LEGS_POINT_SIZE: &[(&str, Keys)] = &[
    ("leg", Keys::Value),
    ("block", Keys::Value),
    ("pose", Keys::Value),
    ("size", Keys::Value),
];

/// The keys of the `[faults]` table.
pub(crate) const FAULT_KEYS: &[(&str, Keys)] = &[
    ("rehome", Keys::Tables(LEGS_POINT_SIZE)),
    (
        "scale",
        Keys::Tables(&[("leg", Keys::Value), ("error", Keys::Value)]),
    ),
    (
        "backlash",
        Keys::Tables(&[("leg", Keys::Value), ("size", Keys::Value)]),
    ),
    (
        "drift",
        Keys::Tables(&[
            ("leg", Keys::Value),
            ("rate", Keys::Value),
            ("total", Keys::Value),
        ]),
    ),
    ("temperature_step", Keys::Tables(LEGS_POINT_SIZE)),
    (
        "ujoint",
        Keys::Tables(&[
            ("leg", Keys::Value),
            ("end", Keys::Value),
            ("offset", Keys::Value),
            ("axis", Keys::Value),
        ]),
    ),
    (
        "clearance",
        Keys::Tables(&[
            ("leg", Keys::Value),
            ("end", Keys::Value),
            ("radius", Keys::Value),
        ]),
    ),
    (
        "deflection",
        Keys::Tables(&[("leg", Keys::Value), ("compliance", Keys::Value)]),
    ),
    (
        "tilted_sensor",
        Keys::Tables(&[("leg", Keys::Value), ("tilt", Keys::Value)]),
    ),
    (
        "load",
        Keys::Table(&[("force", Keys::Value), ("point", Keys::Value)]),
    ),
];

/// A protocol with the faults to plant.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultyProtocol {
    /// The protocol (what [`crate::parse_protocol`] reads).
    pub protocol: Protocol,
    /// The `[faults]` table (empty without one).
    pub faults: Faults,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum RawLegs {
    One(i64),
    Many(Vec<i64>),
}

#[derive(Debug, Deserialize)]
struct RawEntry {
    leg: Option<RawLegs>,
    block: Option<i64>,
    pose: Option<i64>,
    size: Option<f64>,
    error: Option<f64>,
    rate: Option<f64>,
    total: Option<f64>,
    end: Option<String>,
    offset: Option<f64>,
    axis: Option<Vec<f64>>,
    radius: Option<f64>,
    compliance: Option<f64>,
    tilt: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct RawLoad {
    force: Option<Vec<f64>>,
    point: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
struct RawFaults {
    rehome: Option<Vec<RawEntry>>,
    scale: Option<Vec<RawEntry>>,
    backlash: Option<Vec<RawEntry>>,
    drift: Option<Vec<RawEntry>>,
    temperature_step: Option<Vec<RawEntry>>,
    ujoint: Option<Vec<RawEntry>>,
    clearance: Option<Vec<RawEntry>>,
    deflection: Option<Vec<RawEntry>>,
    tilted_sensor: Option<Vec<RawEntry>>,
    load: Option<RawLoad>,
}

#[derive(Debug, Deserialize)]
struct RawFile {
    faults: Option<RawFaults>,
}

fn leg_number(key: &str, n: i64) -> Result<Leg, ModelError> {
    Leg::from_number(n).map_err(|_| invalid(key, KeyProblem::LegOutOfRange { leg: n }))
}

/// The legs of an entry: `leg = n`, `leg = [n, …]`, or every leg when absent.
fn legs(key: &str, raw: &Option<RawLegs>) -> Result<LegSet, ModelError> {
    let key = format!("{key}.leg");
    match raw {
        None => Ok(LegSet::ALL),
        Some(RawLegs::One(n)) => Ok(LegSet::of(&[leg_number(&key, *n)?])),
        Some(RawLegs::Many(v)) => {
            if v.is_empty() {
                return Err(invalid(key, KeyProblem::Empty { what: "legs" }));
            }
            v.iter()
                .enumerate()
                .map(|(i, n)| leg_number(&format!("{key}[{i}]"), *n))
                .collect()
        }
    }
}

/// The one leg of an entry (`leg = n`, required).
fn one_leg(key: &str, raw: &Option<RawLegs>) -> Result<Leg, ModelError> {
    match raw {
        Some(RawLegs::One(n)) => leg_number(&format!("{key}.leg"), *n),
        _ => Err(ModelError::missing_with_hint(
            format!("{key}.leg"),
            "this fault is of one leg: give its number, leg = n",
        )),
    }
}

fn required(key: &str, name: &str, x: Option<f64>, hint: &'static str) -> Result<f64, ModelError> {
    x.ok_or_else(|| ModelError::missing_with_hint(format!("{key}.{name}"), hint))
}

/// A 1-based index as written (`block`, `pose`), 0-based.
fn index(key: &str, name: &str, x: Option<i64>, default: Option<i64>) -> Result<usize, ModelError> {
    let full = format!("{key}.{name}");
    let x = x.or(default).ok_or_else(|| {
        ModelError::missing_with_hint(
            full.clone(),
            "the first [[pair]] block (1-based) whose readings are affected",
        )
    })?;
    if x < 1 {
        return Err(invalid(
            full,
            KeyProblem::IndexOutOfRange {
                index: x,
                count: 0,
                what: format!("{name} (counted from 1)"),
            },
        ));
    }
    Ok((x - 1) as usize)
}

fn session_point(key: &str, e: &RawEntry) -> Result<SessionPoint, ModelError> {
    Ok(SessionPoint {
        block: index(key, "block", e.block, None)?,
        pose: index(key, "pose", e.pose, Some(1))?,
    })
}

fn end(key: &str, e: &Option<String>) -> Result<JointEnd, ModelError> {
    match e.as_deref() {
        Some("base") => Ok(JointEnd::Base),
        Some("platform") => Ok(JointEnd::Platform),
        Some("both") => Ok(JointEnd::Both),
        Some(other) => Err(invalid(
            format!("{key}.end"),
            KeyProblem::UnknownValue {
                value: other.to_string(),
                expected: "\"base\", \"platform\" or \"both\"",
            },
        )),
        None => Err(ModelError::missing_with_hint(
            format!("{key}.end"),
            "which joint: \"base\", \"platform\" or \"both\"",
        )),
    }
}

fn entries<'a>(
    kind: &'static str,
    raw: &'a Option<Vec<RawEntry>>,
) -> impl Iterator<Item = (String, &'a RawEntry)> {
    raw.iter()
        .flatten()
        .enumerate()
        .map(move |(i, e)| (format!("faults.{kind}[{i}]"), e))
}

fn parse_faults(raw: &RawFaults, protocol: &Protocol) -> Result<Faults, ModelError> {
    let mut out = Vec::new();
    for (key, e) in entries("rehome", &raw.rehome) {
        out.push(Fault::Rehome {
            leg: one_leg(&key, &e.leg)?,
            from: session_point(&key, e)?,
            size_mm: required(&key, "size", e.size, "the jump of the reading (mm)")?,
        });
    }
    for (key, e) in entries("scale", &raw.scale) {
        out.push(Fault::Scale {
            leg: one_leg(&key, &e.leg)?,
            error: required(
                &key,
                "error",
                e.error,
                "the relative error s: reading = (1 + s) · true reading",
            )?,
        });
    }
    for (key, e) in entries("backlash", &raw.backlash) {
        out.push(Fault::Backlash {
            legs: legs(&key, &e.leg)?,
            size_mm: required(&key, "size", e.size, "the dead band (mm)")?,
        });
    }
    let n_poses: usize = protocol.pairs.iter().map(|p| poses(&p.motion)).sum();
    for (key, e) in entries("drift", &raw.drift) {
        let rate = match (e.rate, e.total) {
            (Some(r), None) => r,
            (None, Some(t)) => t / n_poses.max(1) as f64,
            (Some(_), Some(_)) => {
                return Err(invalid(
                    format!("{key}.total"),
                    KeyProblem::StrayNoiseParameter {
                        parameter: "total",
                        kind: "`rate`".to_string(),
                        fix: "give the drift per pose (`rate`) or at the last pose (`total`), not both",
                    },
                ));
            }
            (None, None) => {
                return Err(ModelError::missing_with_hint(
                    format!("{key}.rate"),
                    "the drift per pose of session order (mm), or `total`, the drift at the last pose",
                ));
            }
        };
        out.push(Fault::Drift {
            legs: legs(&key, &e.leg)?,
            mm_per_pose: rate,
        });
    }
    for (key, e) in entries("temperature_step", &raw.temperature_step) {
        out.push(Fault::TemperatureStep {
            legs: legs(&key, &e.leg)?,
            from: session_point(&key, e)?,
            size_mm: required(&key, "size", e.size, "the step of the readings (mm)")?,
        });
    }
    for (key, e) in entries("ujoint", &raw.ujoint) {
        let axis = match &e.axis {
            Some(a) => Some(point(&format!("{key}.axis"), a)?),
            None => None,
        };
        out.push(Fault::UJointOffset {
            legs: legs(&key, &e.leg)?,
            end: end(&key, &e.end)?,
            offset_mm: required(
                &key,
                "offset",
                e.offset,
                "the distance between the axes (mm)",
            )?,
            axis,
        });
    }
    for (key, e) in entries("clearance", &raw.clearance) {
        out.push(Fault::Clearance {
            legs: legs(&key, &e.leg)?,
            end: end(&key, &e.end)?,
            radius_mm: required(&key, "radius", e.radius, "the clearance (mm)")?,
        });
    }
    for (key, e) in entries("deflection", &raw.deflection) {
        out.push(Fault::Deflection {
            legs: legs(&key, &e.leg)?,
            mm_per_newton: required(
                &key,
                "compliance",
                e.compliance,
                "the axial compliance (mm per N)",
            )?,
        });
    }
    for (key, e) in entries("tilted_sensor", &raw.tilted_sensor) {
        out.push(Fault::TiltedSensor {
            leg: one_leg(&key, &e.leg)?,
            tilt_deg: required(
                &key,
                "tilt",
                e.tilt,
                "the sensor's angle to the leg (degrees)",
            )?,
        });
    }
    let load = match &raw.load {
        None => None,
        Some(l) => {
            let get = |name: &str, v: &Option<Vec<f64>>| -> Result<Vector3<f64>, ModelError> {
                let key = format!("faults.load.{name}");
                let v = v.as_ref().ok_or_else(|| ModelError::missing(key.clone()))?;
                point(&key, v)
            };
            Some(Load {
                force: get("force", &l.force)?,
                point: match &l.point {
                    Some(_) => get("point", &l.point)?,
                    None => Vector3::zeros(),
                },
            })
        }
    };
    let faults = Faults { faults: out, load };
    faults.validate(protocol)?;
    Ok(faults)
}

/// Parses a protocol file with its `[faults]` table: the protocol as [`crate::parse_protocol`]
/// reads it, the faults checked against it ([`Faults::validate`]), one warning per unknown key
/// (of the protocol or of the table).
///
/// ```
/// use platform_model::{parse_protocol_with_faults, Fault, ParseOptions};
/// let text = "[[pair]]\nclamped = [1, 2]\nangles = [-40, -15, 20, 45]\n\
///             [[pair]]\nclamped = [1, 3]\nangles = [-40, -15, 20, 45]\n\
///             [[faults.rehome]]\nleg = 4\nblock = 2\nsize = 0.1\n";
/// let p = parse_protocol_with_faults(text, &ParseOptions::default())?.value;
/// assert!(matches!(p.faults.faults[0], Fault::Rehome { size_mm, .. } if size_mm == 0.1));
/// let bad = text.replace("block = 2", "block = 3");
/// let err = parse_protocol_with_faults(&bad, &ParseOptions::default()).unwrap_err();
/// assert_eq!(err.key(), Some("faults.rehome[0].block"));
/// # Ok::<(), platform_model::ModelError>(())
/// ```
pub fn parse_protocol_with_faults(
    text: &str,
    opts: &ParseOptions,
) -> Result<Parsed<FaultyProtocol>, ModelError> {
    let protocol = parse_protocol(text, opts)?.value;
    let raw: RawFile = toml::from_str(text).map_err(|e| syntax(e, text))?;
    let mut known: Vec<(&'static str, Keys)> = PROTOCOL_KEYS.to_vec();
    known.push(("faults", Keys::Table(FAULT_KEYS)));
    let warnings = unknown_keys(text, &known)?;
    let faults = match &raw.faults {
        Some(f) => parse_faults(f, &protocol)?,
        None => Faults::default(),
    };
    Ok(Parsed {
        value: FaultyProtocol { protocol, faults },
        warnings,
    })
}

/// Parses a file of faults alone (`simulate --faults FILE`): its `[faults]` table, checked
/// against `protocol` ([`Faults::validate`]); every other key is warned about and ignored.
///
/// ```
/// use platform_model::{parse_faults_file, Fault, Noise, ParseOptions, Protocol,
///     REFERENCE_ANGLES_DEG};
/// let p = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0);
/// let f = parse_faults_file("[[faults.scale]]\nleg = 2\nerror = 1e-3\n", &p)?.value;
/// assert!(matches!(f.faults[0], Fault::Scale { error, .. } if error == 1e-3));
/// let err = parse_faults_file("[[faults.rehome]]\nleg = 4\nblock = 5\nsize = 0.1\n", &p)
///     .unwrap_err();
/// assert_eq!(err.key(), Some("faults.rehome[0].block"));
/// # Ok::<(), platform_model::ModelError>(())
/// ```
pub fn parse_faults_file(text: &str, protocol: &Protocol) -> Result<Parsed<Faults>, ModelError> {
    let raw: RawFile = toml::from_str(text).map_err(|e| syntax(e, text))?;
    let warnings = unknown_keys(text, &[("faults", Keys::Table(FAULT_KEYS))])?;
    let faults = match &raw.faults {
        Some(f) => parse_faults(f, protocol)?,
        None => Faults::default(),
    };
    Ok(Parsed {
        value: faults,
        warnings,
    })
}

fn write_legs(s: &mut String, legs: LegSet) {
    match legs.len() {
        6 => {}
        1 => {
            let _ = writeln!(s, "leg = {}", legs.iter().next().expect("one leg"));
        }
        _ => {
            let n: Vec<String> = legs.iter().map(|l| l.to_string()).collect();
            let _ = writeln!(s, "leg = [{}]", n.join(", "));
        }
    }
}

/// The `[faults]` table of `faults`, to append to a protocol file ([`crate::write_protocol`]);
/// empty when there is no fault and no load. Reading it back gives the same faults (drifts as
/// `rate`).
///
/// ```
/// use platform_model::{parse_protocol_with_faults, write_faults, write_protocol, Fault, Faults,
///     Leg, Noise, ParseOptions, Protocol, SessionPoint, REFERENCE_ANGLES_DEG};
/// let p = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0);
/// let f = Faults::of(vec![Fault::Scale { leg: Leg::from_number(2)?, error: 1e-3 }]);
/// let text = write_protocol(&p, &[]) + &write_faults(&f);
/// let back = parse_protocol_with_faults(&text, &ParseOptions::default())?.value;
/// assert_eq!((back.protocol, back.faults), (p, f));
/// # Ok::<(), platform_model::ModelError>(())
/// ```
pub fn write_faults(faults: &Faults) -> String {
    let mut s = String::new();
    for f in &faults.faults {
        let _ = writeln!(s, "\n[[faults.{}]]", f.kind());
        let at = |s: &mut String, p: &SessionPoint| {
            let _ = writeln!(s, "block = {}\npose = {}", p.block + 1, p.pose + 1);
        };
        match f {
            Fault::Rehome { leg, from, size_mm } => {
                write_legs(&mut s, LegSet::of(&[*leg]));
                at(&mut s, from);
                let _ = writeln!(s, "size = {size_mm:?}");
            }
            Fault::Scale { leg, error } => {
                write_legs(&mut s, LegSet::of(&[*leg]));
                let _ = writeln!(s, "error = {error:?}");
            }
            Fault::Backlash { legs, size_mm } => {
                write_legs(&mut s, *legs);
                let _ = writeln!(s, "size = {size_mm:?}");
            }
            Fault::Drift { legs, mm_per_pose } => {
                write_legs(&mut s, *legs);
                let _ = writeln!(s, "rate = {mm_per_pose:?}");
            }
            Fault::TemperatureStep {
                legs,
                from,
                size_mm,
            } => {
                write_legs(&mut s, *legs);
                at(&mut s, from);
                let _ = writeln!(s, "size = {size_mm:?}");
            }
            Fault::UJointOffset {
                legs,
                end,
                offset_mm,
                axis,
            } => {
                write_legs(&mut s, *legs);
                let _ = writeln!(s, "end = \"{}\"\noffset = {offset_mm:?}", end.as_str());
                if let Some(a) = axis {
                    let _ = writeln!(s, "axis = {}", fmt_list(a.as_slice()));
                }
            }
            Fault::Clearance {
                legs,
                end,
                radius_mm,
            } => {
                write_legs(&mut s, *legs);
                let _ = writeln!(s, "end = \"{}\"\nradius = {radius_mm:?}", end.as_str());
            }
            Fault::Deflection {
                legs,
                mm_per_newton,
            } => {
                write_legs(&mut s, *legs);
                let _ = writeln!(s, "compliance = {mm_per_newton:?}");
            }
            Fault::TiltedSensor { leg, tilt_deg } => {
                write_legs(&mut s, LegSet::of(&[*leg]));
                let _ = writeln!(s, "tilt = {tilt_deg:?}");
            }
        }
    }
    if let Some(l) = &faults.load {
        let _ = writeln!(
            s,
            "\n[faults.load]\nforce = {}\npoint = {}",
            fmt_list(l.force.as_slice()),
            fmt_list(l.point.as_slice())
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::protocol::{Noise, REFERENCE_ANGLES_DEG, write_protocol};

    fn protocol() -> Protocol {
        Protocol::full_model(
            &REFERENCE_ANGLES_DEG,
            Noise::Uniform { amplitude: 0.001 },
            4,
        )
    }

    fn parse(text: &str) -> Result<Parsed<FaultyProtocol>, ModelError> {
        parse_protocol_with_faults(text, &ParseOptions::default())
    }

    #[test]
    fn every_kind_of_fault_reads_back_as_written() {
        let leg = |n| Leg::from_number(n).unwrap();
        let f = Faults {
            faults: vec![
                Fault::Rehome {
                    leg: leg(4),
                    from: SessionPoint { block: 2, pose: 1 },
                    size_mm: 0.1,
                },
                Fault::Scale {
                    leg: leg(2),
                    error: -7e-4,
                },
                Fault::Backlash {
                    legs: LegSet::ALL,
                    size_mm: 0.02,
                },
                Fault::Drift {
                    legs: LegSet::of(&[leg(1), leg(6)]),
                    mm_per_pose: 1.5e-3,
                },
                Fault::TemperatureStep {
                    legs: LegSet::ALL,
                    from: SessionPoint { block: 5, pose: 3 },
                    size_mm: -0.01,
                },
                Fault::UJointOffset {
                    legs: LegSet::of(&[leg(3)]),
                    end: JointEnd::Platform,
                    offset_mm: 0.5,
                    axis: Some(Vector3::new(0.0, 1.0, 0.25)),
                },
                Fault::Clearance {
                    legs: LegSet::ALL,
                    end: JointEnd::Both,
                    radius_mm: 0.004,
                },
                Fault::Deflection {
                    legs: LegSet::ALL,
                    mm_per_newton: 2e-5,
                },
                Fault::TiltedSensor {
                    leg: leg(5),
                    tilt_deg: 2.5,
                },
            ],
            load: Some(Load {
                force: Vector3::new(100.0, 0.0, -2000.0),
                point: Vector3::new(10.0, 0.0, 50.0),
            }),
        };
        let text = write_protocol(&protocol(), &["with faults"]) + &write_faults(&f);
        let back = parse(&text).unwrap();
        assert!(back.warnings.is_empty(), "{:?}", back.warnings);
        assert_eq!(back.value.protocol, protocol());
        assert_eq!(back.value.faults, f);
        // the plain parser does not know the table, and says so
        let plain = parse_protocol(&text, &ParseOptions::default()).unwrap();
        assert_eq!(plain.warnings.len(), 1);
        assert!(plain.warnings[0].to_string().contains("`faults`"));
    }

    #[test]
    fn drift_totals_typos_and_bad_values_are_named() {
        let base = write_protocol(&protocol(), &[]);
        // `total` is the drift at the last of the 24 poses
        let p = parse(&(base.clone() + "[[faults.drift]]\ntotal = 0.048\n")).unwrap();
        assert_eq!(
            p.value.faults.faults[0],
            Fault::Drift {
                legs: LegSet::ALL,
                mm_per_pose: 0.002
            }
        );
        let typo =
            parse(&(base.clone() + "[[faults.scale]]\nleg = 2\nerror = 1e-3\nsize = 1\n")).unwrap();
        assert_eq!(
            typo.warnings[0].to_string(),
            "unknown key `faults.scale[0].size` ignored (known: leg, error)"
        );
        for (text, key) in [
            (
                "[[faults.rehome]]\nleg = 4\nsize = 0.1\n",
                "faults.rehome[0].block",
            ),
            (
                "[[faults.rehome]]\nleg = 4\nblock = 0\nsize = 0.1\n",
                "faults.rehome[0].block",
            ),
            (
                "[[faults.rehome]]\nleg = 9\nblock = 1\nsize = 0.1\n",
                "faults.rehome[0].leg",
            ),
            (
                "[[faults.rehome]]\nleg = [1, 2]\nblock = 1\nsize = 0.1\n",
                "faults.rehome[0].leg",
            ),
            (
                "[[faults.backlash]]\nsize = -0.1\n",
                "faults.backlash[0].size",
            ),
            (
                "[[faults.drift]]\nrate = 1e-3\ntotal = 0.1\n",
                "faults.drift[0].total",
            ),
            (
                "[[faults.ujoint]]\noffset = 0.1\nend = \"top\"\n",
                "faults.ujoint[0].end",
            ),
            (
                "[[faults.tilted_sensor]]\nleg = 2\ntilt = 95\n",
                "faults.tilted_sensor[0].tilt",
            ),
            (
                "[[faults.clearance]]\nend = \"base\"\nradius = 0.01\n",
                "faults.load",
            ),
            ("[faults.load]\npoint = [0, 0, 0]\n", "faults.load.force"),
        ] {
            let err = parse(&(base.clone() + text)).unwrap_err();
            assert_eq!(err.key(), Some(key), "{text}: {err}");
        }
    }
}
