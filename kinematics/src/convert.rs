//! Conversions at the edge: KDL frames (as the shim lays them out) and URDF poses to and from
//! `nalgebra::Isometry3<f64>`, the one pose type of Relay; IK options to the shim's parameters.

use kdl_sys::{kdl_shim_frame, kdl_shim_ik_params};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::ik_options::IkOptions;

/// A shim frame (row-major rotation, translation) from an isometry.
pub(crate) fn frame_from_isometry(iso: &Isometry3<f64>) -> kdl_shim_frame {
    let m = iso.rotation.to_rotation_matrix();
    let mut rotation = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            rotation[r * 3 + c] = m[(r, c)];
        }
    }
    let t = &iso.translation.vector;
    kdl_shim_frame {
        rotation,
        translation: [t.x, t.y, t.z],
    }
}

/// An isometry from a shim frame. KDL's rotations are orthonormal up to rounding, so the matrix
/// is converted exactly (no re-orthonormalisation iterations).
pub(crate) fn isometry_from_frame(f: &kdl_shim_frame) -> Isometry3<f64> {
    let m = Matrix3::from_row_slice(&f.rotation);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
    let [x, y, z] = f.translation;
    Isometry3::from_parts(Translation3::new(x, y, z), rotation)
}

/// The isometry of a URDF `<origin xyz rpy>`: rotation Rz(yaw) * Ry(pitch) * Rx(roll) (fixed
/// axes X, Y, Z), then the translation.
pub(crate) fn isometry_from_urdf_pose(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

/// A URDF vector as nalgebra's.
pub(crate) fn vector_from_urdf(v: &urdf_rs::Vec3) -> Vector3<f64> {
    Vector3::from(v.0)
}

/// The shim's view of IK options (`enforce_limits` is applied in Rust).
pub(crate) fn ik_params(options: &IkOptions) -> kdl_shim_ik_params {
    kdl_shim_ik_params {
        max_iterations: options.max_iterations,
        eps: options.eps,
        eps_joints: options.lma_eps_joints,
        weights: options.lma_weights,
        vel_eps: options.nr_jl_vel_eps,
        vel_max_iterations: options.nr_jl_vel_max_iterations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn frame_round_trip() {
        let iso = Isometry3::from_parts(
            Translation3::new(0.1, -2.0, 3.5),
            UnitQuaternion::from_euler_angles(0.3, -1.1, 2.4),
        );
        let back = isometry_from_frame(&frame_from_isometry(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-15);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-12);
    }

    #[test]
    fn frame_layout_is_row_major() {
        // 90 degrees about z: x axis -> y axis. Row-major: R = [[0,-1,0],[1,0,0],[0,0,1]].
        let iso = Isometry3::from_parts(
            Translation3::new(1.0, 2.0, 3.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2),
        );
        let f = frame_from_isometry(&iso);
        let expected = [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        for (a, b) in f.rotation.iter().zip(expected) {
            assert!((a - b).abs() < 1e-15, "{:?}", f.rotation);
        }
        assert_eq!(f.translation, [1.0, 2.0, 3.0]);
    }

    #[test]
    fn urdf_rpy_is_fixed_axis_xyz() {
        let pose = urdf_rs::Pose {
            xyz: urdf_rs::Vec3([1.0, 0.0, 0.0]),
            rpy: urdf_rs::Vec3([0.2, 0.3, 0.4]),
        };
        let iso = isometry_from_urdf_pose(&pose);
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.4);
        let ry = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.3);
        let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.2);
        assert!(iso.rotation.angle_to(&(rz * ry * rx)) < 1e-12);
        assert_eq!(iso.translation.vector, Vector3::new(1.0, 0.0, 0.0));
    }
}
