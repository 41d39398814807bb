//! Single-arm motion queries with joint goals, the scene as validity and motion checker.
use std::sync::Arc;

use std::time::Instant;

use super::Scene;
use super::error::{SceneError, check_joint_vector};

use crate::{Goal, MotionCheck, PlanOutcome, Planner, PlannerConfig, Solution};

/// Plans robot `robot` from `start` to the joint goal `goal` with the planner `config` names,
/// the other robots standing at their current configurations. The scene is the state validity
/// test ([`Scene::is_valid`]) and the whole-edge motion validator ([`Scene::check_motion`] at
/// [`Scene::edge_resolution`]), so OMPL makes one call into Rust per edge; with an
/// [`Scene::edge_tolerance`] the returned path is proven free edge by edge (see
/// [`Scene::check_motion_certified`]; a path that fails is planned again with another seed). The joint bounds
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

/// Attempts a path gets when the scene certifies paths ([`Scene::edge_tolerance`]).
const CERTIFY_ATTEMPTS: u64 = 4;

/// Plans robot `r` (index) from `start` to `goal` in the scene: the scene's state validity
/// test and discrete whole-edge check for the planner. When the scene has an
/// [`Scene::edge_tolerance`], every edge of the returned path is then proven free with
/// [`Scene::check_motion_certified`]; a path that fails (it grazes something between two
/// checked states, or passes within the tolerance of it) is dropped and the query planned
/// again with the next seed, up to [`CERTIFY_ATTEMPTS`] times within the time limit; if none
/// certifies, the outcome is [`PlanOutcome::Timeout`]. `start` is checked here; goal states
/// are checked by the caller.
pub(crate) fn plan_goal(
    scene: &Arc<Scene>,
    r: usize,
    start: &[f64],
    goal: Goal,
    config: &PlannerConfig,
) -> Result<Solution, SceneError> {
    let robot = scene.robots[r].id.as_str();
    check_joint_vector(robot, "start", start, scene.robots[r].dof())?;
    let bounds = scene.joint_bounds(robot)?;
    let resolution = scene.edge_resolution;
    let began = Instant::now();
    let attempts = if scene.edge_tolerance.is_some() {
        CERTIFY_ATTEMPTS
    } else {
        1
    };
    let mut goal = Some(goal);
    let mut last = None;
    for attempt in 0..attempts {
        let mut cfg = config.clone();
        cfg.seed = config
            .seed
            .wrapping_add(attempt.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let left = config.time_limit - began.elapsed().as_secs_f64();
        if attempt > 0 && left <= 0.0 {
            break;
        }
        cfg.time_limit = left.max(1e-3);
        let mut planner = Planner::new(&bounds, &cfg)?;
        let s = Arc::clone(scene);
        planner.set_state_validity(move |q| s.is_valid_index(r, q));
        let s = Arc::clone(scene);
        planner.set_motion_validator(move |a, b| s.check_motion_index(r, a, b, resolution));
        planner.set_start(start)?;
        // The goal is needed again only when a path fails certification.
        let this_goal = match (&goal, attempt + 1 < attempts) {
            (Some(g), true) => clone_goal(g).unwrap_or_else(|| goal.take().expect("a goal")),
            _ => goal.take().expect("a goal"),
        };
        let retry_possible = goal.is_some();
        planner.set_goal(this_goal)?;
        let mut solution = planner.solve()?;
        drop(planner);
        let Some(tolerance) = scene.edge_tolerance else {
            return Ok(solution);
        };
        let Some(path) = solution.outcome.exact_path() else {
            return Ok(solution);
        };
        let certified = path.states().zip(path.states().skip(1)).all(|(a, b)| {
            matches!(
                scene.check_motion_certified_index(r, a, b, tolerance),
                MotionCheck::Valid
            )
        });
        if certified {
            return Ok(solution);
        }
        tracing::debug!(attempt, "path failed certification; planning again");
        solution.outcome = PlanOutcome::Timeout;
        last = Some(solution);
        if !retry_possible {
            break;
        }
    }
    Ok(last.expect("at least one attempt"))
}

/// A copy of a goal given by states (a region's distance function cannot be copied).
fn clone_goal(goal: &Goal) -> Option<Goal> {
    match goal {
        Goal::State(q) => Some(Goal::State(q.clone())),
        Goal::States(qs) => Some(Goal::States(qs.clone())),
        Goal::Region { .. } => None,
    }
}
