//! Multi-arm motion planning: prioritised (one arm at a time, the others as obstacles, with
//! retreats when an idle arm is in the way) and centralised (one problem over the composite
//! configuration space of the arms), and a benchmark comparing the two.
//!
//! # Prioritised planning ([`plan_prioritised`])
//!
//! A list of primitive motions `(arm, target)` is planned in order. Each motion is planned
//! with the highest priority: in the arm's own joint space, every other arm an obstacle at
//! its current configuration; once planned, the scene moves the arm to the motion's end, so
//! later motions see it there. When an arm that is not moving blocks the mover — the mover's
//! goal collides with it, or the mover finds a path only when that arm is left out of the
//! scene — the blocking arm gets a retreat target: a valid configuration, sampled with a seed
//! around its current one and ranked by how little it moves, that is clear of the mover's path
//! (planned with the blocker left out) and of its goal. The retreat is planned first (the
//! mover standing still), then the mover: the thesis's "priority changes with a target". The
//! result lists the motions in execution order, each one arm moving alone while the others
//! stand still; [`check_sequence`] re-checks such a sequence.
//!
//! # Centralised planning ([`plan_centralised`])
//!
//! One OMPL problem over the composite space of the arms: OMPL's `CompoundStateSpace` of one
//! `RealVectorStateSpace` per arm, each with its joint bounds ([`Planner::new_compound`]). A
//! state is valid when all arms posed together are ([`Scene::is_valid_together`]), an edge
//! when every state along it at the scene's edge resolution is, all arms moving at once.
//! Sampling is uniform in the product of the arms' boxes, interpolation component-wise
//! linear, and the metric OMPL's compound one: the sum of the arms' joint-space Euclidean
//! distances (which also scales `range` and the goal threshold).
//!
//! # Comparing the two ([`compare_modes`], [`compare_modes_on`])
//!
//! Seeded random start/goal pairs (all arms valid together at the start and at the goal), or
//! given ones (a scenario's), each solved both ways with its own seed and re-checked finely,
//! reported as success rate and median wall-clock time per mode.
use std::path::Path as FsPath;
use std::sync::Arc;
use std::time::Instant;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::scene::{Body, Geometry, PoseGoalOptions, Scene, SceneError, check_edge, ik_goals};
use crate::{Goal, MotionCheck, Path, PlanOutcome, Planner, PlannerConfig, Solution};

/// Where a motion goes: a joint vector, or a world-frame pose of the arm's tool (its chain's
/// tip link), reached through IK ([`PoseGoalOptions`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A joint vector.
    Joints(Vec<f64>),
    /// A world-frame tool pose.
    Pose(Isometry3<f64>),
}

/// One primitive motion of a sequence: an arm and its target.
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    /// The arm's robot id in the scene.
    pub robot: String,
    /// Where it goes.
    pub target: Target,
}

impl Move {
    /// A motion to a joint vector.
    pub fn joints(robot: impl Into<String>, q: impl Into<Vec<f64>>) -> Self {
        Move {
            robot: robot.into(),
            target: Target::Joints(q.into()),
        }
    }

    /// A motion to a world-frame tool pose.
    pub fn pose(robot: impl Into<String>, pose: Isometry3<f64>) -> Self {
        Move {
            robot: robot.into(),
            target: Target::Pose(pose),
        }
    }
}

/// Why a motion of the sequence is there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// A motion the caller asked for.
    Motion,
    /// An inserted motion that takes an idle arm out of the mover's way.
    Retreat,
}

/// One planned motion: an arm moving alone, the others standing still.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedMotion {
    /// The arm.
    pub robot: String,
    /// Asked for, or inserted to clear the way.
    pub kind: MotionKind,
    /// The index of the requested [`Move`] this motion serves (a retreat serves the motion
    /// it clears the way for).
    pub request: usize,
    /// The joint-space path, from the arm's configuration before the motion to its end.
    pub path: Path,
}

/// Why a sequence stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum SequenceFailure {
    /// No IK solution of the requested tool pose.
    Unreachable {
        /// The requested motion.
        request: usize,
    },
    /// The goal (every IK solution, for a pose) collides with something no retreat can move
    /// (the arm itself, an obstacle, an object) or lies outside the joint limits (then
    /// `pairs` is empty).
    GoalInCollision {
        /// The requested motion.
        request: usize,
        /// What a goal collides with.
        pairs: Vec<(Body, Body)>,
    },
    /// No path within the time limit, not even with retreats of the other arms.
    NoPath {
        /// The requested motion.
        request: usize,
        /// The planner's outcome of the last attempt (`timeout`, `invalid_start`, ...).
        outcome: &'static str,
    },
}

/// What [`plan_prioritised`] found: the motions planned, in execution order, and the reason
/// it stopped if it did not plan them all.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceOutcome {
    /// The motions in execution order (requested ones and inserted retreats).
    pub motions: Vec<PlannedMotion>,
    /// `None` when every requested motion was planned.
    pub failure: Option<SequenceFailure>,
}

impl SequenceOutcome {
    /// Whether every requested motion was planned.
    pub fn is_complete(&self) -> bool {
        self.failure.is_none()
    }

    /// The inserted retreats.
    pub fn retreats(&self) -> impl Iterator<Item = &PlannedMotion> {
        self.motions
            .iter()
            .filter(|m| m.kind == MotionKind::Retreat)
    }
}

/// Options of [`plan_prioritised`].
#[derive(Debug, Clone, PartialEq)]
pub struct PrioritisedOptions {
    /// Tool-pose targets: the IK settings. (default: [`PoseGoalOptions::default`])
    pub pose: PoseGoalOptions,
    /// Give blocking idle arms retreat targets. (default: true)
    pub retreats: bool,
    /// Retreat candidates sampled per blocking arm, around its configuration at growing
    /// radius. (default: 200)
    pub retreat_samples: usize,
    /// Retreat candidates planned to at most, best ranked first. (default: 4)
    pub retreat_tries: usize,
    /// Seed of the retreat sampling. (default: 0)
    pub seed: u64,
    /// The share of the planner's time limit given to a motion's first attempt, before the
    /// arms in its way are looked for; when no retreat helps, a last attempt gets the whole
    /// time limit. 1: no short first attempt. (default: 0.25)
    pub first_attempt: f64,
}

impl Default for PrioritisedOptions {
    fn default() -> Self {
        PrioritisedOptions {
            pose: PoseGoalOptions::default(),
            retreats: true,
            retreat_samples: 200,
            retreat_tries: 4,
            seed: 0,
            first_attempt: 0.25,
        }
    }
}

fn shared_scene() -> SceneError {
    SceneError::InvalidArgument(
        "the scene is shared (another Arc points to it): prioritised planning moves the arms \
         in it, so it needs the only reference"
            .into(),
    )
}

fn scene_mut(scene: &mut Arc<Scene>) -> Result<&mut Scene, SceneError> {
    Arc::get_mut(scene).ok_or_else(shared_scene)
}

/// Plans robot `r` from `start` to `goal` with the robots `ignored` left out of the scene
/// (none: the whole scene). Validity is the scene's group pass ([`Scene::is_valid_ignoring`],
/// the same rules as [`Scene::is_valid`], tested equal), the one the centralised planner
/// uses, so the two modes are compared on the same collision code. A motion the robot will
/// make (nothing ignored) in a scene with an [`Scene::edge_tolerance`] is planned as a
/// single-arm query is, its path proven free edge by edge
/// ([`crate::scene::plan_joint_motion`]'s certification and repair).
fn plan_ignoring(
    scene: &Arc<Scene>,
    r: usize,
    start: &[f64],
    goal: Goal,
    ignored: &[usize],
    config: &PlannerConfig,
) -> Result<Solution, SceneError> {
    if ignored.is_empty() && scene.edge_tolerance().is_some() {
        return crate::scene::plan_goal(scene, r, start, goal, config);
    }
    let bounds = scene.joint_bounds(scene.robot_id(r))?;
    let mut planner = Planner::new(&bounds, config)?;
    let resolution = scene.edge_resolution();
    let (s, ig) = (Arc::clone(scene), ignored.to_vec());
    planner.set_state_validity(move |q| s.group_valid(&[(r, q)], &ig));
    let (s, ig) = (Arc::clone(scene), ignored.to_vec());
    planner.set_motion_validator(move |a, b| {
        check_edge(a, b, resolution, |q| s.group_valid(&[(r, q)], &ig))
    });
    planner.set_start(start)?;
    planner.set_goal(goal)?;
    Ok(planner.solve()?)
}

/// Whether `path` of robot `r` is valid in the scene as it stands, at its edge resolution.
fn path_valid(scene: &Scene, r: usize, path: &Path) -> bool {
    let res = scene.edge_resolution();
    let ok = |q: &[f64]| scene.group_valid(&[(r, q)], &[]);
    ok(path.state(0))
        && path
            .states()
            .zip(path.states().skip(1))
            .all(|(a, b)| check_edge(a, b, res, ok) == MotionCheck::Valid)
}

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Other robots colliding with robot `r` at `q` (by index, sorted).
fn robots_hit(scene: &Scene, r: usize, q: &[f64]) -> Result<Vec<usize>, SceneError> {
    let mut out = Vec::new();
    for (_, other) in scene.colliding_pairs(scene.robot_id(r), q)? {
        if let Body::Link { robot, .. } = other {
            let k = scene.robot_index(&robot)?;
            if k != r && !out.contains(&k) {
                out.push(k);
            }
        }
    }
    out.sort_unstable();
    Ok(out)
}

/// The sequence planner's state for one call.
struct Prioritised<'a> {
    scene: &'a mut Arc<Scene>,
    options: &'a PrioritisedOptions,
    config: &'a PlannerConfig,
    motions: Vec<PlannedMotion>,
}

impl Prioritised<'_> {
    fn push(
        &mut self,
        r: usize,
        kind: MotionKind,
        request: usize,
        path: Path,
    ) -> Result<(), SceneError> {
        let id = self.scene.robot_id(r).to_owned();
        let end = path.state(path.len() - 1).to_vec();
        scene_mut(self.scene)?.set_configuration(&id, &end)?;
        self.motions.push(PlannedMotion {
            robot: id,
            kind,
            request,
            path,
        });
        Ok(())
    }

    /// The goal states of a move, each valid with every other robot left out.
    fn goals(
        &self,
        i: usize,
        r: usize,
        target: &Target,
    ) -> Result<Result<Vec<Vec<f64>>, SequenceFailure>, SceneError> {
        let scene = &**self.scene;
        let others: Vec<usize> = (0..scene.robot_count()).filter(|&k| k != r).collect();
        match target {
            Target::Joints(q) => {
                if scene.group_valid(&[(r, q.as_slice())], &others) {
                    Ok(Ok(vec![q.clone()]))
                } else {
                    let pairs = scene
                        .colliding_pairs(scene.robot_id(r), q)?
                        .into_iter()
                        .filter(|(_, o)| !matches!(o, Body::Link { robot, .. } if robot != scene.robot_id(r)))
                        .collect();
                    Ok(Err(SequenceFailure::GoalInCollision { request: i, pairs }))
                }
            }
            Target::Pose(pose) => {
                let start = scene.configuration_index(r).to_vec();
                let g = ik_goals(scene, r, &start, pose, &self.options.pose, |q| {
                    scene.group_valid(&[(r, q)], &others)
                })?;
                Ok(if !g.valid.is_empty() {
                    Ok(g.valid)
                } else if let Some(c) = g.colliding.into_iter().next() {
                    Err(SequenceFailure::GoalInCollision {
                        request: i,
                        pairs: c.pairs,
                    })
                } else {
                    Err(SequenceFailure::Unreachable { request: i })
                })
            }
        }
    }

    /// Plans move `i`; `Ok(None)` when it is planned (with any retreats).
    fn plan_move(&mut self, i: usize, mv: &Move) -> Result<Option<SequenceFailure>, SceneError> {
        let r = self.scene.robot_index(&mv.robot)?;
        let goals = match self.goals(i, r, &mv.target)? {
            Ok(g) => g,
            Err(f) => return Ok(Some(f)),
        };
        let start = self.scene.configuration_index(r).to_vec();
        let free: Vec<Vec<f64>> = goals
            .iter()
            .filter(|g| self.scene.is_valid_index(r, g))
            .cloned()
            .collect();
        let mut outcome = "invalid_goal";
        // A short first attempt when retreats may follow (the whole budget otherwise).
        let short = self.options.retreats && self.options.first_attempt < 1.0;
        let mut first = self.config.clone();
        if short {
            first.time_limit *= self.options.first_attempt;
        }
        if !free.is_empty() {
            let sol = plan_ignoring(
                self.scene,
                r,
                &start,
                Goal::States(free.clone()),
                &[],
                &first,
            )?;
            if let PlanOutcome::Exact(path) = sol.outcome {
                self.push(r, MotionKind::Motion, i, path)?;
                return Ok(None);
            }
            outcome = sol.outcome.name();
        }
        if !self.options.retreats {
            return Ok(Some(SequenceFailure::NoPath {
                request: i,
                outcome,
            }));
        }
        // Which idle arms might be in the way: those the goals collide with (the goal with
        // the fewest first), else each other arm alone (nearest base first), then all.
        let scene = &**self.scene;
        let mut candidates: Vec<Vec<usize>> = Vec::new();
        if free.is_empty() {
            let mut by_goal = Vec::new();
            for g in &goals {
                by_goal.push(robots_hit(scene, r, g)?);
            }
            by_goal.sort_by_key(Vec::len);
            by_goal.dedup();
            candidates.extend(by_goal.into_iter().filter(|b| !b.is_empty()));
        } else {
            let base = scene.base_pose_index(r).translation.vector;
            let mut others: Vec<usize> = (0..scene.robot_count()).filter(|&k| k != r).collect();
            others.sort_by(|&a, &b| {
                let da = (scene.base_pose_index(a).translation.vector - base).norm();
                let db = (scene.base_pose_index(b).translation.vector - base).norm();
                da.total_cmp(&db)
            });
            candidates.extend(others.iter().map(|&k| vec![k]));
            if others.len() > 1 {
                candidates.push(others);
            }
        }
        for blockers in candidates {
            if self.clear_the_way(i, r, &start, &goals, &blockers)? {
                return Ok(None);
            }
        }
        if short && !free.is_empty() {
            let sol = plan_ignoring(
                self.scene,
                r,
                &start,
                Goal::States(free.clone()),
                &[],
                self.config,
            )?;
            if let PlanOutcome::Exact(path) = sol.outcome {
                self.push(r, MotionKind::Motion, i, path)?;
                return Ok(None);
            }
            outcome = sol.outcome.name();
        }
        Ok(Some(SequenceFailure::NoPath {
            request: i,
            outcome,
        }))
    }

    /// Plans the mover with `blockers` left out, retreats those of them in the path's way,
    /// then the mover. On failure the scene and the motion list are as before.
    fn clear_the_way(
        &mut self,
        i: usize,
        r: usize,
        start: &[f64],
        goals: &[Vec<f64>],
        blockers: &[usize],
    ) -> Result<bool, SceneError> {
        let scene = Arc::clone(self.scene);
        let reachable: Vec<Vec<f64>> = goals
            .iter()
            .filter(|g| scene.group_valid(&[(r, g)], blockers))
            .cloned()
            .collect();
        if reachable.is_empty() {
            return Ok(false);
        }
        let sol = plan_ignoring(
            &scene,
            r,
            start,
            Goal::States(reachable),
            blockers,
            self.config,
        )?;
        drop(scene);
        let PlanOutcome::Exact(path) = sol.outcome else {
            return Ok(false);
        };
        let saved: Vec<(usize, Vec<f64>)> = blockers
            .iter()
            .map(|&k| (k, self.scene.configuration_index(k).to_vec()))
            .collect();
        let mark = self.motions.len();
        let mut ok = true;
        for &k in blockers {
            let qk = self.scene.configuration_index(k).to_vec();
            if self
                .scene
                .path_clear_of_robot(r, &path, k, &qk, self.scene.edge_resolution())
            {
                continue;
            }
            match self.retreat(i, r, &path, k)? {
                Some(retreat) => self.push(k, MotionKind::Retreat, i, retreat)?,
                None => {
                    ok = false;
                    break;
                }
            }
        }
        if ok {
            if path_valid(self.scene, r, &path) {
                self.push(r, MotionKind::Motion, i, path)?;
                return Ok(true);
            }
            // Cannot happen when the retreats are clear of the path; re-plan to be safe.
            let goal = Goal::State(path.state(path.len() - 1).to_vec());
            let sol = plan_ignoring(self.scene, r, start, goal, &[], self.config)?;
            if let PlanOutcome::Exact(p) = sol.outcome {
                self.push(r, MotionKind::Motion, i, p)?;
                return Ok(true);
            }
        }
        // Undo: the arms go back where they were, their retreats are dropped.
        self.motions.truncate(mark);
        let scene = scene_mut(self.scene)?;
        for (k, q) in saved {
            let id = scene.robot_id(k).to_owned();
            scene.set_configuration(&id, &q)?;
        }
        Ok(false)
    }

    /// A retreat of robot `k`: candidates sampled around its configuration at growing radius
    /// and ranked by how little they move; in that order, the first ones that are valid where
    /// they stand (the mover at its start, the other arms where they are) and clear of the
    /// mover's `path` (robot against robot, at the edge resolution) are planned to until one
    /// succeeds.
    fn retreat(
        &self,
        i: usize,
        r: usize,
        path: &Path,
        k: usize,
    ) -> Result<Option<Path>, SceneError> {
        let scene = &**self.scene;
        let current = scene.configuration_index(k).to_vec();
        let bounds = scene.bounds_index(k);
        let mut rng = ChaCha8Rng::seed_from_u64(self.options.seed);
        rng.set_stream(((i as u64) << 16) | k as u64);
        let n = self.options.retreat_samples;
        let mut cands: Vec<(f64, Vec<f64>)> = Vec::new();
        for s in 0..n {
            let radius = std::f64::consts::PI * (s + 1) as f64 / n as f64;
            let q: Vec<f64> = current
                .iter()
                .zip(bounds)
                .map(|(&c, &(lo, hi))| (c + rng.random_range(-radius..=radius)).clamp(lo, hi))
                .collect();
            cands.push((sq_dist(&q, &current), q));
        }
        // Least motion first; validity and the path test only for the candidates reached.
        cands.sort_by(|a, b| a.0.total_cmp(&b.0));
        let resolution = scene.edge_resolution();
        let mut tries = 0;
        for (_, q) in cands {
            if tries >= self.options.retreat_tries {
                break;
            }
            if !scene.is_valid_index(k, &q)
                || !scene.path_clear_of_robot(r, path, k, &q, resolution)
            {
                continue;
            }
            tries += 1;
            let sol = plan_ignoring(self.scene, k, &current, Goal::State(q), &[], self.config)?;
            if let PlanOutcome::Exact(p) = sol.outcome {
                return Ok(Some(p));
            }
        }
        Ok(None)
    }
}

/// Plans the motions `moves` one after another, prioritised (see the module docs): each arm
/// plans alone with the others as obstacles at their current configurations, idle arms in the
/// way get retreat motions first. The scene's configurations follow the plan: after the call
/// every arm stands where the returned motions leave it. The scene must not be shared (the
/// planners' references are dropped after each solve, so the call can move the arms).
///
/// Each motion's planner uses `config`; with a planner that stops at its first solution
/// (RRTConnect) and no wall-clock-dependent termination, the same seeds give the same result.
///
/// Errors: bad input (unknown robot, wrong joint count, non-finite values) before anything is
/// planned, a shared scene, planner configuration errors. A motion that cannot be planned is
/// an outcome ([`SequenceOutcome::failure`]); the motions before it stay planned.
pub fn plan_prioritised(
    scene: &mut Arc<Scene>,
    moves: &[Move],
    options: &PrioritisedOptions,
    config: &PlannerConfig,
) -> Result<SequenceOutcome, SceneError> {
    scene_mut(scene)?;
    if !(options.first_attempt > 0.0 && options.first_attempt <= 1.0) {
        return Err(SceneError::InvalidArgument(format!(
            "first_attempt must be in (0, 1], not {}",
            options.first_attempt
        )));
    }
    for mv in moves {
        let dof = scene.dof(&mv.robot)?;
        match &mv.target {
            Target::Joints(q) => {
                // The scene's own check names the robot and the bad value.
                scene.is_valid(&mv.robot, q)?;
                debug_assert_eq!(q.len(), dof);
            }
            Target::Pose(p) => crate::scene::check_pose("tool pose", p)?,
        }
    }
    let mut state = Prioritised {
        scene,
        options,
        config,
        motions: Vec::new(),
    };
    for (i, mv) in moves.iter().enumerate() {
        if let Some(failure) = state.plan_move(i, mv)? {
            return Ok(SequenceOutcome {
                motions: state.motions,
                failure: Some(failure),
            });
        }
    }
    Ok(SequenceOutcome {
        motions: state.motions,
        failure: None,
    })
}

/// A motion of a sequence that fails the re-check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SequenceViolation {
    /// Index of the motion in the sequence.
    pub motion: usize,
    /// Index of its first invalid edge (`usize::MAX`: its first state is invalid, or does not
    /// continue from where the arm stood).
    pub edge: usize,
}

/// Re-checks a sequence of motions executed one after another (each arm moving alone, the
/// others standing): the scene starts at the configurations before the first motion, every
/// path must begin where its arm stands and be valid at `resolution_rad` (finer than the
/// planner's, to audit it). The scene is left where the checked motions end.
pub fn check_sequence(
    scene: &mut Scene,
    motions: &[PlannedMotion],
    resolution_rad: f64,
) -> Result<Option<SequenceViolation>, SceneError> {
    for (m, motion) in motions.iter().enumerate() {
        let first = motion.path.state(0);
        let at = scene.configuration(&motion.robot)?;
        if sq_dist(first, at) > 1e-18 || !scene.is_valid(&motion.robot, first)? {
            return Ok(Some(SequenceViolation {
                motion: m,
                edge: usize::MAX,
            }));
        }
        let states: Vec<&[f64]> = motion.path.states().collect();
        for (e, w) in states.windows(2).enumerate() {
            if scene.check_motion(&motion.robot, w[0], w[1], resolution_rad)? != MotionCheck::Valid
            {
                return Ok(Some(SequenceViolation { motion: m, edge: e }));
            }
        }
        let end = motion.path.state(motion.path.len() - 1).to_vec();
        scene.set_configuration(&motion.robot, &end)?;
    }
    Ok(None)
}

/// A centralised plan: one path in the composite space of `robots` (their joint vectors
/// concatenated in this order), all arms moving at once.
#[derive(Debug, Clone, PartialEq)]
pub struct CentralisedPlan {
    /// The arms, in the order of the composite vector.
    pub robots: Vec<String>,
    /// Each arm's number of joints.
    pub dofs: Vec<usize>,
    /// The solve over the composite space.
    pub solution: Solution,
}

impl CentralisedPlan {
    /// The exact composite path split into one path per arm (same number of states), if the
    /// solve found one.
    pub fn split(&self) -> Option<Vec<Path>> {
        let path = self.solution.outcome.exact_path()?;
        let mut out = Vec::new();
        let mut at = 0;
        for &n in &self.dofs {
            let data: Vec<f64> = path.states().flat_map(|q| q[at..at + n].to_vec()).collect();
            out.push(Path::from_flat(n, data)?);
            at += n;
        }
        Some(out)
    }
}

/// Plans `robots` together from their current configurations to the joint goals `goals`
/// (one per robot) in one OMPL problem over their composite space, OMPL's `CompoundStateSpace`
/// of one real-vector space per arm (see the module docs): the
/// baseline the prioritised planner is compared with. Validity is
/// [`Scene::is_valid_together`]; edges are checked whole in one call into Rust
/// ([`Scene::check_motion_together`] at [`Scene::edge_resolution`]). With an
/// [`Scene::edge_tolerance`] every edge of the returned path is proven free
/// ([`Scene::check_motion_together_certified`]); a path that is not is planned again with the
/// next seed (up to four attempts within the time limit), else the outcome is
/// [`PlanOutcome::Timeout`].
pub fn plan_centralised(
    scene: &Arc<Scene>,
    robots: &[&str],
    goals: &[Vec<f64>],
    config: &PlannerConfig,
) -> Result<CentralisedPlan, SceneError> {
    let idx = scene.group_indices(robots)?;
    if goals.len() != robots.len() {
        return Err(SceneError::InvalidArgument(format!(
            "{} robots but {} goals",
            robots.len(),
            goals.len()
        )));
    }
    let mut start = Vec::new();
    let mut goal = Vec::new();
    let mut dofs = Vec::new();
    for ((&r, id), g) in idx.iter().zip(robots).zip(goals) {
        let q = scene.configuration_index(r);
        // The scene's check names the robot and what is wrong with the goal.
        scene.is_valid(id, g)?;
        start.extend_from_slice(q);
        goal.extend_from_slice(g);
        dofs.push(q.len());
    }
    // With an edge tolerance the composite path must be proven free, as single-arm and
    // prioritised paths are: one that is not is planned again with the next seed, up to four
    // times within the time limit.
    let began = std::time::Instant::now();
    let attempts = if scene.edge_tolerance().is_some() {
        crate::scene::CERTIFY_ATTEMPTS
    } else {
        1
    };
    let mut solution = None;
    for attempt in 0..attempts {
        let Some(cfg) = crate::scene::attempt_config(config, attempt, began) else {
            break;
        };
        let mut planner = centralised_planner(scene, robots, &cfg)?;
        planner.set_start(&start)?;
        planner.set_goal(Goal::State(goal.clone()))?;
        let mut s = planner.solve()?;
        let certified = match (scene.edge_tolerance(), s.outcome.exact_path()) {
            (Some(tol), Some(path)) => path
                .states()
                .zip(path.states().skip(1))
                .all(|(a, b)| scene.group_certified_flat(&idx, a, b, tol) == MotionCheck::Valid),
            _ => true,
        };
        if certified {
            solution = Some(s);
            break;
        }
        tracing::debug!(
            attempt,
            "composite path failed certification; planning again"
        );
        s.outcome = PlanOutcome::Timeout;
        solution = Some(s);
    }
    Ok(CentralisedPlan {
        robots: robots.iter().map(|s| (*s).to_owned()).collect(),
        dofs,
        solution: solution.expect("at least one attempt"),
    })
}

/// The planner [`plan_centralised`] solves with, before its start and goal are set: `config`'s
/// planner over OMPL's `CompoundStateSpace` of `robots` (one real-vector part per arm, with
/// its joint bounds, in this order; [`Planner::parts`] gives their joint counts), validity
/// [`Scene::is_valid_together`] with the other robots where they stand, whole edges checked
/// in one call at [`Scene::edge_resolution`].
pub fn centralised_planner(
    scene: &Arc<Scene>,
    robots: &[&str],
    config: &PlannerConfig,
) -> Result<Planner, SceneError> {
    let idx = scene.group_indices(robots)?;
    let parts = robots
        .iter()
        .map(|id| scene.joint_bounds(id))
        .collect::<Result<Vec<_>, _>>()?;
    let mut planner = Planner::new_compound(&parts, config)?;
    let resolution = scene.edge_resolution();
    let (s, ix) = (Arc::clone(scene), idx.clone());
    planner.set_state_validity(move |q| s.group_valid_flat(&ix, q));
    let (s, ix) = (Arc::clone(scene), idx);
    planner.set_motion_validator(move |a, b| {
        check_edge(a, b, resolution, |q| s.group_valid_flat(&ix, q))
    });
    Ok(planner)
}

/// How a multi-arm query was solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// [`plan_prioritised`]: one arm after another, retreats as needed.
    Prioritised,
    /// [`plan_centralised`]: all arms in one composite space.
    Centralised,
}

/// One mode's results over the queries of [`compare_modes`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeReport {
    /// Number of arms.
    pub arms: usize,
    /// The mode.
    pub mode: Mode,
    /// Number of queries.
    pub queries: usize,
    /// Fraction of the queries solved, in [0, 1].
    pub success_rate: f64,
    /// Median wall-clock time per query in milliseconds, over all queries (a failed query
    /// counts the time it took, at least the time limit).
    pub median_ms: f64,
}

/// Where [`random_queries`] puts the arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum QuerySpace {
    /// Anywhere in the joint space (uniform joint vectors).
    Anywhere,
    /// In the arms' shared workspace (default): each arm's tool (its chain's tip) within
    /// `0.6 R` horizontally of the centroid of the arms' bases, `R` being the bases' mean
    /// horizontal distance from it (0.5 m if there is one arm), and between the bases' mean
    /// height and 0.6 m above it — the region over a table the arms share, where they pick and
    /// place and get in each other's way.
    #[default]
    Shared,
    /// The arms exchange places: starts as [`QuerySpace::Shared`], and each arm's goal puts its
    /// tool where the next arm's tool starts (arm `i` to arm `i + 1`'s, the last to the
    /// first's), found by position-only IK — the relay pattern, in which the straight line
    /// between start and goal runs the arms through each other.
    Exchange,
}

/// `queries` seeded random queries for `robots`: a start and a goal joint vector per arm,
/// all arms valid together at the start and at the goal (in the scene as it stands, the
/// other robots at their current configurations), sampled in `space` (rejection sampling of
/// uniform joint vectors, arm by arm). The same seed gives the same queries.
#[allow(clippy::type_complexity)]
pub fn random_queries(
    scene: &Scene,
    robots: &[&str],
    queries: usize,
    seed: u64,
    space: QuerySpace,
) -> Result<Vec<(Vec<Vec<f64>>, Vec<Vec<f64>>)>, SceneError> {
    let idx = scene.group_indices(robots)?;
    let bases: Vec<nalgebra::Vector3<f64>> = idx
        .iter()
        .map(|&r| scene.base_pose_index(r).translation.vector)
        .collect();
    let centre = bases.iter().sum::<nalgebra::Vector3<f64>>() / bases.len() as f64;
    let horizontal = |v: nalgebra::Vector3<f64>| (v.x * v.x + v.y * v.y).sqrt();
    let mean_r = bases.iter().map(|b| horizontal(b - centre)).sum::<f64>() / bases.len() as f64;
    let radius = 0.6 * if bases.len() > 1 { mean_r } else { 0.5 };
    let in_space = |r: usize, q: &[f64]| match space {
        QuerySpace::Anywhere => true,
        QuerySpace::Shared | QuerySpace::Exchange => {
            let d = scene.tip_position_index(r, q) - centre;
            horizontal(d) <= radius && (0.0..=0.6).contains(&d.z)
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let sample = |rng: &mut ChaCha8Rng| -> Option<Vec<Vec<f64>>> {
        'restart: for _ in 0..100 {
            let mut qs: Vec<Vec<f64>> = Vec::with_capacity(idx.len());
            for &r in &idx {
                let found = (0..20_000).find_map(|_| {
                    let q: Vec<f64> = scene
                        .bounds_index(r)
                        .iter()
                        .map(|&(lo, hi)| rng.random_range(lo..=hi))
                        .collect();
                    if !in_space(r, &q) {
                        return None;
                    }
                    let mut moving: Vec<(usize, &[f64])> = idx
                        .iter()
                        .copied()
                        .zip(qs.iter().map(Vec::as_slice))
                        .collect();
                    moving.push((r, &q));
                    scene.group_valid(&moving, &[]).then_some(q.clone())
                });
                match found {
                    Some(q) => qs.push(q),
                    None => continue 'restart,
                }
            }
            return Some(qs);
        }
        None
    };
    // Exchange goals: arm i's tool to arm i+1's start tool position, by IK from seeded
    // random joint vectors, each goal valid together with the goals before it.
    let exchange = |rng: &mut ChaCha8Rng,
                    start: &[Vec<f64>]|
     -> Result<Option<Vec<Vec<f64>>>, SceneError> {
        let n = idx.len();
        let mut goals: Vec<Vec<f64>> = Vec::with_capacity(n);
        for (i, &r) in idx.iter().enumerate() {
            let p = scene.tip_position_index(idx[(i + 1) % n], &start[(i + 1) % n]);
            let local = scene.base_pose_index(r).inverse() * Isometry3::translation(p.x, p.y, p.z);
            let chain = scene.chain(scene.robot_id(r))?;
            let mut found = None;
            for _ in 0..20 {
                let options = kinematics::RobustIkOptions {
                    timeout: None,
                    max_attempts: 20,
                    strategy: kinematics::IkStrategy::Optimisation,
                    position_only: true,
                    rng_seed: rng.random(),
                    ..kinematics::RobustIkOptions::default()
                };
                let seed = chain.random_joint_vector(rng);
                let Ok(q) = chain.ik_robust(&local, &seed, &options) else {
                    continue;
                };
                let mut moving: Vec<(usize, &[f64])> = idx
                    .iter()
                    .copied()
                    .zip(goals.iter().map(Vec::as_slice))
                    .collect();
                moving.push((r, &q));
                if scene.group_valid(&moving, &[]) {
                    found = Some(q);
                    break;
                }
            }
            match found {
                Some(q) => goals.push(q),
                None => return Ok(None),
            }
        }
        Ok(Some(goals))
    };
    let mut out = Vec::with_capacity(queries);
    let fail = || {
        SceneError::InvalidArgument(format!(
            "no valid joint configuration of {} found in {space:?} by rejection sampling",
            robots.join(", ")
        ))
    };
    for _ in 0..queries {
        if space == QuerySpace::Exchange {
            let mut pair = None;
            for _ in 0..100 {
                let a = sample(&mut rng).ok_or_else(fail)?;
                if let Some(b) = exchange(&mut rng, &a)? {
                    pair = Some((a, b));
                    break;
                }
            }
            out.push(pair.ok_or_else(fail)?);
            continue;
        }
        let (Some(a), Some(b)) = (sample(&mut rng), sample(&mut rng)) else {
            return Err(fail());
        };
        out.push((a, b));
    }
    Ok(out)
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Centralised against prioritised planning on the same queries: [`random_queries`] in the
/// arms' shared workspace ([`QuerySpace::Shared`]) with `seed`, solved and re-checked as
/// [`compare_modes_on`] does. Returns one report per mode, prioritised first. The scene's
/// configurations are restored afterwards; it must not be shared.
pub fn compare_modes(
    scene: &mut Arc<Scene>,
    robots: &[&str],
    queries: usize,
    seed: u64,
    config: &PlannerConfig,
) -> Result<Vec<ModeReport>, SceneError> {
    compare_modes_in(scene, robots, queries, seed, QuerySpace::Shared, config)
}

/// [`compare_modes`] on queries drawn in `space`.
pub fn compare_modes_in(
    scene: &mut Arc<Scene>,
    robots: &[&str],
    queries: usize,
    seed: u64,
    space: QuerySpace,
    config: &PlannerConfig,
) -> Result<Vec<ModeReport>, SceneError> {
    scene_mut(scene)?;
    let qs = random_queries(scene, robots, queries, seed, space)?;
    compare_modes_on(scene, robots, &qs, config)
}

/// One multi-arm query: each arm's start joint vector, and each arm's goal.
pub type MultiQuery = (Vec<Vec<f64>>, Vec<Vec<f64>>);

/// Centralised against prioritised planning on the given queries (a query may repeat: each
/// runs with its own seed). Query `i` is solved by [`plan_prioritised`] (every arm to its
/// goal, in the order of `robots`, with [`PrioritisedOptions::default`]) and by
/// [`plan_centralised`], both with `config` and seed `config.seed + i` (its time limit per
/// solve: a prioritised query makes one or more solves, a centralised one exactly one). A
/// query counts as solved only when its plan also passes a re-check at a quarter of the
/// scene's edge resolution ([`check_sequence`] for the prioritised motions, all arms moving
/// at once along the composite path for the centralised one). Returns one report per mode,
/// prioritised first. The scene's configurations are restored afterwards; it must not be
/// shared. Starts and goals are checked first: each arm's must be valid, and all arms' starts
/// (and all goals) valid together.
pub fn compare_modes_on(
    scene: &mut Arc<Scene>,
    robots: &[&str],
    queries: &[MultiQuery],
    config: &PlannerConfig,
) -> Result<Vec<ModeReport>, SceneError> {
    scene_mut(scene)?;
    let idx = scene.group_indices(robots)?;
    for (i, (start, goal)) in queries.iter().enumerate() {
        for (what, qs) in [("start", start), ("goal", goal)] {
            if qs.len() != robots.len() {
                return Err(SceneError::InvalidArgument(format!(
                    "query {i}: {} robots but {} {what} joint vectors",
                    robots.len(),
                    qs.len()
                )));
            }
            let refs: Vec<&[f64]> = qs.iter().map(Vec::as_slice).collect();
            if !scene.is_valid_together(robots, &refs)? {
                return Err(SceneError::InvalidArgument(format!(
                    "query {i}: the {what}s of {} are not valid together",
                    robots.join(", ")
                )));
            }
        }
    }
    let saved: Vec<Vec<f64>> = idx
        .iter()
        .map(|&r| scene.configuration_index(r).to_vec())
        .collect();
    let set = |scene: &mut Arc<Scene>, qs: &[Vec<f64>]| -> Result<(), SceneError> {
        let s = scene_mut(scene)?;
        for (id, q) in robots.iter().zip(qs) {
            s.set_configuration(id, q)?;
        }
        Ok(())
    };
    let fine = scene.edge_resolution() / 4.0;
    let (mut pt, mut ct, mut ps, mut cs) = (Vec::new(), Vec::new(), 0usize, 0usize);
    let options = PrioritisedOptions::default();
    for (i, (start, goal)) in queries.iter().enumerate() {
        let mut config = config.clone();
        config.seed = config.seed.wrapping_add(i as u64);
        set(scene, start)?;
        let moves: Vec<Move> = robots
            .iter()
            .zip(goal)
            .map(|(id, g)| Move::joints(*id, g.clone()))
            .collect();
        let t = Instant::now();
        let out = plan_prioritised(scene, &moves, &options, &config)?;
        pt.push(t.elapsed().as_secs_f64() * 1e3);
        if out.is_complete() {
            set(scene, start)?;
            let s = scene_mut(scene)?;
            match check_sequence(s, &out.motions, fine)? {
                None => ps += 1,
                Some(v) => tracing::warn!(query = i, ?v, "prioritised plan fails the re-check"),
            }
        }

        set(scene, start)?;
        let t = Instant::now();
        let plan = plan_centralised(scene, robots, goal, &config)?;
        ct.push(t.elapsed().as_secs_f64() * 1e3);
        if let Some(path) = plan.solution.outcome.exact_path() {
            let mut ok = true;
            for (a, b) in path.states().zip(path.states().skip(1)) {
                if scene.check_motion_together(robots, a, b, fine)? != MotionCheck::Valid {
                    ok = false;
                    break;
                }
            }
            if ok {
                cs += 1;
            } else {
                tracing::warn!(query = i, "centralised path fails the re-check");
            }
        }
    }
    set(scene, &saved)?;
    let n = queries.len();
    let rate = |s: usize| if n == 0 { 0.0 } else { s as f64 / n as f64 };
    Ok(vec![
        ModeReport {
            arms: robots.len(),
            mode: Mode::Prioritised,
            queries: n,
            success_rate: rate(ps),
            median_ms: median(pt),
        },
        ModeReport {
            arms: robots.len(),
            mode: Mode::Centralised,
            queries: n,
            success_rate: rate(cs),
            median_ms: median(ct),
        },
    ])
}

/// The benchmark cell: `arms` (1 to 8) Pandas from `urdf` (tool `panda_hand_tcp`) named
/// `arm0`, `arm1`, ..., their bases on a circle around a shared round table, facing its
/// centre, neighbouring bases 1.0 m apart (circle radius `0.5 / sin(pi / arms)`: 0.5 m for 2
/// arms, 0.577 m for 3, 0.707 m for 4), so the workspaces (0.855 m reach) overlap over the
/// table. The table top is at z = 0 (the bases' height), 5 cm thick, its radius 0.2 m short of
/// the bases. Every arm stands at Franka's ready pose `[0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4]`; a
/// 1 cm safety margin.
pub fn panda_cell(urdf: impl AsRef<FsPath>, arms: usize) -> Result<Scene, SceneError> {
    if !(1..=8).contains(&arms) {
        return Err(SceneError::InvalidArgument(format!(
            "the Panda cell has 1 to 8 arms, not {arms}"
        )));
    }
    let radius = if arms == 1 {
        0.5
    } else {
        0.5 / (std::f64::consts::PI / arms as f64).sin()
    };
    let model = urdf_rs::read_file(urdf.as_ref()).map_err(|e| SceneError::UrdfFile {
        path: urdf.as_ref().to_path_buf(),
        message: e.to_string(),
    })?;
    let mut s = Scene::new();
    let ready = [
        0.0,
        -std::f64::consts::FRAC_PI_4,
        0.0,
        -3.0 * std::f64::consts::FRAC_PI_4,
        0.0,
        std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_4,
    ];
    for i in 0..arms {
        let a = std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / arms as f64;
        let base = Isometry3::from_parts(
            Translation3::new(radius * a.cos(), radius * a.sin(), 0.0),
            // Facing the centre: the base's x axis points from the base to the origin.
            UnitQuaternion::from_euler_angles(0.0, 0.0, a + std::f64::consts::PI),
        );
        let id = format!("arm{i}");
        s.add_robot_from_model(&id, &model, "panda_link0", "panda_hand_tcp", base)?;
        s.set_configuration(&id, &ready)?;
    }
    s.add_obstacle(
        "table",
        Geometry::Cylinder {
            radius: radius - 0.2,
            length: 0.05,
        },
        Isometry3::translation(0.0, 0.0, -0.025),
    )?;
    s.set_safety_margin(0.01)?;
    Ok(s)
}
