//! `gough-calib study`: Monte-Carlo accuracy of the calibration over noise levels
//! ([`calib_solver::montecarlo::study()`]): a table of the levels against the Cramér–Rao bound,
//! the CSV of every trial and an SVG plot of error against noise on log-log axes.

use std::fmt::Display;
use std::io::{self, IsTerminal, Write};
use std::ops::Range;
use std::path::PathBuf;
use std::time::Instant;

use calib_solver::montecarlo::{
    DEMO_ANGLES, Level, MAX_THREADS_PER_CORE, Parallelism, ParallelismError, Study, StudyError,
    StudyOptions, StudyOptionsError, study,
};
use indicatif::{ProgressBar, ProgressStyle};
use platform_model::{Noise, Protocol};
use plotters::coord::combinators::LogCoord;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::simulate::blame_simulation;
use super::{Command, OutputFile};
use crate::args::StudyArgs;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;
use crate::render::plot;

/// The CSV header: one row per trial.
const CSV_HEADER: &str = "noise_amplitude_mm,sigma_mm,seed,rms_base_error_mm,rms_platform_error_mm,max_error_mm,rms_residual_mm,ties,failure,refused";

/// A checked `study` invocation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Config {
    /// The true robot.
    truth: RobotSpec,
    /// The nominal robot.
    nominal: RobotSpec,
    /// The protocol file, or `None` for the paper's protocol at [`DEMO_ANGLES`].
    protocol: Option<PathBuf>,
    /// Levels, trials, seeds, threads.
    options: StudyOptions,
    /// The CSV to write.
    csv: PathBuf,
    /// The SVG to write.
    svg: PathBuf,
    /// Draw a progress bar on standard error.
    progress: bool,
}

/// A study and how long it took.
#[derive(Debug)]
pub(crate) struct Report {
    study: Study,
    seconds: f64,
}

impl Command for Config {
    type Args = StudyArgs;
    type Report = Report;

    /// The progress bar is drawn only if standard error is a terminal and `--quiet` is not given.
    fn from_args(args: &StudyArgs) -> Result<Self, CliError> {
        let mut options = StudyOptions::new(
            args.noise.clone(),
            args.trials,
            args.seed,
            Parallelism::AllCores,
        )
        .map_err(options_usage)?;
        if let Some(n) = args.threads {
            options.parallelism = Parallelism::threads(n).map_err(threads_usage)?;
        }
        if output::same_file(&args.csv, &args.svg) {
            return Err(CliError::Usage(format!(
                "--csv and --svg are the same file {}",
                args.csv.display()
            )));
        }
        let config = Config {
            truth: RobotSpec::new(&args.truth),
            nominal: RobotSpec::new(&args.nominal),
            protocol: args.protocol.clone(),
            options,
            csv: args.csv.clone(),
            svg: args.svg.clone(),
            progress: !args.quiet && io::stderr().is_terminal(),
        };
        let robots = [&config.truth, &config.nominal];
        let protocol: Vec<&PathBuf> = config.protocol.iter().collect();
        let inputs = input::input_files(&robots, &protocol);
        output::ensure_not_input(&config.csv, &inputs)?;
        output::ensure_not_input(&config.svg, &inputs)?;
        Ok(config)
    }

    fn compute(&self) -> Result<Report, CliError> {
        let truth = self.truth.load()?;
        let nominal = self.nominal.load()?;
        let protocol = match &self.protocol {
            Some(p) => input::load_protocol(p)?,
            None => Protocol::paper(&DEMO_ANGLES, Noise::None, self.options.seed),
        };
        let start = Instant::now();
        let bar = self.progress_bar();
        let result = study(&truth, &nominal, &protocol, &self.options, &|| bar.inc(1));
        bar.finish_and_clear();
        let study = result.map_err(|e| self.blame(e))?;
        Ok(Report {
            study,
            seconds: start.elapsed().as_secs_f64(),
        })
    }

    fn print(&self, r: &Report, out: &mut dyn Write) -> io::Result<()> {
        writeln!(
            out,
            "Monte-Carlo study: truth {}, nominal {}, {} trials per level (σ = a/√3 known)",
            self.truth, self.nominal, self.options.trials
        )?;
        writeln!(out)?;
        write_levels(&r.study.levels, out)?;
        writeln!(out)?;
        self.write_counts(r, out)
    }

    /// The CSV and the SVG, both rendered before anything is written.
    fn files(&self, r: &Report) -> Result<Vec<OutputFile>, CliError> {
        let svg = plot_levels(&r.study.levels).map_err(|e| CliError::plot(&self.svg, &e))?;
        Ok(vec![
            OutputFile {
                path: self.csv.clone(),
                contents: csv(&r.study.levels).into_bytes(),
                note: None,
            },
            OutputFile {
                path: self.svg.clone(),
                contents: svg.into_bytes(),
                note: Some(format!(
                    "wrote {} and {}",
                    self.csv.display(),
                    self.svg.display()
                )),
            },
        ])
    }
}

impl Config {
    fn progress_bar(&self) -> ProgressBar {
        let jobs = self.options.noise.len() as u64 * self.options.trials;
        let bar = if self.progress {
            ProgressBar::new(jobs)
        } else {
            ProgressBar::hidden()
        };
        if let Ok(style) =
            ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {per_sec}, eta {eta}")
        {
            bar.set_style(style);
        }
        bar
    }

    fn protocol_name(&self) -> String {
        self.protocol
            .as_ref()
            .map_or("the built-in protocol".to_string(), |p| {
                p.display().to_string()
            })
    }

    /// A study error blamed on the file that can fix it: the truth for what only a robot can
    /// cause, the nominal for a degenerate nominal, the protocol for the rest.
    fn blame(&self, e: StudyError) -> CliError {
        match e {
            StudyError::Simulation(e) => {
                blame_simulation(&self.truth.to_string(), &self.protocol_name(), e)
            }
            StudyError::Calibration(e) => {
                CliError::solve(&self.nominal.to_string(), &self.protocol_name(), e)
            }
            e @ StudyError::Bound(_) => CliError::Inconsistent {
                path: self
                    .protocol
                    .as_ref()
                    .map_or(self.truth.to_string(), |p| p.display().to_string()),
                problem: e.to_string(),
            },
            StudyError::Parallelism(e) => threads_usage(e),
            e => CliError::no_solution(&e),
        }
    }

    /// Refused and failed trials, and the throughput.
    fn write_counts(&self, r: &Report, out: &mut dyn Write) -> io::Result<()> {
        let (total, failed, refused) = r.study.counts();
        if refused > 0 {
            writeln!(
                out,
                "note: {refused} of {total} trials were refused by the checks of calibrate (see the refused column of {}; at the stated noise the outlier test alone refuses about 0.1 % by design); their errors are in the statistics",
                self.csv.display()
            )?;
        }
        if failed > 0 {
            writeln!(
                out,
                "warning: {failed} of {total} trials failed (see the failure column of {})",
                self.csv.display()
            )?;
        }
        let threads = r.study.threads;
        writeln!(
            out,
            "{total} trials in {:.2} s: {:.1} trials per second on {threads} thread{}",
            r.seconds,
            total as f64 / r.seconds.max(1e-9),
            if threads == 1 { "" } else { "s" }
        )
    }
}

/// `--threads` refused, in the flag's words.
fn threads_usage(e: ParallelismError) -> CliError {
    CliError::Usage(match e {
        ParallelismError::Zero => "--threads must be at least 1".into(),
        ParallelismError::TooMany {
            requested,
            most,
            cores,
        } => format!(
            "--threads {requested} is more than {most} ({MAX_THREADS_PER_CORE} per core on this machine's {cores}); the trials use one core each"
        ),
        other => format!("--threads: {other}"),
    })
}

/// Study options refused, in the flags' words.
fn options_usage(e: StudyOptionsError) -> CliError {
    CliError::Usage(match e {
        StudyOptionsError::NoTrials => "--trials must be at least 1".into(),
        StudyOptionsError::TooManyTrials { trials } => format!("--trials {trials} is too many"),
        StudyOptionsError::SeedOverflow { seed, trials } => {
            format!("--seed {seed} + --trials {trials} overflows a 64-bit seed")
        }
        other => format!("--noise: {other}"),
    })
}

/// The table of the levels: successes, Monte-Carlo RMS errors, the bounds and their ratios.
fn write_levels(levels: &[Level], out: &mut dyn Write) -> io::Result<()> {
    writeln!(
        out,
        "{:>10} {:>9} {:>11} {:>11} {:>11} {:>11} {:>7} {:>7}",
        "a (mm)",
        "ok/failed",
        "RMS base",
        "RMS platf.",
        "CRB base",
        "CRB platf.",
        "ratio b",
        "ratio p"
    )?;
    for l in levels {
        let failed = l.failed();
        writeln!(
            out,
            "{:>10.2e} {:>9} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>7.2} {:>7.2}",
            l.amplitude,
            format!("{}/{failed}", l.outcomes.len() - failed),
            l.monte_carlo.base,
            l.monte_carlo.platform,
            l.crb.base,
            l.crb.platform,
            l.monte_carlo.base / l.crb.base,
            l.monte_carlo.platform / l.crb.platform
        )?;
    }
    Ok(())
}

/// A failure or refusal as a CSV field: quoted, on one line; empty when there is none.
fn quoted(reason: Option<&impl Display>) -> String {
    reason.map_or(String::new(), |r| {
        let text = r.to_string();
        format!(
            "\"{}\"",
            text.replace('"', "\"\"").replace(['\r', '\n'], " ")
        )
    })
}

/// The CSV of every trial ([`CSV_HEADER`]); a failure text is quoted, on one line.
fn csv(levels: &[Level]) -> String {
    let mut text = format!("{CSV_HEADER}\n");
    for level in levels {
        let sigma = level.sigma();
        for o in &level.outcomes {
            let (failure, refused) = (quoted(o.failure.as_ref()), quoted(o.refused.as_ref()));
            text += &format!(
                "{:?},{sigma:?},{},{:?},{:?},{:?},{:?},{},{failure},{refused}\n",
                level.amplitude,
                o.seed,
                o.rms_base_error,
                o.rms_platform_error,
                o.max_error,
                o.rms_residual,
                o.ties
            );
        }
    }
    text
}

/// A log-scale range holding every positive finite value of `values`, with a margin.
fn log_range(values: impl Iterator<Item = f64>, margin: f64) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if hi > 0.0 {
        lo / margin..hi * margin
    } else {
        1e-6..1.0
    }
}

/// The colours of the plot: base and platform, the bounds in darker shades (drawn over the
/// Monte-Carlo lines they often cover).
const BASE: RGBColor = RGBColor(31, 119, 180);
const PLATFORM: RGBColor = RGBColor(214, 39, 40);
const BASE_DARK: RGBColor = RGBColor(8, 48, 107);
const PLATFORM_DARK: RGBColor = RGBColor(103, 0, 13);

/// One curve of the plot: its legend, colour and value per level.
type Curve = (&'static str, RGBColor, fn(&Level) -> f64);

/// The SVG plot: per-trial base errors, the Monte-Carlo RMS errors and the Cramér–Rao bounds
/// against the noise half-width, log-log.
fn plot_levels(levels: &[Level]) -> Result<String, plot::PlotError> {
    plot::svg((900, 640), |root| {
        let x = log_range(levels.iter().map(|l| l.amplitude), 1.4);
        let y = log_range(
            levels.iter().flat_map(|l| {
                let trials = l.outcomes.iter().map(|o| o.rms_base_error);
                trials.chain([
                    l.monte_carlo.base,
                    l.monte_carlo.platform,
                    l.crb.base,
                    l.crb.platform,
                ])
            }),
            1.6,
        );
        let frame = plot::Frame {
            caption: "Calibration error against length noise (Monte-Carlo vs Cramér–Rao)",
            caption_size: 22,
            margin: 20,
            label_areas: (50, 80),
        };
        let mut chart = plot::chart(root, &frame, x.log_scale(), y.log_scale())?;
        chart
            .configure_mesh()
            .x_desc("uniform noise half-width a (mm)")
            .y_desc("attachment point error (mm)")
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .axis_desc_style((plot::FONT, 16))
            .label_style((plot::FONT, 13))
            .light_line_style(BLACK.mix(0.05))
            .bold_line_style(BLACK.mix(0.15))
            .draw()?;
        draw_trials(&mut chart, levels)?;
        draw_curves(&mut chart, levels)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.4))
            .label_font((plot::FONT, 14))
            .draw()?;
        Ok(())
    })
}

/// The log–log chart of the plot.
type LogLog<'a, 'b> = plot::Chart<'a, 'b, LogCoord<f64>, LogCoord<f64>>;

/// Every trial's RMS base error, as a faint dot.
fn draw_trials(chart: &mut LogLog<'_, '_>, levels: &[Level]) -> Result<(), plot::PlotError> {
    let points = levels.iter().flat_map(|l| {
        l.outcomes
            .iter()
            .filter(|o| o.rms_base_error.is_finite() && o.rms_base_error > 0.0)
            .map(|o| Circle::new((l.amplitude, o.rms_base_error), 2, BASE.mix(0.3).filled()))
    });
    chart
        .draw_series(points)?
        .label("one trial, RMS base error")
        .legend(move |(x, y)| Circle::new((x + 10, y), 3, BASE.mix(0.5).filled()));
    Ok(())
}

/// The Monte-Carlo RMS errors as lines, the Cramér–Rao bounds as dashed lines over them.
fn draw_curves(chart: &mut LogLog<'_, '_>, levels: &[Level]) -> Result<(), plot::PlotError> {
    let monte_carlo: [Curve; 2] = [
        ("Monte-Carlo RMS, base", BASE, |l| l.monte_carlo.base),
        ("Monte-Carlo RMS, platform", PLATFORM, |l| {
            l.monte_carlo.platform
        }),
    ];
    for (name, colour, f) in monte_carlo {
        let style = colour.mix(0.6).stroke_width(3);
        chart
            .draw_series(LineSeries::new(positive(levels, f), style).point_size(4))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    let bounds: [Curve; 2] = [
        ("Cramér–Rao bound, base", BASE_DARK, |l| l.crb.base),
        ("Cramér–Rao bound, platform", PLATFORM_DARK, |l| {
            l.crb.platform
        }),
    ];
    for (name, colour, f) in bounds {
        let style = colour.stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(positive(levels, f), 8, 5, style))?
            .label(name)
            .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 20, y)], 6, 3, style));
    }
    Ok(())
}

/// The points `(a, f(level))` with a positive finite value: what a log scale can show.
fn positive(levels: &[Level], f: fn(&Level) -> f64) -> Vec<(f64, f64)> {
    levels
        .iter()
        .map(|l| (l.amplitude, f(l)))
        .filter(|(_, e)| e.is_finite() && *e > 0.0)
        .collect()
}
