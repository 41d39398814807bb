//! Property tests on small generated problems: every returned plan validates (with the lifted
//! validator, independent of the grounder); A* with an admissible heuristic returns plans of
//! exactly the optimal cost, which an independent oracle computes (Dijkstra over the raw
//! propositional semantics for the random tasks, over the grounded state space for the random
//! blocksworlds); no other search beats it, and all searches agree on solvability.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::cell::Cell;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use taskplan::ground::{GroundOptions, ground};
use taskplan::pddl::{parse_domain, parse_problem};
use taskplan::plan::Plan;
use taskplan::registry::{self, SearchOptions};
use taskplan::search::{Limits, SearchOutcome, SearchStats, plan_cost};
use taskplan::validate::{Verdict, validate};
use taskplan::{State, Task};

/// A literal: proposition index and sign.
type Lit = (usize, bool);

#[derive(Debug, Clone)]
struct RAction {
    pre: Vec<Lit>,
    eff: Vec<Lit>,
    when: Option<(Lit, Lit)>,
    cost: u32,
}

fn lit(n: usize) -> impl Strategy<Value = Lit> {
    (0..n, any::<bool>())
}

fn action(n: usize) -> impl Strategy<Value = RAction> {
    (
        prop::collection::vec((0..n, prop::bool::weighted(0.8)), 0..3),
        prop::collection::vec(lit(n), 1..4),
        prop::option::weighted(0.3, (lit(n), lit(n))),
        1u32..4,
    )
        .prop_map(|(pre, eff, when, cost)| RAction {
            pre,
            eff,
            when,
            cost,
        })
}

/// A random propositional task: `n` propositions, actions, the initial state (the true
/// propositions), a random walk (indices into the applicable actions) and spare literals.
/// [`goal_of`] makes the goal from them.
type RTask = (usize, Vec<RAction>, Vec<usize>, Vec<usize>, Vec<Lit>);

fn problem() -> impl Strategy<Value = RTask> {
    (4usize..9).prop_flat_map(|n| {
        (
            Just(n),
            prop::collection::vec(action(n), 4..14),
            prop::collection::vec(0..n, 0..4),
            prop::collection::vec(any::<usize>(), 1..7),
            prop::collection::vec(lit(n), 2..5),
        )
    })
}

/// Whether literal `l` holds in state `s` (bit `i` = proposition `i`).
fn holds((i, pos): Lit, s: u32) -> bool {
    (s >> i & 1 == 1) == pos
}

/// The state after `a` in `s` (PDDL's semantics, written out independently of the grounder
/// and the validator): conditions read `s`, then deletes, then adds (an add wins).
fn step(a: &RAction, s: u32) -> Option<u32> {
    if !a.pre.iter().all(|&l| holds(l, s)) {
        return None;
    }
    let (mut add, mut del) = (0u32, 0u32);
    let effects = a
        .eff
        .iter()
        .copied()
        .chain(a.when.iter().filter(|(c, _)| holds(*c, s)).map(|&(_, e)| e));
    for (i, pos) in effects {
        if pos {
            add |= 1 << i;
        } else {
            del |= 1 << i;
        }
    }
    Some((s & !del) | add)
}

fn init_state(init: &[usize]) -> u32 {
    init.iter().fold(0, |s, &i| s | 1 << i)
}

/// The goal: where the random walk from the initial state ends, as the literals of every
/// proposition it changed (up to three) and then spare literals that also hold there; when
/// the walk changes nothing (no action applies, or it comes back), the spare literals as they
/// are (such a goal may be unreachable, or true at the start).
fn goal_of(acts: &[RAction], init: &[usize], walk: &[usize], spare: &[Lit]) -> Vec<Lit> {
    let s0 = init_state(init);
    let mut s = s0;
    for &k in walk {
        let next: Vec<u32> = acts.iter().filter_map(|a| step(a, s)).collect();
        if next.is_empty() {
            break;
        }
        s = next[k % next.len()];
    }
    let changed: Vec<Lit> = (0..8)
        .filter(|&i| (s ^ s0) >> i & 1 == 1)
        .map(|i| (i, s >> i & 1 == 1))
        .take(3)
        .collect();
    if changed.is_empty() {
        return spare.to_vec();
    }
    let mut goal = changed;
    for &l in spare {
        if holds(l, s) && !goal.iter().any(|g| g.0 == l.0) && goal.len() < 5 {
            goal.push(l);
        }
    }
    goal
}

/// The optimal plan cost by Dijkstra over all `2^n` states with the semantics of [`step`];
/// `None` when no goal state is reachable.
fn brute_force_optimum(acts: &[RAction], init: &[usize], goal: &[Lit]) -> Option<u64> {
    let mut best: HashMap<u32, u64> = HashMap::new();
    let mut heap = BinaryHeap::new();
    let s0 = init_state(init);
    best.insert(s0, 0);
    heap.push(Reverse((0u64, s0)));
    while let Some(Reverse((g, s))) = heap.pop() {
        if best[&s] < g {
            continue;
        }
        if goal.iter().all(|&l| holds(l, s)) {
            return Some(g);
        }
        for a in acts {
            if let Some(t) = step(a, s) {
                let c = g + u64::from(a.cost);
                if best.get(&t).is_none_or(|&b| c < b) {
                    best.insert(t, c);
                    heap.push(Reverse((c, t)));
                }
            }
        }
    }
    None
}

/// The optimal plan cost by Dijkstra over the grounded state space (independent of the
/// searches and heuristics, not of the grounder); `None` when no goal state is reachable.
fn grounded_optimum(t: &Task) -> Option<u64> {
    let mut id: HashMap<State, usize> = HashMap::new();
    let mut states: Vec<State> = vec![t.init.clone()];
    let mut best: Vec<u64> = vec![0];
    id.insert(t.init.clone(), 0);
    let mut heap = BinaryHeap::from([Reverse((0u64, 0usize))]);
    let mut ops = Vec::new();
    while let Some(Reverse((g, k))) = heap.pop() {
        if best[k] < g {
            continue;
        }
        let s = states[k].clone();
        if t.is_goal(&s) {
            return Some(g);
        }
        t.applicable_ops(&s, &mut ops);
        for &o in &ops {
            let n = t.apply(o, &s);
            let c = g + t.operators[o].cost;
            let j = *id.entry(n.clone()).or_insert_with(|| {
                states.push(n);
                best.push(u64::MAX);
                states.len() - 1
            });
            if c < best[j] {
                best[j] = c;
                heap.push(Reverse((c, j)));
            }
        }
    }
    None
}

fn fmt_lit((i, pos): Lit) -> String {
    if pos {
        format!("(p{i})")
    } else {
        format!("(not (p{i}))")
    }
}

fn to_pddl(n: usize, acts: &[RAction], init: &[usize], goal: &[Lit]) -> (String, String) {
    let preds: String = (0..n).map(|i| format!("(p{i}) ")).collect();
    let mut d = format!(
        "(define (domain r) (:requirements :strips :negative-preconditions :conditional-effects :action-costs) (:predicates {preds}) (:functions (total-cost))\n"
    );
    for (k, a) in acts.iter().enumerate() {
        let pre: String = a
            .pre
            .iter()
            .map(|&l| fmt_lit(l))
            .collect::<Vec<_>>()
            .join(" ");
        let mut eff: Vec<String> = a.eff.iter().map(|&l| fmt_lit(l)).collect();
        if let Some((c, e)) = a.when {
            eff.push(format!("(when {} {})", fmt_lit(c), fmt_lit(e)));
        }
        eff.push(format!("(increase (total-cost) {})", a.cost));
        d.push_str(&format!(
            "  (:action a{k} :parameters () :precondition (and {pre}) :effect (and {}))\n",
            eff.join(" ")
        ));
    }
    d.push(')');
    let init: String = init.iter().map(|i| format!("(p{i}) ")).collect();
    let goal: String = goal
        .iter()
        .map(|&l| fmt_lit(l))
        .collect::<Vec<_>>()
        .join(" ");
    let p = format!(
        "(define (problem q) (:domain r) (:init {init}) (:goal (and {goal})) (:metric minimize (total-cost)))"
    );
    (d, p)
}

/// Towers from a random order of the blocks (sort keys) cut at random places.
fn towers(keys: &[u32], cuts: &[bool]) -> Vec<String> {
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by_key(|&i| (keys[i], i));
    let mut facts = Vec::new();
    for (k, &blk) in order.iter().enumerate() {
        if k == 0 || cuts[k] {
            facts.push(format!("(ontable b{blk})"));
        } else {
            facts.push(format!("(on b{blk} b{})", order[k - 1]));
        }
        if k + 1 == order.len() || cuts[k + 1] {
            facts.push(format!("(clear b{blk})"));
        }
    }
    facts
}

/// Blocksworld with 3-5 blocks between random tower configurations (always solvable).
fn blocks() -> impl Strategy<Value = (String, String)> {
    (3usize..6).prop_flat_map(|n| {
        (prop::collection::vec(any::<u32>(), n), prop::collection::vec(prop::bool::weighted(0.3), n), prop::collection::vec(any::<u32>(), n), prop::collection::vec(prop::bool::weighted(0.2), n)).prop_map(move |(k1, c1, k2, c2)| {
            let objs: String = (0..n).map(|i| format!("b{i} ")).collect();
            let mut init = towers(&k1, &c1);
            init.push("(handempty)".into());
            let goal: Vec<String> = towers(&k2, &c2).into_iter().filter(|f| !f.starts_with("(clear")).collect();
            (BLOCKS.to_string(), format!("(define (problem bw) (:domain blocks) (:objects {objs} - block) (:init {}) (:goal (and {})))", init.join(" "), goal.join(" ")))
        })
    })
}

const BLOCKS: &str = "(define (domain blocks) (:requirements :strips :typing) (:types block)
  (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block) (handempty) (holding ?x - block))
  (:action pick-up :parameters (?x - block) :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down :parameters (?x - block) :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack :parameters (?x - block ?y - block) :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack :parameters (?x - block ?y - block) :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y)))))";

/// Runs every search with every sensible heuristic; checks the properties, A*'s cost against
/// `oracle` (the optimum of the grounded task when `None`). Returns the optimal cost.
fn check(dt: &str, pt: &str, oracle: Option<Option<u64>>) -> Result<Option<f64>, TestCaseError> {
    let d = parse_domain("d", dt).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let p = parse_problem("p", pt).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let t = ground(&d, &p, &GroundOptions::default())
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let oracle = oracle.unwrap_or_else(|| grounded_optimum(&t));
    let mut optimal: Option<Option<f64>> = None;
    let mut others: Vec<(String, Option<f64>)> = Vec::new();
    for s in registry::SEARCHES {
        for h in registry::HEURISTICS {
            if s.name == "astar" && !h.admissible {
                continue;
            }
            let mut heur = (h.build)(&t);
            let mut search = (s.build)(&SearchOptions::default());
            let out = search.search(
                &t,
                heur.as_mut(),
                &Limits::default(),
                &mut SearchStats::default(),
            );
            let cost = match out {
                SearchOutcome::Solved(ops) => {
                    let plan = Plan::from_ops(&t, &ops);
                    let v =
                        validate(&d, &p, &plan).map_err(|e| TestCaseError::fail(e.to_string()))?;
                    let Verdict::Valid { cost } = v else {
                        return Err(TestCaseError::fail(format!(
                            "{} + {}: {v}\n{plan}\n{dt}\n{pt}",
                            s.name, h.name
                        )));
                    };
                    prop_assert_eq!(
                        cost,
                        plan_cost(&t, &ops) as f64,
                        "{} + {}: cost mismatch",
                        s.name,
                        h.name
                    );
                    Some(cost)
                }
                SearchOutcome::Unsolvable(_) => None,
                o => {
                    return Err(TestCaseError::fail(format!(
                        "{} + {}: {o:?}",
                        s.name, h.name
                    )));
                }
            };
            if s.name == "astar" {
                match optimal {
                    None => optimal = Some(cost),
                    Some(c) => prop_assert_eq!(
                        c,
                        cost,
                        "A* with admissible {} disagrees\n{}\n{}",
                        h.name,
                        dt,
                        pt
                    ),
                }
            } else {
                others.push((format!("{} + {}", s.name, h.name), cost));
            }
        }
    }
    let opt = optimal.unwrap_or(None);
    if std::env::var_os("TASKPLAN_PROP_DEBUG").is_some() {
        eprintln!("optimal cost {opt:?}, {} operators", t.operators.len());
    }
    prop_assert_eq!(
        opt,
        oracle.map(|c| c as f64),
        "A* against the independent optimum\n{}\n{}",
        dt,
        pt
    );
    for (name, c) in others {
        prop_assert_eq!(
            c.is_some(),
            opt.is_some(),
            "{} disagrees on solvability\n{}\n{}",
            name,
            dt,
            pt
        );
        if let (Some(c), Some(o)) = (c, opt) {
            prop_assert!(
                o <= c,
                "{name} found cost {c} below the A* optimum {o}\n{dt}\n{pt}"
            );
        }
    }
    Ok(opt)
}

fn config() -> Config {
    Config {
        cases: 96,
        rng_seed: RngSeed::Fixed(20261213),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Random propositional tasks whose goals are where random action walks end, so that most
/// need a plan: of the 96 cases at least 80 must (the seed is fixed, so the count is the same
/// in every run; before the walks, only 22 did: 52 were unsolvable and 22 true at the start).
/// A* must find exactly the brute-force optimum in each.
#[test]
fn random_propositional_tasks() {
    let (need_a_plan, trivial, unsolvable) = (Cell::new(0), Cell::new(0), Cell::new(0));
    let mut runner = TestRunner::new(config());
    let result = runner.run(&problem(), |(n, acts, init, walk, spare)| {
        let goal = goal_of(&acts, &init, &walk, &spare);
        let (d, p) = to_pddl(n, &acts, &init, &goal);
        let optimum = brute_force_optimum(&acts, &init, &goal);
        check(&d, &p, Some(optimum))?;
        match optimum {
            Some(0) => trivial.set(trivial.get() + 1),
            Some(_) => need_a_plan.set(need_a_plan.get() + 1),
            None => unsolvable.set(unsolvable.get() + 1),
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let (k, z, u) = (need_a_plan.get(), trivial.get(), unsolvable.get());
    eprintln!("{k} need a plan, {z} are true at the start, {u} are unsolvable");
    assert_eq!(k + z + u, 96);
    assert!(
        k >= 80,
        "{k} need a plan, {z} are true at the start, {u} are unsolvable"
    );
}

/// Random blocksworlds (always solvable); A* must find exactly the optimum of a Dijkstra over
/// the grounded state space.
#[test]
fn random_blocksworld() {
    let mut runner = TestRunner::new(config());
    let result = runner.run(&blocks(), |(d, p)| {
        check(&d, &p, None)?;
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

const GROCERY_DOMAIN: &str = include_str!("fixtures/grocery/domain-handover.pddl");
const GROCERY_PROBLEM: &str = include_str!("fixtures/grocery/problem-grocery-2.pddl");
const KITCHEN_DOMAIN: &str = include_str!("fixtures/kitchen/domain.pddl");

/// Applies byte-level edits (delete, or insert one of a few PDDL-ish tokens) to `text`.
fn mutate(text: &str, edits: &[(usize, u8)]) -> String {
    let tokens = [
        "(",
        ")",
        "?x",
        "-",
        ":action",
        "and",
        "not",
        " ",
        "forall",
        ":duration",
        "at start",
        "1.5",
        "=",
        ";",
    ];
    let mut s: Vec<char> = text.chars().collect();
    for &(pos, kind) in edits {
        if s.is_empty() {
            break;
        }
        let i = pos % s.len();
        if kind % 3 == 0 {
            s.remove(i);
        } else {
            let t = tokens[kind as usize % tokens.len()];
            for (k, c) in t.chars().enumerate() {
                s.insert(i + k, c);
            }
        }
    }
    s.into_iter().collect()
}

proptest! {
    #![proptest_config(Config { cases: 256, rng_seed: RngSeed::Fixed(7), failure_persistence: None, ..Config::default() })]

    /// Broken input gives an error (or, if still well-formed, grounds and plans), never a panic.
    #[test]
    fn mutated_files_never_panic(edits in prop::collection::vec((any::<usize>(), any::<u8>()), 1..6), which in 0..3usize) {
        let (d, p) = match which {
            0 => (mutate(GROCERY_DOMAIN, &edits), GROCERY_PROBLEM.to_string()),
            1 => (GROCERY_DOMAIN.to_string(), mutate(GROCERY_PROBLEM, &edits)),
            _ => (mutate(KITCHEN_DOMAIN, &edits), include_str!("fixtures/kitchen/problem-two-orders.pddl").to_string()),
        };
        let (Ok(d), Ok(p)) = (parse_domain("d.pddl", &d), parse_problem("p.pddl", &p)) else { return Ok(()) };
        let Ok(t) = ground(&d, &p, &GroundOptions::default()) else { return Ok(()) };
        let mut h = registry::heuristic("hff", &t).unwrap();
        let lim = Limits { max_states: 20_000, ..Limits::default() };
        if let SearchOutcome::Solved(ops) = registry::search("lazy-gbfs", &SearchOptions::default()).unwrap().search(&t, h.as_mut(), &lim, &mut SearchStats::default()) {
            let v = validate(&d, &p, &Plan::from_ops(&t, &ops)).unwrap();
            prop_assert!(v.is_valid(), "{v}");
        }
    }
}
