//! Probing the region: every pass line tried at rest, point by point, for reach, stability
//! while grinding and holding torques; the longest workable stretch of each, in the best
//! branch, and its allowed step directions. Done once per plan.

use kinematics::{JointVector, KinState};
use nalgebra::Vector2;

use super::{Lane, Pass, PassGeometry, ProbedRegion, Uncovered, PROBE_SPACING_M};
use crate::model::Model;
use crate::probe::{
    direction_allowed, probe_static, reference_posture, Exclusion, MAX_JOINT_RATE_PER_M,
};
use crate::problem::Problem;
use crate::scenario::Stroke;

/// Probes every pass of the region (in parallel).
pub fn probe_region(model: &Model, problem: &Problem, ws: &mut KinState) -> ProbedRegion {
    let [left, right, bottom, top] = problem.region.overrun_m;
    // Axes, and the overruns at the low and high end of each.
    let (stroke_axis, step_axis, stroke_over, step_over) = match problem.stroke {
        Stroke::Vertical => (
            Vector2::new(0.0, 1.0),
            Vector2::new(1.0, 0.0),
            (bottom, top),
            (left, right),
        ),
        Stroke::Horizontal => (
            Vector2::new(1.0, 0.0),
            Vector2::new(0.0, 1.0),
            (left, right),
            (bottom, top),
        ),
    };
    let (lo, hi) = (problem.region.min, problem.region.max);
    let r = problem.tool.disc_diameter_m / 2.0;
    let spacing = problem.tool.disc_diameter_m - problem.tool.overlap_m;
    // The disc centre's range: its footprint reaches `over` past each edge.
    let inset = |a: f64, b: f64, (over_a, over_b): (f64, f64)| {
        let (a_in, b_in) = (a + r - over_a, b - r + over_b);
        if b_in > a_in {
            (a_in, b_in)
        } else {
            ((a + b) / 2.0, (a + b) / 2.0)
        }
    };
    let (a_lo, a_hi) = inset(lo.dot(&stroke_axis), hi.dot(&stroke_axis), stroke_over);
    let (c_lo, c_hi) = inset(lo.dot(&step_axis), hi.dot(&step_axis), step_over);
    let mut cs = Vec::new();
    let mut c = c_lo;
    while c < c_hi - 1e-9 {
        cs.push(c);
        c += spacing;
    }
    cs.push(c_hi);
    if let Some(shape) = &problem.region.shape {
        // Passes along the inner sides parallel to the strokes, where not one already.
        for c in shape.side_columns(&step_axis, r) {
            if c > c_lo && c < c_hi && cs.iter().all(|x| (x - c).abs() > 1e-3) {
                cs.push(c);
            }
        }
        cs.sort_by(f64::total_cmp);
    }
    let band_edges = |k: usize| -> (f64, f64) {
        // The region strip this pass is responsible for.
        let left = if k == 0 {
            lo.dot(&step_axis)
        } else {
            (cs[k - 1] + cs[k]) / 2.0
        };
        let right = if k + 1 == cs.len() {
            hi.dot(&step_axis)
        } else {
            (cs[k] + cs[k + 1]) / 2.0
        };
        (left, right)
    };
    let band = |k: usize| {
        let (left, right) = band_edges(k);
        right - left
    };
    let accel = problem
        .limits
        .tool_accel_m_s2
        .unwrap_or(problem.map.accel_m_s2);

    // One pass per stretch of a pass line in the region: the rectangle's whole line, a
    // polygon's every stretch with the disc kept inside it.
    let lanes: Vec<Lane> = match &problem.region.shape {
        None => (0..cs.len())
            .map(|k| Lane::new(k, cs[k], (a_lo, a_hi)))
            .collect(),
        Some(shape) => (0..cs.len())
            .flat_map(|k| {
                shape
                    .pass_intervals(
                        &step_axis,
                        &stroke_axis,
                        cs[k],
                        r,
                        &problem.region.overrun_m,
                    )
                    .into_iter()
                    .map(move |range| (k, range))
                    .collect::<Vec<_>>()
            })
            .map(|(k, range)| Lane::new(k, cs[k], range))
            .collect(),
    };
    let centre = (lo + hi) / 2.0;
    let reference = reference_posture(model, problem, ws, &centre).unwrap_or(model.home_q());
    let geometry = PassGeometry {
        stroke_axis,
        step_axis,
        r,
        accel,
    };
    // Passes are probed independently (each warm-started from the reference posture), so
    // they run in parallel.
    let ks: Vec<usize> = (0..lanes.len()).collect();
    let probed = crate::parallel::map_heavy_chunks(
        &ks,
        |chunk, ws| {
            chunk
                .iter()
                .map(|&k| {
                    let lane = &lanes[k];
                    let probe = |ws: &mut KinState, q: &JointVector| {
                        probe_pass(model, problem, ws, &geometry, k, lane, band(lane.column), q)
                    };
                    probe_in_best_branch(model, problem, ws, lane, &reference, probe)
                })
                .collect::<Vec<_>>()
        },
        &KinState::new(&model.robot),
    );
    let mut uncovered = Vec::new();
    let mut passes = Vec::new();
    let mut branches = Vec::new();
    for (k, (pass, mut gaps, branch)) in probed.into_iter().flatten().enumerate() {
        passes.push(pass);
        uncovered.append(&mut gaps);
        if let Some(q) = branch {
            branches.push((k, q));
        }
    }
    ProbedRegion {
        passes,
        uncovered,
        geometry,
        bands: lanes.iter().map(|l| band_edges(l.column)).collect(),
        reference,
        branches,
    }
}

/// A pass probed in the branch of `reference`, and where that leaves part of it out, in
/// the distinct best-conditioned branches at the middle of what is left out: the branch
/// whose workable interval is longest (its reference posture, if not `reference`).
fn probe_in_best_branch(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    lane: &Lane,
    reference: &JointVector,
    probe: impl Fn(&mut KinState, &JointVector) -> (Pass, Vec<Uncovered>),
) -> (Pass, Vec<Uncovered>, Option<JointVector>) {
    let (pass, gaps) = probe(ws, reference);
    let length = |p: &Pass| p.interval.map_or(-1.0, |(a0, a1)| a1 - a0);
    let full = lane.range.1 - lane.range.0;
    let Some(gap) = gaps.first() else {
        return (pass, gaps, None);
    };
    if length(&pass) >= full - 1e-9 {
        return (pass, gaps, None);
    }
    let middle = (Vector2::from(gap.from_uv) + Vector2::from(gap.to_uv)) / 2.0;
    let mut best = (pass, gaps, None);
    for q in crate::branches::distinct_branches(model, problem, &middle, reference) {
        let (p, gaps) = probe(ws, &q);
        if length(&p) > length(&best.0) + PROBE_SPACING_M {
            best = (p, gaps, Some(q));
        }
    }
    best
}

/// Probes one pass (`lane`): its longest workable interval along the stroke axis,
/// the step directions allowed all along it, and the stretches left out (with `band` the
/// width of region the pass covers).
fn probe_pass(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    g: &PassGeometry,
    k: usize,
    lane: &Lane,
    band: f64,
    reference: &JointVector,
) -> (Pass, Vec<Uncovered>) {
    let (c, (a_lo, a_hi), n_probe) = (lane.c, lane.range, lane.n_probe);
    let uv = |c: f64, a: f64| g.step_axis * c + g.stroke_axis * a;
    let a_of = |i: usize| a_lo + (a_hi - a_lo) * i as f64 / n_probe as f64;
    // What holding still must satisfy: in the optimal mode the emergency stop's rows apply
    // at rest too (its extra margin on the guard band, its fraction of the effort limits), and
    // a point that passes the probe but not those could only be crossed at zero speed.
    let (lam, torque_use) = match problem.mode {
        crate::scenario::Mode::Optimal => (
            problem.limits.critical_percent
                + crate::point_rows::GUARD_BAND_PERCENT
                + crate::estop::STOP_EXTRA_PERCENT,
            crate::point_rows::STOP_TORQUE_USE,
        ),
        crate::scenario::Mode::AppendixA => (problem.limits.critical_percent, 1.0),
    };
    let mut seed = *reference;
    let mut ok: Vec<Option<JointVector>> = Vec::with_capacity(n_probe + 1);
    let mut reasons = Vec::with_capacity(n_probe + 1);
    for i in 0..=n_probe {
        // Restarts only until the pass has a first workable point: after that the joint path
        // follows one branch continuously, so a point reachable only on another branch is not
        // workable for it either.
        let fallback = !ok.iter().any(|p| p.is_some());
        let res = probe_static(
            model,
            problem,
            ws,
            &uv(c, a_of(i)),
            &seed,
            reference,
            fallback,
        )
        .and_then(|p| {
            // One forward kinematics for both checks.
            kinematics::forward_kinematics(&model.robot, ws, &p.q);
            let rate = [g.stroke_axis, g.step_axis]
                .iter()
                .map(|d| {
                    kinematics::joint_accel_for_tool_accel(
                        &model.robot,
                        ws,
                        &problem.site.surface.direction(d),
                    )
                    .amax()
                })
                .fold(0.0, f64::max);
            if rate > MAX_JOINT_RATE_PER_M {
                return Err(Exclusion::NearSingular);
            }
            // Grinding at rest: the static terms with each direction's wrench.
            let tool = ws.tool_pose(&model.robot).translation.vector;
            let grind_ok = [g.stroke_axis, -g.stroke_axis].iter().all(|d| {
                let w = zmp::Wrench::grinding(
                    &problem.site.surface,
                    &problem.process,
                    &problem.site.surface.direction(d),
                    tool,
                );
                zmp::static_terms(&model.robot, ws, &w)
                    .zmp()
                    .is_some_and(|z| model.polygon.margins(&z).min() >= lam)
            });
            if !grind_ok {
                return Err(Exclusion::UnstableWhileGrinding);
            }
            // Holding the pose at rest, in the air and grinding in any direction of the
            // zigzag, within `torque_use` of the effort limits.
            let holds = |w: &zmp::Wrench| {
                let tau = kinematics::static_torques(&model.robot, ws, &w.external());
                (0..model.robot.dof())
                    .all(|k| tau[k].abs() <= torque_use * model.robot.effort_limit[k])
            };
            let dirs = [g.stroke_axis, -g.stroke_axis, g.step_axis, -g.step_axis];
            let torque_ok = holds(&zmp::Wrench::zero(tool))
                && dirs.iter().all(|d| {
                    holds(&zmp::Wrench::grinding(
                        &problem.site.surface,
                        &problem.process,
                        &problem.site.surface.direction(d),
                        tool,
                    ))
                });
            if torque_ok {
                Ok(p)
            } else {
                Err(Exclusion::Torque)
            }
        });
        match res {
            Ok(p) => {
                seed = p.q;
                ok.push(Some(p.q));
                reasons.push(None);
            }
            Err(e) => {
                ok.push(None);
                reasons.push(Some(e));
            }
        }
    }
    // Longest run of workable probes.
    let (mut best, mut run_start) = (None::<(usize, usize)>, None);
    for i in 0..=ok.len() {
        let good = i < ok.len() && ok[i].is_some();
        match (good, run_start) {
            (true, None) => run_start = Some(i),
            (false, Some(s)) => {
                if best.is_none_or(|(bs, be)| i - 1 - s > be - bs) {
                    best = Some((s, i - 1));
                }
                run_start = None;
            }
            _ => {}
        }
    }
    let mut gaps = Vec::new();
    let mut report = |i0: usize, i1: usize| {
        // Probes i0..=i1 are outside the run.
        let reason = reasons[i0..=i1]
            .iter()
            .flatten()
            .next()
            .copied()
            .unwrap_or(Exclusion::Unreachable);
        let (a0, a1) = (a_of(i0), a_of(i1));
        let len = (a1 - a0).abs() + (a_hi - a_lo) / n_probe as f64;
        gaps.push(Uncovered {
            pass: k,
            from_uv: uv(c, a0).into(),
            to_uv: uv(c, a1).into(),
            area_m2: len.min(a_hi - a_lo + 2.0 * g.r) * band,
            reason,
            detail: None,
            polygon_uv: Vec::new(),
        });
    };
    let interval = match best {
        Some((s, e)) => {
            if s > 0 {
                report(0, s - 1);
            }
            if e < ok.len() - 1 {
                report(e + 1, ok.len() - 1);
            }
            Some((a_of(s), a_of(e)))
        }
        None => {
            report(0, ok.len() - 1);
            None
        }
    };
    let (mut plus, mut minus) = (interval.is_some(), interval.is_some());
    if let Some((s, e)) = best {
        for q in ok[s..=e].iter().flatten() {
            plus &= direction_allowed(model, problem, ws, q, &g.step_axis, g.accel);
            minus &= direction_allowed(model, problem, ws, q, &(-g.step_axis), g.accel);
        }
    }
    (
        Pass {
            c,
            range: lane.range,
            interval,
            step_plus: plus,
            step_minus: minus,
        },
        gaps,
    )
}
