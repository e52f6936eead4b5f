//! `gough-calib study`: Monte-Carlo accuracy of the calibration over noise levels.
//!
//! Every (noise level, trial) pair is one simulated session with uniform length noise of
//! half-width `a` and seed `--seed + trial` (the same seeds at every level), calibrated with the
//! known σ = a/√3 and compared with the truth. The trials run in parallel; the report compares the
//! RMS of the per-trial errors with the Cramér–Rao bound, the CSV holds every trial and the SVG
//! plots error against noise on log-log axes.

use std::io::{IsTerminal, Write};
use std::ops::Range;
use std::path::PathBuf;
use std::time::Instant;

use calib_solver::montecarlo::{TrialOutcome, cramer_rao, trial};
use calib_solver::{CalibrationOptions, calibrate_unchecked};
use indicatif::{ProgressBar, ProgressStyle};
use platform_model::{Noise, Protocol};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use rayon::prelude::*;

use crate::args::StudyArgs;
use crate::commands::demo::DEMO_ANGLES;
use crate::error::CliError;
use crate::input::{self, RobotSpec};
use crate::output;

/// The most worker threads `--threads` may ask for, per core.
const MAX_THREADS_PER_CORE: usize = 4;
/// The CSV header: one row per trial.
pub const CSV_HEADER: &str = "noise_amplitude_mm,sigma_mm,seed,rms_base_error_mm,rms_platform_error_mm,max_error_mm,rms_residual_mm,ties,failure,refused";

/// A checked `study` invocation.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// The true robot.
    pub truth: RobotSpec,
    /// The nominal robot.
    pub nominal: RobotSpec,
    /// The protocol file, or `None` for the paper's protocol at [`DEMO_ANGLES`].
    pub protocol: Option<PathBuf>,
    /// Noise half-widths (mm): finite, positive, ascending, without repeats.
    pub noise: Vec<f64>,
    /// Trials per level (at least 1).
    pub trials: u64,
    /// Seed of the first trial (`seed + trials − 1` does not overflow).
    pub seed: u64,
    /// The CSV to write.
    pub csv: PathBuf,
    /// The SVG to write.
    pub svg: PathBuf,
    /// Worker threads (`None`: all cores).
    pub threads: Option<usize>,
    /// Draw a progress bar on standard error.
    pub progress: bool,
}

impl Config {
    /// Validates the arguments; the progress bar is drawn only if standard error is a terminal
    /// and `--quiet` is not given.
    pub fn from_args(args: &StudyArgs) -> Result<Self, CliError> {
        let usage = |m: String| Err(CliError::Usage(m));
        if let Some(&a) = args.noise.iter().find(|a| !(a.is_finite() && **a > 0.0)) {
            return usage(format!(
                "--noise: every level must be a finite amplitude > 0 mm, got {}",
                platform_model::Num(a)
            ));
        }
        /// Noise at or above this (mm) is no sensor noise but the size of the robot: a study of it
        /// only fails every trial.
        const ABSURD_NOISE_MM: f64 = 100.0;
        if let Some(&a) = args.noise.iter().find(|a| **a >= ABSURD_NOISE_MM) {
            return usage(format!(
                "--noise: {} mm is not sensor noise (levels must be below {ABSURD_NOISE_MM} mm; they are half-widths in mm)",
                platform_model::Num(a)
            ));
        }
        let mut noise = args.noise.clone();
        noise.sort_by(f64::total_cmp);
        noise.dedup();
        if noise.is_empty() {
            return usage("--noise: give at least one level".into());
        }
        if args.trials == 0 {
            return usage("--trials must be at least 1".into());
        }
        if usize::try_from(args.trials)
            .ok()
            .and_then(|t| t.checked_mul(noise.len()))
            .is_none()
        {
            return usage(format!("--trials {} is too many", args.trials));
        }
        if args.seed.checked_add(args.trials - 1).is_none() {
            return usage(format!(
                "--seed {} + --trials {} overflows a 64-bit seed",
                args.seed, args.trials
            ));
        }
        // one thread per core is the useful most; a few times that is harmless, thousands
        // would only exhaust the machine (each worker has its own stack)
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let most = MAX_THREADS_PER_CORE * cores;
        match args.threads {
            Some(0) => return usage("--threads must be at least 1".into()),
            Some(n) if n > most => {
                return usage(format!(
                    "--threads {n} is more than {most} ({MAX_THREADS_PER_CORE} per core on this machine's {cores}); the trials use one core each"
                ));
            }
            _ => {}
        }
        if crate::output::same_file(&args.csv, &args.svg) {
            return usage(format!(
                "--csv and --svg are the same file {}",
                args.csv.display()
            ));
        }
        let config = Config {
            truth: RobotSpec::new(&args.truth),
            nominal: RobotSpec::new(&args.nominal),
            protocol: args.protocol.clone(),
            noise,
            trials: args.trials,
            seed: args.seed,
            csv: args.csv.clone(),
            svg: args.svg.clone(),
            threads: args.threads,
            progress: !args.quiet && std::io::stderr().is_terminal(),
        };
        let robots = [&config.truth, &config.nominal];
        let protocol: Vec<&PathBuf> = config.protocol.iter().collect();
        let inputs = input::input_files(&robots, &protocol);
        output::ensure_not_input(&config.csv, &inputs)?;
        output::ensure_not_input(&config.svg, &inputs)?;
        Ok(config)
    }
}

/// The results at one noise level.
#[derive(Debug, Clone)]
pub struct Level {
    /// Noise half-width a (mm).
    pub amplitude: f64,
    /// Every trial, in seed order.
    pub outcomes: Vec<TrialOutcome>,
    /// RMS over the successful trials of their RMS errors (base, platform; mm; NaN if none).
    pub monte_carlo: (f64, f64),
    /// Cramér–Rao RMS σ at the truth (base, platform; mm).
    pub crb: (f64, f64),
}

impl Level {
    /// Trials that failed.
    pub fn failed(&self) -> usize {
        self.outcomes.iter().filter(|o| o.failure.is_some()).count()
    }
    /// Trials whose calibration refused its best candidate (counted in the statistics all the
    /// same: see [`TrialOutcome::refused`]).
    pub fn refused(&self) -> usize {
        self.outcomes.iter().filter(|o| o.refused.is_some()).count()
    }
}

/// The protocol of one trial: `base` with uniform noise of half-width `amplitude` and `seed`.
fn with_noise(base: &Protocol, amplitude: f64, seed: u64) -> Protocol {
    Protocol {
        noise: Noise::Uniform { amplitude },
        seed,
        ..base.clone()
    }
}

/// Runs every trial of `config` (in parallel) and summarizes each level.
pub fn compute(config: &Config) -> Result<Vec<Level>, CliError> {
    let truth = config.truth.load()?;
    let nominal = config.nominal.load()?;
    let base = match &config.protocol {
        Some(p) => input::load_protocol(p)?,
        None => Protocol::paper(&DEMO_ANGLES, Noise::None, config.seed),
    };
    let protocol_name = config
        .protocol
        .as_ref()
        .map_or("the built-in protocol".to_string(), |p| {
            p.display().to_string()
        });
    // before the long run: the truth must follow the protocol (a robot without offsets cannot
    // record readings: the robot is to blame; the protocol for the rest), and the session it
    // gives must be one calibrate accepts (pair rules, a nominal with offsets for readings, ...):
    // what would fail every trial is invalid input, exit 2
    let first = crate::commands::simulate::simulate_blaming(
        &truth,
        &config.truth.to_string(),
        &base,
        &protocol_name,
    )?;
    if let Err(e) = calibrate_unchecked(
        &nominal,
        &first.measurements,
        &CalibrationOptions::default(),
    ) && e.is_invalid_input()
    {
        return Err(CliError::solve(
            &config.nominal.to_string(),
            &protocol_name,
            e,
        ));
    }
    // the bound first: a protocol the truth cannot follow fails here, before the long run
    let crbs = config
        .noise
        .iter()
        .map(|&a| {
            let crb = cramer_rao(&truth, &with_noise(&base, a, config.seed), a / 3f64.sqrt())
                .map_err(|e| CliError::Inconsistent {
                    path: config
                        .protocol
                        .as_ref()
                        .map_or(config.truth.to_string(), |p| p.display().to_string()),
                    problem: format!("the truth cannot follow this protocol: {e}"),
                })?;
            Ok((crb.rms_base(), crb.rms_platform()))
        })
        .collect::<Result<Vec<_>, CliError>>()?;

    let trials = config.trials as usize;
    let jobs = config.noise.len() * trials;
    let bar = if config.progress {
        ProgressBar::new(jobs as u64)
    } else {
        ProgressBar::hidden()
    };
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {per_sec}, eta {eta}")
    {
        bar.set_style(style);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::Usage(format!("--threads: cannot start the worker threads: {e}")))?;
    let outcomes: Vec<TrialOutcome> = pool.install(|| {
        (0..jobs)
            .into_par_iter()
            .map(|j| {
                let a = config.noise[j / trials];
                let protocol = with_noise(&base, a, config.seed + (j % trials) as u64);
                let opts = CalibrationOptions {
                    sigma: Some(a / 3f64.sqrt()),
                    ..Default::default()
                };
                let outcome = trial(&truth, &nominal, &protocol, &opts);
                bar.inc(1);
                outcome
            })
            .collect()
    });
    bar.finish_and_clear();

    Ok(config
        .noise
        .iter()
        .zip(crbs)
        .zip(outcomes.chunks(trials))
        .map(|((&amplitude, crb), chunk)| {
            let ok: Vec<_> = chunk.iter().filter(|o| o.failure.is_none()).collect();
            let rms = |f: fn(&TrialOutcome) -> f64| {
                if ok.is_empty() {
                    f64::NAN
                } else {
                    (ok.iter().map(|o| f(o).powi(2)).sum::<f64>() / ok.len() as f64).sqrt()
                }
            };
            Level {
                amplitude,
                monte_carlo: (rms(|o| o.rms_base_error), rms(|o| o.rms_platform_error)),
                crb,
                outcomes: chunk.to_vec(),
            }
        })
        .collect())
}

/// The CSV of every trial ([`CSV_HEADER`]); a failure text is quoted, on one line.
pub fn csv(levels: &[Level]) -> String {
    let mut text = format!("{CSV_HEADER}\n");
    for level in levels {
        let sigma = level.amplitude / 3f64.sqrt();
        for o in &level.outcomes {
            let quoted = |t: &Option<String>| {
                t.as_ref().map_or(String::new(), |f| {
                    format!("\"{}\"", f.replace('"', "\"\"").replace(['\r', '\n'], " "))
                })
            };
            let (failure, refused) = (
                quoted(&o.failure.as_ref().map(|f| f.to_string())),
                quoted(&o.refused.as_ref().map(|f| f.to_string())),
            );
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

/// The SVG plot: per-trial base errors, the Monte-Carlo RMS errors and the Cramér–Rao bounds
/// against the noise half-width, log-log.
pub fn svg(levels: &[Level]) -> Result<String, String> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (900, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let x = log_range(levels.iter().map(|l| l.amplitude), 1.4);
        let y = log_range(
            levels.iter().flat_map(|l| {
                let trials = l.outcomes.iter().map(|o| o.rms_base_error);
                trials.chain([l.monte_carlo.0, l.monte_carlo.1, l.crb.0, l.crb.1])
            }),
            1.6,
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Calibration error against length noise (Monte-Carlo vs Cramér–Rao)",
                ("sans-serif", 22),
            )
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x.log_scale(), y.log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("uniform noise half-width a (mm)")
            .y_desc("attachment point error (mm)")
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .axis_desc_style(("sans-serif", 16))
            .label_style(("sans-serif", 13))
            .light_line_style(BLACK.mix(0.05))
            .bold_line_style(BLACK.mix(0.15))
            .draw()
            .map_err(|e| e.to_string())?;

        let base = RGBColor(31, 119, 180);
        let platform = RGBColor(214, 39, 40);
        // the bounds in darker shades, drawn over the Monte-Carlo lines they often cover
        let (base_dark, platform_dark) = (RGBColor(8, 48, 107), RGBColor(103, 0, 13));
        let points = levels.iter().flat_map(|l| {
            l.outcomes
                .iter()
                .filter(|o| o.rms_base_error.is_finite() && o.rms_base_error > 0.0)
                .map(|o| Circle::new((l.amplitude, o.rms_base_error), 2, base.mix(0.3).filled()))
        });
        chart
            .draw_series(points)
            .map_err(|e| e.to_string())?
            .label("one trial, RMS base error")
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, base.mix(0.5).filled()));
        let finite = |f: fn(&Level) -> f64| -> Vec<(f64, f64)> {
            levels
                .iter()
                .map(|l| (l.amplitude, f(l)))
                .filter(|(_, e)| e.is_finite() && *e > 0.0)
                .collect()
        };
        for (name, colour, f) in [
            (
                "Monte-Carlo RMS, base",
                base,
                (|l: &Level| l.monte_carlo.0) as fn(&Level) -> f64,
            ),
            ("Monte-Carlo RMS, platform", platform, |l: &Level| {
                l.monte_carlo.1
            }),
        ] {
            chart
                .draw_series(
                    LineSeries::new(finite(f), colour.mix(0.6).stroke_width(3)).point_size(4),
                )
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.mix(0.6).stroke_width(3))
                });
        }
        for (name, colour, f) in [
            (
                "Cramér–Rao bound, base",
                base_dark,
                (|l: &Level| l.crb.0) as fn(&Level) -> f64,
            ),
            (
                "Cramér–Rao bound, platform",
                platform_dark,
                |l: &Level| l.crb.1,
            ),
        ] {
            chart
                .draw_series(DashedLineSeries::new(
                    finite(f),
                    8,
                    5,
                    colour.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 20, y)], 6, 3, colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(text)
}

/// Runs `study`: every trial, then the CSV and SVG, and a table of the levels on `out`.
pub fn run(args: &StudyArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let config = Config::from_args(args)?;
    let start = Instant::now();
    let levels = compute(&config)?;
    let elapsed = start.elapsed().as_secs_f64();
    // the SVG is rendered before anything is written, so that a failure leaves no file behind
    let svg_text = svg(&levels).map_err(|e| CliError::Write {
        path: config.svg.display().to_string(),
        source: std::io::Error::other(e),
    })?;

    let w = |out: &mut dyn Write, s: String| writeln!(out, "{s}").map_err(CliError::Stdout);
    w(
        out,
        format!(
            "Monte-Carlo study: truth {}, nominal {}, {} trials per level (σ = a/√3 known)",
            config.truth, config.nominal, config.trials
        ),
    )?;
    w(out, String::new())?;
    w(
        out,
        format!(
            "{:>10} {:>9} {:>11} {:>11} {:>11} {:>11} {:>7} {:>7}",
            "a (mm)",
            "ok/failed",
            "RMS base",
            "RMS platf.",
            "CRB base",
            "CRB platf.",
            "ratio b",
            "ratio p"
        ),
    )?;
    for l in &levels {
        let failed = l.failed();
        w(
            out,
            format!(
                "{:>10.2e} {:>9} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>7.2} {:>7.2}",
                l.amplitude,
                format!("{}/{failed}", l.outcomes.len() - failed),
                l.monte_carlo.0,
                l.monte_carlo.1,
                l.crb.0,
                l.crb.1,
                l.monte_carlo.0 / l.crb.0,
                l.monte_carlo.1 / l.crb.1
            ),
        )?;
    }
    let total: usize = levels.iter().map(|l| l.outcomes.len()).sum();
    let failed: usize = levels.iter().map(Level::failed).sum();
    let refused: usize = levels.iter().map(Level::refused).sum();
    w(out, String::new())?;
    if refused > 0 {
        w(
            out,
            format!(
                "note: {refused} of {total} trials were refused by the checks of calibrate (see the refused column of {}; at the stated noise the outlier test alone refuses about 0.1 % by design); their errors are in the statistics",
                config.csv.display()
            ),
        )?;
    }
    if failed > 0 {
        w(
            out,
            format!(
                "warning: {failed} of {total} trials failed (see the failure column of {})",
                config.csv.display()
            ),
        )?;
    }
    let threads = config.threads.unwrap_or_else(rayon::current_num_threads);
    w(
        out,
        format!(
            "{total} trials in {elapsed:.2} s: {:.1} trials per second on {threads} thread{}",
            total as f64 / elapsed.max(1e-9),
            if threads == 1 { "" } else { "s" }
        ),
    )?;
    // the files last: nothing is written when the report cannot be
    out.flush().map_err(CliError::Stdout)?;
    output::write_atomic(&config.csv, csv(&levels).as_bytes())?;
    output::write_atomic(&config.svg, svg_text.as_bytes())?;
    w(
        out,
        format!(
            "wrote {} and {}",
            config.csv.display(),
            config.svg.display()
        ),
    )
}
