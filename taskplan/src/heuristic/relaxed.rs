//! Delete-relaxation heuristics: h_max, h_add and h_FF (with preferred operators).

use super::queue::MonotoneQueue;
use super::{Heuristic, Relaxed};
use crate::task::{Cost, OpId, State, Task};

const INF: Cost = Cost::MAX;

/// Shared Dijkstra-style exploration of the relaxed task.
#[derive(Debug, Clone)]
struct Explorer {
    r: Relaxed,
    costs: Vec<Cost>,
    fact_cost: Vec<Cost>,
    supporter: Vec<u32>,
    unsat: Vec<u32>,
    acc: Vec<Cost>,
    heap: MonotoneQueue,
    is_goal: Vec<bool>,
}

impl Explorer {
    /// `plus_one`: every operator costs one more (LAMA's cost adaptation).
    fn new(task: &Task, plus_one: bool) -> Explorer {
        let r = Relaxed::new(task);
        let n = r.num_facts;
        let m = r.len();
        let is_goal = (0..n).map(|f| r.goal.contains(&(f as u32))).collect();
        Explorer {
            costs: r
                .op
                .iter()
                .map(|&o| task.operators[o as usize].cost + Cost::from(plus_one))
                .collect(),
            r,
            fact_cost: vec![INF; n],
            supporter: vec![u32::MAX; n],
            unsat: vec![0; m],
            acc: vec![0; m],
            heap: MonotoneQueue::default(),
            is_goal,
        }
    }

    /// Computes fact costs (sum or max aggregation). Returns the goal's aggregated cost.
    fn run(&mut self, s: &State, max: bool) -> Option<Cost> {
        self.fact_cost.fill(INF);
        self.supporter.fill(u32::MAX);
        self.heap.clear();
        for (i, p) in self.r.pre.iter().enumerate() {
            self.unsat[i] = p.len() as u32;
            self.acc[i] = 0;
        }
        for f in s.facts() {
            self.fact_cost[f.0 as usize] = 0;
            self.heap.push(0, f.0);
        }
        for i in 0..self.r.len() {
            if self.r.pre[i].is_empty() {
                self.fire(i, max);
            }
        }
        let mut goals_left = self
            .r
            .goal
            .iter()
            .filter(|&&g| !s.contains(crate::FactId(g)))
            .count();
        while let Some((c, f)) = self.heap.pop() {
            if c > self.fact_cost[f as usize] {
                continue;
            }
            // A goal reached here for the first time (zero-cost operators can reach facts
            // outside the state at cost 0, so "not in the state" is the test, not `c > 0`).
            if self.is_goal[f as usize] && !s.contains(crate::FactId(f)) {
                goals_left -= 1;
                if goals_left == 0 {
                    break;
                }
            }
            for k in 0..self.r.by_pre[f as usize].len() {
                let o = self.r.by_pre[f as usize][k] as usize;
                self.acc[o] = if max {
                    self.acc[o].max(c)
                } else {
                    self.acc[o].saturating_add(c)
                };
                self.unsat[o] -= 1;
                if self.unsat[o] == 0 {
                    self.fire(o, max);
                }
            }
        }
        let mut total: Cost = 0;
        for &g in &self.r.goal {
            let c = self.fact_cost[g as usize];
            if c == INF {
                return None;
            }
            total = if max {
                total.max(c)
            } else {
                total.saturating_add(c)
            };
        }
        Some(total)
    }

    fn fire(&mut self, o: usize, _max: bool) {
        let c = self.acc[o].saturating_add(self.costs[o]);
        for k in 0..self.r.add[o].len() {
            let a = self.r.add[o][k] as usize;
            if c < self.fact_cost[a] {
                self.fact_cost[a] = c;
                self.supporter[a] = o as u32;
                self.heap.push(c, a as u32);
            }
        }
    }
}

/// h_max: the costliest goal under max-aggregation (admissible, consistent).
#[derive(Debug, Clone)]
pub struct HMax(Explorer);

impl HMax {
    /// Builds it for `task`.
    pub fn new(task: &Task) -> HMax {
        HMax(Explorer::new(task, false))
    }
}

impl Heuristic for HMax {
    fn name(&self) -> &'static str {
        "hmax"
    }
    fn estimate(&mut self, s: &State) -> Option<Cost> {
        self.0.run(s, true)
    }
}

/// h_add: the sum of the goals' additive costs (not admissible; informative for GBFS).
#[derive(Debug, Clone)]
pub struct HAdd(Explorer);

impl HAdd {
    /// Builds it for `task`.
    pub fn new(task: &Task) -> HAdd {
        HAdd(Explorer::new(task, false))
    }
}

impl Heuristic for HAdd {
    fn name(&self) -> &'static str {
        "hadd"
    }
    fn estimate(&mut self, s: &State) -> Option<Cost> {
        self.0.run(s, false)
    }
}

/// h_FF: the cost of a relaxed plan extracted from h_add's best supporters. Its preferred
/// operators (FF's helpful actions, as in Fast Downward) are the relaxed plan's operators that are
/// applicable in the state.
///
/// [`HFf::plus_one`] counts every operator one more than its cost, in the exploration and in
/// the relaxed plan (LAMA's `adapt_costs(plusone)`): with zero-cost operators (elevators'
/// board/leave) plain costs make long plateaus; on unit-cost tasks it ranks states as `hff`.
#[derive(Debug, Clone)]
pub struct HFf {
    name: &'static str,
    e: Explorer,
    op_pre: Vec<Vec<crate::FactId>>,
    op_cost: Vec<Cost>,
    marked_fact: Vec<bool>,
    marked_op: Vec<bool>,
    preferred: Vec<OpId>,
    stack: Vec<u32>,
}

impl HFf {
    /// Builds it for `task`, with the task's costs.
    pub fn new(task: &Task) -> HFf {
        HFf::build(task, false)
    }
    /// Builds it for `task` with every cost plus one (registry name `hff-plus1`).
    pub fn plus_one(task: &Task) -> HFf {
        HFf::build(task, true)
    }
    fn build(task: &Task, plus_one: bool) -> HFf {
        let e = Explorer::new(task, plus_one);
        HFf {
            name: if plus_one { "hff-plus1" } else { "hff" },
            marked_fact: vec![false; e.r.num_facts],
            marked_op: vec![false; task.operators.len()],
            e,
            op_pre: task.operators.iter().map(|o| o.pre.clone()).collect(),
            op_cost: task
                .operators
                .iter()
                .map(|o| o.cost + Cost::from(plus_one))
                .collect(),
            preferred: Vec::new(),
            stack: Vec::new(),
        }
    }
}

impl Heuristic for HFf {
    fn name(&self) -> &'static str {
        self.name
    }
    fn estimate(&mut self, s: &State) -> Option<Cost> {
        self.preferred.clear();
        self.e.run(s, false)?;
        self.marked_fact.fill(false);
        self.marked_op.fill(false);
        let mut h: Cost = 0;
        self.stack.clear();
        for &g in &self.e.r.goal {
            if !self.marked_fact[g as usize] {
                self.marked_fact[g as usize] = true;
                self.stack.push(g);
            }
        }
        while let Some(f) = self.stack.pop() {
            // Facts of the state need no supporter; a fact outside it always has one, even
            // at cost 0 (zero-cost operators such as elevators' board/leave belong to the
            // relaxed plan and are preferred like any other).
            if s.contains(crate::FactId(f)) {
                continue;
            }
            let ro = self.e.supporter[f as usize] as usize;
            let op = self.e.r.op[ro] as usize;
            if !self.marked_op[op] {
                self.marked_op[op] = true;
                h += self.op_cost[op];
                if s.contains_all(&self.op_pre[op]) {
                    self.preferred.push(op);
                }
            }
            for k in 0..self.e.r.pre[ro].len() {
                let p = self.e.r.pre[ro][k];
                if !self.marked_fact[p as usize] {
                    self.marked_fact[p as usize] = true;
                    self.stack.push(p);
                }
            }
        }
        Some(h)
    }
    fn preferred(&self) -> &[OpId] {
        &self.preferred
    }
}
