//! The thesis's planar 3-link pair (links 0.3, 0.3, 0.15 m; bases [0.68, −0.65, π/2] and
//! [0.78, 0.65, −π/2]).

mod common;

use common::*;
use meetpoint::{
    Arm, CandidateKind, HandoverProblem, Lens2, MeetpointOptions, Relation, SolverKind, k_best,
    solve,
};
use nalgebra::{Isometry3, Point2};

fn problem(chain: &kinematics::Chain) -> HandoverProblem<'_> {
    let [b1, b2] = planar_bases();
    let giver = Arm::new(chain, b1, planar_tool()).unwrap();
    let taker = Arm::new(chain, b2, planar_tool()).unwrap();
    HandoverProblem::new(
        giver,
        taker,
        Relation::facing(Isometry3::identity(), 0.05).unwrap(),
    )
}

#[test]
fn reach_estimate_is_the_planar_reach() {
    let chain = planar();
    let p = problem(&chain);
    for (arm, base) in [(&p.giver, planar_bases()[0]), (&p.taker, planar_bases()[1])] {
        assert!(
            (arm.reach.radius - 0.75).abs() < 0.02,
            "{}",
            arm.reach.radius
        );
        assert!((arm.reach.centre.coords - base.translation.vector).norm() < 0.02);
    }
}

#[test]
fn planar_pair_has_an_fk_verified_meet_point_in_the_plane() {
    let chain = planar();
    let p = problem(&chain);
    let out = solve(&p, &MeetpointOptions::default()).unwrap();
    let mp = out.best().expect("a meet point");
    check_fk(&p, &chain, &chain, mp);
    assert!(mp.position().z.abs() < 1e-6);
    // The thesis's analytic guess in 2-D: the chord centre of the two 0.75 m circles.
    let lens = Lens2::new(
        Point2::new(0.68, -0.65),
        0.75,
        Point2::new(0.78, 0.65),
        0.75,
    )
    .unwrap();
    assert!((lens.chord_centre - Point2::new(0.73, 0.0)).norm() < 1e-12);
    assert_eq!(mp.candidate.kind, CandidateKind::CircleCentre);
    // Refinement trades distance from the guess for manipulability; it stays near it.
    let d = (mp.position().xy() - lens.chord_centre).norm();
    assert!(d < 0.15, "{d}");
}

#[test]
fn planar_alternatives_are_distinct_and_verified() {
    let chain = planar();
    let p = problem(&chain);
    let out = k_best(&p, 4, &MeetpointOptions::default()).unwrap();
    assert_eq!(out.meet_points.len(), 4, "{}", out.explanation);
    for (i, a) in out.meet_points.iter().enumerate() {
        check_fk(&p, &chain, &chain, a);
        for b in &out.meet_points[i + 1..] {
            assert!((a.position() - b.position()).norm() >= 0.05);
        }
    }
    assert!(out.meet_points.windows(2).all(|w| w[0].cost <= w[1].cost));
}

#[test]
fn swapping_giver_and_taker_also_finds_a_meet_point() {
    let chain = planar();
    let mut p = problem(&chain);
    std::mem::swap(&mut p.giver, &mut p.taker);
    let out = solve(&p, &MeetpointOptions::default()).unwrap();
    let mp = out.best().expect("a meet point");
    check_fk(&p, &chain, &chain, mp);
    // The facing relation is its own inverse, so the swapped MP is an MP of the original
    // problem with the roles' joint vectors exchanged.
    let orig = problem(&chain);
    let x = [mp.q_taker.clone(), mp.q_giver.clone()].concat();
    let swapped = meetpoint::MeetPoint {
        q_giver: mp.q_taker.clone(),
        q_taker: mp.q_giver.clone(),
        object: orig
            .relation
            .object_from_giver(&(orig.giver.base * chain.fk(&x[..3]).unwrap() * orig.giver.tool)),
        ..mp.clone()
    };
    check_fk(&orig, &chain, &chain, &swapped);
}

#[test]
fn slsqp_improves_on_the_ik_seeds() {
    let chain = planar();
    let p = problem(&chain);
    let ik = MeetpointOptions {
        solver: SolverKind::IkOnly,
        ..MeetpointOptions::default()
    };
    let a = k_best(&p, 3, &MeetpointOptions::default()).unwrap();
    let b = k_best(&p, 3, &ik).unwrap();
    assert_eq!(a.meet_points.len(), 3);
    assert_eq!(b.meet_points.len(), 3);
    let best = |o: &meetpoint::Outcome| o.meet_points[0].cost;
    assert!(best(&a) < best(&b) - 1e-3, "{} vs {}", best(&a), best(&b));
}

#[test]
fn same_seed_same_meet_points() {
    let chain = planar();
    let p = problem(&chain);
    let o = MeetpointOptions {
        seed: 42,
        ..MeetpointOptions::default()
    };
    assert_eq!(k_best(&p, 3, &o).unwrap(), k_best(&p, 3, &o).unwrap());
}

/// The planar URDF's joints all turn about their base's z axis (`<axis xyz="0 0 1"/>`), so
/// `orientation_axis` is the base's z in the world, also for a tilted base, and every tool
/// orientation at random joints is a turn about it of the one it reports; the Panda's is
/// `None`.
#[test]
fn a_planar_arm_turns_its_tool_about_its_planes_normal_only() {
    use nalgebra::{UnitQuaternion, Vector3};
    use rand::SeedableRng;
    let chain = planar();
    let tilted = Isometry3::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.7, -0.2, 0.4));
    for base in [planar_bases()[0], tilted] {
        let arm = Arm::new(&chain, base, planar_tool()).unwrap();
        let (n, r0) = arm.orientation_axis().expect("a planar arm");
        let z = base.rotation * Vector3::z();
        assert!(n.cross(&z).norm() < 1e-9, "{n} vs {z}");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        for _ in 0..20 {
            let r = arm.tool_pose(&arm.random_q(&mut rng)).unwrap().rotation;
            // r · r0⁻¹ must be a rotation about n: it leaves n where it is.
            let turn: UnitQuaternion<f64> = r * r0.inverse();
            assert!((turn * n - n).norm() < 1e-9);
        }
    }
    let panda = panda();
    let arm = Arm::new(&panda, Isometry3::identity(), Isometry3::identity()).unwrap();
    assert!(arm.orientation_axis().is_none());
}
