use super::*;
use crate::pddl::{parse_domain, parse_problem};
use crate::task::FactId;

pub(crate) fn task_of(d: &str, p: &str) -> Task {
    let d = parse_domain("d.pddl", d).unwrap();
    let p = parse_problem("p.pddl", p).unwrap();
    ground(&d, &p, &GroundOptions::default()).unwrap()
}

const D: &str = "(define (domain t) (:requirements :strips :typing :negative-preconditions :equality :conditional-effects :universal-preconditions :existential-preconditions :disjunctive-preconditions)
  (:types room ball) (:predicates (at ?b - ball ?r - room) (door ?a ?b - room) (lit ?r - room) (visited ?r - room))
  (:action move :parameters (?b - ball ?from ?to - room)
    :precondition (and (at ?b ?from) (door ?from ?to) (not (= ?from ?to)))
    :effect (and (not (at ?b ?from)) (at ?b ?to) (when (not (lit ?to)) (lit ?to))))
  (:action sweep :parameters (?r - room)
    :precondition (or (lit ?r) (exists (?b - ball) (at ?b ?r)))
    :effect (visited ?r)))";

#[test]
fn statics_are_pruned_and_unreachable_ops_dropped() {
    let t = task_of(
        D,
        "(define (problem p) (:domain t) (:objects r1 r2 r3 - room b - ball)
      (:init (at b r1) (door r1 r2) (door r2 r1) (door r1 r1)) (:goal (at b r2)))",
    );
    // door is static: it is not a fact; r3 is unreachable
    assert!(t.facts.iter().all(|f| !f.to_string().contains("door")));
    assert!(
        t.facts.iter().all(|f| !f.to_string().contains("r3")),
        "{:?}",
        t.facts
    );
    let names: Vec<&str> = t.operators.iter().map(|o| o.name.as_str()).collect();
    assert!(names.contains(&"move b r1 r2"));
    assert!(!names.contains(&"move b r1 r1"), "equality pruned");
    // sweep r1 has two disjuncts: lit r1 and at b r1
    assert_eq!(names.iter().filter(|n| **n == "sweep r1").count(), 2);
    // the move's conditional effect uses the complement of lit
    let m = &t.operators[t.find_operator("(move b r1 r2)").unwrap()];
    assert_eq!(m.cond.len(), 1);
    assert_eq!(t.fact_name(m.cond[0].cond[0]), "(not (lit r2))");
}

#[test]
fn apply_keeps_complements_consistent() {
    let t = task_of(
        D,
        "(define (problem p) (:domain t) (:objects r1 r2 - room b - ball)
      (:init (at b r1) (door r1 r2) (door r2 r1)) (:goal (lit r2)))",
    );
    let m = t.find_operator("move b r1 r2").unwrap();
    assert!(t.applicable(m, &t.init));
    let s = t.apply(m, &t.init);
    let lit = t
        .facts
        .iter()
        .position(|f| f.to_string() == "(lit r2)")
        .unwrap();
    let nlit = t
        .facts
        .iter()
        .position(|f| f.to_string() == "(not (lit r2))")
        .unwrap();
    assert!(s.contains(FactId(lit as u32)));
    assert!(!s.contains(FactId(nlit as u32)));
    assert!(t.is_goal(&s));
}

#[test]
fn semantic_errors_name_the_position() {
    let d = parse_domain("d.pddl", "(define (domain t) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (q ?x) :effect (p ?x)))").unwrap();
    let p = parse_problem(
        "p.pddl",
        "(define (problem p) (:domain t) (:objects o) (:init) (:goal (p o)))",
    )
    .unwrap();
    let e = ground(&d, &p, &GroundOptions::default()).unwrap_err();
    assert_eq!(e.to_string(), "d.pddl:2:44: undeclared predicate `q`");
}

#[test]
fn action_costs_come_from_init_values() {
    let t = task_of(
        "(define (domain c) (:requirements :typing :action-costs) (:types n) (:predicates (at ?x - n) (road ?x ?y - n)) (:functions (total-cost) - number (len ?x ?y - n) - number)
          (:action go :parameters (?x ?y - n) :precondition (and (at ?x) (road ?x ?y)) :effect (and (not (at ?x)) (at ?y) (increase (total-cost) (len ?x ?y)))))",
        "(define (problem p) (:domain c) (:objects a b - n) (:init (at a) (road a b) (= (len a b) 7) (= (total-cost) 0)) (:goal (at b)) (:metric minimize (total-cost)))",
    );
    assert_eq!(t.operators.len(), 1);
    assert_eq!(t.operators[0].cost, 7);
    assert!(!t.unit_cost);
}
