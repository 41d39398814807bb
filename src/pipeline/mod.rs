//! `relay plan`: the thesis's pipeline, reading one way — scenario → Shared Space Graph →
//! route → meet points → primitive tasks → motions → schedule → plan file.
//!
//! For each task, in scenario order, from the state the previous tasks leave:
//! 1. the SSG ([`crate::graph`]) gives up to three routes from the object's position to its
//!    goal (fewest handovers, or least obstacle cost: the `[plan]` table's `route`);
//! 2. every arm of a chain holds the object with one of its grasps, consecutive arms with
//!    different ones (an object with one grasp: the facing relation);
//! 3. meet points between consecutive arms come from [`meetpoint::k_best`] (three, best
//!    first), with the motion scene as the clearance check;
//! 4. the primitive tasks are planned one after another, the other arms obstacles where
//!    they stand (OMPL through [`motion::multi::plan_prioritised`]; an idle arm in the way
//!    gets a retreat): the first arm's transit to the pre-grasp, its pick (a straight
//!    approach along the grasp's axis), the gripper closing; at each handover the giver's
//!    transfer to the meet point, the taker's transit to its pre-grasp there and straight
//!    approach, the taker closing and the giver opening, the giver backing off; the last
//!    arm's transfer above the goal, its straight place, release and back-off.
//!    When a leg fails: the next meet point, then the next grasp assignment, then the next
//!    route, then an explanation naming the arms, the leg and why.
//! 5. the scheduler (`schedule.rs`) places the steps on one clock, each as early as its predecessors and the
//!    arms already moving allow (checked with every arm moving at once).
//!
//! Mobile bases (`base_steps`): task `i` runs at step `i` of the dynamic SSG (the last
//! step's poses hold after it). Between two tasks at different steps every arm stands
//! still while the bases move (a barrier in the schedule, a `base_moves` entry in the plan
//! file), then the graph, the routes and the meet points are computed at the new step.
pub(crate) mod chain;
pub(crate) mod schedule;

pub use chain::LegFailure;

use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

use motion::PlannerConfig;
use motion::scene::SceneError;
use nalgebra::Point3;
use ssg::Cost;

use crate::graph::{Reaches, ScenarioGraph};
use crate::planfile::{
    BaseMove, GraspEvent, MeetPointEntry, MotionEntry, ObjectMove, ObstacleAdd, PlanFile, PoseJson,
    RobotBase, RobotEntry, Sample, Stages, TaskEntry,
};
use crate::scenario::{RouteRule, Scenario, ScenarioError};
use crate::validate::{ValidateOptions, validate};
use schedule::{StepKind, Timeline};

/// Why `relay plan` produced no plan.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// Bad scenario (exit 2).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A scene query rejected its input (exit 2).
    #[error("scene: {0}")]
    Scene(#[from] SceneError),
    /// A planner configuration error (exit 2).
    #[error("planner: {0}")]
    Motion(#[from] motion::MotionError),
    /// No plan exists for a task, with the explanation (exit 1).
    #[error("{0}")]
    Infeasible(Box<NoPlan>),
    /// Something that should not happen (exit 2).
    #[error("internal: {0}")]
    Internal(String),
}

/// Routes asked of the SSG per task (best first), and routes whose legs are planned at most
/// (after the routes whose first arm cannot pick or last arm cannot place are dropped).
const MAX_ROUTES: usize = 12;
const MAX_PLANNED_ROUTES: usize = 3;

/// Why a task has no plan: where the object is and must go, who can hold it there, and
/// what every tried route, grasp and meet point ran into.
#[derive(Debug, Clone, PartialEq)]
pub struct NoPlan {
    /// The task's index.
    pub task: usize,
    /// Its object.
    pub object: String,
    /// The object's position when the task starts, and its goal position.
    pub from: Point3<f64>,
    /// The goal position.
    pub to: Point3<f64>,
    /// The step of the dynamic SSG the task was planned at.
    pub step: usize,
    /// The SSG's answer when it has no route at all (no arm reaches a point, or the arms
    /// reaching them lie in different components).
    pub no_route: Option<String>,
    /// Robots whose reach sphere holds the start / the goal.
    pub reach_start: Vec<String>,
    /// Robots whose reach sphere holds the goal.
    pub reach_goal: Vec<String>,
    /// The SSG's components, as robot ids.
    pub components: Vec<Vec<String>>,
    /// Routes the SSG offered.
    pub routes: usize,
    /// Robots that can / cannot really hold the object at its start (collision-free IK with
    /// some grasp), among the routes' first arms.
    pub hold_start: (Vec<String>, Vec<String>),
    /// The same at the goal, among the routes' last arms.
    pub hold_goal: (Vec<String>, Vec<String>),
    /// Every leg that failed, in the order tried.
    pub failures: Vec<LegFailure>,
}

impl std::fmt::Display for NoPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (p, q) = (&self.from, &self.to);
        write!(
            f,
            "task {} ({} from [{:.3}, {:.3}, {:.3}] to [{:.3}, {:.3}, {:.3}] at step {}): ",
            self.task, self.object, p.x, p.y, p.z, q.x, q.y, q.z, self.step
        )?;
        if let Some(e) = &self.no_route {
            return write!(
                f,
                "{e}; robots reaching the start: [{}], the goal: [{}]; components: {}",
                self.reach_start.join(", "),
                self.reach_goal.join(", "),
                self.components
                    .iter()
                    .map(|c| format!("[{}]", c.join(", ")))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        write!(
            f,
            "no route could be planned ({} routes; arms that can hold it at the start: [{}], cannot: [{}]; at the goal: [{}], cannot: [{}]): {}",
            self.routes,
            self.hold_start.0.join(", "),
            self.hold_start.1.join(", "),
            self.hold_goal.0.join(", "),
            self.hold_goal.1.join(", "),
            self.failures
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; ")
        )
    }
}

/// Options of [`plan`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// The planner (default: the scenario's table).
    pub planner: PlannerConfig,
    /// The seed of every random choice.
    pub seed: u64,
    /// Sampling period of the plan file's trajectories (s; every waypoint is kept too).
    pub sample_dt: f64,
    /// Place every step after the one before (no overlap).
    pub sequential: bool,
}

impl PlanOptions {
    /// The scenario's planner, its seed, 50 ms samples, overlapping schedule.
    pub fn from_scenario(scenario: &Scenario) -> PlanOptions {
        PlanOptions {
            planner: scenario.planner.clone(),
            seed: scenario.planner.seed,
            sample_dt: 0.05,
            sequential: false,
        }
    }
}

/// Per-task summary for the one-screen output.
#[derive(Debug, Clone)]
pub struct TaskSummary {
    /// Routes tried before the one planned (0: the first).
    pub routes_tried: usize,
    /// Leg failures met on the way, in order.
    pub failures: Vec<String>,
}

/// A plan and what it took.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The plan file.
    pub plan: PlanFile,
    /// Per task.
    pub tasks: Vec<TaskSummary>,
    /// Collision checks of the scheduler.
    pub schedule_checks: usize,
}

/// The SSG cost model of a scenario's `[plan] route` rule: what `relay plan` ranks its routes
/// by, and `relay run` its relay chains.
pub fn route_cost(rule: RouteRule) -> Cost<'static> {
    match rule {
        RouteRule::FewestHandovers => Cost::Hops,
        RouteRule::ObstacleCount => Cost::ObstacleCount,
        RouteRule::ObstacleVolume => Cost::ObstacleVolume,
    }
}

/// Plans every task of `scenario`.
pub fn plan(scenario: &Scenario, options: &PlanOptions) -> Result<Planned, PlanError> {
    let began = Instant::now();
    options.planner.validate()?;
    if scenario.tasks.is_empty() {
        return Err(PlanError::Scenario(ScenarioError {
            file: scenario.path.clone(),
            place: "tasks".into(),
            message: "the scenario has no tasks to plan (add [[tasks]] with object and goal)"
                .into(),
        }));
    }
    let world = Arc::new(scenario.build_world()?);
    let initial = scenario.initial_state(&world)?;
    check_state(scenario, &world, &initial, "robots")?;
    let mut stages = Stages::default();
    let t = Instant::now();
    let reaches = Reaches::estimate(scenario, &world)?;
    let mut graph = ScenarioGraph::build(scenario, &world, &reaches, 0)?;
    stages.ssg_ms += t.elapsed().as_secs_f64() * 1e3;
    let limits = chain::timing_limits(scenario, &world)?;
    let mut cx = chain::Context::new(
        scenario,
        &world,
        graph.arms.clone(),
        &options.planner,
        &limits,
        options.seed,
    );
    let cost = route_cost(scenario.plan.route);
    let mut state = initial.clone();
    let mut steps = Vec::new();
    let mut task_entries = Vec::new();
    let mut summaries = Vec::new();
    let mut base_moves = Vec::new();
    for (ti, task) in scenario.tasks.iter().enumerate() {
        // Mobile bases: task i runs at step i (the last step's poses hold after it); the
        // dynamic SSG, routes and meet points are recomputed there.
        let step = ti.min(world.steps() - 1);
        if step != graph.step {
            let t = Instant::now();
            graph = ScenarioGraph::build(scenario, &world, &reaches, step)?;
            cx.arms = graph.arms.clone();
            stages.ssg_ms += t.elapsed().as_secs_f64() * 1e3;
            state.set_step(&world, step);
            check_state(
                scenario,
                &world,
                &state,
                &format!("robots (at step {step})"),
            )?;
            base_moves.push(steps.len());
            steps.push(schedule::Step {
                arm: 0,
                task: ti,
                deps: Vec::new(),
                what: StepKind::BaseMove { step },
            });
        }
        let object = world
            .object_ids()
            .position(|o| o == task.object)
            .ok_or_else(|| PlanError::Internal(format!("object '{}'", task.object)))?;
        let start = state.object_pose(&world, &task.object)?;
        let from = Point3::from(start.translation.vector);
        let to = Point3::from(task.goal.translation.vector);
        let t = Instant::now();
        let explain = |no_route: Option<String>| NoPlan {
            task: ti,
            object: task.object.clone(),
            from,
            to,
            step,
            no_route,
            reach_start: graph.robots_reaching(&from),
            reach_goal: graph.robots_reaching(&to),
            components: graph.components(),
            routes: 0,
            hold_start: Default::default(),
            hold_goal: Default::default(),
            failures: Vec::new(),
        };
        let routes = graph
            .graph
            .k_best(&from, &to, &cost, MAX_ROUTES)
            .map_err(|e| PlanError::Infeasible(Box::new(explain(Some(e.to_string())))))?;
        stages.ssg_ms += t.elapsed().as_secs_f64() * 1e3;
        let mut failures = Vec::new();
        let mut planned = None;
        // Which arms can really hold the object at its start and at its goal (IK, collision
        // free, some grasp), asked once per arm.
        let mut at_start: HashMap<usize, bool> = HashMap::new();
        let mut at_goal: HashMap<usize, bool> = HashMap::new();
        let mut tried = 0usize;
        for (k, route) in routes.iter().enumerate() {
            let chain: Vec<usize> = route.arms.iter().map(|a| a.0 as usize).collect();
            let (first, last) = (chain[0], *chain.last().expect("a route has an arm"));
            if !*match at_start.entry(first) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(e) => e.insert(chain::can_hold_at(
                    &mut cx, &state, first, object, &start, None,
                )?),
            } {
                continue;
            }
            if !*match at_goal.entry(last) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(e) => e.insert(chain::can_hold_at(
                    &mut cx, &state, last, object, &task.goal, None,
                )?),
            } {
                continue;
            }
            if tried == MAX_PLANNED_ROUTES {
                break;
            }
            tried += 1;
            if let Some(legs) = chain::plan_task(
                &mut cx,
                ti,
                object,
                None,
                &chain::Finish::Place(task.goal),
                &chain,
                &state,
                steps.len(),
                &mut failures,
            )? {
                planned = Some((k, chain, legs));
                break;
            }
        }
        let Some((k, chain, legs)) = planned else {
            let names = |m: &HashMap<usize, bool>, ok: bool| {
                let mut v: Vec<String> = m
                    .iter()
                    .filter(|(_, b)| **b == ok)
                    .map(|(r, _)| graph.arms[*r].robot.clone())
                    .collect();
                v.sort();
                v
            };
            let mut why = explain(None);
            why.routes = routes.len();
            why.hold_start = (names(&at_start, true), names(&at_start, false));
            why.hold_goal = (names(&at_goal, true), names(&at_goal, false));
            why.failures = failures;
            return Err(PlanError::Infeasible(Box::new(why)));
        };
        state = legs.end;
        steps.extend(legs.steps);
        task_entries.push((ti, chain, legs.meet_points));
        summaries.push(TaskSummary {
            routes_tried: k,
            failures: failures.iter().map(ToString::to_string).collect(),
        });
    }
    stages.meetpoint_ms = cx.meetpoint_s * 1e3;
    stages.motion_ms = cx.motion_s * 1e3;

    let infos: Vec<TaskInfo> = scenario
        .tasks
        .iter()
        .map(|t| TaskInfo {
            object: t.object.clone(),
            goal: t.goal,
            start_time: t.start_time,
        })
        .collect();
    let mut planned = None;
    for sequential in [options.sequential, true] {
        let (mut plan, checks, _) = schedule_and_assemble(
            scenario,
            &world,
            &initial,
            &steps,
            &infos,
            &task_entries,
            options,
            &stages,
            sequential,
        )?;
        let t = Instant::now();
        let report = validate(scenario, &plan, &ValidateOptions::default())
            .map_err(|e| PlanError::Internal(format!("the plan file is not valid input: {e}")))?;
        plan.stages.validate_ms = t.elapsed().as_secs_f64() * 1e3;
        plan.planning_time_s = began.elapsed().as_secs_f64();
        match report.first {
            None => {
                planned = Some((plan, checks));
                break;
            }
            Some(v) if !sequential => {
                tracing::warn!(
                    "the overlapping schedule failed validation ({v}); scheduling one step after another"
                );
            }
            Some(v) => {
                return Err(PlanError::Internal(format!(
                    "the plan failed validation: {v}"
                )));
            }
        }
    }
    let (plan, schedule_checks) = planned.expect("a validated plan or an error");
    Ok(Planned {
        plan,
        tasks: summaries,
        schedule_checks,
    })
}

/// One meet point of `relay meetpoint`: the grasps, the object's pose, both arms' joints.
#[derive(Debug, Clone, PartialEq)]
pub struct HandoverPoint {
    /// The giver's grasp id.
    pub grasp_from: String,
    /// The taker's grasp id.
    pub grasp_to: String,
    /// The verified meet point (object pose, joints, tool poses, residuals, manipulability,
    /// clearance, cost).
    pub meet_point: meetpoint::MeetPoint,
}

/// The meet points where robot `from` can hand object `object` to robot `to` in the
/// scenario's initial state (the other arms where they start): for every pair of distinct
/// grasps (hands facing first, or only `grasps` when given), up to `k` verified meet points
/// (`meetpoint::k_best`, the motion scene as the clearance check). Returns those found and,
/// per grasp pair without any, the search's explanation.
pub fn meet_points(
    scenario: &Scenario,
    object: &str,
    from: &str,
    to: &str,
    grasps: Option<(&str, &str)>,
    k: usize,
    seed: u64,
) -> Result<(Vec<HandoverPoint>, Vec<String>), PlanError> {
    let bad = |place: &str, message: String| {
        PlanError::Scenario(ScenarioError {
            file: scenario.path.clone(),
            place: place.into(),
            message,
        })
    };
    if k == 0 {
        return Err(bad(
            "--k",
            "at least one meet point must be asked for".into(),
        ));
    }
    let world = Arc::new(scenario.build_world()?);
    let state = scenario.initial_state(&world)?;
    let o = world
        .object_ids()
        .position(|x| x == object)
        .ok_or_else(|| bad("--object", format!("no object '{object}' in the scenario")))?;
    let robot = |place: &str, id: &str| {
        world
            .robot_ids()
            .position(|x| x == id)
            .ok_or_else(|| bad(place, format!("no robot '{id}' in the scenario")))
    };
    let (giver, taker) = (robot("--from", from)?, robot("--to", to)?);
    if giver == taker {
        return Err(bad(
            "--to",
            "the giver and the taker must be two robots".into(),
        ));
    }
    let reaches = Reaches::estimate(scenario, &world)?;
    let graph = ScenarioGraph::build(scenario, &world, &reaches, 0)?;
    let limits = chain::timing_limits(scenario, &world)?;
    let planner = scenario.planner.clone();
    let mut cx = chain::Context::new(
        scenario,
        &world,
        graph.arms.clone(),
        &planner,
        &limits,
        seed,
    );
    let options = chain::grasps_of(&cx, o)?;
    if options.is_empty() {
        return Err(bad("objects", format!("object '{object}' has no grasps")));
    }
    let find = |id: &str| {
        options.iter().find(|g| g.id == id).cloned().ok_or_else(|| {
            bad(
                "--grasps",
                format!(
                    "object '{object}' has no grasp '{id}' (grasps: {})",
                    options
                        .iter()
                        .map(|g| g.id.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })
    };
    let pairs: Vec<(chain::Grasp, chain::Grasp)> = match grasps {
        Some((a, b)) => vec![(find(a)?, find(b)?)],
        None => {
            let axis = |g: &chain::Grasp| g.pose.rotation * nalgebra::Vector3::z();
            let mut v: Vec<(chain::Grasp, chain::Grasp)> = Vec::new();
            for a in &options {
                for b in options.iter().filter(|b| b.id != a.id) {
                    v.push((a.clone(), b.clone()));
                }
            }
            v.sort_by(|x, y| {
                axis(&x.0)
                    .dot(&axis(&x.1))
                    .total_cmp(&axis(&y.0).dot(&axis(&y.1)))
            });
            v
        }
    };
    let mut found = Vec::new();
    let mut why = Vec::new();
    for (a, b) in pairs {
        let (mps, explanation) =
            chain::handover_meet_points(&mut cx, &state, o, giver, taker, &a, &b, k)?;
        if mps.is_empty() {
            why.push(format!("grasps '{}' / '{}': {explanation}", a.id, b.id));
        }
        found.extend(mps.into_iter().map(|m| HandoverPoint {
            grasp_from: a.id.clone(),
            grasp_to: b.id.clone(),
            meet_point: m,
        }));
        if grasps.is_none() && found.len() >= k {
            break;
        }
    }
    found.truncate(k);
    Ok((found, why))
}

/// Places the steps on the clock and writes the plan file's records.
#[allow(clippy::too_many_arguments)]
/// What the plan file records of a task: its object, the object's pose when the task ends and
/// the task's earliest start.
#[derive(Debug, Clone)]
pub(crate) struct TaskInfo {
    pub object: String,
    pub goal: nalgebra::Isometry3<f64>,
    pub start_time: f64,
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn schedule_and_assemble(
    scenario: &Scenario,
    world: &Arc<motion::scene::World>,
    initial: &motion::scene::State,
    steps: &[schedule::Step],
    infos: &[TaskInfo],
    task_entries: &[(usize, Vec<usize>, Vec<chain::ChosenMeetPoint>)],
    options: &PlanOptions,
    stages: &Stages,
    sequential: bool,
) -> Result<(PlanFile, usize, Vec<schedule::Placed>), PlanError> {
    // Schedule.
    let t = Instant::now();
    let task_starts: Vec<f64> = infos.iter().map(|t| t.start_time).collect();
    let dt = check_step(world, steps);
    let mut timeline = Timeline::new(world, initial, steps, dt)?;
    timeline.place_all(sequential, &task_starts)?;
    let mut stages = *stages;
    stages.schedule_ms = t.elapsed().as_secs_f64() * 1e3;

    let robot_ids: Vec<String> = world.robot_ids().map(str::to_owned).collect();
    let mut motions = Vec::new();
    let mut events = Vec::new();
    let mut moves = Vec::new();
    let mut object_moves = Vec::new();
    let mut obstacle_adds = Vec::new();
    for (i, step) in steps.iter().enumerate() {
        let p = timeline.placed()[i];
        match &step.what {
            StepKind::Motion {
                kind,
                object,
                trajectory,
                ..
            } => {
                let samples = trajectory
                    .sample(options.sample_dt)
                    .map_err(|e| PlanError::Internal(e.to_string()))?;
                motions.push(MotionEntry {
                    arm: robot_ids[step.arm].clone(),
                    task: step.task,
                    kind: *kind,
                    object: object.clone(),
                    start: p.start,
                    duration: trajectory.duration(),
                    trajectory: samples
                        .into_iter()
                        .map(|s| Sample {
                            t: p.start + s.t,
                            q: s.q,
                        })
                        .collect(),
                });
            }
            StepKind::Change {
                event,
                bases,
                objects,
                world: added,
            } => {
                if let Some((_, id)) = added {
                    obstacle_adds.push(ObstacleAdd {
                        t: p.end,
                        obstacle: id.clone(),
                        event: *event,
                    });
                }
                if !bases.is_empty() {
                    moves.push(BaseMove {
                        t: p.end,
                        step: 0,
                        event: Some(*event),
                        bases: bases
                            .iter()
                            .map(|(r, pose)| RobotBase {
                                id: robot_ids[*r].clone(),
                                pose: PoseJson::from(pose),
                            })
                            .collect(),
                    });
                }
                for (o, pose) in objects {
                    object_moves.push(ObjectMove {
                        t: p.end,
                        object: world.object_ids().nth(*o).unwrap_or_default().to_owned(),
                        pose: PoseJson::from(pose),
                        event: *event,
                    });
                }
            }
            StepKind::Wait { .. } => {}
            StepKind::BaseMove { step } => moves.push(BaseMove {
                t: p.end,
                step: *step,
                event: None,
                bases: robot_ids
                    .iter()
                    .map(|r| {
                        Ok(RobotBase {
                            id: r.clone(),
                            pose: PoseJson::from(&world.base_pose_at(r, *step)?),
                        })
                    })
                    .collect::<Result<Vec<_>, SceneError>>()?,
            }),
            StepKind::Event {
                object,
                action,
                grasp,
                tool_in_object,
                ..
            } => events.push((
                p.end,
                i,
                GraspEvent {
                    t: p.end,
                    arm: robot_ids[step.arm].clone(),
                    object: world
                        .object_ids()
                        .nth(*object)
                        .unwrap_or_default()
                        .to_owned(),
                    grasp: grasp.clone(),
                    tool_in_object: tool_in_object.into(),
                    action: *action,
                },
            )),
        }
    }
    motions.sort_by(|a, b| a.start.total_cmp(&b.start));
    events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let makespan = timeline.placed().iter().map(|p| p.end).fold(0.0, f64::max);
    let tasks = task_entries
        .iter()
        .map(|(ti, chain, mps)| {
            let ti = *ti;
            let (start, end) = steps
                .iter()
                .zip(timeline.placed())
                .filter(|(s, _)| s.task == ti)
                .fold((f64::INFINITY, 0.0f64), |(a, b), (_, p)| {
                    (a.min(p.start), b.max(p.end))
                });
            TaskEntry {
                object: infos[ti].object.clone(),
                arms: chain.iter().map(|&r| robot_ids[r].clone()).collect(),
                start,
                end,
                goal: (&infos[ti].goal).into(),
                meet_points: mps
                    .iter()
                    .map(|m| MeetPointEntry {
                        from: robot_ids[m.from].clone(),
                        to: robot_ids[m.to].clone(),
                        object_pose: PoseJson::from(&m.object),
                        q_from: m.q_from.clone(),
                        q_to: m.q_to.clone(),
                        grasp_from: m.grasp_from.clone(),
                        grasp_to: m.grasp_to.clone(),
                    })
                    .collect(),
            }
        })
        .collect();
    let robots = robot_ids
        .iter()
        .map(|r| {
            Ok(RobotEntry {
                id: r.clone(),
                joints: world.chain(r)?.joint_names().to_vec(),
            })
        })
        .collect::<Result<Vec<_>, SceneError>>()?;
    let plan = PlanFile {
        scenario: scenario.name.clone(),
        seed: options.seed,
        planner: options.planner.name.clone(),
        robots,
        tasks,
        motions,
        grasp_events: events.into_iter().map(|(_, _, e)| e).collect(),
        base_moves: moves,
        object_moves,
        obstacle_adds,
        makespan,
        planning_time_s: 0.0,
        stages,
    };
    let placed = timeline.placed().to_vec();
    Ok((plan, timeline.checks, placed))
}

/// Every robot must be collision-free where `state` puts it (the start, or after the bases
/// moved; else the scenario is wrong: exit 2 naming the robot and what it touches).
fn check_state(
    scenario: &Scenario,
    world: &Arc<motion::scene::World>,
    state: &motion::scene::State,
    when: &str,
) -> Result<(), PlanError> {
    let scene = motion::scene::Scene::new(world.clone(), state.clone())?;
    for (i, r) in scenario.robots.iter().enumerate() {
        let q = scene.configuration(&r.id)?.to_vec();
        if !scene.is_valid(&r.id, &q)? {
            let pairs = scene.colliding_pairs(&r.id, &q)?;
            let what = if pairs.is_empty() {
                "is outside its joint limits".to_owned()
            } else {
                format!(
                    "collides: {}",
                    pairs
                        .iter()
                        .map(|(a, b)| format!("{a} with {b}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            let place = if when == "robots" {
                format!("robots[{i}].start")
            } else {
                format!("robots[{i}].base_steps")
            };
            return Err(PlanError::Scenario(ScenarioError {
                file: scenario.path.clone(),
                place,
                message: format!("robot '{}' at its start {what} ({when})", r.id),
            }));
        }
    }
    Ok(())
}

/// The scheduler's check step: no joint of any arm moves more than the world's edge
/// resolution between two checked instants, at the fastest any planned motion really moves
/// (each rest-to-rest segment peaks half-way through it).
fn check_step(world: &motion::scene::World, steps: &[schedule::Step]) -> f64 {
    let mut vmax = 0.0f64;
    for s in steps {
        if let StepKind::Motion { trajectory, .. } = &s.what {
            let times = trajectory.waypoint_times();
            for w in times.windows(2) {
                if let Ok(v) = trajectory.velocity_at(0.5 * (w[0] + w[1])) {
                    vmax = v.iter().fold(vmax, |m, x| m.max(x.abs()));
                }
            }
        }
    }
    if vmax > 0.0 {
        (world.edge_resolution() / vmax).clamp(1e-3, 0.05)
    } else {
        0.05
    }
}
