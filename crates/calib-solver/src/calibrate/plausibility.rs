//! Before solving: are the recorded values those of this robot at all — on the nominal's scale
//! (a file in metres or inches, readings without `quantity = "reading"`), leg by leg near the
//! nominal's home lengths, and within the nominal's stroke?

use platform_model::{Geometry, Leg, Measurements, Quantity};

use crate::error::SolveError;

use super::CalibrationOptions;

/// Home lengths within this factor of the nominal's (either way) are on its scale: a nominal
/// rough by 30 mm per coordinate changes a 600 mm leg by well under 10 %; a unit slip changes it by
/// a factor of 10 or more.
const SCALE_FACTOR: f64 = 1.25;

/// Unit slips recognised, as the ratio of the values read to the values in mm.
const UNIT_SLIPS: [(f64, &str); 6] = [
    (1e-3, "metres"),
    (1e-2, "decimetres"),
    (1e-1, "centimetres"),
    (1.0 / 25.4, "inches"),
    (1.0 / 304.8, "feet"),
    (1e3, "micrometres"),
];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn on_scale(ratio: f64) -> bool {
    ratio.is_finite() && (1.0 / SCALE_FACTOR..=SCALE_FACTOR).contains(&ratio)
}

/// Refuses recorded values that cannot be this robot's (see the module documentation).
pub(super) fn check(
    nominal: &Geometry,
    m: &Measurements,
    opts: &CalibrationOptions,
) -> Result<(), SolveError> {
    let design = nominal.home_lengths();
    let offsets = match m.quantity {
        Quantity::Reading => nominal.offsets().unwrap_or([0.0; 6]),
        Quantity::Length => [0.0; 6],
    };
    let length = |j: usize, v: f64| v + offsets[j];
    let home: Vec<f64> = (0..6).map(|j| length(j, m.home[j])).collect();
    let (measured, designed) = (median(home.clone()), median(design.to_vec()));
    let ratio = measured / designed;
    // a nominal within ±e per coordinate moves each of a leg's two points by up to √3·e, so its
    // home length by up to 2√3·e (and its offset by e more with readings): within that, a value is
    // this robot's however far its ratio is from 1
    let within_error = |l: f64, nominal: f64| {
        let e = opts.nominal_error_mm;
        let margin = match m.quantity {
            Quantity::Length => 2.0 * 3f64.sqrt() * e,
            Quantity::Reading => (2.0 * 3f64.sqrt() + 1.0) * e,
        };
        (l - nominal).abs() <= margin
    };
    if !on_scale(ratio) && !within_error(measured, designed) {
        // values that behave like lengths in another unit: positive, and every pose's value within
        // a factor 2 of its leg's home value (readings are lengths less offsets of the order of
        // the lengths, so near zero and changing by far more than a factor 2)
        let lengths_like = m.home.iter().all(|v| *v > 0.0)
            && m.pairs
                .iter()
                .flat_map(|p| &p.poses)
                .all(|pose| (0..6).all(|j| (0.5..=2.0).contains(&(pose[j] / m.home[j]))));
        let looks_like_readings = m.quantity == Quantity::Length
            && !lengths_like
            && nominal.offsets().is_some_and(|o| {
                let with: Vec<f64> = (0..6).map(|j| m.home[j] + o[j]).collect();
                on_scale(median(with) / designed)
            });
        let factor = UNIT_SLIPS
            .iter()
            .copied()
            .filter(|_| lengths_like)
            .find(|(f, _)| (ratio / f).ln().abs() < SCALE_FACTOR.ln());
        return Err(SolveError::UnitMismatch {
            what: match m.quantity {
                Quantity::Length => "lengths",
                Quantity::Reading => "lengths (readings plus the nominal's offsets)",
            },
            measured_mm: measured,
            nominal_mm: designed,
            ratio,
            factor,
            looks_like_readings,
        });
    }
    for leg in Leg::ALL {
        let j = leg.index();
        if !on_scale(home[j] / design[j]) && !within_error(home[j], design[j]) {
            return Err(SolveError::ImplausibleHome {
                leg,
                measured_mm: home[j],
                nominal_mm: design[j],
            });
        }
    }
    let Some([min, max]) = nominal.stroke() else {
        return Ok(());
    };
    // a nominal within ±e per coordinate moves a leg's length by up to about 2e; with readings its
    // offsets add their own error
    let margin = match m.quantity {
        Quantity::Length => 2.0 * opts.nominal_error_mm,
        Quantity::Reading => 3.0 * opts.nominal_error_mm,
    };
    let outside = |l: f64| l < min - margin || l > max + margin;
    let stroke_error = |pair, pose, leg: Leg, l| SolveError::OutsideStroke {
        pair,
        pose,
        leg,
        length_mm: l,
        min_mm: min,
        max_mm: max,
        margin_mm: margin,
    };
    if let Some(leg) = Leg::ALL.into_iter().find(|l| outside(home[l.index()])) {
        return Err(stroke_error(None, None, leg, home[leg.index()]));
    }
    for pm in &m.pairs {
        for (i, pose) in pm.poses.iter().enumerate() {
            for leg in pm.pair.free_legs() {
                let l = length(leg.index(), pose[leg.index()]);
                if outside(l) {
                    return Err(stroke_error(Some(pm.pair), Some(i), leg, l));
                }
            }
        }
    }
    Ok(())
}
