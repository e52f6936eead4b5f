//! The robot file: a nominal or true geometry.

use std::fmt::Write as _;

use nalgebra::Matrix3;
use serde::Deserialize;
use sha2::{Digest, Sha256};

use crate::error::{KeyProblem, ModelError};
use crate::geometry::Geometry;
use crate::num::Num;
use crate::pose::Pose;

use super::keys::{Keys, diagnose_failure, unknown_keys};
use super::values::{
    check_count, check_units, fmt_list, fmt_point, fmt_points, invalid, point, six_points, syntax,
    toml_string, write_comments,
};
use super::{ParseOptions, Parsed};

pub(crate) const ROBOT_KEYS: &[(&str, Keys)] = &[
    ("name", Keys::Value),
    ("units", Keys::Value),
    ("base", Keys::Value),
    ("platform", Keys::Value),
    (
        "home",
        Keys::Table(&[("position", Keys::Value), ("rotation", Keys::Value)]),
    ),
    ("limits", Keys::Table(&[("leg_length", Keys::Value)])),
    // leg length at zero sensor reading, per leg (offsets.md)
    ("offsets", Keys::Value),
    // written by `gough-calib calibrate -o`: what the calibration did not identify (kept from
    // the nominal), e.g. ["base[0]"]; informative, not interpreted
    ("not_identified", Keys::Value),
    // written by `gough-calib calibrate -o`: what the geometry was calibrated from
    ("provenance", Keys::Table(PROVENANCE_KEYS)),
];

const PROVENANCE_KEYS: &[(&str, Keys)] = &[
    ("tool", Keys::Value),
    ("version", Keys::Value),
    ("date", Keys::Value),
    ("command", Keys::Value),
    ("sigma_mm", Keys::Value),
    ("sigma_estimated", Keys::Value),
    (
        "input",
        Keys::Tables(&[
            ("role", Keys::Value),
            ("path", Keys::Value),
            ("sha256", Keys::Value),
        ]),
    ),
];

#[derive(Debug, Deserialize)]
struct RawHome {
    position: Option<Vec<f64>>,
    rotation: Option<Vec<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
struct RawLimits {
    leg_length: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
struct RawRobot {
    name: Option<String>,
    units: Option<String>,
    base: Option<Vec<Vec<f64>>>,
    platform: Option<Vec<Vec<f64>>>,
    home: Option<RawHome>,
    limits: Option<RawLimits>,
    offsets: Option<Vec<f64>>,
    not_identified: Option<Vec<String>>,
    provenance: Option<RawProvenance>,
}

#[derive(Debug, Deserialize)]
struct RawProvenance {
    tool: Option<String>,
    version: Option<String>,
    date: Option<String>,
    command: Option<Vec<String>>,
    sigma_mm: Option<f64>,
    sigma_estimated: Option<bool>,
    input: Option<Vec<RawInput>>,
}

#[derive(Debug, Deserialize)]
struct RawInput {
    role: Option<String>,
    path: Option<String>,
    sha256: Option<String>,
}

/// A robot file as written: the geometry, what a calibration did not identify, and where the
/// geometry comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotFile {
    /// The geometry.
    pub geometry: Geometry,
    /// The `not_identified` key: what a calibration kept from the nominal (e.g. `base[0]`);
    /// informative, not interpreted. Empty when the file has none.
    pub not_identified: Vec<String>,
    /// The `[provenance]` table, if the file has one.
    pub provenance: Option<Provenance>,
}

impl RobotFile {
    /// A file of `geometry` alone (no `not_identified`, no provenance), e.g. a built-in robot.
    pub fn new(geometry: Geometry) -> Self {
        RobotFile {
            geometry,
            not_identified: Vec::new(),
            provenance: None,
        }
    }
}

/// What a calibrated geometry was calibrated from: the `[provenance]` table of a robot file, so
/// that a controller's geometry can be traced to its data.
///
/// ```
/// use platform_model::{Provenance, ProvenanceInput, rfc3339_utc};
/// let p = Provenance {
///     tool: "gough-calib".into(),
///     version: "0.1.0".into(),
///     date: rfc3339_utc(1_700_000_000).unwrap(),
///     command: vec!["gough-calib".into(), "calibrate".into()],
///     sigma_mm: Some(5.8e-4),
///     sigma_estimated: Some(false),
///     inputs: vec![ProvenanceInput::file("measurements", "m.toml", b"home = []\n")],
/// };
/// assert_eq!(p.date, "2023-11-14T22:13:20Z");
/// assert_eq!(p.inputs[0].sha256.as_deref().unwrap().len(), 64);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// The program that wrote the file (`gough-calib`).
    pub tool: String,
    /// Its version.
    pub version: String,
    /// When the file was written: RFC 3339, UTC (`2026-05-20T12:00:00Z`).
    pub date: String,
    /// The command line that wrote it, one argument per entry (empty if unknown).
    pub command: Vec<String>,
    /// σ of one reading (mm) that the calibration's uncertainties are based on.
    pub sigma_mm: Option<f64>,
    /// Whether σ was estimated from the residual (`true`) or given (`false`).
    pub sigma_estimated: Option<bool>,
    /// The inputs, in the order the command names them.
    pub inputs: Vec<ProvenanceInput>,
}

/// One input of a calibration: its role, its name as given, and the SHA-256 of its bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProvenanceInput {
    /// What the input was for (`nominal`, `measurements`).
    pub role: String,
    /// The path as the user gave it, or `builtin:NAME`.
    pub path: String,
    /// SHA-256 of the file's bytes, 64 lowercase hexadecimal digits; `None` for a built-in robot
    /// (the tool's version identifies it).
    pub sha256: Option<String>,
}

impl ProvenanceInput {
    /// An input file, hashed.
    pub fn file(role: impl Into<String>, path: impl Into<String>, contents: &[u8]) -> Self {
        ProvenanceInput {
            role: role.into(),
            path: path.into(),
            sha256: Some(sha256_hex(contents)),
        }
    }

    /// A built-in robot (`builtin:NAME`): no file, no hash.
    pub fn builtin(role: impl Into<String>, spec: impl Into<String>) -> Self {
        ProvenanceInput {
            role: role.into(),
            path: spec.into(),
            sha256: None,
        }
    }
}

/// The SHA-256 of `bytes`, as 64 lowercase hexadecimal digits.
///
/// ```
/// assert_eq!(
///     platform_model::sha256_hex(b"abc"),
///     "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
/// );
/// ```
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    let mut s = String::with_capacity(64);
    for b in digest {
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// The last second [`rfc3339_utc`] can write: 9999-12-31T23:59:59Z.
pub const MAX_RFC3339_SECONDS: u64 = 253_402_300_799;

/// `unix_seconds` after 1970-01-01T00:00:00Z as an RFC 3339 UTC date (`2023-11-14T22:13:20Z`);
/// `None` past the year 9999 (see [`MAX_RFC3339_SECONDS`]).
///
/// ```
/// assert_eq!(platform_model::rfc3339_utc(0).unwrap(), "1970-01-01T00:00:00Z");
/// assert!(platform_model::rfc3339_utc(u64::MAX).is_none());
/// ```
pub fn rfc3339_utc(unix_seconds: u64) -> Option<String> {
    if unix_seconds > MAX_RFC3339_SECONDS {
        return None;
    }
    let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(unix_seconds);
    Some(humantime::format_rfc3339_seconds(t).to_string())
}

/// Parses and validates a robot file, with one warning per unknown key (a typo such as
/// `rotaton` would otherwise silently leave the default rotation).
///
/// ```
/// use platform_model::{parse_robot, ParseOptions};
/// let text = r#"
/// name = "flat"
/// base = [[300,0,0],[150,260,0],[-150,260,0],[-300,0,0],[-150,-260,0],[150,-260,0]]
/// platform = [[100,50,0],[-10,110,0],[-90,60,0],[-90,-60,0],[-10,-110,0],[100,-50,0]]
/// [home]
/// position = [0, 0, 500]
/// rotaton = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
/// "#;
/// let parsed = parse_robot(text, &ParseOptions::default()).unwrap();
/// assert_eq!(parsed.value.name(), "flat");
/// assert_eq!(parsed.value.home().rotation, nalgebra::Matrix3::identity());
/// assert_eq!(parsed.warnings[0].to_string(), "unknown key `home.rotaton` ignored (known: position, rotation)");
/// let err = parse_robot(&text.replace("position = [0, 0, 500]", ""), &ParseOptions::default()).unwrap_err();
/// assert_eq!(err.key(), Some("home.position"));
/// ```
pub fn parse_robot(text: &str, opts: &ParseOptions) -> Result<Parsed<Geometry>, ModelError> {
    parse_robot_file(text, opts).map(|p| Parsed {
        value: p.value.geometry,
        warnings: p.warnings,
    })
}

/// Parses and validates a robot file with its `not_identified` list and `[provenance]` table
/// ([`parse_robot`] keeps only the geometry).
///
/// ```
/// use platform_model::{parse_robot_file, write_robot_file, ParseOptions, RobotFile};
/// let g = platform_model::builtin("nategh-agheli-2009").unwrap();
/// let file = RobotFile::new(g);
/// let back = parse_robot_file(&write_robot_file(&file, &[]), &ParseOptions::default()).unwrap();
/// assert_eq!(back.value, file);
/// assert!(back.value.provenance.is_none());
/// ```
pub fn parse_robot_file(text: &str, opts: &ParseOptions) -> Result<Parsed<RobotFile>, ModelError> {
    parse_robot_unchecked(text, opts).map_err(|e| diagnose_failure(e, text, "robot"))
}

/// [`parse_robot_file`] without the diagnosis of a failure (a file of another kind, a misplaced
/// key).
fn parse_robot_unchecked(
    text: &str,
    _opts: &ParseOptions,
) -> Result<Parsed<RobotFile>, ModelError> {
    let raw: RawRobot = toml::from_str(text).map_err(|e| syntax(e, text))?;
    let warnings = unknown_keys(text, ROBOT_KEYS)?;
    check_units(&raw.units)?;
    let base = six_points("base", &raw.base)?;
    let platform = six_points("platform", &raw.platform)?;
    let home = raw.home.ok_or_else(|| ModelError::missing("home"))?;
    let position = point(
        "home.position",
        home.position
            .as_deref()
            .ok_or_else(|| ModelError::missing("home.position"))?,
    )?;
    let rotation = match &home.rotation {
        None => Matrix3::identity(),
        Some(rows) => {
            check_count("home.rotation", rows, 3, "rows")?;
            let mut m = Matrix3::zeros();
            for (r, row) in rows.iter().enumerate() {
                let v = point(&format!("home.rotation[{r}]"), row)?;
                m.set_row(r, &v.transpose());
            }
            m
        }
    };
    let name = raw.name.unwrap_or_else(|| "unnamed".to_string());
    let mut g = Geometry::new(name, base, platform, Pose::new(rotation, position)).map_err(
        |e| match e {
            ModelError::NotARotation { .. } => e.at_key("home.rotation"),
            ModelError::ZeroLengthLeg { .. } => e.at_key("home"),
            ModelError::CoincidentPlatform { .. } => e.at_key("platform"),
            _ => e.at_key("base"),
        },
    )?;
    if let Some(limits) = raw.limits
        && let Some(stroke) = limits.leg_length
    {
        check_count("limits.leg_length", &stroke, 2, "values [min, max]")?;
        g = g
            .with_stroke([stroke[0], stroke[1]])
            .map_err(|e| e.at_key("limits.leg_length"))?;
    }
    if let Some(o) = raw.offsets {
        check_count("offsets", &o, 6, "offsets (one per leg)")?;
        if let Some((i, x)) = o.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(invalid(
                format!("offsets[{i}]"),
                KeyProblem::NotFinite { value: *x },
            ));
        }
        g = g
            .with_offsets(std::array::from_fn(|i| o[i]))
            .map_err(|e| e.at_key("offsets"))?;
    }
    let not_identified = raw.not_identified.unwrap_or_default();
    let provenance = raw.provenance.map(provenance).transpose()?;
    Ok(Parsed {
        value: RobotFile {
            geometry: g,
            not_identified,
            provenance,
        },
        warnings,
    })
}

/// A required string of the `[provenance]` table.
fn required(key: &str, v: Option<String>) -> Result<String, ModelError> {
    v.ok_or_else(|| ModelError::missing(format!("provenance.{key}")))
}

/// Validates the `[provenance]` table: `tool`, `version` and `date` are required (a table that
/// cannot say who wrote it and when traces nothing); `date` is RFC 3339 in UTC, a hash is 64
/// hexadecimal digits, σ a positive number.
fn provenance(raw: RawProvenance) -> Result<Provenance, ModelError> {
    let tool = required("tool", raw.tool)?;
    let version = required("version", raw.version)?;
    let date = required("date", raw.date)?;
    if humantime::parse_rfc3339(&date).is_err() {
        return Err(invalid(
            "provenance.date",
            KeyProblem::Malformed {
                value: date,
                expected: "an RFC 3339 date in UTC such as 2026-05-20T12:00:00Z",
            },
        ));
    }
    if let Some(s) = raw.sigma_mm
        && !(s.is_finite() && s > 0.0)
    {
        return Err(invalid(
            "provenance.sigma_mm",
            KeyProblem::Malformed {
                value: Num(s).to_string(),
                expected: "a positive number of mm",
            },
        ));
    }
    let mut inputs = Vec::new();
    for (i, r) in raw.input.unwrap_or_default().into_iter().enumerate() {
        let key = |k: &str| format!("provenance.input[{i}].{k}");
        let path = r.path.ok_or_else(|| ModelError::missing(key("path")))?;
        if let Some(h) = &r.sha256
            && !(h.len() == 64 && h.bytes().all(|b| b.is_ascii_hexdigit()))
        {
            return Err(invalid(
                key("sha256"),
                KeyProblem::Malformed {
                    value: h.clone(),
                    expected: "a SHA-256 hash (64 hexadecimal digits)",
                },
            ));
        }
        inputs.push(ProvenanceInput {
            role: r.role.unwrap_or_default(),
            path,
            sha256: r.sha256.map(|h| h.to_ascii_lowercase()),
        });
    }
    Ok(Provenance {
        tool,
        version,
        date,
        command: raw.command.unwrap_or_default(),
        sigma_mm: raw.sigma_mm,
        sigma_estimated: raw.sigma_estimated,
        inputs,
    })
}

/// Writes a robot file; `comment` lines (if any) go at the top as TOML comments (each kept to one
/// line: a name with a newline cannot inject keys).
///
/// ```
/// use platform_model::{parse_robot, write_robot, ParseOptions};
/// let g = platform_model::builtin("nategh-agheli-2009-measured").unwrap();
/// let text = write_robot(&g, &["calibrated"], &[]);
/// assert_eq!(parse_robot(&text, &ParseOptions::default()).unwrap().value, g);
/// ```
///
/// `not_identified` lists what a calibration did not determine (e.g. `base[0]`), written as the
/// `not_identified` key. [`write_robot_file`] also writes a `[provenance]` table.
pub fn write_robot(g: &Geometry, comment: &[&str], not_identified: &[&str]) -> String {
    write_robot_file(
        &RobotFile {
            geometry: g.clone(),
            not_identified: not_identified.iter().map(|k| k.to_string()).collect(),
            provenance: None,
        },
        comment,
    )
}

/// Writes a robot file with its `not_identified` key and `[provenance]` table, if any; it reads
/// back equal ([`parse_robot_file`]).
///
/// ```
/// use platform_model::{parse_robot_file, write_robot_file, ParseOptions, Provenance, RobotFile};
/// let mut file = RobotFile::new(platform_model::builtin("nategh-agheli-2009").unwrap());
/// file.provenance = Some(Provenance {
///     tool: "gough-calib".into(),
///     version: "0.1.0".into(),
///     date: "2026-05-20T12:00:00Z".into(),
///     command: vec![],
///     sigma_mm: None,
///     sigma_estimated: None,
///     inputs: vec![],
/// });
/// let text = write_robot_file(&file, &["calibrated"]);
/// assert!(text.contains("\n[provenance]\n"));
/// assert_eq!(parse_robot_file(&text, &ParseOptions::default()).unwrap().value, file);
/// ```
pub fn write_robot_file(file: &RobotFile, comment: &[&str]) -> String {
    let g = &file.geometry;
    let mut s = String::new();
    write_comments(&mut s, comment);
    let _ = writeln!(s, "name = {}", toml_string(g.name()));
    let _ = writeln!(s, "units = \"mm\"");
    if !file.not_identified.is_empty() {
        let v: Vec<String> = file.not_identified.iter().map(|k| toml_string(k)).collect();
        let _ = writeln!(
            s,
            "# kept from the nominal: the data did not determine these\nnot_identified = [{}]",
            v.join(", ")
        );
    }
    let _ = writeln!(
        s,
        "# base[i]: attachment point A of leg i+1, in the base frame"
    );
    let _ = writeln!(s, "base = {}", fmt_points(g.base()));
    let _ = writeln!(
        s,
        "# platform[i]: attachment point B of leg i+1, in the platform frame"
    );
    let _ = writeln!(s, "platform = {}", fmt_points(g.platform()));
    if let Some(o) = g.offsets() {
        let _ = writeln!(
            s,
            "# leg length at zero sensor reading (mm): length = offset + reading"
        );
        let _ = writeln!(s, "offsets = {}", fmt_list(&o));
    }
    let _ = writeln!(s, "\n[home]");
    let _ = writeln!(s, "position = {}", fmt_point(&g.home().position));
    let rows: Vec<String> = (0..3)
        .map(|r| fmt_point(&g.home().rotation.row(r).transpose()))
        .collect();
    let _ = writeln!(s, "rotation = [{}]", rows.join(", "));
    if let Some([min, max]) = g.stroke() {
        let _ = writeln!(s, "\n[limits]\nleg_length = [{min:?}, {max:?}]");
    }
    if let Some(p) = &file.provenance {
        write_provenance(&mut s, p);
    }
    s
}

/// The `[provenance]` table and its `[[provenance.input]]` blocks.
fn write_provenance(s: &mut String, p: &Provenance) {
    let _ = writeln!(s, "\n# what this geometry was calibrated from");
    let _ = writeln!(s, "[provenance]");
    let _ = writeln!(s, "tool = {}", toml_string(&p.tool));
    let _ = writeln!(s, "version = {}", toml_string(&p.version));
    let _ = writeln!(s, "date = {}", toml_string(&p.date));
    if !p.command.is_empty() {
        let args: Vec<String> = p.command.iter().map(|a| toml_string(a)).collect();
        let _ = writeln!(s, "command = [{}]", args.join(", "));
    }
    if let Some(sigma) = p.sigma_mm {
        let _ = writeln!(s, "sigma_mm = {sigma:?}");
    }
    if let Some(e) = p.sigma_estimated {
        let _ = writeln!(s, "sigma_estimated = {e}");
    }
    for input in &p.inputs {
        let _ = writeln!(s, "\n[[provenance.input]]");
        let _ = writeln!(s, "role = {}", toml_string(&input.role));
        let _ = writeln!(s, "path = {}", toml_string(&input.path));
        if let Some(h) = &input.sha256 {
            let _ = writeln!(s, "sha256 = {}", toml_string(h));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_with_newlines_is_escaped_and_comments_cannot_inject_keys() {
        let g = crate::SymmetricHexapod::default()
            .build()
            .unwrap()
            .renamed("evil\n[limits]\nleg_length = [1.0, 2.0]");
        let text = write_robot(&g, &[g.name()], &["base[0]"]);
        let back = parse_robot(&text, &ParseOptions::default()).unwrap();
        assert!(back.warnings.is_empty(), "{:?}", back.warnings);
        assert_eq!(back.value, g);
        assert_eq!(back.value.stroke(), None);
        // one line, no line of the file starts a table
        assert!(
            text.contains("name = \"evil\\n[limits]\\nleg_length = [1.0, 2.0]\"\n"),
            "{text}"
        );
        assert!(!text.lines().any(|l| l.trim() == "[limits]"), "{text}");
        // quotes, backslashes and any control character round-trip
        let odd = "a \"quoted\" \\ name\u{7}\u{1b}[31m\r\ttab\u{7f}";
        let g = g.renamed(odd);
        let text = write_robot(&g, &[], &[]);
        let line = text.lines().find(|l| l.starts_with("name = ")).unwrap();
        assert!(!line.chars().any(char::is_control), "{line:?}");
        assert_eq!(
            parse_robot(&text, &ParseOptions::default())
                .unwrap()
                .value
                .name(),
            odd
        );
    }
    fn with_provenance() -> RobotFile {
        let g = crate::SymmetricHexapod::default().build().unwrap();
        RobotFile {
            geometry: g,
            not_identified: vec!["base[0]".into(), "offsets[0]".into()],
            provenance: Some(Provenance {
                tool: "gough-calib".into(),
                version: "0.1.0".into(),
                date: rfc3339_utc(1_767_225_600).unwrap(),
                command: vec![
                    "gough-calib".into(),
                    "calibrate".into(),
                    "--measurements".into(),
                    "my \"odd\"\nfile.toml".into(),
                ],
                sigma_mm: Some(1e-3 / 3f64.sqrt()),
                sigma_estimated: Some(true),
                inputs: vec![
                    ProvenanceInput::builtin("nominal", "builtin:x"),
                    ProvenanceInput::file("measurements", "my \"odd\"\nfile.toml", b"data"),
                ],
            }),
        }
    }

    #[test]
    fn provenance_round_trips_and_hostile_strings_cannot_inject_keys() {
        let file = with_provenance();
        let text = write_robot_file(&file, &["calibrated"]);
        let back = parse_robot_file(&text, &ParseOptions::default()).unwrap();
        assert!(back.warnings.is_empty(), "{:?}", back.warnings);
        assert_eq!(back.value, file);
        assert!(text.contains("date = \"2026-01-01T00:00:00Z\"\n"), "{text}");
        // the hash of b"data" (sha256sum)
        assert!(
            text.contains("3a6eb0790f39ac87c94f3856b2dd2c5d110e6811602261a9a923d3bb23adc8b7"),
            "{text}"
        );
        // the geometry alone, as parse_robot gives it, is unchanged by the table
        assert_eq!(
            parse_robot(&text, &ParseOptions::default()).unwrap().value,
            file.geometry
        );
    }

    #[test]
    fn bad_provenance_is_refused_at_its_key_and_typos_are_warned() {
        let text = write_robot_file(&with_provenance(), &[]);
        let cases = [
            (
                "date = \"2026-01-01T00:00:00Z\"",
                "date = \"1 January 2026\"",
                "provenance.date",
                "\"1 January 2026\" is not an RFC 3339 date in UTC",
            ),
            (
                "sha256 = \"3a6e",
                "sha256 = \"zz6e",
                "provenance.input[1].sha256",
                "is not a SHA-256 hash (64 hexadecimal digits)",
            ),
            (
                "sigma_mm = ",
                "sigma_mm = -",
                "provenance.sigma_mm",
                "is not a positive number of mm",
            ),
            (
                "tool = \"gough-calib\"",
                "",
                "provenance.tool",
                "missing key `provenance.tool`",
            ),
            (
                "path = \"builtin:x\"",
                "",
                "provenance.input[0].path",
                "missing key `provenance.input[0].path`",
            ),
        ];
        for (from, to, key, message) in cases {
            assert!(text.contains(from), "{from}");
            let bad = text.replacen(from, to, 1);
            let e = parse_robot(&bad, &ParseOptions::default()).unwrap_err();
            assert_eq!(e.key(), Some(key), "{e}");
            assert!(e.to_string().contains(message), "{e}");
        }
        let typo = text.replace("sigma_estimated", "sigma_estimate");
        let w = parse_robot_file(&typo, &ParseOptions::default())
            .unwrap()
            .warnings;
        assert_eq!(w.len(), 1);
        assert!(
            w[0].to_string()
                .starts_with("unknown key `provenance.sigma_estimate` ignored"),
            "{}",
            w[0]
        );
    }
}
