//! The Foxglove well-known messages (protobuf, types and schemas from the `foxglove` crate):
//! the per-plan scene, the ZMP marker and the link frames. Everything is in frame
//! [`FRAME_S`](crate::FRAME_S).

use std::path::Path;

use foxglove::schemas::{
    line_primitive, scene_entity_deletion, Color, FrameTransform, KeyValuePair, LinePrimitive,
    Point3, Pose, Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate, SpherePrimitive,
    Timestamp, TriangleListPrimitive, Vector3,
};

use crate::FRAME_S;

const POLYGON: Color = rgba(0.9, 0.9, 0.9, 1.0);
const CRITICAL: Color = rgba(1.0, 0.55, 0.0, 1.0);
const SURFACE: Color = rgba(0.3, 0.5, 0.9, 0.35);
const GRINDING: Color = rgba(1.0, 0.85, 0.1, 1.0);
const IN_AIR: Color = rgba(0.6, 0.6, 0.6, 1.0);
const STABLE: Color = rgba(0.1, 0.8, 0.2, 1.0);
const BELOW_CRITICAL: Color = rgba(0.9, 0.1, 0.1, 1.0);
/// Line width of the scene's lines and diameter of the ZMP sphere (m).
const LINE_WIDTH_M: f64 = 0.01;
const ZMP_DIAMETER_M: f64 = 0.04;
/// Entity id of the ZMP marker on `/zmpath/zmp`.
pub const ZMP_ENTITY: &str = "zmp";

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// Foxglove timestamp of a log time in ns. Saturates past the year 2106 (the writer rejects
/// such times before it gets here).
pub fn timestamp(ns: u64) -> Timestamp {
    let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new_checked(sec, (ns % 1_000_000_000) as u32).unwrap_or(Timestamp::MAX)
}

/// Protobuf bytes of a message.
pub fn encode<T: foxglove::Encode>(message: &T) -> Result<Vec<u8>, String> {
    let mut buf = Vec::with_capacity(message.encoded_len().unwrap_or(256));
    message.encode(&mut buf).map_err(|e| e.to_string())?;
    Ok(buf)
}

fn point(x: f64, y: f64, z: f64) -> Point3 {
    Point3 { x, y, z }
}

fn identity() -> Option<Pose> {
    Some(Pose {
        position: Some(Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        }),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    })
}

fn line_strip(points: Vec<Point3>, color: Color, colors: Vec<Color>) -> LinePrimitive {
    LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: identity(),
        thickness: LINE_WIDTH_M,
        scale_invariant: false,
        points,
        color: Some(color),
        colors,
        indices: Vec::new(),
    }
}

/// A closed line strip on the ground (z = 0) through polygon vertices.
fn ground_loop<'a>(vertices: impl Iterator<Item = (f64, f64)> + 'a, color: Color) -> LinePrimitive {
    let mut points: Vec<Point3> = vertices.map(|(x, y)| point(x, y, 0.0)).collect();
    if let Some(first) = points.first().copied() {
        points.push(first);
    }
    line_strip(points, color, Vec::new())
}

fn entity(ts: Timestamp, id: &str, metadata: &[(&str, String)]) -> SceneEntity {
    SceneEntity {
        timestamp: Some(ts),
        frame_id: FRAME_S.into(),
        id: id.into(),
        lifetime: None, // until replaced by the next plan's entity of the same id
        frame_locked: true,
        metadata: metadata
            .iter()
            .map(|(key, value)| KeyValuePair {
                key: (*key).into(),
                value: value.clone(),
            })
            .collect(),
        ..Default::default()
    }
}

/// The static geometry of a plan, entities `support_polygon`, `critical_lines`,
/// `work_surface` and `tool_path`: the support polygon and the critical lines at
/// `limits.critical_percent` (the polygon scaled about S by 1 − λ/100,
/// `zmp::SupportPolygon::critical_polygon`) on the ground, the region rectangle on the work
/// surface (two triangles) and the tool path through every sample's `tool_position`
/// (yellow while grinding, grey in the air).
pub fn plan_scene(
    plan_index: usize,
    plan: &planner::Plan,
    ts: Timestamp,
) -> Result<SceneUpdate, String> {
    let polygon = zmp::SupportPolygon::new(&plan.robot.support_polygon)
        .map_err(|e| format!("robot.support_polygon: {e}"))?;
    let lambda = plan.limits.critical_percent;
    let critical = polygon.critical_polygon(lambda);
    let meta = |extra: Option<(&'static str, String)>| {
        let mut m = vec![
            ("plan_index", plan_index.to_string()),
            ("scenario", plan.scenario.clone()),
        ];
        m.extend(extra);
        m
    };

    let mut support = entity(ts, "support_polygon", &meta(None));
    support.lines.push(ground_loop(
        polygon.vertices().iter().map(|v| (v.x, v.y)),
        POLYGON,
    ));

    let mut lines = entity(
        ts,
        "critical_lines",
        &meta(Some(("critical_percent", lambda.to_string()))),
    );
    lines
        .lines
        .push(ground_loop(critical.iter().map(|v| (v.x, v.y)), CRITICAL));

    let s = &plan.surface;
    let [u0, v0, u1, v1] = s.region;
    let corner = |u: f64, v: f64| {
        let c = |k: usize| s.origin[k] + u * s.x_axis[k] + v * s.y_axis[k];
        point(c(0), c(1), c(2))
    };
    let (a, b, c, d) = (
        corner(u0, v0),
        corner(u1, v0),
        corner(u1, v1),
        corner(u0, v1),
    );
    let kind = serde_json::to_value(s.kind)
        .ok()
        .and_then(|k| k.as_str().map(String::from));
    let mut surface = entity(ts, "work_surface", &meta(kind.map(|k| ("kind", k))));
    surface.triangles.push(TriangleListPrimitive {
        pose: identity(),
        points: vec![a, b, c, a, c, d],
        color: Some(SURFACE),
        colors: Vec::new(),
        indices: Vec::new(),
    });

    let mut path = entity(ts, "tool_path", &meta(None));
    let (points, colors) = plan
        .samples
        .iter()
        .map(|smp| {
            let [x, y, z] = smp.tool_position;
            (point(x, y, z), if smp.contact { GRINDING } else { IN_AIR })
        })
        .unzip();
    path.lines.push(line_strip(points, GRINDING, colors));

    Ok(SceneUpdate {
        deletions: Vec::new(),
        entities: vec![support, lines, surface, path],
    })
}

/// The ZMP of a sample as a sphere at (x, y, 0): green when min(s_long, s_lat) ≥ the
/// critical line, red otherwise. On lift-off (no ZMP) the marker is deleted instead.
pub fn zmp_marker(sample: &planner::Sample, critical_percent: f64, ts: Timestamp) -> SceneUpdate {
    let Some([x, y]) = sample.zmp else {
        return SceneUpdate {
            deletions: vec![SceneEntityDeletion {
                timestamp: Some(ts),
                r#type: scene_entity_deletion::Type::MatchingId as i32,
                id: ZMP_ENTITY.into(),
            }],
            entities: Vec::new(),
        };
    };
    let color = if sample.s_long.min(sample.s_lat) >= critical_percent {
        STABLE
    } else {
        BELOW_CRITICAL
    };
    let mut marker = entity(ts, ZMP_ENTITY, &[]);
    marker.spheres.push(SpherePrimitive {
        pose: Some(Pose {
            position: Some(Vector3 { x, y, z: 0.0 }),
            orientation: Some(Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            }),
        }),
        size: Some(Vector3 {
            x: ZMP_DIAMETER_M,
            y: ZMP_DIAMETER_M,
            z: ZMP_DIAMETER_M,
        }),
        color: Some(color),
    });
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![marker],
    }
}

/// Forward kinematics of a plan's robot, for `/tf`.
pub struct LinkFrames {
    robot: kinematics::Robot,
    ws: kinematics::KinState,
}

impl LinkFrames {
    /// Loads `robot.urdf` with `robot.tool_frame`; its movable joints must be
    /// `robot.joint_names`, in that order.
    pub fn new(info: &planner::plan::RobotInfo) -> Result<LinkFrames, String> {
        let robot = kinematics::Robot::from_urdf_file(Path::new(&info.urdf), &info.tool_frame)
            .map_err(|e| format!("robot: {e}"))?;
        let urdf_joints: Vec<&str> = robot.joint_names().collect();
        if urdf_joints != info.joint_names {
            return Err(format!(
                "robot.joint_names {:?} are not the movable joints of {} ({urdf_joints:?})",
                info.joint_names, info.urdf
            ));
        }
        let ws = kinematics::KinState::new(&robot);
        Ok(LinkFrames { robot, ws })
    }

    /// Number of movable joints.
    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// Pose of every link in S at joint positions `q` (parent `S`, child = link name; a link
    /// named `S` itself is skipped).
    pub fn transforms(&mut self, q: &[f64], ts: Timestamp) -> Vec<FrameTransform> {
        kinematics::forward_kinematics(&self.robot, &mut self.ws, &kinematics::joint_vector(q));
        self.robot
            .bodies
            .iter()
            .zip(&self.ws.pose)
            .filter(|(body, _)| body.name != FRAME_S)
            .map(|(body, pose)| {
                let (t, r) = (&pose.translation.vector, pose.rotation.quaternion());
                FrameTransform {
                    timestamp: Some(ts),
                    parent_frame_id: FRAME_S.into(),
                    child_frame_id: body.name.clone(),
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
            })
            .collect()
    }
}
