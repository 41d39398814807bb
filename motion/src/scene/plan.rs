//! Single-arm motion queries with joint goals, the scene as validity and motion checker.
use std::sync::Arc;

use super::Scene;
use super::error::{SceneError, check_joint_vector};

use crate::planning::{Movers, solve};
use crate::{Goal, PlannerConfig, Solution};

/// Plans robot `robot` from `start` to the joint goal `goal` with the planner `config` names,
/// the other robots standing at their current configurations. The scene is the state validity
/// test ([`Scene::is_valid`]) and the whole-edge motion validator ([`Scene::check_motion`] at
/// [`World::edge_resolution`](super::World::edge_resolution)), so OMPL makes one call into Rust per edge; with an
/// [`World::edge_tolerance`](super::World::edge_tolerance) the returned path is proven free edge by edge (see
/// [`Scene::check_motion_certified`]; a path that fails is planned again with another seed). The joint bounds
/// are [`World::joint_bounds`](super::World::joint_bounds) (continuous joints in `[-pi, pi]`).
///
/// "No path" is an outcome ([`crate::PlanOutcome`]), not an error; errors are bad input
/// (unknown robot, wrong length, NaN) and planner configuration errors.
pub fn plan_joint_motion(
    scene: &Arc<Scene>,
    robot: &str,
    start: &[f64],
    goal: &[f64],
    config: &PlannerConfig,
) -> Result<Solution, SceneError> {
    let r = scene.robot_index(robot)?;
    let dof = scene.world.robots[r].dof();
    check_joint_vector(robot, "goal", goal, dof)?;
    solve(
        scene,
        &Movers::one(r),
        start,
        Goal::State(goal.to_vec()),
        config,
    )
}
