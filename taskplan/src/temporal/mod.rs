//! Temporal plans: scheduling a sequential plan into a parallel one and validating timed plans.
//!
//! [`schedule`] de-orders a sequential plan: step `i` must start after step `j < i` has ended
//! (plus a separation `epsilon`) when the two *interfere*: one adds or deletes a fact the other
//! reads (any condition) or changes the opposite way, or both use the same resource object (an
//! object of a type listed in [`ScheduleOptions::resource_types`]). Non-interfering steps may
//! overlap. Each step then starts as early as its predecessors allow; this is optimal for the
//! given order and resource assignment. [`improve`] additionally tries to reassign resource
//! objects (e.g. which arm does a step) when the plan stays valid and the makespan shrinks.
//! Durative actions use their fixed durations; instantaneous actions last
//! [`ScheduleOptions::default_duration`].

pub mod snap;

pub use snap::{SnapTask, TemporalOutcome, plan as plan_concurrent, requires_concurrency};

use crate::error::Error;
use crate::pddl::{Domain, Effect, Formula, GroundAtom, Problem, Term, TimeSpec};
use crate::plan::{Plan, Step};
use crate::task::{FactId, OpId, Task};
use crate::validate::{Evaluator, World, initial_world};
use std::fmt;

/// Options of the scheduler.
#[derive(Debug, Clone)]
pub struct ScheduleOptions {
    /// Types whose objects do one action at a time (e.g. `arm`).
    pub resource_types: Vec<String>,
    /// Duration of instantaneous actions.
    pub default_duration: f64,
    /// Separation between the end of a step and the start of a dependent step (PDDL 2.1's
    /// epsilon). 0 for classical plans.
    pub epsilon: f64,
}

impl ScheduleOptions {
    /// Defaults for `task`: resources `arm`; epsilon 0.001 for durative tasks, 0 otherwise.
    pub fn for_task(task: &Task) -> ScheduleOptions {
        ScheduleOptions {
            resource_types: vec!["arm".into()],
            default_duration: 1.0,
            epsilon: if task.temporal { 0.001 } else { 0.0 },
        }
    }
}

/// One scheduled step.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TimedStep {
    /// Start time.
    pub start: f64,
    /// The action.
    pub step: Step,
    /// Duration.
    pub duration: f64,
}

/// A temporal plan.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct Schedule {
    /// Steps sorted by start time.
    pub steps: Vec<TimedStep>,
    /// End of the last step.
    pub makespan: f64,
}

impl fmt::Display for Schedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for s in &self.steps {
            writeln!(f, "{:.3}: {} [{:.3}]", s.start, s.step, s.duration)?;
        }
        writeln!(f, "; makespan = {:.3}", self.makespan)
    }
}

struct Iface {
    reads: Vec<FactId>,
    writes_add: Vec<FactId>,
    writes_del: Vec<FactId>,
    resources: Vec<String>,
    duration: f64,
}

fn iface(task: &Task, op: OpId, opts: &ScheduleOptions) -> Iface {
    let o = &task.operators[op];
    let mut reads: Vec<FactId> = o.pre.clone();
    let mut add = o.add.clone();
    let mut del = o.del.clone();
    for c in &o.cond {
        reads.extend(&c.cond);
        add.extend(&c.add);
        del.extend(&c.del);
    }
    let mut duration = opts.default_duration;
    if let Some(t) = &o.temporal {
        reads.extend(t.start_pre.iter().chain(&t.overall).chain(&t.end_pre));
        add.extend(t.start_add.iter().chain(&t.end_add));
        del.extend(t.start_del.iter().chain(&t.end_del));
        duration = t.duration;
    }
    for v in [&mut reads, &mut add, &mut del] {
        v.sort_unstable();
        v.dedup();
    }
    let resources = o
        .name
        .split(' ')
        .skip(1)
        .filter(|a| {
            task.objects
                .iter()
                .any(|(n, ts)| n == a && ts.iter().any(|t| opts.resource_types.contains(t)))
        })
        .map(str::to_string)
        .collect();
    Iface {
        reads,
        writes_add: add,
        writes_del: del,
        resources,
        duration,
    }
}

fn meets(a: &[FactId], b: &[FactId]) -> bool {
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => return true,
        }
    }
    false
}

fn interfere(a: &Iface, b: &Iface) -> bool {
    meets(&a.writes_add, &b.reads)
        || meets(&a.writes_del, &b.reads)
        || meets(&b.writes_add, &a.reads)
        || meets(&b.writes_del, &a.reads)
        || meets(&a.writes_add, &b.writes_del)
        || meets(&a.writes_del, &b.writes_add)
        || a.resources.iter().any(|r| b.resources.contains(r))
}

/// Whether operators `a` and `b` of `task` interfere (see the module docs): a schedule must
/// not let them overlap, and keeps their order.
pub fn interferes(task: &Task, a: OpId, b: OpId, opts: &ScheduleOptions) -> bool {
    interfere(&iface(task, a, opts), &iface(task, b, opts))
}

/// The duration the scheduler gives operator `op`: its fixed duration when durative, else
/// [`ScheduleOptions::default_duration`].
pub fn duration(task: &Task, op: OpId, opts: &ScheduleOptions) -> f64 {
    task.operators[op]
        .temporal
        .as_ref()
        .map_or(opts.default_duration, |t| t.duration)
}

/// Schedules the sequential plan `ops` of `task` (see the module docs).
pub fn schedule(task: &Task, ops: &[OpId], opts: &ScheduleOptions) -> Schedule {
    let ifs: Vec<Iface> = ops.iter().map(|&o| iface(task, o, opts)).collect();
    let mut start = vec![0.0f64; ops.len()];
    for i in 0..ops.len() {
        for j in 0..i {
            if interfere(&ifs[j], &ifs[i]) {
                start[i] = start[i].max(start[j] + ifs[j].duration + opts.epsilon);
            }
        }
    }
    let plan = Plan::from_ops(task, ops);
    let mut steps: Vec<TimedStep> = plan
        .steps
        .into_iter()
        .zip(ops)
        .enumerate()
        .map(|(i, (s, _))| TimedStep {
            start: round(start[i]),
            step: s,
            duration: ifs[i].duration,
        })
        .collect();
    steps.sort_by(|a, b| a.start.total_cmp(&b.start));
    let makespan = steps
        .iter()
        .map(|s| round(s.start + s.duration))
        .fold(0.0, f64::max);
    Schedule { steps, makespan }
}

fn round(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// Whether `ops` is executable in `task` and reaches the goal.
pub fn sequentially_valid(task: &Task, ops: &[OpId]) -> bool {
    let mut s = task.init.clone();
    for &o in ops {
        if !task.applicable(o, &s) {
            return false;
        }
        s = task.apply(o, &s);
    }
    task.is_goal(&s)
}

/// Schedules `ops`, then greedily reassigns resource objects of single steps (trying every
/// object of the same resource type) while the sequential plan stays valid and the makespan
/// decreases. Returns the improved operator sequence and its schedule.
pub fn improve(
    task: &Task,
    ops: &[OpId],
    opts: &ScheduleOptions,
    max_passes: usize,
) -> (Vec<OpId>, Schedule) {
    let mut best_ops = ops.to_vec();
    let mut best = schedule(task, &best_ops, opts);
    let resources: Vec<(&str, &Vec<String>)> = task
        .objects
        .iter()
        .filter(|(_, ts)| ts.iter().any(|t| opts.resource_types.contains(t)))
        .map(|(n, ts)| (n.as_str(), ts))
        .collect();
    for _ in 0..max_passes {
        let mut improved = false;
        for i in 0..best_ops.len() {
            let name = task.operators[best_ops[i]].name.clone();
            let parts: Vec<&str> = name.split(' ').collect();
            for k in 1..parts.len() {
                let Some((_, tys)) = resources.iter().find(|(n, _)| *n == parts[k]) else {
                    continue;
                };
                for (alt, atys) in &resources {
                    if *alt == parts[k] || atys != tys {
                        continue;
                    }
                    let mut p2 = parts.clone();
                    p2[k] = alt;
                    let Some(o2) = task.find_operator(&p2.join(" ")) else {
                        continue;
                    };
                    let mut cand = best_ops.clone();
                    cand[i] = o2;
                    if !sequentially_valid(task, &cand) {
                        continue;
                    }
                    let sch = schedule(task, &cand, opts);
                    if sch.makespan + 1e-9 < best.makespan {
                        best = sch;
                        best_ops = cand;
                        improved = true;
                        break;
                    }
                }
            }
        }
        if !improved {
            break;
        }
    }
    (best_ops, best)
}

/// The ground atoms a formula mentions (quantified atoms are skipped).
fn atoms_of(f: &Formula, env: &[(String, String)], out: &mut Vec<GroundAtom>) {
    match f {
        Formula::Atom(a) => {
            let mut args = Vec::new();
            for t in &a.args {
                match t {
                    Term::Const(c) => args.push(c.clone()),
                    Term::Var(v) => match env.iter().find(|(n, _)| n == v) {
                        Some((_, o)) => args.push(o.clone()),
                        None => return,
                    },
                }
            }
            out.push(GroundAtom {
                pred: a.pred.clone(),
                args,
            });
        }
        Formula::And(v) | Formula::Or(v) => v.iter().for_each(|x| atoms_of(x, env, out)),
        Formula::Not(x) => atoms_of(x, env, out),
        Formula::Imply(a, b) => {
            atoms_of(a, env, out);
            atoms_of(b, env, out);
        }
        _ => {}
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Ev {
    End,
    Start,
}

/// Validates a timed plan against the lifted domain: start and end events in time order (ends
/// first at equal times), `at start`/`at end` conditions at their events, `over all` conditions
/// after every event strictly inside the action, and the goal at the end. Instantaneous actions
/// are treated as durative with their precondition at start and over all and their effects at
/// end. When `epsilon > 0`, events of different steps closer than `epsilon` must not interfere
/// (PDDL 2.1 mutex rule).
pub fn validate_schedule(
    domain: &Domain,
    problem: &Problem,
    sch: &Schedule,
    epsilon: f64,
) -> Result<crate::validate::Verdict, Error> {
    use crate::validate::Verdict;
    let ev = Evaluator::new(domain, problem)?;
    let mut w: World = initial_world(problem);
    struct Parts<'a> {
        start: Vec<&'a Formula>,
        overall: Vec<&'a Formula>,
        end: Vec<&'a Formula>,
        start_eff: Vec<&'a Effect>,
        end_eff: Vec<&'a Effect>,
        env: Vec<(String, String)>,
    }
    let mut parts = Vec::new();
    for (i, ts) in sch.steps.iter().enumerate() {
        let s = &ts.step;
        if let Some(a) = domain.durative_actions.iter().find(|a| a.name == s.action) {
            let env = match ev.bind(&a.params, s) {
                Ok(e) => e,
                Err(reason) => return Ok(Verdict::Invalid { step: i, reason }),
            };
            let dur = match &a.duration {
                crate::pddl::NumExpr::Const(c) => *c,
                crate::pddl::NumExpr::Func(..) => ts.duration,
            };
            if (dur - ts.duration).abs() > 1e-6 {
                return Ok(Verdict::Invalid {
                    step: i,
                    reason: format!("{s}: duration {} but the domain says {dur}", ts.duration),
                });
            }
            let pick = |t: TimeSpec| {
                a.cond
                    .iter()
                    .filter(|c| c.0 == t)
                    .map(|c| &c.1)
                    .collect::<Vec<_>>()
            };
            parts.push(Parts {
                start: pick(TimeSpec::AtStart),
                overall: pick(TimeSpec::OverAll),
                end: pick(TimeSpec::AtEnd),
                start_eff: a
                    .effect
                    .iter()
                    .filter(|e| e.0 == TimeSpec::AtStart)
                    .map(|e| &e.1)
                    .collect(),
                end_eff: a
                    .effect
                    .iter()
                    .filter(|e| e.0 == TimeSpec::AtEnd)
                    .map(|e| &e.1)
                    .collect(),
                env,
            });
        } else if let Some(a) = domain.actions.iter().find(|a| a.name == s.action) {
            let env = match ev.bind(&a.params, s) {
                Ok(e) => e,
                Err(reason) => return Ok(Verdict::Invalid { step: i, reason }),
            };
            parts.push(Parts {
                start: vec![&a.pre],
                overall: vec![&a.pre],
                end: vec![],
                start_eff: vec![],
                end_eff: vec![&a.effect],
                env,
            });
        } else {
            return Ok(Verdict::Invalid {
                step: i,
                reason: format!("{s}: the domain has no action `{}`", s.action),
            });
        }
    }
    let mut events: Vec<(f64, Ev, usize)> = Vec::new();
    for (i, ts) in sch.steps.iter().enumerate() {
        events.push((ts.start, Ev::Start, i));
        events.push((ts.start + ts.duration, Ev::End, i));
    }
    events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    // mutex check between near-simultaneous events of different steps
    if epsilon > 0.0 {
        let touched = |e: &(f64, Ev, usize), w: &World| -> (Vec<GroundAtom>, Vec<GroundAtom>) {
            let p = &parts[e.2];
            let (conds, effs) = if e.1 == Ev::Start {
                (&p.start, &p.start_eff)
            } else {
                (&p.end, &p.end_eff)
            };
            let mut reads = Vec::new();
            for c in conds.iter().chain(if e.1 == Ev::Start {
                p.overall.iter()
            } else {
                [].iter()
            }) {
                atoms_of(c, &p.env, &mut reads);
            }
            let (mut add, mut del, mut cost) = (vec![], vec![], 0.0);
            let mut env = p.env.clone();
            for x in effs.iter() {
                let _ = ev.effects(x, w, &mut env, &mut add, &mut del, &mut cost);
            }
            add.extend(del);
            (reads, add)
        };
        for a in 0..events.len() {
            for b in a + 1..events.len() {
                if events[b].0 - events[a].0 >= epsilon - 1e-9 {
                    break;
                }
                if events[a].2 == events[b].2 {
                    continue;
                }
                let (ra, wa) = touched(&events[a], &w);
                let (rb, wb) = touched(&events[b], &w);
                let clash = wa
                    .iter()
                    .find(|x| rb.contains(x) || wb.contains(x))
                    .or_else(|| wb.iter().find(|x| ra.contains(x)));
                if let Some(x) = clash {
                    return Ok(Verdict::Invalid {
                        step: events[b].2,
                        reason: format!(
                            "{} and {} interfere on {x} at time {:.3} (events closer than epsilon {epsilon})",
                            sch.steps[events[a].2].step, sch.steps[events[b].2].step, events[a].0
                        ),
                    });
                }
            }
        }
    }
    let mut active: Vec<usize> = Vec::new();
    for (t, kind, i) in &events {
        let p = &parts[*i];
        let mut env = p.env.clone();
        let (conds, effs, what) = if *kind == Ev::Start {
            (&p.start, &p.start_eff, "at start")
        } else {
            (&p.end, &p.end_eff, "at end")
        };
        for c in conds.iter() {
            if let Some(r) = ev.why_not(c, &w, &mut env, true) {
                return Ok(Verdict::Invalid {
                    step: *i,
                    reason: format!(
                        "{} at time {t:.3}: {what} condition not satisfied: {r}",
                        sch.steps[*i].step
                    ),
                });
            }
        }
        let (mut add, mut del, mut cost) = (vec![], vec![], 0.0);
        for x in effs.iter() {
            if let Err(r) = ev.effects(x, &w, &mut env, &mut add, &mut del, &mut cost) {
                return Ok(Verdict::Invalid {
                    step: *i,
                    reason: r,
                });
            }
        }
        for d in del {
            w.remove(&d);
        }
        for a in add {
            w.insert(a);
        }
        if *kind == Ev::Start {
            active.push(*i);
        } else {
            active.retain(|x| x != i);
        }
        for &j in &active {
            let mut env = parts[j].env.clone();
            for c in &parts[j].overall {
                if let Some(r) = ev.why_not(c, &w, &mut env, true) {
                    return Ok(Verdict::Invalid {
                        step: j,
                        reason: format!(
                            "{} at time {t:.3}: over all condition violated: {r}",
                            sch.steps[j].step
                        ),
                    });
                }
            }
        }
    }
    if let Some(r) = ev.why_not(&problem.goal, &w, &mut Vec::new(), true) {
        return Ok(Verdict::Invalid {
            step: sch.steps.len(),
            reason: format!("the goal is not reached: {r}"),
        });
    }
    Ok(Verdict::Valid { cost: sch.makespan })
}
