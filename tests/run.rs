//! `relay run` end to end on a small planar cell (tests/data/run_planar.toml): the PDDL plan
//! dispatched on geometry, a moved object repaired by an arm relay, an impossible change
//! reported as a failure, bad mappings refused before anything runs. Every executed schedule
//! is replayed by `relay validate`, and where the object ends is checked with kinematics of
//! the test's own (KDL FK from the URDF), not with the pipeline's code.
mod common;

use common::*;
use nalgebra::Vector3;
use relay::scenario::Scenario;
use serde_json::Value;

const CELL: &str = "tests/data/run_planar.toml";

fn cell_with(name: &str, extra: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(repo(CELL)).unwrap();
    // Relative paths of the copy resolve from the temporary directory: make them absolute.
    let dir = repo("tests/data");
    let text = text
        .replace("\"../../", &format!("\"{}/../../", dir.display()))
        .replace(
            "\"run_planar.pddl\"",
            &format!("\"{}/run_planar.pddl\"", dir.display()),
        );
    temp_file(name, &format!("{text}\n{extra}\n"))
}

/// Runs `relay run` with a report and a plan file; returns the output, report and plan.
fn run(scenario: &str, name: &str) -> (std::process::Output, Value, Value) {
    let report = temp_file(&format!("{name}.report.json"), "");
    let plan = temp_file(&format!("{name}.plan.json"), "");
    std::fs::remove_file(&report).unwrap();
    std::fs::remove_file(&plan).unwrap();
    let o = relay(&[
        "run",
        scenario,
        "-o",
        report.to_str().unwrap(),
        "--plan",
        plan.to_str().unwrap(),
    ]);
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let p: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    // Every executed schedule is checked by the independent validator.
    let v = relay(&["validate", scenario, plan.to_str().unwrap()]);
    assert!(v.status.success(), "{}{}", stdout(&v), stderr(&v));
    (o, r, p)
}

/// Where the plan leaves `object`: at its last detach, the holder's tool pose (KDL FK of the
/// test's own) times the inverse of its grasp.
fn released_at(s: &Scenario, plan: &Value, object: &str) -> Vector3<f64> {
    let ev = plan["grasp_events"]
        .as_array()
        .unwrap()
        .iter()
        .rev()
        .find(|e| e["object"] == object && e["action"] == "detach")
        .expect("a release");
    released_by(s, plan, ev)
}

#[test]
fn the_pddl_plan_runs_on_geometry_and_the_item_ends_on_its_place() {
    let (o, r, p) = run(CELL, "run_plain");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["outcome"], "goal_reached", "{r:#}");
    let steps = r["steps"].as_array().unwrap();
    // pick by left (only it reaches p_a), handover, place by right (only it reaches p_b).
    let actions: Vec<&str> = steps
        .iter()
        .map(|s| s["action"].as_str().unwrap())
        .collect();
    assert_eq!(
        actions,
        [
            "(pick left o p_a)",
            "(handover left right o p_m)",
            "(place right o p_b)"
        ],
        "{r:#}"
    );
    assert!(steps.iter().all(|s| s["outcome"] == "done"), "{r:#}");
    assert_eq!(r["final"]["goal"], true);
    assert_eq!(r["final"]["valid"], true);
    assert_eq!(r["totals"]["repairs"], 0);
    // p_b = (0.78, 0.3), 2 cm below the plane, no clearance: the 4 cm cylinder's centre at z 0.
    let s = Scenario::load(repo(CELL)).unwrap();
    let at = released_at(&s, &p, "o");
    assert!((at - Vector3::new(0.78, 0.3, 0.0)).norm() < 5e-3, "{at:?}");
    // The makespan is that of the executed schedule, no longer than the steps one by one.
    let sum: f64 = steps
        .iter()
        .map(|s| s["execution_s"].as_f64().unwrap())
        .sum();
    let makespan = r["totals"]["execution_s"].as_f64().unwrap();
    assert!(
        makespan > 0.0 && makespan <= sum + 1e-6,
        "{makespan} vs {sum}"
    );
    assert_eq!(p["makespan"].as_f64().unwrap(), makespan);
}

#[test]
fn an_item_moved_out_of_its_arms_reach_is_relayed_back_by_the_other_arm() {
    // Before the first action someone puts the item on p_c, which only `right` reaches:
    // `left` cannot pick it (its precondition is false), so right picks it and hands it over.
    let cell = cell_with(
        "run_moved.toml",
        "[[events]]\nstep = 1\nkind = \"move_object\"\ntarget = \"o\"\npose = { xyz = [0.9, 0.1, 0.0] }",
    );
    let (o, r, p) = run(cell.to_str().unwrap(), "run_moved");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let steps = r["steps"].as_array().unwrap();
    assert_eq!(steps[0]["action"], "(pick left o p_a)");
    assert_eq!(steps[0]["outcome"], "repaired", "{r:#}");
    assert_eq!(
        steps[0]["arms"],
        serde_json::json!(["right", "left"]),
        "{r:#}"
    );
    assert_eq!(steps[0]["events"][0], "events[0]: move_object o");
    assert_eq!(r["totals"]["repairs"], 1);
    assert_eq!(r["totals"]["replans"], 0);
    assert_eq!(r["final"]["goal"], true);
    // The move is in the plan file for the validator, and the item still ends on p_b.
    assert_eq!(p["object_moves"][0]["event"], 0);
    let s = Scenario::load(&cell).unwrap();
    let at = released_at(&s, &p, "o");
    assert!((at - Vector3::new(0.78, 0.3, 0.0)).norm() < 5e-3, "{at:?}");
    // The relay's first arm took the item where the event put it: its first attach is right's.
    let first = &p["grasp_events"][0];
    assert_eq!(
        (first["arm"].as_str(), first["action"].as_str()),
        (Some("right"), Some("attach"))
    );

    // The validator holds the move to its event: moved elsewhere, or while an arm holds the
    // item, the plan is invalid.
    let check = |plan: &Value, name: &str, want: &str| {
        let f = temp_file(name, &serde_json::to_string(plan).unwrap());
        let v = relay(&[
            "validate",
            cell.to_str().unwrap(),
            f.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(v.status.code(), Some(1), "{}{}", stdout(&v), stderr(&v));
        assert!(stdout(&v).contains(want), "{}", stdout(&v));
    };
    let mut off = p.clone();
    off["object_moves"][0]["pose"]["xyz"][0] = serde_json::json!(0.95);
    check(&off, "run_moved_off.json", "is not where events[0] puts it");
    let mut late = p.clone();
    let attach = first["t"].as_f64().unwrap();
    late["object_moves"][0]["t"] = serde_json::json!(attach + 0.01);
    check(&late, "run_moved_late.json", "while right holds it");
}

#[test]
fn an_obstacle_that_appears_on_the_meet_point_moves_the_handover_elsewhere() {
    // Undisturbed, left hands the item to right at some meet point; an obstacle (a sphere of
    // 3 cm) appears there after the pick. The handover must happen elsewhere, the obstacle
    // stays clear of the item, and the validator replays the schedule with the obstacle there
    // from the event's time on.
    let (_, _, p0) = run(CELL, "run_obstacle_ref");
    let mp = &p0["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| !t["meet_points"].as_array().unwrap().is_empty())
        .expect("a handover")["meet_points"][0];
    let at = pose(&mp["object_pose"]).translation.vector;
    let cell = cell_with(
        "run_obstacle.toml",
        &format!(
            "[[events]]\nstep = 2\nkind = \"add_obstacle\"\nobstacle = {{ id = \"ball\", shape = \"sphere\", radius = 0.03, xyz = [{}, {}, {}] }}",
            at.x, at.y, at.z
        ),
    );
    let (o, r, p) = run(cell.to_str().unwrap(), "run_obstacle");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["outcome"], "goal_reached", "{r:#}");
    assert_eq!(r["final"]["valid"], true);
    let steps = r["steps"].as_array().unwrap();
    assert_eq!(
        steps[1]["events"][0], "events[0]: add_obstacle ball",
        "{r:#}"
    );
    assert_eq!(p["obstacle_adds"][0]["obstacle"], "ball");
    assert_eq!(p["obstacle_adds"][0]["event"], 0);
    // The new meet point keeps the item (radius 2 cm) off the ball (3 cm).
    let mps: Vec<&Value> = p["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|t| t["meet_points"].as_array().unwrap())
        .collect();
    assert!(!mps.is_empty(), "{p:#}");
    for m in mps {
        let c = pose(&m["object_pose"]).translation.vector;
        assert!(
            (c - at).norm() >= 0.05 - 1e-6,
            "meet point {c:?} vs the ball at {at:?}"
        );
    }
    let s = Scenario::load(&cell).unwrap();
    let end = released_at(&s, &p, "o");
    assert!(
        (end - Vector3::new(0.78, 0.3, 0.0)).norm() < 5e-3,
        "{end:?}"
    );

    // The validator replays the obstacle: the undisturbed schedule, with the ball there from
    // the start, hands the item over inside it; an entry naming the wrong obstacle is refused.
    let validate = |plan: &Value, name: &str| {
        let f = temp_file(name, &serde_json::to_string(plan).unwrap());
        relay(&["validate", cell.to_str().unwrap(), f.to_str().unwrap()])
    };
    let mut blocked = p0.clone();
    blocked["obstacle_adds"] = serde_json::json!([{ "t": 0.0, "obstacle": "ball", "event": 0 }]);
    let v = validate(&blocked, "run_obstacle_blocked.json");
    assert_eq!(v.status.code(), Some(1), "{}{}", stdout(&v), stderr(&v));
    assert!(stdout(&v).contains("obstacle ball"), "{}", stdout(&v));
    let mut wrong = p.clone();
    wrong["obstacle_adds"][0]["obstacle"] = serde_json::json!("cube");
    let v = validate(&wrong, "run_obstacle_wrong.json");
    assert_eq!(v.status.code(), Some(1), "{}{}", stdout(&v), stderr(&v));
    assert!(
        stdout(&v).contains("does not add obstacle cube"),
        "{}",
        stdout(&v)
    );
}

#[test]
fn an_item_moved_beyond_every_reach_fails_with_the_reason() {
    let cell = cell_with(
        "run_gone.toml",
        "[[events]]\nstep = 1\nkind = \"move_object\"\ntarget = \"o\"\npose = { xyz = [3.0, 3.0, 0.0] }",
    );
    let (o, r, _) = run(cell.to_str().unwrap(), "run_gone");
    assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["outcome"], "failed");
    assert!(
        r["reason"]
            .as_str()
            .unwrap()
            .contains("no plan from the current world"),
        "{r:#}"
    );
    let last = r["steps"].as_array().unwrap().last().unwrap();
    assert_eq!(last["outcome"], "failed");
    assert!(
        last["why"]
            .as_str()
            .unwrap()
            .contains("no chain of free arms"),
        "{last:#}"
    );
    assert_eq!(r["final"]["goal"], false);
    assert_eq!(r["final"]["goal_false"][0], "(grocery_item_at_pos p_b o)");
    assert!(stderr(&o).contains("run failed"), "{}", stderr(&o));
}

/// tests/data/`toml` (whose problem is tests/data/`pddl`) with `edit` applied, written as
/// `out` where relative paths still resolve.
fn data_cell(
    toml: &str,
    pddl: &str,
    out: &str,
    edit: impl FnOnce(String) -> String,
) -> std::path::PathBuf {
    let dir = repo("tests/data");
    let text = std::fs::read_to_string(dir.join(toml))
        .unwrap()
        .replace("\"../../", &format!("\"{}/../../", dir.display()))
        .replace(
            &format!("\"{pddl}\""),
            &format!("\"{}/{pddl}\"", dir.display()),
        );
    temp_file(out, &edit(text))
}

/// tests/data/run_route.toml with `[plan] route = RULE`.
fn route_cell(rule: &str) -> std::path::PathBuf {
    data_cell(
        "run_route.toml",
        "run_route.pddl",
        &format!("run_route_{rule}.toml"),
        |text| {
            let marker = "route = \"fewest_handovers\"";
            assert!(text.contains(marker));
            text.replace(marker, &format!("route = \"{rule}\""))
        },
    )
}

#[test]
fn a_repair_takes_the_chain_the_route_rule_prefers() {
    // The six planar arms of planar_ssg6 (0.3 m reach) with two lamps above r6; r5's pick
    // fails after the item is moved to where only r1 reaches, so a relay r1 -> ... -> r5
    // repairs it. Which arms each obstacle counts for, from the scenario's bases (the test's
    // own geometry: an obstacle counts for an arm when its centre is within the reach):
    let s = Scenario::load(repo("tests/data/run_route.toml")).unwrap();
    let reach = 0.12 + 0.12 + 0.06; // planar_3link_short's links
    let under = |arm: &str| {
        let base = s.robot(arm).unwrap().base.translation.vector;
        s.obstacles
            .iter()
            .filter(|o| (o.pose.translation.vector - base).norm() < reach)
            .count()
    };
    let short = ["r1", "r6", "r5"];
    let long = ["r1", "r2", "r3", "r4", "r5"];
    let count = |chain: &[&str]| chain.iter().map(|a| under(a)).sum::<usize>();
    assert_eq!((count(&short), count(&long)), (2, 0));
    for (rule, want) in [
        ("fewest_handovers", &short[..]),
        ("obstacle_count", &long[..]),
        ("obstacle_volume", &long[..]),
    ] {
        let cell = route_cell(rule);
        let (o, r, p) = run(cell.to_str().unwrap(), &format!("run_route_{rule}"));
        assert!(o.status.success(), "{rule}: {}{}", stdout(&o), stderr(&o));
        assert_eq!(r["final"]["goal"], true, "{rule}: {r:#}");
        let steps = r["steps"].as_array().unwrap();
        assert_eq!(steps[0]["action"], "(pick r5 o p_s)");
        assert_eq!(steps[0]["outcome"], "repaired", "{rule}: {r:#}");
        assert_eq!(steps[0]["arms"], serde_json::json!(want), "{rule}: {r:#}");
        // The executed schedule holds the item in the chain's arms, in its order.
        let holders: Vec<&str> = p["grasp_events"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["action"] == "attach")
            .map(|e| e["arm"].as_str().unwrap())
            .collect();
        assert_eq!(holders, want, "{rule}");
    }
}

#[test]
fn a_resting_object_in_the_way_of_a_pick_is_moved_out_of_the_way_first() {
    // tests/data/run_clutter.toml: box b stands where left's hand must go to take item o (o's
    // only grasp comes from -y, b is 7 cm to its -y side), and only left reaches o.
    let cell = data_cell(
        "run_clutter.toml",
        "run_clutter.pddl",
        "run_clutter.toml",
        |t| t,
    );
    let (o, r, p) = run(cell.to_str().unwrap(), "run_clutter");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["final"]["goal"], true, "{r:#}");
    let steps = r["steps"].as_array().unwrap();
    assert_eq!(steps[0]["action"], "(pick left o p_a)");
    assert_eq!(steps[0]["outcome"], "repaired", "{r:#}");
    assert_eq!(
        steps[0]["cleared"],
        serde_json::json!([{"object": "b", "from": "p_k", "to": "p_y", "arms": ["left"]}]),
        "{r:#}"
    );
    assert_eq!(r["totals"]["replans"], 0, "{r:#}");
    // Where the executed schedule leaves both (the test's own FK): b on p_y, which is farther
    // from it than p_x (left's first link sweeps p_x on its way from its start to o: the
    // arm's joint space is an interval and p_x lies 0.27 m from its base, inside the link's
    // 0.3 m, at an angle between the start's and o's), and o on its goal p_b. Objects stand
    // with their centres in the arms' plane (places 2 cm below, half-height 2 cm).
    let s = Scenario::load(&cell).unwrap();
    let base = s.robot("left").unwrap().base.translation.vector;
    let angle = |x: f64, y: f64| (y - base.y).atan2(x - base.x);
    let (start, target, px) = (
        std::f64::consts::FRAC_PI_2 - 1.2,
        angle(0.6, -0.23),
        angle(0.9, -0.5),
    );
    assert!(start < px && px < target, "{start} {px} {target}");
    assert!((Vector3::new(0.9, -0.5, 0.0) - base).norm() < 0.3);
    let b = released_at(&s, &p, "b");
    assert!((b - Vector3::new(0.96, -0.75, 0.0)).norm() < 5e-3, "{b:?}");
    let at = released_at(&s, &p, "o");
    assert!((at - Vector3::new(0.78, 0.3, 0.0)).norm() < 5e-3, "{at:?}");
    // b was moved before o was taken: the schedule's first attach is left's, of b.
    let first = &p["grasp_events"][0];
    assert_eq!(
        (first["arm"].as_str(), first["object"].as_str()),
        (Some("left"), Some("b"))
    );

    // With p_y moved into that sweep too, no free place is out of the way: the run stops
    // with the reason (exit 1), not a crash or a loop.
    let blocked = data_cell(
        "run_clutter.toml",
        "run_clutter.pddl",
        "run_clutter_blocked.toml",
        |t| {
            let y = "p_y = { xyz = [0.96, -0.75, -0.02] }";
            assert!(t.contains(y));
            t.replace(y, "p_y = { xyz = [0.84, -0.42, -0.02] }")
        },
    );
    let (o, r, _) = run(blocked.to_str().unwrap(), "run_clutter_blocked");
    assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["final"]["goal"], false);
    let why = r["steps"][0]["why"].as_str().unwrap();
    assert!(
        why.contains("moving b out of the way: no free place out of the relay's way"),
        "{why}"
    );
}

#[test]
fn a_failed_handover_disproves_its_takers_reach_of_the_position_it_names() {
    // A post stands in right's first-link sweep between its start and the middle of the cell,
    // where the two arms meet: right's joint space is an interval, so no motion takes it
    // there, while its IK there (the `reachable` test) is collision-free. The plan's handover
    // over p_m fails; the repair learns that right does not reach p_m (the taker's reach of the
    // position the action names) and re-plans without it, and with p_m right's only shared
    // place, no plan is left: exit 1 with the reason, not the same handover chosen again.
    let post = Vector3::new(0.665, 0.486, 0.0);
    let cell = cell_with(
        "run_post.toml",
        &format!(
            "[[obstacles]]\nid = \"post\"\nshape = \"box\"\nsize = [0.05, 0.05, 0.1]\nxyz = [{}, {}, {}]",
            post.x, post.y, post.z
        ),
    );
    // The test's own geometry: the post lies within right's first link (0.3 m) at an angle
    // between its start's and p_m's.
    let s = Scenario::load(&cell).unwrap();
    let base = s.robot("right").unwrap().base.translation.vector;
    let angle = |p: Vector3<f64>| (p.y - base.y).atan2(p.x - base.x);
    let start = -std::f64::consts::FRAC_PI_2 - 1.2;
    let (at_post, at_m) = (angle(post), angle(Vector3::new(0.73, 0.0, 0.0)));
    assert!(
        start < at_post && at_post < at_m,
        "{start} {at_post} {at_m}"
    );
    assert!((post - base).norm() < 0.3 - 0.05);
    let (o, r, _) = run(cell.to_str().unwrap(), "run_post");
    assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
    let steps = r["steps"].as_array().unwrap();
    assert_eq!(steps[1]["action"], "(handover left right o p_m)", "{r:#}");
    let why = steps[1]["why"].as_str().unwrap();
    assert!(why.contains("right transit to the meet point"), "{why}");
    assert!(
        why.contains("re-planned without (is_pos_reachable p_m right)"),
        "{why}"
    );
    assert!(!why.contains("re-planning chose it again"), "{why}");
    assert_eq!(r["final"]["goal"], false);
    assert!(
        r["reason"]
            .as_str()
            .unwrap()
            .contains("no plan from the current world"),
        "{r:#}"
    );
}

#[test]
fn obstacles_added_by_events_count_in_the_repairs_route_cost() {
    // The cell above under obstacle_count, with three more lamps added by events at the step
    // the item moves, one above each of r2, r3 and r4 (0.2 m over its base: within its reach
    // only, out of every arm's plane). By the test's own count the long chain now crosses 3
    // lamps and the short one 2, so the repair takes the short chain — it would take the long
    // one if the added lamps were left out of the cost (the previous test).
    let s = Scenario::load(repo("tests/data/run_route.toml")).unwrap();
    let lamps = [("lamp_r2", "r2"), ("lamp_r3", "r3"), ("lamp_r4", "r4")];
    let reach = 0.12 + 0.12 + 0.06;
    let mut events = String::new();
    let mut added = Vec::new();
    for (id, arm) in lamps {
        let b = s.robot(arm).unwrap().base.translation.vector;
        let at = Vector3::new(b.x, b.y, b.z + 0.2);
        added.push(at);
        events += &format!(
            "[[events]]\nstep = 1\nkind = \"add_obstacle\"\nobstacle = {{ id = \"{id}\", shape = \"sphere\", radius = 0.02, xyz = [{}, {}, {}] }}\n\n",
            at.x, at.y, at.z
        );
    }
    let under = |arm: &str| {
        let base = s.robot(arm).unwrap().base.translation.vector;
        s.obstacles
            .iter()
            .map(|o| o.pose.translation.vector)
            .chain(added.iter().copied())
            .filter(|c| (c - base).norm() < reach)
            .count()
    };
    let short = ["r1", "r6", "r5"];
    let long = ["r1", "r2", "r3", "r4", "r5"];
    let count = |chain: &[&str]| chain.iter().map(|a| under(a)).sum::<usize>();
    assert_eq!((count(&short), count(&long)), (2, 3));
    let cell = route_cell("obstacle_count");
    let text = std::fs::read_to_string(&cell)
        .unwrap()
        .replace("[pddl]\n", &format!("{events}[pddl]\n"));
    assert!(text.contains("lamp_r3"));
    let cell = temp_file("run_route_added.toml", &text);
    let (o, r, p) = run(cell.to_str().unwrap(), "run_route_added");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["final"]["goal"], true, "{r:#}");
    let steps = r["steps"].as_array().unwrap();
    assert_eq!(steps[0]["action"], "(pick r5 o p_s)");
    assert_eq!(steps[0]["outcome"], "repaired", "{r:#}");
    assert_eq!(steps[0]["arms"], serde_json::json!(short), "{r:#}");
    assert_eq!(p["obstacle_adds"].as_array().unwrap().len(), 3, "{p:#}");
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let (_, _, a) = run(CELL, "run_seed_a");
    let (_, _, b) = run(CELL, "run_seed_b");
    assert_eq!(a["motions"], b["motions"]);
    assert_eq!(a["grasp_events"], b["grasp_events"]);
}

#[test]
fn bad_task_layers_are_exit_2_naming_the_key_before_anything_runs() {
    let base = std::fs::read_to_string(repo(CELL)).unwrap();
    let cases: [(&str, &str, &str); 5] = [
        (
            "is_pos_reachable = { test = \"reachable\", args = [\"place\", \"arm\"] }",
            "is_pos_reachable = { test = \"reachable\", args = [\"place\", \"arm\"] }\nnope = { test = \"free\", args = [\"arm\"] }",
            "pddl.geometric.nope: the domain",
        ),
        (
            "handover = { motion = \"handover\", args = [\"giver\", \"taker\", \"object\", \"_\"] }",
            "",
            "action 'handover' of the domain has no motion mapping",
        ),
        (
            "p_c = { xyz = [0.9, 0.1, -0.02] }",
            "p_c = { xyz = [0.9, 0.1, -0.02] }\np_far = { xyz = [3.0, 3.0, -0.02] }",
            "pddl.places.p_far: no arm can reach this place",
        ),
        (
            "arm_is_free = { test = \"free\", args = [\"arm\"] }",
            "arm_is_free = { test = \"free\", args = [\"hand\"] }",
            "pddl.geometric.arm_is_free.args[0]: unknown role 'hand'",
        ),
        (
            "[planner]",
            "[[events]]\nstep = 1\nkind = \"move_object\"\ntarget = \"ghost\"\npose = { xyz = [0.0, 0.0, 0.0] }\n\n[planner]",
            "events[0].target: no object 'ghost'",
        ),
    ];
    let dir = repo("tests/data");
    for (i, (from, to, want)) in cases.iter().enumerate() {
        assert!(base.contains(from), "case {i}");
        let text = base
            .replace(from, to)
            .replace("\"../../", &format!("\"{}/../../", dir.display()))
            .replace(
                "\"run_planar.pddl\"",
                &format!("\"{}/run_planar.pddl\"", dir.display()),
            );
        let f = temp_file(&format!("run_bad_{i}.toml"), &text);
        let report = temp_file(&format!("run_bad_{i}.json"), "");
        std::fs::remove_file(&report).unwrap();
        let o = relay(&["run", f.to_str().unwrap(), "-o", report.to_str().unwrap()]);
        assert_eq!(
            o.status.code(),
            Some(2),
            "case {i}: {}{}",
            stdout(&o),
            stderr(&o)
        );
        let e = stderr(&o);
        assert!(e.contains(want), "case {i}: {e}");
        assert!(
            e.contains(f.file_name().unwrap().to_str().unwrap()),
            "case {i}: {e}"
        );
        assert_eq!(e.lines().count(), 1, "case {i}: {e}");
        assert!(!report.exists(), "case {i}: a report was written");
    }
}
