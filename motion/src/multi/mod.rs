//! Multi-arm motion planning: prioritised (one arm at a time, the others as obstacles, with
//! retreats when an idle arm is in the way) and centralised (one problem over the composite
//! configuration space of the arms). The benchmark comparing the two is in the
//! `motion-bench` crate.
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
//! `RealVectorStateSpace` per arm, each with its joint bounds ([`crate::Planner::new_compound`]). A
//! state is valid when all arms posed together are ([`crate::scene::Scene::is_valid_together`]), an edge
//! when every state along it at the scene's edge resolution is, all arms moving at once.
//! Sampling is uniform in the product of the arms' boxes, interpolation component-wise
//! linear, and the metric OMPL's compound one: the sum of the arms' joint-space Euclidean
//! distances (which also scales `range` and the goal threshold).
//!
//! # Comparing the two
//!
//! The `motion-bench` crate (benchmark support, outside this library's API) solves seeded
//! random or given queries both ways, each re-checked finely, and reports success rates and
//! median times per mode.
mod centralised;
mod prioritised;

pub use centralised::{CentralisedPlan, centralised_planner, plan_centralised};
pub use prioritised::{
    MotionKind, Move, PlannedMotion, PrioritisedOptions, SequenceFailure, SequenceOutcome,
    SequenceViolation, Target, check_sequence, plan_prioritised,
};
