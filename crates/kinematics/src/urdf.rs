//! URDF → [`Robot`]: checks that the tree is a single chain and every number is usable.

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::ModelError;
use crate::model::{Body, ChainJoint, CollisionPrimitive, JointKind, Primitive, Robot};
use crate::{JointVector, MAX_DOF};

pub(crate) fn build(text: &str, file: &str, tool_link: &str) -> Result<Robot, ModelError> {
    let urdf = parse(text, file)?;
    if urdf.links.is_empty() {
        return Err(ModelError::invalid(file, "robot", "has no <link>"));
    }
    let link_index = link_index(&urdf, file)?;
    let links = Links::connect(&urdf, &link_index, file)?;
    let root = links.root(&urdf, file)?;
    let chain = Chain::walk(&urdf, &links, &link_index, root, file)?;
    chain.check_reaches_every_link(&urdf, file)?;
    let tool_body = chain
        .bodies
        .iter()
        .position(|b| b.name == tool_link)
        .ok_or_else(|| {
            ModelError::invalid(
                file,
                format!("link '{tool_link}'"),
                "tool frame link is missing",
            )
        })?;
    Ok(chain.into_robot(urdf.name.clone(), file, tool_body))
}

/// The URDF's XML; a parser panic is an error like any other.
fn parse(text: &str, file: &str) -> Result<urdf_rs::Robot, ModelError> {
    let parse_error = |reason: String| ModelError::Parse {
        file: file.to_string(),
        reason,
    };
    crate::contain::contain_panic(|| urdf_rs::read_from_string(text))
        .map_err(|panic| parse_error(format!("the XML parser failed on this input ({panic})")))?
        .map_err(|e| parse_error(e.to_string()))
}

/// Link name → index into `urdf.links`; a name given twice is an error.
fn link_index<'u>(
    urdf: &'u urdf_rs::Robot,
    file: &str,
) -> Result<HashMap<&'u str, usize>, ModelError> {
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, link) in urdf.links.iter().enumerate() {
        if link_index.insert(link.name.as_str(), i).is_some() {
            return Err(ModelError::invalid(
                file,
                format!("link '{}'", link.name),
                "is defined twice",
            ));
        }
    }
    Ok(link_index)
}

/// How the links are joined: for each link the joint below it (to its child) and the joint
/// above it (from its parent), each at most one (a serial chain).
struct Links {
    /// Parent link → the joint to its child.
    child_joint_of: HashMap<usize, usize>,
    /// Child link → the joint from its parent.
    parent_joint_of: HashMap<usize, usize>,
}

impl Links {
    fn connect(
        urdf: &urdf_rs::Robot,
        link_index: &HashMap<&str, usize>,
        file: &str,
    ) -> Result<Links, ModelError> {
        let mut child_joint_of: HashMap<usize, usize> = HashMap::new();
        let mut parent_joint_of: HashMap<usize, usize> = HashMap::new();
        for (j, joint) in urdf.joints.iter().enumerate() {
            let elem = || format!("joint '{}'", joint.name);
            let parent = *link_index.get(joint.parent.link.as_str()).ok_or_else(|| {
                ModelError::invalid(
                    file,
                    elem(),
                    format!("parent link '{}' is not defined", joint.parent.link),
                )
            })?;
            let child = *link_index.get(joint.child.link.as_str()).ok_or_else(|| {
                ModelError::invalid(
                    file,
                    elem(),
                    format!("child link '{}' is not defined", joint.child.link),
                )
            })?;
            if let Some(&other) = child_joint_of.get(&parent) {
                return Err(ModelError::invalid(
                    file,
                    format!("link '{}'", joint.parent.link),
                    format!(
                        "has two child joints ('{}' and '{}'): the model is a tree, zmpath needs a serial chain",
                        urdf.joints[other].name, joint.name
                    ),
                ));
            }
            if let Some(&other) = parent_joint_of.get(&child) {
                return Err(ModelError::invalid(
                    file,
                    format!("link '{}'", joint.child.link),
                    format!(
                        "is the child of two joints ('{}' and '{}')",
                        urdf.joints[other].name, joint.name
                    ),
                ));
            }
            child_joint_of.insert(parent, j);
            parent_joint_of.insert(child, j);
        }
        Ok(Links {
            child_joint_of,
            parent_joint_of,
        })
    }

    /// The one link without a parent joint.
    fn root(&self, urdf: &urdf_rs::Robot, file: &str) -> Result<usize, ModelError> {
        let roots: Vec<usize> = (0..urdf.links.len())
            .filter(|i| !self.parent_joint_of.contains_key(i))
            .collect();
        match roots.as_slice() {
            [r] => Ok(*r),
            [] => Err(ModelError::invalid(
                file,
                "robot",
                "has no root link (the joints form a loop)",
            )),
            many => {
                let names: Vec<&str> = many.iter().map(|&i| urdf.links[i].name.as_str()).collect();
                Err(ModelError::invalid(
                    file,
                    "robot",
                    format!(
                        "has several root links ({}): the links are not one connected chain",
                        names.join(", ")
                    ),
                ))
            }
        }
    }
}

/// The chain from the root down, as the [`Robot`] holds it.
struct Chain {
    bodies: Vec<Body>,
    joints: Vec<ChainJoint>,
    dof_joint: Vec<usize>,
    lower: JointVector,
    upper: JointVector,
    velocity_limit: JointVector,
    effort_limit: JointVector,
    rigid_group: Vec<usize>,
}

impl Chain {
    /// Every link from `root` down its child joints, every joint checked on the way.
    fn walk(
        urdf: &urdf_rs::Robot,
        links: &Links,
        link_index: &HashMap<&str, usize>,
        root: usize,
        file: &str,
    ) -> Result<Chain, ModelError> {
        let mut chain = Chain {
            bodies: Vec::new(),
            joints: Vec::new(),
            dof_joint: Vec::new(),
            lower: JointVector::zeros(),
            upper: JointVector::zeros(),
            velocity_limit: JointVector::zeros(),
            effort_limit: JointVector::zeros(),
            rigid_group: Vec::new(),
        };
        let mut link = root;
        let mut group = 0;
        loop {
            chain.bodies.push(body(&urdf.links[link], file)?);
            chain.rigid_group.push(group);
            let Some(&j) = links.child_joint_of.get(&link) else {
                break;
            };
            let uj = &urdf.joints[j];
            let joint = chain.joint(uj, file)?;
            if joint.dof_index.is_some() {
                group += 1;
            }
            chain.joints.push(joint);
            link = child_joint_of_child(uj, link_index);
        }
        Ok(chain)
    }

    /// The chain's next joint; a movable one gets the next degree of freedom, its range and
    /// limits.
    fn joint(&mut self, uj: &urdf_rs::Joint, file: &str) -> Result<ChainJoint, ModelError> {
        let elem = format!("joint '{}'", uj.name);
        let kind = joint_kind(uj, file, &elem)?;
        let origin = pose(&uj.origin, file, &format!("{elem} <origin>"))?;
        let axis_v = finite_vec(&uj.axis.xyz.0, file, &format!("{elem} <axis>"))?;
        let axis = Unit::try_new(axis_v, 1e-9).ok_or_else(|| {
            ModelError::invalid(file, format!("{elem} <axis>"), "has zero length")
        })?;
        let dof_index = if kind == JointKind::Fixed {
            None
        } else {
            Some(self.add_dof(uj, kind, file, &elem)?)
        };
        Ok(ChainJoint {
            name: uj.name.clone(),
            kind,
            origin,
            axis,
            dof_index,
        })
    }

    /// A new degree of freedom for the movable joint `uj` (the next in `joints`): its index.
    fn add_dof(
        &mut self,
        uj: &urdf_rs::Joint,
        kind: JointKind,
        file: &str,
        elem: &str,
    ) -> Result<usize, ModelError> {
        let i = self.dof_joint.len();
        if i >= MAX_DOF {
            return Err(ModelError::invalid(
                file,
                elem,
                format!("more than {MAX_DOF} movable joints"),
            ));
        }
        let (lo, hi) = joint_range(uj, kind, file, elem)?;
        self.lower[i] = lo;
        self.upper[i] = hi;
        self.velocity_limit[i] = velocity_limit(uj, kind, file, elem)?;
        self.effort_limit[i] = effort_limit(uj, file, elem)?;
        self.dof_joint.push(self.joints.len());
        Ok(i)
    }

    /// The walk from the root must have reached every link of the file.
    fn check_reaches_every_link(
        &self,
        urdf: &urdf_rs::Robot,
        file: &str,
    ) -> Result<(), ModelError> {
        if self.bodies.len() == urdf.links.len() {
            return Ok(());
        }
        let reached: Vec<&str> = self.bodies.iter().map(|b| b.name.as_str()).collect();
        let missing: Vec<&str> = urdf
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !reached.contains(n))
            .collect();
        Err(ModelError::invalid(
            file,
            "robot",
            format!("links not connected to the chain: {}", missing.join(", ")),
        ))
    }

    fn into_robot(self, name: String, file: &str, tool_body: usize) -> Robot {
        let n_dof = self.dof_joint.len();
        Robot {
            name,
            source: file.to_string(),
            bodies: self.bodies,
            joints: self.joints,
            dof_joint: self.dof_joint,
            lower: self.lower,
            upper: self.upper,
            velocity_limit: self.velocity_limit,
            effort_limit: self.effort_limit,
            accel_limit: JointVector::from_fn(|i, _| if i < n_dof { f64::INFINITY } else { 0.0 }),
            tool_body,
            rigid_group: self.rigid_group,
        }
    }
}

fn joint_kind(uj: &urdf_rs::Joint, file: &str, elem: &str) -> Result<JointKind, ModelError> {
    match uj.joint_type {
        urdf_rs::JointType::Fixed => Ok(JointKind::Fixed),
        urdf_rs::JointType::Revolute => Ok(JointKind::Revolute),
        urdf_rs::JointType::Continuous => Ok(JointKind::Continuous),
        urdf_rs::JointType::Prismatic => Ok(JointKind::Prismatic),
        ref other => Err(ModelError::invalid(
            file,
            elem,
            format!("joint type {other:?} is not supported"),
        )),
    }
}

/// A movable joint's speed limit; a continuous joint without one has none.
fn velocity_limit(
    uj: &urdf_rs::Joint,
    kind: JointKind,
    file: &str,
    elem: &str,
) -> Result<f64, ModelError> {
    let v = uj.limit.velocity;
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else if kind == JointKind::Continuous && v == 0.0 {
        Ok(f64::INFINITY)
    } else {
        Err(ModelError::invalid(
            file,
            format!("{elem} <limit velocity>"),
            format!("must be a positive number, got {v}"),
        ))
    }
}

/// A movable joint's effort limit. urdf-rs reads a missing `effort` as 0, which no real
/// actuator has: no limit known.
fn effort_limit(uj: &urdf_rs::Joint, file: &str, elem: &str) -> Result<f64, ModelError> {
    let e = uj.limit.effort;
    if e == 0.0 {
        Ok(f64::INFINITY)
    } else if e > 0.0 && e.is_finite() {
        Ok(e)
    } else {
        Err(ModelError::invalid(
            file,
            format!("{elem} <limit effort>"),
            format!("must be a positive number (or 0 / missing for none), got {e}"),
        ))
    }
}

fn child_joint_of_child(joint: &urdf_rs::Joint, link_index: &HashMap<&str, usize>) -> usize {
    // Presence was checked when the joint table was built.
    link_index[joint.child.link.as_str()]
}

fn joint_range(
    j: &urdf_rs::Joint,
    kind: JointKind,
    file: &str,
    elem: &str,
) -> Result<(f64, f64), ModelError> {
    if kind == JointKind::Continuous {
        return Ok((f64::NEG_INFINITY, f64::INFINITY));
    }
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    if !lo.is_finite() || !hi.is_finite() || lo >= hi {
        return Err(ModelError::invalid(
            file,
            format!("{elem} <limit>"),
            format!("needs finite lower < upper, got lower={lo} upper={hi}"),
        ));
    }
    Ok((lo, hi))
}

fn body(link: &urdf_rs::Link, file: &str) -> Result<Body, ModelError> {
    let elem = format!("link '{}' <inertial>", link.name);
    let inertial = &link.inertial;
    let mass = inertial.mass.value;
    if !mass.is_finite() || mass < 0.0 {
        return Err(ModelError::invalid(
            file,
            format!("{elem} <mass>"),
            format!("must be ≥ 0, got {mass}"),
        ));
    }
    let frame = pose(&inertial.origin, file, &format!("{elem} <origin>"))?;
    let i = &inertial.inertia;
    let values = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    if values.iter().any(|v| !v.is_finite()) || i.ixx < 0.0 || i.iyy < 0.0 || i.izz < 0.0 {
        return Err(ModelError::invalid(
            file,
            format!("{elem} <inertia>"),
            "needs finite values and non-negative ixx, iyy, izz",
        ));
    }
    let inertia = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let r = frame.rotation.to_rotation_matrix();
    let mut collision = Vec::new();
    for (k, c) in link.collision.iter().enumerate() {
        let celem = format!("link '{}' <collision> #{}", link.name, k + 1);
        let origin = pose(&c.origin, file, &format!("{celem} <origin>"))?;
        collision.push(CollisionPrimitive {
            origin,
            geometry: primitive(&c.geometry, file, &celem)?,
        });
    }
    Ok(Body {
        name: link.name.clone(),
        mass,
        com_local: frame.translation.vector,
        inertia_local: r.matrix() * inertia * r.matrix().transpose(),
        collision,
    })
}

fn primitive(g: &urdf_rs::Geometry, file: &str, elem: &str) -> Result<Primitive, ModelError> {
    let positive = |what: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(ModelError::invalid(
                file,
                elem,
                format!("{what} must be positive, got {v}"),
            ))
        }
    };
    Ok(match g {
        urdf_rs::Geometry::Box { size } => Primitive::Box {
            size: Vector3::new(
                positive("box size x", size.0[0])?,
                positive("box size y", size.0[1])?,
                positive("box size z", size.0[2])?,
            ),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Primitive::Cylinder {
            radius: positive("cylinder radius", *radius)?,
            length: positive("cylinder length", *length)?,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Primitive::Capsule {
            radius: positive("capsule radius", *radius)?,
            length: positive("capsule length", *length)?,
        },
        urdf_rs::Geometry::Sphere { radius } => Primitive::Sphere {
            radius: positive("sphere radius", *radius)?,
        },
        urdf_rs::Geometry::Mesh { .. } => {
            return Err(ModelError::invalid(
                file,
                elem,
                "mesh collision geometry is not supported: use box, cylinder, capsule or sphere",
            ))
        }
    })
}

fn finite_vec(v: &[f64; 3], file: &str, elem: &str) -> Result<Vector3<f64>, ModelError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(ModelError::invalid(
            file,
            elem,
            format!("has a non-finite value: {v:?}"),
        ))
    }
}

fn pose(p: &urdf_rs::Pose, file: &str, elem: &str) -> Result<Isometry3<f64>, ModelError> {
    let xyz = finite_vec(&p.xyz.0, file, &format!("{elem} xyz"))?;
    let rpy = finite_vec(&p.rpy.0, file, &format!("{elem} rpy"))?;
    // URDF rpy: R = Rz(yaw) · Ry(pitch) · Rx(roll), which is nalgebra's euler convention.
    let rot = Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z);
    Ok(Isometry3::from_parts(
        Translation3::from(xyz),
        UnitQuaternion::from_rotation_matrix(&rot),
    ))
}
