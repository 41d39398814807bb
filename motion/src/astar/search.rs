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

/// The search's heuristic: the weighted lower bound on the remaining cost to the nearest goal
/// state ([`to_goal_state`]), or for a region its weighted distance beyond the threshold (or 0).
struct Heuristic<'a> {
    goal: &'a LatticeGoal,
    goals: &'a [&'a [f64]],
    weight: f64,
    region: RegionHeuristic,
    connectivity: Connectivity,
    step: f64,
}

/// Up to this many joints the heuristic is the exact free-space cost (at most `3^n` corners
/// tried);
/// above, the cheaper box bound.
const EXACT_HEURISTIC_MAX_DIM: usize = 4;

/// The lattice norm of `d` (in units of its coordinates): the cost of the cheapest lattice
/// path along offset `d` in free space. For the full lattice, with `|d_i|` sorted in
/// decreasing order, `sum_k |d|_k (sqrt(k) - sqrt(k - 1))` (a move changing `k` coordinates by
/// one step costs `sqrt(k)` steps: the octile distance in 2-D); for the axis lattice `sum_i
/// |d_i|`. Both are norms (the first an ordered weighted sum with decreasing weights) in which
/// each lattice edge costs exactly its length.
fn lattice_norm(d: &mut [f64], connectivity: Connectivity) -> f64 {
    match connectivity {
        Connectivity::Axis => d.iter().map(|x| x.abs()).sum(),
        Connectivity::Full => {
            for x in d.iter_mut() {
                *x = x.abs();
            }
            d.sort_unstable_by(|a, b| b.total_cmp(a));
            d.iter()
                .enumerate()
                .map(|(k, x)| x * (((k + 1) as f64).sqrt() - (k as f64).sqrt()))
                .sum()
        }
    }
}

/// A lower bound on the cost of any path from lattice node `q` to goal state `g`: lattice
/// edges to a node `c` within one step of `g` in every joint (a corner of the cell holding
/// `g`), then the straight final edge `c -> g`.
///
/// - Up to [`EXACT_HEURISTIC_MAX_DIM`] joints it is that cost in free space, exactly: the
///   least over the corners of [`lattice_norm`]`(c - q) + |c - g|`.
/// - Above, the larger of the Euclidean distance `|q - g|` and the lattice norm of the
///   offset to the corners' box (`max(|q_i - g_i| - step, 0)` per joint).
///
/// Every form is a shortest-path cost in a relaxation of the search's graph (obstacles
/// removed), or a norm distance to a point or a convex set in a norm where each lattice edge
/// costs its length, so each is admissible and consistent: A* still returns the shortest
/// lattice path, and in free space it expands little more than the path itself, where the
/// Euclidean bound alone leaves a wide band of nodes whose lattice detour it underestimates.
fn to_goal_state(q: &[f64], g: &[f64], connectivity: Connectivity, step: f64) -> f64 {
    let n = q.len();
    let mut buf = [0.0_f64; 16];
    let mut heap = Vec::new();
    let d: &mut [f64] = if n <= buf.len() {
        &mut buf[..n]
    } else {
        heap.resize(n, 0.0);
        &mut heap
    };
    if n <= EXACT_HEURISTIC_MAX_DIM {
        // Per joint, the lattice offsets (in steps) within one step of g: the two bracketing
        // it, or when g lies on the lattice in that joint, it and its two neighbours.
        let mut options = [[0.0_f64; 3]; EXACT_HEURISTIC_MAX_DIM];
        let mut counts = [0usize; EXACT_HEURISTIC_MAX_DIM];
        for i in 0..n {
            let t = (g[i] - q[i]) / step;
            let r = t.round();
            if (t - r).abs() <= EPS * t.abs().max(1.0) {
                options[i] = [r - 1.0, r, r + 1.0];
                counts[i] = 3;
            } else {
                options[i] = [t.floor(), t.floor() + 1.0, 0.0];
                counts[i] = 2;
            }
        }
        let total: usize = counts[..n].iter().product();
        let mut best = f64::INFINITY;
        for corner in 0..total {
            let mut c = corner;
            let mut last = 0.0;
            for i in 0..n {
                let k = options[i][c % counts[i]];
                c /= counts[i];
                d[i] = k * step;
                let r = q[i] + k * step - g[i];
                last += r * r;
            }
            best = best.min(lattice_norm(d, connectivity) + last.sqrt());
        }
        return best;
    }
    for ((x, a), b) in d.iter_mut().zip(q).zip(g) {
        *x = ((a - b).abs() - step).max(0.0);
    }
    distance(q, g).max(lattice_norm(d, connectivity))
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
                        .map(|g| to_goal_state(q, g, self.connectivity, self.step))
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
            connectivity: self.params.connectivity,
            step: self.params.step,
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

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;

    /// Exact remaining costs on a free lattice of `(2m+1)^n` nodes of spacing `step` around
    /// the origin: relaxation backwards from the goal `g` until nothing changes, the final
    /// edges from the nodes within one step of `g` costing their Euclidean length (the
    /// search's goal rule).
    fn free_costs(g: &[f64], m: i32, step: f64, c: Connectivity) -> HashMap<Vec<i32>, f64> {
        let n = g.len();
        let (offsets, lengths) = neighbour_offsets(n, c, step);
        let point = |k: &[i32]| k.iter().map(|&x| f64::from(x) * step).collect::<Vec<_>>();
        let side = (2 * m + 1) as usize;
        let all: Vec<Vec<i32>> = (0..side.pow(n as u32))
            .map(|mut code| {
                (0..n)
                    .map(|_| {
                        let x = (code % side) as i32 - m;
                        code /= side;
                        x
                    })
                    .collect()
            })
            .collect();
        let mut cost: HashMap<Vec<i32>, f64> = HashMap::new();
        for k in &all {
            let q = point(k);
            if q.iter()
                .zip(g)
                .all(|(x, y)| (x - y).abs() <= step * (1.0 + EPS))
            {
                cost.insert(k.clone(), distance(&q, g));
            }
        }
        loop {
            let mut changed = false;
            for k in &all {
                let mut best = cost.get(k).copied().unwrap_or(f64::INFINITY);
                for (o, len) in offsets.chunks_exact(n).zip(&lengths) {
                    let nb: Vec<i32> = k.iter().zip(o).map(|(a, b)| a + b).collect();
                    if let Some(c) = cost.get(&nb) {
                        best = best.min(c + len);
                    }
                }
                if best < cost.get(k).copied().unwrap_or(f64::INFINITY) - 1e-15 {
                    cost.insert(k.clone(), best);
                    changed = true;
                }
            }
            if !changed {
                return cost;
            }
        }
    }

    /// Checks `to_goal_state` against the exact costs of [`free_costs`]: never above them,
    /// consistent along every edge; returns (nodes, nodes where it is exact, nodes where it
    /// beats the Euclidean distance).
    fn check(g: &[f64], m: i32, step: f64, c: Connectivity) -> (usize, usize, usize) {
        let n = g.len();
        let exact = free_costs(g, m, step, c);
        let (offsets, lengths) = neighbour_offsets(n, c, step);
        let point = |k: &[i32]| k.iter().map(|&x| f64::from(x) * step).collect::<Vec<_>>();
        let h = |k: &[i32]| to_goal_state(&point(k), g, c, step);
        let (mut equal, mut tighter) = (0, 0);
        for (k, cost) in &exact {
            let hk = h(k);
            assert!(hk <= cost + 1e-12, "{c:?} at {k:?}: h {hk} > cost {cost}");
            if hk >= cost - 1e-9 {
                equal += 1;
            }
            if hk > distance(&point(k), g) + 1e-9 {
                tighter += 1;
            }
            for (o, len) in offsets.chunks_exact(n).zip(&lengths) {
                let nb: Vec<i32> = k.iter().zip(o).map(|(a, b)| a + b).collect();
                if exact.contains_key(&nb) {
                    assert!(hk <= len + h(&nb) + 1e-12, "{c:?}: inconsistent at {k:?}");
                }
            }
        }
        (exact.len(), equal, tighter)
    }

    #[test]
    fn up_to_four_joints_the_heuristic_is_the_exact_free_space_cost() {
        for g in [[0.237, -0.141, 0.052], [0.2, 0.0, -0.1]] {
            for c in [Connectivity::Full, Connectivity::Axis] {
                let (nodes, equal, tighter) = check(&g, 6, 0.1, c);
                assert_eq!(equal, nodes, "{c:?}, goal {g:?}");
                assert!(
                    tighter > nodes / 2,
                    "{c:?}: beats Euclid at {tighter} of {nodes}"
                );
            }
        }
    }

    #[test]
    fn above_four_joints_the_box_bound_is_admissible_and_consistent() {
        let g = [0.13, -0.07, 0.21, 0.0, -0.18];
        for c in [Connectivity::Full, Connectivity::Axis] {
            let (nodes, _, tighter) = check(&g, 2, 0.1, c);
            assert_eq!(nodes, 5usize.pow(5));
            // Its lattice term binds away from the goal (axis lattice) or not at all on so
            // small a lattice (full): it only has to stay below the cost.
            if c == Connectivity::Axis {
                assert!(tighter > 0, "{c:?}");
            }
        }
    }
}
