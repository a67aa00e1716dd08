//! Laying the coverage path over a probed region: the passes grouped into sub-paths by the
//! step-direction rules, chained inside a polygon, and joined by steps and air moves.

use kinematics::{JointVector, KinState};
use nalgebra::{Vector2, Vector3};

use crate::model::Model;
use crate::path::{
    AirMoves, CoveragePath, Leg, LegKind, Pass, PassGeometry, PathError, ProbedRegion, SubPathInfo,
    Uncovered,
};
use crate::problem::Problem;
use crate::region::RegionShape;
use crate::settings::Split;
use plan_format::Exclusion;

/// The coverage path over a probed region, with the air moves and pass cuts of `air`.
pub fn build_path(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    probed: &ProbedRegion,
    air: &AirMoves,
) -> Result<CoveragePath, PathError> {
    let (passes, mut uncovered, workable) = workable_passes(probed, air)?;
    let centre_c = problem
        .site
        .robot_centre_uv()
        .dot(&probed.geometry.step_axis);
    let (groups, split_note) = direction_groups(problem.split, &passes, &workable, centre_c);
    let groups = match &problem.region.shape {
        None => groups,
        Some(shape) => chain_groups(shape, &problem.region.overrun_m, probed, &passes, groups),
    };
    let groups = split_groups(probed, air, groups);
    let mut layout = Layout {
        probed,
        air,
        passes: &passes,
        legs: Vec::new(),
        sub_paths: Vec::new(),
        start: None,
        diagonal_steps: Vec::new(),
    };
    for (g, (group, dir)) in groups.iter().enumerate() {
        let key = group[0];
        if let Some((_, why)) = air.dropped.iter().find(|(k, _)| *k == key) {
            uncovered.extend(dropped_passes(probed, &passes, group, why));
            continue;
        }
        let name = if groups.len() == 1 {
            "SE".to_string()
        } else {
            format!("SE{}", g + 1)
        };
        let sub_path = SubPath {
            index: g,
            passes: group,
            dir: *dir,
            name,
        };
        layout.add(model, problem, ws, sub_path)?;
    }
    let (mut legs, sub_paths, start) = (layout.legs, layout.sub_paths, layout.start);
    let diagonal_steps = layout.diagonal_steps;
    legs.retain(|l| l.kind == LegKind::Transfer || l.length() > 1e-9);
    // The thesis's algorithm (appendix-a) times rest-to-rest legs: its corners stay stops.
    let mut contact_stops = Vec::new();
    if problem.blended() {
        legs = crate::corners::join_runs(legs, problem.limits.corner_tolerance_m);
        contact_stops = crate::corners::contact_stops(&legs);
    }
    if legs.is_empty() {
        let why: Vec<&str> = air.dropped.iter().map(|(_, w)| w.as_str()).collect();
        return Err(PathError::NothingWorkable(format!(
            "no sub-path can be reached safely: {}",
            why.join("; ")
        )));
    }
    // Start in the reference posture's branch, so that the joint path, pulled towards the
    // reference, stays on it.
    let start_q = start.and_then(|(uv, reference)| {
        crate::probe::probe_static(model, problem, ws, &uv, &reference, &reference, true)
            .ok()
            .map(|pr| pr.q)
    });
    let (lo, hi) = (problem.region.min, problem.region.max);
    let region_area_m2 = match &problem.region.shape {
        Some(shape) => shape.area(),
        None => (hi.x - lo.x) * (hi.y - lo.y),
    };
    Ok(CoveragePath {
        legs,
        first_pass: groups.iter().map(|(group, _)| group[0]).collect(),
        sub_paths,
        uncovered,
        region_area_m2,
        split_note,
        diagonal_steps,
        contact_stops,
        start_q: start_q.unwrap_or(probed.reference),
        reference_q: probed.reference,
    })
}

/// Sub-paths as lists of pass indices in travel order, with the direction of their steps.
type Groups = Vec<(Vec<usize>, f64)>;

/// The passes with the cuts applied, what is left out so far, and the indices of the passes
/// left with a workable interval.
type Workable = (Vec<Pass>, Vec<Uncovered>, Vec<usize>);

/// The probed passes with the cuts of `air` applied, what is left out so far, and the
/// passes left with a workable interval; an error where none is.
fn workable_passes(probed: &ProbedRegion, air: &AirMoves) -> Result<Workable, PathError> {
    let mut uncovered = probed.uncovered.clone();
    let mut passes = probed.passes.clone();
    for cut in &air.cuts {
        passes[cut.pass].interval = cut.keep;
        uncovered.push(cut.lost.clone());
    }
    if passes.is_empty() {
        return Err(PathError::NothingWorkable(
            "no pass fits: the region is narrower than the disc everywhere".into(),
        ));
    }
    let workable: Vec<usize> = (0..passes.len())
        .filter(|&k| passes[k].interval.is_some())
        .collect();
    if workable.is_empty() {
        // Area left out per reason, in order of first appearance.
        let mut by_reason: Vec<(Exclusion, f64)> = Vec::new();
        for u in &uncovered {
            match by_reason.iter_mut().find(|(r, _)| *r == u.reason) {
                Some((_, area)) => *area += u.area_m2,
                None => by_reason.push((u.reason, u.area_m2)),
            }
        }
        let why: Vec<String> = by_reason
            .iter()
            .map(|(r, area)| format!("{area:.3} m² {r}"))
            .collect();
        return Err(PathError::NothingWorkable(format!(
            "every pass is excluded: {}",
            why.join(", ")
        )));
    }
    Ok((passes, uncovered, workable))
}

/// The direction rules: the workable passes grouped into sub-paths whose steps move only in
/// allowed directions where the split allows it (`centre_c`: the robot's centre line along
/// the step axis), and the note saying what was decided.
fn direction_groups(
    split: Split,
    passes: &[Pass],
    workable: &[usize],
    centre_c: f64,
) -> (Groups, String) {
    let nearest_centre = workable
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (passes[*a.1].c - centre_c)
                .abs()
                .total_cmp(&(passes[*b.1].c - centre_c).abs())
        })
        .map(|(i, _)| i)
        .unwrap_or(0);
    let centre_out = |m: usize| -> Groups {
        // Passes [0, m) worked from the centre outwards along −step; [m, n) along +step.
        let left: Vec<usize> = workable[..m].iter().rev().copied().collect();
        let right: Vec<usize> = workable[m..].to_vec();
        [(left, -1.0), (right, 1.0)]
            .into_iter()
            .filter(|(p, _)| !p.is_empty())
            .collect()
    };
    let plus_all = workable.iter().all(|&k| passes[k].step_plus);
    let minus_all = workable.iter().all(|&k| passes[k].step_minus);
    match split {
        Split::None => (
            vec![(workable.to_vec(), 1.0)],
            "split: none (one zigzag, steps along +)".to_string(),
        ),
        Split::CentreOut => (
            centre_out(nearest_centre),
            "split: centre-out at the robot's centre line".to_string(),
        ),
        Split::Auto if plus_all => (
            vec![(workable.to_vec(), 1.0)],
            "split: auto → one zigzag (every step along + is allowed)".to_string(),
        ),
        Split::Auto if minus_all => (
            vec![(workable.iter().rev().copied().collect(), -1.0)],
            "split: auto → one zigzag (every step along − is allowed)".to_string(),
        ),
        Split::Auto => {
            let fits = |m: usize| {
                workable[..m].iter().all(|&k| passes[k].step_minus)
                    && workable[m..].iter().all(|&k| passes[k].step_plus)
            };
            let best = (0..=workable.len())
                .filter(|&m| fits(m))
                .min_by_key(|&m| m.abs_diff(nearest_centre));
            match best {
                Some(m) => (centre_out(m), format!("split: auto → centre-out at pass {} (steps move away from the centre)", workable.get(m).copied().unwrap_or(m))),
                None => (
                    centre_out(nearest_centre),
                    "split: auto → no split moves only in allowed directions; centre-out at the robot's centre line, the time scaling enforces the critical lines".to_string(),
                ),
            }
        }
    }
}

/// A polygon's passes: chained where one steps to the next inside the region (each chain a
/// sub-path).
fn chain_groups(
    shape: &RegionShape,
    overrun: &[f64; 4],
    probed: &ProbedRegion,
    passes: &[Pass],
    groups: Groups,
) -> Groups {
    let g = &probed.geometry;
    groups
        .into_iter()
        .flat_map(|(group, dir)| {
            let steps_to =
                |a: usize, b: usize| step_inside(shape, overrun, g, &passes[a], &passes[b]);
            crate::chains::chains(&group, |k| passes[k].c, |k| passes[k].interval, steps_to)
                .into_iter()
                .map(move |chain| (chain, dir))
        })
        .collect()
}

/// Sub-paths split where a pass is entered by an air move (a step there could not be
/// tracked, or it works in another branch).
fn split_groups(probed: &ProbedRegion, air: &AirMoves, groups: Groups) -> Groups {
    groups
        .into_iter()
        .flat_map(|(group, dir)| {
            let mut pieces: Groups = Vec::new();
            for k in group {
                match pieces.last_mut() {
                    Some((piece, _))
                        if !air.starts_sub_path(k) && probed.branch_of(k).is_none() =>
                    {
                        piece.push(k)
                    }
                    _ => pieces.push((vec![k], dir)),
                }
            }
            pieces
        })
        .collect()
}

/// What a sub-path no air move reaches leaves out: each of its passes' workable stretch.
fn dropped_passes<'a>(
    probed: &'a ProbedRegion,
    passes: &'a [Pass],
    group: &'a [usize],
    why: &'a str,
) -> impl Iterator<Item = Uncovered> + 'a {
    let r = probed.geometry.r;
    group.iter().filter_map(move |&k| {
        let (a0, a1) = passes[k].interval?;
        let (a_lo, a_hi) = passes[k].range;
        let extent = (a1 - a0 + 2.0 * r).min(a_hi - a_lo + 2.0 * r);
        Some(Uncovered {
            pass: k,
            from_uv: probed.uv(passes[k].c, a0).into(),
            to_uv: probed.uv(passes[k].c, a1).into(),
            area_m2: extent * probed.band(k),
            reason: Exclusion::NoSafeTransfer,
            detail: Some(why.to_string()),
            polygon_uv: Vec::new(),
        })
    })
}

/// One sub-path to lay out: its index, passes in travel order, step direction and name.
struct SubPath<'a> {
    index: usize,
    passes: &'a [usize],
    dir: f64,
    name: String,
}

/// The legs laid out so far over the probed passes, the sub-paths they make, and where the
/// path starts.
struct Layout<'a> {
    probed: &'a ProbedRegion,
    air: &'a AirMoves,
    passes: &'a [Pass],
    legs: Vec<Leg>,
    sub_paths: Vec<SubPathInfo>,
    /// The path's first point and the reference posture of its branch.
    start: Option<(Vector2<f64>, JointVector)>,
    /// Passes entered by a diagonal step.
    diagonal_steps: Vec<usize>,
}

impl Layout<'_> {
    /// How many steps of a zigzag over `passes` (its first running up if `first_up`) make
    /// the disc reverse along a pass: neighbours ending at different heights where no
    /// diagonal step can join them.
    fn reversal_count(&self, problem: &Problem, passes: &[usize], first_up: bool) -> usize {
        let (mut up, mut prev, mut count): (bool, Option<(f64, f64)>, usize) = (first_up, None, 0);
        for &k in passes {
            let p = &self.passes[k];
            let Some((a0, a1)) = p.interval else { continue };
            let (from, to) = if up { (a0, a1) } else { (a1, a0) };
            if let Some((pc, pa)) = prev {
                let level = (pa - from).abs() <= 1e-9;
                if !level && !self.diagonal_step(problem, k, (pc, pa), (p.c, from), to - from) {
                    count += 1;
                }
            }
            prev = Some((p.c, to));
            up = !up;
        }
        count
    }

    /// Whether the step from the finished pass's end `(pc, pa)` to pass `k`'s start
    /// `(c, a)` (step and stroke coordinates) runs straight between them: only where the
    /// corners are blended (the straight-across step would make a reversal there, a stop in
    /// contact), the ends differ along the stroke axis, both its corners can be blended (the
    /// finished pass ran the other way from `next`, the next stroke's length along the
    /// stroke axis), the diagonal has not failed before, and the disc stays in the region
    /// along it.
    fn diagonal_step(
        &self,
        problem: &Problem,
        k: usize,
        (pc, pa): (f64, f64),
        (c, a): (f64, f64),
        next: f64,
    ) -> bool {
        if !problem.blended() || (a - pa).abs() <= 1e-9 || self.air.retraces.contains(&k) {
            return false;
        }
        let diagonal = [c - pc, a - pa];
        let turns = crate::corners::blendable([0.0, -next.signum()], diagonal)
            && (next.abs() <= 1e-9 || crate::corners::blendable(diagonal, [0.0, next]));
        if !turns {
            return false;
        }
        let (probed, region) = (self.probed, &problem.region);
        match &region.shape {
            None => true,
            Some(shape) => shape.segment_clear(
                &probed.uv(pc, pa),
                &probed.uv(c, a),
                probed.geometry.r,
                &region.overrun_m,
            ),
        }
    }

    /// Adds sub-path `sp`: reached by an air move from the end of the last one (if any),
    /// then its passes as strokes joined by steps.
    fn add(
        &mut self,
        model: &Model,
        problem: &Problem,
        ws: &mut KinState,
        sp: SubPath,
    ) -> Result<(), PathError> {
        let (probed, air, g) = (self.probed, self.air, sp.index);
        let point = |c: f64, a: f64| problem.site.surface.point(&probed.uv(c, a));
        // A leg of this sub-path running along (a stroke) or onto (a step) a pass.
        let pass_leg = |(start, end, kind): (Vector3<f64>, Vector3<f64>, LegKind), pass| Leg {
            pass: Some(pass),
            ..Leg::new(start, end, kind, g)
        };
        let key = sp.passes[0];
        let own_branch = air.branch_of(key).or(probed.branch_of(key));
        let reference = own_branch.unwrap_or(probed.reference);
        let first_leg = self.legs.len();
        // Where corners blend, the zigzag starts down if that makes fewer reversals (stops).
        let mut up = !(problem.blended()
            && self.reversal_count(problem, sp.passes, false)
                < self.reversal_count(problem, sp.passes, true));
        let mut prev_end: Option<(f64, f64)> = None;
        let mut prev_pass = 0;
        for &k in sp.passes {
            let p = &self.passes[k];
            let Some((a0, a1)) = p.interval else { continue };
            let (from, to) = if up { (a0, a1) } else { (a1, a0) };
            let s = point(p.c, from);
            let e = point(p.c, to);
            if self.start.is_none() {
                self.start = Some((probed.uv(p.c, from), reference));
            }
            match prev_end {
                Some((pc, pa))
                    if self.diagonal_step(problem, k, (pc, pa), (p.c, from), to - from) =>
                {
                    // Blended corners: straight from the finished pass's end to the next
                    // one's start, so that the disc turns less than half round at both
                    // ends and need not stop (spec §7c).
                    self.legs
                        .push(pass_leg((point(pc, pa), s, LegKind::Step), k));
                    self.diagonal_steps.push(k);
                }
                Some((pc, pa)) => {
                    // Step straight across at a height both passes can work at: retrace
                    // along the finished pass if the next one does not reach as far, and
                    // start the next pass with a short stroke to its own end if it reaches
                    // further. (A diagonal step could cut through unworkable ground; with
                    // stops at the corners these reversals cost nothing more.)
                    let a_step = if up { pa.max(from) } else { pa.min(from) };
                    if (a_step - pa).abs() > 1e-9 {
                        let stroke = (point(pc, pa), point(pc, a_step), LegKind::Stroke);
                        self.legs.push(pass_leg(stroke, prev_pass));
                    }
                    let step = (point(pc, a_step), point(p.c, a_step), LegKind::Step);
                    self.legs.push(pass_leg(step, k));
                    if (a_step - from).abs() > 1e-9 {
                        self.legs
                            .push(pass_leg((point(p.c, a_step), s, LegKind::Stroke), k));
                    }
                }
                None => {
                    if let Some(last) = self.legs.last().map(|l: &Leg| l.end) {
                        let to = AirMoveTo {
                            first_pass: key,
                            sub_path: g,
                            reference,
                            from: last,
                            to: s,
                        };
                        self.legs.extend(air_move(model, problem, ws, air, &to)?);
                    }
                }
            }
            if (e - s).norm() > 1e-9 {
                self.legs.push(pass_leg((s, e, LegKind::Stroke), k));
            }
            prev_end = Some((p.c, to));
            prev_pass = k;
            up = !up;
        }
        if own_branch.is_some() {
            for leg in &mut self.legs[first_leg..] {
                leg.reference = own_branch;
            }
        }
        self.sub_paths.push(SubPathInfo {
            name: sp.name,
            step_direction: sp.dir,
            passes: sp.passes.to_vec(),
        });
        Ok(())
    }
}

/// An air move to lay out: from the end of the last sub-path to the start of sub-path
/// `sub_path` (whose first pass is `first_pass`), arriving in the branch of `reference`.
struct AirMoveTo {
    first_pass: usize,
    sub_path: usize,
    reference: JointVector,
    from: Vector3<f64>,
    to: Vector3<f64>,
}

/// The legs of an air move at the stage `air` gives it: retract, transfer in joint space
/// (through a via posture at the later stages) to the retracted start in the reference
/// branch, approach.
fn air_move(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    air: &AirMoves,
    to: &AirMoveTo,
) -> Result<Vec<Leg>, PathError> {
    let (g, reference) = (to.sub_path, &to.reference);
    let normal = problem.site.surface.normal.into_inner();
    let stage = air.stage(to.first_pass);
    let lift = normal * (AirMoves::base_lift(&problem.limits) + stage.extra_lift_m);
    let (a, b) = (to.from + lift, to.to + lift);
    let no_posture = |at: &Vector3<f64>| PathError::NoTransfer {
        first_pass: to.first_pass,
        at: (*at).into(),
    };
    let mut legs = vec![Leg::new(to.from, a, LegKind::Air, g)];
    let via = stage.via_m;
    if via > 0.0 {
        let m = (a + b) / 2.0 + normal * via;
        let q_m = crate::probe::air_posture(model, problem, ws, &m, reference)
            .ok_or_else(|| no_posture(&m))?;
        legs.push(Leg {
            joint_target: Some(q_m),
            ..Leg::new(a, m, LegKind::Transfer, g)
        });
    }
    let from = legs.last().map_or(a, |l: &Leg| l.end);
    let target = crate::probe::air_posture(model, problem, ws, &b, reference)
        .ok_or_else(|| no_posture(&b))?;
    legs.push(Leg {
        joint_target: Some(target),
        ..Leg::new(from, b, LegKind::Transfer, g)
    });
    legs.push(Leg::new(b, to.to, LegKind::Air, g));
    Ok(legs)
}

/// Whether the zigzag may step from pass `a` to pass `b` (neighbouring columns): their
/// workable intervals overlap, and the disc stays in the region on the step at either end
/// of the overlap (where the step runs depends on the zigzag's direction).
fn step_inside(
    shape: &RegionShape,
    overrun: &[f64; 4],
    g: &PassGeometry,
    a: &Pass,
    b: &Pass,
) -> bool {
    let (Some((a0, a1)), Some((b0, b1))) = (a.interval, b.interval) else {
        return false;
    };
    let (lo, hi) = (a0.max(b0), a1.min(b1));
    if hi < lo {
        return false;
    }
    let uv = |c: f64, s: f64| g.step_axis * c + g.stroke_axis * s;
    [lo, hi].iter().all(|&s| {
        let (p, q) = (uv(a.c, s), uv(b.c, s));
        shape.segment_clear(&p, &q, g.r, overrun)
    })
}
