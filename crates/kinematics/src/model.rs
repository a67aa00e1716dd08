//! The immutable robot model: a serial chain of rigid bodies joined by 1-DoF or fixed joints.

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

use crate::error::ModelError;
use crate::JointVector;

/// Kind of the joint between a body and its parent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// A rigid attachment: no degree of freedom.
    Fixed,
    /// Rotation about the axis, within the position limits.
    Revolute,
    /// Revolute without position limits.
    Continuous,
    /// Translation along the axis, within the position limits.
    Prismatic,
}

/// The joint that attaches `bodies[k + 1]` to `bodies[k]`.
#[derive(Debug, Clone)]
pub struct ChainJoint {
    /// The URDF joint name.
    pub name: String,
    /// How the joint moves.
    pub kind: JointKind,
    /// Pose of the child frame in the parent frame at q = 0.
    pub origin: Isometry3<f64>,
    /// Motion axis in the child frame (unit).
    pub axis: Unit<Vector3<f64>>,
    /// Index into the joint vector, `None` for fixed joints.
    pub dof_index: Option<usize>,
}

/// One rigid body (URDF link) with its inertial data, expressed in the link frame.
#[derive(Debug, Clone)]
pub struct Body {
    /// The URDF link name.
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// CoM in the link frame.
    pub com_local: Vector3<f64>,
    /// Inertia about the CoM, in link-frame axes.
    pub inertia_local: Matrix3<f64>,
    /// Collision primitives in the link frame.
    pub collision: Vec<CollisionPrimitive>,
}

/// A convex collision primitive as URDF describes it.
#[derive(Debug, Clone)]
pub struct CollisionPrimitive {
    /// Pose of the primitive in the link frame.
    pub origin: Isometry3<f64>,
    /// Its shape.
    pub geometry: Primitive,
}

/// URDF geometry kinds zmpath can collide.
#[derive(Debug, Clone, Copy)]
pub enum Primitive {
    /// A box centred on its origin.
    Box {
        /// Edge lengths along the box's local x, y, z (m).
        size: Vector3<f64>,
    },
    /// Axis along the primitive's local z, as in URDF.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along the axis (m).
        length: f64,
    },
    /// Axis along the primitive's local z.
    Capsule {
        /// Radius of the cylinder and of its end caps (m).
        radius: f64,
        /// Length of the cylinder part, caps excluded (m).
        length: f64,
    },
    /// A sphere centred on its origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
}

/// A serial-chain robot: `bodies[0]` is the root (the mobile base, frame S); `joints[k]`
/// connects `bodies[k]` to `bodies[k + 1]`.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The URDF robot name.
    pub name: String,
    /// Where the model came from (for messages).
    pub source: String,
    /// The rigid bodies, root first, in chain order.
    pub bodies: Vec<Body>,
    /// The joints, `joints[k]` between `bodies[k]` and `bodies[k + 1]`.
    pub joints: Vec<ChainJoint>,
    /// For each degree of freedom, the index into `joints`.
    pub dof_joint: Vec<usize>,
    /// Lower position limits (rad or m), −inf for continuous joints.
    pub lower: JointVector,
    /// Upper position limits (rad or m), +inf for continuous joints.
    pub upper: JointVector,
    /// Speed limits (rad/s or m/s), +inf where none is given.
    pub velocity_limit: JointVector,
    /// Actuator effort limits (N·m or N) from URDF `<limit effort>`, +inf where none is
    /// given (URDF's 0 / missing). Entries past [`Robot::dof`] are 0, as in every
    /// [`JointVector`].
    pub effort_limit: JointVector,
    /// Acceleration limits (rad/s² or m/s²), +inf where none is given. URDF has none: the
    /// robot sidecar's optional `joint_accel_limits` sets them.
    pub accel_limit: JointVector,
    /// Index of the tool body in `bodies`.
    pub tool_body: usize,
    /// Rigid group of each body: bodies joined only by fixed joints share a group.
    pub rigid_group: Vec<usize>,
}

impl Robot {
    /// Loads a serial-chain URDF file; `tool_link` names the tool frame's link.
    pub fn from_urdf_file(path: &std::path::Path, tool_link: &str) -> Result<Robot, ModelError> {
        let file = path.display().to_string();
        let text = crate::files::read_model_file(path)?;
        Self::from_urdf_str(&text, &file, tool_link)
    }

    /// Loads a serial-chain URDF from text; `source` names it in error messages.
    pub fn from_urdf_str(text: &str, source: &str, tool_link: &str) -> Result<Robot, ModelError> {
        crate::urdf::build(text, source, tool_link)
    }

    /// Number of movable joints.
    pub fn dof(&self) -> usize {
        self.dof_joint.len()
    }

    /// Names of the movable joints in chain (URDF) order.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.dof_joint.iter().map(|&j| self.joints[j].name.as_str())
    }

    /// Total mass of all bodies.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Index of the body with this name.
    pub(crate) fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The joint vector clamped into the position limits.
    pub(crate) fn clamp_to_limits(&self, q: &JointVector) -> JointVector {
        let mut out = *q;
        for i in 0..self.dof() {
            out[i] = out[i].clamp(self.lower[i], self.upper[i]);
        }
        out
    }

    /// Index of the first joint outside its limits (with tolerance `tol`).
    pub fn limit_violation(&self, q: &JointVector, tol: f64) -> Option<usize> {
        (0..self.dof()).find(|&i| q[i] < self.lower[i] - tol || q[i] > self.upper[i] + tol)
    }
}

impl Robot {
    /// A copy with movable joint `dof` fixed at `value` (both limits set to it), e.g. V1's
    /// slider at a chosen height. IK then never moves it.
    pub fn with_locked_joint(&self, dof: usize, value: f64) -> Robot {
        let mut r = self.clone();
        r.lower[dof] = value;
        r.upper[dof] = value;
        r
    }

    /// True when a joint's range is a single value (locked).
    pub fn is_locked(&self, dof: usize) -> bool {
        self.lower[dof] == self.upper[dof]
    }

    /// Index of the first prismatic joint (V1's slider), if any.
    pub fn first_prismatic(&self) -> Option<usize> {
        (0..self.dof()).find(|&i| self.joints[self.dof_joint[i]].kind == JointKind::Prismatic)
    }
}
