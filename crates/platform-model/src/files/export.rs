//! Geometry for controllers: LinuxCNC's `genhexkins` (HAL `setp` lines) and a plain JSON
//! document.
//!
//! ## genhexkins
//!
//! LinuxCNC's hexapod kinematics (`src/emc/kinematics/genhexkins.c`, LinuxCNC 2.9) holds, per
//! strut i = 0..5, the base joint `b[i]` in base (world) coordinates — the pins
//! `genhexkins.base.i.{x,y,z}` — and the platform joint `a[i]` in platform coordinates —
//! `genhexkins.platform.i.{x,y,z}`. Its pose is `(x, y, z, a, b, c)`: the platform frame's origin
//! in the world frame and roll, pitch, yaw in degrees, with the rotation (posemath's
//! `pmRpyMatConvert`)
//!
//! ```text
//! R = Rz(c) · Ry(b) · Rx(a),
//! ```
//!
//! and a joint position is a strut length, the inverse kinematics `|t + R a[i] − b[i]|`, the
//! same as gough-calib's `Lᵢ = |Aᵢ − (R Bᵢ + p)|`. So leg k (1..6) is strut k − 1 with
//! `b[k−1] = A_k` and `a[k−1] = B_k` in the robot file's frames, unchanged. (genhexkins adds
//! `spindle-offset + tool-offset` to the z of every `a[i]` and `b[i]`: a shift of both frames
//! along z that changes no strut length; and with `screw-lead ≠ 0` it adds a correction for
//! non-captive screws in cardan joints, which this geometry does not model: it must stay 0.)
//!
//! Its forward kinematics is Newton's method on `(x, y, z, roll, pitch, yaw)` from the last pose
//! (at start the INI's `[TRAJ] HOME`), with the inverse Jacobian rows `[uᵢᵀ, ((R aᵢ) × uᵢ)ᵀ]`
//! (`uᵢ` the unit strut vector; the angular columns are those of an angular velocity, applied to
//! the roll–pitch–yaw angles as if they were one), stopping when every strut length is within
//! `convergence-criterion` (default 1e-9) of the joint, failing after `limit-iterations` (120) or
//! when the sum of |length errors| exceeds `max-error` (500).
//!
//! [`write_linuxcnc_hal`] writes the 36 `setp` lines, each value in Rust's shortest round-trip
//! form (HAL parses it with `strtod`: genhexkins holds exactly the robot's `f64`), under a
//! commented block saying which leg is which joint, the frames, the home pose and strut lengths
//! and where the leg-sensor offsets go in the INI. Nothing else: the file is `source`d after
//! `loadrt genhexkins`. HAL reads lines of at most 1023 bytes (`fgets`), and a longer line would
//! go on as a command: every comment line is kept well below that.

use std::fmt::Write as _;

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use super::robot::{Provenance, RobotFile};

/// The longest comment line written into a HAL file, in bytes (HAL's limit is 1023).
pub const HAL_COMMENT_WIDTH: usize = 200;

/// The output formats of [`export`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// LinuxCNC HAL `setp` lines for `genhexkins` ([`write_linuxcnc_hal`]).
    LinuxCnc,
    /// A plain JSON geometry document ([`write_geometry_json`]).
    Json,
}

/// Writes `robot` (read from `source`, as the user named it) in `format`.
pub fn export(robot: &RobotFile, source: &str, format: ExportFormat) -> String {
    match format {
        ExportFormat::LinuxCnc => write_linuxcnc_hal(robot, source),
        ExportFormat::Json => write_geometry_json(robot, source),
    }
}

/// The roll, pitch and yaw (degrees) of a rotation as LinuxCNC's A, B, C: `R = Rz(c) Ry(b)
/// Rx(a)` (posemath's `pmMatRpyConvert`, including its choice at pitch ±90°, where only a + c or
/// a − c is determined and yaw is set to 0).
///
/// ```
/// use platform_model::files::export::{genhexkins_rotation, genhexkins_rpy_deg};
/// let r = genhexkins_rotation([10.0, -20.0, 30.0]);
/// let [a, b, c] = genhexkins_rpy_deg(&r);
/// approx::assert_relative_eq!(a, 10.0, epsilon = 1e-12);
/// approx::assert_relative_eq!(b, -20.0, epsilon = 1e-12);
/// approx::assert_relative_eq!(c, 30.0, epsilon = 1e-12);
/// ```
pub fn genhexkins_rpy_deg(r: &Matrix3<f64>) -> [f64; 3] {
    // posemath's RPY_P_FUZZ
    const FUZZ: f64 = 1e-15;
    let pitch = (-r[(2, 0)]).atan2(r[(0, 0)].hypot(r[(1, 0)]));
    let half_pi = std::f64::consts::FRAC_PI_2;
    let (roll, pitch, yaw) = if (pitch - half_pi).abs() < FUZZ {
        (r[(0, 1)].atan2(r[(1, 1)]), half_pi, 0.0)
    } else if (pitch + half_pi).abs() < FUZZ {
        (-r[(0, 1)].atan2(r[(1, 1)]), -half_pi, 0.0)
    } else {
        (
            r[(2, 1)].atan2(r[(2, 2)]),
            pitch,
            r[(1, 0)].atan2(r[(0, 0)]),
        )
    };
    // + 0.0: no "-0.0" in a file a person reads
    [roll, pitch, yaw].map(|x| x.to_degrees() + 0.0)
}

/// The rotation of LinuxCNC's A, B, C (roll, pitch, yaw in degrees): `Rz(c) Ry(b) Rx(a)`, as
/// posemath's `pmRpyMatConvert` computes it.
pub fn genhexkins_rotation(rpy_deg: [f64; 3]) -> Matrix3<f64> {
    let [a, b, c] = rpy_deg.map(f64::to_radians);
    let (sg, cg) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sa, ca) = c.sin_cos();
    Matrix3::new(
        ca * cb,
        ca * sb * sg - sa * cg,
        ca * sb * cg + sa * sg,
        sa * cb,
        sa * sb * sg + ca * cg,
        sa * sb * cg - ca * sg,
        -sb,
        cb * sg,
        cb * cg,
    )
}

/// Appends `text` as `# ` comment lines of at most [`HAL_COMMENT_WIDTH`] bytes: control
/// characters become `?`, newlines start another comment line, and a long line is cut (on a
/// character boundary) and goes on in the next one, so that no line can reach HAL's 1023-byte
/// limit and spill over into a command.
fn hal_comment(s: &mut String, text: &str) {
    for part in text.split(['\n', '\r']) {
        let clean: String = part
            .chars()
            .map(|c| if c.is_control() { '?' } else { c })
            .collect();
        let mut rest = clean.as_str();
        if rest.is_empty() {
            s.push_str("#\n");
        }
        while !rest.is_empty() {
            let width = HAL_COMMENT_WIDTH - 2;
            let cut = if rest.len() <= width {
                rest.len()
            } else {
                let mut cut = width;
                while !rest.is_char_boundary(cut) {
                    cut -= 1;
                }
                // at the last space if there is one in the second half of the line
                match rest[..cut].rfind(' ') {
                    Some(space) if space > width / 2 => space + 1,
                    _ => cut,
                }
            };
            let (line, tail) = rest.split_at(cut);
            let _ = writeln!(s, "# {}", line.trim_end());
            rest = tail;
        }
    }
}

fn fmt3(v: &Vector3<f64>) -> String {
    format!("{:?} {:?} {:?}", v.x, v.y, v.z)
}

/// The provenance of a calibrated robot, as comment lines.
fn provenance_lines(p: &Provenance) -> Vec<String> {
    let mut lines = vec![format!(
        "calibrated by {} {} on {}",
        p.tool, p.version, p.date
    )];
    if let Some(sigma) = p.sigma_mm {
        let how = match p.sigma_estimated {
            Some(true) => " (estimated from the residual)",
            Some(false) => " (given)",
            None => "",
        };
        lines.push(format!("sigma of one reading: {sigma:?} mm{how}"));
    }
    for i in &p.inputs {
        lines.push(format!(
            "{} {}: sha256 {}",
            if i.role.is_empty() { "input" } else { &i.role },
            i.path,
            i.sha256.as_deref().unwrap_or("- (built-in)")
        ));
    }
    if !p.command.is_empty() {
        lines.push(format!("command: {}", p.command.join(" ")));
    }
    lines
}

/// The `setp` lines of every `genhexkins` base and platform pin for `robot`, under a commented
/// block: which leg is which joint, the frames, the home pose (for `[TRAJ] HOME`) and home strut
/// lengths, how leg readings become strut lengths (the offsets and the INI's `HOME_OFFSET`), and
/// the provenance. See the [module documentation](self).
///
/// ```
/// use platform_model::{builtin, files::export::write_linuxcnc_hal, RobotFile};
/// let g = builtin("nategh-agheli-2009").unwrap();
/// let hal = write_linuxcnc_hal(&RobotFile::new(g.clone()), "builtin:nategh-agheli-2009");
/// let setp: Vec<&str> = hal.lines().filter(|l| !l.starts_with('#') && !l.is_empty()).collect();
/// assert_eq!(setp.len(), 36);
/// assert!(setp.iter().all(|l| l.starts_with("setp genhexkins.")));
/// assert_eq!(setp[0], format!("setp genhexkins.base.0.x {:?}", g.base()[0].x));
/// ```
pub fn write_linuxcnc_hal(robot: &RobotFile, source: &str) -> String {
    let g = &robot.geometry;
    let mut s = String::new();
    let mut c = |text: &str| hal_comment(&mut s, text);
    c(&format!(
        "LinuxCNC genhexkins geometry of hexapod `{}` ({source}), written by gough-calib {}.",
        g.name(),
        env!("CARGO_PKG_VERSION")
    ));
    c("Use it after the kinematics is loaded:   loadrt genhexkins");
    c("                                         source THIS_FILE");
    c("Nothing but comments and the setp of genhexkins.base.N.{x,y,z} and");
    c("genhexkins.platform.N.{x,y,z} follows, each value in full (shortest round-trip form).");
    c("");
    c("Units: millimetres; the INI must say [TRAJ] LINEAR_UNITS = mm.");
    c("Legs and joints: leg k of gough-calib (1..6) is genhexkins strut N = k-1: [JOINT_N] in the");
    c("INI, joint.N.* in HAL. A joint position is a strut length: the distance (mm) from the base");
    c("joint centre to the platform joint centre.");
    c(
        "Frames: genhexkins.base.N is base point A of leg N+1 in the base frame, which is LinuxCNC's",
    );
    c("world frame; genhexkins.platform.N is platform point B of leg N+1 in the platform frame.");
    c(
        "The pose X Y Z A B C is that of the platform frame in the base frame: X Y Z its origin (mm),",
    );
    c(
        "A B C roll, pitch, yaw (degrees), rotation = Rz(C) Ry(B) Rx(A). These are the frames of the",
    );
    c("robot file (for a calibrated robot: the frames of its nominal).");
    c("genhexkins adds genhexkins.spindle-offset + genhexkins.tool-offset to the z of every base");
    c("and platform point: at 0 (the default) the pose is the platform frame's; otherwise both");
    c("frames move along z by that amount, which changes no strut length.");
    c("genhexkins.screw-lead must stay 0 (the default): this geometry models a strut as the");
    c("distance between joint centres, with no screw-lead correction on top.");
    c("");
    let home = g.home();
    let [a, b, cc] = genhexkins_rpy_deg(&home.rotation);
    c("Home pose (the robot file's [home]), the first guess of genhexkins's forward kinematics:");
    c(&format!(
        "  [TRAJ] HOME = {} {a:?} {b:?} {cc:?}",
        fmt3(&home.position)
    ));
    let lengths = g.home_lengths();
    let offsets = g.offsets();
    c("Home strut lengths (mm), the joint positions at the home pose ([JOINT_N] HOME to return");
    c("there after homing), and the leg-sensor offsets:");
    for (i, l) in lengths.iter().enumerate() {
        let o = offsets.map_or("-".to_string(), |o| format!("{:?}", o[i]));
        c(&format!(
            "  leg {}  [JOINT_{i}]  home length {l:?}  offset {o}",
            i + 1
        ));
    }
    c("");
    match offsets {
        Some(_) => {
            c(
                "From leg readings to strut lengths: strut length = offset + reading, the offset being",
            );
            c(
                "the length at zero sensor reading (the reading in mm, growing as the leg lengthens).",
            );
            c(
                " - absolute sensors: [JOINT_N] HOME_ABSOLUTE_ENCODER = 1 (or 2) and HOME_OFFSET = the",
            );
            c(
                "   offset of leg N+1, with joint.N.motor-pos-fb the reading: at homing LinuxCNC sets the",
            );
            c("   joint position to motor-pos-fb + HOME_OFFSET;");
            c(
                " - incremental sensors with home switches: HOME_OFFSET = the strut length at the switch,",
            );
            c("   that is the offset plus the reading there;");
            c(
                " - no switches (HOME_SEARCH_VEL = 0), homed at the home pose: HOME_OFFSET = the home",
            );
            c("   length above.");
        }
        None => {
            c(
                "This robot has no offsets: its geometry was calibrated from strut lengths, and the zero",
            );
            c(
                "of the leg sensors is not known from it. Give LinuxCNC strut lengths: HOME_OFFSET of",
            );
            c(
                "[JOINT_N] = the strut length at its home switch, measured (or, homed at the home pose",
            );
            c("with HOME_SEARCH_VEL = 0, the home length above). Calibrate with readings");
            c("(quantity = \"reading\") to have the offsets identified.");
        }
    }
    if let Some([min, max]) = g.stroke() {
        c(&format!(
            "Stroke of every leg: {min:?} to {max:?} mm ([JOINT_N] MIN_LIMIT, MAX_LIMIT)."
        ));
    }
    if !robot.not_identified.is_empty() {
        c(&format!(
            "Not identified by the calibration, kept from the nominal: {}.",
            robot.not_identified.join(", ")
        ));
    }
    if let Some(p) = &robot.provenance {
        c("");
        for line in provenance_lines(p) {
            c(&line);
        }
    }
    s.push('\n');
    for (i, p) in g.base().iter().enumerate() {
        for (axis, v) in ["x", "y", "z"].iter().zip(p.iter()) {
            let _ = writeln!(s, "setp genhexkins.base.{i}.{axis} {v:?}");
        }
    }
    for (i, p) in g.platform().iter().enumerate() {
        for (axis, v) in ["x", "y", "z"].iter().zip(p.iter()) {
            let _ = writeln!(s, "setp genhexkins.platform.{i}.{axis} {v:?}");
        }
    }
    s
}

/// The JSON geometry document ([`write_geometry_json`]).
#[derive(Debug, Serialize)]
struct GeometryDocument<'a> {
    format: &'static str,
    format_version: u32,
    name: &'a str,
    source: &'a str,
    units: &'static str,
    frames: &'static str,
    base: Vec<[f64; 3]>,
    platform: Vec<[f64; 3]>,
    offsets_mm: Option<[f64; 6]>,
    home: HomeDocument,
    stroke_mm: Option<[f64; 2]>,
    not_identified: &'a [String],
    provenance: Option<ProvenanceDocument<'a>>,
}

#[derive(Debug, Serialize)]
struct HomeDocument {
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    rpy_deg: [f64; 3],
    lengths_mm: [f64; 6],
}

#[derive(Debug, Serialize)]
struct ProvenanceDocument<'a> {
    tool: &'a str,
    version: &'a str,
    date: &'a str,
    command: &'a [String],
    sigma_mm: Option<f64>,
    sigma_estimated: Option<bool>,
    inputs: Vec<InputDocument<'a>>,
}

#[derive(Debug, Serialize)]
struct InputDocument<'a> {
    role: &'a str,
    path: &'a str,
    sha256: Option<&'a str>,
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A plain JSON document of `robot`'s geometry: `base` and `platform` (six `[x, y, z]`, leg
/// order), `offsets_mm` (or `null`), `home` (`position`, `rotation` rows, `rpy_deg` as LinuxCNC's
/// A B C, `lengths_mm`), `stroke_mm` (or `null`), `units`, `frames`, `not_identified` and
/// `provenance` (or `null`); numbers in shortest round-trip form.
///
/// ```
/// use platform_model::{builtin, files::export::write_geometry_json, RobotFile};
/// let g = builtin("nategh-agheli-2009").unwrap();
/// let text = write_geometry_json(&RobotFile::new(g.clone()), "builtin:nategh-agheli-2009");
/// let v: serde_json::Value = serde_json::from_str(&text).unwrap();
/// assert_eq!(v["base"][1][0].as_f64().unwrap(), g.base()[1].x);
/// assert_eq!(v["units"], "mm");
/// assert!(v["provenance"].is_null());
/// ```
pub fn write_geometry_json(robot: &RobotFile, source: &str) -> String {
    let g = &robot.geometry;
    let home = g.home();
    let r = &home.rotation;
    let doc = GeometryDocument {
        format: "gough-calib geometry",
        format_version: 1,
        name: g.name(),
        source,
        units: "mm",
        frames: "base[i]: attachment point A of leg i+1 in the base frame; platform[i]: point B \
                 of leg i+1 in the platform frame; home: the platform frame in the base frame, \
                 x -> rotation x + position; rpy_deg: roll, pitch, yaw with rotation = \
                 Rz(yaw) Ry(pitch) Rx(roll) (LinuxCNC's A, B, C)",
        base: g.base().iter().map(arr).collect(),
        platform: g.platform().iter().map(arr).collect(),
        offsets_mm: g.offsets(),
        home: HomeDocument {
            position: arr(&home.position),
            rotation: [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
            rpy_deg: genhexkins_rpy_deg(r),
            lengths_mm: g.home_lengths(),
        },
        stroke_mm: g.stroke(),
        not_identified: &robot.not_identified,
        provenance: robot.provenance.as_ref().map(|p| ProvenanceDocument {
            tool: &p.tool,
            version: &p.version,
            date: &p.date,
            command: &p.command,
            sigma_mm: p.sigma_mm,
            sigma_estimated: p.sigma_estimated,
            inputs: p
                .inputs
                .iter()
                .map(|i| InputDocument {
                    role: &i.role,
                    path: &i.path,
                    sha256: i.sha256.as_deref(),
                })
                .collect(),
        }),
    };
    let mut text = serde_json::to_string_pretty(&doc).unwrap_or_default();
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ParseOptions, parse_robot_file};

    /// The setp values of a HAL file, by pin name.
    fn pins(hal: &str) -> Vec<(String, f64)> {
        hal.lines()
            .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
            .map(|l| {
                let t: Vec<&str> = l.split_whitespace().collect();
                assert_eq!(t.len(), 3, "{l}");
                assert_eq!(t[0], "setp", "{l}");
                (t[1].to_string(), t[2].parse().unwrap())
            })
            .collect()
    }

    #[test]
    fn every_pin_once_with_the_exact_value() {
        let g = crate::builtin("nategh-agheli-2009-measured").unwrap();
        let p = pins(&write_linuxcnc_hal(&RobotFile::new(g.clone()), "x"));
        assert_eq!(p.len(), 36);
        for (i, (a, b)) in g.base().iter().zip(g.platform()).enumerate() {
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                let base = format!("genhexkins.base.{i}.{axis}");
                let plat = format!("genhexkins.platform.{i}.{axis}");
                let find = |n: &str| {
                    p.iter()
                        .filter(|(m, _)| m == n)
                        .map(|x| x.1)
                        .collect::<Vec<f64>>()
                };
                assert_eq!(find(&base), vec![a[k]], "{base}");
                assert_eq!(find(&plat), vec![b[k]], "{plat}");
            }
        }
    }

    #[test]
    fn rpy_matches_posemath_and_inverts_away_from_gimbal_lock() {
        // pmRpyMatConvert is Rz(yaw) Ry(pitch) Rx(roll)
        let [a, b, c] = [0.3f64, -0.7, 2.1];
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), a);
        let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), b);
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), c);
        let r = (rz * ry * rx).into_inner();
        let m = genhexkins_rotation([a, b, c].map(f64::to_degrees));
        assert!((m - r).amax() < 1e-15, "{m} vs {r}");
        let back = genhexkins_rpy_deg(&r);
        for (x, y) in back.iter().zip([a, b, c]) {
            assert!((x - y.to_degrees()).abs() < 1e-12, "{back:?}");
        }
        // pitch +90°: roll − yaw is what is determined; posemath puts it all in roll
        let r = genhexkins_rotation([20.0, 90.0, 0.0]);
        let [a, b, c] = genhexkins_rpy_deg(&r);
        assert!((b - 90.0).abs() < 1e-12 && c == 0.0, "{a} {b} {c}");
        assert!((genhexkins_rotation([a, b, c]) - r).amax() < 1e-12);
    }

    #[test]
    fn long_and_hostile_names_stay_in_comments() {
        // a name that would put a command past HAL's 1023-byte line limit, or on a new line
        let evil = format!(
            "{}setp genhexkins.screw-lead 5\nsetp genhexkins.base.0.x 1\r$HOME [EMC]MACHINE é",
            "é".repeat(700)
        );
        let g = crate::builtin("nategh-agheli-2009").unwrap().renamed(evil);
        let hal = write_linuxcnc_hal(&RobotFile::new(g.clone()), "a\npath");
        for line in hal.lines() {
            assert!(
                line.len() <= HAL_COMMENT_WIDTH,
                "{} bytes: {line}",
                line.len()
            );
            assert!(!line.chars().any(char::is_control), "{line:?}");
        }
        assert_eq!(pins(&hal).len(), 36);
        assert!(pins(&hal).iter().all(|(n, _)| n != "genhexkins.screw-lead"));
    }

    #[test]
    fn json_reads_back_exactly_with_provenance() {
        let text = write_robot_with_provenance();
        let file = parse_robot_file(&text, &ParseOptions::default())
            .unwrap()
            .value;
        let json = write_geometry_json(&file, "cal.toml");
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let g = &file.geometry;
        for i in 0..6 {
            for k in 0..3 {
                assert_eq!(v["base"][i][k].as_f64().unwrap(), g.base()[i][k]);
                assert_eq!(v["platform"][i][k].as_f64().unwrap(), g.platform()[i][k]);
            }
            assert_eq!(
                v["home"]["lengths_mm"][i].as_f64().unwrap(),
                g.home_lengths()[i]
            );
        }
        let p = &v["provenance"];
        assert_eq!(p["date"], "2026-01-02T03:04:05Z");
        assert_eq!(p["sigma_mm"].as_f64().unwrap(), 5.773502691896258e-4);
        assert_eq!(p["inputs"][1]["sha256"].as_str().unwrap().len(), 64);
        assert!(p["inputs"][0]["sha256"].is_null());
        let hal = write_linuxcnc_hal(&file, "cal.toml");
        assert!(hal.contains("# calibrated by gough-calib 9.9.9 on 2026-01-02T03:04:05Z\n"));
        assert!(hal.contains("# sigma of one reading: 0.0005773502691896258 mm (given)\n"));
        assert!(hal.contains("# measurements m.toml: sha256 "), "{hal}");
        assert!(hal.contains("offsets"), "{hal}");
    }

    fn write_robot_with_provenance() -> String {
        use crate::{Provenance, ProvenanceInput, write_robot_file};
        let g = crate::builtin("nategh-agheli-2009")
            .unwrap()
            .with_offsets([500.0, 501.0, 502.0, 503.0, 504.0, 505.0])
            .unwrap();
        let file = RobotFile {
            geometry: g,
            not_identified: vec!["base[0]".into()],
            provenance: Some(Provenance {
                tool: "gough-calib".into(),
                version: "9.9.9".into(),
                date: "2026-01-02T03:04:05Z".into(),
                command: vec!["gough-calib".into(), "calibrate".into()],
                sigma_mm: Some(0.001 / 3f64.sqrt()),
                sigma_estimated: Some(false),
                inputs: vec![
                    ProvenanceInput::builtin("nominal", "builtin:nategh-agheli-2009"),
                    ProvenanceInput::file("measurements", "m.toml", b"x"),
                ],
            }),
        };
        write_robot_file(&file, &[])
    }
}
