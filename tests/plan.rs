//! `relay plan` end to end on a small relay: two planar arms, one handover. The plan file is
//! checked against what it promises with kinematics of the test's own (KDL FK from the URDF),
//! not with the pipeline's code.
mod common;

use common::*;
use kinematics::Kinematics;
use nalgebra::Isometry3;
use relay::scenario::Scenario;
use serde_json::Value;

const PAIR: &str = "tests/data/plan_planar_pair.toml";

fn plan_to(scenario: &str, name: &str, extra: &[&str]) -> (std::process::Output, Value) {
    let out = temp_file(name, "");
    std::fs::remove_file(&out).unwrap();
    let mut args = vec!["plan", scenario, "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = relay(&args);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    (o, plan)
}

/// The arm's joints at time `t` from the plan's motions (resting between them).
fn q_at(plan: &Value, arm: &str, t: f64, start: &[f64]) -> Vec<f64> {
    let mut q = start.to_vec();
    for m in plan["motions"].as_array().unwrap() {
        if m["arm"] != arm || m["start"].as_f64().unwrap() > t + 1e-12 {
            continue;
        }
        for s in m["trajectory"].as_array().unwrap() {
            if s["t"].as_f64().unwrap() <= t + 1e-12 {
                q = serde_json::from_value(s["q"].clone()).unwrap();
            }
        }
    }
    q
}

/// The tool pose of `arm` at joints `q`: base × FK × tool offset, by KDL from the URDF.
fn tool_pose(s: &Scenario, arm: &str, q: &[f64]) -> Isometry3<f64> {
    let r = s.robot(arm).unwrap();
    let chain = kinematics::Chain::from_urdf_file(&r.urdf, &r.base_link, &r.tip_link).unwrap();
    r.base * chain.forward(q).unwrap() * r.tool
}

#[test]
fn the_object_changes_hands_once_and_ends_at_its_goal() {
    let (o, plan) = plan_to(PAIR, "pair.json", &[]);
    let s = Scenario::load(repo(PAIR)).unwrap();
    let task = &plan["tasks"][0];
    assert_eq!(
        task["arms"],
        serde_json::json!(["left", "right"]),
        "{}",
        stdout(&o)
    );
    assert_eq!(task["meet_points"].as_array().unwrap().len(), 1);
    // Grasp events: left attaches, right attaches and left detaches at the same instant,
    // right detaches.
    let ev: Vec<(String, String, f64)> = plan["grasp_events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["arm"].as_str().unwrap().to_owned(),
                e["action"].as_str().unwrap().to_owned(),
                e["t"].as_f64().unwrap(),
            )
        })
        .collect();
    let names: Vec<(&str, &str)> = ev
        .iter()
        .map(|(a, b, _)| (a.as_str(), b.as_str()))
        .collect();
    assert_eq!(
        names,
        [
            ("left", "attach"),
            ("right", "attach"),
            ("left", "detach"),
            ("right", "detach")
        ]
    );
    assert_eq!(ev[1].2, ev[2].2, "taker attaches as the giver lets go");
    // At the handover both tools hold the object where the meet point says (1 mm).
    let mp = &task["meet_points"][0];
    let object = pose(&mp["object_pose"]);
    for (arm, key) in [("left", 0usize), ("right", 1)] {
        let start = s.robot(arm).unwrap().start.clone().unwrap();
        let q = q_at(&plan, arm, ev[1].2, &start);
        let g = &plan["grasp_events"][key];
        let implied = tool_pose(&s, arm, &q) * pose(&g["tool_in_object"]).inverse();
        let d = (implied.translation.vector - object.translation.vector).norm();
        assert!(d < 1e-3, "{arm}'s hand is {d} m off the meet point");
    }
    // The object ends at its goal: the last holder's tool at the release, times the grasp's
    // inverse (5 mm).
    let last = &plan["grasp_events"][3];
    let start = s.robot("right").unwrap().start.clone().unwrap();
    let q = q_at(&plan, "right", ev[3].2, &start);
    let at = tool_pose(&s, "right", &q) * pose(&last["tool_in_object"]).inverse();
    let goal = s.tasks[0].goal;
    let d = (at.translation.vector - goal.translation.vector).norm();
    assert!(d < 5e-3, "the object ends {d} m from its goal");
    // The plan's own record of the goal is the scenario's.
    assert!((pose(&task["goal"]).translation.vector - goal.translation.vector).norm() < 1e-12);
}

#[test]
fn the_taker_moves_while_the_giver_is_busy() {
    // The overlapping schedule lets the right arm start before the left has arrived at the
    // meet point; --sequential does not, and is longer.
    let (_, plan) = plan_to(PAIR, "overlap.json", &[]);
    let (_, seq) = plan_to(PAIR, "sequential.json", &["--sequential"]);
    let first_start = |p: &Value, arm: &str| {
        p["motions"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|m| m["arm"] == arm)
            .map(|m| m["start"].as_f64().unwrap())
            .fold(f64::INFINITY, f64::min)
    };
    let arrival = |p: &Value| {
        p["motions"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|m| m["arm"] == "left" && m["kind"] == "transfer")
            .map(|m| m["start"].as_f64().unwrap() + m["duration"].as_f64().unwrap())
            .fold(0.0, f64::max)
    };
    assert!(first_start(&plan, "right") < arrival(&plan));
    assert!(first_start(&seq, "right") >= arrival(&seq) - 1e-9);
    let total: f64 = seq["motions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["duration"].as_f64().unwrap())
        .sum();
    assert!(seq["makespan"].as_f64().unwrap() >= total - 1e-9);
    assert!(plan["makespan"].as_f64().unwrap() < seq["makespan"].as_f64().unwrap());
    // Motions of one arm never overlap, in either schedule.
    for p in [&plan, &seq] {
        for arm in ["left", "right"] {
            let mut spans: Vec<(f64, f64)> = p["motions"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|m| m["arm"] == arm)
                .map(|m| {
                    let s = m["start"].as_f64().unwrap();
                    (s, s + m["duration"].as_f64().unwrap())
                })
                .collect();
            spans.sort_by(|a, b| a.0.total_cmp(&b.0));
            for w in spans.windows(2) {
                assert!(w[1].0 >= w[0].1 - 1e-9, "{arm}: {w:?}");
            }
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_plan() {
    let strip = |mut p: Value| {
        p["planning_time_s"] = Value::Null;
        p["stages"] = Value::Null;
        p
    };
    let (_, a) = plan_to(PAIR, "seed_a.json", &["--seed", "3"]);
    let (_, b) = plan_to(PAIR, "seed_b.json", &["--seed", "3"]);
    assert_eq!(strip(a), strip(b));
}

#[test]
fn an_unreachable_goal_is_exit_1_naming_who_reaches_what_and_nothing_is_written() {
    let text = std::fs::read_to_string(repo(PAIR))
        .unwrap()
        .replace(
            "goal = { xyz = [0.78, 0.3, 0.0] }",
            "goal = { xyz = [3.0, 3.0, 0.0] }",
        )
        .replace("../../assets", repo("assets").to_str().unwrap());
    let scenario = temp_file("far_goal.toml", &text);
    let out = temp_file("far_goal.json", "");
    std::fs::remove_file(&out).unwrap();
    let o = relay(&[
        "plan",
        scenario.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("reaching the start: [left]"), "{err}");
    assert!(err.contains("the goal: []"), "{err}");
    assert!(!out.exists());
}

#[test]
fn a_start_in_collision_is_bad_input_naming_the_robot() {
    let text = std::fs::read_to_string(repo(PAIR))
        .unwrap()
        .replacen("start = [-1.2, 0.5, 0.5]", "start = [0.0, 0.5, 0.5]", 1)
        .replace("../../assets", repo("assets").to_str().unwrap());
    let scenario = temp_file("bad_start.toml", &text);
    let o = relay(&["plan", scenario.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("robots[0].start"), "{err}");
    assert!(err.contains("with object o"), "{err}");
    assert_eq!(err.matches("bad_start.toml").count(), 1, "{err}");
}

#[test]
fn bad_input_is_exit_2_with_one_line_naming_the_place() {
    // No tasks.
    let o = relay(&["plan", "scenarios/panda_cage.toml"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("panda_cage.toml: tasks:"),
        "{}",
        stderr(&o)
    );
    // An unknown planner lists the valid ones.
    let o = relay(&["plan", PAIR, "--planner", "NoSuchPlanner"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("RRTConnect"), "{}", stderr(&o));
    // A NaN time limit.
    let o = relay(&["plan", PAIR, "--time-limit", "nan"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
}

#[test]
fn a_mobile_base_moves_between_tasks_and_the_next_route_is_computed_there() {
    let (_, plan) = plan_to("tests/data/plan_mobile.toml", "mobile.json", &[]);
    let s = Scenario::load(repo("tests/data/plan_mobile.toml")).unwrap();
    let moves = plan["base_moves"].as_array().unwrap();
    assert_eq!(moves.len(), 1);
    let t_move = moves[0]["t"].as_f64().unwrap();
    assert_eq!(moves[0]["step"], 1);
    // Everything of task 0 ends before the bases move, everything of task 1 starts after.
    assert!((plan["tasks"][0]["end"].as_f64().unwrap() - t_move).abs() < 1e-9);
    for m in plan["motions"].as_array().unwrap() {
        let (start, end) = (
            m["start"].as_f64().unwrap(),
            m["start"].as_f64().unwrap() + m["duration"].as_f64().unwrap(),
        );
        match m["task"].as_u64().unwrap() {
            0 => assert!(end <= t_move + 1e-9),
            _ => assert!(start >= t_move - 1e-9),
        }
    }
    // At step 1 the right arm's base stands 0.3 m further along y and it alone reaches both
    // the object (where task 0 left it) and the new goal (brute force: reach 0.75 m).
    let right = moves[0]["bases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["id"] == "right")
        .unwrap();
    let base = pose(&right["pose"]);
    assert!((base.translation.vector - nalgebra::Vector3::new(0.78, 0.95, 0.0)).norm() < 1e-12);
    assert_eq!(plan["tasks"][1]["arms"], serde_json::json!(["right"]));
    // The object ends at task 1's goal: right's tool (its step-1 base) at the last release.
    let last = plan["grasp_events"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    assert_eq!(last["arm"], "right");
    let start = s.robot("right").unwrap().start.clone().unwrap();
    let q = q_at(&plan, "right", last["t"].as_f64().unwrap(), &start);
    let r = s.robot("right").unwrap();
    let chain = kinematics::Chain::from_urdf_file(&r.urdf, &r.base_link, &r.tip_link).unwrap();
    let at = base * chain.forward(&q).unwrap() * r.tool * pose(&last["tool_in_object"]).inverse();
    let d = (at.translation.vector - s.tasks[1].goal.translation.vector).norm();
    assert!(d < 5e-3, "the object ends {d} m from task 1's goal");
}

#[test]
fn the_svg_top_view_draws_every_tool_path_and_meet_point() {
    let svg = temp_file("pair.svg", "");
    std::fs::remove_file(&svg).unwrap();
    let (_, plan) = plan_to(PAIR, "pair_svg.json", &["--svg", svg.to_str().unwrap()]);
    let text = std::fs::read_to_string(&svg).unwrap();
    let count = |class: &str| text.matches(&format!("class=\"{class}\"")).count();
    assert_eq!(
        count("tool_path"),
        plan["motions"].as_array().unwrap().len()
    );
    assert_eq!(count("meet"), 1);
    assert_eq!(count("workspace"), 2);
    assert_eq!(count("chain"), 2, "one leg per arm of the chain");
    assert!(text.trim_end().ends_with("</svg>"));
}

#[test]
fn another_planner_on_the_command_line_drops_the_scenarios_planner_parameters() {
    // planar_two_arms names AStarGrid with `step`; RRTConnect has no such parameter.
    let o = relay(&[
        "plan",
        "scenarios/planar_two_arms.toml",
        "--planner",
        "RRTConnect",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("(RRTConnect, seed 0)"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn the_largest_seed_wraps_round() {
    let o = relay(&["plan", PAIR, "--seed", "18446744073709551615"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn relay_meetpoint_gives_fk_verified_handovers_or_says_why_not() {
    let o = relay(&[
        "meetpoint",
        "scenarios/movo_tables.toml",
        "--object",
        "can",
        "--from",
        "left",
        "--to",
        "right",
        "--k",
        "2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["type"], "meet_points");
    let s = Scenario::load(repo("scenarios/movo_tables.toml")).unwrap();
    let grasp = |id: &str| {
        s.objects[0]
            .grasps
            .iter()
            .find(|(n, _)| n == id)
            .map(|(_, p)| *p)
            .unwrap()
    };
    let mps = v["data"]["meet_points"].as_array().unwrap();
    assert_eq!(mps.len(), 2);
    for m in mps {
        let object = pose(&m["object_pose"]);
        for (arm, q, g) in [
            ("left", "q_from", "grasp_from"),
            ("right", "q_to", "grasp_to"),
        ] {
            let q: Vec<f64> = serde_json::from_value(m[q].clone()).unwrap();
            let implied = tool_pose(&s, arm, &q) * grasp(m[g].as_str().unwrap()).inverse();
            let d = (implied.translation.vector - object.translation.vector).norm();
            assert!(d < 1e-4, "{arm}: {d} m");
            let a = implied.rotation.angle_to(&object.rotation);
            assert!(a < 1e-3, "{arm}: {a} rad");
        }
    }
    let [a, b] = [&mps[0], &mps[1]].map(|m| pose(&m["object_pose"]).translation.vector);
    assert!((a - b).norm() >= 0.05 - 1e-9, "two distinct meet points");
    // Arms whose workspaces do not overlap: exit 1 with the reason.
    let o = relay(&[
        "meetpoint",
        "scenarios/planar_ssg6.toml",
        "--object",
        "o",
        "--from",
        "r1",
        "--to",
        "r5",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stdout(&o).contains("do not overlap"), "{}", stdout(&o));
    // Bad input names the flag.
    let o = relay(&[
        "meetpoint",
        "scenarios/movo_tables.toml",
        "--object",
        "mug",
        "--from",
        "left",
        "--to",
        "right",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--object: no object 'mug'"),
        "{}",
        stderr(&o)
    );
}
