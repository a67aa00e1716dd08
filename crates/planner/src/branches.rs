//! Another IK branch for a pass the joint path could not follow. The tracker resolves the
//! arm's redundancy by continuity, pulled towards one reference posture, so a pass it cannot
//! follow in the branch it came in with (a joint limit, a singular band, a collision) may be
//! workable in another: the pass is then entered by an air move (a rest and a collision-checked
//! joint-space move) and tracked towards another reference posture. Only where no branch
//! tried keeps the whole pass is it cut, on the branch that keeps the most of it.

use kinematics::JointVector;
use nalgebra::Vector2;

use crate::model::Model;
use crate::path::{AirMoves, PassCut, ProbedRegion};
use crate::probe::{differs, postures_at};
pub use crate::probe::{BRANCH_SEPARATION, MAX_BRANCHES_PER_PASS};
use crate::problem::Problem;

/// Branch tries (each a re-tracking of the path) in one plan, over all passes.
pub const MAX_BRANCH_TRIES: usize = 16;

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
pub struct BranchSearch {
    passes: Vec<PassSearch>,
    tries: usize,
}

/// Where a pass failed: the surface point (if known) and the posture the tracker was pulled
/// towards there.
pub struct FailedPass {
    pub pass: usize,
    pub at_uv: Option<Vector2<f64>>,
    pub reference: JointVector,
    /// True when the pass already starts its own sub-path (entered by an air move).
    pub entered_from_air: bool,
}

impl BranchSearch {
    /// After tracking failed on a pass with `cut` the cut its current branch needs: switches
    /// the pass to its next untried branch in `air` and returns `None` (track again), or,
    /// with none left, sets the pass to the branch whose cut keeps the most and returns that
    /// cut (ties to the branch tried first).
    pub fn next(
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
