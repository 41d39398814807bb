//! The planning scene: robots, obstacles, movable and attached objects, the allowed-collision
//! matrix and a safety margin, with collision, distance and edge queries on parry3d-f64.
//!
//! - [`Scene`]: add robots ([`Scene::add_robot`]), obstacles ([`Scene::add_obstacle`]) and
//!   objects ([`Scene::add_object`], [`Scene::attach_object`]); query one robot at a joint state
//!   with [`Scene::is_valid`], [`Scene::distance`], [`Scene::colliding_pairs`] and one edge with
//!   [`Scene::check_motion`]. The other robots stand at their current configurations
//!   ([`Scene::set_configuration`]).
//! - [`plan_joint_motion`]: one arm, one joint goal, any OMPL planner, the scene as validity
//!   and whole-edge motion checker.
//! - [`Geometry`], [`Body`], [`Proximity`], [`SceneError`].
//!
//! Link poses are computed in Rust from the chain's URDF joint origins and axes
//! ([`kinematics::Chain::segments`]), not through KDL: `Chain` serialises its KDL calls behind
//! a mutex, which would make parallel planner threads wait for each other, and the pure-Rust
//! product of a few isometries is cheaper than an FFI round trip (a unit test checks it
//! against [`kinematics::Chain::fk_all`]). That keeps every query `&self` and the scene
//! `Send + Sync`.
//!
//! Broad phase: every shape's world AABB (grown by the safety margin) is tested before the
//! narrow phase; static obstacles sit in a parry [`Bvh`](parry3d_f64::partitioning::Bvh), so a
//! link meets only the obstacles whose boxes it overlaps.
mod acm;
mod edge;
mod error;
mod geometry;
mod mesh;
mod multi;
mod placed;
mod plan;
use placed::Placed;
mod pose;
mod query;
mod robot;

use hashbrown::HashSet;
use std::fmt;
use std::path::Path;

use nalgebra::Isometry3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::shape::SharedShape;

pub use error::SceneError;
pub use geometry::Geometry;
pub use plan::plan_joint_motion;
pub(crate) use plan::{CERTIFY_ATTEMPTS, attempt_config, plan_goal};
pub use pose::{
    CollidingGoal, PoseGoalOptions, PoseGoals, PoseOutcome, PosePlan, plan_pose_motion, pose_goals,
};
pub use query::{Proximity, collision_checks_on_this_thread};

pub(crate) use multi::check_edge;
pub(crate) use pose::ik_goals;

use crate::planner::JointBounds;
use error::check_joint_vector;
use robot::Robot;

/// A body of the scene, by name: what [`Scene::colliding_pairs`] and [`Scene::distance`]
/// report, and what [`Scene::allow_collision`] takes.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Body {
    /// A link of a robot.
    Link {
        /// The robot's id.
        robot: String,
        /// The link's URDF name.
        link: String,
    },
    /// A static obstacle.
    Obstacle(String),
    /// A movable object (free or attached to a robot).
    Object(String),
}

impl Body {
    /// A robot link.
    pub fn link(robot: impl Into<String>, link: impl Into<String>) -> Self {
        Body::Link {
            robot: robot.into(),
            link: link.into(),
        }
    }
}

impl fmt::Display for Body {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Body::Link { robot, link } => write!(f, "{robot}/{link}"),
            Body::Obstacle(id) => write!(f, "obstacle {id}"),
            Body::Object(id) => write!(f, "object {id}"),
        }
    }
}

/// A body by index: the allowed-collision matrix's key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum Key {
    Link(u32, u32),
    Obstacle(u32),
    Object(u32),
}

fn ordered(a: Key, b: Key) -> (Key, Key) {
    if a <= b { (a, b) } else { (b, a) }
}

#[derive(Debug)]
struct Obstacle {
    id: String,
    shape: SharedShape,
    placed: Placed,
    aabb: Aabb,
}

#[derive(Debug, Clone)]
struct Attachment {
    robot: usize,
    link: usize,
    /// The object's frame in the holding link's frame.
    grasp: Isometry3<f64>,
    /// Links of the holding robot the object may touch: the holding link, the links rigidly
    /// joined to it and its URDF parent and children.
    touch: Vec<usize>,
}

#[derive(Debug)]
struct Object {
    id: String,
    shape: SharedShape,
    /// The parry shape's pose in the object's frame.
    inner: Isometry3<f64>,
    /// The object's world pose (where it is held, when attached).
    pose: Isometry3<f64>,
    attached: Option<Attachment>,
    /// The shape's world placement and AABB.
    world: (Placed, Aabb),
}

/// Default edge-checking resolution of [`plan_joint_motion`], in radians per joint.
pub const DEFAULT_EDGE_RESOLUTION: f64 = 0.02;

/// Robots, obstacles and objects, with the queries a motion planner needs.
///
/// `Scene` is `Send + Sync`: queries take `&self`, so one scene behind an `Arc` serves every
/// planner thread. Changes (`add_*`, `set_configuration`, `attach_object`, ...) take `&mut self`.
///
/// ```
/// use motion::scene::{Geometry, Scene};
/// use nalgebra::Isometry3;
///
/// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
/// let mut scene = Scene::new();
/// scene.add_robot("panda", urdf, "panda_link0", "panda_link8", Isometry3::identity())?;
/// // A table in front of the base, its top at z = 0.
/// let table = Isometry3::translation(0.65, 0.0, -0.025);
/// scene.add_obstacle("table", Geometry::cuboid(0.7, 1.0, 0.05), table)?;
/// assert!(scene.is_valid("panda", &[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0])?);
/// // Shoulder pitched down, arm stretched: the hand hits the table.
/// assert!(!scene.is_valid("panda", &[0.0, 1.7, 0.0, -0.1, 0.0, 1.5, 0.0])?);
/// # Ok::<(), motion::scene::SceneError>(())
/// ```
#[derive(Debug)]
pub struct Scene {
    robots: Vec<Robot>,
    obstacles: Vec<Obstacle>,
    bvh: Bvh,
    objects: Vec<Object>,
    acm: HashSet<(Key, Key)>,
    margin: f64,
    edge_resolution: f64,
    edge_tolerance: Option<f64>,
}

impl Default for Scene {
    fn default() -> Self {
        Self::new()
    }
}

impl Scene {
    /// An empty scene with no safety margin and [`DEFAULT_EDGE_RESOLUTION`].
    pub fn new() -> Self {
        Scene {
            robots: Vec::new(),
            obstacles: Vec::new(),
            bvh: Bvh::new(),
            objects: Vec::new(),
            acm: HashSet::new(),
            margin: 0.0,
            edge_resolution: DEFAULT_EDGE_RESOLUTION,
            edge_tolerance: None,
        }
    }

    // ----- robots -----

    /// Adds robot `id`: the chain of `urdf` from link `base` to link `tip`, standing at
    /// `base_pose` in the world, at joint values 0 (clamped into the limits). Its collision
    /// bodies are the base link, the chain's links, links attached to them by fixed joints
    /// and every link below the tip (hand, fingers; movable joints there are held at 0).
    /// Adjacent links are allowed to collide (see [`Scene::allow_collision`]).
    pub fn add_robot(
        &mut self,
        id: &str,
        urdf: impl AsRef<Path>,
        base: &str,
        tip: &str,
        base_pose: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        self.check_new_robot(id)?;
        let robot = Robot::from_urdf_file(id, urdf.as_ref(), base, tip, base_pose)?;
        self.push_robot(robot);
        Ok(())
    }

    /// Adds a robot from a parsed URDF model (see [`Scene::add_robot`]).
    pub fn add_robot_from_model(
        &mut self,
        id: &str,
        model: &urdf_rs::Robot,
        base: &str,
        tip: &str,
        base_pose: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        self.check_new_robot(id)?;
        let robot = Robot::from_urdf_robot(id, model, base, tip, base_pose)?;
        self.push_robot(robot);
        Ok(())
    }

    fn check_new_robot(&self, id: &str) -> Result<(), SceneError> {
        if self.robots.iter().any(|r| r.id == id) {
            return Err(SceneError::DuplicateId {
                kind: "robot",
                id: id.to_owned(),
            });
        }
        Ok(())
    }

    fn push_robot(&mut self, robot: Robot) {
        let r = self.robots.len() as u32;
        for (a, b) in robot.default_allowed_pairs() {
            self.acm
                .insert(ordered(Key::Link(r, a as u32), Key::Link(r, b as u32)));
        }
        self.robots.push(robot);
        self.refresh_self_pairs();
    }

    /// Recomputes every robot's self-collision pair list from the matrix.
    pub(crate) fn refresh_self_pairs(&mut self) {
        for r in 0..self.robots.len() {
            let rb = &self.robots[r];
            let mut by_links: std::collections::BTreeMap<(u32, u32), Vec<(u32, u32)>> =
                Default::default();
            for (i, a) in rb.shapes.iter().enumerate() {
                for (j, b) in rb.shapes.iter().enumerate().skip(i + 1) {
                    let (ka, kb) = (
                        Key::Link(r as u32, a.link as u32),
                        Key::Link(r as u32, b.link as u32),
                    );
                    if ka != kb && !self.acm.contains(&ordered(ka, kb)) {
                        by_links
                            .entry((a.link as u32, b.link as u32))
                            .or_default()
                            .push((i as u32, j as u32));
                    }
                }
            }
            let pairs = by_links
                .into_iter()
                .map(|((a, b), shapes)| robot::SelfPair { a, b, shapes })
                .collect();
            self.robots[r].self_pairs = pairs;
        }
    }

    pub(crate) fn robot_index(&self, id: &str) -> Result<usize, SceneError> {
        self.robots
            .iter()
            .position(|r| r.id == id)
            .ok_or_else(|| SceneError::UnknownRobot {
                id: id.to_owned(),
                known: self.robots.iter().map(|r| r.id.clone()).collect(),
            })
    }

    /// The ids of the robots, in the order they were added.
    pub fn robot_ids(&self) -> impl ExactSizeIterator<Item = &str> {
        self.robots.iter().map(|r| r.id.as_str())
    }

    /// The robot's kinematic chain (for IK and Jacobians).
    pub fn chain(&self, robot: &str) -> Result<&kinematics::Chain, SceneError> {
        Ok(&self.robots[self.robot_index(robot)?].chain)
    }

    /// The robot's number of joints.
    pub fn dof(&self, robot: &str) -> Result<usize, SceneError> {
        Ok(self.robots[self.robot_index(robot)?].dof())
    }

    /// The robot's links that the scene knows (base, chain, attached and below-tip links).
    pub fn link_names(&self, robot: &str) -> Result<Vec<String>, SceneError> {
        let r = &self.robots[self.robot_index(robot)?];
        Ok(r.links.iter().map(|l| l.name.clone()).collect())
    }

    /// The planner's bounds for the robot: the URDF limits, with continuous joints bounded to
    /// `[-pi, pi]` (a path then never wraps around; a goal given outside that range must be
    /// normalised by the caller).
    pub fn joint_bounds(&self, robot: &str) -> Result<JointBounds, SceneError> {
        let r = &self.robots[self.robot_index(robot)?];
        let (lo, hi) = r.bounds.iter().copied().unzip();
        Ok(JointBounds::new(lo, hi)?)
    }

    /// The robot's current configuration (where other robots see it).
    pub fn configuration(&self, robot: &str) -> Result<&[f64], SceneError> {
        Ok(&self.robots[self.robot_index(robot)?].q)
    }

    /// Moves a robot to `q` (where queries of other robots see it); objects it holds move along.
    pub fn set_configuration(&mut self, robot: &str, q: &[f64]) -> Result<(), SceneError> {
        let r = self.robot_index(robot)?;
        check_joint_vector(robot, "q", q, self.robots[r].dof())?;
        self.robots[r].set_configuration(q.to_vec());
        self.update_attached(r);
        Ok(())
    }

    /// The robot's base pose in the world.
    pub fn base_pose(&self, robot: &str) -> Result<Isometry3<f64>, SceneError> {
        Ok(self.robots[self.robot_index(robot)?].base_pose)
    }

    /// Moves a robot's base (a mobile base); objects it holds move along.
    pub fn set_base_pose(&mut self, robot: &str, pose: Isometry3<f64>) -> Result<(), SceneError> {
        let r = self.robot_index(robot)?;
        self.robots[r].base_pose = pose;
        self.robots[r].base_frame = placed::Frame::from_isometry(&pose);
        let q = self.robots[r].q.clone();
        self.robots[r].set_configuration(q);
        self.update_attached(r);
        Ok(())
    }

    /// World poses of the robot's links at `q`, in [`Scene::link_names`] order.
    pub fn link_poses(
        &self,
        robot: &str,
        q: &[f64],
    ) -> Result<Vec<(String, Isometry3<f64>)>, SceneError> {
        let ri = self.robot_index(robot)?;
        let r = &self.robots[ri];
        check_joint_vector(robot, "q", q, r.dof())?;
        let mut frames = Vec::new();
        r.frames(q, &mut frames);
        Ok((0..r.links.len())
            .map(|l| (r.links[l].name.clone(), r.link_pose(&frames, l)))
            .collect())
    }

    /// World pose of one link at `q`.
    pub fn link_pose(
        &self,
        robot: &str,
        q: &[f64],
        link: &str,
    ) -> Result<Isometry3<f64>, SceneError> {
        let ri = self.robot_index(robot)?;
        let r = &self.robots[ri];
        let l = r.link_index(link)?;
        check_joint_vector(robot, "q", q, r.dof())?;
        let mut frames = Vec::new();
        r.frames(q, &mut frames);
        Ok(r.link_pose(&frames, l))
    }

    // ----- obstacles and objects -----

    /// Adds a static obstacle at `pose`.
    pub fn add_obstacle(
        &mut self,
        id: &str,
        geometry: Geometry,
        pose: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        if self.obstacles.iter().any(|o| o.id == id) {
            return Err(SceneError::DuplicateId {
                kind: "obstacle",
                id: id.to_owned(),
            });
        }
        check_pose("obstacle pose", &pose)?;
        let (shape, inner) = geometry.to_parry()?;
        let pose = pose * inner;
        let aabb = shape.compute_aabb(&pose);
        self.obstacles.push(Obstacle {
            id: id.to_owned(),
            placed: Placed::new(shape.as_ref(), &pose),
            shape,
            aabb,
        });
        let leaves: Vec<Aabb> = self.obstacles.iter().map(|o| o.aabb).collect();
        self.bvh = Bvh::from_leaves(BvhBuildStrategy::default(), &leaves);
        Ok(())
    }

    /// Number of static obstacles.
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }

    /// Adds a movable object at `pose` (free, not held).
    pub fn add_object(
        &mut self,
        id: &str,
        geometry: Geometry,
        pose: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        if self.objects.iter().any(|o| o.id == id) {
            return Err(SceneError::DuplicateId {
                kind: "object",
                id: id.to_owned(),
            });
        }
        check_pose("object pose", &pose)?;
        let (shape, inner) = geometry.to_parry()?;
        let world_pose = pose * inner;
        let aabb = shape.compute_aabb(&world_pose);
        let placed = Placed::new(shape.as_ref(), &world_pose);
        self.objects.push(Object {
            id: id.to_owned(),
            shape,
            inner,
            pose,
            attached: None,
            world: (placed, aabb),
        });
        Ok(())
    }

    fn object_index(&self, id: &str) -> Result<usize, SceneError> {
        self.objects
            .iter()
            .position(|o| o.id == id)
            .ok_or_else(|| SceneError::UnknownBody {
                kind: "object",
                id: id.to_owned(),
            })
    }

    /// The object's world pose (where it is held, if attached).
    pub fn object_pose(&self, id: &str) -> Result<Isometry3<f64>, SceneError> {
        Ok(self.objects[self.object_index(id)?].pose)
    }

    /// Moves a free object. An attached object is moved by its robot: this is an error.
    pub fn set_object_pose(&mut self, id: &str, pose: Isometry3<f64>) -> Result<(), SceneError> {
        let o = self.object_index(id)?;
        check_pose("object pose", &pose)?;
        if self.objects[o].attached.is_some() {
            return Err(SceneError::InvalidArgument(format!(
                "object '{id}' is attached to a robot; detach it first"
            )));
        }
        self.objects[o].pose = pose;
        self.update_object(o);
        Ok(())
    }

    /// Attaches an object to a robot link where both are now (the robot at its current
    /// configuration, [`Scene::set_configuration`]): from here on it moves with the link
    /// and is checked against everything except the holding link, the links rigidly joined to
    /// it and its URDF parent and children (fingers, flange).
    pub fn attach_object(&mut self, id: &str, robot: &str, link: &str) -> Result<(), SceneError> {
        let o = self.object_index(id)?;
        let r = self.robot_index(robot)?;
        let rb = &self.robots[r];
        let l = rb.link_index(link)?;
        let link_pose = rb.link_pose(&rb.posed.frames, l);
        let mut touch: Vec<usize> = (0..rb.links.len())
            .filter(|&k| rb.links[k].group == rb.links[l].group)
            .collect();
        touch.extend(&rb.neighbours[l]);
        touch.push(l);
        touch.sort_unstable();
        touch.dedup();
        let obj = &mut self.objects[o];
        obj.attached = Some(Attachment {
            robot: r,
            link: l,
            grasp: link_pose.inv_mul(&obj.pose),
            touch,
        });
        Ok(())
    }

    /// Releases an attached object where it is now. Releasing a free object is a no-op.
    pub fn detach_object(&mut self, id: &str) -> Result<(), SceneError> {
        let o = self.object_index(id)?;
        self.objects[o].attached = None;
        Ok(())
    }

    /// The robot and link holding an object, if any.
    pub fn holder(&self, id: &str) -> Result<Option<(String, String)>, SceneError> {
        let o = &self.objects[self.object_index(id)?];
        Ok(o.attached.as_ref().map(|a| {
            let r = &self.robots[a.robot];
            (r.id.clone(), r.links[a.link].name.clone())
        }))
    }

    fn update_attached(&mut self, r: usize) {
        for o in 0..self.objects.len() {
            if self.objects[o]
                .attached
                .as_ref()
                .is_some_and(|a| a.robot == r)
            {
                self.update_object(o);
            }
        }
    }

    fn update_object(&mut self, o: usize) {
        let obj = &self.objects[o];
        let pose = match &obj.attached {
            Some(a) => {
                let rb = &self.robots[a.robot];
                rb.link_pose(&rb.posed.frames, a.link) * a.grasp
            }
            None => obj.pose,
        };
        let world = pose * obj.inner;
        let aabb = obj.shape.compute_aabb(&world);
        let obj = &mut self.objects[o];
        obj.pose = pose;
        obj.world = (Placed::new(obj.shape.as_ref(), &world), aabb);
    }

    // ----- margin and resolution -----

    /// The safety margin: a robot (or what it holds) closer than this to an obstacle, an
    /// object or another robot counts as colliding (metres, >= 0). Self-collision pairs use no
    /// margin: the links' collision volumes are already conservative.
    pub fn safety_margin(&self) -> f64 {
        self.margin
    }

    /// Sets the safety margin (see [`Scene::safety_margin`]).
    pub fn set_safety_margin(&mut self, margin: f64) -> Result<(), SceneError> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(SceneError::InvalidArgument(format!(
                "the safety margin must be finite and >= 0, not {margin}"
            )));
        }
        self.margin = margin;
        Ok(())
    }

    /// The edge-checking resolution [`plan_joint_motion`] uses (radians per joint).
    pub fn edge_resolution(&self) -> f64 {
        self.edge_resolution
    }

    /// Sets the edge-checking resolution of [`plan_joint_motion`] (radians per joint, > 0).
    pub fn set_edge_resolution(&mut self, resolution: f64) -> Result<(), SceneError> {
        check_resolution(resolution)?;
        self.edge_resolution = resolution;
        Ok(())
    }

    /// The certified edge check's tolerance (metres), if [`plan_joint_motion`] proves edges
    /// free with [`Scene::check_motion_certified`] instead of checking states at
    /// [`Scene::edge_resolution`] (default: `None`, the discrete check).
    pub fn edge_tolerance(&self) -> Option<f64> {
        self.edge_tolerance
    }

    /// Makes [`plan_joint_motion`] certify every edge within `tolerance` metres (`Some`), or
    /// check states at the edge resolution (`None`).
    pub fn set_edge_tolerance(&mut self, tolerance: Option<f64>) -> Result<(), SceneError> {
        if let Some(t) = tolerance {
            edge::check_tolerance(t)?;
        }
        self.edge_tolerance = tolerance;
        Ok(())
    }

    // ----- names -----

    pub(crate) fn body(&self, k: Key) -> Body {
        match k {
            Key::Link(r, l) => {
                let r = &self.robots[r as usize];
                Body::link(r.id.clone(), r.links[l as usize].name.clone())
            }
            Key::Obstacle(o) => Body::Obstacle(self.obstacles[o as usize].id.clone()),
            Key::Object(o) => Body::Object(self.objects[o as usize].id.clone()),
        }
    }

    pub(crate) fn key(&self, b: &Body) -> Result<Key, SceneError> {
        Ok(match b {
            Body::Link { robot, link } => {
                let r = self.robot_index(robot)?;
                Key::Link(r as u32, self.robots[r].link_index(link)? as u32)
            }
            Body::Obstacle(id) => Key::Obstacle(
                self.obstacles
                    .iter()
                    .position(|o| &o.id == id)
                    .ok_or_else(|| SceneError::UnknownBody {
                        kind: "obstacle",
                        id: id.clone(),
                    })? as u32,
            ),
            Body::Object(id) => Key::Object(self.object_index(id)? as u32),
        })
    }
}

pub(crate) fn check_pose(what: &'static str, pose: &Isometry3<f64>) -> Result<(), SceneError> {
    let values = pose
        .translation
        .vector
        .iter()
        .chain(pose.rotation.coords.iter());
    for (index, v) in values.enumerate() {
        if !v.is_finite() {
            return Err(SceneError::NonFinite {
                what,
                index,
                value: *v,
            });
        }
    }
    Ok(())
}

pub(crate) fn check_resolution(resolution: f64) -> Result<(), SceneError> {
    if resolution.is_finite() && resolution > 0.0 {
        Ok(())
    } else {
        Err(SceneError::InvalidArgument(format!(
            "the edge resolution must be positive and finite, not {resolution}"
        )))
    }
}

/// A scene with one Panda (`"p"`, base at the origin, tip `panda_hand_tcp`) and nothing else,
/// for unit tests.
#[cfg(test)]
pub(crate) fn lone_panda() -> Scene {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
    let mut scene = Scene::new();
    scene
        .add_robot(
            "p",
            urdf,
            "panda_link0",
            "panda_hand_tcp",
            Isometry3::identity(),
        )
        .expect("the shipped Panda loads");
    scene
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_is_send_and_sync() {
        fn is<T: Send + Sync>() {}
        is::<Scene>();
    }
}
