//! Resolves names of the lifted AST to indices: objects, predicates, variable slots, types.
//!
//! The `Lifted*` types are the domain's formulas and effects after name resolution: predicates and
//! objects are indices into [`Symbols`], variables are slots of a binding (parameters first, then
//! one slot per quantified variable). They are still lifted; the grounder instantiates them.

use super::types::TypeHierarchy;
use crate::error::Error;
use crate::pddl::{self, Domain, Effect, Formula, NumExpr, Pos, Problem, Term, TimeSpec, Typed};
use std::collections::HashMap;

/// A term after name resolution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LiftedTerm {
    /// A variable: its slot in the binding.
    Var(usize),
    /// An object or constant: its index in [`Symbols::objects`].
    Obj(u32),
}

/// An atom after name resolution: a predicate index and its argument terms.
#[derive(Debug, Clone)]
pub(crate) struct LiftedAtom {
    pub pred: u32,
    pub args: Vec<LiftedTerm>,
}

/// A quantified variable: its slot and the objects it ranges over.
pub(crate) type QuantifiedVar = (usize, std::rc::Rc<Vec<u32>>);

/// A condition (precondition, `when` condition or goal) after name resolution; `imply` is
/// already rewritten as `(or (not a) b)`.
#[derive(Debug, Clone)]
pub(crate) enum LiftedFormula {
    True,
    Atom(LiftedAtom),
    Eq(LiftedTerm, LiftedTerm),
    And(Vec<LiftedFormula>),
    Or(Vec<LiftedFormula>),
    Not(Box<LiftedFormula>),
    Exists(Vec<QuantifiedVar>, Box<LiftedFormula>),
    Forall(Vec<QuantifiedVar>, Box<LiftedFormula>),
}

/// A numeric expression (an action cost or a duration): a constant or a function value from
/// the problem's `:init`.
#[derive(Debug, Clone)]
pub(crate) enum LiftedNum {
    Const(f64),
    Func(String, Vec<LiftedTerm>),
}

/// An effect after name resolution.
#[derive(Debug, Clone)]
pub(crate) enum LiftedEffect {
    And(Vec<LiftedEffect>),
    Add(LiftedAtom),
    Del(LiftedAtom),
    Forall(Vec<QuantifiedVar>, Box<LiftedEffect>),
    When(LiftedFormula, Box<LiftedEffect>),
    Cost(LiftedNum),
}

/// An action schema ready for grounding (durative ones keep their timed parts).
#[derive(Debug, Clone)]
pub(crate) struct Schema {
    pub name: String,
    /// Candidate objects per parameter.
    pub params: Vec<std::rc::Rc<Vec<u32>>>,
    pub num_slots: usize,
    pub pre: LiftedFormula,
    pub effect: LiftedEffect,
    pub durative: Option<DurativeSchema>,
}

/// The timed parts of a durative action schema.
#[derive(Debug, Clone)]
pub(crate) struct DurativeSchema {
    pub duration: LiftedNum,
    pub start: LiftedFormula,
    pub overall: LiftedFormula,
    pub end: LiftedFormula,
    pub start_eff: LiftedEffect,
    pub end_eff: LiftedEffect,
}

/// Symbol tables of a domain/problem pair.
#[derive(Debug, Clone)]
pub(crate) struct Symbols {
    pub objects: Vec<String>,
    pub obj_index: HashMap<String, u32>,
    pub preds: Vec<(String, usize)>,
    pub pred_index: HashMap<String, u32>,
    /// Objects of every type (transitively).
    pub type_objects: HashMap<String, std::rc::Rc<Vec<u32>>>,
    /// The type names of each object (declared and inherited).
    pub object_types: Vec<Vec<String>>,
}

fn sem(file: &str, pos: Pos, message: String) -> Error {
    Error::Semantic {
        file: file.to_string(),
        line: pos.line,
        col: pos.col,
        message,
    }
}

impl Symbols {
    pub fn new(d: &Domain, p: &Problem) -> Result<Symbols, Error> {
        let types = TypeHierarchy::new(d);
        let mut objects = Vec::new();
        let mut obj_index = HashMap::new();
        let mut object_types: Vec<Vec<String>> = Vec::new();
        for (o, file) in d
            .constants
            .iter()
            .map(|o| (o, &d.file))
            .chain(p.objects.iter().map(|o| (o, &p.file)))
        {
            for t in &o.ty {
                if !types.is_declared(t) {
                    return Err(Error::Semantic {
                        file: file.clone(),
                        line: 0,
                        col: 0,
                        message: format!("object `{}` has undeclared type `{t}`", o.name),
                    });
                }
            }
            let idx = *obj_index.entry(o.name.clone()).or_insert_with(|| {
                objects.push(o.name.clone());
                object_types.push(Vec::new());
                objects.len() as u32 - 1
            });
            for t in &o.ty {
                for a in types.ancestors(t) {
                    if !object_types[idx as usize].contains(&a) {
                        object_types[idx as usize].push(a);
                    }
                }
            }
        }
        let type_objects = types.objects_by_type(&object_types);
        let mut preds = Vec::new();
        let mut pred_index = HashMap::new();
        for pd in &d.predicates {
            pred_index.insert(pd.name.clone(), preds.len() as u32);
            preds.push((pd.name.clone(), pd.params.len()));
        }
        Ok(Symbols {
            objects,
            obj_index,
            preds,
            pred_index,
            type_objects,
            object_types,
        })
    }
}

pub(crate) struct Compiler<'a> {
    pub sym: &'a Symbols,
    pub file: &'a str,
    pub scope: Vec<(String, usize)>,
    pub num_slots: usize,
    pub pos: Pos,
}

impl Compiler<'_> {
    fn bind(&mut self, vars: &[Typed]) -> Result<Vec<QuantifiedVar>, Error> {
        let mut out = Vec::new();
        for v in vars {
            let objs = self.sym.objects_of(&v.ty).ok_or_else(|| {
                sem(
                    self.file,
                    self.pos,
                    format!(
                        "variable `{}` has undeclared type `{}`",
                        v.name,
                        v.ty.join(" ")
                    ),
                )
            })?;
            self.scope.push((v.name.clone(), self.num_slots));
            out.push((self.num_slots, objs));
            self.num_slots += 1;
        }
        Ok(out)
    }
    fn unbind(&mut self, n: usize) {
        self.scope.truncate(self.scope.len() - n);
    }
    fn term(&self, t: &Term, pos: Pos) -> Result<LiftedTerm, Error> {
        match t {
            Term::Var(v) => self
                .scope
                .iter()
                .rev()
                .find(|(n, _)| n == v)
                .map(|&(_, s)| LiftedTerm::Var(s))
                .ok_or_else(|| {
                    sem(
                        self.file,
                        pos,
                        format!("variable `{v}` is not bound by the parameters or a quantifier"),
                    )
                }),
            Term::Const(c) => self
                .sym
                .obj_index
                .get(c)
                .map(|&o| LiftedTerm::Obj(o))
                .ok_or_else(|| sem(self.file, pos, format!("unknown object or constant `{c}`"))),
        }
    }
    fn atom(&self, a: &pddl::Atom) -> Result<LiftedAtom, Error> {
        let &pred = self.sym.pred_index.get(&a.pred).ok_or_else(|| {
            sem(
                self.file,
                a.pos,
                format!("undeclared predicate `{}`", a.pred),
            )
        })?;
        let arity = self.sym.preds[pred as usize].1;
        if arity != a.args.len() {
            return Err(sem(
                self.file,
                a.pos,
                format!(
                    "predicate `{}` takes {arity} arguments, got {}",
                    a.pred,
                    a.args.len()
                ),
            ));
        }
        let args = a
            .args
            .iter()
            .map(|t| self.term(t, a.pos))
            .collect::<Result<_, _>>()?;
        Ok(LiftedAtom { pred, args })
    }
    pub fn formula(&mut self, f: &Formula) -> Result<LiftedFormula, Error> {
        Ok(match f {
            Formula::True => LiftedFormula::True,
            Formula::Atom(a) => LiftedFormula::Atom(self.atom(a)?),
            Formula::Eq(a, b) => {
                LiftedFormula::Eq(self.term(a, self.pos)?, self.term(b, self.pos)?)
            }
            Formula::And(v) => LiftedFormula::And(
                v.iter()
                    .map(|x| self.formula(x))
                    .collect::<Result<_, _>>()?,
            ),
            Formula::Or(v) => LiftedFormula::Or(
                v.iter()
                    .map(|x| self.formula(x))
                    .collect::<Result<_, _>>()?,
            ),
            Formula::Not(x) => LiftedFormula::Not(Box::new(self.formula(x)?)),
            Formula::Imply(a, b) => LiftedFormula::Or(vec![
                LiftedFormula::Not(Box::new(self.formula(a)?)),
                self.formula(b)?,
            ]),
            Formula::Exists(vs, body) | Formula::Forall(vs, body) => {
                let q = self.bind(vs)?;
                let b = self.formula(body)?;
                self.unbind(vs.len());
                if matches!(f, Formula::Exists(..)) {
                    LiftedFormula::Exists(q, Box::new(b))
                } else {
                    LiftedFormula::Forall(q, Box::new(b))
                }
            }
        })
    }
    fn num(&self, n: &NumExpr) -> Result<LiftedNum, Error> {
        Ok(match n {
            NumExpr::Const(c) => LiftedNum::Const(*c),
            NumExpr::Func(name, args) => LiftedNum::Func(
                name.clone(),
                args.iter()
                    .map(|t| self.term(t, self.pos))
                    .collect::<Result<_, _>>()?,
            ),
        })
    }
    pub fn effect(&mut self, e: &Effect) -> Result<LiftedEffect, Error> {
        Ok(match e {
            Effect::And(v) => {
                LiftedEffect::And(v.iter().map(|x| self.effect(x)).collect::<Result<_, _>>()?)
            }
            Effect::Add(a) => LiftedEffect::Add(self.atom(a)?),
            Effect::Del(a) => LiftedEffect::Del(self.atom(a)?),
            Effect::Forall(vs, body) => {
                let q = self.bind(vs)?;
                let b = self.effect(body)?;
                self.unbind(vs.len());
                LiftedEffect::Forall(q, Box::new(b))
            }
            Effect::When(c, body) => {
                LiftedEffect::When(self.formula(c)?, Box::new(self.effect(body)?))
            }
            Effect::IncreaseCost(n) => LiftedEffect::Cost(self.num(n)?),
        })
    }
}

/// Compiles every action of the domain into a [`Schema`].
pub(crate) fn schemas(d: &Domain, sym: &Symbols) -> Result<Vec<Schema>, Error> {
    let mut out = Vec::new();
    for a in &d.actions {
        let mut c = Compiler {
            sym,
            file: &d.file,
            scope: vec![],
            num_slots: 0,
            pos: a.pos,
        };
        let params: Vec<_> = c.bind(&a.params)?.into_iter().map(|q| q.1).collect();
        let pre = c.formula(&a.pre)?;
        let effect = c.effect(&a.effect)?;
        out.push(Schema {
            name: a.name.clone(),
            params,
            num_slots: c.num_slots,
            pre,
            effect,
            durative: None,
        });
    }
    for a in &d.durative_actions {
        let mut c = Compiler {
            sym,
            file: &d.file,
            scope: vec![],
            num_slots: 0,
            pos: a.pos,
        };
        let params: Vec<_> = c.bind(&a.params)?.into_iter().map(|q| q.1).collect();
        let mut parts = [vec![], vec![], vec![]];
        for (t, f) in &a.cond {
            let i = match t {
                TimeSpec::AtStart => 0,
                TimeSpec::OverAll => 1,
                TimeSpec::AtEnd => 2,
            };
            parts[i].push(c.formula(f)?);
        }
        let mut effs = [vec![], vec![]];
        for (t, e) in &a.effect {
            effs[usize::from(*t == TimeSpec::AtEnd)].push(c.effect(e)?);
        }
        let duration = c.num(&a.duration)?;
        let [s, o, e] = parts;
        let [se, ee] = effs;
        let pre = LiftedFormula::And(vec![
            LiftedFormula::And(s.clone()),
            LiftedFormula::And(o.clone()),
            LiftedFormula::And(e.clone()),
        ]);
        let effect = LiftedEffect::And(vec![
            LiftedEffect::And(se.clone()),
            LiftedEffect::And(ee.clone()),
        ]);
        out.push(Schema {
            name: a.name.clone(),
            params,
            num_slots: c.num_slots,
            pre,
            effect,
            durative: Some(DurativeSchema {
                duration,
                start: LiftedFormula::And(s),
                overall: LiftedFormula::And(o),
                end: LiftedFormula::And(e),
                start_eff: LiftedEffect::And(se),
                end_eff: LiftedEffect::And(ee),
            }),
        });
    }
    Ok(out)
}

/// Compiles a problem goal.
pub(crate) fn goal(p: &Problem, sym: &Symbols) -> Result<(LiftedFormula, usize), Error> {
    let mut c = Compiler {
        sym,
        file: &p.file,
        scope: vec![],
        num_slots: 0,
        pos: Pos::default(),
    };
    let f = c.formula(&p.goal)?;
    Ok((f, c.num_slots))
}
