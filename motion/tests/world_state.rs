//! The world/state split: one immutable world shared by many states and threads; a state is a
//! small value whose copies are independent; mobile bases by step; held objects by grasp;
//! planning from a shared scene.
mod common;
use common::PANDA;
use std::sync::Arc;

use motion::PlannerConfig;
use motion::multi::{Move, PrioritisedOptions, plan_prioritised};
use motion::scene::{Geometry, Scene, SceneError, State, World};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// The arm stretched forward and down, its hand near the floor in front of the base.
const REACH_DOWN: [f64; 7] = [0.0, 1.2, 0.0, -0.6, 0.0, 1.8, 0.785];

/// One Panda at the origin and a box on the floor 0.6 m in front of it.
fn world() -> World {
    let mut w = World::new();
    w.add_robot(
        "p",
        PANDA,
        "panda_link0",
        "panda_hand_tcp",
        Isometry3::identity(),
    )
    .unwrap();
    w.add_obstacle(
        "crate",
        Geometry::cuboid(0.3, 0.6, 0.3),
        Isometry3::translation(0.65, 0.0, 0.15),
    )
    .unwrap();
    w
}

#[test]
fn one_world_many_states_each_scene_sees_its_own() {
    let world = Arc::new(world());
    let mut low = world.initial_state();
    low.set_configuration(&world, "p", &REACH_DOWN).unwrap();
    let mut high = low.clone();
    high.set_configuration(&world, "p", &READY).unwrap();
    // Copies are independent values.
    assert_eq!(low.configuration(&world, "p").unwrap(), &REACH_DOWN);
    assert_eq!(high.configuration(&world, "p").unwrap(), &READY);
    let a = Scene::new(Arc::clone(&world), low).unwrap();
    let b = Scene::new(Arc::clone(&world), high).unwrap();
    // Both scenes share the one world.
    assert!(Arc::ptr_eq(a.world(), b.world()));
    assert_eq!(Arc::strong_count(&world), 3);
    // The queries take q explicitly, so they agree; where the arm stands differs.
    assert!(!a.is_valid("p", &REACH_DOWN).unwrap());
    assert!(b.is_valid("p", &READY).unwrap());
    assert_eq!(a.configuration("p").unwrap(), &REACH_DOWN);
    assert_eq!(b.configuration("p").unwrap(), &READY);
}

#[test]
fn many_threads_query_one_world_each_in_its_own_state() {
    let world = Arc::new(world());
    let answers: Vec<(bool, bool)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..4)
            .map(|i| {
                let world = Arc::clone(&world);
                s.spawn(move || {
                    let mut state = world.initial_state();
                    let q = if i % 2 == 0 { READY } else { REACH_DOWN };
                    state.set_configuration(&world, "p", &q).unwrap();
                    let scene = Scene::new(world, state).unwrap();
                    (
                        scene.is_valid("p", &q).unwrap(),
                        scene.configuration("p").unwrap() == q,
                    )
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(
        answers,
        vec![(true, true), (false, true), (true, true), (false, true)]
    );
}

#[test]
fn a_state_of_another_world_is_a_typed_error() {
    let one = Arc::new(world());
    let mut two = world();
    two.add_robot(
        "q",
        PANDA,
        "panda_link0",
        "panda_hand_tcp",
        Isometry3::translation(0.0, 1.5, 0.0),
    )
    .unwrap();
    let two = Arc::new(two);
    let err = Scene::new(Arc::clone(&one), two.initial_state()).unwrap_err();
    assert!(
        matches!(&err, SceneError::InvalidArgument(m) if m.contains("2 joint vectors")),
        "{err}"
    );
    // Asking a foreign state about a robot it lacks is an error, not a panic.
    let err = one
        .initial_state()
        .configuration(&two, "q")
        .unwrap_err()
        .to_string();
    assert!(err.contains("another world"), "{err}");
    // NaN in a state is caught when it is set.
    let mut s = one.initial_state();
    assert!(
        s.set_configuration(&one, "p", &[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            .is_err()
    );
}

#[test]
fn a_mobile_base_moves_with_the_step_and_the_links_move_rigidly_with_it() {
    let mut w = world();
    // Step 1: the base 2 m to the side, turned by 90 degrees, away from the crate.
    let away = Isometry3::from_parts(
        Translation3::new(0.0, 2.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
    );
    w.set_base_steps("p", vec![Isometry3::identity(), away])
        .unwrap();
    assert_eq!(w.steps(), 2);
    assert_eq!(w.base_pose_at("p", 7).unwrap(), away);
    let w = Arc::new(w);
    let mut state = w.initial_state();
    state.set_configuration(&w, "p", &REACH_DOWN).unwrap();
    let at0 = Scene::new(Arc::clone(&w), state.clone()).unwrap();
    state.set_step(&w, 1);
    let at1 = Scene::new(Arc::clone(&w), state).unwrap();
    // Reaching down hits the crate at step 0, not at step 1.
    assert!(!at0.is_valid("p", &REACH_DOWN).unwrap());
    assert!(at1.is_valid("p", &REACH_DOWN).unwrap());
    // Every link pose at step 1 is the base's move times its pose at step 0 (the oracle: the
    // composition of two rigid transforms).
    let p0 = at0.link_poses("p", &REACH_DOWN).unwrap();
    let p1 = at1.link_poses("p", &REACH_DOWN).unwrap();
    assert_eq!(p0.len(), p1.len());
    for ((n0, a), (n1, b)) in p0.iter().zip(&p1) {
        assert_eq!(n0, n1);
        let expected = away * a;
        assert!(
            (expected.translation.vector - b.translation.vector).norm() < 1e-12,
            "{n0}"
        );
        assert!(expected.rotation.angle_to(&b.rotation) < 1e-12, "{n0}");
    }
}

#[test]
fn a_held_object_sits_at_the_link_pose_times_its_grasp_and_moves_with_the_arm() {
    let mut w = world();
    w.add_object(
        "can",
        Geometry::Cylinder {
            radius: 0.03,
            length: 0.12,
        },
        Isometry3::translation(0.3, -0.4, 0.06),
    )
    .unwrap();
    let w = Arc::new(w);
    let grasp = Isometry3::translation(0.0, 0.0, 0.05);
    let mut state = w.initial_state();
    state.set_configuration(&w, "p", &READY).unwrap();
    state
        .attach(&w, "can", "p", "panda_hand_tcp", grasp)
        .unwrap();
    assert_eq!(
        state.holder(&w, "can").unwrap(),
        Some(("p".to_owned(), "panda_hand_tcp".to_owned()))
    );
    let scene = Scene::new(Arc::clone(&w), state.clone()).unwrap();
    for q in [READY, [0.4, -0.3, 0.2, -2.0, 0.1, 1.9, 0.3]] {
        let mut moved = state.clone();
        moved.set_configuration(&w, "p", &q).unwrap();
        let tcp = scene.link_pose("p", &q, "panda_hand_tcp").unwrap();
        let expected = tcp * grasp;
        let got = moved.object_pose(&w, "can").unwrap();
        assert!((expected.translation.vector - got.translation.vector).norm() < 1e-12);
        assert!(expected.rotation.angle_to(&got.rotation) < 1e-12);
        // The scene made of that state agrees with the state.
        let view = Scene::new(Arc::clone(&w), moved).unwrap();
        assert_eq!(view.object_pose("can").unwrap(), got);
    }
    // Released, it stays where the hand left it, and a free object can be moved.
    let mut released = state.clone();
    released.detach(&w, "can").unwrap();
    assert_eq!(released.holder(&w, "can").unwrap(), None);
    assert_eq!(
        released.object_pose(&w, "can").unwrap(),
        state.object_pose(&w, "can").unwrap()
    );
    assert!(
        state
            .set_object_pose(&w, "can", Isometry3::identity())
            .is_err()
    );
    assert!(
        released
            .set_object_pose(&w, "can", Isometry3::identity())
            .is_ok()
    );
}

#[test]
fn grasps_are_part_of_the_world() {
    let mut w = world();
    w.add_object(
        "can",
        Geometry::Sphere { radius: 0.03 },
        Isometry3::identity(),
    )
    .unwrap();
    let top = Isometry3::translation(0.0, 0.0, 0.1);
    w.add_grasp("can", "top", top).unwrap();
    assert!(matches!(
        w.add_grasp("can", "top", top),
        Err(SceneError::DuplicateId { .. })
    ));
    assert!(w.add_grasp("mug", "top", top).is_err());
    assert_eq!(w.grasps("can").unwrap(), &[("top".to_owned(), top)]);
}

#[test]
fn planning_from_a_shared_scene_leaves_it_as_it_was() {
    let w = Arc::new(world());
    let mut state: State = w.initial_state();
    state.set_configuration(&w, "p", &READY).unwrap();
    let scene = Arc::new(Scene::new(Arc::clone(&w), state.clone()).unwrap());
    let also = Arc::clone(&scene);
    let goal = [0.8, -0.5, 0.3, -2.2, 0.2, 1.8, 0.5];
    let mut config = PlannerConfig::new("RRTConnect");
    config.seed = 3;
    config.time_limit = 5.0;
    let out = plan_prioritised(
        &scene,
        &[Move::joints("p", goal.to_vec())],
        &PrioritisedOptions::default(),
        &config,
    )
    .unwrap();
    assert!(out.is_complete(), "{:?}", out.failure);
    // The shared scene did not move; the outcome's end state did.
    assert_eq!(also.state(), &state);
    assert_eq!(out.end.configuration(&w, "p").unwrap(), &goal);
}

#[test]
fn a_nan_time_limit_is_an_error_not_a_minimum_budget() {
    // The planning layer derives each attempt's budget from the time limit; a NaN one must be
    // refused before that (it became the 1 ms minimum and planned).
    for tolerance in [None, Some(0.02)] {
        let mut w = world();
        w.set_edge_tolerance(tolerance).unwrap();
        let scene = Arc::new(w.into_scene());
        let mut config = PlannerConfig::new("RRTConnect");
        config.time_limit = f64::NAN;
        let err = motion::scene::plan_joint_motion(&scene, "p", &READY, &READY, &config)
            .expect_err("a NaN time limit is bad input");
        assert!(err.to_string().contains("time_limit"), "{err}");
    }
}

/// Two Pandas facing each other 0.9 m apart and a box between them that one of them may hold.
fn two_arm_world() -> World {
    let mut w = World::new();
    for (id, x, yaw) in [("a", 0.0, 0.0), ("b", 0.9, std::f64::consts::PI)] {
        let base = Isometry3::from_parts(
            Translation3::new(x, 0.0, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        );
        w.add_robot(id, PANDA, "panda_link0", "panda_hand_tcp", base)
            .unwrap();
    }
    w.add_object(
        "box",
        Geometry::cuboid(0.06, 0.06, 0.12),
        Isometry3::translation(0.45, 0.0, 0.3),
    )
    .unwrap();
    w
}

mod incremental_set_state {
    use super::*;
    use proptest::prelude::*;

    /// One change of the state: a robot's joints, a robot's base, or the box attached to /
    /// released by / moved away from a robot.
    #[derive(Debug, Clone)]
    enum Change {
        Joints(usize, Vec<f64>),
        Base(usize, f64, f64),
        Attach(usize),
        Detach,
        MoveBox(f64, f64),
    }

    fn change() -> impl Strategy<Value = Change> {
        prop_oneof![
            4 => (0..2usize, proptest::collection::vec(-1.5..1.5f64, 7))
                .prop_map(|(r, q)| Change::Joints(r, q)),
            1 => (0..2usize, -0.1..0.1f64, -0.1..0.1f64).prop_map(|(r, x, y)| Change::Base(r, x, y)),
            1 => (0..2usize).prop_map(Change::Attach),
            1 => Just(Change::Detach),
            1 => (0.3..0.6f64, -0.2..0.2f64).prop_map(|(x, y)| Change::MoveBox(x, y)),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// A scene stepped through states by `set_state`, which re-poses only what changed,
        /// answers every query as a scene made afresh from the same state does.
        #[test]
        fn a_scene_stepped_by_set_state_answers_as_a_fresh_one(
            changes in proptest::collection::vec(change(), 1..12),
            probes in proptest::collection::vec(proptest::collection::vec(-1.5..1.5f64, 7), 3),
        ) {
            let world = Arc::new(two_arm_world());
            let ids = ["a", "b"];
            let mut state = world.initial_state();
            let mut stepped = Scene::new(Arc::clone(&world), state.clone()).unwrap();
            for c in changes {
                match c {
                    Change::Joints(r, q) => state.set_configuration(&world, ids[r], &q).unwrap(),
                    Change::Base(r, dx, dy) => {
                        let p = state.base_pose(&world, ids[r]).unwrap();
                        let moved = Isometry3::translation(dx, dy, 0.0) * p;
                        state.set_base_pose(&world, ids[r], moved).unwrap();
                    }
                    Change::Attach(r) => state
                        .attach_here(&world, "box", ids[r], "panda_hand_tcp")
                        .unwrap(),
                    Change::Detach => state.detach(&world, "box").unwrap(),
                    Change::MoveBox(x, y) => {
                        if state.holder(&world, "box").unwrap().is_none() {
                            state
                                .set_object_pose(&world, "box", Isometry3::translation(x, y, 0.3))
                                .unwrap();
                        }
                    }
                }
                stepped.set_state(state.clone()).unwrap();
                let fresh = Scene::new(Arc::clone(&world), state.clone()).unwrap();
                let (p, f) = (stepped.object_pose("box").unwrap(), fresh.object_pose("box").unwrap());
                prop_assert!((p.translation.vector - f.translation.vector).norm() < 1e-12);
                prop_assert!(p.rotation.angle_to(&f.rotation) < 1e-12);
                for id in ids {
                    for q in &probes {
                        prop_assert_eq!(stepped.is_valid(id, q).unwrap(), fresh.is_valid(id, q).unwrap());
                        prop_assert_eq!(
                            stepped.colliding_pairs(id, q).unwrap(),
                            fresh.colliding_pairs(id, q).unwrap()
                        );
                    }
                    let here = state.configuration(&world, id).unwrap().to_vec();
                    prop_assert_eq!(stepped.is_valid(id, &here).unwrap(), fresh.is_valid(id, &here).unwrap());
                }
            }
        }
    }
}
