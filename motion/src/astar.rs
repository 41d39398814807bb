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
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use hashbrown::HashTable;

use crate::config::PlannerConfig;
use crate::error::MotionError;
use crate::ffi::MotionCheck;
use crate::outcome::{Path, PlanOutcome, Solution, SolveStats};
use crate::planner::{GoalDistance, JointBounds};
use crate::registry::ParamInfo;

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

/// Deterministic hash of lattice coordinates (FxHash-style; no per-process random state).
fn hash_coords(k: &[i32]) -> u64 {
    let mut h: u64 = 0;
    for &x in k {
        h = (h.rotate_left(5) ^ u64::from(x as u32)).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    h
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Validity {
    Unknown,
    Valid,
    Invalid,
}

/// The lattice nodes seen so far, by index; coordinates hashed into `table`.
struct Graph {
    dim: usize,
    coords: Vec<i32>,
    g: Vec<f64>,
    /// The heuristic, NaN until computed.
    h: Vec<f64>,
    parent: Vec<u32>,
    /// The edge from the parent has been checked (edges are checked lazily, on expansion).
    verified: Vec<bool>,
    closed: Vec<bool>,
    validity: Vec<Validity>,
    table: HashTable<u32>,
}

impl Graph {
    fn new(dim: usize) -> Self {
        Graph {
            dim,
            coords: Vec::new(),
            g: Vec::new(),
            h: Vec::new(),
            parent: Vec::new(),
            verified: Vec::new(),
            closed: Vec::new(),
            validity: Vec::new(),
            table: HashTable::new(),
        }
    }

    fn coords(&self, i: u32) -> &[i32] {
        let i = i as usize * self.dim;
        &self.coords[i..i + self.dim]
    }

    fn find(&self, k: &[i32]) -> Option<u32> {
        let dim = self.dim;
        let coords = &self.coords;
        self.table
            .find(hash_coords(k), |&i| {
                &coords[i as usize * dim..(i as usize + 1) * dim] == k
            })
            .copied()
    }

    fn find_or_insert(&mut self, k: &[i32]) -> u32 {
        let dim = self.dim;
        let hash = hash_coords(k);
        let coords = &self.coords;
        let at = |i: u32| &coords[i as usize * dim..(i as usize + 1) * dim];
        if let Some(&i) = self.table.find(hash, |&i| at(i) == k) {
            return i;
        }
        let i = u32::try_from(self.g.len()).expect("fewer than 2^31 lattice nodes");
        self.coords.extend_from_slice(k);
        self.g.push(f64::INFINITY);
        self.h.push(f64::NAN);
        self.parent.push(u32::MAX);
        self.verified.push(false);
        self.closed.push(false);
        self.validity.push(Validity::Unknown);
        let coords = &self.coords;
        self.table.insert_unique(hash, i, |&j| {
            hash_coords(&coords[j as usize * dim..(j as usize + 1) * dim])
        });
        i
    }
}

/// An open-list entry; the heap pops the smallest `f`, then the largest `g`, then the
/// smallest id.
#[derive(Debug, Clone, Copy)]
struct Entry {
    f: f64,
    g: f64,
    id: u32,
}

/// Ids with this bit set are goal states (`id & !GOAL_BIT` indexes the goal list).
const GOAL_BIT: u32 = 1 << 31;

impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f)
            .then(self.g.total_cmp(&o.g))
            .then(o.id.cmp(&self.id))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Entry {}

enum Found {
    Path(Vec<Vec<f64>>),
    Outcome(PlanOutcome),
}

struct Search<'a> {
    bounds: &'a JointBounds,
    params: &'a Params,
    start: &'a [f64],
    graph: Graph,
    heap: BinaryHeap<Entry>,
    expansions: u64,
}

impl Search<'_> {
    fn in_bounds(&self, q: &[f64]) -> bool {
        q.iter()
            .zip(self.bounds.lower().iter().zip(self.bounds.upper()))
            .all(|(x, (l, u))| *x >= *l && *x <= *u)
    }

    fn point(&self, k: &[i32], q: &mut [f64]) {
        for ((v, s), k) in q.iter_mut().zip(self.start).zip(k) {
            *v = s + self.params.step * f64::from(*k);
        }
    }

    /// The state of node `u` (the start exactly for node 0).
    fn point_of(&self, u: u32, q: &mut [f64]) {
        if u == 0 {
            q.copy_from_slice(self.start);
        } else {
            self.point(self.graph.coords(u), q);
        }
    }

    /// The states from the start to node `u`.
    fn path_to(&self, mut u: u32) -> Vec<Vec<f64>> {
        let mut states = Vec::new();
        while u != u32::MAX {
            let mut q = vec![0.0; self.start.len()];
            if u == 0 {
                q.copy_from_slice(self.start);
            } else {
                self.point(self.graph.coords(u), &mut q);
            }
            states.push(q);
            u = self.graph.parent[u as usize];
        }
        states.reverse();
        states
    }

    fn run(
        &mut self,
        goal: &LatticeGoal,
        checker: &mut Checker<'_>,
        t0: Instant,
        time_limit: Duration,
        limit: u64,
    ) -> Result<Found, MotionError> {
        let dim = self.start.len();
        let step = self.params.step;
        let w = self.params.heuristic_weight;
        let region_heuristic = self.params.region_heuristic;
        if !self.in_bounds(self.start) || !checker.state(self.start)? {
            return Ok(Found::Outcome(PlanOutcome::InvalidStart));
        }
        let goals: Vec<&[f64]> = match goal {
            LatticeGoal::States(qs) => {
                let mut kept = Vec::new();
                for q in qs {
                    if self.in_bounds(q) && checker.state(q)? {
                        kept.push(q.as_slice());
                    }
                }
                if kept.is_empty() {
                    return Ok(Found::Outcome(PlanOutcome::InvalidGoal));
                }
                kept
            }
            LatticeGoal::Region { .. } => Vec::new(),
        };
        // Neighbour offsets and their lengths, in a fixed order.
        let mut offsets: Vec<i32> = Vec::new();
        match self.params.connectivity {
            Connectivity::Axis => {
                for i in 0..dim {
                    for s in [-1, 1] {
                        let mut o = vec![0; dim];
                        o[i] = s;
                        offsets.extend_from_slice(&o);
                    }
                }
            }
            Connectivity::Full => {
                let total = neighbour_count(dim, Connectivity::Full) + 1;
                for code in 0..total {
                    let mut c = code;
                    let mut o = vec![0; dim];
                    for x in &mut o {
                        *x = (c % 3) as i32 - 1;
                        c /= 3;
                    }
                    if o.iter().any(|&x| x != 0) {
                        offsets.extend_from_slice(&o);
                    }
                }
            }
        }
        let lengths: Vec<f64> = offsets
            .chunks_exact(dim)
            .map(|o| step * (o.iter().filter(|&&x| x != 0).count() as f64).sqrt())
            .collect();

        // The heuristic; `None` when a region's distance is NaN.
        let heuristic = |q: &[f64]| -> Result<Option<f64>, MotionError> {
            match goal {
                LatticeGoal::States(_) => Ok(Some(
                    w * goals
                        .iter()
                        .map(|g| distance(q, g))
                        .fold(f64::INFINITY, f64::min),
                )),
                LatticeGoal::Region {
                    distance,
                    threshold,
                } => match region_heuristic {
                    RegionHeuristic::Zero => Ok(Some(0.0)),
                    RegionHeuristic::Distance => {
                        let d = call("goal distance", || distance(q))?;
                        Ok((!d.is_nan()).then(|| w * (d - threshold).max(0.0)))
                    }
                },
            }
        };

        let s = self.graph.find_or_insert(&vec![0; dim]);
        self.graph.g[s as usize] = 0.0;
        self.graph.validity[s as usize] = Validity::Valid;
        let Some(h0) = heuristic(self.start)? else {
            return Ok(Found::Outcome(PlanOutcome::Abort));
        };
        self.graph.h[s as usize] = h0;
        self.heap.push(Entry {
            f: h0,
            g: 0.0,
            id: s,
        });
        let mut goal_g = vec![f64::INFINITY; goals.len()];
        let mut goal_parent = vec![u32::MAX; goals.len()];
        let mut qu = vec![0.0; dim];
        let mut qp = vec![0.0; dim];
        let mut qv = vec![0.0; dim];
        let mut kv = vec![0i32; dim];

        let mut pops: u64 = 0;
        while let Some(e) = self.heap.pop() {
            if e.id & GOAL_BIT != 0 {
                let k = (e.id & !GOAL_BIT) as usize;
                if e.g > goal_g[k] {
                    continue;
                }
                let mut states = self.path_to(goal_parent[k]);
                if states.last().is_none_or(|q| q.as_slice() != goals[k]) {
                    states.push(goals[k].to_vec());
                }
                return Ok(Found::Path(states));
            }
            let u = e.id as usize;
            // Only the entry pushed with the node's current cost is live (a repaired node may
            // have no cost at all until a neighbour is closed).
            if self.graph.closed[u] || e.g != self.graph.g[u] {
                continue;
            }
            pops += 1;
            if self.expansions >= limit || (pops.is_multiple_of(16) && t0.elapsed() > time_limit) {
                return Ok(Found::Outcome(PlanOutcome::Timeout));
            }
            let mut q = std::mem::take(&mut qu);
            self.point_of(e.id, &mut q);
            qu = q;
            if self.graph.validity[u] == Validity::Unknown {
                // Lazy state evaluation too: a node is tested when it is first popped.
                if checker.state(&qu)? {
                    self.graph.validity[u] = Validity::Valid;
                } else {
                    self.graph.validity[u] = Validity::Invalid;
                    self.graph.g[u] = f64::INFINITY;
                    continue;
                }
            }
            if u != 0 && !self.graph.verified[u] {
                // Lazy edge evaluation: the edge from the parent is checked only now that the
                // node is the best open one. If it is blocked, the node's best closed
                // neighbour with a free edge becomes its parent (edges to it are tried in
                // order of cost), and it goes back into the open list at that cost; with
                // none, it waits for a neighbour closed later. Blocked edges only raise
                // costs, so the search stays A* on the same graph.
                let p = self.graph.parent[u];
                let mut q = std::mem::take(&mut qp);
                self.point_of(p, &mut q);
                qp = q;
                if checker.edge(&qp, &qu)? {
                    self.graph.verified[u] = true;
                } else {
                    let mut candidates: Vec<(f64, u32)> = Vec::new();
                    for (o, len) in offsets.chunks_exact(dim).zip(&lengths) {
                        for ((x, a), b) in kv.iter_mut().zip(self.graph.coords(e.id)).zip(o) {
                            *x = a + b;
                        }
                        if let Some(w) = self.graph.find(&kv)
                            && w != p
                            && self.graph.closed[w as usize]
                        {
                            candidates.push((self.graph.g[w as usize] + len, w));
                        }
                    }
                    candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    self.graph.g[u] = f64::INFINITY;
                    self.graph.parent[u] = u32::MAX;
                    for (c, w) in candidates {
                        let mut q = std::mem::take(&mut qp);
                        self.point_of(w, &mut q);
                        qp = q;
                        if checker.edge(&qp, &qu)? {
                            self.graph.g[u] = c;
                            self.graph.parent[u] = w;
                            self.graph.verified[u] = true;
                            self.heap.push(Entry {
                                f: c + self.graph.h[u],
                                g: c,
                                id: e.id,
                            });
                            break;
                        }
                    }
                    continue;
                }
            }
            self.graph.closed[u] = true;
            self.expansions += 1;
            let gu = self.graph.g[u];

            match goal {
                LatticeGoal::Region {
                    distance,
                    threshold,
                } => {
                    let d = call("goal distance", || distance(&qu))?;
                    if d.is_nan() {
                        return Ok(Found::Outcome(PlanOutcome::Abort));
                    }
                    if d <= *threshold {
                        return Ok(Found::Path(self.path_to(e.id)));
                    }
                }
                LatticeGoal::States(_) => {
                    for (k, g) in goals.iter().enumerate() {
                        let near = qu
                            .iter()
                            .zip(g.iter())
                            .all(|(a, b)| (a - b).abs() <= step * (1.0 + EPS));
                        if !near {
                            continue;
                        }
                        let c = gu + distance(&qu, g);
                        if c < goal_g[k] && (qu.as_slice() == *g || checker.edge(&qu, g)?) {
                            goal_g[k] = c;
                            goal_parent[k] = e.id;
                            self.heap.push(Entry {
                                f: c,
                                g: c,
                                id: GOAL_BIT | k as u32,
                            });
                        }
                    }
                }
            }

            for (o, len) in offsets.chunks_exact(dim).zip(&lengths) {
                for ((x, a), b) in kv.iter_mut().zip(self.graph.coords(e.id)).zip(o) {
                    *x = a + b;
                }
                self.point(&kv, &mut qv);
                if !self.in_bounds(&qv) {
                    continue;
                }
                let v = self.graph.find_or_insert(&kv) as usize;
                if self.graph.closed[v] {
                    continue;
                }
                let c = gu + len;
                if c >= self.graph.g[v] {
                    continue;
                }
                if self.graph.validity[v] == Validity::Invalid {
                    continue;
                }
                let mut h = self.graph.h[v];
                if h.is_nan() {
                    match heuristic(&qv)? {
                        Some(x) => h = x,
                        None => return Ok(Found::Outcome(PlanOutcome::Abort)),
                    }
                    self.graph.h[v] = h;
                }
                self.graph.g[v] = c;
                self.graph.parent[v] = e.id;
                self.graph.verified[v] = false;
                self.heap.push(Entry {
                    f: c + h,
                    g: c,
                    id: v as u32,
                });
            }
        }
        Ok(Found::Outcome(PlanOutcome::Infeasible))
    }
}

/// Greedy shortcutting: from each kept state, skip states while the straight edge to the
/// next one passes the edge check. Stops (keeping the rest as is) when the budget runs out.
fn shortcut(
    states: Vec<Vec<f64>>,
    checker: &mut Checker<'_>,
    t0: Instant,
    budget: Duration,
) -> Result<Vec<Vec<f64>>, MotionError> {
    if states.len() < 3 {
        return Ok(states);
    }
    let last = states.len() - 1;
    let mut out = vec![states[0].clone()];
    let mut anchor = 0;
    let mut i = 1;
    while i < last {
        if t0.elapsed() > budget {
            out.extend(states[i..last].iter().cloned());
            break;
        }
        if !checker.edge(&states[anchor], &states[i + 1])? {
            out.push(states[i].clone());
            anchor = i;
        }
        i += 1;
    }
    out.push(states[last].clone());
    Ok(out)
}

/// OMPL's `PathGeometric::interpolate`: `0` adds states so that no segment is longer than
/// `segment`; `count` spreads states over the segments by length until there are `count`.
fn interpolate(states: Vec<Vec<f64>>, count: usize, segment: f64) -> Vec<Vec<f64>> {
    if states.len() < 2 {
        return states;
    }
    let lerp = |a: &[f64], b: &[f64], t: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect()
    };
    let mut out = Vec::new();
    if count == 0 {
        for w in states.windows(2) {
            let pieces = (distance(&w[0], &w[1]) / segment).ceil().max(1.0);
            let pieces = if pieces.is_finite() {
                pieces.min(f64::from(1u32 << 24)) as u32
            } else {
                1
            };
            out.push(w[0].clone());
            for j in 1..pieces {
                out.push(lerp(&w[0], &w[1], f64::from(j) / f64::from(pieces)));
            }
        }
        out.push(states[states.len() - 1].clone());
        return out;
    }
    if count <= states.len() {
        return states;
    }
    // A port of OMPL 1.5.2's PathGeometric::interpolate(requestCount).
    let n1 = states.len() - 1;
    let mut remaining_length: f64 = states.windows(2).map(|w| distance(&w[0], &w[1])).sum();
    let mut left = count as i64;
    for i in 0..n1 {
        let (a, b) = (&states[i], &states[i + 1]);
        out.push(a.clone());
        let max_new = left + i as i64 - states.len() as i64;
        if max_new > 0 {
            let len = distance(a, b);
            let mut ns = if i + 1 == n1 {
                max_new + 2
            } else if remaining_length > 0.0 {
                (0.5 + left as f64 * len / remaining_length).floor() as i64 + 1
            } else {
                1
            };
            if ns > 2 {
                ns = (ns - 2).min(max_new);
                for j in 1..=ns {
                    out.push(lerp(a, b, j as f64 / (ns + 1) as f64));
                }
            } else {
                ns = 0;
            }
            left -= ns + 1;
            remaining_length -= len;
        } else {
            left -= 1;
        }
    }
    out.push(states[n1].clone());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_pop_smallest_f_then_largest_g_then_first_id() {
        let mut h = BinaryHeap::new();
        h.push(Entry {
            f: 2.0,
            g: 0.0,
            id: 0,
        });
        h.push(Entry {
            f: 1.0,
            g: 0.5,
            id: 3,
        });
        h.push(Entry {
            f: 1.0,
            g: 0.7,
            id: 5,
        });
        h.push(Entry {
            f: 1.0,
            g: 0.7,
            id: 4,
        });
        let order: Vec<u32> = std::iter::from_fn(|| h.pop().map(|e| e.id)).collect();
        assert_eq!(order, vec![4, 5, 3, 0]);
    }

    #[test]
    fn interpolate_reaches_the_requested_count_and_keeps_the_ends() {
        let states = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 3.0]];
        let out = interpolate(states.clone(), 9, 0.1);
        assert_eq!(out.len(), 9);
        assert_eq!(out[0], states[0]);
        assert_eq!(out[8], states[2]);
        assert!(out.contains(&states[1]));
        let out = interpolate(states.clone(), 0, 0.5);
        // 2 pieces on the first segment, 6 on the second: 8 segments, 9 states.
        assert_eq!(out.len(), 9);
        assert_eq!(interpolate(states.clone(), 2, 0.1), states);
    }

    #[test]
    fn full_connectivity_counts() {
        assert_eq!(neighbour_count(2, Connectivity::Full), 8);
        assert_eq!(neighbour_count(3, Connectivity::Full), 26);
        assert_eq!(neighbour_count(3, Connectivity::Axis), 6);
        assert_eq!(neighbour_count(200, Connectivity::Full), usize::MAX);
    }

    #[test]
    fn coordinate_hash_is_fixed() {
        // No per-process random state: the same coordinates hash the same in every run.
        assert_eq!(hash_coords(&[1, -2, 3]), hash_coords(&[1, -2, 3]));
        assert_ne!(hash_coords(&[1, -2, 3]), hash_coords(&[3, -2, 1]));
    }
}
