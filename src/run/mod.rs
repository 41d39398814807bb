//! `relay run`: the scenario's PDDL problem planned with taskplan and dispatched action by
//! action through a kinematic simulation of the cell (the thesis's Algorithm 3 on geometry).
//!
//! - The initial state: the problem's symbolic facts, with every fact of a
//!   `[pddl.geometric]` predicate replaced by the geometric test (module `facts`).
//! - Each action runs the motions its `[pddl.actions]` mapping names — pick, place, handover
//!   — through the pipeline's legs (prioritised motion planning, meet points, grasps), and the
//!   world moves on: objects attached, carried, released. After it the symbolic effects apply
//!   and the geometric facts are computed again.
//! - Time: the executed actions are placed on one clock, both arms moving at once where they
//!   do not collide (the pipeline's scheduler). An action starts after every earlier action it
//!   interferes with has ended — taskplan's rule for temporal plans: one reads or changes what
//!   the other changes, or both use the same arm — so the executed schedule keeps the task
//!   plan's orderings; in a temporal domain the plan is the search's plan rescheduled by
//!   `taskplan::temporal::improve`, and a durative action lasts at least its domain duration
//!   (its arm kept busy after its motions; a `none` action only takes its duration).
//! - The scenario's events happen before the step they name (`step = k`: before the k-th
//!   dispatched action; `step = 0`: before planning) or at the first action boundary at or
//!   after their time on the execution clock (actions one after another).
//! - Repair: when a step's filter facts are violated, its precondition no longer holds or its
//!   motions fail, an arm relay brings about what the step was for — the object into the
//!   acting arm's hand (pick, the taker's for a handover) or onto the place (place) — from
//!   where the object is now, through a chain of free arms of the SSG (fewest handovers
//!   first), every leg planned on geometry. When an arm holds the object and no relay from
//!   it runs (its grasp leaves no meet point, no place to put it with): the put-down
//!   regrasp — the holder puts the object down at a free place it reaches, goes home, and a
//!   relay takes it from there (any arm, any grasp). Then the un-clutter repair: the
//!   resting objects the relay cannot do without (found by planning it with them out of the
//!   way) are moved to free places out of its way first (`Sim::unclutter`). Without
//!   any: re-plan from the current world; if that fails, the run stops with the reason.
//! - At the end: the goal checked in the geometric world, and the executed schedule written
//!   as a plan file and replayed by the independent validator.
pub(crate) mod facts;
mod unclutter;

use std::cell::RefCell;
use std::collections::{BTreeSet, HashMap};
use std::sync::Arc;
use std::time::{Duration, Instant};

use motion::PlannerConfig;
use motion::scene::{State, World};
use nalgebra::{Isometry3, Point3};
use serde::Serialize;
use taskplan::dispatch::{
    DispatchOutcome, Dispatcher, ExecReport, Executor, Repair, RepairCause, RepairContext,
    RepairDecision, SimExecutor,
};
use taskplan::pddl::{Domain, GroundAtom, Problem};
use taskplan::plan::Step as PddlStep;
use taskplan::temporal::ScheduleOptions;
use taskplan::validate::World as Facts_;

use crate::graph::{Reaches, ScenarioGraph};
use crate::pipeline::chain::{self, Context, Finish, Grasp, LegFailure};
use crate::pipeline::schedule::{NO_ARM, Step, StepKind};
use crate::pipeline::{PlanError, PlanOptions, TaskInfo, schedule_and_assemble};
use crate::planfile::{GraspAction, PlanFile, Stages};
use crate::scenario::{
    ActionMotion, EventAction, EventTime, GeoTest, PddlSpec, Role, Scenario, ScenarioError,
};
use crate::validate::{ValidateOptions, validate};
use facts::{Facts, Names};

/// Routes an arm relay tries at most (in the order of the scenario's route rule).
const MAX_RELAY_ROUTES: usize = 6;
/// Chains enumerated (fewest arms first) before the best [`MAX_RELAY_ROUTES`] are kept under
/// an obstacle route rule.
const MAX_RELAY_CANDIDATES: usize = 48;
/// Routes whose legs are planned at most per relay.
const MAX_PLANNED_RELAYS: usize = 3;
/// Failed motion-planning queries allowed per action (its motions, or its relay) before it
/// is given up: each can take the planner's whole time limit.
const MAX_FAILED_QUERIES: usize = 4;
/// Free places a put-down regrasp tries at most per action.
const MAX_REGRASP_PLACES: usize = 3;
/// Turns about a place's vertical (rad) an object may be put down with for a regrasp, in
/// the order tried: unturned, then a quarter turn either way, half, and the eighths.
const REGRASP_TURNS: [f64; 8] = [
    0.0,
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::PI,
    std::f64::consts::FRAC_PI_4,
    -std::f64::consts::FRAC_PI_4,
    3.0 * std::f64::consts::FRAC_PI_4,
    -3.0 * std::f64::consts::FRAC_PI_4,
];
/// A grasp takes the object "another way" when its approach axis is more than 45 degrees
/// from the held grasp's (the cosine).
const REGRASP_AXIS_COS: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A repair attempt: `Ok(Err(why))` when it does not work, `Err` for an error of the run.
type Attempt<T> = Result<Result<T, String>, PlanError>;

/// Why `relay run` could not run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Bad scenario (exit 2).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// Bad PDDL (exit 2).
    #[error(transparent)]
    Pddl(#[from] taskplan::Error),
    /// Planning failed for a reason other than the world (exit 2 for bad input, else 1).
    #[error(transparent)]
    Plan(#[from] PlanError),
}

/// Options of [`run`].
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The motion planner (default: the scenario's).
    pub planner: PlannerConfig,
    /// Seed of every random choice.
    pub seed: u64,
    /// PDDL search and heuristic (taskplan's registry names).
    pub search: String,
    /// The heuristic.
    pub heuristic: String,
    /// Time limit per PDDL planner call.
    pub pddl_time_limit: Option<Duration>,
}

impl RunOptions {
    /// The scenario's planner and seed; FF's configuration for PDDL (`ehc` + `hff`).
    pub fn from_scenario(s: &Scenario) -> RunOptions {
        RunOptions {
            planner: s.planner.clone(),
            seed: s.planner.seed,
            search: "ehc".into(),
            heuristic: "hff".into(),
            pddl_time_limit: Some(Duration::from_secs(60)),
        }
    }
}

/// What became of one dispatched (or repaired) step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Its motions ran as planned.
    Done,
    /// An arm relay brought about its effects.
    Repaired,
    /// It could not run or be repaired; the task planner planned again.
    Replanned,
    /// The run stopped here.
    Failed,
}

/// One line of the report.
#[derive(Debug, Clone, Serialize)]
pub struct StepReport {
    /// 1-based, in dispatch order.
    pub step: usize,
    /// The PDDL action, `(pick a b p)`.
    pub action: String,
    /// What became of it.
    pub outcome: Outcome,
    /// The arms that moved for it.
    pub arms: Vec<String>,
    /// Motion planning time (ms) for it, its repair included.
    pub planning_ms: f64,
    /// Its motions and waits one after another (s).
    pub execution_s: f64,
    /// When it started on the executed schedule (s; actions may overlap).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_s: Option<f64>,
    /// When it ended there (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_s: Option<f64>,
    /// Its steps.
    #[serde(skip)]
    span: Option<std::ops::Range<usize>>,
    /// Scripted events that happened just before it.
    pub events: Vec<String>,
    /// Why it was repaired, re-planned or failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why: Option<String>,
    /// The put-down regrasp that repaired it, if one did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub regrasp: Option<Regrasp>,
    /// Resting objects the un-clutter repair moved out of its relay's way first.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cleared: Vec<Cleared>,
}

/// An object the un-clutter repair moved out of the way of a step's relay: the relay planned
/// in the cell without the resting objects passed through it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cleared {
    /// The object's id.
    pub object: String,
    /// The place (of `[pddl.places]`) it stood at, if at one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub from: Option<String>,
    /// The free place it was moved to.
    pub to: String,
    /// The arms that moved it (a relay chain).
    pub arms: Vec<String>,
}

/// A put-down regrasp that repaired a step: the arm holding the object put it down at a free
/// place, and the relay took it from there.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Regrasp {
    /// The arm that held the object and put it down.
    pub arm: String,
    /// The grasp it held the object with.
    pub grasp: String,
    /// The free place (of `[pddl.places]`) it put the object down at.
    pub place: String,
    /// How far the object was turned about the place's vertical from where it stands
    /// there (degrees; 0: as the place stands it).
    pub turn_deg: f64,
    /// The arm that took the object up again there.
    pub picker: String,
    /// The grasp that arm took it with.
    pub picker_grasp: String,
}

/// Totals of a run.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Totals {
    /// Planning time: task planning, facts, motions (ms).
    pub planning_ms: f64,
    /// The executed schedule's makespan (s).
    pub execution_s: f64,
    /// A temporal domain's first plan: the makespan of its schedule with the domain's
    /// durations (s), before any geometry.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planned_makespan_s: Option<f64>,
    /// Steps repaired by an arm relay.
    pub repairs: usize,
    /// Re-plans of the task planner.
    pub replans: usize,
    /// Steps dispatched (repaired ones included).
    pub actions: usize,
}

/// The final check.
#[derive(Debug, Clone, Default, Serialize)]
pub struct FinalCheck {
    /// Every goal fact true in the geometric world at the end.
    pub goal: bool,
    /// Goal facts that are false at the end.
    pub goal_false: Vec<String>,
    /// The executed schedule passed the validator.
    pub valid: bool,
    /// The validator's first violation, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub violation: Option<String>,
}

/// The run's report (`relay run --json`, `-o REPORT.json`).
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// The scenario's name.
    pub scenario: String,
    /// The seed.
    pub seed: u64,
    /// `goal_reached` or `failed`.
    pub outcome: String,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Per dispatched step.
    pub steps: Vec<StepReport>,
    /// Totals.
    pub totals: Totals,
    /// The final check.
    #[serde(rename = "final")]
    pub final_check: FinalCheck,
}

/// A run: its report and the executed schedule as a plan file.
#[derive(Debug, Clone)]
pub struct Run {
    /// The report.
    pub report: RunReport,
    /// The executed motions.
    pub plan: PlanFile,
}

impl Run {
    /// The run reached its goal and its schedule is valid.
    pub fn succeeded(&self) -> bool {
        self.report.outcome == "goal_reached"
            && self.report.final_check.goal
            && self.report.final_check.valid
    }
}

/// Every obstacle an event adds must fit in the world (exit 2 before anything runs).
fn check_added_obstacles(scenario: &Scenario, world: &World) -> Result<(), ScenarioError> {
    let mut w = world.clone();
    for (i, e) in scenario.events.iter().enumerate() {
        if let EventAction::AddObstacle(solid) = &e.action {
            w.add_obstacle(&solid.id, solid.geometry.clone(), solid.pose)
                .map_err(|err| {
                    scen_err(scenario, format!("events[{i}].obstacle"), err.to_string())
                })?;
        }
    }
    Ok(())
}

fn scen_err(s: &Scenario, place: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError {
        file: s.path.clone(),
        place: place.into(),
        message: message.into(),
    }
}

/// The types of PDDL object `name` and their ancestors.
fn types_of(domain: &Domain, declared: &[String]) -> BTreeSet<String> {
    let mut out: BTreeSet<String> = declared.iter().cloned().collect();
    let mut todo: Vec<String> = declared.to_vec();
    while let Some(t) = todo.pop() {
        for (ty, parents) in &domain.types {
            if *ty == t {
                for p in parents {
                    if out.insert(p.clone()) {
                        todo.push(p.clone());
                    }
                }
            }
        }
    }
    out.insert("object".into());
    out
}

/// Checks the `[pddl]` table against the domain and problem (exit 2 before anything runs).
fn check_spec(
    s: &Scenario,
    spec: &PddlSpec,
    domain: &Domain,
    problem: &Problem,
) -> Result<Vec<String>, ScenarioError> {
    for g in &spec.geometric {
        let place = format!("pddl.geometric.{}", g.predicate);
        let Some(decl) = domain.predicates.iter().find(|p| p.name == g.predicate) else {
            return Err(scen_err(
                s,
                place,
                format!(
                    "the domain {} has no predicate '{}'",
                    spec.domain.display(),
                    g.predicate
                ),
            ));
        };
        if decl.params.len() != g.args.len() {
            return Err(scen_err(
                s,
                format!("{place}.args"),
                format!(
                    "'{}' has {} parameters in the domain, the mapping gives {}",
                    g.predicate,
                    decl.params.len(),
                    g.args.len()
                ),
            ));
        }
        if g.args.contains(&Role::Ignored) {
            return Err(scen_err(
                s,
                format!("{place}.args"),
                "every parameter of a geometric predicate needs a role",
            ));
        }
    }
    let mut actions: Vec<(String, usize, Vec<Vec<String>>)> = domain
        .actions
        .iter()
        .map(|a| {
            (
                a.name.clone(),
                a.params.len(),
                a.params.iter().map(|p| p.ty.clone()).collect(),
            )
        })
        .collect();
    actions.extend(domain.durative_actions.iter().map(|a| {
        (
            a.name.clone(),
            a.params.len(),
            a.params.iter().map(|p| p.ty.clone()).collect(),
        )
    }));
    for m in &spec.actions {
        let place = format!("pddl.actions.{}", m.action);
        let Some((_, n, _)) = actions.iter().find(|(a, _, _)| *a == m.action) else {
            return Err(scen_err(
                s,
                place,
                format!(
                    "the domain {} has no action '{}'",
                    spec.domain.display(),
                    m.action
                ),
            ));
        };
        if *n != m.args.len() {
            return Err(scen_err(
                s,
                format!("{place}.args"),
                format!(
                    "'{}' has {n} parameters in the domain, the mapping gives {}",
                    m.action,
                    m.args.len()
                ),
            ));
        }
    }
    for (a, _, _) in &actions {
        if !spec.actions.iter().any(|m| m.action == *a) {
            return Err(scen_err(
                s,
                "pddl.actions",
                format!(
                    "action '{a}' of the domain has no motion mapping (add {a} = {{ motion = \"...\", args = [...] }}; motion = \"none\" for a symbolic one)"
                ),
            ));
        }
    }
    // Every problem object a mapped parameter can take must be what its role says.
    let mut all: Vec<(String, Vec<String>)> = problem
        .objects
        .iter()
        .map(|o| (o.name.clone(), o.ty.clone()))
        .collect();
    all.extend(
        domain
            .constants
            .iter()
            .map(|o| (o.name.clone(), o.ty.clone())),
    );
    for m in &spec.actions {
        let (_, _, tys) = actions
            .iter()
            .find(|(a, _, _)| *a == m.action)
            .expect("checked above");
        for (k, role) in m.args.iter().enumerate() {
            for (name, ty) in &all {
                let types = types_of(domain, ty);
                if !tys[k].iter().any(|t| types.contains(t)) {
                    continue;
                }
                let id = spec.id(name);
                let ok = match role {
                    Role::Arm | Role::Giver | Role::Taker => s.robot(id).is_some(),
                    Role::Object | Role::Blocker => s.objects.iter().any(|o| o.solid.id == id),
                    Role::Place => spec.place(name).is_some(),
                    Role::Ignored => true,
                };
                if !ok {
                    let what = match role {
                        Role::Place => "a place in [pddl.places]".to_owned(),
                        Role::Object => {
                            "an object of the scenario (or map it in [pddl.names])".to_owned()
                        }
                        _ => "a robot of the scenario (or map it in [pddl.names])".to_owned(),
                    };
                    return Err(scen_err(
                        s,
                        format!("pddl.actions.{}.args[{k}]", m.action),
                        format!(
                            "'{name}' of the problem {} can be this parameter, but it is not {what}",
                            spec.problem.display()
                        ),
                    ));
                }
            }
        }
    }
    Ok(all.into_iter().map(|(n, _)| n).collect())
}

/// The simulated cell, shared by the executor and the repair hook.
struct Sim<'a> {
    scenario: &'a Scenario,
    spec: &'a PddlSpec,
    cx: Context<'a>,
    reaches: Reaches,
    graph: ScenarioGraph,
    facts: Facts<'a>,
    symbolic: SimExecutor<'a>,
    geometric: BTreeSet<String>,
    state: State,
    steps: Vec<Step>,
    infos: Vec<TaskInfo>,
    entries: Vec<(usize, Vec<usize>, Vec<chain::ChosenMeetPoint>)>,
    /// object → (arm, grasp) holding it.
    held: HashMap<usize, (usize, Grasp)>,
    reports: Vec<StepReport>,
    pending_events: Vec<String>,
    fired: Vec<bool>,
    dispatched: usize,
    clock: f64,
    remaining: Vec<PddlStep>,
    facts_s: f64,
    /// The last failed action's reason and planning time (for the repair hook).
    failure: Option<(String, f64)>,
    /// Steps that could not be repaired, with the world they failed in.
    hopeless: Vec<(PddlStep, Facts_)>,
    error: Option<PlanError>,
    /// The grounded task, for the ordering and durations of the executed actions (set once
    /// the geometric initial state is known).
    timing: Option<Timing>,
    /// The executed actions' steps, in dispatch order.
    spans: Vec<Span>,
    /// Reach facts that failed actions disproved (with the arm): left out of the world until
    /// that arm's base moves or the static world changes. An empty place's reach is computed
    /// for any object shape; the failure shows the one that goes there cannot.
    learned: Vec<(GroundAtom, usize)>,
    /// The obstacles scripted events have added so far (the SSG's obstacle costs count them).
    added: Vec<crate::scenario::SolidSpec>,
    /// Objects the problem's goal names: the un-clutter repair does not move them.
    pinned: BTreeSet<usize>,
    /// What the un-clutter repair failed at (the object, where it was to end, the symbolic
    /// world): not tried again for another step with the same aim in the same world.
    unclutter_failed: Vec<(usize, String, Facts_)>,
    /// The planner of the un-clutter repair's guide relay: the scenario's, its paths
    /// simplified (shortcuts pass through only what is really in the way).
    guide: &'a PlannerConfig,
}

/// What orders the executed actions on the clock: taskplan's interference rule over the
/// grounded task (the rule its temporal scheduler uses), and the durative actions' durations.
struct Timing {
    task: taskplan::Task,
    options: ScheduleOptions,
}

impl Timing {
    fn op(&self, step: &PddlStep) -> Option<taskplan::OpId> {
        self.task
            .find_operator(&format!("{} {}", step.action, step.args.join(" ")))
    }

    /// Whether an action that ran as `earlier` must end before `later` starts: they
    /// interfere, or either is unknown to the grounded task (then they stay in order).
    fn orders(&self, earlier: Option<taskplan::OpId>, later: Option<taskplan::OpId>) -> bool {
        match (earlier, later) {
            (Some(a), Some(b)) => taskplan::temporal::interferes(&self.task, a, b, &self.options),
            _ => true,
        }
    }

    /// The domain's duration of a durative action (`None` in a classical domain).
    fn duration(&self, op: Option<taskplan::OpId>) -> Option<f64> {
        let op = op?;
        self.task.operators[op]
            .temporal
            .as_ref()
            .map(|_| taskplan::temporal::duration(&self.task, op, &self.options))
    }
}

/// One executed action: its operator and its steps.
struct Span {
    op: Option<taskplan::OpId>,
    steps: std::ops::Range<usize>,
}

/// What an action asks of the arms, resolved to indices.
#[derive(Debug, Clone)]
struct Resolved {
    motion: ActionMotion,
    arm: Option<usize>,
    giver: Option<usize>,
    taker: Option<usize>,
    object: Option<usize>,
    place: Option<usize>,
}

impl<'a> Sim<'a> {
    fn robot_index(&self, name: &str) -> Option<usize> {
        let id = self.spec.id(name);
        self.cx.world.robot_ids().position(|r| r == id)
    }

    fn object_index(&self, name: &str) -> Option<usize> {
        let id = self.spec.id(name);
        self.scenario.objects.iter().position(|o| o.solid.id == id)
    }

    fn resolve(&self, step: &PddlStep) -> Option<Resolved> {
        let m = self.spec.actions.iter().find(|m| m.action == step.action)?;
        let mut r = Resolved {
            motion: m.motion,
            arm: None,
            giver: None,
            taker: None,
            object: None,
            place: None,
        };
        for (role, arg) in m.args.iter().zip(&step.args) {
            match role {
                Role::Arm => r.arm = self.robot_index(arg),
                Role::Giver => r.giver = self.robot_index(arg),
                Role::Taker => r.taker = self.robot_index(arg),
                Role::Object => r.object = self.object_index(arg),
                Role::Place => r.place = self.spec.places.iter().position(|(p, _)| p == arg),
                Role::Ignored | Role::Blocker => {}
            }
        }
        Some(r)
    }

    /// The symbolic world with its geometric facts recomputed.
    fn refresh(&mut self, world: &Facts_) -> Result<Facts_, PlanError> {
        let t = Instant::now();
        let mut w: Facts_ = world
            .iter()
            .filter(|a| !self.geometric.contains(&a.pred))
            .cloned()
            .collect();
        let state = self.state.clone();
        w.extend(self.facts.compute(&mut self.cx, &state)?);
        for (a, _) in &self.learned {
            w.remove(a);
        }
        self.facts_s += t.elapsed().as_secs_f64();
        Ok(w)
    }

    /// Where `object` should be able to be put down next by its holder: the place of the next
    /// remaining `place` step for it.
    fn next_place(&self, object: usize) -> Option<Isometry3<f64>> {
        for s in &self.remaining {
            let r = self.resolve(s)?;
            if r.object == Some(object) {
                return match (r.motion, r.place) {
                    (ActionMotion::Place, Some(p)) => Some(self.facts.stand(object, p)),
                    _ => None,
                };
            }
        }
        None
    }

    /// Plans one leg set through `chain` and, when it works, commits it: steps appended, the
    /// state moved on, the holder recorded. `Err(failures)` when it does not.
    fn commit(
        &mut self,
        object: usize,
        chain: &[usize],
        finish: &Finish,
    ) -> Result<Result<f64, Vec<LegFailure>>, PlanError> {
        let held = self
            .held
            .get(&object)
            .filter(|(a, _)| *a == chain[0])
            .map(|(_, g)| g.clone());
        let task = self.infos.len();
        let mut failures = Vec::new();
        let legs = chain::plan_task(
            &mut self.cx,
            task,
            object,
            held.as_ref(),
            finish,
            chain,
            &self.state,
            self.steps.len(),
            &mut failures,
        )?;
        let Some(legs) = legs else {
            return Ok(Err(failures));
        };
        let duration: f64 = legs
            .steps
            .iter()
            .map(|s| match &s.what {
                StepKind::Motion { trajectory, .. } => trajectory.duration(),
                StepKind::Event { wait, .. } => *wait,
                _ => 0.0,
            })
            .sum();
        self.state = legs.end;
        self.steps.extend(legs.steps);
        let id = self.scenario.objects[object].solid.id.clone();
        let end_pose = self.state.object_pose(&self.cx.world, &id)?;
        self.infos.push(TaskInfo {
            object: id,
            goal: end_pose,
            start_time: 0.0,
        });
        self.entries.push((task, chain.to_vec(), legs.meet_points));
        self.held.remove(&object);
        let keeper = legs.held.as_ref().map(|_| *chain.last().expect("an arm"));
        if let Some(g) = legs.held {
            self.held
                .insert(object, (*chain.last().expect("an arm"), g));
        }
        // The arms that let go go home, freeing the cell for the arms that work next (the
        // thesis's retreat); one that finds no path stays where it is.
        let mut duration = duration;
        let mut seen = Vec::new();
        for &r in chain {
            if Some(r) == keeper || seen.contains(&r) || self.held.values().any(|(a, _)| *a == r) {
                continue;
            }
            seen.push(r);
            let Some(home) = self.scenario.robots[r].start.clone() else {
                continue;
            };
            let id = self.cx.robot(r);
            let here = self.state.configuration(&self.cx.world, &id)?.to_vec();
            if here.iter().zip(&home).all(|(a, b)| (a - b).abs() < 1e-6) {
                continue;
            }
            if let Some((steps, end)) = chain::retreat_home(
                &mut self.cx,
                task,
                object,
                r,
                &home,
                &self.state,
                self.steps.len(),
            )? {
                duration += steps
                    .iter()
                    .map(|s| match &s.what {
                        StepKind::Motion { trajectory, .. } => trajectory.duration(),
                        _ => 0.0,
                    })
                    .sum::<f64>();
                self.state = end;
                self.steps.extend(steps);
            }
        }
        self.clock += duration;
        Ok(Ok(duration))
    }

    /// Runs the motions of one action.
    fn execute_step(
        &mut self,
        step: &PddlStep,
    ) -> Result<Result<(Vec<usize>, f64), String>, PlanError> {
        let Some(r) = self.resolve(step) else {
            return Ok(Err(format!("{step}: no motion mapping")));
        };
        let need = |x: Option<usize>, what: &str| x.ok_or_else(|| format!("{step}: no {what}"));
        let (chain, finish, object) = match r.motion {
            ActionMotion::None => return Ok(Ok((Vec::new(), 0.0))),
            ActionMotion::Pick => {
                let (a, o) = match (need(r.arm, "arm"), need(r.object, "object")) {
                    (Ok(a), Ok(o)) => (a, o),
                    (Err(e), _) | (_, Err(e)) => return Ok(Err(e)),
                };
                if self.held.contains_key(&o) {
                    return Ok(Err(format!("{step}: the object is held")));
                }
                (vec![a], Finish::Hold(self.next_place(o)), o)
            }
            ActionMotion::Place => {
                let (a, o, p) = match (
                    need(r.arm, "arm"),
                    need(r.object, "object"),
                    need(r.place, "place"),
                ) {
                    (Ok(a), Ok(o), Ok(p)) => (a, o, p),
                    (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => return Ok(Err(e)),
                };
                if self.held.get(&o).map(|h| h.0) != Some(a) {
                    return Ok(Err(format!("{step}: the arm does not hold the object")));
                }
                (vec![a], Finish::Place(self.facts.stand(o, p)), o)
            }
            ActionMotion::Carry => {
                let (a, o, p) = match (
                    need(r.arm, "arm"),
                    need(r.object, "object"),
                    need(r.place, "place"),
                ) {
                    (Ok(a), Ok(o), Ok(p)) => (a, o, p),
                    (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => return Ok(Err(e)),
                };
                if self.held.contains_key(&o) {
                    return Ok(Err(format!("{step}: the object is held")));
                }
                (vec![a], Finish::Place(self.facts.stand(o, p)), o)
            }
            ActionMotion::Handover => {
                let (g, t, o) = match (
                    need(r.giver, "giver"),
                    need(r.taker, "taker"),
                    need(r.object, "object"),
                ) {
                    (Ok(g), Ok(t), Ok(o)) => (g, t, o),
                    (Err(e), _, _) | (_, Err(e), _) | (_, _, Err(e)) => return Ok(Err(e)),
                };
                if self.held.get(&o).map(|h| h.0) != Some(g) {
                    return Ok(Err(format!("{step}: the giver does not hold the object")));
                }
                (vec![g, t], Finish::Hold(self.next_place(o)), o)
            }
        };
        self.cx.failure_budget = Some(MAX_FAILED_QUERIES);
        let done = self.commit(object, &chain, &finish);
        self.cx.failure_budget = None;
        match done? {
            Ok(d) => Ok(Ok((chain, d))),
            Err(f) => Ok(Err(f
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; "))),
        }
    }

    /// The arms holding an object other than `object`.
    fn busy_arms(&self, object: usize) -> BTreeSet<usize> {
        self.held
            .iter()
            .filter(|(o, _)| **o != object)
            .map(|(_, (a, _))| *a)
            .collect()
    }

    /// Chains of free arms from the object (where it rests, or its holder) to `end` (an
    /// arm, or the arms reaching a point), in the order of the scenario's `[plan] route`
    /// rule as `relay plan` ranks its routes (the SSG's cost of the chain, then fewest arms):
    /// fewest arms first for `fewest_handovers`.
    fn relay_chains(&self, object: usize, end: &RelayEnd) -> Result<Vec<Vec<usize>>, PlanError> {
        let world = &self.cx.world;
        let id = &self.scenario.objects[object].solid.id;
        let n = self.graph.arms.len();
        let busy = self.busy_arms(object);
        let starts: Vec<usize> = match self.held.get(&object) {
            Some((a, _)) => vec![*a],
            None => {
                let p = Point3::from(self.state.object_pose(world, id)?.translation.vector);
                (0..n)
                    .filter(|r| !busy.contains(r) && self.graph.arms[*r].reach.contains(&p))
                    .collect()
            }
        };
        let goal = |r: usize| match end {
            RelayEnd::Hand(a) => r == *a,
            RelayEnd::At(p) => self.graph.arms[r]
                .reach
                .contains(&Point3::from(p.translation.vector)),
        };
        let neighbours: Vec<Vec<usize>> = (0..n)
            .map(|r| {
                self.graph
                    .graph
                    .neighbors(self.graph.arms[r].id)
                    .unwrap_or_default()
                    .into_iter()
                    .map(|x| x.0 as usize)
                    .filter(|x| !busy.contains(x))
                    .collect()
            })
            .collect();
        // Under an obstacle rule a longer chain may cost less: enumerate more, rank, keep the
        // best.
        let cost = crate::pipeline::route_cost(self.scenario.plan.route);
        let ranked = self.scenario.plan.route != crate::scenario::RouteRule::FewestHandovers;
        let wanted = if ranked {
            MAX_RELAY_CANDIDATES
        } else {
            MAX_RELAY_ROUTES
        };
        // Breadth-first enumeration of simple paths, shortest first.
        let mut out = Vec::new();
        let mut frontier: Vec<Vec<usize>> = starts.iter().map(|&s| vec![s]).collect();
        while !frontier.is_empty() && out.len() < wanted {
            let mut next = Vec::new();
            for path in frontier {
                let last = *path.last().expect("non-empty");
                if goal(last) {
                    out.push(path.clone());
                    if out.len() == wanted {
                        break;
                    }
                }
                for &b in &neighbours[last] {
                    // A simple path, or back to its first arm to end a regrasp (the holder
                    // hands the object on and takes it back with another grasp).
                    let regrasp = b == path[0] && path.len() >= 2 && goal(b);
                    if (!path.contains(&b) || regrasp) && next.len() < 10_000 {
                        let mut p = path.clone();
                        p.push(b);
                        next.push(p);
                    }
                }
            }
            frontier = next;
        }
        if ranked {
            // The SSG's cost of each chain (ssg::SharedSpaceGraph::sequence_cost, the measure
            // of relay plan's routes); a stable sort keeps fewer arms first among equals.
            let arms = &self.graph.arms;
            let mut costed: Vec<(f64, Vec<usize>)> = out
                .into_iter()
                .map(|c| {
                    let ids: Vec<ssg::ArmId> = c.iter().map(|&r| arms[r].id).collect();
                    let k = self.graph.graph.sequence_cost(&ids, &cost);
                    (k.unwrap_or(f64::INFINITY), c)
                })
                .collect();
            costed.sort_by(|a, b| a.0.total_cmp(&b.0));
            out = costed
                .into_iter()
                .take(MAX_RELAY_ROUTES)
                .map(|(_, c)| c)
                .collect();
        }
        Ok(out)
    }

    /// What a relay for `step` must bring about: its object, where the object must end (an
    /// arm's hand or a place) and how the last arm finishes; `Err(why)` for an action that
    /// has none.
    fn relay_goal(&self, step: &PddlStep) -> Result<(usize, RelayEnd, Finish), String> {
        let Some(r) = self.resolve(step) else {
            return Err("no motion mapping".into());
        };
        match r.motion {
            ActionMotion::None => Err("a symbolic action has no relay".into()),
            ActionMotion::Pick | ActionMotion::Handover => {
                let (Some(o), Some(a)) = (r.object, r.arm.or(r.taker)) else {
                    return Err("the action names no arm or object of the scenario".into());
                };
                Ok((o, RelayEnd::Hand(a), Finish::Hold(self.next_place(o))))
            }
            ActionMotion::Place | ActionMotion::Carry => {
                let (Some(o), Some(p)) = (r.object, r.place) else {
                    return Err("the action names no object or place of the scenario".into());
                };
                let at = self.facts.stand(o, p);
                Ok((o, RelayEnd::At(at), Finish::Place(at)))
            }
        }
    }

    /// An arm relay bringing about what `step` was for. `Ok(Some(arms))` when one worked.
    fn relay(&mut self, step: &PddlStep) -> Result<Result<Vec<usize>, String>, PlanError> {
        let (object, end, finish) = match self.relay_goal(step) {
            Ok(g) => g,
            Err(why) => return Ok(Err(why)),
        };
        let chains = self.relay_chains(object, &end)?;
        if chains.is_empty() {
            return Ok(Err(
                "no chain of free arms reaches from the object to where the action needs it (SSG)"
                    .into(),
            ));
        }
        self.cx.failure_budget = Some(MAX_FAILED_QUERIES);
        let out = self.relay_through(object, &end, &finish, chains);
        self.cx.failure_budget = None;
        out
    }

    /// [`Sim::relay`] through `chains`, in order.
    fn relay_through(
        &mut self,
        object: usize,
        end: &RelayEnd,
        finish: &Finish,
        chains: Vec<Vec<usize>>,
    ) -> Result<Result<Vec<usize>, String>, PlanError> {
        let mut why = Vec::new();
        let mut planned = 0;
        for c in chains {
            if planned == MAX_PLANNED_RELAYS {
                break;
            }
            // The first arm must really hold it where it rests; the last really put it down.
            let oid = self.scenario.objects[object].solid.id.clone();
            if !self.held.contains_key(&object) {
                let pose = self.state.object_pose(&self.cx.world, &oid)?;
                if !chain::can_hold_at(&mut self.cx, &self.state, c[0], object, &pose, None)? {
                    why.push(format!(
                        "{} cannot hold it where it is",
                        self.cx.robot(c[0])
                    ));
                    continue;
                }
            }
            if let RelayEnd::At(p) = end {
                let last = *c.last().expect("an arm");
                if !chain::can_hold_at(&mut self.cx, &self.state, last, object, p, None)? {
                    why.push(format!(
                        "{} cannot hold it at the place",
                        self.cx.robot(last)
                    ));
                    continue;
                }
            }
            planned += 1;
            match self.commit(object, &c, finish)? {
                Ok(_) => return Ok(Ok(c)),
                Err(f) => why.extend(f.iter().map(ToString::to_string)),
            }
        }
        Ok(Err(why.join("; ")))
    }

    /// Whether an arm holds the object `step` is about.
    fn holds_object_of(&self, step: &PddlStep) -> bool {
        self.resolve(step)
            .and_then(|r| r.object)
            .is_some_and(|o| self.held.contains_key(&o))
    }

    /// What [`Sim::commit`] changes, to take back a put-down whose relay failed.
    fn save(&self) -> Saved {
        Saved {
            state: self.state.clone(),
            steps: self.steps.len(),
            infos: self.infos.len(),
            entries: self.entries.len(),
            held: self.held.clone(),
            clock: self.clock,
        }
    }

    fn restore(&mut self, saved: Saved) {
        self.state = saved.state;
        self.steps.truncate(saved.steps);
        self.infos.truncate(saved.infos);
        self.entries.truncate(saved.entries);
        self.held = saved.held;
        self.clock = saved.clock;
    }

    /// Per place of `[pddl.places]`, whether an object stands there now.
    fn occupied_places(&self) -> Result<Vec<bool>, PlanError> {
        let mut occupied = vec![false; self.spec.places.len()];
        for o in 0..self.scenario.objects.len() {
            if let Some(p) = self.facts.place_of(&self.cx, &self.state, o)? {
                occupied[p] = true;
            }
        }
        Ok(occupied)
    }

    /// Where `holder` may put `object` down for a regrasp: free places of `[pddl.places]`,
    /// the object standing there turned about the place's vertical by one of
    /// [`REGRASP_TURNS`] (the `at` fact asks only where it stands), that the holder can put
    /// it down at with its grasp `grasp` in the current world (held there and above it) and
    /// where it could be taken another way: an arm that ends the relay (`end`) can hold it
    /// there, or some free arm can with a grasp whose approach axis is not the held one's.
    /// At most [`MAX_REGRASP_PLACES`], those an ending arm can hold first, then unturned
    /// before turned, then nearest to the object. `skip`: a place not to use (the step's
    /// own goal).
    fn regrasp_places(
        &mut self,
        object: usize,
        holder: usize,
        grasp: &Grasp,
        end: &RelayEnd,
        skip: Option<usize>,
    ) -> Result<Vec<(usize, f64, Isometry3<f64>)>, PlanError> {
        let world = self.cx.world.clone();
        let id = self.scenario.objects[object].solid.id.clone();
        let here = self.state.object_pose(&world, &id)?.translation.vector;
        let occupied = self.occupied_places()?;
        let busy = self.busy_arms(object);
        let free: Vec<usize> = (0..self.graph.arms.len())
            .filter(|r| !busy.contains(r))
            .collect();
        // The arms that can end the relay: the hand it ends in, or the free arms that can
        // hold the object at the goal.
        let enders: Vec<usize> = match end {
            RelayEnd::Hand(a) => vec![*a],
            RelayEnd::At(goal) => {
                let mut out = Vec::new();
                for &r in &free {
                    let at = Point3::from(goal.translation.vector);
                    if self.graph.arms[r].reach.contains(&at)
                        && chain::can_hold_at(&mut self.cx, &self.state, r, object, goal, None)?
                    {
                        out.push(r);
                    }
                }
                out
            }
        };
        let grasps = chain::grasps_of(&self.cx, object)?;
        let n_grasps = self.scenario.objects[object].grasps.len();
        let mut found: Vec<(bool, usize, f64, usize, f64, Isometry3<f64>)> = Vec::new();
        for (p, &taken) in occupied.iter().enumerate() {
            if taken || Some(p) == skip {
                continue;
            }
            let stand = self.facts.stand(object, p);
            let at = Point3::from(stand.translation.vector);
            if !self.graph.arms[holder].reach.contains(&at) {
                continue;
            }
            for (k, turn) in REGRASP_TURNS.iter().enumerate() {
                let pose = stand
                    * nalgebra::UnitQuaternion::from_axis_angle(
                        &nalgebra::Vector3::z_axis(),
                        *turn,
                    );
                if !chain::can_place(&mut self.cx, &self.state, holder, object, &pose, grasp)? {
                    tracing::debug!(
                        place = %self.spec.places[p].0,
                        turn = turn.to_degrees(),
                        "regrasp: the holder cannot put it down there"
                    );
                    continue;
                }
                let mut direct = false;
                for &e in &enders {
                    if e != holder
                        && self.graph.arms[e].reach.contains(&at)
                        && chain::can_hold_at(&mut self.cx, &self.state, e, object, &pose, None)?
                    {
                        direct = true;
                        break;
                    }
                }
                let mut other = false;
                if !direct {
                    let held_axis = (pose * grasp.pose).rotation * nalgebra::Vector3::z();
                    'arms: for &a in &free {
                        if !self.graph.arms[a].reach.contains(&at) {
                            continue;
                        }
                        for g in grasps.iter().take(n_grasps) {
                            let axis = (pose * g.pose).rotation * nalgebra::Vector3::z();
                            if axis.dot(&held_axis) < REGRASP_AXIS_COS
                                && chain::can_hold_at(
                                    &mut self.cx,
                                    &self.state,
                                    a,
                                    object,
                                    &pose,
                                    Some(g),
                                )?
                            {
                                other = true;
                                break 'arms;
                            }
                        }
                    }
                }
                tracing::debug!(
                    place = %self.spec.places[p].0,
                    turn = turn.to_degrees(),
                    direct,
                    other,
                    "regrasp candidate"
                );
                if direct || other {
                    let d = (stand.translation.vector - here).norm();
                    found.push((!direct, usize::from(k > 0), d, p, *turn, pose));
                    // One turn per place: the first that works.
                    break;
                }
            }
        }
        found.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.total_cmp(&b.2)));
        Ok(found
            .into_iter()
            .take(MAX_REGRASP_PLACES)
            .map(|(_, _, _, p, turn, pose)| (p, turn.to_degrees(), pose))
            .collect())
    }

    /// The put-down regrasp, for a step whose object an arm holds and that no relay from
    /// that arm brings about: the holder puts the object down at a free place it reaches
    /// (see [`Sim::regrasp_places`]) and goes home, then a relay is planned from the object
    /// resting there (any arm reaching it may take it, with any grasp: the holder too, with
    /// another). One budget of [`MAX_FAILED_QUERIES`] failed motion queries covers every
    /// place tried; a put-down whose relay fails is taken back. `Ok(Ok(arms, regrasp))`
    /// when one worked: the holder, then the relay's chain.
    fn regrasp(
        &mut self,
        step: &PddlStep,
    ) -> Result<Result<(Vec<usize>, Regrasp), String>, PlanError> {
        let (object, end, finish) = match self.relay_goal(step) {
            Ok(g) => g,
            Err(why) => return Ok(Err(why)),
        };
        let Some((holder, grasp)) = self.held.get(&object).cloned() else {
            return Ok(Err("no arm holds the object".into()));
        };
        let skip = match end {
            RelayEnd::At(_) => self.resolve(step).and_then(|r| r.place),
            RelayEnd::Hand(_) => None,
        };
        let places = self.regrasp_places(object, holder, &grasp, &end, skip)?;
        if places.is_empty() {
            return Ok(Err(format!(
                "no free place where {} can put it down",
                self.cx.robot(holder)
            )));
        }
        self.cx.failure_budget = Some(MAX_FAILED_QUERIES);
        let out = self.regrasp_at(object, holder, &grasp, &end, &finish, places);
        self.cx.failure_budget = None;
        out
    }

    /// [`Sim::regrasp`] at `places` (place, turn in degrees, pose), in order.
    fn regrasp_at(
        &mut self,
        object: usize,
        holder: usize,
        grasp: &Grasp,
        end: &RelayEnd,
        finish: &Finish,
        places: Vec<(usize, f64, Isometry3<f64>)>,
    ) -> Result<Result<(Vec<usize>, Regrasp), String>, PlanError> {
        let mut why = Vec::new();
        for (p, turn, pose) in places {
            let name = self.spec.places[p].0.clone();
            let saved = self.save();
            match self.commit(object, &[holder], &Finish::Place(pose))? {
                Ok(_) => {}
                Err(f) => {
                    why.push(format!(
                        "putting it down at {name}: {}",
                        f.iter()
                            .map(ToString::to_string)
                            .collect::<Vec<_>>()
                            .join("; ")
                    ));
                    continue;
                }
            }
            let first = self.steps.len();
            let chains = self.relay_chains(object, end)?;
            let relayed = if chains.is_empty() {
                Err("no chain of free arms from there (SSG)".to_owned())
            } else {
                self.relay_through(object, end, finish, chains)?
            };
            match relayed {
                Ok(chain) => {
                    let taken = self.steps[first..].iter().find_map(|s| match &s.what {
                        StepKind::Event {
                            action: GraspAction::Attach,
                            grasp,
                            ..
                        } => Some((s.arm, grasp.clone())),
                        _ => None,
                    });
                    let (picker, picker_grasp) = taken.unwrap_or((chain[0], String::new()));
                    let regrasp = Regrasp {
                        arm: self.cx.robot(holder),
                        grasp: grasp.id.clone(),
                        place: name,
                        turn_deg: turn,
                        picker: self.cx.robot(picker),
                        picker_grasp,
                    };
                    let mut arms = vec![holder];
                    arms.extend(chain);
                    return Ok(Ok((arms, regrasp)));
                }
                Err(w) => {
                    why.push(format!("put down at {name}: {w}"));
                    self.restore(saved);
                }
            }
        }
        Ok(Err(why.join("; ")))
    }

    /// Applies the events due before the next dispatch.
    fn fire_events(&mut self) -> Result<bool, PlanError> {
        let mut changed = false;
        for (i, e) in self.scenario.events.iter().enumerate() {
            if self.fired[i] {
                continue;
            }
            let due = match e.at {
                EventTime::Step(k) => k as usize <= self.dispatched + 1,
                EventTime::Time(t) => t <= self.clock,
            };
            if !due {
                continue;
            }
            self.fired[i] = true;
            changed = true;
            let world = self.cx.world.clone();
            let mut added = None;
            let (bases, objects, text) = match &e.action {
                EventAction::MoveObject { object, pose } => {
                    let o = self
                        .scenario
                        .objects
                        .iter()
                        .position(|x| x.solid.id == *object)
                        .expect("the scenario checks event objects");
                    if self.held.contains_key(&o) {
                        self.pending_events
                            .push(format!("events[{i}]: {object} is held; not moved"));
                        continue;
                    }
                    self.state.set_object_pose(&world, object, *pose)?;
                    (
                        Vec::new(),
                        vec![(o, *pose)],
                        format!("events[{i}]: move_object {object}"),
                    )
                }
                EventAction::MoveBase { robots, pose } => {
                    let mut bases = Vec::new();
                    for r in robots {
                        let k = world.robot_ids().position(|x| x == r).expect("checked");
                        self.state.set_base_pose(&world, r, *pose)?;
                        bases.push((k, *pose));
                    }
                    self.graph = self.graph_now()?;
                    self.cx.arms = self.graph.arms.clone();
                    let moved: Vec<usize> = bases.iter().map(|(k, _)| *k).collect();
                    self.facts.bases_moved(&moved);
                    self.learned.retain(|(_, r)| !moved.contains(r));
                    (
                        bases,
                        Vec::new(),
                        format!("events[{i}]: move_base {}", robots.join(",")),
                    )
                }
                EventAction::AddObstacle(solid) => {
                    let mut w = (*self.cx.world).clone();
                    w.add_obstacle(&solid.id, solid.geometry.clone(), solid.pose)
                        .map_err(|e| {
                            scen_err(
                                self.scenario,
                                format!("events[{i}].obstacle"),
                                e.to_string(),
                            )
                        })?;
                    let w = Arc::new(w);
                    self.cx.world = w.clone();
                    // Worlds derived from the old one (hands allowed to touch objects) and
                    // every reach fact are stale now.
                    self.cx.touch_worlds.clear();
                    self.facts.world_changed();
                    self.learned.clear();
                    self.added.push(solid.clone());
                    self.graph = self.graph_now()?;
                    self.cx.arms = self.graph.arms.clone();
                    added = Some((w, solid.id.clone()));
                    (
                        Vec::new(),
                        Vec::new(),
                        format!("events[{i}]: add_obstacle {}", solid.id),
                    )
                }
            };
            let task = self.clock_task();
            self.steps.push(Step {
                arm: 0,
                task,
                deps: Vec::new(),
                what: StepKind::Change {
                    event: i,
                    bases,
                    objects,
                    world: added,
                },
            });
            self.pending_events.push(text);
        }
        Ok(changed)
    }

    /// The SSG with every base where the state has it.
    fn graph_now(&self) -> Result<ScenarioGraph, PlanError> {
        Ok(ScenarioGraph::build_in(
            self.scenario,
            &self.cx.world,
            &self.reaches,
            &self.state,
            &self.added,
        )?)
    }

    /// The reach facts that `step`'s failure (its motions and every relay) disproves: the
    /// `reachable` facts of its arm and place that `world` holds. A handover's arm is its
    /// taker, and its place the position argument the action names (the place both arms
    /// were to reach: the domain's witness that they meet), when it names one. Recorded in
    /// [`Sim::learned`]; returned for the re-plan.
    fn learn(&mut self, step: &PddlStep, world: &Facts_) -> Vec<GroundAtom> {
        let Some(r) = self.resolve(step) else {
            return Vec::new();
        };
        let Some(m) = self.spec.actions.iter().find(|m| m.action == step.action) else {
            return Vec::new();
        };
        let name_of = |role: Role| {
            m.args
                .iter()
                .zip(&step.args)
                .find(|(x, _)| **x == role)
                .map(|(_, a)| a.clone())
        };
        let is_place = |a: &String| self.spec.places.iter().any(|(p, _)| p == a);
        let (arm, arm_name, place_name) = match r.motion {
            ActionMotion::Handover => (
                r.taker,
                name_of(Role::Taker),
                step.args.iter().find(|a| is_place(a)).cloned(),
            ),
            _ => (r.arm, name_of(Role::Arm), name_of(Role::Place)),
        };
        let (Some(arm), Some(arm_name), Some(place_name)) = (arm, arm_name, place_name) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for g in self
            .spec
            .geometric
            .iter()
            .filter(|g| g.test == GeoTest::Reachable)
        {
            let args: Vec<String> = g
                .args
                .iter()
                .map(|role| match role {
                    Role::Place => place_name.clone(),
                    _ => arm_name.clone(),
                })
                .collect();
            let atom = GroundAtom {
                pred: g.predicate.clone(),
                args,
            };
            if world.contains(&atom) && !self.learned.iter().any(|(a, _)| *a == atom) {
                self.learned.push((atom.clone(), arm));
                out.push(atom);
            }
        }
        out
    }

    /// The task index the clock's own steps (events, waits) belong to.
    fn clock_task(&mut self) -> usize {
        if self.infos.is_empty() {
            // A task entry for the steps before the first action.
            self.infos.push(TaskInfo {
                object: String::new(),
                goal: Isometry3::identity(),
                start_time: 0.0,
            });
        }
        self.infos.len() - 1
    }

    /// The steps of the earlier actions that `step` must follow (see [`Timing::orders`]).
    fn action_deps(&self, step: &PddlStep) -> Vec<usize> {
        let timing = self.timing.as_ref();
        let op = timing.and_then(|t| t.op(step));
        self.spans
            .iter()
            .filter(|s| timing.is_none_or(|t| t.orders(s.op, op)))
            .flat_map(|s| s.steps.clone())
            .collect()
    }

    /// Closes the action `step` whose steps begin at `first` and whose motions took
    /// `moving` s one after another: its steps wait for the earlier actions it must follow
    /// (`deps`), and a durative action keeps its arm (`arm`; none for a symbolic action)
    /// busy until its domain duration has passed. Returns the action's time on the
    /// sequential clock.
    fn close_action(
        &mut self,
        step: &PddlStep,
        first: usize,
        deps: &[usize],
        arm: Option<usize>,
        moving: f64,
    ) -> f64 {
        let op = self.timing.as_ref().and_then(|t| t.op(step));
        let pad = self
            .timing
            .as_ref()
            .and_then(|t| t.duration(op))
            .map_or(0.0, |d| (d - moving).max(0.0));
        // A symbolic action always leaves a step (of zero length in a classical domain), so
        // that what follows it also follows what it followed.
        if pad > 1e-9 || arm.is_none() {
            let task = self.clock_task();
            self.steps.push(Step {
                arm: arm.unwrap_or(NO_ARM),
                task,
                deps: (first..self.steps.len()).collect(),
                what: StepKind::Wait { duration: pad },
            });
            self.clock += pad;
        }
        for k in first..self.steps.len() {
            self.steps[k].deps.extend_from_slice(deps);
        }
        self.spans.push(Span {
            op,
            steps: first..self.steps.len(),
        });
        moving + pad
    }

    fn report(
        &mut self,
        step: &PddlStep,
        outcome: Outcome,
        arms: &[usize],
        ms: f64,
        exec: f64,
        why: Option<String>,
    ) {
        let names = arms.iter().map(|&r| self.cx.robot(r)).collect();
        let events = std::mem::take(&mut self.pending_events);
        let span = match outcome {
            Outcome::Done | Outcome::Repaired => self.spans.last().map(|s| s.steps.clone()),
            Outcome::Replanned | Outcome::Failed => None,
        };
        self.reports.push(StepReport {
            step: self.reports.len() + 1,
            action: step.to_string(),
            outcome,
            arms: names,
            planning_ms: ms,
            execution_s: exec,
            start_s: None,
            end_s: None,
            span,
            events,
            why,
            regrasp: None,
            cleared: Vec::new(),
        });
    }
}

enum RelayEnd {
    Hand(usize),
    At(Isometry3<f64>),
}

/// The part of [`Sim`] that [`Sim::commit`] changes.
struct Saved {
    state: State,
    steps: usize,
    infos: usize,
    entries: usize,
    held: HashMap<usize, (usize, Grasp)>,
    clock: f64,
}

struct Exec<'r, 'a>(&'r RefCell<Sim<'a>>);
struct Fix<'r, 'a>(&'r RefCell<Sim<'a>>);

impl Executor for Exec<'_, '_> {
    fn execute(&mut self, step: &PddlStep, world: &Facts_) -> ExecReport {
        let mut sim = self.0.borrow_mut();
        let unchanged = ExecReport {
            success: false,
            world: world.clone(),
        };
        if sim.error.is_some() {
            return unchanged;
        }
        sim.dispatched += 1;
        let t = Instant::now();
        let first = sim.steps.len();
        let deps = sim.action_deps(step);
        match sim.execute_step(step) {
            Ok(Ok((arms, d))) => {
                let d = sim.close_action(step, first, &deps, arms.first().copied(), d);
                let mut w = world.clone();
                if let Err(e) = sim.symbolic.apply(step, &mut w, true) {
                    sim.error = Some(PlanError::Internal(e));
                    return unchanged;
                }
                match sim.refresh(&w) {
                    Ok(w) => {
                        let ms = t.elapsed().as_secs_f64() * 1e3;
                        sim.report(step, Outcome::Done, &arms, ms, d, None);
                        ExecReport {
                            success: true,
                            world: w,
                        }
                    }
                    Err(e) => {
                        sim.error = Some(e);
                        unchanged
                    }
                }
            }
            Ok(Err(why)) => {
                tracing::info!("{step} failed: {why}");
                sim.failure = Some((why, t.elapsed().as_secs_f64() * 1e3));
                unchanged
            }
            Err(e) => {
                sim.error = Some(e);
                unchanged
            }
        }
    }

    fn observe(
        &mut self,
        _next: &PddlStep,
        remaining: &[PddlStep],
        world: &Facts_,
    ) -> Option<Facts_> {
        let mut sim = self.0.borrow_mut();
        sim.remaining = remaining.to_vec();
        if sim.error.is_some() {
            return None;
        }
        match sim.fire_events().and_then(|changed| {
            if changed {
                sim.refresh(world).map(Some)
            } else {
                Ok(None)
            }
        }) {
            Ok(w) => w,
            Err(e) => {
                sim.error = Some(e);
                None
            }
        }
    }
}

impl Repair for Fix<'_, '_> {
    fn repair(&mut self, ctx: &RepairContext<'_>) -> RepairDecision {
        let mut sim = self.0.borrow_mut();
        if sim.error.is_some() {
            return RepairDecision::Replan;
        }
        let (mut why, mut ms) = match &ctx.cause {
            RepairCause::ActionFailed => sim.failure.take().unwrap_or_default(),
            RepairCause::FilterViolated(v) => (
                format!(
                    "filter facts false: {}",
                    v.iter()
                        .map(ToString::to_string)
                        .collect::<Vec<_>>()
                        .join(" ")
                ),
                0.0,
            ),
            RepairCause::PreconditionFalse(r) => (r.clone(), 0.0),
        };
        sim.remaining = ctx.remaining.to_vec();
        let t = Instant::now();
        let clock = sim.clock;
        let first = sim.steps.len();
        let deps = sim.action_deps(ctx.step);
        // No relay from the arm holding the object: it puts the object down and a relay
        // takes it from there (the put-down regrasp).
        let mut regrasp = None;
        let relayed = match sim.relay(ctx.step) {
            Ok(Err(relay)) if sim.holds_object_of(ctx.step) => match sim.regrasp(ctx.step) {
                Ok(Ok((arms, r))) => {
                    why = format!(
                        "{why}; no arm relay from its holder: {relay}; put-down regrasp: {} put it down at {}, {} took it again with grasp '{}'",
                        r.arm, r.place, r.picker, r.picker_grasp
                    );
                    regrasp = Some(r);
                    Ok(Ok(arms))
                }
                Ok(Err(put)) => Ok(Err(format!("{relay}; no put-down regrasp: {put}"))),
                Err(e) => Err(e),
            },
            other => other,
        };
        // Still none: resting objects in the way of a relay are moved first (un-clutter).
        let mut cleared = Vec::new();
        let relayed = match relayed {
            Ok(Err(failed)) => match sim.unclutter(ctx.step, ctx.world) {
                Ok(Ok((arms, c))) => {
                    let moved: Vec<String> = c
                        .iter()
                        .map(|c| {
                            format!(
                                "{} moved {} from {} to {}",
                                c.arms.join("→"),
                                c.object,
                                c.from.as_deref().unwrap_or("where it stood"),
                                c.to
                            )
                        })
                        .collect();
                    why = format!(
                        "{why}; no arm relay: {failed}; un-clutter: {}, then the relay ran",
                        moved.join(", ")
                    );
                    cleared = c;
                    Ok(Ok(arms))
                }
                Ok(Err(u)) => Ok(Err(format!("{failed}; no un-clutter: {u}"))),
                Err(e) => Err(e),
            },
            other => other,
        };
        match relayed {
            Ok(Ok(mut arms)) => {
                let moving = sim.clock - clock;
                sim.close_action(ctx.step, first, &deps, arms.first().copied(), moving);
                let mut w = ctx.world.clone();
                if let Err(e) = sim.symbolic.apply(ctx.step, &mut w, false) {
                    sim.error = Some(PlanError::Internal(e));
                    return RepairDecision::Replan;
                }
                match sim.refresh(&w) {
                    Ok(w) => {
                        ms += t.elapsed().as_secs_f64() * 1e3;
                        let d = sim.clock - clock;
                        let mut seen = BTreeSet::new();
                        arms.retain(|a| seen.insert(*a));
                        sim.report(ctx.step, Outcome::Repaired, &arms, ms, d, Some(why));
                        if let Some(last) = sim.reports.last_mut() {
                            last.regrasp = regrasp;
                            last.cleared = cleared;
                        }
                        RepairDecision::Achieved(w)
                    }
                    Err(e) => {
                        sim.error = Some(e);
                        RepairDecision::Replan
                    }
                }
            }
            Ok(Err(relay)) => {
                why = format!("{why}; no arm relay: {relay}");
                ms += t.elapsed().as_secs_f64() * 1e3;
                // The same step failing again in the same world: a re-plan would repeat it.
                let again = sim
                    .hopeless
                    .iter()
                    .any(|(s, w)| s == ctx.step && w == ctx.world);
                if again {
                    sim.report(ctx.step, Outcome::Failed, &[], ms, 0.0, Some(why.clone()));
                    return RepairDecision::Abort(format!(
                        "{} cannot run or be repaired, and re-planning chose it again: {why}",
                        ctx.step
                    ));
                }
                sim.hopeless.push((ctx.step.clone(), ctx.world.clone()));
                let learned = sim.learn(ctx.step, ctx.world);
                if learned.is_empty() {
                    sim.report(ctx.step, Outcome::Replanned, &[], ms, 0.0, Some(why));
                    return RepairDecision::Replan;
                }
                let mut w = ctx.world.clone();
                for a in &learned {
                    w.remove(a);
                }
                let learned: Vec<String> = learned.iter().map(ToString::to_string).collect();
                why = format!("{why}; re-planned without {}", learned.join(" "));
                sim.report(ctx.step, Outcome::Replanned, &[], ms, 0.0, Some(why));
                RepairDecision::ReplanFrom(w)
            }
            Err(e) => {
                sim.error = Some(e);
                RepairDecision::Replan
            }
        }
    }
}

/// Per place of the scenario's `[pddl.places]` and per object of the scenario, the robots
/// (indices) that reach that object standing there at the scenario's start (the `reachable`
/// test of module `facts`).
pub fn place_reach(scenario: &Scenario) -> Result<Vec<Vec<Vec<usize>>>, RunError> {
    let spec = scenario
        .pddl
        .as_ref()
        .ok_or_else(|| scen_err(scenario, "pddl", "the scenario has no [pddl] table"))?;
    let world = Arc::new(scenario.build_world()?);
    let initial = scenario.initial_state(&world)?;
    check_added_obstacles(scenario, &world)?;
    let limits = chain::timing_limits(scenario, &world)?;
    let reaches = Reaches::estimate(scenario, &world)?;
    let graph = ScenarioGraph::build_in(scenario, &world, &reaches, &initial, &[])?;
    let config = scenario.planner.clone();
    let mut cx = Context::new(
        scenario,
        &world,
        graph.arms.clone(),
        &config,
        &limits,
        scenario.planner.seed,
    );
    let mut facts = Facts::new(scenario, spec, Names::default());
    let mut out = Vec::with_capacity(spec.places.len());
    for p in 0..spec.places.len() {
        let mut per_object = Vec::new();
        for o in 0..scenario.objects.len() {
            let mut v = Vec::new();
            for r in 0..scenario.robots.len() {
                if facts.reachable(&mut cx, &initial, p, r, Some(o))? {
                    v.push(r);
                }
            }
            per_object.push(v);
        }
        out.push(per_object);
    }
    Ok(out)
}

/// Per place of the scenario's `[pddl.places]`: whether every object of the scenario could
/// stand there without touching a robot at its start (the others out of the way).
pub fn place_clear(scenario: &Scenario) -> Result<Vec<bool>, RunError> {
    let spec = scenario
        .pddl
        .as_ref()
        .ok_or_else(|| scen_err(scenario, "pddl", "the scenario has no [pddl] table"))?;
    let world = Arc::new(scenario.build_world()?);
    let mut state = scenario.initial_state(&world)?;
    for (k, o) in scenario.objects.iter().enumerate() {
        let away = facts::out_of_the_way(k, false);
        state
            .set_object_pose(&world, &o.solid.id, away)
            .map_err(PlanError::from)?;
    }
    let mut out = Vec::with_capacity(spec.places.len());
    for (_, place) in &spec.places {
        let mut clear = true;
        for o in &scenario.objects {
            let mut st = state.clone();
            let pose = facts::stand_pose(place, &o.solid.geometry, spec.clearance);
            st.set_object_pose(&world, &o.solid.id, pose)
                .map_err(PlanError::from)?;
            let scene = motion::scene::Scene::new(world.clone(), st).map_err(PlanError::from)?;
            for r in world.robot_ids() {
                let q = scene.configuration(r).map_err(PlanError::from)?.to_vec();
                if !scene.is_valid(r, &q).map_err(PlanError::from)? {
                    clear = false;
                }
            }
        }
        out.push(clear);
    }
    Ok(out)
}

impl std::fmt::Debug for Probe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Probe")
            .field("scenario", &self.scenario.name)
            .finish()
    }
}

/// Which robots can really hold an object where it stands, in the scenario's clutter: the
/// generator's feasibility check (a collision-free IK solution for some grasp, the hand
/// allowed to touch the object, every other object where it stands, the arms at their starts
/// and out of the way of the one asked).
pub struct Probe {
    scenario: Scenario,
    world: Arc<World>,
    state: State,
    limits: Vec<motion::timing::TimingLimits>,
    arms: Vec<crate::graph::ArmInfo>,
}

impl Probe {
    /// The scenario at its start.
    pub fn new(scenario: &Scenario) -> Result<Probe, RunError> {
        let world = Arc::new(scenario.build_world()?);
        let state = scenario.initial_state(&world)?;
        let limits = chain::timing_limits(scenario, &world)?;
        let reaches = Reaches::estimate(scenario, &world)?;
        let arms = ScenarioGraph::build_in(scenario, &world, &reaches, &state, &[])?.arms;
        Ok(Probe {
            scenario: scenario.clone(),
            world,
            state,
            limits,
            arms,
        })
    }

    /// Moves robot `r`'s base (arms on one base move together: call once per robot).
    pub fn move_base(&mut self, r: usize, pose: Isometry3<f64>) -> Result<(), RunError> {
        let id = self.scenario.robots[r].id.clone();
        self.state
            .set_base_pose(&self.world, &id, pose)
            .map_err(PlanError::from)?;
        let reaches = Reaches::estimate(&self.scenario, &self.world)?;
        self.arms =
            ScenarioGraph::build_in(&self.scenario, &self.world, &reaches, &self.state, &[])?.arms;
        Ok(())
    }

    /// The robots that can hold object `o` at `pose` (the others where they stand).
    pub fn holders(&mut self, o: usize, pose: &Isometry3<f64>) -> Result<Vec<usize>, RunError> {
        self.who(o, pose, false)
    }

    /// The robots that can put object `o` down at `pose`: hold it there and above it (backed
    /// off along the grasp's approach axis) with one grasp, as the place leg needs.
    pub fn placers(&mut self, o: usize, pose: &Isometry3<f64>) -> Result<Vec<usize>, RunError> {
        self.who(o, pose, true)
    }

    fn who(
        &mut self,
        o: usize,
        pose: &Isometry3<f64>,
        place: bool,
    ) -> Result<Vec<usize>, RunError> {
        let config = self.scenario.planner.clone();
        let mut cx = Context::new(
            &self.scenario,
            &self.world,
            self.arms.clone(),
            &config,
            &self.limits,
            self.scenario.planner.seed,
        );
        let mut out = Vec::new();
        for r in 0..self.scenario.robots.len() {
            let reach = self.arms[r].reach;
            let near = self.scenario.objects[o].grasps.iter().any(|(_, g)| {
                ((pose * g).translation.vector - reach.centre.coords).norm()
                    <= reach.radius * 1.1 + 0.02
            });
            if !near {
                continue;
            }
            let mut st = self.state.clone();
            for (k, id) in self.world.robot_ids().enumerate() {
                if k != r {
                    let away = facts::out_of_the_way(k, true);
                    st.set_base_pose(&self.world, id, away)
                        .map_err(PlanError::from)?;
                }
            }
            let ok = if place {
                let mut any = false;
                for g in chain::grasps_of(&cx, o)?
                    .iter()
                    .take(self.scenario.objects[o].grasps.len())
                {
                    if chain::can_place(&mut cx, &st, r, o, pose, g)? {
                        any = true;
                        break;
                    }
                }
                any
            } else {
                chain::can_hold_at(&mut cx, &st, r, o, pose, None)?
            };
            if ok {
                out.push(r);
            }
        }
        Ok(out)
    }

    /// Where object `o` stands at the start.
    pub fn pose(&self, o: usize) -> Result<Isometry3<f64>, RunError> {
        Ok(self
            .state
            .object_pose(&self.world, &self.scenario.objects[o].solid.id)
            .map_err(PlanError::from)?)
    }
}

/// The atoms of a conjunctive goal.
fn goal_atoms(f: &taskplan::pddl::Formula, out: &mut Vec<GroundAtom>) {
    use taskplan::pddl::{Formula, Term};
    match f {
        Formula::And(v) => v.iter().for_each(|x| goal_atoms(x, out)),
        Formula::Atom(a) => out.push(GroundAtom {
            pred: a.pred.clone(),
            args: a
                .args
                .iter()
                .map(|t| match t {
                    Term::Const(c) | Term::Var(c) => c.clone(),
                })
                .collect(),
        }),
        _ => {}
    }
}

/// Runs the scenario's task layer (see the module docs).
pub fn run(scenario: &Scenario, options: &RunOptions) -> Result<Run, RunError> {
    let began = Instant::now();
    options.planner.validate().map_err(PlanError::from)?;
    let spec = scenario.pddl.as_ref().ok_or_else(|| {
        scen_err(
            scenario,
            "pddl",
            "the scenario has no task layer: add a [pddl] table (domain, problem, places, geometric, actions)",
        )
    })?;
    let (domain, problem) = taskplan::cli::load(&spec.domain, &spec.problem)?;
    let names = check_spec(scenario, spec, &domain, &problem)?;
    let world = Arc::new(scenario.build_world()?);
    let initial = scenario.initial_state(&world)?;
    check_added_obstacles(scenario, &world)?;
    let limits = chain::timing_limits(scenario, &world)?;
    let reaches = Reaches::estimate(scenario, &world)?;
    let graph = ScenarioGraph::build_in(scenario, &world, &reaches, &initial, &[])?;
    let cx = Context::new(
        scenario,
        &world,
        graph.arms.clone(),
        &options.planner,
        &limits,
        options.seed,
    );
    let pddl_names = Names::new(spec, scenario, &names);
    let pinned = {
        let mut goal = Vec::new();
        goal_atoms(&problem.goal, &mut goal);
        pddl_names
            .objects
            .iter()
            .filter(|(n, _)| goal.iter().any(|a| a.args.contains(n)))
            .map(|(_, o)| *o)
            .collect()
    };
    let facts = Facts::new(scenario, spec, pddl_names);
    let guide = PlannerConfig {
        simplify: true,
        simplify_time: Some(unclutter::GUIDE_SIMPLIFY_S.min(options.planner.time_limit)),
        ..options.planner.clone()
    };
    let sim = Sim {
        scenario,
        spec,
        cx,
        reaches,
        graph,
        facts,
        symbolic: SimExecutor::new(&domain, &problem)?,
        geometric: spec.geometric.iter().map(|g| g.predicate.clone()).collect(),
        state: initial.clone(),
        steps: Vec::new(),
        infos: Vec::new(),
        entries: Vec::new(),
        held: HashMap::new(),
        reports: Vec::new(),
        pending_events: Vec::new(),
        fired: vec![false; scenario.events.len()],
        dispatched: 0,
        clock: 0.0,
        remaining: Vec::new(),
        facts_s: 0.0,
        failure: None,
        hopeless: Vec::new(),
        error: None,
        timing: None,
        spans: Vec::new(),
        learned: Vec::new(),
        added: Vec::new(),
        pinned,
        unclutter_failed: Vec::new(),
        guide: &guide,
    };
    let sim = RefCell::new(sim);
    // Step-0 events happen before planning; then every place must be reachable by some arm.
    let init = {
        let mut s = sim.borrow_mut();
        let events: Vec<usize> = (0..scenario.events.len())
            .filter(|&i| scenario.events[i].at == EventTime::Step(0))
            .collect();
        if !events.is_empty() {
            s.dispatched = 0;
            // fire_events treats step k as due before dispatch k; step 0 only here.
            for i in 0..scenario.events.len() {
                if !events.contains(&i) {
                    s.fired[i] = true;
                }
            }
            s.fire_events()?;
            for i in 0..scenario.events.len() {
                if !events.contains(&i) {
                    s.fired[i] = false;
                }
            }
        }
        for (p, (name, _)) in spec.places.iter().enumerate() {
            let state = s.state.clone();
            let mut any = false;
            for r in 0..scenario.robots.len() {
                let Sim { facts, cx, .. } = &mut *s;
                if facts.reachable(cx, &state, p, r, None)? {
                    any = true;
                    break;
                }
            }
            if !any {
                return Err(scen_err(
                    scenario,
                    format!("pddl.places.{name}"),
                    "no arm can reach this place (no collision-free IK solution for any object's grasp standing there)",
                )
                .into());
            }
        }
        let w0: Facts_ = problem.init.iter().cloned().collect();
        s.refresh(&w0)?
    };
    let mut p0 = problem.clone();
    p0.init = init.iter().cloned().collect();
    {
        // The task as planned from the geometric initial state (its operators order the
        // executed actions; one planned after a change may be unknown to it: kept in order).
        let task =
            taskplan::ground::ground(&domain, &p0, &taskplan::ground::GroundOptions::default())?;
        sim.borrow_mut().timing = Some(Timing {
            options: ScheduleOptions::for_task(&task),
            task,
        });
    }
    let mut dispatcher = Dispatcher::new(&domain, &p0);
    dispatcher.search = options.search.clone();
    dispatcher.heuristic = options.heuristic.clone();
    dispatcher.time_limit = options.pddl_time_limit;
    let t_dispatch = Instant::now();
    let result = dispatcher.run(&mut Exec(&sim), &mut Fix(&sim))?;
    let _ = t_dispatch;
    let mut sim = sim.into_inner();
    if let Some(e) = sim.error.take() {
        return Err(e.into());
    }
    let (outcome, reason) = match &result.outcome {
        DispatchOutcome::GoalReached => ("goal_reached".to_owned(), None),
        DispatchOutcome::Unsolvable(r) => (
            "failed".to_owned(),
            Some(format!("no plan from the current world: {r}")),
        ),
        DispatchOutcome::OutOfTime => (
            "failed".to_owned(),
            Some("the task planner ran out of time".to_owned()),
        ),
        DispatchOutcome::TooManyReplans => (
            "failed".to_owned(),
            Some(format!("more than {} re-plans", dispatcher.max_replans)),
        ),
        DispatchOutcome::TooManyRepairs => (
            "failed".to_owned(),
            Some(format!("more than {} repairs", dispatcher.max_repairs)),
        ),
        DispatchOutcome::Aborted(r) => ("failed".to_owned(), Some(r.clone())),
    };
    if let Some(r) = &reason
        && let Some(last) = sim.reports.last_mut()
        && last.outcome == Outcome::Replanned
    {
        last.outcome = Outcome::Failed;
        last.why = Some(format!("{}; {r}", last.why.clone().unwrap_or_default()));
    }
    // The goal in the geometric world at the end.
    let final_world = result.world.clone();
    let mut goal = Vec::new();
    goal_atoms(&problem.goal, &mut goal);
    let goal_false: Vec<String> = goal
        .iter()
        .filter(|a| !final_world.contains(a))
        .map(ToString::to_string)
        .collect();
    // The executed schedule, replayed by the validator.
    let plan_options = PlanOptions {
        planner: options.planner.clone(),
        seed: options.seed,
        sample_dt: 0.05,
        sequential: false,
    };
    let mut stages = Stages {
        motion_ms: sim.cx.motion_s * 1e3,
        meetpoint_ms: sim.cx.meetpoint_s * 1e3,
        ..Stages::default()
    };
    stages.ssg_ms = sim.facts_s * 1e3;
    if sim.infos.is_empty() {
        sim.infos.push(TaskInfo {
            object: String::new(),
            goal: Isometry3::identity(),
            start_time: 0.0,
        });
    }
    let mut planned = None;
    for sequential in [false, true] {
        let (mut plan, _, placed) = schedule_and_assemble(
            scenario,
            &world,
            &initial,
            &sim.steps,
            &sim.infos,
            &sim.entries,
            &plan_options,
            &stages,
            sequential,
        )?;
        plan.tasks.retain(|t| !t.object.is_empty());
        let report = validate(scenario, &plan, &ValidateOptions::default()).map_err(|e| {
            PlanError::Internal(format!("the executed schedule is not valid input: {e}"))
        })?;
        let ok = report.first.is_none();
        planned = Some((plan, report.first.map(|v| v.to_string()), placed));
        if ok {
            break;
        }
    }
    let (mut plan, violation, placed) = planned.expect("scheduled");
    for r in &mut sim.reports {
        if let Some(span) = r.span.clone().filter(|s| !s.is_empty()) {
            r.start_s = Some(
                placed[span.clone()]
                    .iter()
                    .map(|p| p.start)
                    .fold(f64::INFINITY, f64::min),
            );
            r.end_s = Some(placed[span].iter().map(|p| p.end).fold(0.0, f64::max));
        }
    }
    plan.planning_time_s = began.elapsed().as_secs_f64();
    let repairs = sim
        .reports
        .iter()
        .filter(|r| r.outcome == Outcome::Repaired)
        .count();
    let report = RunReport {
        scenario: scenario.name.clone(),
        seed: options.seed,
        outcome,
        reason,
        totals: Totals {
            planning_ms: began.elapsed().as_secs_f64() * 1e3,
            execution_s: plan.makespan,
            planned_makespan_s: result.log.iter().find_map(|e| match e {
                taskplan::dispatch::Event::Planned { makespan, .. } => *makespan,
                _ => None,
            }),
            repairs,
            replans: result.plans.saturating_sub(1),
            actions: sim.reports.len(),
        },
        steps: sim.reports,
        final_check: FinalCheck {
            goal: goal_false.is_empty(),
            goal_false,
            valid: violation.is_none(),
            violation,
        },
    };
    Ok(Run { report, plan })
}
