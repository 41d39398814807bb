//! Building the world and its initial state from a loaded scenario: one pass over the robots,
//! settings, obstacles, objects and grasps, the allowed pairs, then the queries' checks.
use std::sync::Arc;

use motion::scene::{Body, Scene, State, World};
use nalgebra::Isometry3;

use super::{Scenario, ScenarioError};

impl Scenario {
    /// The planning scene: the world ([`Scenario::build_world`]) in the scenario's initial
    /// state ([`Scenario::initial_state`]).
    pub fn build_scene(&self) -> Result<Scene, ScenarioError> {
        let world = Arc::new(self.build_world()?);
        let state = self.initial_state(&world)?;
        Scene::new(world, state).map_err(|e| self.err("robots", e))
    }

    /// The world: robots (with their base poses per step), obstacles, objects and their
    /// grasps, the allowed-collision entries, never-colliding pairs and the scene settings.
    /// Every query's joint vectors are checked against the robots here.
    pub fn build_world(&self) -> Result<World, ScenarioError> {
        let mut world = World::new();
        for (i, r) in self.robots.iter().enumerate() {
            let place = format!("robots[{i}]");
            world
                .add_robot(&r.id, &r.urdf, &r.base_link, &r.tip_link, r.base)
                .map_err(|e| self.err(&place, e))?;
            if !r.base_steps.is_empty() {
                world
                    .set_base_steps(&r.id, base_poses_per_step(r.base, &r.base_steps))
                    .map_err(|e| self.err(format!("{place}.base_steps"), e))?;
            }
        }
        if let Some(m) = self.scene.safety_margin {
            world
                .set_safety_margin(m)
                .map_err(|e| self.err("scene.safety_margin", e))?;
        }
        if let Some(r) = self.scene.edge_resolution {
            world
                .set_edge_resolution(r)
                .map_err(|e| self.err("scene.edge_resolution", e))?;
        }
        world
            .set_edge_tolerance(self.scene.edge_tolerance)
            .map_err(|e| self.err("scene.edge_tolerance", e))?;
        for (i, o) in self.obstacles.iter().enumerate() {
            world
                .add_obstacle(&o.id, o.geometry.clone(), o.pose)
                .map_err(|e| self.err(format!("obstacles[{i}]"), e))?;
        }
        for (i, o) in self.objects.iter().enumerate() {
            world
                .add_object(&o.solid.id, o.solid.geometry.clone(), o.solid.pose)
                .map_err(|e| self.err(format!("objects[{i}]"), e))?;
            for (g, (name, pose)) in o.grasps.iter().enumerate() {
                world
                    .add_grasp(&o.solid.id, name, *pose)
                    .map_err(|e| self.err(format!("objects[{i}].grasps[{g}]"), e))?;
            }
        }
        for (i, (a, b)) in self.scene.allow.iter().enumerate() {
            world
                .allow_collision(a, b)
                .map_err(|e| self.err(format!("scene.allow[{i}]"), e))?;
        }
        if self.scene.never_colliding_samples > 0 {
            for (i, r) in self.robots.iter().enumerate() {
                let pairs = world
                    .never_colliding_pairs(&r.id, self.scene.never_colliding_samples, i as u64)
                    .map_err(|e| self.err("scene.never_colliding_samples", e))?;
                for (a, b) in pairs {
                    world
                        .allow_collision(&Body::link(&r.id, a), &Body::link(&r.id, b))
                        .map_err(|e| self.err("scene.never_colliding_samples", e))?;
                }
            }
        }
        for (i, q) in self.queries.iter().enumerate() {
            let place = format!("queries[{i}]");
            let dof = world.dof(&q.robot).map_err(|e| self.err(&place, e))?;
            if q.start.len() != dof {
                return Err(self.err(
                    format!("{place}.start"),
                    format!(
                        "robot '{}' has {dof} joints, found {} values",
                        q.robot,
                        q.start.len()
                    ),
                ));
            }
        }
        Ok(world)
    }

    /// The initial state of `world` (made by [`Scenario::build_world`]): each robot at its
    /// start configuration (checked against the URDF limits), every object where the
    /// scenario puts it.
    pub fn initial_state(&self, world: &World) -> Result<State, ScenarioError> {
        let mut state = world.initial_state();
        for (i, r) in self.robots.iter().enumerate() {
            if let Some(q) = &r.start {
                let place = format!("robots[{i}].start");
                check_in_limits(world, &r.id, q).map_err(|m| self.err(&place, m))?;
                state
                    .set_configuration(world, &r.id, q)
                    .map_err(|e| self.err(&place, e))?;
            }
        }
        Ok(state)
    }
}

/// A mobile base's pose at every step: `base` at step 0, each `(k, pose)` from step `k` on
/// (sorted by step here).
fn base_poses_per_step(
    base: Isometry3<f64>,
    steps: &[(u32, Isometry3<f64>)],
) -> Vec<Isometry3<f64>> {
    let mut sorted = steps.to_vec();
    sorted.sort_by_key(|(k, _)| *k);
    let last = sorted.last().map_or(0, |(k, _)| *k as usize);
    let mut out = vec![base; last + 1];
    for (k, pose) in sorted {
        for p in &mut out[k as usize..] {
            *p = pose;
        }
    }
    out
}

fn check_in_limits(world: &World, robot: &str, q: &[f64]) -> Result<(), String> {
    let chain = world.chain(robot).map_err(|e| e.to_string())?;
    if q.len() != chain.dof() {
        return Err(format!(
            "robot '{robot}' has {} joints, found {} values",
            chain.dof(),
            q.len()
        ));
    }
    for (i, (v, l)) in q.iter().zip(chain.limits()).enumerate() {
        if !l.contains(*v) {
            return Err(format!(
                "joint {i} ({}) = {v} is outside its limits [{}, {}]",
                chain.joint_names()[i],
                l.lower,
                l.upper
            ));
        }
    }
    Ok(())
}
