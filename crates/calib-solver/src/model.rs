//! The raw equations of a clamped-pair session, their analytic Jacobian, and the parameterisation
//! of a geometry in the home frame.
//!
//! Unknowns, in this order:
//!
//! 1. the **global** block: every identified coordinate of the attachment points in the home frame
//!    (a₂..a₆, x₂, x₃, y₃, b₄..b₆ = 27 for pairs (1,k); a₁ too when some pair leaves leg 1 free),
//!    then, for sensor readings, the offsets ρ_j of the identified legs;
//! 2. one **angle** per pose.
//!
//! Residuals (model − measured, mm): the home value of every identified leg, and every free leg at
//! every pose, `|a_j − (b_p + R(v, θ)(b_j − b_p))| − (ρ_j + q_ij)` with `v` the unit axis from b_p
//! to b_k (ρ_j = 0 when the file holds lengths). A leg is identified when some pair leaves it free:
//! a leg that never moves is only known to lie on a sphere of unknown radius about its platform
//! point.

use nalgebra::{DMatrix, DVector, Matrix3, Unit, Vector3};
use platform_model::{
    ClampedPair, HomeGeometry, Leg, LegSet, Measurements, Quantity, cross_matrix, rodrigues,
    rodrigues_dtheta,
};

/// Largest number of global parameters one residual depends on: a_j and b_j (6), the two clamped
/// legs' platform points (6), and the offset ρ_j.
const ROW_ENTRIES: usize = 13;

/// One row of the Jacobian: its nonzero global entries (parameter index, value) and, for a pose
/// residual, the derivative with respect to that pose's angle (pose index, value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparseRow {
    entries: [(usize, f64); ROW_ENTRIES],
    len: usize,
    /// (pose index, ∂r/∂θ) for pose residuals.
    pub angle: Option<(usize, f64)>,
}

impl Default for SparseRow {
    fn default() -> Self {
        SparseRow {
            entries: [(0, 0.0); ROW_ENTRIES],
            len: 0,
            angle: None,
        }
    }
}

impl SparseRow {
    /// The nonzero global entries (an index may repeat when two points share it; add them).
    pub fn global(&self) -> &[(usize, f64)] {
        &self.entries[..self.len]
    }
    fn push(&mut self, index: usize, value: f64) {
        self.entries[self.len] = (index, value);
        self.len += 1;
    }
}

/// Where a residual comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reading {
    /// The home value of a leg.
    Home {
        /// The leg.
        leg: Leg,
    },
    /// A free leg at a pose.
    Pose {
        /// Index of the pair block (file order).
        pair: usize,
        /// Index of the pose within its block.
        pose: usize,
        /// The leg.
        leg: Leg,
    },
}

/// One pose's data: which pair, and the six recorded values.
#[derive(Debug, Clone, PartialEq)]
struct PoseRow {
    pair: ClampedPair,
    block: usize,
    index: usize,
    values: [f64; 6],
}

/// The structure of the estimation problem for a measurement session.
#[derive(Debug, Clone, PartialEq)]
pub struct LengthModel {
    quantity: Quantity,
    home: [f64; 6],
    poses: Vec<PoseRow>,
    pair_sizes: Vec<usize>,
    pairs: Vec<ClampedPair>,
    /// For each point (0..6 base, 6..12 platform) and coordinate, the parameter index if identified.
    index: [[Option<usize>; 3]; 12],
    /// For each leg, the parameter index of its offset if estimated.
    offset_index: [Option<usize>; 6],
    n_coordinates: usize,
    n_global: usize,
    identified: LegSet,
    /// Per residual row, whether it is left out of the fit (rejected outliers); empty when none.
    excluded: Vec<bool>,
}

impl LengthModel {
    /// The model of a session. A leg's base point (and offset, for readings) is identified only if
    /// some pair leaves the leg free.
    pub fn new(m: &Measurements) -> Self {
        let identified: LegSet = m.pairs.iter().flat_map(|pm| pm.pair.free_legs()).collect();
        let mut index = [[None; 3]; 12];
        let mut n = 0;
        for leg in identified.iter() {
            for c in 0..3 {
                index[leg.index()][c] = Some(n);
                n += 1;
            }
        }
        // platform: b1 = 0, b2 = (x2, 0, 0), b3 = (x3, y3, 0), b4..b6 free
        for j in 1..6 {
            let comps = match j {
                1 => 1,
                2 => 2,
                _ => 3,
            };
            for c in 0..comps {
                index[6 + j][c] = Some(n);
                n += 1;
            }
        }
        let n_coordinates = n;
        let mut offset_index = [None; 6];
        if m.quantity == Quantity::Reading {
            for leg in identified.iter() {
                offset_index[leg.index()] = Some(n);
                n += 1;
            }
        }
        let poses = m
            .pairs
            .iter()
            .enumerate()
            .flat_map(|(block, pm)| {
                pm.poses.iter().enumerate().map(move |(i, l)| PoseRow {
                    pair: pm.pair,
                    block,
                    index: i,
                    values: *l,
                })
            })
            .collect();
        LengthModel {
            quantity: m.quantity,
            home: m.home,
            poses,
            pair_sizes: m.pairs.iter().map(|p| p.poses.len()).collect(),
            pairs: m.pairs.iter().map(|p| p.pair).collect(),
            index,
            offset_index,
            n_coordinates,
            n_global: n,
            identified,
            excluded: Vec::new(),
        }
    }

    /// The same problem without the residual rows `rows` (readings rejected as outliers): their
    /// residuals are zero and their Jacobian rows empty, so they take no part in the fit, the
    /// degrees of freedom or the RMS. Rows out of range are ignored.
    pub fn excluding(&self, rows: &[usize]) -> LengthModel {
        let mut out = self.clone();
        out.excluded = vec![false; self.n_residuals()];
        for &r in rows {
            if let Some(e) = out.excluded.get_mut(r) {
                *e = true;
            }
        }
        out
    }

    /// Whether residual row `row` is left out of the fit.
    pub fn is_excluded(&self, row: usize) -> bool {
        self.excluded.get(row).copied().unwrap_or(false)
    }

    /// The residual rows left out of the fit, in order.
    pub fn excluded_rows(&self) -> Vec<usize> {
        (0..self.excluded.len())
            .filter(|&r| self.excluded[r])
            .collect()
    }

    /// RMS of residuals `r` over the rows that take part in the fit.
    pub fn rms(&self, r: &DVector<f64>) -> f64 {
        (r.norm_squared() / self.n_used().max(1) as f64).sqrt()
    }

    /// Lengths or readings.
    pub fn quantity(&self) -> Quantity {
        self.quantity
    }
    /// The measured home values (lengths or readings) of the six legs.
    pub fn home_values(&self) -> &[f64; 6] {
        &self.home
    }
    /// Number of coordinate parameters (27 for pairs (1,k)).
    pub fn n_coordinates(&self) -> usize {
        self.n_coordinates
    }
    /// Number of offset parameters (0 for lengths).
    pub fn n_offsets(&self) -> usize {
        self.n_global - self.n_coordinates
    }
    /// Number of global parameters: coordinates and offsets.
    pub fn n_global(&self) -> usize {
        self.n_global
    }
    /// Number of poses (one angle each).
    pub fn n_poses(&self) -> usize {
        self.poses.len()
    }
    /// Total number of parameters (global + one angle per pose).
    pub fn n_params(&self) -> usize {
        self.n_global + self.poses.len()
    }
    /// Number of residual rows (one per reading: the home value of every identified leg, every
    /// free leg at every pose), including rows left out of the fit.
    pub fn n_residuals(&self) -> usize {
        self.identified.len() + 4 * self.poses.len()
    }
    /// Number of residual rows that take part in the fit (m).
    pub fn n_used(&self) -> usize {
        self.n_residuals() - self.excluded.iter().filter(|e| **e).count()
    }
    /// Degrees of freedom `m − n` (0 if there are fewer equations than unknowns).
    pub fn dof(&self) -> usize {
        self.n_used().saturating_sub(self.n_params())
    }
    /// Legs whose base point (and offset) is identified.
    pub fn identified_legs(&self) -> LegSet {
        self.identified
    }
    /// Legs whose offset is estimated (readings: the identified legs; lengths: none).
    pub fn offset_legs(&self) -> LegSet {
        let mut s = LegSet::EMPTY;
        for leg in Leg::ALL {
            if self.offset_index[leg.index()].is_some() {
                s.insert(leg);
            }
        }
        s
    }
    /// Parameter index of base point a_leg's coordinate `c`, if identified.
    pub fn base_index(&self, leg: Leg, c: usize) -> Option<usize> {
        self.index[leg.index()][c]
    }
    /// Parameter index of platform point b_leg's coordinate `c`, if a parameter.
    pub fn platform_index(&self, leg: Leg, c: usize) -> Option<usize> {
        self.index[6 + leg.index()][c]
    }
    /// Parameter index of leg `leg`'s offset, if estimated.
    pub fn offset_index(&self, leg: Leg) -> Option<usize> {
        self.offset_index[leg.index()]
    }
    /// The pairs, in order.
    pub fn pairs(&self) -> &[ClampedPair] {
        &self.pairs
    }
    /// Poses per pair, in order.
    pub fn pair_sizes(&self) -> &[usize] {
        &self.pair_sizes
    }

    /// Packs a geometry (with its offsets, for readings; missing offsets count as 0) and per-pair
    /// angles into a parameter vector.
    pub fn pack(&self, g: &HomeGeometry, angles: &[Vec<f64>]) -> DVector<f64> {
        let mut x = DVector::zeros(self.n_params());
        for p in 0..12 {
            let v = if p < 6 { g.base[p] } else { g.platform[p - 6] };
            for c in 0..3 {
                if let Some(i) = self.index[p][c] {
                    x[i] = v[c];
                }
            }
        }
        let offsets = g.offsets.unwrap_or([0.0; 6]);
        for (j, i) in self.offset_index.iter().enumerate() {
            if let Some(i) = i {
                x[*i] = offsets[j];
            }
        }
        let mut k = self.n_global;
        for a in angles {
            for t in a {
                x[k] = *t;
                k += 1;
            }
        }
        x
    }

    /// Unpacks a parameter vector; what is not identified is taken from `fill` (its a₁, and its
    /// offsets where none are estimated).
    pub fn unpack(&self, x: &DVector<f64>, fill: &HomeGeometry) -> (HomeGeometry, Vec<Vec<f64>>) {
        let mut g = *fill;
        g.platform[0] = Vector3::zeros();
        g.platform[1].y = 0.0;
        g.platform[1].z = 0.0;
        g.platform[2].z = 0.0;
        for p in 0..12 {
            for c in 0..3 {
                if let Some(i) = self.index[p][c] {
                    if p < 6 {
                        g.base[p][c] = x[i];
                    } else {
                        g.platform[p - 6][c] = x[i];
                    }
                }
            }
        }
        if self.n_offsets() > 0 {
            let mut o = fill.offsets.unwrap_or([0.0; 6]);
            for (j, i) in self.offset_index.iter().enumerate() {
                if let Some(i) = i {
                    o[j] = x[*i];
                }
            }
            g.offsets = Some(o);
        }
        (g, self.angles(x))
    }

    /// The pose angles of a parameter vector, pair by pair.
    pub fn angles(&self, x: &DVector<f64>) -> Vec<Vec<f64>> {
        let mut angles = Vec::with_capacity(self.pair_sizes.len());
        let mut k = self.n_global;
        for n in &self.pair_sizes {
            angles.push((0..*n).map(|i| x[k + i]).collect());
            k += n;
        }
        angles
    }

    fn points(&self, x: &DVector<f64>) -> ([Vector3<f64>; 6], [Vector3<f64>; 6], [f64; 6]) {
        let get = |p: usize| Vector3::from_fn(|c, _| self.index[p][c].map_or(0.0, |i| x[i]));
        (
            std::array::from_fn(get),
            std::array::from_fn(|j| get(6 + j)),
            std::array::from_fn(|j| self.offset_index[j].map_or(0.0, |i| x[i])),
        )
    }

    /// What each residual is, in residual order.
    pub fn readings(&self) -> Vec<Reading> {
        let mut out: Vec<Reading> = self
            .identified
            .iter()
            .map(|leg| Reading::Home { leg })
            .collect();
        for pose in &self.poses {
            for leg in pose.pair.free_legs() {
                out.push(Reading::Pose {
                    pair: pose.block,
                    pose: pose.index,
                    leg,
                });
            }
        }
        out
    }

    /// Residuals (model − measured, mm) at parameters `x`.
    pub fn residuals(&self, x: &DVector<f64>) -> DVector<f64> {
        let (a, b, rho) = self.points(x);
        let mut r = DVector::zeros(self.n_residuals());
        let mut row = 0;
        for leg in self.identified.iter() {
            let j = leg.index();
            r[row] = (a[j] - b[j]).norm() - (rho[j] + self.home[j]);
            row += 1;
        }
        for (i, pose) in self.poses.iter().enumerate() {
            let theta = x[self.n_global + i];
            let c = b[pose.pair.first().index()];
            let axis = Unit::new_normalize(b[pose.pair.second().index()] - c);
            let rot = rodrigues(&axis, theta);
            for leg in pose.pair.free_legs() {
                let j = leg.index();
                let bp = c + rot * (b[j] - c);
                r[row] = (a[j] - bp).norm() - (rho[j] + pose.values[j]);
                row += 1;
            }
        }
        for (row, e) in self.excluded.iter().enumerate() {
            if *e {
                r[row] = 0.0;
            }
        }
        r
    }

    /// Analytic Jacobian of [`LengthModel::residuals`], dense (for tests and small problems; the
    /// solver works with [`LengthModel::jacobian_rows`]).
    pub fn jacobian(&self, x: &DVector<f64>) -> DMatrix<f64> {
        let mut jac = DMatrix::zeros(self.n_residuals(), self.n_params());
        for (r, row) in self.jacobian_rows(x).iter().enumerate() {
            for &(i, v) in row.global() {
                jac[(r, i)] += v;
            }
            if let Some((i, v)) = row.angle {
                jac[(r, self.n_global + i)] = v;
            }
        }
        jac
    }

    /// Analytic Jacobian of [`LengthModel::residuals`], row by row: each residual depends on at
    /// most 13 global parameters (a_j, b_j, the clamped pair's b_p and b_k, ρ_j) and one angle.
    pub fn jacobian_rows(&self, x: &DVector<f64>) -> Vec<SparseRow> {
        let (a, b, _) = self.points(x);
        let mut out = Vec::with_capacity(self.n_residuals());
        let add = |row: &mut SparseRow, point: usize, grad: &Vector3<f64>| {
            for c in 0..3 {
                if let Some(i) = self.index[point][c] {
                    row.push(i, grad[c]);
                }
            }
        };
        let add_offset = |row: &mut SparseRow, j: usize| {
            if let Some(i) = self.offset_index[j] {
                row.push(i, -1.0);
            }
        };
        for leg in self.identified.iter() {
            let j = leg.index();
            let e = a[j] - b[j];
            let g = e / e.norm();
            let mut row = SparseRow::default();
            add(&mut row, j, &g);
            add(&mut row, 6 + j, &(-g));
            add_offset(&mut row, j);
            out.push(row);
        }
        for (i, pose) in self.poses.iter().enumerate() {
            let theta = x[self.n_global + i];
            let (p, k) = (pose.pair.first().index(), pose.pair.second().index());
            let c = b[p];
            let e = b[k] - c;
            let elen = e.norm();
            let v = e / elen;
            let axis = Unit::new_unchecked(v);
            let rot = rodrigues(&axis, theta);
            let drot = rodrigues_dtheta(&axis, theta);
            let (s, co) = theta.sin_cos();
            let proj = (Matrix3::identity() - v * v.transpose()) / elen;
            for leg in pose.pair.free_legs() {
                let j = leg.index();
                let w = b[j] - c;
                let bp = c + rot * w;
                let diff = a[j] - bp;
                let g = diff / diff.norm();
                // ∂(R w)/∂v = −sin θ [w]× + (1 − cos θ)(v wᵀ + (v·w) I)
                let drw_dv = -cross_matrix(&w) * s
                    + (v * w.transpose() + Matrix3::identity() * v.dot(&w)) * (1.0 - co);
                let dbp_dv = drw_dv * proj; // ∂B'/∂b_k ; ∂B'/∂b_p via v is −this
                let mut row = SparseRow::default();
                add(&mut row, j, &g);
                // B' depends on b_j (R), b_p (I − R, and through v), b_k (through v)
                let gb = -g;
                add(&mut row, 6 + j, &(rot.transpose() * gb));
                let dp = Matrix3::identity() - rot - dbp_dv;
                add(&mut row, 6 + p, &(dp.transpose() * gb));
                add(&mut row, 6 + k, &(dbp_dv.transpose() * gb));
                add_offset(&mut row, j);
                row.angle = Some((i, gb.dot(&(drot * w))));
                out.push(row);
            }
        }
        for (row, e) in out.iter_mut().zip(&self.excluded) {
            if *e {
                *row = SparseRow::default();
            }
        }
        out
    }

    /// Residual rows of each pose (after the home rows), in parameter order of the angles.
    pub fn pose_rows(&self) -> Vec<std::ops::Range<usize>> {
        let h = self.identified.len();
        (0..self.poses.len())
            .map(|i| h + 4 * i..h + 4 * i + 4)
            .collect()
    }
}

/// One pose of a pair on a given geometry: each free leg's squared length is a sinusoid
/// `K − 2(P cos θ − Q sin θ)` of the angle (see `platform_model::LegSinusoid`), compared with the
/// recorded values (plus the offsets, for readings).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseFit {
    sinusoids: [[f64; 3]; 4],
    target: [f64; 4],
}

impl PoseFit {
    /// The pose with these recorded `values` on geometry `g`; `offsets` turn readings into
    /// lengths (`None` for lengths). `None` if the pair's axis is degenerate (b_p = b_k).
    pub fn new(
        g: &HomeGeometry,
        pair: ClampedPair,
        values: &[f64; 6],
        offsets: Option<&[f64; 6]>,
    ) -> Option<Self> {
        let c = g.platform[pair.first().index()];
        let e = g.platform[pair.second().index()] - c;
        if e.norm() == 0.0 {
            return None;
        }
        let v = e / e.norm();
        let free = pair.free_legs();
        let sinusoids = std::array::from_fn(|n| {
            let j = free[n].index();
            let a = g.base[j] - c;
            let b = g.platform[j] - c;
            let (va, vb) = (v.dot(&a), v.dot(&b));
            [
                a.norm_squared() + b.norm_squared() - 2.0 * va * vb,
                b.dot(&a) - va * vb,
                b.dot(&v.cross(&a)),
            ]
        });
        let zero = [0.0; 6];
        let offsets = offsets.unwrap_or(&zero);
        let target = std::array::from_fn(|n| {
            let j = free[n].index();
            values[j] + offsets[j]
        });
        Some(PoseFit { sinusoids, target })
    }

    /// The least-squares cost `Σ (ℓ_j(θ) − L_j)²` at (cos θ, sin θ), and its first two
    /// derivatives in θ.
    fn eval(&self, co: f64, si: f64) -> (f64, f64, f64) {
        let mut f = 0.0;
        let mut d1 = 0.0;
        let mut d2 = 0.0;
        for n in 0..4 {
            let [k, p, q] = self.sinusoids[n];
            let l2 = (k - 2.0 * (p * co - q * si)).max(1e-300);
            let l = l2.sqrt();
            let dl2 = 2.0 * (p * si + q * co);
            let ddl2 = 2.0 * (p * co - q * si);
            let dl = dl2 / (2.0 * l);
            let ddl = ddl2 / (2.0 * l) - dl2 * dl2 / (4.0 * l2 * l);
            let r = l - self.target[n];
            f += r * r;
            d1 += 2.0 * r * dl;
            d2 += 2.0 * (dl * dl + r * ddl);
        }
        (f, d1, d2)
    }

    /// The least-squares cost (mm²) at angle θ.
    pub fn cost(&self, theta: f64) -> f64 {
        self.eval(theta.cos(), theta.sin()).0
    }

    /// The angle (radians) that best fits: a scan of the whole turn (a 1° grid, built by rotating
    /// (cos, sin) incrementally), then Newton steps from the best grid point.
    pub fn best_angle(&self) -> f64 {
        /// Grid of the global scan: 1° steps, fine enough that the best grid point lies in the
        /// basin of the true minimum (a leg's sinusoid has one minimum and one maximum per turn).
        const STEPS: usize = 360;
        /// Newton iterations, each limited to 0.02 rad (about 1°, the grid spacing).
        const NEWTON_STEPS: usize = 20;
        const MAX_STEP: f64 = 0.02;
        let (dc, ds) = (std::f64::consts::TAU / STEPS as f64).sin_cos();
        let (mut co, mut si) = (-1.0f64, 0.0f64); // θ = −π
        let mut best = (f64::INFINITY, 0usize);
        for i in 0..STEPS {
            let (f, _, _) = self.eval(co, si);
            if f < best.0 {
                best = (f, i);
            }
            (co, si) = (co * ds - si * dc, si * ds + co * dc);
        }
        let mut t = -std::f64::consts::PI + std::f64::consts::TAU * best.1 as f64 / STEPS as f64;
        for _ in 0..NEWTON_STEPS {
            let (f, d1, d2) = self.eval(t.cos(), t.sin());
            let step = if d2 > 0.0 {
                d1 / d2
            } else {
                d1.signum() * 1e-3
            };
            let step = step.clamp(-MAX_STEP, MAX_STEP);
            // only accept steps that do not increase the cost
            let tn = t - step;
            if self.eval(tn.cos(), tn.sin()).0 > f {
                break;
            }
            t = tn;
            if step.abs() < 1e-14 {
                break;
            }
        }
        platform_model::wrap(t)
    }
}

/// The angle (radians) of one pose that best fits its free values on a given geometry
/// ([`PoseFit::best_angle`]); `offsets` turn readings into lengths (`None` for lengths).
pub fn fit_pose_angle(
    g: &HomeGeometry,
    pair: ClampedPair,
    values: &[f64; 6],
    offsets: Option<&[f64; 6]>,
) -> f64 {
    PoseFit::new(g, pair, values, offsets).map_or(0.0, |f| f.best_angle())
}

#[cfg(test)]
mod tests {
    use super::*;
    use platform_model::{
        Motion, Noise, Protocol, ProtocolPair, Record, SymmetricHexapod, simulate,
    };

    fn session(
        pairs: &[(i64, i64)],
        record: Record,
    ) -> (HomeGeometry, Vec<Vec<f64>>, Measurements) {
        let (mut base, mut platform) = SymmetricHexapod::default().points();
        for i in 0..6 {
            base[i].z += 5.0 * (i as f64 - 2.0);
            platform[i].z += 3.0 * (i as f64 - 3.0);
        }
        let g = platform_model::Geometry::new(
            "t",
            base,
            platform,
            platform_model::Pose::new(Matrix3::identity(), Vector3::new(10.0, -5.0, 480.0)),
        )
        .unwrap()
        .with_offsets([450.0, 455.0, 460.0, 465.0, 470.0, 475.0])
        .unwrap();
        let angles = vec![-0.7, -0.3, 0.4, 0.8];
        let proto = Protocol {
            noise: Noise::None,
            seed: 0,
            record,
            pairs: pairs
                .iter()
                .map(|(p, k)| ProtocolPair {
                    pair: ClampedPair::new(*p, *k).unwrap(),
                    motion: Motion::Angles(angles.clone()),
                })
                .collect(),
        };
        let sim = simulate(&g, &proto).unwrap();
        (g.in_home_frame().unwrap(), sim.angles, sim.measurements)
    }

    const PAPER: [(i64, i64); 4] = [(1, 2), (1, 3), (1, 4), (1, 5)];
    const MIXED: [(i64, i64); 4] = [(1, 2), (2, 3), (4, 1), (5, 6)];

    #[test]
    fn residuals_vanish_at_truth_in_home_frame() {
        for record in [Record::Lengths, Record::Readings] {
            for pairs in [&PAPER[..], &MIXED[..]] {
                let (h, angles, m) = session(pairs, record);
                let model = LengthModel::new(&m);
                let x = model.pack(&h, &angles);
                let r = model.residuals(&x);
                assert!(r.amax() < 1e-9, "{}", r.amax());
                let (back, ang) = model.unpack(&x, &h);
                assert_eq!(ang, angles);
                assert!((back.base[3] - h.base[3]).norm() < 1e-15);
                assert_eq!(back.offsets, h.offsets);
            }
        }
    }

    #[test]
    fn counts_of_the_paper_protocol() {
        let (_, _, m) = session(&PAPER, Record::Lengths);
        let model = LengthModel::new(&m);
        assert_eq!(model.n_global(), 27);
        assert_eq!(model.n_params(), 43);
        assert_eq!(model.n_residuals(), 69);
        assert_eq!(model.readings().len(), 69);
        // readings: the five offsets a₂..a₆'s legs are unknowns too
        let (_, _, m) = session(&PAPER, Record::Readings);
        let model = LengthModel::new(&m);
        assert_eq!((model.n_coordinates(), model.n_offsets()), (27, 5));
        // a pair that moves leg 1 identifies a₁ and ρ₁: 36 global unknowns
        let (_, _, m) = session(&MIXED, Record::Readings);
        let model = LengthModel::new(&m);
        assert_eq!((model.n_coordinates(), model.n_offsets()), (30, 6));
    }

    #[test]
    fn analytic_jacobian_matches_central_differences() {
        for record in [Record::Lengths, Record::Readings] {
            for pairs in [&PAPER[..], &[(2, 3), (1, 6), (4, 5), (3, 1)][..]] {
                let (h, angles, m) = session(pairs, record);
                let model = LengthModel::new(&m);
                let mut x = model.pack(&h, &angles);
                // away from the exact solution, so that no residual is special
                for i in 0..x.len() {
                    x[i] += 0.01 * ((i * 7 % 5) as f64 - 2.0);
                }
                let jac = model.jacobian(&x);
                let hstep = 1e-6;
                for col in 0..x.len() {
                    let mut xp = x.clone();
                    let mut xm = x.clone();
                    xp[col] += hstep;
                    xm[col] -= hstep;
                    let fd = (model.residuals(&xp) - model.residuals(&xm)) / (2.0 * hstep);
                    let err = (fd - jac.column(col)).amax();
                    // central differences: truncation O(h²·L''') ≈ 1e-12, rounding ≈
                    // 1e-16·600/1e-6 ≈ 6e-8
                    assert!(err < 1e-6, "pairs {pairs:?} column {col}: {err}");
                }
            }
        }
    }

    #[test]
    fn pose_angle_fit_recovers_the_angle_from_lengths_and_readings() {
        for record in [Record::Lengths, Record::Readings] {
            let (h, angles, m) = session(&MIXED, record);
            let offsets = (record == Record::Readings).then(|| h.offsets.unwrap());
            for (pm, a) in m.pairs.iter().zip(&angles) {
                for (row, t) in pm.poses.iter().zip(a) {
                    let fit = fit_pose_angle(&h, pm.pair, row, offsets.as_ref());
                    assert!((fit - t).abs() < 1e-10, "{fit} vs {t}");
                }
            }
        }
    }
}
