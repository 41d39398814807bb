//! Temporal planning with required concurrency: forward search over *snap actions*, then a
//! simple temporal network (STN) for the timing (the CRIKEY/POPF recipe, with decision epochs).
//!
//! Compressing a durative action into one classical action loses what is true only *while*
//! it runs: in a match-cellar domain a lit match (`at start (light ?m)`, `at end (not (light
//! ?m))`) is what mending a fuse needs `over all`, so the compressed task has no plan. Here each
//! durative action `a` becomes two snap actions of a classical [`SnapTask`]:
//!
//! * `start(a)`: pre = `at start` conditions; effects = `at start` effects + `(running a)`;
//! * `end(a)`: pre = `over all` + `at end` conditions + `(running a)`; effects = `at end`
//!   effects − `(running a)`.
//!
//! The search state is the set of facts (running facts included), the running actions with
//! their end times, and the time of the last happening. Successors (decision epochs, as in
//! Temporal Fast Downward): start an action now (at the last happening, or `epsilon` after
//! the happenings it interferes with), or let the running action that ends first end. Each
//! successor is checked: the action's own `over all` conditions and those of every running
//! action must hold after the happening, `at end` conditions when it ends, and snap actions
//! closer than `epsilon` must not interfere (PDDL 2.1 mutex). A state is a goal when the goal
//! holds and nothing runs. The search is greedy best-first on h_FF of the snap task (ties by
//! time, then FIFO), so it is deterministic.
//!
//! The found happening sequence is then lifted to a partial order — interfering snap actions
//! keep their order `epsilon` apart, snap actions touching an action's `over all` facts stay on
//! their side of its start and end — and the STN of those orders plus `end − start = duration`
//! is solved for the earliest times (Bellman-Ford longest paths; a positive cycle would mean an
//! inconsistent network and keeps the decision-epoch times instead). That lets an action start
//! between decision epochs, e.g. light the last match just early enough.
//!
//! Instantaneous actions of a temporal task take [`super::ScheduleOptions::default_duration`]
//! with their precondition `at start` and `over all` and their effects `at end`, as
//! [`super::validate_schedule`] reads them. Limits: fixed durations; conditional effects are
//! rejected; an action does not overlap itself; starts happen only at decision epochs during
//! the search (the STN moves them afterwards).

use super::{Schedule, ScheduleOptions, TimedStep, round};
use crate::error::Error;
use crate::ground::GOAL_OP_PREFIX;
use crate::heuristic::{HFf, Heuristic};
use crate::plan::Plan;
use crate::search::{Limits, SearchStats};
use crate::task::{Cost, FactId, FactKind, OpId, Operator, State, Task};
use hashbrown::HashSet;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The timed parts of one action of the original task, as the snap planner reads them.
#[derive(Debug, Clone)]
struct Timed {
    duration: f64,
    start_pre: Vec<FactId>,
    overall: Vec<FactId>,
    end_pre: Vec<FactId>,
    start_add: Vec<FactId>,
    start_del: Vec<FactId>,
    end_add: Vec<FactId>,
    end_del: Vec<FactId>,
}

/// The classical task of snap actions of a temporal task (see the module docs).
#[derive(Debug, Clone)]
pub struct SnapTask {
    /// Facts: those of the original task, then one `(running a)` per action. Operators
    /// `2i` and `2i + 1` are the start and end of original operator `i`; instantaneous
    /// artificial goal operators have an empty end.
    pub task: Task,
    timed: Vec<Option<Timed>>,
    running: Vec<FactId>,
}

impl SnapTask {
    /// Builds the snap task of `task` (durations of instantaneous actions from `opts`).
    pub fn new(task: &Task, opts: &ScheduleOptions) -> Result<SnapTask, Error> {
        let n = task.num_facts();
        let mut facts = task.facts.clone();
        let mut ops = Vec::with_capacity(2 * task.operators.len());
        let mut timed = Vec::with_capacity(task.operators.len());
        let mut running = Vec::with_capacity(task.operators.len());
        for (i, o) in task.operators.iter().enumerate() {
            if !o.cond.is_empty() {
                return Err(Error::Plan(format!(
                    "the temporal planner does not support conditional effects ({})",
                    o.name
                )));
            }
            let r = FactId((n + i) as u32);
            facts.push(FactKind::Running(o.name.clone()));
            running.push(r);
            let t = if o.name.starts_with(GOAL_OP_PREFIX) {
                None
            } else if let Some(t) = &o.temporal {
                Some(Timed {
                    duration: t.duration,
                    start_pre: t.start_pre.clone(),
                    overall: t.overall.clone(),
                    end_pre: t.end_pre.clone(),
                    start_add: t.start_add.clone(),
                    start_del: t.start_del.clone(),
                    end_add: t.end_add.clone(),
                    end_del: t.end_del.clone(),
                })
            } else {
                Some(Timed {
                    duration: opts.default_duration,
                    start_pre: o.pre.clone(),
                    overall: o.pre.clone(),
                    end_pre: vec![],
                    start_add: vec![],
                    start_del: vec![],
                    end_add: o.add.clone(),
                    end_del: o.del.clone(),
                })
            };
            let snap = |name: String, pre: Vec<FactId>, add: Vec<FactId>, del: Vec<FactId>| {
                let mut del = del;
                del.retain(|d| !add.contains(d));
                Operator {
                    name,
                    pre: sorted(pre),
                    add: sorted(add),
                    del: sorted(del),
                    cond: vec![],
                    cost: 1,
                    temporal: None,
                    static_pre: vec![],
                }
            };
            match &t {
                None => {
                    ops.push(snap(
                        o.name.clone(),
                        o.pre.clone(),
                        o.add.clone(),
                        o.del.clone(),
                    ));
                    ops.push(snap(
                        format!("{} (no end)", o.name),
                        vec![r],
                        vec![],
                        vec![r],
                    ));
                }
                Some(t) => {
                    let mut sadd = t.start_add.clone();
                    sadd.push(r);
                    ops.push(snap(
                        format!("start {}", o.name),
                        t.start_pre.clone(),
                        sadd,
                        t.start_del.clone(),
                    ));
                    let mut epre: Vec<FactId> =
                        t.overall.iter().chain(&t.end_pre).copied().collect();
                    epre.push(r);
                    let mut edel = t.end_del.clone();
                    edel.push(r);
                    ops.push(snap(
                        format!("end {}", o.name),
                        epre,
                        t.end_add.clone(),
                        edel,
                    ));
                }
            }
            timed.push(t);
        }
        let mut init = State::empty(facts.len());
        for f in task.init.facts() {
            init.insert(f);
        }
        let mut complement = task.complement.clone();
        complement.resize(facts.len(), None);
        let mut snap = Task {
            name: task.name.clone(),
            facts,
            init,
            goal: task.goal.clone(),
            operators: ops,
            complement,
            static_facts: task.static_facts.clone(),
            objects: task.objects.clone(),
            unit_cost: true,
            temporal: true,
            ops_by_first_pre: vec![],
            ops_no_pre: vec![],
        };
        snap.index();
        Ok(SnapTask {
            task: snap,
            timed,
            running,
        })
    }
}

fn sorted(mut v: Vec<FactId>) -> Vec<FactId> {
    v.sort_unstable();
    v.dedup();
    v
}

/// Whether a temporal task needs the snap-action planner: some action adds a fact at start
/// that it deletes at end (the fact is true only while the action runs, so only a concurrent
/// action can use it), which the compressed actions cannot express.
pub fn requires_concurrency(task: &Task) -> bool {
    task.operators.iter().any(|o| {
        o.temporal
            .as_ref()
            .is_some_and(|t| t.start_add.iter().any(|a| t.end_del.contains(a)))
    })
}

/// How the temporal search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum TemporalOutcome {
    /// A timed plan (not yet checked by [`super::validate_schedule`]; the caller should).
    Solved(Schedule),
    /// Every reachable search state was expanded (with decision epochs only, so this is
    /// not a proof that no timed plan exists).
    Unsolvable(String),
    /// The time limit was reached.
    OutOfTime,
    /// The state limit was reached.
    OutOfMemory,
}

/// One happening of the search: a snap action at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Happening {
    /// Operator of the original task.
    op: OpId,
    /// End snap (else start).
    end: bool,
    time: f64,
}

#[derive(Debug, Clone)]
struct Node {
    facts: State,
    /// (end time, operator), sorted.
    running: Vec<(f64, OpId)>,
    time: f64,
    /// Happenings at most `epsilon` before `time` (for the mutex rule).
    recent: Vec<Happening>,
    parent: u32,
    via: Option<Happening>,
}

/// Duplicate-detection key: the facts and each running action with its remaining time (in
/// microseconds); the absolute time is not part of it (the first, greedy, arrival wins).
type Key = (Box<[u64]>, Vec<(OpId, i64)>);

fn key_of(n: &Node) -> Key {
    (
        n.facts.0.clone(),
        n.running
            .iter()
            .map(|&(e, o)| (o, ((e - n.time) * 1e6).round() as i64))
            .collect(),
    )
}

/// Facts a snap action reads and writes (running facts excluded), for the mutex rule.
fn touches(t: &Timed, end: bool) -> (Vec<FactId>, Vec<FactId>) {
    if end {
        (
            t.end_pre.clone(),
            sorted([t.end_add.clone(), t.end_del.clone()].concat()),
        )
    } else {
        (
            sorted([t.start_pre.clone(), t.overall.clone()].concat()),
            sorted([t.start_add.clone(), t.start_del.clone()].concat()),
        )
    }
}

fn meets(a: &[FactId], b: &[FactId]) -> bool {
    a.iter().any(|x| b.binary_search(x).is_ok())
}

fn interfere(a: &(Vec<FactId>, Vec<FactId>), b: &(Vec<FactId>, Vec<FactId>)) -> bool {
    meets(&a.1, &b.0) || meets(&a.1, &b.1) || meets(&b.1, &a.0)
}

/// Plans `task` with the snap-action search and returns a timed plan (see the module docs).
/// Deterministic: the same task gives the same schedule. `opts.epsilon` must be positive
/// ([`ScheduleOptions::for_task`] gives 0.001 for durative tasks); `opts.resource_types` is
/// not used (resources are whatever the actions' conditions and effects say).
pub fn plan(
    task: &Task,
    opts: &ScheduleOptions,
    limits: &Limits,
    stats: &mut SearchStats,
) -> Result<TemporalOutcome, Error> {
    let eps = opts.epsilon;
    if !(eps > 0.0 && eps.is_finite()) {
        return Err(Error::Config(format!(
            "the temporal planner needs a positive epsilon (the PDDL 2.1 separation), got {eps}"
        )));
    }
    let snap = SnapTask::new(task, opts)?;
    let mut h = HFf::new(&snap.task);
    let tt: Vec<Option<(Vec<FactId>, Vec<FactId>)>> = snap
        .timed
        .iter()
        .map(|t| t.as_ref().map(|t| touches(t, false)))
        .collect();
    let te: Vec<Option<(Vec<FactId>, Vec<FactId>)>> = snap
        .timed
        .iter()
        .map(|t| t.as_ref().map(|t| touches(t, true)))
        .collect();
    let touch = |hp: &Happening| {
        if hp.end {
            te[hp.op].as_ref()
        } else {
            tt[hp.op].as_ref()
        }
    };
    let mut nodes: Vec<Node> = Vec::new();
    let mut seen: HashSet<Key> = HashSet::new();
    let mut open: BinaryHeap<Reverse<(Cost, i64, u64, u32)>> = BinaryHeap::new();
    let root = Node {
        facts: snap.task.init.clone(),
        running: vec![],
        time: 0.0,
        recent: vec![],
        parent: u32::MAX,
        via: None,
    };
    let Some(h0) = h.estimate(&root.facts) else {
        return Ok(TemporalOutcome::Unsolvable(
            "the goal is unreachable even ignoring deletes (snap-action relaxation)".into(),
        ));
    };
    stats.evaluated += 1;
    seen.insert(key_of(&root));
    nodes.push(root);
    let mut counter = 0u64;
    open.push(Reverse((h0, 0, 0, 0)));
    let holds = |s: &State, running: &[(f64, OpId)], skip: Option<OpId>| {
        running.iter().all(|&(_, o)| {
            Some(o) == skip
                || snap.timed[o]
                    .as_ref()
                    .is_none_or(|t| s.contains_all(&t.overall))
        })
    };
    while let Some(Reverse((_, _, _, id))) = open.pop() {
        let n = nodes[id as usize].clone();
        if n.running.is_empty() && snap.task.is_goal(&n.facts) {
            stats.states = nodes.len() as u64;
            return Ok(TemporalOutcome::Solved(finish(
                task,
                &snap,
                &nodes,
                id as usize,
                eps,
            )));
        }
        stats.expanded += 1;
        if let Some(o) = limits.check(stats.expanded, nodes.len()) {
            stats.states = nodes.len() as u64;
            return Ok(match o {
                crate::search::SearchOutcome::OutOfTime => TemporalOutcome::OutOfTime,
                _ => TemporalOutcome::OutOfMemory,
            });
        }
        let mut children: Vec<Node> = Vec::new();
        let first_end = n.running.first().map(|&(e, _)| e);
        // starts (and instantaneous goal operators)
        for (o, t) in snap.timed.iter().enumerate() {
            let start_op = &snap.task.operators[2 * o];
            if n.facts.contains(snap.running[o]) || !n.facts.contains_all(&start_op.pre) {
                continue;
            }
            let Some(t) = t else {
                // artificial goal operator: instantaneous, untimed
                let mut c = n.clone();
                c.facts = snap.task.apply(2 * o, &n.facts);
                c.facts.remove(snap.running[o]);
                c.via = None;
                c.parent = id;
                children.push(c);
                continue;
            };
            let hp_touch = tt[o].as_ref().unwrap_or_else(|| unreachable!());
            let mut at = n.time;
            for r in &n.recent {
                if n.time - r.time < eps - 1e-9 && touch(r).is_some_and(|x| interfere(x, hp_touch))
                {
                    at = at.max(r.time + eps);
                }
            }
            if first_end.is_some_and(|e| at > e + 1e-9) {
                continue; // the running action that ends first must end before
            }
            let mut facts = snap.task.apply(2 * o, &n.facts);
            facts.insert(snap.running[o]);
            if !facts.contains_all(&t.overall) || !holds(&facts, &n.running, None) {
                continue;
            }
            let hp = Happening {
                op: o,
                end: false,
                time: round(at),
            };
            let mut running = n.running.clone();
            running.push((round(at + t.duration), o));
            running.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut recent: Vec<Happening> = n
                .recent
                .iter()
                .copied()
                .filter(|r| at - r.time < eps - 1e-9)
                .collect();
            recent.push(hp);
            children.push(Node {
                facts,
                running,
                time: hp.time,
                recent,
                parent: id,
                via: Some(hp),
            });
        }
        // the first end
        if let Some(&(end_at, o)) = n.running.first() {
            let t = snap.timed[o].as_ref().unwrap_or_else(|| unreachable!());
            let hp = Happening {
                op: o,
                end: true,
                time: end_at,
            };
            let me = te[o].as_ref().unwrap_or_else(|| unreachable!());
            let clash = n.recent.iter().any(|r| {
                end_at - r.time < eps - 1e-9 && touch(r).is_some_and(|x| interfere(x, me))
            });
            if !clash && n.facts.contains_all(&t.end_pre) {
                let facts = snap.task.apply(2 * o + 1, &n.facts);
                let running: Vec<(f64, OpId)> = n.running[1..].to_vec();
                if holds(&facts, &running, None) {
                    let mut recent: Vec<Happening> = n
                        .recent
                        .iter()
                        .copied()
                        .filter(|r| end_at - r.time < eps - 1e-9)
                        .collect();
                    recent.push(hp);
                    children.push(Node {
                        facts,
                        running,
                        time: end_at,
                        recent,
                        parent: id,
                        via: Some(hp),
                    });
                }
            }
        }
        for c in children {
            stats.generated += 1;
            let k = key_of(&c);
            if !seen.insert(k) {
                continue;
            }
            stats.evaluated += 1;
            let Some(hv) = h.estimate(&c.facts) else {
                continue;
            };
            counter += 1;
            let cid = nodes.len() as u32;
            open.push(Reverse((hv, (c.time * 1e6).round() as i64, counter, cid)));
            nodes.push(c);
        }
    }
    stats.states = nodes.len() as u64;
    Ok(TemporalOutcome::Unsolvable(format!(
        "the snap-action search space is exhausted ({} states, starts at decision epochs only)",
        nodes.len()
    )))
}

/// The happening sequence of the goal node, retimed by the STN, as a [`Schedule`].
fn finish(task: &Task, snap: &SnapTask, nodes: &[Node], goal: usize, eps: f64) -> Schedule {
    let mut seq: Vec<Happening> = Vec::new();
    let mut i = goal;
    while nodes[i].parent != u32::MAX {
        if let Some(hp) = nodes[i].via {
            seq.push(hp);
        }
        i = nodes[i].parent as usize;
    }
    seq.reverse();
    let times = stn_times(snap, &seq, eps).unwrap_or_else(|| seq.iter().map(|h| h.time).collect());
    let mut steps = Vec::new();
    for (k, hp) in seq.iter().enumerate() {
        if hp.end {
            continue;
        }
        let t = snap.timed[hp.op].as_ref().unwrap_or_else(|| unreachable!());
        let step = Plan::from_ops(task, &[hp.op]).steps.remove(0);
        steps.push(TimedStep {
            start: round(times[k]),
            step,
            duration: t.duration,
        });
    }
    steps.sort_by(|a, b| a.start.total_cmp(&b.start));
    let makespan = steps
        .iter()
        .map(|s| round(s.start + s.duration))
        .fold(0.0, f64::max);
    Schedule { steps, makespan }
}

/// Earliest times of the happenings `seq` under the partial order lifted from it (see the
/// module docs), or `None` when the network is inconsistent.
fn stn_times(snap: &SnapTask, seq: &[Happening], eps: f64) -> Option<Vec<f64>> {
    let n = seq.len();
    // edges (from, to, w): t_to >= t_from + w
    let mut edges: Vec<(usize, usize, f64)> = Vec::new();
    let tm = |hp: &Happening| snap.timed[hp.op].as_ref().unwrap_or_else(|| unreachable!());
    let rw = |hp: &Happening| {
        let t = tm(hp);
        if hp.end {
            (
                t.end_pre.clone(),
                sorted([t.end_add.clone(), t.end_del.clone()].concat()),
            )
        } else {
            (
                t.start_pre.clone(),
                sorted([t.start_add.clone(), t.start_del.clone()].concat()),
            )
        }
    };
    let touch: Vec<(Vec<FactId>, Vec<FactId>)> = seq.iter().map(rw).collect();
    let mut start_of = vec![usize::MAX; snap.timed.len()];
    let mut pair: Vec<Option<usize>> = vec![None; n];
    for (k, hp) in seq.iter().enumerate() {
        if hp.end {
            let s = start_of[hp.op];
            pair[k] = Some(s);
            pair[s] = Some(k);
            let d = tm(hp).duration;
            edges.push((s, k, d));
            edges.push((k, s, -d));
        } else {
            start_of[hp.op] = k;
        }
    }
    for a in 0..n {
        for b in a + 1..n {
            if interfere(&touch[a], &touch[b]) {
                edges.push((a, b, eps));
            }
        }
    }
    // over all protection: writers of an action's invariant keep their side of its interval
    for (s, hp) in seq.iter().enumerate() {
        if hp.end {
            continue;
        }
        let Some(e) = pair[s] else { continue };
        let ov = &tm(hp).overall;
        for (x, w) in touch.iter().enumerate() {
            if x == s || x == e || !meets(&w.1, ov) {
                continue;
            }
            if x < s {
                edges.push((x, s, eps));
            } else if x > e {
                edges.push((e, x, eps));
            } else {
                edges.push((s, x, eps));
                edges.push((x, e, eps));
            }
        }
    }
    // longest paths from time 0 (all times >= 0): Bellman-Ford
    let mut t = vec![0.0f64; n];
    for _ in 0..=n {
        let mut changed = false;
        for &(a, b, w) in &edges {
            if t[a] + w > t[b] + 1e-9 {
                t[b] = t[a] + w;
                changed = true;
            }
        }
        if !changed {
            return Some(t);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requires_concurrency_sees_facts_true_only_during_an_action() {
        let d = crate::pddl::parse_domain(
            "d.pddl",
            "(define (domain m) (:requirements :durative-actions)
               (:predicates (light) (done))
               (:durative-action burn :parameters () :duration (= ?duration 5)
                 :condition (at start (not (done)))
                 :effect (and (at start (light)) (at end (not (light))) (at end (done)))))",
        )
        .unwrap();
        let p = crate::pddl::parse_problem(
            "p.pddl",
            "(define (problem p) (:domain m) (:init) (:goal (done)))",
        )
        .unwrap();
        let t = crate::ground::ground(&d, &p, &Default::default()).unwrap();
        assert!(requires_concurrency(&t));
    }
}
