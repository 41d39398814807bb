//! The grounded STRIPS task: fact ids, packed-bitset states and operators with conditional
//! effects.
//!
//! Semantics of [`Task::apply`]: the effects whose conditions hold in the *old* state fire; all
//! deletes are applied first and then all adds, so a fact that is both added and deleted ends
//! true (the "add wins" rule of PDDL/Fast Downward). Complement facts `(not p)` created for
//! negative preconditions are kept consistent with `p`.

use crate::pddl::GroundAtom;
use std::fmt;

/// Index of a ground fact in a [`Task`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FactId(pub u32);

/// Index of an operator in a [`Task`].
pub type OpId = usize;

/// Plan and operator costs.
pub type Cost = u64;

/// A state: the set of true facts, packed 64 per word.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct State(pub Box<[u64]>);

impl State {
    /// The empty state over `n` facts.
    pub fn empty(n: usize) -> State {
        State(vec![0; n.div_ceil(64).max(1)].into_boxed_slice())
    }
    /// Whether `f` is true.
    #[inline]
    pub fn contains(&self, f: FactId) -> bool {
        self.0[(f.0 / 64) as usize] >> (f.0 % 64) & 1 == 1
    }
    /// Makes `f` true.
    #[inline]
    pub fn insert(&mut self, f: FactId) {
        self.0[(f.0 / 64) as usize] |= 1 << (f.0 % 64);
    }
    /// Makes `f` false.
    #[inline]
    pub fn remove(&mut self, f: FactId) {
        self.0[(f.0 / 64) as usize] &= !(1 << (f.0 % 64));
    }
    /// Whether all of `facts` are true.
    #[inline]
    pub fn contains_all(&self, facts: &[FactId]) -> bool {
        facts.iter().all(|&f| self.contains(f))
    }
    /// The true facts in increasing order.
    pub fn facts(&self) -> impl Iterator<Item = FactId> + '_ {
        self.0.iter().enumerate().flat_map(|(w, &bits)| {
            let mut b = bits;
            std::iter::from_fn(move || {
                if b == 0 {
                    return None;
                }
                let t = b.trailing_zeros();
                b &= b - 1;
                Some(FactId(w as u32 * 64 + t))
            })
        })
    }
}

/// A conditional effect: when all of `cond` hold before the operator, `add`/`del` fire.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CondEffect {
    /// Conditions (sorted).
    pub cond: Vec<FactId>,
    /// Added facts (sorted).
    pub add: Vec<FactId>,
    /// Deleted facts (sorted).
    pub del: Vec<FactId>,
}

/// The timed parts of a ground durative action (static facts removed).
#[derive(Debug, Clone, PartialEq)]
pub struct TemporalParts {
    /// Fixed duration.
    pub duration: f64,
    /// `at start` conditions.
    pub start_pre: Vec<FactId>,
    /// `over all` conditions.
    pub overall: Vec<FactId>,
    /// `at end` conditions.
    pub end_pre: Vec<FactId>,
    /// `at start` adds.
    pub start_add: Vec<FactId>,
    /// `at start` deletes.
    pub start_del: Vec<FactId>,
    /// `at end` adds.
    pub end_add: Vec<FactId>,
    /// `at end` deletes.
    pub end_del: Vec<FactId>,
}

/// A ground operator. For durative actions this is the *compressed* action (start and end
/// applied at once), and `temporal` keeps the timed parts for scheduling.
#[derive(Debug, Clone, PartialEq)]
pub struct Operator {
    /// Schema name followed by the objects, e.g. `pick arm1 milk pos-4`.
    pub name: String,
    /// Preconditions (sorted, deduplicated).
    pub pre: Vec<FactId>,
    /// Unconditional adds (sorted).
    pub add: Vec<FactId>,
    /// Unconditional deletes (sorted, disjoint from `add`).
    pub del: Vec<FactId>,
    /// Conditional effects.
    pub cond: Vec<CondEffect>,
    /// Cost (1 per action unless the problem minimises `total-cost`).
    pub cost: Cost,
    /// Timed parts of a durative action.
    pub temporal: Option<Box<TemporalParts>>,
    /// Indices into [`Task::static_facts`] of the static facts the precondition used.
    pub static_pre: Vec<u32>,
}

/// What a fact stands for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FactKind {
    /// A ground atom.
    Atom(GroundAtom),
    /// The complement of an atom, made for negative conditions.
    Not(GroundAtom),
    /// The artificial "goal reached" fact of a disjunctive goal.
    Goal,
    /// "The durative action (the operator's name) is running": the fact between the start
    /// and the end snap action of the temporal planner's snap task
    /// ([`crate::temporal::SnapTask`]).
    Running(String),
}

impl fmt::Display for FactKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FactKind::Atom(a) => write!(f, "{a}"),
            FactKind::Not(a) => write!(f, "(not {a})"),
            FactKind::Goal => write!(f, "(goal-reached)"),
            FactKind::Running(op) => write!(f, "(running {op})"),
        }
    }
}

/// A grounded planning task.
#[derive(Debug, Clone)]
pub struct Task {
    /// Problem name.
    pub name: String,
    /// What each fact stands for.
    pub facts: Vec<FactKind>,
    /// Initial state.
    pub init: State,
    /// Goal facts (sorted).
    pub goal: Vec<FactId>,
    /// Operators.
    pub operators: Vec<Operator>,
    /// For a fact `p`, its complement `(not p)` when one exists.
    pub complement: Vec<Option<FactId>>,
    /// Static facts of the problem that some operator's precondition uses.
    pub static_facts: Vec<GroundAtom>,
    /// Every object with its types (declared and inherited), for resource detection.
    pub objects: Vec<(String, Vec<String>)>,
    /// Whether every operator costs 1.
    pub unit_cost: bool,
    /// Whether the task came from durative actions.
    pub temporal: bool,
    /// For each fact, the operators whose smallest precondition is that fact (successor index).
    pub(crate) ops_by_first_pre: Vec<Vec<u32>>,
    /// Operators without preconditions.
    pub(crate) ops_no_pre: Vec<u32>,
}

impl Task {
    /// Builds the successor index; called by the grounder after filling the fields.
    pub(crate) fn index(&mut self) {
        self.ops_by_first_pre = vec![Vec::new(); self.facts.len()];
        self.ops_no_pre.clear();
        for (i, op) in self.operators.iter().enumerate() {
            match op.pre.first() {
                Some(f) => self.ops_by_first_pre[f.0 as usize].push(i as u32),
                None => self.ops_no_pre.push(i as u32),
            }
        }
    }

    /// Number of facts.
    pub fn num_facts(&self) -> usize {
        self.facts.len()
    }

    /// Whether `op` is applicable in `s`.
    #[inline]
    pub fn applicable(&self, op: OpId, s: &State) -> bool {
        s.contains_all(&self.operators[op].pre)
    }

    /// Whether `s` satisfies the goal.
    pub fn is_goal(&self, s: &State) -> bool {
        s.contains_all(&self.goal)
    }

    /// Appends the operators applicable in `s` to `out` (in increasing id order is not
    /// guaranteed).
    pub fn applicable_ops(&self, s: &State, out: &mut Vec<OpId>) {
        out.clear();
        out.extend(self.ops_no_pre.iter().map(|&o| o as usize));
        for f in s.facts() {
            for &o in &self.ops_by_first_pre[f.0 as usize] {
                if s.contains_all(&self.operators[o as usize].pre[1..]) {
                    out.push(o as usize);
                }
            }
        }
    }

    /// The state after applying `op` in `s` (the operator must be applicable).
    pub fn apply(&self, op: OpId, s: &State) -> State {
        let o = &self.operators[op];
        let mut n = s.clone();
        if o.cond.is_empty() {
            for &f in &o.del {
                n.remove(f);
            }
            for &f in &o.add {
                n.insert(f);
            }
            return n;
        }
        let fired: Vec<&CondEffect> = o.cond.iter().filter(|c| s.contains_all(&c.cond)).collect();
        for &f in o.del.iter().chain(fired.iter().flat_map(|c| c.del.iter())) {
            n.remove(f);
        }
        for &f in o.add.iter().chain(fired.iter().flat_map(|c| c.add.iter())) {
            n.insert(f);
        }
        // Add wins: a positive fact added by one effect and deleted by another stays true, so
        // its complement must be false.
        for &f in o.add.iter().chain(fired.iter().flat_map(|c| c.add.iter())) {
            if let Some(nf) = self.complement[f.0 as usize] {
                n.remove(nf);
            }
        }
        n
    }

    /// Human-readable fact.
    pub fn fact_name(&self, f: FactId) -> String {
        self.facts[f.0 as usize].to_string()
    }

    /// Finds an operator by its name (`pick a b c`, with or without parentheses).
    pub fn find_operator(&self, name: &str) -> Option<OpId> {
        let n = name
            .trim()
            .trim_start_matches('(')
            .trim_end_matches(')')
            .trim()
            .to_lowercase();
        let n: Vec<&str> = n.split_whitespace().collect();
        self.operators
            .iter()
            .position(|o| o.name.split(' ').eq(n.iter().copied()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_bits_roundtrip() {
        let mut s = State::empty(130);
        for f in [0, 63, 64, 129] {
            s.insert(FactId(f));
        }
        assert_eq!(
            s.facts().map(|f| f.0).collect::<Vec<_>>(),
            vec![0, 63, 64, 129]
        );
        s.remove(FactId(63));
        assert!(!s.contains(FactId(63)));
        assert!(s.contains(FactId(64)));
    }
}
