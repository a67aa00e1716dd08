//! A robot as zmpath uses it: the URDF plus a small sidecar YAML holding what URDF
//! cannot (support polygon, tool link, seed posture, allowed contacts, spindle data).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::collision::{CollisionModel, Disc};
use crate::error::ModelError;
use crate::model::Robot;
use crate::{joint_vector, JointVector};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Sidecar {
    name: String,
    urdf: PathBuf,
    tool_link: String,
    support_polygon: Vec<[f64; 2]>,
    home_q: Vec<f64>,
    #[serde(default)]
    collision_ignore: Vec<[String; 2]>,
    spindle_sign: f64,
    disc_diameter_m: f64,
    /// Thickness of the disc (m), a solid cylinder in front of the grinder body.
    #[serde(default = "default_disc_thickness")]
    disc_thickness_m: f64,
    /// Per-joint acceleration limits (rad/s² or m/s²), one per movable joint; `null` for
    /// none. Omitted: no limits.
    #[serde(default)]
    joint_accel_limits: Option<Vec<Option<f64>>>,
}

fn default_disc_thickness() -> f64 {
    0.01
}

/// URDF model, collision geometry and sidecar data of one robot.
pub struct RobotDescription {
    /// The sidecar file this came from.
    pub path: PathBuf,
    /// The URDF file the sidecar names.
    pub urdf_path: PathBuf,
    /// The robot's name as the sidecar gives it (for messages and pictures).
    pub display_name: String,
    /// The kinematic and inertial model.
    pub robot: Robot,
    /// The collision shapes, disc included.
    pub collision: CollisionModel,
    /// Convex support polygon in S (x, y), counter-clockwise.
    pub support_polygon: Vec<[f64; 2]>,
    /// Collision-free seed posture for IK.
    pub home_q: JointVector,
    /// +1 or −1: sign of the spindle's reaction torque about the tool axis.
    pub spindle_sign: f64,
    /// Diameter of the grinding disc (m).
    pub disc_diameter_m: f64,
    /// Thickness of the grinding disc (m).
    pub disc_thickness_m: f64,
    /// Link pairs that may touch by design (the sidecar's `collision_ignore`).
    pub collision_ignore: Vec<(String, String)>,
}

impl RobotDescription {
    /// Rebuilds the collision model with another disc (a scenario's or a plan's own).
    pub fn set_disc(&mut self, disc: Disc) -> Result<(), ModelError> {
        self.collision = CollisionModel::new(&self.robot, &self.collision_ignore, Some(disc))?;
        self.disc_diameter_m = disc.diameter_m;
        self.disc_thickness_m = disc.thickness_m;
        Ok(())
    }

    /// A copy of this description grinding with another disc (the collision model rebuilt
    /// for it; everything else shared by value).
    pub fn with_disc(&self, disc: Disc) -> Result<RobotDescription, ModelError> {
        Ok(RobotDescription {
            path: self.path.clone(),
            urdf_path: self.urdf_path.clone(),
            display_name: self.display_name.clone(),
            robot: self.robot.clone(),
            collision: CollisionModel::new(&self.robot, &self.collision_ignore, Some(disc))?,
            support_polygon: self.support_polygon.clone(),
            home_q: self.home_q,
            spindle_sign: self.spindle_sign,
            disc_diameter_m: disc.diameter_m,
            disc_thickness_m: disc.thickness_m,
            collision_ignore: self.collision_ignore.clone(),
        })
    }
}

impl RobotDescription {
    /// Loads a sidecar YAML (`robots/v1.yaml`) and the URDF it names.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let file = path.display().to_string();
        let text = crate::files::read_model_file(path)?;
        let sc: Sidecar = serde_yaml_ng::from_str(&text).map_err(|e| ModelError::Sidecar {
            file: file.clone(),
            reason: e.to_string(),
        })?;
        let urdf_path = path.parent().unwrap_or(Path::new(".")).join(&sc.urdf);
        let mut robot = Robot::from_urdf_file(&urdf_path, &sc.tool_link)?;
        if let Some(limits) = &sc.joint_accel_limits {
            if limits.len() != robot.dof() {
                return Err(ModelError::invalid(
                    &file,
                    "joint_accel_limits",
                    format!(
                        "needs {} entries (one per movable joint, null for none), got {}",
                        robot.dof(),
                        limits.len()
                    ),
                ));
            }
            for (i, a) in limits.iter().enumerate() {
                match *a {
                    None => {}
                    Some(a) if a.is_finite() && a > 0.0 => robot.accel_limit[i] = a,
                    Some(a) => {
                        return Err(ModelError::invalid(
                            &file,
                            "joint_accel_limits",
                            format!(
                                "entry {} must be positive (or null for none), got {a}",
                                i + 1
                            ),
                        ))
                    }
                }
            }
        }
        let ignore: Vec<(String, String)> = sc
            .collision_ignore
            .iter()
            .map(|[a, b]| (a.clone(), b.clone()))
            .collect();
        for (field, v) in [
            ("disc_diameter_m", sc.disc_diameter_m),
            ("disc_thickness_m", sc.disc_thickness_m),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                return Err(ModelError::invalid(
                    &file,
                    field,
                    format!("must be positive and at most 1 m, got {v}"),
                ));
            }
        }
        let disc = Disc {
            diameter_m: sc.disc_diameter_m,
            thickness_m: sc.disc_thickness_m,
        };
        let collision = CollisionModel::new(&robot, &ignore, Some(disc)).map_err(|e| match e {
            ModelError::Invalid {
                element, reason, ..
            } => ModelError::Invalid {
                file: file.clone(),
                element,
                reason,
            },
            other => other,
        })?;
        validate_polygon(&sc.support_polygon)
            .map_err(|r| ModelError::invalid(&file, "support_polygon", r))?;
        if sc.home_q.len() != robot.dof() || sc.home_q.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::invalid(
                &file,
                "home_q",
                format!(
                    "needs {} finite values (one per movable joint), got {:?}",
                    robot.dof(),
                    sc.home_q
                ),
            ));
        }
        let home_q = joint_vector(&sc.home_q);
        if let Some(i) = robot.limit_violation(&home_q, 0.0) {
            return Err(ModelError::invalid(
                &file,
                "home_q",
                format!(
                    "value {} of joint '{}' is outside its limits",
                    home_q[i], robot.joints[robot.dof_joint[i]].name
                ),
            ));
        }
        if sc.spindle_sign != 1.0 && sc.spindle_sign != -1.0 {
            return Err(ModelError::invalid(
                &file,
                "spindle_sign",
                format!("must be 1 or -1, got {}", sc.spindle_sign),
            ));
        }
        Ok(RobotDescription {
            path: path.to_path_buf(),
            urdf_path,
            display_name: sc.name,
            robot,
            collision,
            support_polygon: sc.support_polygon,
            home_q,
            spindle_sign: sc.spindle_sign,
            disc_diameter_m: sc.disc_diameter_m,
            disc_thickness_m: sc.disc_thickness_m,
            collision_ignore: ignore,
        })
    }
}

/// At least three finite vertices, convex, counter-clockwise.
fn validate_polygon(p: &[[f64; 2]]) -> Result<(), String> {
    if p.len() < 3 {
        return Err(format!("needs at least 3 vertices, got {}", p.len()));
    }
    if p.iter().flatten().any(|v| !v.is_finite()) {
        return Err("has a non-finite coordinate".into());
    }
    for i in 0..p.len() {
        let (a, b, c) = (p[i], p[(i + 1) % p.len()], p[(i + 2) % p.len()]);
        let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
        if cross <= 0.0 {
            return Err(format!(
                "must be convex and counter-clockwise; the turn at vertex {} is not",
                (i + 1) % p.len() + 1
            ));
        }
    }
    Ok(())
}
