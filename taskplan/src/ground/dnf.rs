//! Disjunctive normal form of instantiated conditions: one operator is made per disjunct of a
//! precondition (operator splitting), one conditional effect per disjunct of its condition.
//! [`GroundOptions::max_disjuncts`](super::GroundOptions::max_disjuncts) bounds the expansion.

use super::instantiate::GroundFormula;
use super::{Grounder, Lit};
use crate::error::Error;

/// A conjunction of literals sorted and without duplicates, or `None` when it holds an atom
/// with both signs (it can never be true).
pub(super) fn consistent(mut c: Vec<Lit>) -> Option<Vec<Lit>> {
    c.sort_unstable();
    c.dedup();
    if c.windows(2).any(|w| w[0].0 == w[1].0) {
        None
    } else {
        Some(c)
    }
}

impl Grounder<'_> {
    /// The disjuncts of `g`, each a consistent conjunction of literals ([`consistent`]);
    /// no disjunct: `g` is false; one empty disjunct: `g` is true.
    pub(super) fn dnf(&self, g: &GroundFormula) -> Result<Vec<Vec<Lit>>, Error> {
        let out = match g {
            GroundFormula::True => vec![vec![]],
            GroundFormula::False => vec![],
            GroundFormula::Lit(a, p) => vec![vec![(*a, *p)]],
            GroundFormula::Or(v) => {
                let mut out = Vec::new();
                for x in v {
                    out.extend(self.dnf(x)?);
                    if out.len() > self.opts.max_disjuncts {
                        return Err(self.too_many_disjuncts());
                    }
                }
                out
            }
            GroundFormula::And(v) => {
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
                        return Err(self.too_many_disjuncts());
                    }
                    acc = next;
                }
                acc
            }
        };
        Ok(out.into_iter().filter_map(consistent).collect())
    }

    fn too_many_disjuncts(&self) -> Error {
        Error::Grounding(format!(
            "a condition expands to more than {} disjuncts in DNF",
            self.opts.max_disjuncts
        ))
    }

    /// `g` as one conjunction (`None`: `g` is false); a real disjunction is an error, because
    /// the timed conditions of a durative action cannot be split.
    pub(super) fn single_conjunction(
        &self,
        g: &GroundFormula,
        what: &str,
    ) -> Result<Option<Vec<Lit>>, Error> {
        let mut d = self.dnf(g)?;
        match d.len() {
            0 => Ok(None),
            1 => Ok(d.pop()),
            _ => Err(Error::Grounding(format!(
                "{what}: disjunctive conditions in durative actions are not supported"
            ))),
        }
    }
}
