//! Single-arm motion queries with joint goals, the scene as validity and motion checker.
use std::sync::Arc;

use super::Scene;
use super::error::{SceneError, check_joint_vector};
use crate::{Goal, Planner, PlannerConfig, Solution};

/// Plans robot `robot` from `start` to the joint goal `goal` with the planner `config` names,
/// the other robots standing at their current configurations. The scene is the state validity
/// test ([`Scene::is_valid`]) and the whole-edge motion validator ([`Scene::check_motion`] at
/// [`Scene::edge_resolution`]), so OMPL makes one call into Rust per edge. The joint bounds
/// are [`Scene::joint_bounds`] (continuous joints in `[-pi, pi]`).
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
    let dof = scene.robots[r].dof();
    check_joint_vector(robot, "goal", goal, dof)?;
    plan_goal(scene, r, start, Goal::State(goal.to_vec()), config)
}

/// Plans robot index `r` from `start` to `goal` in the scene (goal states checked by the
/// planner), as [`plan_joint_motion`] does.
pub(crate) fn plan_goal(
    scene: &Arc<Scene>,
    r: usize,
    start: &[f64],
    goal: Goal,
    config: &PlannerConfig,
) -> Result<Solution, SceneError> {
    let robot = scene.robots[r].id.as_str();
    let dof = scene.robots[r].dof();
    check_joint_vector(robot, "start", start, dof)?;
    let bounds = scene.joint_bounds(robot)?;
    let mut planner = Planner::new(&bounds, config)?;
    let resolution = scene.edge_resolution;
    let s = Arc::clone(scene);
    planner.set_state_validity(move |q| s.is_valid_index(r, q));
    let s = Arc::clone(scene);
    planner.set_motion_validator(move |a, b| s.check_motion_index(r, a, b, resolution));
    planner.set_start(start)?;
    planner.set_goal(goal)?;
    Ok(planner.solve()?)
}
