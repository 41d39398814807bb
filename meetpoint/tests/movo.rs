//! The MOVO's two Jaco2 arms (`scenarios/movo_tables.toml`): the left arm hands to the right.

mod common;

use common::*;
use meetpoint::{
    Aabb, Arm, HandoverProblem, HandoverState, MeetpointOptions, Relation, Support, k_best, solve,
};
use nalgebra::{Isometry3, Point3, Vector3};

/// The MOVO's upper body (the URDF's 0.22 × 0.22 × 0.48 m box behind the arm mounts, here
/// roughly) as the world: clearance of the object from it, minus the object's 3 cm radius.
fn torso() -> Aabb {
    Aabb::new(Point3::new(-0.2, -0.15, 0.3), Point3::new(0.1, 0.15, 1.4))
}

#[test]
fn movo_arms_hand_over_with_fk_verified_poses() {
    let (left, right) = (movo_arm("left"), movo_arm("right"));
    let giver = Arm::new(&left, movo_base(), Isometry3::identity()).unwrap();
    let taker = Arm::new(&right, movo_base(), Isometry3::identity()).unwrap();
    eprintln!(
        "giver reach {:?}\ntaker reach {:?}",
        giver.reach, taker.reach
    );
    // Shoulders left (+y) and right (−y) of the torso, not at the shared chain base.
    assert!(giver.reach.centre.y > 0.05 && taker.reach.centre.y < -0.05);
    let clearance = |s: &HandoverState<'_>| {
        torso()
            .signed_distance(&Point3::from(s.object.translation.vector))
            .0
            - 0.03
    };
    // The cube's top grasp (scenario: rpy [π, 0, 0]), the taker facing at 6 cm.
    let grasp = Isometry3::new(Vector3::zeros(), Vector3::x() * std::f64::consts::PI);
    let problem = HandoverProblem::new(giver, taker, Relation::facing(grasp, 0.06).unwrap())
        .with_support(Support {
            height: 0.74,
            clearance: 0.05,
        })
        .with_clearance(&clearance);
    let options = MeetpointOptions {
        margin: 0.02,
        ..MeetpointOptions::default()
    };
    let out = solve(&problem, &options).unwrap();
    let mp = out.best().unwrap_or_else(|| panic!("{}", out.explanation));
    eprintln!("{:?}", mp);
    check_fk(&problem, &left, &right, mp);
    assert!(mp.position().z >= 0.79);
    assert!(
        clearance(&HandoverState {
            q_giver: &mp.q_giver,
            q_taker: &mp.q_taker,
            object: &mp.object
        }) >= 0.02
    );
    let three = k_best(&problem, 3, &options).unwrap();
    assert_eq!(three.meet_points.len(), 3, "{}", three.explanation);
    for (i, a) in three.meet_points.iter().enumerate() {
        check_fk(&problem, &left, &right, a);
        assert!(a.position().z >= 0.79 && a.clearance >= 0.02);
        for b in &three.meet_points[i + 1..] {
            assert!((a.position() - b.position()).norm() >= 0.05);
        }
    }
}
