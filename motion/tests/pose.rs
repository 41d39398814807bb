//! Tool-pose goals: a Panda at a table, IK solutions as goals, the path's final FK at the
//! target, unreachable and colliding poses told apart, paths re-checked finely.
mod common;
use common::PANDA;
use std::sync::Arc;

use motion::PlannerConfig;
use motion::scene::{
    Body, Geometry, PoseGoalOptions, PoseOutcome, Scene, World, plan_pose_motion, pose_goals,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
const TCP: &str = "panda_hand_tcp";

/// A Panda on a base turned and shifted in the world, a table in front of it (top at z = 0).
fn scene() -> Scene {
    let mut s = World::new();
    let base = Isometry3::from_parts(
        Translation3::new(0.2, -0.1, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 0.3),
    );
    s.add_robot("panda", PANDA, "panda_link0", TCP, base)
        .unwrap();
    let table = base * Isometry3::translation(0.6, 0.0, -0.025);
    s.add_obstacle("table", Geometry::cuboid(0.6, 1.2, 0.05), table)
        .unwrap();
    s.into_scene()
}

/// Tool pointing down at `(x, y, z)` in the robot's frame, as a world pose.
fn down_at(s: &Scene, x: f64, y: f64, z: f64) -> Isometry3<f64> {
    let local = Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
    );
    s.base_pose("panda").unwrap() * local
}

fn config() -> PlannerConfig {
    let mut c = PlannerConfig::new("RRTConnect");
    c.seed = 3;
    c.time_limit = 5.0;
    c.simplify = true;
    c
}

/// Every edge of the path is valid at a quarter of the planner's resolution.
fn recheck(s: &Scene, path: &motion::Path) {
    let fine = s.world().edge_resolution() / 4.0;
    for (i, (a, b)) in path.states().zip(path.states().skip(1)).enumerate() {
        assert_eq!(
            s.check_motion("panda", a, b, fine).unwrap(),
            motion::MotionCheck::Valid,
            "edge {i} of the path"
        );
    }
}

fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let d = a.inv_mul(b);
    (d.translation.vector.norm(), d.rotation.angle())
}

#[test]
fn plans_to_a_tool_pose_above_the_table_through_several_ik_goals() {
    let s = Arc::new(scene());
    let target = down_at(&s, 0.5, 0.15, 0.2);
    let options = PoseGoalOptions::default();
    let outcome = plan_pose_motion(&s, "panda", &READY, &target, &options, &config()).unwrap();
    let PoseOutcome::Planned(plan) = &outcome else {
        panic!("expected a plan, got {outcome:?}");
    };
    assert!(plan.goals.len() >= 2, "distinct IK goals: {:?}", plan.goals);
    for (i, g) in plan.goals.iter().enumerate() {
        assert!(s.is_valid("panda", g).unwrap());
        let (dp, da) = pose_error(&s.link_pose("panda", g, TCP).unwrap(), &target);
        assert!(dp < 1e-4 && da < 1e-3, "goal {i}: {dp} m, {da} rad");
        for h in &plan.goals[..i] {
            assert!(
                g.iter()
                    .zip(h)
                    .any(|(a, b)| (a - b).abs() >= options.min_separation)
            );
        }
    }
    let path = outcome.exact_path().expect("an exact path");
    assert_eq!(path.state(0), READY);
    let end = path.state(path.len() - 1);
    let (dp, da) = pose_error(&s.link_pose("panda", end, TCP).unwrap(), &target);
    assert!(dp < 1e-4 && da < 1e-3, "final FK off by {dp} m, {da} rad");
    recheck(&s, path);
}

#[test]
fn position_only_goal_reaches_the_point_in_any_orientation() {
    let s = Arc::new(scene());
    // An orientation the arm cannot take there (tool pointing up from below the flange),
    // ignored with position_only.
    let target = s.base_pose("panda").unwrap()
        * Isometry3::from_parts(
            Translation3::new(0.45, -0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.0, 0.0, 0.0),
        );
    let options = PoseGoalOptions {
        position_only: true,
        ..PoseGoalOptions::default()
    };
    let outcome = plan_pose_motion(&s, "panda", &READY, &target, &options, &config()).unwrap();
    let path = outcome.exact_path().expect("an exact path");
    let end = path.state(path.len() - 1);
    let (dp, _) = pose_error(&s.link_pose("panda", end, TCP).unwrap(), &target);
    assert!(dp < 1e-4, "final position off by {dp} m");
    recheck(&s, path);
}

#[test]
fn a_pose_out_of_reach_is_unreachable() {
    let s = Arc::new(scene());
    let target = down_at(&s, 1.6, 0.0, 0.3);
    let outcome = plan_pose_motion(
        &s,
        "panda",
        &READY,
        &target,
        &PoseGoalOptions::default(),
        &config(),
    )
    .unwrap();
    assert!(
        matches!(outcome, PoseOutcome::Unreachable { ik_calls: 1 }),
        "{outcome:?}"
    );
}

#[test]
fn a_pose_inside_the_table_is_reachable_but_every_solution_collides() {
    let s = Arc::new(scene());
    // The fingertips 2 cm deep in the table top.
    let target = down_at(&s, 0.5, 0.0, -0.02);
    let outcome = plan_pose_motion(
        &s,
        "panda",
        &READY,
        &target,
        &PoseGoalOptions::default(),
        &config(),
    )
    .unwrap();
    let PoseOutcome::GoalsInCollision { goals } = &outcome else {
        panic!("expected colliding goals, got {outcome:?}");
    };
    assert!(!goals.is_empty());
    let table = Body::Obstacle("table".into());
    for g in goals {
        let (dp, _) = pose_error(&s.link_pose("panda", &g.q, TCP).unwrap(), &target);
        assert!(dp < 1e-4, "an IK solution of the target");
        assert!(g.pairs.iter().any(|(_, o)| *o == table), "{:?}", g.pairs);
    }
}

#[test]
fn the_same_options_give_the_same_goals() {
    let s = scene();
    let target = down_at(&s, 0.4, -0.25, 0.25);
    let o = PoseGoalOptions::default();
    let a = pose_goals(&s, "panda", &READY, &target, &o).unwrap();
    let b = pose_goals(&s, "panda", &READY, &target, &o).unwrap();
    assert_eq!(a, b);
    assert!(!a.valid.is_empty());
    let other_seed = PoseGoalOptions {
        ik: motion_ik_seed(&o, 99),
        ..o.clone()
    };
    // Another restart seed still gives solutions of the same pose.
    let c = pose_goals(&s, "panda", &READY, &target, &other_seed).unwrap();
    for q in &c.valid {
        let (dp, da) = pose_error(&s.link_pose("panda", q, TCP).unwrap(), &target);
        assert!(dp < 1e-4 && da < 1e-3);
    }
}

fn motion_ik_seed(o: &PoseGoalOptions, seed: u64) -> kinematics::RobustIkOptions {
    kinematics::RobustIkOptions {
        rng_seed: seed,
        ..o.ik.clone()
    }
}

#[test]
fn bad_input_is_an_error() {
    let s = Arc::new(scene());
    let target = down_at(&s, 0.5, 0.0, 0.2);
    let o = PoseGoalOptions::default();
    assert!(plan_pose_motion(&s, "nobody", &READY, &target, &o, &config()).is_err());
    assert!(plan_pose_motion(&s, "panda", &READY[..6], &target, &o, &config()).is_err());
    let mut nan = target;
    nan.translation.vector = Vector3::new(f64::NAN, 0.0, 0.0);
    assert!(plan_pose_motion(&s, "panda", &READY, &nan, &o, &config()).is_err());
}
