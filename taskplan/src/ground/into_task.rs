//! The task: reached fluent atoms are numbered as facts, negative literals over fluents become
//! complement facts `(not p)` kept consistent by every operator, ground actions become
//! operators (dropping those that can never apply or change nothing), and a disjunctive goal
//! gets one artificial zero-cost operator per disjunct.

use super::compile::Symbols;
use super::{GOAL_OP_PREFIX, Grounder, Lit, compile};
use crate::error::Error;
use crate::pddl::{GroundAtom, Problem};
use crate::task::{CondEffect, FactId, FactKind, Operator, State, Task, TemporalParts};
use std::collections::HashMap;

/// Turns the saturated grounder into the task; `init_atoms` are the grounder atoms of `:init`.
pub(super) fn into_task(
    mut g: Grounder<'_>,
    problem: &Problem,
    sym: &Symbols,
    init_atoms: &[u32],
) -> Result<Task, Error> {
    let ground_atom = |g: &Grounder<'_>, id: u32| {
        let (p, args) = &g.atom_list[id as usize];
        GroundAtom {
            pred: sym.preds[*p as usize].0.clone(),
            args: args
                .iter()
                .map(|&o| sym.objects[o as usize].clone())
                .collect(),
        }
    };
    // goal
    let (goal_formula, slots) = compile::goal(problem, sym)?;
    let mut b = vec![0; slots];
    let goal_g = g.instantiate(&goal_formula, &mut b, true);
    let goal_dnf: Vec<Vec<Lit>> = g
        .dnf(&goal_g)?
        .into_iter()
        .filter(|d| g.relaxed_ok(d))
        .collect();

    // fact ids: reached fluent atoms, then complements, then the goal fact
    let mut fact_of: Vec<Option<FactId>> = vec![None; g.atom_list.len()];
    let mut facts = Vec::new();
    for (id, slot) in fact_of.iter_mut().enumerate() {
        if g.reached[id] && !g.is_static_pred[g.atom_list[id].0 as usize] {
            *slot = Some(FactId(facts.len() as u32));
            facts.push(FactKind::Atom(ground_atom(&g, id as u32)));
        }
    }
    let mut neg_of: HashMap<u32, FactId> = HashMap::new();
    let mut need_neg = |a: u32, facts: &mut Vec<FactKind>, g: &Grounder<'_>| {
        *neg_of.entry(a).or_insert_with(|| {
            facts.push(FactKind::Not(ground_atom(g, a)));
            FactId(facts.len() as u32 - 1)
        })
    };
    // resolve literals: None = literal is false (drop the op); Some(None) = true
    let mut lits =
        |ls: &[Lit], facts: &mut Vec<FactKind>, g: &Grounder<'_>| -> Option<Vec<FactId>> {
            let mut out = Vec::new();
            for &(a, p) in ls {
                match (p, fact_of[a as usize]) {
                    (true, Some(f)) => out.push(f),
                    (true, None) => return None,
                    (false, None) => {}
                    (false, Some(_)) => out.push(need_neg(a, facts, g)),
                }
            }
            out.sort_unstable();
            out.dedup();
            Some(out)
        };
    let fids = |v: &[u32]| -> Vec<FactId> {
        let mut r: Vec<FactId> = v.iter().filter_map(|&a| fact_of[a as usize]).collect();
        r.sort_unstable();
        r.dedup();
        r
    };
    let mut static_facts: Vec<GroundAtom> = Vec::new();
    let mut static_index: HashMap<u32, u32> = HashMap::new();
    let mut operators = Vec::new();
    let actions = std::mem::take(&mut g.actions);
    for op in &actions {
        let Some(pre) = lits(&op.pre, &mut facts, &g) else {
            continue;
        };
        let mut add = Vec::new();
        let mut del = Vec::new();
        let mut cond = Vec::new();
        for e in &op.effects {
            let Some(c) = lits(&e.cond, &mut facts, &g) else {
                continue;
            };
            let (a, d) = (fids(&e.add), fids(&e.del));
            if c.is_empty() {
                add = a;
                del = d;
            } else if !a.is_empty() || !d.is_empty() {
                cond.push(CondEffect {
                    cond: c,
                    add: a,
                    del: d,
                });
            }
        }
        let temporal = match &op.temporal {
            Some(t) => {
                let (Some(sp), Some(ov), Some(ep)) = (
                    lits(&t.start, &mut facts, &g),
                    lits(&t.overall, &mut facts, &g),
                    lits(&t.end, &mut facts, &g),
                ) else {
                    continue;
                };
                Some(Box::new(TemporalParts {
                    duration: t.duration,
                    start_pre: sp,
                    overall: ov,
                    end_pre: ep,
                    start_add: fids(&t.start_add),
                    start_del: fids(&t.start_del),
                    end_add: fids(&t.end_add),
                    end_del: fids(&t.end_del),
                }))
            }
            None => None,
        };
        let timed_effects = temporal.as_ref().is_some_and(|t| {
            !(t.start_add.is_empty()
                && t.start_del.is_empty()
                && t.end_add.is_empty()
                && t.end_del.is_empty())
        });
        if add.is_empty() && del.is_empty() && cond.is_empty() && !timed_effects {
            continue;
        }
        let mut sp: Vec<u32> = op
            .statics
            .iter()
            .map(|&a| {
                *static_index.entry(a).or_insert_with(|| {
                    static_facts.push(ground_atom(&g, a));
                    static_facts.len() as u32 - 1
                })
            })
            .collect();
        sp.sort_unstable();
        sp.dedup();
        operators.push(Operator {
            name: op.name.clone(),
            pre,
            add,
            del,
            cond,
            cost: op.cost,
            temporal,
            static_pre: sp,
        });
    }
    // goal
    let mut goal_sets: Vec<Vec<FactId>> = goal_dnf
        .iter()
        .filter_map(|d| lits(d, &mut facts, &g))
        .collect();
    let goal = if goal_sets.len() == 1 {
        goal_sets.pop().unwrap_or_default()
    } else {
        let gf = FactId(facts.len() as u32);
        facts.push(FactKind::Goal);
        for (i, gs) in goal_sets.iter().enumerate() {
            operators.push(Operator {
                name: format!("{GOAL_OP_PREFIX}{i}"),
                pre: gs.clone(),
                add: vec![gf],
                del: vec![],
                cond: vec![],
                cost: 0,
                temporal: None,
                static_pre: vec![],
            });
        }
        vec![gf]
    };
    // complement effects and complement index
    let mut complement = vec![None; facts.len()];
    for (&a, &nf) in &neg_of {
        if let Some(p) = fact_of[a as usize] {
            complement[p.0 as usize] = Some(nf);
        }
    }
    let fix = |add: &mut Vec<FactId>, del: &mut Vec<FactId>| {
        let (a0, d0) = (add.clone(), del.clone());
        for f in &d0 {
            if let Some(nf) = complement[f.0 as usize] {
                add.push(nf);
            }
        }
        for f in &a0 {
            if let Some(nf) = complement[f.0 as usize] {
                del.push(nf);
            }
        }
        add.sort_unstable();
        add.dedup();
        del.sort_unstable();
        del.dedup();
        del.retain(|d| !add.contains(d));
    };
    for op in &mut operators {
        fix(&mut op.add, &mut op.del);
        for c in &mut op.cond {
            fix(&mut c.add, &mut c.del);
        }
        if let Some(t) = &mut op.temporal {
            fix(&mut t.start_add, &mut t.start_del);
            fix(&mut t.end_add, &mut t.end_del);
        }
    }
    let mut init = State::empty(facts.len());
    for &a in init_atoms {
        if let Some(f) = fact_of[a as usize] {
            init.insert(f);
        }
    }
    for (&a, &nf) in &neg_of {
        let p = fact_of[a as usize];
        if !p.is_some_and(|p| init.contains(p)) {
            init.insert(nf);
        }
    }
    let unit_cost = operators
        .iter()
        .all(|o| o.cost == 1 || o.name.starts_with(GOAL_OP_PREFIX));
    let temporal = operators.iter().any(|o| o.temporal.is_some());
    let mut task = Task {
        name: problem.name.clone(),
        facts,
        init,
        goal,
        operators,
        complement,
        static_facts,
        objects: sym
            .objects
            .iter()
            .cloned()
            .zip(sym.object_types.iter().cloned())
            .collect(),
        unit_cost,
        temporal,
        ops_by_first_pre: vec![],
        ops_no_pre: vec![],
    };
    task.index();
    Ok(task)
}
