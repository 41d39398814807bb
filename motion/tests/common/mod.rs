//! What motion's integration tests share: the robot models and the planar arm's test world.
#![allow(dead_code)] // each test binary uses a part

use motion::scene::{Geometry, World};
use nalgebra::{Isometry3, Translation3};

/// Franka Emika's Panda.
pub const PANDA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
/// The thesis's planar 3-link arm (links 0.3, 0.3, 0.15 m).
pub const PLANAR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../assets/robots/planar_3link.urdf"
);

/// The planar arm `arm` at the origin (tip `tool`) and a 0.1 x 0.1 x 0.5 m post at x = 0.45 m,
/// where the stretched arm points.
pub fn planar_arm_and_post() -> World {
    let mut world = World::new();
    world
        .add_robot("arm", PLANAR, "base_link", "tool", Isometry3::identity())
        .unwrap();
    world
        .add_obstacle(
            "post",
            Geometry::cuboid(0.1, 0.1, 0.5),
            Isometry3::from_parts(Translation3::new(0.45, 0.0, 0.0), Default::default()),
        )
        .unwrap();
    world
}
