//! Faults of a real machine, simulated exactly: sensor faults, and joints that the 42-parameter
//! model (six base points, six platform points, six offsets) does not carry.
//!
//! [`simulate_with_faults`] runs the protocol of [`crate::simulate`] (same poses, same seeded
//! noise) and adds to every recorded value the exact effect of the faults, so that a session with
//! [`Faults::default`] is bit-identical to [`crate::simulate`]'s and the effect of a fault is
//! known value by value ([`FaultySimulation::effect`]).
//!
//! ## Session order
//!
//! The session is recorded in file order: the six home values at session index t = 0, then pair
//! block by block, pose by pose, t = 1, 2, … (one index per pose: the free legs of a pose are read
//! together). Between blocks the platform returns home to clamp the next pair; a leg clamped in a
//! block stays at its home length. Clamped entries repeat the home value as recorded (the
//! measurement file's convention: a logger that recorded a re-homed clamped leg would trip the
//! parser's clamp check instead). Blocks and poses are 0-based here ([`SessionPoint`]) and
//! 1-based in a protocol file's `[faults]` table.
//!
//! ## Sensor faults (what a leg's sensor adds to its reading v, a length or a reading)
//!
//! - **Re-homed encoder** ([`Fault::Rehome`]): `v += size` for every reading of the leg from a
//!   session point on.
//! - **Scale** (counts-per-mm or screw-lead error, [`Fault::Scale`]): `v ← (1 + s) v`: the recorded
//!   value is the true one times `1 + s`.
//! - **Backlash** ([`Fault::Backlash`]): a dead band of width b between the sensor and the leg,
//!   `v += (b/2) d` with d = +1 when the leg last moved extending and −1 when it last moved
//!   retracting (over the trajectory home → poses of block 0 → home → poses of block 1 → …; a leg
//!   that does not move keeps its d; the legs reach home extending, d = +1 at t = 0). Readings
//!   approached from the two sides differ by b.
//! - **Drift** ([`Fault::Drift`]): `v += rate · t` (mm per pose of session order).
//! - **Temperature step** ([`Fault::TemperatureStep`]): `v += size` for every reading of the legs
//!   from a session point on (legs of similar length expand alike: α·L·ΔT).
//!
//! Scale applies to the value the joints and the sensor give (below), the additive faults after it.
//!
//! ## Joints, simulated exactly (a kinematic model richer than the 42-parameter one)
//!
//! The platform moves as the protocol says (it turns about the line through the clamped legs'
//! platform joint centres); the joints change what each free leg's sensor reads at a pose X.
//! With `A` the base point, `B = X(b)` the platform point and `D = |B − A|` the ideal length:
//!
//! - **Universal joint whose axes do not meet** ([`Fault::UJointOffset`], at the base, the
//!   platform or both): the joint's first axis `u` is fixed in its body (default: horizontal in
//!   that body's frame, tangent to the circle through the body's joint points about their
//!   centroid), the cross turns about it, and the second axis `w ⟂ u` passes at distance e from
//!   the first, through `C = A + e (u × w)`. The leg is perpendicular to `w` and meets it at `C`.
//!   For the base joint this gives `w ∥ u × (C_p − A)`, for the platform joint
//!   `w ∥ u × (C_b − B)`, with the sign of `w` followed continuously from home: a fixed point
//!   `C_b, C_p`, contracting at the rate e/D ≈ 1e-3, iterated to rounding. The leg's length is
//!   `|C_p − C_b|`: it depends on the leg's direction relative to the joint's axes.
//! - **Load** ([`Load`]): a force F (N, base frame) applied at a point of the platform (platform
//!   frame). Static model: the six legs are two-force members along `A → B`, their axial forces f
//!   (compression positive) solve the 6×6 equilibrium `Σ fᵢ ℓ̂ᵢ + F = 0`,
//!   `Σ Bᵢ × fᵢ ℓ̂ᵢ + Q × F = 0` (ℓ̂ᵢ the unit vector from Aᵢ to Bᵢ, Q the load point). The clamped
//!   legs of the protocol carry bending too; the model ignores it.
//! - **Ball-joint clearance** ([`Fault::Clearance`], radius c): each joint's centre sits c off
//!   along the leg's force: in compression the leg's own length (what its sensor measures) is
//!   `D + c` per joint with clearance, in tension `D − c` (0 at f = 0): a jump when the force
//!   changes sign, bounded by c per joint.
//! - **Leg deflection under load** ([`Fault::Deflection`], compliance k mm/N): the leg shortens
//!   by k f under a compression f, so its sensor reads `D + k f`.
//! - **Tilted sensor** ([`Fault::TiltedSensor`], angle φ at home): a sensor mounted on the leg's
//!   two bodies but not along its axis, its ends a lateral distance `d = L₀ sin φ` apart, `L₀` the
//!   leg's length at home: at leg length L it measures its own length
//!   `S(L) = √((L₀ cos φ + L − L₀)² + d²)`, equal to L₀ at home and `L cos φ`-like away from it.
//!
//! Leg length to reading: `D → |C_p − C_b|` (joints) `→ + clearance + deflection → S(·)`
//! (sensor) `→ − ρ` (readings) `→ × (1 + s) → + additive faults`.
//!
//! ```
//! use platform_model::{builtin, simulate_with_faults, Fault, Faults, Leg, Noise, Protocol,
//!     SessionPoint, REFERENCE_ANGLES_DEG};
//! let truth = builtin("nategh-agheli-2009-measured")?;
//! let protocol = Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::Uniform { amplitude: 0.001 }, 1);
//! // leg 4's encoder re-homed by 0.1 mm before the first pose of pair block 2 (0-based: (1,4))
//! let leg = Leg::from_number(4)?;
//! let faults = Faults::of(vec![Fault::Rehome { leg, from: SessionPoint { block: 2, pose: 0 }, size_mm: 0.1 }]);
//! let sim = simulate_with_faults(&truth, &protocol, &faults)?;
//! let (faulty, ideal) = (&sim.simulation.measurements, &sim.ideal);
//! assert_eq!(faulty.home, ideal.home);
//! let d = faulty.pairs[3].poses[1][leg.index()] - ideal.pairs[3].poses[1][leg.index()];
//! assert!((d - 0.1).abs() < 1e-12);
//! # Ok::<(), platform_model::ModelError>(())
//! ```

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::error::{KeyProblem, ModelError};
use crate::files::measurements::Measurements;
use crate::files::protocol::{Motion, Noise, Protocol};
use crate::geometry::Geometry;
use crate::leg::{Leg, LegSet};
use crate::pose::Pose;
use crate::simulate::{Simulation, simulate};

/// A point of the session: pose `pose` of pair block `block`, both 0-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct SessionPoint {
    /// Pair block (file order), from 0.
    pub block: usize,
    /// Pose within the block, from 0.
    pub pose: usize,
}

impl SessionPoint {
    /// Its session index (home is 0, the first pose of block 0 is 1) given the poses per block.
    pub fn index(&self, block_sizes: &[usize]) -> usize {
        1 + block_sizes[..self.block.min(block_sizes.len())]
            .iter()
            .sum::<usize>()
            + self.pose
    }
}

/// Which joint of a leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointEnd {
    /// The joint on the base.
    Base,
    /// The joint on the platform.
    Platform,
    /// Both.
    Both,
}

impl JointEnd {
    fn ends(self) -> &'static [usize] {
        match self {
            JointEnd::Base => &[0],
            JointEnd::Platform => &[1],
            JointEnd::Both => &[0, 1],
        }
    }
    /// The key value of the protocol file (`"base"`, `"platform"`, `"both"`).
    pub fn as_str(self) -> &'static str {
        match self {
            JointEnd::Base => "base",
            JointEnd::Platform => "platform",
            JointEnd::Both => "both",
        }
    }
}

/// One fault of the machine (see the module documentation for the models).
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// The leg's encoder re-homed: every reading from `from` on reads `size_mm` more.
    Rehome {
        /// The leg.
        leg: Leg,
        /// The first reading affected.
        from: SessionPoint,
        /// Added to every reading from there on (mm).
        size_mm: f64,
    },
    /// The leg's sensor reads `(1 + error)` times the true value.
    Scale {
        /// The leg.
        leg: Leg,
        /// Relative scale error s.
        error: f64,
    },
    /// A dead band between sensor and leg: readings approached extending and retracting differ
    /// by `size_mm`.
    Backlash {
        /// The legs.
        legs: LegSet,
        /// The dead band b (mm, ≥ 0).
        size_mm: f64,
    },
    /// Readings drift linearly over the session order.
    Drift {
        /// The legs.
        legs: LegSet,
        /// Drift per pose of session order (mm).
        mm_per_pose: f64,
    },
    /// Every reading of the legs from `from` on reads `size_mm` more.
    TemperatureStep {
        /// The legs.
        legs: LegSet,
        /// The first reading affected.
        from: SessionPoint,
        /// The step (mm).
        size_mm: f64,
    },
    /// Universal joints whose two axes are `offset_mm` apart.
    UJointOffset {
        /// The legs.
        legs: LegSet,
        /// Which joint(s).
        end: JointEnd,
        /// Distance between the two axes (mm, signed: along `u × w`).
        offset_mm: f64,
        /// The first axis in its body's frame (base frame for the base joint, platform frame for
        /// the platform joint); `None`: horizontal and tangent (module documentation).
        axis: Option<Vector3<f64>>,
    },
    /// Ball joints with clearance: the centre moves up to `radius_mm` along the leg's force.
    Clearance {
        /// The legs.
        legs: LegSet,
        /// Which joint(s).
        end: JointEnd,
        /// Radius of the clearance sphere (mm, ≥ 0).
        radius_mm: f64,
    },
    /// Legs that shorten under compression: the sensor reads `compliance · f` more.
    Deflection {
        /// The legs.
        legs: LegSet,
        /// Axial compliance (mm per N, ≥ 0).
        mm_per_newton: f64,
    },
    /// A sensor not collinear with its leg.
    TiltedSensor {
        /// The leg.
        leg: Leg,
        /// Angle between sensor and leg at home (degrees, |φ| < 90).
        tilt_deg: f64,
    },
}

impl Fault {
    /// The name of its table in a protocol file's `[faults]` (`rehome`, `scale`, `backlash`,
    /// `drift`, `temperature_step`, `ujoint`, `clearance`, `deflection`, `tilted_sensor`).
    pub fn kind(&self) -> &'static str {
        match self {
            Fault::Rehome { .. } => "rehome",
            Fault::Scale { .. } => "scale",
            Fault::Backlash { .. } => "backlash",
            Fault::Drift { .. } => "drift",
            Fault::TemperatureStep { .. } => "temperature_step",
            Fault::UJointOffset { .. } => "ujoint",
            Fault::Clearance { .. } => "clearance",
            Fault::Deflection { .. } => "deflection",
            Fault::TiltedSensor { .. } => "tilted_sensor",
        }
    }

    /// Whether it is a fault of the joints (simulated through the richer kinematic model) rather
    /// than of the sensors' readings over the session.
    pub fn is_joint(&self) -> bool {
        matches!(
            self,
            Fault::UJointOffset { .. }
                | Fault::Clearance { .. }
                | Fault::Deflection { .. }
                | Fault::TiltedSensor { .. }
        )
    }

    fn needs_load(&self) -> bool {
        matches!(self, Fault::Clearance { .. } | Fault::Deflection { .. })
    }
}

/// The load the legs carry (clearance and deflection need it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load {
    /// The force on the platform (N, base frame): gravity on a payload is `(0, 0, −m g)`.
    pub force: Vector3<f64>,
    /// Where it acts (platform frame, mm).
    pub point: Vector3<f64>,
}

/// The faults of a machine.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Faults {
    /// The faults; entries of the same kind on the same leg add.
    pub faults: Vec<Fault>,
    /// The load on the platform, needed by clearance and deflection.
    pub load: Option<Load>,
}

impl Faults {
    /// These faults, without a load.
    pub fn of(faults: Vec<Fault>) -> Faults {
        Faults { faults, load: None }
    }
    /// The same faults under `load`.
    pub fn with_load(self, load: Load) -> Faults {
        Faults {
            load: Some(load),
            ..self
        }
    }
    /// Whether there is no fault.
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }
    /// The key of the `i`-th fault's table in a protocol file (`faults.rehome[0]`): its index
    /// among the faults of its kind.
    pub fn key(&self, i: usize) -> String {
        let kind = self.faults[i].kind();
        let n = self.faults[..i].iter().filter(|f| f.kind() == kind).count();
        format!("faults.{kind}[{n}]")
    }

    /// Checks the faults against a protocol (blocks and poses exist, sizes are finite and in
    /// range, a load is given when needed), with errors naming the protocol file's key.
    pub fn validate(&self, protocol: &Protocol) -> Result<(), ModelError> {
        let sizes: Vec<usize> = protocol.pairs.iter().map(|p| poses(&p.motion)).collect();
        for (i, f) in self.faults.iter().enumerate() {
            let key = self.key(i);
            let at = |k: &str| format!("{key}.{k}");
            let point = |p: &SessionPoint| -> Result<(), ModelError> {
                if p.block >= sizes.len() {
                    return Err(ModelError::invalid(
                        at("block"),
                        KeyProblem::IndexOutOfRange {
                            index: p.block as i64 + 1,
                            count: sizes.len(),
                            what: "[[pair]] block".to_string(),
                        },
                    ));
                }
                if p.pose >= sizes[p.block] {
                    return Err(ModelError::invalid(
                        at("pose"),
                        KeyProblem::IndexOutOfRange {
                            index: p.pose as i64 + 1,
                            count: sizes[p.block],
                            what: format!("pose of [[pair]] block {}", p.block + 1),
                        },
                    ));
                }
                Ok(())
            };
            match f {
                Fault::Rehome { from, size_mm, .. }
                | Fault::TemperatureStep { from, size_mm, .. } => {
                    point(from)?;
                    finite_size(&at("size"), *size_mm, f64::NEG_INFINITY)?;
                }
                Fault::Scale { error, .. } => in_range(
                    &at("error"),
                    *error,
                    -MAX_SCALE,
                    MAX_SCALE,
                    "relative scale errors",
                )?,
                Fault::Backlash { size_mm, .. } => finite_size(&at("size"), *size_mm, 0.0)?,
                Fault::Drift { mm_per_pose, .. } => {
                    finite_size(&at("rate"), *mm_per_pose, f64::NEG_INFINITY)?
                }
                Fault::UJointOffset {
                    offset_mm, axis, ..
                } => {
                    finite_size(&at("offset"), *offset_mm, f64::NEG_INFINITY)?;
                    if let Some(a) = axis {
                        in_range(
                            &at("axis"),
                            a.norm(),
                            f64::MIN_POSITIVE,
                            f64::MAX,
                            "the lengths of a direction (finite, not zero)",
                        )?;
                    }
                }
                Fault::Clearance { radius_mm, .. } => finite_size(&at("radius"), *radius_mm, 0.0)?,
                Fault::Deflection { mm_per_newton, .. } => {
                    finite_size(&at("compliance"), *mm_per_newton, 0.0)?
                }
                Fault::TiltedSensor { tilt_deg, .. } => in_range(
                    &at("tilt"),
                    *tilt_deg,
                    -MAX_TILT_DEG,
                    MAX_TILT_DEG,
                    "sensor tilts (degrees)",
                )?,
            }
        }
        if self.load.is_none() && self.faults.iter().any(Fault::needs_load) {
            return Err(ModelError::missing_with_hint(
                "faults.load",
                "clearance and deflection follow the legs' forces: give the load on the platform, e.g. load = { force = [0, 0, -2000], point = [0, 0, 0] } (N, base frame; mm, platform frame)",
            ));
        }
        if let Some(l) = &self.load {
            for (name, v) in [("force", l.force), ("point", l.point)] {
                for (c, x) in v.iter().enumerate() {
                    if !x.is_finite() {
                        return Err(ModelError::invalid(
                            format!("faults.load.{name}[{c}]"),
                            KeyProblem::NotFinite { value: *x },
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// The number of poses of a pair's motion.
pub(crate) fn poses(m: &Motion) -> usize {
    match m {
        Motion::Angles(a) => a.len(),
        Motion::Driven { lengths, .. } => lengths.len(),
    }
}

/// Largest relative scale error accepted (50 %: more is a unit mistake, not a calibration fault).
pub const MAX_SCALE: f64 = 0.5;
/// Largest sensor tilt accepted (degrees): at 90° the sensor would not follow the leg at all.
pub const MAX_TILT_DEG: f64 = 80.0;

fn finite_size(key: &str, x: f64, min: f64) -> Result<(), ModelError> {
    if !x.is_finite() {
        return Err(ModelError::invalid(key, KeyProblem::NotFinite { value: x }));
    }
    if x < min {
        return Err(ModelError::invalid(key, KeyProblem::Negative { value: x }));
    }
    if x.abs() > crate::files::MAX_LENGTH_MM {
        return Err(ModelError::invalid(
            key,
            KeyProblem::LengthTooLarge {
                value: x,
                max: crate::files::MAX_LENGTH_MM,
            },
        ));
    }
    Ok(())
}

fn in_range(key: &str, x: f64, min: f64, max: f64, what: &'static str) -> Result<(), ModelError> {
    if x.is_finite() && (min..=max).contains(&x) {
        Ok(())
    } else {
        Err(ModelError::invalid(
            key,
            KeyProblem::OutOfRange {
                value: x,
                min,
                max,
                what,
            },
        ))
    }
}

/// A leg's joints in the richer model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct LegJoints {
    /// Per end (0 base, 1 platform): the first axis (unit, in the end's body frame) and the
    /// offset between the axes.
    ujoint: [Option<(Vector3<f64>, f64)>; 2],
    /// Clearance radius per end (mm).
    clearance: [f64; 2],
    /// Axial compliance (mm/N).
    compliance: f64,
    /// Sensor tilt (radians).
    tilt: f64,
}

impl LegJoints {
    fn is_ideal(&self) -> bool {
        self.ujoint == [None, None]
            && self.clearance == [0.0, 0.0]
            && self.compliance == 0.0
            && self.tilt == 0.0
    }
}

/// A leg along the first axis of its universal joint closer than this (radians) is at the joint's
/// singularity: the second axis is then undefined. Real joints stay tens of degrees away; the
/// bound only keeps the model from dividing by rounding.
const UJOINT_SINGULAR: f64 = 1e-6;
/// The universal-joint fixed point: iterations at most, and the change (relative to the leg's
/// length) below which it has converged. It contracts at the rate offset/length (about 1e-3).
const UJOINT_ITERATIONS: usize = 100;
const UJOINT_TOLERANCE: f64 = 1e-15;
/// Statics matrices with a condition number above this are singular: the legs' forces would be
/// unbounded (or at least meaningless at double precision).
const STATICS_CONDITION: f64 = 1e12;

/// The machine of the richer kinematic model: a geometry with the joint faults of [`Faults`]
/// (universal-joint offsets, clearance, deflection under load, tilted sensors), giving what each
/// leg's sensor reads, as a length, at any platform pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Machine {
    geometry: Geometry,
    legs: [LegJoints; 6],
    load: Option<Load>,
    /// The second axis of each universal joint at home (base frame for the base joint, platform
    /// frame for the platform joint): the sign of w is followed continuously from it.
    home_w: [[Option<Vector3<f64>>; 2]; 6],
    /// Each leg's own length at home (joints, clearance and deflection included), the tilted
    /// sensor's zero.
    home_leg: [f64; 6],
}

impl Machine {
    /// The machine of `g` with the joint faults of `faults` (its sensor faults are ignored).
    pub fn new(g: &Geometry, faults: &Faults) -> Result<Machine, ModelError> {
        let mut legs = [LegJoints::default(); 6];
        let centroid = |p: &[Vector3<f64>; 6]| p.iter().sum::<Vector3<f64>>() / 6.0;
        let (cb, cp) = (centroid(g.base()), centroid(g.platform()));
        for (i, f) in faults.faults.iter().enumerate() {
            match f {
                Fault::UJointOffset {
                    legs: set,
                    end,
                    offset_mm,
                    axis,
                } => {
                    for leg in set.iter() {
                        for &e in end.ends() {
                            let (point, c) = if e == 0 {
                                (g.base()[leg.index()], cb)
                            } else {
                                (g.platform()[leg.index()], cp)
                            };
                            let u = match axis {
                                Some(a) => a.normalize(),
                                None => tangent(&point, &c).ok_or_else(|| {
                                    ModelError::missing_with_hint(
                                        format!("{}.axis", faults.key(i)),
                                        "the joint is on the vertical through its body's centroid, where the default axis (horizontal, tangent) is undefined: give the first axis",
                                    )
                                })?,
                            };
                            let slot = &mut legs[leg.index()].ujoint[e];
                            *slot = Some(match slot {
                                Some((_, o)) => (u, *o + offset_mm),
                                None => (u, *offset_mm),
                            });
                        }
                    }
                }
                Fault::Clearance {
                    legs: set,
                    end,
                    radius_mm,
                } => {
                    for leg in set.iter() {
                        for &e in end.ends() {
                            legs[leg.index()].clearance[e] += radius_mm;
                        }
                    }
                }
                Fault::Deflection {
                    legs: set,
                    mm_per_newton,
                } => {
                    for leg in set.iter() {
                        legs[leg.index()].compliance += mm_per_newton;
                    }
                }
                Fault::TiltedSensor { leg, tilt_deg } => {
                    legs[leg.index()].tilt += tilt_deg.to_radians();
                }
                _ => {}
            }
        }
        let mut m = Machine {
            geometry: g.clone(),
            legs,
            load: faults.load,
            home_w: [[None; 2]; 6],
            home_leg: [0.0; 6],
        };
        let home = *g.home();
        let forces = m.forces(&home, "home")?;
        for j in 0..6 {
            let (length, w) = m.ujoint_length(j, &home, None, "home")?;
            m.home_w[j] = [w[0], w[1].map(|w| home.rotation.transpose() * w)];
            m.home_leg[j] = length + m.load_term(j, forces[j]);
        }
        Ok(m)
    }

    /// Whether no leg has a joint fault (then every reading is the ideal length).
    pub fn is_ideal(&self) -> bool {
        self.legs.iter().all(LegJoints::is_ideal)
    }

    /// The ideal length of leg `j` at `pose`, `|A − X(b)|`.
    fn ideal(&self, j: usize, pose: &Pose) -> f64 {
        (self.geometry.base()[j] - pose.apply(&self.geometry.platform()[j])).norm()
    }

    /// Axial forces of the six legs at `pose` (N, compression positive) under the load; zeros
    /// without a load. `at` names the pose in errors.
    pub fn forces(&self, pose: &Pose, at: &str) -> Result<[f64; 6], ModelError> {
        let Some(load) = self.load else {
            return Ok([0.0; 6]);
        };
        let mut m = Matrix6::zeros();
        for j in 0..6 {
            let b = pose.apply(&self.geometry.platform()[j]);
            let l = (b - self.geometry.base()[j]).normalize();
            let mo = b.cross(&l);
            for c in 0..3 {
                m[(c, j)] = l[c];
                m[(3 + c, j)] = mo[c];
            }
        }
        let q = pose.apply(&load.point);
        let mq = q.cross(&load.force);
        let rhs = -Vector6::new(load.force.x, load.force.y, load.force.z, mq.x, mq.y, mq.z);
        let sv = m.singular_values();
        let condition = sv.max() / sv.min();
        let singular = || ModelError::SingularStatics {
            at: at.to_string(),
            condition,
        };
        if condition.is_nan() || condition >= STATICS_CONDITION {
            return Err(singular());
        }
        let f = m.lu().solve(&rhs).ok_or_else(singular)?;
        Ok(std::array::from_fn(|j| f[j]))
    }

    /// What the clearance and the deflection add to leg `j`'s own length under axial force `f`.
    fn load_term(&self, j: usize, f: f64) -> f64 {
        let leg = &self.legs[j];
        let sign = if f > 0.0 {
            1.0
        } else if f < 0.0 {
            -1.0
        } else {
            0.0
        };
        (leg.clearance[0] + leg.clearance[1]) * sign + leg.compliance * f
    }

    /// The length of leg `j` between its universal joints' points `C_b`, `C_p` at `pose`, and the
    /// second axes (base frame); `reference` are the home second axes (base frame for the base
    /// joint, platform frame for the platform joint), `None` at home itself.
    #[allow(clippy::type_complexity)]
    fn ujoint_length(
        &self,
        j: usize,
        pose: &Pose,
        reference: Option<&[Option<Vector3<f64>>; 2]>,
        at: &str,
    ) -> Result<(f64, [Option<Vector3<f64>>; 2]), ModelError> {
        let a = self.geometry.base()[j];
        let b = pose.apply(&self.geometry.platform()[j]);
        let joints = self.legs[j].ujoint;
        if joints == [None, None] {
            return Ok(((b - a).norm(), [None, None]));
        }
        let leg = Leg::ALL[j];
        // the first axes in the base frame, and the reference second axes
        let u = [
            joints[0].map(|(u, _)| u),
            joints[1].map(|(u, _)| pose.rotation * u),
        ];
        let wref = [
            reference.and_then(|r| r[0]),
            reference.and_then(|r| r[1]).map(|w| pose.rotation * w),
        ];
        let second_axis = |e: usize, d: Vector3<f64>| -> Result<Vector3<f64>, ModelError> {
            let u = u[e].expect("an end with a universal joint");
            let w = u.cross(&d);
            let sin = w.norm() / d.norm();
            if sin.is_nan() || sin <= UJOINT_SINGULAR {
                return Err(ModelError::UJointSingular {
                    leg,
                    end: if e == 0 { "base" } else { "platform" },
                    at: at.to_string(),
                    degrees: sin.asin().to_degrees(),
                });
            }
            let w = w / w.norm();
            Ok(match wref[e] {
                Some(r) if w.dot(&r) < 0.0 => -w,
                _ => w,
            })
        };
        let (mut cb, mut cp) = (a, b);
        let mut w = [None, None];
        let scale = (b - a).norm();
        for _ in 0..UJOINT_ITERATIONS {
            let ncb = match joints[0] {
                Some((_, e)) => {
                    let wb = second_axis(0, cp - a)?;
                    w[0] = Some(wb);
                    a + e * u[0].expect("base axis").cross(&wb)
                }
                None => a,
            };
            let ncp = match joints[1] {
                Some((_, e)) => {
                    let wp = second_axis(1, ncb - b)?;
                    w[1] = Some(wp);
                    b + e * u[1].expect("platform axis").cross(&wp)
                }
                None => b,
            };
            let change = (ncb - cb).norm() + (ncp - cp).norm();
            (cb, cp) = (ncb, ncp);
            if change <= UJOINT_TOLERANCE * scale {
                break;
            }
        }
        Ok(((cp - cb).norm(), w))
    }

    /// What each leg's sensor reads as a length at `pose`, minus the ideal length
    /// `|A − X(b)|`: exactly 0 for a leg without joint faults. `at` names the pose in errors.
    pub fn length_errors(&self, pose: &Pose, at: &str) -> Result<[f64; 6], ModelError> {
        let forces = self.forces(pose, at)?;
        let mut out = [0.0; 6];
        for j in 0..6 {
            if self.legs[j].is_ideal() {
                continue;
            }
            let (length, _) = self.ujoint_length(j, pose, Some(&self.home_w[j]), at)?;
            let own = length + self.load_term(j, forces[j]);
            let tilt = self.legs[j].tilt;
            let sensor = if tilt == 0.0 {
                own
            } else {
                let l0 = self.home_leg[j];
                let (s, c) = tilt.sin_cos();
                (l0 * c + own - l0).hypot(l0 * s)
            };
            out[j] = sensor - self.ideal(j, pose);
        }
        Ok(out)
    }

    /// What the six sensors read as lengths at `pose`: the ideal lengths plus
    /// [`Machine::length_errors`].
    pub fn sensor_lengths(&self, pose: &Pose) -> Result<[f64; 6], ModelError> {
        let e = self.length_errors(pose, "the pose asked for")?;
        Ok(std::array::from_fn(|j| self.ideal(j, pose) + e[j]))
    }
}

/// The unit horizontal tangent at `p` of the circle about `centre` (in that body's frame), or
/// `None` if `p` is on the vertical through the centre.
fn tangent(p: &Vector3<f64>, centre: &Vector3<f64>) -> Option<Vector3<f64>> {
    let r = Vector3::new(p.x - centre.x, p.y - centre.y, 0.0);
    let t = Vector3::z().cross(&r);
    (t.norm() > 1e-9).then(|| t.normalize())
}

/// The value-by-value effect of the faults on a session: faulty − ideal (mm), the shape of a
/// [`Measurements`] (clamped entries repeat the home effect).
#[derive(Debug, Clone, PartialEq)]
pub struct Effect {
    /// The home values.
    pub home: [f64; 6],
    /// Per pair block, per pose, the six values.
    pub poses: Vec<Vec<[f64; 6]>>,
}

/// A simulation with faults.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultySimulation {
    /// What the faulty machine's sensors record, and the true angles.
    pub simulation: Simulation,
    /// The same session without faults (the same noise): what [`crate::simulate`] gives.
    pub ideal: Measurements,
    /// `simulation − ideal`, value by value (computed noise-free).
    pub effect: Effect,
}

/// Simulates `protocol` on the machine `g` with `faults` (module documentation): the poses and
/// the noise of [`crate::simulate`], every recorded value plus the exact effect of the faults.
///
/// Errors: those of [`crate::simulate`]; faults that do not fit the protocol
/// ([`Faults::validate`]); a universal joint at its singularity or a singular statics
/// ([`ModelError::UJointSingular`], [`ModelError::SingularStatics`]) at some pose.
pub fn simulate_with_faults(
    g: &Geometry,
    protocol: &Protocol,
    faults: &Faults,
) -> Result<FaultySimulation, ModelError> {
    faults.validate(protocol)?;
    let sim = simulate(g, protocol)?;
    let exact = if protocol.noise == Noise::None {
        sim.clone()
    } else {
        simulate(
            g,
            &Protocol {
                noise: Noise::None,
                ..protocol.clone()
            },
        )?
    };
    let effect = effect(g, protocol, faults, &exact)?;
    let ideal = sim.measurements.clone();
    let mut out = sim;
    let m = &mut out.measurements;
    for j in 0..6 {
        m.home[j] += effect.home[j];
    }
    for (pm, eff) in m.pairs.iter_mut().zip(&effect.poses) {
        for (row, e) in pm.poses.iter_mut().zip(eff) {
            for leg in Leg::ALL {
                let j = leg.index();
                if pm.pair.is_clamped(leg) {
                    row[j] = m.home[j];
                } else {
                    row[j] += e[j];
                }
            }
        }
    }
    Ok(FaultySimulation {
        simulation: out,
        ideal,
        effect,
    })
}

/// The effect of `faults` on the noise-free session `exact` of `protocol` on `g`.
fn effect(
    g: &Geometry,
    protocol: &Protocol,
    faults: &Faults,
    exact: &Simulation,
) -> Result<Effect, ModelError> {
    let m = &exact.measurements;
    let sizes: Vec<usize> = m.pairs.iter().map(|p| p.poses.len()).collect();
    let mut home = [0.0; 6];
    let mut poses: Vec<Vec<[f64; 6]>> = sizes.iter().map(|n| vec![[0.0; 6]; *n]).collect();
    // 1. the joints and the sensors' geometry
    if faults.faults.iter().any(Fault::is_joint) {
        let machine = Machine::new(g, faults)?;
        home = machine.length_errors(g.home(), "home")?;
        for (b, (pm, angles)) in m.pairs.iter().zip(&exact.angles).enumerate() {
            let list = match &protocol.pairs[b].motion {
                Motion::Driven { .. } => "lengths",
                Motion::Angles(_) => "angles",
            };
            for (i, theta) in angles.iter().enumerate() {
                let at = format!("pair[{b}].{list}[{i}]");
                poses[b][i] = machine.length_errors(&g.pair_pose(pm.pair, *theta), &at)?;
            }
        }
    }
    // 2. scale, on the value the joints give
    let value = |b: Option<(usize, usize)>, j: usize, e: f64| match b {
        None => m.home[j] + e,
        Some((b, i)) => m.pairs[b].poses[i][j] + e,
    };
    for f in &faults.faults {
        if let Fault::Scale { leg, error } = f {
            let j = leg.index();
            home[j] += error * value(None, j, home[j]);
            for b in 0..sizes.len() {
                for i in 0..sizes[b] {
                    poses[b][i][j] += error * value(Some((b, i)), j, poses[b][i][j]);
                }
            }
        }
    }
    // 3. the additive faults, over session order
    for f in &faults.faults {
        let mut add = |legs: LegSet, delta: &dyn Fn(usize, usize) -> f64| {
            for leg in legs.iter() {
                let j = leg.index();
                home[j] += delta(0, j);
                let mut t = 1;
                for b in 0..sizes.len() {
                    for i in 0..sizes[b] {
                        poses[b][i][j] += delta(t, j);
                        t += 1;
                    }
                }
            }
        };
        match f {
            Fault::Rehome { leg, from, size_mm } => {
                let t0 = from.index(&sizes);
                add(LegSet::of(&[*leg]), &|t, _| {
                    if t >= t0 { *size_mm } else { 0.0 }
                });
            }
            Fault::TemperatureStep {
                legs,
                from,
                size_mm,
            } => {
                let t0 = from.index(&sizes);
                add(*legs, &|t, _| if t >= t0 { *size_mm } else { 0.0 });
            }
            Fault::Drift { legs, mm_per_pose } => add(*legs, &|t, _| mm_per_pose * t as f64),
            Fault::Backlash { legs, size_mm } => {
                for leg in legs.iter() {
                    let dirs = directions(m, leg);
                    let j = leg.index();
                    home[j] += 0.5 * size_mm * dirs.home;
                    for b in 0..sizes.len() {
                        for i in 0..sizes[b] {
                            poses[b][i][j] += 0.5 * size_mm * dirs.poses[b][i];
                        }
                    }
                }
            }
            _ => {}
        }
    }
    // clamped entries repeat the home effect
    for (pm, eff) in m.pairs.iter().zip(poses.iter_mut()) {
        for row in eff.iter_mut() {
            for leg in pm.pair.legs() {
                row[leg.index()] = home[leg.index()];
            }
        }
    }
    Ok(Effect { home, poses })
}

/// The direction of the last motion of a leg before each of its readings (+1 extending, −1
/// retracting), over the session's trajectory (module documentation); clamped entries get the
/// direction the leg holds at home during that block.
#[derive(Debug, Clone, PartialEq)]
pub struct Directions {
    /// At the home reading: +1 (the legs reach home extending).
    pub home: f64,
    /// Per block, per pose.
    pub poses: Vec<Vec<f64>>,
}

/// Legs that move less than this between two readings (mm) keep their direction: far below any
/// commanded motion, far above rounding.
const STILL_MM: f64 = 1e-9;

/// The directions of motion of `leg` before each of its readings in `m` (recorded values: the
/// home value stands for the leg while clamped and between blocks).
pub fn directions(m: &Measurements, leg: Leg) -> Directions {
    let j = leg.index();
    let home = m.home[j];
    let mut d = 1.0;
    let mut prev = home;
    let step = |v: f64, d: &mut f64, prev: &mut f64| {
        if (v - *prev).abs() > STILL_MM {
            *d = if v > *prev { 1.0 } else { -1.0 };
        }
        *prev = v;
    };
    let mut poses = Vec::with_capacity(m.pairs.len());
    for pm in &m.pairs {
        let clamped = pm.pair.is_clamped(leg);
        let mut out = Vec::with_capacity(pm.poses.len());
        for row in &pm.poses {
            let v = if clamped { home } else { row[j] };
            step(v, &mut d, &mut prev);
            out.push(d);
        }
        // back home to clamp the next pair
        step(home, &mut d, &mut prev);
        poses.push(out);
    }
    Directions { home: 1.0, poses }
}

#[cfg(test)]
mod tests;
