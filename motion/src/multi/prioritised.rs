//! Prioritised planning ([`plan_prioritised`]): a list of primitive motions `(arm, target)`
//! planned in order, one arm at a time, the others obstacles where the state puts them, idle
//! arms in the way given retreats; and [`check_sequence`], which re-checks such a sequence.
use std::sync::Arc;

use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::planning::{Movers, solve};
use crate::scene::{Body, PoseGoalOptions, Scene, SceneError, State, ik_goals, walk_edge};
use crate::{Goal, LastValid, MotionCheck, Path, PlanOutcome, PlannerConfig, Solution};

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

/// What [`plan_prioritised`] found: the motions planned, in execution order, the reason it
/// stopped if it did not plan them all, and the state where the planned motions leave the
/// world.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceOutcome {
    /// The motions in execution order (requested ones and inserted retreats).
    pub motions: Vec<PlannedMotion>,
    /// `None` when every requested motion was planned.
    pub failure: Option<SequenceFailure>,
    /// The state after the planned motions: every arm where its last motion ends.
    pub end: State,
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
    let movers = if ignored.is_empty() && scene.world().edge_tolerance().is_some() {
        Movers::one(r)
    } else {
        Movers::group(vec![r], ignored.to_vec())
    };
    solve(scene, &movers, start, goal, config)
}

/// Whether `path` of robot `r` is valid in the scene as it stands, at its edge resolution.
fn path_valid(scene: &Scene, r: usize, path: &Path) -> bool {
    let res = scene.world().edge_resolution();
    let ok = |q: &[f64]| scene.group_valid(&[(r, q)], &[]);
    ok(path.state(0))
        && path
            .states()
            .zip(path.states().skip(1))
            .all(|(a, b)| walk_edge(a, b, res, LastValid::Wanted, ok) == MotionCheck::Valid)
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

/// The sequence planner's state for one call: `scene` is the world where the motions
/// planned so far leave it (a new scene after each motion; planners keep the old ones).
struct Prioritised<'a> {
    scene: Arc<Scene>,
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
        self.set(&[(r, end)])?;
        self.motions.push(PlannedMotion {
            robot: id,
            kind,
            request,
            path,
        });
        Ok(())
    }

    /// Moves robots to configurations: the next scene.
    fn set(&mut self, moves: &[(usize, Vec<f64>)]) -> Result<(), SceneError> {
        let mut next = Scene::clone(&self.scene);
        for (k, q) in moves {
            let id = next.robot_id(*k).to_owned();
            next.set_configuration(&id, q)?;
        }
        self.scene = Arc::new(next);
        Ok(())
    }

    /// The goal states of a move, each valid with every other robot left out.
    fn goals(
        &self,
        i: usize,
        r: usize,
        target: &Target,
    ) -> Result<Result<Vec<Vec<f64>>, SequenceFailure>, SceneError> {
        let scene = &*self.scene;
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
                &self.scene,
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
        let scene = Arc::clone(&self.scene);
        let mut candidates: Vec<Vec<usize>> = Vec::new();
        if free.is_empty() {
            let mut by_goal = Vec::new();
            for g in &goals {
                by_goal.push(robots_hit(&scene, r, g)?);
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
                &self.scene,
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
        let scene = Arc::clone(&self.scene);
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
            if self.scene.path_clear_of_robot(
                r,
                &path,
                k,
                &qk,
                self.scene.world().edge_resolution(),
            ) {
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
            if path_valid(&self.scene, r, &path) {
                self.push(r, MotionKind::Motion, i, path)?;
                return Ok(true);
            }
            // Cannot happen when the retreats are clear of the path; re-plan to be safe.
            let goal = Goal::State(path.state(path.len() - 1).to_vec());
            let sol = plan_ignoring(&self.scene, r, start, goal, &[], self.config)?;
            if let PlanOutcome::Exact(p) = sol.outcome {
                self.push(r, MotionKind::Motion, i, p)?;
                return Ok(true);
            }
        }
        // Undo: the arms go back where they were, their retreats are dropped.
        self.motions.truncate(mark);
        self.set(&saved)?;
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
        let scene = &*self.scene;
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
        let resolution = scene.world().edge_resolution();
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
            let sol = plan_ignoring(&self.scene, k, &current, Goal::State(q), &[], self.config)?;
            if let PlanOutcome::Exact(p) = sol.outcome {
                return Ok(Some(p));
            }
        }
        Ok(None)
    }
}

/// Plans the motions `moves` one after another, prioritised (see the module docs), from the
/// scene's state: each arm plans alone with the others as obstacles where they stand, idle
/// arms in the way get retreat motions first. The scene is not changed; the outcome's
/// [`SequenceOutcome::end`] is the state where the planned motions leave the world.
///
/// Each motion's planner uses `config`; with a planner that stops at its first solution
/// (RRTConnect) and no wall-clock-dependent termination, the same seeds give the same result.
///
/// Errors: bad input (unknown robot, wrong joint count, non-finite values) before anything is
/// planned, planner configuration errors. A motion that cannot be planned is
/// an outcome ([`SequenceOutcome::failure`]); the motions before it stay planned.
pub fn plan_prioritised(
    scene: &Scene,
    moves: &[Move],
    options: &PrioritisedOptions,
    config: &PlannerConfig,
) -> Result<SequenceOutcome, SceneError> {
    if !(options.first_attempt > 0.0 && options.first_attempt <= 1.0) {
        return Err(SceneError::InvalidArgument(format!(
            "first_attempt must be in (0, 1], not {}",
            options.first_attempt
        )));
    }
    for mv in moves {
        let dof = scene.world().dof(&mv.robot)?;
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
        scene: Arc::new(scene.clone()),
        options,
        config,
        motions: Vec::new(),
    };
    for (i, mv) in moves.iter().enumerate() {
        if let Some(failure) = state.plan_move(i, mv)? {
            return Ok(SequenceOutcome {
                motions: state.motions,
                failure: Some(failure),
                end: state.scene.state().clone(),
            });
        }
    }
    Ok(SequenceOutcome {
        motions: state.motions,
        failure: None,
        end: state.scene.state().clone(),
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
