//! Coverage path (thesis §5.7, A.1–A.2): boustrophedon passes over the region, clipped to
//! where the unit is statically stable and can grind, split into sub-paths whose lateral
//! steps only move in directions the dynamic stability allows, joined by air moves.
//!
//! The stage's values live here: the probed region ([`crate::probing`]), the path laid over
//! it ([`crate::path_layout`]) and the air moves and cuts the retries ([`crate::retry`]) add
//! to it.

use kinematics::JointVector;
use nalgebra::{Vector2, Vector3};

use crate::settings::Limits;

/// Height of air moves above the surface (m), at least: retract and approach go this far
/// along the normal, or [`AIR_MARGIN_M`] beyond the scenario's clearance if that is more.
const AIR_CLEARANCE_M: f64 = 0.03;
/// How much further than the clearance a retract goes (m): the transfer that follows bends
/// the tool's path, and the clearance must hold over the swept motion too.
const AIR_MARGIN_M: f64 = 0.01;
pub(crate) use plan_format::SubPathInfo;
/// Spacing of the stability probes along each pass (m).
pub use plan_format::{LegKind, Uncovered};

pub(crate) const PROBE_SPACING_M: f64 = 0.02;

/// How the air moves between sub-paths are laid out: a transfer that came too close to a
/// surface is tried again retracted further and through a via posture further out (the
/// stages of `AIR_STAGES`), and a sub-path no stage reaches safely is left out.
#[derive(Debug, Clone, Default)]
pub struct AirMoves {
    /// (sub-path, stage): the air move to that sub-path uses `AIR_STAGES[stage]`. A sub-path
    /// is named by its first pass here (splits renumber the sub-paths, not their passes).
    pub(crate) stage: Vec<(usize, usize)>,
    /// (sub-path, why): sub-paths no air move can reach safely.
    pub(crate) dropped: Vec<(usize, String)>,
    /// Passes shortened where the joint path could not follow them (in order).
    pub(crate) cuts: Vec<PassCut>,
    /// Passes entered by an air move instead of a step (the step there could not be
    /// tracked): each starts a new sub-path.
    pub(crate) splits: Vec<usize>,
    /// Passes whose split found no safe air move: their step is cut back instead.
    pub(crate) unsplittable: Vec<usize>,
    /// Passes whose diagonal step could not be tracked or timed: entered straight across
    /// instead, with a reversal on the pass before or after.
    pub(crate) retraces: Vec<usize>,
    /// (pass, posture): the sub-path starting at that pass (entered by an air move) works in
    /// the branch of that reference posture instead of the path's; tried where the joint
    /// path could not follow the pass in the branch it came in with.
    pub(crate) branches: Vec<(usize, JointVector)>,
}

/// A pass shortened after tracking failed on it: what is left of its interval along the
/// stroke axis (`None`: nothing), and the stretch given up.
#[derive(Debug, Clone)]
pub(crate) struct PassCut {
    pub(crate) pass: usize,
    pub(crate) keep: Option<(f64, f64)>,
    pub(crate) lost: Uncovered,
}

/// An air move's shape: extra retract distance beyond [`AirMoves::base_lift`] (m), and the
/// stand-off of the transfer's via posture beyond the retract height, above the middle of
/// the transfer's ends (m; 0: straight in joint space, no via).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AirStage {
    pub(crate) extra_lift_m: f64,
    pub(crate) via_m: f64,
}

/// The stages tried in turn for a transfer that fails.
pub(crate) const AIR_STAGES: [AirStage; 6] = [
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
    pub(crate) fn base_lift(limits: &Limits) -> f64 {
        AIR_CLEARANCE_M.max(limits.clearance_m + AIR_MARGIN_M)
    }

    /// The stage index of the air move to sub-path `g`.
    fn stage_of(&self, g: usize) -> usize {
        self.stage
            .iter()
            .rev()
            .find(|(k, _)| *k == g)
            .map_or(0, |(_, s)| *s)
    }

    /// The stage of the air move to sub-path `g`.
    pub(crate) fn stage(&self, g: usize) -> AirStage {
        AIR_STAGES[self.stage_of(g).min(AIR_STAGES.len() - 1)]
    }

    /// The reference posture of the sub-path starting at pass `k`, where it has its own.
    pub(crate) fn branch_of(&self, k: usize) -> Option<JointVector> {
        self.branches.iter().find(|(p, _)| *p == k).map(|(_, q)| *q)
    }

    /// Moves the air move to the sub-path starting at pass `g` to its next stage, or, past the last,
    /// that sub-path left out with `why`.
    /// A sub-path that only a split made is not dropped: the split is undone, and the step it
    /// replaced is cut back instead (the next failure of that step does it).
    pub(crate) fn escalate(&mut self, g: usize, why: String) {
        let next = self.stage_of(g) + 1;
        if next < AIR_STAGES.len() {
            self.stage.push((g, next));
        } else if self.branch_of(g).is_some() {
            // No air move reaches the branch tried for it: back to the path's (the next failure
            // there tries the next branch).
            self.branches.retain(|(k, _)| *k != g);
            self.stage.retain(|(k, _)| *k != g);
        } else if let Some(i) = self.splits.iter().position(|&p| p == g) {
            self.splits.remove(i);
            self.unsplittable.push(g);
            self.stage.retain(|(k, _)| *k != g);
        } else {
            self.dropped.push((g, why));
        }
    }

    /// True when pass `k` starts a sub-path of its own (entered by an air move).
    pub(crate) fn starts_sub_path(&self, k: usize) -> bool {
        self.splits.contains(&k) || self.branch_of(k).is_some()
    }
}

/// One leg of the path, travelled from rest to rest: a straight line, or for a `Grind` leg a
/// sub-path's strokes and steps joined by blends (its `pieces`), so that the tool stops only
/// where it lands and lifts off.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// Where the tool starts (m, world frame).
    pub start: Vector3<f64>,
    /// Where the tool ends (m, world frame).
    pub end: Vector3<f64>,
    /// What the leg does: grind a pass, step to the next, or move through the air.
    pub kind: LegKind,
    /// The sub-path the leg belongs to (an index into the plan's sub-paths).
    pub sub_path: usize,
    /// Joint configuration at the end of a `Transfer` leg.
    pub joint_target: Option<JointVector>,
    /// The pass a stroke runs along, or a step leads to (a grind leg's first piece's).
    pub pass: Option<usize>,
    /// The posture the tracker pulls the redundancy towards on this leg, where its sub-path
    /// works in another branch than the path's reference (see `AirMoves::branches`).
    pub reference: Option<JointVector>,
    /// A `Grind` leg's pieces in order (empty for a straight leg).
    pub pieces: Vec<Piece>,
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
            pieces: Vec::new(),
        }
    }

    pub(crate) fn contact(&self) -> bool {
        self.kind.contact()
    }

    /// Where the leg's blends start and end (m from its start).
    pub(crate) fn blend_spans(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.pieces
            .iter()
            .filter(|p| p.kind == LegKind::Blend)
            .map(|p| (p.s0, p.s0 + p.length()))
    }

    /// Tool travel along the leg (m).
    pub(crate) fn length(&self) -> f64 {
        match self.pieces.last() {
            Some(p) => p.s0 + p.length(),
            None => (self.end - self.start).norm(),
        }
    }

    /// The tool's position at arc length `s` from the leg's start, and the direction of
    /// motion there: unit on a blend, the leg's `end − start` on a straight leg or piece
    /// (what the wrench and the tracker take, normalised by them).
    pub(crate) fn at(&self, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        if self.pieces.is_empty() {
            let len = self.length();
            let t = (self.end - self.start) / len;
            return (self.start + t * s, self.end - self.start);
        }
        let k = self.pieces.partition_point(|p| p.s0 <= s).max(1) - 1;
        let p = &self.pieces[k];
        p.at(s - p.s0)
    }

    /// The piece at arc length `s` from the leg's start (a grind leg's), as a leg of its own.
    pub(crate) fn piece_leg(&self, s: f64) -> Option<Leg> {
        let k = self.pieces.partition_point(|p| p.s0 <= s).max(1) - 1;
        let p = self.pieces.get(k)?;
        let (start, end) = (p.at(0.0).0, p.at(p.length()).0);
        Some(Leg {
            pass: p.pass,
            pieces: Vec::new(),
            ..Leg::new(start, end, p.kind, self.sub_path)
        })
    }
}

/// A piece of a grinding leg: a stroke or a step along a line, or a blend round a corner.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// `Stroke`, `Step` or `Blend`.
    pub kind: LegKind,
    /// The pass a stroke runs along, a step leads to, or a blend's stroke's.
    pub pass: Option<usize>,
    /// Arc length from the leg's start where it begins (m).
    pub(crate) s0: f64,
    pub(crate) shape: PieceShape,
}

/// A piece's geometry.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum PieceShape {
    Line {
        start: Vector3<f64>,
        end: Vector3<f64>,
    },
    Blend(Box<crate::blend::Blend>),
}

impl Piece {
    pub(crate) fn length(&self) -> f64 {
        match &self.shape {
            PieceShape::Line { start, end } => (end - start).norm(),
            PieceShape::Blend(b) => b.length(),
        }
    }

    /// Position and direction of motion at arc length `s` into the piece.
    pub(crate) fn at(&self, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        match &self.shape {
            PieceShape::Line { start, end } => {
                let d = end - start;
                (start + d * (s / d.norm()), d)
            }
            PieceShape::Blend(b) => b.at(s),
        }
    }
}

/// The tool's path over the region: its legs in order, with what the layout decided.
pub struct CoveragePath {
    /// The legs, in the order the tool travels them.
    pub legs: Vec<Leg>,
    /// The first pass of each sub-path a leg's `sub_path` indexes (dropped ones included),
    /// which names it in [`AirMoves`].
    pub(crate) first_pass: Vec<usize>,
    pub(crate) sub_paths: Vec<SubPathInfo>,
    pub(crate) uncovered: Vec<Uncovered>,
    /// Region area the disc centre path is meant to cover (m²).
    pub(crate) region_area_m2: f64,
    /// What the split logic decided, for the summary.
    pub(crate) split_note: String,
    /// Passes entered by a diagonal step (blended corners where neighbouring passes end at
    /// different heights).
    pub(crate) diagonal_steps: Vec<usize>,
    /// With blended corners, the passes entered where the disc would still stop in contact
    /// (a reversal, a corner too sharp or between legs too short to blend): each is to be
    /// entered by an air move instead.
    pub(crate) contact_stops: Vec<usize>,
    /// IK seed at the path's first point.
    pub start_q: JointVector,
    /// Posture the redundancy is pulled towards all along.
    pub reference_q: JointVector,
}

/// Failure to build any path.
#[derive(Debug, thiserror::Error)]
pub enum PathError {
    /// The probes found no pass of the region workable: why.
    #[error("no part of the region can be ground: {0}")]
    NothingWorkable(String),
    /// No air move reaches a sub-path's start without a collision.
    #[error("no collision-free posture for the air move to the sub-path starting at pass {first_pass} at {at:?}")]
    NoTransfer {
        /// The sub-path's first pass.
        first_pass: usize,
        /// Where the sub-path starts (m, world frame).
        at: [f64; 3],
    },
}

#[derive(Debug, Clone)]
pub(crate) struct Pass {
    /// Coordinate along the step axis.
    pub(crate) c: f64,
    /// The stretch of the pass line probed, along the stroke axis: the region's (a polygon
    /// region's line can have several, each its own pass).
    pub(crate) range: (f64, f64),
    /// Workable interval along the stroke axis, if any.
    pub(crate) interval: Option<(f64, f64)>,
    pub(crate) step_plus: bool,
    pub(crate) step_minus: bool,
}

/// The region's passes as probed: where each is workable, its allowed step directions and
/// what is left out. The expensive part of the coverage path, done once per plan.
pub struct ProbedRegion {
    pub(crate) passes: Vec<Pass>,
    pub(crate) uncovered: Vec<Uncovered>,
    pub(crate) geometry: PassGeometry,
    /// The strip of region (along the step axis) each pass is responsible for.
    pub(crate) bands: Vec<(f64, f64)>,
    pub(crate) reference: JointVector,
    /// (pass, posture): passes workable further in another branch than the reference's.
    pub(crate) branches: Vec<(usize, JointVector)>,
}

impl ProbedRegion {
    /// The pass `k`'s coordinate along the step axis and its interval along the stroke axis.
    pub(crate) fn pass(&self, k: usize) -> (f64, Option<(f64, f64)>) {
        (self.passes[k].c, self.passes[k].interval)
    }

    /// Surface coordinates of (step coordinate `c`, stroke coordinate `a`).
    pub(crate) fn uv(&self, c: f64, a: f64) -> Vector2<f64> {
        self.geometry.step_axis * c + self.geometry.stroke_axis * a
    }

    /// Stroke coordinate of surface point `uv`.
    pub(crate) fn stroke_coordinate(&self, uv: &Vector2<f64>) -> f64 {
        uv.dot(&self.geometry.stroke_axis)
    }

    /// The path's reference posture: best-conditioned at the region's centre.
    pub(crate) fn reference_q(&self) -> JointVector {
        self.reference
    }

    /// The reference posture of pass `k`'s branch where probing found it workable further
    /// in another than the path's.
    pub(crate) fn branch_of(&self, k: usize) -> Option<JointVector> {
        self.branches.iter().find(|(p, _)| *p == k).map(|(_, q)| *q)
    }

    pub(crate) fn band(&self, k: usize) -> f64 {
        self.bands[k].1 - self.bands[k].0
    }

    /// The pass whose strip holds surface point `uv` (the nearest at the region's sides),
    /// of a strip's several passes the one whose stretch is nearest.
    pub(crate) fn pass_at(&self, uv: &Vector2<f64>) -> usize {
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
}

/// The region's pass axes.
pub(crate) struct PassGeometry {
    pub(crate) stroke_axis: Vector2<f64>,
    pub(crate) step_axis: Vector2<f64>,
    /// Disc radius.
    pub(crate) r: f64,
    /// Tool acceleration of the direction rules.
    pub(crate) accel: f64,
}

/// One pass to probe: a stretch of the pass line of column `column` at step coordinate `c`.
pub(crate) struct Lane {
    pub(crate) column: usize,
    /// Width of the region strip the pass covers (m).
    pub(crate) width: f64,
    pub(crate) c: f64,
    pub(crate) range: (f64, f64),
    pub(crate) n_probe: usize,
}

impl Lane {
    pub(crate) fn new(column: usize, c: f64, range: (f64, f64), width: f64) -> Lane {
        let n_probe = (((range.1 - range.0) / PROBE_SPACING_M).ceil() as usize).max(1);
        Lane {
            column,
            width,
            c,
            range,
            n_probe,
        }
    }
}
