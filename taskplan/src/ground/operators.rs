//! Ground actions: a schema under a full binding of its parameters becomes one
//! [`GroundAction`] per disjunct of its precondition, its effects flattened and grouped by
//! condition. Durative schemas go through [`durative`](super::durative) instead.

use super::compile::{LiftedEffect, Schema};
use super::dnf::consistent;
use super::durative::GroundTimedParts;
use super::{Grounder, Lit};
use crate::error::Error;
use crate::task::Cost;

/// The effects that share one condition: add and delete lists of grounder atom ids (sorted,
/// without duplicates). The unconditional group has an empty `cond`.
#[derive(Debug)]
pub(super) struct GroundEffect {
    pub(super) cond: Vec<Lit>,
    pub(super) add: Vec<u32>,
    pub(super) del: Vec<u32>,
}

/// An instantiated action over grounder atom ids, before facts are numbered and it becomes a
/// task [`Operator`](crate::task::Operator).
#[derive(Debug)]
pub(super) struct GroundAction {
    /// `(name obj1 obj2 ...)` without the parentheses.
    pub(super) name: String,
    /// One DNF disjunct of the precondition.
    pub(super) pre: Vec<Lit>,
    pub(super) effects: Vec<GroundEffect>,
    pub(super) cost: Cost,
    /// The static atoms (grounder atom ids) the precondition relied on.
    pub(super) statics: Vec<u32>,
    /// The timed parts of a compressed durative action.
    pub(super) temporal: Option<GroundTimedParts>,
}

/// One flattened effect: the condition (a consistent conjunction), the atom, and whether it is
/// added (`true`) or deleted.
pub(super) type FlatEffect = (Vec<Lit>, Option<u32>, bool);

impl Grounder<'_> {
    /// Instantiates schema `si` with the full binding `b` (the first `params` slots).
    pub(super) fn fire_binding(
        &mut self,
        schemas: &[Schema],
        si: usize,
        b: &[u32],
    ) -> Result<(), Error> {
        let s = &schemas[si];
        let mut b = b.to_vec();
        b.resize(s.num_slots.max(s.params.len()), 0);
        self.static_hits.clear();
        if s.durative.is_some() {
            return self.fire_durative(s, si, b);
        }
        let g = self.instantiate(&s.pre, &mut b, true);
        let statics = std::mem::take(&mut self.static_hits);
        let disjuncts = self.dnf(&g)?;
        if disjuncts.is_empty() {
            return Ok(());
        }
        for d in disjuncts {
            if self.relaxed_ok(&d) {
                self.add_action(schemas, si, &b, d, &statics)?;
            } else {
                self.pending_pre.push((si, b[..s.params.len()].to_vec(), d));
            }
        }
        Ok(())
    }

    /// Flattens an effect under binding `b` into `out`, once per disjunct of `cond` (the
    /// conditions of the enclosing `when`s in DNF), and adds its action costs to `cost`.
    /// `allow_cond`: whether `when` is allowed (not in durative actions).
    pub(super) fn flatten_effect(
        &mut self,
        e: &LiftedEffect,
        b: &mut Vec<u32>,
        cond: &[Vec<Lit>],
        out: &mut Vec<FlatEffect>,
        cost: &mut f64,
        allow_cond: bool,
    ) -> Result<(), Error> {
        match e {
            LiftedEffect::And(v) => {
                for x in v {
                    self.flatten_effect(x, b, cond, out, cost, allow_cond)?;
                }
            }
            LiftedEffect::Add(a) | LiftedEffect::Del(a) => {
                let args = Self::args(b, a);
                let id = self.intern(a.pred, &args);
                for c in cond {
                    out.push((c.clone(), Some(id), matches!(e, LiftedEffect::Add(_))));
                }
            }
            LiftedEffect::Forall(q, body) => {
                let mut res = Ok(());
                self.expand(q, 0, b, &mut |g, b| {
                    if res.is_ok() {
                        res = g.flatten_effect(body, b, cond, out, cost, allow_cond);
                    }
                });
                res?;
            }
            LiftedEffect::When(c, body) => {
                if !allow_cond {
                    return Err(Error::Grounding(
                        "conditional effects in durative actions are not supported".into(),
                    ));
                }
                let saved = self.static_hits.len();
                let g = self.instantiate(c, b, true);
                self.static_hits.truncate(saved);
                let d = self.dnf(&g)?;
                let mut next = Vec::new();
                for a in cond {
                    for x in &d {
                        let mut m = a.clone();
                        m.extend_from_slice(x);
                        if let Some(m) = consistent(m) {
                            next.push(m);
                        }
                    }
                }
                if !next.is_empty() {
                    self.flatten_effect(body, b, &next, out, cost, allow_cond)?;
                }
            }
            LiftedEffect::Cost(n) => *cost += self.evaluate_num(n, b)?,
        }
        Ok(())
    }

    /// The schema's name followed by the objects bound to its parameters.
    pub(super) fn action_name(&self, s: &Schema, b: &[u32]) -> String {
        let mut n = s.name.clone();
        for &o in &b[..s.params.len()] {
            n.push(' ');
            n.push_str(&self.sym.objects[o as usize]);
        }
        n
    }

    /// The operator cost: 1 without a metric, else `c`, which must be a non-negative integer.
    pub(super) fn checked_cost(&self, c: f64, name: &str) -> Result<Cost, Error> {
        if !self.metric {
            return Ok(1);
        }
        if c < 0.0 || c.fract() != 0.0 || !c.is_finite() {
            return Err(Error::Grounding(format!(
                "action ({name}) has cost {c}; only non-negative integer costs are supported"
            )));
        }
        Ok(c as Cost)
    }

    /// Makes the ground action of schema `si` under binding `b` for the precondition disjunct
    /// `pre` (which is relaxed-reachable), and reaches the adds of its effects whose
    /// conditions are reachable (the others wait in `pending_eff`).
    pub(super) fn add_action(
        &mut self,
        schemas: &[Schema],
        si: usize,
        b: &[u32],
        pre: Vec<Lit>,
        statics: &[u32],
    ) -> Result<(), Error> {
        let s = &schemas[si];
        let mut b = b.to_vec();
        let name = self.action_name(s, &b);
        let mut flat = Vec::new();
        let mut cost = 0.0;
        self.flatten_effect(&s.effect, &mut b, &[vec![]], &mut flat, &mut cost, true)?;
        // group by condition; the precondition's literals are implied, so drop them from conditions
        let mut groups: Vec<GroundEffect> = Vec::new();
        for (mut c, atom, add) in flat {
            c.retain(|l| !pre.contains(l));
            if c.iter().any(|l| pre.contains(&(l.0, !l.1))) {
                continue;
            }
            let Some(a) = atom else { continue };
            let gi = match groups.iter().position(|g| g.cond == c) {
                Some(i) => i,
                None => {
                    groups.push(GroundEffect {
                        cond: c,
                        add: vec![],
                        del: vec![],
                    });
                    groups.len() - 1
                }
            };
            if add {
                groups[gi].add.push(a)
            } else {
                groups[gi].del.push(a)
            }
        }
        for g in &mut groups {
            g.add.sort_unstable();
            g.add.dedup();
            g.del.sort_unstable();
            g.del.dedup();
        }
        // add wins over delete in the unconditional group
        if let Some(u) = groups.iter().position(|g| g.cond.is_empty()) {
            let add = groups[u].add.clone();
            groups[u].del.retain(|d| !add.contains(d));
        }
        let cost = self.checked_cost(cost, &name)?;
        let idx = self.actions.len();
        if idx >= self.opts.max_operators {
            return Err(Error::Grounding(format!(
                "more than {} ground operators",
                self.opts.max_operators
            )));
        }
        for (ei, g) in groups.iter().enumerate() {
            if self.relaxed_ok(&g.cond) {
                for &a in &g.add {
                    self.reach(a);
                }
            } else {
                self.pending_eff.push((idx, ei));
            }
        }
        self.actions.push(GroundAction {
            name,
            pre,
            effects: groups,
            cost,
            statics: statics.to_vec(),
            temporal: None,
        });
        Ok(())
    }
}
