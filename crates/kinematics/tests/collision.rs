//! Collision checks against hand-placed situations.
mod common;
use common::load;
use kinematics::{forward_kinematics, CollisionHit, KinState, Plane};
use nalgebra::Vector3;

#[test]
fn home_is_free_and_a_wall_through_the_arm_is_hit() {
    for name in ["v1", "v2"] {
        let d = load(name);
        let r = &d.robot;
        let mut ws = KinState::new(r);
        forward_kinematics(r, &mut ws, &d.home_q);
        assert_eq!(
            d.collision.check(r, &ws, &[], None),
            None,
            "{name}: home must be collision-free"
        );
        let tool_x = ws.tool_pose(r).translation.vector.x;
        // A wall 5 cm behind the disc cuts through the wrist.
        let wall = Plane::new(
            "wall",
            Vector3::new(tool_x - 0.05, 0.0, 0.0),
            -Vector3::x_axis(),
        );
        let hit = d.collision.check(r, &ws, std::slice::from_ref(&wall), None);
        assert!(
            matches!(hit, Some(CollisionHit::Plane { .. })),
            "{name}: {hit:?}"
        );
        // A wall exactly at the disc face touches only the tool, which may touch the surface it grinds.
        let touching = Plane::new(
            "wall",
            Vector3::new(tool_x + 1e-6, 0.0, 0.0),
            -Vector3::x_axis(),
        );
        assert_eq!(
            d.collision
                .check(r, &ws, std::slice::from_ref(&touching), Some(0)),
            None,
            "{name}"
        );
        // The ground far below the arm is never hit; a floor raised to the disc centre is.
        let ground = Plane::new("ground", Vector3::zeros(), Vector3::z_axis());
        assert_eq!(
            d.collision
                .check(r, &ws, std::slice::from_ref(&ground), None),
            None
        );
        let tool_z = ws.tool_pose(r).translation.vector.z;
        let raised = Plane::new("ground", Vector3::new(0.0, 0.0, tool_z), Vector3::z_axis());
        assert!(
            d.collision
                .check(r, &ws, std::slice::from_ref(&raised), None)
                .is_some(),
            "{name}"
        );
    }
}

#[test]
fn arm_folded_into_the_base_collides() {
    let d = load("v1");
    let r = &d.robot;
    let mut ws = KinState::new(r);
    // Slider at its lowest, shoulder pitched straight down: the upper arm enters the base box.
    let mut q = d.home_q;
    q[0] = 0.5;
    q[2] = -1.5;
    q[3] = 0.0;
    forward_kinematics(r, &mut ws, &q);
    let hit = d.collision.check(r, &ws, &[], None);
    assert!(matches!(hit, Some(CollisionHit::Links { .. })), "{hit:?}");
}

#[test]
fn pre_tests_never_hide_a_collision() {
    // On random configurations, the fast check (bounding spheres and capsules before GJK)
    // agrees with GJK on every pair.
    for name in ["v1", "v2"] {
        let d = load(name);
        let r = &d.robot;
        let mut ws = KinState::new(r);
        let mut rng = common::rng(23);
        let (mut hits, mut n) = (0, 0);
        while n < 3000 {
            let q = common::random_q(r, &mut rng);
            forward_kinematics(r, &mut ws, &q);
            let fast = matches!(
                d.collision.check(r, &ws, &[], None),
                Some(CollisionHit::Links { .. })
            );
            assert_eq!(
                fast,
                d.collision.links_intersect_exhaustive(&ws),
                "{name}: q = {:?}",
                q.as_slice()
            );
            hits += usize::from(fast);
            n += 1;
        }
        assert!(
            hits > 100 && hits < 2900,
            "{name}: the sample must contain both cases ({hits} colliding)"
        );
    }
}
