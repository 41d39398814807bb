//! insta snapshots where the output format matters: the grounded task of small domains (facts,
//! initial state, goal, operators with their conditions, effects and costs, timed parts), the
//! CLI's IPC plan format (`(action arg ...)` per line, then `; cost = N`), the timed-plan
//! format (`start: (action args) [duration]`, `; makespan = X`) and the JSON Lines record.
//! Timing lines and fields are removed before the snapshot; everything else is deterministic.
//! Review changes with `cargo insta review` (or `INSTA_UPDATE=always cargo test -p taskplan
//! --test snapshots` and `git diff`).

mod common;
use common::{fixture, load};
use std::fmt::Write as _;
use taskplan::Task;
use taskplan::cli::{Outcome, PddlArgs, run};
use taskplan::ground::{GroundOptions, ground};
use taskplan::pddl::{parse_domain, parse_problem};

/// A stable text form of a grounded task.
fn render(t: &Task) -> String {
    let names = |v: &[taskplan::FactId]| {
        if v.is_empty() {
            return "none".to_string();
        }
        v.iter()
            .map(|&f| t.fact_name(f))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut s = String::new();
    writeln!(
        s,
        "task {} (unit cost: {}, temporal: {})",
        t.name, t.unit_cost, t.temporal
    )
    .unwrap();
    writeln!(s, "facts:").unwrap();
    for (i, f) in t.facts.iter().enumerate() {
        writeln!(s, "  {i}: {f}").unwrap();
    }
    let init: Vec<_> = t.init.facts().collect();
    writeln!(s, "init: {}", names(&init)).unwrap();
    writeln!(s, "goal: {}", names(&t.goal)).unwrap();
    writeln!(s, "static facts used: {}", t.static_facts.len()).unwrap();
    for o in &t.operators {
        writeln!(s, "op ({}) cost {}", o.name, o.cost).unwrap();
        writeln!(s, "  pre: {}", names(&o.pre)).unwrap();
        writeln!(s, "  add: {}", names(&o.add)).unwrap();
        writeln!(s, "  del: {}", names(&o.del)).unwrap();
        for c in &o.cond {
            writeln!(
                s,
                "  when {}: add {} del {}",
                names(&c.cond),
                names(&c.add),
                names(&c.del)
            )
            .unwrap();
        }
        if let Some(tp) = &o.temporal {
            writeln!(s, "  duration {}", tp.duration).unwrap();
            writeln!(
                s,
                "  at start: {} | over all: {} | at end: {}",
                names(&tp.start_pre),
                names(&tp.overall),
                names(&tp.end_pre)
            )
            .unwrap();
            writeln!(
                s,
                "  start effects: add {} del {}",
                names(&tp.start_add),
                names(&tp.start_del)
            )
            .unwrap();
            writeln!(
                s,
                "  end effects: add {} del {}",
                names(&tp.end_add),
                names(&tp.end_del)
            )
            .unwrap();
        }
    }
    s
}

#[test]
fn grounded_adl_task() {
    // typing, a negative precondition (a complement fact), a conditional effect, a constant,
    // action costs and a static predicate evaluated away
    let d = parse_domain(
        "lamps.pddl",
        "(define (domain lamps)
           (:requirements :typing :negative-preconditions :conditional-effects :action-costs)
           (:types lamp room)
           (:constants hall - room)
           (:predicates (on ?l - lamp) (in ?l - lamp ?r - room) (bright ?r - room) (wired ?l - lamp))
           (:functions (total-cost))
           (:action switch-on :parameters (?l - lamp ?r - room)
             :precondition (and (wired ?l) (in ?l ?r) (not (on ?l)))
             :effect (and (on ?l) (when (not (bright ?r)) (bright ?r)) (increase (total-cost) 2)))
           (:action switch-off :parameters (?l - lamp)
             :precondition (on ?l)
             :effect (and (not (on ?l)) (increase (total-cost) 1))))",
    )
    .unwrap();
    let p = parse_problem(
        "lamps-1.pddl",
        "(define (problem lamps-1) (:domain lamps)
           (:objects l1 l2 - lamp kitchen - room)
           (:init (wired l1) (in l1 hall) (in l2 kitchen))
           (:goal (and (bright hall) (not (on l1))))
           (:metric minimize (total-cost)))",
    )
    .unwrap();
    let t = ground(&d, &p, &GroundOptions::default()).unwrap();
    insta::assert_snapshot!(render(&t));
}

#[test]
fn grounded_temporal_task() {
    let (_, _, t) = load("matchcellar/domain.pddl", "matchcellar/problem-one.pddl");
    insta::assert_snapshot!(render(&t));
}

/// Runs the CLI job and drops the timing line.
fn cli(domain: &str, problem: &str, extra: &[&str]) -> (Outcome, String) {
    let mut argv = vec![
        fixture(domain).display().to_string(),
        fixture(problem).display().to_string(),
    ];
    argv.extend(extra.iter().map(|s| s.to_string()));
    let args = PddlArgs::parse(argv).unwrap();
    let mut out = Vec::new();
    let o = run(&args, &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("; parse "))
        .collect();
    (o, kept.join("\n"))
}

#[test]
fn cli_prints_ipc_plans() {
    let (o, text) = cli(
        "gripper/domain.pddl",
        "gripper/task01.pddl",
        &["--search", "astar", "--heuristic", "lmcut", "--validate"],
    );
    assert_eq!(o, Outcome::Solved);
    insta::assert_snapshot!(text);
}

#[test]
fn cli_prints_costs_of_action_cost_plans() {
    let (o, text) = cli(
        "elevators/domain.pddl",
        "elevators/task01.pddl",
        &["--search", "astar", "--heuristic", "lmcut", "--validate"],
    );
    assert_eq!(o, Outcome::Solved);
    insta::assert_snapshot!(text);
}

#[test]
fn cli_prints_timed_plans() {
    let (o, text) = cli(
        "matchcellar/domain.pddl",
        "matchcellar/problem-three.pddl",
        &["--validate"],
    );
    assert_eq!(o, Outcome::Solved);
    insta::assert_snapshot!(text);
}

#[test]
fn cli_json_record_of_a_timed_plan() {
    let (o, text) = cli(
        "matchcellar/domain.pddl",
        "matchcellar/problem-one.pddl",
        &["--validate", "--json"],
    );
    assert_eq!(o, Outcome::Solved);
    let mut v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    v["data"]
        .as_object_mut()
        .unwrap()
        .remove("times")
        .expect("a times field");
    insta::assert_json_snapshot!(v);
}
