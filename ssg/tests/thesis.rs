//! The thesis's planar cases (ch. 3, setup (i)): single-link arms of 0.3 m, joint range
//! [-π, π], so each workspace is a disc of radius 0.3 m around the base (a reach sphere cut by
//! the plane z = 0).

use nalgebra::Point3;
use ssg::{Arm, ArmId, Cost, Delivery, Obstacle, Region, RouteError, SharedSpaceGraph};
use std::collections::BTreeSet;

const LINK: f64 = 0.3;

fn p(x: f64, y: f64) -> Point3<f64> {
    Point3::new(x, y, 0.0)
}

fn planar_arm(id: u32, x: f64, y: f64) -> Arm {
    Arm::reach_sphere(id, [x, y, 0.0], LINK)
        .unwrap()
        .with_label(format!("R{id}"))
}

fn ids(v: &[u32]) -> Vec<ArmId> {
    v.iter().copied().map(ArmId).collect()
}

/// Fig. 3.4: six single-link robots; the chain found for the object is robots 1, 6 and 5.
///
/// The OCR gives no base coordinates for this figure (the `o_init = [-0.4, -0.185]`,
/// `o_goal = [1.4, 0.15]` printed near Fig. 3.7 cannot belong to it: 1.8 m with 0.3 m arms needs
/// at least four arms, not three). So this layout is ours, built to match the description:
/// six bases on a hexagon of circumradius 0.5 m (neighbours 0.5 m apart overlap, 0.5 < 0.6;
/// every other pair is at least 0.87 m apart and does not), numbered counter-clockwise, the
/// object starting just outside robot 1 and ending just outside robot 5. The SSG is the ring
/// 1-2-3-4-5-6-1, and the best chain is 1, 6, 5 (two handovers) rather than 1, 2, 3, 4, 5.
fn six_arms() -> (SharedSpaceGraph, Point3<f64>, Point3<f64>) {
    let at = |k: u32, r: f64| {
        let a = f64::from(k - 1) * std::f64::consts::FRAC_PI_3;
        (r * a.cos(), r * a.sin())
    };
    let arms = (1..=6).map(|k| {
        let (x, y) = at(k, 0.5);
        planar_arm(k, x, y)
    });
    let g = SharedSpaceGraph::build(arms, []).unwrap();
    let (sx, sy) = at(1, 0.7);
    let (gx, gy) = at(5, 0.7);
    (g, p(sx, sy), p(gx, gy))
}

#[test]
fn six_arms_chain_is_1_6_5() {
    let (g, from, to) = six_arms();
    assert_eq!(g.edge_count(), 6);
    assert_eq!(g.components(), vec![ids(&[1, 2, 3, 4, 5, 6])]);
    assert_eq!(g.arms_reaching(&from), ids(&[1]));
    assert_eq!(g.arms_reaching(&to), ids(&[5]));

    let bfs = g.fewest_handovers(&from, &to).unwrap();
    assert_eq!(bfs.arms, ids(&[1, 6, 5]));
    assert_eq!(bfs.cost, 2.0);
    g.check_route(&bfs, &from, &to).unwrap();

    // Algorithm 1 runs Dijkstra; with the hop cost it agrees.
    let dijkstra = g.least_cost(&from, &to, &Cost::Hops).unwrap();
    assert_eq!(dijkstra.arms, bfs.arms);

    // The handover between equal discs 0.5 m apart is halfway along the base line.
    let h = &bfs.handovers[0];
    assert_eq!((h.from, h.to), (ArmId(1), ArmId(6)));
    let (b1, b6) = (
        g.arm(ArmId(1)).unwrap().base().translation.vector,
        g.arm(ArmId(6)).unwrap().base().translation.vector,
    );
    assert!((h.point.coords - (b1 + b6) / 2.0).norm() < 1e-12);

    // The only alternative goes the long way round.
    let alts = g.k_best(&from, &to, &Cost::Hops, 5).unwrap();
    assert_eq!(alts.len(), 2);
    assert_eq!(alts[1].arms, ids(&[1, 2, 3, 4, 5]));
    assert_eq!(alts[1].cost, 4.0);
}

#[test]
fn six_arms_with_clutter_under_robot_6_go_round() {
    let (mut g, from, to) = six_arms();
    // Two obstacles in robot 6's workspace (Def. 4.2.5 counts them).
    let r6 = g.arm(ArmId(6)).unwrap().base().translation.vector;
    for dx in [-0.05, 0.05] {
        g.add_obstacle(Obstacle::new(p(r6.x + dx, r6.y - 0.1), 0.03).unwrap())
            .unwrap();
    }
    assert_eq!(g.arm(ArmId(6)).unwrap().obstacle_count(), 2);
    let by_count = g.least_cost(&from, &to, &Cost::ObstacleCount).unwrap();
    assert_eq!(by_count.arms, ids(&[1, 2, 3, 4, 5]));
    assert_eq!(by_count.cost, 0.0);
    g.check_route(&by_count, &from, &to).unwrap();
    // BFS ignores obstacles.
    assert_eq!(
        g.fewest_handovers(&from, &to).unwrap().arms,
        ids(&[1, 6, 5])
    );
}

/// Fig. 3.5, Scheme 1: three robots and their five regions (eq. 3.3.4)
/// `a = R1 ¬R2 ¬R3, b = R1 R2 ¬R3, c = R2 ¬R1 ¬R3, d = ¬R1 R2 R3, e = ¬R1 ¬R2 R3`.
/// Layout ours: three bases 0.4 m apart on a line.
#[test]
fn three_arms_five_regions() {
    let g = SharedSpaceGraph::build(
        [
            planar_arm(1, 0.0, 0.0),
            planar_arm(2, 0.4, 0.0),
            planar_arm(3, 0.8, 0.0),
        ],
        [],
    )
    .unwrap();
    let map = g.regions_on_grid(&p(-0.35, -0.35), &p(1.15, 0.35), [150, 70, 1]);
    let found: Vec<Region> = map.iter().map(|(_, e)| e.region.clone()).collect();
    let (a, b, c, d, e): (Region, Region, Region, Region, Region) = (
        [1].into(),
        [1, 2].into(),
        [2].into(),
        [2, 3].into(),
        [3].into(),
    );
    let mut expected = vec![a.clone(), b.clone(), c.clone(), d.clone(), e.clone()];
    expected.sort();
    assert_eq!(found, expected);
    assert_eq!(map.len(), 5);

    assert_eq!(g.region_at(&p(-0.1, 0.0)), a);
    assert_eq!(g.region_at(&p(0.2, 0.0)), b);
    assert_eq!(g.region_at(&p(0.4, 0.25)), c);
    assert_eq!(g.region_at(&p(0.6, 0.0)), d);
    assert_eq!(g.region_at(&p(0.9, 0.0)), e);
    assert!(g.region_at(&p(0.4, 0.31)).is_empty());

    // Scheme 1: an object from region a to region e passes R1, R2, R3 with its two meet points
    // in regions b and d.
    let from = p(-0.2, 0.0);
    let to = p(1.0, 0.0);
    let route = g.fewest_handovers(&from, &to).unwrap();
    assert_eq!(route.arms, ids(&[1, 2, 3]));
    assert_eq!(g.region_at(&route.handovers[0].point), b);
    assert_eq!(g.region_at(&route.handovers[1].point), d);
    // Region sizes: b is a lens of two 0.3 m discs 0.4 m apart, area
    // 2 r² acos(d / 2r) - (d / 2) sqrt(4r² - d²) ≈ 0.0818 m²; c is the rest of R2's disc.
    let lens = 2.0 * 0.09 * (0.4f64 / 0.6).acos() - 0.2 * (0.36f64 - 0.16).sqrt();
    let id_b = map.id_of(&b).unwrap();
    assert_eq!(map.get(id_b).unwrap().region, b);
    let area_b = map.measure(id_b).unwrap();
    assert!((area_b - lens).abs() < 0.03 * lens, "{area_b} vs {lens}");
    let area_c = map.measure(map.id_of(&c).unwrap()).unwrap();
    let disc = std::f64::consts::PI * 0.09;
    assert!(
        (area_c - (disc - 2.0 * lens)).abs() < 0.03 * disc,
        "{area_c}"
    );
}

/// Fig. 3.5, Scheme 2: four robots move two objects at once,
/// `o1: [-0.2, 0.8] -> [0.6, 0.8]` by R1, R2 and `o2: [-0.2, -0.15] -> [0.6, -0.15]` by R3, R4.
/// Layout ours: the four bases on a 0.5 m × 0.45 m rectangle, each within 0.3 m of its object
/// point, so the SSG is the ring R1-R2-R4-R3-R1 and the two deliveries could also have met.
#[test]
fn four_arms_two_objects_in_parallel() {
    let g = SharedSpaceGraph::build(
        [
            planar_arm(1, -0.05, 0.55),
            planar_arm(2, 0.45, 0.55),
            planar_arm(3, -0.05, 0.1),
            planar_arm(4, 0.45, 0.1),
        ],
        [],
    )
    .unwrap();
    let edges: Vec<(u32, u32)> = g.edge_set().into_iter().map(|(a, b)| (a.0, b.0)).collect();
    assert_eq!(edges, vec![(1, 2), (1, 3), (2, 4), (3, 4)]);

    let o1 = Delivery {
        from: p(-0.2, 0.8),
        to: p(0.6, 0.8),
    };
    let o2 = Delivery {
        from: p(-0.2, -0.15),
        to: p(0.6, -0.15),
    };
    let rounds = g.schedule_parallel(&[o1, o2], &Cost::Hops).unwrap();
    assert_eq!(rounds.len(), 1, "both objects move at once");
    let r = &rounds[0].deliveries;
    assert_eq!(r[0].route.arms, ids(&[1, 2]));
    assert_eq!(r[1].route.arms, ids(&[3, 4]));
    for (t, planned) in [o1, o2].iter().zip(r) {
        g.check_route(&planned.route, &t.from, &t.to).unwrap();
    }

    // "When we calculate the path for the first object, robots R3 and R4 are ignored."
    let avoid: BTreeSet<ArmId> = ids(&[3, 4]).into_iter().collect();
    let alone = g
        .fewest_handovers_avoiding(&o1.from, &o1.to, &avoid)
        .unwrap();
    assert_eq!(alone.arms, ids(&[1, 2]));

    // A third object from o1's start to o2's goal needs R1 and R4 and so conflicts with both.
    let o3 = Delivery {
        from: o1.from,
        to: o2.to,
    };
    let rounds = g.schedule_parallel(&[o1, o2, o3], &Cost::Hops).unwrap();
    assert_eq!(rounds.len(), 2);
    assert_eq!(rounds[1].deliveries[0].index, 2);
    assert_eq!(rounds[1].deliveries[0].route.arms.len(), 3);
    for round in &rounds {
        let total: usize = round.deliveries.iter().map(|d| d.route.arms.len()).sum();
        assert_eq!(
            round.arms().len(),
            total,
            "arm sets within a round are disjoint"
        );
    }

    // With R1 and R2 busy, o3 cannot start at all: the reason names the start point.
    let busy: BTreeSet<ArmId> = ids(&[1, 2]).into_iter().collect();
    assert!(matches!(
        g.fewest_handovers_avoiding(&o3.from, &o3.to, &busy),
        Err(RouteError::NoArmReachesStart { .. })
    ));
}

#[test]
fn no_route_reasons_name_the_arms() {
    let g = SharedSpaceGraph::build(
        [
            planar_arm(1, 0.0, 0.0),
            planar_arm(2, 0.5, 0.0),
            planar_arm(7, 3.0, 0.0),
        ],
        [],
    )
    .unwrap();
    assert_eq!(
        g.fewest_handovers(&p(-5.0, 0.0), &p(3.0, 0.0)).unwrap_err(),
        RouteError::NoArmReachesStart {
            point: p(-5.0, 0.0)
        }
    );
    assert_eq!(
        g.least_cost(&p(0.0, 0.0), &p(9.0, 0.0), &Cost::Hops)
            .unwrap_err(),
        RouteError::NoArmReachesGoal { point: p(9.0, 0.0) }
    );
    let err = g.fewest_handovers(&p(-0.1, 0.0), &p(3.1, 0.0)).unwrap_err();
    assert_eq!(
        err,
        RouteError::Disconnected {
            start_arms: ids(&[1]),
            goal_arms: ids(&[7]),
            start_component: ids(&[1, 2]),
        }
    );
    assert!(err.is_no_route());
    assert!(err.to_string().contains("different components"));
    let bad = g.least_cost(
        &p(-0.1, 0.0),
        &p(0.6, 0.0),
        &Cost::custom(|_| -1.0, |_, _, _| 0.0),
    );
    assert!(matches!(bad, Err(RouteError::InvalidCost { .. })));
    assert!(!bad.unwrap_err().is_no_route());
}

/// Not one of the thesis's cases: the documented tie-break of the least-cost query (equal
/// cost, fewer handovers) on a hand-built graph. Reach spheres of 1 m: arm 1 reaches the
/// start, arm 3 the goal; route 1-2-3 (two handovers, 1.0 + 1.0) and route 1-4-5-3 (three,
/// 0.25 + 0.25 + 1.5) both cost exactly 2.0 (every other handover costs 10). Route 1-4-5-3 is
/// the cheaper one until the last step, so Dijkstra ordered by cost alone settles arm 5
/// before arm 2 and reaches the goal through it first; only the tie-break picks 1-2-3.
#[test]
fn equal_costs_are_broken_by_fewer_handovers() {
    let g = SharedSpaceGraph::build(
        [
            (1, 0.0, 0.0),
            (2, 1.8, 0.0),
            (3, 3.6, 0.0),
            (4, 0.9, -1.5),
            (5, 2.7, -1.5),
        ]
        .map(|(id, x, y)| Arm::reach_sphere(id, [x, y, 0.0], 1.0).unwrap()),
        [],
    )
    .unwrap();
    // Overlaps (< 2 m apart): 1-2, 2-3, 1-4, 4-5, 5-3, and 2-4, 2-5 (1.75 m).
    assert_eq!(g.edge_count(), 7);
    let cost = Cost::per_handover(|a, b, _| match (a.id().0, b.id().0) {
        (1, 2) | (2, 3) => 1.0,
        (1, 4) | (4, 5) => 0.25,
        (5, 3) => 1.5,
        _ => 10.0,
    });
    let (from, to) = (p(-0.5, 0.0), p(4.1, 0.0));
    let best = g.least_cost(&from, &to, &cost).unwrap();
    assert_eq!(best.arms, ids(&[1, 2, 3]));
    assert_eq!(best.cost, 2.0);
    assert_eq!(best.handover_count(), 2);
    // The tied route is the second best, at the same cost.
    let two = g.k_best(&from, &to, &cost, 2).unwrap();
    assert_eq!(two.len(), 2);
    assert_eq!(two[0].arms, ids(&[1, 2, 3]));
    assert_eq!(two[1].arms, ids(&[1, 4, 5, 3]));
    assert_eq!(two[1].cost, 2.0);
}
