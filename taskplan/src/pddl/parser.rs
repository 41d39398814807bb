//! From s-expressions to the lifted AST, with positioned errors.

use super::ParseError;
use super::ast::*;
use super::lexer::{Pos, SExpr, read_sexpr};

/// Requirements this planner implements.
pub const SUPPORTED_REQUIREMENTS: &[&str] = &[
    "strips",
    "typing",
    "negative-preconditions",
    "equality",
    "disjunctive-preconditions",
    "existential-preconditions",
    "universal-preconditions",
    "quantified-preconditions",
    "conditional-effects",
    "adl",
    "action-costs",
    "durative-actions",
];

/// Deepest nesting of conditions and effects accepted (keeps recursion bounded).
pub const MAX_DEPTH: usize = 256;

struct P<'a> {
    file: &'a str,
    depth: std::cell::Cell<usize>,
}

fn describe(e: &SExpr) -> String {
    match e {
        SExpr::Atom(s, _) => format!("`{s}`"),
        SExpr::List(items, _, _) => match items.first() {
            Some(SExpr::Atom(s, _)) => format!("a list starting with `{s}`"),
            Some(_) => "a nested list".to_string(),
            None => "`()`".to_string(),
        },
    }
}

impl P<'_> {
    fn err(&self, pos: Pos, expected: impl Into<String>, found: impl Into<String>) -> ParseError {
        ParseError {
            file: self.file.to_string(),
            line: pos.line,
            col: pos.col,
            expected: expected.into(),
            found: found.into(),
        }
    }
    fn unexpected(&self, e: &SExpr, expected: &str) -> ParseError {
        self.err(e.pos(), expected, describe(e))
    }
    fn list<'e>(
        &self,
        e: &'e SExpr,
        expected: &str,
    ) -> Result<(&'e [SExpr], Pos, Pos), ParseError> {
        match e {
            SExpr::List(items, p, end) => Ok((items, *p, *end)),
            _ => Err(self.unexpected(e, expected)),
        }
    }
    fn sym<'e>(&self, e: &'e SExpr, expected: &str) -> Result<&'e str, ParseError> {
        match e {
            SExpr::Atom(s, _) if !s.starts_with('?') && !s.starts_with(':') => Ok(s),
            _ => Err(self.unexpected(e, expected)),
        }
    }
    fn head<'e>(
        &self,
        items: &'e [SExpr],
        open: Pos,
        expected: &str,
    ) -> Result<&'e str, ParseError> {
        match items.first() {
            Some(SExpr::Atom(s, _)) => Ok(s),
            Some(e) => Err(self.unexpected(e, expected)),
            None => Err(self.err(open, expected, "`()`")),
        }
    }
    fn arg<'e>(
        &self,
        items: &'e [SExpr],
        i: usize,
        end: Pos,
        expected: &str,
    ) -> Result<&'e SExpr, ParseError> {
        items.get(i).ok_or_else(|| self.err(end, expected, "`)`"))
    }

    /// `a b - t c - (either u v) d` → typed names (default type `object`).
    fn typed_list(&self, items: &[SExpr], vars: bool) -> Result<Vec<Typed>, ParseError> {
        let what = if vars { "a variable `?name`" } else { "a name" };
        let mut out = Vec::new();
        let mut pending: Vec<String> = Vec::new();
        let mut i = 0;
        while i < items.len() {
            match &items[i] {
                SExpr::Atom(s, p) if s == "-" => {
                    let Some(t) = items.get(i + 1) else {
                        return Err(self.err(*p, "a type after `-`", "`)`"));
                    };
                    if pending.is_empty() {
                        return Err(self.err(*p, what, "`-`"));
                    }
                    let ty = self.type_ref(t)?;
                    for n in pending.drain(..) {
                        out.push(Typed {
                            name: n,
                            ty: ty.clone(),
                        });
                    }
                    i += 2;
                }
                SExpr::Atom(s, p) => {
                    if vars != s.starts_with('?') || s.starts_with(':') {
                        return Err(self.err(*p, what, format!("`{s}`")));
                    }
                    pending.push(s.clone());
                    i += 1;
                }
                e => return Err(self.unexpected(e, what)),
            }
        }
        for n in pending {
            out.push(Typed {
                name: n,
                ty: vec!["object".into()],
            });
        }
        Ok(out)
    }
    fn type_ref(&self, e: &SExpr) -> Result<Vec<String>, ParseError> {
        match e {
            SExpr::List(items, open, _) => {
                let h = self.head(items, *open, "`either`")?;
                if h != "either" {
                    return Err(self.unexpected(&items[0], "`either`"));
                }
                items[1..]
                    .iter()
                    .map(|t| self.sym(t, "a type name").map(str::to_string))
                    .collect()
            }
            _ => Ok(vec![self.sym(e, "a type name")?.to_string()]),
        }
    }
    fn term(&self, e: &SExpr) -> Result<Term, ParseError> {
        match e {
            SExpr::Atom(s, _) if s.starts_with('?') => Ok(Term::Var(s.clone())),
            SExpr::Atom(s, _) if !s.starts_with(':') => Ok(Term::Const(s.clone())),
            _ => Err(self.unexpected(e, "a variable or object name")),
        }
    }
    fn atom(&self, items: &[SExpr], pos: Pos) -> Result<Atom, ParseError> {
        let pred = self.sym(&items[0], "a predicate name")?.to_string();
        let args = items[1..]
            .iter()
            .map(|t| self.term(t))
            .collect::<Result<_, _>>()?;
        Ok(Atom { pred, args, pos })
    }

    fn enter(&self, pos: Pos) -> Result<(), ParseError> {
        if self.depth.get() >= MAX_DEPTH {
            return Err(self.err(
                pos,
                format!("at most {MAX_DEPTH} levels of nesting"),
                "deeper nesting",
            ));
        }
        self.depth.set(self.depth.get() + 1);
        Ok(())
    }

    fn formula(&self, e: &SExpr) -> Result<Formula, ParseError> {
        self.enter(e.pos())?;
        let r = self.formula_inner(e);
        self.depth.set(self.depth.get() - 1);
        r
    }

    fn formula_inner(&self, e: &SExpr) -> Result<Formula, ParseError> {
        let (items, open, end) = self.list(e, "a condition in parentheses")?;
        if items.is_empty() {
            return Ok(Formula::True);
        }
        let h = self.head(items, open, "a predicate or a connective")?;
        Ok(match h {
            "and" => Formula::And(
                items[1..]
                    .iter()
                    .map(|x| self.formula(x))
                    .collect::<Result<_, _>>()?,
            ),
            "or" => Formula::Or(
                items[1..]
                    .iter()
                    .map(|x| self.formula(x))
                    .collect::<Result<_, _>>()?,
            ),
            "not" => {
                if items.len() != 2 {
                    return Err(self.err(
                        open,
                        "`(not CONDITION)` with one condition",
                        format!("{} arguments", items.len() - 1),
                    ));
                }
                Formula::Not(Box::new(self.formula(&items[1])?))
            }
            "imply" => {
                if items.len() != 3 {
                    return Err(self.err(
                        open,
                        "`(imply A B)`",
                        format!("{} arguments", items.len() - 1),
                    ));
                }
                Formula::Imply(
                    Box::new(self.formula(&items[1])?),
                    Box::new(self.formula(&items[2])?),
                )
            }
            "exists" | "forall" => {
                let (vs, _, _) = self.list(
                    self.arg(items, 1, end, "a variable list")?,
                    "a variable list",
                )?;
                let vars = self.typed_list(vs, true)?;
                let body = self.formula(self.arg(items, 2, end, "a condition")?)?;
                if h == "exists" {
                    Formula::Exists(vars, Box::new(body))
                } else {
                    Formula::Forall(vars, Box::new(body))
                }
            }
            "=" => {
                if items.len() != 3 {
                    return Err(self.err(
                        open,
                        "`(= a b)` with two terms",
                        format!("{} arguments", items.len() - 1),
                    ));
                }
                Formula::Eq(self.term(&items[1])?, self.term(&items[2])?)
            }
            "<" | ">" | "<=" | ">=" => {
                return Err(self.err(open, "a condition (numeric comparisons need :numeric-fluents, which is not supported)", format!("`{h}`")));
            }
            _ => Formula::Atom(self.atom(items, open)?),
        })
    }

    /// A fixed duration: `(= ?duration N)`, or the bounds form `(and (>= ?duration N) (<=
    /// ?duration N))` with equal bounds (as some IPC/UP domains write it). Different bounds
    /// are a duration inequality, which is not supported.
    fn duration(&self, v: &SExpr) -> Result<NumExpr, ParseError> {
        const EXPECTED: &str = "`(= ?duration N)`";
        let (d, dp, dend) = self.list(v, EXPECTED)?;
        let h = self.head(d, dp, EXPECTED)?;
        if h == "and" && d.len() > 1 {
            let (mut lo, mut hi) = (None, None);
            for c in &d[1..] {
                let (ci, cp, cend) = self.list(c, "`(>= ?duration N)` or `(<= ?duration N)`")?;
                let op = self.head(ci, cp, "`>=`, `<=` or `=`")?;
                let dv = self.arg(ci, 1, cend, "`?duration`")?;
                if !matches!(dv, SExpr::Atom(s, _) if s == "?duration") {
                    return Err(self.unexpected(dv, "`?duration`"));
                }
                let x = self.num_expr(self.arg(ci, 2, cend, "a duration")?)?;
                match op {
                    ">=" => lo = Some(x),
                    "<=" => hi = Some(x),
                    "=" => (lo, hi) = (Some(x.clone()), Some(x)),
                    _ => return Err(self.err(cp, "`>=`, `<=` or `=`", format!("`{op}`"))),
                }
            }
            return match (lo, hi) {
                (Some(l), Some(u)) if l == u => Ok(l),
                _ => Err(self.err(
                    dp,
                    "a fixed duration (`(= ?duration N)`, or equal `>=`/`<=` bounds; duration inequalities are not supported)",
                    "different or missing bounds",
                )),
            };
        }
        if h != "=" {
            return Err(self.err(
                dp,
                "`(= ?duration N)` (duration inequalities are not supported)",
                format!("`{h}`"),
            ));
        }
        let dv = self.arg(d, 1, dend, "`?duration`")?;
        if !matches!(dv, SExpr::Atom(s, _) if s == "?duration") {
            return Err(self.unexpected(dv, "`?duration`"));
        }
        self.num_expr(self.arg(d, 2, dend, "a duration")?)
    }

    fn num_expr(&self, e: &SExpr) -> Result<NumExpr, ParseError> {
        match e {
            SExpr::Atom(s, p) => s
                .parse::<f64>()
                .map(NumExpr::Const)
                .map_err(|_| self.err(*p, "a number or a function term", format!("`{s}`"))),
            SExpr::List(items, open, _) => {
                let h = self.head(items, *open, "a function name")?;
                if matches!(h, "+" | "-" | "*" | "/") {
                    return Err(self.err(*open, "a number or a function term (arithmetic needs :numeric-fluents, which is not supported)", format!("`{h}`")));
                }
                let args = items[1..]
                    .iter()
                    .map(|t| self.term(t))
                    .collect::<Result<_, _>>()?;
                Ok(NumExpr::Func(h.to_string(), args))
            }
        }
    }

    fn effect(&self, e: &SExpr) -> Result<Effect, ParseError> {
        self.enter(e.pos())?;
        let r = self.effect_inner(e);
        self.depth.set(self.depth.get() - 1);
        r
    }

    fn effect_inner(&self, e: &SExpr) -> Result<Effect, ParseError> {
        let (items, open, end) = self.list(e, "an effect in parentheses")?;
        if items.is_empty() {
            return Ok(Effect::And(vec![]));
        }
        let h = self.head(items, open, "a predicate or an effect keyword")?;
        Ok(match h {
            "and" => Effect::And(
                items[1..]
                    .iter()
                    .map(|x| self.effect(x))
                    .collect::<Result<_, _>>()?,
            ),
            "not" => {
                let a = self.arg(items, 1, end, "an atom")?;
                let (ai, ap, _) = self.list(a, "an atom to delete")?;
                if ai.is_empty() {
                    return Err(self.err(ap, "an atom to delete", "`()`"));
                }
                Effect::Del(self.atom(ai, ap)?)
            }
            "forall" => {
                let (vs, _, _) = self.list(
                    self.arg(items, 1, end, "a variable list")?,
                    "a variable list",
                )?;
                let vars = self.typed_list(vs, true)?;
                Effect::Forall(
                    vars,
                    Box::new(self.effect(self.arg(items, 2, end, "an effect")?)?),
                )
            }
            "when" => {
                let c = self.formula(self.arg(items, 1, end, "a condition")?)?;
                Effect::When(
                    c,
                    Box::new(self.effect(self.arg(items, 2, end, "an effect")?)?),
                )
            }
            "increase" => {
                let f = self.arg(items, 1, end, "`(total-cost)`")?;
                let ok = matches!(f, SExpr::List(fi, _, _) if fi.len() == 1 && matches!(&fi[0], SExpr::Atom(s, _) if s == "total-cost"));
                if !ok {
                    return Err(self.err(
                        f.pos(),
                        "`(total-cost)` (other numeric fluents are not supported)",
                        describe(f),
                    ));
                }
                Effect::IncreaseCost(self.num_expr(self.arg(items, 2, end, "a cost")?)?)
            }
            "decrease" | "assign" | "scale-up" | "scale-down" => {
                return Err(self.err(open, "an effect (numeric effects other than `increase (total-cost)` need :numeric-fluents, which is not supported)", format!("`{h}`")));
            }
            _ => Effect::Add(self.atom(items, open)?),
        })
    }

    /// Returns the keyword at position `i` of `items` and its value.
    fn keyword_args<'e>(
        &self,
        items: &'e [SExpr],
        mut i: usize,
        f: &mut dyn FnMut(&str, Pos, &'e SExpr) -> Result<(), ParseError>,
    ) -> Result<(), ParseError> {
        while i < items.len() {
            let (k, kp) = match &items[i] {
                SExpr::Atom(s, p) if s.starts_with(':') => (s.as_str(), *p),
                e => return Err(self.unexpected(e, "a keyword such as `:parameters`")),
            };
            let Some(v) = items.get(i + 1) else {
                return Err(self.err(kp, format!("a value after `{k}`"), "`)`"));
            };
            f(k, kp, v)?;
            i += 2;
        }
        Ok(())
    }

    fn action(&self, items: &[SExpr], open: Pos, end: Pos) -> Result<Action, ParseError> {
        let name = self
            .sym(self.arg(items, 1, end, "an action name")?, "an action name")?
            .to_string();
        let mut a = Action {
            name,
            params: vec![],
            pre: Formula::True,
            effect: Effect::And(vec![]),
            pos: open,
        };
        self.keyword_args(items, 2, &mut |k, kp, v| {
            match k {
                ":parameters" => {
                    a.params = self.typed_list(self.list(v, "a parameter list")?.0, true)?
                }
                ":precondition" => a.pre = self.formula(v)?,
                ":effect" => a.effect = self.effect(v)?,
                _ => {
                    return Err(self.err(
                        kp,
                        "`:parameters`, `:precondition` or `:effect`",
                        format!("`{k}`"),
                    ));
                }
            }
            Ok(())
        })?;
        Ok(a)
    }

    fn timed<T>(
        &self,
        e: &SExpr,
        what: &str,
        inner: &dyn Fn(&SExpr) -> Result<T, ParseError>,
    ) -> Result<Vec<(TimeSpec, T)>, ParseError> {
        self.enter(e.pos())?;
        let r = self.timed_inner(e, what, inner);
        self.depth.set(self.depth.get() - 1);
        r
    }

    fn timed_inner<T>(
        &self,
        e: &SExpr,
        what: &str,
        inner: &dyn Fn(&SExpr) -> Result<T, ParseError>,
    ) -> Result<Vec<(TimeSpec, T)>, ParseError> {
        let (items, open, end) = self.list(e, what)?;
        if items.is_empty() {
            return Ok(vec![]);
        }
        let h = self.head(items, open, "`and`, `at` or `over`")?;
        match h {
            "and" => {
                let mut out = Vec::new();
                for x in &items[1..] {
                    out.extend(self.timed(x, what, inner)?);
                }
                Ok(out)
            }
            "at" | "over" => {
                let w = self.arg(items, 1, end, "`start`, `end` or `all`")?;
                let spec = match (h, self.sym(w, "`start`, `end` or `all`")?) {
                    ("at", "start") => TimeSpec::AtStart,
                    ("at", "end") => TimeSpec::AtEnd,
                    ("over", "all") => TimeSpec::OverAll,
                    _ => return Err(self.unexpected(w, if h == "at" { "`start` or `end`" } else { "`all`" })),
                };
                Ok(vec![(spec, inner(self.arg(items, 2, end, what)?)?)])
            }
            _ => Err(self.unexpected(&items[0], "`at start`, `at end` or `over all` (durative conditions and effects must be timed)")),
        }
    }

    fn durative(&self, items: &[SExpr], open: Pos, end: Pos) -> Result<DurativeAction, ParseError> {
        let name = self
            .sym(self.arg(items, 1, end, "an action name")?, "an action name")?
            .to_string();
        let mut a = DurativeAction {
            name,
            params: vec![],
            duration: NumExpr::Const(0.0),
            cond: vec![],
            effect: vec![],
            pos: open,
        };
        let mut has_duration = false;
        self.keyword_args(items, 2, &mut |k, kp, v| {
            match k {
                ":parameters" => {
                    a.params = self.typed_list(self.list(v, "a parameter list")?.0, true)?
                }
                ":duration" => {
                    a.duration = self.duration(v)?;
                    has_duration = true;
                }
                ":condition" => {
                    a.cond = self.timed(v, "a timed condition", &|x| self.formula(x))?;
                }
                ":effect" => {
                    let eff = self.timed(v, "a timed effect", &|x| self.effect(x))?;
                    if let Some((_, _)) = eff.iter().find(|(t, _)| *t == TimeSpec::OverAll) {
                        return Err(self.err(
                            v.pos(),
                            "`at start` or `at end` effects",
                            "`over all` effect",
                        ));
                    }
                    a.effect = eff;
                }
                _ => {
                    return Err(self.err(
                        kp,
                        "`:parameters`, `:duration`, `:condition` or `:effect`",
                        format!("`{k}`"),
                    ));
                }
            }
            Ok(())
        })?;
        if !has_duration {
            return Err(self.err(open, "a `:duration` in the durative action", "none"));
        }
        Ok(a)
    }

    fn requirements(&self, items: &[SExpr]) -> Result<Vec<String>, ParseError> {
        let mut out = Vec::new();
        for r in &items[1..] {
            match r {
                SExpr::Atom(s, p) if s.starts_with(':') => {
                    let name = &s[1..];
                    if !SUPPORTED_REQUIREMENTS.contains(&name) {
                        return Err(self.err(
                            *p,
                            format!(
                                "a supported requirement ({})",
                                SUPPORTED_REQUIREMENTS
                                    .iter()
                                    .map(|r| format!(":{r}"))
                                    .collect::<Vec<_>>()
                                    .join(" ")
                            ),
                            format!("unsupported requirement `{s}`"),
                        ));
                    }
                    out.push(name.to_string());
                }
                e => return Err(self.unexpected(e, "a requirement such as `:strips`")),
            }
        }
        Ok(out)
    }

    fn define<'e>(&self, e: &'e SExpr, kind: &str) -> Result<(&'e [SExpr], String), ParseError> {
        let (items, open, end) = self.list(e, "`(define ...)`")?;
        let h = self.head(items, open, "`define`")?;
        if h != "define" {
            return Err(self.unexpected(&items[0], "`define`"));
        }
        let (ni, np, nend) = self.list(
            self.arg(items, 1, end, &format!("`({kind} NAME)`"))?,
            &format!("`({kind} NAME)`"),
        )?;
        let k = self.head(ni, np, &format!("`{kind}`"))?;
        if k != kind {
            return Err(self.unexpected(&ni[0], &format!("`{kind}`")));
        }
        let name = self
            .sym(self.arg(ni, 1, nend, "a name")?, "a name")?
            .to_string();
        Ok((&items[2..], name))
    }

    fn domain(&self, e: &SExpr) -> Result<Domain, ParseError> {
        let (sections, name) = self.define(e, "domain")?;
        let mut d = Domain {
            name,
            file: self.file.to_string(),
            ..Default::default()
        };
        for s in sections {
            let (items, open, end) =
                self.list(s, "a domain section such as `(:predicates ...)`")?;
            let h = self.head(items, open, "a section keyword")?;
            match h {
                ":requirements" => d.requirements = self.requirements(items)?,
                ":types" => {
                    for t in self.typed_list(&items[1..], false)? {
                        d.types.push((t.name, t.ty));
                    }
                }
                ":constants" => d.constants.extend(self.typed_list(&items[1..], false)?),
                ":predicates" | ":functions" => {
                    let mut i = 1;
                    while i < items.len() {
                        let (pi, pp, _) = self.list(&items[i], "a predicate declaration `(name ?x - type ...)`")?;
                        let pname = self.sym(self.arg(pi, 0, pp, "a name")?, "a name")?.to_string();
                        let params = self.typed_list(&pi[1..], true)?;
                        let decl = PredicateDecl { name: pname, params };
                        i += 1;
                        if h == ":functions" {
                            // optional `- number` after a function declaration
                            if matches!(items.get(i), Some(SExpr::Atom(s, _)) if s == "-") {
                                i += 2;
                            }
                            d.functions.push(decl);
                        } else {
                            d.predicates.push(decl);
                        }
                    }
                }
                ":action" => d.actions.push(self.action(items, open, end)?),
                ":durative-action" => d.durative_actions.push(self.durative(items, open, end)?),
                ":derived" => return Err(self.err(open, "a supported section (:derived needs :derived-predicates, which is not supported)", "`:derived`")),
                _ => return Err(self.unexpected(&items[0], "`:requirements`, `:types`, `:constants`, `:predicates`, `:functions`, `:action` or `:durative-action`")),
            }
        }
        Ok(d)
    }

    fn problem(&self, e: &SExpr) -> Result<Problem, ParseError> {
        let (sections, name) = self.define(e, "problem")?;
        let mut p = Problem {
            name,
            file: self.file.to_string(),
            goal: Formula::True,
            ..Default::default()
        };
        for s in sections {
            let (items, open, end) = self.list(s, "a problem section such as `(:init ...)`")?;
            let h = self.head(items, open, "a section keyword")?;
            match h {
                ":domain" => {
                    p.domain = self
                        .sym(self.arg(items, 1, end, "a domain name")?, "a domain name")?
                        .to_string()
                }
                ":requirements" => {
                    self.requirements(items)?;
                }
                ":objects" => p.objects.extend(self.typed_list(&items[1..], false)?),
                ":init" => {
                    for f in &items[1..] {
                        let (fi, fp, fend) = self.list(f, "an initial fact `(pred obj ...)`")?;
                        let ph = self.head(fi, fp, "a predicate name")?;
                        if ph == "=" {
                            let (ti, tp, _) = self.list(
                                self.arg(fi, 1, fend, "a function term")?,
                                "a function term",
                            )?;
                            let fname = self
                                .sym(self.arg(ti, 0, tp, "a function name")?, "a function name")?
                                .to_string();
                            let args = ti[1..]
                                .iter()
                                .map(|x| self.sym(x, "an object name").map(str::to_string))
                                .collect::<Result<_, _>>()?;
                            let v = self.arg(fi, 2, fend, "a number")?;
                            let val = match v {
                                SExpr::Atom(s, vp) => s
                                    .parse::<f64>()
                                    .map_err(|_| self.err(*vp, "a number", format!("`{s}`")))?,
                                _ => return Err(self.unexpected(v, "a number")),
                            };
                            p.init_values.push((GroundAtom { pred: fname, args }, val));
                        } else if ph == "at"
                            && fi.len() == 3
                            && matches!(&fi[1], SExpr::Atom(s, _) if s.parse::<f64>().is_ok())
                        {
                            return Err(self.err(fp, "an initial fact (timed initial literals need :timed-initial-literals, which is not supported)", "`(at TIME ...)`"));
                        } else {
                            let pred = self.sym(&fi[0], "a predicate name")?.to_string();
                            let args = fi[1..]
                                .iter()
                                .map(|x| self.sym(x, "an object name").map(str::to_string))
                                .collect::<Result<_, _>>()?;
                            p.init.push(GroundAtom { pred, args });
                            p.init_pos.push(fp);
                        }
                    }
                }
                ":goal" => p.goal = self.formula(self.arg(items, 1, end, "a goal condition")?)?,
                ":metric" => {
                    let dir = self.sym(self.arg(items, 1, end, "`minimize`")?, "`minimize`")?;
                    let f = self.arg(items, 2, end, "`(total-cost)`")?;
                    let ok = dir == "minimize"
                        && matches!(f, SExpr::List(fi, _, _) if fi.len() == 1 && matches!(&fi[0], SExpr::Atom(s, _) if s == "total-cost"));
                    if !ok {
                        return Err(self.err(
                            items[1].pos(),
                            "`minimize (total-cost)` (other metrics are not supported)",
                            describe(f),
                        ));
                    }
                    p.minimize_total_cost = true;
                }
                ":constraints" => {
                    return Err(self.err(
                        open,
                        "a supported section (:constraints is not supported)",
                        "`:constraints`",
                    ));
                }
                _ => {
                    return Err(self.unexpected(
                        &items[0],
                        "`:domain`, `:objects`, `:init`, `:goal` or `:metric`",
                    ));
                }
            }
        }
        Ok(p)
    }
}

/// Parses a domain file's text. `file` names it in errors.
pub fn parse_domain(file: &str, text: &str) -> Result<Domain, ParseError> {
    let e = read_sexpr(file, text)?;
    P {
        file,
        depth: Default::default(),
    }
    .domain(&e)
}

/// Parses a problem file's text. `file` names it in errors.
pub fn parse_problem(file: &str, text: &str) -> Result<Problem, ParseError> {
    let e = read_sexpr(file, text)?;
    P {
        file,
        depth: Default::default(),
    }
    .problem(&e)
}
