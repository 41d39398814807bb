//! Grounding: from a lifted domain and problem to a compact STRIPS [`Task`].
//!
//! One file per step or optimisation:
//!
//! * `compile.rs` resolves the names of the lifted domain to indices (`Lifted*` formulas and
//!   effects over variable slots) and `types.rs` gives each typed parameter or quantified variable
//!   the objects it ranges over.
//! * **Static facts** ([`statics`]): predicates no action changes are evaluated while
//!   instantiating, so they never become facts of the task.
//! * **Relaxed reachability** (`reachability.rs`): an action is instantiated only for bindings
//!   whose positive preconditions are reachable when deletes are ignored. The fixpoint is
//!   semi-naive: each newly reached fact is joined only with the actions' top-level precondition
//!   atoms it matches.
//! * **Normalisation** (`instantiate.rs`, `dnf.rs`): quantifiers are expanded over the typed
//!   objects, `imply` and negation are pushed into negation normal form, and the result is put in
//!   DNF; one operator is made per disjunct (operator splitting, `operators.rs`). Conditional
//!   effects are kept, one per DNF disjunct of their condition. Negative conditions on fluents
//!   become complement facts `(not p)` (`into_task.rs`).
//! * **Durative actions** (`durative.rs`) are compressed into one operator (start and end effects
//!   applied at once; `over all`/`at end` conditions that the start effects achieve are dropped)
//!   and keep their timed parts for the scheduler.

pub(crate) mod compile;
mod dnf;
mod durative;
mod instantiate;
mod into_task;
mod operators;
mod reachability;
pub mod statics;
mod types;

use crate::error::Error;
use crate::pddl::{Domain, Problem};
use crate::task::Task;
use compile::Symbols;
use operators::GroundAction;
use std::collections::HashMap;

/// Knobs of the grounder.
#[derive(Debug, Clone)]
pub struct GroundOptions {
    /// Largest number of DNF disjuncts one condition may expand to before grounding gives up.
    pub max_disjuncts: usize,
    /// Largest number of ground operators before grounding gives up.
    pub max_operators: usize,
}

impl Default for GroundOptions {
    fn default() -> Self {
        GroundOptions {
            max_disjuncts: 4096,
            max_operators: 2_000_000,
        }
    }
}

/// A literal over grounder atom ids: the atom and its sign (`false`: the atom must not hold).
type Lit = (u32, bool);

/// The grounder's state while it instantiates the schemas of one problem.
struct Grounder<'a> {
    sym: &'a Symbols,
    opts: &'a GroundOptions,
    /// Atom id of every interned ground atom (predicate, argument objects).
    atoms: HashMap<(u32, Box<[u32]>), u32>,
    /// The interned atoms by id.
    atom_list: Vec<(u32, Box<[u32]>)>,
    /// Per predicate: whether it is static (no effect changes it).
    is_static_pred: Vec<bool>,
    /// Per atom: whether it is a static atom that holds in `:init`.
    static_true: Vec<bool>,
    /// Per atom: whether it is relaxed-reachable.
    reached: Vec<bool>,
    /// Per predicate: its reached atoms (the join candidates).
    by_pred: Vec<Vec<u32>>,
    /// Reached atoms not yet joined with the schemas.
    queue: Vec<u32>,
    /// Function values from `:init`.
    values: HashMap<(String, Vec<u32>), f64>,
    /// Whether the problem minimises `total-cost` (else every operator costs 1).
    metric: bool,
    /// The static atoms the current instantiation relied on.
    static_hits: Vec<u32>,
    /// The ground actions made so far.
    actions: Vec<GroundAction>,
    /// Bindings (schema, parameters, precondition disjunct) whose precondition is not yet
    /// reachable.
    pending_pre: Vec<(usize, Vec<u32>, Vec<Lit>)>,
    /// Effects (action, effect group) whose condition is not yet reachable.
    pending_eff: Vec<(usize, usize)>,
}

impl Grounder<'_> {
    /// The id of atom `(pred args)`, interning it if new.
    fn intern(&mut self, pred: u32, args: &[u32]) -> u32 {
        if let Some(&id) = self.atoms.get(&(pred, Box::from(args))) {
            return id;
        }
        let id = self.atom_list.len() as u32;
        self.atoms.insert((pred, Box::from(args)), id);
        self.atom_list.push((pred, Box::from(args)));
        self.static_true.push(false);
        self.reached.push(false);
        id
    }

    /// The id of atom `(pred args)` if it is interned.
    fn lookup(&self, pred: u32, args: &[u32]) -> Option<u32> {
        self.atoms.get(&(pred, Box::from(args))).copied()
    }
}

/// Grounds `problem` in `domain`.
pub fn ground(domain: &Domain, problem: &Problem, opts: &GroundOptions) -> Result<Task, Error> {
    if !problem.domain.is_empty() && problem.domain != domain.name {
        return Err(Error::Semantic {
            file: problem.file.clone(),
            line: 0,
            col: 0,
            message: format!(
                "problem is for domain `{}` but the domain is `{}`",
                problem.domain, domain.name
            ),
        });
    }
    let sym = Symbols::new(domain, problem)?;
    let schemas = compile::schemas(domain, &sym)?;
    let fluent = statics::fluent_predicates(&schemas, sym.preds.len());
    let mut g = Grounder {
        sym: &sym,
        opts,
        atoms: HashMap::new(),
        atom_list: Vec::new(),
        is_static_pred: fluent.iter().map(|f| !f).collect(),
        static_true: Vec::new(),
        reached: Vec::new(),
        by_pred: vec![Vec::new(); sym.preds.len()],
        queue: Vec::new(),
        values: HashMap::new(),
        metric: problem.minimize_total_cost,
        static_hits: Vec::new(),
        actions: Vec::new(),
        pending_pre: Vec::new(),
        pending_eff: Vec::new(),
    };
    let init_atoms = read_init(&mut g, problem, &sym)?;
    reachability::saturate(&mut g, &schemas)?;
    into_task::into_task(g, problem, &sym, &init_atoms)
}

/// Reads `:init`: the function values, and the atoms, which are interned and reached (static
/// ones also marked true). Returns the grounder atoms of `:init`.
fn read_init(g: &mut Grounder<'_>, problem: &Problem, sym: &Symbols) -> Result<Vec<u32>, Error> {
    for (a, v) in &problem.init_values {
        let args = a
            .args
            .iter()
            .map(|o| {
                sym.obj_index
                    .get(o)
                    .copied()
                    .ok_or_else(|| unknown_obj(problem, o))
            })
            .collect::<Result<Vec<_>, _>>()?;
        g.values.insert((a.pred.clone(), args), *v);
    }
    let mut init_atoms = Vec::new();
    for (i, a) in problem.init.iter().enumerate() {
        let pos = problem.init_pos.get(i).copied().unwrap_or_default();
        let err = |message: String| Error::Semantic {
            file: problem.file.clone(),
            line: pos.line,
            col: pos.col,
            message,
        };
        let &p = sym
            .pred_index
            .get(&a.pred)
            .ok_or_else(|| err(format!("undeclared predicate `{}` in :init", a.pred)))?;
        if sym.preds[p as usize].1 != a.args.len() {
            return Err(err(format!(
                "`{a}` in :init: predicate `{}` takes {} arguments",
                a.pred, sym.preds[p as usize].1
            )));
        }
        let args = a
            .args
            .iter()
            .map(|o| {
                sym.obj_index
                    .get(o)
                    .copied()
                    .ok_or_else(|| err(format!("unknown object `{o}` in :init")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let id = g.intern(p, &args);
        if g.is_static_pred[p as usize] {
            g.static_true[id as usize] = true;
        }
        init_atoms.push(id);
        g.reach(id);
    }
    Ok(init_atoms)
}

fn unknown_obj(p: &Problem, o: &str) -> Error {
    Error::Semantic {
        file: p.file.clone(),
        line: 0,
        col: 0,
        message: format!("unknown object `{o}` in :init"),
    }
}

/// Name prefix of the artificial operators that reach a disjunctive goal (never printed).
pub const GOAL_OP_PREFIX: &str = "__goal-";

#[cfg(test)]
mod tests;
