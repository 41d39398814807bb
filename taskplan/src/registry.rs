//! The table of searches and heuristics, chosen by name (like pyperplan's `SEARCHES` and
//! `HEURISTICS`), each with its documented properties (like Fast Downward's plugin docs).

use crate::error::Error;
use crate::heuristic::{Blind, GoalCount, HAdd, HFf, HMax, Heuristic, LmCut};
use crate::search::{BestFirst, EnforcedHillClimbing, LazyGbfs, Search};
use crate::task::{Cost, Task};
use std::fmt::Write;

/// A heuristic of the registry.
#[derive(Debug, Clone, Copy)]
pub struct HeuristicEntry {
    /// Name used on the command line.
    pub name: &'static str,
    /// One line of description.
    pub description: &'static str,
    /// Never overestimates the optimal cost.
    pub admissible: bool,
    /// Consistent (monotone).
    pub consistent: bool,
    /// Computes preferred (helpful) operators.
    pub preferred_operators: bool,
    /// Constructor.
    pub build: fn(&Task) -> Box<dyn Heuristic>,
}

/// Options of the searches.
#[derive(Debug, Clone, Copy)]
pub struct SearchOptions {
    /// Weight of weighted A*.
    pub weight: Cost,
    /// Whether GBFS variants use preferred operators.
    pub preferred: bool,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            weight: 5,
            preferred: true,
        }
    }
}

/// A search of the registry.
#[derive(Debug, Clone, Copy)]
pub struct SearchEntry {
    /// Name used on the command line.
    pub name: &'static str,
    /// One line of description.
    pub description: &'static str,
    /// Finds a plan whenever one exists (given time and memory) and proves unsolvability.
    pub complete: bool,
    /// Returns cost-optimal plans with an admissible heuristic.
    pub optimal: bool,
    /// Uses the heuristic's preferred operators.
    pub uses_preferred: bool,
    /// Constructor.
    pub build: fn(&SearchOptions) -> Box<dyn Search>,
}

/// All heuristics.
pub const HEURISTICS: &[HeuristicEntry] = &[
    HeuristicEntry {
        name: "blind",
        description: "0 at goal states, else the cheapest operator cost",
        admissible: true,
        consistent: true,
        preferred_operators: false,
        build: |t| Box::new(Blind::new(t)),
    },
    HeuristicEntry {
        name: "goalcount",
        description: "number of unsatisfied goal facts",
        admissible: false,
        consistent: false,
        preferred_operators: false,
        build: |t| Box::new(GoalCount::new(t)),
    },
    HeuristicEntry {
        name: "hmax",
        description: "h_max: max-cost delete relaxation (Bonet & Geffner)",
        admissible: true,
        consistent: true,
        preferred_operators: false,
        build: |t| Box::new(HMax::new(t)),
    },
    HeuristicEntry {
        name: "hadd",
        description: "h_add: additive delete relaxation (Bonet & Geffner)",
        admissible: false,
        consistent: false,
        preferred_operators: false,
        build: |t| Box::new(HAdd::new(t)),
    },
    HeuristicEntry {
        name: "hff",
        description: "h_FF: relaxed plan cost from h_add supporters; helpful actions as preferred operators (Hoffmann & Nebel)",
        admissible: false,
        consistent: false,
        preferred_operators: true,
        build: |t| Box::new(HFf::new(t)),
    },
    HeuristicEntry {
        name: "hff-plus1",
        description: "h_FF with every action cost + 1 (LAMA's cost adaptation; avoids zero-cost plateaus, same ranking as hff on unit-cost tasks)",
        admissible: false,
        consistent: false,
        preferred_operators: true,
        build: |t| Box::new(HFf::plus_one(t)),
    },
    HeuristicEntry {
        name: "lmcut",
        description: "LM-cut: landmark cuts with cost partitioning (Helmert & Domshlak)",
        admissible: true,
        consistent: false,
        preferred_operators: false,
        build: |t| Box::new(LmCut::new(t)),
    },
];

/// All searches.
pub const SEARCHES: &[SearchEntry] = &[
    SearchEntry {
        name: "astar",
        description: "A*: f = g + h, reopening closed nodes",
        complete: true,
        optimal: true,
        uses_preferred: false,
        build: |_| Box::new(BestFirst::astar()),
    },
    SearchEntry {
        name: "wastar",
        description: "weighted A*: f = g + w*h (w = 5 by default)",
        complete: true,
        optimal: false,
        uses_preferred: false,
        build: |o| Box::new(BestFirst::wastar(o.weight)),
    },
    SearchEntry {
        name: "gbfs",
        description: "eager greedy best-first search, preferred-operator queue alternated",
        complete: true,
        optimal: false,
        uses_preferred: true,
        build: |o| Box::new(BestFirst::gbfs(o.preferred)),
    },
    SearchEntry {
        name: "lazy-gbfs",
        description: "lazy greedy best-first search (Fast Downward lazy_greedy), preferred-operator queue",
        complete: true,
        optimal: false,
        uses_preferred: true,
        build: |o| Box::new(LazyGbfs::new(o.preferred)),
    },
    SearchEntry {
        name: "ehc",
        description: "enforced hill-climbing with helpful actions, falling back to eager GBFS (FF)",
        complete: true,
        optimal: false,
        uses_preferred: true,
        build: |_| Box::new(EnforcedHillClimbing::default()),
    },
];

/// Canonical form of a registry name: lower case, `-` and `_` ignored, so `lazy-gbfs`,
/// `lazy_gbfs` and `goal_count`/`goalcount` all match.
fn canonical(name: &str) -> String {
    name.chars()
        .filter(|c| *c != '-' && *c != '_')
        .flat_map(char::to_lowercase)
        .collect()
}

/// Builds the heuristic called `name` for `task`. Names match ignoring case, `-` and `_`
/// (`goal_count`, `goal-count` and `goalcount` are one name).
pub fn heuristic(name: &str, task: &Task) -> Result<Box<dyn Heuristic>, Error> {
    let n = canonical(name);
    HEURISTICS
        .iter()
        .find(|h| canonical(h.name) == n)
        .map(|h| (h.build)(task))
        .ok_or_else(|| {
            Error::Config(format!(
                "unknown heuristic `{name}`; known: {}",
                HEURISTICS
                    .iter()
                    .map(|h| h.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })
}

/// Builds the search called `name`. Names match ignoring case, `-` and `_` (`lazy-gbfs`,
/// `lazy_gbfs` and `LazyGBFS` are one name).
pub fn search(name: &str, opts: &SearchOptions) -> Result<Box<dyn Search>, Error> {
    let n = canonical(name);
    SEARCHES
        .iter()
        .find(|s| canonical(s.name) == n)
        .map(|s| (s.build)(opts))
        .ok_or_else(|| {
            Error::Config(format!(
                "unknown search `{name}`; known: {}",
                SEARCHES
                    .iter()
                    .map(|s| s.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })
}

/// A table of the registry for `--help`/`list` output.
pub fn describe() -> String {
    let yn = |b: bool| if b { "yes" } else { "no" };
    let mut s = String::from("searches:\n  name       complete optimal preferred  description\n");
    for e in SEARCHES {
        let _ = writeln!(
            s,
            "  {:<10} {:<8} {:<7} {:<10} {}",
            e.name,
            yn(e.complete),
            yn(e.optimal),
            yn(e.uses_preferred),
            e.description
        );
    }
    s.push_str("heuristics:\n  name       admissible consistent preferred  description\n");
    for e in HEURISTICS {
        let _ = writeln!(
            s,
            "  {:<10} {:<10} {:<10} {:<10} {}",
            e.name,
            yn(e.admissible),
            yn(e.consistent),
            yn(e.preferred_operators),
            e.description
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_names_list_the_known_ones() {
        let t = crate::heuristic::tests::line(3);
        let e = heuristic("nope", &t).unwrap_err().to_string();
        assert!(e.contains("lmcut") && e.contains("hff"), "{e}");
        assert!(search("dfs", &SearchOptions::default()).is_err());
        assert_eq!(
            search("lazy_gbfs", &SearchOptions::default())
                .unwrap()
                .name(),
            "lazy-gbfs"
        );
        assert_eq!(
            search("Lazy-GBFS", &SearchOptions::default())
                .unwrap()
                .name(),
            "lazy-gbfs"
        );
        assert_eq!(heuristic("goal_count", &t).unwrap().name(), "goalcount");
        assert_eq!(heuristic("h_ff", &t).unwrap().name(), "hff");
        for h in HEURISTICS {
            assert_eq!((h.build)(&t).name(), h.name);
        }
        for s in SEARCHES {
            assert_eq!((s.build)(&SearchOptions::default()).name(), s.name);
        }
        assert!(describe().contains("lazy-gbfs"));
    }
}
