//! The raw length equations of a clamped-pair session, their analytic Jacobian, and the
//! parameterisation of a geometry in the home frame.
//!
//! Unknowns: every identified coordinate of the attachment points in the home frame (a₂..a₆,
//! x₂, x₃, y₃, b₄..b₆ = 27 for pairs (1,k); a₁ too when some pair leaves leg 1 free) and one
//! angle per pose. Residuals (model − measured, mm): home lengths of the identified legs, and every
//! free length at every pose, `|a_j − (b_p + R(v, θ)(b_j − b_p))| − L_ij` with `v` the unit axis
//! from b_p to b_k.

use nalgebra::{DMatrix, DVector, Matrix3, Unit, Vector3};
use platform_model::{
    ClampedPair, HomeGeometry, Measurements, cross_matrix, rodrigues, rodrigues_dtheta,
};

/// One row of the Jacobian: its nonzero geometry entries (parameter index, value) and, for a pose
/// residual, the derivative with respect to that pose's angle (pose index, value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparseRow {
    entries: [(usize, f64); 12],
    len: usize,
    /// (pose index, ∂r/∂θ) for pose residuals.
    pub angle: Option<(usize, f64)>,
}

impl Default for SparseRow {
    fn default() -> Self {
        SparseRow {
            entries: [(0, 0.0); 12],
            len: 0,
            angle: None,
        }
    }
}

impl SparseRow {
    /// The nonzero geometry entries (an index may repeat when two points share it; add them).
    pub fn geometry(&self) -> &[(usize, f64)] {
        &self.entries[..self.len]
    }
}

/// One pose's data: which pair, and the six recorded lengths.
#[derive(Debug, Clone, PartialEq)]
struct PoseRow {
    pair: ClampedPair,
    lengths: [f64; 6],
}

/// The structure of the estimation problem for a measurement session.
#[derive(Debug, Clone, PartialEq)]
pub struct LengthModel {
    home: [f64; 6],
    poses: Vec<PoseRow>,
    pair_sizes: Vec<usize>,
    pairs: Vec<ClampedPair>,
    /// For each point (0..6 base, 6..12 platform) and coordinate, the parameter index if identified.
    index: [[Option<usize>; 3]; 12],
    n_geom: usize,
    identified_legs: [bool; 6],
}

impl LengthModel {
    /// The model of a session. a₁ is identified only if some pair leaves leg 1 free.
    pub fn new(m: &Measurements) -> Self {
        let mut identified_legs = [false; 6];
        for pm in &m.pairs {
            for j in pm.pair.free_legs() {
                identified_legs[j] = true;
            }
        }
        let mut index = [[None; 3]; 12];
        let mut n = 0;
        for (j, ok) in identified_legs.iter().enumerate() {
            if *ok {
                for c in 0..3 {
                    index[j][c] = Some(n);
                    n += 1;
                }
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
        let poses = m
            .pairs
            .iter()
            .flat_map(|pm| {
                pm.poses.iter().map(move |l| PoseRow {
                    pair: pm.pair,
                    lengths: *l,
                })
            })
            .collect();
        LengthModel {
            home: m.home,
            poses,
            pair_sizes: m.pairs.iter().map(|p| p.poses.len()).collect(),
            pairs: m.pairs.iter().map(|p| p.pair).collect(),
            index,
            n_geom: n,
            identified_legs,
        }
    }

    /// Number of geometry parameters (27 for pairs (1,k)).
    pub fn n_geometry(&self) -> usize {
        self.n_geom
    }
    /// Total number of parameters (geometry + one angle per pose).
    pub fn n_params(&self) -> usize {
        self.n_geom + self.poses.len()
    }
    /// Number of residuals.
    pub fn n_residuals(&self) -> usize {
        self.identified_legs.iter().filter(|x| **x).count() + 4 * self.poses.len()
    }
    /// Legs whose base point is identified.
    pub fn identified_legs(&self) -> [bool; 6] {
        self.identified_legs
    }
    /// Parameter index of a coordinate: `point` 0..6 base a_j, 6..12 platform b_j.
    pub fn param_index(&self, point: usize, coord: usize) -> Option<usize> {
        self.index[point][coord]
    }

    /// Packs a geometry and per-pair angles into a parameter vector.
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
        let mut k = self.n_geom;
        for a in angles {
            for t in a {
                x[k] = *t;
                k += 1;
            }
        }
        x
    }

    /// Unpacks a parameter vector; coordinates not identified are taken from `fill`.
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
        let mut angles = Vec::with_capacity(self.pair_sizes.len());
        let mut k = self.n_geom;
        for n in &self.pair_sizes {
            angles.push((0..*n).map(|i| x[k + i]).collect());
            k += n;
        }
        (g, angles)
    }

    fn points(&self, x: &DVector<f64>) -> ([Vector3<f64>; 6], [Vector3<f64>; 6]) {
        let get = |p: usize| Vector3::from_fn(|c, _| self.index[p][c].map_or(0.0, |i| x[i]));
        (
            std::array::from_fn(get),
            std::array::from_fn(|j| get(6 + j)),
        )
    }

    /// Residuals (model − measured, mm) at parameters `x`.
    pub fn residuals(&self, x: &DVector<f64>) -> DVector<f64> {
        let (a, b) = self.points(x);
        let mut r = DVector::zeros(self.n_residuals());
        let mut row = 0;
        for j in 0..6 {
            if self.identified_legs[j] {
                r[row] = (a[j] - b[j]).norm() - self.home[j];
                row += 1;
            }
        }
        for (i, pose) in self.poses.iter().enumerate() {
            let theta = x[self.n_geom + i];
            let c = b[pose.pair.first()];
            let axis = Unit::new_normalize(b[pose.pair.second()] - c);
            let rot = rodrigues(&axis, theta);
            for j in pose.pair.free_legs() {
                let bp = c + rot * (b[j] - c);
                r[row] = (a[j] - bp).norm() - pose.lengths[j];
                row += 1;
            }
        }
        r
    }

    /// Analytic Jacobian of [`LengthModel::residuals`], dense.
    pub fn jacobian(&self, x: &DVector<f64>) -> DMatrix<f64> {
        let mut jac = DMatrix::zeros(self.n_residuals(), self.n_params());
        for (r, row) in self.jacobian_rows(x).iter().enumerate() {
            for &(i, v) in row.geometry() {
                jac[(r, i)] += v;
            }
            if let Some((i, v)) = row.angle {
                jac[(r, self.n_geom + i)] = v;
            }
        }
        jac
    }

    /// Analytic Jacobian of [`LengthModel::residuals`], row by row: each residual depends on at
    /// most 12 geometry parameters (a_j, b_j, and the clamped pair's b_p, b_k) and one angle.
    pub fn jacobian_rows(&self, x: &DVector<f64>) -> Vec<SparseRow> {
        let (a, b) = self.points(x);
        let mut out = Vec::with_capacity(self.n_residuals());
        let add = |row: &mut SparseRow, point: usize, grad: &Vector3<f64>| {
            for c in 0..3 {
                if let Some(i) = self.index[point][c] {
                    row.entries[row.len] = (i, grad[c]);
                    row.len += 1;
                }
            }
        };
        for j in 0..6 {
            if self.identified_legs[j] {
                let e = a[j] - b[j];
                let g = e / e.norm();
                let mut row = SparseRow::default();
                add(&mut row, j, &g);
                add(&mut row, 6 + j, &(-g));
                out.push(row);
            }
        }
        for (i, pose) in self.poses.iter().enumerate() {
            let theta = x[self.n_geom + i];
            let (p, k) = (pose.pair.first(), pose.pair.second());
            let c = b[p];
            let e = b[k] - c;
            let elen = e.norm();
            let v = e / elen;
            let axis = Unit::new_unchecked(v);
            let rot = rodrigues(&axis, theta);
            let drot = rodrigues_dtheta(&axis, theta);
            let (s, co) = theta.sin_cos();
            let proj = (Matrix3::identity() - v * v.transpose()) / elen;
            for j in pose.pair.free_legs() {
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
                row.angle = Some((i, gb.dot(&(drot * w))));
                out.push(row);
            }
        }
        out
    }

    /// Residual rows of each pose (after the home rows), in parameter order of the angles.
    pub fn pose_rows(&self) -> Vec<std::ops::Range<usize>> {
        let h = self.identified_legs.iter().filter(|x| **x).count();
        (0..self.poses.len())
            .map(|i| h + 4 * i..h + 4 * i + 4)
            .collect()
    }

    /// The pairs, in order.
    pub fn pairs(&self) -> &[ClampedPair] {
        &self.pairs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use platform_model::{Motion, Noise, Protocol, ProtocolPair, SymmetricHexapod, simulate};

    fn session(pairs: &[(i64, i64)]) -> (HomeGeometry, Vec<Vec<f64>>, Measurements) {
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
        .unwrap();
        let angles = vec![-0.7, -0.3, 0.4, 0.8];
        let proto = Protocol {
            noise: Noise::None,
            seed: 0,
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

    #[test]
    fn residuals_vanish_at_truth_in_home_frame() {
        for pairs in [
            vec![(1, 2), (1, 3), (1, 4), (1, 5)],
            vec![(1, 2), (2, 3), (4, 1), (5, 6)],
        ] {
            let (h, angles, m) = session(&pairs);
            let model = LengthModel::new(&m);
            let x = model.pack(&h, &angles);
            let r = model.residuals(&x);
            assert!(r.amax() < 1e-9, "{}", r.amax());
            let (back, ang) = model.unpack(&x, &h);
            assert_eq!(ang, angles);
            assert!((back.base[3] - h.base[3]).norm() < 1e-15);
        }
    }

    #[test]
    fn counts_of_the_paper_protocol() {
        let (_, _, m) = session(&[(1, 2), (1, 3), (1, 4), (1, 5)]);
        let model = LengthModel::new(&m);
        assert_eq!(model.n_geometry(), 27);
        assert_eq!(model.n_params(), 43);
        assert_eq!(model.n_residuals(), 69);
    }

    #[test]
    fn analytic_jacobian_matches_central_differences() {
        for pairs in [
            vec![(1, 2), (1, 3), (1, 4), (1, 5)],
            vec![(2, 3), (1, 6), (4, 5), (3, 1)],
        ] {
            let (h, angles, m) = session(&pairs);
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
                // central differences: truncation O(h²·L''') ≈ 1e-12, rounding ≈ 1e-16·600/1e-6 ≈ 6e-8
                assert!(err < 1e-6, "pairs {pairs:?} column {col}: {err}");
            }
        }
    }
}
