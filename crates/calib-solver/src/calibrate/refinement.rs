//! Phase 2: stage 3 from every start that is not an exact image of an earlier start, and the
//! distinct solutions the refinements reach.

use platform_model::HomeGeometry;
use rayon::prelude::*;

use crate::model::LengthModel;
use crate::stage3::{Refinement, Stage3Options, Termination, refine};

use super::branches::Explored;
use super::images::{Symmetries, canonical, distances, max_diff, negate, reflect_angles};
use super::{Candidate, CandidateId, Origin};

/// The same solution reached from two starts is kept from the earlier start (branches come
/// before the nominal start) unless the later one fits better by more than this factor in RMS:
/// 0.1 % is above the spread of converged fits of one minimum (ftol 1e-10 relative in cost) and far
/// below the gap between genuinely different minima.
const CLEARLY_BETTER: f64 = 0.999;

/// Refines every start of `explored` whose canonical form (the member of its symmetry class
/// nearest the nominal) differs from every earlier start's by at least `dedup_mm`, records the
/// stage-3 RMS of each branch, and returns the distinct solutions (in canonical form, ids in
/// order), best-fitting representative of each.
pub(super) fn refine_starts(
    model: &LengthModel,
    nominal: &HomeGeometry,
    explored: &mut Explored,
    symmetric: Symmetries,
    opts: &Stage3Options,
    dedup_mm: f64,
) -> Vec<Candidate> {
    let identified = model.identified_legs();
    // which starts are exact images of earlier ones (they converge to the image of that one's
    // solution): decided in order, before any refinement
    let mut canon_starts: Vec<HomeGeometry> = Vec::with_capacity(explored.starts.len());
    let mut image_of: Vec<Option<usize>> = Vec::with_capacity(explored.starts.len());
    for s in &explored.starts {
        let (g, _) = model.unpack(&s.params, nominal);
        let (cg, _) = canonical(&g, nominal, identified, symmetric);
        // the nominal starts differ in their angles only: always refined
        let prev = (s.origin != Origin::Nominal)
            .then(|| {
                canon_starts
                    .iter()
                    .position(|c| max_diff(c, &cg, identified) < dedup_mm)
            })
            .flatten();
        canon_starts.push(cg);
        image_of.push(prev);
    }
    // the distinct starts, refined in parallel (each refinement is independent): those of the
    // branches first, then the nominal's
    let todo: Vec<usize> = (0..explored.starts.len())
        .filter(|&i| image_of[i].is_none())
        .collect();
    let starts = &explored.starts;
    let (branch_todo, nominal_todo): (Vec<usize>, Vec<usize>) = todo
        .iter()
        .partition(|&&i| starts[i].origin != Origin::Nominal);
    let refine_all = |which: &[usize], o: &Stage3Options| -> Vec<(usize, Refinement)> {
        which
            .par_iter()
            .map(|&i| (i, refine(model, starts[i].params.clone(), o)))
            .collect()
    };
    let mut results = refine_all(&branch_todo, opts);
    // The nominal starts are the fall-back: when no branch reached a fit (a coplanar platform,
    // stages 1–2 skipped, a wrong branch everywhere) they must not be cut short — a nominal a few
    // mm off an ill-conditioned robot may need hundreds of steps before its residual drops below
    // the "far from any fit" threshold of the stall rule. When a branch did, they only check it
    // and get the stall rule: their cost is then bounded whatever the nominal (a rough one
    // otherwise crawls for thousands of steps, each linear in the poses).
    let fitted = results
        .iter()
        .any(|(_, r)| r.rms <= opts.stall_above_rms && r.termination == Termination::Converged);
    let (nominal_todo, nominal_opts) = if fitted {
        // a check of the branches: the first nominal start (its angles from stage 1), cut by the
        // stall rule; the per-pose scan only differs from it by its angles
        (&nominal_todo[..nominal_todo.len().min(1)], *opts)
    } else {
        (
            &nominal_todo[..],
            Stage3Options {
                stall_above_rms: f64::INFINITY,
                ..*opts
            },
        )
    };
    results.extend(refine_all(nominal_todo, &nominal_opts));
    results.sort_by_key(|(i, _)| *i);
    let mut rms_of: Vec<f64> = vec![f64::NAN; explored.starts.len()];
    let mut refined: Vec<(Origin, Refinement)> = Vec::with_capacity(results.len());
    for (i, r) in results {
        rms_of[i] = r.rms;
        refined.push((explored.starts[i].origin.clone(), r));
    }
    for i in 0..explored.starts.len() {
        let rms = match image_of[i] {
            Some(prev) => rms_of[prev],
            None => rms_of[i],
        };
        rms_of[i] = rms;
        if let Some(b) = explored.starts[i].branch {
            explored.branches[b].refined_rms = rms;
        }
    }
    let mut out: Vec<Candidate> = Vec::new();
    for (origin, r) in refined {
        if !r.rms.is_finite() {
            continue;
        }
        let (g, angles) = model.unpack(&r.params, nominal);
        let (g, variant) = canonical(&g, nominal, identified, symmetric);
        let angles = reflect_angles(&angles, model.pairs(), variant.reflected);
        let angles = if variant.mirror {
            negate(&angles)
        } else {
            angles
        };
        let c = candidate(model, nominal, g, angles, origin, r);
        match out
            .iter()
            .position(|x| max_diff(&x.geometry, &c.geometry, identified) < dedup_mm)
        {
            Some(i) => {
                if c.rms < CLEARLY_BETTER * out[i].rms {
                    out[i] = Candidate { id: out[i].id, ..c };
                }
            }
            None => out.push(Candidate {
                id: CandidateId(out.len()),
                ..c
            }),
        }
    }
    out
}

fn candidate(
    model: &LengthModel,
    nominal: &HomeGeometry,
    geometry: HomeGeometry,
    angles: Vec<Vec<f64>>,
    origin: Origin,
    r: Refinement,
) -> Candidate {
    let params = model.pack(&geometry, &angles);
    let res = model.residuals(&params);
    let (distance_to_nominal, max_point_distance, rms_distance_to_nominal) = distances(
        &geometry,
        nominal,
        model.identified_legs(),
        model.offset_legs(),
    );
    Candidate {
        id: CandidateId(usize::MAX),
        geometry,
        angles,
        rms: model.rms(&res),
        max_residual: res.amax(),
        params,
        distance_to_nominal,
        max_point_distance,
        rms_distance_to_nominal,
        origin,
        ties_best: false,
        termination: r.termination,
    }
}
