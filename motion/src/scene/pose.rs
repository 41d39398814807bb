//! Tool-pose goals: several distinct collision-free IK solutions of a world-frame tool pose,
//! tried as goals at once.
//!
//! The pose is given in the world frame; the robot's base pose is taken out before the IK
//! (`base_pose⁻¹ · target`), and the chain's tip link is the tool. IK runs through
//! [`kinematics::Chain::ik_robust`], deterministically by default (one solver on the calling
//! thread, no wall-clock budget, seeded restarts), so the same options give the same goals.
//!
//! "Out of reach" and "reachable, but every IK solution collides" are different answers
//! ([`PoseOutcome::Unreachable`], [`PoseOutcome::GoalsInCollision`]): the first asks for
//! another pose, the second for a clearer scene (or another grasp).
use std::f64::consts::PI;
use std::sync::Arc;

use kinematics::{IkStrategy, JointType, KinematicsError, RobustIkOptions};
use nalgebra::Isometry3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::error::{SceneError, check_joint_vector};
use super::{Body, Scene, check_pose};
use crate::{Goal, PlannerConfig, Solution};

/// Options of tool-pose goals ([`pose_goals`], [`plan_pose_motion`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PoseGoalOptions {
    /// The IK settings of each call. (default: [`IkStrategy::Optimisation`], no wall-clock
    /// budget, 200 attempts, seed 0, the tolerances of [`RobustIkOptions::default`])
    pub ik: RobustIkOptions,
    /// Only the tool's position matters, not its orientation (overrides
    /// `ik.position_only`). (default: false)
    pub position_only: bool,
    /// How many distinct collision-free IK solutions to gather as goals. (default: 4)
    pub solutions: usize,
    /// At most this many IK calls, each with its own restart seed (`ik.rng_seed + i`); the
    /// first starts from the start state, later ones from seeded random joint vectors. If the
    /// first call finds no solution in `ik.max_attempts` attempts the pose counts as
    /// unreachable. (default: 12)
    pub ik_calls: usize,
    /// Two solutions whose joints all differ by less than this (radians) count as one.
    /// (default: 0.1)
    pub min_separation: f64,
}

impl Default for PoseGoalOptions {
    fn default() -> Self {
        PoseGoalOptions {
            ik: RobustIkOptions {
                timeout: None,
                max_attempts: 200,
                strategy: IkStrategy::Optimisation,
                ..RobustIkOptions::default()
            },
            position_only: false,
            solutions: 4,
            ik_calls: 12,
            min_separation: 0.1,
        }
    }
}

/// An IK solution that collides, with what it collides with.
#[derive(Debug, Clone, PartialEq)]
pub struct CollidingGoal {
    /// The joint vector.
    pub q: Vec<f64>,
    /// The colliding pairs ([`Scene::colliding_pairs`]); empty if it only violates a limit.
    pub pairs: Vec<(Body, Body)>,
}

/// The IK solutions of one tool pose, sorted into free and colliding ones.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseGoals {
    /// Distinct collision-free solutions, nearest to the start first.
    pub valid: Vec<Vec<f64>>,
    /// Distinct solutions that collide in the scene.
    pub colliding: Vec<CollidingGoal>,
    /// IK calls made.
    pub ik_calls: usize,
}

/// A planned motion to a tool pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PosePlan {
    /// The collision-free IK solutions given to the planner as goals (`Goal::States`).
    pub goals: Vec<Vec<f64>>,
    /// The solve: its outcome may still be a timeout or an approximate path.
    pub solution: Solution,
}

/// What [`plan_pose_motion`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum PoseOutcome {
    /// At least one collision-free IK solution: the planner ran towards all of them.
    Planned(PosePlan),
    /// No IK solution at all within the attempts: the pose is out of the arm's reach (or
    /// needs more attempts).
    Unreachable {
        /// IK calls made.
        ik_calls: usize,
    },
    /// The pose is reachable, but every IK solution found collides.
    GoalsInCollision {
        /// The solutions and what each collides with.
        goals: Vec<CollidingGoal>,
    },
}

impl PoseOutcome {
    /// The exact path, if the planner found one.
    pub fn exact_path(&self) -> Option<&crate::Path> {
        match self {
            PoseOutcome::Planned(p) => p.solution.outcome.exact_path(),
            _ => None,
        }
    }
}

/// Distinct IK solutions of the world-frame tool pose `target` for robot `robot` (see
/// [`PoseGoalOptions`]), split into the collision-free ones (in the scene, the other robots at
/// their current configurations) and the colliding ones. `start` seeds the first IK call.
pub fn pose_goals(
    scene: &Scene,
    robot: &str,
    start: &[f64],
    target: &Isometry3<f64>,
    options: &PoseGoalOptions,
) -> Result<PoseGoals, SceneError> {
    let r = scene.robot_index(robot)?;
    ik_goals(scene, r, start, target, options, |q| {
        scene.is_valid_index(r, q)
    })
}

/// [`pose_goals`] with the validity test `keep` (the prioritised planner leaves robots out).
pub(crate) fn ik_goals(
    scene: &Scene,
    r: usize,
    start: &[f64],
    target: &Isometry3<f64>,
    options: &PoseGoalOptions,
    keep: impl Fn(&[f64]) -> bool,
) -> Result<PoseGoals, SceneError> {
    let id = scene.robot_id(r).to_owned();
    check_joint_vector(&id, "start", start, scene.dof_index(r))?;
    check_pose("tool pose", target)?;
    if !(options.min_separation.is_finite() && options.min_separation >= 0.0) {
        return Err(SceneError::InvalidArgument(format!(
            "min_separation must be finite and >= 0, not {}",
            options.min_separation
        )));
    }
    let chain = &scene.world.robots[r].chain;
    let local = scene.base_pose_index(r).inverse() * target;
    let mut ik = options.ik.clone();
    ik.position_only = options.position_only;
    let kin = |source| SceneError::Kinematics {
        robot: id.clone(),
        source,
    };
    let mut found: Vec<Vec<f64>> = Vec::new();
    let mut out = PoseGoals {
        valid: Vec::new(),
        colliding: Vec::new(),
        ik_calls: 0,
    };
    for call in 0..options.ik_calls {
        if out.valid.len() >= options.solutions {
            break;
        }
        ik.rng_seed = options.ik.rng_seed.wrapping_add(call as u64);
        let seed = if call == 0 {
            start.to_vec()
        } else {
            let mut rng = ChaCha8Rng::seed_from_u64(ik.rng_seed);
            rng.set_stream(7);
            chain.random_joint_vector(&mut rng)
        };
        out.ik_calls += 1;
        let mut q = match chain.ik_robust(&local, &seed, &ik) {
            Ok(q) => q,
            Err(KinematicsError::NoIkSolution { .. }) if call == 0 => break,
            Err(KinematicsError::NoIkSolution { .. }) => continue,
            Err(e) => return Err(kin(e)),
        };
        for (v, t) in q.iter_mut().zip(chain.joint_types()) {
            if *t == JointType::Continuous {
                *v = (*v + PI).rem_euclid(2.0 * PI) - PI;
            }
        }
        let distinct = found.iter().all(|f| {
            f.iter()
                .zip(&q)
                .any(|(a, b)| (a - b).abs() >= options.min_separation)
        });
        if !distinct {
            continue;
        }
        found.push(q.clone());
        if keep(&q) {
            out.valid.push(q);
        } else {
            let pairs = scene.colliding_pairs(&id, &q)?;
            out.colliding.push(CollidingGoal { q, pairs });
        }
    }
    let dist = |q: &Vec<f64>| -> f64 { q.iter().zip(start).map(|(a, b)| (a - b).powi(2)).sum() };
    out.valid.sort_by(|a, b| dist(a).total_cmp(&dist(b)));
    Ok(out)
}

/// Plans robot `robot` from `start` to the world-frame tool pose `target` (the chain's tip
/// link is the tool): distinct collision-free IK solutions ([`pose_goals`]) are given to the
/// planner together as [`Goal::States`], so it reaches whichever is easiest. The scene is the
/// validity and whole-edge motion checker, as in [`super::plan_joint_motion`].
///
/// Outcomes, not errors: [`PoseOutcome::Unreachable`] when IK finds no solution,
/// [`PoseOutcome::GoalsInCollision`] when every solution collides, and a planner outcome
/// (exact, timeout, ...) otherwise. Errors are bad input and configuration errors.
pub fn plan_pose_motion(
    scene: &Arc<Scene>,
    robot: &str,
    start: &[f64],
    target: &Isometry3<f64>,
    options: &PoseGoalOptions,
    config: &PlannerConfig,
) -> Result<PoseOutcome, SceneError> {
    let r = scene.robot_index(robot)?;
    let goals = pose_goals(scene, robot, start, target, options)?;
    if goals.valid.is_empty() {
        return Ok(if goals.colliding.is_empty() {
            PoseOutcome::Unreachable {
                ik_calls: goals.ik_calls,
            }
        } else {
            PoseOutcome::GoalsInCollision {
                goals: goals.colliding,
            }
        });
    }
    let movers = crate::planning::Movers::one(r);
    let solution = crate::planning::solve(
        scene,
        &movers,
        start,
        Goal::States(goals.valid.clone()),
        config,
    )?;
    Ok(PoseOutcome::Planned(PosePlan {
        goals: goals.valid,
        solution,
    }))
}
