//! Durative problems that *require* concurrency (a match-cellar-like domain written for these
//! tests, `tests/fixtures/matchcellar/`, and unified-planning's matchcellar test problem): the compressed sequential task has no plan, the
//! snap-action planner finds timed plans, the independent timed-plan validator accepts them
//! and rejects broken variants (an `over all` condition violated, a wrong duration, one hand
//! used twice at once, a goal not reached).

mod common;
use common::load;
use taskplan::registry::{self, SearchOptions};
use taskplan::search::{Limits, SearchOutcome, SearchStats};
use taskplan::temporal::{
    Schedule, ScheduleOptions, TemporalOutcome, plan_concurrent, requires_concurrency,
    validate_schedule,
};
use taskplan::validate::Verdict;

fn solve(problem: &str) -> (taskplan::pddl::Domain, taskplan::pddl::Problem, Schedule) {
    let (d, p, t) = load("matchcellar/domain.pddl", problem);
    assert!(t.temporal && requires_concurrency(&t));
    let opts = ScheduleOptions::for_task(&t);
    let mut st = SearchStats::default();
    let TemporalOutcome::Solved(sch) =
        plan_concurrent(&t, &opts, &Limits::default(), &mut st).unwrap()
    else {
        panic!("{problem}: no timed plan")
    };
    let v = validate_schedule(&d, &p, &sch, opts.epsilon).unwrap();
    assert!(v.is_valid(), "{problem}: {v}\n{sch}");
    (d, p, sch)
}

fn invalid_reason(v: Verdict) -> String {
    match v {
        Verdict::Invalid { reason, .. } => reason,
        Verdict::Valid { .. } => panic!("a broken timed plan was accepted"),
    }
}

#[test]
fn compressed_task_has_no_sequential_plan() {
    let (_, _, t) = load("matchcellar/domain.pddl", "matchcellar/problem-one.pddl");
    let mut h = registry::heuristic("hff", &t).unwrap();
    let out = registry::search("lazy-gbfs", &SearchOptions::default())
        .unwrap()
        .search(
            &t,
            h.as_mut(),
            &Limits::default(),
            &mut SearchStats::default(),
        );
    assert!(matches!(out, SearchOutcome::Unsolvable(_)), "{out:?}");
}

#[test]
fn one_fuse_is_mended_while_the_match_burns() {
    let (_, _, sch) = solve("matchcellar/problem-one.pddl");
    assert_eq!(sch.steps.len(), 2);
    let light = &sch.steps[0];
    let mend = &sch.steps[1];
    assert_eq!(light.step.action, "light-match");
    assert_eq!(mend.step.action, "mend-fuse");
    // the mend lies inside the burning interval, epsilon after the light
    assert!(mend.start >= light.start + 0.001 - 1e-9);
    assert!(mend.start + mend.duration < light.start + light.duration);
    assert!((sch.makespan - 8.0).abs() < 1e-9, "{sch}");
}

#[test]
fn three_fuses_with_one_hand_light_each_match_just_in_time() {
    let (_, _, sch) = solve("matchcellar/problem-three.pddl");
    assert_eq!(sch.steps.len(), 6);
    // one hand: the three mends (5 s) follow each other epsilon apart; the last match must
    // burn past the last mend's end: 3 * 5 + 2 separations + one more epsilon to its end
    // after the first mend starts at 0.001
    assert!((sch.makespan - 15.004).abs() < 1e-9, "{sch}");
}

#[test]
fn two_hands_mend_in_pairs_under_one_match() {
    let (_, _, sch) = solve("matchcellar/problem-two-hands.pddl");
    let mends: Vec<_> = sch
        .steps
        .iter()
        .filter(|s| s.step.action == "mend-fuse")
        .collect();
    assert_eq!(mends.len(), 4);
    // some two mends run at the same time (the two hands)
    assert!(mends.iter().enumerate().any(|(i, a)| {
        mends[i + 1..]
            .iter()
            .any(|b| (a.start - b.start).abs() < 1e-9)
    }));
    // two rounds of mends: 0.001 + 5 + 0.001 + 5, and the second match burns past them
    assert!((sch.makespan - 10.003).abs() < 1e-9, "{sch}");
}

#[test]
fn the_validator_rejects_broken_timed_plans() {
    let (d, p, good) = solve("matchcellar/problem-three.pddl");
    let eps = 0.001;
    let light = good
        .steps
        .iter()
        .position(|s| s.step.action == "light-match" && s.step.args == ["m1"])
        .unwrap();
    let mut late = good.clone();
    late.steps[light].start += 0.5; // the mend now starts before the match is lit
    let r = invalid_reason(validate_schedule(&d, &p, &late, eps).unwrap());
    assert!(r.contains("light"), "{r}");
    // a duration the domain does not allow
    let mut dur = good.clone();
    dur.steps[0].duration = 7.0;
    let r = invalid_reason(validate_schedule(&d, &p, &dur, eps).unwrap());
    assert!(r.contains("duration"), "{r}");
    // two mends at once with one hand
    let mut hand = good.clone();
    let mends: Vec<usize> = (0..hand.steps.len())
        .filter(|&i| hand.steps[i].step.action == "mend-fuse")
        .collect();
    hand.steps[mends[1]].start = hand.steps[mends[0]].start;
    let r = invalid_reason(validate_schedule(&d, &p, &hand, eps).unwrap());
    assert!(r.contains("free") || r.contains("interfere"), "{r}");
    // a step left out: the goal is not reached
    let mut short = good.clone();
    short
        .steps
        .retain(|s| s.step.args.first().map(String::as_str) != Some("f3"));
    let r = invalid_reason(validate_schedule(&d, &p, &short, eps).unwrap());
    assert!(r.contains("goal"), "{r}");
}

#[test]
fn unified_planning_matchcellar_with_bounded_durations() {
    // the IPC-style matchcellar of unified-planning's test data writes a fixed duration as
    // `(and (>= ?duration 4) (<= ?duration 4))`
    let (d, p, t) = load("matchcellar-up/domain.pddl", "matchcellar-up/problem.pddl");
    assert!(requires_concurrency(&t));
    let opts = ScheduleOptions::for_task(&t);
    let TemporalOutcome::Solved(sch) =
        plan_concurrent(&t, &opts, &Limits::default(), &mut SearchStats::default()).unwrap()
    else {
        panic!("no timed plan")
    };
    let v = validate_schedule(&d, &p, &sch, opts.epsilon).unwrap();
    assert!(v.is_valid(), "{v}\n{sch}");
    // three sequential 4 s mends (one hand), the last match burning past the last one
    assert!((sch.makespan - 12.004).abs() < 1e-9, "{sch}");
}

#[test]
fn the_snap_planner_also_solves_the_kitchen() {
    // the kitchen needs no concurrency (the compression path gets 31.008 there, see
    // tests/kitchen.rs); the snap planner must still give a valid timed plan
    let (d, p, t) = load("kitchen/domain.pddl", "kitchen/problem-two-orders.pddl");
    assert!(!requires_concurrency(&t));
    let opts = ScheduleOptions::for_task(&t);
    let TemporalOutcome::Solved(sch) =
        plan_concurrent(&t, &opts, &Limits::default(), &mut SearchStats::default()).unwrap()
    else {
        panic!("kitchen: no timed plan")
    };
    let v = validate_schedule(&d, &p, &sch, opts.epsilon).unwrap();
    assert!(v.is_valid(), "{v}\n{sch}");
    assert_eq!(sch.steps.len(), 16);
    println!("kitchen by the snap planner: makespan {}", sch.makespan);
    assert!(
        sch.makespan >= 31.0,
        "below the single-boiler lower bound: {sch}"
    );
}

#[test]
fn relay_pddl_falls_back_to_the_snap_planner_when_compression_has_no_plan() {
    let (_, _, t) = load("valve/domain.pddl", "valve/problem.pddl");
    assert!(!requires_concurrency(&t));
    let args = taskplan::cli::PddlArgs::parse([
        common::fixture("valve/domain.pddl").display().to_string(),
        common::fixture("valve/problem.pddl").display().to_string(),
        "--validate".to_string(),
    ])
    .unwrap();
    let mut out = Vec::new();
    let o = taskplan::cli::run(&args, &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    assert_eq!(o, taskplan::cli::Outcome::Solved, "{text}");
    assert!(text.contains("0.000: (open-valve) [10.000]"), "{text}");
    assert!(text.contains("0.001: (fill-tank) [4.000]"), "{text}");
    assert!(text.contains("; makespan = 10.000"), "{text}");
    assert!(text.contains("; schedule validated"), "{text}");
}

#[test]
fn every_small_match_cellar_gets_a_valid_timed_plan() {
    // 1-4 fuses, 1-2 hands, as many matches as fuses: always solvable; every timed plan must
    // pass the validator, mend each fuse once, and respect the one-hand-one-mend bound
    let (d, _) = taskplan::cli::load(
        &common::fixture("matchcellar/domain.pddl"),
        &common::fixture("matchcellar/problem-one.pddl"),
    )
    .unwrap();
    for fuses in 1..=4usize {
        for hands in 1..=2usize {
            let objs = |p: &str, n: usize| (1..=n).map(|i| format!("{p}{i}")).collect::<Vec<_>>();
            let (ms, fs, hs) = (objs("m", fuses), objs("f", fuses), objs("h", hands));
            let text = format!(
                "(define (problem g) (:domain match-cellar) (:objects {} - match {} - fuse {} - hand)
                   (:init {} {}) (:goal (and {})))",
                ms.join(" "),
                fs.join(" "),
                hs.join(" "),
                ms.iter().map(|m| format!("(unused {m})")).collect::<String>(),
                hs.iter().map(|h| format!("(free {h})")).collect::<String>(),
                fs.iter().map(|f| format!("(mended {f})")).collect::<String>(),
            );
            let p = taskplan::pddl::parse_problem("g.pddl", &text).unwrap();
            let t = taskplan::ground::ground(&d, &p, &Default::default()).unwrap();
            let opts = ScheduleOptions::for_task(&t);
            let TemporalOutcome::Solved(sch) =
                plan_concurrent(&t, &opts, &Limits::default(), &mut SearchStats::default())
                    .unwrap()
            else {
                panic!("{fuses} fuses, {hands} hands: no timed plan")
            };
            let v = validate_schedule(&d, &p, &sch, opts.epsilon).unwrap();
            assert!(v.is_valid(), "{fuses} fuses, {hands} hands: {v}\n{sch}");
            let mends = sch
                .steps
                .iter()
                .filter(|s| s.step.action == "mend-fuse")
                .count();
            assert_eq!(mends, fuses, "{sch}");
            println!("{fuses} fuses, {hands} hands: makespan {:.3}", sch.makespan);
            // rounds of at most `hands` mends of 5 s each, and a burning match past the last
            let rounds = fuses.div_ceil(hands) as f64;
            assert!(sch.makespan >= 5.0 * rounds, "{sch}");
        }
    }
}

#[test]
fn the_snap_planner_needs_a_positive_epsilon() {
    let (_, _, t) = load("matchcellar/domain.pddl", "matchcellar/problem-one.pddl");
    let mut opts = ScheduleOptions::for_task(&t);
    opts.epsilon = 0.0;
    let e = plan_concurrent(&t, &opts, &Limits::default(), &mut SearchStats::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("epsilon"), "{e}");
}

#[test]
fn the_snap_planner_is_deterministic() {
    let (_, _, a) = solve("matchcellar/problem-two-hands.pddl");
    let (_, _, b) = solve("matchcellar/problem-two-hands.pddl");
    assert_eq!(a, b);
}
