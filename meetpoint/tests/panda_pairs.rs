//! Property test over random Panda pairs: every returned meet point satisfies the relation
//! (by the chains' own FK), the joint limits and the clearance; and enough pairs get one.

mod common;

use std::cell::Cell;

use common::*;
use meetpoint::{Arm, HandoverProblem, HandoverState, MeetpointOptions, Relation, k_best};
use nalgebra::{Isometry3, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

#[test]
fn random_panda_pairs_give_valid_meet_points() {
    let chain = panda();
    let found = Cell::new(0usize);
    let overlapping = Cell::new(0usize);
    let total = Cell::new(0usize);
    let strategy = (
        0.3..1.4f64,  // base distance
        -3.1..3.1f64, // direction of the second base
        -3.1..3.1f64, // yaw of the first
        -3.1..3.1f64, // yaw of the second
        0.0..0.2f64,  // height of the second base
        0.02..0.1f64, // gap
        -1.0..1.0f64, // grasp tilt
    );
    let mut runner = TestRunner::new(Config {
        cases: 24,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&strategy, |(d, dir, yaw1, yaw2, h, gap, tilt)| {
            total.set(total.get() + 1);
            let b1 = Isometry3::new(Vector3::zeros(), Vector3::z() * yaw1);
            let b2 = Isometry3::new(
                Vector3::new(d * dir.cos(), d * dir.sin(), h),
                Vector3::z() * yaw2,
            );
            let giver = Arm::new(&chain, b1, Isometry3::identity()).unwrap();
            let taker = Arm::new(&chain, b2, Isometry3::identity()).unwrap();
            let grasp = Isometry3::new(Vector3::new(0.0, 0.0, -0.02), Vector3::x() * tilt);
            // The world: a floor; the clearance is the object's height above 10 cm.
            let floor = |s: &HandoverState<'_>| s.object.translation.z - 0.1;
            let relation = Relation::facing(grasp, gap).unwrap();
            let problem = HandoverProblem::new(giver, taker, relation).with_clearance(&floor);
            let options = MeetpointOptions {
                margin: 0.02,
                max_candidates: 12,
                ..MeetpointOptions::default()
            };
            let out = k_best(&problem, 2, &options).unwrap();
            if out.explanation.disjoint.is_none() {
                overlapping.set(overlapping.get() + 1);
            }
            if !out.is_none() {
                found.set(found.get() + 1);
            }
            for mp in &out.meet_points {
                check_fk(&problem, &chain, &chain, mp);
                let s = HandoverState {
                    q_giver: &mp.q_giver,
                    q_taker: &mp.q_taker,
                    object: &mp.object,
                };
                prop_assert!(floor(&s) >= 0.02, "clearance {}", floor(&s));
                prop_assert!(mp.object.translation.z >= 0.12 - 1e-9);
                prop_assert!(mp.clearance >= 0.02);
                prop_assert!(mp.manipulability.iter().all(|&m| m >= 1e-4));
            }
            if out.meet_points.len() == 2 {
                let gap = (out.meet_points[0].position() - out.meet_points[1].position()).norm();
                prop_assert!(gap >= 0.05);
            }
            Ok(())
        })
        .unwrap();
    // Pandas up to 1.4 m apart always overlap (reach ~0.85 m each), and a handover exists
    // for nearly all such pairs: require most to be found, so the property is not vacuous.
    eprintln!("found a meet point for {} of 24 pairs", found.get());
    assert_eq!(total.get(), 24);
    assert_eq!(overlapping.get(), 24);
    assert!(found.get() >= 20, "found {} of 24", found.get());
}
