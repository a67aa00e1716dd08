//! Coverage path (thesis §5.7, A.1–A.2): boustrophedon passes over the region, clipped to
//! where the unit is statically stable and can grind, split into sub-paths whose lateral
//! steps only move in directions the dynamic stability allows, joined by air moves.

use kinematics::{JointVector, KinState};
use nalgebra::{Vector2, Vector3};

use crate::model::Model;
use crate::probe::{
    direction_allowed, probe_static, reference_posture, Exclusion, MAX_JOINT_RATE_PER_M,
};
use crate::problem::Problem;
use crate::scenario::{Limits, Split, Stroke};

/// Height of air moves above the surface (m), at least: retract and approach go this far
/// along the normal, or [`AIR_MARGIN_M`] beyond the scenario's clearance if that is more.
pub const AIR_CLEARANCE_M: f64 = 0.03;
/// How much further than the clearance a retract goes (m): the transfer that follows bends
/// the tool's path, and the clearance must hold over the swept motion too.
pub const AIR_MARGIN_M: f64 = 0.01;
/// Spacing of the stability probes along each pass (m).
pub use plan_format::{LegKind, SubPathInfo, Uncovered};

pub const PROBE_SPACING_M: f64 = 0.02;

/// How the air moves between sub-paths are laid out: a transfer that came too close to a
/// surface is tried again retracted further and through a via posture further out (the
/// stages of [`AIR_STAGES`]), and a sub-path no stage reaches safely is left out.
#[derive(Debug, Clone, Default)]
pub struct AirMoves {
    /// (sub-path, stage): the air move to that sub-path uses `AIR_STAGES[stage]`. A sub-path
    /// is named by its first pass here (splits renumber the sub-paths, not their passes).
    pub stage: Vec<(usize, usize)>,
    /// (sub-path, why): sub-paths no air move can reach safely.
    pub dropped: Vec<(usize, String)>,
    /// Passes shortened where the joint path could not follow them (in order).
    pub cuts: Vec<PassCut>,
    /// Passes entered by an air move instead of a step (the step there could not be
    /// tracked): each starts a new sub-path.
    pub splits: Vec<usize>,
    /// Passes whose split found no safe air move: their step is cut back instead.
    pub unsplittable: Vec<usize>,
    /// (pass, posture): the sub-path starting at that pass (entered by an air move) works in
    /// the branch of that reference posture instead of the path's; tried where the joint
    /// path could not follow the pass in the branch it came in with.
    pub branches: Vec<(usize, JointVector)>,
}

/// A pass shortened after tracking failed on it: what is left of its interval along the
/// stroke axis (`None`: nothing), and the stretch given up.
#[derive(Debug, Clone)]
pub struct PassCut {
    pub pass: usize,
    pub keep: Option<(f64, f64)>,
    pub lost: Uncovered,
}

/// An air move's shape: extra retract distance beyond [`AirMoves::base_lift`] (m), and the
/// stand-off of the transfer's via posture beyond the retract height, above the middle of
/// the transfer's ends (m; 0: straight in joint space, no via).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirStage {
    pub extra_lift_m: f64,
    pub via_m: f64,
}

/// The stages tried in turn for a transfer that fails.
pub const AIR_STAGES: [AirStage; 6] = [
    AirStage {
        extra_lift_m: 0.0,
        via_m: 0.0,
    },
    AirStage {
        extra_lift_m: 0.0,
        via_m: 0.05,
    },
    AirStage {
        extra_lift_m: 0.02,
        via_m: 0.05,
    },
    AirStage {
        extra_lift_m: 0.04,
        via_m: 0.1,
    },
    AirStage {
        extra_lift_m: 0.08,
        via_m: 0.2,
    },
    AirStage {
        extra_lift_m: 0.15,
        via_m: 0.35,
    },
];

impl AirMoves {
    /// Retract distance of the first stage (m).
    pub fn base_lift(limits: &Limits) -> f64 {
        AIR_CLEARANCE_M.max(limits.clearance_m + AIR_MARGIN_M)
    }

    /// The stage index of the air move to sub-path `g`.
    pub fn stage_of(&self, g: usize) -> usize {
        self.stage
            .iter()
            .rev()
            .find(|(k, _)| *k == g)
            .map_or(0, |(_, s)| *s)
    }

    /// The stage of the air move to sub-path `g`.
    pub fn stage(&self, g: usize) -> AirStage {
        AIR_STAGES[self.stage_of(g).min(AIR_STAGES.len() - 1)]
    }

    /// The reference posture of the sub-path starting at pass `k`, where it has its own.
    pub fn branch_of(&self, k: usize) -> Option<JointVector> {
        self.branches.iter().find(|(p, _)| *p == k).map(|(_, q)| *q)
    }

    /// True when pass `k` starts a sub-path of its own (entered by an air move).
    fn starts_sub_path(&self, k: usize) -> bool {
        self.splits.contains(&k) || self.branch_of(k).is_some()
    }
}

/// One straight piece of the path, travelled from rest to rest (the path's direction is
/// discontinuous at its ends, so the tool stops there).
#[derive(Debug, Clone, Copy)]
pub struct Leg {
    pub start: Vector3<f64>,
    pub end: Vector3<f64>,
    pub kind: LegKind,
    pub sub_path: usize,
    /// Joint configuration at the end of a `Transfer` leg.
    pub joint_target: Option<JointVector>,
    /// The pass a stroke runs along, or a step leads to.
    pub pass: Option<usize>,
    /// The posture the tracker pulls the redundancy towards on this leg, where its sub-path
    /// works in another branch than the path's reference (see [`AirMoves::branches`]).
    pub reference: Option<JointVector>,
}

impl Leg {
    pub(crate) fn new(
        start: Vector3<f64>,
        end: Vector3<f64>,
        kind: LegKind,
        sub_path: usize,
    ) -> Self {
        Leg {
            start,
            end,
            kind,
            sub_path,
            joint_target: None,
            pass: None,
            reference: None,
        }
    }

    fn on_pass(self, pass: usize) -> Self {
        Leg {
            pass: Some(pass),
            ..self
        }
    }
    pub fn contact(&self) -> bool {
        matches!(self.kind, LegKind::Stroke | LegKind::Step)
    }
    pub fn length(&self) -> f64 {
        (self.end - self.start).norm()
    }
}

pub struct CoveragePath {
    pub legs: Vec<Leg>,
    /// The first pass of each sub-path a leg's `sub_path` indexes (dropped ones included),
    /// which names it in [`AirMoves`].
    pub first_pass: Vec<usize>,
    pub sub_paths: Vec<SubPathInfo>,
    pub uncovered: Vec<Uncovered>,
    /// Region area the disc centre path is meant to cover (m²).
    pub region_area_m2: f64,
    /// What the split logic decided, for the summary.
    pub split_note: String,
    /// IK seed at the path's first point.
    pub start_q: JointVector,
    /// Posture the redundancy is pulled towards all along.
    pub reference_q: JointVector,
}

/// Failure to build any path.
#[derive(Debug, thiserror::Error)]
pub enum PathError {
    #[error("no part of the region can be ground: {0}")]
    NothingWorkable(String),
    #[error("no collision-free posture for the air move to the sub-path starting at pass {first_pass} at {at:?}")]
    NoTransfer { first_pass: usize, at: [f64; 3] },
}

#[derive(Debug, Clone)]
struct Pass {
    /// Coordinate along the step axis.
    c: f64,
    /// The stretch of the pass line probed, along the stroke axis: the region's (a polygon
    /// region's line can have several, each its own pass).
    range: (f64, f64),
    /// Workable interval along the stroke axis, if any.
    interval: Option<(f64, f64)>,
    step_plus: bool,
    step_minus: bool,
}

/// Builds the coverage path of a scenario.
pub fn coverage_path(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    air: &AirMoves,
) -> Result<CoveragePath, PathError> {
    let probed = probe_region(model, problem, ws);
    build_path(model, problem, ws, &probed, air)
}

/// The region's passes as probed: where each is workable, its allowed step directions and
/// what is left out. The expensive part of [`coverage_path`], done once per plan.
pub struct ProbedRegion {
    passes: Vec<Pass>,
    uncovered: Vec<Uncovered>,
    geometry: PassGeometry,
    /// The strip of region (along the step axis) each pass is responsible for.
    bands: Vec<(f64, f64)>,
    reference: JointVector,
    /// (pass, posture): passes workable further in another branch than the reference's.
    branches: Vec<(usize, JointVector)>,
}

impl ProbedRegion {
    /// The pass `k`'s coordinate along the step axis and its interval along the stroke axis.
    pub fn pass(&self, k: usize) -> (f64, Option<(f64, f64)>) {
        (self.passes[k].c, self.passes[k].interval)
    }

    /// Surface coordinates of (step coordinate `c`, stroke coordinate `a`).
    pub fn uv(&self, c: f64, a: f64) -> Vector2<f64> {
        self.geometry.step_axis * c + self.geometry.stroke_axis * a
    }

    /// Stroke coordinate of surface point `uv`.
    pub fn stroke_coordinate(&self, uv: &Vector2<f64>) -> f64 {
        uv.dot(&self.geometry.stroke_axis)
    }

    /// The path's reference posture: best-conditioned at the region's centre.
    pub fn reference_q(&self) -> JointVector {
        self.reference
    }

    /// The reference posture of pass `k`'s branch where probing found it workable further
    /// in another than the path's.
    pub fn branch_of(&self, k: usize) -> Option<JointVector> {
        self.branches.iter().find(|(p, _)| *p == k).map(|(_, q)| *q)
    }

    pub fn band(&self, k: usize) -> f64 {
        self.bands[k].1 - self.bands[k].0
    }

    /// The pass whose strip holds surface point `uv` (the nearest at the region's sides),
    /// of a strip's several passes the one whose stretch is nearest.
    pub fn pass_at(&self, uv: &Vector2<f64>) -> usize {
        let c = uv.dot(&self.geometry.step_axis);
        let first = self
            .bands
            .iter()
            .position(|b| c < b.1)
            .unwrap_or(self.bands.len() - 1);
        let a = uv.dot(&self.geometry.stroke_axis);
        let off = |k: usize| {
            let (a0, a1) = self.passes[k].range;
            (a0 - a).max(a - a1).max(0.0)
        };
        (first..self.bands.len())
            .take_while(|&k| self.bands[k] == self.bands[first])
            .min_by(|&x, &y| off(x).total_cmp(&off(y)))
            .unwrap_or(first)
    }

    /// The region rectangle a left-out stretch of pass `k` between stroke coordinates `a0`
    /// and `a1` stands for: the pass's strip, from a probe spacing before the stretch to one
    /// after it (to the region's edge where the stretch reaches the pass's end).
    fn stretch_rect(&self, problem: &Problem, k: usize, a0: f64, a1: f64) -> [Vector2<f64>; 2] {
        let g = &self.geometry;
        let (lo, hi) = (problem.region.min, problem.region.max);
        let (s_lo, s_hi) = (lo.dot(&g.stroke_axis), hi.dot(&g.stroke_axis));
        let (mut b0, mut b1) = (a0.min(a1) - PROBE_SPACING_M, a0.max(a1) + PROBE_SPACING_M);
        // Reaching the pass's end: to the region's edge — a polygon's pass a disc radius
        // past its stretch (not across a keep-out to the pass's other stretch).
        let (r_lo, r_hi) = self.passes[k].range;
        let shaped = problem.region.shape.is_some();
        if b0 <= r_lo {
            b0 = if shaped && r_lo - g.r > s_lo + 1e-9 {
                r_lo - g.r
            } else {
                s_lo
            };
        }
        if b1 >= r_hi {
            b1 = if shaped && r_hi + g.r < s_hi - 1e-9 {
                r_hi + g.r
            } else {
                s_hi
            };
        }
        let (c0, c1) = self.bands[k];
        let corner = |c: f64, a: f64| g.step_axis * c + g.stroke_axis * a;
        let (p, q) = (corner(c0, b0.max(s_lo)), corner(c1, b1.min(s_hi)));
        [p.inf(&q), p.sup(&q)]
    }
}

/// Replaces the left-out entries of `cov` by what the disc's footprint along its contact legs
/// actually misses ([`crate::footprint`]): each entry keeps the misses in its stretch's
/// rectangle, and the rest of the misses are reported as [`Exclusion::DiscShape`].
pub fn account_footprint(problem: &Problem, probed: &ProbedRegion, cov: &mut CoveragePath) {
    let mut f = crate::footprint::Footprint::new(problem.region.min, problem.region.max);
    if let Some(shape) = &problem.region.shape {
        f.restrict_to(shape);
    }
    let r = problem.tool.disc_diameter_m / 2.0;
    for leg in cov.legs.iter().filter(|l| l.contact()) {
        let (a, b) = (
            problem.site.surface.coordinates(&leg.start),
            problem.site.surface.coordinates(&leg.end),
        );
        f.add_capsule(&a, &b, r);
    }
    let entries = cov
        .uncovered
        .drain(..)
        .map(|u| {
            let a = |uv: [f64; 2]| probed.stroke_coordinate(&Vector2::from(uv));
            let rect = probed.stretch_rect(problem, u.pass, a(u.from_uv), a(u.to_uv));
            (u, rect)
        })
        .collect();
    cov.uncovered = f.account(entries, |uv| probed.pass_at(uv));
}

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
        &model.robot,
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

/// The coverage path over a probed region, with the air moves and pass cuts of `air`.
pub fn build_path(
    model: &Model,
    problem: &Problem,
    ws: &mut KinState,
    probed: &ProbedRegion,
    air: &AirMoves,
) -> Result<CoveragePath, PathError> {
    let g = &probed.geometry;
    let (step_axis, r) = (g.step_axis, g.r);
    let (lo, hi) = (problem.region.min, problem.region.max);
    let band = |k: usize| probed.band(k);
    let uv = |c: f64, a: f64| probed.uv(c, a);
    let reference = probed.reference;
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

    // Direction rules → sub-paths (lists of pass indices in travel order).
    let centre_c = problem.site.robot_centre_uv().dot(&step_axis);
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
    let centre_out = |m: usize| -> Vec<(Vec<usize>, f64)> {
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
    let (groups, split_note) = match problem.split {
        Split::None => (
            vec![(workable.clone(), 1.0)],
            "split: none (one zigzag, steps along +)".to_string(),
        ),
        Split::CentreOut => (
            centre_out(nearest_centre),
            "split: centre-out at the robot's centre line".to_string(),
        ),
        Split::Auto if plus_all => (
            vec![(workable.clone(), 1.0)],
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
    };

    // A polygon's passes: chained where one steps to the next inside the region (each chain
    // a sub-path). Sub-paths split where a step could not be tracked.
    let groups: Vec<(Vec<usize>, f64)> = match &problem.region.shape {
        None => groups,
        Some(shape) => groups
            .into_iter()
            .flat_map(|(group, dir)| {
                let steps_to = |a: usize, b: usize| {
                    step_inside(shape, &problem.region.overrun_m, g, &passes[a], &passes[b])
                };
                crate::chains::chains(&group, |k| passes[k].c, |k| passes[k].interval, steps_to)
                    .into_iter()
                    .map(move |chain| (chain, dir))
            })
            .collect(),
    };
    let groups: Vec<(Vec<usize>, f64)> = groups
        .into_iter()
        .flat_map(|(group, dir)| {
            let mut pieces: Vec<(Vec<usize>, f64)> = Vec::new();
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
        .collect();

    // Legs.
    let point = |c: f64, a: f64| problem.site.surface.point(&uv(c, a));
    let mut legs = Vec::new();
    let mut sub_paths = Vec::new();
    let mut start_q = None;
    for (g, (group, dir)) in groups.iter().enumerate() {
        let key = group[0];
        if let Some((_, why)) = air.dropped.iter().find(|(k, _)| *k == key) {
            for &k in group {
                if let Some((a0, a1)) = passes[k].interval {
                    let (a_lo, a_hi) = passes[k].range;
                    let extent = (a1 - a0 + 2.0 * r).min(a_hi - a_lo + 2.0 * r);
                    uncovered.push(Uncovered {
                        pass: k,
                        from_uv: uv(passes[k].c, a0).into(),
                        to_uv: uv(passes[k].c, a1).into(),
                        area_m2: extent * band(k),
                        reason: Exclusion::NoSafeTransfer,
                        detail: Some(why.clone()),
                        polygon_uv: Vec::new(),
                    });
                }
            }
            continue;
        }
        let normal = problem.site.surface.normal.into_inner();
        let stage = air.stage(key);
        let own_branch = air.branch_of(key).or(probed.branch_of(key));
        let reference = own_branch.unwrap_or(reference);
        let first_leg = legs.len();
        let lift = normal * (AirMoves::base_lift(&problem.limits) + stage.extra_lift_m);
        let mut up = true;
        let mut prev_end: Option<(f64, f64)> = None;
        let mut prev_pass = 0;
        let name = if groups.len() == 1 {
            "SE".to_string()
        } else {
            format!("SE{}", g + 1)
        };
        for &k in group {
            let p = &passes[k];
            let Some((a0, a1)) = p.interval else { continue };
            let (from, to) = if up { (a0, a1) } else { (a1, a0) };
            let s = point(p.c, from);
            let e = point(p.c, to);
            if start_q.is_none() {
                // Start in the reference posture's branch, so that the joint path, pulled
                // towards the reference, stays on it.
                start_q = crate::probe::probe_static(
                    model,
                    problem,
                    ws,
                    &uv(p.c, from),
                    &reference,
                    &reference,
                    true,
                )
                .ok()
                .map(|pr| pr.q);
            }
            match prev_end {
                Some((pc, pa)) => {
                    // Step straight across at a height both passes can work at: retrace
                    // along the finished pass if the next one does not reach as far, and
                    // start the next pass with a short stroke to its own end if it reaches
                    // further. (A diagonal step could cut through unworkable ground.)
                    let a_step = if up { pa.max(from) } else { pa.min(from) };
                    if (a_step - pa).abs() > 1e-9 {
                        legs.push(
                            Leg::new(point(pc, pa), point(pc, a_step), LegKind::Stroke, g)
                                .on_pass(prev_pass),
                        );
                    }
                    legs.push(
                        Leg::new(point(pc, a_step), point(p.c, a_step), LegKind::Step, g)
                            .on_pass(k),
                    );
                    if (a_step - from).abs() > 1e-9 {
                        legs.push(Leg::new(point(p.c, a_step), s, LegKind::Stroke, g).on_pass(k));
                    }
                }
                None => {
                    if let Some(last) = legs.last().map(|l: &Leg| l.end) {
                        // Air move from the previous sub-path's end: retract, transfer in
                        // joint space to the retracted start (in the reference branch),
                        // approach.
                        let (a, b) = (last + lift, s + lift);
                        let no_posture = |at: &Vector3<f64>| PathError::NoTransfer {
                            first_pass: key,
                            at: (*at).into(),
                        };
                        legs.push(Leg::new(last, a, LegKind::Air, g));
                        let via = stage.via_m;
                        if via > 0.0 {
                            let m = (a + b) / 2.0 + normal * via;
                            let q_m = crate::probe::air_posture(model, problem, ws, &m, &reference)
                                .ok_or_else(|| no_posture(&m))?;
                            legs.push(Leg {
                                joint_target: Some(q_m),
                                ..Leg::new(a, m, LegKind::Transfer, g)
                            });
                        }
                        let from = legs.last().map_or(a, |l: &Leg| l.end);
                        let target = crate::probe::air_posture(model, problem, ws, &b, &reference)
                            .ok_or_else(|| no_posture(&b))?;
                        legs.push(Leg {
                            joint_target: Some(target),
                            ..Leg::new(from, b, LegKind::Transfer, g)
                        });
                        legs.push(Leg::new(b, s, LegKind::Air, g));
                    }
                }
            }
            if (e - s).norm() > 1e-9 {
                legs.push(Leg::new(s, e, LegKind::Stroke, g).on_pass(k));
            }
            prev_end = Some((p.c, to));
            prev_pass = k;
            up = !up;
        }
        if own_branch.is_some() {
            for leg in &mut legs[first_leg..] {
                leg.reference = own_branch;
            }
        }
        sub_paths.push(SubPathInfo {
            name,
            step_direction: *dir,
            passes: group.clone(),
        });
    }
    legs.retain(|l| l.kind == LegKind::Transfer || l.length() > 1e-9);
    if legs.is_empty() {
        let why: Vec<&str> = air.dropped.iter().map(|(_, w)| w.as_str()).collect();
        return Err(PathError::NothingWorkable(format!(
            "no sub-path can be reached safely: {}",
            why.join("; ")
        )));
    }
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
        start_q: start_q.unwrap_or(probed.reference),
        reference_q: probed.reference,
    })
}

/// Whether the zigzag may step from pass `a` to pass `b` (neighbouring columns): their
/// workable intervals overlap, and the disc stays in the region on the step at either end
/// of the overlap (where the step runs depends on the zigzag's direction).
fn step_inside(
    shape: &crate::region::RegionShape,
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

/// The region's pass axes.
struct PassGeometry {
    stroke_axis: Vector2<f64>,
    step_axis: Vector2<f64>,
    /// Disc radius.
    r: f64,
    /// Tool acceleration of the direction rules.
    accel: f64,
}

/// One pass to probe: a stretch of the pass line of column `column` at step coordinate `c`.
struct Lane {
    column: usize,
    c: f64,
    range: (f64, f64),
    n_probe: usize,
}

impl Lane {
    fn new(column: usize, c: f64, range: (f64, f64)) -> Lane {
        let n_probe = (((range.1 - range.0) / PROBE_SPACING_M).ceil() as usize).max(1);
        Lane {
            column,
            c,
            range,
            n_probe,
        }
    }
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
                + crate::constraints::GUARD_BAND_PERCENT
                + crate::constraints::STOP_EXTRA_PERCENT,
            crate::constraints::STOP_TORQUE_USE,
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
