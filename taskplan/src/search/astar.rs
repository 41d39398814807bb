//! Eager best-first search: A* (f = g + h), weighted A* (f = g + w·h) and greedy best-first
//! search (f = h), the latter optionally with a second open list for preferred operators that is
//! alternated with the main one (Fast Downward's dual queue).

use super::open::AlternatingOpen;
use super::space::{SearchSpace, StateId};
use super::{Limits, Search, SearchOutcome, SearchStats, exhausted};
use crate::heuristic::Heuristic;
use crate::task::{Cost, Task};

/// Eager best-first search with f = g_weight·g + h_weight·h.
#[derive(Debug, Clone)]
pub struct BestFirst {
    name: &'static str,
    g_weight: Cost,
    h_weight: Cost,
    reopen: bool,
    preferred: bool,
}

impl BestFirst {
    /// A*: optimal with an admissible heuristic (closed nodes are reopened when a cheaper path
    /// is found, so inconsistent admissible heuristics such as LM-cut stay optimal).
    pub fn astar() -> BestFirst {
        BestFirst {
            name: "astar",
            g_weight: 1,
            h_weight: 1,
            reopen: true,
            preferred: false,
        }
    }
    /// Weighted A* with weight `w` (cost at most `w` times optimal with an admissible heuristic).
    pub fn wastar(w: Cost) -> BestFirst {
        BestFirst {
            name: "wastar",
            g_weight: 1,
            h_weight: w,
            reopen: true,
            preferred: false,
        }
    }
    /// Eager greedy best-first search; `preferred` adds the preferred-operator queue.
    pub fn gbfs(preferred: bool) -> BestFirst {
        BestFirst {
            name: "gbfs",
            g_weight: 0,
            h_weight: 1,
            reopen: false,
            preferred,
        }
    }
}

/// Open-list entry: (f, h, insertion counter, state).
type Key = (Cost, Cost, u64, StateId);

impl Search for BestFirst {
    fn name(&self) -> &'static str {
        self.name
    }
    fn search(
        &mut self,
        task: &Task,
        h: &mut dyn Heuristic,
        limits: &Limits,
        stats: &mut SearchStats,
    ) -> SearchOutcome {
        let mut space = SearchSpace::new(task.num_facts());
        let mut hval: Vec<Cost> = Vec::new();
        let mut open: AlternatingOpen<Key> = AlternatingOpen::new(self.preferred);
        let mut counter = 0u64;
        let (root, _) = space.insert(&task.init, None, None, 0);
        stats.evaluated += 1;
        let Some(h0) = h.estimate(&task.init) else {
            return SearchOutcome::Unsolvable(
                "the initial state is a dead end (the goal is unreachable even ignoring deletes)"
                    .into(),
            );
        };
        hval.push(h0);
        open.push((self.h_weight * h0, h0, 0, root), false);
        let mut succ = Vec::new();
        let mut best_h = h0;
        let mut pref_mask: Vec<bool> = vec![false; task.operators.len()];
        loop {
            if let Some(o) = limits.check(stats.expanded, space.len()) {
                stats.states = space.len() as u64;
                return o;
            }
            let Some((f, _, _, id)) = open.pop() else {
                stats.states = space.len() as u64;
                return exhausted(stats);
            };
            let g = space.g[id as usize];
            if space.closed[id as usize] {
                continue;
            }
            if f != self.g_weight * g + self.h_weight * hval[id as usize] {
                continue; // stale entry
            }
            space.closed[id as usize] = true;
            let s = space.state(id);
            if task.is_goal(&s) {
                stats.states = space.len() as u64;
                return SearchOutcome::Solved(space.path(id));
            }
            stats.expanded += 1;
            // preferred operators of this state (computed when it was evaluated)
            if self.preferred {
                stats.evaluated += 1;
                h.estimate(&s);
                for &p in h.preferred() {
                    pref_mask[p] = true;
                }
            }
            task.applicable_ops(&s, &mut succ);
            for &o in &succ {
                stats.generated += 1;
                let t = task.apply(o, &s);
                let ng = g + task.operators[o].cost;
                let (sid, new) = space.insert(&t, Some(id), Some(o), ng);
                if new {
                    stats.evaluated += 1;
                    let hv = h.estimate(&t);
                    hval.push(hv.unwrap_or(Cost::MAX));
                    let Some(hv) = hv else {
                        space.closed[sid as usize] = true;
                        continue;
                    };
                    if hv < best_h {
                        best_h = hv;
                        open.boost();
                    }
                    counter += 1;
                    let key = (self.g_weight * ng + self.h_weight * hv, hv, counter, sid);
                    open.push(key, pref_mask[o]);
                } else if self.reopen
                    && ng < space.g[sid as usize]
                    && hval[sid as usize] != Cost::MAX
                {
                    space.g[sid as usize] = ng;
                    space.parent[sid as usize] = id;
                    space.op[sid as usize] = o as u32;
                    space.closed[sid as usize] = false;
                    counter += 1;
                    let hv = hval[sid as usize];
                    open.push(
                        (self.g_weight * ng + self.h_weight * hv, hv, counter, sid),
                        false,
                    );
                }
            }
            if self.preferred {
                for &p in h.preferred() {
                    pref_mask[p] = false;
                }
            }
        }
    }
}
