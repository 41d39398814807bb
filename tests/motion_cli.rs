//! `relay motion` and `relay bench motion` end to end: a timed trajectory that is valid in the
//! scene and within the URDF's velocity limits, tool-pose goals, exit codes and errors.

use motion::MotionCheck;
use relay::scenario::Scenario;

const SHELVES: &str = "scenarios/panda_shelves.toml";
const SHELVES_GOAL: &str = "2.029,0.0179,-2.4607,-1.6919,-1.2391,1.9765,2.0966";

mod common;
use common::{json, relay, repo, stderr};

/// The trajectory's samples as (t, q).
fn samples(v: &serde_json::Value) -> Vec<(f64, Vec<f64>)> {
    v["data"]["trajectory"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let q = s["q"].as_array().unwrap();
            (
                s["t"].as_f64().unwrap(),
                q.iter().map(|x| x.as_f64().unwrap()).collect(),
            )
        })
        .collect()
}

#[test]
fn a_joint_goal_gives_a_timed_trajectory_valid_in_the_scene_and_within_the_limits() {
    let o = relay(&[
        "motion",
        SHELVES,
        "--robot",
        "panda",
        "--to",
        SHELVES_GOAL,
        "--seed",
        "3",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["data"]["outcome"], "exact");
    let s = samples(&v);
    let scenario = Scenario::load(repo(SHELVES)).unwrap();
    let scene = scenario.build_scene().unwrap();
    let start = scenario.robots[0].start.clone().unwrap();
    let goal: Vec<f64> = SHELVES_GOAL
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(s.first().unwrap().1, start);
    assert_eq!(s.last().unwrap().1, goal);
    let duration = v["data"]["duration"].as_f64().unwrap();
    assert!((s.last().unwrap().0 - duration).abs() < 1e-9);
    let segments: f64 = v["data"]["segment_durations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_f64().unwrap())
        .sum();
    assert!((segments - duration).abs() < 1e-9);
    let vmax: Vec<f64> = scene
        .world()
        .chain("panda")
        .unwrap()
        .limits()
        .iter()
        .map(|l| l.velocity)
        .collect();
    for w in s.windows(2) {
        let ((t0, a), (t1, b)) = (&w[0], &w[1]);
        assert!(t1 > t0);
        // Between samples the arm moves on the straight segment, checked finely.
        assert_eq!(
            scene.check_motion("panda", a, b, 0.005).unwrap(),
            MotionCheck::Valid,
            "{t0} -> {t1}"
        );
        for (j, (x, y)) in a.iter().zip(b).enumerate() {
            let speed = (y - x).abs() / (t1 - t0);
            assert!(
                speed <= vmax[j] * (1.0 + 1e-6),
                "joint {j}: {speed} > {}",
                vmax[j]
            );
        }
    }
}

#[test]
fn a_tool_pose_goal_ends_at_the_pose() {
    let o = relay(&[
        "motion",
        "scenarios/panda_cage.toml",
        "--robot",
        "panda",
        "--to-pose",
        "0.3,0.0,0.6,3.0,0,0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let q = samples(&v).last().unwrap().1.clone();
    let scene = Scenario::load(repo("scenarios/panda_cage.toml"))
        .unwrap()
        .build_scene()
        .unwrap();
    let tool = scene.link_pose("panda", &q, "panda_hand_tcp").unwrap();
    assert!((tool.translation.vector - nalgebra::Vector3::new(0.3, 0.0, 0.6)).norm() < 1e-4);
    let want = nalgebra::UnitQuaternion::from_euler_angles(3.0, 0.0, 0.0);
    assert!(
        tool.rotation.angle_to(&want) < 1e-3,
        "{} {:?}",
        tool.rotation.angle_to(&want),
        tool
    );
}

#[test]
fn bad_goals_are_errors_that_say_why() {
    let o = relay(&[
        "motion",
        SHELVES,
        "--robot",
        "panda",
        "--to-pose",
        "2,0,0.5,0,0,0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("out of reach"), "{}", stderr(&o));
    // Arm stretched down through the table.
    let o = relay(&[
        "motion",
        SHELVES,
        "--robot",
        "panda",
        "--to",
        "0,1.5,0,-0.5,0,1.5,0.785",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("obstacle table"), "{}", stderr(&o));
    let o = relay(&["motion", SHELVES, "--robot", "panda", "--to", "0,0,0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("7 joints"), "{}", stderr(&o));
    let o = relay(&["motion", SHELVES, "--robot", "ur5", "--to", "0,0,0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown robot 'ur5'"), "{}", stderr(&o));
    let o = relay(&[
        "motion",
        SHELVES,
        "--robot",
        "panda",
        "--to",
        SHELVES_GOAL,
        "--planner",
        "RRTfast",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("RRTConnect"),
        "the error lists the planners: {}",
        stderr(&o)
    );
}

#[test]
fn no_path_within_the_budget_exits_1() {
    // One RRTConnect iteration cannot get through the cage.
    let text = std::fs::read_to_string(repo("scenarios/panda_cage.toml"))
        .unwrap()
        .replace("../assets", &repo("assets").display().to_string())
        .replace(
            "params = { range = 1.0 }",
            "params = { range = 1.0 }\ntermination = { max_iterations = 1 }",
        );
    let dir = std::env::temp_dir().join(format!("relay-motion-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cage.toml");
    std::fs::write(&path, text).unwrap();
    let o = relay(&[
        "motion",
        path.to_str().unwrap(),
        "--robot",
        "panda",
        "--to",
        "2.35,1.0,0.0,-0.8,0.0,2.5,0.785",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
}

#[test]
fn bench_motion_prints_one_json_line_per_planner() {
    let o = relay(&[
        "bench",
        "motion",
        SHELVES,
        "--planner",
        "RRTConnect",
        "--planner",
        "RRTstar",
        "--queries",
        "3",
        "--time-limit",
        "0.2",
        "--checks",
        "1000",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert!(lines.iter().all(|l| l["type"] == "bench_motion"));
    let lines: Vec<&serde_json::Value> = lines.iter().map(|l| &l["data"]).collect();
    for (l, name) in lines.iter().zip(["RRTConnect", "RRTstar"]) {
        assert_eq!(l["scene"], "panda_shelves");
        assert_eq!(l["planner"], name);
        assert_eq!(l["queries"], 3);
        let rate = l["success_rate"].as_f64().unwrap();
        // RRT* at 0.2 s may or may not find a path on a loaded machine: only the range.
        assert!((0.0..=1.0).contains(&rate));
        assert!(l["median_ms"].as_f64().unwrap() > 0.0);
        assert!(l["p95_ms"].as_f64().unwrap() >= l["median_ms"].as_f64().unwrap());
        assert!(l["checks_per_s"].as_f64().unwrap() > 0.0);
    }
    // The shelves query is easy for RRTConnect, which stops at its first solution (a few ms
    // here): with a time limit that is only a safety net, every query is solved.
    let o = relay(&[
        "bench",
        "motion",
        SHELVES,
        "--planner",
        "RRTConnect",
        "--queries",
        "3",
        "--time-limit",
        "30",
        "--checks",
        "100",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(json(&o)["data"]["success_rate"], 1.0, "{}", stderr(&o));
    let o = relay(&["bench", "motion", "scenarios/nothing.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("scenarios/nothing.toml"),
        "{}",
        stderr(&o)
    );
}

/// `relay bench motion --arms 2 --json` succeeded with one line per mode, prioritised first,
/// each naming the scene, 2 arms and `queries` queries, with a success rate in [0, 1] and a
/// positive median.
fn assert_mode_lines(o: &std::process::Output, scene: &str, queries: u64) {
    assert!(o.status.success(), "{}", stderr(o));
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(lines.iter().all(|l| l["type"] == "bench_modes"));
    let lines: Vec<&serde_json::Value> = lines.iter().map(|l| &l["data"]).collect();
    let modes: Vec<&str> = lines.iter().map(|l| l["mode"].as_str().unwrap()).collect();
    assert_eq!(modes, ["prioritised", "centralised"]);
    for l in lines {
        assert_eq!(l["scene"], scene);
        assert_eq!(l["arms"], 2);
        assert_eq!(l["queries"], queries);
        assert!((0.0..=1.0).contains(&l["success_rate"].as_f64().unwrap()));
        assert!(l["median_ms"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn bench_motion_arms_prints_one_json_line_per_mode() {
    let o = relay(&[
        "bench",
        "motion",
        "scenarios/panda_cell4.toml",
        "--arms",
        "2",
        "--queries",
        "2",
        "--time-limit",
        "1",
        "--json",
    ]);
    assert_mode_lines(&o, "panda_cell4", 2);
    // The MOVO's two scenario queries are easy (a few ms each for RRTConnect, which stops at
    // its first solution; the time limit is only a net): both modes solve every one.
    let o = relay(&[
        "bench",
        "motion",
        "scenarios/movo_tables.toml",
        "--arms",
        "2",
        "--queries-in",
        "scenario",
        "--queries",
        "2",
        "--time-limit",
        "30",
        "--json",
    ]);
    assert_mode_lines(&o, "movo_tables", 2);
    for l in String::from_utf8_lossy(&o.stdout).lines() {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        assert_eq!(v["data"]["success_rate"], 1.0, "{l}");
    }
    let o = relay(&[
        "bench",
        "motion",
        "scenarios/panda_table.toml",
        "--arms",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("has 1 robots"), "{}", stderr(&o));
}

const SHELVES_CELL: &str = "scenarios/panda_shelves_cell.toml";

/// A robot id with its start and goal joint vectors.
type ArmQuery = (String, Vec<f64>, Vec<f64>);

/// Each arm's start and goal in the shelves cell, by robot, from its `[[queries]]`.
fn shelves_cell() -> (Scenario, Vec<ArmQuery>) {
    let scenario = Scenario::load(repo(SHELVES_CELL)).unwrap();
    let queries = scenario
        .queries
        .iter()
        .map(|q| match &q.goal {
            relay::scenario::QueryGoal::Joints(g) => (q.robot.clone(), q.start.clone(), g.clone()),
            other => panic!("{other:?}"),
        })
        .collect();
    (scenario, queries)
}

#[test]
fn the_shelves_cell_starts_and_goals_are_valid_together_in_every_combination() {
    let (scenario, queries) = shelves_cell();
    assert_eq!(scenario.robots.len(), 4);
    let ids: Vec<&str> = scenario.robots.iter().map(|r| r.id.as_str()).collect();
    let robots: Vec<&str> = queries.iter().map(|q| q.0.as_str()).collect();
    assert_eq!(robots, ids, "one query per arm, in robot order");
    let scene = scenario.build_scene().unwrap();
    // Every mix of arms at their starts and at their goals: what both planners pass through.
    for mask in 0..(1u32 << ids.len()) {
        let qs: Vec<&[f64]> = queries
            .iter()
            .enumerate()
            .map(|(i, q)| if mask >> i & 1 == 1 { &q.2 } else { &q.1 }.as_slice())
            .collect();
        assert!(
            scene.is_valid_together(&ids, &qs).unwrap(),
            "mask {mask:04b}"
        );
    }
    // The narrow part is real: at every start and goal, each of the first four joints collides
    // when moved 0.2 rad one way or the other (the cabinet's windows and lids), where in
    // panda_shelves (the same start and goal under open shelf boards) joint 1 moves freely.
    let blocked = |scene: &motion::scene::Scene, robot: &str, q: &[f64], j: usize| {
        [0.2, -0.2].iter().any(|d| {
            let mut moved = q.to_vec();
            moved[j] += d;
            !scene.is_valid(robot, &moved).unwrap()
        })
    };
    for (robot, start, goal) in &queries {
        for q in [start, goal] {
            for j in 0..4 {
                assert!(
                    blocked(&scene, robot, q, j),
                    "{robot}: joint {j} is free at {q:?}"
                );
            }
        }
    }
    let open = Scenario::load(repo(SHELVES))
        .unwrap()
        .build_scene()
        .unwrap();
    let (_, start, goal) = &queries[0];
    assert!(!blocked(&open, "panda", start, 0) && !blocked(&open, "panda", goal, 0));
}

#[test]
fn prioritised_planning_solves_the_shelves_cell_rechecked_finely() {
    let (scenario, queries) = shelves_cell();
    let fresh = || scenario.build_scene().unwrap();
    let scene = fresh();
    let moves: Vec<motion::multi::Move> = queries
        .iter()
        .map(|(robot, _, goal)| motion::multi::Move::joints(robot.clone(), goal.clone()))
        .collect();
    let mut config = scenario.planner.clone();
    config.seed = 3;
    config.time_limit = 20.0;
    let out = motion::multi::plan_prioritised(
        &scene,
        &moves,
        &motion::multi::PrioritisedOptions::default(),
        &config,
    )
    .unwrap();
    assert!(out.is_complete(), "{:?}", out.failure);
    assert_eq!(out.motions.len(), 4);
    let mut check = fresh();
    let fine = check.world().edge_resolution() / 4.0;
    assert_eq!(
        motion::multi::check_sequence(&mut check, &out.motions, fine).unwrap(),
        None
    );
    for (robot, _, goal) in &queries {
        assert_eq!(check.configuration(robot).unwrap(), goal.as_slice());
    }
}

#[test]
fn bench_motion_arms_runs_the_scenarios_queries() {
    let o = relay(&[
        "bench",
        "motion",
        SHELVES_CELL,
        "--arms",
        "2",
        "--queries-in",
        "scenario",
        "--queries",
        "1",
        "--time-limit",
        "5",
        "--json",
    ]);
    assert_mode_lines(&o, "panda_shelves_cell", 1);
    // A scenario without a query for every arm, and an unknown mode: errors, exit 2.
    let o = relay(&[
        "bench",
        "motion",
        "scenarios/panda_cell4.toml",
        "--arms",
        "2",
        "--queries-in",
        "scenario",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no [[queries]] entry for robot 'arm0'"),
        "{}",
        stderr(&o)
    );
    let o = relay(&[
        "bench",
        "motion",
        SHELVES_CELL,
        "--arms",
        "2",
        "--queries-in",
        "everywhere",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("'everywhere' is not one of shared, exchange, anywhere, scenario"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn bench_rejects_zero_queries_and_wraps_the_largest_seed() {
    // No queries is bad input (it used to print NaN and exit 0).
    let o = relay(&["bench", "motion", SHELVES, "--queries", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--queries"), "{}", stderr(&o));
    // Seed u64::MAX + i wraps round (it overflowed in debug builds).
    let o = relay(&[
        "bench",
        "motion",
        SHELVES,
        "--queries",
        "2",
        "--seed",
        "18446744073709551615",
        "--checks",
        "100",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["type"], "bench_motion");
    assert_eq!(v["data"]["queries"], 2);
    // No collision checks to time is bad input too (one was timed instead, with exit 0).
    let o = relay(&[
        "bench",
        "motion",
        SHELVES,
        "--queries",
        "1",
        "--checks",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--checks"), "{}", stderr(&o));
    // The multi-arm path wraps the largest seed as well (query i runs with seed + i).
    let o = relay(&[
        "bench",
        "motion",
        "scenarios/panda_cell4.toml",
        "--arms",
        "2",
        "--queries",
        "2",
        "--seed",
        "18446744073709551615",
        "--time-limit",
        "1",
        "--json",
    ]);
    assert_mode_lines(&o, "panda_cell4", 2);
}

#[test]
fn bad_timing_options_are_exit_2_before_anything_is_planned() {
    // With a goal that cannot be reached in one iteration the timing options used to be
    // checked only after a path was found, that is never.
    for (flag, value, says) in [
        ("--acceleration", "nan", "--acceleration"),
        ("--acceleration", "0", "--acceleration"),
        ("--velocity-scale", "1.5", "--velocity-scale"),
        ("--dt", "0", "--dt"),
        ("--default-velocity", "inf", "--default-velocity"),
    ] {
        let o = relay(&[
            "motion",
            "scenarios/panda_table.toml",
            "--robot",
            "panda",
            "--to",
            "0.0,-0.785,0.0,-2.356,0.0,1.571,0.785",
            flag,
            value,
        ]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{flag} {value}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{flag} {value}");
    }
}
