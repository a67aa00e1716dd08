//! [`Model`]: the robot a plan moves, with its support polygon and collision geometry.

use std::path::Path;
use std::sync::Arc;

use kinematics::{Robot, RobotDescription};
use plan_format::plan::Plan;
use zmp::SupportPolygon;

use crate::ModelError;

/// What a plan is evaluated against, apart from the workspace: its robot (with the plan's
/// locked joints), support polygon and, when its sidecar loads, collision geometry. Loaded
/// once (from the plan's files, or handed over by the planner that made the plan) and shared
/// by every check, resample or replan of the plan.
#[derive(Clone)]
pub struct Model {
    /// The robot, its locked joints (the slider) fixed at the plan's values.
    pub robot: Robot,
    /// The unit's support polygon.
    pub polygon: SupportPolygon,
    /// The collision geometry, with the plan's disc; `None` when the sidecar did not load.
    pub collision: Option<Arc<RobotDescription>>,
}

impl Model {
    /// The robot, support polygon and collision geometry `plan` names, loaded from its files.
    pub fn load(plan: &Plan) -> Result<Model, ModelError> {
        let r = &plan.robot;
        // The collision geometry from the sidecar, with the disc the plan was made with.
        let collision = RobotDescription::load(Path::new(&r.sidecar))
            .ok()
            .and_then(|mut d| {
                d.set_disc(kinematics::Disc {
                    diameter_m: plan.path.disc_diameter_m,
                    thickness_m: plan.path.disc_thickness_m,
                })
                .ok()?;
                Some(d)
            });
        let mut robot = match &collision {
            Some(d) => d.robot.clone(),
            None => Robot::from_urdf_file(Path::new(&r.urdf), &r.tool_frame)
                .map_err(|e| ModelError::Robot(e.to_string()))?,
        };
        let names: Vec<String> = robot.joint_names().map(String::from).collect();
        check_joint_names(plan, &names)?;
        for (name, value) in &r.locked {
            let i = names
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| ModelError::Mismatch(format!("locked joint '{name}' unknown")))?;
            robot = robot.with_locked_joint(i, *value);
        }
        let polygon =
            SupportPolygon::new(&r.support_polygon).map_err(|e| ModelError::Mismatch(e.into()))?;
        Ok(Model {
            robot,
            polygon,
            collision: collision.map(Arc::new),
        })
    }
}

/// The plan's joint names are the robot's, in order.
pub(crate) fn check_joint_names(plan: &Plan, names: &[String]) -> Result<(), ModelError> {
    if names != plan.robot.joint_names {
        return Err(ModelError::Mismatch(format!(
            "joint names {:?} in the plan, {:?} in {}",
            plan.robot.joint_names, names, plan.robot.urdf
        )));
    }
    Ok(())
}
