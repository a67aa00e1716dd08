//! [`Ctx`]: the state evaluator of one plan (the model's parts and a kinematic workspace).

use std::sync::Arc;

use kinematics::{JointVector, KinState, Robot, RobotDescription};
use nalgebra::Vector3;
use plan_format::plan::{Plan, Sample};
use zmp::{evaluate, Margins, SupportPolygon, Wrench};

use crate::robot_model::check_joint_names;
use crate::{Model, ModelError};

/// What a plan's states are evaluated with: its robot (and workspace), support polygon and,
/// when its sidecar loads, its collision geometry. One per thread evaluating states: the
/// model is shared, the workspace is this context's own.
pub struct Ctx {
    /// The model's robot.
    pub robot: Robot,
    /// The model's support polygon.
    pub polygon: SupportPolygon,
    /// The model's collision geometry, if it loaded.
    pub collision: Option<Arc<RobotDescription>>,
    /// Kinematic scratch space: poses and the motion pass of the last evaluation.
    pub ws: KinState,
}

/// `[x, y, z]` as a vector.
pub fn vec3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Wrench of a sample with its force and torque applied at `point`.
pub fn wrench_at(s: &Sample, point: Vector3<f64>) -> Wrench {
    Wrench {
        force: vec3(&s.force),
        torque: vec3(&s.torque),
        point,
    }
}

/// The robot, support polygon and collision geometry a plan names, loaded from its files.
pub fn load(plan: &Plan) -> Result<Ctx, ModelError> {
    Ctx::new(&Model::load(plan)?, plan)
}

impl Ctx {
    /// A context for evaluating `plan` on `model` (no file is read): the plan's joint names
    /// and every sample's vectors must fit the model's robot.
    pub fn new(model: &Model, plan: &Plan) -> Result<Ctx, ModelError> {
        let robot = model.robot.clone();
        let names: Vec<String> = robot.joint_names().map(String::from).collect();
        check_joint_names(plan, &names)?;
        // Every evaluation indexes the legs and the joints by what the samples say.
        let n = names.len();
        let samples = plan.samples.iter().map(|s| ("samples", s));
        for (i, (field, s)) in samples
            .chain(plan.knots.iter().map(|s| ("knots", s)))
            .enumerate()
        {
            if s.leg >= plan.legs.len() {
                return Err(ModelError::Mismatch(format!(
                    "{field}: a sample (#{i} counting samples, then knots) is on leg {} of {}",
                    s.leg,
                    plan.legs.len()
                )));
            }
            let lens = [
                s.q.len(),
                s.qd.len(),
                s.qdd.len(),
                s.dq_ds.len(),
                s.d2q_ds2.len(),
                s.tau.len(),
            ];
            if lens.iter().any(|&l| l != n) {
                return Err(ModelError::Mismatch(format!(
                    "{field}: a sample (#{i} counting samples, then knots) has joint vectors of lengths {lens:?} for {n} joints"
                )));
            }
        }
        let ws = KinState::new(&robot);
        Ok(Ctx {
            robot,
            polygon: model.polygon.clone(),
            collision: model.collision.clone(),
            ws,
        })
    }

    /// Joint torques of the motion state left in `ws` by [`Ctx::margins`] or
    /// [`Ctx::evaluate`].
    pub fn torques(&self, w: &Wrench) -> JointVector {
        kinematics::joint_torques(&self.robot, &self.ws, &w.external())
    }

    /// The margins and the normal force of a state under wrench `w` ([`Ctx::evaluate`]).
    pub fn margins(
        &mut self,
        q: &JointVector,
        qd: &JointVector,
        qdd: &JointVector,
        w: &Wrench,
    ) -> (Margins, f64) {
        let r = self.evaluate(q, qd, qdd, w);
        (r.margins, r.terms.n)
    }

    /// The direct ZMP evaluation (ZMP, margins, normal force) of a state.
    pub fn evaluate(
        &mut self,
        q: &JointVector,
        qd: &JointVector,
        qdd: &JointVector,
        w: &Wrench,
    ) -> zmp::ZmpResult {
        evaluate(&self.robot, &mut self.ws, q, qd, qdd, w, &self.polygon)
    }

    /// [`Ctx::evaluate`] at the pose forward kinematics left in the workspace (of the same q).
    pub fn evaluate_at_current_pose(
        &mut self,
        qd: &JointVector,
        qdd: &JointVector,
        w: &Wrench,
    ) -> zmp::ZmpResult {
        zmp::evaluate_at_current_pose(&self.robot, &mut self.ws, qd, qdd, w, &self.polygon)
    }
}
