//! Clearance to the worked surface and the room (issue 10): which part of the robot may come
//! how close to which plane in which kind of move, checked at every sample and over the swept
//! motion between samples.
//!
//! - In contact (strokes, steps) only the disc face touches the worked surface: the disc and
//!   the rigid grinder body stay no more than the contact tolerance behind it; every other
//!   link stays in front of it and of every room plane.
//! - On retract / approach (air legs, which start or end at the surface) the tool moves along
//!   the surface normal: the disc and the grinder body stay no more than the tolerance behind
//!   the worked surface (the disc flat to it: its deepest point within the tolerance of its
//!   face centre); everything else keeps `clearance_m` from every plane.
//! - On transfers everything keeps `clearance_m` from every plane.
//!
//! Between two samples every point of a shape moves at most δ (the segment's joint motion
//! through [`kinematics::CollisionModel::sweep_bound`]), so its distance to a plane stays at
//! least (d_A + d_B − δ)/2. The disc and grinder body against the worked surface in contact
//! and on air legs are held by the task (position and axis) and checked at the samples (and
//! by `verify` at interpolated instants).

use kinematics::{CollisionModel, JointVector, KinState, Part, Plane, Robot};

use crate::joint_path::PathPoint;
use crate::path::LegKind;
pub(crate) use crate::problem::ClearanceRules;

/// A place where a rule is broken.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Shortfall {
    /// Index of the sample in the leg's points (for a sweep: the segment's first sample).
    pub(crate) point: usize,
    between_samples: bool,
    body: String,
    plane: String,
    distance_m: f64,
    required_m: f64,
}

impl std::fmt::Display for Shortfall {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "link '{}' comes {:.1} mm from the {} (needs {:.1} mm{})",
            self.body,
            self.distance_m * 1e3,
            self.plane,
            self.required_m * 1e3,
            if self.between_samples {
                ", bound over the motion between samples"
            } else {
                ""
            }
        )
    }
}

/// What one leg's check found.
#[derive(Debug, Clone, Default)]
pub(crate) struct LegClearance {
    /// Smallest distance of any shape to any plane where the air clearance applies (m;
    /// +inf when it applies nowhere on the leg).
    pub(crate) min_air_m: f64,
    /// Smallest distance of the disc or grinder body to the worked surface in contact (m;
    /// +inf off contact).
    pub(crate) min_contact_m: f64,
    /// The first rule broken along the leg.
    pub(crate) shortfall: Option<Shortfall>,
}

/// Required distance of `part` from plane `plane` (index, `work` the worked surface) in a
/// leg of `kind`; `None` when the check is at samples only and on the disc's own terms.
fn required(rules: &ClearanceRules, kind: LegKind, part: Part, on_work: bool) -> Rule {
    let tool = matches!(part, Part::Disc | Part::Tool);
    match kind {
        LegKind::Stroke | LegKind::Step | LegKind::Grind | LegKind::Blend if tool && on_work => {
            Rule::Contact
        }
        LegKind::Stroke | LegKind::Step | LegKind::Grind | LegKind::Blend => Rule::Keep(0.0),
        LegKind::Air if tool && on_work => Rule::Contact,
        LegKind::Air | LegKind::Transfer => Rule::Keep(rules.clearance_m),
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Rule {
    /// No more than the contact tolerance behind the plane, checked at samples.
    Contact,
    /// At least this far in front, at samples and over the sweep between them.
    Keep(f64),
}

/// Checks one leg's points with a fresh `check` (the state of `ws` is overwritten).
pub(crate) fn check_leg(
    mut check: LegCheck,
    ws: &mut KinState,
    points: &[PathPoint],
) -> LegClearance {
    for p in points {
        kinematics::forward_kinematics(check.robot, ws, &p.q);
        check.visit(ws, p);
    }
    check.finish()
}

/// [`check_leg`] point by point, for callers that already have each point's poses.
pub(crate) struct LegCheck<'a> {
    robot: &'a Robot,
    model: &'a CollisionModel,
    planes: &'a [Plane],
    work: usize,
    rules: &'a ClearanceRules,
    kind: LegKind,
    shapes: Vec<usize>,
    reach: f64,
    /// Distances at the previous sample, per (shape, plane), for the sweep bound.
    prev: Vec<f64>,
    cur: Vec<f64>,
    prev_q: Option<JointVector>,
    index: usize,
    out: LegClearance,
}

impl<'a> LegCheck<'a> {
    pub(crate) fn new(
        robot: &'a Robot,
        model: &'a CollisionModel,
        planes: &'a [Plane],
        work: usize,
        rules: &'a ClearanceRules,
        kind: LegKind,
    ) -> Self {
        let shapes: Vec<usize> = (0..model.shape_count())
            .filter(|&k| model.part(k) != Part::Base)
            .collect();
        let cells = shapes.len() * planes.len();
        LegCheck {
            robot,
            model,
            planes,
            work,
            rules,
            kind,
            reach: model.reach_bound(robot),
            shapes,
            prev: vec![0.0; cells],
            cur: vec![0.0; cells],
            prev_q: None,
            index: 0,
            out: LegClearance {
                min_air_m: f64::INFINITY,
                min_contact_m: f64::INFINITY,
                shortfall: None,
            },
        }
    }

    pub(crate) fn finish(self) -> LegClearance {
        self.out
    }

    fn broken(&mut self, s: Shortfall) {
        if self.out.shortfall.is_none() {
            self.out.shortfall = Some(s);
        }
    }

    /// The next point of the leg, with `ws` at its poses (forward kinematics done).
    pub(crate) fn visit(&mut self, ws: &KinState, p: &PathPoint) {
        let (robot, model, planes, kind) = (self.robot, self.model, self.planes, self.kind);
        let i = self.index;
        let tool_frame = ws.tool_pose(robot).translation.vector;
        // A bound on any point's motion since the previous sample from the reach of the whole
        // model: where it already keeps a shape clear, its own (finer) bound is not needed.
        let coarse = self.prev_q.map(|q0| {
            let (mut sum, mut theta) = (0.0, 0.0);
            for i in 0..robot.dof() {
                let dq = (p.q[i] - q0[i]).abs();
                if robot.joints[robot.dof_joint[i]].kind == kinematics::JointKind::Prismatic {
                    sum += dq;
                } else {
                    sum += dq * self.reach;
                    theta += dq;
                }
            }
            if theta < 1.0 {
                sum / (1.0 - theta)
            } else {
                f64::INFINITY
            }
        });
        for a in 0..self.shapes.len() {
            let k = self.shapes[a];
            let part = model.part(k);
            // The shape's own sweep bound, computed once and only where a plane is near.
            let mut sweep: Option<f64> = None;
            for (b, plane) in planes.iter().enumerate() {
                let rule = required(self.rules, kind, part, b == self.work);
                let enough = match rule {
                    Rule::Contact => 0.0,
                    Rule::Keep(d) => d + 0.05,
                };
                let cell = a * planes.len() + b;
                if let (Rule::Keep(_), Some(coarse), LegKind::Stroke | LegKind::Step) =
                    (rule, coarse, kind)
                {
                    // Still beyond `enough` whatever moved since the last sample: the lower
                    // bound stands in for the distance (contact legs report no air minimum).
                    let lower = self.prev[cell] - coarse;
                    if lower > enough {
                        self.cur[cell] = lower;
                        continue;
                    }
                }
                let d = model.plane_distance(ws, k, plane, enough);
                self.cur[cell] = d;
                let name = || robot.bodies[model.body(k)].name.clone();
                match rule {
                    Rule::Contact => {
                        let tol = self.rules.contact_tolerance_m;
                        let mut need = -tol;
                        if kind == LegKind::Air && part == Part::Disc {
                            // Flat to the surface: no rim point more than the tolerance
                            // below the face centre.
                            need = need.max(plane.signed_distance(&tool_frame) - tol);
                        } else if kind != LegKind::Air {
                            self.out.min_contact_m = self.out.min_contact_m.min(d);
                        }
                        if d < need {
                            self.broken(Shortfall {
                                point: i,
                                between_samples: false,
                                body: name(),
                                plane: plane.name.clone(),
                                distance_m: d,
                                required_m: need,
                            });
                        }
                    }
                    Rule::Keep(need) => {
                        let mut worst = d;
                        let mut between = false;
                        let mid = 0.5 * (self.prev[cell] + d);
                        if let (Some(q0), Some(coarse)) = (self.prev_q, coarse) {
                            // Exact within 5 cm of the rule (the summary's minimum is exact
                            // there); beyond, the coarse bound already keeps it clear.
                            if mid - 0.5 * coarse < need + 0.05 {
                                let delta = *sweep.get_or_insert_with(|| {
                                    model.sweep_bound(robot, ws, k, &(p.q - q0).abs())
                                });
                                let lower = mid - 0.5 * delta;
                                if lower < worst {
                                    worst = lower;
                                    between = true;
                                }
                            }
                        }
                        if matches!(kind, LegKind::Air | LegKind::Transfer) {
                            self.out.min_air_m = self.out.min_air_m.min(worst);
                        }
                        if worst < need {
                            self.broken(Shortfall {
                                point: if between { i - 1 } else { i },
                                between_samples: between,
                                body: name(),
                                plane: plane.name.clone(),
                                distance_m: worst,
                                required_m: need,
                            });
                        }
                    }
                }
            }
        }
        std::mem::swap(&mut self.prev, &mut self.cur);
        self.prev_q = Some(p.q);
        self.index += 1;
    }
}
