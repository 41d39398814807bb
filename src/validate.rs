//! The independent validator of plan files (`relay validate`): it replays a plan with every
//! arm moving at once on one clock and checks it at a fine time step. It shares no planning
//! code with the planner: it reads the scenario (robots, URDF limits, obstacles, objects,
//! grasps, tasks) and asks the planning scene only whether bodies collide.
//!
//! What it checks (tolerances in brackets):
//!
//! - **Timeline.** Each arm rests at its scenario start until its first motion, moves linearly
//!   between a trajectory's samples and rests where it stopped between motions. A motion's
//!   first sample must be where the arm rests (1e-6 rad, else a `jump`); one arm's motions
//!   must not overlap (`overlap`); a trajectory's times must not decrease, start at the
//!   motion's `start` and end at `start + duration` (1e-9 s), and nothing may happen after
//!   the makespan (`timing`).
//! - **Limits.** Every sample within the URDF joint limits (1e-9, `joint_limit`); between
//!   consecutive samples no joint faster than its URDF velocity × (1 + 1e-6) (`velocity`;
//!   joints whose URDF gives no velocity are not checked).
//! - **Collisions.** At t = 0, dt, 2 dt, ... up to the makespan, at every motion's start and
//!   end, every sample and every grasp event (before and after it): all robots posed together
//!   ([`Scene::is_valid_together`]), objects where they rest or where their holder's hand puts
//!   them, under the scene's own rules (its allowed pairs, its safety margin); the colliding
//!   bodies are named by [`Scene::colliding_pairs`] (`collision`). Between the instants:
//!   every stretch between two breakpoints of the plan (samples, motion ends, grasp events,
//!   touch windows, base and object moves), on which all arms move at once on one straight
//!   line of their composite joint space, is certified free at the world's edge tolerance
//!   ([`World::edge_tolerance`], [`DEFAULT_EDGE_TOLERANCE`] where it sets none) by
//!   [`Scene::check_motion_together_certified`]: every configuration of the stretch, not
//!   samples. A stretch that is not proven free is subdivided so that no joint moves more
//!   than the world's edge resolution between two checked instants, to name the colliding
//!   bodies; when that finds no collision, the stretch is a `collision` of its own (a body
//!   passes through another between two instants, or within about a thousandth of the
//!   tolerance of it), at the time where the proof stopped, naming the closest bodies there.
//!   Allowed besides: a gripper closing on its object — the object and the arm's touch links
//!   ([`World::touch_links`] of its tip link) during the arm's `pick` or `handover` motion
//!   for that object and the wait until it attaches it, and from its release of the object to
//!   the end of the `retreat` that follows.
//! - **Grasps.** An attach of object O by arm A with grasp G at t puts O at the tool pose
//!   (tip link × the robot's `tool`) × G⁻¹, which must agree with where O is (resting, or held
//!   by the giver at a handover) within 1 mm and 0.01 rad; a grasp named after one of the
//!   object's scenario grasps must equal it (1e-9); `"<g>/facing"` (a derived grasp) is taken
//!   as given. An attach of an object another arm holds must be a handover (that arm lets go
//!   at the same t, after the attach); a detach by an arm that does not hold the object is a
//!   violation (`grasp`).
//! - **End.** Every task's object rests (is not held) at its goal within 5 mm and 0.05 rad at
//!   the makespan (`goal`); for an object with several tasks, the last one's goal.
//!
//! Bad input — a plan for another scenario, unknown robots, objects or grasps, joint vectors
//! of the wrong length, non-finite numbers, malformed poses — is a [`ValidateError`], not a
//! violation. Mobile bases stand at their step-0 pose until a base move of the plan (at a
//! `base_steps` step or a scripted `move_base` event of the scenario, whose pose it must
//! match); an object moved by a scripted `move_object` event (`object_moves`) must match the
//! event and be resting then (`base`, `grasp`).
use std::collections::{BTreeSet, HashMap};
use std::fmt;
use std::sync::Arc;

use kinematics::{JointLimit, JointType};
use motion::scene::{Body, Scene, SceneError, State, World};
use nalgebra::Isometry3;
use serde::Serialize;

use crate::planfile::{GraspAction, MotionEntry, MotionKindJson, PlanFile, PoseJson};
use crate::scenario::{EventAction, Scenario, ScenarioError};

/// Default time step of the replay (seconds).
pub const DEFAULT_DT: f64 = 0.005;

/// The edge tolerance (metres) the replay certifies its edges at when the scenario's scene
/// sets none ([`World::edge_tolerance`]).
pub const DEFAULT_EDGE_TOLERANCE: f64 = 0.01;

/// Times that must agree (a trajectory's ends, a handover's two events), seconds.
const TIME_TOL: f64 = 1e-9;
/// A motion's first sample and where the arm rests (rad or m).
const JUMP_TOL: f64 = 1e-6;
/// Joint limits (rad or m).
const LIMIT_TOL: f64 = 1e-9;
/// Relative tolerance of the velocity limits.
const VELOCITY_TOL: f64 = 1e-6;
/// A grasp event's pose against the scenario's grasp of that name.
const GRASP_TOL: f64 = 1e-9;
/// Where an attach puts an object against where it is (m, rad).
const HOLD_TOL: (f64, f64) = (1e-3, 0.01);
/// An object's end pose against its goal (m, rad).
const GOAL_TOL: (f64, f64) = (5e-3, 0.05);
/// Most instants of the time grid a replay takes on (a makespan of about 70 h at 5 ms).
pub const MAX_INSTANTS: f64 = 5e7;
/// Most instants one stretch between two grid instants is subdivided into (a plan moving a
/// joint that far in one step is already over its limits or its velocity).
const MAX_SUBDIVISION: usize = 100_000;

/// Settings of a replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidateOptions {
    /// The time step (seconds, > 0; default: [`DEFAULT_DT`]).
    pub dt: f64,
}

impl Default for ValidateOptions {
    fn default() -> Self {
        ValidateOptions { dt: DEFAULT_DT }
    }
}

/// What kind of rule a plan breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ViolationKind {
    /// Times out of order, a trajectory that does not span its motion, events after the
    /// makespan.
    Timing,
    /// Two motions of one arm at once.
    Overlap,
    /// A motion that does not start where its arm rests.
    Jump,
    /// A joint outside its URDF limits.
    JointLimit,
    /// A joint faster than its URDF velocity.
    Velocity,
    /// Two bodies in collision.
    Collision,
    /// An attach or detach that does not fit where the object is or who holds it.
    Grasp,
    /// An object not resting at its goal at the end.
    Goal,
    /// A base moved while an arm was moving, or to a pose that is not the scenario's.
    Base,
}

impl ViolationKind {
    /// The name in `--json` output.
    pub fn name(self) -> &'static str {
        match self {
            ViolationKind::Timing => "timing",
            ViolationKind::Overlap => "overlap",
            ViolationKind::Jump => "jump",
            ViolationKind::JointLimit => "joint_limit",
            ViolationKind::Velocity => "velocity",
            ViolationKind::Collision => "collision",
            ViolationKind::Grasp => "grasp",
            ViolationKind::Goal => "goal",
            ViolationKind::Base => "base",
        }
    }
}

/// One broken rule: when, what, and the bodies (robots, links, objects, obstacles) involved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    /// When (seconds from the plan's start).
    pub t: f64,
    /// Which rule.
    pub kind: ViolationKind,
    /// What is wrong, in words.
    pub what: String,
    /// The bodies involved: robot ids, `robot/link`, `object ID`, `obstacle ID`.
    pub bodies: Vec<String>,
}

impl fmt::Display for Violation {
    /// `t=1.235 s: <what> (<bodies>)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "t={:.3} s: {}", self.t, self.what)?;
        if !self.bodies.is_empty() {
            write!(f, " ({})", self.bodies.join(", "))?;
        }
        Ok(())
    }
}

/// The outcome of a replay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The first violation in time (`None`: the plan is valid).
    pub first: Option<Violation>,
    /// Every violation, sorted by time (a collision once per episode: when a run of colliding
    /// instants begins).
    pub violations: Vec<Violation>,
    /// Motions in the plan.
    pub motions: usize,
    /// Grasp events in the plan.
    pub grasp_events: usize,
    /// The plan's makespan (s).
    pub makespan: f64,
    /// Instants checked for collisions.
    pub instants: usize,
    /// Edges certified at the edge tolerance: stretches between two breakpoints of the plan
    /// (samples, events) on which some arm moves, all arms at once.
    pub edges: usize,
    /// The edge tolerance the edges were certified at (m).
    pub tolerance: f64,
    /// The time step (s).
    pub dt: f64,
}

impl Report {
    /// Whether the plan broke no rule.
    pub fn is_valid(&self) -> bool {
        self.first.is_none()
    }
}

/// What is wrong with a plan's input (see [`ValidateError::BadPlan`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanProblem {
    /// The plan names another scenario.
    #[error("the plan is for scenario '{plan}', not '{scenario}'")]
    ScenarioName {
        /// The plan's `scenario`.
        plan: String,
        /// The scenario's name.
        scenario: String,
    },
    /// A robot id the scenario does not have.
    #[error("no robot '{0}' in the scenario")]
    UnknownRobot(String),
    /// An object id the scenario does not have.
    #[error("no object '{0}' in the scenario")]
    UnknownObject(String),
    /// A grasp id that is neither a grasp of the object nor `"<grasp>/facing"`.
    #[error("object '{object}' has no grasp '{grasp}' (grasps: {}; or '<grasp>/facing')", known.join(", "))]
    UnknownGrasp {
        /// The object.
        object: String,
        /// The grasp id given.
        grasp: String,
        /// The object's grasps.
        known: Vec<String>,
    },
    /// A joint vector or joint list of the wrong length.
    #[error("robot '{robot}' has {expected} joints, found {found}")]
    JointCount {
        /// The robot.
        robot: String,
        /// Its joint count.
        expected: usize,
        /// The count given.
        found: usize,
    },
    /// Joint names that are not the robot's, in chain order.
    #[error("robot '{robot}' has the joints [{}] in chain order", expected.join(", "))]
    JointNames {
        /// The robot.
        robot: String,
        /// Its joint names.
        expected: Vec<String>,
    },
    /// NaN or an infinity.
    #[error("not a finite number")]
    NotFinite,
    /// A pose with non-finite values or a quaternion that is not unit.
    #[error("not a pose: give finite xyz and a unit quaternion [w, x, y, z]")]
    BadPose,
}

/// Why a plan could not be validated: bad input, not a broken rule.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ValidateError {
    /// The scenario's world could not be built.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The plan does not fit the scenario or holds bad values; `place` is where in the plan
    /// (`motions[3].trajectory[2].q`).
    #[error("{place}: {problem}")]
    BadPlan {
        /// Where in the plan file.
        place: String,
        /// What is wrong.
        problem: PlanProblem,
    },
    /// The time step is not a positive number.
    #[error("the time step must be a positive number of seconds, not {0}")]
    BadStep(f64),
    /// The plan is too long for the time step (more than [`MAX_INSTANTS`] instants).
    #[error("a replay of {span} s at a step of {dt} s takes more than {MAX_INSTANTS:e} instants")]
    TooLong {
        /// The time the plan spans (s).
        span: f64,
        /// The time step (s).
        dt: f64,
    },
    /// The planning scene refused a query (an internal error: the input was checked).
    #[error("the scene refused the replay: {0}")]
    Scene(#[from] SceneError),
}

fn bad(place: impl Into<String>, problem: PlanProblem) -> ValidateError {
    ValidateError::BadPlan {
        place: place.into(),
        problem,
    }
}

/// One arm's joint vector over time: at its rest (the scenario start) until its first motion,
/// linear between a trajectory's samples, and where the last motion stopped between motions
/// and after them.
#[derive(Debug, Clone)]
pub struct ArmTimeline<'a> {
    rest: Vec<f64>,
    /// Motions with at least one sample, sorted by start (stable).
    motions: Vec<&'a MotionEntry>,
}

impl<'a> ArmTimeline<'a> {
    /// The timeline of an arm resting at `rest` and making `motions` (any order; those without
    /// samples are left out).
    pub fn new(rest: Vec<f64>, motions: impl IntoIterator<Item = &'a MotionEntry>) -> Self {
        let mut motions: Vec<&MotionEntry> = motions
            .into_iter()
            .filter(|m| !m.trajectory.is_empty())
            .collect();
        motions.sort_by(|a, b| a.start.total_cmp(&b.start));
        ArmTimeline { rest, motions }
    }

    /// The joint vector at time `t`, written to `out`.
    pub fn at(&self, t: f64, out: &mut Vec<f64>) {
        let mut current: &[f64] = &self.rest;
        for m in &self.motions {
            let s = &m.trajectory;
            let (first, last) = (&s[0], &s[s.len() - 1]);
            if t < first.t {
                break;
            }
            if t <= last.t {
                let i = s.partition_point(|x| x.t <= t);
                out.clear();
                if i == 0 {
                    out.extend_from_slice(&first.q);
                } else if i == s.len() {
                    out.extend_from_slice(&last.q);
                } else {
                    let (a, b) = (&s[i - 1], &s[i]);
                    let span = b.t - a.t;
                    let w = if span > 0.0 {
                        ((t - a.t) / span).clamp(0.0, 1.0)
                    } else {
                        1.0
                    };
                    out.extend(a.q.iter().zip(&b.q).map(|(x, y)| x + w * (y - x)));
                }
                return;
            }
            current = &last.q;
        }
        out.clear();
        out.extend_from_slice(current);
    }
}

/// What the validator knows of one robot.
struct Arm<'a> {
    id: &'a str,
    tip: &'a str,
    tool: Isometry3<f64>,
    joints: Vec<String>,
    limits: Vec<JointLimit>,
    units: Vec<&'static str>,
    /// Links an object may touch while the arm closes on it or lets go.
    touch: Vec<String>,
    start: Vec<f64>,
}

/// Translation distance and rotation angle between two poses (the angle from the quaternion's
/// vector part, precise near zero).
fn pose_gap(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let d = (a.translation.vector - b.translation.vector).norm();
    let r = (a.rotation.inverse() * b.rotation).into_inner();
    (d, 2.0 * r.imag().norm().atan2(r.w.abs()))
}

fn fmt_q(q: &[f64]) -> String {
    let v: Vec<String> = q.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", v.join(", "))
}

fn pose(place: String, p: &PoseJson) -> Result<Isometry3<f64>, ValidateError> {
    p.to_isometry()
        .ok_or_else(|| bad(place, PlanProblem::BadPose))
}

fn finite(place: impl FnOnce() -> String, v: f64) -> Result<(), ValidateError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(bad(place(), PlanProblem::NotFinite))
    }
}

/// A resolved grasp event.
struct Event {
    /// Index in the plan file.
    index: usize,
    t: f64,
    arm: usize,
    object: usize,
    action: GraspAction,
    tool_in_object: Isometry3<f64>,
}

/// A stretch of time during which an object may touch an arm's hand.
#[derive(Debug, Clone, Copy)]
struct Touch {
    arm: usize,
    object: usize,
    from: f64,
    to: f64,
}

/// Checks `plan` against `scenario`: replays every arm at once at the time step of `options`
/// and returns the violations found, the first in time first. Bad input is an error.
pub fn validate(
    scenario: &Scenario,
    plan: &PlanFile,
    options: &ValidateOptions,
) -> Result<Report, ValidateError> {
    if !(options.dt.is_finite() && options.dt > 0.0) {
        return Err(ValidateError::BadStep(options.dt));
    }
    if plan.scenario != scenario.name {
        return Err(bad(
            "scenario",
            PlanProblem::ScenarioName {
                plan: plan.scenario.clone(),
                scenario: scenario.name.clone(),
            },
        ));
    }
    let world = Arc::new(scenario.build_world()?);
    let initial = scenario.initial_state(&world)?;
    let arms = arms(scenario, &world, &initial)?;
    let robot = |place: &dyn Fn() -> String, id: &str| {
        arms.iter()
            .position(|a| a.id == id)
            .ok_or_else(|| bad(place(), PlanProblem::UnknownRobot(id.to_owned())))
    };
    let object_ids: Vec<&str> = world.object_ids().collect();
    let object = |place: &dyn Fn() -> String, id: &str| {
        object_ids
            .iter()
            .position(|o| *o == id)
            .ok_or_else(|| bad(place(), PlanProblem::UnknownObject(id.to_owned())))
    };

    // ----- bad input -----
    finite(|| "makespan".into(), plan.makespan)?;
    for (i, r) in plan.robots.iter().enumerate() {
        let a = &arms[robot(&|| format!("robots[{i}].id"), &r.id)?];
        if r.joints != a.joints {
            return Err(bad(
                format!("robots[{i}].joints"),
                PlanProblem::JointNames {
                    robot: r.id.clone(),
                    expected: a.joints.clone(),
                },
            ));
        }
    }
    for (i, t) in plan.tasks.iter().enumerate() {
        object(&|| format!("tasks[{i}].object"), &t.object)?;
        for (k, id) in t.arms.iter().enumerate() {
            robot(&|| format!("tasks[{i}].arms[{k}]"), id)?;
        }
    }
    let mut motion_arm = Vec::with_capacity(plan.motions.len());
    for (i, m) in plan.motions.iter().enumerate() {
        let r = robot(&|| format!("motions[{i}].arm"), &m.arm)?;
        motion_arm.push(r);
        if let Some(o) = &m.object {
            object(&|| format!("motions[{i}].object"), o)?;
        }
        finite(|| format!("motions[{i}].start"), m.start)?;
        finite(|| format!("motions[{i}].duration"), m.duration)?;
        let dof = arms[r].limits.len();
        for (k, s) in m.trajectory.iter().enumerate() {
            finite(|| format!("motions[{i}].trajectory[{k}].t"), s.t)?;
            if s.q.len() != dof {
                return Err(bad(
                    format!("motions[{i}].trajectory[{k}].q"),
                    PlanProblem::JointCount {
                        robot: m.arm.clone(),
                        expected: dof,
                        found: s.q.len(),
                    },
                ));
            }
            for (j, v) in s.q.iter().enumerate() {
                finite(|| format!("motions[{i}].trajectory[{k}].q[{j}]"), *v)?;
            }
        }
    }
    let mut events = Vec::with_capacity(plan.grasp_events.len());
    let mut scenario_grasp = Vec::with_capacity(plan.grasp_events.len());
    for (i, e) in plan.grasp_events.iter().enumerate() {
        let arm = robot(&|| format!("grasp_events[{i}].arm"), &e.arm)?;
        let o = object(&|| format!("grasp_events[{i}].object"), &e.object)?;
        finite(|| format!("grasp_events[{i}].t"), e.t)?;
        let g = pose(
            format!("grasp_events[{i}].tool_in_object"),
            &e.tool_in_object,
        )?;
        let grasps = world.grasps(&e.object)?;
        let named = grasps.iter().find(|(n, _)| *n == e.grasp).map(|(_, p)| *p);
        let derived = e
            .grasp
            .strip_suffix("/facing")
            .is_some_and(|base| grasps.iter().any(|(n, _)| n == base));
        if named.is_none() && !derived {
            return Err(bad(
                format!("grasp_events[{i}].grasp"),
                PlanProblem::UnknownGrasp {
                    object: e.object.clone(),
                    grasp: e.grasp.clone(),
                    known: grasps.iter().map(|(n, _)| n.clone()).collect(),
                },
            ));
        }
        scenario_grasp.push(named);
        events.push(Event {
            index: i,
            t: e.t,
            arm,
            object: o,
            action: e.action,
            tool_in_object: g,
        });
    }
    events.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut base_moves: Vec<(f64, BaseSet)> = Vec::new();
    let mut violations = Vec::new();
    for (i, m) in plan.base_moves.iter().enumerate() {
        finite(|| format!("base_moves[{i}].t"), m.t)?;
        let mut bases = Vec::with_capacity(m.bases.len());
        for (k, b) in m.bases.iter().enumerate() {
            let r = robot(&|| format!("base_moves[{i}].bases[{k}].id"), &b.id)?;
            let p = pose(format!("base_moves[{i}].bases[{k}].pose"), &b.pose)?;
            let want = match m.event {
                None => world.base_pose_at(&b.id, m.step)?,
                Some(k) => match scenario.events.get(k).map(|e| &e.action) {
                    Some(EventAction::MoveBase { robots, pose }) if robots.contains(&b.id) => *pose,
                    _ => {
                        violations.push(Violation {
                            t: m.t,
                            kind: ViolationKind::Base,
                            what: format!(
                                "base move {i}: the scenario's events[{k}] does not move robot '{}'",
                                b.id
                            ),
                            bodies: vec![b.id.clone()],
                        });
                        p
                    }
                },
            };
            let (d, a) = pose_gap(&want, &p);
            if d > GRASP_TOL || a > GRASP_TOL {
                violations.push(Violation {
                    t: m.t,
                    kind: ViolationKind::Base,
                    what: format!(
                        "base move {i}: robot '{}' is not where the scenario puts its base {} ({d:.3e} m, {a:.3e} rad off)",
                        b.id, m.event.map_or(format!("at step {}", m.step), |k| format!("in events[{k}]"))
                    ),
                    bodies: vec![b.id.clone()],
                });
            }
            bases.push((r, p));
        }
        for (k, mo) in plan.motions.iter().enumerate() {
            if mo.start + TIME_TOL < m.t && m.t < mo.start + mo.duration - TIME_TOL {
                violations.push(Violation {
                    t: m.t,
                    kind: ViolationKind::Base,
                    what: format!(
                        "base move {i} happens during motion {k} of '{}' ({:.3}-{:.3} s): bases move only while every arm stands still",
                        mo.arm,
                        mo.start,
                        mo.start + mo.duration
                    ),
                    bodies: vec![mo.arm.clone()],
                });
            }
        }
        base_moves.push((m.t, bases));
    }
    base_moves.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut object_moves: Vec<(f64, usize, Isometry3<f64>)> = Vec::new();
    for (i, m) in plan.object_moves.iter().enumerate() {
        finite(|| format!("object_moves[{i}].t"), m.t)?;
        let o = object(&|| format!("object_moves[{i}].object"), &m.object)?;
        let p = pose(format!("object_moves[{i}].pose"), &m.pose)?;
        match scenario.events.get(m.event).map(|e| &e.action) {
            Some(EventAction::MoveObject { object, pose }) if *object == m.object => {
                let (d, a) = pose_gap(pose, &p);
                if d > GRASP_TOL || a > GRASP_TOL {
                    violations.push(Violation {
                        t: m.t,
                        kind: ViolationKind::Base,
                        what: format!(
                            "object move {i}: object {} is not where events[{}] puts it ({d:.3e} m, {a:.3e} rad off)",
                            m.object, m.event
                        ),
                        bodies: vec![format!("object {}", m.object)],
                    });
                }
            }
            _ => violations.push(Violation {
                t: m.t,
                kind: ViolationKind::Base,
                what: format!(
                    "object move {i}: the scenario's events[{}] does not move object {}",
                    m.event, m.object
                ),
                bodies: vec![format!("object {}", m.object)],
            }),
        }
        object_moves.push((m.t, o, p));
    }
    object_moves.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut obstacle_adds: Vec<(f64, usize)> = Vec::new();
    for (i, a) in plan.obstacle_adds.iter().enumerate() {
        finite(|| format!("obstacle_adds[{i}].t"), a.t)?;
        match scenario.events.get(a.event).map(|e| &e.action) {
            Some(EventAction::AddObstacle(solid)) if solid.id == a.obstacle => {
                obstacle_adds.push((a.t, a.event));
            }
            _ => violations.push(Violation {
                t: a.t,
                kind: ViolationKind::Base,
                what: format!(
                    "obstacle add {i}: the scenario's events[{}] does not add obstacle {}",
                    a.event, a.obstacle
                ),
                bodies: vec![format!("obstacle:{}", a.obstacle)],
            }),
        }
    }
    obstacle_adds.sort_by(|a, b| a.0.total_cmp(&b.0));

    // ----- rules that need no replay -----
    if plan.makespan < 0.0 {
        violations.push(Violation {
            t: 0.0,
            kind: ViolationKind::Timing,
            what: format!("the makespan {} s is negative", plan.makespan),
            bodies: Vec::new(),
        });
    }
    for (i, m) in plan.motions.iter().enumerate() {
        check_motion(i, m, &arms[motion_arm[i]], plan.makespan, &mut violations);
    }
    let per_arm: Vec<Vec<usize>> = (0..arms.len())
        .map(|r| {
            let mut v: Vec<usize> = (0..plan.motions.len())
                .filter(|&i| motion_arm[i] == r && !plan.motions[i].trajectory.is_empty())
                .collect();
            v.sort_by(|&a, &b| plan.motions[a].start.total_cmp(&plan.motions[b].start));
            v
        })
        .collect();
    for (r, list) in per_arm.iter().enumerate() {
        check_sequence(&arms[r], plan, list, &mut violations);
    }
    for e in &events {
        let ev = &plan.grasp_events[e.index];
        if e.t < 0.0 || e.t > plan.makespan + TIME_TOL {
            violations.push(Violation {
                t: e.t,
                kind: ViolationKind::Timing,
                what: format!(
                    "grasp event {} ({} {} {}) is outside [0, makespan {:.3} s]",
                    e.index,
                    ev.arm,
                    action_name(e.action),
                    ev.object,
                    plan.makespan
                ),
                bodies: vec![ev.arm.clone(), format!("object {}", ev.object)],
            });
        }
        if let Some(g) = scenario_grasp[e.index] {
            let (d, a) = pose_gap(&g, &e.tool_in_object);
            if d > GRASP_TOL || a > GRASP_TOL {
                violations.push(Violation {
                    t: e.t,
                    kind: ViolationKind::Grasp,
                    what: format!(
                        "grasp event {}: the tool_in_object of grasp '{}' is not the \
                         scenario's ({d:.3e} m, {a:.3e} rad off)",
                        e.index, ev.grasp
                    ),
                    bodies: vec![ev.arm.clone(), format!("object {}", ev.object)],
                });
            }
        }
    }

    // ----- the replay -----
    let touches = touch_windows(plan, &object_ids, &per_arm, &events);
    let timelines: Vec<ArmTimeline<'_>> = arms
        .iter()
        .zip(&per_arm)
        .map(|(a, list)| ArmTimeline::new(a.start.clone(), list.iter().map(|&i| &plan.motions[i])))
        .collect();
    let mut instants = instants(plan, &events, options.dt)?;
    instants.extend(base_moves.iter().map(|m| m.0).filter(|t| t.is_finite()));
    instants.extend(object_moves.iter().map(|m| m.0));
    instants.extend(obstacle_adds.iter().map(|m| m.0));
    instants.sort_by(f64::total_cmp);
    instants.dedup_by(|b, a| *b - *a <= TIME_TOL);
    let mut next_move = 0;
    let mut next_object_move = 0;
    let mut next_obstacle = 0;
    let mut replay = Replay {
        world: Arc::clone(&world),
        fk: Scene::new(Arc::clone(&world), initial.clone())?,
        arms: &arms,
        objects: &object_ids,
        state: initial,
        holders: vec![Vec::new(); object_ids.len()],
        version: 0,
        variants: HashMap::new(),
        last: None,
        colliding: false,
        checked: 0,
        edges: 0,
        violations: Vec::new(),
    };
    let resolution = world.edge_resolution();
    let tolerance = world.edge_tolerance().unwrap_or(DEFAULT_EDGE_TOLERANCE);
    let breaks = breakpoints(plan, &events, &touches, &base_moves, &object_moves);
    let mut edge: Option<Edge> = None;
    let mut prev: Option<(f64, Vec<Vec<f64>>)> = None;
    let mut q: Vec<Vec<f64>> = vec![Vec::new(); arms.len()];
    let mut next_event = 0;
    for (k, &t) in instants.iter().enumerate() {
        for (r, tl) in timelines.iter().enumerate() {
            tl.at(t, &mut q[r]);
        }
        while next_move < base_moves.len() && base_moves[next_move].0 <= t + TIME_TOL {
            replay.move_bases(&base_moves[next_move].1)?;
            next_move += 1;
            // The arms stood still while the bases moved: no subdivision across the move.
            prev = None;
            if let Some(e) = edge.take() {
                replay.close_edge(e);
            }
        }
        while next_obstacle < obstacle_adds.len() && obstacle_adds[next_obstacle].0 <= t + TIME_TOL
        {
            if let EventAction::AddObstacle(solid) =
                &scenario.events[obstacle_adds[next_obstacle].1].action
            {
                replay.add_obstacle(solid)?;
            }
            next_obstacle += 1;
            // Stretches before this instant were certified in the world without it.
            if let Some(e) = edge.take() {
                replay.close_edge(e);
            }
        }
        while next_object_move < object_moves.len()
            && object_moves[next_object_move].0 <= t + TIME_TOL
        {
            let (tm, o, p) = object_moves[next_object_move];
            replay.move_object(tm, o, p)?;
            next_object_move += 1;
        }
        if let Some((t0, q0)) = &prev {
            let moved = q0
                .iter()
                .zip(&q)
                .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (y - x).abs()))
                .fold(0.0, f64::max);
            // A step within a certified edge is proven free between its instants.
            let proven = edge
                .as_ref()
                .is_some_and(|e| e.certified && *t0 >= e.t0 - TIME_TOL && t <= e.t1 + TIME_TOL);
            if moved > resolution && !proven {
                let n = ((moved / resolution).ceil() as usize).min(MAX_SUBDIVISION);
                let mut qs = vec![Vec::new(); arms.len()];
                for s in 1..n {
                    let ts = t0 + (t - t0) * s as f64 / n as f64;
                    for (r, tl) in timelines.iter().enumerate() {
                        tl.at(ts, &mut qs[r]);
                    }
                    replay.check(ts, &qs, &touches)?;
                }
            }
        }
        // The edge ending here: when it could not be proven free and no collision was found
        // on it, that is the violation.
        if let Some(e) = edge.take_if(|e| t >= e.t1 - TIME_TOL) {
            replay.close_edge(e);
        }
        let due = events[next_event..]
            .iter()
            .take_while(|e| e.t <= t + TIME_TOL)
            .count();
        if due > 0 {
            // Before the grasps change anything, then after.
            replay.check(t, &q, &touches)?;
            for k in next_event..next_event + due {
                replay.apply(k, &events, plan, &q)?;
            }
            next_event += due;
            replay.checked -= 1;
        }
        replay.check(t, &q, &touches)?;
        // The next edge: from here (grasps applied) to the next breakpoint, every arm on one
        // straight joint-space line, certified at the edge tolerance.
        if edge.is_none()
            && let Some(&t1) = instants.get(k + 1)
        {
            let t1 = breaks
                .iter()
                .copied()
                .find(|&b| b > t + TIME_TOL)
                .map_or(instants[instants.len() - 1], |b| b.max(t1));
            let q1: Vec<Vec<f64>> = timelines
                .iter()
                .map(|tl| {
                    let mut v = Vec::new();
                    tl.at(t1, &mut v);
                    v
                })
                .collect();
            edge = Some(replay.certify(t, t1, &q, &q1, &touches, tolerance)?);
        }
        prev = Some((t, q.clone()));
    }
    if let Some(e) = edge.take() {
        replay.close_edge(e);
    }
    replay.end(scenario, plan)?;

    violations.append(&mut replay.violations);
    violations.sort_by(|a, b| a.t.total_cmp(&b.t));
    Ok(Report {
        first: violations.first().cloned(),
        violations,
        motions: plan.motions.len(),
        grasp_events: plan.grasp_events.len(),
        makespan: plan.makespan,
        instants: replay.checked,
        edges: replay.edges,
        tolerance,
        dt: options.dt,
    })
}

fn action_name(a: GraspAction) -> &'static str {
    match a {
        GraspAction::Attach => "attaches",
        GraspAction::Detach => "detaches",
    }
}

fn arms<'a>(
    scenario: &'a Scenario,
    world: &World,
    initial: &State,
) -> Result<Vec<Arm<'a>>, ValidateError> {
    scenario
        .robots
        .iter()
        .map(|r| {
            let chain = world.chain(&r.id)?;
            Ok(Arm {
                id: &r.id,
                tip: &r.tip_link,
                tool: r.tool,
                joints: chain.joint_names().to_vec(),
                limits: chain.limits().to_vec(),
                units: chain
                    .joint_types()
                    .iter()
                    .filter(|j| j.is_movable())
                    .map(|j| {
                        if *j == JointType::Prismatic {
                            "m"
                        } else {
                            "rad"
                        }
                    })
                    .collect(),
                touch: world.touch_links(&r.id, &r.tip_link)?,
                start: initial.configuration(world, &r.id)?.to_vec(),
            })
        })
        .collect()
}

/// One motion's own rules: its times, limits and velocities.
fn check_motion(i: usize, m: &MotionEntry, arm: &Arm<'_>, makespan: f64, out: &mut Vec<Violation>) {
    let label = format!("motion {i} ({} {})", m.arm, m.kind.name());
    let timing = |t: f64, what: String| Violation {
        t,
        kind: ViolationKind::Timing,
        what,
        bodies: vec![m.arm.clone()],
    };
    let end = m.start + m.duration;
    if m.start < 0.0 {
        out.push(timing(m.start, format!("{label} starts before t=0")));
    }
    if m.duration < 0.0 {
        out.push(timing(
            m.start,
            format!("{label} has a negative duration {} s", m.duration),
        ));
    }
    if end > makespan + TIME_TOL {
        out.push(timing(
            end,
            format!("{label} ends at {end:.6} s, after the makespan {makespan:.6} s"),
        ));
    }
    let s = &m.trajectory;
    let (Some(first), Some(last)) = (s.first(), s.last()) else {
        out.push(timing(m.start, format!("{label} has no samples")));
        return;
    };
    if (first.t - m.start).abs() > TIME_TOL {
        out.push(timing(
            first.t.min(m.start),
            format!(
                "{label}'s first sample is at {:.6} s, not at its start {:.6} s",
                first.t, m.start
            ),
        ));
    }
    if (last.t - end).abs() > TIME_TOL {
        out.push(timing(
            last.t.min(end),
            format!(
                "{label}'s last sample is at {:.6} s, not at its end {end:.6} s",
                last.t
            ),
        ));
    }
    let mut limit_found = false;
    let mut speed_found = false;
    let mut order_found = false;
    for (k, sample) in s.iter().enumerate() {
        if !limit_found {
            for (j, (v, l)) in sample.q.iter().zip(&arm.limits).enumerate() {
                if *v < l.lower - LIMIT_TOL || *v > l.upper + LIMIT_TOL {
                    out.push(Violation {
                        t: sample.t,
                        kind: ViolationKind::JointLimit,
                        what: format!(
                            "{} {} = {v:.6} {} in {label}, sample {k}, is outside its limits \
                             [{:.6}, {:.6}]",
                            arm.id, arm.joints[j], arm.units[j], l.lower, l.upper
                        ),
                        bodies: vec![arm.id.to_owned()],
                    });
                    limit_found = true;
                    break;
                }
            }
        }
        if k == 0 {
            continue;
        }
        let before = &s[k - 1];
        let dt = sample.t - before.t;
        if dt < 0.0 && !order_found {
            out.push(timing(
                before.t,
                format!(
                    "{label}: sample {k} at {:.6} s comes before sample {} at {:.6} s",
                    sample.t,
                    k - 1,
                    before.t
                ),
            ));
            order_found = true;
        }
        if speed_found {
            continue;
        }
        for (j, l) in arm.limits.iter().enumerate() {
            if l.velocity <= 0.0 {
                continue;
            }
            let dq = (sample.q[j] - before.q[j]).abs();
            if dq > l.velocity * (1.0 + VELOCITY_TOL) * dt.max(0.0) + 1e-12 {
                let unit = arm.units[j];
                let what = if dt > 0.0 {
                    format!(
                        "{} {} moves at {:.4} {unit}/s in {label}, samples {}-{k}, over its \
                         limit {:.4} {unit}/s",
                        arm.id,
                        arm.joints[j],
                        dq / dt,
                        k - 1,
                        l.velocity
                    )
                } else {
                    format!(
                        "{} {} moves {dq:.6} {unit} in no time in {label}, samples {}-{k}",
                        arm.id,
                        arm.joints[j],
                        k - 1
                    )
                };
                out.push(Violation {
                    t: before.t,
                    kind: ViolationKind::Velocity,
                    what,
                    bodies: vec![arm.id.to_owned()],
                });
                speed_found = true;
                break;
            }
        }
    }
}

/// One arm's motions in order (`list`: indices sorted by start): no overlaps, each starting
/// where the arm rests.
fn check_sequence(arm: &Arm<'_>, plan: &PlanFile, list: &[usize], out: &mut Vec<Violation>) {
    let mut rest: &[f64] = &arm.start;
    let mut busy: Option<(f64, usize)> = None;
    for &i in list {
        let m = &plan.motions[i];
        let label = format!("motion {i} ({} {})", m.arm, m.kind.name());
        if let Some((end, p)) = busy
            && m.start < end - TIME_TOL
        {
            out.push(Violation {
                t: m.start,
                kind: ViolationKind::Overlap,
                what: format!(
                    "{label} starts at {:.6} s, before motion {p} ({} {}) ends at {end:.6} s",
                    m.start,
                    m.arm,
                    plan.motions[p].kind.name()
                ),
                bodies: vec![arm.id.to_owned()],
            });
        }
        let first = &m.trajectory[0];
        let (j, gap) = first
            .q
            .iter()
            .zip(rest)
            .map(|(a, b)| (a - b).abs())
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (j, d)| if d > best.1 { (j, d) } else { best },
            );
        if gap > JUMP_TOL {
            out.push(Violation {
                t: first.t,
                kind: ViolationKind::Jump,
                what: format!(
                    "{} jumps {gap:.6} {} ({}) at the start of {label}: it rests at {} and \
                     the motion starts at {}",
                    arm.id,
                    arm.units[j],
                    arm.joints[j],
                    fmt_q(rest),
                    fmt_q(&first.q)
                ),
                bodies: vec![arm.id.to_owned()],
            });
        }
        rest = &m.trajectory[m.trajectory.len() - 1].q;
        let end = m.start + m.duration;
        if busy.is_none_or(|(e, _)| end > e) {
            busy = Some((end, i));
        }
    }
}

/// When an object may touch an arm's hand: the arm's `pick` or `handover` motion for it and
/// the wait until the matching attach; from the arm's release of it to the end of the
/// `retreat` right after.
fn touch_windows(
    plan: &PlanFile,
    objects: &[&str],
    per_arm: &[Vec<usize>],
    events: &[Event],
) -> Vec<Touch> {
    let mut out = Vec::new();
    for (r, list) in per_arm.iter().enumerate() {
        for (k, &i) in list.iter().enumerate() {
            let m = &plan.motions[i];
            if !matches!(m.kind, MotionKindJson::Pick | MotionKindJson::Handover) {
                continue;
            }
            let Some(id) = &m.object else { continue };
            let end = m.start + m.duration;
            let next_start = list.get(k + 1).map(|&n| plan.motions[n].start);
            let attach = events.iter().find(|e| {
                e.arm == r
                    && e.action == GraspAction::Attach
                    && objects[e.object] == id
                    && e.t >= m.start - TIME_TOL
            });
            let mut to = end;
            if let Some(e) = attach
                && next_start.is_none_or(|n| e.t <= n + TIME_TOL)
            {
                to = to.max(e.t);
            }
            if let Some(o) = objects.iter().position(|o| o == id) {
                out.push(Touch {
                    arm: r,
                    object: o,
                    from: m.start,
                    to,
                });
            }
        }
    }
    for e in events.iter().filter(|e| e.action == GraspAction::Detach) {
        let next = per_arm[e.arm]
            .iter()
            .map(|&i| &plan.motions[i])
            .find(|m| m.start >= e.t - TIME_TOL);
        let to = match next {
            Some(m) if m.kind == MotionKindJson::Retreat => (m.start + m.duration).max(e.t),
            _ => e.t,
        };
        out.push(Touch {
            arm: e.arm,
            object: e.object,
            from: e.t,
            to,
        });
    }
    out
}

/// The instants of the replay before subdivision: 0, dt, 2 dt, ... to the end, every
/// motion's start and end, every sample and every grasp event, sorted, without duplicates.
fn instants(plan: &PlanFile, events: &[Event], dt: f64) -> Result<Vec<f64>, ValidateError> {
    let mut times: Vec<f64> = Vec::new();
    let mut push = |t: f64| {
        if t.is_finite() {
            times.push(t);
        }
    };
    for m in &plan.motions {
        push(m.start);
        push(m.start + m.duration);
        for s in &m.trajectory {
            push(s.t);
        }
    }
    for e in events {
        push(e.t);
    }
    let end = times.iter().copied().fold(plan.makespan.max(0.0), f64::max);
    let begin = times.iter().copied().fold(0.0, f64::min);
    if (end - begin) / dt > MAX_INSTANTS {
        return Err(ValidateError::TooLong {
            span: end - begin,
            dt,
        });
    }
    let steps = (end / dt + 1e-9).floor() as usize;
    times.extend((0..=steps).map(|k| k as f64 * dt));
    times.push(end);
    times.sort_by(f64::total_cmp);
    times.dedup_by(|b, a| *b - *a <= TIME_TOL);
    Ok(times)
}

/// The times at which some arm's joint-space line may bend or the rules change: every
/// sample, every motion's start and end, grasp events, touch windows' ends, base and object
/// moves. Between two consecutive ones every arm moves on a straight joint-space line at a
/// constant rate (or rests), so all arms together move on one straight line of their
/// composite space: one edge to certify. Sorted, without duplicates.
fn breakpoints(
    plan: &PlanFile,
    events: &[Event],
    touches: &[Touch],
    base_moves: &[(f64, BaseSet)],
    object_moves: &[(f64, usize, Isometry3<f64>)],
) -> Vec<f64> {
    let mut times: Vec<f64> = Vec::new();
    for m in &plan.motions {
        times.push(m.start);
        times.push(m.start + m.duration);
        times.extend(m.trajectory.iter().map(|s| s.t));
    }
    times.extend(events.iter().map(|e| e.t));
    times.extend(touches.iter().flat_map(|w| [w.from, w.to]));
    times.extend(base_moves.iter().map(|m| m.0));
    times.extend(object_moves.iter().map(|m| m.0));
    times.retain(|t| t.is_finite());
    times.sort_by(f64::total_cmp);
    times.dedup_by(|b, a| *b - *a <= TIME_TOL);
    times
}

/// One certified edge of the replay: every arm from its joints at `t0` to those at `t1` on
/// one straight line of the arms' composite joint space.
#[derive(Debug)]
struct Edge {
    t0: f64,
    t1: f64,
    /// Proven free at the edge tolerance (or no arm moves).
    certified: bool,
    /// Where the proof stopped (the edge parameter in [0, 1]) when it was not proven.
    last_valid: f64,
    /// The arms' joints there.
    q_stop: Vec<Vec<f64>>,
    tolerance: f64,
    /// How many violations the replay had found before the edge.
    found_before: usize,
}

/// Robots' new base poses at a base move: (robot index, pose).
type BaseSet = Vec<(usize, Isometry3<f64>)>;

/// The replay's moving parts: the state (joints, objects, holders), a scene per set of
/// allowed touches, and what was found.
struct Replay<'a> {
    world: Arc<World>,
    /// For forward kinematics (link poses do not depend on the state's joints).
    fk: Scene,
    arms: &'a [Arm<'a>],
    objects: &'a [&'a str],
    state: State,
    /// Per object: the arms holding it (two at a handover instant), each with the object's
    /// frame in its tip link's frame.
    holders: Vec<Vec<(usize, Isometry3<f64>)>>,
    /// Bumped whenever an object is attached or detached.
    version: u64,
    /// Per set of allowed (arm, object) touches: a scene of a world that allows them, and the
    /// version of the objects its state has.
    variants: HashMap<Vec<(usize, usize)>, (Scene, u64)>,
    /// The last instant checked: its touches, objects' version and every arm's joints.
    last: Option<(TouchKey, u64, Vec<Vec<f64>>)>,
    colliding: bool,
    checked: usize,
    /// Edges certified.
    edges: usize,
    violations: Vec<Violation>,
}

/// The (arm, object) pairs whose touches are open at an instant, sorted.
type TouchKey = Vec<(usize, usize)>;

/// The (arm, object) touches open at `t`, sorted.
fn touch_key(t: f64, touches: &[Touch]) -> TouchKey {
    let mut key: Vec<(usize, usize)> = touches
        .iter()
        .filter(|w| w.from - TIME_TOL <= t && t <= w.to + TIME_TOL)
        .map(|w| (w.arm, w.object))
        .collect();
    key.sort_unstable();
    key.dedup();
    key
}

impl Replay<'_> {
    /// Checks one instant: every robot at `q[r]`, objects as the state has them.
    ///
    /// When the instant before was free, in the same world, objects' state and allowed
    /// touches, only the arms whose joints changed since then are checked (against
    /// everything, each other included): every pair without one of them is as it was.
    fn check(&mut self, t: f64, q: &[Vec<f64>], touches: &[Touch]) -> Result<(), ValidateError> {
        self.checked += 1;
        for (a, qa) in self.arms.iter().zip(q) {
            self.state.set_configuration(&self.world, a.id, qa)?;
        }
        let arms = self.arms;
        let key = touch_key(t, touches);
        let version = self.version;
        let same = !self.colliding
            && self
                .last
                .as_ref()
                .is_some_and(|(lk, lv, _)| *lk == key && *lv == version);
        let moved: Vec<usize> = match (&self.last, same) {
            (Some((_, _, lq)), true) => (0..arms.len()).filter(|&r| lq[r] != q[r]).collect(),
            _ => (0..arms.len()).collect(),
        };
        self.last = Some((key, version, q.to_vec()));
        if moved.is_empty() {
            return Ok(());
        }
        let scene = self.scene_at(t, touches)?;
        if moved.len() < arms.len() {
            // The arms left out stand where they are now in the scene.
            for (r, a) in arms.iter().enumerate() {
                if !moved.contains(&r) && scene.configuration(a.id)? != q[r].as_slice() {
                    scene.set_configuration(a.id, &q[r])?;
                }
            }
        }
        let ids: Vec<&str> = moved.iter().map(|&r| arms[r].id).collect();
        let qs: Vec<&[f64]> = moved.iter().map(|&r| q[r].as_slice()).collect();
        if scene.is_valid_together(&ids, &qs)? {
            self.colliding = false;
            return Ok(());
        }
        let state = self.state.clone();
        let scene = self.scene_at(t, touches)?;
        let ids: Vec<&str> = arms.iter().map(|a| a.id).collect();
        let qs: Vec<&[f64]> = q.iter().map(Vec::as_slice).collect();
        // Name the bodies, every robot where it is now (a failure from the joint limits alone
        // leaves no pair: those are checked on the samples, with their tolerance).
        scene.set_state(state)?;
        let mut pairs = BTreeSet::new();
        for (id, qa) in ids.iter().zip(&qs) {
            for (a, b) in scene.colliding_pairs(id, qa)? {
                pairs.insert(if a <= b { (a, b) } else { (b, a) });
            }
        }
        if pairs.is_empty() {
            self.colliding = false;
            return Ok(());
        }
        if !self.colliding {
            let mut bodies: Vec<String> = Vec::new();
            for (a, b) in &pairs {
                for s in [a.to_string(), b.to_string()] {
                    if !bodies.contains(&s) {
                        bodies.push(s);
                    }
                }
            }
            let what = if pairs.len() == 1 {
                "collision".to_owned()
            } else {
                let list: Vec<String> =
                    pairs.iter().map(|(a, b)| format!("{a} with {b}")).collect();
                format!("collision of {} pairs: {}", pairs.len(), list.join("; "))
            };
            self.violations.push(Violation {
                t,
                kind: ViolationKind::Collision,
                what,
                bodies,
            });
        }
        self.colliding = true;
        Ok(())
    }

    /// The scene of a world that allows the touches open at `t`, its objects synced with the
    /// replay's state.
    fn scene_at(&mut self, t: f64, touches: &[Touch]) -> Result<&mut Scene, ValidateError> {
        let key = touch_key(t, touches);
        if !self.variants.contains_key(&key) {
            let mut w = (*self.world).clone();
            for &(r, o) in &key {
                let object = Body::Object(self.objects[o].to_owned());
                for l in &self.arms[r].touch {
                    w.allow_collision(&object, &Body::link(self.arms[r].id, l))?;
                }
            }
            let scene = Scene::new(Arc::new(w), self.state.clone())?;
            self.variants.insert(key.clone(), (scene, self.version));
        }
        let (scene, synced) = self.variants.get_mut(&key).expect("just made");
        if *synced != self.version {
            scene.set_state(self.state.clone())?;
            *synced = self.version;
        }
        Ok(scene)
    }

    /// Certifies the edge from `q0` at `t0` to `q1` at `t1` (every arm moving on one straight
    /// line of the composite joint space, the grasps as they are after `t0`) with the scene's
    /// certified group check ([`Scene::check_motion_together_certified`]) at `tolerance`. The
    /// ends are first put within the joint limits (a sample may lie up to the limits'
    /// tolerance outside them; that is reported on the samples).
    fn certify(
        &mut self,
        t0: f64,
        t1: f64,
        q0: &[Vec<f64>],
        q1: &[Vec<f64>],
        touches: &[Touch],
        tolerance: f64,
    ) -> Result<Edge, ValidateError> {
        let mut edge = Edge {
            t0,
            t1,
            certified: true,
            last_valid: 1.0,
            q_stop: Vec::new(),
            tolerance,
            found_before: self.violations.len(),
        };
        if q0 == q1 {
            // Nothing moves: the instants' checks see every configuration of the edge.
            return Ok(edge);
        }
        let arms = self.arms;
        let clamp = |qs: &[Vec<f64>]| -> Vec<f64> {
            qs.iter()
                .zip(arms)
                .flat_map(|(q, a)| {
                    q.iter()
                        .zip(&a.limits)
                        .map(|(v, l)| v.max(l.lower).min(l.upper))
                })
                .collect()
        };
        let (a, b) = (clamp(q0), clamp(q1));
        let scene = self.scene_at(0.5 * (t0 + t1), touches)?;
        let ids: Vec<&str> = arms.iter().map(|a| a.id).collect();
        if let motion::MotionCheck::Invalid { last_valid } =
            scene.check_motion_together_certified(&ids, &a, &b, tolerance)?
        {
            edge.certified = false;
            edge.last_valid = last_valid;
            edge.q_stop = q0
                .iter()
                .zip(q1)
                .map(|(x, y)| {
                    x.iter()
                        .zip(y)
                        .map(|(u, v)| u + last_valid * (v - u))
                        .collect()
                })
                .collect();
        }
        self.edges += 1;
        Ok(edge)
    }

    /// Ends an edge: one that was not proven free, and on which no collision was found at an
    /// instant, is a violation of its own at the time where the proof stopped, naming the
    /// closest bodies there.
    fn close_edge(&mut self, e: Edge) {
        if e.certified
            || self.violations[e.found_before..]
                .iter()
                .any(|v| v.kind == ViolationKind::Collision)
        {
            return;
        }
        let t = e.t0 + e.last_valid * (e.t1 - e.t0);
        let mut state = self.state.clone();
        let posed = self
            .arms
            .iter()
            .zip(&e.q_stop)
            .all(|(a, q)| state.set_configuration(&self.world, a.id, q).is_ok());
        let mut closest: Option<motion::scene::Proximity> = None;
        if posed && let Ok(scene) = Scene::new(Arc::clone(&self.world), state) {
            for (a, q) in self.arms.iter().zip(&e.q_stop) {
                if let Ok(Some(p)) = scene.distance(a.id, q)
                    && closest.as_ref().is_none_or(|c| p.distance < c.distance)
                {
                    closest = Some(p);
                }
            }
        }
        let (near, bodies) = match &closest {
            Some(p) => (
                format!(
                    "; closest there: {} and {}, {:.2e} m apart",
                    p.body, p.other, p.distance
                ),
                vec![p.body.to_string(), p.other.to_string()],
            ),
            None => (
                String::new(),
                self.arms.iter().map(|a| a.id.to_owned()).collect(),
            ),
        };
        self.violations.push(Violation {
            t,
            kind: ViolationKind::Collision,
            what: format!(
                "the arms' motion from t={:.4} s to t={:.4} s is not proven collision-free at \
                 the edge tolerance {} m: the proof stops at t={t:.4} s (a body passes through \
                 another between two checked instants, or within about a thousandth of the \
                 tolerance of it){near}",
                e.t0, e.t1, e.tolerance
            ),
            bodies,
        });
    }

    /// Moves robots' bases (a mobile base driving between tasks).
    fn move_bases(&mut self, bases: &[(usize, Isometry3<f64>)]) -> Result<(), ValidateError> {
        for (r, p) in bases {
            self.state
                .set_base_pose(&self.world, self.arms[*r].id, *p)?;
        }
        self.fk.set_state(self.state.clone())?;
        self.version += 1;
        Ok(())
    }

    /// Object `o` moved to `pose` at `t` by someone else: it must be resting then.
    /// A scripted event's obstacle is there from now on: a new world, and every scene made
    /// from the old one dropped.
    fn add_obstacle(&mut self, solid: &crate::scenario::SolidSpec) -> Result<(), ValidateError> {
        let mut w = (*self.world).clone();
        w.add_obstacle(&solid.id, solid.geometry.clone(), solid.pose)?;
        self.world = Arc::new(w);
        self.variants.clear();
        self.version += 1;
        Ok(())
    }

    fn move_object(&mut self, t: f64, o: usize, pose: Isometry3<f64>) -> Result<(), ValidateError> {
        if let Some(&(r, _)) = self.holders[o].first() {
            self.violations.push(Violation {
                t,
                kind: ViolationKind::Grasp,
                what: format!(
                    "object {} is moved by a scripted event while {} holds it",
                    self.objects[o], self.arms[r].id
                ),
                bodies: vec![
                    format!("object {}", self.objects[o]),
                    self.arms[r].id.to_owned(),
                ],
            });
            return Ok(());
        }
        self.state
            .set_object_pose(&self.world, self.objects[o], pose)?;
        self.fk.set_state(self.state.clone())?;
        self.version += 1;
        Ok(())
    }

    /// Applies grasp event `events[k]` at its instant, every robot at `q[r]`.
    fn apply(
        &mut self,
        k: usize,
        events: &[Event],
        plan: &PlanFile,
        q: &[Vec<f64>],
    ) -> Result<(), ValidateError> {
        let e = &events[k];
        let file = &plan.grasp_events[e.index];
        let arm = &self.arms[e.arm];
        let object = self.objects[e.object];
        let o = e.object;
        let mut violation = |what: String, bodies: Vec<String>| {
            self.violations.push(Violation {
                t: e.t,
                kind: ViolationKind::Grasp,
                what,
                bodies,
            });
        };
        let label = format!("grasp event {}", e.index);
        match e.action {
            GraspAction::Attach => {
                if self.holders[o].iter().any(|(r, _)| *r == e.arm) {
                    violation(
                        format!(
                            "{label}: {} attaches object {object}, which it already holds",
                            arm.id
                        ),
                        vec![arm.id.to_owned(), format!("object {object}")],
                    );
                    return Ok(());
                }
                let tool = self.fk.link_pose(arm.id, &q[e.arm], arm.tip)? * arm.tool;
                let implied = tool * e.tool_in_object.inverse();
                let current = self.state.object_pose(&self.world, object)?;
                let (d, a) = pose_gap(&implied, &current);
                let giver = self.holders[o].first().map(|(r, _)| *r);
                let mut bodies = vec![arm.id.to_owned()];
                if let Some(g) = giver {
                    bodies.push(self.arms[g].id.to_owned());
                }
                bodies.push(format!("object {object}"));
                if d > HOLD_TOL.0 || a > HOLD_TOL.1 {
                    let from = match giver {
                        Some(g) => format!("where {} holds it", self.arms[g].id),
                        None => "where it rests".to_owned(),
                    };
                    violation(
                        format!(
                            "{label}: {}'s grasp '{}' puts object {object} {:.1} mm / {a:.4} rad \
                             from {from}",
                            arm.id,
                            file.grasp,
                            d * 1e3
                        ),
                        bodies.clone(),
                    );
                }
                let in_link = arm.tool * e.tool_in_object.inverse();
                match giver {
                    Some(g) => {
                        let handover = events[k + 1..].iter().any(|n| {
                            n.t <= e.t + TIME_TOL
                                && n.arm == g
                                && n.object == o
                                && n.action == GraspAction::Detach
                        });
                        if handover {
                            self.holders[o].push((e.arm, in_link));
                        } else {
                            violation(
                                format!(
                                    "{label}: {} attaches object {object} while {} holds it and \
                                     does not let go at this instant",
                                    arm.id, self.arms[g].id
                                ),
                                bodies,
                            );
                            self.holders[o] = vec![(e.arm, in_link)];
                        }
                    }
                    None => self.holders[o].push((e.arm, in_link)),
                }
                self.state
                    .attach(&self.world, object, arm.id, arm.tip, in_link)?;
            }
            GraspAction::Detach => {
                let Some(at) = self.holders[o].iter().position(|(r, _)| *r == e.arm) else {
                    violation(
                        format!(
                            "{label}: {} lets go of object {object}, which it does not hold",
                            arm.id
                        ),
                        vec![arm.id.to_owned(), format!("object {object}")],
                    );
                    return Ok(());
                };
                self.holders[o].remove(at);
                match self.holders[o].last() {
                    None => self.state.detach(&self.world, object)?,
                    Some(&(r, in_link)) => {
                        let other = &self.arms[r];
                        self.state
                            .attach(&self.world, object, other.id, other.tip, in_link)?;
                    }
                }
            }
        }
        self.version += 1;
        Ok(())
    }

    /// Every task's object resting at its goal (the last task's, for an object with several).
    fn end(&mut self, scenario: &Scenario, plan: &PlanFile) -> Result<(), ValidateError> {
        let t = plan.makespan;
        for (i, task) in scenario.tasks.iter().enumerate() {
            if scenario.tasks[i + 1..]
                .iter()
                .any(|l| l.object == task.object)
            {
                continue;
            }
            let o = self
                .objects
                .iter()
                .position(|id| *id == task.object)
                .expect("the scenario checks its tasks' objects");
            let body = format!("object {}", task.object);
            if let Some(&(r, _)) = self.holders[o].first() {
                self.violations.push(Violation {
                    t,
                    kind: ViolationKind::Goal,
                    what: format!(
                        "object {} is still held by {} at the end",
                        task.object, self.arms[r].id
                    ),
                    bodies: vec![body, self.arms[r].id.to_owned()],
                });
                continue;
            }
            let pose = self.state.object_pose(&self.world, &task.object)?;
            let (d, a) = pose_gap(&pose, &task.goal);
            if d > GOAL_TOL.0 || a > GOAL_TOL.1 {
                self.violations.push(Violation {
                    t,
                    kind: ViolationKind::Goal,
                    what: format!(
                        "object {} ends {:.1} mm / {a:.4} rad from its goal (task {i})",
                        task.object,
                        d * 1e3
                    ),
                    bodies: vec![body],
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planfile::Sample;

    fn motion(start: f64, samples: &[(f64, [f64; 2])]) -> MotionEntry {
        MotionEntry {
            arm: "a".into(),
            task: 0,
            kind: MotionKindJson::Transit,
            object: None,
            start,
            duration: samples.last().unwrap().0 - start,
            trajectory: samples
                .iter()
                .map(|(t, q)| Sample {
                    t: *t,
                    q: q.to_vec(),
                })
                .collect(),
        }
    }

    #[test]
    fn the_timeline_rests_interpolates_and_holds_where_it_stopped() {
        let m1 = motion(
            1.0,
            &[(1.0, [0.0, 0.0]), (2.0, [1.0, -2.0]), (3.0, [1.0, 0.0])],
        );
        let m2 = motion(5.0, &[(5.0, [1.0, 0.0]), (5.5, [2.0, 1.0])]);
        // Given out of order: the timeline sorts by start.
        let tl = ArmTimeline::new(vec![0.0, 0.0], [&m2, &m1]);
        let mut q = Vec::new();
        let cases: [(f64, [f64; 2]); 9] = [
            (0.0, [0.0, 0.0]),    // resting at its start
            (1.0, [0.0, 0.0]),    // the first sample
            (1.25, [0.25, -0.5]), // a quarter of the first segment
            (2.0, [1.0, -2.0]),   // a sample
            (2.5, [1.0, -1.0]),   // half of the second segment
            (4.0, [1.0, 0.0]),    // resting where it stopped
            (5.2, [1.4, 0.4]),    // 0.2 / 0.5 of the second motion
            (5.5, [2.0, 1.0]),    // its end
            (9.0, [2.0, 1.0]),    // resting after it
        ];
        for (t, want) in cases {
            tl.at(t, &mut q);
            for (got, w) in q.iter().zip(want) {
                assert!((got - w).abs() < 1e-12, "t={t}: {q:?}, want {want:?}");
            }
        }
    }

    #[test]
    fn pose_gap_is_precise_near_zero_and_sign_blind() {
        let a = Isometry3::new(
            nalgebra::Vector3::new(1.0, 2.0, 3.0),
            nalgebra::Vector3::new(0.1, 0.2, 0.3),
        );
        let mut b = a;
        b.rotation = nalgebra::UnitQuaternion::new_unchecked(-b.rotation.into_inner());
        let (d, r) = pose_gap(&a, &b);
        assert!(d < 1e-15 && r < 1e-15, "{d} {r}");
        let c = a * Isometry3::rotation(nalgebra::Vector3::new(0.0, 0.0, 1e-10));
        let (_, r) = pose_gap(&a, &c);
        assert!((r - 1e-10).abs() < 1e-15, "{r}");
    }
}
