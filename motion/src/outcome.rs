//! What a solve returns: the exact status, never collapsing "approximate" into success.
use std::time::Duration;

/// A joint-space path: `len()` states of `dim()` values each.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    dim: usize,
    data: Vec<f64>,
}

impl Path {
    /// A path from row-major data (`data.len()` must be a multiple of `dim`).
    pub fn from_flat(dim: usize, data: Vec<f64>) -> Option<Self> {
        (dim > 0 && data.len().is_multiple_of(dim)).then_some(Path { dim, data })
    }

    /// Values per state.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.data.len() / self.dim
    }

    /// True if the path has no state.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// State `i` (panics if out of range, like slice indexing).
    pub fn state(&self, i: usize) -> &[f64] {
        &self.data[i * self.dim..(i + 1) * self.dim]
    }

    /// The states in order.
    pub fn states(&self) -> impl ExactSizeIterator<Item = &[f64]> + '_ {
        self.data.chunks_exact(self.dim)
    }

    /// The row-major data.
    pub fn as_flat(&self) -> &[f64] {
        &self.data
    }

    /// Euclidean length in joint space (the path-length objective's cost).
    pub fn length(&self) -> f64 {
        self.states()
            .zip(self.states().skip(1))
            .map(|(a, b)| {
                a.iter()
                    .zip(b)
                    .map(|(x, y)| (x - y) * (x - y))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum()
    }

    /// The states as nalgebra vectors.
    pub fn to_vectors(&self) -> Vec<nalgebra::DVector<f64>> {
        self.states()
            .map(nalgebra::DVector::from_column_slice)
            .collect()
    }
}

/// The outcome of one solve (OMPL's `PlannerStatus`, mapped one to one, plus [`PlanOutcome::Infeasible`]
/// for planners that can prove there is no path).
#[derive(Debug, Clone, PartialEq)]
pub enum PlanOutcome {
    /// A path that reaches the goal.
    Exact(Path),
    /// A path that ends `distance_to_goal` away from the goal. Not a success.
    Approximate {
        /// The path found.
        path: Path,
        /// Distance from its last state to the goal.
        distance_to_goal: f64,
    },
    /// No solution within the time (or iteration) budget.
    Timeout,
    /// The planner proved that its search space holds no path: for `AStarGrid`, no path on
    /// the lattice at its `step` (the continuous space may still hold one through a gap
    /// narrower than the lattice resolves). OMPL 1.5.2's planners never report this.
    Infeasible,
    /// The start state is invalid (in collision or out of bounds).
    InvalidStart,
    /// The goal is invalid.
    InvalidGoal,
    /// The planner cannot use this kind of goal (e.g. a goal region for a bidirectional planner).
    UnrecognizedGoal,
    /// The planner crashed.
    Crash,
    /// The planner stopped for another reason.
    Abort,
    /// OMPL did not set a status.
    Unknown,
}

impl PlanOutcome {
    /// True only for an exact solution.
    pub fn is_exact(&self) -> bool {
        matches!(self, PlanOutcome::Exact(_))
    }

    /// The path of an exact solution.
    pub fn exact_path(&self) -> Option<&Path> {
        match self {
            PlanOutcome::Exact(p) => Some(p),
            _ => None,
        }
    }

    /// A short name: `exact`, `approximate`, `timeout`, `infeasible`, `invalid_start`, ...
    pub fn name(&self) -> &'static str {
        match self {
            PlanOutcome::Exact(_) => "exact",
            PlanOutcome::Approximate { .. } => "approximate",
            PlanOutcome::Timeout => "timeout",
            PlanOutcome::Infeasible => "infeasible",
            PlanOutcome::InvalidStart => "invalid_start",
            PlanOutcome::InvalidGoal => "invalid_goal",
            PlanOutcome::UnrecognizedGoal => "unrecognized_goal",
            PlanOutcome::Crash => "crash",
            PlanOutcome::Abort => "abort",
            PlanOutcome::Unknown => "unknown",
        }
    }
}

/// Measurements of one solve.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveStats {
    /// The planner's name.
    pub planner: String,
    /// Time inside OMPL's `Planner::solve`.
    pub planning_time: Duration,
    /// Time spent simplifying and interpolating.
    pub postprocess_time: Duration,
    /// Calls to the state validity callback.
    pub state_checks: u64,
    /// Calls to the motion validity callback (0 with OMPL's discrete validator).
    pub motion_checks: u64,
    /// States of the raw solution path, before simplification.
    pub raw_states: usize,
    /// Lattice nodes expanded (`AStarGrid`; 0 for OMPL's planners, which do not report it).
    pub expansions: u64,
    /// What certification did to the path (queries through a scene with an edge tolerance;
    /// [`Certification::NotAsked`] otherwise).
    pub certification: Certification,
    /// Sub-solves the query's edge repairs made, over all its attempts (0 without an edge
    /// tolerance): at most [`REPAIR_SOLVES`].
    pub repair_solves: u32,
}

/// Sub-solves the edge repairs of one certified query may make, over all its attempts and
/// edges (the count half of the repair budget; the other half is a quarter of the query's
/// time limit, and each sub-solve also keeps the query's
/// [`crate::Termination::max_iterations`]).
pub const REPAIR_SOLVES: u32 = 16;

/// What edge certification did to a solve's path (see
/// [`crate::scene::World::edge_tolerance`]): certified as planned, repaired, or given up —
/// and when given up, whether the repair budget ran out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Certification {
    /// Not asked: the world has no edge tolerance, or the planner returned no exact path.
    #[default]
    NotAsked,
    /// Every edge of the planned path was proven free as it was.
    Certified,
    /// `edges` edges failed certification, were planned again on their own and spliced in;
    /// every edge of the returned path is proven free.
    Repaired {
        /// Edges replaced.
        edges: usize,
    },
    /// No attempt gave a path that certified or could be repaired, with repair budget left
    /// (the outcome is [`PlanOutcome::Timeout`]).
    Failed,
    /// The repair budget ([`REPAIR_SOLVES`] sub-solves, a quarter of the time limit) ran out
    /// before a path certified (the outcome is [`PlanOutcome::Timeout`]).
    BudgetExhausted,
}

/// A solve's outcome and statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The outcome.
    pub outcome: PlanOutcome,
    /// The statistics.
    pub stats: SolveStats,
}
