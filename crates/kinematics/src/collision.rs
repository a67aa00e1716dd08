//! Self-collision and room-collision checks with parry3d-f64 convex primitives.

use nalgebra::{Isometry3, Unit, UnitQuaternion, Vector3};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, Segment, Shape};

use crate::error::ModelError;
use crate::fk::KinState;
use crate::model::{CollisionPrimitive, Primitive, Robot};
use crate::JointVector;

/// A room surface: points with `normal · (x − point) < 0` are inside the wall/floor/ceiling.
#[derive(Debug, Clone)]
pub struct Plane {
    /// The plane's name (for messages).
    pub name: String,
    /// A point on the plane.
    pub point: Vector3<f64>,
    /// Unit normal pointing into the room (free space).
    pub normal: Unit<Vector3<f64>>,
}

impl Plane {
    /// The plane through `point` with room-side normal `normal`.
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
    /// Two links of the robot touch.
    Links {
        /// One link's name.
        a: String,
        /// The other's.
        b: String,
    },
    /// A link reaches behind a room plane.
    Plane {
        /// The link's name.
        link: String,
        /// The plane's name.
        plane: String,
    },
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

/// Which part of the robot a collision shape belongs to, for the clearance rules: only the
/// disc face may touch the worked surface, the rigid tool body behind it only within a
/// tolerance, every other link keeps its distance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// The grinding disc (a solid cylinder added from the sidecar's disc data).
    Disc,
    /// The rigid grinder body: the URDF collision shapes of the tool link.
    Tool,
    /// Every other moving link.
    Link,
    /// The base and what is fixed to it (stands on the ground; never tested against planes).
    Base,
}

/// The grinding disc: a solid cylinder whose face is the tool frame's x-y plane, its
/// thickness behind the face (along the tool's −z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Disc diameter (m).
    pub diameter_m: f64,
    /// Disc thickness behind its face (m).
    pub thickness_m: f64,
}

struct LinkShape {
    body: usize,
    part: Part,
    /// The shape as URDF describes it (pose in the body frame, geometry), for display.
    primitive: CollisionPrimitive,
    local: Isometry3<f64>,
    shape: Box<dyn Shape>,
    /// Radius of a sphere about the shape's local origin that contains it (cheap pre-test).
    bound: f64,
    /// A capsule enclosing the shape, as an axis segment (ends in the body's frame) and a
    /// radius: a cheap, exact pre-test.
    capsule_ends: [nalgebra::Point3<f64>; 2],
    capsule_radius: f64,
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
    pub fn new(
        robot: &Robot,
        ignore: &[(String, String)],
        disc: Option<Disc>,
    ) -> Result<Self, ModelError> {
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
        let disc_primitive = disc.map(|d| CollisionPrimitive {
            origin: Isometry3::translation(0.0, 0.0, -d.thickness_m / 2.0),
            geometry: Primitive::Cylinder {
                radius: d.diameter_m / 2.0,
                length: d.thickness_m,
            },
        });
        let listed = robot
            .bodies
            .iter()
            .enumerate()
            .flat_map(|(k, body)| body.collision.iter().map(move |c| (k, c, false)));
        let disc_shape = disc_primitive.iter().map(|c| (robot.tool_body, c, true));
        for (k, c, is_disc) in listed.chain(disc_shape) {
            let part = if is_disc {
                Part::Disc
            } else if robot.rigid_group[k] == 0 {
                Part::Base
            } else if k == robot.tool_body {
                Part::Tool
            } else {
                Part::Link
            };
            {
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
                let (capsule_ends, capsule_radius) = enclosing_capsule(&c.geometry);
                shapes.push(LinkShape {
                    part,
                    primitive: c.clone(),
                    capsule_ends: capsule_ends.map(|end| c.origin * nalgebra::Point3::from(end)),
                    capsule_radius,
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
                // The disc sits in front of the grinder body and within its radius: a link
                // reaching it from the arm's side meets the body first, so self-collision pairs
                // use the body; the disc counts against the room's planes (clearance).
                let disc = shapes[i].part == Part::Disc || shapes[j].part == Part::Disc;
                let skip = disc
                    || ga.abs_diff(gb) <= 1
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

    /// Number of collision shapes (URDF primitives plus the disc).
    pub fn shape_count(&self) -> usize {
        self.shapes.len()
    }

    /// The part shape `k` belongs to.
    pub fn part(&self, k: usize) -> Part {
        self.shapes[k].part
    }

    /// The body shape `k` is attached to.
    pub fn body(&self, k: usize) -> usize {
        self.shapes[k].body
    }

    /// Every shape in order: its body, its part and the primitive as URDF describes it (the
    /// disc as the cylinder it is tested as), so that a picture can show what is collided.
    pub fn primitives(&self) -> impl Iterator<Item = (usize, Part, &CollisionPrimitive)> {
        self.shapes.iter().map(|s| (s.body, s.part, &s.primitive))
    }

    /// Signed distance from `plane` of shape `k`'s deepest point (negative: behind the plane),
    /// at the state in `ws` (after forward kinematics). When the shape's bounding sphere is
    /// already more than `enough` in front of the plane, that (smaller) bound is returned
    /// instead of the exact value: callers only compare it with `enough`.
    pub fn plane_distance(&self, ws: &KinState, k: usize, plane: &Plane, enough: f64) -> f64 {
        let s = &self.shapes[k];
        let pose = s.pose(ws);
        let sphere = plane.signed_distance(&pose.translation.vector) - s.bound;
        if sphere > enough {
            return sphere;
        }
        match s.shape.as_support_map() {
            Some(support) => plane.signed_distance(
                &support
                    .support_point(&pose, &(-plane.normal.into_inner()))
                    .coords,
            ),
            // Every primitive built here is a support map; anything else counts as touching.
            None => f64::NEG_INFINITY,
        }
    }

    /// A distance no point of any shape can be from any joint axis, in any configuration:
    /// the chain's joint offsets and prismatic travel plus the farthest shape's reach.
    pub fn reach_bound(&self, robot: &Robot) -> f64 {
        let chain: f64 = robot
            .joints
            .iter()
            .map(|j| j.origin.translation.vector.norm())
            .sum();
        let travel: f64 = (0..robot.dof())
            .filter(|&i| {
                robot.joints[robot.dof_joint[i]].kind == crate::model::JointKind::Prismatic
            })
            .map(|i| robot.lower[i].abs().max(robot.upper[i].abs()))
            .sum();
        let shape = self
            .shapes
            .iter()
            .map(|s| s.local.translation.vector.norm() + s.bound)
            .fold(0.0, f64::max);
        chain + travel + shape
    }

    /// The point of shape `k` furthest along world direction `dir` at the state in `ws`.
    pub fn support_point(
        &self,
        ws: &KinState,
        k: usize,
        dir: &Vector3<f64>,
    ) -> Option<Vector3<f64>> {
        let s = &self.shapes[k];
        let support = s.shape.as_support_map()?;
        Some(support.support_point(&s.pose(ws), dir).coords)
    }

    /// Upper bound on how far any point of shape `k` can move while the joints move by at
    /// most `dq_abs` (each joint monotonically) from the pose in `ws`. A point at distance r
    /// from a revolute axis moves at most |Δq|·r; r itself can grow by the displacement, so
    /// with θ = Σ|Δq| over revolute joints, δ ≤ (Σ|Δqₖ|·rₖ + Σ|Δq_prismatic|) / (1 − θ).
    /// Infinite when θ ≥ 1 (no useful bound).
    pub fn sweep_bound(&self, robot: &Robot, ws: &KinState, k: usize, dq_abs: &JointVector) -> f64 {
        let s = &self.shapes[k];
        let centre = s.pose(ws).translation.vector;
        let (mut sum, mut theta) = (0.0, 0.0);
        for (i, &j) in robot.dof_joint.iter().enumerate() {
            // Only joints between the root and the shape's body move it.
            if j >= s.body || dq_abs[i] == 0.0 {
                continue;
            }
            let joint = &robot.joints[j];
            let origin = ws.pose[j + 1].translation.vector;
            match joint.kind {
                crate::model::JointKind::Prismatic => sum += dq_abs[i],
                _ => {
                    let off = centre - origin;
                    let r = (off - ws.axis[i] * ws.axis[i].dot(&off)).norm() + s.bound;
                    sum += dq_abs[i] * r;
                    theta += dq_abs[i];
                }
            }
        }
        if theta >= 1.0 {
            f64::INFINITY
        } else {
            sum / (1.0 - theta)
        }
    }

    /// Whether any checked pair of shapes intersects, by GJK on every pair with no
    /// pre-test: the slow reference [`CollisionModel::check`]'s pre-tests are tested against.
    pub fn links_intersect_exhaustive(&self, ws: &KinState) -> bool {
        self.pairs.iter().any(|&(i, j)| {
            let (a, b) = (&self.shapes[i], &self.shapes[j]);
            query::intersection_test(&a.pose(ws), a.shape.as_ref(), &b.pose(ws), b.shape.as_ref())
                .unwrap_or(true)
        })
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
        // The pre-tests need only each shape's capsule axis, placed once per shape (not once
        // per pair), on the stack: this runs for every path sample. Full poses are built
        // only for the few pairs that reach GJK.
        if self.shapes.len() <= PLACED_ON_STACK {
            let mut axes = [[Vector3::zeros(); 2]; PLACED_ON_STACK];
            for (axis, shape) in axes.iter_mut().zip(&self.shapes) {
                *axis = shape.world_axis(ws);
            }
            self.check_placed(robot, ws, planes, contact_plane, |k| axes[k])
        } else {
            self.check_placed(robot, ws, planes, contact_plane, |k| {
                self.shapes[k].world_axis(ws)
            })
        }
    }

    fn check_placed(
        &self,
        robot: &Robot,
        ws: &KinState,
        planes: &[Plane],
        contact_plane: Option<usize>,
        axis: impl Fn(usize) -> [Vector3<f64>; 2],
    ) -> Option<CollisionHit> {
        // The axis midpoint is the shape's local origin, the centre of its bounding sphere.
        let centre = |ends: &[Vector3<f64>; 2]| (ends[0] + ends[1]) * 0.5;
        for &(i, j) in &self.pairs {
            let (a, b) = (&self.shapes[i], &self.shapes[j]);
            let (ax_a, ax_b) = (axis(i), axis(j));
            let bound = a.bound + b.bound;
            if (centre(&ax_a) - centre(&ax_b)).norm_squared() > bound * bound {
                continue;
            }
            // Enclosing capsules apart ⇒ the shapes are apart (no GJK needed).
            let reach = a.capsule_radius + b.capsule_radius;
            if segment_distance_squared(&ax_a, &ax_b) > reach * reach {
                continue;
            }
            // Both shapes are convex primitives parry supports, so the query cannot fail;
            // treat an unsupported pair as colliding rather than silently passing it.
            if query::intersection_test(
                &a.pose(ws),
                a.shape.as_ref(),
                &b.pose(ws),
                b.shape.as_ref(),
            )
            .unwrap_or(true)
            {
                return Some(CollisionHit::Links {
                    a: robot.bodies[a.body].name.clone(),
                    b: robot.bodies[b.body].name.clone(),
                });
            }
        }
        for (k, s) in self.shapes.iter().enumerate() {
            if robot.rigid_group[s.body] == 0 {
                continue;
            }
            let c = centre(&axis(k));
            for (p, plane) in planes.iter().enumerate() {
                if s.body == robot.tool_body && contact_plane == Some(p) {
                    continue;
                }
                if plane.signed_distance(&c) > s.bound {
                    continue;
                }
                // Every primitive built above is a support map; a shape that is not counts as
                // colliding rather than passing unchecked.
                let inside = match s.shape.as_support_map() {
                    Some(support) => {
                        let deepest =
                            support.support_point(&s.pose(ws), &(-plane.normal.into_inner()));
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

/// Models with up to this many shapes place them in a stack array during a check.
const PLACED_ON_STACK: usize = 16;

impl LinkShape {
    /// World pose of the shape at the state in `ws`.
    fn pose(&self, ws: &KinState) -> Isometry3<f64> {
        ws.pose[self.body] * self.local
    }

    /// World positions of the enclosing capsule's axis ends.
    fn world_axis(&self, ws: &KinState) -> [Vector3<f64>; 2] {
        let body = &ws.pose[self.body];
        let r = body.rotation.to_rotation_matrix();
        self.capsule_ends
            .map(|end| r * end.coords + body.translation.vector)
    }
}

/// Axis segment (in the primitive's frame) and radius of a capsule that contains the
/// primitive: cylinders and capsules along their z axis, boxes along their longest side
/// with the half-diagonal of the cross-section as radius, spheres as a point.
fn enclosing_capsule(p: &Primitive) -> ([Vector3<f64>; 2], f64) {
    match *p {
        Primitive::Cylinder { radius, length } | Primitive::Capsule { radius, length } => {
            let h = Vector3::new(0.0, 0.0, length / 2.0);
            ([-h, h], radius)
        }
        Primitive::Sphere { radius } => ([Vector3::zeros(), Vector3::zeros()], radius),
        Primitive::Box { size } => {
            let k = size.imax();
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let mut h = Vector3::zeros();
            h[k] = size[k] / 2.0;
            (
                [-h, h],
                (size[i] * size[i] + size[j] * size[j]).sqrt() / 2.0,
            )
        }
    }
}

/// Squared distance between the segments `a` and `b` (end points), by parry's closest
/// points (Ericson, Real-Time Collision Detection, §5.1.9); a zero-length segment is a point.
fn segment_distance_squared(a: &[Vector3<f64>; 2], b: &[Vector3<f64>; 2]) -> f64 {
    let a = Segment::new(a[0].into(), a[1].into());
    let b = Segment::new(b[0].into(), b[1].into());
    let (la, lb) = query::details::closest_points_segment_segment_with_locations_nD(
        (&a.a, &a.b),
        (&b.a, &b.b),
    );
    nalgebra::distance_squared(&a.point_at(&la), &b.point_at(&lb))
}

#[cfg(test)]
mod tests {
    use super::segment_distance_squared;
    use nalgebra::Vector3;

    /// Squared distance by ternary search over the first segment's parameter, the second's
    /// closest parameter exact for each (the squared distance is convex in both).
    fn reference(a: &[Vector3<f64>; 2], b: &[Vector3<f64>; 2]) -> f64 {
        let (da, db) = (a[1] - a[0], b[1] - b[0]);
        let at = |s: f64| {
            let p = a[0] + da * s;
            let e = db.norm_squared();
            let t = if e > 0.0 {
                (db.dot(&(p - b[0])) / e).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (b[0] + db * t)).norm_squared()
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..200 {
            let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if at(m1) <= at(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        at(0.5 * (lo + hi)).min(at(0.0)).min(at(1.0))
    }

    /// Name, the two segments' end points, squared distance by hand where it is round.
    type Case = (&'static str, [[f64; 3]; 4], Option<f64>);

    /// Crossing, parallel, anti-parallel, collinear, nearly parallel, long parallel up to
    /// rounding (a·e − b² of order 1e-11, not 0), zero-length and nearly zero-length segments.
    #[rustfmt::skip]
    const CASES: [Case; 11] = [
        ("crossing", [[-1., 0., 0.], [1., 0., 0.], [0., -1., 2.], [0., 1., 2.]], Some(4.0)),
        ("parallel overlapping", [[0., 0., 0.], [2., 0., 0.], [1., 0.5, 0.], [3., 0.5, 0.]], Some(0.25)),
        ("parallel apart", [[0., 0., 0.], [1., 0., 0.], [2., 1., 0.], [3., 1., 0.]], Some(2.0)),
        ("anti-parallel", [[0., 0., 0.], [2., 0., 0.], [3., 0.5, 0.], [1., 0.5, 0.]], Some(0.25)),
        ("collinear gap", [[0., 0., 0.], [1., 0., 0.], [2., 0., 0.], [3., 0., 0.]], Some(1.0)),
        ("nearly parallel", [[0., 0., 0.], [10., 0., 0.], [5., 0.3, 0.], [15., 0.30000001, 0.]], None),
        ("long parallel", [[0., 0., 0.], [30., 0.1, 0.7], [15., 1.1, 0.2], [24., 1.13, 0.41]], None),
        ("point to segment", [[0.5, 1., 0.], [0.5, 1., 0.], [0., 0., 0.], [1., 0., 0.]], Some(1.0)),
        ("segment to point", [[0., 0., 0.], [1., 0., 0.], [2., 1., 0.], [2., 1., 0.]], Some(2.0)),
        ("two points", [[1., 2., 3.], [1., 2., 3.], [1., 2., 5.], [1., 2., 5.]], Some(4.0)),
        ("tiny segment", [[0., 0., 0.], [2e-8, 0., 0.], [1e-8, 1., 0.], [1e-8, 2., 0.]], Some(1.0)),
    ];

    #[test]
    fn segment_distances_match_hand_values_and_a_search_on_degenerate_inputs() {
        for (name, p, hand) in CASES {
            let [a0, a1, b0, b1] = p.map(Vector3::from);
            let (a, b) = ([a0, a1], [b0, b1]);
            let d = segment_distance_squared(&a, &b);
            let r = reference(&a, &b);
            assert!(
                (d - r).abs() <= 1e-12 * r.max(1.0),
                "{name}: {d} vs search {r}"
            );
            if let Some(h) = hand {
                assert!((d - h).abs() < 1e-12, "{name}: {d} vs hand {h}");
            }
        }
    }
}
