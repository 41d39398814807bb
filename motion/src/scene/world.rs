//! The world: everything about a cell that does not change while arms move — robot models and
//! their base poses per step, static obstacles, object shapes and grasps, the
//! allowed-collision matrix, the safety margin and the edge-checking settings.
//!
//! A [`World`] is built once (`&mut self` methods), then shared behind an `Arc` by every
//! query and planner thread; where the arms and objects are is a [`State`], a small value
//! passed with it ([`Scene::new`](super::Scene::new)).
use std::path::Path;
use std::sync::Arc;

use hashbrown::HashSet;
use nalgebra::Isometry3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::shape::SharedShape;

use super::error::SceneError;
use super::geometry::Geometry;
use super::placed::Placed;
use super::robot::{Robot, SelfPair};
use super::{Body, DEFAULT_EDGE_RESOLUTION, Key, check_pose, check_resolution, edge, ordered};
use crate::JointBounds;

/// A static obstacle.
#[derive(Debug, Clone)]
pub(crate) struct Obstacle {
    pub(crate) id: String,
    pub(crate) shape: SharedShape,
    pub(crate) placed: Placed,
    pub(crate) aabb: Aabb,
}

/// A movable object: its shape, where it starts, and how a gripper may hold it.
#[derive(Debug, Clone)]
pub(crate) struct ObjectModel {
    pub(crate) id: String,
    pub(crate) shape: SharedShape,
    /// The parry shape's pose in the object's frame.
    pub(crate) inner: Isometry3<f64>,
    /// Where the object is in a world's initial state.
    pub(crate) start: Isometry3<f64>,
    /// Named grasps: the tool pose in the object's frame.
    pub(crate) grasps: Vec<(String, Isometry3<f64>)>,
}

/// Robot models, obstacles, objects, the allowed-collision matrix and the checking settings:
/// immutable once built, `Send + Sync`, shared behind an `Arc`. Cloning is cheap (robot
/// models and shapes are shared), so an event that adds an obstacle makes a new world from
/// the old one.
///
/// ```
/// use std::sync::Arc;
/// use motion::scene::{Geometry, Scene, World};
/// use nalgebra::Isometry3;
///
/// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
/// let mut world = World::new();
/// world.add_robot("panda", urdf, "panda_link0", "panda_link8", Isometry3::identity())?;
/// world.add_obstacle("table", Geometry::cuboid(0.7, 1.0, 0.05), Isometry3::translation(0.65, 0.0, -0.025))?;
/// let world = Arc::new(world);
/// // Where the arm stands is a state: a small value, copied freely.
/// let mut state = world.initial_state();
/// state.set_configuration(&world, "panda", &[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0])?;
/// let scene = Scene::new(Arc::clone(&world), state)?;
/// assert!(scene.is_valid("panda", &[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0])?);
/// # Ok::<(), motion::scene::SceneError>(())
/// ```
#[derive(Debug, Clone)]
pub struct World {
    pub(crate) robots: Vec<Arc<Robot>>,
    /// Per robot, its base pose at each step (step 0 first; at least one).
    pub(crate) base_steps: Vec<Vec<Isometry3<f64>>>,
    /// Per robot, its self-collision pairs that the matrix does not exclude.
    pub(crate) self_pairs: Vec<Vec<SelfPair>>,
    pub(crate) obstacles: Vec<Obstacle>,
    pub(crate) bvh: Bvh,
    pub(crate) objects: Vec<ObjectModel>,
    pub(crate) acm: HashSet<(Key, Key)>,
    pub(crate) margin: f64,
    pub(crate) edge_resolution: f64,
    pub(crate) edge_tolerance: Option<f64>,
}

impl Default for World {
    fn default() -> Self {
        Self::new()
    }
}

impl World {
    /// An empty world with no safety margin and [`DEFAULT_EDGE_RESOLUTION`].
    pub fn new() -> Self {
        World {
            robots: Vec::new(),
            base_steps: Vec::new(),
            self_pairs: Vec::new(),
            obstacles: Vec::new(),
            bvh: Bvh::new(),
            objects: Vec::new(),
            acm: HashSet::new(),
            margin: 0.0,
            edge_resolution: DEFAULT_EDGE_RESOLUTION,
            edge_tolerance: None,
        }
    }

    /// Wraps the world in an `Arc` and makes a scene of it in its initial state.
    pub fn into_scene(self) -> super::Scene {
        super::Scene::initial(Arc::new(self))
    }

    // ----- robots -----

    /// Adds robot `id`: the chain of `urdf` from link `base` to link `tip`, standing at
    /// `base_pose` in the world (its pose at step 0), at joint values 0 (clamped into the
    /// limits) in the initial state. Its collision bodies are the base link, the chain's
    /// links, links attached to them by fixed joints and every link below the tip (hand,
    /// fingers; movable joints there are held at 0). Adjacent links are allowed to collide
    /// (see [`World::allow_collision`]).
    pub fn add_robot(
        &mut self,
        id: &str,
        urdf: impl AsRef<Path>,
        base: &str,
        tip: &str,
        base_pose: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        self.check_new_robot(id, &base_pose)?;
        let robot = Robot::from_urdf_file(id, urdf.as_ref(), base, tip)?;
        self.push_robot(robot, base_pose);
        Ok(())
    }

    /// Adds a robot from a parsed URDF model (see [`World::add_robot`]).
    pub fn add_robot_from_model(
        &mut self,
        id: &str,
        model: &urdf_rs::Robot,
        base: &str,
        tip: &str,
        base_pose: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        self.check_new_robot(id, &base_pose)?;
        let robot = Robot::from_urdf_robot(id, model, base, tip)?;
        self.push_robot(robot, base_pose);
        Ok(())
    }

    fn check_new_robot(&self, id: &str, base_pose: &Isometry3<f64>) -> Result<(), SceneError> {
        if self.robots.iter().any(|r| r.id == id) {
            return Err(SceneError::DuplicateId {
                kind: "robot",
                id: id.to_owned(),
            });
        }
        check_pose("base pose", base_pose)
    }

    fn push_robot(&mut self, robot: Robot, base_pose: Isometry3<f64>) {
        let r = self.robots.len() as u32;
        for (a, b) in robot.default_allowed_pairs() {
            self.acm
                .insert(ordered(Key::Link(r, a as u32), Key::Link(r, b as u32)));
        }
        self.robots.push(Arc::new(robot));
        self.base_steps.push(vec![base_pose]);
        self.self_pairs.push(Vec::new());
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
            self.self_pairs[r] = by_links
                .into_iter()
                .map(|((a, b), shapes)| SelfPair { a, b, shapes })
                .collect();
        }
    }

    /// A mobile base: robot `robot`'s base pose at steps 0, 1, ... (at least one pose; the
    /// first replaces the pose it was added with). [`State::set_step`](super::State::set_step) moves bases along.
    pub fn set_base_steps(
        &mut self,
        robot: &str,
        poses: Vec<Isometry3<f64>>,
    ) -> Result<(), SceneError> {
        let r = self.robot_index(robot)?;
        if poses.is_empty() {
            return Err(SceneError::InvalidArgument(format!(
                "robot '{robot}': a base needs at least one pose"
            )));
        }
        for p in &poses {
            check_pose("base pose", p)?;
        }
        self.base_steps[r] = poses;
        Ok(())
    }

    /// Robot `robot`'s base pose at `step` (its last pose after its last step).
    pub fn base_pose_at(&self, robot: &str, step: usize) -> Result<Isometry3<f64>, SceneError> {
        Ok(self.base_at(self.robot_index(robot)?, step))
    }

    pub(crate) fn base_at(&self, r: usize, step: usize) -> Isometry3<f64> {
        let steps = &self.base_steps[r];
        steps[step.min(steps.len() - 1)]
    }

    /// The number of steps of the world's mobile bases (1 when no base moves).
    pub fn steps(&self) -> usize {
        self.base_steps.iter().map(Vec::len).max().unwrap_or(1)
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

    /// The robot's links that the world knows (base, chain, attached and below-tip links).
    pub fn link_names(&self, robot: &str) -> Result<Vec<String>, SceneError> {
        let r = &self.robots[self.robot_index(robot)?];
        Ok(r.links.iter().map(|l| l.name.clone()).collect())
    }

    /// The robot's collision shapes: per shape, the name of its link, the shape's pose in that
    /// link's frame (the link's world pose is [`Scene::link_poses`](super::Scene::link_poses))
    /// and the parry shape (cylinders along y, as parry has them). A link's shapes are
    /// contiguous, in [`World::link_names`] order; links without shapes are absent.
    pub fn link_shapes(
        &self,
        robot: &str,
    ) -> Result<Vec<(String, Isometry3<f64>, SharedShape)>, SceneError> {
        let r = &self.robots[self.robot_index(robot)?];
        Ok(r.shapes
            .iter()
            .map(|s| {
                let link = &r.links[s.link];
                debug_assert_eq!(link.frame, s.frame);
                (
                    link.name.clone(),
                    link.offset.inverse() * s.local,
                    s.shape.clone(),
                )
            })
            .collect())
    }

    /// The links of `robot` that an object held by `link` may touch (the holding link, the
    /// links rigidly joined to it and its URDF parent and children: hand, fingers, flange).
    /// A pick's approach lets these touch the object it is about to grasp.
    pub fn touch_links(&self, robot: &str, link: &str) -> Result<Vec<String>, SceneError> {
        let r = &self.robots[self.robot_index(robot)?];
        let l = r.link_index(link)?;
        Ok(r.touch_links(l)
            .into_iter()
            .map(|k| r.links[k].name.clone())
            .collect())
    }

    /// The planner's bounds for the robot: the URDF limits, with continuous joints bounded to
    /// `[-pi, pi]` (a path then never wraps around; a goal given outside that range must be
    /// normalised by the caller).
    pub fn joint_bounds(&self, robot: &str) -> Result<JointBounds, SceneError> {
        let r = &self.robots[self.robot_index(robot)?];
        let (lo, hi) = r.bounds.iter().copied().unzip();
        Ok(JointBounds::new(lo, hi)?)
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

    /// Adds a movable object, free at `pose` in the initial state.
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
        self.objects.push(ObjectModel {
            id: id.to_owned(),
            shape,
            inner,
            start: pose,
            grasps: Vec::new(),
        });
        Ok(())
    }

    /// Adds grasp `name` of object `object`: the tool pose in the object's frame.
    pub fn add_grasp(
        &mut self,
        object: &str,
        name: &str,
        tool_in_object: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        let o = self.object_index(object)?;
        check_pose("grasp", &tool_in_object)?;
        if self.objects[o].grasps.iter().any(|(n, _)| n == name) {
            return Err(SceneError::DuplicateId {
                kind: "grasp",
                id: format!("{object}/{name}"),
            });
        }
        self.objects[o]
            .grasps
            .push((name.to_owned(), tool_in_object));
        Ok(())
    }

    /// The object's grasps (name, tool pose in the object's frame), in the order added.
    pub fn grasps(&self, object: &str) -> Result<&[(String, Isometry3<f64>)], SceneError> {
        Ok(&self.objects[self.object_index(object)?].grasps)
    }

    /// The ids of the objects, in the order they were added.
    pub fn object_ids(&self) -> impl ExactSizeIterator<Item = &str> {
        self.objects.iter().map(|o| o.id.as_str())
    }

    pub(crate) fn object_index(&self, id: &str) -> Result<usize, SceneError> {
        self.objects
            .iter()
            .position(|o| o.id == id)
            .ok_or_else(|| SceneError::UnknownBody {
                kind: "object",
                id: id.to_owned(),
            })
    }

    // ----- margin and resolution -----

    /// The safety margin: a robot (or what it holds) closer than this to an obstacle, an
    /// object or another robot counts as colliding (metres, >= 0). Self-collision pairs use no
    /// margin: the links' collision volumes are already conservative.
    pub fn safety_margin(&self) -> f64 {
        self.margin
    }

    /// Sets the safety margin (see [`World::safety_margin`]).
    pub fn set_safety_margin(&mut self, margin: f64) -> Result<(), SceneError> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(SceneError::InvalidArgument(format!(
                "the safety margin must be finite and >= 0, not {margin}"
            )));
        }
        self.margin = margin;
        Ok(())
    }

    /// The edge-checking resolution planners use (radians per joint).
    pub fn edge_resolution(&self) -> f64 {
        self.edge_resolution
    }

    /// Sets the edge-checking resolution (radians per joint, > 0).
    pub fn set_edge_resolution(&mut self, resolution: f64) -> Result<(), SceneError> {
        check_resolution(resolution)?;
        self.edge_resolution = resolution;
        Ok(())
    }

    /// The certified edge check's tolerance (metres), if planners prove edges free with
    /// [`Scene::check_motion_certified`](super::Scene::check_motion_certified) instead of
    /// checking states at [`World::edge_resolution`] (default: `None`, the discrete check).
    pub fn edge_tolerance(&self) -> Option<f64> {
        self.edge_tolerance
    }

    /// Makes planners certify every edge within `tolerance` metres (`Some`), or check states
    /// at the edge resolution (`None`).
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_is_send_sync_and_cheap_to_share() {
        fn is<T: Send + Sync + Clone>() {}
        is::<World>();
    }

    #[test]
    fn link_shapes_come_link_by_link_in_link_name_order() {
        let world = super::super::lone_panda_world();
        let names = world.link_names("p").unwrap();
        let shapes = world.link_shapes("p").unwrap();
        assert!(!shapes.is_empty());
        // In link-name order, each link's shapes together.
        let order: Vec<usize> = shapes
            .iter()
            .map(|(l, _, _)| names.iter().position(|n| n == l).unwrap())
            .collect();
        assert!(order.windows(2).all(|w| w[0] <= w[1]), "{order:?}");
    }
}
