//! Relaxed reachability: an action is instantiated only for bindings whose positive
//! preconditions are reachable when deletes are ignored. The fixpoint is semi-naive: each newly
//! reached fact is joined only with the actions' top-level precondition atoms it matches (the
//! join *anchors*); what waits for facts outside the anchors (other precondition literals,
//! effect conditions) is re-checked whenever the queue runs dry.

use super::compile::{LiftedAtom, LiftedFormula, LiftedTerm, Schema};
use super::types::parameter_masks;
use super::{Grounder, Lit};
use crate::error::Error;
use std::collections::HashSet;

/// Positive atoms in the top-level conjunction of a condition (the join anchors).
fn anchors(f: &LiftedFormula, out: &mut Vec<LiftedAtom>) {
    match f {
        LiftedFormula::And(v) => v.iter().for_each(|x| anchors(x, out)),
        LiftedFormula::Atom(a) if a.args.iter().any(|t| matches!(t, LiftedTerm::Var(_))) => {
            out.push(a.clone())
        }
        _ => {}
    }
}

/// What stays fixed while [`Grounder::bind_rec`] enumerates the bindings of one schema.
#[derive(Clone, Copy)]
struct Join<'a> {
    schema: &'a Schema,
    /// The schema's join anchors.
    anchors: &'a [&'a LiftedAtom],
    /// The order in which anchors are matched (a fixed anchor first).
    order: &'a [usize],
    /// An anchor forced to one atom: (anchor index, atom id).
    fixed: Option<(usize, u32)>,
    /// Per parameter, which objects its type allows.
    type_ok: &'a [Vec<bool>],
}

impl Grounder<'_> {
    /// Marks atom `id` reached (once): it joins the candidates of its predicate and the queue.
    pub(super) fn reach(&mut self, id: u32) {
        if !self.reached[id as usize] {
            self.reached[id as usize] = true;
            let p = self.atom_list[id as usize].0 as usize;
            self.by_pred[p].push(id);
            self.queue.push(id);
        }
    }

    /// Whether every positive literal of `lits` is reached (negative ones are ignored).
    pub(super) fn relaxed_ok(&self, lits: &[Lit]) -> bool {
        lits.iter().all(|&(a, p)| !p || self.reached[a as usize])
    }

    /// Enumerates the bindings of schema `s` whose anchors match reached atoms; `fixed` forces
    /// anchor `k` to the atom `f`.
    fn bindings(
        &self,
        s: &Schema,
        anchors: &[&LiftedAtom],
        type_ok: &[Vec<bool>],
        fixed: Option<(usize, u32)>,
        out: &mut Vec<Vec<u32>>,
    ) {
        let n = s.params.len();
        let mut b: Vec<Option<u32>> = vec![None; n];
        let mut order: Vec<usize> = (0..anchors.len()).collect();
        if let Some((k, _)) = fixed {
            order.retain(|&i| i != k);
            order.insert(0, k);
        }
        let join = Join {
            schema: s,
            anchors,
            order: &order,
            fixed,
            type_ok,
        };
        self.bind_rec(&join, 0, &mut b, out);
    }

    /// Binds the parameters of anchors `join.order[i..]` to reached atoms, extending the
    /// partial binding `b`, then enumerates the parameters no anchor binds.
    fn bind_rec(
        &self,
        join: &Join<'_>,
        i: usize,
        b: &mut Vec<Option<u32>>,
        out: &mut Vec<Vec<u32>>,
    ) {
        let Join {
            schema: s,
            anchors,
            order,
            fixed,
            type_ok,
        } = *join;
        if i == order.len() {
            // enumerate the parameters no anchor bound
            let free: Vec<usize> = (0..b.len()).filter(|&j| b[j].is_none()).collect();
            let mut full: Vec<u32> = b.iter().map(|x| x.unwrap_or(0)).collect();
            fn rec(
                s: &Schema,
                free: &[usize],
                k: usize,
                full: &mut Vec<u32>,
                out: &mut Vec<Vec<u32>>,
            ) {
                if k == free.len() {
                    out.push(full.clone());
                    return;
                }
                for &o in s.params[free[k]].iter() {
                    full[free[k]] = o;
                    rec(s, free, k + 1, full, out);
                }
            }
            rec(s, &free, 0, &mut full, out);
            return;
        }
        let a = anchors[order[i]];
        let cands: &[u32] = match fixed {
            Some((k, ref f)) if k == order[i] && i == 0 => std::slice::from_ref(f),
            _ => &self.by_pred[a.pred as usize],
        };
        for &c in cands {
            let args = &self.atom_list[c as usize].1;
            let mut set: Vec<usize> = Vec::new();
            let mut ok = true;
            for (t, &o) in a.args.iter().zip(args.iter()) {
                match *t {
                    LiftedTerm::Obj(x) => ok = x == o,
                    LiftedTerm::Var(v) => match b[v] {
                        Some(x) => ok = x == o,
                        None => {
                            ok = type_ok[v][o as usize];
                            if ok {
                                b[v] = Some(o);
                                set.push(v);
                            }
                        }
                    },
                }
                if !ok {
                    break;
                }
            }
            if ok {
                self.bind_rec(join, i + 1, b, out);
            }
            for v in set {
                b[v] = None;
            }
        }
    }
}

/// Instantiates every schema for every relaxed-reachable binding, starting from the atoms
/// already reached (`:init`), until no new atom, action or effect becomes reachable.
pub(super) fn saturate(g: &mut Grounder<'_>, schemas: &[Schema]) -> Result<(), Error> {
    // the first pass below joins every schema with everything reached so far
    g.queue.clear();
    // per-schema anchors and parameter type masks
    let nobj = g.sym.objects.len();
    let prepared: Vec<(Vec<LiftedAtom>, Vec<Vec<bool>>)> = schemas
        .iter()
        .map(|s| {
            let mut an = Vec::new();
            anchors(&s.pre, &mut an);
            (an, parameter_masks(s, nobj))
        })
        .collect();
    let mut seen: HashSet<(usize, Vec<u32>)> = HashSet::new();
    let mut buf = Vec::new();
    for (si, s) in schemas.iter().enumerate() {
        let an: Vec<&LiftedAtom> = prepared[si].0.iter().collect();
        buf.clear();
        g.bindings(s, &an, &prepared[si].1, None, &mut buf);
        for b in std::mem::take(&mut buf) {
            if seen.insert((si, b.clone())) {
                g.fire_binding(schemas, si, &b)?;
            }
        }
    }
    loop {
        while let Some(f) = g.queue.pop() {
            let fp = g.atom_list[f as usize].0;
            for (si, s) in schemas.iter().enumerate() {
                let an: Vec<&LiftedAtom> = prepared[si].0.iter().collect();
                for k in 0..an.len() {
                    if an[k].pred != fp {
                        continue;
                    }
                    buf.clear();
                    g.bindings(s, &an, &prepared[si].1, Some((k, f)), &mut buf);
                    for b in std::mem::take(&mut buf) {
                        if seen.insert((si, b.clone())) {
                            g.fire_binding(schemas, si, &b)?;
                        }
                    }
                }
            }
        }
        // re-check what waited for facts outside the join anchors
        let mut progress = false;
        for (oi, ei) in std::mem::take(&mut g.pending_eff) {
            if g.relaxed_ok(&g.actions[oi].effects[ei].cond) {
                for a in g.actions[oi].effects[ei].add.clone() {
                    g.reach(a);
                }
                progress = true;
            } else {
                g.pending_eff.push((oi, ei));
            }
        }
        for (si, b, d) in std::mem::take(&mut g.pending_pre) {
            if schemas[si].durative.is_some() {
                // re-run the whole binding (its compressed precondition is rebuilt)
                let before = g.actions.len();
                g.fire_binding(schemas, si, &b)?;
                progress |= g.actions.len() > before;
            } else if g.relaxed_ok(&d) {
                let mut bb = b.clone();
                bb.resize(schemas[si].num_slots.max(b.len()), 0);
                g.static_hits.clear();
                let _ = g.instantiate(&schemas[si].pre, &mut bb, true);
                let st = std::mem::take(&mut g.static_hits);
                g.add_action(schemas, si, &b, d, &st)?;
                progress = true;
            } else {
                g.pending_pre.push((si, b, d));
            }
        }
        if !progress && g.queue.is_empty() {
            break;
        }
    }
    Ok(())
}
