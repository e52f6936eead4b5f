//! `gough-calib demo`: the paper's experiment reproduced on the built-in robot, the full model of
//! a real hexapod beside it ([`calib_solver::montecarlo::demo()`]), and the pose accuracy the
//! calibration buys ([`forward_kinematics::accuracy::evaluate`]), in one command.

use std::io::{self, Write};
use std::time::Instant;

use calib_solver::montecarlo::{
    DEMO_ANGLES, Demo, DemoOptions, DemoReport, Errors, FullModelResult, PAPER_FIGURES,
    PaperResult, demo,
};
use forward_kinematics::accuracy::{Accuracy, AccuracyOptions, AccuracyReport, evaluate};
use platform_model::Protocol;

use super::Command;
use crate::args::DemoArgs;
use crate::error::CliError;
use crate::input::RobotSpec;
use crate::render;

/// The truth of the demo: Nategh & Agheli's identified geometry, with its offsets.
const TRUTH: &str = "builtin:nategh-agheli-2009-measured";
/// The nominal of the demo: their design geometry.
const NOMINAL: &str = "builtin:nategh-agheli-2009";

/// A checked `demo` invocation.
#[derive(Debug)]
pub(crate) struct Config {
    options: DemoOptions,
    json: bool,
}

/// Both experiments, the pose accuracy of the nominal and of the calibrated model, and how long
/// it all took.
#[derive(Debug)]
pub(crate) struct Report {
    demo: Demo,
    accuracy: Accuracy,
    seconds: f64,
}

impl Command for Config {
    type Args = DemoArgs;
    type Report = Report;

    fn from_args(args: &DemoArgs) -> Result<Self, CliError> {
        if args.trials == 0 {
            // the Monte-Carlo rows would be statistics of nothing
            return Err(CliError::Usage("--trials must be at least 1".into()));
        }
        Ok(Config {
            options: DemoOptions {
                trials: args.trials,
                ..Default::default()
            },
            json: args.json,
        })
    }

    fn compute(&self) -> Result<Report, CliError> {
        let start = Instant::now();
        let truth = RobotSpec::new(TRUTH).load()?;
        let nominal = RobotSpec::new(NOMINAL).load()?;
        let demo = demo(&truth, &nominal, &self.options).map_err(|e| CliError::no_solution(&e))?;
        let models = [nominal, demo.calibrated.clone()];
        let accuracy = evaluate(&truth, &models, &AccuracyOptions::default())
            .map_err(|e| CliError::no_solution(&e))?;
        Ok(Report {
            demo,
            accuracy,
            seconds: start.elapsed().as_secs_f64(),
        })
    }

    fn print(&self, r: &Report, out: &mut dyn Write) -> io::Result<()> {
        if self.json {
            let accuracy = AccuracyReport::new(&r.accuracy, TRUTH);
            return render::json(out, &DemoReport::new(&r.demo, TRUTH, NOMINAL, accuracy));
        }
        write_paper(&r.demo.paper, out)?;
        writeln!(out)?;
        write_full_model(&r.demo.full_model, out)?;
        write_failures(&r.demo, out)?;
        write_accuracy(&r.accuracy, out)?;
        writeln!(out, "({:.1} s)", r.seconds)
    }
}

/// A table of errors: a title over a label column, and base, platform (and offsets) columns;
/// each row with its label, its errors and how many decimals (scientific below 1e-3).
fn write_table(
    out: &mut dyn Write,
    title: &str,
    offsets: bool,
    rows: &[(&str, Errors, usize)],
) -> io::Result<()> {
    let last = if offsets { "offsets" } else { "" };
    writeln!(
        out,
        "{title:<52} {:>12} {:>12} {:>10}",
        "base", "platform", last
    )?;
    for &(label, e, digits) in rows {
        let f = |x: f64| {
            if x != 0.0 && x.abs() < 1e-3 {
                format!("{x:.1e}")
            } else {
                format!("{x:.digits$}")
            }
        };
        let o = e.offsets.map_or(String::from("–"), f);
        writeln!(
            out,
            "{label:<52} {:>12} {:>12} {:>10}",
            f(e.base),
            f(e.platform),
            o
        )?;
    }
    Ok(())
}

fn paper_errors(p: [f64; 2]) -> Errors {
    Errors {
        base: p[0],
        platform: p[1],
        offsets: None,
    }
}

/// The paper's experiment: what it is, our errors beside the paper's and the bound, efficiency
/// and ambiguity.
fn write_paper(p: &PaperResult, out: &mut dyn Write) -> io::Result<()> {
    for line in [
        "Self-calibration of a Gough platform from its leg lengths (Daney, IFToMM 1999), reproduced.",
        "The paper's robot (INRIA's Left-Hand) has no published geometry and the paper gives no poses, so this",
        "comparison is on another robot: the hexapod machine tool of Nategh & Agheli (IJMTM 2009), their",
        "identified geometry as the truth and their design geometry as the nominal (errors up to ~5 mm).",
    ] {
        writeln!(out, "{line}")?;
    }
    writeln!(
        out,
        "Protocol: clamped pairs (1,2)..(1,5), 4 poses each at {DEMO_ANGLES:?} degrees; 5 home + 64 pose lengths."
    )?;
    writeln!(out)?;
    let mc = format!(
        "ours, 1 µm, RMS over {} Monte-Carlo trials",
        p.monte_carlo.trials
    );
    let rows = [
        (
            "paper, no noise (Left-Hand)",
            paper_errors(PAPER_FIGURES[0]),
            1,
        ),
        ("ours, no noise (RMS over points)", p.noise_free, 1),
        (
            "paper, 1 µm uniform noise (Left-Hand)",
            paper_errors(PAPER_FIGURES[1]),
            3,
        ),
        (
            "ours, 1 µm, one run (seed 1, RMS over points)",
            p.one_run,
            4,
        ),
        (&mc, p.monte_carlo.errors, 4),
        ("Cramér–Rao bound, same experiment (RMS σ)", p.cramer_rao, 4),
    ];
    write_table(out, "error on attachment points (mm)", false, &rows)?;
    writeln!(out)?;
    writeln!(
        out,
        "Efficiency: our Monte-Carlo error is {:.2}× (base) and {:.2}× (platform) the Cramér–Rao bound.",
        p.monte_carlo.errors.base / p.cramer_rao.base,
        p.monte_carlo.errors.platform / p.cramer_rao.platform
    )?;
    writeln!(
        out,
        "Ambiguity: noise-free, {} other candidates fit the lengths exactly (mirror images, radial duals{}); the",
        p.exact_fit_alternatives,
        if p.next_different_exact_fit_distance_mm.is_some() {
            " and a second genuinely different robot"
        } else {
            ""
        }
    )?;
    writeln!(
        out,
        "nominal picks the truth: {:.1} mm from it{}.",
        p.best_distance_to_nominal_mm,
        p.next_different_exact_fit_distance_mm
            .map_or(String::new(), |d| format!(
                ", the next different exact fit {d:.0} mm"
            ))
    )?;
    writeln!(
        out,
        "The paper's noisy figures are within a factor of a few of our bound on a different robot and unknown"
    )?;
    writeln!(
        out,
        "poses: consistent with an efficient estimator at wide angles (docs/results.md §4, the bound against the angles)."
    )
}

/// The full model: what it is, its errors and bound, and what offsets taken as nominal cost.
fn write_full_model(f: &FullModelResult, out: &mut dyn Write) -> io::Result<()> {
    for line in [
        "The real robot: its sensors read length − offset, and its offsets (Nategh & Agheli's identified values,",
        "up to 4.4 mm from the nominal 604.8652 mm) are unknowns too. Six pairs, (1,2)..(1,5), (2,3), (4,5), four",
    ] {
        writeln!(out, "{line}")?;
    }
    writeln!(
        out,
        "poses each at {DEMO_ANGLES:?} degrees, readings: every one of the 36 parameters in the home frame."
    )?;
    writeln!(out)?;
    let mc = format!(
        "six pairs of readings, 1 µm, RMS over {} trials",
        f.monte_carlo.trials
    );
    let rows = [
        ("six pairs of readings, no noise", f.noise_free, 1),
        (
            "six pairs of readings, 1 µm, one run (seed 1)",
            f.one_run,
            4,
        ),
        (&mc, f.monte_carlo.errors, 4),
        ("Cramér–Rao bound, six pairs (RMS σ)", f.cramer_rao, 4),
        (
            "paper's pairs, offsets taken as nominal, no noise",
            f.offsets_taken_as_nominal,
            3,
        ),
    ];
    write_table(out, "error (mm, RMS)", true, &rows)?;
    writeln!(out)?;
    writeln!(
        out,
        "Taking the offsets as nominal leaves an RMS residual of {:.1e} mm, which would pass for sensor noise,",
        f.offsets_taken_as_nominal_rms_residual_mm
    )?;
    let refused = f.offsets_taken_as_nominal_refused.is_some();
    writeln!(
        out,
        "while the base points are {:.2} mm wrong: that is what unknown offsets cost{}",
        f.offsets_taken_as_nominal.base,
        if refused {
            " (calibrate refuses that"
        } else {
            "."
        }
    )?;
    if refused {
        writeln!(
            out,
            "fit: its normalised residuals flag readings that no noise explains)."
        )?;
    }
    let offsets = f.monte_carlo.errors.offsets.unwrap_or(f64::NAN);
    writeln!(
        out,
        "Calibrated as unknowns, the offsets are found to {offsets:.3} mm ({:.2}× the bound).",
        offsets / f.cramer_rao.offsets.unwrap_or(f64::NAN)
    )
}

/// A warning for every Monte-Carlo run with failed trials.
fn write_failures(d: &Demo, out: &mut dyn Write) -> io::Result<()> {
    for (name, m) in [
        ("paper", &d.paper.monte_carlo),
        ("full-model", &d.full_model.monte_carlo),
    ] {
        if m.failed > 0 {
            writeln!(
                out,
                "warning: {} of {} {name} trials failed",
                m.failed, m.trials
            )?;
        }
    }
    Ok(())
}

/// Nominal against calibrated pose accuracy (the `accuracy` command on the demo's models).
fn write_accuracy(r: &Accuracy, out: &mut dyn Write) -> io::Result<()> {
    let (n, c) = (&r.models[0], &r.models[1]);
    let pairs: Vec<String> = Protocol::full_model_pairs()
        .iter()
        .map(|p| p.to_string())
        .collect();
    writeln!(out)?;
    writeln!(
        out,
        "Pose accuracy bought (gough-calib accuracy): the full model above (pairs {}, readings, 1 µm);",
        pairs.join(" ")
    )?;
    writeln!(
        out,
        "over {} poses within the strokes, models aligned onto the truth by Kabsch (shape only):",
        r.grid.len()
    )?;
    let (np, cp) = (n.position(), c.position());
    writeln!(
        out,
        "  nominal:    position RMS {:>9.4} mm (max {:>8.4}), orientation RMS {:.5}°",
        np.rms,
        np.max,
        n.orientation().rms
    )?;
    writeln!(
        out,
        "  calibrated: position RMS {:>9.4} mm (max {:>8.4}), orientation RMS {:.5}°  ({:.0}× better)",
        cp.rms,
        cp.max,
        c.orientation().rms,
        np.rms / cp.rms
    )
}
