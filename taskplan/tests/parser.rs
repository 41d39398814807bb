//! Parser and front-end errors carry file, line, column and what was expected; unsupported
//! requirements are named.

use taskplan::Error;
use taskplan::ground::{GroundOptions, ground};
use taskplan::pddl::{Effect, Formula, TimeSpec, parse_domain, parse_problem};

fn derr(text: &str) -> taskplan::pddl::ParseError {
    parse_domain("dom.pddl", text).unwrap_err()
}

#[test]
fn parses_the_shipped_domains() {
    for f in [
        "grocery/domain.pddl",
        "grocery/domain-handover.pddl",
        "kitchen/domain.pddl",
    ] {
        let path = format!("{}/tests/fixtures/{f}", env!("CARGO_MANIFEST_DIR"));
        let d = parse_domain(&path, &std::fs::read_to_string(&path).unwrap()).unwrap();
        assert!(!d.predicates.is_empty());
    }
    let path = format!(
        "{}/tests/fixtures/kitchen/domain.pddl",
        env!("CARGO_MANIFEST_DIR")
    );
    let d = parse_domain(&path, &std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(d.durative_actions.len(), 8);
    let boil = d
        .durative_actions
        .iter()
        .find(|a| a.name == "boil")
        .unwrap();
    assert!(boil.cond.iter().any(|(t, _)| *t == TimeSpec::OverAll));
}

#[test]
fn typing_either_constants_and_adl_constructs() {
    let d = parse_domain(
        "d",
        "(define (domain x) (:requirements :adl :typing)
           (:types a b - object c - (either a b))
           (:constants k - c)
           (:predicates (p ?x - (either a b)) (q))
           (:action go :parameters (?x - a)
             :precondition (and (imply (q) (p ?x)) (exists (?y - b) (not (= ?x ?y))) (forall (?z) (or (p ?z) (q))))
             :effect (and (forall (?z - b) (when (p ?z) (not (p ?z)))) (q))))",
    )
    .unwrap();
    assert_eq!(
        d.types.iter().find(|t| t.0 == "c").unwrap().1,
        vec!["a".to_string(), "b".to_string()]
    );
    assert_eq!(d.constants[0].name, "k");
    let a = &d.actions[0];
    assert!(
        matches!(&a.pre, Formula::And(v) if matches!(v[0], Formula::Imply(..)) && matches!(v[1], Formula::Exists(..)) && matches!(v[2], Formula::Forall(..)))
    );
    assert!(matches!(&a.effect, Effect::And(v) if matches!(v[0], Effect::Forall(..))));
}

#[test]
fn unsupported_requirement_is_named_with_its_position() {
    let e = derr("(define (domain x)\n  (:requirements :strips :fluents))");
    assert_eq!((e.file.as_str(), e.line, e.col), ("dom.pddl", 2, 26));
    assert!(e.found.contains(":fluents"), "{e}");
    assert!(
        e.to_string()
            .starts_with("dom.pddl:2:26: expected a supported requirement"),
        "{e}"
    );
    let e = derr("(define (domain x) (:requirements :derived-predicates))");
    assert!(
        e.to_string()
            .contains("unsupported requirement `:derived-predicates`"),
        "{e}"
    );
}

#[test]
fn missing_paren_and_bad_sections() {
    let e = derr(
        "(define (domain x)\n (:predicates (p ?x))\n (:action a :parameters (?x)\n   :precondition (p ?x)\n   :effect (p ?x))",
    );
    assert_eq!((e.line, e.col), (5, 19));
    assert!(e.expected.contains("1:1"), "{e}");
    let e = derr("(define (domain x) (:predicate (p)))");
    assert_eq!((e.line, e.col), (1, 21));
    assert!(e.expected.contains(":predicates"), "{e}");
    let e = derr("(define (domain x) (:action a :parameters (x) :effect (p)))");
    assert_eq!((e.line, e.col), (1, 44));
    assert_eq!(e.expected, "a variable `?name`");
    let e = derr(
        "(define (domain x) (:action a :parameters (?x) :effect (and (decrease (total-cost) 1))))",
    );
    assert!(e.expected.contains(":numeric-fluents"), "{e}");
    let e = derr(
        "(define (domain x) (:durative-action a :parameters () :duration (<= ?duration 3) :condition () :effect ()))",
    );
    assert!(e.expected.contains("duration inequalities"), "{e}");
    assert_eq!((e.line, e.col), (1, 65));
    // the bounds form with different bounds is an inequality too; equal bounds are fixed
    let e = derr(
        "(define (domain x) (:durative-action a :parameters ()\n  :duration (and (>= ?duration 3) (<= ?duration 4)) :condition () :effect ()))",
    );
    assert!(e.expected.contains("duration inequalities"), "{e}");
    assert_eq!((e.line, e.col), (2, 13));
    let d = parse_domain(
        "d.pddl",
        "(define (domain x) (:durative-action a :parameters () :duration (and (>= ?duration 4) (<= ?duration 4)) :condition () :effect ()))",
    )
    .unwrap();
    assert_eq!(
        d.durative_actions[0].duration,
        taskplan::pddl::NumExpr::Const(4.0)
    );
    let e = derr(
        "(define (domain x) (:durative-action a :parameters () :duration (= ?duration 3) :condition (p) :effect ()))",
    );
    assert!(e.expected.contains("at start"), "{e}");
    let e = derr(
        "(define (domain x) (:action a :parameters () :precondition (and (> (f) 1)) :effect ()))",
    );
    assert!(e.expected.contains("numeric"), "{e}");
}

#[test]
fn problem_errors() {
    let e = parse_problem("p.pddl", "(define (problem p) (:domain d)\n (:objects a b - t)\n (:init (at 0.5 (x)))\n (:goal (q)))").unwrap_err();
    assert_eq!((e.file.as_str(), e.line, e.col), ("p.pddl", 3, 9));
    let e = parse_problem(
        "p.pddl",
        "(define (problem p) (:domain d) (:metric maximize (total-cost)))",
    )
    .unwrap_err();
    assert!(e.expected.contains("minimize"), "{e}");
    let e = parse_problem(
        "p.pddl",
        "(define (problem p) (:domain d) (:objects a - ) )",
    )
    .unwrap_err();
    assert!(e.expected.contains("type after"), "{e}");
}

#[test]
fn semantic_errors_have_positions() {
    let d = parse_domain("d.pddl", "(define (domain x) (:predicates (p ?x))\n (:action a :parameters (?x)\n  :precondition (p ?y) :effect (p ?x)))").unwrap();
    let p = parse_problem(
        "p.pddl",
        "(define (problem q) (:domain x) (:objects o) (:init) (:goal (p o)))",
    )
    .unwrap();
    let e = ground(&d, &p, &GroundOptions::default()).unwrap_err();
    assert!(
        matches!(
            &e,
            Error::Semantic {
                line: 3,
                col: 17,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("`?y` is not bound"), "{e}");
    let d = parse_domain("d.pddl", "(define (domain x) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (p ?x ?x) :effect (p ?x)))").unwrap();
    let e = ground(&d, &p, &GroundOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "d.pddl:2:44: predicate `p` takes 1 arguments, got 2"
    );
    let p2 = parse_problem(
        "p.pddl",
        "(define (problem q) (:domain other) (:objects o) (:init) (:goal (p o)))",
    )
    .unwrap();
    assert!(
        ground(&d, &p2, &GroundOptions::default())
            .unwrap_err()
            .to_string()
            .contains("domain `other`")
    );
}

#[test]
fn deeply_nested_input_does_not_overflow() {
    let text = format!(
        "(define (domain x) (:action a :parameters () :precondition {}{} :effect ()))",
        "(and ".repeat(600),
        ")".repeat(600)
    );
    let e = parse_domain("d", &text).unwrap_err();
    assert!(e.expected.contains("nesting"), "{e}");
    let deep = format!("{}{}", "(".repeat(100000), ")".repeat(100000));
    assert!(
        parse_domain("d", &deep)
            .unwrap_err()
            .expected
            .contains("nested parentheses")
    );
}
