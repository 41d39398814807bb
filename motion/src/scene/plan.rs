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
pub(crate) const CERTIFY_ATTEMPTS: u64 = 4;

/// The configuration of attempt `attempt` (0 first) of a query that began at `began`: the
/// next seed, and what is left of the time limit; `None` when a later attempt has no time
/// left.
pub(crate) fn attempt_config(
    config: &PlannerConfig,
    attempt: u64,
    began: Instant,
) -> Option<PlannerConfig> {
    let mut cfg = config.clone();
    cfg.seed = config
        .seed
        .wrapping_add(attempt.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let left = config.time_limit - began.elapsed().as_secs_f64();
    if attempt > 0 && left <= 0.0 {
        return None;
    }
    cfg.time_limit = left.max(1e-3);
    Some(cfg)
}

/// Plans robot `r` (index) from `start` to `goal` in the scene: the scene's state validity
/// test and discrete whole-edge check for the planner. When the scene has an
/// [`Scene::edge_tolerance`], every edge of the returned path is then proven free with
/// [`Scene::check_motion_certified`]; a path that fails (it grazes something between two
/// checked states, or passes within the tolerance of it) has each failing edge re-planned on
/// its own (RRTConnect, at most a quarter of the time limit or 0.2 s, which may run past the
/// time limit) and spliced in; if that fails too the query is planned again with the next
/// seed, up to [`CERTIFY_ATTEMPTS`] times within the time limit; if none certifies, the
/// outcome is [`PlanOutcome::Timeout`]. `start` is checked here; goal states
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
    let began = Instant::now();
    let attempts = if scene.edge_tolerance.is_some() {
        CERTIFY_ATTEMPTS
    } else {
        1
    };
    let mut goal = Some(goal);
    let mut last = None;
    for attempt in 0..attempts {
        let Some(cfg) = attempt_config(config, attempt, began) else {
            break;
        };
        let mut planner = scene_planner(scene, r, &bounds, &cfg)?;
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
        let repair_budget = (0.25 * config.time_limit).min(0.2);
        match certify_or_repair(scene, r, path, tolerance, &cfg, repair_budget)? {
            Some(None) => return Ok(solution),
            Some(Some(repaired)) => {
                solution.outcome = PlanOutcome::Exact(repaired);
                return Ok(solution);
            }
            None => {}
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

/// Certifies every edge of `path` within `tolerance`. An edge that fails is planned again on
/// its own — RRTConnect from its start to its end within `budget` seconds, the scene's
/// discrete checks — and the sub-path spliced in if every one of its edges certifies.
/// `Some(None)`: the path certifies as it is; `Some(Some(p))`: the repaired path; `None`: an
/// edge could not be repaired.
fn certify_or_repair(
    scene: &Arc<Scene>,
    r: usize,
    path: &crate::Path,
    tolerance: f64,
    config: &PlannerConfig,
    budget: f64,
) -> Result<Option<Option<crate::Path>>, SceneError> {
    let certified = |a: &[f64], b: &[f64]| {
        scene.check_motion_certified_index(r, a, b, tolerance) == MotionCheck::Valid
    };
    let edges: Vec<(usize, bool)> = path
        .states()
        .zip(path.states().skip(1))
        .enumerate()
        .map(|(i, (a, b))| (i, certified(a, b)))
        .collect();
    if edges.iter().all(|(_, ok)| *ok) {
        return Ok(Some(None));
    }
    let bounds = scene.joint_bounds(&scene.robots[r].id)?;
    let mut flat: Vec<f64> = path.state(0).to_vec();
    for (i, ok) in edges {
        let (a, b) = (path.state(i), path.state(i + 1));
        if ok {
            flat.extend_from_slice(b);
            continue;
        }
        let mut sub = PlannerConfig::new("RRTConnect");
        sub.seed = config.seed ^ (0x5851_f42d_4c95_7f2d_u64.wrapping_mul(i as u64 + 1));
        sub.time_limit = budget.max(1e-3);
        let mut planner = scene_planner(scene, r, &bounds, &sub)?;
        planner.set_start(a)?;
        planner.set_goal(Goal::State(b.to_vec()))?;
        let solution = planner.solve()?;
        let Some(p) = solution.outcome.exact_path() else {
            return Ok(None);
        };
        if !p
            .states()
            .zip(p.states().skip(1))
            .all(|(x, y)| certified(x, y))
        {
            return Ok(None);
        }
        for q in p.states().skip(1) {
            flat.extend_from_slice(q);
        }
        tracing::debug!(
            edge = i,
            states = p.len(),
            "edge repaired for certification"
        );
    }
    Ok(crate::Path::from_flat(path.dim(), flat).map(Some))
}

/// A planner for robot `r` with the scene's state validity test and its discrete whole-edge
/// check at [`Scene::edge_resolution`].
fn scene_planner(
    scene: &Arc<Scene>,
    r: usize,
    bounds: &crate::JointBounds,
    config: &PlannerConfig,
) -> Result<Planner, SceneError> {
    let mut planner = Planner::new(bounds, config)?;
    let resolution = scene.edge_resolution;
    let s = Arc::clone(scene);
    planner.set_state_validity(move |q| s.is_valid_index(r, q));
    let s = Arc::clone(scene);
    planner.set_motion_validator_with(move |a, b, last_valid| {
        s.check_motion_index(r, a, b, resolution, last_valid)
    });
    Ok(planner)
}

/// A copy of a goal given by states (a region's distance function cannot be copied).
fn clone_goal(goal: &Goal) -> Option<Goal> {
    match goal {
        Goal::State(q) => Some(Goal::State(q.clone())),
        Goal::States(qs) => Some(Goal::States(qs.clone())),
        Goal::Region { .. } => None,
    }
}
