//! A plan validator on the *lifted* domain (independent of the grounder): it checks each step's
//! precondition in the current state, applies the effects (conditional effects evaluated in the
//! state before the step; deletes before adds, so adds win), adds up the costs and finally checks
//! the goal. The first failing step is explained. Durative actions are checked with the
//! compressed semantics (start conditions, start effects, over-all and end conditions, end
//! effects); [`crate::temporal::validate_schedule`] checks timed plans.

use crate::error::Error;
use crate::ground::compile::Symbols;
use crate::pddl::{Domain, Effect, Formula, GroundAtom, NumExpr, Problem, Term, TimeSpec, Typed};
use crate::plan::{Plan, Step};
use std::collections::{BTreeSet, HashMap};

/// The validator's verdict.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Verdict {
    /// The plan is executable and reaches the goal.
    Valid {
        /// Total cost (`total-cost` if the problem minimises it, else the number of steps).
        cost: f64,
    },
    /// Step `step` (0-based; `plan.len()` for the goal check) fails.
    Invalid {
        /// Index of the failing step (or the plan length for "goal not reached").
        step: usize,
        /// Why.
        reason: String,
    },
}

impl Verdict {
    /// Whether the plan is valid.
    pub fn is_valid(&self) -> bool {
        matches!(self, Verdict::Valid { .. })
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Verdict::Valid { cost } => write!(f, "plan valid, cost {cost}"),
            Verdict::Invalid { step, reason } => {
                write!(f, "plan invalid at step {}: {reason}", step + 1)
            }
        }
    }
}

/// A world state of ground atoms.
pub type World = BTreeSet<GroundAtom>;

#[derive(Debug, Clone)]
pub(crate) struct Evaluator<'a> {
    pub sym: Symbols,
    pub domain: &'a Domain,
    pub values: HashMap<GroundAtom, f64>,
}

type Env = Vec<(String, String)>;

fn lookup<'e>(env: &'e Env, v: &str) -> Option<&'e str> {
    env.iter()
        .rev()
        .find(|(n, _)| n == v)
        .map(|(_, o)| o.as_str())
}

impl<'a> Evaluator<'a> {
    pub fn new(domain: &'a Domain, problem: &Problem) -> Result<Self, Error> {
        Ok(Evaluator {
            sym: Symbols::new(domain, problem)?,
            domain,
            values: problem.init_values.iter().cloned().collect(),
        })
    }

    fn term(&self, t: &Term, env: &Env) -> String {
        match t {
            Term::Var(v) => lookup(env, v).unwrap_or(v).to_string(),
            Term::Const(c) => c.clone(),
        }
    }
    fn ground(&self, pred: &str, args: &[Term], env: &Env) -> GroundAtom {
        GroundAtom {
            pred: pred.to_string(),
            args: args.iter().map(|t| self.term(t, env)).collect(),
        }
    }
    fn objects(&self, v: &Typed) -> Vec<String> {
        self.sym
            .objects_of(&v.ty)
            .map(|o| {
                o.iter()
                    .map(|&i| self.sym.objects[i as usize].clone())
                    .collect()
            })
            .unwrap_or_default()
    }
    fn each_binding(
        &self,
        vars: &[Typed],
        env: &mut Env,
        f: &mut dyn FnMut(&mut Env) -> bool,
    ) -> bool {
        // returns false as soon as f returns false
        let Some((v, rest)) = vars.split_first() else {
            return f(env);
        };
        for o in self.objects(v) {
            env.push((v.name.clone(), o));
            let ok = self.each_binding(rest, env, f);
            env.pop();
            if !ok {
                return false;
            }
        }
        true
    }

    /// `None` if `f` has truth value `want` in `w`, else a reason why not.
    pub fn why_not(&self, f: &Formula, w: &World, env: &mut Env, want: bool) -> Option<String> {
        match f {
            Formula::True => (!want).then(|| "`true` is never false".to_string()),
            Formula::Atom(a) => {
                let g = self.ground(&a.pred, &a.args, env);
                (w.contains(&g) != want)
                    .then(|| format!("{g} is {}", if want { "false" } else { "true" }))
            }
            Formula::Eq(x, y) => {
                let (x, y) = (self.term(x, env), self.term(y, env));
                ((x == y) != want)
                    .then(|| format!("(= {x} {y}) is {}", if want { "false" } else { "true" }))
            }
            Formula::Not(x) => self.why_not(x, w, env, !want),
            Formula::And(v) | Formula::Or(v) => {
                let conj = matches!(f, Formula::And(_)) == want;
                if conj {
                    v.iter().find_map(|x| self.why_not(x, w, env, want))
                } else {
                    let reasons: Vec<String> = v
                        .iter()
                        .map(|x| self.why_not(x, w, env, want))
                        .collect::<Option<_>>()?;
                    Some(format!("no alternative holds ({})", reasons.join("; ")))
                }
            }
            Formula::Imply(a, b) => self.why_not(
                &Formula::Or(vec![Formula::Not(a.clone()), (**b).clone()]),
                w,
                env,
                want,
            ),
            Formula::Exists(vs, body) | Formula::Forall(vs, body) => {
                let universal = matches!(f, Formula::Forall(..)) == want;
                let mut first = None;
                let mut any = false;
                self.each_binding(vs, env, &mut |env| {
                    let r = self.why_not(body, w, env, want);
                    if universal {
                        if let Some(r) = r {
                            let b: Vec<String> = env[env.len() - vs.len()..]
                                .iter()
                                .map(|(n, o)| format!("{n} = {o}"))
                                .collect();
                            first = Some(format!("for {}: {r}", b.join(", ")));
                            return false;
                        }
                    } else if r.is_none() {
                        any = true;
                        return false;
                    }
                    true
                });
                if universal {
                    first
                } else {
                    (!any).then(|| {
                        format!(
                            "no binding of {} makes the condition hold",
                            vs.iter()
                                .map(|v| v.name.as_str())
                                .collect::<Vec<_>>()
                                .join(" ")
                        )
                    })
                }
            }
        }
    }

    fn num(&self, n: &NumExpr, env: &Env) -> Result<f64, String> {
        match n {
            NumExpr::Const(c) => Ok(*c),
            NumExpr::Func(name, args) => {
                let g = self.ground(name, args, env);
                self.values
                    .get(&g)
                    .copied()
                    .ok_or_else(|| format!("the value of {g} is undefined"))
            }
        }
    }

    /// Collects the effects that fire in `w` (conditions evaluated in `w`).
    pub fn effects(
        &self,
        e: &Effect,
        w: &World,
        env: &mut Env,
        add: &mut Vec<GroundAtom>,
        del: &mut Vec<GroundAtom>,
        cost: &mut f64,
    ) -> Result<(), String> {
        match e {
            Effect::And(v) => {
                for x in v {
                    self.effects(x, w, env, add, del, cost)?;
                }
            }
            Effect::Add(a) => add.push(self.ground(&a.pred, &a.args, env)),
            Effect::Del(a) => del.push(self.ground(&a.pred, &a.args, env)),
            Effect::Forall(vs, body) => {
                let mut res = Ok(());
                self.each_binding(vs, env, &mut |env| {
                    res = self.effects(body, w, env, add, del, cost);
                    res.is_ok()
                });
                res?;
            }
            Effect::When(c, body) => {
                if self.why_not(c, w, env, true).is_none() {
                    self.effects(body, w, env, add, del, cost)?;
                }
            }
            Effect::IncreaseCost(n) => *cost += self.num(n, env)?,
        }
        Ok(())
    }

    /// Binds the parameters of `step`'s action; checks arity and types.
    pub fn bind(&self, params: &[Typed], step: &Step) -> Result<Env, String> {
        if params.len() != step.args.len() {
            return Err(format!(
                "{step}: `{}` takes {} arguments, got {}",
                step.action,
                params.len(),
                step.args.len()
            ));
        }
        let mut env = Env::new();
        for (p, a) in params.iter().zip(&step.args) {
            let Some(&oi) = self.sym.obj_index.get(a) else {
                return Err(format!("{step}: unknown object `{a}`"));
            };
            if !p
                .ty
                .iter()
                .any(|t| self.sym.object_types[oi as usize].contains(t))
            {
                return Err(format!(
                    "{step}: `{a}` is not of type {} (parameter {})",
                    p.ty.join("/"),
                    p.name
                ));
            }
            env.push((p.name.clone(), a.clone()));
        }
        Ok(env)
    }

    /// Applies one step; returns its cost or why it fails.
    pub fn step(&self, step: &Step, w: &mut World, metric: bool) -> Result<f64, String> {
        self.step_with(step, w, metric, true)
    }

    /// [`Evaluator::step`], checking the conditions only when `check`.
    pub fn step_with(
        &self,
        step: &Step,
        w: &mut World,
        metric: bool,
        check: bool,
    ) -> Result<f64, String> {
        let apply = |w: &mut World, add: Vec<GroundAtom>, del: Vec<GroundAtom>| {
            for d in del {
                w.remove(&d);
            }
            for a in add {
                w.insert(a);
            }
        };
        if let Some(a) = self.domain.actions.iter().find(|a| a.name == step.action) {
            let mut env = self.bind(&a.params, step)?;
            if check && let Some(r) = self.why_not(&a.pre, w, &mut env, true) {
                return Err(format!("{step}: precondition not satisfied: {r}"));
            }
            let (mut add, mut del, mut cost) = (vec![], vec![], 0.0);
            self.effects(&a.effect, w, &mut env, &mut add, &mut del, &mut cost)
                .map_err(|r| format!("{step}: {r}"))?;
            apply(w, add, del);
            return Ok(if metric { cost } else { 1.0 });
        }
        if let Some(a) = self
            .domain
            .durative_actions
            .iter()
            .find(|a| a.name == step.action)
        {
            let mut env = self.bind(&a.params, step)?;
            let mut cost = 0.0;
            for phase in [TimeSpec::AtStart, TimeSpec::AtEnd] {
                for (t, c) in &a.cond {
                    let checked_now = if phase == TimeSpec::AtStart {
                        *t == TimeSpec::AtStart
                    } else {
                        *t != TimeSpec::AtStart
                    };
                    if check
                        && checked_now
                        && let Some(r) = self.why_not(c, w, &mut env, true)
                    {
                        return Err(format!(
                            "{step}: {} condition not satisfied: {r}",
                            if *t == TimeSpec::AtStart {
                                "at start"
                            } else if *t == TimeSpec::OverAll {
                                "over all"
                            } else {
                                "at end"
                            }
                        ));
                    }
                }
                let (mut add, mut del) = (vec![], vec![]);
                for (t, e) in &a.effect {
                    if *t == phase {
                        self.effects(e, w, &mut env, &mut add, &mut del, &mut cost)
                            .map_err(|r| format!("{step}: {r}"))?;
                    }
                }
                apply(w, add, del);
            }
            return Ok(if metric { cost } else { 1.0 });
        }
        Err(format!(
            "{step}: the domain has no action `{}`",
            step.action
        ))
    }
}

/// The initial world of a problem.
pub fn initial_world(problem: &Problem) -> World {
    problem.init.iter().cloned().collect()
}

/// Validates `plan` for `problem` in `domain`.
pub fn validate(domain: &Domain, problem: &Problem, plan: &Plan) -> Result<Verdict, Error> {
    let ev = Evaluator::new(domain, problem)?;
    let mut w = initial_world(problem);
    let mut total = 0.0;
    for (i, s) in plan.steps.iter().enumerate() {
        match ev.step(s, &mut w, problem.minimize_total_cost) {
            Ok(c) => total += c,
            Err(reason) => return Ok(Verdict::Invalid { step: i, reason }),
        }
    }
    if let Some(r) = ev.why_not(&problem.goal, &w, &mut Vec::new(), true) {
        return Ok(Verdict::Invalid {
            step: plan.len(),
            reason: format!("the goal is not reached: {r}"),
        });
    }
    Ok(Verdict::Valid { cost: total })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pddl::{parse_domain, parse_problem};

    const D: &str = "(define (domain v) (:requirements :adl :action-costs) (:types ball room) (:predicates (at ?b - ball ?r - room) (lit ?r - room)) (:functions (total-cost))
      (:action move :parameters (?b - ball ?f ?t - room) :precondition (and (at ?b ?f) (not (= ?f ?t)))
        :effect (and (not (at ?b ?f)) (at ?b ?t) (when (not (lit ?t)) (lit ?t)) (increase (total-cost) 3)))
      (:action off :parameters () :precondition (forall (?r - room) (lit ?r)) :effect (forall (?r - room) (not (lit ?r)))))";
    const P: &str = "(define (problem p) (:domain v) (:objects b - ball r1 r2 - room) (:init (at b r1) (lit r1)) (:goal (and (at b r1) (not (lit r2)))) (:metric minimize (total-cost)))";

    fn check(plan: &str) -> Verdict {
        let d = parse_domain("d", D).unwrap();
        let p = parse_problem("p", P).unwrap();
        validate(&d, &p, &Plan::parse(plan).unwrap()).unwrap()
    }

    #[test]
    fn valid_plan_with_conditional_and_universal_effects() {
        assert_eq!(
            check("(move b r1 r2)\n(move b r2 r1)\n(off)"),
            Verdict::Valid { cost: 6.0 }
        );
    }

    #[test]
    fn explains_the_first_failing_step() {
        let v = check("(move b r1 r2)\n(move b r1 r2)");
        assert_eq!(
            v,
            Verdict::Invalid {
                step: 1,
                reason: "(move b r1 r2): precondition not satisfied: (at b r1) is false".into()
            }
        );
        let v = check("(off)");
        assert_eq!(
            v,
            Verdict::Invalid {
                step: 0,
                reason: "(off): precondition not satisfied: for ?r = r2: (lit r2) is false".into()
            }
        );
        let v = check("(move b r1 r2)\n(move b r2 r1)");
        assert_eq!(
            v,
            Verdict::Invalid {
                step: 2,
                reason: "the goal is not reached: (lit r2) is true".into()
            }
        );
        let v = check("(move r1 b r2)");
        assert!(
            matches!(v, Verdict::Invalid { step: 0, ref reason } if reason.contains("not of type ball")),
            "{v:?}"
        );
    }
}
