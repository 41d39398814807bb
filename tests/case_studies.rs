//! The thesis's case studies end to end: every shipped scenario with tasks is planned by the
//! `relay plan` binary, and the plan file it writes is replayed by the `relay validate` binary
//! (all arms at once, 5 ms steps, no planning code shared). Each task goes through the chain
//! of arms the scenario's header promises (`# route: a -> b`).
mod common;

use common::*;
use serde_json::Value;

/// Every scenario in `scenarios/` with `[[tasks]]`.
fn with_tasks() -> Vec<String> {
    let mut out: Vec<String> = std::fs::read_dir(repo("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter(|p| {
            std::fs::read_to_string(p)
                .unwrap()
                .lines()
                .any(|l| l.trim() == "[[tasks]]")
        })
        .map(|p| format!("scenarios/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    out.sort();
    out
}

/// The `# route: a -> b` header lines, in order.
fn promised(path: &str) -> Vec<Vec<String>> {
    promised_routes(&std::fs::read_to_string(repo(path)).unwrap())
}

fn plan_and_validate(path: &str, test: &str) -> Value {
    let stem = path
        .trim_start_matches("scenarios/")
        .trim_end_matches(".toml");
    let out = temp_file(&format!("{test}.{stem}.plan.json"), "");
    std::fs::remove_file(&out).unwrap();
    let o = relay(&["plan", path, "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{path}: {}{}", stdout(&o), stderr(&o));
    let v = relay(&["validate", path, out.to_str().unwrap()]);
    assert_eq!(
        v.status.code(),
        Some(0),
        "{path}: {}{}",
        stdout(&v),
        stderr(&v)
    );
    assert!(stdout(&v).starts_with("valid:"), "{}", stdout(&v));
    serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
}

#[test]
fn every_shipped_task_is_planned_validated_and_routed_as_its_header_says() {
    let all = with_tasks();
    for name in [
        "planar_ssg6",
        "planar_regions3",
        "planar_parallel4",
        "planar_two_arms",
        "movo_tables",
        "relay_line_hetero",
        "panda_table",
    ] {
        assert!(
            all.contains(&format!("scenarios/{name}.toml")),
            "{name} is shipped with tasks: {all:?}"
        );
    }
    for path in &all {
        let plan = plan_and_validate(path, "every");
        let routes = promised(path);
        let tasks = plan["tasks"].as_array().unwrap();
        if !routes.is_empty() {
            assert_eq!(
                routes.len(),
                tasks.len(),
                "{path}: one route header per task"
            );
            for (t, r) in tasks.iter().zip(&routes) {
                let arms: Vec<String> = serde_json::from_value(t["arms"].clone()).unwrap();
                assert_eq!(&arms, r, "{path}");
                assert_eq!(
                    t["meet_points"].as_array().unwrap().len(),
                    r.len() - 1,
                    "{path}: a meet point per handover"
                );
            }
        }
    }
}

#[test]
fn the_parallel_scheme_moves_both_objects_at_once() {
    // Thesis Scheme 2: o1 by r1, r2 and o2 by r3, r4, disjoint arm sets, so both tasks run
    // at the same time: each starts before the other ends, and the makespan is shorter than
    // the two tasks one after the other.
    let plan = plan_and_validate("scenarios/planar_parallel4.toml", "parallel");
    let t = plan["tasks"].as_array().unwrap();
    let span = |i: usize| {
        (
            t[i]["start"].as_f64().unwrap(),
            t[i]["end"].as_f64().unwrap(),
        )
    };
    let ((s0, e0), (s1, e1)) = (span(0), span(1));
    assert!(s1 < e0 && s0 < e1, "tasks overlap: {s0}-{e0}, {s1}-{e1}");
    let makespan = plan["makespan"].as_f64().unwrap();
    assert!(makespan < (e0 - s0) + (e1 - s1) - 1.0, "{makespan}");
}

#[test]
fn the_movo_hands_the_can_from_its_left_arm_to_its_right() {
    let plan = plan_and_validate("scenarios/movo_tables.toml", "movo");
    let ev: Vec<(String, String)> = plan["grasp_events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["arm"].as_str().unwrap().to_owned(),
                e["action"].as_str().unwrap().to_owned(),
            )
        })
        .collect();
    let want = [
        ("left", "attach"),
        ("right", "attach"),
        ("left", "detach"),
        ("right", "detach"),
    ];
    assert_eq!(ev, want.map(|(a, b)| (a.to_owned(), b.to_owned())).to_vec());
    // The hands hold the can at two places (its high and low grasps).
    let mp = &plan["tasks"][0]["meet_points"][0];
    assert_ne!(mp["grasp_from"], mp["grasp_to"]);
}
