//! What the robot is, loaded once and shared by every problem planned with it: the
//! description (URDF + sidecar: kinematics, inertia, collision geometry, disc, home posture),
//! the robot with its slider locked, its actuator limits as the rows use them, and the
//! support polygon. The model/data split of Pinocchio: a `Model` never changes while
//! planning; the scratch buffers (`KinState`) are per caller.

use std::path::Path;
use std::sync::Arc;

use kinematics::{CollisionModel, JointVector, Robot, RobotDescription};
use zmp::SupportPolygon;

/// The robot a plan is made for.
#[derive(Clone)]
pub struct Model {
    /// The files' content; shared with the trajectories planned on this model.
    pub description: Arc<RobotDescription>,
    /// The robot with the slider locked at [`Model::slider_m`] if it is set.
    pub robot: Robot,
    /// The locked slider height (V1's prismatic joint); `None`: the slider moves.
    pub slider_m: Option<f64>,
    /// The robot's effort and acceleration limits as the rows use them (from `robot`).
    pub actuators: ActuatorLimits,
    /// The support polygon the ZMP must stay inside (base frame).
    pub polygon: SupportPolygon,
}

/// Why a model cannot be built: what is wrong, to be reported against the field that named it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The robot description (sidecar or URDF) could not be read: why.
    #[error("{0}")]
    Description(String),
    /// The description's support polygon is not a valid polygon: why.
    #[error("{0}")]
    SupportPolygon(String),
    /// The slider height is outside the prismatic joint's range.
    #[error("{h} is out of range (allowed {lo} to {hi})")]
    SliderRange {
        /// The height asked for (m).
        h: f64,
        /// The joint's lower limit (m).
        lo: f64,
        /// The joint's upper limit (m).
        hi: f64,
    },
    /// A slider height was given for a robot without a prismatic joint.
    #[error("this robot has no slider (no prismatic joint); remove the field or use \"free\"")]
    NoSlider,
    /// The disc asked for cannot be mounted: why.
    #[error("{0}")]
    Disc(String),
}

impl Model {
    /// The robot described at `path` (a sidecar naming its URDF), slider free.
    pub fn load(path: &Path) -> Result<Model, ModelError> {
        let d = RobotDescription::load(path).map_err(|e| ModelError::Description(e.to_string()))?;
        Model::new(Arc::new(d), None)
    }

    /// `description` with the slider locked at `slider_m` (`None`: free).
    fn new(description: Arc<RobotDescription>, slider_m: Option<f64>) -> Result<Model, ModelError> {
        let polygon = SupportPolygon::new(&description.support_polygon)
            .map_err(|e| ModelError::SupportPolygon(e.to_string()))?;
        let robot = match (slider_m, description.robot.first_prismatic()) {
            (Some(h), Some(i)) => {
                let (lo, hi) = (description.robot.lower[i], description.robot.upper[i]);
                if !(h.is_finite() && h >= lo && h <= hi) {
                    return Err(ModelError::SliderRange { h, lo, hi });
                }
                description.robot.with_locked_joint(i, h)
            }
            (Some(_), None) => return Err(ModelError::NoSlider),
            (None, _) => description.robot.clone(),
        };
        Ok(Model {
            actuators: ActuatorLimits::of(&robot),
            robot,
            slider_m,
            polygon,
            description,
        })
    }

    /// This model with the slider locked at `slider_m` (the description is shared, not copied).
    pub(crate) fn with_slider(&self, slider_m: Option<f64>) -> Result<Model, ModelError> {
        Model::new(self.description.clone(), slider_m)
    }

    /// This model grinding with a disc of `diameter_m` (the collision geometry's disc); the
    /// same model if it already does.
    pub(crate) fn with_disc(&self, diameter_m: f64) -> Result<Model, ModelError> {
        if diameter_m == self.description.disc_diameter_m {
            return Ok(self.clone());
        }
        let d = self
            .description
            .with_disc(kinematics::Disc {
                diameter_m,
                thickness_m: self.description.disc_thickness_m,
            })
            .map_err(|e| ModelError::Disc(e.to_string()))?;
        Model::new(Arc::new(d), self.slider_m)
    }

    /// The collision geometry of the robot's links and disc.
    pub fn collision(&self) -> &CollisionModel {
        &self.description.collision
    }

    /// The robot's seed posture with the slider at the model's height.
    pub fn home_q(&self) -> JointVector {
        let mut q = self.description.home_q;
        if let (Some(h), Some(i)) = (self.slider_m, self.robot.first_prismatic()) {
            q[i] = h;
        }
        q
    }

    /// The evaluation model (`model::Model`) verify and the trajectory need of the robot: the one planned with (slider locked),
    /// its support polygon and collision geometry, shared (no file is read again).
    pub fn checker_model(&self) -> ::model::Model {
        ::model::Model {
            robot: self.robot.clone(),
            polygon: self.polygon.clone(),
            collision: Some(self.description.clone()),
        }
    }
}

/// The actuators' limits the rows come from: effort and acceleration per joint (+inf where
/// none), locked joints without acceleration rows. Small and `Copy`: rows are made from it and
/// each point's affine terms when the solver needs them, not stored per point.
#[derive(Debug, Clone, Copy)]
pub struct ActuatorLimits {
    pub(crate) effort: JointVector,
    pub(crate) accel: JointVector,
    pub(crate) dof: usize,
}

impl ActuatorLimits {
    pub(crate) fn of(robot: &kinematics::Robot) -> Self {
        let mut accel = robot.accel_limit;
        for i in 0..robot.dof() {
            if robot.is_locked(i) {
                accel[i] = f64::INFINITY;
            }
        }
        ActuatorLimits {
            effort: robot.effort_limit,
            accel,
            dof: robot.dof(),
        }
    }

    /// These limits times `factor` (a replan's transition may relax the actuator rows by
    /// the same percentage as the critical lines).
    pub(crate) fn scaled(&self, factor: f64) -> Self {
        ActuatorLimits {
            effort: self.effort * factor,
            accel: self.accel * factor,
            dof: self.dof,
        }
    }

    /// The largest share (1 = at a limit) of any joint's effort or acceleration limit that
    /// torques `tau` and joint accelerations `qdd` use.
    pub(crate) fn use_of(&self, tau: &JointVector, qdd: &JointVector) -> f64 {
        (0..self.dof)
            .map(|k| (tau[k].abs() / self.effort[k]).max(qdd[k].abs() / self.accel[k]))
            .fold(0.0, f64::max)
    }
}
