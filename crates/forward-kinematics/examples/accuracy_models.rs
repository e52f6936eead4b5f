//! Writes the two models of docs/results.md's accuracy figure, as robot files in DIR:
//! `nominal-lengths.toml` (the nominal design without its sensor offsets) and `calibrated.toml`
//! (a calibration of the built-in robot from absolute lengths with 1 µm uniform noise, pairs
//! (1,2)..(1,5), (2,3), (4,5), four poses each at −60°, −25°, 30°, 65°, seed 1: the best
//! candidate in its home frame, where a₁ is identified).
//!
//! ```text
//! cargo run --release -p forward-kinematics --example accuracy_models -- DIR
//! gough-calib accuracy --truth builtin:nategh-agheli-2009-measured \
//!     --model DIR/nominal-lengths.toml --model DIR/calibrated.toml --svg docs/img/accuracy.svg
//! ```
//!
//! (`gough-calib demo` runs the same comparison in memory.)

use calib_solver::{CalibrationOptions, calibrate};
use platform_model::{
    Geometry, Leg, Noise, Protocol, REFERENCE_ANGLES_DEG, builtin, simulate, write_robot,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .ok_or("usage: accuracy_models DIR")?,
    );
    let truth = builtin("nategh-agheli-2009-measured")?;
    let nominal = builtin("nategh-agheli-2009")?;
    let pairs = Protocol::full_model_pairs();
    let protocol = Protocol::with_angles(
        &pairs,
        &REFERENCE_ANGLES_DEG,
        Noise::Uniform { amplitude: 0.001 },
        1,
    );
    let sim = simulate(&truth, &protocol)?;
    let cal = calibrate(&nominal, &sim.measurements, &CalibrationOptions::default())?;
    if !cal.model.identified_legs().contains(Leg::ONE) {
        return Err("a1 was not identified".into());
    }
    // without offsets, like the nominal below: both models then command lengths, and only their
    // geometry is compared (the calibration from lengths copies the nominal's offsets, which would
    // make `accuracy` command readings through them)
    let home = cal.best().geometry.to_geometry("calibrated")?;
    let calibrated = Geometry::new("calibrated", *home.base(), *home.platform(), *home.home())?;
    let plain = Geometry::new(
        "nominal-lengths",
        *nominal.base(),
        *nominal.platform(),
        *nominal.home(),
    )?;
    std::fs::write(
        dir.join("nominal-lengths.toml"),
        write_robot(
            &plain,
            &["nominal design without sensor offsets: lengths are commanded"],
            &[],
        ),
    )?;
    std::fs::write(
        dir.join("calibrated.toml"),
        write_robot(
            &calibrated,
            &[
                "calibrated from absolute lengths, 1 µm, pairs (1,2)..(1,5),(2,3),(4,5), seed 1",
                "home frame of the calibration (origin b1): accuracy aligns it onto the truth",
            ],
            &[],
        ),
    )?;
    eprintln!(
        "rms residual {:.2e} mm; wrote {}",
        cal.best().rms,
        dir.display()
    );
    Ok(())
}
