//! Heuristics over a grounded [`Task`]. Each is built from `&Task` and estimates the cost to the
//! goal from a state; `None` means the state is a proved dead end (the goal is unreachable even
//! ignoring deletes).

mod blind;
mod goal_count;
mod lmcut;
mod queue;
mod relaxed;

pub use blind::Blind;
pub use goal_count::GoalCount;
pub use lmcut::LmCut;
pub use relaxed::{HAdd, HFf, HMax};

use crate::task::{Cost, OpId, State, Task};

/// A state evaluator.
pub trait Heuristic {
    /// Registry name.
    fn name(&self) -> &'static str;
    /// Estimated cost to the goal, or `None` for a proved dead end.
    fn estimate(&mut self, state: &State) -> Option<Cost>;
    /// Preferred (helpful) operators of the last estimated state; empty when the heuristic has
    /// none. All of them are applicable in that state.
    fn preferred(&self) -> &[OpId] {
        &[]
    }
}

impl std::fmt::Debug for dyn Heuristic + '_ {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Heuristic({})", self.name())
    }
}

/// The delete relaxation of a task: one relaxed operator per operator and one per conditional
/// effect (with the effect's condition added to the precondition). Costs stay with the real
/// operator so that cost partitioning (LM-cut) is sound with conditional effects.
#[derive(Debug, Clone)]
pub(crate) struct Relaxed {
    pub pre: Vec<Vec<u32>>,
    pub add: Vec<Vec<u32>>,
    pub op: Vec<u32>,
    pub by_pre: Vec<Vec<u32>>,
    pub goal: Vec<u32>,
    pub num_facts: usize,
}

impl Relaxed {
    pub fn new(task: &Task) -> Relaxed {
        let mut r = Relaxed {
            pre: vec![],
            add: vec![],
            op: vec![],
            by_pre: vec![Vec::new(); task.num_facts()],
            goal: task.goal.iter().map(|f| f.0).collect(),
            num_facts: task.num_facts(),
        };
        for (i, o) in task.operators.iter().enumerate() {
            let pre: Vec<u32> = o.pre.iter().map(|f| f.0).collect();
            if !o.add.is_empty() {
                r.push(pre.clone(), o.add.iter().map(|f| f.0).collect(), i);
            }
            for c in &o.cond {
                if c.add.is_empty() {
                    continue;
                }
                let mut p = pre.clone();
                p.extend(c.cond.iter().map(|f| f.0));
                p.sort_unstable();
                p.dedup();
                r.push(p, c.add.iter().map(|f| f.0).collect(), i);
            }
        }
        r
    }
    fn push(&mut self, pre: Vec<u32>, add: Vec<u32>, op: usize) {
        let id = self.pre.len() as u32;
        for &f in &pre {
            self.by_pre[f as usize].push(id);
        }
        self.pre.push(pre);
        self.add.push(add);
        self.op.push(op as u32);
    }
    pub fn len(&self) -> usize {
        self.pre.len()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::ground::{GroundOptions, ground};
    use crate::pddl::{parse_domain, parse_problem};

    /// A line of `n` cells; the agent starts at c0 and must visit c{n-1}.
    pub fn line(n: usize) -> Task {
        let objs: Vec<String> = (0..n).map(|i| format!("c{i}")).collect();
        let adj: String = (0..n - 1)
            .map(|i| format!("(adj c{i} c{})", i + 1))
            .collect();
        let d = parse_domain("d", "(define (domain l) (:predicates (at ?x) (adj ?x ?y)) (:action go :parameters (?x ?y) :precondition (and (at ?x) (adj ?x ?y)) :effect (and (not (at ?x)) (at ?y))))").unwrap();
        let p = parse_problem("p", &format!("(define (problem p) (:domain l) (:objects {}) (:init (at c0) {adj}) (:goal (at c{})))", objs.join(" "), n - 1)).unwrap();
        ground(&d, &p, &GroundOptions::default()).unwrap()
    }

    #[test]
    fn heuristics_on_a_line() {
        let t = line(5);
        let s = t.init.clone();
        assert_eq!(GoalCount::new(&t).estimate(&s), Some(1));
        assert_eq!(HMax::new(&t).estimate(&s), Some(4));
        assert_eq!(HAdd::new(&t).estimate(&s), Some(4));
        let mut ff = HFf::new(&t);
        assert_eq!(ff.estimate(&s), Some(4));
        assert_eq!(ff.preferred().len(), 1);
        assert_eq!(t.operators[ff.preferred()[0]].name, "go c0 c1");
        assert_eq!(LmCut::new(&t).estimate(&s), Some(4));
    }

    #[test]
    fn zero_cost_operators_belong_to_the_relaxed_plan() {
        // elevators' board/leave cost nothing under action costs: h_FF must still put them in
        // the relaxed plan and prefer them (a fact outside the state reached at cost 0 has a
        // supporter), or greedy search wanders on the zero-cost plateau
        let d = parse_domain("d", "(define (domain z) (:requirements :strips :action-costs)
            (:predicates (at ?x) (adj ?x ?y) (boarded) (delivered))
            (:functions (total-cost))
            (:action board :parameters () :precondition (at c0) :effect (boarded))
            (:action go :parameters (?x ?y) :precondition (and (at ?x) (adj ?x ?y))
              :effect (and (not (at ?x)) (at ?y) (increase (total-cost) 3)))
            (:action leave :parameters () :precondition (and (boarded) (at c2)) :effect (delivered)))").unwrap();
        let p = parse_problem("p", "(define (problem p) (:domain z) (:objects c0 c1 c2)
            (:init (at c0) (adj c0 c1) (adj c1 c2)) (:goal (delivered)) (:metric minimize (total-cost)))").unwrap();
        let t = ground(&d, &p, &GroundOptions::default()).unwrap();
        let mut ff = HFf::new(&t);
        assert_eq!(ff.estimate(&t.init), Some(6));
        let mut names: Vec<&str> = ff
            .preferred()
            .iter()
            .map(|&o| t.operators[o].name.as_str())
            .collect();
        names.sort();
        assert_eq!(names, ["board", "go c0 c1"]);
        // cost + 1: board, two moves and leave, each one more
        assert_eq!(HFf::plus_one(&t).estimate(&t.init), Some(1 + 4 + 4 + 1));
        // after boarding, h_add sees the goal two moves away
        let s = t.apply(t.find_operator("board").unwrap(), &t.init);
        assert_eq!(HAdd::new(&t).estimate(&s), Some(6));
    }

    #[test]
    fn dead_ends_are_detected() {
        let t = line(4);
        // a state where the agent is nowhere cannot reach the goal
        let s = State::empty(t.num_facts());
        for h in [
            &mut HMax::new(&t) as &mut dyn Heuristic,
            &mut HAdd::new(&t),
            &mut HFf::new(&t),
            &mut LmCut::new(&t),
        ] {
            assert_eq!(h.estimate(&s), None, "{}", h.name());
        }
    }
}
