//! The dispatch loop (Algorithm 3) against a simulated world that changes mid-plan: plain
//! success, repair of a failed action, repair of a violated filter fact by a relay through
//! another arm, and re-planning.

mod common;
use common::load;
use taskplan::dispatch::*;
use taskplan::pddl::GroundAtom;
use taskplan::plan::Step;
use taskplan::validate::World;

fn atom(p: &str, args: &[&str]) -> GroundAtom {
    GroundAtom {
        pred: p.into(),
        args: args.iter().map(|s| s.to_string()).collect(),
    }
}

fn step(a: &str, args: &[&str]) -> Step {
    Step {
        action: a.into(),
        args: args.iter().map(|s| s.to_string()).collect(),
    }
}

/// The multi-arm relay stand-in: when arm A lost reach of position p, hand the item over to an
/// arm B that reaches p (through a position both reach) and let B do the step.
#[derive(Default)]
struct Relay {
    calls: usize,
    /// Whether the domain has a `handover` action.
    handover: bool,
}

impl Repair for Relay {
    fn repair(&mut self, ctx: &RepairContext<'_>) -> RepairDecision {
        self.calls += 1;
        match &ctx.cause {
            RepairCause::ActionFailed => RepairDecision::Replace(vec![ctx.step.clone()]), // retry once more
            RepairCause::PreconditionFalse(_) => RepairDecision::Replan,
            RepairCause::FilterViolated(_) if !self.handover => RepairDecision::Replan,
            RepairCause::FilterViolated(_) => {
                let (a, item, p) = (&ctx.step.args[0], &ctx.step.args[1], &ctx.step.args[2]);
                let w: &World = ctx.world;
                let reach =
                    |pos: &str, arm: &str| w.contains(&atom("is_pos_reachable", &[pos, arm]));
                let arms: Vec<&str> = w
                    .iter()
                    .filter(|f| f.pred == "arm_is_free")
                    .map(|f| f.args[0].as_str())
                    .collect();
                let positions: Vec<&str> = w
                    .iter()
                    .filter(|f| f.pred == "is_pos_reachable")
                    .map(|f| f.args[0].as_str())
                    .collect();
                for &b in &arms {
                    if b == a || !reach(p, b) {
                        continue;
                    }
                    if let Some(q) = positions.iter().find(|q| reach(q, a) && reach(q, b)) {
                        return RepairDecision::Replace(match ctx.step.action.as_str() {
                            "place" => vec![
                                step("handover", &[a, b, item, q]),
                                step("place", &[b, item, p]),
                            ],
                            _ => vec![
                                step("pick", &[b, item, p]),
                                step("handover", &[b, a, item, q]),
                            ],
                        });
                    }
                }
                RepairDecision::Replan
            }
        }
    }
}

#[test]
fn undisturbed_plan_reaches_the_goal_without_repair() {
    let (d, p, _) = load("grocery/domain.pddl", "grocery/problem-grocery-2.pddl");
    let disp = Dispatcher::new(&d, &p);
    let mut exec = SimExecutor::new(&d, &p).unwrap();
    let mut relay = Relay::default();
    let r = disp.run(&mut exec, &mut relay).unwrap();
    assert_eq!(r.outcome, DispatchOutcome::GoalReached);
    assert_eq!((r.plans, relay.calls), (1, 0));
    let Event::Planned {
        filter,
        steps,
        makespan: None,
    } = &r.log[0]
    else {
        panic!()
    };
    // the filter holds only reachability facts the plan uses
    assert!(!filter.is_empty() && filter.iter().all(|f| f.pred == "is_pos_reachable"));
    assert_eq!(
        r.log
            .iter()
            .filter(|e| matches!(e, Event::Dispatched { success: true, .. }))
            .count(),
        *steps
    );
}

#[test]
fn failed_action_is_repaired_by_retrying() {
    let (d, p, _) = load("grocery/domain.pddl", "grocery/problem-grocery-2.pddl");
    let disp = Dispatcher::new(&d, &p);
    let plan = disp
        .plan_from(&p.init.iter().cloned().collect())
        .unwrap()
        .unwrap()
        .plan;
    let mut exec = SimExecutor::new(&d, &p).unwrap();
    exec.failures.push((plan.steps[2].clone(), 1));
    let mut relay = Relay::default();
    let r = disp.run(&mut exec, &mut relay).unwrap();
    assert_eq!(r.outcome, DispatchOutcome::GoalReached);
    assert_eq!((r.plans, relay.calls), (1, 1));
    assert!(r.log.iter().any(
        |e| matches!(e, Event::Dispatched { success: false, step } if *step == plan.steps[2])
    ));
}

const TWO_ARMS: &str = "(define (problem two-arms) (:domain movo_lrmate-grocery-setup)
  (:objects left_arm right_arm - arm milk tea_box - grocery_item pos-3 pos-free pos-4 - position)
  (:init (arm_is_free left_arm) (arm_is_free right_arm)
         (grocery_item_at_pos pos-3 milk) (pos_is_not_empty pos-3) (pos_is_empty pos-free)
         (grocery_item_at_pos pos-4 tea_box) (pos_is_not_empty pos-4)
         (is_pos_reachable pos-3 left_arm) (is_pos_reachable pos-3 right_arm)
         (is_pos_reachable pos-free left_arm) (is_pos_reachable pos-free right_arm)
         (is_pos_reachable pos-4 left_arm))
  (:goal (and (grocery_item_at_pos pos-free milk) (grocery_item_at_pos pos-3 tea_box))))";

#[test]
fn violated_filter_fact_is_repaired_by_a_relay_through_another_arm() {
    let (d, _, _) = load(
        "grocery/domain-handover.pddl",
        "grocery/problem-grocery-2.pddl",
    );
    let p = taskplan::pddl::parse_problem("two-arms.pddl", TWO_ARMS).unwrap();
    let disp = Dispatcher::new(&d, &p);
    let plan = disp
        .plan_from(&p.init.iter().cloned().collect())
        .unwrap()
        .unwrap()
        .plan;
    // an arm base moves: the arm of some pick/place step loses reach of the step's position
    // while the previous step runs; pick a step where another free arm reaches that position and
    // shares a position with the first arm, so the relay can help
    let mut sim = SimExecutor::new(&d, &p).unwrap();
    let mut world: World = p.init.iter().cloned().collect();
    let mut k = None;
    for (i, s) in plan.steps.iter().enumerate() {
        if i > 0 && (s.action == "pick" || s.action == "place") {
            let (a, pos) = (&s.args[0], &s.args[2]);
            let reach = |q: &str, arm: &str| world.contains(&atom("is_pos_reachable", &[q, arm]));
            let helper = world
                .iter()
                .filter(|f| f.pred == "arm_is_free")
                .map(|f| f.args[0].clone())
                .find(|b| {
                    b != a
                        && reach(pos, b)
                        && world.iter().any(|f| {
                            f.pred == "is_pos_reachable"
                                && reach(&f.args[0], a)
                                && reach(&f.args[0], b)
                                && f.args[0] != *pos
                        })
                });
            if helper.is_some() {
                k = Some(i);
                break;
            }
        }
        world = sim.execute(s, &world).world;
    }
    let k = k.expect("the plan has a repairable step");
    let lost = atom(
        "is_pos_reachable",
        &[&plan.steps[k].args[2], &plan.steps[k].args[0]],
    );
    let mut exec = SimExecutor::new(&d, &p).unwrap();
    exec.changes.push((k, vec![lost.clone()], vec![]));
    let mut relay = Relay {
        calls: 0,
        handover: true,
    };
    let r = disp.run(&mut exec, &mut relay).unwrap();
    assert_eq!(r.outcome, DispatchOutcome::GoalReached, "{:#?}", r.log);
    assert_eq!(r.plans, 1, "repaired without re-planning: {:#?}", r.log);
    assert!(r.log.iter().any(|e| matches!(e, Event::Repaired { cause: RepairCause::FilterViolated(v), decision: RepairDecision::Replace(_), .. } if v == &vec![lost.clone()])));
    assert!(!r.world.contains(&lost));
    assert!(r.log.iter().any(
        |e| matches!(e, Event::Dispatched { step, success: true } if step.action == "handover")
    ));
}

#[test]
fn unrepairable_change_leads_to_a_replan() {
    let (d, p, _) = load("grocery/domain.pddl", "grocery/problem-grocery-2.pddl");
    let disp = Dispatcher::new(&d, &p);
    // pick/place only: the relay hook cannot hand over, so it asks for a re-plan
    let plan = disp
        .plan_from(&p.init.iter().cloned().collect())
        .unwrap()
        .unwrap()
        .plan;
    let k = 1 + plan.steps[1..]
        .iter()
        .position(|s| s.args[2] == "pos-3" && (s.args[0] == "left_arm" || s.args[0] == "right_arm"))
        .unwrap();
    let lost = atom("is_pos_reachable", &["pos-3", &plan.steps[k].args[0]]);
    let mut exec = SimExecutor::new(&d, &p).unwrap();
    exec.changes.push((k, vec![lost.clone()], vec![]));
    let mut relay = Relay::default();
    let r = disp.run(&mut exec, &mut relay).unwrap();
    assert_eq!(r.outcome, DispatchOutcome::GoalReached, "{:#?}", r.log);
    assert_eq!(r.plans, 2);
    assert!(r.log.iter().any(|e| matches!(
        e,
        Event::Repaired {
            decision: RepairDecision::Replan,
            ..
        }
    )));
    assert!(!r.world.contains(&lost));
}

#[test]
fn a_moved_item_invalidates_the_plan_and_replanning_recovers() {
    let (d, p, _) = load("grocery/domain.pddl", "grocery/problem-grocery-2.pddl");
    let disp = Dispatcher::new(&d, &p);
    let plan = disp
        .plan_from(&p.init.iter().cloned().collect())
        .unwrap()
        .unwrap()
        .plan;
    // just before milk is picked at pos-4, someone puts it on pos-free
    let k = plan
        .steps
        .iter()
        .position(|s| s.action == "pick" && s.args[1] == "milk" && s.args[2] == "pos-4")
        .unwrap();
    assert!(k > 0, "{plan}");
    let mut exec = SimExecutor::new(&d, &p).unwrap();
    exec.changes.push((
        k,
        vec![
            atom("grocery_item_at_pos", &["pos-4", "milk"]),
            atom("pos_is_not_empty", &["pos-4"]),
            atom("pos_is_empty", &["pos-free"]),
        ],
        vec![
            atom("grocery_item_at_pos", &["pos-free", "milk"]),
            atom("pos_is_empty", &["pos-4"]),
            atom("pos_is_not_empty", &["pos-free"]),
        ],
    ));
    let r = disp.run(&mut exec, &mut AlwaysReplan).unwrap();
    assert_eq!(r.outcome, DispatchOutcome::GoalReached, "{:#?}", r.log);
    assert_eq!(r.plans, 2);
    assert!(r.log.iter().any(|e| matches!(e, Event::Invalidated { step, reason } if *step == plan.steps[k] && reason.contains("precondition not satisfied"))), "{:#?}", r.log);
    assert!(
        r.world
            .contains(&atom("grocery_item_at_pos", &["pos-3", "milk"]))
    );
}

#[test]
fn unreachable_goal_after_a_change_is_reported() {
    let (d, p, _) = load("grocery/domain.pddl", "grocery/problem-grocery-2.pddl");
    let disp = Dispatcher::new(&d, &p);
    let mut exec = SimExecutor::new(&d, &p).unwrap();
    // pos-3 becomes unreachable for both MOVO arms: milk can never get there
    exec.changes.push((
        1,
        vec![
            atom("is_pos_reachable", &["pos-3", "left_arm"]),
            atom("is_pos_reachable", &["pos-3", "right_arm"]),
        ],
        vec![],
    ));
    let r = disp.run(&mut exec, &mut AlwaysReplan).unwrap();
    assert!(
        matches!(r.outcome, DispatchOutcome::Unsolvable(_)),
        "{:?}",
        r.outcome
    );
}

/// A hook that keeps retrying whatever fails.
struct Retry;

impl Repair for Retry {
    fn repair(&mut self, ctx: &RepairContext<'_>) -> RepairDecision {
        RepairDecision::Replace(vec![ctx.step.clone()])
    }
}

#[test]
fn endless_retries_are_cut_off() {
    let (d, p, _) = load("grocery/domain.pddl", "grocery/problem-grocery-2.pddl");
    let mut disp = Dispatcher::new(&d, &p);
    disp.max_repairs = 5;
    let plan = disp
        .plan_from(&p.init.iter().cloned().collect())
        .unwrap()
        .unwrap()
        .plan;
    let mut exec = SimExecutor::new(&d, &p).unwrap();
    exec.failures.push((plan.steps[0].clone(), usize::MAX));
    let r = disp.run(&mut exec, &mut Retry).unwrap();
    assert_eq!(r.outcome, DispatchOutcome::TooManyRepairs);
    assert_eq!(
        r.log
            .iter()
            .filter(|e| matches!(e, Event::Dispatched { success: false, .. }))
            .count(),
        6
    );
}

#[test]
fn a_temporal_plan_is_dispatched_with_its_improved_schedule() {
    // the kitchen's single boiler bounds the makespan below by 31 (tests/kitchen.rs)
    let (d, p, _) = load("kitchen/domain.pddl", "kitchen/problem-two-orders.pddl");
    let disp = Dispatcher::new(&d, &p);
    let planned = disp
        .plan_from(&p.init.iter().cloned().collect())
        .unwrap()
        .unwrap();
    let m = planned.makespan.expect("a temporal domain has a schedule");
    assert!((31.0..31.1).contains(&m), "makespan {m}");
    // the dispatch order is sequentially valid
    assert!(
        taskplan::validate::validate(&d, &p, &planned.plan)
            .unwrap()
            .is_valid()
    );
    let mut exec = SimExecutor::new(&d, &p).unwrap();
    let r = disp.run(&mut exec, &mut AlwaysReplan).unwrap();
    assert_eq!(r.outcome, DispatchOutcome::GoalReached);
    assert!(matches!(r.log[0], Event::Planned { makespan: Some(x), .. } if x == m));
}

/// A hook that, when a place step fails, re-plans from the world without the reach fact of
/// the step's arm and position (what a geometric executor learns from such a failure).
struct Unlearn(usize);

impl Repair for Unlearn {
    fn repair(&mut self, ctx: &RepairContext<'_>) -> RepairDecision {
        self.0 += 1;
        let s = ctx.step;
        let mut w = ctx.world.clone();
        w.remove(&GroundAtom {
            pred: "is_pos_reachable".into(),
            args: vec![s.args[2].clone(), s.args[0].clone()],
        });
        RepairDecision::ReplanFrom(w)
    }
}

#[test]
fn a_replan_from_a_corrected_world_avoids_the_disproved_fact() {
    let (d, p, _) = load("grocery/domain.pddl", "grocery/problem-grocery-2.pddl");
    let disp = Dispatcher::new(&d, &p);
    let plan = disp
        .plan_from(&p.init.iter().cloned().collect())
        .unwrap()
        .unwrap()
        .plan;
    // a MOVO arm's first place on pos-free2 (the position all four arms share) always fails;
    // the other MOVO arm, or pos-free, can still take the item on
    let bad = plan
        .steps
        .iter()
        .find(|s| s.action == "place" && s.args[2] == "pos-free2" && s.args[0].ends_with("_arm"))
        .expect("grocery-2 relays through pos-free2")
        .clone();
    let mut exec = SimExecutor::new(&d, &p).unwrap();
    exec.failures.push((bad.clone(), usize::MAX));
    let mut hook = Unlearn(0);
    let r = disp.run(&mut exec, &mut hook).unwrap();
    assert_eq!(r.outcome, DispatchOutcome::GoalReached, "{:?}", r.log);
    assert_eq!((hook.0, r.plans), (1, 2));
    // the failing step ran once; the second plan never asked for it again
    let tries = r
        .log
        .iter()
        .filter(|e| matches!(e, Event::Dispatched { step, .. } if *step == bad))
        .count();
    assert_eq!(tries, 1);
    // without the correction the same failure comes back until the repairs run out
    let mut exec = SimExecutor::new(&d, &p).unwrap();
    exec.failures.push((bad.clone(), usize::MAX));
    let r = disp.run(&mut exec, &mut AlwaysReplan).unwrap();
    assert_ne!(r.outcome, DispatchOutcome::GoalReached);
}
