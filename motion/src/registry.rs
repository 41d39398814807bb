//! The planners OMPL offers, as read from OMPL at run time, plus our lattice A* (`AStarGrid`).
use serde::Serialize;

use crate::astar;
use crate::error::MotionError;
use crate::ffi;
pub use crate::param::ParamInfo;

/// A planner and its parameters.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct PlannerInfo {
    /// OMPL's class name (or `AStarGrid`).
    pub name: String,
    /// Its parameters in OMPL's order.
    pub params: Vec<ParamInfo>,
}

/// Names of every planner that can be chosen by configuration: OMPL's in registry order, then
/// `AStarGrid`.
///
/// ```
/// let names = motion::planner_names();
/// assert!(names.iter().any(|n| n == "RRTConnect"));
/// assert_eq!(names.last().map(String::as_str), Some("AStarGrid"));
/// ```
pub fn planner_names() -> Vec<String> {
    let mut names = ffi::planner_names();
    names.push(astar::NAME.to_owned());
    names
}

/// OMPL geometric planners that cannot be constructed from a state space alone, with why.
pub fn unsupported_planners() -> Vec<(String, String)> {
    ffi::unsupported_planners()
}

/// OMPL's version (major, minor, patch) as compiled in.
pub fn ompl_version() -> (i32, i32, i32) {
    ffi::ompl_version()
}

/// Checks that `name` is a planner we can construct, with the error the configuration gets.
pub(crate) fn check_planner_name(name: &str) -> Result<(), MotionError> {
    let names = planner_names();
    if names.iter().any(|n| n == name) {
        return Ok(());
    }
    if let Some((n, reason)) = unsupported_planners().into_iter().find(|(n, _)| n == name) {
        return Err(MotionError::UnsupportedPlanner { name: n, reason });
    }
    Err(MotionError::UnknownPlanner {
        name: name.to_owned(),
        known: names,
    })
}

/// Constructs `name` over a `dim`-dimensional unit box and reads its parameters from OMPL
/// (`AStarGrid`'s come from its own table; they do not depend on `dim`).
///
/// ```
/// let info = motion::describe_planner("AStarGrid", 3).unwrap();
/// let step = info.params.iter().find(|p| p.name == "step").unwrap();
/// assert_eq!(step.default, "0.05");
/// ```
pub fn describe_planner(name: &str, dim: usize) -> Result<PlannerInfo, MotionError> {
    check_planner_name(name)?;
    if name == astar::NAME {
        return Ok(PlannerInfo {
            name: name.to_owned(),
            params: astar::default_param_infos(),
        });
    }
    let dim = dim.max(1);
    let mut problem = ffi::Problem::new(&vec![-1.0; dim], &vec![1.0; dim], 0)?;
    problem.set_planner(name)?;
    let params = problem
        .params()?
        .into_iter()
        .map(|(name, default, range)| ParamInfo {
            name,
            default,
            range,
        })
        .collect();
    Ok(PlannerInfo {
        name: name.to_owned(),
        params,
    })
}

/// [`describe_planner`] for every planner.
pub fn describe_all(dim: usize) -> Result<Vec<PlannerInfo>, MotionError> {
    planner_names()
        .iter()
        .map(|n| describe_planner(n, dim))
        .collect()
}
