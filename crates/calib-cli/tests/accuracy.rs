//! `accuracy`: the pose accuracy a calibration buys, through the libraries the command calls
//! (the evaluation's own properties — an exact model, a moved base frame, the stroke filter —
//! are unit tests of `forward_kinematics::accuracy`; the command itself is run in `fk.rs`).

use calib_solver::montecarlo::full_model_calibration;
use forward_kinematics::accuracy::{AccuracyOptions, Commands, evaluate};
use platform_model::builtin;

#[test]
fn calibration_buys_at_least_ten_times_the_position_accuracy() {
    // 1 µm uniform noise, pairs (1,2)..(1,5), (2,3), (4,5), sensor readings (the full model):
    // both models command readings through their own offsets
    let truth = builtin("nategh-agheli-2009-measured").unwrap();
    let nominal = builtin("nategh-agheli-2009").unwrap();
    let calibrated =
        full_model_calibration(&truth, &nominal, &[-60.0, -25.0, 30.0, 65.0], 0.001, 1).unwrap();
    let r = evaluate(&truth, &[nominal, calibrated], &AccuracyOptions::default()).unwrap();
    let (nominal, calibrated) = (&r.models[0], &r.models[1]);
    assert_eq!(nominal.commands, Commands::Readings);
    assert_eq!(calibrated.commands, Commands::Readings);
    let (pn, pc) = (nominal.position().rms, calibrated.position().rms);
    eprintln!(
        "RMS position error: nominal {pn} mm, calibrated {pc} mm ({} poses)",
        r.grid.len()
    );
    eprintln!(
        "RMS orientation error: nominal {}°, calibrated {}°",
        nominal.orientation().rms,
        calibrated.orientation().rms
    );
    assert!(r.grid.len() > 100);
    assert!(pc * 10.0 <= pn, "nominal {pn} mm, calibrated {pc} mm");
    assert!(calibrated.orientation().rms * 10.0 <= nominal.orientation().rms);
}
