//! `/zmpath/robot`: the robot's collision shapes as Foxglove scene entities, one entity per
//! shape of the collision model (the URDF's `<collision>` primitives and the disc), each in
//! its link's frame so that it moves with that frame's `/tf`.

use foxglove::schemas::{
    scene_entity_deletion, Color, CubePrimitive, CylinderPrimitive, Pose, SceneEntity,
    SceneEntityDeletion, SceneUpdate, SpherePrimitive, Timestamp, Vector3,
};
use kinematics::model::{CollisionPrimitive, Primitive};
use kinematics::Part;
use nalgebra::{Isometry3, Translation3};

use crate::robot::PlanRobot;
use crate::scene::{entity_in, pose, rgba};

/// Translucent: the support polygon, the critical lines and the ZMP lie under the base.
const BASE: Color = rgba(0.55, 0.55, 0.55, 0.45);
const LINK: Color = rgba(0.95, 0.5, 0.1, 1.0);
const TOOL: Color = rgba(0.4, 0.42, 0.48, 1.0);
const DISC: Color = rgba(0.85, 0.1, 0.1, 1.0);

/// Entity id of the grinding disc.
pub const DISC_ENTITY: &str = "disc";

/// The robot of a plan: first a deletion of every entity on the topic (the previous plan's
/// robot may have other links), then one entity per collision shape, in the collision
/// model's order. Ids are `<link>/collision/<k>` (k-th shape of that link, from 0) and
/// [`DISC_ENTITY`]; metadata names the link, the part (base, link, tool, disc) and the
/// shape.
pub(crate) fn robot_scene(plan_index: usize, robot: &PlanRobot, ts: Timestamp) -> SceneUpdate {
    let mut entities: Vec<SceneEntity> = Vec::new();
    let mut per_link = vec![0usize; robot.model.bodies.len()];
    for (body, part, primitive) in robot.collision.primitives() {
        let link = robot.link_name(body);
        let id = match part {
            Part::Disc => DISC_ENTITY.to_string(),
            _ => {
                let k = per_link.get_mut(body).map_or(0, |n| {
                    *n += 1;
                    *n - 1
                });
                format!("{link}/collision/{k}")
            }
        };
        let metadata = [
            ("plan_index", plan_index.to_string()),
            ("link", link.to_string()),
            ("part", part_name(part).to_string()),
            ("shape", describe(&primitive.geometry)),
        ];
        let mut e = entity_in(link, ts, &id, &metadata);
        add_primitive(&mut e, primitive, colour(part));
        entities.push(e);
    }
    SceneUpdate {
        deletions: vec![SceneEntityDeletion {
            timestamp: Some(ts),
            r#type: scene_entity_deletion::Type::All as i32,
            id: String::new(),
        }],
        entities,
    }
}

/// Foxglove primitives of one URDF primitive. Foxglove has no capsule: a cylinder and a
/// sphere on each end.
fn add_primitive(e: &mut SceneEntity, c: &CollisionPrimitive, color: Color) {
    let at = |iso: &Isometry3<f64>| -> Option<Pose> {
        let (t, r) = (&iso.translation.vector, &iso.rotation);
        Some(pose([t.x, t.y, t.z], [r.i, r.j, r.k, r.w]))
    };
    let color = Some(color);
    match c.geometry {
        Primitive::Box { size } => e.cubes.push(CubePrimitive {
            pose: at(&c.origin),
            size: Some(vector(size.x, size.y, size.z)),
            color,
        }),
        Primitive::Cylinder { radius, length } => {
            e.cylinders
                .push(cylinder(at(&c.origin), radius, length, color))
        }
        Primitive::Sphere { radius } => e.spheres.push(sphere(at(&c.origin), radius, color)),
        Primitive::Capsule { radius, length } => {
            e.cylinders
                .push(cylinder(at(&c.origin), radius, length, color));
            for end in [-0.5, 0.5] {
                let centre = c.origin * Translation3::new(0.0, 0.0, end * length);
                e.spheres.push(sphere(at(&centre), radius, color));
            }
        }
    }
}

fn vector(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x, y, z }
}

/// A URDF cylinder (axis z, `length` along it) as Foxglove's: flat faces normal to z, the
/// size its bounding box.
fn cylinder(
    pose: Option<Pose>,
    radius: f64,
    length: f64,
    color: Option<Color>,
) -> CylinderPrimitive {
    CylinderPrimitive {
        pose,
        size: Some(vector(2.0 * radius, 2.0 * radius, length)),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color,
    }
}

fn sphere(pose: Option<Pose>, radius: f64, color: Option<Color>) -> SpherePrimitive {
    let d = 2.0 * radius;
    SpherePrimitive {
        pose,
        size: Some(vector(d, d, d)),
        color,
    }
}

fn part_name(part: Part) -> &'static str {
    match part {
        Part::Base => "base",
        Part::Link => "link",
        Part::Tool => "tool",
        Part::Disc => "disc",
    }
}

fn colour(part: Part) -> Color {
    match part {
        Part::Base => BASE,
        Part::Link => LINK,
        Part::Tool => TOOL,
        Part::Disc => DISC,
    }
}

/// The shape as URDF writes it, e.g. `cylinder radius 0.045 length 0.54` (m).
fn describe(p: &Primitive) -> String {
    match *p {
        Primitive::Box { size } => format!("box size {} {} {}", size.x, size.y, size.z),
        Primitive::Cylinder { radius, length } => {
            format!("cylinder radius {radius} length {length}")
        }
        Primitive::Capsule { radius, length } => {
            format!("capsule radius {radius} length {length}")
        }
        Primitive::Sphere { radius } => format!("sphere radius {radius}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::{CollisionModel, Disc, Robot};

    const URDF: &str = r#"<robot name="t">
      <link name="base"><collision><geometry><box size="0.1 0.2 0.3"/></geometry></collision></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <link name="arm">
        <collision><origin xyz="0 0 0.2" rpy="0 1.5707963267948966 0"/>
          <geometry><capsule radius="0.05" length="0.3"/></geometry></collision>
        <collision><geometry><sphere radius="0.02"/></geometry></collision>
      </link>
    </robot>"#;

    #[test]
    fn a_capsule_is_a_cylinder_with_a_sphere_on_each_end() {
        let model = Robot::from_urdf_str(URDF, "t.urdf", "arm").unwrap();
        let disc = Disc {
            diameter_m: 0.1,
            thickness_m: 0.01,
        };
        let collision = CollisionModel::new(&model, &[], Some(disc)).unwrap();
        let robot = PlanRobot {
            urdf: URDF.into(),
            model,
            collision,
        };
        let u = robot_scene(0, &robot, Timestamp::new(0, 0));
        let ids: Vec<(&str, &str)> = u
            .entities
            .iter()
            .map(|e| (e.id.as_str(), e.frame_id.as_str()))
            .collect();
        assert_eq!(
            ids,
            [
                ("base/collision/0", "base"),
                ("arm/collision/0", "arm"),
                ("arm/collision/1", "arm"),
                ("disc", "arm")
            ]
        );
        let capsule = &u.entities[1];
        assert_eq!((capsule.cylinders.len(), capsule.spheres.len()), (1, 2));
        let cyl = capsule.cylinders[0].size.as_ref().unwrap();
        assert_eq!((cyl.x, cyl.y, cyl.z), (0.1, 0.1, 0.3));
        // The capsule's axis (its z) is the link's x after the 90° pitch: the end spheres sit
        // at (±0.15, 0, 0.2).
        let mut ends: Vec<[f64; 3]> = capsule
            .spheres
            .iter()
            .map(|s| {
                let p = s.pose.as_ref().unwrap().position.as_ref().unwrap();
                assert_eq!(s.size.as_ref().unwrap().x, 0.1);
                [p.x, p.y, p.z]
            })
            .collect();
        ends.sort_by(|a, b| a[0].total_cmp(&b[0]));
        for (got, want) in ends.iter().zip([[-0.15, 0.0, 0.2], [0.15, 0.0, 0.2]]) {
            assert!(
                got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-12),
                "{got:?}"
            );
        }
        let shape = |e: &SceneEntity| {
            e.metadata
                .iter()
                .find(|kv| kv.key == "shape")
                .map(|kv| kv.value.clone())
        };
        assert_eq!(
            shape(capsule).as_deref(),
            Some("capsule radius 0.05 length 0.3")
        );
        assert_eq!(u.entities[3].cylinders[0].size.as_ref().unwrap().x, 0.1);
    }
}
