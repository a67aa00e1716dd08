//! `verify`'s own clearance check (it shares no code with the planner's
//! [`the planner's clearance module`]): from the plan's room planes, disc and limits, at every sample, at
//! the interpolated instants, and over the swept motion between samples.
//!
//! Rules by leg kind: in contact the disc and grinder body may reach the contact tolerance
//! behind the worked surface, everything else stays in front of every plane; on air legs the
//! disc and grinder body likewise (the disc flat: no point more than the tolerance below its
//! face centre), everything else keeps `clearance_m` from every plane; on transfers
//! everything keeps `clearance_m`.

use kinematics::{JointVector, Part, Plane};

use crate::{Ctx, VerifyReport};
use plan_format::plan::{Plan, Sample};
use plan_format::LegKind;

pub(crate) struct ClearanceCheck {
    planes: Vec<Plane>,
    work: usize,
    clearance: f64,
    tolerance: f64,
    kinds: Vec<LegKind>,
    min_air: f64,
    /// Distances at the previous sample (per shape × plane), its leg and joints.
    prev: Option<(usize, Vec<f64>, JointVector)>,
    cur: Vec<f64>,
}

/// How close a shape may come to a plane: `None` for a sample-only contact rule.
fn keep(kind: LegKind, part: Part, on_work: bool, clearance: f64) -> Option<f64> {
    let tool = part == Part::Disc || part == Part::Tool;
    match kind {
        _ if part == Part::Base => None,
        LegKind::Air if tool && on_work => None,
        k if k.contact() && tool && on_work => None,
        LegKind::Stroke | LegKind::Step | LegKind::Grind | LegKind::Blend => Some(0.0),
        LegKind::Air | LegKind::Transfer => Some(clearance),
    }
}

impl ClearanceCheck {
    pub(crate) fn new(plan: &Plan, planes: Vec<Plane>) -> Self {
        ClearanceCheck {
            work: plan.room.work_plane,
            clearance: plan.limits.clearance_m,
            tolerance: plan.limits.contact_tolerance_m,
            kinds: plan.legs.iter().map(|l| l.kind).collect(),
            min_air: f64::INFINITY,
            prev: None,
            cur: Vec::new(),
            planes,
        }
    }

    pub(crate) fn min_air(&self) -> Option<f64> {
        self.min_air.is_finite().then_some(self.min_air)
    }

    /// Checks the pose in `c.ws` (after forward kinematics) for a sample or an instant of
    /// leg `leg`; distances into `self.cur`. Returns the first (kind of check, distance,
    /// required) broken.
    fn pose(&mut self, c: &Ctx, leg: usize) -> Option<(f64, f64)> {
        let model = &c.collision.as_ref()?.collision;
        let kind = *self.kinds.get(leg)?;
        let np = self.planes.len();
        self.cur.clear();
        self.cur.resize(model.shape_count() * np, f64::INFINITY);
        let face = c.ws.tool_pose(&c.robot).translation.vector;
        let mut broken = None;
        for k in 0..model.shape_count() {
            let part = model.part(k);
            if part == Part::Base {
                continue;
            }
            for (b, plane) in self.planes.iter().enumerate() {
                let d = model.plane_distance(&c.ws, k, plane, f64::INFINITY);
                self.cur[k * np + b] = d;
                let need = match keep(kind, part, b == self.work, self.clearance) {
                    Some(need) => {
                        if matches!(kind, LegKind::Air | LegKind::Transfer) {
                            self.min_air = self.min_air.min(d);
                        }
                        need
                    }
                    None if kind == LegKind::Air && part == Part::Disc => {
                        (plane.signed_distance(&face) - self.tolerance).max(-self.tolerance)
                    }
                    None => -self.tolerance,
                };
                if d < need && broken.is_none() {
                    broken = Some((d, need));
                }
            }
        }
        broken
    }

    /// At sample `i` (pose in `c.ws`), and, if `sweep`, over the swept motion from the
    /// previous sample of the same leg.
    pub(crate) fn at_sample(
        &mut self,
        rep: &mut VerifyReport,
        c: &Ctx,
        samples: &[Sample],
        i: usize,
        leg_start: usize,
        sweep: bool,
    ) {
        let s = &samples[i];
        if let Some((d, need)) = self.pose(c, s.leg) {
            rep.flag("surface-clearance", i, s.t, d, need);
        }
        let Some(model) = c.collision.as_ref().map(|d| &d.collision) else {
            return;
        };
        if !sweep {
            return;
        }
        let q = kinematics::joint_vector(&s.q);
        let np = self.planes.len();
        if let (Some((leg, prev, q0)), true) = (&self.prev, i > leg_start) {
            let kind = self.kinds[s.leg];
            if *leg == s.leg {
                let dq = (q - q0).abs();
                for k in 0..model.shape_count() {
                    let part = model.part(k);
                    let sweep = model.sweep_bound(&c.robot, &c.ws, k, &dq);
                    for b in 0..np {
                        let Some(need) = keep(kind, part, b == self.work, self.clearance) else {
                            continue;
                        };
                        let lower = 0.5 * (prev[k * np + b] + self.cur[k * np + b] - sweep);
                        if matches!(kind, LegKind::Air | LegKind::Transfer) {
                            self.min_air = self.min_air.min(lower);
                        }
                        if lower < need {
                            rep.flag(
                                "surface-clearance-between-samples",
                                i - 1,
                                samples[i - 1].t,
                                lower,
                                need,
                            );
                        }
                    }
                }
            }
        }
        self.prev = Some((s.leg, std::mem::take(&mut self.cur), q));
    }

    /// At an interpolated instant after sample `i` (pose in `c.ws`).
    pub(crate) fn between(
        &mut self,
        rep: &mut VerifyReport,
        c: &Ctx,
        s: &Sample,
        i: usize,
        t: f64,
    ) {
        // `pose` overwrites `cur`; the sweep needs the sample's distances kept in `prev`.
        if let Some((d, need)) = self.pose(c, s.leg) {
            rep.flag("surface-clearance-between-samples", i, t, d, need);
        }
    }
}
