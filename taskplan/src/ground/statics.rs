//! Static predicates: those no action (instantaneous or durative) changes. Their atoms are
//! evaluated against `:init` while instantiating, so they never become facts of the task; the
//! static atoms an operator's precondition relied on are kept as its `static_pre`.

use super::Grounder;
use super::compile::{LiftedEffect, Schema};
use super::instantiate::GroundFormula;
use crate::pddl::{Domain, Effect};
use std::collections::BTreeSet;

/// Names of the predicates that no effect of the domain mentions.
pub fn static_predicates(domain: &Domain) -> BTreeSet<String> {
    fn walk(e: &Effect, out: &mut BTreeSet<String>) {
        match e {
            Effect::And(v) => v.iter().for_each(|x| walk(x, out)),
            Effect::Add(a) | Effect::Del(a) => {
                out.insert(a.pred.clone());
            }
            Effect::Forall(_, b) | Effect::When(_, b) => walk(b, out),
            Effect::IncreaseCost(_) => {}
        }
    }
    let mut changed = BTreeSet::new();
    for a in &domain.actions {
        walk(&a.effect, &mut changed);
    }
    for a in &domain.durative_actions {
        for (_, e) in &a.effect {
            walk(e, &mut changed);
        }
    }
    domain
        .predicates
        .iter()
        .map(|p| p.name.clone())
        .filter(|p| !changed.contains(p))
        .collect()
}

/// For each of the `n` predicates, whether some effect of the compiled schemas changes it
/// (a fluent); the others are static.
pub(crate) fn fluent_predicates(schemas: &[Schema], n: usize) -> Vec<bool> {
    fn walk(e: &LiftedEffect, out: &mut [bool]) {
        match e {
            LiftedEffect::And(v) => v.iter().for_each(|x| walk(x, out)),
            LiftedEffect::Add(a) | LiftedEffect::Del(a) => out[a.pred as usize] = true,
            LiftedEffect::Forall(_, b) | LiftedEffect::When(_, b) => walk(b, out),
            LiftedEffect::Cost(_) => {}
        }
    }
    let mut out = vec![false; n];
    for s in schemas {
        walk(&s.effect, &mut out);
    }
    out
}

impl Grounder<'_> {
    /// The truth value of the static atom `(pred args)` as a literal of sign `positive`: true
    /// or false by `:init`. A positive static atom that holds is recorded in `static_hits`.
    pub(super) fn evaluate_static(
        &mut self,
        pred: u32,
        args: &[u32],
        positive: bool,
    ) -> GroundFormula {
        let holds = self
            .lookup(pred, args)
            .is_some_and(|id| self.static_true[id as usize]);
        if holds && positive {
            let id = self.lookup(pred, args).unwrap_or_default();
            self.static_hits.push(id);
        }
        GroundFormula::truth(holds == positive)
    }
}
