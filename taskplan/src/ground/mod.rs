//! Grounding: from a lifted domain and problem to a compact STRIPS [`Task`].
//!
//! * **Static facts**: predicates no action changes are evaluated while instantiating, so they
//!   never become facts of the task ([`statics`]).
//! * **Relaxed reachability**: an action is instantiated only for bindings whose positive
//!   preconditions are reachable when deletes are ignored. The fixpoint is semi-naive: each newly
//!   reached fact is joined only with the actions' top-level precondition atoms it matches.
//! * **Normalisation**: quantifiers are expanded over the typed objects, `imply` and negation are
//!   pushed into negation normal form, and the result is put in DNF; one operator is made per
//!   disjunct (operator splitting). Conditional effects are kept, one per DNF disjunct of their
//!   condition. Negative conditions on fluents become complement facts `(not p)`.
//! * **Durative actions** are compressed into one operator (start and end effects applied at once;
//!   `over all`/`at end` conditions that the start effects achieve are dropped) and keep their timed
//!   parts for the scheduler.

pub(crate) mod compile;
pub mod statics;

use crate::error::Error;
use crate::pddl::{Domain, GroundAtom, Problem};
use crate::task::{CondEffect, Cost, FactId, FactKind, Operator, State, Task, TemporalParts};
use compile::{CAtom, CE, CF, CNum, CTerm, Schema, Symbols};
use std::collections::{HashMap, HashSet};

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

/// A literal over grounder atom ids.
type Lit = (u32, bool);

#[derive(Debug, Clone, PartialEq)]
enum GF {
    T,
    F,
    Lit(u32, bool),
    And(Vec<GF>),
    Or(Vec<GF>),
}

#[derive(Debug)]
struct GEffect {
    cond: Vec<Lit>,
    add: Vec<u32>,
    del: Vec<u32>,
}

#[derive(Debug)]
struct GTemporal {
    duration: f64,
    start: Vec<Lit>,
    overall: Vec<Lit>,
    end: Vec<Lit>,
    sadd: Vec<u32>,
    sdel: Vec<u32>,
    eadd: Vec<u32>,
    edel: Vec<u32>,
}

#[derive(Debug)]
struct GOp {
    name: String,
    pre: Vec<Lit>,
    effects: Vec<GEffect>,
    cost: Cost,
    statics: Vec<u32>,
    temporal: Option<GTemporal>,
}

struct Grounder<'a> {
    sym: &'a Symbols,
    opts: &'a GroundOptions,
    file: &'a str,
    atoms: HashMap<(u32, Box<[u32]>), u32>,
    atom_list: Vec<(u32, Box<[u32]>)>,
    is_static_pred: Vec<bool>,
    static_true: Vec<bool>,
    reached: Vec<bool>,
    by_pred: Vec<Vec<u32>>,
    queue: Vec<u32>,
    values: HashMap<(String, Vec<u32>), f64>,
    metric: bool,
    static_hits: Vec<u32>,
    ops: Vec<GOp>,
    pending_pre: Vec<(usize, Vec<u32>, Vec<Lit>)>,
    pending_eff: Vec<(usize, usize)>,
}

impl Grounder<'_> {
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
    fn lookup(&self, pred: u32, args: &[u32]) -> Option<u32> {
        self.atoms.get(&(pred, Box::from(args))).copied()
    }
    fn reach(&mut self, id: u32) {
        if !self.reached[id as usize] {
            self.reached[id as usize] = true;
            let p = self.atom_list[id as usize].0 as usize;
            self.by_pred[p].push(id);
            self.queue.push(id);
        }
    }
    fn resolve(b: &[u32], t: &CTerm) -> u32 {
        match *t {
            CTerm::Var(s) => b[s],
            CTerm::Obj(o) => o,
        }
    }
    fn args(b: &[u32], a: &CAtom) -> Vec<u32> {
        a.args.iter().map(|t| Self::resolve(b, t)).collect()
    }

    fn inst(&mut self, f: &CF, b: &mut Vec<u32>, pos: bool) -> GF {
        match f {
            CF::True => {
                if pos {
                    GF::T
                } else {
                    GF::F
                }
            }
            CF::Atom(a) => {
                let args = Self::args(b, a);
                if self.is_static_pred[a.pred as usize] {
                    let t = self
                        .lookup(a.pred, &args)
                        .is_some_and(|id| self.static_true[id as usize]);
                    if t && pos {
                        let id = self.lookup(a.pred, &args).unwrap_or_default();
                        self.static_hits.push(id);
                    }
                    if t == pos { GF::T } else { GF::F }
                } else {
                    GF::Lit(self.intern(a.pred, &args), pos)
                }
            }
            CF::Eq(x, y) => {
                let t = Self::resolve(b, x) == Self::resolve(b, y);
                if t == pos { GF::T } else { GF::F }
            }
            CF::Not(x) => self.inst(x, b, !pos),
            CF::And(v) | CF::Or(v) => {
                let conj = matches!(f, CF::And(_)) == pos;
                let parts: Vec<GF> = v.iter().map(|x| self.inst(x, b, pos)).collect();
                combine(conj, parts)
            }
            CF::Exists(q, body) | CF::Forall(q, body) => {
                let conj = matches!(f, CF::Forall(..)) == pos;
                let mut parts = Vec::new();
                self.expand(q, 0, b, &mut |g, b| parts.push(g.inst(body, b, pos)));
                combine(conj, parts)
            }
        }
    }

    fn expand(
        &mut self,
        q: &[compile::QVar],
        i: usize,
        b: &mut Vec<u32>,
        f: &mut dyn FnMut(&mut Self, &mut Vec<u32>),
    ) {
        if i == q.len() {
            f(self, b);
            return;
        }
        let (slot, objs) = (&q[i].0, q[i].1.clone());
        if b.len() <= *slot {
            b.resize(slot + 1, 0);
        }
        for &o in objs.iter() {
            b[*slot] = o;
            self.expand(q, i + 1, b, f);
        }
    }

    fn dnf(&self, g: &GF) -> Result<Vec<Vec<Lit>>, Error> {
        let out = match g {
            GF::T => vec![vec![]],
            GF::F => vec![],
            GF::Lit(a, p) => vec![vec![(*a, *p)]],
            GF::Or(v) => {
                let mut out = Vec::new();
                for x in v {
                    out.extend(self.dnf(x)?);
                    if out.len() > self.opts.max_disjuncts {
                        return Err(self.too_big());
                    }
                }
                out
            }
            GF::And(v) => {
                let mut acc: Vec<Vec<Lit>> = vec![vec![]];
                for x in v {
                    let d = self.dnf(x)?;
                    let mut next = Vec::with_capacity(acc.len() * d.len());
                    for a in &acc {
                        for c in &d {
                            let mut m = a.clone();
                            m.extend_from_slice(c);
                            next.push(m);
                        }
                    }
                    if next.len() > self.opts.max_disjuncts {
                        return Err(self.too_big());
                    }
                    acc = next;
                }
                acc
            }
        };
        // normalise: sort, dedup, drop contradictions
        Ok(out
            .into_iter()
            .filter_map(|mut c| {
                c.sort_unstable();
                c.dedup();
                if c.windows(2).any(|w| w[0].0 == w[1].0) {
                    None
                } else {
                    Some(c)
                }
            })
            .collect())
    }
    fn too_big(&self) -> Error {
        Error::Grounding(format!(
            "a condition expands to more than {} disjuncts in DNF",
            self.opts.max_disjuncts
        ))
    }

    fn num(&self, n: &CNum, b: &[u32]) -> Result<f64, Error> {
        match n {
            CNum::Const(c) => Ok(*c),
            CNum::Func(name, args) => {
                let a: Vec<u32> = args.iter().map(|t| Self::resolve(b, t)).collect();
                self.values
                    .get(&(name.clone(), a.clone()))
                    .copied()
                    .ok_or_else(|| {
                        let objs: Vec<&str> = a
                            .iter()
                            .map(|&o| self.sym.objects[o as usize].as_str())
                            .collect();
                        Error::Grounding(format!(
                            "the value of ({name} {}) is not given in :init",
                            objs.join(" ")
                        ))
                    })
            }
        }
    }

    /// Flattens an effect into (condition-DNF-disjunct, add, del) triples; returns the cost.
    fn flatten(
        &mut self,
        e: &CE,
        b: &mut Vec<u32>,
        cond: &[Vec<Lit>],
        out: &mut Vec<(Vec<Lit>, Option<u32>, bool)>,
        cost: &mut f64,
        allow_cond: bool,
    ) -> Result<(), Error> {
        match e {
            CE::And(v) => {
                for x in v {
                    self.flatten(x, b, cond, out, cost, allow_cond)?;
                }
            }
            CE::Add(a) | CE::Del(a) => {
                let args = Self::args(b, a);
                let id = self.intern(a.pred, &args);
                for c in cond {
                    out.push((c.clone(), Some(id), matches!(e, CE::Add(_))));
                }
            }
            CE::Forall(q, body) => {
                let mut res = Ok(());
                self.expand(q, 0, b, &mut |g, b| {
                    if res.is_ok() {
                        res = g.flatten(body, b, cond, out, cost, allow_cond);
                    }
                });
                res?;
            }
            CE::When(c, body) => {
                if !allow_cond {
                    return Err(Error::Grounding(
                        "conditional effects in durative actions are not supported".into(),
                    ));
                }
                let saved = self.static_hits.len();
                let g = self.inst(c, b, true);
                self.static_hits.truncate(saved);
                let d = self.dnf(&g)?;
                let mut next = Vec::new();
                for a in cond {
                    for x in &d {
                        let mut m = a.clone();
                        m.extend_from_slice(x);
                        m.sort_unstable();
                        m.dedup();
                        if !m.windows(2).any(|w| w[0].0 == w[1].0) {
                            next.push(m);
                        }
                    }
                }
                if !next.is_empty() {
                    self.flatten(body, b, &next, out, cost, allow_cond)?;
                }
            }
            CE::Cost(n) => *cost += self.num(n, b)?,
        }
        Ok(())
    }

    fn op_name(&self, s: &Schema, b: &[u32]) -> String {
        let mut n = s.name.clone();
        for &o in &b[..s.params.len()] {
            n.push(' ');
            n.push_str(&self.sym.objects[o as usize]);
        }
        n
    }

    fn cost_of(&self, c: f64, name: &str) -> Result<Cost, Error> {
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

    fn conj(&self, g: &GF, what: &str) -> Result<Option<Vec<Lit>>, Error> {
        let mut d = self.dnf(g)?;
        match d.len() {
            0 => Ok(None),
            1 => Ok(d.pop()),
            _ => Err(Error::Grounding(format!(
                "{what}: disjunctive conditions in durative actions are not supported"
            ))),
        }
    }

    /// Instantiates schema `si` with the full binding `b` (the first `params` slots).
    fn fire_binding(&mut self, schemas: &[Schema], si: usize, b: &[u32]) -> Result<(), Error> {
        let s = &schemas[si];
        let mut b = b.to_vec();
        b.resize(s.num_slots.max(s.params.len()), 0);
        self.static_hits.clear();
        if let Some(ds) = &s.durative {
            let name = self.op_name(s, &b);
            let gs = self.inst(&ds.start, &mut b, true);
            let go = self.inst(&ds.overall, &mut b, true);
            let ge = self.inst(&ds.end, &mut b, true);
            let statics = std::mem::take(&mut self.static_hits);
            let (Some(start), Some(overall), Some(end)) = (
                self.conj(&gs, &name)?,
                self.conj(&go, &name)?,
                self.conj(&ge, &name)?,
            ) else {
                return Ok(());
            };
            let mut se = Vec::new();
            let mut ee = Vec::new();
            let mut cost = 0.0;
            self.flatten(&ds.start_eff, &mut b, &[vec![]], &mut se, &mut cost, false)?;
            self.flatten(&ds.end_eff, &mut b, &[vec![]], &mut ee, &mut cost, false)?;
            let split = |v: &[(Vec<Lit>, Option<u32>, bool)], add: bool| -> Vec<u32> {
                let mut r: Vec<u32> = v
                    .iter()
                    .filter(|x| x.2 == add)
                    .filter_map(|x| x.1)
                    .collect();
                r.sort_unstable();
                r.dedup();
                r
            };
            let (sadd, sdel, eadd, edel) = (
                split(&se, true),
                split(&se, false),
                split(&ee, true),
                split(&ee, false),
            );
            let duration = self.num(&ds.duration, &b)?;
            if !(duration >= 0.0 && duration.is_finite()) {
                return Err(Error::Grounding(format!(
                    "durative action ({name}) has duration {duration}"
                )));
            }
            // compressed action
            let achieved = |l: &Lit| {
                if l.1 {
                    sadd.contains(&l.0)
                } else {
                    sdel.contains(&l.0)
                }
            };
            let mut pre: Vec<Lit> = start.clone();
            pre.extend(overall.iter().chain(end.iter()).filter(|l| !achieved(l)));
            pre.sort_unstable();
            pre.dedup();
            if pre.windows(2).any(|w| w[0].0 == w[1].0) {
                return Ok(());
            }
            let mut add: Vec<u32> = eadd
                .iter()
                .copied()
                .chain(sadd.iter().filter(|a| !edel.contains(a)).copied())
                .collect();
            add.sort_unstable();
            add.dedup();
            let mut del: Vec<u32> = edel
                .iter()
                .chain(sdel.iter())
                .copied()
                .filter(|d| !add.contains(d))
                .collect();
            del.sort_unstable();
            del.dedup();
            // the start snap action can happen once its own conditions are reachable: its
            // adds may be what a concurrent action needs to give this action's end
            // conditions (a cycle the compressed precondition cannot see)
            if self.relaxed_ok(&start) {
                for &a in &sadd {
                    self.reach(a);
                }
            }
            if !self.relaxed_ok(&pre) {
                self.pending_pre
                    .push((si, b[..s.params.len()].to_vec(), vec![]));
                return Ok(());
            }
            // Reachability runs over snap actions: an `at start` add that the action's own
            // end deletes (a fact true only while it runs, e.g. a lit match) is missing
            // from the compressed action but reachable for actions running concurrently.
            for &a in add.iter().chain(&sadd) {
                self.reach(a);
            }
            let cost = self.cost_of(cost, &name)?;
            self.ops.push(GOp {
                name,
                pre,
                effects: vec![GEffect {
                    cond: vec![],
                    add,
                    del,
                }],
                cost,
                statics,
                temporal: Some(GTemporal {
                    duration,
                    start,
                    overall,
                    end,
                    sadd,
                    sdel,
                    eadd,
                    edel,
                }),
            });
            return Ok(());
        }
        let g = self.inst(&s.pre, &mut b, true);
        let statics = std::mem::take(&mut self.static_hits);
        let disjuncts = self.dnf(&g)?;
        if disjuncts.is_empty() {
            return Ok(());
        }
        for d in disjuncts {
            if self.relaxed_ok(&d) {
                self.make_op(schemas, si, &b, d, &statics)?;
            } else {
                self.pending_pre.push((si, b[..s.params.len()].to_vec(), d));
            }
        }
        Ok(())
    }

    fn relaxed_ok(&self, lits: &[Lit]) -> bool {
        lits.iter().all(|&(a, p)| !p || self.reached[a as usize])
    }

    fn make_op(
        &mut self,
        schemas: &[Schema],
        si: usize,
        b: &[u32],
        pre: Vec<Lit>,
        statics: &[u32],
    ) -> Result<(), Error> {
        let s = &schemas[si];
        let mut b = b.to_vec();
        let name = self.op_name(s, &b);
        let mut flat = Vec::new();
        let mut cost = 0.0;
        self.flatten(&s.effect, &mut b, &[vec![]], &mut flat, &mut cost, true)?;
        // group by condition; the precondition's literals are implied, so drop them from conditions
        let mut groups: Vec<GEffect> = Vec::new();
        for (mut c, atom, add) in flat {
            c.retain(|l| !pre.contains(l));
            if c.iter().any(|l| pre.contains(&(l.0, !l.1))) {
                continue;
            }
            let Some(a) = atom else { continue };
            let gi = match groups.iter().position(|g| g.cond == c) {
                Some(i) => i,
                None => {
                    groups.push(GEffect {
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
        if let Some(u) = groups.iter().position(|g| g.cond.is_empty()) {
            let add = groups[u].add.clone();
            groups[u].del.retain(|d| !add.contains(d));
        }
        let cost = self.cost_of(cost, &name)?;
        let idx = self.ops.len();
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
        self.ops.push(GOp {
            name,
            pre,
            effects: groups,
            cost,
            statics: statics.to_vec(),
            temporal: None,
        });
        Ok(())
    }

    /// Enumerates the bindings of schema `si` whose anchors match reached atoms; `fixed` forces
    /// anchor `k` to the atom `f`.
    fn bindings(
        &self,
        s: &Schema,
        anchors: &[&CAtom],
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
        self.bind_rec(s, anchors, &order, 0, fixed, type_ok, &mut b, out);
    }

    #[allow(clippy::too_many_arguments)]
    fn bind_rec(
        &self,
        s: &Schema,
        anchors: &[&CAtom],
        order: &[usize],
        i: usize,
        fixed: Option<(usize, u32)>,
        type_ok: &[Vec<bool>],
        b: &mut Vec<Option<u32>>,
        out: &mut Vec<Vec<u32>>,
    ) {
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
                    CTerm::Obj(x) => ok = x == o,
                    CTerm::Var(v) => match b[v] {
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
                self.bind_rec(s, anchors, order, i + 1, fixed, type_ok, b, out);
            }
            for v in set {
                b[v] = None;
            }
        }
    }
}

fn combine(conj: bool, parts: Vec<GF>) -> GF {
    let mut out = Vec::new();
    for p in parts {
        match (conj, p) {
            (true, GF::T) | (false, GF::F) => {}
            (true, GF::F) => return GF::F,
            (false, GF::T) => return GF::T,
            (true, GF::And(v)) => out.extend(v),
            (false, GF::Or(v)) => out.extend(v),
            (_, p) => out.push(p),
        }
    }
    match out.len() {
        0 => {
            if conj {
                GF::T
            } else {
                GF::F
            }
        }
        1 => out.pop().unwrap_or(GF::T),
        _ => {
            if conj {
                GF::And(out)
            } else {
                GF::Or(out)
            }
        }
    }
}

/// Positive atoms in the top-level conjunction of a condition (the join anchors).
fn anchors(f: &CF, out: &mut Vec<CAtom>) {
    match f {
        CF::And(v) => v.iter().for_each(|x| anchors(x, out)),
        CF::Atom(a) if a.args.iter().any(|t| matches!(t, CTerm::Var(_))) => out.push(a.clone()),
        _ => {}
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
    let fluent = compile::fluent_predicates(&schemas, sym.preds.len());
    let mut g = Grounder {
        sym: &sym,
        opts,
        file: &problem.file,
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
        ops: Vec::new(),
        pending_pre: Vec::new(),
        pending_eff: Vec::new(),
    };
    let _ = g.file;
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
    g.queue.clear();
    // per-schema anchors and parameter type masks
    let nobj = sym.objects.len();
    let prepared: Vec<(Vec<CAtom>, Vec<Vec<bool>>)> = schemas
        .iter()
        .map(|s| {
            let mut an = Vec::new();
            anchors(&s.pre, &mut an);
            let masks = s
                .params
                .iter()
                .map(|objs| {
                    let mut m = vec![false; nobj];
                    for &o in objs.iter() {
                        m[o as usize] = true;
                    }
                    m
                })
                .collect();
            (an, masks)
        })
        .collect();
    let mut seen: HashSet<(usize, Vec<u32>)> = HashSet::new();
    let mut buf = Vec::new();
    for (si, s) in schemas.iter().enumerate() {
        let an: Vec<&CAtom> = prepared[si].0.iter().collect();
        buf.clear();
        g.bindings(s, &an, &prepared[si].1, None, &mut buf);
        for b in std::mem::take(&mut buf) {
            if seen.insert((si, b.clone())) {
                g.fire_binding(&schemas, si, &b)?;
            }
        }
    }
    loop {
        while let Some(f) = g.queue.pop() {
            let fp = g.atom_list[f as usize].0;
            for (si, s) in schemas.iter().enumerate() {
                let an: Vec<&CAtom> = prepared[si].0.iter().collect();
                for k in 0..an.len() {
                    if an[k].pred != fp {
                        continue;
                    }
                    buf.clear();
                    g.bindings(s, &an, &prepared[si].1, Some((k, f)), &mut buf);
                    for b in std::mem::take(&mut buf) {
                        if seen.insert((si, b.clone())) {
                            g.fire_binding(&schemas, si, &b)?;
                        }
                    }
                }
            }
        }
        // re-check what waited for facts outside the join anchors
        let mut progress = false;
        for (oi, ei) in std::mem::take(&mut g.pending_eff) {
            if g.relaxed_ok(&g.ops[oi].effects[ei].cond) {
                for a in g.ops[oi].effects[ei].add.clone() {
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
                let before = g.ops.len();
                g.fire_binding(&schemas, si, &b)?;
                progress |= g.ops.len() > before;
            } else if g.relaxed_ok(&d) {
                let mut bb = b.clone();
                bb.resize(schemas[si].num_slots.max(b.len()), 0);
                g.static_hits.clear();
                let _ = g.inst(&schemas[si].pre, &mut bb, true);
                let st = std::mem::take(&mut g.static_hits);
                g.make_op(&schemas, si, &b, d, &st)?;
                progress = true;
            } else {
                g.pending_pre.push((si, b, d));
            }
        }
        if !progress && g.queue.is_empty() {
            break;
        }
    }
    finish(g, problem, &sym, &init_atoms)
}

fn unknown_obj(p: &Problem, o: &str) -> Error {
    Error::Semantic {
        file: p.file.clone(),
        line: 0,
        col: 0,
        message: format!("unknown object `{o}` in :init"),
    }
}

fn finish(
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
    let (gf, slots) = compile::goal(problem, sym)?;
    let mut b = vec![0; slots];
    let goal_g = g.inst(&gf, &mut b, true);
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
    let gops = std::mem::take(&mut g.ops);
    for op in &gops {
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
                    start_add: fids(&t.sadd),
                    start_del: fids(&t.sdel),
                    end_add: fids(&t.eadd),
                    end_del: fids(&t.edel),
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

/// Name prefix of the artificial operators that reach a disjunctive goal (never printed).
pub const GOAL_OP_PREFIX: &str = "__goal-";

#[cfg(test)]
mod tests;
