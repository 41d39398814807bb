//! The plan file (JSON): what `relay plan` writes and `relay validate` (and `relay view`)
//! read. Data only — no planning code — so the validator that reads it shares nothing with
//! the planner that wrote it.
//!
//! Contract (DESIGN.md, the pipeline issue): snake_case; times in seconds from the plan's
//! start; poses `{"xyz": [x, y, z], "quat": [w, x, y, z]}` in the world frame; joint vectors
//! in chain order from the robot's `base_link` to its `tip_link`. Between two samples of a
//! trajectory an arm's joints move linearly; before its first motion an arm rests at its
//! scenario start, between motions where it stopped. An attached object's pose is the tool
//! pose times the inverse of its grasp (a tool pose in the object's frame, given in every grasp event as `tool_in_object`); the tool pose is the tip link's
//! pose times the robot's `tool` offset. At a handover the taker attaches and the giver
//! detaches at the same instant, in that order. During an arm's `pick` and `handover` motions and the `retreat` right after it
//! releases an object, that object may touch the arm's hand (the tool link's touch links,
//! [`motion::scene::World::touch_links`]), as a gripper closing on it does.
use std::io::Write;
use std::path::Path;

use anyhow::Context;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// A world-frame pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseJson {
    /// Translation (metres).
    pub xyz: [f64; 3],
    /// Unit quaternion `[w, x, y, z]`.
    pub quat: [f64; 4],
}

impl From<&Isometry3<f64>> for PoseJson {
    fn from(p: &Isometry3<f64>) -> Self {
        let t = p.translation.vector;
        let q = p.rotation.quaternion();
        PoseJson {
            xyz: [t.x, t.y, t.z],
            quat: [q.w, q.i, q.j, q.k],
        }
    }
}

impl PoseJson {
    /// The pose, or `None` when a value is not finite or the quaternion is not unit
    /// (within 1e-6).
    pub fn to_isometry(&self) -> Option<Isometry3<f64>> {
        if !self.xyz.iter().chain(&self.quat).all(|v| v.is_finite()) {
            return None;
        }
        let [w, x, y, z] = self.quat;
        let q = Quaternion::new(w, x, y, z);
        if (q.norm() - 1.0).abs() > 1e-6 {
            return None;
        }
        Some(Isometry3::from_parts(
            Translation3::new(self.xyz[0], self.xyz[1], self.xyz[2]),
            UnitQuaternion::from_quaternion(q),
        ))
    }
}

/// A robot of the plan: its id and joint names in chain order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotEntry {
    /// The scenario's robot id.
    pub id: String,
    /// Joint names, chain order.
    pub joints: Vec<String>,
}

/// A meet point of a task's chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeetPointEntry {
    /// The giving arm.
    pub from: String,
    /// The taking arm.
    pub to: String,
    /// The object's pose at the handover.
    pub object_pose: PoseJson,
    /// The giver's joints there.
    pub q_from: Vec<f64>,
    /// The taker's joints there.
    pub q_to: Vec<f64>,
    /// The giver's grasp id.
    pub grasp_from: String,
    /// The taker's grasp id.
    pub grasp_to: String,
}

/// One task of the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskEntry {
    /// The object moved.
    pub object: String,
    /// The chain of arms, first to last.
    pub arms: Vec<String>,
    /// When its first motion starts.
    pub start: f64,
    /// When its last motion (or wait) ends.
    pub end: f64,
    /// The goal pose of the object.
    pub goal: PoseJson,
    /// Meet points between consecutive arms.
    pub meet_points: Vec<MeetPointEntry>,
}

/// One sample of a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sample {
    /// Time from the plan's start.
    pub t: f64,
    /// Joint values.
    pub q: Vec<f64>,
}

/// What a motion does, in the thesis's primitive tasks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionKindJson {
    /// Empty gripper, to the object or to a meet point.
    Transit,
    /// The last approach to a resting object along the grasp's approach axis.
    Pick,
    /// Holding the object.
    Transfer,
    /// The taker's last approach to a meet point.
    Handover,
    /// Holding the object, the last approach to its goal.
    Place,
    /// Backing off after a release, or clearing the way for another arm.
    Retreat,
}

impl MotionKindJson {
    /// The name in the plan file.
    pub fn name(self) -> &'static str {
        match self {
            MotionKindJson::Transit => "transit",
            MotionKindJson::Pick => "pick",
            MotionKindJson::Transfer => "transfer",
            MotionKindJson::Handover => "handover",
            MotionKindJson::Place => "place",
            MotionKindJson::Retreat => "retreat",
        }
    }
}

/// One motion of one arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionEntry {
    /// The arm.
    pub arm: String,
    /// Index of the task it serves.
    pub task: usize,
    /// What it does.
    pub kind: MotionKindJson,
    /// The object it holds or works on (`null`: none).
    pub object: Option<String>,
    /// Start time.
    pub start: f64,
    /// Duration.
    pub duration: f64,
    /// Samples, first at `start`, last at `start + duration`.
    pub trajectory: Vec<Sample>,
}

/// Attach or detach.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspAction {
    /// The arm takes hold.
    Attach,
    /// The arm lets go.
    Detach,
}

/// A gripper closing or opening.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspEvent {
    /// When.
    pub t: f64,
    /// The arm.
    pub arm: String,
    /// The object.
    pub object: String,
    /// The grasp's id: a grasp of the object in the scenario, or `"<id>/facing"` for the
    /// taker's side of the default relation of an object with one grasp.
    pub grasp: String,
    /// The grasp itself: the tool pose in the object's frame (equal to the scenario's grasp of
    /// that id when it has one). An attached object's pose is the tool pose times its
    /// inverse.
    pub tool_in_object: PoseJson,
    /// Attach or detach.
    pub action: GraspAction,
}

/// A robot's base pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotBase {
    /// The robot.
    pub id: String,
    /// Its base pose (the chain's base link in the world).
    pub pose: PoseJson,
}

/// Mobile bases moving to their poses at a step of the dynamic SSG, at an instant when
/// every arm stands still: from `t` on, every robot's base is at its pose here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseMove {
    /// When.
    pub t: f64,
    /// The scenario's step (`robots[i].base_steps`).
    pub step: usize,
    /// The scenario's scripted event (`events[k]`, a `move_base`) that moved them, if one
    /// did (`relay run`); then the bases it names are at its pose, the others stay.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub event: Option<usize>,
    /// Every robot's base pose from then on (for an event, the bases it moves).
    pub bases: Vec<RobotBase>,
}

/// An object moved by a scripted event of the scenario (`events[k]`, a `move_object`: someone
/// else moved it), at an instant when no arm holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectMove {
    /// When.
    pub t: f64,
    /// The object.
    pub object: String,
    /// Its pose from then on.
    pub pose: PoseJson,
    /// The scenario's event.
    pub event: usize,
}

/// An obstacle that a scripted `add_obstacle` event adds to the cell (`relay run`): the
/// scenario's `events[event].obstacle`, there from time `t` on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleAdd {
    /// When.
    pub t: f64,
    /// The obstacle's id.
    pub obstacle: String,
    /// The scenario's event.
    pub event: usize,
}

/// Planning time per stage (milliseconds).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stages {
    /// Building the SSG and routes.
    pub ssg_ms: f64,
    /// Meet points.
    pub meetpoint_ms: f64,
    /// Motion planning.
    pub motion_ms: f64,
    /// Time parametrisation and scheduling.
    pub schedule_ms: f64,
    /// The validator's replay.
    pub validate_ms: f64,
}

/// A whole plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    /// The scenario's name.
    pub scenario: String,
    /// The seed every random choice was made with.
    pub seed: u64,
    /// The OMPL planner (or AStarGrid).
    pub planner: String,
    /// The robots.
    pub robots: Vec<RobotEntry>,
    /// The tasks, in scenario order.
    pub tasks: Vec<TaskEntry>,
    /// Every motion, sorted by start time.
    pub motions: Vec<MotionEntry>,
    /// Every attach and detach, sorted by time.
    pub grasp_events: Vec<GraspEvent>,
    /// Mobile bases moving between tasks, sorted by time (empty: every base stays where
    /// the scenario puts it at step 0).
    #[serde(default)]
    pub base_moves: Vec<BaseMove>,
    /// Objects moved by scripted events, sorted by time (`relay run`; empty for `relay plan`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub object_moves: Vec<ObjectMove>,
    /// Obstacles added by scripted events, sorted by time (`relay run`; empty for `relay plan`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacle_adds: Vec<ObstacleAdd>,
    /// When the last motion or wait ends.
    pub makespan: f64,
    /// Wall-clock planning time (s).
    pub planning_time_s: f64,
    /// Per-stage planning times.
    pub stages: Stages,
}

impl PlanFile {
    /// Reads a plan file; errors name the file and, for JSON errors, the line and column.
    pub fn read(path: &Path) -> anyhow::Result<PlanFile> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read", path.display()))?;
        serde_json::from_str(&text).map_err(|e| {
            anyhow::anyhow!(
                "{}:{}:{}: not a plan file: {e}",
                path.display(),
                e.line(),
                e.column()
            )
        })
    }

    /// Writes the plan whole or not at all: to a temporary file beside `path`, then renamed.
    pub fn write(&self, path: &Path) -> anyhow::Result<()> {
        write_json_whole(path, self, "plan")
    }
}

/// Writes `value` as pretty JSON (and a newline) to `path` whole or not at all: buffered into a
/// temporary file beside `path` (unique per process, so two writers of one file never share
/// it), synced, then renamed over `path`; on any error the temporary is removed and `path` is
/// untouched. `what` names the file in the temporary's name when `path` has none.
pub fn write_json_whole(
    path: &Path,
    value: &impl serde::Serialize,
    what: &str,
) -> anyhow::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        path.file_name().and_then(|n| n.to_str()).unwrap_or(what),
        std::process::id()
    ));
    let result = (|| -> anyhow::Result<()> {
        let f = std::fs::File::create(&tmp)
            .with_context(|| format!("{}: cannot create", tmp.display()))?;
        let mut w = std::io::BufWriter::new(f);
        serde_json::to_writer_pretty(&mut w, value)?;
        writeln!(w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path).with_context(|| format!("{}: cannot write", path.display()))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
