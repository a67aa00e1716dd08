//! Self-collision and room-collision checks with parry3d-f64 convex primitives.

use nalgebra::{Isometry3, Unit, UnitQuaternion, Vector3};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, Shape};

use crate::error::ModelError;
use crate::fk::KinState;
use crate::model::{Primitive, Robot};

/// A room surface: points with `normal · (x − point) < 0` are inside the wall/floor/ceiling.
#[derive(Debug, Clone)]
pub struct Plane {
    pub name: String,
    pub point: Vector3<f64>,
    /// Unit normal pointing into the room (free space).
    pub normal: Unit<Vector3<f64>>,
}

impl Plane {
    pub fn new(name: &str, point: Vector3<f64>, normal: Unit<Vector3<f64>>) -> Self {
        Plane {
            name: name.to_string(),
            point,
            normal,
        }
    }

    /// Signed distance of a point from the plane (positive in the room).
    pub fn signed_distance(&self, x: &Vector3<f64>) -> f64 {
        self.normal.dot(&(x - self.point))
    }
}

/// What collides with what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CollisionHit {
    Links { a: String, b: String },
    Plane { link: String, plane: String },
}

impl std::fmt::Display for CollisionHit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CollisionHit::Links { a, b } => write!(f, "link '{a}' collides with link '{b}'"),
            CollisionHit::Plane { link, plane } => {
                write!(f, "link '{link}' penetrates the {plane}")
            }
        }
    }
}

struct LinkShape {
    body: usize,
    local: Isometry3<f64>,
    shape: Box<dyn Shape>,
    /// Radius of a sphere about the shape's local origin that contains it (cheap pre-test).
    bound: f64,
}

/// Collision geometry of a robot, with the list of body pairs worth testing.
pub struct CollisionModel {
    shapes: Vec<LinkShape>,
    /// Pairs of indices into `shapes`.
    pairs: Vec<(usize, usize)>,
}

impl CollisionModel {
    /// Builds the shapes from the URDF `<collision>` primitives. Bodies of the same or of
    /// neighbouring rigid groups (joined by one joint) are never tested against each
    /// other; `ignore` lists further link pairs that may touch by design.
    pub fn new(robot: &Robot, ignore: &[(String, String)]) -> Result<Self, ModelError> {
        let mut ignored = Vec::new();
        for (a, b) in ignore {
            let find = |n: &str| {
                robot.body_index(n).ok_or_else(|| {
                    ModelError::invalid(
                        &robot.source,
                        format!("collision_ignore '{n}'"),
                        "no such link",
                    )
                })
            };
            ignored.push((find(a)?, find(b)?));
        }
        let mut shapes = Vec::new();
        for (k, body) in robot.bodies.iter().enumerate() {
            for c in &body.collision {
                let (shape, extra, bound): (Box<dyn Shape>, Isometry3<f64>, f64) = match c.geometry
                {
                    Primitive::Box { size } => (
                        Box::new(Cuboid::new(size / 2.0)),
                        Isometry3::identity(),
                        size.norm() / 2.0,
                    ),
                    // parry's cylinder axis is y; URDF's is z.
                    Primitive::Cylinder { radius, length } => (
                        Box::new(Cylinder::new(length / 2.0, radius)),
                        Isometry3::from_parts(
                            Default::default(),
                            UnitQuaternion::from_axis_angle(
                                &Vector3::x_axis(),
                                std::f64::consts::FRAC_PI_2,
                            ),
                        ),
                        (radius * radius + length * length / 4.0).sqrt(),
                    ),
                    Primitive::Capsule { radius, length } => (
                        Box::new(Capsule::new_z(length / 2.0, radius)),
                        Isometry3::identity(),
                        radius + length / 2.0,
                    ),
                    Primitive::Sphere { radius } => {
                        (Box::new(Ball::new(radius)), Isometry3::identity(), radius)
                    }
                };
                shapes.push(LinkShape {
                    body: k,
                    local: c.origin * extra,
                    shape,
                    bound,
                });
            }
        }
        let mut pairs = Vec::new();
        for i in 0..shapes.len() {
            for j in i + 1..shapes.len() {
                let (a, b) = (shapes[i].body, shapes[j].body);
                let (ga, gb) = (robot.rigid_group[a], robot.rigid_group[b]);
                let skip = ga.abs_diff(gb) <= 1
                    || ignored
                        .iter()
                        .any(|&(x, y)| (x, y) == (a, b) || (y, x) == (a, b));
                if !skip {
                    pairs.push((i, j));
                }
            }
        }
        Ok(CollisionModel { shapes, pairs })
    }

    /// Number of shape pairs tested for self-collision.
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// First collision found at the current state (after forward kinematics), if any.
    /// The base (rigid group 0) is not tested against the planes: it stands on the ground.
    /// The tool body is not tested against `contact_plane`, the surface it grinds.
    pub fn check(
        &self,
        robot: &Robot,
        ws: &KinState,
        planes: &[Plane],
        contact_plane: Option<usize>,
    ) -> Option<CollisionHit> {
        for &(i, j) in &self.pairs {
            let (a, b) = (&self.shapes[i], &self.shapes[j]);
            let pa = ws.pose[a.body] * a.local;
            let pb = ws.pose[b.body] * b.local;
            if (pa.translation.vector - pb.translation.vector).norm() > a.bound + b.bound {
                continue;
            }
            // Both shapes are convex primitives parry supports, so the query cannot fail;
            // treat an unsupported pair as colliding rather than silently passing it.
            if query::intersection_test(&pa, a.shape.as_ref(), &pb, b.shape.as_ref())
                .unwrap_or(true)
            {
                return Some(CollisionHit::Links {
                    a: robot.bodies[a.body].name.clone(),
                    b: robot.bodies[b.body].name.clone(),
                });
            }
        }
        for s in &self.shapes {
            if robot.rigid_group[s.body] == 0 {
                continue;
            }
            let pose = ws.pose[s.body] * s.local;
            for (p, plane) in planes.iter().enumerate() {
                if s.body == robot.tool_body && contact_plane == Some(p) {
                    continue;
                }
                if plane.signed_distance(&pose.translation.vector) > s.bound {
                    continue;
                }
                // Every primitive built above is a support map; a shape that is not counts as
                // colliding rather than passing unchecked.
                let inside = match s.shape.as_support_map() {
                    Some(support) => {
                        let deepest = support.support_point(&pose, &(-plane.normal.into_inner()));
                        plane.signed_distance(&deepest.coords) < 0.0
                    }
                    None => true,
                };
                if inside {
                    return Some(CollisionHit::Plane {
                        link: robot.bodies[s.body].name.clone(),
                        plane: plane.name.clone(),
                    });
                }
            }
        }
        None
    }
}
