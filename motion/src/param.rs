//! A planner parameter as OMPL's `ParamSet` reports it.
use serde::Serialize;

/// One parameter of a planner, as OMPL's `ParamSet` reports it (for `AStarGrid`, its own table).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ParamInfo {
    /// OMPL's parameter name.
    pub name: String,
    /// Its value on a freshly constructed planner.
    pub default: String,
    /// OMPL's range suggestion (`"0.:1.:1."` style; may be empty); for `AStarGrid`, what a
    /// valid value is, in words.
    pub range: String,
}
