//! Alternatives when the first meet point is blocked, explanations when there is none, and
//! determinism.

mod common;

use common::*;
use meetpoint::{
    Aabb, Arm, Clearance, CollisionCheck, HandoverProblem, HandoverState, MeetpointOptions,
    Relation, Support, k_best, solve,
};
use nalgebra::{Isometry3, Point3, Vector3};

fn panda_pair(chain: &kinematics::Chain, distance: f64) -> HandoverProblem<'_> {
    let giver = Arm::new(chain, Isometry3::identity(), Isometry3::identity()).unwrap();
    let taker = Arm::new(
        chain,
        Isometry3::new(
            Vector3::new(distance, 0.0, 0.0),
            Vector3::z() * std::f64::consts::PI,
        ),
        Isometry3::identity(),
    )
    .unwrap();
    HandoverProblem::new(
        giver,
        taker,
        Relation::facing(Isometry3::identity(), 0.05).unwrap(),
    )
    .with_support(Support {
        height: 0.0,
        clearance: 0.1,
    })
}

#[test]
fn a_keep_out_box_over_the_first_meet_point_gives_another() {
    let chain = panda();
    let p = panda_pair(&chain, 0.9);
    let options = MeetpointOptions::default();
    let first = solve(&p, &options).unwrap();
    let mp = first.best().expect("a first meet point").clone();
    check_fk(&p, &chain, &chain, &mp);
    // A box over the first MP and the candidate it was refined from.
    let (c, g) = (mp.position(), mp.candidate.point);
    let keep_out = Aabb::new(
        c.inf(&g) - Vector3::repeat(0.05),
        c.sup(&g) + Vector3::repeat(0.05),
    );
    let blocked = p.clone().with_keep_out(keep_out);
    let out = k_best(&blocked, 3, &options).unwrap();
    assert_eq!(out.meet_points.len(), 3, "{}", out.explanation);
    for m in &out.meet_points {
        check_fk(&blocked, &chain, &chain, m);
        assert!(!keep_out.contains(&m.position()));
    }
    // The first MP's candidate lies in the box: counted, not refined.
    assert!(out.explanation.in_keep_out >= 1, "{:?}", out.explanation);
}

struct Wall;

impl Clearance for Wall {
    fn clearance(&self, _: &HandoverState<'_>) -> f64 {
        -1.0
    }
    fn blocking_body(&self, _: &HandoverState<'_>) -> Option<String> {
        Some("wall".into())
    }
}

#[test]
fn nothing_clear_is_an_outcome_that_counts_the_collisions() {
    let chain = panda();
    let wall = Wall;
    let p = panda_pair(&chain, 0.9).with_clearance(&wall);
    let options = MeetpointOptions {
        max_candidates: 6,
        samples: 50,
        ..MeetpointOptions::default()
    };
    let out = k_best(&p, 2, &options).unwrap();
    assert!(out.is_none());
    let e = &out.explanation;
    assert!(e.collision >= 4, "{e:?}");
    assert_eq!(e.collision_bodies.get("wall"), Some(&e.collision));
    assert!(e.to_string().contains("with wall"));
    // A boolean check works the same (applied after the refinement).
    let never = CollisionCheck(|_: &HandoverState<'_>| false);
    let q = panda_pair(&chain, 0.9).with_clearance(&never);
    let out = k_best(&q, 1, &options).unwrap();
    assert!(out.is_none() && out.explanation.collision >= 4);
}

#[test]
fn a_support_above_the_reach_counts_below_support() {
    let chain = panda();
    let mut p = panda_pair(&chain, 0.9);
    p.support = Some(Support {
        height: 3.0,
        clearance: 0.0,
    });
    let out = solve(&p, &MeetpointOptions::default()).unwrap();
    assert!(out.is_none());
    // Every analytic candidate is below; no sampled one survives.
    assert_eq!(out.explanation.candidates, out.explanation.below_support);
}

#[test]
fn disjoint_arms_are_an_outcome_with_the_typed_reason() {
    let chain = panda();
    let p = panda_pair(&chain, 3.0);
    let out = solve(&p, &MeetpointOptions::default()).unwrap();
    assert!(out.is_none());
    match out.explanation.disjoint {
        Some(meetpoint::GuessError::Disjoint {
            distance,
            reach_sum,
        }) => {
            assert!(distance > reach_sum);
            assert!((reach_sum - p.giver.reach.radius - p.taker.reach.radius).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn unreachable_orientations_are_counted() {
    // Two planar arms whose relation asks for the taker's closing direction to leave the
    // plane: no orientation is reachable anywhere.
    let chain = planar();
    let [b1, b2] = planar_bases();
    let giver = Arm::new(&chain, b1, planar_tool()).unwrap();
    let taker = Arm::new(&chain, b2, planar_tool()).unwrap();
    let relation = Relation::facing_with_roll(Isometry3::identity(), 0.05, 0.5).unwrap();
    let p = HandoverProblem::new(giver, taker, relation);
    let options = MeetpointOptions {
        max_candidates: 5,
        ..MeetpointOptions::default()
    };
    let out = solve(&p, &options).unwrap();
    assert!(out.is_none());
    assert_eq!(
        out.explanation.orientation_unreachable, 5,
        "{:?}",
        out.explanation
    );
}

#[test]
fn determinism_for_a_seed() {
    let chain = panda();
    let p = panda_pair(&chain, 1.0);
    for seed in [0, 9] {
        let o = MeetpointOptions {
            seed,
            ..MeetpointOptions::default()
        };
        let a = k_best(&p, 3, &o).unwrap();
        let b = k_best(&p, 3, &o).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.meet_points.len(), 3);
    }
}

#[test]
fn bad_input_is_a_typed_error_not_a_panic() {
    let chain = panda();
    let p = panda_pair(&chain, 0.9).with_guess(Point3::new(f64::NAN, 0.0, 0.5));
    assert!(matches!(
        solve(&p, &MeetpointOptions::default()),
        Err(meetpoint::MeetpointError::NotFinite { .. })
    ));
    let p = panda_pair(&chain, 0.9);
    let bad = MeetpointOptions {
        position_tolerance: f64::NAN,
        ..MeetpointOptions::default()
    };
    assert!(solve(&p, &bad).is_err());
    assert!(k_best(&p, 0, &MeetpointOptions::default()).is_err());
    assert!(
        Arm::new(
            &chain,
            Isometry3::translation(f64::INFINITY, 0.0, 0.0),
            Isometry3::identity()
        )
        .is_err()
    );
}

#[test]
fn reachability_maps_prefilter_the_candidates() {
    use kinematics::{ReachabilityMap, ReachabilityOptions};
    let chain = panda();
    let map = ReachabilityMap::build(
        &chain,
        &ReachabilityOptions {
            voxel_size: 0.2,
            directions: 8,
            rolls: 2,
            ..ReachabilityOptions::default()
        },
    )
    .unwrap();
    let mut p = panda_pair(&chain, 1.0);
    p.giver = p.giver.clone().with_map(&map);
    p.taker = p.taker.clone().with_map(&map);
    // A guess behind the giver, far outside the taker's map: no overlap there.
    let behind = p.giver.reach.centre - Vector3::x() * (0.9 * p.giver.reach.radius);
    assert_eq!(p.taker.map_score(&behind), 0.0);
    let p = p.with_guess(behind);
    let options = MeetpointOptions {
        max_candidates: 20,
        ..MeetpointOptions::default()
    };
    let out = k_best(&p, 6, &options).unwrap();
    assert!(out.explanation.no_overlap >= 1, "{:?}", out.explanation);
    assert!(out.meet_points.len() >= 3, "{}", out.explanation);
    for m in &out.meet_points {
        check_fk(&p, &chain, &chain, m);
        assert!(p.giver.map_score(&m.candidate.point) > 0.0);
        assert!(p.taker.map_score(&m.candidate.point) > 0.0);
    }
}

#[test]
fn every_alternative_stays_above_a_high_support() {
    let chain = panda();
    let mut p = panda_pair(&chain, 0.9);
    p.support = Some(Support {
        height: 0.4,
        clearance: 0.05,
    });
    let out = k_best(&p, 3, &MeetpointOptions::default()).unwrap();
    assert!(!out.is_none(), "{}", out.explanation);
    for m in &out.meet_points {
        check_fk(&p, &chain, &chain, m);
        assert!(m.position().z >= 0.45);
    }
}

#[test]
fn two_grasps_of_the_object_fix_the_relation() {
    use std::f64::consts::{FRAC_PI_2, PI};
    let chain = panda();
    let mut p = panda_pair(&chain, 0.9);
    // The giver holds a 10 cm box from the top, the taker from the side (+y face, 5 cm out).
    let top = Isometry3::new(Vector3::new(0.0, 0.0, 0.05), Vector3::x() * PI);
    let side = Isometry3::new(Vector3::new(0.0, 0.05, 0.0), Vector3::x() * FRAC_PI_2);
    p.relation = Relation::from_grasps(top, side).unwrap();
    let out = k_best(&p, 2, &MeetpointOptions::default()).unwrap();
    assert_eq!(out.meet_points.len(), 2, "{}", out.explanation);
    for m in &out.meet_points {
        check_fk(&p, &chain, &chain, m);
        // The grasps, seen from the object.
        let g1 = m.object.inverse() * m.tool_giver;
        let g2 = m.object.inverse() * m.tool_taker;
        assert!((g1.translation.vector - top.translation.vector).norm() < 1e-9);
        assert!((g2.translation.vector - side.translation.vector).norm() < 2e-4);
        assert!(g2.rotation.angle_to(&side.rotation) < 1e-3);
    }
}

#[test]
fn a_reach_sphere_inside_the_other_uses_the_inner_ball() {
    let chain = panda();
    let p = panda_pair(&chain, 0.9);
    // A giver restricted (by the caller) to a 25 cm ball well inside the taker's reach.
    let inner = meetpoint::Sphere::new(Point3::new(0.45, 0.0, 0.45), 0.25);
    let giver = Arm::with_reach(&chain, p.giver.base, p.giver.tool, inner).unwrap();
    let q = HandoverProblem { giver, ..p };
    let cands = meetpoint::analytic_candidates(&q, &MeetpointOptions::default()).unwrap();
    assert_eq!(cands.len(), 1);
    assert_eq!(cands[0].kind, meetpoint::CandidateKind::InnerCentre);
    let out = k_best(&q, 3, &MeetpointOptions::default()).unwrap();
    assert_eq!(out.meet_points.len(), 3, "{}", out.explanation);
    for m in &out.meet_points {
        check_fk(&q, &chain, &chain, m);
        // Candidates come from the inner ball (the refinement may move a little beyond).
        assert!(inner.contains(&m.candidate.point));
    }
}

#[test]
fn a_keep_out_box_over_the_whole_lens_is_explained() {
    let chain = panda();
    let p = panda_pair(&chain, 0.9).with_keep_out(Aabb::new(
        Point3::new(-2.0, -2.0, -2.0),
        Point3::new(3.0, 2.0, 2.0),
    ));
    let options = MeetpointOptions {
        samples: 100,
        ..MeetpointOptions::default()
    };
    let out = solve(&p, &options).unwrap();
    assert!(out.is_none());
    let e = &out.explanation;
    // The analytic candidates and every sampled point are counted as in the box.
    assert_eq!(e.in_keep_out, e.candidates, "{e:?}");
    assert!(e.candidates >= 100 + 2, "{e:?}");
}
