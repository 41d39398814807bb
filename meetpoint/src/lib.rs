//! Meet points: the poses where one arm hands an object to the next.
//!
//! - [`guess`]: the analytic first guess — the lens where two reach spheres ([`Lens`]) or
//!   circles ([`Lens2`]) cut each other, its candidates ([`Candidate`]) and a [`Support`]
//!   surface; typed [`GuessError`]s for disjoint and nested spheres.
//! - [`Relation`]: where both tools are relative to the object (grasps: the tool pose in the
//!   object's frame; tool z = approach axis, y = closing direction); [`Relation::facing`] for
//!   an object with one grasp.
//! - [`Arm`] (a [`kinematics::Kinematics`] chain, its base pose, tool offset, reach sphere and
//!   optional reachability map) and [`HandoverProblem`] (two arms, the relation, support,
//!   keep-out boxes [`Aabb`], and the caller's [`Clearance`] check).
//! - [`solve`] and [`k_best`]: IK seeds at each candidate, refined by SLSQP over both arms'
//!   joints ([`SolverKind`]), every result verified by FK, limits, support, keep-out,
//!   manipulability and clearance ([`MeetPoint`]); when nothing is found, an [`Outcome`] with
//!   an [`Explanation`] — not an error. Options in [`MeetpointOptions`].
//! - [`bench`](mod@bench): the benchmark of `relay bench meetpoint` — random arm pairs,
//!   [`solve`] against the sampling baseline, a dense ground truth.
#![forbid(unsafe_code)]
#![doc = ""]
#![doc = include_str!("../README.md")]

mod arm;
pub mod bench;
mod error;
mod feasibility;
pub mod guess;
mod objective;
mod options;
mod problem;
mod relation;
mod search;
mod solver;

pub use arm::{ApproachPrior, Arm};
pub use error::{GuessError, MeetpointError};
pub use feasibility::MeetPoint;
pub use guess::{Candidate, CandidateKind, Lens, Lens2, Sphere, Support};
pub use objective::manipulability;
pub use options::{MeetpointOptions, SolverKind, Weights};
pub use problem::{Aabb, Clearance, CollisionCheck, HandoverProblem, HandoverState};
pub use relation::Relation;
pub use search::{Explanation, Outcome, analytic_candidates, k_best, solve};
