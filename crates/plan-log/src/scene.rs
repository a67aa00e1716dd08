//! The Foxglove well-known messages (protobuf, types and schemas from the `foxglove` crate)
//! of the plan's scene and the ZMP marker, in frame `S`, and the
//! helpers the robot's scene shares.

use foxglove::schemas::{
    line_primitive, scene_entity_deletion, Color, KeyValuePair, LinePrimitive, Point3, Pose,
    Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate, SpherePrimitive, Timestamp,
    TriangleListPrimitive, Vector3,
};

use crate::FRAME_S;

const POLYGON: Color = rgba(0.9, 0.9, 0.9, 1.0);
const CRITICAL: Color = rgba(1.0, 0.55, 0.0, 1.0);
const SURFACE: Color = rgba(0.3, 0.5, 0.9, 0.35);
const REGION_EDGE: Color = rgba(0.15, 0.3, 0.8, 1.0);
const WORK_PLANE: Color = rgba(0.7, 0.7, 0.7, 0.2);
const GRINDING: Color = rgba(1.0, 0.85, 0.1, 1.0);
const IN_AIR: Color = rgba(0.6, 0.6, 0.6, 1.0);
const STABLE: Color = rgba(0.1, 0.8, 0.2, 1.0);
const BELOW_CRITICAL: Color = rgba(0.9, 0.1, 0.1, 1.0);
/// Line width of the scene's lines and diameter of the ZMP sphere (m).
const LINE_WIDTH_M: f64 = 0.01;
const ZMP_DIAMETER_M: f64 = 0.04;
/// How far the drawn work plane reaches beyond the region: the plane is unbounded, and this
/// shows the wall or ceiling around the region without hiding the robot behind it.
const WORK_PLANE_MARGIN_M: f64 = 0.5;
/// The work plane is drawn this far behind the surface so that it does not flicker against
/// the region drawn on the surface itself (both are translucent).
const WORK_PLANE_BEHIND_M: f64 = 0.002;
/// Entity id of the ZMP marker on `/zmpath/zmp`.
pub(crate) const ZMP_ENTITY: &str = "zmp";

pub(crate) const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// Foxglove timestamp of a log time in ns. Saturates past the year 2106 (the writer rejects
/// such times before it gets here).
pub(crate) fn timestamp(ns: u64) -> Timestamp {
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

/// A Foxglove pose from a translation and a unit quaternion (x, y, z, w).
pub(crate) fn pose(t: [f64; 3], q: [f64; 4]) -> Pose {
    let [x, y, z] = t;
    let [qx, qy, qz, qw] = q;
    Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(Quaternion {
            x: qx,
            y: qy,
            z: qz,
            w: qw,
        }),
    }
}

fn identity() -> Option<Pose> {
    Some(pose([0.0; 3], [0.0, 0.0, 0.0, 1.0]))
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
    closed_loop(vertices.map(|(x, y)| point(x, y, 0.0)).collect(), color)
}

/// A line strip through `points` and back to the first.
fn closed_loop(mut points: Vec<Point3>, color: Color) -> LinePrimitive {
    if let Some(first) = points.first().copied() {
        points.push(first);
    }
    line_strip(points, color, Vec::new())
}

fn entity(ts: Timestamp, id: &str, metadata: &[(&str, String)]) -> SceneEntity {
    entity_in(FRAME_S, ts, id, metadata)
}

/// An empty entity in `frame`, locked to it (it moves with the frame's `/tf`).
pub(crate) fn entity_in(
    frame: &str,
    ts: Timestamp,
    id: &str,
    metadata: &[(&str, String)],
) -> SceneEntity {
    SceneEntity {
        timestamp: Some(ts),
        frame_id: frame.into(),
        id: id.into(),
        lifetime: None, // until the next plan replaces or deletes it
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
/// `work_plane`, `work_surface` and `tool_path`: the support polygon and the critical lines
/// at `limits.critical_percent` (the polygon scaled about S by 1 − λ/100,
/// `zmp::SupportPolygon::critical_polygon`) on the ground, the worked plane around the
/// region (translucent grey, [`WORK_PLANE_MARGIN_M`] beyond it), the region rectangle on it
/// (two translucent blue triangles and its outline) and the tool path through every
/// sample's `tool_position` (yellow while grinding, grey in the air).
pub(crate) fn plan_scene(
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

    let kind = serde_json::to_value(plan.surface.kind)
        .ok()
        .and_then(|k| k.as_str().map(String::from));
    let surface_meta = meta(kind.map(|k| ("kind", k)));
    let mut plane = entity(ts, "work_plane", &surface_meta);
    plane.triangles.push(quad(
        region_corners(&plan.surface, WORK_PLANE_MARGIN_M, -WORK_PLANE_BEHIND_M),
        WORK_PLANE,
    ));
    let mut surface = entity(ts, "work_surface", &surface_meta);
    let corners = region_corners(&plan.surface, 0.0, 0.0);
    surface.triangles.push(quad(corners, SURFACE));
    surface
        .lines
        .push(closed_loop(corners.to_vec(), REGION_EDGE));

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
        entities: vec![support, lines, plane, surface, path],
    })
}

/// Corners of the surface's region grown by `margin` on every side and moved `height` along
/// the normal, counter-clockwise in (u, v).
fn region_corners(s: &planner::plan::SurfaceInfo, margin: f64, height: f64) -> [Point3; 4] {
    let [u0, v0, u1, v1] = s.region;
    let corner = |u: f64, v: f64| {
        let c = |k: usize| s.origin[k] + u * s.x_axis[k] + v * s.y_axis[k] + height * s.normal[k];
        point(c(0), c(1), c(2))
    };
    let (lo_u, lo_v, hi_u, hi_v) = (u0 - margin, v0 - margin, u1 + margin, v1 + margin);
    [
        corner(lo_u, lo_v),
        corner(hi_u, lo_v),
        corner(hi_u, hi_v),
        corner(lo_u, hi_v),
    ]
}

/// A quadrilateral a b c d as two triangles a b c, a c d.
fn quad([a, b, c, d]: [Point3; 4], color: Color) -> TriangleListPrimitive {
    TriangleListPrimitive {
        pose: identity(),
        points: vec![a, b, c, a, c, d],
        color: Some(color),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

/// The ZMP of a sample as a sphere at (x, y, 0): green when min(s_long, s_lat) ≥ the
/// critical line, red otherwise. On lift-off (no ZMP) the marker is deleted instead.
pub(crate) fn zmp_marker(
    sample: &planner::Sample,
    critical_percent: f64,
    ts: Timestamp,
) -> SceneUpdate {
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
        pose: Some(pose([x, y, 0.0], [0.0, 0.0, 0.0, 1.0])),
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
