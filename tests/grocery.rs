//! The thesis's grocery case study (ch. 5) end to end: the four-arm cell
//! (scenarios/grocery/grocery.toml) running grocery-2, and one seeded random problem per change
//! kind from `relay gen grocery`, each run by `relay run` and its executed schedule replayed by
//! `relay validate`.
mod common;

use common::*;
use relay::scenario::Scenario;
use serde_json::Value;

const CELL: &str = "scenarios/grocery/grocery.toml";

/// Runs `relay run` on `scenario`; returns the output, the report and the executed schedule
/// (plan file), after `relay validate` accepted it.
fn run_validated(scenario: &str, name: &str) -> (std::process::Output, Value, Value) {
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
    let p: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    (o, r, p)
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
    let (o, r, _) = run_validated(CELL, "grocery2");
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
        let (o, r, _) = run_validated(&scenario, &format!("grocery-{change}"));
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

/// `relay gen grocery --objects 11 --change both --seed 1`: the item moved where only
/// lrmate_rarm takes it, and only by a top grasp (the side grasps are blocked there), and no
/// taker has a meet point with that grasp, so neither the task plan's handover nor any relay
/// from the holder runs (the run failed so before the put-down regrasp, RESULTS.md). The
/// regrasp repairs it: the holder puts the item down at a free place and an arm takes it
/// again there with another grasp. Checked from the plan file alone: the put-down (the one
/// release that leaves no arm holding the item before it is taken again) leaves the item at
/// a place of `[pddl.places]` where no other item stands, not the goal (KDL FK of the
/// test's own), and the attach after it uses another grasp than the release.
#[test]
fn a_top_grasp_no_taker_meets_is_put_down_at_a_free_place_and_taken_another_way() {
    let dir = temp_file("grocery-marker", "").with_file_name("grocery-regrasp");
    let scenario = generate("11", "both", "1", &dir);
    let (o, r, plan) = run_validated(&scenario, "grocery-regrasp");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["outcome"], "goal_reached", "{r:#}");
    assert_eq!(r["final"]["valid"], true, "{r:#}");
    // The branch was taken: a repaired step says so (the counted branch).
    let steps = r["steps"].as_array().unwrap();
    let repaired: Vec<&Value> = steps.iter().filter(|s| !s["regrasp"].is_null()).collect();
    assert_eq!(repaired.len(), 1, "{r:#}");
    assert_eq!(repaired[0]["outcome"], "repaired", "{r:#}");
    let reported = &repaired[0]["regrasp"];

    // The independent oracle: the plan file and the scenario.
    let s = Scenario::load(std::path::Path::new(&scenario)).unwrap();
    let spec = s.pddl.as_ref().unwrap();
    let events = plan["grasp_events"].as_array().unwrap();
    let item = events[0]["object"].as_str().unwrap().to_owned();
    assert!(
        events.iter().all(|e| e["object"] == item.as_str()),
        "only the target moves"
    );
    // A put-down: a release that leaves no arm holding the item, with a grasp after it (at a
    // handover the taker takes hold before the giver lets go).
    let mut holders = std::collections::BTreeSet::new();
    let mut put_downs = Vec::new();
    for (k, e) in events.iter().enumerate() {
        let arm = e["arm"].as_str().unwrap();
        if e["action"] == "attach" {
            holders.insert(arm);
        } else {
            assert!(
                holders.remove(arm),
                "{arm} lets go of what it does not hold"
            );
            if let (true, Some(next)) = (holders.is_empty(), events.get(k + 1)) {
                assert_eq!(next["action"], "attach");
                put_downs.push((e, next));
            }
        }
    }
    assert_eq!(put_downs.len(), 1, "{plan:#}");
    let (down, up) = put_downs[0];
    assert_ne!(down["grasp"], up["grasp"], "taken again another way");
    assert_eq!(down["arm"], reported["arm"]);
    assert_eq!(down["grasp"], reported["grasp"]);
    assert_eq!(up["arm"], reported["picker"]);
    assert_eq!(up["grasp"], reported["picker_grasp"]);
    // The FK below takes the arm's base from the scenario: it must not have moved.
    let moved = plan["base_moves"].as_array().unwrap().iter().any(|m| {
        m["bases"]
            .as_array()
            .unwrap()
            .iter()
            .any(|b| b["id"] == down["arm"])
    });
    assert!(!moved, "{}'s base moved", down["arm"]);
    let at = released_by(&s, &plan, down);
    let near = |p: &nalgebra::Isometry3<f64>, x: &nalgebra::Vector3<f64>| {
        (p.translation.vector.xy() - x.xy()).norm() < spec.tolerance
    };
    let (place, pose) = spec
        .places
        .iter()
        .find(|(_, p)| near(p, &at))
        .unwrap_or_else(|| panic!("released at {at:?}, at no place"));
    assert_eq!(place, reported["place"].as_str().unwrap());
    let height = at.z - pose.translation.z;
    assert!(
        height > 0.0 && height < 0.15,
        "standing on the table: {height}"
    );
    // Free: no other item stands there (they never move here), and it is not the goal.
    for o in s.objects.iter().filter(|o| o.solid.id != item) {
        assert!(
            !near(pose, &o.solid.pose.translation.vector),
            "{} is at {place}",
            o.solid.id
        );
    }
    let text = std::fs::read_to_string(&scenario).unwrap();
    assert!(
        !text.contains(&format!("to {place}.")),
        "the goal place: {place}"
    );
}

/// `relay gen grocery --objects 21 --change both --seed 1`: the item is moved where only
/// lrmate_larm takes it (by a top grasp), and the MOVO's base moves. The way from
/// lrmate_larm to the MOVO passes through a tall can on the middle table: no relay runs with
/// it there (the run failed so before the un-clutter repair, RESULTS.md). The un-clutter
/// repair moves it to a free place first. Checked from the plan file and the scenario alone:
/// the cleared object is taken where it stood and released at the place the report names (KDL
/// FK of the test's own, from its arm's base at that time), a place where no other item
/// stands and that no event moves an item to, and it is moved before the target is first
/// taken by the repaired step's arms.
#[test]
fn a_can_in_the_way_of_the_relay_is_moved_to_a_free_place_first() {
    let dir = temp_file("grocery-marker", "").with_file_name("grocery-unclutter");
    let scenario = generate("21", "both", "1", &dir);
    let (o, r, plan) = run_validated(&scenario, "grocery-unclutter");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert_eq!(r["outcome"], "goal_reached", "{r:#}");
    assert_eq!(r["final"]["valid"], true, "{r:#}");
    // The branch was taken (the counted branch): one repaired step moved one object.
    let steps = r["steps"].as_array().unwrap();
    let cleared: Vec<&Value> = steps
        .iter()
        .filter(|s| s["cleared"].as_array().is_some_and(|c| !c.is_empty()))
        .collect();
    assert_eq!(cleared.len(), 1, "{r:#}");
    assert_eq!(cleared[0]["outcome"], "repaired", "{r:#}");
    let moved = &cleared[0]["cleared"][0];
    let id = moved["object"].as_str().unwrap();

    // The independent oracle: the plan file and the scenario.
    let s = Scenario::load(std::path::Path::new(&scenario)).unwrap();
    let spec = s.pddl.as_ref().unwrap();
    let near = |p: &nalgebra::Isometry3<f64>, x: &nalgebra::Vector3<f64>| {
        (p.translation.vector.xy() - x.xy()).norm() < spec.tolerance
    };
    let place = |name: &str| &spec.places.iter().find(|(n, _)| n == name).unwrap().1;
    let start = s
        .objects
        .iter()
        .find(|o| o.solid.id == id)
        .unwrap()
        .solid
        .pose
        .translation
        .vector;
    assert!(
        near(place(moved["from"].as_str().unwrap()), &start),
        "{moved}"
    );
    let events = plan["grasp_events"].as_array().unwrap();
    let mine: Vec<&Value> = events.iter().filter(|e| e["object"] == id).collect();
    assert_eq!(mine.len(), 2, "one pick and one release of {id}: {plan:#}");
    assert_eq!(mine[0]["action"], "attach");
    assert_eq!(mine[1]["action"], "detach");
    let arms: Vec<&str> = moved["arms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    assert_eq!(arms, [mine[0]["arm"].as_str().unwrap()], "{moved}");
    let to = moved["to"].as_str().unwrap();
    let at = released_by(&s, &plan, mine[1]);
    assert!(near(place(to), &at), "{id} released at {at:?}, not at {to}");
    let height = at.z - place(to).translation.z;
    assert!(
        height > 0.0 && height < 0.2,
        "standing on the table: {height}"
    );
    // Free: no other item stands there at the start, no event moves one there.
    for o in s.objects.iter().filter(|o| o.solid.id != id) {
        assert!(
            !near(place(to), &o.solid.pose.translation.vector),
            "{} is at {to}",
            o.solid.id
        );
    }
    for m in plan["object_moves"].as_array().unwrap() {
        assert!(
            !near(place(to), &pose(&m["pose"]).translation.vector),
            "{m}"
        );
    }
    // Moved out of the relay's way before the relay needs the way: its release comes before
    // the target's first handover (its second attach; the first holder's pick may run at the
    // same time, elsewhere).
    let attaches: Vec<f64> = events
        .iter()
        .filter(|e| e["object"] != id && e["action"] == "attach")
        .map(|e| e["t"].as_f64().unwrap())
        .collect();
    assert!(attaches.len() >= 2, "{plan:#}");
    assert!(
        mine[1]["t"].as_f64().unwrap() <= attaches[1] + 1e-9,
        "{plan:#}"
    );
}
