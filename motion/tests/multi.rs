//! Multi-arm planning: the prioritised planner moves an arm that is in the way, centralised and
//! prioritised both solve a two-arm problem, every sequence re-checked at a fine resolution,
//! the same seed gives the same result.
mod common;
use common::{PANDA, PLANAR};
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::Arc;

use motion::PlannerConfig;
use motion::multi::{
    MotionKind, Move, PrioritisedOptions, SequenceFailure, check_sequence, plan_centralised,
    plan_prioritised,
};
use motion::scene::{Scene, World};
use motion_bench::{Mode, compare_modes, panda_cell};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Two planar 3-link arms (0.75 m reach) in one plane, bases 0.9 m apart facing each other:
/// `a` at the origin pointing up (+y), `b` at x = 0.9 stretched towards `a` (its tip at x =
/// 0.15).
fn planar_pair() -> Scene {
    let mut w = World::new();
    w.add_robot("a", PLANAR, "base_link", "tool", Isometry3::identity())
        .unwrap();
    let b = Isometry3::new(Vector3::new(0.9, 0.0, 0.0), Vector3::z() * PI);
    w.add_robot("b", PLANAR, "base_link", "tool", b).unwrap();
    let mut s = w.into_scene();
    s.set_configuration("a", &[FRAC_PI_2, 0.0, 0.0]).unwrap();
    s.set_configuration("b", &[0.0, 0.0, 0.0]).unwrap();
    s
}

/// RRTConnect with `seed`, ended by an iteration budget rather than the clock: it stops at its
/// first solution, or after 20 000 iterations (a blocked first attempt of the prioritised
/// planner ends there too). The time limit, 60 s, is only a safety net, so that two runs with
/// one seed give the same result however loaded the machine is.
fn config(seed: u64) -> PlannerConfig {
    let mut c = PlannerConfig::new("RRTConnect");
    c.seed = seed;
    c.time_limit = 60.0;
    c.termination = motion::Termination {
        exact_solution: true,
        max_iterations: Some(20_000),
        ..motion::Termination::default()
    };
    c
}

/// Replays the motions on a fresh copy of the scene at a quarter of its edge resolution.
fn recheck(fresh: impl Fn() -> Scene, motions: &[motion::multi::PlannedMotion]) {
    let mut s = fresh();
    let fine = s.world().edge_resolution() / 4.0;
    assert_eq!(check_sequence(&mut s, motions, fine).unwrap(), None);
}

#[test]
fn an_idle_arm_on_the_movers_goal_retreats_first() {
    // a's goal, stretched along +x, runs through b's links.
    let goal = [0.0, 0.0, 0.0];
    let scene = planar_pair();
    assert!(!scene.is_valid("a", &goal).unwrap());
    assert!(scene.is_valid_ignoring("a", &goal, &["b"]).unwrap());

    // Without retreats the motion cannot be planned.
    let no_retreats = PrioritisedOptions {
        retreats: false,
        ..PrioritisedOptions::default()
    };
    let out =
        plan_prioritised(&scene, &[Move::joints("a", goal)], &no_retreats, &config(1)).unwrap();
    assert!(
        matches!(
            out.failure,
            Some(SequenceFailure::NoPath { request: 0, .. })
        ),
        "{out:?}"
    );
    assert!(out.motions.is_empty());

    let out = plan_prioritised(
        &scene,
        &[Move::joints("a", goal)],
        &PrioritisedOptions::default(),
        &config(1),
    )
    .unwrap();
    assert!(out.is_complete(), "{out:?}");
    let kinds: Vec<(&str, MotionKind)> = out
        .motions
        .iter()
        .map(|m| (m.robot.as_str(), m.kind))
        .collect();
    assert_eq!(
        kinds,
        [("b", MotionKind::Retreat), ("a", MotionKind::Motion)]
    );
    assert!(out.motions.iter().all(|m| m.request == 0));
    // The end state follows the plan: a at its goal, b where it retreated to.
    let end = scene.with_state(out.end.clone()).unwrap();
    assert_eq!(end.configuration("a").unwrap(), goal);
    let retreat = &out.motions[0].path;
    assert_eq!(
        end.configuration("b").unwrap(),
        retreat.state(retreat.len() - 1)
    );
    recheck(planar_pair, &out.motions);
}

#[test]
fn centralised_and_prioritised_both_solve_a_two_arm_swap() {
    // a swings from +y to -y (past b's side), b from pointing at a to pointing +y.
    let goals = [vec![-FRAC_PI_2, 0.0, 0.0], vec![-FRAC_PI_2, 0.0, 0.0]];
    let scene = planar_pair();
    let moves = [
        Move::joints("a", goals[0].clone()),
        Move::joints("b", goals[1].clone()),
    ];
    let out = plan_prioritised(&scene, &moves, &PrioritisedOptions::default(), &config(2)).unwrap();
    assert!(out.is_complete(), "{out:?}");
    let end = scene.with_state(out.end.clone()).unwrap();
    assert_eq!(end.configuration("a").unwrap(), goals[0]);
    assert_eq!(end.configuration("b").unwrap(), goals[1]);
    recheck(planar_pair, &out.motions);

    let scene = Arc::new(planar_pair());
    let plan = plan_centralised(&scene, &["a", "b"], &goals, &config(2)).unwrap();
    let path = plan
        .solution
        .outcome
        .exact_path()
        .expect("a centralised path");
    let fine = scene.world().edge_resolution() / 4.0;
    for (a, b) in path.states().zip(path.states().skip(1)) {
        assert_eq!(
            scene
                .check_motion_together(&["a", "b"], a, b, fine)
                .unwrap(),
            motion::MotionCheck::Valid
        );
    }
    let split = plan.split().unwrap();
    assert_eq!(split[0].state(split[0].len() - 1), goals[0].as_slice());
    assert_eq!(split[1].state(0), [0.0, 0.0, 0.0]);
    assert_eq!(split[1].state(split[1].len() - 1), goals[1].as_slice());
}

#[test]
fn the_same_seed_gives_the_same_sequence() {
    let moves = [
        Move::joints("a", [0.0, 0.0, 0.0]),
        Move::joints("b", [0.3, -0.4, 0.2]),
    ];
    let run = |seed: u64| {
        let scene = planar_pair();
        let options = PrioritisedOptions {
            seed,
            ..PrioritisedOptions::default()
        };
        plan_prioritised(&scene, &moves, &options, &config(seed)).unwrap()
    };
    let first = run(5);
    assert!(first.is_complete(), "{first:?}");
    assert_eq!(first, run(5));
    recheck(planar_pair, &first.motions);
}

#[test]
fn bad_input_is_an_error_before_anything_moves() {
    let scene = Arc::new(planar_pair());
    let o = PrioritisedOptions::default();
    let c = config(0);
    assert!(plan_prioritised(&scene, &[Move::joints("c", [0.0; 3])], &o, &c).is_err());
    assert!(plan_prioritised(&scene, &[Move::joints("a", [0.0; 2])], &o, &c).is_err());
    let moves = [
        Move::joints("a", [0.1, 0.0, 0.0]),
        Move::joints("b", [f64::NAN, 0.0, 0.0]),
    ];
    assert!(plan_prioritised(&scene, &moves, &o, &c).is_err());
    assert_eq!(scene.configuration("a").unwrap(), [FRAC_PI_2, 0.0, 0.0]);
    // A shared scene is planned from, not in: it stays where it was, the outcome's end
    // state holds the goal.
    let other = Arc::clone(&scene);
    let out = plan_prioritised(&scene, &[Move::joints("a", [0.1, 0.0, 0.0])], &o, &c).unwrap();
    assert!(out.is_complete(), "{out:?}");
    for s in [&scene, &other] {
        assert_eq!(s.configuration("a").unwrap(), [FRAC_PI_2, 0.0, 0.0]);
        assert_eq!(s.configuration("b").unwrap(), [0.0, 0.0, 0.0]);
    }
    assert_eq!(
        out.end.configuration(scene.world(), "a").unwrap(),
        [0.1, 0.0, 0.0]
    );
    drop(other);
    assert!(plan_centralised(&scene, &["a", "a"], &[vec![0.0; 3], vec![0.0; 3]], &c).is_err());
}

/// Arm 1 of the two-Panda cell reaching over the table centre.
const REACH: [f64; 7] = [0.0, 0.3, 0.0, -2.0, 0.0, 2.3, 0.785];

fn panda_pair() -> Scene {
    let mut s = panda_cell(PANDA, 2).unwrap();
    s.set_configuration("arm1", &REACH).unwrap();
    s
}

#[test]
fn a_panda_reaching_over_the_table_retreats_for_the_other_ones_tool_pose() {
    let scene = panda_pair();
    // arm0's tool pointing down where arm1's fingertips are, above the table.
    let hand = scene
        .link_pose("arm1", &REACH, "panda_hand_tcp")
        .unwrap()
        .translation
        .vector;
    assert!(hand.x < 0.1 && hand.z > 0.1, "{hand}");
    assert!(
        scene.is_valid("arm1", &REACH).unwrap(),
        "{:?}",
        scene.colliding_pairs("arm1", &REACH)
    );
    let target = Isometry3::from_parts(
        Translation3::from(hand),
        UnitQuaternion::from_euler_angles(PI, 0.0, 0.0),
    );
    let mut c = config(4);
    c.simplify = true;
    let out = plan_prioritised(
        &scene,
        &[Move::pose("arm0", target)],
        &PrioritisedOptions::default(),
        &c,
    )
    .unwrap();
    assert!(out.is_complete(), "{out:?}");
    assert_eq!(out.retreats().count(), 1);
    assert_eq!(out.motions[0].robot, "arm1");
    assert_eq!(out.motions[0].kind, MotionKind::Retreat);
    let last = out.motions.last().unwrap();
    assert_eq!(
        (last.robot.as_str(), last.kind),
        ("arm0", MotionKind::Motion)
    );
    let end = last.path.state(last.path.len() - 1);
    let tcp = scene.link_pose("arm0", end, "panda_hand_tcp").unwrap();
    let err = tcp.inv_mul(&target);
    assert!(err.translation.vector.norm() < 1e-4 && err.rotation.angle() < 1e-3);
    recheck(panda_pair, &out.motions);
}

#[test]
fn compare_modes_reports_both_modes_on_the_same_queries() {
    let scene = planar_pair();
    let before: Vec<Vec<f64>> = ["a", "b"]
        .iter()
        .map(|r| scene.configuration(r).unwrap().to_vec())
        .collect();
    let c = config(0);
    let reports = compare_modes(&scene, &["a", "b"], 3, 11, &c).unwrap();
    assert_eq!(reports.len(), 2);
    assert_eq!(reports[0].mode, Mode::Prioritised);
    assert_eq!(reports[1].mode, Mode::Centralised);
    // Three-DOF arms in an open plane, each query ending at the first solution or after an
    // iteration budget (not the clock): both modes solve every one of these easy queries.
    for r in &reports {
        assert_eq!((r.arms, r.queries), (2, 3));
        assert_eq!(r.success_rate, 1.0, "{reports:?}");
        assert!(r.median_ms.is_finite() && r.median_ms >= 0.0);
    }
    for (r, q) in ["a", "b"].iter().zip(&before) {
        assert_eq!(scene.configuration(r).unwrap(), q.as_slice());
    }
}

#[test]
fn exchange_queries_put_each_tool_where_the_next_one_starts() {
    use motion_bench::{QuerySpace, random_queries};
    let s = panda_cell(PANDA, 3).unwrap();
    let ids = ["arm0", "arm1", "arm2"];
    let qs = random_queries(&s, &ids, 3, 5, QuerySpace::Exchange).unwrap();
    assert_eq!(
        qs,
        random_queries(&s, &ids, 3, 5, QuerySpace::Exchange).unwrap()
    );
    let tcp = |id: &str, q: &[f64]| {
        s.link_pose(id, q, "panda_hand_tcp")
            .unwrap()
            .translation
            .vector
    };
    for (start, goal) in &qs {
        let starts: Vec<&[f64]> = start.iter().map(Vec::as_slice).collect();
        let goals: Vec<&[f64]> = goal.iter().map(Vec::as_slice).collect();
        assert!(s.is_valid_together(&ids, &starts).unwrap());
        assert!(s.is_valid_together(&ids, &goals).unwrap());
        for i in 0..3 {
            let next = (i + 1) % 3;
            let d = (tcp(ids[i], &goal[i]) - tcp(ids[next], &start[next])).norm();
            assert!(d < 1e-4, "arm {i}: {d} m from arm {next}'s start");
        }
    }
}

#[test]
fn two_pandas_exchanging_places_both_ways_rechecked_finely() {
    use motion_bench::{QuerySpace, random_queries};
    let ids = ["arm0", "arm1"];
    let cell = || panda_cell(PANDA, 2).unwrap();
    let base = cell();
    let (start, goal) = random_queries(&base, &ids, 1, 21, QuerySpace::Exchange)
        .unwrap()
        .remove(0);
    let at_start = || {
        let mut s = cell();
        for (id, q) in ids.iter().zip(&start) {
            s.set_configuration(id, q).unwrap();
        }
        s
    };
    let c = config(8);

    let scene = at_start();
    let moves: Vec<Move> = ids
        .iter()
        .zip(&goal)
        .map(|(id, g)| Move::joints(*id, g.clone()))
        .collect();
    let out = plan_prioritised(&scene, &moves, &PrioritisedOptions::default(), &c).unwrap();
    assert!(out.is_complete(), "{out:?}");
    // arm0's goal is where arm1's tool starts: arm1 has to make way first.
    assert!(out.retreats().count() >= 1, "{out:?}");
    recheck(at_start, &out.motions);
    for (id, g) in ids.iter().zip(&goal) {
        assert_eq!(
            out.end.configuration(scene.world(), id).unwrap(),
            g.as_slice()
        );
    }

    let scene = Arc::new(at_start());
    let plan = plan_centralised(&scene, &ids, &goal, &c).unwrap();
    let path = plan
        .solution
        .outcome
        .exact_path()
        .expect("a centralised path");
    let fine = scene.world().edge_resolution() / 4.0;
    for (a, b) in path.states().zip(path.states().skip(1)) {
        assert_eq!(
            scene.check_motion_together(&ids, a, b, fine).unwrap(),
            motion::MotionCheck::Valid
        );
    }
    // Same seed, same centralised path.
    let again = plan_centralised(&scene, &ids, &goal, &c).unwrap();
    assert_eq!(again.solution.outcome, plan.solution.outcome);
}

#[test]
fn an_idle_arm_across_the_movers_only_way_retreats_first() {
    // a swings from +y to -y; its joints cannot wrap, so it must pass +x, where b lies
    // stretched towards it. a's goal itself is free.
    let goal = [-FRAC_PI_2, 0.0, 0.0];
    let scene = planar_pair();
    assert!(scene.is_valid("a", &goal).unwrap());
    let c = config(3);
    let out = plan_prioritised(
        &scene,
        &[Move::joints("a", goal)],
        &PrioritisedOptions::default(),
        &c,
    )
    .unwrap();
    assert!(out.is_complete(), "{out:?}");
    let kinds: Vec<(&str, MotionKind)> = out
        .motions
        .iter()
        .map(|m| (m.robot.as_str(), m.kind))
        .collect();
    assert_eq!(
        kinds,
        [("b", MotionKind::Retreat), ("a", MotionKind::Motion)]
    );
    recheck(planar_pair, &out.motions);
}

/// OMPL's `CompoundStateSpace` through the shim ([`motion::Planner::new_compound`]): flat
/// states in and out, per-part bounds, the compound metric, the same errors as the plain space.
mod compound {
    use motion::{
        Goal, JointBounds, MotionError, PlanOutcome, Planner, PlannerConfig, Termination,
    };

    /// Part 0: two joints in [-1, 1]; part 1: three joints in [2, 3].
    fn parts() -> Vec<JointBounds> {
        vec![
            JointBounds::new(vec![-1.0; 2], vec![1.0; 2]).unwrap(),
            JointBounds::new(vec![2.0; 3], vec![3.0; 3]).unwrap(),
        ]
    }

    /// Part 0 must pass a wall at x in [-0.1, 0.1] below y = 0.5 while part 1 is in the
    /// lower half of its first joint (x < 2.5): the parts must coordinate.
    fn valid(q: &[f64]) -> bool {
        !(q[0].abs() < 0.1 && q[1] < 0.5 && q[2] > 2.5)
    }

    fn config(name: &str, seed: u64) -> PlannerConfig {
        let mut c = PlannerConfig::new(name);
        c.seed = seed;
        c.time_limit = 5.0;
        c.termination = Termination {
            exact_solution: true,
            max_iterations: Some(20_000),
            ..Termination::default()
        };
        c
    }

    fn solve(c: &PlannerConfig) -> Result<PlanOutcome, MotionError> {
        let mut p = Planner::new_compound(&parts(), c)?;
        p.set_state_validity(valid);
        p.set_start(&[-0.5, -0.5, 2.8, 2.2, 2.2])?;
        p.set_goal(Goal::State(vec![0.5, -0.5, 2.8, 2.8, 2.8]))?;
        Ok(p.solve()?.outcome)
    }

    #[test]
    fn a_compound_problem_solves_with_flat_paths_inside_each_parts_bounds() {
        let c = config("RRTConnect", 3);
        let p = Planner::new_compound(&parts(), &c).unwrap();
        assert_eq!(p.parts(), &[2, 3]);
        assert_eq!(p.bounds().dim(), 5);
        let outcome = solve(&c).unwrap();
        let path = outcome.exact_path().expect("an exact path");
        assert_eq!(path.dim(), 5);
        assert_eq!(path.state(0), &[-0.5, -0.5, 2.8, 2.2, 2.2]);
        assert_eq!(path.state(path.len() - 1), &[0.5, -0.5, 2.8, 2.8, 2.8]);
        // The straight line is blocked, so the planner must have sampled: every state inside
        // its own part's box (part 1's [2, 3] is disjoint from part 0's [-1, 1]).
        assert!(path.len() > 2, "{path:?}");
        for q in path.states() {
            assert!(valid(q), "{q:?}");
            assert!(q[..2].iter().all(|x| (-1.0..=1.0).contains(x)), "{q:?}");
            assert!(q[2..].iter().all(|x| (2.0..=3.0).contains(x)), "{q:?}");
        }
        // Every edge re-checked finely (the default discrete validator was used).
        for (a, b) in path.states().zip(path.states().skip(1)) {
            for k in 0..=100 {
                let t = f64::from(k) / 100.0;
                let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect();
                assert!(valid(&q), "{a:?} -> {b:?} at {t}");
            }
        }
        // Same seed, same path.
        assert_eq!(solve(&c).unwrap(), outcome);
    }

    #[test]
    fn the_compound_metric_is_the_sum_of_the_parts_distances() {
        let c = PlannerConfig::new("RRTConnect");
        let compound = Planner::new_compound(&parts(), &c).unwrap();
        let plain = Planner::new(&JointBounds::concat(&parts()).unwrap(), &c).unwrap();
        let a = [0.0, 0.0, 2.0, 2.0, 2.0];
        let b = [0.3, 0.4, 2.0, 2.8, 2.6];
        // |(0.3, 0.4)| + |(0, 0.8, 0.6)| = 0.5 + 1.0, against sqrt(0.25 + 1.0) concatenated.
        let dc = compound.distance(&a, &b).unwrap();
        let dp = plain.distance(&a, &b).unwrap();
        assert!((dc - 1.5).abs() < 1e-12, "{dc}");
        assert!((dp - 1.25f64.sqrt()).abs() < 1e-12, "{dp}");
        // One part moving: the two metrics agree.
        let b1 = [0.3, 0.4, 2.0, 2.0, 2.0];
        assert!((compound.distance(&a, &b1).unwrap() - 0.5).abs() < 1e-12);
        assert!(matches!(
            compound.distance(&a, &b[..4]),
            Err(MotionError::DimensionMismatch { .. })
        ));
        // The metric sets OMPL's default range (at setup, so after a solve): 0.2 x the
        // maximum extent, which is the sum of the parts' diagonals (sqrt(8) + sqrt(3)) in
        // the compound space.
        let (mut compound, mut plain) = (compound, plain);
        for p in [&mut compound, &mut plain] {
            p.set_state_validity(|_| true);
            p.set_start(&a).unwrap();
            p.set_goal(Goal::State(b.to_vec())).unwrap();
            assert!(p.solve().unwrap().outcome.is_exact());
        }
        let range: f64 = compound.param("range").unwrap().parse().unwrap();
        let expected = 0.2 * (8f64.sqrt() + 3f64.sqrt());
        assert!((range - expected).abs() < 1e-6, "{range} vs {expected}");
        let plain_range: f64 = plain.param("range").unwrap().parse().unwrap();
        assert!(
            (plain_range - 0.2 * 11f64.sqrt()).abs() < 1e-6,
            "{plain_range}"
        );
    }

    #[test]
    fn compound_errors_are_typed_like_the_plain_spaces() {
        assert!(matches!(
            Planner::new_compound(&parts(), &PlannerConfig::new("RRTConect")),
            Err(MotionError::UnknownPlanner { .. })
        ));
        let c = PlannerConfig::new("RRTConnect").param("rang", 0.5);
        match Planner::new_compound(&parts(), &c) {
            Err(MotionError::UnknownParam { key, known, .. }) => {
                assert_eq!(key, "rang");
                assert!(known.iter().any(|k| k == "range"), "{known:?}");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            Planner::new_compound(&[], &PlannerConfig::new("RRTConnect")),
            Err(MotionError::InvalidConfig(_))
        ));
        let mut p = Planner::new_compound(&parts(), &PlannerConfig::new("RRTConnect")).unwrap();
        assert!(matches!(
            p.set_start(&[0.0; 4]),
            Err(MotionError::DimensionMismatch { .. })
        ));
        // A panic in the validity test becomes an error, not an unwind into C++.
        p.set_state_validity(|q| {
            assert!(q[0] < 0.9, "boom");
            true
        });
        p.set_start(&[-0.5, -0.5, 2.5, 2.5, 2.5]).unwrap();
        p.set_goal(Goal::State(vec![0.95, 0.0, 2.5, 2.5, 2.5]))
            .unwrap();
        assert!(matches!(
            p.solve(),
            Err(MotionError::CallbackPanicked { .. })
        ));
    }

    #[test]
    fn every_planner_solves_a_compound_problem() {
        let mut failed = Vec::new();
        // AStarGrid has no OMPL space (it plans on the concatenated lattice).
        for name in motion::planner_names()
            .into_iter()
            .filter(|n| n != "AStarGrid")
        {
            let mut c = config(&name, 5);
            if [
                "pRRT",
                "pSBL",
                "CForest",
                "AnytimePathShortening",
                "PRM",
                "PRMstar",
                "SPARS",
                "SPARStwo",
            ]
            .contains(&name.as_str())
            {
                c.termination.max_iterations = None;
            }
            if name == "SST" {
                c = c
                    .param("selection_radius", 0.2)
                    .param("pruning_radius", 0.1);
                c.goal_threshold = 0.05;
                c.termination.max_iterations = Some(200_000);
            }
            match solve(&c) {
                Ok(o) if o.is_exact() => {}
                other => failed.push(format!("{name}: {other:?}")),
            }
        }
        assert!(failed.is_empty(), "{failed:#?}");
    }
}

#[test]
fn the_centralised_planner_searches_the_compound_space_of_the_arms() {
    let scene = Arc::new(panda_cell(PANDA, 2).unwrap());
    let c = config(1);
    let planner = motion::multi::centralised_planner(&scene, &["arm0", "arm1"], &c).unwrap();
    assert_eq!(planner.parts(), &[7, 7]);
    let bounds = scene.world().joint_bounds("arm0").unwrap();
    assert_eq!(&planner.bounds().lower()[7..], bounds.lower());
    assert_eq!(&planner.bounds().upper()[..7], bounds.upper());
    // Both arms move their first joint by 0.3 rad: 0.3 + 0.3 in the compound space, where one
    // concatenated 14-dimensional space measures 0.3 * sqrt(2).
    let a = vec![0.0; 14];
    let mut b = a.clone();
    b[0] = 0.3;
    b[7] = 0.3;
    let d = planner.distance(&a, &b).unwrap();
    assert!((d - 0.6).abs() < 1e-12, "{d}");
}
