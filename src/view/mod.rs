//! The plan viewer (`relay view`): a plan file replayed into one self-contained HTML page that
//! animates the plan in 3-D with three.js (vendored under `assets/js`, inlined; no network).
//!
//! Everything geometric is computed here, in Rust, so the page needs no kinematics of its own:
//! [`frames`] poses every robot link with collision shapes (forward kinematics of the planning
//! scene, each base where the plan's base moves put it), every object (resting, or at its
//! holder's tool pose times the grasp's inverse between an attach and a detach; a resting
//! object where the latest of the plan's `object_moves` at or before the frame's time put it)
//! and every tool, at a fixed rate from t = 0 to the makespan, and gives each obstacle that a
//! scripted event adds (the plan's `obstacle_adds`) the first frame it is shown in; [`page`]
//! writes them with the shapes, the meet points and the arms' motions (their primitive task
//! over time) into the page.
//!
//! Wire format of the data in the page (`<script type="application/json" id="plan-data">`):
//! [`ViewData`], serialised with serde; poses are `[x, y, z, qx, qy, qz, qw]` rounded to
//! 1e-4 (m and quaternion units), frame `k` is at `t = min(k / rate, makespan)`.
use std::path::Path;
use std::process::Command;
use std::sync::Arc;

use motion::scene::{Scene, SceneError};
use nalgebra::Isometry3;
use parry3d_f64::shape::SharedShape;
use serde::Serialize;

use crate::planfile::{GraspAction, PlanFile, PoseJson};
use crate::scenario::{EventAction, Scenario, ScenarioError, SolidSpec};
use crate::validate::{ArmTimeline, PlanProblem};

mod page;

pub use page::page;

/// Default frame rate of the pose data (frames per second).
pub const DEFAULT_RATE: f64 = 30.0;
/// Most frames a page holds (about 55 min at 30 Hz): the page's data grows with them.
pub const MAX_FRAMES: usize = 100_000;
/// Most triangles a mesh is drawn with; a finer mesh is drawn as its convex hull.
pub const MAX_TRIANGLES: usize = 20_000;

/// Settings of the viewer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewOptions {
    /// Frames per second of the pose data (> 0, finite; default: [`DEFAULT_RATE`]).
    pub rate: f64,
}

impl Default for ViewOptions {
    fn default() -> Self {
        ViewOptions { rate: DEFAULT_RATE }
    }
}

/// Why a plan cannot be shown.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ViewError {
    /// The rate is not a positive finite number.
    #[error("the rate must be a positive number of frames per second, not {0}")]
    BadRate(f64),
    /// The plan spans too many frames at this rate.
    #[error("{frames} frames at {rate} Hz over {makespan} s are more than {MAX_FRAMES}")]
    TooManyFrames {
        /// Frames needed.
        frames: f64,
        /// The rate (Hz).
        rate: f64,
        /// The plan's makespan (s).
        makespan: f64,
    },
    /// An `obstacle_adds` entry whose scenario event does not add that obstacle (so the page
    /// has no shape to draw for it).
    #[error("{place}: the scenario's events[{event}] does not add obstacle '{obstacle}'")]
    NotAnObstacleEvent {
        /// Where in the plan file (`obstacle_adds[0]`).
        place: String,
        /// The event index given.
        event: usize,
        /// The obstacle id given.
        obstacle: String,
    },
    /// The plan does not fit the scenario or holds bad values; `place` is where in the plan.
    #[error("{place}: {problem}")]
    BadPlan {
        /// Where in the plan file (`motions[3].trajectory[2].q`).
        place: String,
        /// What is wrong.
        problem: PlanProblem,
    },
    /// The scenario's world could not be built.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The planning scene refused a query (an internal error: the input was checked).
    #[error("the scene refused a query: {0}")]
    Scene(#[from] SceneError),
}

/// Headless Chromium with WebGL on the CPU (SwiftShader through ANGLE), its own profile in
/// `profile`, and a virtual-time budget so that it acts once the page has loaded; the program
/// is `RELAY_CHROMIUM` if set, else `chromium` on the PATH. Add `--screenshot=FILE` or
/// `--dump-dom`, `--window-size=W,H` and the page's URL (`file://PAGE#t=T&size=WxH`).
pub fn chromium_command(profile: &Path) -> Command {
    let program = std::env::var_os("RELAY_CHROMIUM").unwrap_or_else(|| "chromium".into());
    let mut cmd = Command::new(program);
    cmd.args([
        "--headless=new",
        "--no-sandbox",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--hide-scrollbars",
        "--no-first-run",
        "--disable-extensions",
        "--virtual-time-budget=5000",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    cmd
}

fn bad(place: impl Into<String>, problem: PlanProblem) -> ViewError {
    ViewError::BadPlan {
        place: place.into(),
        problem,
    }
}

/// A shape as the page draws it, in its body's frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ShapeData {
    /// A box of full edge lengths `size`.
    Box {
        /// Full edge lengths (m).
        size: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along y (three.js's and parry's axis).
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// A capsule between two points.
    Capsule {
        /// One end of its segment.
        a: [f64; 3],
        /// The other end.
        b: [f64; 3],
        /// Radius (m).
        radius: f64,
    },
    /// A triangle mesh: `vertices` flat `[x, y, z, ...]`, `triangles` flat vertex indices.
    Mesh {
        /// Vertex coordinates.
        vertices: Vec<f64>,
        /// Three indices per triangle.
        triangles: Vec<u32>,
    },
}

/// One shape of a body and its pose in the body's frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlacedShape {
    /// The shape.
    pub shape: ShapeData,
    /// Its pose in the body's frame.
    pub pose: [f64; 7],
}

/// What a body is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyKind {
    /// A link of a robot.
    Link,
    /// A static obstacle.
    Obstacle,
    /// A movable object.
    Object,
}

/// A rigid body of the scene: its shapes and where it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodyData {
    /// `robot/link`, the obstacle's or the object's id.
    pub name: String,
    /// What it is.
    pub kind: BodyKind,
    /// The robot's index in [`ViewData::arms`] (links only).
    pub arm: Option<usize>,
    /// Its shapes in its frame.
    pub shapes: Vec<PlacedShape>,
    /// Its pose when it never moves (obstacles; links and objects that stay put).
    pub pose: Option<[f64; 7]>,
    /// Else its index among the moving bodies ([`ViewData::poses`]).
    pub track: Option<usize>,
    /// The first frame it is shown in: an obstacle that a scripted `add_obstacle` event adds
    /// at time `t` is hidden in the frames before `t` (`None`: shown in every frame; a value of
    /// [`ViewData::frames`] or more: never shown).
    pub shown_from: Option<usize>,
}

/// A robot arm.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArmData {
    /// The scenario's id.
    pub id: String,
    /// Its colour, `#rrggbb` (the SVG views' colour of the same index).
    pub colour: String,
    /// Its tool position at each frame, flat `[x, y, z, ...]`.
    pub tool_path: Vec<f64>,
}

/// A motion of an arm, for the page's "what is each arm doing" text.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotionData {
    /// Index in [`ViewData::arms`].
    pub arm: usize,
    /// The primitive task: transit, pick, transfer, handover, place, retreat.
    pub kind: &'static str,
    /// The object it holds or works on.
    pub object: Option<String>,
    /// Index of its task.
    pub task: usize,
    /// Start (s).
    pub start: f64,
    /// End (s).
    pub end: f64,
}

/// A stretch of time during which an arm holds an object (from its attach to its detach, or
/// to the taker's attach at a handover).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HoldData {
    /// Index in [`ViewData::arms`].
    pub arm: usize,
    /// The object.
    pub object: String,
    /// From (s).
    pub from: f64,
    /// To (s).
    pub to: f64,
}

/// A meet point of a task.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeetData {
    /// Index of the task.
    pub task: usize,
    /// The giving arm's index.
    pub from: usize,
    /// The taking arm's index.
    pub to: usize,
    /// The object's pose there.
    pub pose: [f64; 7],
}

/// Everything the page shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViewData {
    /// The scenario's name.
    pub scenario: String,
    /// The plan's makespan (s).
    pub makespan: f64,
    /// Frames per second.
    pub rate: f64,
    /// Number of frames.
    pub frames: usize,
    /// The robots, in scenario order.
    pub arms: Vec<ArmData>,
    /// Every body: links with collision shapes (robot by robot), obstacles, objects.
    pub bodies: Vec<BodyData>,
    /// Number of moving bodies.
    pub tracks: usize,
    /// Poses of the moving bodies, frame by frame: `poses[(frame * tracks + track) * 7 ..][..7]`.
    pub poses: Vec<f64>,
    /// Every motion, in the plan's order.
    pub motions: Vec<MotionData>,
    /// Every meet point.
    pub meet_points: Vec<MeetData>,
    /// Who holds what when, in time order.
    pub holds: Vec<HoldData>,
}

impl ViewData {
    /// The pose of moving body `track` at `frame`.
    pub fn pose(&self, frame: usize, track: usize) -> Isometry3<f64> {
        let i = (frame * self.tracks + track) * 7;
        from_array(self.poses[i..i + 7].try_into().expect("seven numbers"))
    }

    /// The time of `frame` (s).
    pub fn time(&self, frame: usize) -> f64 {
        (frame as f64 / self.rate).min(self.makespan)
    }
}

fn round(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

/// `[x, y, z, qx, qy, qz, qw]`, rounded to 1e-4.
fn to_array(p: &Isometry3<f64>) -> [f64; 7] {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    [t.x, t.y, t.z, q.i, q.j, q.k, q.w].map(round)
}

fn from_array(a: [f64; 7]) -> Isometry3<f64> {
    let [x, y, z, qi, qj, qk, qw] = a;
    Isometry3::from_parts(
        nalgebra::Translation3::new(x, y, z),
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(qw, qi, qj, qk)),
    )
}

/// The page's form of a parry shape (what is neither a box, a ball, a cylinder nor a capsule
/// is drawn as its triangle mesh, or its convex hull past [`MAX_TRIANGLES`]).
fn shape_data(shape: &SharedShape) -> ShapeData {
    use parry3d_f64::transformation::convex_hull;
    if let Some(c) = shape.as_cuboid() {
        return ShapeData::Box {
            size: (c.half_extents * 2.0).into(),
        };
    }
    if let Some(b) = shape.as_ball() {
        return ShapeData::Sphere { radius: b.radius };
    }
    if let Some(c) = shape.as_cylinder() {
        return ShapeData::Cylinder {
            radius: c.radius,
            length: 2.0 * c.half_height,
        };
    }
    if let Some(c) = shape.as_capsule() {
        return ShapeData::Capsule {
            a: c.segment.a.coords.into(),
            b: c.segment.b.coords.into(),
            radius: c.radius,
        };
    }
    let (mut vertices, mut triangles) = if let Some(m) = shape.as_trimesh() {
        (m.vertices().to_vec(), m.indices().to_vec())
    } else if let Some(c) = shape.as_convex_polyhedron() {
        c.to_trimesh()
    } else {
        let aabb = shape.compute_local_aabb();
        return ShapeData::Box {
            size: aabb.extents().into(),
        };
    };
    if triangles.len() > MAX_TRIANGLES {
        (vertices, triangles) = convex_hull(&vertices);
    }
    ShapeData::Mesh {
        vertices: vertices
            .iter()
            .flat_map(|p| [p.x, p.y, p.z].map(round))
            .collect(),
        triangles: triangles.into_iter().flatten().collect(),
    }
}

fn placed(shape: &SharedShape, pose: &Isometry3<f64>) -> PlacedShape {
    PlacedShape {
        shape: shape_data(shape),
        pose: to_array(pose),
    }
}

/// Bodies whose pose is the same in every frame (a fixed mount on a base that never moves)
/// get it as their `pose` and lose their track; the others' tracks are numbered anew.
fn drop_still_tracks(bodies: &mut [BodyData], tracks: usize, poses: Vec<f64>) -> (usize, Vec<f64>) {
    let frames = poses.len() / (7 * tracks).max(1);
    let at = |frame: usize, k: usize| &poses[(frame * tracks + k) * 7..][..7];
    let still: Vec<bool> = (0..tracks)
        .map(|k| (1..frames).all(|f| at(f, k) == at(0, k)))
        .collect();
    let mut renumber = vec![None; tracks];
    let mut kept = 0;
    for k in 0..tracks {
        if !still[k] {
            renumber[k] = Some(kept);
            kept += 1;
        }
    }
    for b in bodies.iter_mut() {
        if let Some(k) = b.track {
            if still[k] {
                b.pose = Some(at(0, k).try_into().expect("seven numbers"));
            }
            b.track = renumber[k];
        }
    }
    let mut out = Vec::with_capacity(frames * kept * 7);
    for f in 0..frames {
        for k in (0..tracks).filter(|&k| !still[k]) {
            out.extend_from_slice(at(f, k));
        }
    }
    (kept, out)
}

/// The colour of robot `i`: the one the SVG views give it.
fn colour(i: usize) -> String {
    crate::svg::TopView::colour(i).to_owned()
}

/// Where an object is.
#[derive(Debug, Clone, Copy)]
enum Whereabouts {
    Resting(Isometry3<f64>),
    /// Held by robot `arm` with this grasp (tool pose in the object's frame).
    Held {
        arm: usize,
        tool_in_object: Isometry3<f64>,
    },
}

/// A grasp event resolved to indices.
#[derive(Debug, Clone, Copy)]
struct Event {
    t: f64,
    object: usize,
    arm: usize,
    action: GraspAction,
    tool_in_object: Isometry3<f64>,
}

/// Bases moving: at `t`, each `(robot, pose)`.
#[derive(Debug, Clone)]
struct BaseMoveAt {
    t: f64,
    bases: Vec<(usize, Isometry3<f64>)>,
}

/// An object put elsewhere by a scripted event: from `t` on, while no arm holds it.
#[derive(Debug, Clone, Copy)]
struct ObjectMoveAt {
    t: f64,
    object: usize,
    pose: Isometry3<f64>,
}

/// An obstacle a scripted event adds (the scenario's `events[event]`), there from `t` on.
#[derive(Debug, Clone)]
struct ObstacleAt {
    t: f64,
    event: usize,
    solid: SolidSpec,
}

/// The plan checked against the scenario, resolved to indices.
struct Checked<'a> {
    timelines: Vec<ArmTimeline<'a>>,
    /// Sorted by time (stable).
    events: Vec<Event>,
    /// Sorted by time (stable).
    base_moves: Vec<BaseMoveAt>,
    /// Sorted by time (stable).
    object_moves: Vec<ObjectMoveAt>,
    /// One per event (its earliest time), in the plan's order.
    obstacles: Vec<ObstacleAt>,
}

/// Slack when comparing a frame's time with a scripted event's (the validator's).
const TIME_TOL: f64 = 1e-9;

/// The first frame whose time is `t` or later (`frames` when none is).
fn first_frame_at(t: f64, rate: f64, makespan: f64, frames: usize) -> usize {
    (0..frames)
        .find(|&k| (k as f64 / rate).min(makespan) >= t - TIME_TOL)
        .unwrap_or(frames)
}

fn pose_of(place: impl FnOnce() -> String, p: &PoseJson) -> Result<Isometry3<f64>, ViewError> {
    p.to_isometry()
        .ok_or_else(|| bad(place(), PlanProblem::BadPose))
}

fn time_of(place: impl FnOnce() -> String, t: f64) -> Result<f64, ViewError> {
    if t.is_finite() {
        Ok(t)
    } else {
        Err(bad(place(), PlanProblem::NotFinite))
    }
}

/// Checks what the viewer reads of `plan` against `scenario` (and `scene`, for the robots'
/// joint counts and rest configurations).
fn check<'a>(
    scenario: &Scenario,
    plan: &'a PlanFile,
    scene: &Scene,
) -> Result<Checked<'a>, ViewError> {
    if plan.scenario != scenario.name {
        return Err(bad(
            "scenario",
            PlanProblem::ScenarioName {
                plan: plan.scenario.clone(),
                scenario: scenario.name.clone(),
            },
        ));
    }
    time_of(|| "makespan".into(), plan.makespan)?;
    let robot = |place: &dyn Fn() -> String, id: &str| {
        scenario
            .robots
            .iter()
            .position(|r| r.id == id)
            .ok_or_else(|| bad(place(), PlanProblem::UnknownRobot(id.to_owned())))
    };
    let object = |place: &dyn Fn() -> String, id: &str| {
        scenario
            .objects
            .iter()
            .position(|o| o.solid.id == id)
            .ok_or_else(|| bad(place(), PlanProblem::UnknownObject(id.to_owned())))
    };
    let world = scene.world();
    for (i, m) in plan.motions.iter().enumerate() {
        let place = || format!("motions[{i}]");
        let dof = world.dof(&scenario.robots[robot(&place, &m.arm)?].id)?;
        time_of(|| format!("motions[{i}].start"), m.start)?;
        time_of(|| format!("motions[{i}].duration"), m.duration)?;
        for (k, s) in m.trajectory.iter().enumerate() {
            time_of(|| format!("motions[{i}].trajectory[{k}].t"), s.t)?;
            let place = || format!("motions[{i}].trajectory[{k}].q");
            if s.q.len() != dof {
                return Err(bad(
                    place(),
                    PlanProblem::JointCount {
                        robot: m.arm.clone(),
                        expected: dof,
                        found: s.q.len(),
                    },
                ));
            }
            if !s.q.iter().all(|v| v.is_finite()) {
                return Err(bad(place(), PlanProblem::NotFinite));
            }
        }
    }
    let mut timelines = Vec::with_capacity(scenario.robots.len());
    for r in &scenario.robots {
        let rest = scene.configuration(&r.id)?.to_vec();
        timelines.push(ArmTimeline::new(
            rest,
            plan.motions.iter().filter(|m| m.arm == r.id),
        ));
    }
    let mut events = Vec::with_capacity(plan.grasp_events.len());
    for (i, e) in plan.grasp_events.iter().enumerate() {
        let place = || format!("grasp_events[{i}]");
        let t = time_of(|| format!("grasp_events[{i}].t"), e.t)?;
        let arm = robot(&place, &e.arm)?;
        let obj = object(&place, &e.object)?;
        let g = pose_of(
            || format!("grasp_events[{i}].tool_in_object"),
            &e.tool_in_object,
        )?;
        events.push(Event {
            t,
            object: obj,
            arm,
            action: e.action,
            tool_in_object: g,
        });
    }
    events.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut base_moves = Vec::with_capacity(plan.base_moves.len());
    for (i, m) in plan.base_moves.iter().enumerate() {
        let t = time_of(|| format!("base_moves[{i}].t"), m.t)?;
        let mut bases = Vec::with_capacity(m.bases.len());
        for (k, b) in m.bases.iter().enumerate() {
            let place = || format!("base_moves[{i}].bases[{k}]");
            let r = robot(&place, &b.id)?;
            bases.push((r, pose_of(place, &b.pose)?));
        }
        base_moves.push(BaseMoveAt { t, bases });
    }
    base_moves.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut object_moves = Vec::with_capacity(plan.object_moves.len());
    for (i, m) in plan.object_moves.iter().enumerate() {
        let t = time_of(|| format!("object_moves[{i}].t"), m.t)?;
        let obj = object(&|| format!("object_moves[{i}].object"), &m.object)?;
        let pose = pose_of(|| format!("object_moves[{i}].pose"), &m.pose)?;
        object_moves.push(ObjectMoveAt {
            t,
            object: obj,
            pose,
        });
    }
    object_moves.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut obstacles: Vec<ObstacleAt> = Vec::with_capacity(plan.obstacle_adds.len());
    for (i, a) in plan.obstacle_adds.iter().enumerate() {
        let t = time_of(|| format!("obstacle_adds[{i}].t"), a.t)?;
        match scenario.events.get(a.event).map(|e| &e.action) {
            Some(EventAction::AddObstacle(solid)) if solid.id == a.obstacle => {
                match obstacles.iter_mut().find(|o| o.event == a.event) {
                    Some(o) => o.t = o.t.min(t),
                    None => obstacles.push(ObstacleAt {
                        t,
                        event: a.event,
                        solid: solid.clone(),
                    }),
                }
            }
            _ => {
                return Err(ViewError::NotAnObstacleEvent {
                    place: format!("obstacle_adds[{i}]"),
                    event: a.event,
                    obstacle: a.obstacle.clone(),
                });
            }
        }
    }
    for (i, task) in plan.tasks.iter().enumerate() {
        for (k, m) in task.meet_points.iter().enumerate() {
            let place = || format!("tasks[{i}].meet_points[{k}]");
            robot(&place, &m.from)?;
            robot(&place, &m.to)?;
            pose_of(
                || format!("tasks[{i}].meet_points[{k}].object_pose"),
                &m.object_pose,
            )?;
        }
    }
    Ok(Checked {
        timelines,
        events,
        base_moves,
        object_moves,
        obstacles,
    })
}

/// The scene's bodies and the plan replayed into poses at `options.rate`: what [`page`]
/// writes. Bad input (a plan for another scenario, unknown robots or objects, joint vectors
/// of the wrong length, non-finite numbers, malformed poses, a bad rate) is an error.
pub fn frames(
    scenario: &Scenario,
    plan: &PlanFile,
    options: &ViewOptions,
) -> Result<ViewData, ViewError> {
    let rate = options.rate;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(ViewError::BadRate(rate));
    }
    let world = Arc::new(scenario.build_world()?);
    let mut scene = Scene::new(world.clone(), scenario.initial_state(&world)?)?;
    let checked = check(scenario, plan, &scene)?;
    let makespan = plan.makespan.max(0.0);
    let needed = (makespan * rate).ceil() + 1.0;
    if needed > MAX_FRAMES as f64 {
        return Err(ViewError::TooManyFrames {
            frames: needed,
            rate,
            makespan,
        });
    }
    let frames = needed as usize;

    // Bodies: links with shapes (one track each), obstacles (static), objects (one track each).
    let mut bodies = Vec::new();
    let mut link_tracks: Vec<Vec<(String, usize)>> = Vec::new();
    let mut tracks = 0;
    for (ri, r) in scenario.robots.iter().enumerate() {
        let mut links: Vec<(String, usize)> = Vec::new();
        for (link, pose, shape) in world.link_shapes(&r.id)? {
            if links.last().is_none_or(|(l, _)| *l != link) {
                links.push((link.clone(), bodies.len()));
                bodies.push(BodyData {
                    name: format!("{}/{link}", r.id),
                    kind: BodyKind::Link,
                    arm: Some(ri),
                    shapes: Vec::new(),
                    pose: None,
                    track: Some(tracks),
                    shown_from: None,
                });
                tracks += 1;
            }
            bodies
                .last_mut()
                .expect("pushed")
                .shapes
                .push(placed(&shape, &pose));
        }
        link_tracks.push(links);
    }
    // The scenario's obstacles, then those added by scripted events (hidden until their time).
    let added = checked
        .obstacles
        .iter()
        .map(|a| (&a.solid, Some(first_frame_at(a.t, rate, makespan, frames))));
    for (o, shown_from) in scenario.obstacles.iter().map(|o| (o, None)).chain(added) {
        let (shape, inner) = o.geometry.to_parry()?;
        bodies.push(BodyData {
            name: o.id.clone(),
            kind: BodyKind::Obstacle,
            arm: None,
            shapes: vec![placed(&shape, &inner)],
            pose: Some(to_array(&o.pose)),
            track: None,
            shown_from,
        });
    }
    for o in &scenario.objects {
        let (shape, inner) = o.solid.geometry.to_parry()?;
        bodies.push(BodyData {
            name: o.solid.id.clone(),
            kind: BodyKind::Object,
            arm: None,
            shapes: vec![placed(&shape, &inner)],
            pose: None,
            track: Some(tracks),
            shown_from: None,
        });
        tracks += 1;
    }

    let mut poses = Vec::with_capacity(frames * tracks * 7);
    let mut tool_paths = vec![Vec::with_capacity(frames * 3); scenario.robots.len()];
    let mut objects: Vec<Whereabouts> = scenario
        .objects
        .iter()
        .map(|o| Whereabouts::Resting(o.solid.pose))
        .collect();
    let (mut next_event, mut next_move, mut next_object_move) = (0, 0, 0);
    let mut q = Vec::new();
    // The tool pose of robot `ri` at `t`, its base where the scene has it.
    let tool_at = |scene: &Scene, ri: usize, t: f64, q: &mut Vec<f64>| {
        let r = &scenario.robots[ri];
        checked.timelines[ri].at(t, q);
        Ok::<_, ViewError>(scene.link_pose(&r.id, q, &r.tip_link)? * r.tool)
    };
    /// What changes the world next.
    #[derive(Clone, Copy)]
    enum Next {
        Base,
        ObjectMove,
        Grasp,
    }
    for k in 0..frames {
        let t = (k as f64 / rate).min(makespan);
        // Base moves, scripted object moves and grasp events up to t, in time order; at one
        // instant in that order, as the validator replays them (a base moves while every arm
        // stands still, so an event just before it sees the old bases; a scripted move comes
        // before the step that follows it).
        loop {
            let due = [
                checked.base_moves.get(next_move).map(|m| (m.t, Next::Base)),
                checked
                    .object_moves
                    .get(next_object_move)
                    .map(|m| (m.t, Next::ObjectMove)),
                checked.events.get(next_event).map(|e| (e.t, Next::Grasp)),
            ]
            .into_iter()
            .flatten()
            .filter(|(te, _)| *te <= t + TIME_TOL)
            // `min_by` keeps the first of equals: the order above breaks ties.
            .min_by(|a, b| a.0.total_cmp(&b.0));
            match due {
                None => break,
                Some((_, Next::Grasp)) => {
                    let e = checked.events[next_event];
                    next_event += 1;
                    match (e.action, objects[e.object]) {
                        (GraspAction::Attach, _) => {
                            objects[e.object] = Whereabouts::Held {
                                arm: e.arm,
                                tool_in_object: e.tool_in_object,
                            }
                        }
                        // A giver letting go after the taker attached changes nothing.
                        (
                            GraspAction::Detach,
                            Whereabouts::Held {
                                arm,
                                tool_in_object,
                            },
                        ) if arm == e.arm => {
                            let tool = tool_at(&scene, arm, e.t, &mut q)?;
                            objects[e.object] =
                                Whereabouts::Resting(tool * tool_in_object.inverse());
                        }
                        (GraspAction::Detach, _) => {}
                    }
                }
                Some((_, Next::ObjectMove)) => {
                    let m = checked.object_moves[next_object_move];
                    next_object_move += 1;
                    // A held object stays in the hand (the validator reports such a move).
                    if let Whereabouts::Resting(_) = objects[m.object] {
                        objects[m.object] = Whereabouts::Resting(m.pose);
                    }
                }
                Some((_, Next::Base)) => {
                    for (ri, pose) in &checked.base_moves[next_move].bases {
                        scene.set_base_pose(&scenario.robots[*ri].id, *pose)?;
                    }
                    next_move += 1;
                }
            }
        }
        for (ri, r) in scenario.robots.iter().enumerate() {
            checked.timelines[ri].at(t, &mut q);
            let all = scene.link_poses(&r.id, &q)?;
            let mut links = link_tracks[ri].iter().peekable();
            for (name, pose) in &all {
                if let Some((_, _)) = links.next_if(|(l, _)| l == name) {
                    poses.extend_from_slice(&to_array(pose));
                }
            }
            debug_assert!(links.next().is_none(), "link_shapes in link_names order");
            let tool = all
                .iter()
                .find(|(l, _)| *l == r.tip_link)
                .map(|(_, p)| p * r.tool)
                .ok_or_else(|| SceneError::UnknownLink {
                    robot: r.id.clone(),
                    link: r.tip_link.clone(),
                    known: all.iter().map(|(l, _)| l.clone()).collect(),
                })?;
            tool_paths[ri].extend(tool.translation.vector.iter().map(|v| round(*v)));
        }
        for w in &objects {
            let pose = match *w {
                Whereabouts::Resting(p) => p,
                Whereabouts::Held {
                    arm,
                    tool_in_object,
                } => tool_at(&scene, arm, t, &mut q)? * tool_in_object.inverse(),
            };
            poses.extend_from_slice(&to_array(&pose));
        }
    }
    debug_assert_eq!(poses.len(), frames * tracks * 7);
    let (tracks, poses) = drop_still_tracks(&mut bodies, tracks, poses);

    let index = |id: &str| scenario.robots.iter().position(|r| r.id == id);
    let motions = plan
        .motions
        .iter()
        .filter_map(|m| {
            Some(MotionData {
                arm: index(&m.arm)?,
                kind: m.kind.name(),
                object: m.object.clone(),
                task: m.task,
                start: m.start,
                end: m.start + m.duration,
            })
        })
        .collect();
    let meet_points = plan
        .tasks
        .iter()
        .enumerate()
        .flat_map(|(i, t)| t.meet_points.iter().map(move |m| (i, m)))
        .filter_map(|(task, m)| {
            Some(MeetData {
                task,
                from: index(&m.from)?,
                to: index(&m.to)?,
                pose: to_array(&m.object_pose.to_isometry()?),
            })
        })
        .collect();
    let mut holds: Vec<HoldData> = Vec::new();
    let mut open: Vec<Option<usize>> = vec![None; scenario.objects.len()];
    for e in &checked.events {
        let current = open[e.object];
        match e.action {
            GraspAction::Attach => {
                if let Some(h) = current {
                    holds[h].to = e.t;
                }
                open[e.object] = Some(holds.len());
                holds.push(HoldData {
                    arm: e.arm,
                    object: scenario.objects[e.object].solid.id.clone(),
                    from: e.t,
                    to: makespan,
                });
            }
            GraspAction::Detach => {
                if let Some(h) = current.filter(|&h| holds[h].arm == e.arm) {
                    holds[h].to = e.t;
                    open[e.object] = None;
                }
            }
        }
    }
    Ok(ViewData {
        scenario: scenario.name.clone(),
        makespan,
        rate,
        frames,
        arms: scenario
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| ArmData {
                id: r.id.clone(),
                colour: colour(i),
                tool_path: std::mem::take(&mut tool_paths[i]),
            })
            .collect(),
        bodies,
        tracks,
        poses,
        motions,
        meet_points,
        holds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion::scene::Geometry;
    use nalgebra::{Point3, Vector3};

    #[test]
    fn shapes_keep_their_sizes_and_meshes_their_triangles() {
        let shape = |g: Geometry| g.to_parry().unwrap().0;
        assert_eq!(
            shape_data(&shape(Geometry::cuboid(0.1, 0.2, 0.3))),
            ShapeData::Box {
                size: [0.1, 0.2, 0.3]
            }
        );
        assert_eq!(
            shape_data(&shape(Geometry::Cylinder {
                radius: 0.05,
                length: 0.4
            })),
            ShapeData::Cylinder {
                radius: 0.05,
                length: 0.4
            }
        );
        let ShapeData::Capsule { a, b, radius } = shape_data(&shape(Geometry::Capsule {
            radius: 0.1,
            length: 0.5,
        })) else {
            panic!("a capsule");
        };
        assert_eq!(radius, 0.1);
        assert!((Vector3::from(b) - Vector3::from(a)).norm() - 0.5 < 1e-12);
        let tetra = Geometry::TriangleMesh {
            vertices: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(0.0, 0.0, 1.0),
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        };
        let ShapeData::Mesh {
            vertices,
            triangles,
        } = shape_data(&shape(tetra))
        else {
            panic!("a mesh");
        };
        assert_eq!((vertices.len(), triangles.len()), (12, 12));
    }

    #[test]
    fn no_string_of_the_data_closes_the_script_element() {
        let data = ViewData {
            scenario: "</script><b>".into(),
            makespan: 0.0,
            rate: 1.0,
            frames: 1,
            arms: Vec::new(),
            bodies: Vec::new(),
            tracks: 0,
            poses: Vec::new(),
            motions: Vec::new(),
            meet_points: Vec::new(),
            holds: Vec::new(),
        };
        let html = page(&data);
        let start = html.find("id=\"plan-data\">").unwrap();
        let end = start + html[start..].find("</script>").unwrap();
        let json: serde_json::Value =
            serde_json::from_str(&html[start + "id=\"plan-data\">".len()..end]).unwrap();
        assert_eq!(json["scenario"], "</script><b>");
        assert!(html.contains("<title>relay view — &lt;/script&gt;&lt;b&gt;</title>"));
    }

    /// The planar run cell of `tests/data/run_planar.toml` with two scripted events whose
    /// times and poses are written here: the item moved to (0.9, 0.1, 0) at 0.5 s, a ball of
    /// 3 cm added at (0.5, 0.5, 0) at 1.25 s.
    fn cell_with_events() -> Scenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/run_planar.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let text = format!(
            "{text}\n[[events]]\ntime = 0.5\nkind = \"move_object\"\ntarget = \"o\"\n\
             pose = {{ xyz = [0.9, 0.1, 0.0] }}\n\n[[events]]\ntime = 1.25\n\
             kind = \"add_obstacle\"\nobstacle = {{ id = \"ball\", shape = \"sphere\", \
             radius = 0.03, xyz = [0.5, 0.5, 0.0] }}\n"
        );
        Scenario::from_toml_str(&text, &path).unwrap()
    }

    fn plan_of(s: &Scenario, makespan: f64) -> PlanFile {
        PlanFile {
            scenario: s.name.clone(),
            seed: 0,
            planner: "none".into(),
            robots: Vec::new(),
            tasks: Vec::new(),
            motions: Vec::new(),
            grasp_events: Vec::new(),
            base_moves: Vec::new(),
            object_moves: Vec::new(),
            obstacle_adds: Vec::new(),
            makespan,
            planning_time_s: 0.0,
            stages: Default::default(),
        }
    }

    #[test]
    fn scripted_object_moves_and_added_obstacles_appear_at_their_times_only() {
        use crate::planfile::{GraspEvent, ObjectMove, ObstacleAdd};
        use kinematics::Kinematics;
        let s = cell_with_events();
        let EventAction::MoveObject { pose, .. } = &s.events[0].action else {
            panic!("events[0] moves the item");
        };
        let mut plan = plan_of(&s, 3.0);
        // What `relay run` writes for the two events (their times: the scenario's).
        plan.object_moves.push(ObjectMove {
            t: 0.5,
            object: "o".into(),
            pose: pose.into(),
            event: 0,
        });
        plan.obstacle_adds.push(ObstacleAdd {
            t: 1.25,
            obstacle: "ball".into(),
            event: 1,
        });
        // `right`, standing at its start, takes the item at 2 s (it jumps to the hand: no
        // motion here); a move while it holds it (a violation for the validator) leaves it
        // there.
        let grasp = s.objects[0].grasps[1].1;
        plan.grasp_events.push(GraspEvent {
            t: 2.0,
            arm: "right".into(),
            object: "o".into(),
            grasp: "north".into(),
            tool_in_object: (&grasp).into(),
            action: GraspAction::Attach,
        });
        plan.object_moves.push(ObjectMove {
            t: 2.5,
            object: "o".into(),
            pose: (&Isometry3::translation(0.1, 0.1, 0.0)).into(),
            event: 0,
        });
        let data = frames(&s, &plan, &ViewOptions { rate: 4.0 }).unwrap();
        assert_eq!(data.frames, 13);
        let body = |name: &str| data.bodies.iter().find(|b| b.name == name).unwrap();
        let track = body("o").track.expect("the item moves");
        let r = s.robot("right").unwrap();
        let chain = kinematics::Chain::from_urdf_file(&r.urdf, &r.base_link, &r.tip_link).unwrap();
        let held =
            r.base * chain.forward(r.start.as_ref().unwrap()).unwrap() * r.tool * grasp.inverse();
        let (mut before, mut moved, mut in_hand) = (0, 0, 0);
        for k in 0..data.frames {
            let t = k as f64 / 4.0;
            let at = data.pose(k, track).translation.vector;
            let want = if t < 0.5 {
                before += 1;
                Vector3::new(0.6, -0.2, 0.0)
            } else if t < 2.0 {
                moved += 1;
                Vector3::new(0.9, 0.1, 0.0)
            } else {
                in_hand += 1;
                held.translation.vector
            };
            assert!(
                (at - want).norm() < 2e-4,
                "frame {k} (t = {t}): {at:?}, not {want:?}"
            );
        }
        assert_eq!((before, moved, in_hand), (2, 6, 5));
        // The ball: at its pose, hidden before 1.25 s (frames 0-4), shown from frame 5 on.
        let ball = body("ball");
        assert_eq!(ball.kind, BodyKind::Obstacle);
        assert_eq!(ball.pose, Some([0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0]));
        assert_eq!(ball.shapes[0].shape, ShapeData::Sphere { radius: 0.03 });
        assert_eq!(ball.shown_from, Some(5));
        // The scenario's own obstacles (none here) and every other body: always shown.
        assert!(
            data.bodies
                .iter()
                .filter(|b| b.name != "ball")
                .all(|b| b.shown_from.is_none())
        );
        // Without the plan's entries neither change is shown: the item stays at its start
        // until the hand takes it, and the ball is not drawn.
        plan.object_moves.clear();
        plan.obstacle_adds.clear();
        let data = frames(&s, &plan, &ViewOptions { rate: 4.0 }).unwrap();
        let track = data
            .bodies
            .iter()
            .find(|b| b.name == "o")
            .unwrap()
            .track
            .unwrap();
        assert!(
            (data.pose(4, track).translation.vector - Vector3::new(0.6, -0.2, 0.0)).norm() < 2e-4
        );
        assert!(data.bodies.iter().all(|b| b.name != "ball"));
    }

    #[test]
    fn an_obstacle_add_that_is_not_the_scenarios_is_refused() {
        let s = cell_with_events();
        let mut plan = plan_of(&s, 1.0);
        for (event, obstacle) in [(0, "ball"), (1, "cube"), (7, "ball")] {
            plan.obstacle_adds = vec![crate::planfile::ObstacleAdd {
                t: 0.5,
                obstacle: obstacle.into(),
                event,
            }];
            let err = frames(&s, &plan, &ViewOptions::default()).unwrap_err();
            assert_eq!(
                err.to_string(),
                format!(
                    "obstacle_adds[0]: the scenario's events[{event}] does not add obstacle '{obstacle}'"
                )
            );
        }
    }
}
