//! Clamped-pair motion: the one-degree-of-freedom rotation about the axis through two clamped
//! legs' platform joints.
//!
//! With legs p and k clamped at home (length and direction fixed), b_p and b_k cannot move and the
//! platform turns by θ about the axis from b_p towards b_k (right-hand rule). For a leg with
//! `a = A − b_p`, `b = B − b_p` (base frame, home pose) and unit axis v,
//!
//! ```text
//! ℓ²(θ) = K − 2 (P cos θ − Q sin θ),   K = |a|² + |b|² − 2 (vᵀa)(vᵀb),
//! P = bᵀ(I − v vᵀ) a,   Q = bᵀ [v]× a
//! ```
//!
//! so a commanded length ℓ gives `P cos θ − Q sin θ = (K − ℓ²)/2`: two angles in closed form, or
//! none.

use nalgebra::{Unit, Vector3};

use crate::error::ModelError;
use crate::geometry::Geometry;
use crate::leg::{Leg, LegSet};
use crate::pose::Pose;
use crate::rotation::cross_matrix;

/// Two clamped legs, in the order written: the axis runs from the first leg's platform joint
/// towards the second's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ClampedPair {
    first: Leg,
    second: Leg,
}

impl ClampedPair {
    /// The pair clamping legs numbered `p` and `k` (1-based, distinct, in 1..6), as users write
    /// them. The axis runs from b_p to b_k.
    ///
    /// ```
    /// use platform_model::{ClampedPair, Leg};
    /// let pair = ClampedPair::new(1, 3).unwrap();
    /// let free: Vec<usize> = pair.free_legs().iter().map(|l| l.number()).collect();
    /// assert_eq!(free, [2, 4, 5, 6]);
    /// assert_eq!(pair.label(), "1-3");
    /// assert_eq!(pair.second(), Leg::from_number(3).unwrap());
    /// assert!(ClampedPair::new(2, 2).is_err());
    /// assert!(ClampedPair::new(0, 7).is_err());
    /// ```
    pub fn new(p: i64, k: i64) -> Result<Self, ModelError> {
        Self::from_legs(Leg::from_number(p)?, Leg::from_number(k)?)
    }

    /// The pair clamping `first` and `second` (distinct).
    pub fn from_legs(first: Leg, second: Leg) -> Result<Self, ModelError> {
        if first == second {
            return Err(ModelError::SameLegTwice { leg: first });
        }
        Ok(ClampedPair { first, second })
    }

    /// The first clamped leg (the pivot of the rotation axis).
    pub fn first(&self) -> Leg {
        self.first
    }
    /// The second clamped leg (the axis points towards its platform joint).
    pub fn second(&self) -> Leg {
        self.second
    }
    /// Both clamped legs, in the order written.
    pub fn legs(&self) -> [Leg; 2] {
        [self.first, self.second]
    }
    /// Whether `leg` is clamped.
    pub fn is_clamped(&self, leg: Leg) -> bool {
        leg == self.first || leg == self.second
    }
    /// Whether leg 1 is one of the clamped legs (the pairs of the paper).
    pub fn clamps_leg_one(&self) -> bool {
        self.is_clamped(Leg::ONE)
    }
    /// The four free legs, in increasing order.
    pub fn free_legs(&self) -> [Leg; 4] {
        let mut out = [Leg::ONE; 4];
        let mut n = 0;
        for leg in Leg::ALL {
            if !self.is_clamped(leg) {
                out[n] = leg;
                n += 1;
            }
        }
        out
    }
    /// The free legs as a set.
    pub fn free_set(&self) -> LegSet {
        LegSet::of(&self.free_legs())
    }
    /// `"p-k"` with leg numbers, as used for JSON keys.
    pub fn label(&self) -> String {
        format!("{}-{}", self.first, self.second)
    }
}

impl std::fmt::Display for ClampedPair {
    /// `(p,k)` with leg numbers, as in messages.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({},{})", self.first, self.second)
    }
}

/// One leg's squared length over a clamped-pair turn: `ℓ²(θ) = k − 2 (p cos θ − q sin θ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegSinusoid {
    /// Constant term K.
    pub k: f64,
    /// Cosine coefficient P (the X of stage 2).
    pub p: f64,
    /// Sine coefficient Q (the Y of stage 2).
    pub q: f64,
}

impl LegSinusoid {
    /// Squared length at angle θ.
    pub fn length_sq(&self, theta: f64) -> f64 {
        self.k - 2.0 * (self.p * theta.cos() - self.q * theta.sin())
    }
    /// Amplitude ρ = √(P² + Q²).
    pub fn amplitude(&self) -> f64 {
        self.p.hypot(self.q)
    }
    /// Smallest and largest length over a full turn.
    pub fn length_range(&self) -> [f64; 2] {
        let r = self.amplitude();
        [
            (self.k - 2.0 * r).max(0.0).sqrt(),
            (self.k + 2.0 * r).sqrt(),
        ]
    }
    /// The two angles in (−π, π] where the length is `length`, or `None` if it is never reached.
    /// When the length is an extremum both entries are the same angle.
    pub fn angles_for(&self, length: f64) -> Option<[f64; 2]> {
        let rho = self.amplitude();
        if rho == 0.0 || !length.is_finite() {
            return None;
        }
        // P cos θ − Q sin θ = ρ cos(θ + φ), φ = atan2(Q, P)
        let c = (self.k - length * length) / (2.0 * rho);
        if c.abs() > 1.0 + 1e-12 {
            return None;
        }
        let phi = self.q.atan2(self.p);
        let alpha = c.clamp(-1.0, 1.0).acos();
        Some([wrap(alpha - phi), wrap(-alpha - phi)])
    }
}

/// Wraps an angle to (−π, π].
pub fn wrap(theta: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut t = theta.rem_euclid(TAU);
    if t > PI {
        t -= TAU;
    }
    t
}

/// A closed interval of angles `[lo, hi]` (radians) containing 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleInterval {
    /// Lower end (≤ 0).
    pub lo: f64,
    /// Upper end (≥ 0).
    pub hi: f64,
    /// Which leg limits the lower end, if any leg does.
    pub lo_leg: Option<Leg>,
    /// Which leg limits the upper end, if any leg does.
    pub hi_leg: Option<Leg>,
}

impl AngleInterval {
    /// Whether θ lies in the interval.
    pub fn contains(&self, theta: f64) -> bool {
        theta >= self.lo && theta <= self.hi
    }
}

impl Geometry {
    /// Pivot (b_p) and unit axis (towards b_k) of a clamped pair, in the base frame at home.
    pub fn pair_axis(&self, pair: ClampedPair) -> (Vector3<f64>, Unit<Vector3<f64>>) {
        let b = self.platform_in_base(self.home());
        let pivot = b[pair.first().index()];
        (pivot, Unit::new_normalize(b[pair.second().index()] - pivot))
    }

    /// The platform pose after turning by `theta` (radians) from home about the pair's axis.
    pub fn pair_pose(&self, pair: ClampedPair, theta: f64) -> Pose {
        let (pivot, axis) = self.pair_axis(pair);
        self.home().rotated_about(&pivot, &axis, theta)
    }

    /// All six leg lengths at angle `theta` of the pair's motion (clamped legs keep their home length).
    ///
    /// ```
    /// use platform_model::{ClampedPair, SymmetricHexapod};
    /// let g = SymmetricHexapod::default().build().unwrap();
    /// let pair = ClampedPair::new(1, 4).unwrap();
    /// let l = g.pair_leg_lengths(pair, 0.4);
    /// let home = g.home_lengths();
    /// approx::assert_relative_eq!(l[0], home[0], epsilon = 1e-9);
    /// approx::assert_relative_eq!(l[3], home[3], epsilon = 1e-9);
    /// assert!((l[1] - home[1]).abs() > 1.0);
    /// ```
    pub fn pair_leg_lengths(&self, pair: ClampedPair, theta: f64) -> [f64; 6] {
        self.leg_lengths(&self.pair_pose(pair, theta))
    }

    /// The sinusoid of leg `leg` over the pair's motion.
    pub fn leg_sinusoid(&self, pair: ClampedPair, leg: Leg) -> LegSinusoid {
        let (pivot, v) = self.pair_axis(pair);
        let bw = self.platform_in_base(self.home());
        let a = self.base()[leg.index()] - pivot;
        let b = bw[leg.index()] - pivot;
        let va = v.dot(&a);
        let vb = v.dot(&b);
        LegSinusoid {
            k: a.norm_squared() + b.norm_squared() - 2.0 * va * vb,
            p: b.dot(&a) - vb * va,
            q: b.dot(&(cross_matrix(v.as_ref()) * a)),
        }
    }

    /// The two angles (radians, in (−π, π]) at which free leg `leg` has length `length`.
    ///
    /// ```
    /// use platform_model::{ClampedPair, SymmetricHexapod};
    /// let g = SymmetricHexapod::default().build().unwrap();
    /// let pair = ClampedPair::new(1, 2).unwrap();
    /// let target = g.pair_leg_lengths(pair, 0.3)[2];
    /// let [t1, t2] = g.driven_angles(pair, platform_model::Leg::ALL[2], target).unwrap();
    /// assert!((t1 - 0.3).abs() < 1e-9 || (t2 - 0.3).abs() < 1e-9);
    /// ```
    pub fn driven_angles(
        &self,
        pair: ClampedPair,
        leg: Leg,
        length: f64,
    ) -> Result<[f64; 2], ModelError> {
        if pair.is_clamped(leg) {
            return Err(ModelError::DrivenLegClamped { leg, pair });
        }
        let s = self.leg_sinusoid(pair, leg);
        s.angles_for(length).ok_or_else(|| {
            let [min, max] = s.length_range();
            ModelError::Unreachable {
                leg,
                length,
                pair,
                min,
                max,
            }
        })
    }

    /// The interval of angles around home within which every free leg stays in `stroke`.
    ///
    /// Each free leg's length leaves the stroke where `ℓ(θ) = min` or `max`; the interval runs from
    /// the nearest such crossing below zero to the nearest above. `lo_leg`/`hi_leg` say which leg
    /// limits each end; without any crossing the whole turn (−π, π] is reachable.
    pub fn reachable_interval(
        &self,
        pair: ClampedPair,
        stroke: [f64; 2],
    ) -> Result<AngleInterval, ModelError> {
        use std::f64::consts::PI;
        let [min, max] = stroke;
        self.check_home_in_stroke(stroke)?;
        let mut out = AngleInterval {
            lo: -PI,
            hi: PI,
            lo_leg: None,
            hi_leg: None,
        };
        for leg in pair.free_legs() {
            let s = self.leg_sinusoid(pair, leg);
            for limit in [min, max] {
                if let Some(angles) = s.angles_for(limit) {
                    for t in angles {
                        if t > 0.0 && t < out.hi {
                            out.hi = t;
                            out.hi_leg = Some(leg);
                        } else if t < 0.0 && t > out.lo {
                            out.lo = t;
                            out.lo_leg = Some(leg);
                        }
                    }
                }
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SymmetricHexapod;
    use approx::assert_relative_eq;

    #[test]
    fn sinusoid_matches_inverse_kinematics() {
        let g = SymmetricHexapod::default().build().unwrap();
        for (p, k) in [(1, 2), (1, 5), (3, 6)] {
            let pair = ClampedPair::new(p, k).unwrap();
            for leg in pair.free_legs() {
                let s = g.leg_sinusoid(pair, leg);
                for theta in [-2.0, -0.3, 0.0, 1e-7, 0.9, 3.0] {
                    let l = g.pair_leg_lengths(pair, theta)[leg.index()];
                    assert_relative_eq!(s.length_sq(theta).sqrt(), l, epsilon = 1e-9);
                }
            }
        }
    }

    #[test]
    fn driven_angles_round_trip_and_unreachable() {
        let g = SymmetricHexapod::default().build().unwrap();
        let pair = ClampedPair::new(1, 3).unwrap();
        for theta in [-1.2, -0.1, 0.05, 0.8] {
            let l = g.pair_leg_lengths(pair, theta)[4];
            let both = g.driven_angles(pair, Leg::ALL[4], l).unwrap();
            for t in both {
                assert_relative_eq!(g.pair_leg_lengths(pair, t)[4], l, epsilon = 1e-9);
            }
            assert!(both.iter().any(|t| (t - theta).abs() < 1e-8));
        }
        let [_, max] = g.leg_sinusoid(pair, Leg::ALL[4]).length_range();
        let five = Leg::from_number(5).unwrap();
        assert!(matches!(
            g.driven_angles(pair, five, max + 1.0),
            Err(ModelError::Unreachable { leg, .. }) if leg == five
        ));
        let three = Leg::from_number(3).unwrap();
        assert!(matches!(
            g.driven_angles(pair, three, 500.0),
            Err(ModelError::DrivenLegClamped { leg, .. }) if leg == three
        ));
    }

    #[test]
    fn reachable_interval_keeps_legs_in_stroke() {
        let g = SymmetricHexapod::default().build().unwrap();
        let home = g.home_lengths();
        let lo = home.iter().cloned().fold(f64::INFINITY, f64::min) - 30.0;
        let hi = home.iter().cloned().fold(0.0, f64::max) + 30.0;
        let pair = ClampedPair::new(1, 2).unwrap();
        let iv = g.reachable_interval(pair, [lo, hi]).unwrap();
        assert!(iv.lo < 0.0 && iv.hi > 0.0 && iv.hi_leg.is_some() && iv.lo_leg.is_some());
        let n = 200;
        for s in 0..=n {
            let t = iv.lo + (iv.hi - iv.lo) * s as f64 / n as f64;
            for leg in pair.free_legs() {
                let l = g.pair_leg_lengths(pair, t)[leg.index()];
                assert!(l >= lo - 1e-9 && l <= hi + 1e-9, "theta {t} leg {leg}: {l}");
            }
        }
        // just outside, the limiting leg is out of stroke
        let l = g.pair_leg_lengths(pair, iv.hi + 1e-3)[iv.hi_leg.unwrap().index()];
        assert!(l < lo || l > hi);
        assert!(matches!(
            g.reachable_interval(pair, [0.0, 1.0]),
            Err(ModelError::HomeOutsideStroke { .. })
        ));
    }

    #[test]
    fn wrap_range() {
        use std::f64::consts::PI;
        assert_relative_eq!(wrap(3.0 * PI), PI);
        assert_relative_eq!(wrap(-PI), PI);
        assert_relative_eq!(wrap(0.5), 0.5);
        assert_relative_eq!(wrap(-0.5 - 2.0 * PI), -0.5, epsilon = 1e-15);
    }
}
