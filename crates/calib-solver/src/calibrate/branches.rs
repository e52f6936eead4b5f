//! Phase 1: stage 1 of every pair, every branch (one stage-1 candidate per pair that clamps leg 1)
//! through stage 2, and the start from the nominal.
//!
//! Stage 2 works in the home frame, where every rotation axis of a pair (1,k) passes through
//! b₁ = 0; pairs that do not clamp leg 1 join at stage 3, their pose angles fitted to each
//! branch's stage-2 geometry (a 1-D scan per pose: given the geometry, the angle of a pose is
//! determined).

use nalgebra::{DVector, Vector3};
use platform_model::{
    ClampedPair, HomeGeometry, Leg, LegSet, Measurements, PairMeasurements, Quantity,
};
use rayon::prelude::*;

use crate::error::{Search, SolveError, Warning};
use crate::model::{LengthModel, PoseFit};
use crate::stage1::{PairRoots, PairSolution, RootKind, Stage1Options, stage1_pair};
use crate::stage2::{PairInvariants, Stage2Result, stage2, stage2_global};

use super::images::{Symmetries, nearest_variant, radial_choice_distance, radial_dual};
use super::{BranchReport, Origin};

/// Combinations of stage-1 candidates tried at most. Each pair (1,k) normally has the mirror pair
/// of candidates (two per plane, with readings up to two planes), so there are at most
/// 4^(pairs (1,k)) ≤ 1024 branches; the cap only bounds pathological inputs (many spurious real
/// roots) to a few seconds.
const MAX_BRANCHES: usize = 4096;

/// Two stage-1 candidates of a pair are each other's mirror (θ → −θ) when their angles agree to
/// this relative tolerance: both are refined to rounding, so 1e-9 leaves five orders of margin.
const MIRROR_TOLERANCE: f64 = 1e-9;

/// A stage-3 start.
#[derive(Debug, Clone)]
pub(super) struct Start {
    /// Where it comes from.
    pub origin: Origin,
    /// Its parameters.
    pub params: DVector<f64>,
    /// The branch it comes from (index into [`Explored::branches`]).
    pub branch: Option<usize>,
}

/// What phase 1 found.
#[derive(Debug, Clone, Default)]
pub(super) struct Explored {
    pub stage1: Vec<PairRoots>,
    pub branches: Vec<BranchReport>,
    pub starts: Vec<Start>,
    /// Time spent in stage 1 (every pair) and in stage 2 (every branch).
    pub stage1_time: std::time::Duration,
    pub stage2_time: std::time::Duration,
    /// Whether stage 2 was solved globally on some branch (otherwise only the nominal starts).
    pub search: Search,
}

/// Whether the pairs that clamp leg 1 determine stage 2: at least as many invariant equations
/// (8 per pair) as unknowns (7 directions, and u_j — with ρ_j for readings — for legs 2..6),
/// every leg 2..6 free in at least two of them.
fn stage2_determined(pairs: &[ClampedPair], quantity: Quantity) -> bool {
    let per_leg = match quantity {
        Quantity::Length => 3,
        Quantity::Reading => 4,
    };
    let leg_one: Vec<ClampedPair> = pairs
        .iter()
        .copied()
        .filter(|p| p.clamps_leg_one())
        .collect();
    8 * leg_one.len() > 7 + 5 * per_leg
        && Leg::ALL[1..]
            .iter()
            .all(|l| leg_one.iter().filter(|p| !p.is_clamped(*l)).count() >= 2)
}

/// Stage 1 of every pair (with the closed-form cross-check), then every branch of the pairs that
/// clamp leg 1 through stage 2. A pair (1,k) without real candidates, or whose stage 1 fails,
/// leaves only the nominal start (and a warning).
pub(super) fn explore(
    m: &Measurements,
    model: &LengthModel,
    nominal: &HomeGeometry,
    opts: &Stage1Options,
    warnings: &mut Vec<Warning>,
) -> Explored {
    let mut out = Explored::default();
    let mut ok = true;
    let t0 = std::time::Instant::now();
    for pm in &m.pairs {
        match stage1_pair(&m.home, pm, m.quantity, nominal.offsets.as_ref(), opts) {
            Ok(s) => {
                if s.candidates().is_empty() {
                    let tau_sq = s
                        .eliminations
                        .iter()
                        .flat_map(|e| &e.roots)
                        .filter(|r| r.kind == RootKind::Complex)
                        .map(|r| (r.t1 * r.t1).re)
                        .next()
                        .unwrap_or(f64::NAN);
                    warnings.push(Warning::NoRealCandidate(Box::new(
                        SolveError::NoRealCandidate {
                            pair: pm.pair,
                            tau_sq,
                        },
                    )));
                    ok &= !pm.pair.clamps_leg_one();
                }
                out.stage1.push(s);
            }
            Err(e) => {
                let leg_one = pm.pair.clamps_leg_one();
                warnings.push(if leg_one {
                    Warning::Stage1Failed(Box::new(e))
                } else {
                    Warning::Stage1FailedPair(Box::new(e))
                });
                ok &= !leg_one;
            }
        }
    }
    out.stage1_time = t0.elapsed();
    let t1 = std::time::Instant::now();
    let pairs: Vec<ClampedPair> = m.pairs.iter().map(|p| p.pair).collect();
    if !stage2_determined(&pairs, m.quantity) {
        warnings.push(Warning::AlgebraicStagesSkipped);
    } else if ok {
        enumerate(m, model, nominal, &mut out);
        if out.branches.iter().all(|b| b.stage2.rank_deficient) {
            warnings.push(Warning::Stage2RankDeficient);
        }
    }
    out.stage2_time = t1.elapsed();
    out
}

/// For each candidate of a pair, the index of its mirror (θ → −θ), if it has one.
fn mirror_index(c: &[&PairSolution]) -> Vec<Option<usize>> {
    c.iter()
        .map(|a| {
            c.iter().position(|b| {
                a.angles
                    .iter()
                    .zip(&b.angles)
                    .all(|(x, y)| (x + y).abs() <= MIRROR_TOLERANCE * (1.0 + x.abs()))
            })
        })
        .collect()
}

/// The angles of every pose of a pair fitted to a geometry: each pose's angle that fits best on
/// its own (a scan of the whole turn).
fn scanned_angles(pm: &PairMeasurements, g: &HomeGeometry, quantity: Quantity) -> Vec<f64> {
    let offsets = match quantity {
        Quantity::Length => None,
        Quantity::Reading => g.offsets.as_ref(),
    };
    pm.poses
        .iter()
        .map(|l| PoseFit::new(g, pm.pair, l, offsets).map_or(0.0, |f| f.best_angle()))
        .collect()
}

/// The stage-1 candidate of a pair (either sign: the model turns the pair about the axis from its
/// first clamped joint) that fits a geometry best, with its index, if the pair has candidates. The
/// candidates are the angles of the data (exact when noise-free); a geometry a few mm off cannot
/// tell their basins apart from wrong ones of the per-pose scan, but it tells the candidates apart.
fn candidate_angles(
    pm: &PairMeasurements,
    g: &HomeGeometry,
    quantity: Quantity,
    candidates: &[&PairSolution],
) -> Option<(usize, Vec<f64>)> {
    let offsets = match quantity {
        Quantity::Length => None,
        Quantity::Reading => g.offsets.as_ref(),
    };
    let fits: Vec<Option<PoseFit>> = pm
        .poses
        .iter()
        .map(|l| PoseFit::new(g, pm.pair, l, offsets))
        .collect();
    let cost = |angles: &[f64]| -> f64 {
        fits.iter()
            .zip(angles)
            .map(|(f, t)| f.as_ref().map_or(0.0, |f| f.cost(*t)))
            .sum()
    };
    candidates
        .iter()
        .enumerate()
        .flat_map(|(i, c)| {
            [1.0, -1.0].map(|sign| (i, c.angles.iter().map(|t| sign * t).collect::<Vec<_>>()))
        })
        .map(|(i, a)| (cost(&a), i, a))
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .map(|(_, i, a)| (i, a))
}

/// The angles of a pair's poses on a geometry: its best stage-1 candidate (and its index), or the
/// per-pose scan.
fn fitted_angles(
    pm: &PairMeasurements,
    g: &HomeGeometry,
    quantity: Quantity,
    candidates: &[&PairSolution],
) -> (Option<usize>, Vec<f64>) {
    match candidate_angles(pm, g, quantity, candidates) {
        Some((i, a)) => (Some(i), a),
        None => (None, scanned_angles(pm, g, quantity)),
    }
}

/// Plane combinations (one real plane per pair (1,k) of readings) whose offsets agree across the
/// pairs within this squared deviation (mm², summed over legs) are consistent: noise-free they
/// agree exactly (a combination that can be an exact fit), so every consistent combination is
/// explored.
const CONSISTENT_MM2: f64 = 1.0;

/// Besides the consistent combinations, the combinations with the smallest score (disagreement
/// across pairs plus distance to the nominal's offsets, mm²) explored at most. With noise the
/// offsets of one pair are poorly determined (offsets.md §3: millimetres per micrometre of noise,
/// hundreds of mm for closely spaced poses), so no combination is exactly consistent; the true
/// planes are then the ones nearest the nominal and agreeing best, and stage 3 from the nominal,
/// which always runs, covers a start that the algebra misses.
const BEST_PLANE_COMBINATIONS: usize = 2;

/// How far the offsets of one plane per pair disagree, and how far they are from the nominal's:
/// over every leg, the sum of squared deviations of its per-pair offsets from their mean, and the
/// sum of their squared differences to the nominal offset (mm²). Zero for lengths.
fn plane_scores(roots: &[&PairRoots], planes: &[usize], nominal: Option<[f64; 6]>) -> (f64, f64) {
    let (mut spread, mut distance) = (0.0, 0.0);
    for leg in Leg::ALL {
        let values: Vec<f64> = roots
            .iter()
            .zip(planes)
            .filter_map(|(r, &p)| {
                let e = &r.eliminations[p];
                let c = e.free.iter().position(|f| *f == leg)?;
                e.offsets.map(|o| o[c])
            })
            .collect();
        if values.is_empty() {
            continue;
        }
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        spread += values.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
        if let Some(o) = nominal {
            distance += values
                .iter()
                .map(|v| (v - o[leg.index()]).powi(2))
                .sum::<f64>();
        }
    }
    (spread, distance)
}

/// Every combination of one value in `0..counts[i]` per slot, the first slot fastest.
fn odometer(counts: &[usize]) -> Vec<Vec<usize>> {
    let total: usize = counts.iter().product();
    let mut out = Vec::with_capacity(total.min(MAX_BRANCHES));
    let mut c = vec![0usize; counts.len()];
    for _ in 0..total.min(MAX_BRANCHES) {
        out.push(c.clone());
        for (ci, n) in c.iter_mut().zip(counts) {
            *ci += 1;
            if *ci < *n {
                break;
            }
            *ci = 0;
        }
    }
    out
}

/// The branches to explore: for every plane combination kept (one per pair for lengths; for
/// readings the consistent ones and the [`BEST_PLANE_COMBINATIONS`] best), every combination of
/// that combination's candidates (the mirror choices), as indices into each pair's candidate list.
fn branch_choices(roots: &[&PairRoots], nominal: Option<[f64; 6]>) -> Vec<Vec<usize>> {
    let planes: Vec<usize> = roots.iter().map(|r| r.eliminations.len()).collect();
    let combos = odometer(&planes);
    let scores: Vec<(f64, f64)> = combos
        .iter()
        .map(|c| plane_scores(roots, c, nominal))
        .collect();
    let mut order: Vec<usize> = (0..combos.len()).collect();
    order.sort_by(|&a, &b| {
        let (sa, sb) = (scores[a].0 + scores[a].1, scores[b].0 + scores[b].1);
        sa.total_cmp(&sb)
    });
    let kept: Vec<usize> = order
        .iter()
        .enumerate()
        .filter(|(rank, i)| *rank < BEST_PLANE_COMBINATIONS || scores[**i].0 <= CONSISTENT_MM2)
        .map(|(_, &i)| i)
        .collect();
    let mut out = Vec::new();
    for combo in kept.iter().map(|&i| &combos[i]) {
        // candidates of the chosen plane of each pair, as indices into the pair's list
        let offsets: Vec<usize> = roots
            .iter()
            .zip(combo)
            .map(|(r, &p)| {
                r.eliminations[..p]
                    .iter()
                    .map(|e| e.candidates().len())
                    .sum()
            })
            .collect();
        let counts: Vec<usize> = roots
            .iter()
            .zip(combo)
            .map(|(r, &p)| r.eliminations[p].candidates().len())
            .collect();
        for local in odometer(&counts) {
            out.push(local.iter().zip(&offsets).map(|(l, o)| l + o).collect());
        }
    }
    out.truncate(MAX_BRANCHES);
    out
}

/// For each candidate of a pair, whether it represents its mirror class: the point reflection of
/// leg k through b₁ (`(a_k, b_k) → (−a_k, −b_k)`) turns pair (1,k)'s axis around, so a stage-1
/// candidate and its mirror give the same stage-2 solutions, up to that exact symmetry (method.md
/// §4): one of each mirror pair is enough.
fn representatives(c: &[&PairSolution]) -> Vec<bool> {
    let mirrors = mirror_index(c);
    (0..c.len())
        .map(|i| mirrors[i].is_none_or(|m| m >= i))
        .collect()
}

/// Every retained combination of stage-1 candidates of the pairs (1,k) through stage 2, solved
/// globally ([`stage2_global`]: every exact solution whatever the nominal), and from the nominal's
/// directions too (the start of the past, kept as a fall-back where the global search does not
/// apply: coplanar axes); each distinct stage-2 solution gives the starts of
/// [`solution_starts`].
///
/// Only one candidate of each mirror pair is combined ([`representatives`]): the other
/// combinations are exact point reflections of these (method.md §4).
fn enumerate(m: &Measurements, model: &LengthModel, nominal: &HomeGeometry, out: &mut Explored) {
    let leg_one: Vec<usize> = (0..m.pairs.len())
        .filter(|&i| m.pairs[i].pair.clamps_leg_one())
        .collect();
    let roots: Vec<&PairRoots> = leg_one.iter().map(|&i| &out.stage1[i]).collect();
    let candidates: Vec<Vec<&PairSolution>> = roots.iter().map(|r| r.candidates()).collect();
    let keep: Vec<Vec<bool>> = candidates.iter().map(|c| representatives(c)).collect();
    let offsets = match m.quantity {
        Quantity::Length => None,
        Quantity::Reading => Some(nominal.offsets.unwrap_or([0.0; 6])),
    };
    let choices: Vec<Vec<usize>> = branch_choices(&roots, offsets)
        .into_iter()
        .filter(|choice| choice.iter().zip(&keep).all(|(&k, kp)| kp[k]))
        .collect();
    let invariants = |choice: &[usize]| -> Vec<PairInvariants> {
        leg_one
            .iter()
            .zip(&candidates)
            .zip(choice)
            .filter_map(|((&i, c), &k)| PairInvariants::new(m.pairs[i].pair, c[k]))
            .collect()
    };
    // stage 2 of every branch, the branches in parallel: the global solutions and the one from
    // the nominal's directions, duplicates merged
    let results: Vec<(Vec<Stage2Result>, bool)> = choices
        .par_iter()
        .map(|choice| {
            let inv = invariants(choice);
            let mut sols = stage2_global(&inv, &m.home, offsets);
            let global = !sols.is_empty();
            let from_nominal = stage2(&inv, nominal, &m.home, offsets);
            if !sols.iter().any(|s| same_solution(s, &from_nominal)) {
                sols.push(from_nominal);
            }
            (sols, global)
        })
        .collect();
    if results.iter().any(|r| r.1) {
        out.search = Search::Global;
    }
    let results = consistent_solutions(results.into_iter().map(|r| r.0).collect());
    let symmetric = Symmetries::of(m).radial;
    let all_candidates: Vec<Vec<&PairSolution>> =
        out.stage1.iter().map(|r| r.candidates()).collect();
    let mut branches: Vec<BranchReport> = Vec::new();
    let mut starts = Vec::new();
    for (choice, sols) in choices.into_iter().zip(results) {
        for s2 in sols {
            for g in solution_starts(&s2, nominal, model.identified_legs(), symmetric) {
                let mut used = Vec::with_capacity(leg_one.len());
                let mut angles: Vec<Vec<f64>> = Vec::with_capacity(m.pairs.len());
                for (i, pm) in m.pairs.iter().enumerate() {
                    let (index, a) = fitted_angles(pm, &g, m.quantity, &all_candidates[i]);
                    if pm.pair.clamps_leg_one() {
                        used.push(index.unwrap_or(usize::MAX));
                    }
                    angles.push(a);
                }
                let origin = if used.iter().all(|&k| k != usize::MAX) {
                    Origin::Branch(used)
                } else {
                    Origin::Branch(choice.clone())
                };
                starts.push(Start {
                    origin,
                    params: model.pack(&g, &angles),
                    branch: Some(branches.len()),
                });
            }
            branches.push(BranchReport {
                choice: choice.clone(),
                stage2: s2,
                refined_rms: f64::NAN,
            });
        }
    }
    out.branches = branches;
    out.starts = starts;
}

/// A stage-2 solution whose RMS residual exceeds the best one's (over every branch) by more than
/// this factor is not carried to stage 3: the global search's other local minima, and branches of
/// inconsistent planes, fit the invariants worse by orders of magnitude (a stage-3 start from one
/// of them crawls for ~50 evaluations before the stall rule gives it up), while the consistent
/// solutions fit within the noise of the invariants. Measured on the rough-nominal corpus
/// (`examples/rough_corpus.rs`): no session loses its fit at 10.
const STAGE2_KEEP_FACTOR: f64 = 10.0;

/// Below this RMS (mm²) a stage-2 solution is exact to rounding (noise-free invariants reach
/// 1e-10): such solutions are all kept, whatever their ratio to the best.
const STAGE2_EXACT: f64 = 1e-6;

/// The stage-2 solutions worth a start: those within [`STAGE2_KEEP_FACTOR`] of the best RMS, or
/// exact; a branch keeps its solutions in order.
fn consistent_solutions(results: Vec<Vec<Stage2Result>>) -> Vec<Vec<Stage2Result>> {
    let best = results
        .iter()
        .flatten()
        .map(|s| s.rms)
        .fold(f64::INFINITY, f64::min);
    let limit = (STAGE2_KEEP_FACTOR * best).max(STAGE2_EXACT);
    results
        .into_iter()
        .map(|r| r.into_iter().filter(|s| s.rms <= limit).collect())
        .collect()
}

/// Two stage-2 solutions are the same when their directions agree up to the sign of each (the
/// point reflection of a leg) and the mirror (1 − |cos| below 1e-8, about 0.01°).
fn same_solution(a: &Stage2Result, b: &Stage2Result) -> bool {
    [1.0, -1.0].iter().any(|&mz| {
        (1..6).all(|j| {
            let v = Vector3::new(b.directions[j].x, b.directions[j].y, mz * b.directions[j].z);
            1.0 - a.directions[j].dot(&v).abs() < 1e-8
        })
    })
}

/// The starts of one stage-2 solution: its variant nearest the nominal ([`nearest_variant`]:
/// radial roots, point reflections and the mirror chosen on frame-invariant quantities), and —
/// when those variants are not exact images of each other (`symmetric` false: some pair turns
/// about an axis off b₁) — also the variants with the other radial root of one leg whose two
/// roots the nominal does not clearly tell apart. What stage 2 does not see (a₁, ρ₁) is the
/// nominal's.
fn solution_starts(
    s2: &Stage2Result,
    nominal: &HomeGeometry,
    identified: LegSet,
    symmetric: bool,
) -> Vec<HomeGeometry> {
    let g0 = s2.geometry_or_fill(nominal);
    let (g, _) = nearest_variant(&g0, nominal, identified, true);
    let mut out = vec![g];
    if !symmetric {
        for leg in LegSet::ALL.iter().filter(|l| *l != Leg::ONE) {
            let (kept, other) = radial_choice_distance(&g, nominal, leg);
            if other.sqrt() - kept.sqrt() < AMBIGUOUS_RADIAL_MM {
                let mut d = radial_dual(&g, LegSet::of(&[leg]));
                d.base[0] = g.base[0];
                out.push(d);
            }
        }
    }
    out
}

/// The two radial roots of a leg are not told apart by the nominal when their lengths'
/// distances to the nominal's differ by less than this (mm): both become starts when they are not
/// exact images of each other. 100 mm is twice the largest point error of a nominal 30 mm off per
/// coordinate (√3 · 30 ≈ 52 mm).
const AMBIGUOUS_RADIAL_MM: f64 = 100.0;

/// The starts that always run: the nominal geometry with each pair's angles fitted to it — its
/// best stage-1 candidate, and (when it differs) the per-pose scan.
pub(super) fn nominal_starts(
    m: &Measurements,
    model: &LengthModel,
    nominal: &HomeGeometry,
    stage1: &[PairRoots],
) -> Vec<Start> {
    let scanned: Vec<Vec<f64>> = m
        .pairs
        .iter()
        .map(|pm| scanned_angles(pm, nominal, m.quantity))
        .collect();
    let from_candidates: Vec<Vec<f64>> = m
        .pairs
        .iter()
        .zip(&scanned)
        .map(|(pm, scan)| {
            stage1
                .iter()
                .find(|r| r.pair == pm.pair)
                .and_then(|r| candidate_angles(pm, nominal, m.quantity, &r.candidates()))
                .map_or_else(|| scan.clone(), |(_, a)| a)
        })
        .collect();
    let start = |angles: &[Vec<f64>]| Start {
        origin: Origin::Nominal,
        params: model.pack(nominal, angles),
        branch: None,
    };
    let mut out = vec![start(&from_candidates)];
    /// Angles of the two nominal starts closer than this (radians) are the same start.
    const SAME_ANGLES: f64 = 1e-6;
    let differ = from_candidates
        .iter()
        .flatten()
        .zip(scanned.iter().flatten())
        .any(|(a, b)| platform_model::wrap(a - b).abs() > SAME_ANGLES);
    if differ {
        out.push(start(&scanned));
    }
    out
}
