//! The scene entities of a log snapshot as flat pieces in S: polygons, line segments and
//! balls, each placed through its entity's frame (`/tf` up to S) and its primitive's pose.
//! Nothing else goes into the picture.

use foxglove::schemas::{line_primitive, Color, Point3 as FgPoint, Pose, SceneEntity};
use nalgebra::{Isometry3, Point3, Vector3};
use plan_log::snapshot::{isometry, Snapshot};

/// Sides of a drawn cylinder.
const CYLINDER_SIDES: usize = 32;

pub type Rgba = [f64; 4];

pub enum Shape {
    /// A flat polygon; `normal` (outward) for a face of a closed solid, drawn only when it
    /// faces the viewer; `None` for a sheet, drawn either way.
    Polygon {
        pts: Vec<Point3<f64>>,
        normal: Option<Vector3<f64>>,
    },
    Segment([Point3<f64>; 2]),
    Ball {
        centre: Point3<f64>,
        radius: f64,
    },
}

pub struct Piece {
    pub shape: Shape,
    pub color: Rgba,
}

impl Piece {
    /// The points that place the piece (a ball's centre).
    pub fn points(&self) -> Vec<&Point3<f64>> {
        match &self.shape {
            Shape::Polygon { pts, .. } => pts.iter().collect(),
            Shape::Segment(ends) => ends.iter().collect(),
            Shape::Ball { centre, .. } => vec![centre],
        }
    }
}

/// What a snapshot turns into, with counts for the caption and the tests.
#[derive(Default)]
pub struct Pieces {
    pub pieces: Vec<Piece>,
    /// Foxglove primitives (cubes, cylinders, spheres, line and triangle lists) drawn.
    pub primitives: usize,
    /// Ids of entities whose frame has no `/tf` path to S (not drawn).
    pub unplaced: Vec<String>,
    /// Primitives of kinds this picture does not draw (arrows, texts, models).
    pub skipped: usize,
}

pub fn pieces(snap: &Snapshot) -> Pieces {
    let mut out = Pieces::default();
    for (_, e) in &snap.entities {
        match snap.pose_in_s(&e.frame_id) {
            Some(frame) => add_entity(&mut out, e, &frame),
            None => out.unplaced.push(e.id.clone()),
        }
    }
    out
}

fn rgba(c: &Option<Color>) -> Rgba {
    c.as_ref()
        .map_or([0.5, 0.5, 0.5, 1.0], |c| [c.r, c.g, c.b, c.a])
}

/// World pose of a primitive: its entity's frame times its own pose; `None` when the pose is
/// missing or unusable.
fn placed(frame: &Isometry3<f64>, pose: &Option<Pose>) -> Option<Isometry3<f64>> {
    pose.as_ref().and_then(isometry).map(|p| frame * p)
}

fn half(v: &Option<foxglove::schemas::Vector3>) -> Vector3<f64> {
    v.as_ref()
        .map_or(Vector3::zeros(), |v| Vector3::new(v.x, v.y, v.z) / 2.0)
}

fn add_entity(out: &mut Pieces, e: &SceneEntity, frame: &Isometry3<f64>) {
    out.skipped += e.arrows.len() + e.texts.len() + e.models.len();
    for c in &e.cubes {
        if let Some(at) = placed(frame, &c.pose) {
            out.primitives += 1;
            cube(&mut out.pieces, &at, half(&c.size), rgba(&c.color));
        }
    }
    for c in &e.cylinders {
        if let Some(at) = placed(frame, &c.pose) {
            out.primitives += 1;
            let scales = (c.bottom_scale, c.top_scale);
            cylinder(&mut out.pieces, &at, half(&c.size), scales, rgba(&c.color));
        }
    }
    for s in &e.spheres {
        if let Some(at) = placed(frame, &s.pose) {
            out.primitives += 1;
            let h = half(&s.size);
            out.pieces.push(Piece {
                shape: Shape::Ball {
                    centre: at * Point3::origin(),
                    radius: h.x.max(h.y).max(h.z),
                },
                color: rgba(&s.color),
            });
        }
    }
    for l in &e.lines {
        if let Some(at) = placed(frame, &l.pose) {
            out.primitives += 1;
            lines(&mut out.pieces, &at, l);
        }
    }
    for t in &e.triangles {
        if let Some(at) = placed(frame, &t.pose) {
            out.primitives += 1;
            let pts = indexed(&t.points, &t.indices);
            for (k, tri) in pts.chunks_exact(3).enumerate() {
                let color = per_vertex(&t.colors, &t.indices, 3 * k).unwrap_or(rgba(&t.color));
                let pts = tri.iter().map(|p| at * point(p)).collect();
                let shape = Shape::Polygon { pts, normal: None };
                out.pieces.push(Piece { shape, color });
            }
        }
    }
}

fn point(p: &FgPoint) -> Point3<f64> {
    Point3::new(p.x, p.y, p.z)
}

/// The points in drawing order: `indices` into `points` when given (bad indices dropped).
fn indexed<'a>(points: &'a [FgPoint], indices: &[u32]) -> Vec<&'a FgPoint> {
    if indices.is_empty() {
        points.iter().collect()
    } else {
        indices
            .iter()
            .filter_map(|&i| points.get(i as usize))
            .collect()
    }
}

/// The colour of the `k`-th drawn vertex when the primitive colours its vertices.
fn per_vertex(colors: &[Color], indices: &[u32], k: usize) -> Option<Rgba> {
    let i = if indices.is_empty() {
        k
    } else {
        *indices.get(k)? as usize
    };
    colors.get(i).map(|c| [c.r, c.g, c.b, c.a])
}

fn lines(out: &mut Vec<Piece>, at: &Isometry3<f64>, l: &foxglove::schemas::LinePrimitive) {
    let pts = indexed(&l.points, &l.indices);
    let n = pts.len();
    let pairs: Vec<(usize, usize)> = match line_primitive::Type::try_from(l.r#type) {
        Ok(line_primitive::Type::LineList) => (0..n / 2).map(|k| (2 * k, 2 * k + 1)).collect(),
        Ok(line_primitive::Type::LineLoop) => (0..n).map(|k| (k, (k + 1) % n)).collect(),
        _ => (1..n).map(|k| (k - 1, k)).collect(),
    };
    for (a, b) in pairs {
        let color = per_vertex(&l.colors, &l.indices, a).unwrap_or(rgba(&l.color));
        let shape = Shape::Segment([at * point(pts[a]), at * point(pts[b])]);
        out.push(Piece { shape, color });
    }
}

fn cube(out: &mut Vec<Piece>, at: &Isometry3<f64>, h: Vector3<f64>, color: Rgba) {
    // Each face: its axis and side, and the two other axes spanning it.
    for axis in 0..3 {
        let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [-1.0, 1.0] {
            let corner = |a: f64, b: f64| {
                let mut v = Vector3::zeros();
                v[axis] = side * h[axis];
                v[i] = a * h[i];
                v[j] = b * h[j];
                at * Point3::from(v)
            };
            let pts = vec![
                corner(-1.0, -1.0),
                corner(1.0, -1.0),
                corner(1.0, 1.0),
                corner(-1.0, 1.0),
            ];
            let mut n = Vector3::zeros();
            n[axis] = side;
            let normal = Some(at.rotation * n);
            out.push(Piece {
                shape: Shape::Polygon { pts, normal },
                color,
            });
        }
    }
}

/// A cylinder about its z axis in its bounding box `2h`, the faces' diameters scaled by
/// `(bottom, top)` as Foxglove's cylinder does.
fn cylinder(
    out: &mut Vec<Piece>,
    at: &Isometry3<f64>,
    h: Vector3<f64>,
    (bottom, top): (f64, f64),
    color: Rgba,
) {
    let ring = |scale: f64, z: f64| -> Vec<Point3<f64>> {
        (0..CYLINDER_SIDES)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / CYLINDER_SIDES as f64;
                at * Point3::new(scale * h.x * a.cos(), scale * h.y * a.sin(), z)
            })
            .collect()
    };
    let (low, high) = (ring(bottom, -h.z), ring(top, h.z));
    for k in 0..CYLINDER_SIDES {
        let k1 = (k + 1) % CYLINDER_SIDES;
        let mid = std::f64::consts::TAU * (k as f64 + 0.5) / CYLINDER_SIDES as f64;
        let normal = Some(at.rotation * Vector3::new(mid.cos(), mid.sin(), 0.0));
        let pts = vec![low[k], low[k1], high[k1], high[k]];
        out.push(Piece {
            shape: Shape::Polygon { pts, normal },
            color,
        });
    }
    for (pts, z) in [(low, -1.0), (high, 1.0)] {
        let normal = Some(at.rotation * Vector3::new(0.0, 0.0, z));
        out.push(Piece {
            shape: Shape::Polygon { pts, normal },
            color,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// Foxglove primitives of an entity that the picture draws.
    fn drawable(e: &SceneEntity) -> usize {
        e.cubes.len() + e.cylinders.len() + e.spheres.len() + e.lines.len() + e.triangles.len()
    }

    #[test]
    fn every_primitive_of_the_log_is_drawn_where_tf_puts_it() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let sc = planner::Scenario::load(&root.join("examples/wall.yaml")).unwrap();
        let plan = sc.solve().map(planner::Trajectory::into_plan).unwrap();
        let dir = std::env::temp_dir().join(format!("zmpath-pieces-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("wall.mcap");
        let mut log = plan_log::PlanLog::create(&path).unwrap();
        log.write_plan(&serde_json::Value::Null, &plan).unwrap();
        log.finish().unwrap();

        // The first sample always has its /tf.
        let sample = &plan.samples[0];
        let snap = Snapshot::read(&path, Some(0)).unwrap();
        let all = pieces(&snap);
        let in_log: usize = snap.entities.iter().map(|(_, e)| drawable(e)).sum();
        assert_eq!(all.primitives, in_log);
        assert!(all.unplaced.is_empty() && all.skipped == 0);

        // The disc's pieces: its face (the tool frame's x-y plane) is centred on the
        // sample's tool position, its rim and back within reach of it.
        let disc = snap
            .entities
            .iter()
            .filter(|(_, e)| e.id == "disc")
            .map(|(t, e)| (t.clone(), e.clone()))
            .collect();
        let only_disc = Snapshot {
            entities: disc,
            frames: snap.frames.clone(),
            ..Default::default()
        };
        let disc = pieces(&only_disc);
        assert_eq!(disc.pieces.len(), CYLINDER_SIDES + 2);
        let tool = nalgebra::Vector3::from(sample.tool_position);
        let (r, t) = (plan.path.disc_diameter_m / 2.0, plan.path.disc_thickness_m);
        let reach = (r * r + t * t).sqrt();
        let far = disc
            .pieces
            .iter()
            .flat_map(Piece::points)
            .map(|p| (p.coords - tool).norm())
            .fold(0.0, f64::max);
        assert!((far - reach).abs() < 1e-6, "{far} vs {reach}");
        let Some(Piece {
            shape: Shape::Polygon { pts: face, .. },
            ..
        }) = disc.pieces.last()
        else {
            panic!("the face is the last cap")
        };
        let centre = face
            .iter()
            .map(|p| p.coords)
            .sum::<nalgebra::Vector3<f64>>()
            / face.len() as f64;
        assert!((centre - tool).norm() < 1e-6, "{centre:?} vs {tool:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
