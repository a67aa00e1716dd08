//! `/tf`: the link frames of a sample as the URDF's tree, each link in its parent link and
//! the root link in S, as ROS's robot_state_publisher does. Foxglove's URDF layer adds the
//! same parent → child links from `/robot_description`, so the two never disagree on a
//! frame's parent.

use foxglove::schemas::{FrameTransform, Quaternion, Timestamp, Vector3};
use nalgebra::Isometry3;

use crate::FRAME_S;

/// Forward kinematics of a plan's robot, for `/tf`.
pub(crate) struct LinkFrames {
    robot: kinematics::Robot,
    ws: kinematics::KinState,
}

impl LinkFrames {
    pub(crate) fn new(robot: &kinematics::Robot) -> LinkFrames {
        LinkFrames {
            robot: robot.clone(),
            ws: kinematics::KinState::new(robot),
        }
    }

    /// Number of movable joints.
    pub(crate) fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// One transform per link at joint positions `q`: body k in body k − 1 (the chain is
    /// serial), the root body in S. A root link named `S` is S itself and is skipped.
    pub(crate) fn transforms(&mut self, q: &[f64], ts: Timestamp) -> Vec<FrameTransform> {
        kinematics::forward_kinematics(&self.robot, &mut self.ws, &kinematics::joint_vector(q));
        let bodies = &self.robot.bodies;
        let poses = &self.ws.pose;
        let mut out = Vec::with_capacity(bodies.len());
        for (k, (body, pose)) in bodies.iter().zip(poses).enumerate() {
            if body.name == FRAME_S {
                continue;
            }
            let (parent, local) = match k.checked_sub(1) {
                Some(p) => (bodies[p].name.as_str(), poses[p].inverse() * pose),
                None => (FRAME_S, *pose),
            };
            out.push(transform(parent, &body.name, &local, ts));
        }
        out
    }
}

fn transform(parent: &str, child: &str, pose: &Isometry3<f64>, ts: Timestamp) -> FrameTransform {
    let (t, r) = (&pose.translation.vector, &pose.rotation);
    FrameTransform {
        timestamp: Some(ts),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 {
            x: t.x,
            y: t.y,
            z: t.z,
        }),
        rotation: Some(Quaternion {
            x: r.i,
            y: r.j,
            z: r.k,
            w: r.w,
        }),
    }
}
