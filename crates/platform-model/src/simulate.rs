//! Simulation of the clamped-pair measurement protocol.
//!
//! The true geometry is driven through each pair's poses exactly (closed-form angles for driven
//! legs), and every recorded length gets independent noise from a seeded ChaCha8 generator: the
//! six home lengths first, then pair by pair, pose by pose, the four free legs in leg order.
//! Clamped legs' entries repeat their (noisy) home value, as the measurement file format says.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::error::{KeyProblem, ModelError, PoseSpec};
use crate::files::MAX_LENGTH_MM;
use crate::files::measurements::{Measurements, PairMeasurements, Quantity};
use crate::files::protocol::{
    MIN_ANGLE_SEPARATION_DEG, Motion, Noise, PoseAngleProblem, Protocol, Record, pose_angle_problem,
};
use crate::geometry::Geometry;
use crate::pair::wrap;

/// The result of a simulation: the measurement file's content and the true angles.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// What the robot's encoders would have recorded.
    pub measurements: Measurements,
    /// The true angle (radians) of every pose, pair by pair.
    pub angles: Vec<Vec<f64>>,
}

struct NoiseSource {
    rng: ChaCha8Rng,
    noise: Noise,
    normal: Option<Normal<f64>>,
}

impl NoiseSource {
    fn new(noise: Noise, seed: u64) -> Self {
        let normal = match noise {
            Noise::Gaussian { sigma } => Normal::new(0.0, sigma).ok(),
            _ => None,
        };
        NoiseSource {
            rng: ChaCha8Rng::seed_from_u64(seed),
            noise,
            normal,
        }
    }
    fn sample(&mut self) -> f64 {
        match self.noise {
            Noise::None => 0.0,
            Noise::Uniform { amplitude } => {
                if amplitude > 0.0 {
                    self.rng.random_range(-amplitude..=amplitude)
                } else {
                    0.0
                }
            }
            Noise::Gaussian { .. } => self.normal.map_or(0.0, |n| n.sample(&mut self.rng)),
        }
    }
}

/// The angles (radians) of one pair's poses, resolving driven-leg lengths in closed form.
///
/// An unreachable length gives [`ModelError::Unreachable`]; [`simulate`] also says which length.
pub fn pair_angles(
    g: &Geometry,
    pair: crate::ClampedPair,
    motion: &Motion,
) -> Result<Vec<f64>, ModelError> {
    resolve_angles(g, pair, motion).map_err(|(_, e)| e)
}

/// [`pair_angles`], with the index of the length that failed.
fn resolve_angles(
    g: &Geometry,
    pair: crate::ClampedPair,
    motion: &Motion,
) -> Result<Vec<f64>, (usize, ModelError)> {
    match motion {
        Motion::Angles(a) => Ok(a.clone()),
        Motion::Driven {
            leg,
            lengths,
            hints,
        } => lengths
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let [t1, t2] = g.driven_angles(pair, *leg, *l).map_err(|e| (i, e))?;
                let pick = match hints.as_ref().and_then(|h| h.get(i)) {
                    Some(h) => {
                        if wrap(t1 - h).abs() <= wrap(t2 - h).abs() {
                            t1
                        } else {
                            t2
                        }
                    }
                    None => {
                        if t1.abs() <= t2.abs() {
                            t1
                        } else {
                            t2
                        }
                    }
                };
                Ok(pick)
            })
            .collect(),
    }
}

/// Simulates a protocol on a geometry.
///
/// With `record = readings` ([`Record::Readings`]) every value is `true length − true offset`
/// (plus noise), and the geometry must carry its offsets.
///
/// Refused, with an error naming the protocol key of the pose (`pair[i].angles[j]`, or
/// `pair[i].lengths[j]` for a driven leg): a driven length out of reach; a pose at (within
/// [`MIN_ANGLE_SEPARATION_DEG`]) the home pose or at the angle of an earlier pose of its pair,
/// which would give a measurement file that [`crate::parse_measurements`] refuses; and, with a
/// stroke on the geometry, a pose that would take a leg out of it.
///
/// ```
/// use platform_model::{simulate, parse_protocol, ClampedPair, KeyProblem, ParseOptions, SymmetricHexapod};
/// let g = SymmetricHexapod::default().build().unwrap();
/// let o = ParseOptions::default();
/// let p = parse_protocol("[[pair]]\nclamped = [1, 2]\nangles = [-40, -15, 20, 45]\n", &o).unwrap().value;
/// let sim = simulate(&g, &p).unwrap();
/// let exact = g.pair_leg_lengths(ClampedPair::new(1, 2).unwrap(), 20f64.to_radians());
/// approx::assert_relative_eq!(sim.measurements.pairs[0].poses[2][3], exact[3], epsilon = 1e-9);
/// // a driven length equal to the home length resolves to the home pose
/// let home = g.home_lengths()[2];
/// let p = parse_protocol(&format!("[[pair]]\nclamped = [1, 2]\ndriven = 3\nlengths = [{home:?}]\n"), &o).unwrap().value;
/// let err = simulate(&g, &p).unwrap_err();
/// assert_eq!(err.key(), Some("pair[0].lengths[0]"));
/// assert!(matches!(err.key_problem(), Some(KeyProblem::PoseAtHome { .. })));
/// ```
pub fn simulate(g: &Geometry, protocol: &Protocol) -> Result<Simulation, ModelError> {
    check_noise(protocol.noise)?;
    let (quantity, zero) = recorded_zero(g, protocol.record)?;
    let mut noise = NoiseSource::new(protocol.noise, protocol.seed);
    let exact_home = g.home_lengths();
    let home: [f64; 6] = std::array::from_fn(|i| exact_home[i] - zero[i] + noise.sample());
    let mut pairs = Vec::with_capacity(protocol.pairs.len());
    let mut all_angles = Vec::with_capacity(protocol.pairs.len());
    for (block, pp) in protocol.pairs.iter().enumerate() {
        let pose = PoseKeys::new(block, pp);
        let angles = checked_angles(g, pp, &pose)?;
        let mut poses = Vec::with_capacity(angles.len());
        for (i, &theta) in angles.iter().enumerate() {
            let exact = exact_pose_lengths(g, pp.pair, theta, &pose.key(i))?;
            let mut row = home;
            for leg in pp.pair.free_legs() {
                let j = leg.index();
                row[j] = exact[j] - zero[j] + noise.sample();
            }
            poses.push(row);
        }
        pairs.push(PairMeasurements {
            pair: pp.pair,
            driven: pose.driven,
            poses,
        });
        all_angles.push(angles);
    }
    Ok(Simulation {
        measurements: Measurements {
            quantity,
            home,
            pairs,
        },
        angles: all_angles,
    })
}

/// A noise parameter must be finite, ≥ 0 and at most [`MAX_LENGTH_MM`].
fn check_noise(noise: Noise) -> Result<(), ModelError> {
    let parameter = match noise {
        Noise::None => 0.0,
        Noise::Uniform { amplitude } => amplitude,
        Noise::Gaussian { sigma } => sigma,
    };
    if !(parameter.is_finite() && (0.0..=MAX_LENGTH_MM).contains(&parameter)) {
        return Err(ModelError::AbsurdNoise {
            value: parameter,
            max: MAX_LENGTH_MM,
        });
    }
    Ok(())
}

/// What a leg records: its length (zero subtracted), or its length less its offset.
fn recorded_zero(g: &Geometry, record: Record) -> Result<(Quantity, [f64; 6]), ModelError> {
    match record {
        Record::Lengths => Ok((Quantity::Length, [0.0; 6])),
        Record::Readings => Ok((
            Quantity::Reading,
            g.offsets().ok_or_else(|| ModelError::NoOffsets {
                robot: g.name().to_string(),
            })?,
        )),
    }
}

/// The protocol keys of one pair block's poses, for messages.
struct PoseKeys {
    block: usize,
    /// `"angles"` or `"lengths"`: the list a pose is an entry of.
    list: &'static str,
    driven: Option<crate::Leg>,
}

impl PoseKeys {
    fn new(block: usize, pp: &crate::ProtocolPair) -> Self {
        let (list, driven) = match &pp.motion {
            Motion::Driven { leg, .. } => ("lengths", Some(*leg)),
            Motion::Angles(_) => ("angles", None),
        };
        PoseKeys {
            block,
            list,
            driven,
        }
    }
    fn key(&self, i: usize) -> String {
        format!("pair[{}].{}[{i}]", self.block, self.list)
    }
}

/// The angles of one pair block, refused when one is not finite, at home, or repeats an earlier
/// pose of the block (the measurement file would be refused).
fn checked_angles(
    g: &Geometry,
    pp: &crate::ProtocolPair,
    keys: &PoseKeys,
) -> Result<Vec<f64>, ModelError> {
    let angles = resolve_angles(g, pp.pair, &pp.motion).map_err(|(i, e)| e.at_key(keys.key(i)))?;
    // what a pose is, in messages: "angle θ°" or "length ℓ mm of leg d (angle θ°)"
    let what = |i: usize| match (&pp.motion, keys.driven) {
        (Motion::Driven { lengths, .. }, Some(leg)) => PoseSpec::Driven {
            length: lengths[i],
            leg,
            radians: angles[i],
        },
        _ => PoseSpec::Angle { radians: angles[i] },
    };
    if let Some(i) = angles.iter().position(|t| !t.is_finite()) {
        return Err(ModelError::invalid(
            keys.key(i),
            KeyProblem::AngleNotFinite { value: angles[i] },
        ));
    }
    let degrees: Vec<f64> = angles.iter().map(|t| t.to_degrees()).collect();
    let problem = match pose_angle_problem(&degrees) {
        None => return Ok(angles),
        Some((i, PoseAngleProblem::Home)) => (
            i,
            KeyProblem::PoseAtHome {
                pose: what(i),
                tolerance: MIN_ANGLE_SEPARATION_DEG,
            },
        ),
        Some((i, PoseAngleProblem::Repeats(j))) => (
            i,
            KeyProblem::PoseRepeats {
                pose: what(i),
                other_key: keys.key(j),
                tolerance: MIN_ANGLE_SEPARATION_DEG,
            },
        ),
    };
    Err(ModelError::invalid(keys.key(problem.0), problem.1))
}

/// The exact leg lengths at angle `theta` of `pair`, refused (at `key`) when a free leg leaves the
/// geometry's stroke.
fn exact_pose_lengths(
    g: &Geometry,
    pair: crate::ClampedPair,
    theta: f64,
    key: &str,
) -> Result<[f64; 6], ModelError> {
    let exact = g.pair_leg_lengths(pair, theta);
    if let Some([min, max]) = g.stroke() {
        for leg in pair.free_legs() {
            let length = exact[leg.index()];
            if length < min || length > max {
                return Err(ModelError::invalid(
                    key,
                    KeyProblem::OutsideStroke {
                        degrees: theta.to_degrees(),
                        leg,
                        length,
                        min,
                        max,
                    },
                ));
            }
        }
    }
    Ok(exact)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ClampedPair, Leg, ProtocolPair, SymmetricHexapod};
    use approx::assert_relative_eq;

    fn protocol(noise: Noise, seed: u64, poses: usize) -> Protocol {
        let angles: Vec<f64> = (0..poses)
            .map(|i| (-0.8 + 1.6 * i as f64 / poses as f64) + 0.01)
            .collect();
        Protocol {
            noise,
            seed,
            record: Record::Lengths,
            pairs: (2..=5)
                .map(|k| ProtocolPair {
                    pair: ClampedPair::new(1, k).unwrap(),
                    motion: Motion::Angles(angles.clone()),
                })
                .collect(),
        }
    }

    fn errors(g: &Geometry, p: &Protocol) -> Vec<f64> {
        let noisy = simulate(g, p).unwrap();
        let exact = simulate(
            g,
            &Protocol {
                noise: Noise::None,
                ..p.clone()
            },
        )
        .unwrap();
        let mut out: Vec<f64> = (0..6)
            .map(|i| noisy.measurements.home[i] - exact.measurements.home[i])
            .collect();
        for (pn, pe) in noisy
            .measurements
            .pairs
            .iter()
            .zip(&exact.measurements.pairs)
        {
            for (rn, re) in pn.poses.iter().zip(&pe.poses) {
                for j in pn.pair.free_legs() {
                    out.push(rn[j.index()] - re[j.index()]);
                }
            }
        }
        out
    }

    fn mean_sd(v: &[f64]) -> (f64, f64) {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        (
            m,
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt(),
        )
    }

    #[test]
    fn uniform_noise_statistics_within_sampling_error() {
        let g = SymmetricHexapod::default().build().unwrap();
        let a = 0.001;
        let e = errors(&g, &protocol(Noise::Uniform { amplitude: a }, 7, 500));
        let n = e.len() as f64; // 8006 samples
        let (m, sd) = mean_sd(&e);
        let sigma = a / 3f64.sqrt();
        // mean: 5 standard errors; sd: the sd of a sample sd of uniform noise is about sigma·0.45/√n
        assert!(m.abs() < 5.0 * sigma / n.sqrt(), "mean {m}");
        assert!(
            (sd - sigma).abs() < 5.0 * 0.45 * sigma / n.sqrt(),
            "sd {sd} vs {sigma}"
        );
        assert!(e.iter().all(|x| x.abs() <= a));
        assert!(e.iter().cloned().fold(0.0f64, f64::max) > 0.99 * a);
    }

    #[test]
    fn gaussian_noise_statistics_within_sampling_error() {
        let g = SymmetricHexapod::default().build().unwrap();
        let s = 0.002;
        let e = errors(&g, &protocol(Noise::Gaussian { sigma: s }, 11, 500));
        let n = e.len() as f64;
        let (m, sd) = mean_sd(&e);
        assert!(m.abs() < 5.0 * s / n.sqrt(), "mean {m}");
        // sd of the sample sd of a Gaussian: sigma/√(2n)
        assert!((sd - s).abs() < 5.0 * s / (2.0 * n).sqrt(), "sd {sd}");
    }

    #[test]
    fn seeded_and_reproducible_and_clamped_repeat_home() {
        let g = SymmetricHexapod::default().build().unwrap();
        let p = protocol(Noise::Uniform { amplitude: 0.01 }, 5, 4);
        let a = simulate(&g, &p).unwrap();
        assert_eq!(a, simulate(&g, &p).unwrap());
        let other = simulate(
            &g,
            &Protocol {
                seed: 6,
                ..p.clone()
            },
        )
        .unwrap();
        assert_ne!(a.measurements, other.measurements);
        for pm in &a.measurements.pairs {
            for row in &pm.poses {
                for c in pm.pair.legs() {
                    assert_eq!(row[c.index()], a.measurements.home[c.index()]);
                }
            }
        }
    }

    #[test]
    fn driven_lengths_reproduce_their_angles() {
        let g = SymmetricHexapod::default().build().unwrap();
        let pair = ClampedPair::new(1, 3).unwrap();
        let truth = [-0.9, -0.2, 0.3, 1.0];
        let lengths: Vec<f64> = truth
            .iter()
            .map(|t| g.pair_leg_lengths(pair, *t)[3])
            .collect();
        let hinted = Motion::Driven {
            leg: Leg::ALL[3],
            lengths: lengths.clone(),
            hints: Some(truth.iter().map(|t| t + 0.05).collect()),
        };
        let got = pair_angles(&g, pair, &hinted).unwrap();
        for (a, b) in got.iter().zip(truth) {
            assert_relative_eq!(*a, b, epsilon = 1e-9);
        }
        // without hints, each length maps to one of its two angles, and reproduces the length
        let free = pair_angles(
            &g,
            pair,
            &Motion::Driven {
                leg: Leg::ALL[3],
                lengths: lengths.clone(),
                hints: None,
            },
        )
        .unwrap();
        for (t, l) in free.iter().zip(&lengths) {
            assert_relative_eq!(g.pair_leg_lengths(pair, *t)[3], *l, epsilon = 1e-9);
        }
    }

    #[test]
    fn stroke_violations_are_refused() {
        let g = SymmetricHexapod::default().build().unwrap();
        let home = g.home_lengths()[0];
        let g = g.with_stroke([home - 5.0, home + 5.0]).unwrap();
        let err = simulate(&g, &protocol(Noise::None, 0, 4)).unwrap_err();
        assert!(
            matches!(err.key_problem(), Some(KeyProblem::OutsideStroke { .. })),
            "{err}"
        );
    }

    #[test]
    fn readings_are_lengths_less_offsets_and_need_offsets() {
        let g = SymmetricHexapod::default().build().unwrap();
        let p = protocol(Noise::None, 0, 4);
        let lengths = simulate(&g, &p).unwrap().measurements;
        let readings_protocol = p.clone().recording_readings();
        assert!(matches!(
            simulate(&g, &readings_protocol),
            Err(ModelError::NoOffsets { .. })
        ));
        let offsets = [480.0, 490.0, 500.0, 510.0, 520.0, 530.0];
        let with = g.with_offsets(offsets).unwrap();
        let readings = simulate(&with, &readings_protocol).unwrap().measurements;
        assert_eq!(readings.quantity, Quantity::Reading);
        for j in 0..6 {
            assert_relative_eq!(
                readings.home[j] + offsets[j],
                lengths.home[j],
                epsilon = 1e-9
            );
        }
        for (pr, pl) in readings.pairs.iter().zip(&lengths.pairs) {
            for (r, l) in pr.poses.iter().zip(&pl.poses) {
                for j in 0..6 {
                    assert_relative_eq!(r[j] + offsets[j], l[j], epsilon = 1e-9);
                }
            }
        }
    }

    #[test]
    fn absurd_noise_is_an_error_not_a_panic() {
        let g = SymmetricHexapod::default().build().unwrap();
        for noise in [
            Noise::Uniform { amplitude: 1e308 },
            Noise::Gaussian { sigma: f64::NAN },
            Noise::Uniform { amplitude: -1.0 },
        ] {
            assert!(matches!(
                simulate(&g, &protocol(noise, 0, 4)),
                Err(ModelError::AbsurdNoise { .. })
            ));
        }
    }
}
