//! Planning goals: joint states, or a region given by its distance function.

/// Distance from a state to a goal region.
pub type GoalDistance = Box<dyn Fn(&[f64]) -> f64 + Send + Sync>;

/// A goal for [`crate::Planner::set_goal`].
pub enum Goal {
    /// One goal state.
    State(Vec<f64>),
    /// Any of several goal states (e.g. several IK solutions of a tool pose).
    States(Vec<Vec<f64>>),
    /// A region given by a distance function: reached where `distance(q) <= threshold`.
    /// OMPL cannot sample such a goal, so bidirectional planners (RRTConnect, ...) report
    /// [`crate::PlanOutcome::UnrecognizedGoal`].
    Region {
        /// Distance from a state to the region (NaN aborts the solve).
        distance: GoalDistance,
        /// Distance at which the region counts as reached.
        threshold: f64,
    },
}

impl std::fmt::Debug for Goal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Goal::State(q) => f.debug_tuple("State").field(q).finish(),
            Goal::States(q) => f.debug_tuple("States").field(q).finish(),
            Goal::Region { threshold, .. } => f
                .debug_struct("Region")
                .field("threshold", threshold)
                .finish_non_exhaustive(),
        }
    }
}
