//! The report of stage 1 (`roots --json`).

use platform_model::{Leg, Quantity};
use serde::Serialize;

use super::degrees;
use crate::stage1::{PairRoots, PairSolution, PairStage1, RootKind, Stage1Root};

/// `roots --json`: for lengths every root of each pair's elimination polynomial, as many times as
/// its multiplicity; for readings the two planes of each pair, each with its elimination, and the
/// pair's four roots (each plane's ±τ).
///
/// ```
/// use calib_solver::report::RootsReport;
/// use calib_solver::stage1::{Stage1Options, stage1_pair};
/// use platform_model::{Noise, Protocol, REFERENCE_ANGLES_DEG, builtin, simulate};
/// let truth = builtin("nategh-agheli-2009-measured").unwrap();
/// let m = simulate(&truth, &Protocol::paper(&REFERENCE_ANGLES_DEG, Noise::None, 0)).unwrap().measurements;
/// let pairs: Vec<_> = m.pairs.iter()
///     .map(|p| stage1_pair(&m.home, p, m.quantity, None, &Stage1Options::default()).unwrap())
///     .collect();
/// let report = RootsReport::new(&pairs);
/// // the degree-8 polynomial c t⁴(t² + 1)(t² − τ²): eight roots per pair, two of them candidates
/// assert!(report.pairs.iter().all(|p| p.roots.len() == 8));
/// ```
#[derive(Debug, Serialize)]
pub struct RootsReport {
    /// One entry per pair.
    pub pairs: Vec<PairRootsReport>,
}

impl RootsReport {
    /// From stage 1 of every pair.
    pub fn new(pairs: &[PairRoots]) -> Self {
        RootsReport {
            pairs: pairs.iter().map(PairRootsReport::new).collect(),
        }
    }
}

/// The roots of one pair.
#[derive(Debug, Serialize)]
pub struct PairRootsReport {
    /// The clamped legs as written.
    pub clamped: [Leg; 2],
    /// The free legs.
    pub free_legs: [Leg; 4],
    /// `"length"` or `"reading"`.
    pub quantity: Quantity,
    /// Number of poses.
    pub poses: usize,
    /// Lengths: singular values of D.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub singular_values: Option<Vec<f64>>,
    /// Lengths: the two pivot poses (1-based).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pivot_poses: Option<[usize; 2]>,
    /// Lengths: the two eliminated poses (1-based).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eliminated_poses: Option<[usize; 2]>,
    /// Lengths: the elimination polynomial (ascending coefficients).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub polynomial: Option<Vec<f64>>,
    /// Readings: the two planes of the four-line problem, each with its elimination.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planes: Option<Vec<PlaneReport>>,
    /// Lengths: every root of the elimination polynomial, as many times as its multiplicity.
    /// Readings: the pair's four roots, each plane's ±τ (real or complex).
    pub roots: Vec<RootReport>,
    /// Largest angle difference to the closed-form route (radians).
    pub closed_form_agreement_rad: Option<f64>,
}

/// One plane of a pair of readings.
#[derive(Debug, Serialize)]
pub struct PlaneReport {
    /// The pencil parameter of the plane (complex for a complex plane).
    pub pencil: Complex,
    /// Whether the plane is real.
    pub real: bool,
    /// Offsets of the free legs where their lines meet the plane (mm).
    pub offsets_mm: Option<[f64; 4]>,
    /// Why a real plane gives no solution.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// Its Bézoutian elimination.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elimination: Option<EliminationReport>,
}

/// One Bézoutian elimination.
#[derive(Debug, Serialize)]
pub struct EliminationReport {
    /// Singular values of D(ρ).
    pub singular_values: Vec<f64>,
    /// The two pivot poses (1-based).
    pub pivot_poses: [usize; 2],
    /// The two eliminated poses (1-based).
    pub eliminated_poses: [usize; 2],
    /// The elimination polynomial (ascending coefficients).
    pub polynomial: Vec<f64>,
    /// Every root, as many times as its multiplicity.
    pub roots: Vec<RootReport>,
}

/// A complex number.
#[derive(Debug, Serialize)]
pub struct Complex {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// One root.
#[derive(Debug, Serialize)]
pub struct RootReport {
    /// tan(θ/2) of the pair's first pose (`null` for a root of a complex plane).
    pub t1: Option<Complex>,
    /// Candidate, spurious or complex.
    pub kind: RootKind,
    /// The multiplicity of the root this entry repeats.
    pub cluster_size: usize,
    /// Readings: the plane (0 or 1) it belongs to.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plane: Option<usize>,
    /// For candidates: every pose angle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angles_deg: Option<Vec<f64>>,
    /// For candidates: RMS of D − F H (mm²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual: Option<f64>,
    /// For candidates: the invariants X of the free legs (at the plane's offsets).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x: Option<[f64; 4]>,
    /// For candidates: the invariants Y.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y: Option<[f64; 4]>,
}

impl RootReport {
    fn of(r: &Stage1Root, plane: Option<usize>, rho: Option<[f64; 4]>) -> Self {
        let at = |sol: &PairSolution| sol.invariants_at(&rho.unwrap_or([0.0; 4]));
        RootReport {
            t1: Some(Complex {
                re: r.t1.re,
                im: r.t1.im,
            }),
            kind: r.kind,
            cluster_size: r.multiplicity,
            plane,
            angles_deg: r.solution.as_ref().map(|sol| degrees(&sol.angles)),
            residual: r.solution.as_ref().map(|sol| sol.residual),
            x: r.solution.as_ref().map(|sol| at(sol).0),
            y: r.solution.as_ref().map(|sol| at(sol).1),
        }
    }

    fn unsolved(kind: RootKind, plane: usize) -> Self {
        RootReport {
            t1: None,
            kind,
            cluster_size: 1,
            plane: Some(plane),
            angles_deg: None,
            residual: None,
            x: None,
            y: None,
        }
    }
}

/// Every root of an elimination, as many times as its multiplicity.
fn all_roots(s: &PairStage1, plane: Option<usize>) -> Vec<RootReport> {
    s.roots
        .iter()
        .flat_map(|r| (0..r.multiplicity).map(move |_| RootReport::of(r, plane, s.offsets)))
        .collect()
}

impl EliminationReport {
    fn new(s: &PairStage1, plane: Option<usize>) -> Self {
        EliminationReport {
            singular_values: s.singular_values.clone(),
            pivot_poses: [1, s.pivot + 1],
            eliminated_poses: s.curves.map(|c| c + 1),
            polynomial: s.polynomial.clone(),
            roots: all_roots(s, plane),
        }
    }
}

impl PairRootsReport {
    /// From one pair's stage 1.
    pub fn new(p: &PairRoots) -> Self {
        let poses = p.eliminations.first().map_or(0, |e| e.d.nrows());
        let base = PairRootsReport {
            clamped: p.pair.legs(),
            free_legs: p.pair.free_legs(),
            quantity: Quantity::Length,
            poses,
            singular_values: None,
            pivot_poses: None,
            eliminated_poses: None,
            polynomial: None,
            planes: None,
            roots: Vec::new(),
            closed_form_agreement_rad: p.closed_form_agreement,
        };
        if p.planes.is_empty() {
            let e = p.eliminations.first();
            return PairRootsReport {
                singular_values: e.map(|e| e.singular_values.clone()),
                pivot_poses: e.map(|e| [1, e.pivot + 1]),
                eliminated_poses: e.map(|e| e.curves.map(|c| c + 1)),
                polynomial: e.map(|e| e.polynomial.clone()),
                roots: e.map(|e| all_roots(e, None)).unwrap_or_default(),
                ..base
            };
        }
        // readings: each real plane's elimination belongs to it in order
        let mut elims = p.eliminations.iter();
        let mut planes = Vec::new();
        let mut roots = Vec::new();
        for (i, pl) in p.planes.iter().enumerate() {
            let e = (pl.offsets.is_some() && pl.failure.is_none())
                .then(|| elims.next())
                .flatten();
            match e {
                Some(e) => {
                    let own: Vec<RootReport> = all_roots(e, Some(i))
                        .into_iter()
                        .filter(|r| r.kind != RootKind::Spurious)
                        .collect();
                    roots.extend(own);
                }
                None => {
                    let kind = if pl.real {
                        RootKind::Spurious
                    } else {
                        RootKind::Complex
                    };
                    roots.extend([RootReport::unsolved(kind, i), RootReport::unsolved(kind, i)]);
                }
            }
            planes.push(PlaneReport {
                pencil: Complex {
                    re: pl.pencil.re,
                    im: pl.pencil.im,
                },
                real: pl.real,
                offsets_mm: pl.offsets,
                failure: pl.failure.as_ref().map(|f| f.to_string()),
                elimination: e.map(|e| EliminationReport::new(e, Some(i))),
            });
        }
        PairRootsReport {
            quantity: Quantity::Reading,
            planes: Some(planes),
            roots,
            ..base
        }
    }
}
