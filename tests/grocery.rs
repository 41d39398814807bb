//! The thesis's grocery case study (ch. 5) end to end: the four-arm cell
//! (scenarios/grocery/grocery.toml) running grocery-2, and one seeded random problem per change
//! kind from `relay gen grocery`, each run by `relay run` and its executed schedule replayed by
//! `relay validate`.
mod common;

use common::*;
use serde_json::Value;

const CELL: &str = "scenarios/grocery/grocery.toml";

/// Runs `relay run` on `scenario`; returns the output and the report, after `relay validate`
/// accepted the executed schedule.
fn run_validated(scenario: &str, name: &str) -> (std::process::Output, Value) {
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
    let v = relay(&["validate", scenario, plan.to_str().unwrap()]);
    assert!(v.status.success(), "{}{}", stdout(&v), stderr(&v));
    (o, r)
}

fn generate(objects: &str, change: &str, seed: &str, dir: &std::path::Path) -> String {
    let o = relay(&[
        "gen",
        "grocery",
        "--objects",
        objects,
        "--change",
        change,
        "--seed",
        seed,
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    stdout(&o).trim().to_owned()
}

#[test]
fn grocery_2_runs_on_the_four_arm_cell_and_its_schedule_is_valid() {
    let (o, r) = run_validated(CELL, "grocery2");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["outcome"], "goal_reached", "{r:#}");
    assert_eq!(r["final"]["goal"], true);
    // The thesis's goal: milk on pos-3, cafe_beer on pos-5, tomato_sauce on pos-2 — reached
    // only by handing items between the LR Mates and the MOVO (no arm reaches two of the
    // three regions).
    let steps = r["steps"].as_array().unwrap();
    let arms: std::collections::BTreeSet<&str> = steps
        .iter()
        .flat_map(|s| {
            s["arms"]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| a.as_str().unwrap())
        })
        .collect();
    assert_eq!(arms.len(), 4, "{r:#}");
    assert!(
        steps
            .iter()
            .any(|s| s["action"].as_str().unwrap().starts_with("(handover")),
        "{r:#}"
    );
}

#[test]
fn a_seeded_problem_of_each_change_kind_is_repaired_and_validated() {
    let dir = temp_file("grocery-marker", "").with_file_name("grocery-gen");
    for change in ["object", "base", "both"] {
        let scenario = generate("5", change, "0", &dir);
        let text = std::fs::read_to_string(&scenario).unwrap();
        // The change is a scripted event before the first action.
        let events = text.matches("[[events]]").count();
        assert_eq!(events, if change == "both" { 2 } else { 1 }, "{change}");
        let (o, r) = run_validated(&scenario, &format!("grocery-{change}"));
        assert!(o.status.success(), "{change}: {}{}", stdout(&o), stderr(&o));
        assert_eq!(r["outcome"], "goal_reached", "{change}: {r:#}");
        // The change reached the repair branch: some step repaired or re-planned.
        let touched = r["steps"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| s["outcome"] == "repaired" || s["outcome"] == "replanned")
            .count();
        assert!(touched >= 1, "{change}: the change needed no repair: {r:#}");
    }
}

#[test]
fn the_generator_is_deterministic_and_refuses_bad_requests() {
    let a = temp_file("grocery-marker", "").with_file_name("grocery-det-a");
    let b = temp_file("grocery-marker", "").with_file_name("grocery-det-b");
    let pa = generate("11", "both", "7", &a);
    let pb = generate("11", "both", "7", &b);
    let (ta, tb) = (
        std::fs::read_to_string(&pa).unwrap(),
        std::fs::read_to_string(&pb).unwrap(),
    );
    // The same but for the output directory the problem file is named in.
    assert_eq!(
        ta.replace(a.to_str().unwrap(), "DIR"),
        tb.replace(b.to_str().unwrap(), "DIR")
    );
    assert_eq!(ta.matches("[[objects]]").count(), 11);
    for (args, want) in [
        (vec!["--change", "sideways"], "--change sideways"),
        (vec!["--objects", "40"], "places"),
    ] {
        let mut all = vec!["gen", "grocery", "-o", a.to_str().unwrap()];
        all.extend(args);
        let o = relay(&all);
        assert_eq!(o.status.code(), Some(2), "{}{}", stdout(&o), stderr(&o));
        assert!(stderr(&o).contains(want), "{}", stderr(&o));
    }
}
