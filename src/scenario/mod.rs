//! Scenario files (TOML; paths relative to the file): robots, obstacles, objects and their
//! grasps, tasks, an optional PDDL domain and problem, scripted events, motion queries and the
//! planner table. [`Scenario::load`] reads and checks a file; [`Scenario::build_scene`] turns
//! its robots, obstacles and objects into a [`motion::scene::Scene`]. Every error names the
//! file and the key (`robots[1].urdf`) or the line and column, and what is wrong.
//!
//! ```toml
//! name = "panda_table"
//! [scene]
//! safety_margin = 0.01             # metres added around every body pair (default 0)
//! edge_resolution = 0.02           # radians per step when an edge is checked, or
//! edge_tolerance = 0.01            # metres: prove the returned paths free (certified)
//! never_colliding_samples = 2000   # drop link pairs that never touch in this many samples
//! allow = [["panda/panda_hand", "object:cup"]]
//!
//! [[robots]]
//! id = "panda"
//! urdf = "../assets/robots/panda.urdf"
//! base_link = "panda_link0"
//! tip_link = "panda_hand_tcp"
//! base = { xyz = [0.0, 0.0, 0.0], rpy = [0.0, 0.0, 0.0] }   # or quat = [w, x, y, z]
//! tool = { xyz = [0.0, 0.0, 0.0] } # tool frame in the tip link: z approach, y closing
//! start = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
//! base_steps = [{ step = 2, xyz = [1.0, 0.0, 0.0] }]        # mobile base: pose from step 2
//! reach_map = "panda.map"          # optional: the chain's reachability map (see below)
//!
//! [[obstacles]]                     # shape = box (size, full edges) | sphere (radius) |
//! id = "table"                      # cylinder, capsule (radius, length; along z) |
//! shape = "box"                     # mesh (file = OBJ/STL, convex = true for its hull)
//! size = [0.8, 1.2, 0.05]
//! xyz = [0.5, 0.0, 0.4]
//!
//! [[objects]]                       # the same shape keys, and grasps (tool pose in the
//! id = "cup"                        # object's frame)
//! shape = "cylinder"
//! radius = 0.03
//! length = 0.1
//! xyz = [0.5, 0.2, 0.48]
//! grasps = [{ id = "side", xyz = [0.0, 0.0, 0.0], rpy = [0.0, 1.5708, 0.0] }]
//!
//! [[tasks]]
//! object = "cup"
//! goal = { xyz = [0.5, -0.2, 0.48] }
//! start_time = 0.0
//!
//! [pddl]                            # optional task layer (places, names, geometric
//! domain = "domain.pddl"            # predicates, action motions: see PddlSpec)
//! problem = "problem.pddl"
//!
//! [[events]]                        # step = k or time = t; kind = move_object | move_base
//! step = 1                          # (target or robots = [...], pose) | add_obstacle
//! kind = "move_object"
//! target = "cup"
//! pose = { xyz = [0.6, 0.2, 0.48] }
//!
//! [[queries]]                       # motion queries for `relay bench motion`
//! robot = "panda"
//! start = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
//! goal = [1.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.785]    # or goal_pose = { xyz, rpy }
//!
//! [planner]                         # the planner table of DESIGN.md
//! name = "RRTConnect"
//! time_limit = 1.0
//!
//! [plan]                            # relay plan's pipeline (PlanSettings; all optional)
//! pick_wait = 0.5
//! handover_wait = 1.0
//! route = "fewest_handovers"        # or obstacle_count, obstacle_volume
//! ```
//!
//! **`reach_map`** (optional, per robot): a binary reachability map of the chain from
//! `base_link` to `tip_link` (`kinematics::ReachabilityMap`, written by
//! `relay reach build SCENARIO --robot ID -o FILE [--voxel M --directions N --rolls N]`, or by
//! the kinematics crate's `reach_map` example), relative to the scenario file. With one, the SSG (`relay ssg`, `relay plan`,
//! `relay run`) uses the map instead of the robot's reach sphere for its workspace: a world
//! point is in it when its voxel, after the base pose, has a score above 0; two arms share an
//! edge only when a reachable voxel centre of one lies in a reachable voxel of the other; the
//! robots reaching a task's start and goal are those whose map scores them above 0. Without
//! one, the reach sphere (3000 seeded FK samples). When the graph is built, a missing or
//! damaged file, a map of another chain (base or tip link, joint count or the URDF's proven
//! reach bound differ) or a `tool` offset with a translation (the map covers the tip link's
//! origin, not a point beside it) is an error naming the file and `robots[i].reach_map`.
mod build;
mod pddl;
mod raw;

pub use pddl::{ActionMotion, ActionSpec, GeoTest, GeometricSpec, PddlSpec, Role};

use std::fmt;
use std::path::{Path, PathBuf};

use motion::PlannerConfig;
use motion::scene::{Body, Geometry};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};

/// A bad scenario file: the file, where in it, and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {place}: {message}", file.display())]
pub struct ScenarioError {
    /// The scenario file.
    pub file: PathBuf,
    /// The key (`robots[1].urdf`) or `line L, column C`.
    pub place: String,
    /// What is wrong.
    pub message: String,
}

/// A robot of the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// Its id, unique in the scenario.
    pub id: String,
    /// The URDF file (resolved against the scenario's directory).
    pub urdf: PathBuf,
    /// First link of the planned chain.
    pub base_link: String,
    /// The tool link (end of the chain).
    pub tip_link: String,
    /// Where the base link stands in the world.
    pub base: Isometry3<f64>,
    /// The tool frame in the tip link's frame: z the approach axis, y the closing direction
    /// of the fingers (default: the tip link itself). Grasps are tool poses, so one object's
    /// grasps serve every vendor's gripper.
    pub tool: Isometry3<f64>,
    /// Initial joint values, if given.
    pub start: Option<Vec<f64>>,
    /// Base poses of a mobile base from a step on, sorted by step.
    pub base_steps: Vec<(u32, Isometry3<f64>)>,
    /// The chain's reachability-map file (resolved against the scenario's directory), if
    /// given: the SSG's workspace of this robot (see the module docs).
    pub reach_map: Option<PathBuf>,
}

/// A static obstacle, or the shape and pose of an object.
#[derive(Debug, Clone, PartialEq)]
pub struct SolidSpec {
    /// Its id.
    pub id: String,
    /// Its shape.
    pub geometry: Geometry,
    /// Its pose in the world.
    pub pose: Isometry3<f64>,
}

/// A movable object and its grasps.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSpec {
    /// Shape, id and initial pose.
    pub solid: SolidSpec,
    /// Named grasps: the tool frame's pose in the object's frame.
    pub grasps: Vec<(String, Isometry3<f64>)>,
}

/// A pick-and-place task: bring `object` to `goal`, not before `start_time`.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSpec {
    /// The object's id.
    pub object: String,
    /// Its goal pose in the world.
    pub goal: Isometry3<f64>,
    /// Earliest start (seconds).
    pub start_time: f64,
}

/// When a scripted event happens.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventTime {
    /// Before step `k` of the task plan is dispatched.
    Step(u32),
    /// At time `t` (seconds).
    Time(f64),
}

/// What a scripted event does to the world.
#[derive(Debug, Clone, PartialEq)]
pub enum EventAction {
    /// An object is moved (by someone else).
    MoveObject {
        /// The object's id.
        object: String,
        /// Its new pose.
        pose: Isometry3<f64>,
    },
    /// A mobile base drives elsewhere.
    MoveBase {
        /// The robots on that base (each one's base link goes to `pose`).
        robots: Vec<String>,
        /// Its new base pose.
        pose: Isometry3<f64>,
    },
    /// A new static obstacle appears.
    AddObstacle(SolidSpec),
}

/// A scripted event.
#[derive(Debug, Clone, PartialEq)]
pub struct EventSpec {
    /// When.
    pub at: EventTime,
    /// What.
    pub action: EventAction,
}

/// The goal of a motion query.
#[derive(Debug, Clone, PartialEq)]
pub enum QueryGoal {
    /// Joint values.
    Joints(Vec<f64>),
    /// A tool pose in the world.
    Pose(Isometry3<f64>),
}

/// A single-arm motion query (for benchmarks).
#[derive(Debug, Clone, PartialEq)]
pub struct QuerySpec {
    /// The robot's id.
    pub robot: String,
    /// Start joint values.
    pub start: Vec<f64>,
    /// The goal.
    pub goal: QueryGoal,
}

/// Scene-wide settings.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneSettings {
    /// Safety margin (metres), if set.
    pub safety_margin: Option<f64>,
    /// Edge checking resolution (radians), if set.
    pub edge_resolution: Option<f64>,
    /// Certified edge checking tolerance (metres), if set.
    pub edge_tolerance: Option<f64>,
    /// Samples for never-colliding link pairs (0 or unset: none).
    pub never_colliding_samples: usize,
    /// Extra allowed-collision pairs.
    pub allow: Vec<(Body, Body)>,
}

/// A checked scenario file.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The file it was read from.
    pub path: PathBuf,
    /// Its name (default: the file stem).
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// Scene-wide settings.
    pub scene: SceneSettings,
    /// Robots, in file order.
    pub robots: Vec<RobotSpec>,
    /// Static obstacles.
    pub obstacles: Vec<SolidSpec>,
    /// Movable objects.
    pub objects: Vec<ObjectSpec>,
    /// Pick-and-place tasks.
    pub tasks: Vec<TaskSpec>,
    /// The task layer (`[pddl]`), if the scenario has one.
    pub pddl: Option<PddlSpec>,
    /// Scripted events.
    pub events: Vec<EventSpec>,
    /// Motion queries.
    pub queries: Vec<QuerySpec>,
    /// The planner table (default: RRTConnect with its defaults).
    pub planner: PlannerConfig,
    /// Settings of `relay plan`'s pipeline (the `[plan]` table).
    pub plan: PlanSettings,
}

/// How `relay plan` picks the chain of arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RouteRule {
    /// The fewest handovers (BFS, the thesis's Def. 4.2.4) (default).
    #[default]
    FewestHandovers,
    /// The least obstacle cost: the number of obstacles under each arm's workspace
    /// (Dijkstra, Defs. 4.2.5-4.2.7).
    ObstacleCount,
    /// The least obstacle volume under the arms' workspaces (the thesis's future work).
    ObstacleVolume,
}

/// The `[plan]` table: fixed waits of the thesis's eq. 2.1.1, approach distance, time
/// parametrisation and route rule.
///
/// ```toml
/// [plan]
/// pick_wait = 0.5        # seconds the gripper takes to close on an object (default 0.5)
/// release_wait = 0.5     # seconds to open and let go (default 0.5)
/// handover_wait = 1.0    # seconds both hands hold the object at a meet point (default 1.0)
/// approach = 0.06        # metres the tool backs off along its approach axis (default 0.06)
/// acceleration = 3.0     # joint acceleration limit, rad/s^2 (URDF has none; default 3.0)
/// default_velocity = 1.0 # rad/s for joints whose URDF gives no velocity (default: error)
/// handover_gap = 0.0     # metres between the tools for an object with one grasp (default 0)
/// route = "fewest_handovers"   # or "obstacle_count", "obstacle_volume"
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSettings {
    /// Wait at a pick (s).
    pub pick_wait: f64,
    /// Wait at a release (s).
    pub release_wait: f64,
    /// Wait at a handover (s).
    pub handover_wait: f64,
    /// Approach and back-off distance along the tool's z axis (m).
    pub approach: f64,
    /// Joint acceleration limit (rad/s² or m/s²).
    pub acceleration: f64,
    /// Velocity for joints without a URDF velocity limit.
    pub default_velocity: Option<f64>,
    /// Gap between the two tools of the default (facing) relation (m).
    pub handover_gap: f64,
    /// How the chain of arms is chosen.
    pub route: RouteRule,
}

impl Default for PlanSettings {
    fn default() -> Self {
        PlanSettings {
            pick_wait: 0.5,
            release_wait: 0.5,
            handover_wait: 1.0,
            approach: 0.06,
            acceleration: 3.0,
            default_velocity: None,
            handover_gap: 0.0,
            route: RouteRule::FewestHandovers,
        }
    }
}

/// Builds errors that name the file.
struct Ctx<'a> {
    file: &'a Path,
    dir: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, place: impl fmt::Display, message: impl fmt::Display) -> ScenarioError {
        ScenarioError {
            file: self.file.to_path_buf(),
            place: place.to_string(),
            message: message.to_string(),
        }
    }

    fn path(&self, place: &str, rel: &str) -> Result<PathBuf, ScenarioError> {
        let p = self.dir.join(rel);
        if !p.is_file() {
            return Err(self.err(place, format!("no such file: {}", p.display())));
        }
        Ok(p)
    }

    fn finite(&self, place: &str, v: &[f64], len: Option<usize>) -> Result<(), ScenarioError> {
        if let Some(n) = len
            && v.len() != n
        {
            return Err(self.err(place, format!("expected {n} numbers, found {}", v.len())));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(self.err(format!("{place}[{i}]"), "not a finite number"));
        }
        Ok(())
    }

    fn pose(
        &self,
        place: &str,
        xyz: &Option<Vec<f64>>,
        rpy: &Option<Vec<f64>>,
        quat: &Option<Vec<f64>>,
    ) -> Result<Isometry3<f64>, ScenarioError> {
        let t = match xyz {
            Some(v) => {
                self.finite(&format!("{place}xyz"), v, Some(3))?;
                Translation3::new(v[0], v[1], v[2])
            }
            None => Translation3::identity(),
        };
        let r = match (rpy, quat) {
            (Some(_), Some(_)) => {
                return Err(self.err(place_or(place), "give either rpy or quat, not both"));
            }
            (Some(v), None) => {
                self.finite(&format!("{place}rpy"), v, Some(3))?;
                UnitQuaternion::from_euler_angles(v[0], v[1], v[2])
            }
            (None, Some(v)) => {
                self.finite(&format!("{place}quat"), v, Some(4))?;
                let q = Quaternion::new(v[0], v[1], v[2], v[3]);
                let n = q.norm();
                if (n - 1.0).abs() > 1e-3 {
                    return Err(self.err(
                        format!("{place}quat"),
                        format!("not a unit quaternion (norm {n:.6}); give [w, x, y, z]"),
                    ));
                }
                UnitQuaternion::from_quaternion(q)
            }
            (None, None) => UnitQuaternion::identity(),
        };
        Ok(Isometry3::from_parts(t, r))
    }

    fn raw_pose(&self, place: &str, p: &raw::Pose) -> Result<Isometry3<f64>, ScenarioError> {
        self.pose(&format!("{place}."), &p.xyz, &p.rpy, &p.quat)
    }

    fn body(&self, place: &str, s: &str) -> Result<Body, ScenarioError> {
        if let Some(id) = s.strip_prefix("obstacle:") {
            Ok(Body::Obstacle(id.to_owned()))
        } else if let Some(id) = s.strip_prefix("object:") {
            Ok(Body::Object(id.to_owned()))
        } else if let Some((robot, link)) = s.split_once('/') {
            Ok(Body::link(robot, link))
        } else {
            Err(self.err(
                place,
                format!("'{s}' is not a body: write robot/link, obstacle:id or object:id"),
            ))
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn solid(
        &self,
        place: &str,
        id: &str,
        shape: &str,
        size: &Option<Vec<f64>>,
        radius: Option<f64>,
        length: Option<f64>,
        file: &Option<String>,
        convex: Option<bool>,
        pose: Isometry3<f64>,
    ) -> Result<SolidSpec, ScenarioError> {
        let allowed: &[&str] = match shape {
            "box" => &["size"],
            "sphere" => &["radius"],
            "cylinder" | "capsule" => &["radius", "length"],
            "mesh" => &["file", "convex"],
            other => {
                return Err(self.err(
                    format!("{place}.shape"),
                    format!(
                        "unknown shape '{other}' (shapes: box, sphere, cylinder, capsule, mesh)"
                    ),
                ));
            }
        };
        let given = [
            ("size", size.is_some()),
            ("radius", radius.is_some()),
            ("length", length.is_some()),
            ("file", file.is_some()),
            ("convex", convex.is_some()),
        ];
        for (key, present) in given {
            if present && !allowed.contains(&key) {
                return Err(self.err(
                    format!("{place}.{key}"),
                    format!("a {shape} has no '{key}' (it takes {})", allowed.join(", ")),
                ));
            }
        }
        let need = |key: &str, v: Option<f64>| -> Result<f64, ScenarioError> {
            match v {
                Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                Some(x) => Err(self.err(
                    format!("{place}.{key}"),
                    format!("must be positive, not {x}"),
                )),
                None => Err(self.err(format!("{place}.{key}"), format!("a {shape} needs '{key}'"))),
            }
        };
        let geometry = match shape {
            "box" => {
                let v = size
                    .as_ref()
                    .ok_or_else(|| self.err(format!("{place}.size"), "a box needs 'size'"))?;
                self.finite(&format!("{place}.size"), v, Some(3))?;
                if let Some(i) = v.iter().position(|x| *x <= 0.0) {
                    return Err(self.err(format!("{place}.size[{i}]"), "must be positive"));
                }
                Geometry::Box {
                    size: Vector3::new(v[0], v[1], v[2]),
                }
            }
            "sphere" => Geometry::Sphere {
                radius: need("radius", radius)?,
            },
            "cylinder" => Geometry::Cylinder {
                radius: need("radius", radius)?,
                length: need("length", length)?,
            },
            "capsule" => Geometry::Capsule {
                radius: need("radius", radius)?,
                length: need("length", length)?,
            },
            _ => {
                let rel = file
                    .as_ref()
                    .ok_or_else(|| self.err(format!("{place}.file"), "a mesh needs 'file'"))?;
                let path = self.path(&format!("{place}.file"), rel)?;
                let ext = path
                    .extension()
                    .and_then(|e| e.to_str())
                    .map(str::to_ascii_lowercase);
                let mesh = match ext.as_deref() {
                    Some("obj") => Geometry::from_obj_file(&path),
                    Some("stl") => Geometry::from_stl_file(&path),
                    _ => {
                        return Err(
                            self.err(format!("{place}.file"), "a mesh file must be .obj or .stl")
                        );
                    }
                }
                .map_err(|e| self.err(format!("{place}.file"), e))?;
                match (mesh, convex.unwrap_or(false)) {
                    (Geometry::TriangleMesh { vertices, .. }, true) => {
                        Geometry::ConvexMesh { points: vertices }
                    }
                    (m, _) => m,
                }
            }
        };
        Ok(SolidSpec {
            id: id.to_owned(),
            geometry,
            pose,
        })
    }

    fn raw_solid(&self, place: &str, s: &raw::Solid) -> Result<SolidSpec, ScenarioError> {
        let pose = self.pose(&format!("{place}."), &s.xyz, &s.rpy, &s.quat)?;
        self.solid(
            place, &s.id, &s.shape, &s.size, s.radius, s.length, &s.file, s.convex, pose,
        )
    }
}

fn plan_settings(ctx: &Ctx<'_>, raw: &raw::PlanSettings) -> Result<PlanSettings, ScenarioError> {
    let d = PlanSettings::default();
    let non_negative = |key: &str, v: Option<f64>, default: f64| match v {
        None => Ok(default),
        Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
        Some(x) => Err(ctx.err(
            format!("plan.{key}"),
            format!("must be a finite number >= 0, not {x}"),
        )),
    };
    let positive = |key: &str, v: Option<f64>, default: f64| match v {
        None => Ok(default),
        Some(x) if x.is_finite() && x > 0.0 => Ok(x),
        Some(x) => Err(ctx.err(
            format!("plan.{key}"),
            format!("must be a positive number, not {x}"),
        )),
    };
    let route = match raw.route.as_deref() {
        None | Some("fewest_handovers") => RouteRule::FewestHandovers,
        Some("obstacle_count") => RouteRule::ObstacleCount,
        Some("obstacle_volume") => RouteRule::ObstacleVolume,
        Some(other) => {
            return Err(ctx.err(
                "plan.route",
                format!(
                    "unknown route rule '{other}' (rules: fewest_handovers, obstacle_count, obstacle_volume)"
                ),
            ));
        }
    };
    Ok(PlanSettings {
        pick_wait: non_negative("pick_wait", raw.pick_wait, d.pick_wait)?,
        release_wait: non_negative("release_wait", raw.release_wait, d.release_wait)?,
        handover_wait: non_negative("handover_wait", raw.handover_wait, d.handover_wait)?,
        approach: non_negative("approach", raw.approach, d.approach)?,
        acceleration: positive("acceleration", raw.acceleration, d.acceleration)?,
        default_velocity: match raw.default_velocity {
            None => None,
            Some(v) => Some(positive("default_velocity", Some(v), 1.0)?),
        },
        handover_gap: non_negative("handover_gap", raw.handover_gap, d.handover_gap)?,
        route,
    })
}

fn place_or(place: &str) -> String {
    let p = place.trim_end_matches('.');
    if p.is_empty() {
        "pose".into()
    } else {
        p.into()
    }
}

/// Line and column (1-based) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn unique<'a>(
    ctx: &Ctx<'_>,
    what: &str,
    ids: impl Iterator<Item = &'a str>,
) -> Result<(), ScenarioError> {
    let mut seen = std::collections::HashSet::new();
    for (i, id) in ids.enumerate() {
        if id.is_empty() {
            return Err(ctx.err(format!("{what}[{i}].id"), "must not be empty"));
        }
        if !seen.insert(id) {
            return Err(ctx.err(format!("{what}[{i}].id"), format!("duplicate id '{id}'")));
        }
    }
    Ok(())
}

impl Scenario {
    /// Reads and checks a scenario file: syntax, keys, numbers, referenced files and ids. The
    /// robots' URDFs are read by [`Scenario::build_scene`].
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            file: path.to_path_buf(),
            place: "file".into(),
            message: format!("cannot read: {e}"),
        })?;
        Self::from_toml_str(&text, path)
    }

    /// Checks scenario text as if read from `path` (relative paths resolve against its
    /// directory; errors name it).
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let dir = path.parent().unwrap_or(Path::new("."));
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        let ctx = Ctx { file: path, dir };
        let file: raw::File = toml::from_str(text).map_err(|e| {
            let place = match e.span() {
                Some(span) => {
                    let (l, c) = line_col(text, span.start);
                    format!("line {l}, column {c}")
                }
                None => "toml".into(),
            };
            ctx.err(place, e.message().trim())
        })?;
        unique(&ctx, "robots", file.robots.iter().map(|r| r.id.as_str()))?;
        unique(
            &ctx,
            "obstacles",
            file.obstacles.iter().map(|o| o.id.as_str()),
        )?;
        unique(&ctx, "objects", file.objects.iter().map(|o| o.id.as_str()))?;

        let s = &file.scene;
        if let Some(m) = s.safety_margin
            && !(m.is_finite() && m >= 0.0)
        {
            return Err(ctx.err("scene.safety_margin", "must be a finite number >= 0"));
        }
        if let Some(r) = s.edge_resolution
            && !(r.is_finite() && r > 0.0)
        {
            return Err(ctx.err("scene.edge_resolution", "must be a positive number"));
        }
        if let Some(t) = s.edge_tolerance
            && !(t.is_finite() && t > 0.0)
        {
            return Err(ctx.err("scene.edge_tolerance", "must be a positive length (metres)"));
        }
        let allow = s
            .allow
            .iter()
            .enumerate()
            .map(|(i, [a, b])| {
                let place = format!("scene.allow[{i}]");
                Ok((ctx.body(&place, a)?, ctx.body(&place, b)?))
            })
            .collect::<Result<Vec<_>, ScenarioError>>()?;
        let scene = SceneSettings {
            safety_margin: s.safety_margin,
            edge_resolution: s.edge_resolution,
            edge_tolerance: s.edge_tolerance,
            never_colliding_samples: s.never_colliding_samples.unwrap_or(0),
            allow,
        };

        let mut robots = Vec::new();
        for (i, r) in file.robots.iter().enumerate() {
            let place = format!("robots[{i}]");
            let urdf = ctx.path(&format!("{place}.urdf"), &r.urdf)?;
            let base = ctx.raw_pose(&format!("{place}.base"), &r.base)?;
            let tool = ctx.raw_pose(&format!("{place}.tool"), &r.tool)?;
            let reach_map = r
                .reach_map
                .as_ref()
                .map(|m| ctx.path(&format!("{place}.reach_map"), m))
                .transpose()?;
            if let Some(q) = &r.start {
                ctx.finite(&format!("{place}.start"), q, None)?;
            }
            let mut base_steps = Vec::new();
            for (k, b) in r.base_steps.iter().enumerate() {
                let p = format!("{place}.base_steps[{k}].");
                base_steps.push((b.step, ctx.pose(&p, &b.xyz, &b.rpy, &b.quat)?));
            }
            base_steps.sort_by_key(|(k, _)| *k);
            if let Some(w) = base_steps.windows(2).find(|w| w[0].0 == w[1].0) {
                return Err(ctx.err(
                    format!("{place}.base_steps"),
                    format!("step {} is given twice", w[0].0),
                ));
            }
            robots.push(RobotSpec {
                id: r.id.clone(),
                urdf,
                base_link: r.base_link.clone(),
                tip_link: r.tip_link.clone(),
                base,
                tool,
                start: r.start.clone(),
                base_steps,
                reach_map,
            });
        }
        let robot_known = |place: &str, id: &str| -> Result<(), ScenarioError> {
            if robots.iter().any(|r| r.id == id) {
                Ok(())
            } else {
                Err(ctx.err(place, format!("no robot '{id}' in the scenario")))
            }
        };

        let obstacles = file
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| ctx.raw_solid(&format!("obstacles[{i}]"), o))
            .collect::<Result<Vec<_>, _>>()?;

        let mut objects = Vec::new();
        for (i, o) in file.objects.iter().enumerate() {
            let place = format!("objects[{i}]");
            let pose = ctx.pose(&format!("{place}."), &o.xyz, &o.rpy, &o.quat)?;
            let solid = ctx.solid(
                &place, &o.id, &o.shape, &o.size, o.radius, o.length, &o.file, o.convex, pose,
            )?;
            let mut grasps = Vec::new();
            for (k, g) in o.grasps.iter().enumerate() {
                let p = format!("{place}.grasps[{k}].");
                let id = g.id.clone().unwrap_or_else(|| format!("grasp{k}"));
                if grasps.iter().any(|(n, _)| *n == id) {
                    return Err(ctx.err(
                        format!("{place}.grasps[{k}].id"),
                        format!("duplicate grasp id '{id}'"),
                    ));
                }
                grasps.push((id, ctx.pose(&p, &g.xyz, &g.rpy, &g.quat)?));
            }
            objects.push(ObjectSpec { solid, grasps });
        }
        let object_known = |place: &str, id: &str| -> Result<(), ScenarioError> {
            if objects.iter().any(|o| o.solid.id == id) {
                Ok(())
            } else {
                Err(ctx.err(place, format!("no object '{id}' in the scenario")))
            }
        };

        let mut tasks = Vec::new();
        for (i, t) in file.tasks.iter().enumerate() {
            let place = format!("tasks[{i}]");
            object_known(&format!("{place}.object"), &t.object)?;
            if !(t.start_time.is_finite() && t.start_time >= 0.0) {
                return Err(ctx.err(format!("{place}.start_time"), "must be >= 0"));
            }
            tasks.push(TaskSpec {
                object: t.object.clone(),
                goal: ctx.raw_pose(&format!("{place}.goal"), &t.goal)?,
                start_time: t.start_time,
            });
        }

        let pddl = match &file.pddl {
            Some(p) => Some(pddl::parse(&ctx, p)?),
            None => None,
        };

        let mut events = Vec::new();
        for (i, e) in file.events.iter().enumerate() {
            let place = format!("events[{i}]");
            let at = match (e.step, e.time) {
                (Some(k), None) => EventTime::Step(k),
                (None, Some(t)) if t.is_finite() && t >= 0.0 => EventTime::Time(t),
                (None, Some(_)) => {
                    return Err(ctx.err(format!("{place}.time"), "must be a time >= 0"));
                }
                _ => return Err(ctx.err(&place, "give exactly one of 'step' and 'time'")),
            };
            let target = || {
                e.target
                    .clone()
                    .ok_or_else(|| ctx.err(format!("{place}.target"), "missing"))
            };
            let pose = || match &e.pose {
                Some(p) => ctx.raw_pose(&format!("{place}.pose"), p),
                None => Err(ctx.err(format!("{place}.pose"), "missing")),
            };
            let action = match e.kind.as_str() {
                "move_object" => {
                    let object = target()?;
                    object_known(&format!("{place}.target"), &object)?;
                    EventAction::MoveObject {
                        object,
                        pose: pose()?,
                    }
                }
                "move_base" => {
                    let robots = match (&e.target, &e.robots) {
                        (Some(r), None) => vec![r.clone()],
                        (None, Some(v)) if !v.is_empty() => v.clone(),
                        _ => {
                            return Err(ctx.err(
                                &place,
                                "give exactly one of 'target' (a robot) and 'robots' (robots whose bases move together)",
                            ));
                        }
                    };
                    for (k, r) in robots.iter().enumerate() {
                        let key = if e.target.is_some() {
                            format!("{place}.target")
                        } else {
                            format!("{place}.robots[{k}]")
                        };
                        robot_known(&key, r)?;
                    }
                    EventAction::MoveBase {
                        robots,
                        pose: pose()?,
                    }
                }
                "add_obstacle" => {
                    let o = e
                        .obstacle
                        .as_ref()
                        .ok_or_else(|| ctx.err(format!("{place}.obstacle"), "missing"))?;
                    EventAction::AddObstacle(ctx.raw_solid(&format!("{place}.obstacle"), o)?)
                }
                other => {
                    return Err(ctx.err(
                        format!("{place}.kind"),
                        format!(
                            "unknown event '{other}' (events: move_object, move_base, add_obstacle)"
                        ),
                    ));
                }
            };
            events.push(EventSpec { at, action });
        }

        let mut queries = Vec::new();
        for (i, q) in file.queries.iter().enumerate() {
            let place = format!("queries[{i}]");
            robot_known(&format!("{place}.robot"), &q.robot)?;
            ctx.finite(&format!("{place}.start"), &q.start, None)?;
            let goal = match (&q.goal, &q.goal_pose) {
                (Some(g), None) => {
                    ctx.finite(&format!("{place}.goal"), g, Some(q.start.len()))?;
                    QueryGoal::Joints(g.clone())
                }
                (None, Some(p)) => QueryGoal::Pose(ctx.raw_pose(&format!("{place}.goal_pose"), p)?),
                _ => return Err(ctx.err(&place, "give exactly one of 'goal' and 'goal_pose'")),
            };
            queries.push(QuerySpec {
                robot: q.robot.clone(),
                start: q.start.clone(),
                goal,
            });
        }

        let planner = file
            .planner
            .unwrap_or_else(|| PlannerConfig::new("RRTConnect"));
        planner.validate().map_err(|e| ctx.err("planner", e))?;

        let plan = plan_settings(&ctx, &file.plan)?;

        let name = file.name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        });
        Ok(Scenario {
            path: path.to_path_buf(),
            name,
            description: file.description,
            scene,
            robots,
            obstacles,
            objects,
            tasks,
            pddl,
            events,
            queries,
            planner,
            plan,
        })
    }

    fn err(&self, place: impl fmt::Display, message: impl fmt::Display) -> ScenarioError {
        ScenarioError {
            file: self.path.clone(),
            place: place.to_string(),
            message: message.to_string(),
        }
    }

    /// Index of robot `id`.
    pub fn robot(&self, id: &str) -> Option<&RobotSpec> {
        self.robots.iter().find(|r| r.id == id)
    }
}

#[cfg(test)]
mod tests;
