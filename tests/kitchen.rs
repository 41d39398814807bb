//! The thesis's kitchen case study (ch. 6) end to end: two Pandas cook two pasta orders
//! (scenarios/kitchen/kitchen.toml, the temporal kitchen domain with geometry), executed on
//! geometry by `relay run` with both arms moving at once, and replayed by `relay validate`;
//! then with arm1's base moved after planning, repaired by arm relays; then with a change that
//! leaves no way to the goal, a failure with its reason.
mod common;

use std::collections::BTreeMap;

use common::*;
use serde_json::Value;

const CELL: &str = "scenarios/kitchen/kitchen.toml";

/// The domain's durations (scenarios/kitchen/domain.pddl), written out here as the oracle.
const DURATIONS: [(&str, f64); 8] = [
    ("dispense_pasta", 2.0),
    ("move_to_boiler", 3.0),
    ("boil", 8.0),
    ("dispense_sauce", 2.0),
    ("heat_sauce", 5.0),
    ("combine", 2.0),
    ("flip", 1.0),
    ("serve", 2.0),
];

/// Per order, the domain's causal chain: each action ends before the next one starts.
const CHAINS: [[&str; 2]; 7] = [
    ["dispense_pasta", "move_to_boiler"],
    ["move_to_boiler", "boil"],
    ["boil", "combine"],
    ["dispense_sauce", "heat_sauce"],
    ["heat_sauce", "combine"],
    ["combine", "flip"],
    ["flip", "serve"],
];

/// A copy of the kitchen with absolute paths and `extra` appended (an event).
fn variant(name: &str, extra: &str) -> String {
    let text = std::fs::read_to_string(repo(CELL)).unwrap();
    let assets = repo("assets");
    let dir = repo("scenarios/kitchen");
    let text = text
        .replace("\"../../assets", &format!("\"{}", assets.display()))
        .replace(
            "domain = \"domain.pddl\"",
            &format!("domain = \"{}/domain.pddl\"", dir.display()),
        )
        .replace(
            "problem = \"problem-two-orders.pddl\"",
            &format!("problem = \"{}/problem-two-orders.pddl\"", dir.display()),
        );
    let p = temp_file(&format!("{name}.toml"), &format!("{text}\n{extra}\n"));
    p.to_str().unwrap().to_owned()
}

/// Runs `relay run` on `scenario`; returns the output, the report and the executed schedule
/// (after `relay validate` accepted it when the run reached its goal).
fn run(scenario: &str, name: &str) -> (std::process::Output, Value, Value) {
    let report = temp_file(&format!("{name}.report.json"), "");
    let plan = temp_file(&format!("{name}.plan.json"), "");
    let o = relay(&[
        "run",
        scenario,
        "-o",
        report.to_str().unwrap(),
        "--plan",
        plan.to_str().unwrap(),
    ]);
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let p: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap_or_default())
        .unwrap_or(Value::Null);
    if r["outcome"] == "goal_reached" {
        let v = relay(&["validate", scenario, plan.to_str().unwrap()]);
        assert!(v.status.success(), "{}{}", stdout(&v), stderr(&v));
    }
    (o, r, p)
}

/// (action name, its arguments, start, end) of every executed step.
fn executed(r: &Value) -> Vec<(String, Vec<String>, f64, f64)> {
    r["steps"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["outcome"] == "done" || s["outcome"] == "repaired")
        .map(|s| {
            let a = s["action"].as_str().unwrap().trim_matches(['(', ')']);
            let mut words = a.split_whitespace().map(str::to_owned);
            let name = words.next().unwrap();
            (
                name,
                words.collect(),
                s["start_s"].as_f64().expect("start_s"),
                s["end_s"].as_f64().expect("end_s"),
            )
        })
        .collect()
}

/// The domain's timing holds on the executed schedule: durations, each order's causal chain,
/// one basket in the boiler at a time, one action per arm at a time.
fn check_timing(steps: &[(String, Vec<String>, f64, f64)]) {
    const EPS: f64 = 1e-6;
    for (name, args, start, end) in steps {
        let d = DURATIONS.iter().find(|(n, _)| n == name).unwrap().1;
        assert!(
            end - start >= d - EPS,
            "{name} {args:?} lasts {}",
            end - start
        );
    }
    // order -> action -> (start, end); an order is the argument named order*
    let mut by_order: BTreeMap<&str, BTreeMap<&str, (f64, f64)>> = BTreeMap::new();
    for (name, args, start, end) in steps {
        let o = args.iter().find(|a| a.starts_with("order")).unwrap();
        by_order
            .entry(o)
            .or_default()
            .insert(name.as_str(), (*start, *end));
    }
    assert_eq!(by_order.len(), 2);
    for (o, acts) in &by_order {
        assert_eq!(acts.len(), 8, "{o}: {acts:?}");
        for [a, b] in CHAINS {
            assert!(
                acts[a].1 <= acts[b].0 + EPS,
                "{o}: {a} ends at {} after {b} starts at {}",
                acts[a].1,
                acts[b].0
            );
        }
    }
    // the boiler holds one basket: [move_to_boiler start, combine end] never overlap
    let spans: Vec<(f64, f64)> = by_order
        .values()
        .map(|a| (a["move_to_boiler"].0, a["combine"].1))
        .collect();
    assert!(
        spans[0].1 <= spans[1].0 + EPS || spans[1].1 <= spans[0].0 + EPS,
        "both baskets in the boiler: {spans:?}"
    );
    // an arm does one action at a time (the arm is the argument named arm*)
    for (i, a) in steps.iter().enumerate() {
        for b in &steps[i + 1..] {
            let (Some(x), Some(y)) = (
                a.1.iter().find(|s| s.starts_with("arm")),
                b.1.iter().find(|s| s.starts_with("arm")),
            ) else {
                continue;
            };
            if x == y {
                assert!(
                    a.3 <= b.2 + EPS || b.3 <= a.2 + EPS,
                    "{x} does {} and {} at once",
                    a.0,
                    b.0
                );
            }
        }
    }
}

/// Pairs of motions of different arms that overlap in time in the plan file.
fn overlapping_motions(plan: &Value) -> usize {
    let m: Vec<(&str, f64, f64)> = plan["motions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let s = m["start"].as_f64().unwrap();
            (
                m["arm"].as_str().unwrap(),
                s,
                s + m["duration"].as_f64().unwrap(),
            )
        })
        .collect();
    let mut n = 0;
    for (i, a) in m.iter().enumerate() {
        for b in &m[i + 1..] {
            if a.0 != b.0 && a.1 < b.2 - 1e-6 && b.1 < a.2 - 1e-6 {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn two_orders_are_cooked_with_both_arms_moving_at_once_and_the_schedule_is_valid() {
    let (o, r, plan) = run(CELL, "kitchen");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["outcome"], "goal_reached", "{r:#}");
    assert_eq!(r["final"]["goal"], true);
    assert_eq!(r["final"]["valid"], true);
    // Undisturbed, every action runs as planned: the geometric reach facts held.
    assert_eq!(r["totals"]["repairs"], 0, "{r:#}");
    assert_eq!(r["totals"]["replans"], 0);
    // The task planner's schedule: at least the single-boiler bound of 31 s
    // (2 + 2 x (3 + 8 + 2) + 1 + 2).
    let planned = r["totals"]["planned_makespan_s"].as_f64().unwrap();
    assert!(planned >= 31.0 - 1e-9, "planned makespan {planned}");
    let steps = executed(&r);
    assert_eq!(steps.len(), 16);
    check_timing(&steps);
    // Both arms move at once, and the actions overlap: the executed makespan is shorter than
    // the actions one after another.
    assert!(
        overlapping_motions(&plan) >= 5,
        "{}",
        overlapping_motions(&plan)
    );
    let sequential: f64 = r["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["execution_s"].as_f64().unwrap())
        .sum();
    let makespan = r["totals"]["execution_s"].as_f64().unwrap();
    assert!(
        makespan < 0.9 * sequential,
        "makespan {makespan} vs {sequential} one after another"
    );
    assert!((plan["makespan"].as_f64().unwrap() - makespan).abs() < 1e-9);
}

#[test]
fn arm1_moved_after_planning_loses_the_boiler_and_arm_relays_repair_its_actions() {
    // arm1's base moves back and turns before the first action: it still reaches its racks and
    // the pasta dispenser, no longer the boiler (0.80 m away).
    let s = variant(
        "kitchen_moved",
        "[[events]]\nstep = 1\nkind = \"move_base\"\nrobots = [\"arm1\"]\npose = { xyz = [0.0, -0.62, 0.0], rpy = [0.0, 0.0, 0.5] }",
    );
    let (o, r, plan) = run(&s, "kitchen_moved");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["outcome"], "goal_reached", "{r:#}");
    assert_eq!(r["final"]["goal"], true);
    assert_eq!(r["final"]["valid"], true);
    let all = r["steps"].as_array().unwrap();
    assert!(all[0]["events"][0].as_str().unwrap().contains("move_base"));
    // The boiler actions of arm1 are repaired by relays: arm1 hands the basket to arm2 on the
    // way in, arm2 to arm1 on the way out (the plan file's meet points show the handovers).
    let relays: Vec<Vec<&str>> = all
        .iter()
        .filter(|s| s["outcome"] == "repaired")
        .map(|s| {
            s["arms"]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| a.as_str().unwrap())
                .collect()
        })
        .collect();
    assert!(relays.contains(&vec!["arm1", "arm2"]), "{relays:?}");
    assert!(relays.contains(&vec!["arm2", "arm1"]), "{relays:?}");
    let handovers: usize = plan["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["meet_points"].as_array().unwrap().len())
        .sum();
    assert!(handovers >= 2, "{handovers} handovers");
    check_timing(&executed(&r));
}

#[test]
fn a_change_that_leaves_no_arm_for_the_pans_fails_with_the_reason() {
    // arm2, the only arm that reaches the pans, is moved out of the cell after planning.
    let s = variant(
        "kitchen_gone",
        "[[events]]\nstep = 1\nkind = \"move_base\"\nrobots = [\"arm2\"]\npose = { xyz = [-2.0, 3.0, 0.0] }",
    );
    let (o, r, _) = run(&s, "kitchen_gone");
    assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["outcome"], "failed", "{r:#}");
    let reason = r["reason"].as_str().unwrap();
    assert!(!reason.is_empty());
    assert_eq!(r["final"]["goal"], false);
    let last = r["steps"].as_array().unwrap().last().unwrap();
    assert_eq!(last["outcome"], "failed", "{r:#}");
}
