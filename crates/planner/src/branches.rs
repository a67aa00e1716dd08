//! Another IK branch for a pass the joint path could not follow. The tracker resolves the
//! arm's redundancy by continuity, pulled towards one reference posture, so a pass it cannot
//! follow in the branch it came in with (a joint limit, a singular band, a collision) may be
//! workable in another: the pass is then entered by an air move (a rest and a collision-checked
//! joint-space move) and tracked towards another reference posture. Only where no branch
//! tried keeps the whole pass is it cut, on the branch that keeps the most of it.

use kinematics::JointVector;
use nalgebra::{Vector2, Vector3};
use plan_format::Exclusion;

use crate::model::Model;
use crate::path::{AirMoves, Leg, LegKind, PassCut, ProbedRegion, Uncovered};
use crate::probe::MAX_BRANCHES_PER_PASS;
use crate::probe::{differs, postures_at};
use crate::problem::Problem;

/// Branch tries (each a re-tracking of the path) in one plan, over all passes.
const MAX_BRANCH_TRIES: usize = 16;

/// What was tried on one pass.
#[derive(Debug, Clone)]
struct PassSearch {
    pass: usize,
    /// Reference postures still to try, in order.
    untried: Vec<JointVector>,
    /// (the pass's own reference, or none: the path's branch; the cut that branch needs).
    outcomes: Vec<(Option<JointVector>, PassCut)>,
    settled: bool,
}

/// The branch search over a plan's passes, kept across re-trackings.
#[derive(Debug, Clone, Default)]
pub(crate) struct BranchSearch {
    passes: Vec<PassSearch>,
    tries: usize,
}

/// Where a pass failed: the surface point (if known) and the posture the tracker was pulled
/// towards there.
struct FailedPass {
    pass: usize,
    at_uv: Option<Vector2<f64>>,
    reference: JointVector,
    /// True when the pass already starts its own sub-path (entered by an air move).
    entered_from_air: bool,
}

impl BranchSearch {
    /// After `failure`: the pass's next branch to try (set in `air`), or, with none left (or
    /// none to try: a pass no air move reaches), the cut of its best branch (added to `air`).
    pub(crate) fn give_up(
        &mut self,
        model: &Model,
        problem: &Problem,
        probed: &ProbedRegion,
        air: &mut AirMoves,
        failure: &Failure,
    ) {
        let pass = failure.pass;
        let cut = cut_pass(problem, probed, air, failure);
        if air.unsplittable.contains(&pass) {
            air.cuts.push(cut);
            return;
        }
        let failed = FailedPass {
            pass,
            at_uv: failure
                .tool
                .map(|p| problem.site.surface.coordinates(&Vector3::from(p))),
            reference: failure.reference,
            entered_from_air: failure.entered_from_air,
        };
        if let Some(cut) = self.next(model, problem, probed, air, &failed, cut) {
            air.cuts.push(cut);
        }
    }

    /// After tracking failed on a pass with `cut` the cut its current branch needs: switches
    /// the pass to its next untried branch in `air` and returns `None` (track again), or,
    /// with none left, sets the pass to the branch whose cut keeps the most and returns that
    /// cut (ties to the branch tried first).
    fn next(
        &mut self,
        model: &Model,
        problem: &Problem,
        probed: &ProbedRegion,
        air: &mut AirMoves,
        failed: &FailedPass,
        cut: PassCut,
    ) -> Option<PassCut> {
        let k = failed.pass;
        let i = match self.passes.iter().position(|p| p.pass == k) {
            Some(i) => i,
            None if self.tries < MAX_BRANCH_TRIES => {
                self.passes.push(PassSearch {
                    pass: k,
                    untried: candidates(model, problem, probed, failed),
                    outcomes: Vec::new(),
                    settled: false,
                });
                self.passes.len() - 1
            }
            None => return Some(cut),
        };
        let search = &mut self.passes[i];
        if search.settled {
            return Some(cut);
        }
        search.outcomes.push((air.branch_of(k), cut));
        if self.tries < MAX_BRANCH_TRIES && !search.untried.is_empty() {
            let q = search.untried.remove(0);
            set_branch(air, k, Some(q));
            self.tries += 1;
            return None;
        }
        search.settled = true;
        let kept = |c: &PassCut| c.keep.map_or(0.0, |(a, b)| b - a);
        let best = search
            .outcomes
            .iter()
            .enumerate()
            .max_by(|a, b| kept(&a.1 .1).total_cmp(&kept(&b.1 .1)).then(b.0.cmp(&a.0)))
            .map(|(_, o)| o.clone())?;
        set_branch(air, k, best.0);
        Some(best.1)
    }
}

/// How much of a pass a cut gives up beyond where the joint path failed (m): the cause
/// (a singularity, a joint limit) builds up before the point where tracking gives up.
const CUT_MARGIN_M: f64 = 2.0 * crate::path::PROBE_SPACING_M;

/// Why and where a pass leg failed, with what of the path a cut and the branch search need.
pub(crate) struct Failure {
    /// The leg that failed.
    pub(crate) leg: Leg,
    /// The pass it belongs to (for a step, the one it enters or leaves).
    pub(crate) pass: usize,
    /// True when that pass starts its own sub-path (entered by an air move).
    pub(crate) entered_from_air: bool,
    /// The posture the tracker was pulled towards on the leg.
    pub(crate) reference: kinematics::JointVector,
    pub(crate) tool: Option<[f64; 3]>,
    pub(crate) reason: Exclusion,
    pub(crate) detail: String,
}

/// The cut of `pass` after tracking failed on `leg` (a stroke along it, or a step onto or off it)
/// with `error`: the part of the pass already tracked, up to [`CUT_MARGIN_M`] before the
/// failure; where it failed right where it entered the pass, the part beyond the failure.
/// Each further cut of the same pass gives up twice as much, so a pass whose start cannot be
/// entered is settled in a few tries.
fn cut_pass(problem: &Problem, probed: &ProbedRegion, air: &AirMoves, error: &Failure) -> PassCut {
    let (leg, pass) = (&error.leg, error.pass);
    let (c, probed_interval) = probed.pass(pass);
    let earlier = air.cuts.iter().filter(|cut| cut.pass == pass);
    let interval = earlier
        .clone()
        .next_back()
        .map_or(probed_interval, |cut| cut.keep);
    let margin = CUT_MARGIN_M * 2f64.powi(earlier.count().min(20) as i32);
    let (a0, a1) = interval.unwrap_or((0.0, 0.0));
    let coord = |p: &Vector3<f64>| probed.stroke_coordinate(&problem.site.surface.coordinates(p));
    let (from, to) = (coord(&leg.start), coord(&leg.end));
    let at = error.tool.map_or(from, |tool| coord(&Vector3::from(tool)));
    let forward = leg.kind == LegKind::Step || to >= from;
    let entered = leg.kind == LegKind::Stroke && (at - from).abs() > crate::path::PROBE_SPACING_M;
    // Keep below the failure when the stroke came up to it, or when a step entered the pass
    // at its upper end (the step's stroke coordinate is `at` then).
    let keep_below = if leg.kind == LegKind::Step {
        (at - a0).abs() > (at - a1).abs()
    } else {
        forward == entered
    };
    let (keep, lost) = if keep_below {
        let top = (at - margin).min(a1);
        ((a0, top), (top.max(a0), a1))
    } else {
        let bottom = (at + margin).max(a0);
        ((bottom, a1), (a0, bottom.min(a1)))
    };
    let keep = (keep.1 - keep.0 >= crate::path::PROBE_SPACING_M).then_some(keep);
    let lost = if keep.is_some() { lost } else { (a0, a1) };
    PassCut {
        pass,
        keep,
        lost: Uncovered {
            pass,
            from_uv: probed.uv(c, lost.0).into(),
            to_uv: probed.uv(c, lost.1).into(),
            area_m2: (lost.1 - lost.0).abs() * probed.band(pass),
            reason: error.reason,
            detail: Some(error.detail.clone()),
            polygon_uv: Vec::new(),
        },
    }
}

/// Makes `k` work in the branch of `reference` (none: the path's).
fn set_branch(air: &mut AirMoves, k: usize, reference: Option<JointVector>) {
    air.branches.retain(|(p, _)| *p != k);
    air.stage.retain(|(p, _)| *p != k);
    if let Some(q) = reference {
        air.branches.push((k, q));
    }
}

/// The reference postures to try for a failed pass: its own branch re-seeded from the air
/// (unless it already was), the path's reference (if the pass had another), then the distinct
/// best-conditioned postures where it failed and at its middle.
fn candidates(
    model: &Model,
    problem: &Problem,
    probed: &ProbedRegion,
    failed: &FailedPass,
) -> Vec<JointVector> {
    let differs = |a: &JointVector, b: &JointVector| differs(model, a, b);
    let mut out = Vec::new();
    if !failed.entered_from_air {
        out.push(failed.reference);
    }
    let (c, interval) = probed.pass(failed.pass);
    let middle = interval.map(|(a0, a1)| probed.uv(c, 0.5 * (a0 + a1)));
    let elsewhere = [Some(probed.reference_q())].into_iter().flatten().chain(
        [failed.at_uv, middle]
            .into_iter()
            .flatten()
            .flat_map(|uv| postures_at(model, problem, &uv)),
    );
    for q in elsewhere {
        if out.len() >= MAX_BRANCHES_PER_PASS {
            break;
        }
        if differs(&q, &failed.reference) && out.iter().all(|o| differs(&q, o)) {
            out.push(q);
        }
    }
    out
}
