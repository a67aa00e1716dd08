//! The plan's robot as the log shows it: the URDF text (for `/robot_description`), the
//! kinematic model (for `/tf`) and the collision model the planner used (for
//! `/zmpath/robot`), all from one read of the file.

use std::path::Path;

use kinematics::{CollisionModel, Disc, Robot};

use crate::FRAME_S;

/// The robot of one plan.
pub(crate) struct PlanRobot {
    /// The URDF file's text, unchanged.
    pub urdf: String,
    pub model: Robot,
    /// The URDF's collision primitives plus the plan's disc on the tool link.
    pub collision: CollisionModel,
}

impl PlanRobot {
    /// Loads `robot.urdf` with `robot.tool_frame` and the disc of `path`. The URDF's movable
    /// joints must be `robot.joint_names`, in that order.
    pub(crate) fn load(
        info: &planner::plan::RobotInfo,
        path: &planner::plan::PathInfo,
    ) -> Result<PlanRobot, String> {
        let urdf =
            kinematics::read_text_file(Path::new(&info.urdf), kinematics::MAX_MODEL_FILE_BYTES)
                .map_err(|e| format!("robot: {}: {e}", info.urdf))?;
        let model = Robot::from_urdf_str(&urdf, &info.urdf, &info.tool_frame)
            .map_err(|e| format!("robot: {e}"))?;
        let urdf_joints: Vec<&str> = model.joint_names().collect();
        if urdf_joints != info.joint_names {
            return Err(format!(
                "robot.joint_names {:?} are not the movable joints of {} ({urdf_joints:?})",
                info.joint_names, info.urdf
            ));
        }
        // /tf hangs the root link from S; a deeper link named S would close a loop.
        if model.bodies.iter().skip(1).any(|b| b.name == FRAME_S) {
            return Err(format!(
                "robot: {}: a link other than the root is named '{FRAME_S}', the log's root frame",
                info.urdf
            ));
        }
        let disc = disc(path)?;
        // The ignore list only selects pairs to test; the shapes do not depend on it.
        let collision =
            CollisionModel::new(&model, &[], Some(disc)).map_err(|e| format!("robot: {e}"))?;
        Ok(PlanRobot {
            urdf,
            model,
            collision,
        })
    }

    /// Name of body `k`.
    pub(crate) fn link_name(&self, k: usize) -> &str {
        self.model.bodies.get(k).map_or("", |b| b.name.as_str())
    }
}

/// The plan's disc, with the bounds the robot sidecar puts on it.
fn disc(path: &planner::plan::PathInfo) -> Result<Disc, String> {
    for (field, v) in [
        ("path.disc_diameter_m", path.disc_diameter_m),
        ("path.disc_thickness_m", path.disc_thickness_m),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= 1.0) {
            return Err(format!("{field} = {v} must be positive and at most 1 m"));
        }
    }
    Ok(Disc {
        diameter_m: path.disc_diameter_m,
        thickness_m: path.disc_thickness_m,
    })
}
