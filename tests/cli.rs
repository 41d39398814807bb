//! The `relay` binary end to end: exit codes, error messages, JSON output.

mod common;
use common::{relay, stderr, stdout, temp_file};

#[test]
fn planners_lists_every_planner_with_its_params() {
    let o = relay(&["planners", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let planners: Vec<&serde_json::Value> = lines
        .iter()
        .filter(|l| l["type"] == "planner")
        .map(|l| &l["data"])
        .collect();
    assert_eq!(planners.len(), motion::planner_names().len());
    let rrtstar = planners.iter().find(|p| p["name"] == "RRTstar").unwrap();
    let params = rrtstar["params"].as_array().unwrap();
    let range = params.iter().find(|p| p["name"] == "range").unwrap();
    assert_eq!(range["default"], "0");
    assert!(!range["range"].as_str().unwrap().is_empty());
    assert!(
        lines
            .iter()
            .any(|l| l["type"] == "unsupported_planner" && l["data"]["name"] == "XXL")
    );

    let text = relay(&["planners", "KPIECE1"]);
    assert!(text.status.success());
    assert!(
        stdout(&text).contains("border_fraction"),
        "{}",
        stdout(&text)
    );
}

#[test]
fn unknown_planner_is_exit_2_with_the_valid_names() {
    let o = relay(&["planners", "RRTStar"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("unknown planner 'RRTStar'") && e.contains("RRTstar"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "one line: {e}");
}

/// Independent check of a `relay joints` path against the shipped problem's boxes.
#[allow(clippy::approx_constant)] // the bounds exactly as written in scenarios/joint_boxes.toml
fn outside_boxes(q: &[f64]) -> bool {
    let boxes = [
        ([-0.3, -3.14159, -3.14159], [0.3, 2.2, 3.14159]),
        ([1.0, -3.14159, -1.5], [1.4, 3.14159, 3.14159]),
    ];
    boxes
        .iter()
        .all(|(lo, hi)| (0..3).any(|i| q[i] < lo[i] || q[i] > hi[i]))
}

#[test]
fn joints_plans_the_shipped_problem() {
    let o = relay(&["joints", "scenarios/joint_boxes.toml", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(v["type"], "motion");
    assert_eq!(v["data"]["outcome"], "exact");
    let path: Vec<Vec<f64>> = serde_json::from_value(v["data"]["path"].clone()).unwrap();
    assert_eq!(path[0], [-2.0, -1.0, 0.0]);
    assert_eq!(path[path.len() - 1], [2.0, 1.0, 0.5]);
    // Every edge, densely: the simplified path must stay out of the walls.
    for w in path.windows(2) {
        for i in 0..=1000 {
            let t = f64::from(i) / 1000.0;
            let q: Vec<f64> = (0..3).map(|j| w[0][j] + t * (w[1][j] - w[0][j])).collect();
            assert!(outside_boxes(&q), "{q:?} is inside a wall");
        }
    }
    // Same seed, same plan; another seed, another plan.
    let again = relay(&["joints", "scenarios/joint_boxes.toml", "--json"]);
    let w: serde_json::Value = serde_json::from_str(stdout(&again).trim()).unwrap();
    assert_eq!(v["data"]["path"], w["data"]["path"]);
    let other = relay(&[
        "joints",
        "scenarios/joint_boxes.toml",
        "--json",
        "--seed",
        "8",
    ]);
    let x: serde_json::Value = serde_json::from_str(stdout(&other).trim()).unwrap();
    assert_ne!(v["data"]["path"], x["data"]["path"]);
}

#[test]
fn joints_reports_an_unreachable_goal_with_exit_1() {
    let p = temp_file(
        "walled.toml",
        "[space]\nlower = [-1, -1]\nupper = [1, 1]\nstart = [-0.5, 0]\ngoal = [0.5, 0]\n\
         [[space.boxes]]\nmin = [-0.1, -1]\nmax = [0.1, 1]\n\
         [planner]\nname = \"RRTConnect\"\ntime_limit = 0.2\n",
    );
    let o = relay(&["joints", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
    assert!(
        stdout(&o).contains("timeout") || stdout(&o).contains("approximate"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn bad_problem_files_name_the_file_and_the_place() {
    let cases = [
        (
            "dims.toml",
            "[space]\nlower=[0]\nupper=[1,2]\nstart=[0]\ngoal=[1]\n[planner]\nname=\"RRT\"\n",
            "space.upper has 2 values",
        ),
        (
            "param.toml",
            "[space]\nlower=[0]\nupper=[1]\nstart=[0]\ngoal=[1]\n[planner]\nname=\"RRT\"\nparams={rang=1}\n",
            "no parameter 'rang'",
        ),
        (
            "value.toml",
            "[space]\nlower=[0]\nupper=[1]\nstart=[0]\ngoal=[1]\n[planner]\nname=\"RRT\"\nparams={range=\"far\"}\n",
            "bad value 'far'",
        ),
        (
            "key.toml",
            "[space]\nlower=[0]\nupper=[1]\nstart=[0]\ngoal=[1]\n[planner]\nname=\"RRT\"\ntimelimit=1\n",
            "timelimit",
        ),
        ("syntax.toml", "[space\n", "invalid problem file"),
        (
            "time.toml",
            "[space]\nlower=[0]\nupper=[1]\nstart=[0]\ngoal=[1]\n[planner]\nname=\"RRT\"\ntime_limit=-1\n",
            "time_limit",
        ),
    ];
    for (name, text, expected) in cases {
        let p = temp_file(name, text);
        let o = relay(&["joints", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{name}");
        let e = stderr(&o);
        assert!(e.contains(name) && e.contains(expected), "{name}: {e}");
        assert!(stdout(&o).is_empty(), "{name}: nothing on stdout");
    }
    let o = relay(&["joints", "no/such/file.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such/file.toml"));
}

#[test]
fn pddl_plans_validates_and_schedules_the_kitchen() {
    let o = relay(&[
        "pddl",
        "taskplan/tests/fixtures/kitchen/domain.pddl",
        "taskplan/tests/fixtures/kitchen/problem-two-orders.pddl",
        "--validate",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("; schedule validated"), "{text}");
    let makespan: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("; makespan = "))
        .expect("a makespan line")
        .parse()
        .unwrap();
    // One boiler bounds the makespan from below (about 31); TAMER reaches 38.1.
    assert!(makespan > 30.0 && makespan < 38.1, "{makespan}");
}

#[test]
fn pddl_grocery_plan_is_in_ipc_format() {
    let o = relay(&[
        "pddl",
        "taskplan/tests/fixtures/grocery/domain.pddl",
        "taskplan/tests/fixtures/grocery/problem-grocery-2.pddl",
        "--validate",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let actions: Vec<&str> = text.lines().filter(|l| l.starts_with('(')).collect();
    assert!(!actions.is_empty());
    assert!(actions.iter().all(|l| l.ends_with(')')));
    assert!(
        text.contains(&format!("; cost = {}", actions.len())),
        "{text}"
    );
    assert!(text.contains("plan valid"), "{text}");
}

#[test]
fn pddl_syntax_errors_give_file_line_and_column() {
    let p = temp_file(
        "broken.pddl",
        "(define (domain x)\n  (:requirements :strips)\n  (:action a :parameters (?x)\n",
    );
    let o = relay(&["pddl", p.to_str().unwrap(), p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    // The file ends inside the action opened at line 3, column 3: the error is at the end of
    // the file, line 4, column 1, and says what was expected.
    assert!(
        e.contains("broken.pddl:4:1: expected `)` closing the `(` at 3:3, found end of file"),
        "{e}"
    );
    assert!(stdout(&o).is_empty());
}

/// Issue 17 item 9: a time limit that is not a number of seconds is bad input (exit 2); NaN
/// panicked in `Duration::from_secs_f64` (exit 101). clap takes `-1` for a flag, so the
/// negative one is given as `--time-limit=-1`.
#[test]
fn pddl_rejects_a_nan_or_negative_time_limit() {
    for t in ["--time-limit=nan", "--time-limit=-1", "--time-limit=inf"] {
        let o = relay(&[
            "pddl",
            "taskplan/tests/fixtures/gripper/domain.pddl",
            "taskplan/tests/fixtures/gripper/task01.pddl",
            t,
        ]);
        assert_eq!(o.status.code(), Some(2), "{t}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("is not a number of seconds"),
            "{t}: {}",
            stderr(&o)
        );
        assert!(stdout(&o).is_empty(), "{t}");
    }
}

/// Issue 17 item 9: planners over a zero-dimensional space are bad input (exit 2); they were
/// listed with exit 0.
#[test]
fn planners_reject_zero_dimensions() {
    let o = relay(&["planners", "--dim", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--dim"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
}

/// Every `--json` output of every command is JSON Lines of one envelope: an object with exactly
/// `type` (a snake_case word) and `data` (an object), whichever crate writes it.
#[test]
fn every_json_line_of_every_command_is_one_type_data_envelope() {
    let runs: [&[&str]; 9] = [
        &["planners", "--json"],
        &["joints", "scenarios/joint_boxes.toml", "--json"],
        &[
            "motion",
            "scenarios/panda_table.toml",
            "--robot",
            "panda",
            "--to-pose",
            "0.6,0.25,0.55,3.1416,0,0",
            "--json",
        ],
        &[
            "bench",
            "motion",
            "scenarios/panda_shelves.toml",
            "--queries",
            "2",
            "--json",
        ],
        &[
            "pddl",
            "taskplan/tests/fixtures/kitchen/domain.pddl",
            "taskplan/tests/fixtures/kitchen/problem-two-orders.pddl",
            "--json",
        ],
        &["ssg", "scenarios/planar_two_arms.toml", "--json"],
        &["plan", "scenarios/panda_table.toml", "--json"],
        &[
            "bench",
            "plan",
            "scenarios/panda_table.toml",
            "--runs",
            "1",
            "--json",
        ],
        &[
            "meetpoint",
            "scenarios/movo_tables.toml",
            "--object",
            "can",
            "--from",
            "left",
            "--to",
            "right",
            "--json",
        ],
    ];
    let mut kinds = std::collections::BTreeSet::new();
    for args in runs {
        let o = relay(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let out = stdout(&o);
        assert!(!out.trim().is_empty(), "{args:?}: no output");
        for line in out.lines() {
            let v: serde_json::Value = serde_json::from_str(line)
                .unwrap_or_else(|e| panic!("{args:?}: not JSON ({e}): {line}"));
            let obj = v.as_object().expect("an object");
            let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
            keys.sort_unstable();
            assert_eq!(keys, ["data", "type"], "{args:?}: {line}");
            let kind = v["type"].as_str().expect("a string type");
            assert!(
                !kind.is_empty() && kind.chars().all(|c| c.is_ascii_lowercase() || c == '_'),
                "{args:?}: type {kind:?}"
            );
            assert!(v["data"].is_object(), "{args:?}: data of {kind}");
            kinds.insert(kind.to_owned());
        }
    }
    // One kind per command at least.
    for k in [
        "planner",
        "motion",
        "bench_motion",
        "task_plan",
        "ssg",
        "plan",
        "bench_plan",
        "meet_points",
    ] {
        assert!(kinds.contains(k), "{k} missing from {kinds:?}");
    }
}
