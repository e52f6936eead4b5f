//! `gough-calib accuracy`: the pose accuracy models of a robot buy
//! ([`forward_kinematics::accuracy`]), as a table, JSON, and a map of the position errors.

use std::io::{self, Write};
use std::path::PathBuf;

use forward_kinematics::accuracy::{
    Accuracy, AccuracyOptions, AccuracyReport, Commands, Grid, evaluate,
};
use forward_kinematics::platform_radius;
use platform_model::Geometry;
use plotters::prelude::*;

use super::{Command, OutputFile};
use crate::args::AccuracyArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;
use crate::render::{self, plot};

/// A checked `accuracy` invocation.
#[derive(Debug)]
pub(crate) struct Config {
    truth: RobotSpec,
    models: Vec<RobotSpec>,
    json: bool,
    svg: Option<PathBuf>,
}

/// The evaluation and the truth it was made on.
#[derive(Debug)]
pub(crate) struct Report {
    truth: Geometry,
    accuracy: Accuracy,
}

impl Command for Config {
    type Args = AccuracyArgs;
    type Report = Report;

    fn from_args(args: &AccuracyArgs) -> Result<Self, CliError> {
        let config = Config {
            truth: RobotSpec::new(&args.truth),
            models: args.models.iter().map(RobotSpec::new).collect(),
            json: args.json,
            svg: args.svg.clone(),
        };
        if let Some(path) = &config.svg {
            let robots: Vec<&RobotSpec> = std::iter::once(&config.truth)
                .chain(&config.models)
                .collect();
            output::ensure_not_input(path, &input::input_files(&robots, &[]))?;
        }
        Ok(config)
    }

    fn compute(&self) -> Result<Report, CliError> {
        let truth = self.truth.load()?;
        let models = self
            .models
            .iter()
            .map(|spec| Ok(spec.load()?.renamed(spec.to_string())))
            .collect::<Result<Vec<_>, CliError>>()?;
        let accuracy = evaluate(&truth, &models, &AccuracyOptions::default())
            .map_err(|e| CliError::no_solution(&e))?;
        Ok(Report { truth, accuracy })
    }

    fn print(&self, r: &Report, out: &mut dyn Write) -> io::Result<()> {
        if self.json {
            render::json(
                out,
                &AccuracyReport::new(&r.accuracy, &self.truth.to_string()),
            )
        } else {
            write_table(&r.accuracy, &self.truth.to_string(), out)
        }
    }

    fn files(&self, r: &Report) -> Result<Vec<OutputFile>, CliError> {
        let Some(path) = &self.svg else {
            return Ok(Vec::new());
        };
        let text = map(&r.accuracy, &r.truth).map_err(|e| CliError::plot(path, &e))?;
        Ok(vec![OutputFile {
            path: path.clone(),
            contents: text.into_bytes(),
            note: None,
        }])
    }
}

fn commands_name(c: Commands) -> &'static str {
    match c {
        Commands::Readings => "readings",
        Commands::Lengths => "lengths",
    }
}

/// The text report: what was evaluated and how, then one row per model.
fn write_table(r: &Accuracy, truth: &str, out: &mut dyn Write) -> io::Result<()> {
    let g = Grid::default();
    writeln!(
        out,
        "Pose accuracy against the true robot {truth}: {} commanded poses within the strokes",
        r.grid.len()
    )?;
    writeln!(
        out,
        "(a {}×{} grid of ±{} platform radius at 3 heights, home orientation and ±{}° tilts).",
        g.side, g.side, g.half_width, g.tilt_deg
    )?;
    writeln!(
        out,
        "Each model is put in the truth's frames by rigid alignment (Kabsch) of base points onto base points"
    )?;
    writeln!(
        out,
        "and platform points onto platform points: calibration determines shape, not where the base frame is."
    )?;
    writeln!(
        out,
        "Errors are those of the platform-frame origin (position) and of the platform orientation."
    )?;
    writeln!(out)?;
    write_models(r, out)
}

/// One row per model: commands, position and orientation errors, alignment residuals.
fn write_models(r: &Accuracy, out: &mut dyn Write) -> io::Result<()> {
    let width = r
        .models
        .iter()
        .map(|m| m.name.chars().count())
        .max()
        .unwrap_or(5)
        .max(5);
    writeln!(
        out,
        "{:<width$} {:>9} {:>11} {:>11} {:>11} {:>11} {:>12} {:>12}",
        "model",
        "commands",
        "pos RMS mm",
        "pos max mm",
        "ori RMS °",
        "ori max °",
        "align a mm",
        "align b mm"
    )?;
    for m in &r.models {
        let (p, o) = (m.position(), m.orientation());
        writeln!(
            out,
            "{:<width$} {:>9} {:>11.5} {:>11.5} {:>11.6} {:>11.6} {:>12.4} {:>12.4}",
            m.name,
            commands_name(m.commands),
            p.rms,
            p.max,
            o.rms,
            o.max,
            m.base_alignment_rms_mm,
            m.platform_alignment_rms_mm
        )?;
        if m.fallbacks > 0 {
            writeln!(out, "  ({} poses needed the full FK solve)", m.fallbacks)?;
        }
    }
    Ok(())
}

/// The smallest position error a map shows (mm): an exact model's errors are at rounding level.
const FLOOR_MM: f64 = 1e-12;

/// The colour scale of the map: log₁₀ of the error from `lo` (white) to `hi` (dark red), shared
/// by every panel.
struct LogScale {
    lo: f64,
    hi: f64,
}

impl LogScale {
    fn of(values: impl Iterator<Item = f64> + Clone) -> Self {
        let lo = values
            .clone()
            .map(|v| v.max(FLOOR_MM))
            .fold(f64::INFINITY, f64::min)
            .log10();
        let hi = values
            .map(|v| v.max(FLOOR_MM))
            .fold(f64::MIN_POSITIVE, f64::max)
            .log10()
            .max(lo + 1e-9);
        LogScale { lo, hi }
    }
    fn colour(&self, e: f64) -> RGBColor {
        let f = ((e.max(FLOOR_MM).log10() - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0);
        RGBColor(
            (255.0 * (1.0 - 0.2 * f)) as u8,
            (255.0 * (1.0 - 0.7 * f)) as u8,
            (255.0 * (1.0 - 0.75 * f)) as u8,
        )
    }
    fn legend(&self) -> String {
        if self.hi - self.lo < 0.01 {
            // every error the same (an exact model: all at the floor)
            format!(
                "position error at home height and orientation (mm: {:.0e} everywhere, one colour)",
                10f64.powf(self.lo)
            )
        } else {
            format!(
                "position error at home height and orientation (mm, log colour scale {:.0e}–{:.0e} shared by the panels)",
                10f64.powf(self.lo),
                10f64.powf(self.hi)
            )
        }
    }
}

/// The map: one panel per model, position error over the x–y grid at home height and home
/// orientation; cell colour on one logarithmic scale for every panel, each cell labelled with its
/// error in mm.
fn map(r: &Accuracy, truth: &Geometry) -> Result<String, plot::PlotError> {
    let plane = r.home_plane(truth.home());
    let scale = LogScale::of(
        r.models
            .iter()
            .flat_map(|m| plane.iter().map(|&(k, _)| m.errors[k].position_mm)),
    );
    let grid = Grid::default();
    let half = grid.half_width * platform_radius(truth);
    let cell = 2.0 * half / (grid.side - 1) as f64;
    let n = r.models.len();
    plot::svg((440 * n as u32, 500), |root| {
        let (top, bottom) = root.split_vertically(470);
        bottom.draw(&Text::new(scale.legend(), (10, 8), (plot::FONT, 13)))?;
        for (m, area) in r.models.iter().zip(top.split_evenly((1, n))) {
            let p = m.position();
            let caption = format!("{}: RMS {:.4} mm, max {:.4} mm", m.name, p.rms, p.max);
            let frame = plot::Frame {
                caption: &caption,
                caption_size: 14,
                margin: 12,
                label_areas: (40, 60),
            };
            let range = -half - cell / 2.0..half + cell / 2.0;
            let mut chart = plot::chart(&area, &frame, range.clone(), range)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("x from home (mm, platform axes)")
                .y_desc("y from home (mm)")
                .label_style((plot::FONT, 12))
                .draw()?;
            let error = |k: usize| m.errors[k].position_mm;
            chart.draw_series(plane.iter().map(|&(k, [x, y])| {
                Rectangle::new(
                    [
                        (x - cell / 2.0, y - cell / 2.0),
                        (x + cell / 2.0, y + cell / 2.0),
                    ],
                    scale.colour(error(k)).filled(),
                )
            }))?;
            chart.draw_series(plane.iter().map(|&(k, [x, y])| {
                Text::new(
                    format!("{:.2e}", error(k)),
                    (x - 0.42 * cell, y),
                    (plot::FONT, 9),
                )
            }))?;
        }
        Ok(())
    })
}
