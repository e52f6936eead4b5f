//! `gough-calib accuracy`: the pose accuracy a model of the robot buys.
//!
//! Over a grid of platform poses within the leg strokes, each pose is commanded through the
//! model's inverse kinematics; the true robot receives those commands and goes where its own
//! geometry takes it (its forward kinematics: tracking Newton from the commanded pose, the full
//! solve as a fall-back). The error is the distance between commanded and reached pose.
//!
//! **Commands.** When both the model and the truth carry leg-sensor offsets, the controller sends
//! readings `q = L_model − ρ_model` and the true lengths are `q + ρ_true`; otherwise lengths are
//! commanded as such (absolute length sensors).
//!
//! **Frames.** Self-calibration determines the shape of a robot, not where its base frame is.
//! Each model is therefore first put in the truth's frames by rigid alignment (Kabsch): its base
//! points onto the truth's base points, its platform points onto the truth's platform points.
//! The residuals of these alignments are reported: they are shape errors, not frame errors.

use std::io::Write;

use forward_kinematics::{SolveOptions, TrackOptions, platform_radius, solve_all, track};
use nalgebra::{Unit, Vector3};
use platform_model::{Geometry, Pose, rodrigues};
use plotters::prelude::*;
use serde_json::json;

use crate::args::AccuracyArgs;
use crate::error::CliError;
use crate::input::RobotSpec;
use crate::output::{ensure_not_input, write_atomic};

/// Grid: positions on a 7×7 square of half-width [`GRID_HALF_WIDTH`] × the platform radius, at
/// three heights (home and ± [`GRID_HEIGHT`] × the platform radius), each with the home
/// orientation and tilted by ±[`GRID_TILT_DEG`] about x and y.
pub const GRID_SIDE: usize = 7;
/// Half-width of the position grid, as a fraction of the platform radius.
pub const GRID_HALF_WIDTH: f64 = 0.5;
/// Height offsets of the grid, as a fraction of the platform radius.
pub const GRID_HEIGHT: f64 = 0.25;
/// Tilt of the tilted grid poses (degrees).
pub const GRID_TILT_DEG: f64 = 5.0;

/// How the controller talks to the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Commands {
    /// Sensor readings (both robots have offsets).
    Readings,
    /// Leg lengths.
    Lengths,
}

/// The accuracy of one model.
#[derive(Debug, Clone)]
pub struct ModelAccuracy {
    /// The model's name (as given).
    pub name: String,
    /// Readings or lengths.
    pub commands: Commands,
    /// RMS residual of the base-point alignment onto the truth (mm).
    pub base_alignment_rms_mm: f64,
    /// RMS residual of the platform-point alignment onto the truth (mm).
    pub platform_alignment_rms_mm: f64,
    /// Per grid pose: position error (mm) and orientation error (degrees).
    pub errors: Vec<(f64, f64)>,
    /// Poses where the tracking Newton failed and the full solve was used.
    pub fallbacks: usize,
}

impl ModelAccuracy {
    fn stat(&self, f: impl Fn(&(f64, f64)) -> f64) -> (f64, f64) {
        let n = self.errors.len().max(1) as f64;
        let rms = (self.errors.iter().map(|e| f(e).powi(2)).sum::<f64>() / n).sqrt();
        (rms, self.errors.iter().map(f).fold(0.0, f64::max))
    }
    /// RMS and max position error (mm).
    pub fn position(&self) -> (f64, f64) {
        self.stat(|e| e.0)
    }
    /// RMS and max orientation error (degrees).
    pub fn orientation(&self) -> (f64, f64) {
        self.stat(|e| e.1)
    }
}

/// The result of an accuracy evaluation.
#[derive(Debug, Clone)]
pub struct AccuracyReport {
    /// The commanded poses (truth frames) that every model and the truth reach within the strokes.
    pub grid: Vec<Pose>,
    /// One entry per model, in the order given.
    pub models: Vec<ModelAccuracy>,
}

/// The candidate grid around the truth's home pose (before the stroke filter).
pub fn candidate_grid(truth: &Geometry) -> Vec<Pose> {
    let r = platform_radius(truth);
    let home = *truth.home();
    let mut grid = Vec::new();
    let tilts = [
        None,
        Some((Vector3::x_axis(), GRID_TILT_DEG)),
        Some((Vector3::y_axis(), -GRID_TILT_DEG)),
    ];
    for dz in [0.0, -GRID_HEIGHT * r, GRID_HEIGHT * r] {
        for tilt in tilts {
            for i in 0..GRID_SIDE {
                for j in 0..GRID_SIDE {
                    let s = |k: usize| {
                        (2.0 * k as f64 / (GRID_SIDE - 1) as f64 - 1.0) * GRID_HALF_WIDTH * r
                    };
                    let position = home.position
                        + home.rotation * Vector3::new(s(i), s(j), 0.0)
                        + Vector3::new(0.0, 0.0, dz);
                    let rotation = match tilt {
                        Some((axis, deg)) => {
                            rodrigues(
                                &Unit::new_unchecked(home.rotation * axis.into_inner()),
                                deg.to_radians(),
                            ) * home.rotation
                        }
                        None => home.rotation,
                    };
                    grid.push(Pose::new(rotation, position));
                }
            }
        }
    }
    grid
}

/// `model` expressed in the truth's base and platform frames (Kabsch, all six points each), and
/// the two RMS alignment residuals (mm).
pub fn align(model: &Geometry, truth: &Geometry) -> Result<(Geometry, f64, f64), String> {
    let fb = platform_model::kabsch(model.base(), truth.base())
        .ok_or("base points are collinear: no alignment")?;
    let fp = platform_model::kabsch(model.platform(), truth.platform())
        .ok_or("platform points are collinear: no alignment")?;
    let base: [Vector3<f64>; 6] = std::array::from_fn(|i| fb.apply(&model.base()[i]));
    let platform: [Vector3<f64>; 6] = std::array::from_fn(|i| fp.apply(&model.platform()[i]));
    let rms = |a: &[Vector3<f64>; 6], b: &[Vector3<f64>; 6]| {
        ((0..6).map(|i| (a[i] - b[i]).norm_squared()).sum::<f64>() / 6.0).sqrt()
    };
    let (eb, ep) = (rms(&base, truth.base()), rms(&platform, truth.platform()));
    let g =
        Geometry::new(model.name(), base, platform, *truth.home()).map_err(|e| e.to_string())?;
    let g = match model.offsets() {
        Some(o) => g.with_offsets(o).map_err(|e| e.to_string())?,
        None => g,
    };
    Ok((g, eb, ep))
}

fn within(stroke: Option<[f64; 2]>, l: &[f64; 6]) -> bool {
    stroke.is_none_or(|[lo, hi]| l.iter().all(|x| *x >= lo && *x <= hi))
}

/// The true lengths that the commands computed with `model` at `pose` produce.
fn true_lengths(model: &Geometry, truth: &Geometry, pose: &Pose) -> ([f64; 6], Commands) {
    let l = model.leg_lengths(pose);
    match (model.readings(&l), truth.offsets()) {
        (Some(q), Some(_)) => (
            truth.lengths_from_readings(&q).unwrap_or(l),
            Commands::Readings,
        ),
        _ => (l, Commands::Lengths),
    }
}

/// Where the true robot goes with lengths `l`, starting from the commanded pose.
fn reached(truth: &Geometry, l: &[f64; 6], commanded: &Pose) -> Option<(Pose, bool)> {
    if let Ok(t) = track(truth, l, commanded, &TrackOptions::default()) {
        return Some((t.pose, false));
    }
    let all = solve_all(truth, l, &SolveOptions::default()).ok()?;
    all.nearest_real(commanded, platform_radius(truth))
        .map(|p| (p, true))
}

/// Evaluates every model on the grid of poses reachable (within the truth's strokes) by the truth
/// and commanded within the strokes by every model.
pub fn evaluate(truth: &Geometry, models: &[Geometry]) -> Result<AccuracyReport, String> {
    let aligned: Vec<(Geometry, f64, f64)> = models
        .iter()
        .map(|m| align(m, truth))
        .collect::<Result<_, _>>()?;
    let stroke = truth.stroke();
    let grid: Vec<Pose> = candidate_grid(truth)
        .into_iter()
        .filter(|p| {
            within(stroke, &truth.leg_lengths(p))
                && aligned
                    .iter()
                    .all(|(m, _, _)| within(stroke, &true_lengths(m, truth, p).0))
        })
        .collect();
    if grid.is_empty() {
        return Err("no grid pose is within the leg strokes".into());
    }
    let mut out = Vec::new();
    for (m, eb, ep) in &aligned {
        let mut errors = Vec::with_capacity(grid.len());
        let mut fallbacks = 0;
        let mut commands = Commands::Lengths;
        for pose in &grid {
            let (l, c) = true_lengths(m, truth, pose);
            commands = c;
            let (got, fell_back) = reached(truth, &l, pose).ok_or_else(|| {
                format!(
                    "the true robot has no pose for the commands of {} at a grid pose",
                    m.name()
                )
            })?;
            fallbacks += usize::from(fell_back);
            errors.push((
                (got.position - pose.position).norm(),
                got.angle_to(pose).to_degrees(),
            ));
        }
        out.push(ModelAccuracy {
            name: m.name().to_string(),
            commands,
            base_alignment_rms_mm: *eb,
            platform_alignment_rms_mm: *ep,
            errors,
            fallbacks,
        });
    }
    Ok(AccuracyReport { grid, models: out })
}

/// The map: one panel per model, position error over the x–y grid at home height and home
/// orientation; cell colour on one logarithmic scale for every panel (white: the smallest error
/// of any panel, dark red: the largest), each cell labelled with its error in mm.
pub fn svg(report: &AccuracyReport, truth: &Geometry) -> Result<String, String> {
    let home = *truth.home();
    let slice: Vec<usize> = (0..report.grid.len())
        .filter(|&k| {
            let p = &report.grid[k];
            (p.position - home.position)
                .dot(&(home.rotation * Vector3::z()))
                .abs()
                < 1e-9
                && p.angle_to(&home) < 1e-12
        })
        .collect();
    let local = |p: &Pose| home.rotation.transpose() * (p.position - home.position);
    let values = || {
        report
            .models
            .iter()
            .flat_map(|m| slice.iter().map(|&k| m.errors[k].0.max(1e-12)))
    };
    let lo = values().fold(f64::INFINITY, f64::min).log10();
    let hi = values()
        .fold(f64::MIN_POSITIVE, f64::max)
        .log10()
        .max(lo + 1e-9);
    let half = GRID_HALF_WIDTH * platform_radius(truth);
    let cell = 2.0 * half / (GRID_SIDE - 1) as f64;
    let n = report.models.len();
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (440 * n as u32, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, bottom) = root.split_vertically(470);
        bottom
            .draw(&Text::new(
                if hi - lo < 0.01 {
                    // every error the same (an exact model: all at the 1e-12 mm floor)
                    format!(
                        "position error at home height and orientation (mm: {:.0e} everywhere, one colour)",
                        10f64.powf(lo)
                    )
                } else {
                    format!(
                        "position error at home height and orientation (mm, log colour scale {:.0e}–{:.0e} shared by the panels)",
                        10f64.powf(lo),
                        10f64.powf(hi)
                    )
                },
                (10, 8),
                ("sans-serif", 13),
            ))
            .map_err(|e| e.to_string())?;
        for (m, area) in report.models.iter().zip(top.split_evenly((1, n))) {
            let (rms, max) = m.position();
            let mut chart = ChartBuilder::on(&area)
                .caption(
                    format!("{}: RMS {rms:.4} mm, max {max:.4} mm", m.name),
                    ("sans-serif", 14),
                )
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(
                    -half - cell / 2.0..half + cell / 2.0,
                    -half - cell / 2.0..half + cell / 2.0,
                )
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("x from home (mm, platform axes)")
                .y_desc("y from home (mm)")
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(|e| e.to_string())?;
            let colour = |e: f64| {
                let f = ((e.max(1e-12).log10() - lo) / (hi - lo)).clamp(0.0, 1.0);
                RGBColor(
                    (255.0 * (1.0 - 0.2 * f)) as u8,
                    (255.0 * (1.0 - 0.7 * f)) as u8,
                    (255.0 * (1.0 - 0.75 * f)) as u8,
                )
            };
            chart
                .draw_series(slice.iter().map(|&k| {
                    let c = local(&report.grid[k]);
                    Rectangle::new(
                        [
                            (c.x - cell / 2.0, c.y - cell / 2.0),
                            (c.x + cell / 2.0, c.y + cell / 2.0),
                        ],
                        colour(m.errors[k].0).filled(),
                    )
                }))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(slice.iter().map(|&k| {
                    let c = local(&report.grid[k]);
                    Text::new(
                        format!("{:.2e}", m.errors[k].0),
                        (c.x - 0.42 * cell, c.y),
                        ("sans-serif", 9),
                    )
                }))
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(text)
}

/// The text report (several models side by side).
pub fn report_text(report: &AccuracyReport, truth_name: &str) -> Vec<String> {
    let mut lines = vec![
        format!(
            "Pose accuracy against the true robot {truth_name}: {} commanded poses within the strokes",
            report.grid.len()
        ),
        format!(
            "(a {GRID_SIDE}×{GRID_SIDE} grid of ±{GRID_HALF_WIDTH} platform radius at 3 heights, home orientation and ±{GRID_TILT_DEG}° tilts)."
        ),
        "Each model is put in the truth's frames by rigid alignment (Kabsch) of base points onto base points".into(),
        "and platform points onto platform points: calibration determines shape, not where the base frame is.".into(),
        "Errors are those of the platform-frame origin (position) and of the platform orientation.".into(),
        String::new(),
    ];
    let width = report
        .models
        .iter()
        .map(|m| m.name.chars().count())
        .max()
        .unwrap_or(5)
        .max(5);
    lines.push(format!(
        "{:<width$} {:>9} {:>11} {:>11} {:>11} {:>11} {:>12} {:>12}",
        "model",
        "commands",
        "pos RMS mm",
        "pos max mm",
        "ori RMS °",
        "ori max °",
        "align a mm",
        "align b mm"
    ));
    for m in &report.models {
        let (pr, pm) = m.position();
        let (or, om) = m.orientation();
        lines.push(format!(
            "{:<width$} {:>9} {:>11.5} {:>11.5} {:>11.6} {:>11.6} {:>12.4} {:>12.4}",
            m.name,
            match m.commands {
                Commands::Readings => "readings",
                Commands::Lengths => "lengths",
            },
            pr,
            pm,
            or,
            om,
            m.base_alignment_rms_mm,
            m.platform_alignment_rms_mm
        ));
        if m.fallbacks > 0 {
            lines.push(format!(
                "  ({} poses needed the full FK solve)",
                m.fallbacks
            ));
        }
    }
    lines
}

/// The JSON report (`formats.md`, "accuracy").
pub fn report_json(report: &AccuracyReport, truth_name: &str) -> serde_json::Value {
    json!({
        "truth": truth_name,
        "poses": report.grid.len(),
        "frames": "each model aligned to the truth by Kabsch: base points onto base points, platform points onto platform points",
        "models": report.models.iter().map(|m| {
            let (pr, pm) = m.position();
            let (or, om) = m.orientation();
            json!({
                "model": m.name,
                "commands": match m.commands { Commands::Readings => "readings", Commands::Lengths => "lengths" },
                "position_error_mm": {"rms": pr, "max": pm},
                "orientation_error_deg": {"rms": or, "max": om},
                "alignment_rms_mm": {"base": m.base_alignment_rms_mm, "platform": m.platform_alignment_rms_mm},
                "full_solve_fallbacks": m.fallbacks,
            })
        }).collect::<Vec<_>>(),
    })
}

/// Runs `accuracy`.
pub fn run(args: &AccuracyArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let truth = RobotSpec::new(&args.truth).load()?;
    let mut models = Vec::new();
    for spec in &args.models {
        models.push(RobotSpec::new(spec).load()?.renamed(spec.clone()));
    }
    if let Some(path) = &args.svg {
        let specs: Vec<RobotSpec> = std::iter::once(&args.truth)
            .chain(&args.models)
            .map(RobotSpec::new)
            .collect();
        let inputs: Vec<&std::path::Path> = specs.iter().filter_map(|s| s.path()).collect();
        ensure_not_input(path, &inputs)?;
    }
    let report = evaluate(&truth, &models).map_err(|reason| CliError::NoSolution { reason })?;
    // everything is rendered first, printed next, and the SVG written last: a report that cannot
    // be printed (stdout closed or full) leaves no file behind
    let svg_text = match &args.svg {
        Some(_) => Some(svg(&report, &truth).map_err(|e| CliError::Usage(format!("SVG: {e}")))?),
        None => None,
    };
    let text = if args.json {
        serde_json::to_string_pretty(&report_json(&report, &args.truth))
            .map_err(|e| CliError::Usage(e.to_string()))?
    } else {
        report_text(&report, &args.truth).join("\n")
    };
    writeln!(out, "{text}").map_err(CliError::Stdout)?;
    if let (Some(path), Some(text)) = (&args.svg, svg_text) {
        write_atomic(path, text.as_bytes())?;
    }
    Ok(())
}

/// Nominal against calibrated on the built-in robot: the truth is `nategh-agheli-2009-measured`
/// (with its identified offsets), the nominal `nategh-agheli-2009` (with the design offsets); the
/// calibration is the full model — [`Protocol::full_model_pairs`](platform_model::Protocol::full_model_pairs)
/// ((1,2)..(1,5), (2,3), (4,5): pairs that move leg 1 identify a₁, offsets.md §2), four poses each at `angles_deg`, sensor
/// readings with uniform noise of half-width `noise_mm`, every offset an unknown. Both models
/// command readings through their own offsets (what a controller does); the calibrated model is
/// the best candidate in the nominal's frames, and the evaluation aligns each model onto the truth.
pub fn calibrated_vs_nominal(
    angles_deg: &[f64],
    noise_mm: f64,
    seed: u64,
) -> Result<AccuracyReport, CliError> {
    use platform_model::{Noise, Protocol, builtin, simulate};
    let bad = |what: &str, e: platform_model::ModelError| CliError::input(what, e);
    let truth = builtin("nategh-agheli-2009-measured")
        .map_err(|e| bad("builtin:nategh-agheli-2009-measured", e))?;
    let nominal =
        builtin("nategh-agheli-2009").map_err(|e| bad("builtin:nategh-agheli-2009", e))?;
    let noise = if noise_mm > 0.0 {
        Noise::Uniform {
            amplitude: noise_mm,
        }
    } else {
        Noise::None
    };
    let protocol = Protocol::full_model(angles_deg, noise, seed);
    let no_solution = |reason: String| CliError::NoSolution { reason };
    let sim = simulate(&truth, &protocol).map_err(|e| no_solution(e.to_string()))?;
    let cal = calib_solver::calibrate(
        &nominal,
        &sim.measurements,
        &calib_solver::CalibrationOptions::default(),
    )
    .map_err(|e| no_solution(e.to_string()))?;
    if !cal.not_identified().is_empty() {
        return Err(no_solution(format!(
            "the calibration did not identify {}",
            cal.not_identified().join(", ")
        )));
    }
    let calibrated = cal
        .best_in_user_frames(&nominal, "calibrated")
        .map_err(|e| bad("calibrated model", e))?;
    evaluate(&truth, &[nominal, calibrated]).map_err(no_solution)
}

/// The lines `demo` prints of [`calibrated_vs_nominal`]: nominal against calibrated pose accuracy
/// on the built-in robot.
pub fn demo_lines(r: &AccuracyReport) -> Vec<String> {
    let (n, c) = (&r.models[0], &r.models[1]);
    vec![
        String::new(),
        format!(
            "Pose accuracy bought (gough-calib accuracy): the full model above (pairs {}, readings, 1 µm);",
            platform_model::Protocol::full_model_pairs()
                .iter()
                .map(|p| p.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        ),
        format!(
            "over {} poses within the strokes, models aligned onto the truth by Kabsch (shape only):",
            r.grid.len()
        ),
        format!(
            "  nominal:    position RMS {:>9.4} mm (max {:>8.4}), orientation RMS {:.5}°",
            n.position().0,
            n.position().1,
            n.orientation().0
        ),
        format!(
            "  calibrated: position RMS {:>9.4} mm (max {:>8.4}), orientation RMS {:.5}°  ({:.0}× better)",
            c.position().0,
            c.position().1,
            c.orientation().0,
            n.position().0 / c.position().0
        ),
    ]
}
