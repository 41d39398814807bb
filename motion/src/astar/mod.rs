//! `AStarGrid`: a deterministic, resolution-complete A* over a joint lattice, selected like
//! any OMPL planner (`PlannerConfig::new("AStarGrid")`, `name = "AStarGrid"`) and run through
//! the same [`crate::Planner`].
//!
//! # The lattice
//!
//! The lattice is anchored at the start state: its nodes are `start + step * k` for integer
//! vectors `k` (hashed by `k`), restricted to the joint bounds. A node's neighbours are the
//! `2n` axis neighbours (`connectivity = "2n"`) or all `3^n - 1` nodes of the surrounding
//! cube (`connectivity = "full"`, 8-connected in 2-D; the default). An edge costs its
//! Euclidean joint-space length (the path-length objective's cost, [`crate::Path::length`]).
//!
//! A lattice edge `u -> v` is used when `v` passes the state validity test and the straight
//! edge passes the configured motion validator ([`crate::Planner::set_motion_validator`], e.g.
//! the scene's whole-edge check); without one, the states strictly between `u` and `v` are
//! tested every `resolution * extent` (OMPL's `DiscreteMotionValidator` rule, `resolution`
//! from [`PlannerConfig::resolution`], default 0.01 of the space's diagonal).
//!
//! Checks are lazy: a node's state and the edge from its parent are tested when the node is
//! popped as the best open node, not when it is first reached, so nodes and edges A* never
//! needs are never checked. A blocked edge only raises the node's cost: its cheapest closed
//! neighbour with a free edge becomes its parent and it goes back into the open list, so the
//! result is the same as checking every edge at once (the tests compare it with a Dijkstra
//! that does).
//!
//! # The goal
//!
//! - [`crate::Goal::State`] / [`crate::Goal::States`]: a goal state `g` is reached by one
//!   final straight edge from any lattice node within one step of it (`|q_i - g_i| <= step`
//!   for every joint, the up to `2^n` corners of the cell holding `g`), checked like any
//!   other edge. The path ends exactly at `g`; nothing is snapped. Goal states that are out
//!   of bounds or invalid are dropped; with none left the outcome is
//!   [`PlanOutcome::InvalidGoal`]. The heuristic is the Euclidean distance to the nearest
//!   goal state, which never overestimates the cost of a remaining path (lattice edges and
//!   the final edge are straight segments), so with `heuristic_weight = 1` the path is the
//!   shortest on the lattice plus the final edges.
//! - [`crate::Goal::Region`]: a lattice node `q` with `distance(q) <= threshold` ends the
//!   path (tested when the node is expanded). The heuristic is 0 (`region_heuristic =
//!   "zero"`, Dijkstra's order: optimal for any distance function), or
//!   `max(distance(q) - threshold, 0)` (`"distance"`: admissible only when the distance never
//!   exceeds the joint-space length of a path into the region). A NaN distance aborts the
//!   solve ([`PlanOutcome::Abort`]), as with OMPL.
//!
//! # Completeness and outcomes
//!
//! The lattice within the bounds is finite, so the search ends: with a path
//! ([`PlanOutcome::Exact`], never an approximate one), or with every reachable node expanded
//! ([`PlanOutcome::Infeasible`]: no path on this lattice; a gap narrower than the lattice
//! resolves may still hold one), or at the time limit or `max_expansions` /
//! [`crate::Termination::max_iterations`] (both count expansions) with
//! [`PlanOutcome::Timeout`]. It is resolution-complete: if a path exists whose
//! every point has a free neighbourhood of radius `r` (in the max norm) around it, the
//! lattice holds a path once `step` is small enough against `r` (the lattice nodes near the
//! path, the edges between them and the final edge to the goal all lie in that tube), so
//! halving `step` until a path appears finds one. A lattice edge is only as safe as the edge
//! check: with a whole-edge motion validator it is exact, with the discrete rule it is the
//! same approximation OMPL makes.
//!
//! The search is deterministic: no randomness at all; ties between equal `f` values go to the
//! larger `g` (the deeper node), then to the node created first. The seed is ignored. Only the
//! wall-clock time limit can make two runs differ (one finds the path, the other times out).
//!
//! # Post-processing
//!
//! `simplify = true` runs a deterministic shortcut pass in Rust (OMPL's simplifier is not
//! used): from each kept state, later states are skipped while the straight edge to the next
//! one passes the edge check, within `simplify_time` (default: the time limit). The path only
//! gets shorter and stays valid under the same check. `interpolate` follows OMPL's
//! `PathGeometric::interpolate`: `0` adds states every `resolution * extent`, `n` spreads
//! states over the segments by length until the path has `n`. The objective's
//! `cost_threshold`, `exact_solution`, `cost_convergence` and `clear_before_solve` do not
//! apply: A* stops at its first (optimal on the lattice) path and keeps nothing between solves.
mod graph;
mod search;
mod smooth;

use std::collections::BinaryHeap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use graph::Graph;
use search::{Found, Search};
use smooth::{interpolate, shortcut};

use crate::bounds::JointBounds;
use crate::config::PlannerConfig;
use crate::error::MotionError;
use crate::ffi::MotionCheck;
use crate::goal::GoalDistance;
use crate::outcome::{Certification, Path, PlanOutcome, Solution, SolveStats};
use crate::param::ParamInfo;

/// The planner's name in configurations.
pub(crate) const NAME: &str = "AStarGrid";

/// The default lattice spacing in radians.
const DEFAULT_STEP: f64 = 0.05;
/// `full` connectivity is refused above this many neighbours per node (n = 12 has 531 440).
const MAX_FULL_NEIGHBOURS: usize = 600_000;
/// Lattice coordinates are `i32`; a joint may span at most this many steps.
const MAX_STEPS_PER_JOINT: f64 = (1u32 << 30) as f64;
/// Goals' and bounds' tolerance for rounding in `start + step * k`.
const EPS: f64 = 1e-9;

type StateFn = dyn Fn(&[f64]) -> bool + Send + Sync;
type MotionFn = dyn Fn(&[f64], &[f64]) -> MotionCheck + Send + Sync;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Connectivity {
    /// `2n` axis neighbours.
    Axis,
    /// `3^n - 1` neighbours.
    Full,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RegionHeuristic {
    Zero,
    Distance,
}

/// The parameters, by name, with what a valid value is (shown as the range suggestion).
const PARAMS: [(&str, &str); 5] = [
    ("step", "lattice spacing in radians: a number > 0"),
    (
        "connectivity",
        "2n (axis neighbours) or full (all 3^n - 1 neighbours)",
    ),
    (
        "heuristic_weight",
        "a number >= 1 (1: shortest path on the lattice; w: at most w times longer)",
    ),
    ("max_expansions", "an integer >= 0 (0: no limit)"),
    ("region_heuristic", "zero or distance"),
];

#[derive(Debug, Clone, PartialEq)]
struct Params {
    step: f64,
    connectivity: Connectivity,
    heuristic_weight: f64,
    max_expansions: u64,
    region_heuristic: RegionHeuristic,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            step: DEFAULT_STEP,
            connectivity: Connectivity::Full,
            heuristic_weight: 1.0,
            max_expansions: 0,
            region_heuristic: RegionHeuristic::Zero,
        }
    }
}

impl Params {
    fn get(&self, key: &str) -> Option<String> {
        Some(match key {
            "step" => format!("{}", self.step),
            "connectivity" => match self.connectivity {
                Connectivity::Axis => "2n".into(),
                Connectivity::Full => "full".into(),
            },
            "heuristic_weight" => format!("{}", self.heuristic_weight),
            "max_expansions" => self.max_expansions.to_string(),
            "region_heuristic" => match self.region_heuristic {
                RegionHeuristic::Zero => "zero".into(),
                RegionHeuristic::Distance => "distance".into(),
            },
            _ => return None,
        })
    }

    fn infos(&self) -> Vec<ParamInfo> {
        PARAMS
            .iter()
            .map(|(name, range)| ParamInfo {
                name: (*name).to_owned(),
                default: self.get(name).unwrap_or_default(),
                range: (*range).to_owned(),
            })
            .collect()
    }
}

/// The parameters of a fresh `AStarGrid`, for `describe_planner`.
pub(crate) fn default_param_infos() -> Vec<ParamInfo> {
    Params::default().infos()
}

/// The goal as the lattice search uses it.
pub(crate) enum LatticeGoal {
    /// Any of these states.
    States(Vec<Vec<f64>>),
    /// `distance(q) <= threshold`.
    Region {
        distance: GoalDistance,
        threshold: f64,
    },
}

/// The `AStarGrid` backend of [`crate::Planner`].
pub(crate) struct Lattice {
    bounds: JointBounds,
    params: Params,
    validity: Option<Box<StateFn>>,
    motion: Option<Box<MotionFn>>,
    start: Option<Vec<f64>>,
    goal: Option<LatticeGoal>,
}

impl std::fmt::Debug for Lattice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Lattice")
            .field("params", &self.params)
            .field("start", &self.start)
            .field("has_validity", &self.validity.is_some())
            .field("has_motion_validator", &self.motion.is_some())
            .finish_non_exhaustive()
    }
}

impl Lattice {
    pub(crate) fn new(bounds: &JointBounds) -> Self {
        Lattice {
            bounds: bounds.clone(),
            params: Params::default(),
            validity: None,
            motion: None,
            start: None,
            goal: None,
        }
    }

    pub(crate) fn param_infos(&self) -> Vec<ParamInfo> {
        self.params.infos()
    }

    pub(crate) fn param(&self, key: &str) -> Result<String, MotionError> {
        self.params.get(key).ok_or_else(|| unknown_param(key))
    }

    /// Sets one parameter from its text form; unknown keys and bad values are errors.
    pub(crate) fn set_param(&mut self, key: &str, value: &str) -> Result<(), MotionError> {
        let range = PARAMS
            .iter()
            .find(|(n, _)| *n == key)
            .map(|(_, r)| *r)
            .ok_or_else(|| unknown_param(key))?;
        let bad = |why: String| MotionError::BadParamValue {
            planner: NAME.to_owned(),
            key: key.to_owned(),
            value: value.to_owned(),
            range_suggestion: why,
        };
        let v = value.trim();
        match key {
            "step" => {
                let step: f64 = v.parse().map_err(|_| bad(range.into()))?;
                if !(step.is_finite() && step > 0.0) {
                    return Err(bad(range.into()));
                }
                let widest = self
                    .bounds
                    .lower()
                    .iter()
                    .zip(self.bounds.upper())
                    .map(|(l, u)| u - l)
                    .fold(0.0_f64, f64::max);
                if widest / step > MAX_STEPS_PER_JOINT {
                    return Err(bad(format!(
                        "{range}, and at most 2^30 steps per joint (the widest joint spans {widest})"
                    )));
                }
                self.params.step = step;
            }
            "connectivity" => {
                self.params.connectivity = match v {
                    "2n" => Connectivity::Axis,
                    "full" => {
                        let n = self.bounds.dim();
                        if neighbour_count(n, Connectivity::Full) > MAX_FULL_NEIGHBOURS {
                            return Err(bad(format!(
                                "{range}; full has 3^{n} - 1 neighbours per node here, too many: use 2n"
                            )));
                        }
                        Connectivity::Full
                    }
                    _ => return Err(bad(range.into())),
                }
            }
            "heuristic_weight" => {
                let w: f64 = v.parse().map_err(|_| bad(range.into()))?;
                if !(w.is_finite() && w >= 1.0) {
                    return Err(bad(range.into()));
                }
                self.params.heuristic_weight = w;
            }
            "max_expansions" => {
                self.params.max_expansions = v.parse().map_err(|_| bad(range.into()))?;
            }
            "region_heuristic" => {
                self.params.region_heuristic = match v {
                    "zero" => RegionHeuristic::Zero,
                    "distance" => RegionHeuristic::Distance,
                    _ => return Err(bad(range.into())),
                }
            }
            _ => unreachable!("every name in PARAMS is handled"),
        }
        Ok(())
    }

    pub(crate) fn set_state_validity(&mut self, f: Box<StateFn>) {
        self.validity = Some(f);
    }

    pub(crate) fn set_motion_validity(&mut self, f: Option<Box<MotionFn>>) {
        self.motion = f;
    }

    pub(crate) fn set_start(&mut self, q: &[f64]) {
        self.start = Some(q.to_vec());
    }

    pub(crate) fn set_goal(&mut self, goal: LatticeGoal) {
        self.goal = Some(goal);
    }

    /// Runs the search and the post-processing the configuration asks for.
    pub(crate) fn solve(&self, config: &PlannerConfig) -> Result<Solution, MotionError> {
        let t0 = Instant::now();
        let start = self.start.as_deref().ok_or_else(|| {
            MotionError::InvalidConfig(format!("{NAME}: solve called before set_start"))
        })?;
        let goal = self.goal.as_ref().ok_or_else(|| {
            MotionError::InvalidConfig(format!("{NAME}: solve called before set_goal"))
        })?;
        let extent = self
            .bounds
            .lower()
            .iter()
            .zip(self.bounds.upper())
            .map(|(l, u)| (u - l) * (u - l))
            .sum::<f64>()
            .sqrt();
        let mut checker = Checker {
            validity: self.validity.as_deref(),
            motion: self.motion.as_deref(),
            segment: config.resolution.unwrap_or(0.01) * extent,
            state_checks: 0,
            motion_checks: 0,
            scratch: vec![0.0; start.len()],
        };
        let time_limit = Duration::from_secs_f64(config.time_limit);
        let mut limit = u64::MAX;
        if self.params.max_expansions > 0 {
            limit = self.params.max_expansions;
        }
        if let Some(m) = config.termination.max_iterations {
            limit = limit.min(u64::from(m));
        }
        let mut search = Search {
            bounds: &self.bounds,
            params: &self.params,
            start,
            graph: Graph::new(start.len()),
            heap: BinaryHeap::new(),
            expansions: 0,
        };
        let found = search.run(goal, &mut checker, t0, time_limit, limit)?;
        let expansions = search.expansions;
        let planning_time = t0.elapsed();

        let post = Instant::now();
        let (outcome, raw_states) = match found {
            Found::Path(mut states) => {
                let raw = states.len();
                if config.simplify {
                    let budget = config.simplify_time.unwrap_or(config.time_limit);
                    states = shortcut(states, &mut checker, post, Duration::from_secs_f64(budget))?;
                }
                if let Some(count) = config.interpolate {
                    states = interpolate(states, count, checker.segment);
                }
                let dim = start.len();
                let flat = states.into_iter().flatten().collect();
                let path = Path::from_flat(dim, flat).expect("every state has the space's dim");
                (PlanOutcome::Exact(path), raw)
            }
            Found::Outcome(o) => (o, 0),
        };
        Ok(Solution {
            outcome,
            stats: SolveStats {
                planner: NAME.to_owned(),
                planning_time,
                postprocess_time: post.elapsed(),
                state_checks: checker.state_checks,
                motion_checks: checker.motion_checks,
                raw_states,
                certification: Certification::NotAsked,
                repair_solves: 0,
                expansions,
            },
        })
    }
}

fn unknown_param(key: &str) -> MotionError {
    MotionError::UnknownParam {
        planner: NAME.to_owned(),
        key: key.to_owned(),
        known: PARAMS.iter().map(|(n, _)| (*n).to_owned()).collect(),
    }
}

fn neighbour_count(n: usize, c: Connectivity) -> usize {
    match c {
        Connectivity::Axis => 2 * n,
        Connectivity::Full => u32::try_from(n)
            .ok()
            .and_then(|n| 3usize.checked_pow(n))
            .map_or(usize::MAX, |k| k - 1),
    }
}

/// Runs a user callback, turning a panic into [`MotionError::CallbackPanicked`].
fn call<T>(callback: &'static str, f: impl FnOnce() -> T) -> Result<T, MotionError> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a non-string panic payload".into());
        MotionError::CallbackPanicked { callback, message }
    })
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// The state and edge tests, counted.
struct Checker<'a> {
    validity: Option<&'a StateFn>,
    motion: Option<&'a MotionFn>,
    /// Longest segment the discrete edge rule leaves unchecked.
    segment: f64,
    state_checks: u64,
    motion_checks: u64,
    scratch: Vec<f64>,
}

impl Checker<'_> {
    fn state(&mut self, q: &[f64]) -> Result<bool, MotionError> {
        match self.validity {
            None => Ok(true),
            Some(f) => {
                self.state_checks += 1;
                call("state validity", || f(q))
            }
        }
    }

    /// The straight edge `a -> b`, both ends already known valid.
    fn edge(&mut self, a: &[f64], b: &[f64]) -> Result<bool, MotionError> {
        if let Some(m) = self.motion {
            self.motion_checks += 1;
            return Ok(call("motion validity", || m(a, b))? == MotionCheck::Valid);
        }
        let steps = (distance(a, b) / self.segment).ceil();
        // `steps` is finite and at least 1 for distinct finite states; cap a degenerate span.
        let steps = if steps.is_finite() {
            steps.clamp(1.0, f64::from(1u32 << 24)) as u32
        } else {
            1
        };
        let mut q = std::mem::take(&mut self.scratch);
        let mut ok = true;
        for i in 1..steps {
            let t = f64::from(i) / f64::from(steps);
            for ((v, x), y) in q.iter_mut().zip(a).zip(b) {
                *v = x + t * (y - x);
            }
            if !self.state(&q)? {
                ok = false;
                break;
            }
        }
        self.scratch = q;
        Ok(ok)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_connectivity_counts() {
        assert_eq!(neighbour_count(2, Connectivity::Full), 8);
        assert_eq!(neighbour_count(3, Connectivity::Full), 26);
        assert_eq!(neighbour_count(3, Connectivity::Axis), 6);
        assert_eq!(neighbour_count(200, Connectivity::Full), usize::MAX);
    }
}
