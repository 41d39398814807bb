//! Motion planning through the system OMPL, with planners chosen and tuned by configuration.
//!
//! - [`Planner`]: OMPL geometric planning in a `RealVectorStateSpace` with per-joint bounds; the
//!   state validity test and (optionally) a whole-edge motion validator are Rust closures.
//! - [`PlannerConfig`]: the planner by OMPL's class name, tuned by OMPL's parameter names, with
//!   the time limit, termination conditions, objective, simplification and seed.
//! - [`PlanOutcome`]: OMPL's exact status; an approximate solution is never a success.
//! - [`scene`]: the planning scene on parry3d-f64: an immutable, shared [`scene::World`]
//!   (robots from URDF, obstacles, objects and grasps, allowed-collision matrix) seen in a
//!   small [`scene::State`] value, and [`scene::plan_joint_motion`], single-arm queries
//!   through it.
//! - [`scene::plan_pose_motion`]: a tool-pose goal through IK, several collision-free IK
//!   solutions tried as goals at once.
//! - [`multi`]: several arms — prioritised planning with retreats of arms in the way, a
//!   centralised planner over the composite space as the baseline, and their comparison.
//! - `AStarGrid` ([`astar`]): a deterministic, resolution-complete A* over a joint lattice,
//!   chosen by the same configuration (`name = "AStarGrid"`, params `step`, `connectivity`, ...)
//!   through the same [`Planner`].
//! - [`timing`]: time parametrisation of a path from velocity and acceleration limits
//!   (synchronised rest-to-rest trapezoids per segment, the thesis's Δ) into `[{t, q}]`.
//! - [`planner_names`], [`describe_planner`]: what OMPL offers, read from OMPL at run time, and
//!   `AStarGrid`.
//!
//! The same seed gives the same path, bit for bit: every random number generator a problem's
//! planner, samplers, projections and simplifier use is seeded from [`PlannerConfig::seed`].
//! This holds when termination does not depend on the wall clock (planners that stop at their
//! first solution, [`Termination::exact_solution`], [`Termination::max_iterations`]); an anytime
//! planner cut off by a time limit returns whatever it had at that instant. Planners that run
//! threads of their own are the other exception: `pRRT`, `pSBL`, `CForest` and
//! `AnytimePathShortening` plan in parallel; `PRM`, `PRMstar`, `SPARS` and `SPARStwo` grow their
//! roadmap while a second thread searches it.

pub mod astar;
mod bounds;
mod config;
mod error;
mod ffi;
mod goal;
pub mod multi;
mod outcome;
mod param;
mod planner;
mod planning;
mod registry;
pub mod scene;
pub mod timing;

pub use bounds::JointBounds;
pub use config::{CostConvergence, Objective, ParamValue, PlannerConfig, Termination};
pub use error::{MotionError, ShimStatus};
pub use ffi::{LastValid, MotionCheck};
pub use goal::{Goal, GoalDistance};
pub use outcome::{Certification, Path, PlanOutcome, REPAIR_SOLVES, Solution, SolveStats};
pub use planner::Planner;
pub use registry::{
    ParamInfo, PlannerInfo, describe_all, describe_planner, ompl_version, planner_names,
    unsupported_planners,
};

/// The README's example, compiled and run as a doc test.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
