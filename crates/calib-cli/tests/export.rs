//! `gough-calib export` end to end: the HAL file loaded into LinuxCNC's own genhexkins (through
//! `halrun`) with every pin read back; our forward kinematics against a Newton iteration of the
//! kind genhexkins runs, on the geometry parsed back from the HAL file; the provenance of
//! `calibrate -o` carried into the exports; and the failures.
//!
//! The LinuxCNC tests need Debian's `linuxcnc-uspace` (`halrun` on PATH). Where it is missing they
//! skip with a message, unless `GOUGH_CALIB_REQUIRE_LINUXCNC=1` (set by `.ci/run`, which installs
//! the package): then a missing `halrun` fails the test.

mod support;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use forward_kinematics::{SolveOptions, TrackOptions, solve_all, track};
use nalgebra::{Matrix3, Matrix6, Rotation3, Unit, Vector3, Vector6};
use platform_model::{Geometry, ParseOptions, Pose, parse_robot_file};
use support::{assert_fails, gough_calib, ok, s, stdout};

const REQUIRE: &str = "GOUGH_CALIB_REQUIRE_LINUXCNC";

/// One HAL session at a time: HAL's shared memory is one per machine.
static HAL: Mutex<()> = Mutex::new(());

fn on_path(program: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(program))
            .find(|p| p.is_file())
    })
}

/// `halrun` and a Python with LinuxCNC's `hal` module, or `None` (the test then skips) unless
/// [`REQUIRE`] is set, which makes their absence a failure.
fn linuxcnc() -> Option<(PathBuf, PathBuf)> {
    let required = std::env::var(REQUIRE).is_ok_and(|v| v == "1");
    let halrun = on_path("halrun");
    let python = ["/usr/bin/python3"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.is_file());
    match (halrun, python) {
        (Some(h), Some(p)) => Some((h, p)),
        _ if required => panic!(
            "{REQUIRE}=1 but halrun (Debian package linuxcnc-uspace) or /usr/bin/python3 is \
             missing: the LinuxCNC test must run here"
        ),
        _ => {
            eprintln!(
                "SKIPPED: LinuxCNC's halrun is not on PATH (install Debian's linuxcnc-uspace to \
                 run this test; {REQUIRE}=1 makes its absence an error)"
            );
            None
        }
    }
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Runs a HAL script with `halrun -f` in `dir` and returns its standard output. As root (CI), the
/// realtime part runs as `nobody` (`RTAPI_UID`) with its socket in `dir`, as LinuxCNC's uspace
/// build needs.
fn halrun(halrun: &Path, dir: &Path, script: &str) -> String {
    let _one = HAL.lock().unwrap_or_else(|e| e.into_inner());
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(dir, fs::Permissions::from_mode(0o777)).unwrap();
    }
    let file = dir.join("session.hal");
    fs::write(&file, script).unwrap();
    let mut c = Command::new("timeout");
    c.arg("120")
        .arg(halrun)
        .arg("-f")
        .arg(&file)
        .current_dir(dir);
    c.env("RTAPI_FIFO_PATH", dir.join("rtapi_fifo"));
    if is_root() {
        c.env("RTAPI_UID", "65534");
    }
    let o = c.output().expect("halrun runs");
    let (out, err) = (stdout(&o), support::stderr(&o));
    assert!(o.status.success(), "halrun failed: {out}\n{err}");
    out
}

/// The `setp` lines of a HAL file, by pin, checking that nothing else is in it.
fn setp_pins(hal: &str) -> BTreeMap<String, f64> {
    let mut pins = BTreeMap::new();
    for line in hal.lines() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let w: Vec<&str> = t.split_whitespace().collect();
        assert!(w.len() == 3 && w[0] == "setp", "not a setp line: {line}");
        let before = pins.insert(w[1].to_string(), w[2].parse::<f64>().unwrap());
        assert!(before.is_none(), "{} set twice", w[1]);
    }
    pins
}

/// The genhexkins geometry of a HAL file: base and platform joints, strut order.
fn hal_geometry(hal: &str) -> ([Vector3<f64>; 6], [Vector3<f64>; 6]) {
    let pins = setp_pins(hal);
    let point = |kind: &str, i: usize| {
        Vector3::from_fn(|k, _| pins[&format!("genhexkins.{kind}.{i}.{}", ["x", "y", "z"][k])])
    };
    (
        std::array::from_fn(|i| point("base", i)),
        std::array::from_fn(|i| point("platform", i)),
    )
}

/// The `[TRAJ] HOME = x y z a b c` of the comments.
fn traj_home(hal: &str) -> [f64; 6] {
    let line = hal
        .lines()
        .find_map(|l| l.strip_prefix("#   [TRAJ] HOME = "))
        .expect("a [TRAJ] HOME line");
    let v: Vec<f64> = line
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    v.try_into().unwrap()
}

/// posemath's `pmRpyMatConvert`: Rz(yaw) Ry(pitch) Rx(roll), angles in radians.
fn rpy_matrix(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    (Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), pitch)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), roll))
    .into_inner()
}

/// genhexkins's forward kinematics, as `genhexKinematicsForward` (LinuxCNC 2.9) runs it: Newton
/// on (x, y, z, roll, pitch, yaw) from `start` (degrees for the angles, as the pose pins), the
/// inverse Jacobian rows `[u, (R a) × u]` (angular-velocity columns applied to the angles),
/// `delta = J⁻¹ (length − joint)` subtracted, stopping after the iteration in which every
/// |length − joint| ≤ `criterion` (the pin `convergence-criterion`, default 1e-9); failing when the previous iteration's Σ|length − joint| >
/// `max_error` or after `limit` iterations. Returns the pose (degrees) and the iterations.
fn genhexkins_forward(
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    joints: &[f64; 6],
    start: [f64; 6],
    criterion: f64,
) -> Result<([f64; 6], usize), &'static str> {
    // genhexkins's defaults of limit-iterations and max-error
    let (limit, max_error) = (120, 500.0);
    let mut t = Vector3::new(start[0], start[1], start[2]);
    let mut rpy = Vector3::new(start[3], start[4], start[5]).map(f64::to_radians);
    let mut conv_err = 1.0f64;
    let mut iteration = 0;
    loop {
        if conv_err.abs() > max_error {
            return Err("max-error exceeded");
        }
        iteration += 1;
        if iteration > limit {
            return Err("limit-iterations exceeded");
        }
        let r = rpy_matrix(rpy.x, rpy.y, rpy.z);
        let mut diff = Vector6::zeros();
        let mut inv_j = Matrix6::zeros();
        for i in 0..6 {
            let ra = r * platform[i];
            let strut = t + ra - base[i];
            let u = strut.normalize();
            diff[i] = strut.norm() - joints[i];
            let m = ra.cross(&u);
            for k in 0..3 {
                inv_j[(i, k)] = u[k];
                inv_j[(i, 3 + k)] = m[k];
            }
        }
        let delta = inv_j.lu().solve(&diff).ok_or("singular Jacobian")?;
        t -= delta.fixed_rows::<3>(0);
        rpy -= delta.fixed_rows::<3>(3);
        conv_err = diff.iter().map(|d| d.abs()).sum();
        if diff.iter().all(|d| d.abs() <= criterion) {
            let deg = rpy.map(f64::to_degrees);
            return Ok(([t.x, t.y, t.z, deg.x, deg.y, deg.z], iteration));
        }
    }
}

/// The largest distance between the platform points (and origin) placed by two poses (mm).
fn pose_distance(a: &Pose, b: &Pose, platform: &[Vector3<f64>; 6]) -> f64 {
    platform
        .iter()
        .chain(std::iter::once(&Vector3::zeros()))
        .map(|p| (a.apply(p) - b.apply(p)).norm())
        .fold(0.0, f64::max)
}

/// Poses around home: translations up to ~30 mm, rotations up to ~12° about varied axes.
fn poses_around(home: &Pose, n: usize) -> Vec<Pose> {
    (0..n)
        .map(|k| {
            let f = k as f64;
            let d = Vector3::new(
                30.0 * (1.3 * f).sin(),
                25.0 * (0.7 * f + 1.0).cos(),
                20.0 * (2.1 * f).sin(),
            );
            let axis = Unit::new_normalize(Vector3::new(
                (0.9 * f).cos(),
                (1.7 * f).sin(),
                0.5 + (0.3 * f).cos(),
            ));
            let angle = (12.0 * (0.37 * f + 0.2).sin()).to_radians();
            let turn = Pose::from_axis_angle(&axis, angle, Vector3::zeros());
            // about the home position, then moved
            let about = Pose::translation(home.position)
                .compose(&turn)
                .compose(&Pose::translation(-home.position));
            Pose::translation(d).compose(&about).compose(home)
        })
        .collect()
}

/// `calibrate --noise-amplitude 0.001 -o out` of `m` against the built-in nominal, with the
/// date fixed by `SOURCE_DATE_EPOCH`.
fn calibrate_fixed_date(m: &Path, out: &Path, epoch: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gough-calib"))
        .args(["calibrate", "--nominal", "builtin:nategh-agheli-2009"])
        .args([
            "--measurements",
            s(m),
            "--noise-amplitude",
            "0.001",
            "-o",
            s(out),
        ])
        .env("SOURCE_DATE_EPOCH", epoch)
        .output()
        .unwrap()
}

/// A calibrated robot (readings, offsets identified, tilted home) written by `calibrate -o` with
/// a fixed date: (robot file, measurement file).
fn calibrated(dir: &Path) -> (PathBuf, PathBuf) {
    let mut p = String::from(
        "seed = 2\nrecord = \"readings\"\nnoise = { kind = \"uniform\", amplitude = 0.001 }\n",
    );
    for (i, k) in [(1, 2), (1, 3), (1, 4), (1, 5), (3, 4), (5, 6)] {
        p += &format!("[[pair]]\nclamped = [{i}, {k}]\nangles = [-45.0, -20.0, 25.0, 50.0]\n");
    }
    let protocol = dir.join("protocol.toml");
    fs::write(&protocol, p).unwrap();
    let m = dir.join("m.toml");
    ok(&gough_calib(&[
        "simulate",
        "--robot",
        "builtin:nategh-agheli-2009-measured",
        "--protocol",
        s(&protocol),
        "-o",
        s(&m),
    ]));
    let robot = dir.join("calibrated.toml");
    let o = calibrate_fixed_date(&m, &robot, "1767225600");
    ok(&o);
    (robot, m)
}

fn read_file(path: &Path) -> platform_model::RobotFile {
    parse_robot_file(&fs::read_to_string(path).unwrap(), &ParseOptions::default())
        .unwrap()
        .value
}

fn export(robot: &str, format: &str, out: &Path) -> String {
    ok(&gough_calib(&[
        "export",
        "--robot",
        robot,
        "--format",
        format,
        "-o",
        s(out),
    ]));
    fs::read_to_string(out).unwrap()
}

/// The Python that reads every genhexkins pin back through LinuxCNC's `hal` module, in full
/// precision (`halcmd show pin` prints 7 significant digits).
const READBACK: &str = r#"
import hal
c = hal.component("gough_readback")
c.ready()
for p in hal.get_info_pins():
    if p["NAME"].startswith("genhexkins."):
        print("PIN", p["NAME"], repr(p["VALUE"]))
"#;

/// Loads `hal_file` into genhexkins with `source` after `loadrt genhexkins`, as the file's
/// comments say, and returns every genhexkins pin's value as `hal` reads it, and the lines of
/// `halcmd show pin`.
fn load_into_genhexkins(
    (halrun_bin, python): &(PathBuf, PathBuf),
    dir: &Path,
    hal_file: &Path,
) -> (BTreeMap<String, f64>, Vec<String>) {
    let script = dir.join("readback.py");
    fs::write(&script, READBACK).unwrap();
    let out = halrun(
        halrun_bin,
        dir,
        &format!(
            "loadrt genhexkins\nsource {}\nshow pin genhexkins\nloadusr -w {} {}\n",
            hal_file.display(),
            python.display(),
            script.display()
        ),
    );
    let mut exact = BTreeMap::new();
    let mut shown = Vec::new();
    for line in out.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() == 3 && w[0] == "PIN" {
            exact.insert(w[1].to_string(), w[2].parse::<f64>().unwrap_or(f64::NAN));
        } else if w.len() == 5 && w[1] == "float" && w[4].starts_with("genhexkins.") {
            shown.push(line.to_string());
        }
    }
    (exact, shown)
}

/// Checks every base and platform pin of genhexkins against the robot: exactly through `hal`,
/// and to the 7 digits `halcmd show pin` prints.
fn check_pins(g: &Geometry, exact: &BTreeMap<String, f64>, shown: &[String]) {
    let shown: BTreeMap<&str, f64> = shown
        .iter()
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w[4], w[3].parse::<f64>().unwrap())
        })
        .collect();
    for (kind, points) in [("base", g.base()), ("platform", g.platform())] {
        for (i, p) in points.iter().enumerate() {
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                let pin = format!("genhexkins.{kind}.{i}.{axis}");
                assert_eq!(exact.get(&pin), Some(&p[k]), "{pin} (exact, via hal)");
                let s = shown[pin.as_str()];
                assert!(
                    (s - p[k]).abs() <= 5e-7 * p[k].abs().max(1.0),
                    "{pin}: halcmd shows {s}, robot {}",
                    p[k]
                );
            }
        }
    }
    // the file changed no other genhexkins setting: no strut-length correction, no z shift
    assert_eq!(exact["genhexkins.screw-lead"], 0.0);
    assert_eq!(exact["genhexkins.spindle-offset"], 0.0);
}

#[test]
fn exported_hal_loads_into_genhexkins_and_every_pin_reads_back_exactly() {
    let Some(lcnc) = linuxcnc() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (robot, _) = calibrated(dir.path());
    let cases = [
        (robot.display().to_string(), read_file(&robot).geometry),
        (
            "builtin:nategh-agheli-2009-measured".to_string(),
            platform_model::builtin("nategh-agheli-2009-measured").unwrap(),
        ),
    ];
    for (i, (spec, g)) in cases.iter().enumerate() {
        let hal = dir.path().join(format!("export-{i}.hal"));
        export(spec, "linuxcnc", &hal);
        let (exact, shown) = load_into_genhexkins(&lcnc, dir.path(), &hal);
        assert!(shown.len() >= 36, "{spec}: halcmd showed {shown:?}");
        check_pins(g, &exact, &shown);
        eprintln!("{spec}: 36 genhexkins pins read back bit-identical");
    }
}

#[test]
fn a_hostile_robot_name_cannot_put_a_command_into_the_hal_file() {
    let Some(lcnc) = linuxcnc() else { return };
    let dir = tempfile::tempdir().unwrap();
    // past HAL's 1023-byte lines, and across newlines: neither may become a command
    let name = format!(
        "{}setp genhexkins.screw-lead 5\nsetp genhexkins.spindle-offset 7\r$HOME [EMC]MACHINE",
        "x".repeat(1100)
    );
    let g = platform_model::builtin("nategh-agheli-2009")
        .unwrap()
        .renamed(name);
    let robot = dir.path().join("evil.toml");
    fs::write(&robot, platform_model::write_robot(&g, &[], &[])).unwrap();
    let hal = dir.path().join("evil.hal");
    export(s(&robot), "linuxcnc", &hal);
    let (exact, shown) = load_into_genhexkins(&lcnc, dir.path(), &hal);
    check_pins(&g, &exact, &shown);
}

#[test]
fn our_forward_kinematics_equals_genhexkins_newton_on_the_exported_geometry() {
    let dir = tempfile::tempdir().unwrap();
    let (robot, _) = calibrated(dir.path());
    let g = read_file(&robot).geometry;
    let hal = export(s(&robot), "linuxcnc", &dir.path().join("cal.hal"));
    // the geometry as genhexkins gets it: parsed back from the HAL file
    let (base, platform) = hal_geometry(&hal);
    assert_eq!((&base, &platform), (g.base(), g.platform()));
    let start = traj_home(&hal);
    let home_from_hal = Pose::new(
        rpy_matrix(
            start[3].to_radians(),
            start[4].to_radians(),
            start[5].to_radians(),
        ),
        Vector3::new(start[0], start[1], start[2]),
    );
    assert!(pose_distance(&home_from_hal, g.home(), g.platform()) < 1e-9);
    // Both iterations stop once every length is within their tolerance: at genhexkins's default
    // 1e-9 mm each pose is only that close times the Jacobian's condition, and the two differ by
    // ~1e-9 mm. At 1e-11 mm (genhexkins.convergence-criterion and TrackOptions::tolerance_mm set
    // so; 1e-11 is ~50 ulp of a 600 mm length) they must agree to 1e-9 mm.
    let tight = TrackOptions {
        tolerance_mm: 1e-11,
        ..TrackOptions::default()
    };
    let mut worst = [0.0f64; 4];
    let mut most_iterations = 0;
    let poses = poses_around(g.home(), 24);
    for (k, target) in poses.iter().enumerate() {
        let lengths = g.leg_lengths(target);
        let newton = |criterion| {
            let (q, iterations) = genhexkins_forward(&base, &platform, &lengths, start, criterion)
                .unwrap_or_else(|e| panic!("pose {k}: genhexkins Newton failed: {e}"));
            let pose = Pose::new(
                rpy_matrix(q[3].to_radians(), q[4].to_radians(), q[5].to_radians()),
                Vector3::new(q[0], q[1], q[2]),
            );
            // the pose reproduces the joints
            let back = g.leg_lengths(&pose);
            for i in 0..6 {
                assert!(
                    (back[i] - lengths[i]).abs() <= criterion,
                    "pose {k} leg {}",
                    i + 1
                );
            }
            (pose, iterations)
        };
        let (theirs, iterations) = newton(1e-11);
        most_iterations = most_iterations.max(iterations);
        let ours = track(&g, &lengths, g.home(), &tight)
            .unwrap_or_else(|e| panic!("pose {k}: track failed: {e}"));
        let d = pose_distance(&ours.pose, &theirs, g.platform());
        assert!(
            d <= 1e-9,
            "pose {k}: track and genhexkins differ by {d:e} mm"
        );
        worst[0] = worst[0].max(d);
        // every assembly mode (elimination, polished): the one near the target is genhexkins's
        let all = solve_all(&g, &lengths, &SolveOptions::default()).unwrap();
        let near = all.nearest_real(target, 100.0).expect("a real mode near");
        let d = pose_distance(&near, &theirs, g.platform());
        assert!(
            d <= 1e-9,
            "pose {k}: solve_all and genhexkins differ by {d:e} mm"
        );
        worst[1] = worst[1].max(d);
        worst[2] = worst[2].max(pose_distance(target, &theirs, g.platform()));
        // at both defaults (1e-9 mm): the same pose to a few 1e-9 mm
        let (default_theirs, _) = newton(1e-9);
        let default_ours = track(&g, &lengths, g.home(), &TrackOptions::default()).unwrap();
        let d = pose_distance(&default_ours.pose, &default_theirs, g.platform());
        assert!(
            d <= 1e-8,
            "pose {k}: at the default tolerances they differ by {d:e} mm"
        );
        worst[3] = worst[3].max(d);
    }
    eprintln!(
        "{} poses, criterion 1e-11 mm: track vs genhexkins Newton {:.1e} mm, solve_all vs it \
         {:.1e} mm, planted pose vs it {:.1e} mm (at most {most_iterations} genhexkins \
         iterations); at the default 1e-9 mm: track vs genhexkins {:.1e} mm",
        poses.len(),
        worst[0],
        worst[1],
        worst[2],
        worst[3]
    );
}

/// A headless LinuxCNC "display" (the INI's `[DISPLAY] DISPLAY`): machine on, every joint homed
/// (absolute encoders, no move), then for each set of strut lengths of `targets.json` the six
/// joint feedbacks are set and the pose that motion's forward kinematics — genhexkins — reports is
/// recorded in `result.json`.
const FK_DISPLAY: &str = r#"#!/usr/bin/python3
import json, os, sys, time
import hal, linuxcnc

here = os.path.dirname(os.path.abspath(__file__))
h = hal.component("gough_fk_probe")
h.ready()
s = linuxcnc.stat()
c = linuxcnc.command()

def set_joints(lengths):
    for j, length in enumerate(lengths):
        hal.set_p("joint.%d.motor-pos-fb" % j, repr(float(length)))

targets = json.load(open(os.path.join(here, "targets.json")))
set_joints(targets[0])

def until(cond, act=None, seconds=60.0):
    # a loaded machine may miss a command or be slow to report: act again until cond holds
    end, next_act = time.time() + seconds, 0.0
    while time.time() < end:
        s.poll()
        if cond():
            return True
        if act and time.time() >= next_act:
            act()
            next_act = time.time() + 1.0
        time.sleep(0.05)
    return False

until(lambda: s.task_state == linuxcnc.STATE_ON,
      lambda: (c.state(linuxcnc.STATE_ESTOP_RESET), c.state(linuxcnc.STATE_ON)))
homed = lambda: all(s.homed[j] for j in range(6))
until(homed, lambda: (c.mode(linuxcnc.MODE_MANUAL), c.home(-1)))
out = {"homed": homed(), "poses": []}
for t in targets:
    set_joints(t)
    # the joints read the lengths, then a few more servo cycles of forward kinematics
    until(lambda: all(abs(s.joint[j]["input"] - t[j]) < 1e-9 for j in range(6)), seconds=10.0)
    time.sleep(0.05)
    s.poll()
    out["poses"].append(list(s.actual_position[:6]))
json.dump(out, open(os.path.join(here, "result.json"), "w"))
c.state(linuxcnc.STATE_OFF)
"#;

/// An INI for a simulated genhexkins hexapod whose joints are the HAL file `geometry`'s: every
/// joint an absolute encoder homed where it stands (`HOME_OFFSET = 0`: joint = `motor-pos-fb`),
/// following errors ignored (the feedback is set, not driven), `[TRAJ] HOME` the file's.
fn fk_ini(dir: &Path, geometry: &Path, home: [f64; 6]) -> PathBuf {
    let home: Vec<String> = home.iter().map(|x| format!("{x:?}")).collect();
    let mut ini = format!(
        "[EMC]\nVERSION = 1.1\nMACHINE = gough-calib genhexkins probe\n\
         [DISPLAY]\nDISPLAY = {display}\n\
         [RS274NGC]\nPARAMETER_FILE = {dir}/probe.var\n\
         [EMCMOT]\nEMCMOT = motmod\nCOMM_TIMEOUT = 1.0\nSERVO_PERIOD = 1000000\n\
         [TASK]\nTASK = milltask\nCYCLE_TIME = 0.010\n\
         [HAL]\nHALFILE = {dir}/probe.hal\n\
         [TRAJ]\nHOME = {home}\nCOORDINATES = X Y Z A B C\nLINEAR_UNITS = mm\n\
         ANGULAR_UNITS = degree\nMAX_LINEAR_VELOCITY = 100.0\n\
         [EMCIO]\nEMCIO = io\nCYCLE_TIME = 0.100\nTOOL_TABLE = {dir}/probe.tbl\n\
         [KINS]\nKINEMATICS = genhexkins\nJOINTS = 6\n",
        display = dir.join("fk_display.py").display(),
        dir = dir.display(),
        home = home.join(" ")
    );
    for n in 0..6 {
        ini += &format!(
            "[JOINT_{n}]\nTYPE = LINEAR\nMAX_VELOCITY = 100.0\nMAX_ACCELERATION = 1000.0\n\
             MIN_LIMIT = 1.0\nMAX_LIMIT = 100000.0\nFERROR = 1e9\nMIN_FERROR = 1e9\n\
             HOME_OFFSET = 0.0\nHOME = 0.0\nHOME_SEARCH_VEL = 0.0\nHOME_ABSOLUTE_ENCODER = 2\n\
             HOME_SEQUENCE = 0\n"
        );
    }
    for a in ["X", "Y", "Z", "A", "B", "C"] {
        ini += &format!(
            "[AXIS_{a}]\nMIN_LIMIT = -100000.0\nMAX_LIMIT = 100000.0\nMAX_VELOCITY = 100.0\n\
             MAX_ACCELERATION = 1000.0\n"
        );
    }
    fs::write(
        dir.join("probe.hal"),
        format!(
            "loadrt [KINS]KINEMATICS\n\
             loadrt [EMCMOT]EMCMOT servo_period_nsec=[EMCMOT]SERVO_PERIOD num_joints=[KINS]JOINTS\n\
             addf motion-command-handler servo-thread\naddf motion-controller servo-thread\n\
             source {}\n\
             net estop-loop iocontrol.0.user-enable-out => iocontrol.0.emc-enable-in\n",
            geometry.display()
        ),
    )
    .unwrap();
    fs::write(dir.join("probe.tbl"), "").unwrap();
    let script = dir.join("fk_display.py");
    fs::write(&script, FK_DISPLAY).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(&script, fs::Permissions::from_mode(0o755)).unwrap();
    }
    let path = dir.join("probe.ini");
    fs::write(&path, ini).unwrap();
    path
}

#[test]
fn linuxcncs_own_forward_kinematics_recovers_planted_poses_from_the_exported_geometry() {
    let Some(_) = linuxcnc() else { return };
    let Some(launcher) = on_path("linuxcnc") else {
        panic!("halrun is installed but the `linuxcnc` launcher is not")
    };
    let dir = tempfile::tempdir().unwrap();
    let (robot, _) = calibrated(dir.path());
    let g = read_file(&robot).geometry;
    let geometry = dir.path().join("geometry.hal");
    let hal = export(s(&robot), "linuxcnc", &geometry);
    let ini = fk_ini(dir.path(), &geometry, traj_home(&hal));
    let poses = poses_around(g.home(), 12);
    let targets: Vec<[f64; 6]> = poses.iter().map(|p| g.leg_lengths(p)).collect();
    fs::write(
        dir.path().join("targets.json"),
        serde_json::to_string(&targets).unwrap(),
    )
    .unwrap();
    let _one = HAL.lock().unwrap_or_else(|e| e.into_inner());
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(dir.path(), fs::Permissions::from_mode(0o777)).unwrap();
    }
    let mut c = Command::new("timeout");
    c.arg("180")
        .arg(&launcher)
        .arg(&ini)
        .current_dir(dir.path());
    // no display and no terminal: a stale instance is cleaned up without asking; its log files
    // go to the temporary directory
    c.env_remove("DISPLAY").env("HOME", dir.path());
    c.env("RTAPI_FIFO_PATH", dir.path().join("rtapi_fifo"));
    if is_root() {
        c.env("RTAPI_UID", "65534");
    }
    let o = c.stdin(std::process::Stdio::null()).output().unwrap();
    let result = fs::read_to_string(dir.path().join("result.json")).unwrap_or_else(|_| {
        panic!(
            "LinuxCNC wrote no result (exit {:?}):\n{}\n{}",
            o.status.code(),
            stdout(&o),
            support::stderr(&o)
        )
    });
    let v: serde_json::Value = serde_json::from_str(&result).unwrap();
    let log = |name: &str| fs::read_to_string(dir.path().join(name)).unwrap_or_default();
    assert_eq!(
        v["homed"],
        true,
        "LinuxCNC did not home: {result}\n{}\n{}\n{}",
        stdout(&o),
        support::stderr(&o),
        log("linuxcnc_print.txt")
    );
    let mut worst = [0.0f64; 2];
    for (k, (target, q)) in poses.iter().zip(v["poses"].as_array().unwrap()).enumerate() {
        let q: Vec<f64> = q
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let theirs = Pose::new(
            rpy_matrix(q[3].to_radians(), q[4].to_radians(), q[5].to_radians()),
            Vector3::new(q[0], q[1], q[2]),
        );
        let d = pose_distance(target, &theirs, g.platform());
        assert!(
            d <= 1e-9,
            "pose {k}: LinuxCNC's FK is {d:e} mm from the planted pose"
        );
        let tight = TrackOptions {
            tolerance_mm: 1e-11,
            ..TrackOptions::default()
        };
        let ours = track(&g, &targets[k], g.home(), &tight).unwrap();
        let e = pose_distance(&ours.pose, &theirs, g.platform());
        assert!(e <= 1e-9, "pose {k}: LinuxCNC's FK is {e:e} mm from ours");
        worst = [worst[0].max(d), worst[1].max(e)];
    }
    eprintln!(
        "LinuxCNC (motion + genhexkins) at {} planted poses: {:.1e} mm from the planted pose, \
         {:.1e} mm from our track",
        poses.len(),
        worst[0],
        worst[1]
    );
}

#[test]
fn calibrate_records_its_provenance_and_the_exports_carry_it() {
    let dir = tempfile::tempdir().unwrap();
    let (robot, m) = calibrated(dir.path());
    let text = fs::read_to_string(&robot).unwrap();
    let file = read_file(&robot);
    let p = file.provenance.as_ref().expect("a [provenance] table");
    assert_eq!(p.tool, "gough-calib");
    assert_eq!(p.version, env!("CARGO_PKG_VERSION"));
    assert_eq!(p.date, "2026-01-01T00:00:00Z");
    assert_eq!(p.sigma_mm, Some(0.001 / 3f64.sqrt()));
    assert_eq!(p.sigma_estimated, Some(false));
    assert_eq!(p.inputs.len(), 2);
    assert_eq!(
        (
            p.inputs[0].role.as_str(),
            p.inputs[0].path.as_str(),
            &p.inputs[0].sha256
        ),
        ("nominal", "builtin:nategh-agheli-2009", &None)
    );
    assert_eq!(p.inputs[1].path, s(&m));
    // the hash is the file's, as coreutils computes it (where it is installed)
    let hash = p.inputs[1].sha256.clone().unwrap();
    assert_eq!(hash, platform_model::sha256_hex(&fs::read(&m).unwrap()));
    if let Ok(o) = Command::new("sha256sum").arg(&m).output() {
        assert!(stdout(&o).starts_with(&hash), "{}", stdout(&o));
    }
    assert_eq!(
        p.command,
        [
            "gough-calib",
            "calibrate",
            "--nominal",
            "builtin:nategh-agheli-2009",
            "--measurements",
            s(&m),
            "--noise-amplitude",
            "0.001",
            "--clamp-tolerance",
            "0.01",
            "--max-std",
            "25.0",
            "--nominal-error",
            "5.0",
            "-o",
            s(&robot),
        ]
    );
    // reproducible with SOURCE_DATE_EPOCH: the same command writes the same bytes
    let again = dir.path().join("again.toml");
    let o = calibrate_fixed_date(&m, &again, "1767225600");
    ok(&o);
    let again_text = fs::read_to_string(&again).unwrap();
    assert_eq!(again_text.replace(s(&again), s(&robot)), text);
    // σ estimated: recorded as such
    let est = dir.path().join("estimated.toml");
    ok(&gough_calib(&[
        "calibrate",
        "--nominal",
        "builtin:nategh-agheli-2009",
        "--measurements",
        s(&m),
        "-o",
        s(&est),
    ]));
    let pe = read_file(&est).provenance.unwrap();
    assert_eq!(pe.sigma_estimated, Some(true));
    assert!(pe.sigma_mm.unwrap() > 0.0 && pe.date.ends_with('Z'));

    // the exports carry it
    let hal = export(s(&robot), "linuxcnc", &dir.path().join("cal.hal"));
    assert!(
        hal.contains("# calibrated by gough-calib 0.1.0 on 2026-01-01T00:00:00Z\n"),
        "{hal}"
    );
    assert!(hal.contains(&format!("sha256 {hash}")), "{hal}");
    let json = export(s(&robot), "json", &dir.path().join("cal.json"));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["provenance"]["inputs"][1]["sha256"], hash.as_str());
    assert_eq!(v["provenance"]["date"], "2026-01-01T00:00:00Z");
    assert_eq!(v["provenance"]["sigma_estimated"], false);
    let g = &file.geometry;
    for i in 0..6 {
        for k in 0..3 {
            assert_eq!(v["base"][i][k].as_f64(), Some(g.base()[i][k]));
            assert_eq!(v["platform"][i][k].as_f64(), Some(g.platform()[i][k]));
        }
        assert_eq!(v["offsets_mm"][i].as_f64(), Some(g.offsets().unwrap()[i]));
    }
    assert_eq!(v["home"]["position"][2].as_f64(), Some(g.home().position.z));
}

#[test]
fn export_to_stdout_and_the_offsets_note() {
    // no -o: the document on standard output, nothing else
    let out = ok(&gough_calib(&[
        "export",
        "--robot",
        "builtin:nategh-agheli-2009",
        "--format",
        "linuxcnc",
    ]));
    assert_eq!(setp_pins(&out).len(), 36);
    let json = ok(&gough_calib(&[
        "export",
        "--robot",
        "builtin:nategh-agheli-2009",
        "--format",
        "json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["format"], "gough-calib geometry");
    // a robot without offsets: the file and the message say what that means
    let dir = tempfile::tempdir().unwrap();
    let g = platform_model::builtin("nategh-agheli-2009").unwrap();
    let plain = Geometry::new("plain", *g.base(), *g.platform(), *g.home()).unwrap();
    let robot = dir.path().join("plain.toml");
    fs::write(&robot, platform_model::write_robot(&plain, &[], &[])).unwrap();
    let hal = dir.path().join("plain.hal");
    let msg = ok(&gough_calib(&[
        "export",
        "--robot",
        s(&robot),
        "--format",
        "linuxcnc",
        "-o",
        s(&hal),
    ]));
    assert!(msg.contains("has no offsets"), "{msg}");
    let text = fs::read_to_string(&hal).unwrap();
    assert!(text.contains("# This robot has no offsets"), "{text}");
    assert!(!text.contains("HOME_ABSOLUTE_ENCODER"), "{text}");
    let json = export(s(&robot), "json", &dir.path().join("plain.json"));
    assert!(json.contains("\"offsets_mm\": null"), "{json}");
}

/// `export --robot ROBOT --format FORMAT -o OUT`, which must fail with `code`: its message.
#[track_caller]
fn export_fails(robot: &str, format: &str, out: &str, code: i32) -> String {
    assert_fails(
        &gough_calib(&["export", "--robot", robot, "--format", format, "-o", out]),
        code,
    )
}

#[test]
fn export_failures_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.hal");
    let robot = dir.path().join("r.toml");
    let g = platform_model::builtin("nategh-agheli-2009").unwrap();
    fs::write(&robot, platform_model::write_robot(&g, &[], &[])).unwrap();
    let before = fs::read(&robot).unwrap();
    // unknown format, missing format
    let err = export_fails(s(&robot), "urdf", s(&out), 2);
    assert!(err.contains("urdf") && err.contains("linuxcnc"), "{err}");
    assert_fails(&gough_calib(&["export", "--robot", s(&robot)]), 2);
    // onto its own input
    let err = export_fails(s(&robot), "json", s(&robot), 2);
    assert!(err.contains("would overwrite input"), "{err}");
    assert_eq!(fs::read(&robot).unwrap(), before);
    // a missing file, an unknown built-in
    let missing = dir.path().join("none.toml");
    let err = export_fails(s(&missing), "json", s(&out), 2);
    assert!(err.contains("none.toml"), "{err}");
    let err = export_fails("builtin:nope", "json", s(&out), 2);
    assert!(err.contains("builtin:nope"), "{err}");
    assert!(!out.exists());
    // an invalid SOURCE_DATE_EPOCH refuses calibrate -o before any work
    let o = calibrate_fixed_date(&missing, &out, "yesterday");
    let err = assert_fails(&o, 2);
    assert!(
        err.contains("SOURCE_DATE_EPOCH must be a whole number"),
        "{err}"
    );
    assert!(!out.exists());
}

#[derive(Debug, serde::Deserialize)]
struct CorpusEntry {
    kind: String,
    fragment: String,
    exit: i32,
}

#[test]
fn every_bad_robot_of_the_corpus_fails_export_with_its_message() {
    let bad = support::data_dir().join("bad");
    let expected: BTreeMap<String, CorpusEntry> =
        toml::from_str(&fs::read_to_string(bad.join("expected.toml")).unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut ran = 0;
    for (name, entry) in expected.iter().filter(|(_, e)| e.kind == "robot") {
        let path = bad.join(name);
        for format in ["linuxcnc", "json"] {
            let out = dir.path().join(format!("{name}.{format}"));
            let err = export_fails(s(&path), format, s(&out), entry.exit);
            assert!(
                err.contains(&entry.fragment) && err.contains(name.as_str()),
                "{name}: expected `{}` in: {err}",
                entry.fragment
            );
            assert!(!out.exists(), "{name}: output written on failure");
        }
        ran += 1;
    }
    assert!(ran >= 15, "only {ran} bad robots");
}
