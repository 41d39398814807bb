//! The lazy A* over the lattice: nodes and edges checked when popped, a blocked edge's node
//! re-parented to its best closed neighbour (see the module docs of [`super`]).
use std::collections::BinaryHeap;
use std::time::{Duration, Instant};

use super::graph::{Entry, GOAL_BIT, Graph, Validity};
use super::{
    Checker, Connectivity, EPS, LatticeGoal, Params, RegionHeuristic, call, distance,
    neighbour_count,
};
use crate::bounds::JointBounds;
use crate::error::MotionError;
use crate::outcome::PlanOutcome;

/// What a search found: a path (start first), or why there is none.
pub(super) enum Found {
    Path(Vec<Vec<f64>>),
    Outcome(PlanOutcome),
}

/// One search's lattice, open list and counters.
pub(super) struct Search<'a> {
    pub(super) bounds: &'a JointBounds,
    pub(super) params: &'a Params,
    pub(super) start: &'a [f64],
    pub(super) graph: Graph,
    pub(super) heap: BinaryHeap<Entry>,
    pub(super) expansions: u64,
}

/// The neighbour offsets of a node (`dim` coordinates each, in a fixed order) and their
/// lengths.
fn neighbour_offsets(dim: usize, connectivity: Connectivity, step: f64) -> (Vec<i32>, Vec<f64>) {
    let mut offsets: Vec<i32> = Vec::new();
    match connectivity {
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
    let lengths = offsets
        .chunks_exact(dim)
        .map(|o| step * (o.iter().filter(|&&x| x != 0).count() as f64).sqrt())
        .collect();
    (offsets, lengths)
}

/// The search's heuristic: the weighted distance to the nearest goal state, or for a region
/// its weighted distance beyond the threshold (or 0).
struct Heuristic<'a> {
    goal: &'a LatticeGoal,
    goals: &'a [&'a [f64]],
    weight: f64,
    region: RegionHeuristic,
}

impl Heuristic<'_> {
    /// `None` when a region's distance is NaN (the search aborts).
    fn at(&self, q: &[f64]) -> Result<Option<f64>, MotionError> {
        match self.goal {
            LatticeGoal::States(_) => Ok(Some(
                self.weight
                    * self
                        .goals
                        .iter()
                        .map(|g| distance(q, g))
                        .fold(f64::INFINITY, f64::min),
            )),
            LatticeGoal::Region {
                distance,
                threshold,
            } => match self.region {
                RegionHeuristic::Zero => Ok(Some(0.0)),
                RegionHeuristic::Distance => {
                    let d = call("goal distance", || distance(q))?;
                    Ok((!d.is_nan()).then(|| self.weight * (d - threshold).max(0.0)))
                }
            },
        }
    }
}

/// The goal states reached so far: the best cost to each and the node it is reached from.
struct GoalEntries {
    g: Vec<f64>,
    parent: Vec<u32>,
}

/// Reusable state buffers of one search.
struct Scratch {
    /// The popped node's state.
    u: Vec<f64>,
    /// A parent candidate's state.
    p: Vec<f64>,
    /// A neighbour's state.
    v: Vec<f64>,
    /// A neighbour's lattice coordinates.
    k: Vec<i32>,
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
            self.point_of(u, &mut q);
            states.push(q);
            u = self.graph.parent[u as usize];
        }
        states.reverse();
        states
    }

    /// The goal states that are in bounds and valid (empty for a region); `Err` with the
    /// outcome when the start or every goal state is invalid.
    fn valid_goals<'g>(
        &self,
        goal: &'g LatticeGoal,
        checker: &mut Checker<'_>,
    ) -> Result<Result<Vec<&'g [f64]>, PlanOutcome>, MotionError> {
        if !self.in_bounds(self.start) || !checker.state(self.start)? {
            return Ok(Err(PlanOutcome::InvalidStart));
        }
        let LatticeGoal::States(qs) = goal else {
            return Ok(Ok(Vec::new()));
        };
        let mut kept = Vec::new();
        for q in qs {
            if self.in_bounds(q) && checker.state(q)? {
                kept.push(q.as_slice());
            }
        }
        Ok(if kept.is_empty() {
            Err(PlanOutcome::InvalidGoal)
        } else {
            Ok(kept)
        })
    }

    /// Runs the search from the start towards `goal` until a path is found, the open list is
    /// empty (`Infeasible`), `limit` expansions or `time_limit` pass (`Timeout`).
    pub(super) fn run(
        &mut self,
        goal: &LatticeGoal,
        checker: &mut Checker<'_>,
        t0: Instant,
        time_limit: Duration,
        limit: u64,
    ) -> Result<Found, MotionError> {
        let dim = self.start.len();
        let goals = match self.valid_goals(goal, checker)? {
            Ok(g) => g,
            Err(outcome) => return Ok(Found::Outcome(outcome)),
        };
        let (offsets, lengths) = neighbour_offsets(dim, self.params.connectivity, self.params.step);
        let heuristic = Heuristic {
            goal,
            goals: &goals,
            weight: self.params.heuristic_weight,
            region: self.params.region_heuristic,
        };
        let s = self.graph.find_or_insert(&vec![0; dim]);
        self.graph.g[s as usize] = 0.0;
        self.graph.validity[s as usize] = Validity::Valid;
        let Some(h0) = heuristic.at(self.start)? else {
            return Ok(Found::Outcome(PlanOutcome::Abort));
        };
        self.graph.h[s as usize] = h0;
        self.heap.push(Entry {
            f: h0,
            g: 0.0,
            id: s,
        });
        let mut reached = GoalEntries {
            g: vec![f64::INFINITY; goals.len()],
            parent: vec![u32::MAX; goals.len()],
        };
        let mut scratch = Scratch {
            u: vec![0.0; dim],
            p: vec![0.0; dim],
            v: vec![0.0; dim],
            k: vec![0; dim],
        };
        let mut pops: u64 = 0;
        while let Some(e) = self.heap.pop() {
            if e.id & GOAL_BIT != 0 {
                let k = (e.id & !GOAL_BIT) as usize;
                if e.g > reached.g[k] {
                    continue;
                }
                let mut states = self.path_to(reached.parent[k]);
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
            let mut q = std::mem::take(&mut scratch.u);
            self.point_of(e.id, &mut q);
            scratch.u = q;
            if self.graph.validity[u] == Validity::Unknown {
                // Lazy state evaluation too: a node is tested when it is first popped.
                if checker.state(&scratch.u)? {
                    self.graph.validity[u] = Validity::Valid;
                } else {
                    self.graph.validity[u] = Validity::Invalid;
                    self.graph.g[u] = f64::INFINITY;
                    continue;
                }
            }
            if u != 0
                && !self.graph.verified[u]
                && !self.verify_parent(e.id, checker, &offsets, &lengths, &mut scratch)?
            {
                continue;
            }
            self.graph.closed[u] = true;
            self.expansions += 1;
            if let Some(found) =
                self.reach_goals(e.id, goal, &goals, &mut reached, checker, &scratch.u)?
            {
                return Ok(found);
            }
            if let Some(outcome) =
                self.expand(e.id, &offsets, &lengths, &heuristic, &mut scratch)?
            {
                return Ok(Found::Outcome(outcome));
            }
        }
        Ok(Found::Outcome(PlanOutcome::Infeasible))
    }

    /// Lazy edge evaluation of node `id` (its state in `scratch.u`): the edge from its parent
    /// is checked only now that the node is the best open one. If it is blocked, the node's
    /// best closed neighbour with a free edge becomes its parent (edges to it are tried in
    /// order of cost), and it goes back into the open list at that cost; with none, it waits
    /// for a neighbour closed later. Blocked edges only raise costs, so the search stays A* on
    /// the same graph. Whether the node may be closed now.
    fn verify_parent(
        &mut self,
        id: u32,
        checker: &mut Checker<'_>,
        offsets: &[i32],
        lengths: &[f64],
        scratch: &mut Scratch,
    ) -> Result<bool, MotionError> {
        let dim = self.start.len();
        let u = id as usize;
        let p = self.graph.parent[u];
        self.point_of(p, &mut scratch.p);
        if checker.edge(&scratch.p, &scratch.u)? {
            self.graph.verified[u] = true;
            return Ok(true);
        }
        let mut candidates: Vec<(f64, u32)> = Vec::new();
        for (o, len) in offsets.chunks_exact(dim).zip(lengths) {
            for ((x, a), b) in scratch.k.iter_mut().zip(self.graph.coords(id)).zip(o) {
                *x = a + b;
            }
            if let Some(w) = self.graph.find(&scratch.k)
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
            self.point_of(w, &mut scratch.p);
            if checker.edge(&scratch.p, &scratch.u)? {
                self.graph.g[u] = c;
                self.graph.parent[u] = w;
                self.graph.verified[u] = true;
                self.heap.push(Entry {
                    f: c + self.graph.h[u],
                    g: c,
                    id,
                });
                break;
            }
        }
        Ok(false)
    }

    /// After closing node `id` (state `qu`): a region goal ends the search when the node is
    /// in it; goal states within one lattice step with a free edge are pushed as goal entries
    /// at their cost.
    fn reach_goals(
        &mut self,
        id: u32,
        goal: &LatticeGoal,
        goals: &[&[f64]],
        reached: &mut GoalEntries,
        checker: &mut Checker<'_>,
        qu: &[f64],
    ) -> Result<Option<Found>, MotionError> {
        let step = self.params.step;
        let gu = self.graph.g[id as usize];
        match goal {
            LatticeGoal::Region {
                distance,
                threshold,
            } => {
                let d = call("goal distance", || distance(qu))?;
                if d.is_nan() {
                    return Ok(Some(Found::Outcome(PlanOutcome::Abort)));
                }
                if d <= *threshold {
                    return Ok(Some(Found::Path(self.path_to(id))));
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
                    let c = gu + distance(qu, g);
                    if c < reached.g[k] && (qu == *g || checker.edge(qu, g)?) {
                        reached.g[k] = c;
                        reached.parent[k] = id;
                        self.heap.push(Entry {
                            f: c,
                            g: c,
                            id: GOAL_BIT | k as u32,
                        });
                    }
                }
            }
        }
        Ok(None)
    }

    /// Relaxes the neighbours of closed node `id`; `Some(Abort)` when the heuristic of one is
    /// NaN.
    fn expand(
        &mut self,
        id: u32,
        offsets: &[i32],
        lengths: &[f64],
        heuristic: &Heuristic<'_>,
        scratch: &mut Scratch,
    ) -> Result<Option<PlanOutcome>, MotionError> {
        let dim = self.start.len();
        let gu = self.graph.g[id as usize];
        for (o, len) in offsets.chunks_exact(dim).zip(lengths) {
            for ((x, a), b) in scratch.k.iter_mut().zip(self.graph.coords(id)).zip(o) {
                *x = a + b;
            }
            self.point(&scratch.k, &mut scratch.v);
            if !self.in_bounds(&scratch.v) {
                continue;
            }
            let v = self.graph.find_or_insert(&scratch.k) as usize;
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
                match heuristic.at(&scratch.v)? {
                    Some(x) => h = x,
                    None => return Ok(Some(PlanOutcome::Abort)),
                }
                self.graph.h[v] = h;
            }
            self.graph.g[v] = c;
            self.graph.parent[v] = id;
            self.graph.verified[v] = false;
            self.heap.push(Entry {
                f: c + h,
                g: c,
                id: v as u32,
            });
        }
        Ok(None)
    }
}
