//! The robot file: a nominal or true geometry.

use std::fmt::Write as _;

use nalgebra::Matrix3;
use serde::Deserialize;

use crate::error::{KeyProblem, ModelError};
use crate::geometry::Geometry;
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
    parse_robot_unchecked(text, opts).map_err(|e| diagnose_failure(e, text, "robot"))
}

/// [`parse_robot`] without the diagnosis of a failure (a file of another kind, a misplaced key).
fn parse_robot_unchecked(text: &str, _opts: &ParseOptions) -> Result<Parsed<Geometry>, ModelError> {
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
    Ok(Parsed { value: g, warnings })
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
/// `not_identified` key.
pub fn write_robot(g: &Geometry, comment: &[&str], not_identified: &[&str]) -> String {
    let mut s = String::new();
    write_comments(&mut s, comment);
    let _ = writeln!(s, "name = {}", toml_string(g.name()));
    let _ = writeln!(s, "units = \"mm\"");
    if !not_identified.is_empty() {
        let v: Vec<String> = not_identified.iter().map(|k| toml_string(k)).collect();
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
    s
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
}
