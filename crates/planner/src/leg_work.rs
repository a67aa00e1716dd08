//! What the tracking stage evaluates on every leg as soon as it is tracked: its rows, its
//! first collision and its clearance, in one pass over its points (each point's forward
//! kinematics serves all three).

use kinematics::{CollisionModel, KinState, Plane};
use zmp::{ProcessParams, Surface};

use crate::clearance::{ClearanceRules, LegCheck, LegClearance};
use crate::joint_path::{JointPathError, PathPoint};
use crate::model::Model;
use crate::path::Leg;
use crate::point_rows::{wrench_under, PointRows, RowContext};
use crate::problem::Problem;

/// What a worker found on one leg.
#[derive(Clone)]
pub(crate) struct LegRows {
    pub(crate) first: usize,
    pub(crate) rows: std::sync::Arc<[PointRows]>,
    /// The first collision along the leg.
    pub(crate) collision: Option<JointPathError>,
    pub(crate) clearance: LegClearance,
}

/// What is evaluated on every tracked leg, made once per tracking: the rows' context and
/// wrench law, the room's planes and the clearance rules.
pub(crate) struct LegWork<'a> {
    robot: &'a kinematics::Robot,
    collision: &'a CollisionModel,
    rows: RowContext<'a>,
    surface: &'a Surface,
    process: &'a ProcessParams,
    planes: &'a [Plane],
    work_plane: usize,
    rules: ClearanceRules,
    legs: &'a [Leg],
}

impl<'a> LegWork<'a> {
    pub(crate) fn of(model: &'a Model, problem: &'a Problem, legs: &'a [Leg], lambda: f64) -> Self {
        LegWork {
            robot: &model.robot,
            collision: model.collision(),
            rows: RowContext::of(model, problem, lambda),
            surface: &problem.site.surface,
            process: &problem.process,
            planes: &problem.site.planes,
            work_plane: problem.site.contact_plane,
            rules: problem.clearance_rules(),
            legs,
        }
    }

    /// Rows, the first collision and the clearance of one tracked leg (`first`: its first
    /// index in the path).
    pub(crate) fn leg(&self, first: usize, points: &[PathPoint]) -> LegRows {
        let mut ws = KinState::new(self.robot);
        let mut collision = None;
        let leg = &self.legs[points[0].leg];
        let (planes, work) = (self.planes, self.work_plane);
        let mut clearance = LegCheck::new(
            self.robot,
            self.collision,
            planes,
            work,
            &self.rules,
            leg.kind,
        );
        let rows = points
            .iter()
            .map(|p| {
                let wrench = wrench_under(self.surface, self.process, leg, p);
                let r = self.rows.point_rows(&mut ws, p, wrench);
                // point_rows leaves ws at p's poses: the collision and clearance checks
                // reuse them.
                if collision.is_none() {
                    let hit = self.collision.check(self.robot, &ws, planes, Some(work));
                    collision = hit.map(|hit| JointPathError::collision(p, &hit));
                }
                clearance.visit(&ws, p);
                r
            })
            .collect();
        LegRows {
            first,
            rows,
            collision,
            clearance: clearance.finish(),
        }
    }
}
