//! The one planning layer: every motion query — one arm to a joint or pose goal, a motion of a
//! prioritised sequence, a centralised composite query — wires an OMPL planner to a scene
//! (a shared world in one state) through [`planner_for`] and solves it through [`solve`]:
//! attempts with the next seed when a path fails certification, certified edges, failing
//! edges repaired.
use std::sync::Arc;
use std::time::Instant;

use crate::scene::{Scene, SceneError, walk_edge};
use crate::{
    Goal, JointBounds, LastValid, MotionCheck, Path, PlanOutcome, Planner, PlannerConfig, Solution,
};

/// Which collision pass checks the movers' states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Pass {
    /// The single-robot pass ([`Scene::is_valid`]); only for one mover and nothing ignored.
    Robot,
    /// The group pass ([`Scene::is_valid_together`], [`Scene::is_valid_ignoring`]): the same
    /// rules, several robots posed at once.
    Group,
}

/// Who a query moves — one robot, or several in their composite space (joint vectors
/// concatenated in this order) — which robots it leaves out of the scene, and which pass
/// checks it.
#[derive(Debug, Clone)]
pub(crate) struct Movers {
    pub(crate) robots: Vec<usize>,
    pub(crate) ignored: Vec<usize>,
    pub(crate) pass: Pass,
}

impl Movers {
    /// One robot, nothing left out, the single-robot pass.
    pub(crate) fn one(r: usize) -> Self {
        Movers {
            robots: vec![r],
            ignored: Vec::new(),
            pass: Pass::Robot,
        }
    }

    /// Robots checked by the group pass, `ignored` left out.
    pub(crate) fn group(robots: Vec<usize>, ignored: Vec<usize>) -> Self {
        Movers {
            robots,
            ignored,
            pass: Pass::Group,
        }
    }

    /// Whether the movers' (composite) state `q` is valid.
    fn valid(&self, scene: &Scene, q: &[f64]) -> bool {
        match (self.pass, &self.robots[..]) {
            (Pass::Robot, &[r]) => scene.is_valid_index(r, q),
            _ => scene.group_valid_flat_ignoring(&self.robots, &self.ignored, q),
        }
    }

    /// The discrete check of edge `a -> b` at `resolution` (see [`walk_edge`]).
    fn edge(
        &self,
        scene: &Scene,
        a: &[f64],
        b: &[f64],
        resolution: f64,
        lv: LastValid,
    ) -> MotionCheck {
        match (self.pass, &self.robots[..]) {
            (Pass::Robot, &[r]) => scene.check_motion_index(r, a, b, resolution, lv),
            _ => walk_edge(a, b, resolution, lv, |q| self.valid(scene, q)),
        }
    }

    /// Whether edge `a -> b` is proven free within `tolerance` (the robots left out stay
    /// out only of the discrete checks: a certified path is one the movers will make).
    fn certified(&self, scene: &Scene, a: &[f64], b: &[f64], tolerance: f64) -> bool {
        let check = match &self.robots[..] {
            &[r] => scene.check_motion_certified_index(r, a, b, tolerance),
            robots => scene.group_certified_flat(robots, a, b, tolerance),
        };
        check == MotionCheck::Valid
    }

    /// The planner's bounds, one part per robot.
    fn parts(&self, scene: &Scene) -> Result<Vec<JointBounds>, SceneError> {
        self.robots
            .iter()
            .map(|&r| scene.world().joint_bounds(scene.robot_id(r)))
            .collect()
    }
}

/// The planner of a query: `config`'s planner over the movers' joint space (OMPL's
/// `CompoundStateSpace`, one real-vector part per robot, for several), validity by the
/// movers' pass with the other robots where the scene's state puts them, whole edges checked
/// in one call at the world's edge resolution.
pub(crate) fn planner_for(
    scene: &Arc<Scene>,
    movers: &Movers,
    config: &PlannerConfig,
) -> Result<Planner, SceneError> {
    let parts = movers.parts(scene)?;
    let mut planner = match &parts[..] {
        [one] => Planner::new(one, config)?,
        _ => Planner::new_compound(&parts, config)?,
    };
    let resolution = scene.world().edge_resolution();
    let (s, m) = (Arc::clone(scene), movers.clone());
    planner.set_state_validity(move |q| m.valid(&s, q));
    let (s, m) = (Arc::clone(scene), movers.clone());
    planner.set_motion_validator_with(move |a, b, lv| m.edge(&s, a, b, resolution, lv));
    Ok(planner)
}

/// Attempts a path gets when the world certifies paths ([`crate::scene::World::edge_tolerance`]).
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

/// Solves a query: the movers from `start` to `goal` in the scene (start length checked here;
/// goal states are checked by the caller). When the world has an edge tolerance, every edge of
/// the returned path is then proven free; a path that fails (it grazes something between two
/// checked states, or passes within the tolerance of it) has each failing edge re-planned on
/// its own (RRTConnect, at most a quarter of the time limit or 0.2 s, which may run past the
/// time limit) and spliced in; if that fails too the query is planned again with the next
/// seed, up to [`CERTIFY_ATTEMPTS`] times within the time limit; if none certifies, the
/// outcome is [`PlanOutcome::Timeout`].
pub(crate) fn solve(
    scene: &Arc<Scene>,
    movers: &Movers,
    start: &[f64],
    goal: Goal,
    config: &PlannerConfig,
) -> Result<Solution, SceneError> {
    let dim: usize = movers.robots.iter().map(|&r| scene.dof_index(r)).sum();
    let name: Vec<&str> = movers.robots.iter().map(|&r| scene.robot_id(r)).collect();
    crate::scene::check_joint_vector(&name.join("+"), "start", start, dim)?;
    // Checked here, before an attempt's configuration is derived from it (a NaN time limit
    // would otherwise become the minimum budget).
    config.validate()?;
    let began = Instant::now();
    let tolerance = scene.world().edge_tolerance();
    let attempts = if tolerance.is_some() {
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
        let mut planner = planner_for(scene, movers, &cfg)?;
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
        let Some(tolerance) = tolerance else {
            return Ok(solution);
        };
        let Some(path) = solution.outcome.exact_path() else {
            return Ok(solution);
        };
        let repair_budget = (0.25 * config.time_limit).min(0.2);
        match certify_or_repair(scene, movers, path, tolerance, &cfg, repair_budget)? {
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
/// its own — RRTConnect from its start to its end within `budget` seconds, the discrete
/// checks — and the sub-path spliced in if every one of its edges certifies.
/// `Some(None)`: the path certifies as it is; `Some(Some(p))`: the repaired path; `None`: an
/// edge could not be repaired.
fn certify_or_repair(
    scene: &Arc<Scene>,
    movers: &Movers,
    path: &Path,
    tolerance: f64,
    config: &PlannerConfig,
    budget: f64,
) -> Result<Option<Option<Path>>, SceneError> {
    let certified = |a: &[f64], b: &[f64]| movers.certified(scene, a, b, tolerance);
    let edges: Vec<(usize, bool)> = path
        .states()
        .zip(path.states().skip(1))
        .enumerate()
        .map(|(i, (a, b))| (i, certified(a, b)))
        .collect();
    if edges.iter().all(|(_, ok)| *ok) {
        return Ok(Some(None));
    }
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
        let mut planner = planner_for(scene, movers, &sub)?;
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
    Ok(Path::from_flat(path.dim(), flat).map(Some))
}

/// A copy of a goal given by states (a region's distance function cannot be copied).
fn clone_goal(goal: &Goal) -> Option<Goal> {
    match goal {
        Goal::State(q) => Some(Goal::State(q.clone())),
        Goal::States(qs) => Some(Goal::States(qs.clone())),
        Goal::Region { .. } => None,
    }
}
