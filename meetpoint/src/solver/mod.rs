//! Refinement strategies (one file per strategy), selected by [`SolverKind`].

mod ik_only;
mod slsqp;

use nalgebra::Point3;

use crate::options::{MeetpointOptions, SolverKind};
use crate::problem::HandoverProblem;

/// Joint vectors `[q_giver; q_taker]` worth verifying that the strategy makes from a seed
/// (the seed satisfies the relation; the strategy may improve it), keeping the object at
/// least the minimum separation away from the points in `avoid` (meet points already found).
pub(crate) fn refine(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    target: Point3<f64>,
    seed: &[f64],
    avoid: &[Point3<f64>],
) -> Vec<Vec<f64>> {
    match options.solver {
        SolverKind::IkOnly => ik_only::refine(seed),
        SolverKind::Slsqp => slsqp::refine(problem, options, target, seed, avoid),
    }
}
