//! The planning scene: a [`World`] (robots from URDF, obstacles, object shapes and grasps,
//! the allowed-collision matrix, a safety margin, edge-checking settings; immutable and shared)
//! seen in a [`State`] (each robot's joints and base, each object's pose or holder; a small
//! value), with collision, distance and edge queries on parry3d-f64.
//!
//! - [`World`]: add robots ([`World::add_robot`]), obstacles ([`World::add_obstacle`]),
//!   objects and grasps ([`World::add_object`], [`World::add_grasp`]); then share it in an
//!   `Arc`.
//! - [`State`]: where everything is ([`World::initial_state`], [`State::set_configuration`],
//!   [`State::attach`], ...).
//! - [`Scene`]: a world in a state ([`Scene::new`]); query one robot at a joint state with
//!   [`Scene::is_valid`], [`Scene::distance`], [`Scene::colliding_pairs`] and one edge with
//!   [`Scene::check_motion`], the other robots standing where the state puts them; several
//!   robots posed together with [`Scene::is_valid_together`].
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
mod group;
mod mesh;
mod placed;
mod plan;
use placed::Placed;
mod pose;
mod query;
mod robot;
mod state;
mod world;

use std::fmt;
use std::sync::Arc;

use nalgebra::Isometry3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::shape::SharedShape;

pub use error::SceneError;
pub use geometry::Geometry;
pub use plan::plan_joint_motion;
pub use pose::{
    CollidingGoal, PoseGoalOptions, PoseGoals, PoseOutcome, PosePlan, plan_pose_motion, pose_goals,
};
pub use query::{Proximity, collision_checks_on_this_thread};

pub(crate) use edge::walk_edge;
pub(crate) use error::check_joint_vector;
pub(crate) use pose::ik_goals;

use placed::Frame;
use robot::Posed;
use state::Placement;
pub use state::State;
pub use world::World;

/// A body of the scene, by name: what [`Scene::colliding_pairs`] and [`Scene::distance`]
/// report, and what [`World::allow_collision`] takes.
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

/// An object as a scene sees it in its state.
#[derive(Debug, Clone)]
struct Object {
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

/// A [`World`] seen in a [`State`]: the queries a motion planner needs — validity, distance,
/// colliding pairs, edge checks — for one robot at a time (the others standing where the
/// state puts them) or several posed together.
///
/// A scene owns its state and shares its world (`Arc`), with the other robots' shapes and the
/// objects posed once when it is made, so a query poses only the robot asked about. It is
/// `Send + Sync`: queries take `&self`, so one scene behind an `Arc` serves every planner
/// thread. Making one is cheap (a state copy and posing each robot once): planning many arms
/// over time makes scenes from states, it never copies or mutates a world. The state-changing
/// methods (`set_configuration`, `attach_object`, ...) take `&mut self` and change only this
/// scene.
///
/// ```
/// use motion::scene::{Geometry, World};
/// use nalgebra::Isometry3;
///
/// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
/// let mut world = World::new();
/// world.add_robot("panda", urdf, "panda_link0", "panda_link8", Isometry3::identity())?;
/// // A table in front of the base, its top at z = 0.
/// let table = Isometry3::translation(0.65, 0.0, -0.025);
/// world.add_obstacle("table", Geometry::cuboid(0.7, 1.0, 0.05), table)?;
/// let scene = world.into_scene();
/// assert!(scene.is_valid("panda", &[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0])?);
/// // Shoulder pitched down, arm stretched: the hand hits the table.
/// assert!(!scene.is_valid("panda", &[0.0, 1.7, 0.0, -0.1, 0.0, 1.5, 0.0])?);
/// # Ok::<(), motion::scene::SceneError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Scene {
    world: Arc<World>,
    state: State,
    /// Per robot: its base as a matrix frame.
    bases: Vec<Frame>,
    /// Per robot: its shapes posed in the state.
    posed: Vec<Posed>,
    /// Per object: where the state puts it.
    objects: Vec<Object>,
}

impl Scene {
    /// The world `world` in state `state`. Errors when the state does not fit the world (a
    /// state of another world: other robot or object counts, joint counts) or holds NaN.
    pub fn new(world: Arc<World>, state: State) -> Result<Scene, SceneError> {
        state.check(&world)?;
        let mut scene = Scene {
            world,
            state,
            bases: Vec::new(),
            posed: Vec::new(),
            objects: Vec::new(),
        };
        scene.refresh_all();
        Ok(scene)
    }

    /// The world in its initial state ([`World::initial_state`]).
    pub fn initial(world: Arc<World>) -> Scene {
        let state = world.initial_state();
        Scene::new(world, state).expect("a world's initial state fits it")
    }

    /// The same world in another state (see [`Scene::new`]).
    pub fn with_state(&self, state: State) -> Result<Scene, SceneError> {
        Scene::new(Arc::clone(&self.world), state)
    }

    /// The world.
    pub fn world(&self) -> &Arc<World> {
        &self.world
    }

    /// The state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The state, by value.
    pub fn into_state(self) -> State {
        self.state
    }

    /// Replaces the state (see [`Scene::new`]). Only what changed is posed again: the robots
    /// whose joints or base moved, and the objects that moved or are held by one of them, so
    /// stepping a scene along a schedule costs the arms that move, not all of them.
    pub fn set_state(&mut self, state: State) -> Result<(), SceneError> {
        state.check(&self.world)?;
        let old = std::mem::replace(&mut self.state, state);
        let robots = self.world.robots.len();
        if self.posed.len() != robots || self.objects.len() != self.world.objects.len() {
            self.refresh_all();
            return Ok(());
        }
        let mut moved = vec![false; robots];
        for (r, m) in moved.iter_mut().enumerate() {
            let base = old.bases[r] != self.state.bases[r];
            if base {
                self.bases[r] = Frame::from_isometry(&self.state.bases[r]);
            }
            if base || old.q[r] != self.state.q[r] {
                let mut posed = std::mem::take(&mut self.posed[r]);
                self.world.robots[r].pose(&self.bases[r], &self.state.q[r], &mut posed);
                self.posed[r] = posed;
                *m = true;
            }
        }
        for o in 0..self.objects.len() {
            let held_by_moved = matches!(
                self.state.objects[o],
                Placement::Held { robot, .. } if moved[robot]
            );
            if held_by_moved || old.objects[o] != self.state.objects[o] {
                self.refresh_object(o);
            }
        }
        Ok(())
    }

    fn refresh_all(&mut self) {
        let w = &self.world;
        self.bases = self.state.bases.iter().map(Frame::from_isometry).collect();
        self.posed.resize_with(w.robots.len(), Posed::default);
        for r in 0..w.robots.len() {
            let mut posed = std::mem::take(&mut self.posed[r]);
            w.robots[r].pose(&self.bases[r], &self.state.q[r], &mut posed);
            self.posed[r] = posed;
        }
        self.objects = w
            .objects
            .iter()
            .map(|m| Object {
                shape: m.shape.clone(),
                inner: m.inner,
                pose: m.start,
                attached: None,
                world: (Placed::new(m.shape.as_ref(), &m.start), Aabb::new_invalid()),
            })
            .collect();
        for o in 0..self.objects.len() {
            self.refresh_object(o);
        }
    }

    /// Re-poses robot `r` from the state, and the objects it holds.
    fn refresh_robot(&mut self, r: usize) {
        let mut posed = std::mem::take(&mut self.posed[r]);
        self.world.robots[r].pose(&self.bases[r], &self.state.q[r], &mut posed);
        self.posed[r] = posed;
        for o in 0..self.objects.len() {
            if self.objects[o]
                .attached
                .as_ref()
                .is_some_and(|a| a.robot == r)
            {
                self.refresh_object(o);
            }
        }
    }

    /// Places object `o` from the state.
    fn refresh_object(&mut self, o: usize) {
        let (pose, attached) = match &self.state.objects[o] {
            Placement::Free(p) => (*p, None),
            Placement::Held { robot, link, grasp } => {
                let (r, l) = (*robot, *link);
                let rb = &self.world.robots[r];
                let touch = rb.touch_links(l);
                let pose = rb.link_pose(&self.posed[r].frames, l) * grasp;
                let a = Attachment {
                    robot: r,
                    link: l,
                    grasp: *grasp,
                    touch,
                };
                (pose, Some(a))
            }
        };
        let obj = &mut self.objects[o];
        let world = pose * obj.inner;
        obj.world = (
            Placed::new(obj.shape.as_ref(), &world),
            obj.shape.compute_aabb(&world),
        );
        obj.pose = pose;
        obj.attached = attached;
    }

    pub(crate) fn robot_index(&self, id: &str) -> Result<usize, SceneError> {
        self.world.robot_index(id)
    }

    /// The robot's configuration in the state (where other robots see it).
    pub fn configuration(&self, robot: &str) -> Result<&[f64], SceneError> {
        Ok(&self.state.q[self.robot_index(robot)?])
    }

    /// Moves a robot to `q` (where queries of other robots see it); objects it holds move along.
    pub fn set_configuration(&mut self, robot: &str, q: &[f64]) -> Result<(), SceneError> {
        let r = self.robot_index(robot)?;
        self.state.set_configuration(&self.world, robot, q)?;
        self.refresh_robot(r);
        Ok(())
    }

    /// The robot's base pose in the state.
    pub fn base_pose(&self, robot: &str) -> Result<Isometry3<f64>, SceneError> {
        Ok(self.state.bases[self.robot_index(robot)?])
    }

    /// Moves a robot's base (a mobile base); objects it holds move along.
    pub fn set_base_pose(&mut self, robot: &str, pose: Isometry3<f64>) -> Result<(), SceneError> {
        let r = self.robot_index(robot)?;
        self.state.set_base_pose(&self.world, robot, pose)?;
        self.bases[r] = Frame::from_isometry(&pose);
        self.refresh_robot(r);
        Ok(())
    }

    /// World poses of the robot's links at `q` (its base where the state puts it), in
    /// [`World::link_names`] order.
    pub fn link_poses(
        &self,
        robot: &str,
        q: &[f64],
    ) -> Result<Vec<(String, Isometry3<f64>)>, SceneError> {
        let ri = self.robot_index(robot)?;
        let r = &self.world.robots[ri];
        check_joint_vector(robot, "q", q, r.dof())?;
        let mut frames = Vec::new();
        r.frames(&self.bases[ri], q, &mut frames);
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
        let r = &self.world.robots[ri];
        let l = r.link_index(link)?;
        check_joint_vector(robot, "q", q, r.dof())?;
        let mut frames = Vec::new();
        r.frames(&self.bases[ri], q, &mut frames);
        Ok(r.link_pose(&frames, l))
    }

    // ----- objects -----

    /// The object's world pose (where it is held, if attached).
    pub fn object_pose(&self, id: &str) -> Result<Isometry3<f64>, SceneError> {
        Ok(self.objects[self.world.object_index(id)?].pose)
    }

    /// Moves a free object. An attached object is moved by its robot: this is an error.
    pub fn set_object_pose(&mut self, id: &str, pose: Isometry3<f64>) -> Result<(), SceneError> {
        let o = self.world.object_index(id)?;
        self.state.set_object_pose(&self.world, id, pose)?;
        self.refresh_object(o);
        Ok(())
    }

    /// Attaches an object to a robot link where both are now (the robot at its
    /// configuration in the state): from here on it moves with the link and is checked
    /// against everything except the holding link, the links rigidly joined to it and its
    /// URDF parent and children (fingers, flange).
    pub fn attach_object(&mut self, id: &str, robot: &str, link: &str) -> Result<(), SceneError> {
        let o = self.world.object_index(id)?;
        let r = self.robot_index(robot)?;
        let l = self.world.robots[r].link_index(link)?;
        let link_pose = self.world.robots[r].link_pose(&self.posed[r].frames, l);
        let grasp = link_pose.inv_mul(&self.objects[o].pose);
        self.attach_object_at(id, robot, link, grasp)
    }

    /// Attaches an object to a robot link with the object's frame at `object_in_link` in the
    /// link's frame (see [`State::attach`]).
    pub fn attach_object_at(
        &mut self,
        id: &str,
        robot: &str,
        link: &str,
        object_in_link: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        let o = self.world.object_index(id)?;
        self.state
            .attach(&self.world, id, robot, link, object_in_link)?;
        self.refresh_object(o);
        Ok(())
    }

    /// Releases an attached object where it is now. Releasing a free object is a no-op.
    pub fn detach_object(&mut self, id: &str) -> Result<(), SceneError> {
        let o = self.world.object_index(id)?;
        self.state.objects[o] = Placement::Free(self.objects[o].pose);
        self.refresh_object(o);
        Ok(())
    }

    /// The robot and link holding an object, if any.
    pub fn holder(&self, id: &str) -> Result<Option<(String, String)>, SceneError> {
        self.state.holder(&self.world, id)
    }

    // ----- names -----

    pub(crate) fn body(&self, k: Key) -> Body {
        self.world.body(k)
    }

    pub(crate) fn key(&self, b: &Body) -> Result<Key, SceneError> {
        self.world.key(b)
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
    lone_panda_world().into_scene()
}

/// The world of [`lone_panda`].
#[cfg(test)]
pub(crate) fn lone_panda_world() -> World {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
    let mut world = World::new();
    world
        .add_robot(
            "p",
            urdf,
            "panda_link0",
            "panda_hand_tcp",
            Isometry3::identity(),
        )
        .expect("the shipped Panda loads");
    world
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
