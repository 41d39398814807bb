//! The planning scene: collisions, distances, held objects, the allowed-collision matrix,
//! edge checks, two robots, and a planned Panda motion re-checked densely.
mod common;
use common::PANDA;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::sync::Arc;

use motion::MotionCheck;
use motion::PlannerConfig;
use motion::scene::{Body, Geometry, Scene, SceneError, World, plan_joint_motion};
use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use proptest::prelude::*;

/// Franka's "ready" pose.
const READY: [f64; 7] = [
    0.0,
    -FRAC_PI_4,
    0.0,
    -3.0 * FRAC_PI_4,
    0.0,
    FRAC_PI_2,
    FRAC_PI_4,
];

fn panda_world() -> World {
    let mut w = World::new();
    w.add_robot(
        "panda",
        PANDA,
        "panda_link0",
        "panda_link8",
        Isometry3::identity(),
    )
    .unwrap();
    w
}

fn panda_scene() -> Scene {
    panda_world().into_scene()
}

/// The scene's world changed by `edit` (obstacles, the matrix, settings: nothing a state
/// holds), seen in the scene's state.
fn edited(s: &Scene, edit: impl FnOnce(&mut World)) -> Scene {
    let mut w = World::clone(s.world());
    edit(&mut w);
    Scene::new(Arc::new(w), s.state().clone()).unwrap()
}

fn with_q1(q1: f64) -> [f64; 7] {
    let mut q = READY;
    q[0] = q1;
    q
}

fn link(l: &str) -> Body {
    Body::link("panda", l)
}

#[test]
fn ready_pose_is_free_and_zero_folds_the_hand_onto_the_forearm() {
    let s = panda_scene();
    assert!(s.is_valid("panda", &READY).unwrap());
    assert!(s.colliding_pairs("panda", &READY).unwrap().is_empty());
    // q = 0 is outside joint 4's limits (upper -0.0698), and with joint 6 at 0 the hand
    // points down beside link 5: Franka's own collision volumes overlap there.
    let zero = [0.0; 7];
    assert!(!s.is_valid("panda", &zero).unwrap());
    let pairs = s.colliding_pairs("panda", &zero).unwrap();
    assert!(
        pairs.contains(&(link("panda_link5"), link("panda_hand"))),
        "{pairs:?}"
    );
}

#[test]
fn folding_into_the_table_collides_and_names_the_pair() {
    let mut w = panda_world();
    w.add_obstacle(
        "table",
        Geometry::cuboid(0.7, 1.0, 0.05),
        Isometry3::translation(0.65, 0.0, -0.025),
    )
    .unwrap();
    let s = w.into_scene();
    assert!(s.is_valid("panda", &READY).unwrap());
    let down = [0.0, 1.7, 0.0, -0.1, 0.0, 1.5, 0.0];
    assert!(!s.is_valid("panda", &down).unwrap());
    let pairs = s.colliding_pairs("panda", &down).unwrap();
    let table = Body::Obstacle("table".into());
    assert!(
        pairs.contains(&(link("panda_hand"), table.clone())),
        "{pairs:?}"
    );
    assert_eq!(s.distance("panda", &down).unwrap().unwrap().distance, 0.0);
    // A user entry removes the pair from checking; forbidding it brings it back.
    let s = edited(&s, |w| {
        w.allow_collision(&link("panda_hand"), &table).unwrap()
    });
    let pairs = s.colliding_pairs("panda", &down).unwrap();
    assert!(!pairs.contains(&(link("panda_hand"), table.clone())));
    assert!(pairs.contains(&(link("panda_leftfinger"), table.clone())));
    let s = edited(&s, |w| {
        w.forbid_collision(&link("panda_hand"), &table).unwrap()
    });
    assert!(
        s.colliding_pairs("panda", &down)
            .unwrap()
            .contains(&(link("panda_hand"), table))
    );
}

#[test]
fn a_box_where_fk_puts_the_hand_invalidates_the_configuration() {
    let s = panda_scene();
    let q = with_q1(0.4);
    assert!(s.is_valid("panda", &q).unwrap());
    let hand = s.link_pose("panda", &q, "panda_hand").unwrap();
    let s = edited(&s, |w| {
        w.add_obstacle(
            "box",
            Geometry::cuboid(0.05, 0.05, 0.05),
            Isometry3::from_parts(hand.translation, Default::default()),
        )
        .unwrap();
    });
    assert!(!s.is_valid("panda", &q).unwrap());
    let pairs = s.colliding_pairs("panda", &q).unwrap();
    assert!(pairs.contains(&(link("panda_hand"), Body::Obstacle("box".into()))));
    // The ready pose, 0.4 rad away about the base, stays free.
    assert!(s.is_valid("panda", &READY).unwrap());
}

#[test]
fn distance_decreases_as_the_hand_approaches_a_box() {
    let s = panda_scene();
    let goal = with_q1(0.8);
    let hand = s.link_pose("panda", &goal, "panda_hand").unwrap();
    let s = edited(&s, |w| {
        w.add_obstacle(
            "box",
            Geometry::cuboid(0.06, 0.06, 0.06),
            Isometry3::from_parts(hand.translation, Default::default()),
        )
        .unwrap();
    });
    let mut last = f64::INFINITY;
    for k in 0..=6 {
        let q = with_q1(-0.4 + 0.1 * f64::from(k));
        let p = s.distance("panda", &q).unwrap().unwrap();
        assert_eq!(p.other, Body::Obstacle("box".into()));
        assert!(p.distance < last, "step {k}: {} !< {last}", p.distance);
        assert!(p.distance > 0.0);
        last = p.distance;
    }
    assert_eq!(s.distance("panda", &goal).unwrap().unwrap().distance, 0.0);
}

#[test]
fn safety_margin_turns_a_near_miss_into_a_collision() {
    let s = panda_scene();
    let q = READY;
    let hand = s.link_pose("panda", &q, "panda_hand").unwrap();
    let s = edited(&s, |w| {
        w.add_obstacle(
            "box",
            Geometry::cuboid(0.05, 0.05, 0.05),
            Isometry3::translation(
                hand.translation.x,
                hand.translation.y + 0.3,
                hand.translation.z,
            ),
        )
        .unwrap();
    });
    let d = s.distance("panda", &q).unwrap().unwrap().distance;
    assert!(d > 0.0 && d < 0.3, "{d}");
    assert!(s.is_valid("panda", &q).unwrap());
    let s = edited(&s, |w| w.set_safety_margin(d + 0.01).unwrap());
    assert!(!s.is_valid("panda", &q).unwrap());
    let s = edited(&s, |w| w.set_safety_margin(d - 0.01).unwrap());
    assert!(s.is_valid("panda", &q).unwrap());
    assert!(World::clone(s.world()).set_safety_margin(f64::NAN).is_err());
}

#[test]
fn an_attached_box_collides_with_a_shelf_but_not_with_the_holding_hand() {
    let q = READY;
    let hand = panda_scene().link_pose("panda", &q, "panda_hand").unwrap();
    // A 20 cm bar centred at the TCP, between the closed fingers, sticking out below them.
    let grasp = hand * Translation3::new(0.0, 0.0, 0.1034);
    let mut w = panda_world();
    w.add_object("bar", Geometry::cuboid(0.03, 0.03, 0.2), grasp)
        .unwrap();
    let mut s = w.into_scene();
    s.set_configuration("panda", &q).unwrap();
    assert!(
        !s.is_valid("panda", &q).unwrap(),
        "free, the bar overlaps the fingers"
    );
    s.attach_object("bar", "panda", "panda_hand").unwrap();
    assert!(s.is_valid("panda", &q).unwrap(), "held, it may touch them");
    assert_eq!(
        s.holder("bar").unwrap(),
        Some(("panda".into(), "panda_hand".into()))
    );
    // A shelf plate 19 cm out along the hand's z: beyond the fingertips (11.3 cm), within the
    // bar's reach (20.3 cm).
    let mut s = edited(&s, |w| {
        w.add_obstacle(
            "shelf",
            Geometry::cuboid(0.3, 0.3, 0.02),
            hand * Translation3::new(0.0, 0.0, 0.19),
        )
        .unwrap();
    });
    assert!(!s.is_valid("panda", &q).unwrap());
    let pairs = s.colliding_pairs("panda", &q).unwrap();
    assert_eq!(
        pairs,
        vec![(Body::Object("bar".into()), Body::Obstacle("shelf".into()))]
    );
    // The held bar moves with the arm: elsewhere the same configuration space is free.
    assert!(s.is_valid("panda", &with_q1(1.0)).unwrap());
    s.set_configuration("panda", &with_q1(1.0)).unwrap();
    let moved = s.object_pose("bar").unwrap();
    assert!((moved.translation.vector - grasp.translation.vector).norm() > 0.1);
    // Released away from the shelf, the robot alone does not touch the shelf.
    s.detach_object("bar").unwrap();
    assert!(s.is_valid("panda", &q).unwrap());
}

#[test]
fn default_acm_allows_adjacent_and_rigidly_joined_links() {
    let s = panda_scene();
    let allowed = |a: &str, b: &str| s.is_collision_allowed(&link(a), &link(b)).unwrap();
    assert!(allowed("panda_link1", "panda_link2"));
    assert!(allowed("panda_link6", "panda_link7"));
    assert!(
        allowed("panda_link7", "panda_hand"),
        "joined through fixed joints"
    );
    assert!(allowed("panda_hand", "panda_leftfinger"));
    assert!(allowed("panda_leftfinger", "panda_rightfinger"));
    assert!(!allowed("panda_link1", "panda_link3"));
    assert!(!allowed("panda_link5", "panda_hand"));
}

#[test]
fn never_colliding_pairs_are_deterministic_and_shrink_with_more_samples() {
    let s = panda_scene();
    let a = s.world().never_colliding_pairs("panda", 500, 7).unwrap();
    let b = s.world().never_colliding_pairs("panda", 500, 7).unwrap();
    assert_eq!(a, b);
    assert!(!a.is_empty());
    // The base never reaches the elbow.
    assert!(
        a.contains(&("panda_link0".into(), "panda_link4".into())),
        "{a:?}"
    );
    for (x, y) in &a {
        assert!(!s.is_collision_allowed(&link(x), &link(y)).unwrap());
    }
    // The first 500 samples of 2000 are the same 500: more samples can only remove pairs.
    let more = s.world().never_colliding_pairs("panda", 2000, 7).unwrap();
    assert!(more.iter().all(|p| a.contains(p)));
    // A pair seen colliding at q = 0 (hand against link 5) is never reported.
    assert!(!more.contains(&("panda_hand".into(), "panda_link5".into())));
    // Allowing the found pairs never makes a valid state invalid.
    let mut allowed = panda_world();
    for (x, y) in &more {
        allowed.allow_collision(&link(x), &link(y)).unwrap();
    }
    let allowed = allowed.into_scene();
    assert!(allowed.is_valid("panda", &READY).unwrap());
    assert!(matches!(
        s.world().never_colliding_pairs("panda", 0, 1),
        Err(SceneError::InvalidArgument(_))
    ));
}

#[test]
fn check_motion_stops_before_a_thin_wall() {
    let s = panda_scene();
    let hand = s.link_pose("panda", &READY, "panda_hand").unwrap();
    // A 5 mm plate across the hand's circle about the base, at q1 = 0.
    let s = edited(&s, |w| {
        w.add_obstacle(
            "wall",
            Geometry::cuboid(0.04, 0.005, 0.04),
            Isometry3::from_parts(hand.translation, Default::default()),
        )
        .unwrap();
    });
    let (a, b) = (with_q1(-0.6), with_q1(0.6));
    assert!(s.is_valid("panda", &a).unwrap() && s.is_valid("panda", &b).unwrap());
    let res = 0.01;
    let MotionCheck::Invalid { last_valid } = s.check_motion("panda", &a, &b, res).unwrap() else {
        panic!("the edge passes through the wall");
    };
    assert!(last_valid > 0.0 && last_valid < 0.5, "{last_valid}");
    let at = |t: f64| with_q1(-0.6 + 1.2 * t);
    assert!(s.is_valid("panda", &at(last_valid)).unwrap());
    let step = 1.0 / 120.0;
    assert!(!s.is_valid("panda", &at(last_valid + step)).unwrap());
    // The reverse edge stops on the other side of the wall.
    let MotionCheck::Invalid { last_valid: back } = s.check_motion("panda", &b, &a, res).unwrap()
    else {
        panic!("the reverse edge passes through the wall too");
    };
    assert!(
        back > 0.0 && 1.0 - back > last_valid,
        "{last_valid} vs {back}"
    );
    // Checked only at its end, the edge looks free: resolution matters.
    assert_eq!(
        s.check_motion("panda", &a, &b, 2.0).unwrap(),
        MotionCheck::Valid
    );
    // A free edge is valid.
    assert_eq!(
        s.check_motion("panda", &with_q1(0.6), &with_q1(1.2), res)
            .unwrap(),
        MotionCheck::Valid
    );
    assert!(s.check_motion("panda", &a, &b, 0.0).is_err());
}

#[test]
fn a_certified_edge_check_catches_the_thin_wall_a_coarse_discrete_check_misses() {
    let s = panda_scene();
    let hand = s.link_pose("panda", &READY, "panda_hand").unwrap();
    let s = edited(&s, |w| {
        w.add_obstacle(
            "wall",
            Geometry::cuboid(0.04, 0.005, 0.04),
            Isometry3::from_parts(hand.translation, Default::default()),
        )
        .unwrap();
    });
    let (a, b) = (with_q1(-1.2), with_q1(1.2));
    // States 0.8 rad apart (q1 = -0.4, 0.4, 1.2) step over the 5 mm plate ...
    assert_eq!(
        s.check_motion("panda", &a, &b, 0.8).unwrap(),
        MotionCheck::Valid
    );
    // ... a certified check does not, whatever its tolerance.
    for tol in [0.005, 0.05, 0.5] {
        let MotionCheck::Invalid { last_valid } =
            s.check_motion_certified("panda", &a, &b, tol).unwrap()
        else {
            panic!("tolerance {tol}: the edge passes through the wall");
        };
        assert!(last_valid < 0.5, "{last_valid}");
        let at = |t: f64| with_q1(-1.2 + 2.4 * t);
        // Everything before the rejected stretch is free.
        assert_eq!(
            s.check_motion("panda", &a, &at(last_valid), 0.001).unwrap(),
            MotionCheck::Valid
        );
    }
    // A free edge is proven free.
    assert_eq!(
        s.check_motion_certified("panda", &with_q1(0.6), &with_q1(1.4), 0.02)
            .unwrap(),
        MotionCheck::Valid
    );
    assert!(s.check_motion_certified("panda", &a, &b, 0.0).is_err());
    assert!(
        World::clone(s.world())
            .set_edge_tolerance(Some(f64::NAN))
            .is_err()
    );
}

#[test]
fn two_pandas_facing_each_other_collide_through_the_other_arm() {
    let mut w = World::new();
    w.add_robot(
        "left",
        PANDA,
        "panda_link0",
        "panda_link8",
        Isometry3::identity(),
    )
    .unwrap();
    w.add_robot(
        "right",
        PANDA,
        "panda_link0",
        "panda_link8",
        Isometry3::new(Vector3::new(1.3, 0.0, 0.0), Vector3::new(0.0, 0.0, PI)),
    )
    .unwrap();
    let mut s = w.into_scene();
    let reach = [0.0, 1.2, 0.0, -0.5, 0.0, 1.5, 0.0];
    let back = [0.0, -0.5, 0.0, -2.5, 0.0, 2.0, 0.0];
    s.set_configuration("right", &back).unwrap();
    assert!(s.is_valid("left", &back).unwrap());
    s.set_configuration("right", &reach).unwrap();
    assert!(
        !s.is_valid("left", &back).unwrap(),
        "the right arm reaches into the left"
    );
    assert!(!s.is_valid("left", &reach).unwrap());
    let pairs = s.colliding_pairs("left", &reach).unwrap();
    assert!(!pairs.is_empty());
    for (mine, other) in &pairs {
        assert!(matches!(mine, Body::Link { robot, .. } if robot == "left"));
        assert!(matches!(other, Body::Link { robot, .. } if robot == "right"));
    }
    // Mirror symmetry: the same pair of configurations collides from either side.
    let d_left = s.distance("left", &back).unwrap().unwrap().distance;
    s.set_configuration("right", &back).unwrap();
    s.set_configuration("left", &reach).unwrap();
    assert!(!s.is_valid("right", &back).unwrap());
    let d_right = s.distance("right", &back).unwrap().unwrap().distance;
    assert!((d_left - d_right).abs() < 1e-9);
}

#[test]
fn an_obj_mesh_obstacle_around_the_hand_collides_and_a_bad_file_is_named() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    // The surface of a 10 cm cube as an OBJ file.
    let obj = dir.join("scene_test_cube.obj");
    let mut text = String::new();
    for i in 0..8 {
        let c = |bit: u32| if i & (1 << bit) != 0 { 0.05 } else { -0.05 };
        text.push_str(&format!("v {} {} {}\n", c(0), c(1), c(2)));
    }
    for f in [
        "1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6",
    ] {
        text.push_str(&format!("f {f}\n"));
    }
    std::fs::write(&obj, text).unwrap();
    let s = panda_scene();
    let q = with_q1(0.4);
    let hand = s.link_pose("panda", &q, "panda_hand").unwrap();
    let s = edited(&s, |w| {
        w.add_obstacle(
            "cube",
            Geometry::from_obj_file(&obj).unwrap(),
            Isometry3::from_parts(hand.translation, Default::default()),
        )
        .unwrap();
    });
    assert!(!s.is_valid("panda", &q).unwrap());
    assert!(s.is_valid("panda", &with_q1(-0.5)).unwrap());
    let bad = dir.join("scene_test_bad.obj");
    std::fs::write(&bad, "v 0 0 0\nf 1 2 3\n").unwrap();
    let err = Geometry::from_obj_file(&bad).unwrap_err();
    assert!(matches!(err, SceneError::MeshFile { .. }));
    assert!(err.to_string().contains("scene_test_bad.obj"), "{err}");
}

#[test]
fn bad_input_is_a_typed_error() {
    let mut w = panda_world();
    let s = Scene::initial(Arc::new(w.clone()));
    assert!(matches!(
        s.is_valid("nope", &READY),
        Err(SceneError::UnknownRobot { .. })
    ));
    assert!(matches!(
        s.is_valid("panda", &[0.0; 6]),
        Err(SceneError::JointCount {
            expected: 7,
            got: 6,
            ..
        })
    ));
    let mut nan = READY;
    nan[3] = f64::NAN;
    assert!(matches!(
        s.is_valid("panda", &nan),
        Err(SceneError::NonFinite { index: 3, .. })
    ));
    assert!(matches!(
        s.link_pose("panda", &READY, "gripper"),
        Err(SceneError::UnknownLink { .. })
    ));
    let err = w
        .add_robot("p2", "/no/such/robot.urdf", "a", "b", Isometry3::identity())
        .unwrap_err();
    assert!(err.to_string().contains("/no/such/robot.urdf"), "{err}");
    assert!(matches!(
        w.add_robot("p3", PANDA, "panda_link0", "gripper", Isometry3::identity()),
        Err(SceneError::Kinematics { .. })
    ));
    assert!(matches!(
        w.add_robot(
            "panda",
            PANDA,
            "panda_link0",
            "panda_link8",
            Isometry3::identity()
        ),
        Err(SceneError::DuplicateId { .. })
    ));
    let mesh = r#"<robot name="m"><link name="a"/><link name="b"><collision><geometry>
        <mesh filename="b.stl"/></geometry></collision></link>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let model = urdf_rs::read_from_string(mesh).unwrap();
    let err = w
        .add_robot_from_model("m", &model, "a", "b", Isometry3::identity())
        .unwrap_err();
    assert!(
        matches!(&err, SceneError::UnsupportedGeometry { link, .. } if link == "b"),
        "{err}"
    );
}

#[test]
fn planned_panda_motion_around_a_box_is_valid_when_rechecked_densely() {
    let s = panda_scene();
    let hand = s.link_pose("panda", &READY, "panda_hand").unwrap();
    let s = edited(&s, |w| {
        w.add_obstacle(
            "box",
            Geometry::cuboid(0.15, 0.15, 0.15),
            Isometry3::from_parts(hand.translation, Default::default()),
        )
        .unwrap();
    });
    let (start, goal) = (with_q1(-1.0), with_q1(1.0));
    assert!(matches!(
        s.check_motion("panda", &start, &goal, 0.01).unwrap(),
        MotionCheck::Invalid { .. }
    ));
    let scene = Arc::new(s);
    let mut config = PlannerConfig::new("RRTConnect");
    config.seed = 3;
    config.time_limit = 10.0;
    config.simplify = true;
    let solution = plan_joint_motion(&scene, "panda", &start, &goal, &config).unwrap();
    let path = solution.outcome.exact_path().expect("an exact path");
    eprintln!(
        "planned in {:?} ({} state checks, {} edge checks), {} states",
        solution.stats.planning_time,
        solution.stats.state_checks,
        solution.stats.motion_checks,
        path.len()
    );
    assert_eq!(path.state(0), &start);
    assert_eq!(path.state(path.len() - 1), &goal);
    assert!(
        solution.stats.motion_checks > 0,
        "the whole-edge validator is used"
    );
    for (a, b) in path.states().zip(path.states().skip(1)) {
        assert_eq!(
            scene.check_motion("panda", a, b, 0.01).unwrap(),
            MotionCheck::Valid
        );
    }
    for q in path.states() {
        assert!(scene.is_valid_exhaustive("panda", q).unwrap());
    }
    // Bad input is an error, not a planner outcome.
    assert!(plan_joint_motion(&scene, "panda", &start[..6], &goal, &config).is_err());
}

#[test]
fn with_an_edge_tolerance_every_planned_edge_is_certified() {
    // A coarse discrete resolution lets paths clip the thin plates between two checked states;
    // with a tolerance the scene certifies (repairs, or re-plans) every returned path.
    let hand = panda_scene()
        .link_pose("panda", &READY, "panda_hand")
        .unwrap();
    let mut s = panda_world();
    for (i, dz) in [-0.1, 0.0, 0.1].iter().enumerate() {
        s.add_obstacle(
            &format!("plate{i}"),
            Geometry::cuboid(0.3, 0.004, 0.05),
            Isometry3::translation(
                hand.translation.x,
                hand.translation.y,
                hand.translation.z + dz,
            ),
        )
        .unwrap();
    }
    s.set_edge_resolution(0.3).unwrap();
    s.set_edge_tolerance(Some(0.02)).unwrap();
    let scene = Arc::new(s.into_scene());
    let (start, goal) = (with_q1(-1.2), with_q1(1.2));
    let (mut solved, mut repaired) = (0, 0);
    for seed in 0..10 {
        let mut config = PlannerConfig::new("RRTConnect");
        config.seed = seed;
        config.time_limit = 5.0;
        let solution = plan_joint_motion(&scene, "panda", &start, &goal, &config).unwrap();
        let Some(path) = solution.outcome.exact_path() else {
            continue;
        };
        solved += 1;
        match solution.stats.certification {
            motion::Certification::Repaired { edges } => {
                assert!(edges >= 1);
                assert!(solution.stats.repair_solves >= 1);
                repaired += 1;
            }
            motion::Certification::Certified => {}
            other => panic!("an exact path with certification {other:?}"),
        }
        assert!(solution.stats.repair_solves <= motion::REPAIR_SOLVES);
        assert_eq!(path.state(0), &start);
        assert_eq!(path.state(path.len() - 1), &goal);
        for (a, b) in path.states().zip(path.states().skip(1)) {
            assert_eq!(
                scene.check_motion_certified("panda", a, b, 0.02).unwrap(),
                MotionCheck::Valid
            );
            assert_eq!(
                scene.check_motion("panda", a, b, 0.002).unwrap(),
                MotionCheck::Valid
            );
        }
    }
    assert!(solved >= 8, "{solved} of 10 seeds solved");
    // The repair branch ran: the plates are thinner than the resolution's step.
    assert!(repaired >= 1, "{repaired} of {solved} paths repaired");
}

#[test]
fn a_repair_that_cannot_succeed_stops_at_its_sub_solve_budget() {
    // The goal leaves the hand 1e-7 m from a sphere: free under the discrete checks, so the
    // planner reaches it, but no edge ending there can be proven free (a stretch is halved at
    // most 10 times), so every repair's sub-path fails certification. With a time limit far
    // longer than the test runs, only the repair budget's count can end the repairs: the query
    // must stop after exactly REPAIR_SOLVES sub-solves and say the budget ran out.
    let goal = with_q1(1.2);
    let hand = panda_scene()
        .link_pose("panda", &goal, "panda_hand")
        .unwrap();
    let centre = Isometry3::translation(
        hand.translation.x,
        hand.translation.y,
        hand.translation.z + 0.3,
    );
    let at = |radius: f64| {
        let mut w = panda_world();
        w.add_obstacle("ball", Geometry::Sphere { radius }, centre)
            .unwrap();
        w
    };
    // A sphere's distance to the arm falls one for one with its radius (same centre).
    let gap = panda_scene_of(at(0.05))
        .distance("panda", &goal)
        .unwrap()
        .expect("the ball is the only obstacle")
        .distance;
    let radius = 0.05 + gap - 1e-7;
    let left = panda_scene_of(at(radius))
        .distance("panda", &goal)
        .unwrap()
        .unwrap()
        .distance;
    assert!(left > 0.0 && left < 1e-6, "gap {left}");
    let mut w = at(radius);
    w.set_edge_tolerance(Some(0.02)).unwrap();
    let scene = Arc::new(w.into_scene());
    assert!(scene.is_valid("panda", &goal).unwrap());
    let mut config = PlannerConfig::new("RRTConnect");
    config.seed = 5;
    config.time_limit = 1000.0;
    let solution = plan_joint_motion(&scene, "panda", &with_q1(-1.2), &goal, &config).unwrap();
    assert_eq!(solution.outcome, motion::PlanOutcome::Timeout);
    assert_eq!(
        solution.stats.certification,
        motion::Certification::BudgetExhausted
    );
    assert_eq!(solution.stats.repair_solves, motion::REPAIR_SOLVES);
}

fn panda_scene_of(w: World) -> Scene {
    w.into_scene()
}

/// A tetrahedron's surface as a triangle mesh.
fn tetra_surface(size: f64) -> Geometry {
    Geometry::TriangleMesh {
        vertices: vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(size, 0.0, 0.0),
            Point3::new(0.0, size, 0.0),
            Point3::new(0.0, 0.0, size),
        ],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    }
}

fn random_obstacles(s: &mut World, specs: &[(f64, f64, f64, f64, u8)]) {
    for (i, &(x, y, z, size, kind)) in specs.iter().enumerate() {
        let g = match kind {
            0 => Geometry::Sphere { radius: size / 2.0 },
            1 => Geometry::Capsule {
                radius: size / 3.0,
                length: size,
            },
            2 => tetra_surface(size * 2.0),
            _ => Geometry::cuboid(size, size * 0.7, size * 1.3),
        };
        s.add_obstacle(&format!("o{i}"), g, Isometry3::translation(x, y, z))
            .unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn broad_phase_agrees_with_brute_force(
        q in proptest::collection::vec(-1.0f64..1.0, 7),
        specs in proptest::collection::vec(
            (-0.8f64..0.8, -0.8f64..0.8, 0.0f64..1.2, 0.02f64..0.3, 0u8..4), 0..45),
        margin in prop_oneof![Just(0.0), 0.0f64..0.05],
        allow in proptest::collection::vec((0usize..12, 0usize..12), 0..6),
        held in any::<bool>(),
        other_arm in proptest::option::of(proptest::collection::vec(-1.0f64..1.0, 7)),
    ) {
        // The world first (everything the old scene added, in the same order), then the
        // state: the bar attached at READY, the other arm at its random configuration.
        let mut w = panda_world();
        random_obstacles(&mut w, &specs);
        if held {
            // A bar held in the hand, and a free box near the base.
            let hand = panda_scene().link_pose("panda", &READY, "panda_hand").unwrap();
            w.add_object("bar", Geometry::cuboid(0.03, 0.03, 0.2), hand * Translation3::new(0.0, 0.0, 0.1))
                .unwrap();
            w.add_object("crate", Geometry::cuboid(0.2, 0.2, 0.2), Isometry3::translation(0.4, 0.3, 0.1))
                .unwrap();
        }
        if other_arm.is_some() {
            // A second Panda facing the first, at a random configuration.
            w.add_robot(
                "other",
                PANDA,
                "panda_link0",
                "panda_link8",
                Isometry3::new(Vector3::new(1.1, 0.0, 0.0), Vector3::new(0.0, 0.0, PI)),
            )
            .unwrap();
        }
        // Random user entries in the allowed-collision matrix.
        let links = w.link_names("panda").unwrap();
        for (a, b) in allow {
            w.allow_collision(&link(&links[a % links.len()]), &link(&links[b % links.len()]))
                .unwrap();
        }
        w.set_safety_margin(margin).unwrap();
        let mut s = w.into_scene();
        if held {
            s.set_configuration("panda", &READY).unwrap();
            s.attach_object("bar", "panda", "panda_hand").unwrap();
        }
        if let Some(t) = other_arm {
            let b = s.world().joint_bounds("other").unwrap();
            let q: Vec<f64> = t.iter().enumerate().map(|(i, t)| {
                b.lower()[i] + (t + 1.0) / 2.0 * (b.upper()[i] - b.lower()[i])
            }).collect();
            s.set_configuration("other", &q).unwrap();
        }
        let bounds = s.world().joint_bounds("panda").unwrap();
        // Map [-1, 1] onto each joint's bounds.
        let q: Vec<f64> = q.iter().enumerate().map(|(i, t)| {
            let (lo, hi) = (bounds.lower()[i], bounds.upper()[i]);
            lo + (t + 1.0) / 2.0 * (hi - lo)
        }).collect();
        let fast = s.is_valid("panda", &q).unwrap();
        prop_assert_eq!(fast, s.is_valid_exhaustive("panda", &q).unwrap());
        prop_assert_eq!(fast, s.colliding_pairs("panda", &q).unwrap().is_empty());
    }
}

/// Random Panda edges among random obstacles (with a margin, with a held bar): an edge the
/// certified check accepts is free at its start and at every state of a dense discrete
/// check; one it rejects is free (densely) up to where it says the proof ends. Both outcomes
/// must be common — at least 16 of each in 64 cases (the seed is fixed, so the counts are
/// the same in every run) — or the test proves nothing about the branch that is rare.
#[test]
fn a_certified_edge_is_free_at_every_state_along_it() {
    use proptest::test_runner::{Config, RngSeed, TestRunner};
    use std::cell::Cell;
    let (certified, rejected, rejected_dense_free) = (Cell::new(0), Cell::new(0), Cell::new(0));
    let strategy = (
        proptest::collection::vec(-1.0f64..1.0, 7),
        proptest::collection::vec(-0.6f64..0.6, 7),
        proptest::collection::vec(
            (
                -0.8f64..0.8,
                -0.8f64..0.8,
                0.0f64..1.2,
                0.02f64..0.3,
                0u8..4,
            ),
            1..20,
        ),
        prop_oneof![Just(0.0), 0.0f64..0.03],
        any::<bool>(),
        0.005f64..0.1,
    );
    let mut runner = TestRunner::new(Config {
        cases: 64,
        rng_seed: RngSeed::Fixed(17),
        failure_persistence: None,
        ..Config::default()
    });
    let result = runner.run(&strategy, |(q, dq, specs, margin, held, tol)| {
        let mut w = panda_world();
        random_obstacles(&mut w, &specs);
        if held {
            let hand = panda_scene()
                .link_pose("panda", &READY, "panda_hand")
                .unwrap();
            w.add_object(
                "bar",
                Geometry::cuboid(0.03, 0.03, 0.2),
                hand * Translation3::new(0.0, 0.0, 0.1),
            )
            .unwrap();
        }
        w.set_safety_margin(margin).unwrap();
        let mut s = w.into_scene();
        if held {
            s.set_configuration("panda", &READY).unwrap();
            s.attach_object("bar", "panda", "panda_hand").unwrap();
        }
        let bounds = s.world().joint_bounds("panda").unwrap();
        let a: Vec<f64> = q
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let (lo, hi) = (bounds.lower()[i], bounds.upper()[i]);
                lo + (t + 1.0) / 2.0 * (hi - lo)
            })
            .collect();
        let b: Vec<f64> = a
            .iter()
            .zip(&dq)
            .enumerate()
            .map(|(i, (x, d))| (x + d).clamp(bounds.lower()[i], bounds.upper()[i]))
            .collect();
        match s.check_motion_certified("panda", &a, &b, tol).unwrap() {
            MotionCheck::Valid => {
                certified.set(certified.get() + 1);
                prop_assert!(s.is_valid("panda", &a).unwrap());
                prop_assert_eq!(
                    s.check_motion("panda", &a, &b, 0.002).unwrap(),
                    MotionCheck::Valid
                );
            }
            MotionCheck::Invalid { last_valid } => {
                rejected.set(rejected.get() + 1);
                prop_assert!((0.0..=1.0).contains(&last_valid), "{last_valid}");
                // The proven part, [0, last_valid], is free at every state of a dense check
                // (its start is free unless nothing was proven).
                if last_valid > 0.0 {
                    prop_assert!(s.is_valid("panda", &a).unwrap());
                    let end: Vec<f64> = a
                        .iter()
                        .zip(&b)
                        .map(|(x, y)| x + last_valid * (y - x))
                        .collect();
                    prop_assert_eq!(
                        s.check_motion("panda", &a, &end, 0.002).unwrap(),
                        MotionCheck::Valid
                    );
                }
                // A rejected edge is often in collision; one a dense check finds free passes
                // within about the tolerance of something (a conservative rejection).
                if s.check_motion("panda", &a, &b, 0.002).unwrap() == MotionCheck::Valid
                    && s.is_valid("panda", &a).unwrap()
                {
                    rejected_dense_free.set(rejected_dense_free.get() + 1);
                }
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let (c, r) = (certified.get(), rejected.get());
    eprintln!(
        "{c} certified, {r} rejected ({} of them free at every dense state)",
        rejected_dense_free.get()
    );
    assert!(c >= 16 && r >= 16, "{c} certified, {r} rejected of 64");
}
