//! Properties of the queries on small random graphs, checked against brute force.

use nalgebra::{Isometry3, Point3};
use proptest::prelude::*;
use ssg::{Arm, ArmId, Cost, DynamicSsg, Layout, Obstacle, Route, RouteError, SharedSpaceGraph};
use std::collections::BTreeMap;

#[derive(Clone, Debug)]
struct Case {
    arms: Vec<([f64; 3], f64)>,
    obstacles: Vec<([f64; 3], f64)>,
    from: Point3<f64>,
    to: Point3<f64>,
}

/// 3-11 arms in a 2.5 m × 1 m × 0.2 m box, reaches 0.25-0.55 m, a few obstacles. The start is
/// near the left-most arm or a random one, the goal near the right-most arm or a random one,
/// so that most cases have candidates and many need several handovers.
fn case() -> impl Strategy<Value = Case> {
    let arm = ([0.0..2.5, 0.0..1.0, 0.0..0.2f64], 0.25..0.55f64);
    let obstacle = ([0.0..2.5, 0.0..1.0, 0.0..0.2f64], 0.0..0.3f64);
    (
        prop::collection::vec(arm, 3..12),
        prop::collection::vec(obstacle, 0..6),
        prop::option::of(any::<prop::sample::Index>()),
        prop::option::of(any::<prop::sample::Index>()),
        [-0.2..0.2f64, -0.2..0.2, -0.05..0.05],
        [-0.2..0.2f64, -0.2..0.2, -0.05..0.05],
    )
        .prop_map(|(arms, obstacles, i, j, df, dt)| {
            let by_x = |a: &&([f64; 3], f64), b: &&([f64; 3], f64)| a.0[0].total_cmp(&b.0[0]);
            let left = arms.iter().min_by(by_x).unwrap().0;
            let right = arms.iter().max_by(by_x).unwrap().0;
            let a = i.map_or(left, |i| arms[i.index(arms.len())].0);
            let b = j.map_or(right, |j| arms[j.index(arms.len())].0);
            Case {
                from: Point3::new(a[0] + df[0], a[1] + df[1], a[2] + df[2]),
                to: Point3::new(b[0] + dt[0], b[1] + dt[1], b[2] + dt[2]),
                arms,
                obstacles,
            }
        })
}

fn graph(c: &Case) -> SharedSpaceGraph {
    let arms = c
        .arms
        .iter()
        .enumerate()
        .map(|(i, (p, r))| Arm::reach_sphere(i as u32, *p, *r).unwrap());
    let obstacles = c
        .obstacles
        .iter()
        .map(|(p, r)| Obstacle::new(Point3::from(*p), *r).unwrap());
    SharedSpaceGraph::build(arms, obstacles).unwrap()
}

/// Every simple path from an arm reaching `from` to an arm reaching `to`, with its cost.
fn all_sequences(g: &SharedSpaceGraph, c: &Case, cost: &Cost<'_>) -> Vec<(Vec<ArmId>, f64)> {
    let goals = g.arms_reaching(&c.to);
    let mut out = Vec::new();
    fn dfs(
        g: &SharedSpaceGraph,
        cost: &Cost<'_>,
        goals: &[ArmId],
        path: &mut Vec<ArmId>,
        acc: f64,
        out: &mut Vec<(Vec<ArmId>, f64)>,
    ) {
        let last = *path.last().unwrap();
        if goals.contains(&last) {
            out.push((path.clone(), acc));
        }
        for n in g.neighbors(last).unwrap() {
            if path.contains(&n) {
                continue;
            }
            let (a, b) = (g.arm(last).unwrap(), g.arm(n).unwrap());
            let step =
                cost.handover_cost(a, b, g.shared_region(last, n).unwrap()) + cost.arm_cost(b);
            path.push(n);
            dfs(g, cost, goals, path, acc + step, out);
            path.pop();
        }
    }
    for s in g.arms_reaching(&c.from) {
        let start_cost = cost.arm_cost(g.arm(s).unwrap());
        dfs(g, cost, &goals, &mut vec![s], start_cost, &mut out);
    }
    out
}

fn check_no_route(g: &SharedSpaceGraph, c: &Case, e: &RouteError, brute: &[(Vec<ArmId>, f64)]) {
    assert!(
        brute.is_empty(),
        "query failed with {e} but {brute:?} exist"
    );
    match e {
        RouteError::NoArmReachesStart { .. } => assert!(g.arms_reaching(&c.from).is_empty()),
        RouteError::NoArmReachesGoal { .. } => assert!(g.arms_reaching(&c.to).is_empty()),
        RouteError::Disconnected {
            start_arms,
            goal_arms,
            start_component,
        } => {
            assert_eq!(start_arms, &g.arms_reaching(&c.from));
            assert_eq!(goal_arms, &g.arms_reaching(&c.to));
            assert!(goal_arms.iter().all(|a| !start_component.contains(a)));
        }
        other => panic!("unexpected error {other}"),
    }
}

fn costs() -> [Cost<'static>; 4] {
    [
        Cost::Hops,
        Cost::ObstacleCount,
        Cost::ObstacleVolume,
        // A user closure: longer handovers cost more.
        Cost::custom(
            |a| a.bounding_ball().radius,
            |a, b, _| (a.base().translation.vector - b.base().translation.vector).norm(),
        ),
    ]
}

fn valid(g: &SharedSpaceGraph, c: &Case, r: &Route) {
    g.check_route(r, &c.from, &c.to)
        .unwrap_or_else(|e| panic!("{r:?} breaks {e}"));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Eqs. 3.2.1-3.2.3 hold for every returned sequence, and the BFS sequence has no more
    /// handovers than any sequence at all.
    #[test]
    fn bfs_is_valid_and_has_fewest_handovers(c in case()) {
        let g = graph(&c);
        let brute = all_sequences(&g, &c, &Cost::Hops);
        match g.fewest_handovers(&c.from, &c.to) {
            Ok(r) => {
                valid(&g, &c, &r);
                let min = brute.iter().map(|(p, _)| p.len() - 1).min().unwrap();
                prop_assert_eq!(r.handover_count(), min);
                prop_assert_eq!(r.cost, min as f64);
            }
            Err(e) => check_no_route(&g, &c, &e, &brute),
        }
    }

    /// Dijkstra's cost is the brute-force optimum, under every cost model.
    #[test]
    fn dijkstra_is_optimal(c in case()) {
        let g = graph(&c);
        for cost in costs() {
            let brute = all_sequences(&g, &c, &cost);
            match g.least_cost(&c.from, &c.to, &cost) {
                Ok(r) => {
                    valid(&g, &c, &r);
                    let min = brute.iter().map(|(_, k)| *k).fold(f64::INFINITY, f64::min);
                    prop_assert!((r.cost - min).abs() <= 1e-9 * (1.0 + min), "{:?}: {} vs {}", cost, r.cost, min);
                }
                Err(e) => check_no_route(&g, &c, &e, &brute),
            }
        }
    }

    /// Yen's k best are valid, distinct, in cost order, and are the k cheapest of all
    /// sequences.
    #[test]
    fn k_best_are_the_k_cheapest(c in case(), k in 1usize..12) {
        let g = graph(&c);
        for cost in [Cost::Hops, Cost::ObstacleVolume] {
            let mut brute: Vec<f64> = all_sequences(&g, &c, &cost).into_iter().map(|(_, k)| k).collect();
            brute.sort_by(f64::total_cmp);
            match g.k_best(&c.from, &c.to, &cost, k) {
                Ok(rs) => {
                    prop_assert_eq!(rs.len(), k.min(brute.len()));
                    let mut seen = std::collections::HashSet::new();
                    for (r, want) in rs.iter().zip(&brute) {
                        valid(&g, &c, r);
                        prop_assert!(seen.insert(r.arms.clone()), "duplicate {:?}", r.arms);
                        prop_assert!((r.cost - want).abs() <= 1e-9 * (1.0 + want), "{} vs {}", r.cost, want);
                    }
                    let bfs = g.fewest_handovers(&c.from, &c.to).unwrap();
                    prop_assert!(rs.iter().all(|r| r.handover_count() >= bfs.handover_count()));
                }
                Err(e) => prop_assert!(brute.is_empty(), "{} but {} sequences exist", e, brute.len()),
            }
        }
    }

    /// `sequence_cost` of every sequence is its brute-force cost, and of every returned route
    /// the route's cost, under every cost model; a sequence with a pair that shares no
    /// workspace has none.
    #[test]
    fn sequence_cost_is_the_cost_the_queries_minimise(c in case()) {
        let g = graph(&c);
        for cost in costs() {
            for (arms, want) in all_sequences(&g, &c, &cost) {
                let got = g.sequence_cost(&arms, &cost).unwrap();
                prop_assert!((got - want).abs() <= 1e-9 * (1.0 + want), "{:?} {:?}: {} vs {}", cost, arms, got, want);
            }
            if let Ok(rs) = g.k_best(&c.from, &c.to, &cost, 4) {
                for r in rs {
                    let got = g.sequence_cost(&r.arms, &cost).unwrap();
                    prop_assert!((got - r.cost).abs() <= 1e-9 * (1.0 + r.cost), "{:?}: {} vs {}", cost, got, r.cost);
                }
            }
        }
        let ids = g.arm_ids();
        for &a in &ids {
            for &b in &ids {
                if a != b && g.shared_region(a, b).is_none() {
                    prop_assert_eq!(g.sequence_cost(&[a, b], &Cost::Hops), None);
                }
            }
        }
    }

    /// Moving bases one at a time (incremental D-SSG update) gives the same graph as
    /// rebuilding from scratch: edges, overlaps and obstacle figures.
    #[test]
    fn incremental_update_equals_rebuild(
        c in case(),
        moves in prop::collection::vec(
            (
                any::<prop::sample::Index>(),
                [0.0..2.5, 0.0..1.0, 0.0..0.2f64],
                // Sometimes the obstacles change at the same step.
                prop::option::of(prop::collection::vec(([0.0..2.5, 0.0..1.0, 0.0..0.2f64], 0.0..0.3f64), 1..4)),
            ),
            1..10,
        ),
    ) {
        let mut g = graph(&c);
        let mut now = c.clone();
        let mut layouts = vec![Layout { bases: BTreeMap::new(), obstacles: g.obstacles().to_vec() }];
        for (i, p, obstacles) in &moves {
            let i = i.index(now.arms.len());
            now.arms[i].0 = *p;
            let before = g.edge_set();
            let diff = g.move_arm(ArmId(i as u32), Isometry3::translation(p[0], p[1], p[2])).unwrap();
            if let Some(list) = obstacles {
                now.obstacles = list.clone();
                let o: Vec<Obstacle> = list.iter().map(|(c, r)| Obstacle::new(Point3::from(*c), *r).unwrap()).collect();
                // All but the last at once, the last one incrementally.
                g.set_obstacles(o[..o.len() - 1].iter().copied()).unwrap();
                g.add_obstacle(o[o.len() - 1]).unwrap();
            }
            same_graph(&g, &graph(&now));
            // The reported diff is exactly the change of the edge set.
            let after = g.edge_set();
            prop_assert_eq!(diff.added, after.difference(&before).copied().collect::<Vec<_>>());
            prop_assert_eq!(diff.removed, before.difference(&after).copied().collect::<Vec<_>>());
            let mut s = Layout { bases: BTreeMap::new(), obstacles: g.obstacles().to_vec() };
            s.bases.insert(ArmId(i as u32), Isometry3::translation(p[0], p[1], p[2]));
            layouts.push(s);
        }
        // The same moves as a dynamic SSG, stepping forwards and then jumping back to k = 0.
        let initial: Vec<Arm> = c.arms.iter().enumerate()
            .map(|(i, (p, r))| Arm::reach_sphere(i as u32, *p, *r).unwrap()).collect();
        let mut d = DynamicSsg::new(initial, layouts).unwrap();
        while d.advance().unwrap().is_some() {
            same_graph(d.graph(), &d.rebuild_at(d.step()).unwrap());
        }
        same_graph(d.graph(), &g);
        let back = d.seek(0).unwrap();
        same_graph(d.graph(), &graph(&c));
        prop_assert_eq!(back.to_step, 0);
    }
}

fn same_graph(a: &SharedSpaceGraph, b: &SharedSpaceGraph) {
    assert_eq!(a.edge_set(), b.edge_set());
    for (x, y) in a.edge_set() {
        let (ra, rb) = (
            a.shared_region(x, y).unwrap(),
            b.shared_region(x, y).unwrap(),
        );
        assert!((ra.handover_point() - rb.handover_point()).norm() < 1e-12);
    }
    for arm in a.arms() {
        let other = b.arm(arm.id()).unwrap();
        assert_eq!(arm.obstacle_count(), other.obstacle_count());
        assert!((arm.obstacle_volume() - other.obstacle_volume()).abs() < 1e-12);
        assert_eq!(arm.base(), other.base());
    }
}
