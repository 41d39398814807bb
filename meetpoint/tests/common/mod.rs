//! Shared fixtures: the thesis's arms, and a verification of meet points that uses only the
//! chains' own FK (not the crate's code paths).
#![allow(dead_code)]

use std::f64::consts::FRAC_PI_2;
use std::path::PathBuf;

use kinematics::Chain;
use meetpoint::{HandoverProblem, MeetPoint};
use nalgebra::{Isometry3, Rotation3, UnitQuaternion, Vector3};

pub fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/robots")
}

pub fn planar() -> Chain {
    Chain::from_urdf_file(robots().join("planar_3link.urdf"), "base_link", "tool").unwrap()
}

/// The planar URDF's tool x runs along the last link: tool z (approach) = link x, tool y
/// (closing) = link z (out of the plane).
pub fn planar_tool() -> Isometry3<f64> {
    Isometry3::from_parts(
        Default::default(),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_basis_unchecked(&[
            Vector3::y(),
            Vector3::z(),
            Vector3::x(),
        ])),
    )
}

/// The thesis's planar bases `[x, y, yaw]`.
pub fn planar_bases() -> [Isometry3<f64>; 2] {
    [
        Isometry3::new(Vector3::new(0.68, -0.65, 0.0), Vector3::z() * FRAC_PI_2),
        Isometry3::new(Vector3::new(0.78, 0.65, 0.0), Vector3::z() * -FRAC_PI_2),
    ]
}

pub fn panda() -> Chain {
    Chain::from_urdf_file(robots().join("panda.urdf"), "panda_link0", "panda_hand_tcp").unwrap()
}

/// The MOVO's arms as in `scenarios/movo_tables.toml`: chains from `linear_actuator_link`,
/// base at the torso's world pose (lift 0.10 m).
pub fn movo_arm(side: &str) -> Chain {
    Chain::from_urdf_file(
        robots().join("movo.urdf"),
        "linear_actuator_link",
        &format!("{side}_ee_link"),
    )
    .unwrap()
}

pub fn movo_base() -> Isometry3<f64> {
    Isometry3::translation(0.0771402, 0.0, 0.5700763)
}

/// Checks a meet point with the chains' own FK: the tools where the MP says, the relation
/// within 1e-4 m / 1e-3 rad, the joints within the limits.
pub fn check_fk(problem: &HandoverProblem<'_>, giver: &Chain, taker: &Chain, mp: &MeetPoint) {
    assert!(
        giver.within_limits(&mp.q_giver),
        "giver limits {:?}",
        mp.q_giver
    );
    assert!(
        taker.within_limits(&mp.q_taker),
        "taker limits {:?}",
        mp.q_taker
    );
    let t1 = problem.giver.base * giver.fk(&mp.q_giver).unwrap() * problem.giver.tool;
    let t2 = problem.taker.base * taker.fk(&mp.q_taker).unwrap() * problem.taker.tool;
    let r = &problem.relation;
    let x1 = t1 * r.giver_grasp.inverse();
    let x2 = t2 * r.taker_grasp.inverse();
    let dp = (x1.translation.vector - x2.translation.vector).norm();
    let da = x1.rotation.angle_to(&x2.rotation);
    // The object seen from either tool is the same object (up to the grasp offsets' lever).
    let lever = 1.0 + r.taker_grasp.translation.vector.norm();
    assert!(
        dp <= 1e-4 * lever + 1e-3 * r.taker_grasp.translation.vector.norm(),
        "position {dp}"
    );
    assert!(da <= 1e-3, "angle {da}");
    // And the object pose reported is the giver's.
    assert!((mp.object.translation.vector - x1.translation.vector).norm() < 1e-9);
    assert!(mp.object.rotation.angle_to(&x1.rotation) < 1e-9);
    // The taker's tool relative to the giver's is the relation's offset.
    let rel = t1.inverse() * t2;
    let want = r.giver_grasp.inverse() * r.taker_grasp;
    assert!((rel.translation.vector - want.translation.vector).norm() <= 1e-4 + 1e-9);
    assert!(rel.rotation.angle_to(&want.rotation) <= 1e-3 + 1e-9);
}
