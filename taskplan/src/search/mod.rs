//! Searches. "Unsolvable", "out of time" and "out of memory" are [`SearchOutcome`]s, not errors.

mod astar;
mod ehc;
mod gbfs;
mod open;
pub mod space;

pub use astar::BestFirst;
pub use ehc::EnforcedHillClimbing;
pub use gbfs::LazyGbfs;

use crate::heuristic::Heuristic;
use crate::task::{Cost, OpId, Task};
use std::time::{Duration, Instant};

/// How a search ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SearchOutcome {
    /// A plan (operator ids in order).
    Solved(Vec<OpId>),
    /// Proved unsolvable; the reason says how.
    Unsolvable(String),
    /// The time limit was reached.
    OutOfTime,
    /// The state limit was reached.
    OutOfMemory,
}

/// Counters of one search.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct SearchStats {
    /// States expanded.
    pub expanded: u64,
    /// States generated (successors created, duplicates included).
    pub generated: u64,
    /// Heuristic evaluations.
    pub evaluated: u64,
    /// States registered.
    pub states: u64,
}

/// Resource limits of a search.
#[derive(Debug, Clone)]
pub struct Limits {
    /// Stop with [`SearchOutcome::OutOfTime`] after this instant.
    pub deadline: Option<Instant>,
    /// Stop with [`SearchOutcome::OutOfMemory`] when more states than this are registered.
    pub max_states: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            deadline: None,
            max_states: 20_000_000,
        }
    }
}

impl Limits {
    /// Limits with a time budget from now.
    pub fn with_time(t: Duration) -> Limits {
        Limits {
            deadline: Some(Instant::now() + t),
            ..Default::default()
        }
    }
    pub(crate) fn check(&self, expanded: u64, states: usize) -> Option<SearchOutcome> {
        if states > self.max_states {
            return Some(SearchOutcome::OutOfMemory);
        }
        if expanded.is_multiple_of(128) && self.deadline.is_some_and(|d| Instant::now() >= d) {
            return Some(SearchOutcome::OutOfTime);
        }
        None
    }
}

/// A search algorithm.
pub trait Search {
    /// Registry name.
    fn name(&self) -> &'static str;
    /// Searches `task` guided by `h`.
    fn search(
        &mut self,
        task: &Task,
        h: &mut dyn Heuristic,
        limits: &Limits,
        stats: &mut SearchStats,
    ) -> SearchOutcome;
}

impl std::fmt::Debug for dyn Search + '_ {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Search({})", self.name())
    }
}

/// Sum of the operator costs of a plan.
pub fn plan_cost(task: &Task, plan: &[OpId]) -> Cost {
    plan.iter().map(|&o| task.operators[o].cost).sum()
}

pub(crate) fn exhausted(stats: &SearchStats) -> SearchOutcome {
    SearchOutcome::Unsolvable(format!(
        "the search space is exhausted: all {} reachable states (not pruned as dead ends) were expanded",
        stats.expanded
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heuristic::{HFf, LmCut};

    #[test]
    fn every_search_solves_a_line() {
        let t = crate::heuristic::tests::line(6);
        let searches: Vec<Box<dyn Search>> = vec![
            Box::new(BestFirst::astar()),
            Box::new(BestFirst::wastar(3)),
            Box::new(BestFirst::gbfs(true)),
            Box::new(LazyGbfs::new(true)),
            Box::new(EnforcedHillClimbing::default()),
        ];
        for mut s in searches {
            let mut h = HFf::new(&t);
            let mut st = SearchStats::default();
            let SearchOutcome::Solved(p) = s.search(&t, &mut h, &Limits::default(), &mut st) else {
                panic!("{} failed", s.name())
            };
            assert_eq!(p.len(), 5, "{}", s.name());
            let mut state = t.init.clone();
            for &o in &p {
                assert!(t.applicable(o, &state));
                state = t.apply(o, &state);
            }
            assert!(t.is_goal(&state));
        }
        let mut st = SearchStats::default();
        let out = BestFirst::astar().search(&t, &mut LmCut::new(&t), &Limits::default(), &mut st);
        assert!(matches!(out, SearchOutcome::Solved(p) if p.len() == 5));
    }

    #[test]
    fn zero_time_limit_is_out_of_time() {
        let t = crate::heuristic::tests::line(400);
        let mut st = SearchStats::default();
        let lim = Limits {
            deadline: Some(Instant::now()),
            ..Default::default()
        };
        let out =
            BestFirst::astar().search(&t, &mut crate::heuristic::Blind::new(&t), &lim, &mut st);
        assert_eq!(out, SearchOutcome::OutOfTime);
    }
}
