//! The dispatch loop of the thesis's Algorithm 3 (ROSPlan-style): plan; build the *filter* (the
//! static facts of the problem that the plan's preconditions use); dispatch the actions one at
//! a time to an [`Executor`]; take the world from the executor's report after each action; when
//! an action fails or a filter fact becomes false, ask the [`Repair`] hook, which either supplies
//! replacement steps for the affected action (the multi-arm relay plugs in here) or asks for a
//! re-plan from the current world, or says it brought the step's effects about itself. A step
//! whose precondition no longer holds (the world changed) goes to the hook too; when the hook
//! answers with a re-plan, it is logged as [`Event::Invalidated`]. Before every step the
//! executor may report a changed world ([`Executor::observe`]: someone else moved things).

use crate::error::Error;
use crate::ground::{GroundOptions, ground};
use crate::pddl::{Domain, GroundAtom, Problem};
use crate::plan::{Plan, Step};
use crate::registry::{self, SearchOptions};
use crate::search::{Limits, SearchOutcome, SearchStats};
use crate::validate::{Evaluator, World, initial_world};
use std::collections::{BTreeSet, VecDeque};
use std::time::Duration;

/// What the executor saw after running one action.
#[derive(Debug, Clone, PartialEq)]
pub struct ExecReport {
    /// Whether the action succeeded.
    pub success: bool,
    /// The world as observed after the action (static facts included).
    pub world: World,
}

/// Runs actions in the (real or simulated) world.
pub trait Executor {
    /// Executes `step` starting from `world` and reports the outcome.
    fn execute(&mut self, step: &Step, world: &World) -> ExecReport;

    /// The world as observed right before `next` is dispatched (`remaining`: the steps after
    /// it), when it changed since the last report (someone else moved things); `None`:
    /// unchanged. Called before every step, before its filter facts and its precondition are
    /// checked.
    fn observe(&mut self, next: &Step, remaining: &[Step], world: &World) -> Option<World> {
        let _ = (next, remaining, world);
        None
    }
}

/// Why the repair hook is called.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RepairCause {
    /// The executor reported failure of the step.
    ActionFailed,
    /// These filter facts became false; the step needs some of them.
    FilterViolated(Vec<GroundAtom>),
    /// The step's precondition does not hold in the observed world (the reason); the hook
    /// may achieve the step's effects another way, or re-plan.
    PreconditionFalse(String),
}

/// What the dispatcher is asked to repair.
#[derive(Debug)]
pub struct RepairContext<'a> {
    /// The step that failed or is about to run without its filter facts.
    pub step: &'a Step,
    /// Why.
    pub cause: RepairCause,
    /// The current world.
    pub world: &'a World,
    /// Steps after `step` in the current plan.
    pub remaining: &'a [Step],
}

/// The repair hook's answer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RepairDecision {
    /// Run these steps instead of the affected step, then continue with the plan.
    Replace(Vec<Step>),
    /// Re-plan from the current world.
    Replan,
    /// Re-plan from this world instead: the hook learned something about the current one
    /// (e.g. a fact the world claimed that the step's failure disproved).
    ReplanFrom(World),
    /// The hook brought about the step's effects itself (e.g. an arm relay); this is the
    /// world after it. The plan goes on with the next step.
    Achieved(World),
    /// Stop: nothing more can be done (the reason), e.g. the same step failed again in the
    /// same world and a re-plan would only repeat it.
    Abort(String),
}

/// A repair hook.
pub trait Repair {
    /// Decides how to go on.
    fn repair(&mut self, ctx: &RepairContext<'_>) -> RepairDecision;
}

/// A hook that always re-plans.
#[derive(Debug, Clone, Copy, Default)]
pub struct AlwaysReplan;

impl Repair for AlwaysReplan {
    fn repair(&mut self, _: &RepairContext<'_>) -> RepairDecision {
        RepairDecision::Replan
    }
}

/// One entry of the dispatch log.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// A plan of this many steps was made, with this filter.
    Planned {
        /// Plan length.
        steps: usize,
        /// Filter facts.
        filter: Vec<GroundAtom>,
        /// The makespan of the plan's temporal schedule ([`crate::temporal::improve`]) when
        /// the domain is temporal.
        makespan: Option<f64>,
    },
    /// A step was dispatched; `success` as reported.
    Dispatched {
        /// The step.
        step: Step,
        /// Reported success.
        success: bool,
    },
    /// The repair hook was called and answered.
    Repaired {
        /// The affected step.
        step: Step,
        /// Why.
        cause: RepairCause,
        /// The answer.
        decision: RepairDecision,
    },
    /// The next step's precondition does not hold in the observed world.
    Invalidated {
        /// The step.
        step: Step,
        /// Why.
        reason: String,
    },
}

/// How the loop ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DispatchOutcome {
    /// The goal holds in the world.
    GoalReached,
    /// Re-planning found the goal unreachable from the current world.
    Unsolvable(String),
    /// The planner ran out of time or memory.
    OutOfTime,
    /// More re-plans than allowed were needed.
    TooManyReplans,
    /// More repairs than allowed were needed (e.g. a hook that keeps retrying a failing step).
    TooManyRepairs,
    /// The repair hook stopped the run (its reason).
    Aborted(String),
}

/// Result of [`Dispatcher::run`].
#[derive(Debug, Clone)]
pub struct DispatchResult {
    /// Outcome.
    pub outcome: DispatchOutcome,
    /// What happened, in order.
    pub log: Vec<Event>,
    /// The final world.
    pub world: World,
    /// Number of plans made (1 + re-plans).
    pub plans: usize,
}

/// The dispatch loop's configuration.
#[derive(Debug, Clone)]
pub struct Dispatcher<'a> {
    /// Domain.
    pub domain: &'a Domain,
    /// Problem (its `:init` is the starting world).
    pub problem: &'a Problem,
    /// Search name.
    pub search: String,
    /// Heuristic name.
    pub heuristic: String,
    /// Time limit per planner call.
    pub time_limit: Option<Duration>,
    /// Largest number of re-plans.
    pub max_replans: usize,
    /// Largest number of repair-hook calls over the whole run.
    pub max_repairs: usize,
}

/// A plan from [`Dispatcher::plan_from`].
#[derive(Debug, Clone)]
pub struct Planned {
    /// The steps, in dispatch order.
    pub plan: Plan,
    /// The filter: the static facts the plan's preconditions use.
    pub filter: BTreeSet<GroundAtom>,
    /// For a temporal domain, the makespan of the plan's schedule: the search's plan with its
    /// resource objects reassigned by [`crate::temporal::improve`] where that shortens it.
    pub makespan: Option<f64>,
}

impl<'a> Dispatcher<'a> {
    /// A dispatcher with FF's configuration (`ehc` + `hff`), at most 10 re-plans and 100 repairs.
    pub fn new(domain: &'a Domain, problem: &'a Problem) -> Self {
        Dispatcher {
            domain,
            problem,
            search: "ehc".into(),
            heuristic: "hff".into(),
            time_limit: None,
            max_replans: 10,
            max_repairs: 100,
        }
    }

    /// Plans from `world`: the plan and its filter, or the outcome that stops the loop. In a
    /// temporal domain the plan is rescheduled ([`crate::temporal::improve`]) and dispatched
    /// in its sequential order, which the schedule keeps for interfering steps.
    pub fn plan_from(&self, world: &World) -> Result<Result<Planned, DispatchOutcome>, Error> {
        let mut p = self.problem.clone();
        p.init = world.iter().cloned().collect();
        let task = ground(self.domain, &p, &GroundOptions::default())?;
        let mut h = registry::heuristic(&self.heuristic, &task)?;
        let mut s = registry::search(&self.search, &SearchOptions::default())?;
        let limits = self.time_limit.map(Limits::with_time).unwrap_or_default();
        match s.search(&task, h.as_mut(), &limits, &mut SearchStats::default()) {
            SearchOutcome::Solved(ops) => {
                let (ops, makespan) = if task.temporal {
                    let opts = crate::temporal::ScheduleOptions::for_task(&task);
                    let (ops, sch) = crate::temporal::improve(&task, &ops, &opts, 10);
                    (ops, Some(sch.makespan))
                } else {
                    (ops, None)
                };
                let filter = ops
                    .iter()
                    .flat_map(|&o| {
                        task.operators[o]
                            .static_pre
                            .iter()
                            .map(|&i| task.static_facts[i as usize].clone())
                    })
                    .collect();
                Ok(Ok(Planned {
                    plan: Plan::from_ops(&task, &ops),
                    filter,
                    makespan,
                }))
            }
            SearchOutcome::Unsolvable(r) => Ok(Err(DispatchOutcome::Unsolvable(r))),
            SearchOutcome::OutOfTime | SearchOutcome::OutOfMemory => {
                Ok(Err(DispatchOutcome::OutOfTime))
            }
        }
    }

    /// Runs the loop to the goal (or until it cannot go on).
    pub fn run(
        &self,
        exec: &mut dyn Executor,
        repair: &mut dyn Repair,
    ) -> Result<DispatchResult, Error> {
        let ev = Evaluator::new(self.domain, self.problem)?;
        let mut world = initial_world(self.problem);
        let mut log = Vec::new();
        let mut plans = 0usize;
        let mut repairs = 0usize;
        let res = |outcome, log, world, plans| {
            Ok(DispatchResult {
                outcome,
                log,
                world,
                plans,
            })
        };
        'replan: loop {
            if plans > self.max_replans {
                return res(DispatchOutcome::TooManyReplans, log, world, plans);
            }
            plans += 1;
            let Planned {
                plan,
                filter,
                makespan,
            } = match self.plan_from(&world)? {
                Ok(x) => x,
                Err(o) => return res(o, log, world, plans),
            };
            log.push(Event::Planned {
                steps: plan.len(),
                filter: filter.iter().cloned().collect(),
                makespan,
            });
            let mut queue: VecDeque<Step> = plan.steps.into();
            while let Some(step) = queue.pop_front() {
                let rest: Vec<Step> = queue.iter().cloned().collect();
                if let Some(w) = exec.observe(&step, &rest, &world) {
                    world = w;
                }
                // filter facts this step needs that are false now
                let needed = self.static_needs(&ev, &step, &filter);
                let violated: Vec<GroundAtom> =
                    needed.into_iter().filter(|f| !world.contains(f)).collect();
                if !violated.is_empty() {
                    repairs += 1;
                    if repairs > self.max_repairs {
                        return res(DispatchOutcome::TooManyRepairs, log, world, plans);
                    }
                    let rest: Vec<Step> = queue.iter().cloned().collect();
                    let cause = RepairCause::FilterViolated(violated);
                    let d = repair.repair(&RepairContext {
                        step: &step,
                        cause: cause.clone(),
                        world: &world,
                        remaining: &rest,
                    });
                    log.push(Event::Repaired {
                        step: step.clone(),
                        cause,
                        decision: d.clone(),
                    });
                    match d {
                        RepairDecision::Replace(steps) => {
                            for s in steps.into_iter().rev() {
                                queue.push_front(s);
                            }
                            continue;
                        }
                        RepairDecision::Achieved(w) => {
                            world = w;
                            continue;
                        }
                        RepairDecision::Abort(r) => {
                            return res(DispatchOutcome::Aborted(r), log, world, plans);
                        }
                        RepairDecision::Replan => continue 'replan,
                        RepairDecision::ReplanFrom(w) => {
                            world = w;
                            continue 'replan;
                        }
                    }
                }
                let mut probe = world.clone();
                if let Err(reason) = ev.step(&step, &mut probe, false) {
                    repairs += 1;
                    if repairs > self.max_repairs {
                        return res(DispatchOutcome::TooManyRepairs, log, world, plans);
                    }
                    let rest: Vec<Step> = queue.iter().cloned().collect();
                    let cause = RepairCause::PreconditionFalse(reason.clone());
                    let d = repair.repair(&RepairContext {
                        step: &step,
                        cause: cause.clone(),
                        world: &world,
                        remaining: &rest,
                    });
                    match d {
                        RepairDecision::Replan => {
                            log.push(Event::Invalidated {
                                step: step.clone(),
                                reason,
                            });
                            continue 'replan;
                        }
                        RepairDecision::ReplanFrom(w) => {
                            log.push(Event::Invalidated {
                                step: step.clone(),
                                reason,
                            });
                            world = w;
                            continue 'replan;
                        }
                        RepairDecision::Replace(steps) => {
                            log.push(Event::Repaired {
                                step: step.clone(),
                                cause,
                                decision: RepairDecision::Replace(steps.clone()),
                            });
                            for s in steps.into_iter().rev() {
                                queue.push_front(s);
                            }
                            continue;
                        }
                        RepairDecision::Achieved(w) => {
                            log.push(Event::Repaired {
                                step: step.clone(),
                                cause,
                                decision: RepairDecision::Achieved(w.clone()),
                            });
                            world = w;
                            continue;
                        }
                        RepairDecision::Abort(r) => {
                            log.push(Event::Repaired {
                                step: step.clone(),
                                cause,
                                decision: RepairDecision::Abort(r.clone()),
                            });
                            return res(DispatchOutcome::Aborted(r), log, world, plans);
                        }
                    }
                }
                let rep = exec.execute(&step, &world);
                log.push(Event::Dispatched {
                    step: step.clone(),
                    success: rep.success,
                });
                world = rep.world;
                if !rep.success {
                    repairs += 1;
                    if repairs > self.max_repairs {
                        return res(DispatchOutcome::TooManyRepairs, log, world, plans);
                    }
                    let rest: Vec<Step> = queue.iter().cloned().collect();
                    let d = repair.repair(&RepairContext {
                        step: &step,
                        cause: RepairCause::ActionFailed,
                        world: &world,
                        remaining: &rest,
                    });
                    log.push(Event::Repaired {
                        step: step.clone(),
                        cause: RepairCause::ActionFailed,
                        decision: d.clone(),
                    });
                    match d {
                        RepairDecision::Replace(steps) => {
                            for s in steps.into_iter().rev() {
                                queue.push_front(s);
                            }
                        }
                        RepairDecision::Achieved(w) => world = w,
                        RepairDecision::Abort(r) => {
                            return res(DispatchOutcome::Aborted(r), log, world, plans);
                        }
                        RepairDecision::Replan => continue 'replan,
                        RepairDecision::ReplanFrom(w) => {
                            world = w;
                            continue 'replan;
                        }
                    }
                }
            }
            if ev
                .why_not(&self.problem.goal, &world, &mut Vec::new(), true)
                .is_none()
            {
                return res(DispatchOutcome::GoalReached, log, world, plans);
            }
        }
    }

    /// The filter facts the precondition of `step` mentions.
    fn static_needs(
        &self,
        ev: &Evaluator<'_>,
        step: &Step,
        filter: &BTreeSet<GroundAtom>,
    ) -> Vec<GroundAtom> {
        // Evaluate the precondition in a world made only of the filter: the atoms it reads that are
        // in the filter are exactly the filter facts it needs.
        let Some(a) = self.domain.actions.iter().find(|a| a.name == step.action) else {
            return Vec::new();
        };
        let Ok(env) = ev.bind(&a.params, step) else {
            return Vec::new();
        };
        let mut atoms = Vec::new();
        collect_atoms(&a.pre, &env, &mut atoms);
        atoms.into_iter().filter(|x| filter.contains(x)).collect()
    }
}

fn collect_atoms(f: &crate::pddl::Formula, env: &[(String, String)], out: &mut Vec<GroundAtom>) {
    use crate::pddl::{Formula, Term};
    match f {
        Formula::Atom(a) => {
            let args: Option<Vec<String>> = a
                .args
                .iter()
                .map(|t| match t {
                    Term::Const(c) => Some(c.clone()),
                    Term::Var(v) => env.iter().find(|(n, _)| n == v).map(|(_, o)| o.clone()),
                })
                .collect();
            if let Some(args) = args {
                out.push(GroundAtom {
                    pred: a.pred.clone(),
                    args,
                });
            }
        }
        Formula::And(v) | Formula::Or(v) => v.iter().for_each(|x| collect_atoms(x, env, out)),
        Formula::Not(x) => collect_atoms(x, env, out),
        Formula::Imply(a, b) => {
            collect_atoms(a, env, out);
            collect_atoms(b, env, out);
        }
        Formula::Exists(_, b) | Formula::Forall(_, b) => collect_atoms(b, env, out),
        _ => {}
    }
}

/// An executor that simulates the domain's semantics, for tests and dry runs: each step's
/// effects are applied to the world with the lifted semantics. Scripted disturbances model a
/// changing world: after the `n`-th dispatched step, facts are removed/added; a step can be made
/// to fail (world unchanged) a number of times.
#[derive(Debug, Clone)]
pub struct SimExecutor<'a> {
    ev: Evaluator<'a>,
    /// Number of steps dispatched so far.
    pub dispatched: usize,
    /// `(n, remove, add)`: after the n-th dispatched step (1-based), apply this change.
    pub changes: Vec<(usize, Vec<GroundAtom>, Vec<GroundAtom>)>,
    /// `(step, times)`: the step fails this many times before it succeeds.
    pub failures: Vec<(Step, usize)>,
}

impl<'a> SimExecutor<'a> {
    /// A simulator for `domain`/`problem` without disturbances.
    pub fn new(domain: &'a Domain, problem: &Problem) -> Result<Self, Error> {
        Ok(SimExecutor {
            ev: Evaluator::new(domain, problem)?,
            dispatched: 0,
            changes: vec![],
            failures: vec![],
        })
    }
}

impl SimExecutor<'_> {
    /// Applies `step`'s effects to `world` (its precondition is checked when `check`),
    /// or says why it cannot.
    pub fn apply(&self, step: &Step, world: &mut World, check: bool) -> Result<(), String> {
        self.ev.step_with(step, world, false, check).map(|_| ())
    }
}

impl Executor for SimExecutor<'_> {
    fn execute(&mut self, step: &Step, world: &World) -> ExecReport {
        self.dispatched += 1;
        let mut w = world.clone();
        let mut success = true;
        if let Some(f) = self.failures.iter_mut().find(|(s, n)| s == step && *n > 0) {
            f.1 -= 1;
            success = false;
        } else if self.ev.step(step, &mut w, false).is_err() {
            success = false;
            w = world.clone();
        }
        for (n, rem, add) in &self.changes {
            if *n == self.dispatched {
                for r in rem {
                    w.remove(r);
                }
                w.extend(add.iter().cloned());
            }
        }
        ExecReport { success, world: w }
    }
}
