//! `AStarGrid`, the lattice A*: optimal on its lattice (against a brute-force Dijkstra over the
//! same lattice), "no path" proven as an outcome, strict parameters, determinism, every goal
//! kind, and the planning scene's callers getting it through the same configuration.
mod common;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::sync::Arc;

use motion::scene::plan_joint_motion;
use motion::{
    Goal, JointBounds, MotionCheck, MotionError, PlanOutcome, Planner, PlannerConfig, Termination,
};
use motion_bench::synthetic::segment_enters_box;

// ---- the problems -------------------------------------------------------------------------------

/// Closed boxes `(min, max)` in joint space.
type Boxes = Vec<(Vec<f64>, Vec<f64>)>;

fn outside(boxes: &Boxes, q: &[f64]) -> bool {
    boxes.iter().all(|(lo, hi)| {
        q.iter()
            .zip(lo.iter().zip(hi))
            .any(|(x, (l, h))| x < l || x > h)
    })
}

/// The exact segment test against the boxes (the motion validator both searches share).
fn edge_free(boxes: &Boxes, a: &[f64], b: &[f64]) -> bool {
    boxes
        .iter()
        .all(|(lo, hi)| segment_enters_box(a, b, lo, hi).is_none())
}

/// A 2-D square with a wall at |x| <= 0.1 for y <= 0.5: the straight line is blocked.
fn wall_2d() -> Boxes {
    vec![(vec![-0.1, -1.0], vec![0.1, 0.5])]
}

const START_2D: [f64; 2] = [-0.53, -0.47];
const GOAL_2D: [f64; 2] = [0.51, -0.52];

fn bounds(n: usize, half: f64) -> JointBounds {
    JointBounds::new(vec![-half; n], vec![half; n]).unwrap()
}

fn astar_config(step: f64, connectivity: &str) -> PlannerConfig {
    PlannerConfig::new("AStarGrid")
        .param("step", step)
        .param("connectivity", connectivity)
}

fn box_planner(
    config: &PlannerConfig,
    b: &JointBounds,
    boxes: &Boxes,
    start: &[f64],
    goal: Goal,
) -> Planner {
    let mut p = Planner::new(b, config).unwrap();
    let bx = boxes.clone();
    p.set_state_validity(move |q| outside(&bx, q));
    let bx = boxes.clone();
    p.set_motion_validator(move |a, c| {
        if edge_free(&bx, a, c) {
            MotionCheck::Valid
        } else {
            MotionCheck::Invalid { last_valid: 0.0 }
        }
    });
    p.set_start(start).unwrap();
    p.set_goal(goal).unwrap();
    p
}

/// A planar arm of three unit-ish links; valid when no link crosses the wall rectangle
/// `x in [0.7, 0.9], y in [-0.4, 2]` (checked on 8 points per link: a test model, not a scene).
fn arm_free(q: &[f64]) -> bool {
    let lengths = [0.5, 0.4, 0.3];
    let (mut x, mut y, mut a) = (0.0f64, 0.0f64, 0.0f64);
    for (qi, l) in q.iter().zip(lengths) {
        a += qi;
        for k in 1..=8 {
            let t = l * f64::from(k) / 8.0;
            let (px, py) = (x + t * a.cos(), y + t * a.sin());
            if (0.7..=0.9).contains(&px) && (-0.4..=2.0).contains(&py) {
                return false;
            }
        }
        x += l * a.cos();
        y += l * a.sin();
    }
    true
}

/// The arm's edge test: every 0.02 rad along the straight joint-space edge.
fn arm_edge_free(a: &[f64], b: &[f64]) -> bool {
    let span = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let n = (span / 0.02).ceil().max(1.0) as u32;
    (1..=n).all(|i| {
        let t = f64::from(i) / f64::from(n);
        let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect();
        arm_free(&q)
    })
}

/// The arm reaches from under the wall to above-left of it: it must swing down, fold (folded
/// within the ±1.6 rad bounds it reaches 0.63 m, short of the wall at 0.7 m) and swing up.
const ARM_START: [f64; 3] = [-0.75, 0.4, 0.3];
const ARM_GOAL: [f64; 3] = [1.5, -0.3, -0.2];

fn arm_planner(config: &PlannerConfig) -> Planner {
    let mut p = Planner::new(&bounds(3, 1.6), config).unwrap();
    p.set_state_validity(arm_free);
    p.set_motion_validator(|a, b| {
        if arm_edge_free(a, b) {
            MotionCheck::Valid
        } else {
            MotionCheck::Invalid { last_valid: 0.0 }
        }
    });
    p.set_start(&ARM_START).unwrap();
    p.set_goal(Goal::State(ARM_GOAL.to_vec())).unwrap();
    p
}

// ---- the brute-force reference --------------------------------------------------------------------

#[derive(PartialEq)]
struct Item(f64, Vec<i32>);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then_with(|| o.1.cmp(&self.1))
    }
}

/// Dijkstra over the lattice `start + step * k` inside `b` (the same graph `AStarGrid`
/// documents: axis or full neighbours, edges checked with `edge`, and a final straight edge to
/// `goal` from every node within one step of it). `None`: no path on the lattice.
fn dijkstra(
    b: &JointBounds,
    step: f64,
    full: bool,
    start: &[f64],
    goal: &[f64],
    state: &dyn Fn(&[f64]) -> bool,
    edge: &dyn Fn(&[f64], &[f64]) -> bool,
) -> Option<f64> {
    let n = start.len();
    let offsets: Vec<Vec<i32>> = if full {
        (0..3i32.pow(n as u32))
            .map(|mut c| {
                (0..n)
                    .map(|_| {
                        let d = c % 3 - 1;
                        c /= 3;
                        d
                    })
                    .collect::<Vec<i32>>()
            })
            .filter(|o| o.iter().any(|&d| d != 0))
            .collect()
    } else {
        (0..n)
            .flat_map(|i| {
                [-1, 1].map(|s| {
                    let mut o = vec![0; n];
                    o[i] = s;
                    o
                })
            })
            .collect()
    };
    let point = |k: &[i32]| -> Vec<f64> {
        start
            .iter()
            .zip(k)
            .map(|(s, k)| s + step * f64::from(*k))
            .collect()
    };
    let inside = |q: &[f64]| {
        q.iter()
            .zip(b.lower().iter().zip(b.upper()))
            .all(|(x, (l, u))| x >= l && x <= u)
    };
    let dist = |a: &[f64], c: &[f64]| {
        a.iter()
            .zip(c)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt()
    };
    let mut best: HashMap<Vec<i32>, f64> = HashMap::new();
    let mut done: HashMap<Vec<i32>, ()> = HashMap::new();
    let mut heap = BinaryHeap::new();
    let mut goal_cost = f64::INFINITY;
    best.insert(vec![0; n], 0.0);
    heap.push(Item(0.0, vec![0; n]));
    while let Some(Item(c, k)) = heap.pop() {
        if c >= goal_cost {
            return Some(goal_cost);
        }
        if done.insert(k.clone(), ()).is_some() {
            continue;
        }
        let q = point(&k);
        if q.iter()
            .zip(goal)
            .all(|(a, g)| (a - g).abs() <= step * (1.0 + 1e-9))
            && edge(&q, goal)
        {
            goal_cost = goal_cost.min(c + dist(&q, goal));
        }
        for o in &offsets {
            let kv: Vec<i32> = k.iter().zip(o).map(|(a, b)| a + b).collect();
            let qv = point(&kv);
            if !inside(&qv) || done.contains_key(&kv) || !state(&qv) || !edge(&q, &qv) {
                continue;
            }
            let cv = c + dist(&q, &qv);
            if cv < *best.get(&kv).unwrap_or(&f64::INFINITY) {
                best.insert(kv.clone(), cv);
                heap.push(Item(cv, kv));
            }
        }
    }
    goal_cost.is_finite().then_some(goal_cost)
}

fn exact(s: &motion::Solution) -> &motion::Path {
    s.outcome
        .exact_path()
        .unwrap_or_else(|| panic!("no exact path: {:?}", s.outcome))
}

fn assert_close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-9 * b.max(1.0), "{a} != {b}");
}

// ---- optimality against the reference -------------------------------------------------------------

#[test]
fn planar_2dof_wall_cost_is_the_lattice_optimum() {
    let boxes = wall_2d();
    let b = bounds(2, 1.0);
    for (connectivity, full) in [("full", true), ("2n", false)] {
        let config = astar_config(0.1, connectivity);
        let mut p = box_planner(
            &config,
            &b,
            &boxes,
            &START_2D,
            Goal::State(GOAL_2D.to_vec()),
        );
        let s = p.solve().unwrap();
        let path = exact(&s);
        assert_eq!(path.state(0), START_2D);
        assert_eq!(path.state(path.len() - 1), GOAL_2D);
        for (a, c) in path.states().zip(path.states().skip(1)) {
            assert!(edge_free(&boxes, a, c), "{connectivity}: {a:?} -> {c:?}");
        }
        let reference = dijkstra(
            &b,
            0.1,
            full,
            &START_2D,
            &GOAL_2D,
            &|q| outside(&boxes, q),
            &|a, c| edge_free(&boxes, a, c),
        )
        .expect("the reference finds a path");
        assert_close(path.length(), reference);
        // It must go round the wall's top (y > 0.5): longer than the straight line.
        assert!(path.length() > 2.0, "{}", path.length());
        assert!(path.states().any(|q| q[1] > 0.5));
        assert!(s.stats.expansions > 0 && s.stats.raw_states == path.len());
        assert!(s.stats.motion_checks > 0 && s.stats.state_checks > 0);
    }
}

#[test]
fn planar_3dof_arm_around_a_wall_cost_is_the_lattice_optimum() {
    assert!(arm_free(&ARM_START) && arm_free(&ARM_GOAL));
    assert!(
        !arm_edge_free(&ARM_START, &ARM_GOAL),
        "the wall blocks the straight edge"
    );
    let step = 0.2;
    let s = arm_planner(&astar_config(step, "full")).solve().unwrap();
    let path = exact(&s);
    for (a, c) in path.states().zip(path.states().skip(1)) {
        assert!(arm_edge_free(a, c));
    }
    let reference = dijkstra(
        &bounds(3, 1.6),
        step,
        true,
        &ARM_START,
        &ARM_GOAL,
        &arm_free,
        &arm_edge_free,
    )
    .expect("the reference finds a path");
    assert_close(path.length(), reference);

    // A weighted heuristic trades optimality for speed, within its bound.
    let weighted = arm_planner(&astar_config(step, "full").param("heuristic_weight", 2.0))
        .solve()
        .unwrap();
    let len = exact(&weighted).length();
    assert!(
        len >= reference - 1e-9 && len <= 2.0 * reference + 1e-9,
        "{len} vs {reference}"
    );
}

#[test]
fn axis_connectivity_is_never_shorter_than_full() {
    let boxes = wall_2d();
    let b = bounds(2, 1.0);
    let len = |c: &str| {
        let config = astar_config(0.1, c);
        let mut p = box_planner(
            &config,
            &b,
            &boxes,
            &START_2D,
            Goal::State(GOAL_2D.to_vec()),
        );
        exact(&p.solve().unwrap()).length()
    };
    assert!(len("2n") > len("full"));
}

// ---- outcomes ------------------------------------------------------------------------------------------

/// A square ring around (0.5, 0.5): the goal inside cannot be reached from outside.
fn ring() -> Boxes {
    vec![
        (vec![0.2, 0.2], vec![0.8, 0.3]),
        (vec![0.2, 0.7], vec![0.8, 0.8]),
        (vec![0.2, 0.2], vec![0.3, 0.8]),
        (vec![0.7, 0.2], vec![0.8, 0.8]),
    ]
}

#[test]
fn an_enclosed_goal_is_proven_infeasible() {
    let b = bounds(2, 1.0);
    let config = astar_config(0.1, "full");
    let mut p = box_planner(&config, &b, &ring(), &START_2D, Goal::State(vec![0.5, 0.5]));
    let s = p.solve().unwrap();
    assert_eq!(s.outcome, PlanOutcome::Infeasible);
    assert_eq!(s.outcome.name(), "infeasible");
    // Every lattice node outside the ring was expanded before giving up: 20 x 20 nodes, of
    // which 6 x 6 lie on or inside the ring.
    assert_eq!(s.stats.expansions, 20 * 20 - 6 * 6);

    // The same with a region goal: the disc of radius 0.1 around the enclosed centre.
    let mut p = box_planner(
        &config,
        &b,
        &ring(),
        &START_2D,
        Goal::Region {
            distance: Box::new(|q| ((q[0] - 0.5).powi(2) + (q[1] - 0.5).powi(2)).sqrt()),
            threshold: 0.1,
        },
    );
    assert_eq!(p.solve().unwrap().outcome, PlanOutcome::Infeasible);
}

#[test]
fn expansion_budgets_end_in_timeout_not_an_approximation() {
    let b = bounds(2, 1.0);
    let mut config = astar_config(0.05, "full");
    config.termination = Termination {
        max_iterations: Some(10),
        ..Termination::default()
    };
    let mut p = box_planner(
        &config,
        &b,
        &wall_2d(),
        &START_2D,
        Goal::State(GOAL_2D.to_vec()),
    );
    let s = p.solve().unwrap();
    assert_eq!(s.outcome, PlanOutcome::Timeout);
    assert_eq!(s.stats.expansions, 10);
    let config = astar_config(0.05, "full").param("max_expansions", 7);
    let mut p = box_planner(
        &config,
        &b,
        &wall_2d(),
        &START_2D,
        Goal::State(GOAL_2D.to_vec()),
    );
    let s = p.solve().unwrap();
    assert_eq!((s.outcome, s.stats.expansions), (PlanOutcome::Timeout, 7));
}

#[test]
fn invalid_start_and_goal_are_outcomes() {
    let b = bounds(2, 1.0);
    let config = astar_config(0.1, "full");
    let mut p = box_planner(
        &config,
        &b,
        &wall_2d(),
        &[0.0, 0.0],
        Goal::State(GOAL_2D.to_vec()),
    );
    assert_eq!(p.solve().unwrap().outcome, PlanOutcome::InvalidStart);
    let mut p = box_planner(
        &config,
        &b,
        &wall_2d(),
        &START_2D,
        Goal::State(vec![0.0, 0.0]),
    );
    assert_eq!(p.solve().unwrap().outcome, PlanOutcome::InvalidGoal);
    // An invalid goal among valid ones is dropped.
    let mut p = box_planner(
        &config,
        &b,
        &wall_2d(),
        &START_2D,
        Goal::States(vec![vec![0.0, 0.0], GOAL_2D.to_vec()]),
    );
    let s = p.solve().unwrap();
    assert_eq!(exact(&s).state(exact(&s).len() - 1), GOAL_2D);
}

#[test]
fn several_goal_states_end_at_the_cheapest() {
    let b = bounds(2, 1.0);
    let config = astar_config(0.1, "full");
    // One goal behind the wall, one on the start's side of it.
    let near = vec![-0.52, 0.8];
    let mut p = box_planner(
        &config,
        &b,
        &wall_2d(),
        &START_2D,
        Goal::States(vec![GOAL_2D.to_vec(), near.clone()]),
    );
    let s = p.solve().unwrap();
    let path = exact(&s);
    assert_eq!(path.state(path.len() - 1), near.as_slice());
    let reference = dijkstra(
        &b,
        0.1,
        true,
        &START_2D,
        &near,
        &|q| outside(&wall_2d(), q),
        &|a, c| edge_free(&wall_2d(), a, c),
    )
    .unwrap();
    assert_close(path.length(), reference);
}

#[test]
fn a_goal_region_ends_inside_it_with_either_heuristic() {
    let b = bounds(2, 1.0);
    let dist = |q: &[f64]| ((q[0] - 0.6).powi(2) + (q[1] + 0.5).powi(2)).sqrt();
    let mut lengths = Vec::new();
    for h in ["zero", "distance"] {
        let config = astar_config(0.1, "full").param("region_heuristic", h);
        let mut p = box_planner(
            &config,
            &b,
            &wall_2d(),
            &START_2D,
            Goal::Region {
                distance: Box::new(dist),
                threshold: 0.15,
            },
        );
        let s = p.solve().unwrap();
        let path = exact(&s);
        assert!(dist(path.state(path.len() - 1)) <= 0.15);
        for (a, c) in path.states().zip(path.states().skip(1)) {
            assert!(edge_free(&wall_2d(), a, c));
        }
        lengths.push((path.length(), s.stats.expansions));
    }
    // The distance is a lower bound of the remaining path here, so both are optimal; the
    // informed one expands fewer nodes.
    assert_close(lengths[0].0, lengths[1].0);
    assert!(lengths[1].1 < lengths[0].1, "{lengths:?}");

    // A NaN distance aborts the solve.
    let config = astar_config(0.1, "full");
    let mut p = box_planner(
        &config,
        &b,
        &wall_2d(),
        &START_2D,
        Goal::Region {
            distance: Box::new(|_| f64::NAN),
            threshold: 0.1,
        },
    );
    assert_eq!(p.solve().unwrap().outcome, PlanOutcome::Abort);
}

// ---- configuration -------------------------------------------------------------------------------------

#[test]
fn bad_params_are_rejected_with_what_is_valid() {
    let b = bounds(2, 1.0);
    let e = Planner::new(
        &b,
        &PlannerConfig::new("AStarGrid").param("resolution", 0.1),
    )
    .unwrap_err();
    match &e {
        MotionError::UnknownParam {
            planner,
            key,
            known,
        } => {
            assert_eq!(
                (planner.as_str(), key.as_str()),
                ("AStarGrid", "resolution")
            );
            for k in ["step", "connectivity", "heuristic_weight", "max_expansions"] {
                assert!(known.iter().any(|n| n == k), "{known:?}");
            }
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("step"), "{e}");
    for (key, value) in [
        ("step", "-0.1"),
        ("step", "0"),
        ("step", "NaN"),
        ("step", "fine"),
        ("step", "1e-12"),
        ("connectivity", "8"),
        ("heuristic_weight", "0.5"),
        ("max_expansions", "-1"),
        ("region_heuristic", "euclid"),
    ] {
        let e = Planner::new(&b, &PlannerConfig::new("AStarGrid").param(key, value)).unwrap_err();
        match &e {
            MotionError::BadParamValue {
                key: k,
                value: v,
                range_suggestion,
                ..
            } => {
                assert_eq!((k.as_str(), v.as_str()), (key, value));
                assert!(!range_suggestion.is_empty());
            }
            other => panic!("{key} = {value}: {other:?}"),
        }
    }
    // `full` in 13-D would mean 1.6 million neighbours per node.
    let e = Planner::new(
        &bounds(13, 1.0),
        &PlannerConfig::new("AStarGrid").param("connectivity", "full"),
    )
    .unwrap_err();
    assert!(e.to_string().contains("2n"), "{e}");
    // Values round-trip, in every accepted spelling.
    let mut p = Planner::new(
        &b,
        &PlannerConfig::new("AStarGrid")
            .param("step", "0.02")
            .param("max_expansions", 100i64)
            .param("heuristic_weight", 1.5),
    )
    .unwrap();
    assert_eq!(p.param("step").unwrap(), "0.02");
    assert_eq!(p.param("max_expansions").unwrap(), "100");
    assert_eq!(p.param("heuristic_weight").unwrap(), "1.5");
    p.set_param("connectivity", "2n").unwrap();
    assert_eq!(p.param("connectivity").unwrap(), "2n");
    assert!(matches!(
        p.param("range"),
        Err(MotionError::UnknownParam { .. })
    ));
}

#[test]
fn selected_by_toml_and_described_by_the_registry() {
    let config: PlannerConfig = toml::from_str(
        "name = \"AStarGrid\"\ntime_limit = 2.0\nparams = { step = 0.1, connectivity = \"2n\" }",
    )
    .unwrap();
    let p = Planner::new(&bounds(2, 1.0), &config).unwrap();
    assert_eq!(p.param("step").unwrap(), "0.1");
    assert!(motion::planner_names().iter().any(|n| n == "AStarGrid"));
    let info = motion::describe_planner("AStarGrid", 2).unwrap();
    let defaults: Vec<(&str, &str)> = info
        .params
        .iter()
        .map(|p| (p.name.as_str(), p.default.as_str()))
        .collect();
    assert_eq!(
        defaults,
        [
            ("step", "0.05"),
            ("connectivity", "full"),
            ("heuristic_weight", "1"),
            ("max_expansions", "0"),
            ("region_heuristic", "zero"),
        ]
    );
    // A fresh planner reports the same.
    let fresh = Planner::new(&bounds(2, 1.0), &PlannerConfig::new("AStarGrid")).unwrap();
    assert_eq!(fresh.params().unwrap(), info.params);
    // Near misses of the name are still unknown planners.
    assert!(matches!(
        Planner::new(&bounds(2, 1.0), &PlannerConfig::new("AStar")),
        Err(MotionError::UnknownPlanner { .. })
    ));
}

// ---- determinism, post-processing, callbacks -------------------------------------------------------

#[test]
fn same_path_every_run_whatever_the_seed() {
    let run = |seed: u64| {
        let mut config = astar_config(0.2, "full");
        config.seed = seed;
        let s = arm_planner(&config).solve().unwrap();
        (
            exact(&s).as_flat().to_vec(),
            s.stats.expansions,
            s.stats.motion_checks,
        )
    };
    let a = run(1);
    assert_eq!(a, run(1));
    assert_eq!(a, run(99));
}

#[test]
fn shortcutting_shortens_and_stays_valid_and_interpolation_counts() {
    let b = bounds(2, 1.0);
    let raw = {
        let config = astar_config(0.05, "2n");
        let mut p = box_planner(
            &config,
            &b,
            &wall_2d(),
            &START_2D,
            Goal::State(GOAL_2D.to_vec()),
        );
        exact(&p.solve().unwrap()).clone()
    };
    let mut config = astar_config(0.05, "2n");
    config.simplify = true;
    let mut p = box_planner(
        &config,
        &b,
        &wall_2d(),
        &START_2D,
        Goal::State(GOAL_2D.to_vec()),
    );
    let s = p.solve().unwrap();
    let short = exact(&s);
    assert!(
        short.len() < raw.len() / 4,
        "{} vs {}",
        short.len(),
        raw.len()
    );
    assert!(short.length() < raw.length() - 0.1);
    assert_eq!(s.stats.raw_states, raw.len());
    for (a, c) in short.states().zip(short.states().skip(1)) {
        assert!(edge_free(&wall_2d(), a, c));
    }
    config.interpolate = Some(50);
    let mut p = box_planner(
        &config,
        &b,
        &wall_2d(),
        &START_2D,
        Goal::State(GOAL_2D.to_vec()),
    );
    let s = p.solve().unwrap();
    let dense = exact(&s);
    assert_eq!(dense.len(), 50);
    assert_close(dense.length(), short.length());
}

#[test]
fn without_a_motion_validator_edges_are_checked_at_the_resolution() {
    // A thin wall between lattice nodes: x in [0, 0.04] with step 0.1 and the start at
    // x = -0.53 puts nodes at x = -0.03 and 0.07, never inside. The discrete rule tests states
    // at most 0.028 apart (1% of the 2.83 diagonal), so it sees the wall on every crossing edge.
    let thin: Boxes = vec![(vec![0.0, -1.0], vec![0.04, 0.5])];
    let mut p = Planner::new(&bounds(2, 1.0), &astar_config(0.1, "full")).unwrap();
    let t = thin.clone();
    p.set_state_validity(move |q| outside(&t, q));
    p.set_start(&START_2D).unwrap();
    p.set_goal(Goal::State(GOAL_2D.to_vec())).unwrap();
    let s = p.solve().unwrap();
    let path = exact(&s);
    assert!(path.states().any(|q| q[1] > 0.5), "it goes round the wall");
    for (a, c) in path.states().zip(path.states().skip(1)) {
        assert!(edge_free(&thin, a, c));
    }
    assert_eq!(s.stats.motion_checks, 0);
}

#[test]
fn a_panicking_callback_is_an_error() {
    let mut p = Planner::new(&bounds(2, 1.0), &astar_config(0.1, "full")).unwrap();
    p.set_state_validity(|q| {
        assert!(q[0] < 0.0, "validity panics at x >= 0");
        true
    });
    p.set_start(&START_2D).unwrap();
    // The goal (x = 0.51) is checked before the search and fails the assertion.
    p.set_goal(Goal::State(GOAL_2D.to_vec())).unwrap();
    match p.solve() {
        Err(MotionError::CallbackPanicked { callback, message }) => {
            assert_eq!(callback, "state validity");
            assert!(message.contains("validity panics"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn solving_before_start_or_goal_is_an_error() {
    let mut p = Planner::new(&bounds(2, 1.0), &astar_config(0.1, "full")).unwrap();
    assert!(matches!(p.solve(), Err(MotionError::InvalidConfig(_))));
    p.set_start(&START_2D).unwrap();
    assert!(matches!(p.solve(), Err(MotionError::InvalidConfig(_))));
    assert!(matches!(
        p.set_start(&[0.0]),
        Err(MotionError::DimensionMismatch { .. })
    ));
}

// ---- through the planning scene -----------------------------------------------------------------------

#[test]
fn the_scene_plans_a_planar_3_link_arm_with_astargrid() {
    let world = common::planar_arm_and_post();
    let scene = world.into_scene();
    let start = [-1.0, 0.3, 0.2];
    let goal = [1.0, -0.3, -0.2];
    assert!(matches!(
        scene.check_motion("arm", &start, &goal, 0.01).unwrap(),
        MotionCheck::Invalid { .. }
    ));
    let scene = Arc::new(scene);
    let mut config = PlannerConfig::new("AStarGrid").param("step", 0.1);
    config.time_limit = 30.0;
    config.simplify = true;
    let s = plan_joint_motion(&scene, "arm", &start, &goal, &config).unwrap();
    let path = exact(&s);
    assert_eq!(path.state(0), start);
    assert_eq!(path.state(path.len() - 1), goal);
    eprintln!("{:?}, {} states", s.stats, path.len());
    assert!(
        s.stats.motion_checks > 0,
        "the scene's whole-edge check is used"
    );
    // Re-checked at a finer resolution than the scene's edge check.
    for (a, b) in path.states().zip(path.states().skip(1)) {
        assert_eq!(
            scene.check_motion("arm", a, b, 0.002).unwrap(),
            MotionCheck::Valid
        );
    }
}
