//! The scenario file as written: serde types that mirror the TOML tables one to one. Every
//! table rejects unknown keys, so a misspelt key is an error, not a silent default.
use motion::PlannerConfig;
use serde::Deserialize;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct File {
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    #[serde(default)]
    pub scene: SceneSettings,
    #[serde(default)]
    pub robots: Vec<Robot>,
    #[serde(default)]
    pub obstacles: Vec<Solid>,
    #[serde(default)]
    pub objects: Vec<Object>,
    #[serde(default)]
    pub tasks: Vec<Task>,
    pub pddl: Option<Pddl>,
    #[serde(default)]
    pub events: Vec<Event>,
    #[serde(default)]
    pub queries: Vec<Query>,
    pub planner: Option<PlannerConfig>,
    #[serde(default)]
    pub plan: PlanSettings,
}

/// The `[plan]` table: settings of `relay plan`'s pipeline.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlanSettings {
    pub pick_wait: Option<f64>,
    pub release_wait: Option<f64>,
    pub handover_wait: Option<f64>,
    pub approach: Option<f64>,
    pub acceleration: Option<f64>,
    pub default_velocity: Option<f64>,
    pub handover_gap: Option<f64>,
    pub route: Option<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SceneSettings {
    pub safety_margin: Option<f64>,
    pub edge_resolution: Option<f64>,
    pub edge_tolerance: Option<f64>,
    /// Random configurations per robot used to find never-colliding link pairs (0: none).
    pub never_colliding_samples: Option<usize>,
    /// Extra allowed-collision entries: pairs of bodies, `robot/link`, `obstacle:id` or
    /// `object:id`.
    #[serde(default)]
    pub allow: Vec<[String; 2]>,
}

/// A pose: translation and either roll-pitch-yaw (URDF's fixed-axis convention) or a unit
/// quaternion `[w, x, y, z]`.
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Pose {
    pub xyz: Option<Vec<f64>>,
    pub rpy: Option<Vec<f64>>,
    pub quat: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Robot {
    pub id: String,
    pub urdf: String,
    pub base_link: String,
    pub tip_link: String,
    #[serde(default)]
    pub base: Pose,
    /// The tool frame in the tip link's frame (z approach, y closing).
    #[serde(default)]
    pub tool: Pose,
    /// Initial joint values (default: zeros clamped into the limits).
    pub start: Option<Vec<f64>>,
    /// Base poses of a mobile robot from step `k` on.
    #[serde(default)]
    pub base_steps: Vec<BaseStep>,
    /// A reachability-map file of the chain (relative to the scenario file).
    pub reach_map: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct BaseStep {
    pub step: u32,
    pub xyz: Option<Vec<f64>>,
    pub rpy: Option<Vec<f64>>,
    pub quat: Option<Vec<f64>>,
}

/// A shape and its pose; which keys apply depends on `shape`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Solid {
    pub id: String,
    pub shape: String,
    pub size: Option<Vec<f64>>,
    pub radius: Option<f64>,
    pub length: Option<f64>,
    pub file: Option<String>,
    pub convex: Option<bool>,
    pub xyz: Option<Vec<f64>>,
    pub rpy: Option<Vec<f64>>,
    pub quat: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Object {
    pub id: String,
    pub shape: String,
    pub size: Option<Vec<f64>>,
    pub radius: Option<f64>,
    pub length: Option<f64>,
    pub file: Option<String>,
    pub convex: Option<bool>,
    pub xyz: Option<Vec<f64>>,
    pub rpy: Option<Vec<f64>>,
    pub quat: Option<Vec<f64>>,
    #[serde(default)]
    pub grasps: Vec<Grasp>,
}

/// A grasp: the tool frame's pose in the object's frame.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Grasp {
    pub id: Option<String>,
    pub xyz: Option<Vec<f64>>,
    pub rpy: Option<Vec<f64>>,
    pub quat: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Task {
    pub object: String,
    pub goal: Pose,
    #[serde(default)]
    pub start_time: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Pddl {
    pub domain: String,
    pub problem: String,
    /// Metres: an object stands at a place when its pose is within this of the place's.
    pub tolerance: Option<f64>,
    /// Metres between an object's lowest point and the surface of the place it stands at.
    pub clearance: Option<f64>,
    /// PDDL object name → scenario id (robots, objects), where they differ.
    #[serde(default)]
    pub names: std::collections::BTreeMap<String, String>,
    /// Named places: support points (z up) objects stand at.
    #[serde(default)]
    pub places: std::collections::BTreeMap<String, Pose>,
    /// Predicate → its geometric test.
    #[serde(default)]
    pub geometric: std::collections::BTreeMap<String, Mapping>,
    /// Action → the motions it runs.
    #[serde(default)]
    pub actions: std::collections::BTreeMap<String, Mapping>,
}

/// A predicate's test or an action's motion, with the role of each parameter.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Mapping {
    pub test: Option<String>,
    pub motion: Option<String>,
    pub args: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Event {
    pub step: Option<u32>,
    pub time: Option<f64>,
    pub kind: String,
    /// The object or robot the event acts on (`move_object`, `move_base`).
    pub target: Option<String>,
    /// Robots whose bases move together to `pose` (`move_base`, instead of `target`).
    pub robots: Option<Vec<String>>,
    pub pose: Option<Pose>,
    /// The obstacle an `add_obstacle` event adds.
    pub obstacle: Option<Solid>,
}

/// A motion query for `relay bench motion`: a robot, a start and a joint or tool-pose goal.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Query {
    pub robot: String,
    pub start: Vec<f64>,
    pub goal: Option<Vec<f64>>,
    pub goal_pose: Option<Pose>,
}
