//! The one planning layer: every motion query — one arm to a joint or pose goal, a motion of a
//! prioritised sequence, a centralised composite query — wires an OMPL planner to a scene
//! (a shared world in one state) through [`planner_for`] and solves it through [`solve`]:
//! attempts with the next seed when a path fails certification, certified edges, failing
//! edges repaired.
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::scene::{Scene, SceneError, walk_edge};
use crate::{
    Certification, Goal, JointBounds, LastValid, MotionCheck, Path, PlanOutcome, Planner,
    PlannerConfig, REPAIR_SOLVES, Solution,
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

/// Seconds one edge-repair sub-solve may take at most (within what is left of the repair
/// budget).
const REPAIR_SOLVE_SECONDS: f64 = 0.2;

/// What the edge repairs of one query may still spend: a count of sub-solves
/// ([`REPAIR_SOLVES`]) and wall-clock seconds (a quarter of the query's time limit, counted
/// over the sub-solves themselves, so repairs after a planner that used its whole time limit
/// still get them), shared by every edge and attempt; each sub-solve also keeps the query's
/// iteration limit.
#[derive(Debug)]
pub(crate) struct RepairBudget {
    /// Sub-solves left.
    solves_left: u32,
    /// Sub-solves made.
    used: u32,
    /// Seconds of sub-solving left.
    seconds_left: f64,
    /// Each sub-solve's iteration limit (the query's).
    max_iterations: Option<u32>,
}

impl RepairBudget {
    /// The budget of a query under `config`.
    pub(crate) fn for_query(config: &PlannerConfig) -> Self {
        Self::new(
            REPAIR_SOLVES,
            0.25 * config.time_limit,
            config.termination.max_iterations,
        )
    }

    /// A budget of `solves` sub-solves taking `seconds` together.
    pub(crate) fn new(solves: u32, seconds: f64, max_iterations: Option<u32>) -> Self {
        RepairBudget {
            solves_left: solves,
            used: 0,
            seconds_left: seconds,
            max_iterations,
        }
    }

    /// The time limit of the next sub-solve, counting it as made; `None` when the budget is
    /// spent.
    fn take(&mut self) -> Option<f64> {
        if self.solves_left == 0 || self.seconds_left.is_nan() || self.seconds_left <= 0.0 {
            return None;
        }
        self.solves_left -= 1;
        self.used += 1;
        Some(self.seconds_left.clamp(1e-3, REPAIR_SOLVE_SECONDS))
    }

    /// Charges a sub-solve's wall-clock time.
    fn spend(&mut self, spent: Duration) {
        self.seconds_left -= spent.as_secs_f64();
    }

    /// Sub-solves made so far.
    pub(crate) fn used(&self) -> u32 {
        self.used
    }
}

/// What [`certify_or_repair`] made of a path.
#[derive(Debug)]
pub(crate) enum Repair {
    /// Every edge certifies as it is.
    Certified,
    /// Failing edges (this many) replaced; the new path certifies.
    Repaired(Path, usize),
    /// An edge could not be repaired: no sub-path found, or none that certifies.
    Failed,
    /// The budget ran out before every failing edge was repaired.
    Exhausted,
}

/// Solves a query: the movers from `start` to `goal` in the scene (start length checked here;
/// goal states are checked by the caller). When the world has an edge tolerance, every edge of
/// the returned path is then proven free; a path that fails (it grazes something between two
/// checked states, or passes within the tolerance of it) has each failing edge re-planned on
/// its own (RRTConnect, tried again with the next seed while a sub-path fails) and spliced
/// in, within one [`RepairBudget`] for the whole query ([`REPAIR_SOLVES`] sub-solves taking
/// a quarter of the time limit together, so a query ends about that long after its time limit
/// at most);
/// if that fails too the query is planned again with the next seed, up to
/// [`CERTIFY_ATTEMPTS`] times within the time limit; if none certifies, the outcome is
/// [`PlanOutcome::Timeout`] and [`SolveStats::certification`] says whether the repair budget
/// ran out.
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
    let mut budget = RepairBudget::for_query(config);
    let mut goal = Some(goal);
    let mut last = None;
    let mut exhausted = false;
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
            solution.stats.repair_solves = budget.used();
            return Ok(solution);
        };
        let repair = certify_or_repair(scene, movers, path, tolerance, &cfg, &mut budget)?;
        solution.stats.repair_solves = budget.used();
        match repair {
            Repair::Certified => {
                solution.stats.certification = Certification::Certified;
                return Ok(solution);
            }
            Repair::Repaired(repaired, edges) => {
                solution.outcome = PlanOutcome::Exact(repaired);
                solution.stats.certification = Certification::Repaired { edges };
                return Ok(solution);
            }
            Repair::Failed => {}
            Repair::Exhausted => exhausted = true,
        }
        tracing::debug!(attempt, "path failed certification; planning again");
        solution.outcome = PlanOutcome::Timeout;
        solution.stats.certification = if exhausted {
            Certification::BudgetExhausted
        } else {
            Certification::Failed
        };
        last = Some(solution);
        if !retry_possible {
            break;
        }
    }
    Ok(last.expect("at least one attempt"))
}

/// Certifies every edge of `path` within `tolerance`. An edge that fails is planned again on
/// its own — RRTConnect from its start to its end, the discrete checks, each sub-solve taken
/// from `budget` — and the sub-path spliced in once every one of its edges certifies; a
/// sub-path that does not is planned again with the next seed while the budget lasts.
pub(crate) fn certify_or_repair(
    scene: &Arc<Scene>,
    movers: &Movers,
    path: &Path,
    tolerance: f64,
    config: &PlannerConfig,
    budget: &mut RepairBudget,
) -> Result<Repair, SceneError> {
    let certified = |a: &[f64], b: &[f64]| movers.certified(scene, a, b, tolerance);
    let edges: Vec<(usize, bool)> = path
        .states()
        .zip(path.states().skip(1))
        .enumerate()
        .map(|(i, (a, b))| (i, certified(a, b)))
        .collect();
    if edges.iter().all(|(_, ok)| *ok) {
        return Ok(Repair::Certified);
    }
    let mut flat: Vec<f64> = path.state(0).to_vec();
    let mut repaired = 0;
    for (i, ok) in edges {
        let (a, b) = (path.state(i), path.state(i + 1));
        if ok {
            flat.extend_from_slice(b);
            continue;
        }
        let mut try_ = 0u64;
        let sub_path = loop {
            let Some(seconds) = budget.take() else {
                return Ok(Repair::Exhausted);
            };
            let mut sub = PlannerConfig::new("RRTConnect");
            sub.seed = config.seed
                ^ (0x5851_f42d_4c95_7f2d_u64.wrapping_mul(i as u64 + 1))
                    .wrapping_add(try_.wrapping_mul(0x9e37_79b9_7f4a_7c15));
            sub.time_limit = seconds;
            sub.termination.max_iterations = budget.max_iterations;
            try_ += 1;
            let began = Instant::now();
            let mut planner = planner_for(scene, movers, &sub)?;
            planner.set_start(a)?;
            planner.set_goal(Goal::State(b.to_vec()))?;
            let solution = planner.solve();
            budget.spend(began.elapsed());
            let solution = solution?;
            match solution.outcome.exact_path() {
                Some(p)
                    if p.states()
                        .zip(p.states().skip(1))
                        .all(|(x, y)| certified(x, y)) =>
                {
                    break p.clone();
                }
                // A sub-path that grazes something: the next seed may find one that does not.
                Some(_) => continue,
                // No sub-path within its limits.
                None => return Ok(Repair::Failed),
            }
        };
        for q in sub_path.states().skip(1) {
            flat.extend_from_slice(q);
        }
        repaired += 1;
        tracing::debug!(
            edge = i,
            states = sub_path.len(),
            "edge repaired for certification"
        );
    }
    let path = Path::from_flat(path.dim(), flat).expect("states of the path's dim");
    Ok(Repair::Repaired(path, repaired))
}

/// A copy of a goal given by states (a region's distance function cannot be copied).
fn clone_goal(goal: &Goal) -> Option<Goal> {
    match goal {
        Goal::State(q) => Some(Goal::State(q.clone())),
        Goal::States(qs) => Some(Goal::States(qs.clone())),
        Goal::Region { .. } => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Geometry;
    use nalgebra::Isometry3;

    /// A Panda whose straight edge from `start` to `goal` (the first joint turned across)
    /// sweeps the hand through a thin plate the coarse discrete check steps over.
    fn plate_scene() -> (Arc<Scene>, Vec<f64>, Vec<f64>) {
        let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let mut world = crate::scene::lone_panda_world();
        let probe = world.clone().into_scene();
        let hand = probe.link_pose("p", &ready, "panda_hand").unwrap();
        world
            .add_obstacle(
                "plate",
                Geometry::cuboid(0.3, 0.004, 0.05),
                Isometry3::translation(hand.translation.x, hand.translation.y, hand.translation.z),
            )
            .unwrap();
        world.set_edge_resolution(1.0).unwrap();
        let (mut start, mut goal) = (ready.to_vec(), ready.to_vec());
        start[0] = -1.2;
        goal[0] = 1.2;
        (Arc::new(world.into_scene()), start, goal)
    }

    #[test]
    fn a_spent_repair_budget_makes_no_sub_solve() {
        let (scene, start, goal) = plate_scene();
        let movers = Movers::one(0);
        // The edge passes the discrete check and fails certification: it needs a repair.
        assert_eq!(
            movers.edge(&scene, &start, &goal, 1.0, LastValid::Wanted),
            MotionCheck::Valid
        );
        assert!(!movers.certified(&scene, &start, &goal, 0.02));
        let path = Path::from_flat(7, [start.clone(), goal.clone()].concat()).unwrap();
        let config = PlannerConfig::new("RRTConnect");
        let far = 3600.0;
        // The wall-clock half: no seconds left.
        let mut late = RepairBudget::new(REPAIR_SOLVES, 0.0, None);
        let out = certify_or_repair(&scene, &movers, &path, 0.02, &config, &mut late).unwrap();
        assert!(matches!(out, Repair::Exhausted), "{out:?}");
        assert_eq!(late.used(), 0);
        // The count half: no sub-solve left.
        let mut none = RepairBudget::new(0, far, None);
        let out = certify_or_repair(&scene, &movers, &path, 0.02, &config, &mut none).unwrap();
        assert!(matches!(out, Repair::Exhausted), "{out:?}");
        assert_eq!(none.used(), 0);
        // With budget left the same edge is repaired, each sub-solve counted.
        let mut some = RepairBudget::new(REPAIR_SOLVES, far, None);
        let out = certify_or_repair(&scene, &movers, &path, 0.02, &config, &mut some).unwrap();
        let Repair::Repaired(p, 1) = out else {
            panic!("{out:?}")
        };
        assert!((1..=REPAIR_SOLVES).contains(&some.used()));
        assert_eq!(p.state(0), &start[..]);
        assert_eq!(p.state(p.len() - 1), &goal[..]);
        for (a, b) in p.states().zip(p.states().skip(1)) {
            assert!(movers.certified(&scene, a, b, 0.02));
        }
    }
}
