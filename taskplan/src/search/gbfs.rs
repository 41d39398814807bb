//! Lazy greedy best-first search (Fast Downward's `lazy_greedy`): successors enter the open list
//! with their parent's heuristic value and are evaluated only when popped. With preferred
//! operators, successors reached by them also go to a second open list that alternates with the
//! main one.

use super::open::AlternatingOpen;
use super::space::SearchSpace;
use super::{Limits, Search, SearchOutcome, SearchStats, exhausted};
use crate::heuristic::Heuristic;
use crate::task::{Cost, Task};

/// Open-list entry: (h of parent, insertion counter, parent id, operator).
type Entry = (Cost, u64, u32, u32);

/// Lazy GBFS.
#[derive(Debug, Clone)]
pub struct LazyGbfs {
    preferred: bool,
}

impl LazyGbfs {
    /// `preferred`: use the heuristic's preferred operators in a second queue.
    pub fn new(preferred: bool) -> LazyGbfs {
        LazyGbfs { preferred }
    }
}

impl Search for LazyGbfs {
    fn name(&self) -> &'static str {
        "lazy-gbfs"
    }
    fn search(
        &mut self,
        task: &Task,
        h: &mut dyn Heuristic,
        limits: &Limits,
        stats: &mut SearchStats,
    ) -> SearchOutcome {
        let mut space = SearchSpace::new(task.num_facts());
        let mut open: AlternatingOpen<Entry> = AlternatingOpen::new(self.preferred);
        let mut counter = 0u64;
        let mut succ = Vec::new();
        let mut pref = vec![false; task.operators.len()];
        let mut best_h = Cost::MAX;
        let (root, _) = space.insert(&task.init, None, None, 0);
        let mut current = Some((root, task.init.clone()));
        loop {
            if let Some((id, s)) = current.take()
                && !space.closed[id as usize]
            {
                {
                    space.closed[id as usize] = true;
                    stats.evaluated += 1;
                    if let Some(hv) = h.estimate(&s) {
                        if hv < best_h {
                            best_h = hv;
                            open.boost();
                        }
                        if task.is_goal(&s) {
                            stats.states = space.len() as u64;
                            return SearchOutcome::Solved(space.path(id));
                        }
                        stats.expanded += 1;
                        if let Some(o) = limits.check(stats.expanded, space.len()) {
                            stats.states = space.len() as u64;
                            return o;
                        }
                        if self.preferred {
                            for &p in h.preferred() {
                                pref[p] = true;
                            }
                        }
                        task.applicable_ops(&s, &mut succ);
                        for &o in &succ {
                            counter += 1;
                            stats.generated += 1;
                            open.push((hv, counter, id, o as u32), pref[o]);
                        }
                        if self.preferred {
                            for &p in h.preferred() {
                                pref[p] = false;
                            }
                        }
                    } else if id == root {
                        return SearchOutcome::Unsolvable("the initial state is a dead end (the goal is unreachable even ignoring deletes)".into());
                    }
                }
            }
            let Some((_, _, pid, o)) = open.pop() else {
                stats.states = space.len() as u64;
                return exhausted(stats);
            };
            let ps = space.state(pid);
            let t = task.apply(o as usize, &ps);
            let g = space.g[pid as usize] + task.operators[o as usize].cost;
            let (sid, new) = space.insert(&t, Some(pid), Some(o as usize), g);
            if new {
                current = Some((sid, t));
            }
        }
    }
}
