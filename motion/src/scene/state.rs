//! The state of a world: where each robot's joints and base are, and where each object is or
//! which gripper holds it. A small value, cloned freely: planning many arms over time copies
//! states, never worlds.
use nalgebra::Isometry3;

use super::check_pose;
use super::error::{SceneError, check_joint_vector};
use super::placed::Frame;
use super::world::World;

/// Where an object is.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Placement {
    /// Resting at a world pose.
    Free(Isometry3<f64>),
    /// Held by a robot's link: the object's frame in the link's frame.
    Held {
        robot: usize,
        link: usize,
        grasp: Isometry3<f64>,
    },
}

/// Each robot's joint vector and base pose, each object's pose or holder, for one [`World`]
/// (its robots and objects in the order they were added). States are checked against their
/// world when a [`Scene`](super::Scene) is made of them.
///
/// ```
/// # use motion::scene::{Geometry, World};
/// # use nalgebra::Isometry3;
/// # let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
/// let mut world = World::new();
/// world.add_robot("panda", urdf, "panda_link0", "panda_hand_tcp", Isometry3::identity())?;
/// world.add_object("can", Geometry::Cylinder { radius: 0.03, length: 0.1 }, Isometry3::translation(0.5, 0.0, 0.05))?;
/// let before = world.initial_state();
/// let mut after = before.clone();
/// after.set_configuration(&world, "panda", &[0.0, 0.3, 0.0, -2.0, 0.0, 2.3, 0.8])?;
/// assert_ne!(before, after);
/// // The initial state is 0 clamped into the limits: the Panda's elbow cannot reach 0.
/// let home = before.configuration(&world, "panda")?;
/// assert_eq!(home[3], world.chain("panda")?.limits()[3].upper);
/// assert_eq!(after.configuration(&world, "panda")?[1], 0.3);
/// # Ok::<(), motion::scene::SceneError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub(crate) q: Vec<Vec<f64>>,
    pub(crate) bases: Vec<Isometry3<f64>>,
    pub(crate) objects: Vec<Placement>,
}

impl State {
    /// The robot's joint vector.
    pub fn configuration<'a>(
        &'a self,
        world: &World,
        robot: &str,
    ) -> Result<&'a [f64], SceneError> {
        let r = world.robot_index(robot)?;
        self.q
            .get(r)
            .map(Vec::as_slice)
            .ok_or_else(|| foreign("robot", robot))
    }

    /// Moves the robot's joints to `q` (length, finiteness checked; limits are not: a state
    /// outside them is invalid, not an error). Objects it holds move along.
    pub fn set_configuration(
        &mut self,
        world: &World,
        robot: &str,
        q: &[f64],
    ) -> Result<(), SceneError> {
        let r = world.robot_index(robot)?;
        check_joint_vector(robot, "q", q, world.robots[r].dof())?;
        let slot = self.q.get_mut(r).ok_or_else(|| foreign("robot", robot))?;
        slot.clear();
        slot.extend_from_slice(q);
        Ok(())
    }

    /// The robot's base pose.
    pub fn base_pose(&self, world: &World, robot: &str) -> Result<Isometry3<f64>, SceneError> {
        let r = world.robot_index(robot)?;
        self.bases
            .get(r)
            .copied()
            .ok_or_else(|| foreign("robot", robot))
    }

    /// Moves a robot's base (a mobile base); objects it holds move along.
    pub fn set_base_pose(
        &mut self,
        world: &World,
        robot: &str,
        pose: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        let r = world.robot_index(robot)?;
        check_pose("base pose", &pose)?;
        *self
            .bases
            .get_mut(r)
            .ok_or_else(|| foreign("robot", robot))? = pose;
        Ok(())
    }

    /// Moves every robot's base to its pose at `step` ([`World::set_base_steps`]).
    pub fn set_step(&mut self, world: &World, step: usize) {
        for (r, b) in self.bases.iter_mut().enumerate() {
            *b = world.base_at(r, step);
        }
    }

    /// The object's world pose (where its holder's link puts it, when held).
    pub fn object_pose(&self, world: &World, id: &str) -> Result<Isometry3<f64>, SceneError> {
        let o = world.object_index(id)?;
        match self.objects.get(o).ok_or_else(|| foreign("object", id))? {
            Placement::Free(p) => Ok(*p),
            Placement::Held { robot, link, grasp } => {
                Ok(self.link_pose_index(world, *robot, *link) * grasp)
            }
        }
    }

    /// Moves a free object. An attached object is moved by its robot: this is an error.
    pub fn set_object_pose(
        &mut self,
        world: &World,
        id: &str,
        pose: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        let o = world.object_index(id)?;
        check_pose("object pose", &pose)?;
        let slot = self
            .objects
            .get_mut(o)
            .ok_or_else(|| foreign("object", id))?;
        if matches!(slot, Placement::Held { .. }) {
            return Err(SceneError::InvalidArgument(format!(
                "object '{id}' is attached to a robot; detach it first"
            )));
        }
        *slot = Placement::Free(pose);
        Ok(())
    }

    /// Attaches object `id` to link `link` of robot `robot`, the object's frame at
    /// `object_in_link` in the link's frame: from here on it moves with the link and is
    /// checked against everything except the holding link, the links rigidly joined to it and
    /// its URDF parent and children (fingers, flange). An object held by another robot
    /// changes hands.
    pub fn attach(
        &mut self,
        world: &World,
        id: &str,
        robot: &str,
        link: &str,
        object_in_link: Isometry3<f64>,
    ) -> Result<(), SceneError> {
        let o = world.object_index(id)?;
        let r = world.robot_index(robot)?;
        let l = world.robots[r].link_index(link)?;
        check_pose("grasp", &object_in_link)?;
        *self
            .objects
            .get_mut(o)
            .ok_or_else(|| foreign("object", id))? = Placement::Held {
            robot: r,
            link: l,
            grasp: object_in_link,
        };
        Ok(())
    }

    /// Attaches object `id` to the link where both are now (see [`State::attach`]).
    pub fn attach_here(
        &mut self,
        world: &World,
        id: &str,
        robot: &str,
        link: &str,
    ) -> Result<(), SceneError> {
        let r = world.robot_index(robot)?;
        let l = world.robots[r].link_index(link)?;
        self.check_robot(world, r)?;
        let object = self.object_pose(world, id)?;
        let grasp = self.link_pose_index(world, r, l).inv_mul(&object);
        self.attach(world, id, robot, link, grasp)
    }

    /// Releases a held object where it is now. Releasing a free object is a no-op.
    pub fn detach(&mut self, world: &World, id: &str) -> Result<(), SceneError> {
        let pose = self.object_pose(world, id)?;
        let o = world.object_index(id)?;
        self.objects[o] = Placement::Free(pose);
        Ok(())
    }

    /// The robot and link holding an object, if any.
    pub fn holder(&self, world: &World, id: &str) -> Result<Option<(String, String)>, SceneError> {
        let o = world.object_index(id)?;
        Ok(
            match self.objects.get(o).ok_or_else(|| foreign("object", id))? {
                Placement::Free(_) => None,
                Placement::Held { robot, link, .. } => {
                    let rb = &world.robots[*robot];
                    Some((rb.id.clone(), rb.links[*link].name.clone()))
                }
            },
        )
    }

    /// The world pose of link `l` of robot `r` in this state (indices valid for `world`).
    pub(crate) fn link_pose_index(&self, world: &World, r: usize, l: usize) -> Isometry3<f64> {
        let rb = &world.robots[r];
        let mut frames = Vec::new();
        rb.frames(
            &Frame::from_isometry(&self.bases[r]),
            &self.q[r],
            &mut frames,
        );
        rb.link_pose(&frames, l)
    }

    fn check_robot(&self, world: &World, r: usize) -> Result<(), SceneError> {
        if r < self.q.len() {
            Ok(())
        } else {
            Err(foreign("robot", &world.robots[r].id))
        }
    }

    /// Whether the state fits `world`: one joint vector of the right length and one base per
    /// robot, one placement per object, holders that exist, finite values.
    pub(crate) fn check(&self, world: &World) -> Result<(), SceneError> {
        let mismatch = |what: String| {
            SceneError::InvalidArgument(format!("the state does not fit the world: {what}"))
        };
        if self.q.len() != world.robots.len() || self.bases.len() != world.robots.len() {
            return Err(mismatch(format!(
                "{} joint vectors and {} bases for {} robots",
                self.q.len(),
                self.bases.len(),
                world.robots.len()
            )));
        }
        if self.objects.len() != world.objects.len() {
            return Err(mismatch(format!(
                "{} object placements for {} objects",
                self.objects.len(),
                world.objects.len()
            )));
        }
        for (r, rb) in world.robots.iter().enumerate() {
            check_joint_vector(&rb.id, "q", &self.q[r], rb.dof())?;
            check_pose("base pose", &self.bases[r])?;
        }
        for (o, p) in self.objects.iter().enumerate() {
            match p {
                Placement::Free(pose) => check_pose("object pose", pose)?,
                Placement::Held { robot, link, grasp } => {
                    if *robot >= world.robots.len() || *link >= world.robots[*robot].links.len() {
                        return Err(mismatch(format!(
                            "object '{}' is held by a robot link the world does not have",
                            world.objects[o].id
                        )));
                    }
                    check_pose("grasp", grasp)?;
                }
            }
        }
        Ok(())
    }
}

fn foreign(kind: &str, id: &str) -> SceneError {
    SceneError::InvalidArgument(format!(
        "the state has no {kind} '{id}': it was made for another world"
    ))
}

impl World {
    /// The initial state: every robot at its home configuration (joint values 0 clamped into
    /// the limits) and its step-0 base pose, every object free where it was added.
    pub fn initial_state(&self) -> State {
        State {
            q: self.robots.iter().map(|r| r.home()).collect(),
            bases: (0..self.robots.len()).map(|r| self.base_at(r, 0)).collect(),
            objects: self
                .objects
                .iter()
                .map(|o| Placement::Free(o.start))
                .collect(),
        }
    }
}
