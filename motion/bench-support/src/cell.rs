//! The Panda cell: 1 to 8 Pandas round a shared table, the multi-arm benchmark scene.
use std::path::Path;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use motion::scene::{Geometry, Scene, SceneError, World};

/// The benchmark cell: `arms` (1 to 8) Pandas from `urdf` (tool `panda_hand_tcp`) named
/// `arm0`, `arm1`, ..., their bases on a circle around a shared round table, facing its
/// centre, neighbouring bases 1.0 m apart (circle radius `0.5 / sin(pi / arms)`: 0.5 m for 2
/// arms, 0.577 m for 3, 0.707 m for 4), so the workspaces (0.855 m reach) overlap over the
/// table. The table top is at z = 0 (the bases' height), 5 cm thick, its radius 0.2 m short of
/// the bases. Every arm stands at Franka's ready pose `[0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4]`; a
/// 1 cm safety margin.
pub fn panda_cell(urdf: impl AsRef<Path>, arms: usize) -> Result<Scene, SceneError> {
    let world = panda_cell_world(urdf, arms)?;
    let ready = [
        0.0,
        -std::f64::consts::FRAC_PI_4,
        0.0,
        -3.0 * std::f64::consts::FRAC_PI_4,
        0.0,
        std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_4,
    ];
    let mut s = world.into_scene();
    for i in 0..arms {
        s.set_configuration(&format!("arm{i}"), &ready)?;
    }
    Ok(s)
}

/// The world of [`panda_cell`] (every arm at its home configuration in its initial state).
pub fn panda_cell_world(urdf: impl AsRef<Path>, arms: usize) -> Result<World, SceneError> {
    if !(1..=8).contains(&arms) {
        return Err(SceneError::InvalidArgument(format!(
            "the Panda cell has 1 to 8 arms, not {arms}"
        )));
    }
    let radius = if arms == 1 {
        0.5
    } else {
        0.5 / (std::f64::consts::PI / arms as f64).sin()
    };
    let model = urdf_rs::read_file(urdf.as_ref()).map_err(|e| SceneError::UrdfFile {
        path: urdf.as_ref().to_path_buf(),
        message: e.to_string(),
    })?;
    let mut s = World::new();
    for i in 0..arms {
        let a = std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / arms as f64;
        let base = Isometry3::from_parts(
            Translation3::new(radius * a.cos(), radius * a.sin(), 0.0),
            // Facing the centre: the base's x axis points from the base to the origin.
            UnitQuaternion::from_euler_angles(0.0, 0.0, a + std::f64::consts::PI),
        );
        let id = format!("arm{i}");
        s.add_robot_from_model(&id, &model, "panda_link0", "panda_hand_tcp", base)?;
    }
    s.add_obstacle(
        "table",
        Geometry::Cylinder {
            radius: radius - 0.2,
            length: 0.05,
        },
        Isometry3::translation(0.0, 0.0, -0.025),
    )?;
    s.set_safety_margin(0.01)?;
    Ok(s)
}
