//! Every numeric flag of every `relay` subcommand refuses zero, negative, NaN, infinite and
//! overflowing values where they make no sense: exit 2, one message naming the flag, nothing
//! written (issue 17, item 9). One table, one row per flag and bad value; each row is run
//! through the binary.

mod common;
use common::{relay, stderr, stdout, temp_file};

/// A plan file for tests/data/thin_arms.toml in which nothing moves (valid), for the flags of
/// `relay validate` and `relay view`.
fn still_plan() -> std::path::PathBuf {
    let plan = serde_json::json!({
        "scenario": "thin_arms", "seed": 0, "planner": "by hand",
        "robots": [{"id": "left", "joints": ["joint_1"]}, {"id": "right", "joints": ["joint_1"]}],
        "tasks": [], "motions": [], "grasp_events": [],
        "makespan": 1.0, "planning_time_s": 0.0,
        "stages": {"ssg_ms": 0.0, "meetpoint_ms": 0.0, "motion_ms": 0.0, "schedule_ms": 0.0,
                   "validate_ms": 0.0}
    });
    temp_file("still.json", &plan.to_string())
}

#[test]
fn bad_numbers_are_exit_2_naming_the_flag() {
    let plan = still_plan();
    let plan = plan.to_str().unwrap();
    let out = std::env::temp_dir().join(format!("relay-numbers-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let written = out.join("never.json");
    let written = written.to_str().unwrap();
    const SHELVES: &str = "scenarios/panda_shelves.toml";
    const SSG6: &str = "scenarios/planar_ssg6.toml";
    const MOVO: &str = "scenarios/movo_tables.toml";
    const THIN: &str = "tests/data/thin_arms.toml";
    const DOMAIN: &str = "scenarios/grocery/domain.pddl";
    const PROBLEM: &str = "scenarios/grocery/problem-grocery-2.pddl";
    const TO: &str = "--to=0,-0.5,0,-2.4,0,1.9,0.8";
    let mut rows: Vec<(&str, Vec<String>)> = Vec::new();
    let mut row = |flag: &'static str, args: &[&str]| {
        rows.push((flag, args.iter().map(|a| a.to_string()).collect()))
    };
    // relay bench motion
    for v in [
        "--time-limit=0",
        "--time-limit=-1",
        "--time-limit=nan",
        "--time-limit=inf",
    ] {
        row(
            "--time-limit",
            &["bench", "motion", SHELVES, "--queries", "1", v],
        );
    }
    row("--queries", &["bench", "motion", SHELVES, "--queries", "0"]);
    row("--checks", &["bench", "motion", SHELVES, "--checks", "0"]);
    row("--checks", &["bench", "motion", SHELVES, "--checks=-5"]);
    row("--arms", &["bench", "motion", SHELVES, "--arms", "0"]);
    row("--arms", &["bench", "motion", SHELVES, "--arms", "99999"]);
    row(
        "--seed",
        &["bench", "motion", SHELVES, "--seed", "18446744073709551616"],
    );
    // relay bench plan
    row("--runs", &["bench", "plan", SSG6, "--runs", "0"]);
    row("--seed", &["bench", "plan", SSG6, "--seed=-1"]);
    // relay bench grocery
    row("--problems", &["bench", "grocery", "--problems", "0"]);
    row("--objects", &["bench", "grocery", "--objects", "5,0"]);
    row("--objects", &["bench", "grocery", "--objects=-1"]);
    // relay gen grocery
    row(
        "--objects",
        &["gen", "grocery", "--objects", "0", "-o", written],
    );
    row(
        "--seed",
        &["gen", "grocery", "--seed", "nan", "-o", written],
    );
    // relay plan
    for v in [
        "--time-limit=0",
        "--time-limit=-0.5",
        "--time-limit=NaN",
        "--time-limit=1e999",
    ] {
        row("--time-limit", &["plan", SSG6, "-o", written, v]);
    }
    row("--seed", &["plan", SSG6, "-o", written, "--seed=-3"]);
    // relay run
    row(
        "--seed",
        &["run", SSG6, "-o", written, "--seed", "99999999999999999999"],
    );
    // relay meetpoint
    row(
        "--k",
        &[
            "meetpoint",
            MOVO,
            "--object",
            "can",
            "--from",
            "left",
            "--to",
            "right",
            "--k",
            "0",
        ],
    );
    row(
        "--seed",
        &[
            "meetpoint",
            MOVO,
            "--object",
            "can",
            "--from",
            "left",
            "--to",
            "right",
            "--seed=-1",
        ],
    );
    // relay motion
    let motion = ["motion", SHELVES, "--robot", "panda"];
    for (flag, v) in [
        ("--time-limit", "--time-limit=0"),
        ("--time-limit", "--time-limit=nan"),
        ("--dt", "--dt=0"),
        ("--dt", "--dt=-0.1"),
        ("--dt", "--dt=nan"),
        ("--acceleration", "--acceleration=-1"),
        ("--acceleration", "--acceleration=inf"),
        ("--velocity-scale", "--velocity-scale=0"),
        ("--velocity-scale", "--velocity-scale=1.5"),
        ("--default-velocity", "--default-velocity=0"),
        ("--default-velocity", "--default-velocity=nan"),
    ] {
        row(flag, &[&motion[..], &[TO, v]].concat());
    }
    row("--to", &[&motion[..], &["--to=nan,0,0,-2,0,2,0"]].concat());
    row(
        "--from",
        &[&motion[..], &[TO, "--from=0,inf,0,-2,0,2,0"]].concat(),
    );
    row(
        "--to-pose",
        &[&motion[..], &["--to-pose=0.4,0,nan,3.14,0,0"]].concat(),
    );
    // relay joints
    row(
        "--seed",
        &["joints", "scenarios/joint_boxes.toml", "--seed=-1"],
    );
    // relay planners
    row("--dim", &["planners", "--dim", "0"]);
    row("--dim", &["planners", "--dim", "1001"]);
    row("--dim", &["planners", "--dim", "18446744073709551616"]);
    // relay pddl
    for v in ["--time-limit=0", "--time-limit=-1", "--time-limit=nan"] {
        row("--time-limit", &["pddl", DOMAIN, PROBLEM, v]);
    }
    // relay ssg
    row("--step", &["ssg", SSG6, "--step=-1"]);
    // relay validate and view (the plan file is valid: only the flag is wrong)
    for v in ["--dt=0", "--dt=-0.005", "--dt=nan", "--dt=inf"] {
        row("--dt", &["validate", THIN, plan, v]);
    }
    for v in ["--rate=0", "--rate=-30", "--rate=nan"] {
        row("--rate", &["view", THIN, plan, "-o", written, v]);
    }
    let png = ["view", THIN, plan, "--png", written];
    row("--at", &[&png[..], &["--at=-1"]].concat());
    row("--at", &[&png[..], &["--at=nan"]].concat());
    row("--size", &[&png[..], &["--size", "0x0"]].concat());

    let mut failures = Vec::new();
    for (flag, args) in &rows {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = relay(&args);
        let err = stderr(&o);
        if o.status.code() != Some(2)
            || !err.contains(flag)
            || std::path::Path::new(written).exists()
        {
            failures.push(format!(
                "relay {}: exit {:?}, stderr naming {flag}? {}\n  {}{}",
                args.join(" "),
                o.status.code(),
                err.contains(flag),
                err.lines().next().unwrap_or(""),
                stdout(&o).lines().next().unwrap_or("")
            ));
            let _ = std::fs::remove_file(written);
        }
    }
    assert!(rows.len() >= 55, "{} rows", rows.len());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_largest_seeds_wrap_round() {
    // seed + k wraps round at 2^64 (it overflowed in debug builds); gen is the cheapest path
    // that derives seeds from the given one.
    let out = std::env::temp_dir().join(format!("relay-numbers-gen-{}", std::process::id()));
    let o = relay(&[
        "gen",
        "grocery",
        "--objects",
        "1",
        "--seed",
        "18446744073709551615",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
