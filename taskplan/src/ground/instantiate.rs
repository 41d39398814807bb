//! Instantiation: a lifted formula under a binding of its variable slots becomes a
//! [`GroundFormula`] over grounder atom ids. Quantifiers are expanded over the objects of their
//! types, negation is pushed to the atoms (negation normal form), equalities and static atoms
//! are folded to true or false, and constant parts are simplified away.

use super::Grounder;
use super::compile::{LiftedAtom, LiftedFormula, LiftedNum, LiftedTerm, QuantifiedVar};
use crate::error::Error;

/// A condition instantiated under a binding, in negation normal form: literals over grounder
/// atom ids combined by `And`/`Or`, with the constant cases folded (an `And` or `Or` never holds
/// `True`, `False` or a nested connective of its own kind).
#[derive(Debug, Clone, PartialEq)]
pub(super) enum GroundFormula {
    True,
    False,
    /// Atom id and sign (`false`: the atom must not hold).
    Lit(u32, bool),
    And(Vec<GroundFormula>),
    Or(Vec<GroundFormula>),
}

impl GroundFormula {
    /// `True` or `False`.
    pub(super) fn truth(holds: bool) -> GroundFormula {
        if holds {
            GroundFormula::True
        } else {
            GroundFormula::False
        }
    }
}

impl Grounder<'_> {
    /// The object a term stands for under binding `b`.
    pub(super) fn resolve(b: &[u32], t: &LiftedTerm) -> u32 {
        match *t {
            LiftedTerm::Var(s) => b[s],
            LiftedTerm::Obj(o) => o,
        }
    }

    /// The objects of an atom's arguments under binding `b`.
    pub(super) fn args(b: &[u32], a: &LiftedAtom) -> Vec<u32> {
        a.args.iter().map(|t| Self::resolve(b, t)).collect()
    }

    /// Instantiates `f` under binding `b` (extended with the slots of quantified variables),
    /// negated when `positive` is false. Fluent atoms are interned.
    pub(super) fn instantiate(
        &mut self,
        f: &LiftedFormula,
        b: &mut Vec<u32>,
        positive: bool,
    ) -> GroundFormula {
        match f {
            LiftedFormula::True => GroundFormula::truth(positive),
            LiftedFormula::Atom(a) => {
                let args = Self::args(b, a);
                if self.is_static_pred[a.pred as usize] {
                    self.evaluate_static(a.pred, &args, positive)
                } else {
                    GroundFormula::Lit(self.intern(a.pred, &args), positive)
                }
            }
            LiftedFormula::Eq(x, y) => {
                let equal = Self::resolve(b, x) == Self::resolve(b, y);
                GroundFormula::truth(equal == positive)
            }
            LiftedFormula::Not(x) => self.instantiate(x, b, !positive),
            LiftedFormula::And(v) | LiftedFormula::Or(v) => {
                let conj = matches!(f, LiftedFormula::And(_)) == positive;
                let parts: Vec<GroundFormula> =
                    v.iter().map(|x| self.instantiate(x, b, positive)).collect();
                combine(conj, parts)
            }
            LiftedFormula::Exists(q, body) | LiftedFormula::Forall(q, body) => {
                let conj = matches!(f, LiftedFormula::Forall(..)) == positive;
                let mut parts = Vec::new();
                self.expand(q, 0, b, &mut |g, b| {
                    parts.push(g.instantiate(body, b, positive))
                });
                combine(conj, parts)
            }
        }
    }

    /// Calls `f` once per assignment of the quantified variables `q[i..]` to objects of their
    /// types, with the assignment written into their slots of `b`.
    pub(super) fn expand(
        &mut self,
        q: &[QuantifiedVar],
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

    /// The value of a numeric expression under binding `b`; a function value missing from
    /// `:init` is an error.
    pub(super) fn evaluate_num(&self, n: &LiftedNum, b: &[u32]) -> Result<f64, Error> {
        match n {
            LiftedNum::Const(c) => Ok(*c),
            LiftedNum::Func(name, args) => {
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
}

/// A conjunction (`conj`) or disjunction of `parts`, simplified: neutral constants dropped,
/// absorbing constants returned, nested connectives of the same kind flattened, one part
/// returned as itself.
fn combine(conj: bool, parts: Vec<GroundFormula>) -> GroundFormula {
    let mut out = Vec::new();
    for p in parts {
        match (conj, p) {
            (true, GroundFormula::True) | (false, GroundFormula::False) => {}
            (true, GroundFormula::False) => return GroundFormula::False,
            (false, GroundFormula::True) => return GroundFormula::True,
            (true, GroundFormula::And(v)) => out.extend(v),
            (false, GroundFormula::Or(v)) => out.extend(v),
            (_, p) => out.push(p),
        }
    }
    match out.len() {
        0 => GroundFormula::truth(conj),
        1 => out.pop().unwrap_or(GroundFormula::True),
        _ => {
            if conj {
                GroundFormula::And(out)
            } else {
                GroundFormula::Or(out)
            }
        }
    }
}
