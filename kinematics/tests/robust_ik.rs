//! IK with random restarts: verified solutions, determinism, picking, failure.

mod common;

use common::{pose_error, random_q, spatial};
use kinematics::{IkPick, IkStrategy, KinematicsError, RobustIkOptions};
use nalgebra::Isometry3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn options() -> RobustIkOptions {
    RobustIkOptions {
        timeout: None,
        max_attempts: 200,
        ..RobustIkOptions::default()
    }
}

#[test]
fn restarts_solve_every_reachable_target_from_far_seeds() {
    // Plain LMA / NR_JL from far seeds like these solve only about half of their cases
    // (tests/ik.rs, ik_from_far_seeds_mostly_succeeds_and_never_lies; counts in RESULTS.md).
    let c = spatial();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for i in 0..40 {
        let q = random_q(&c, &mut rng, 0.1);
        let target = c.fk(&q).unwrap();
        let seed = random_q(&c, &mut rng, 0.0);
        let o = RobustIkOptions {
            rng_seed: i,
            ..options()
        };
        let solution = c.ik_robust(&target, &seed, &o).unwrap();
        let (dp, dr) = pose_error(&c.fk(&solution).unwrap(), &target);
        assert!(
            dp <= o.position_tolerance && dr <= o.orientation_tolerance,
            "{dp} {dr}"
        );
        assert!(c.within_limits(&solution));
    }
}

#[test]
fn same_rng_seed_same_solution() {
    // Deterministic for one solver without a time budget (a race depends on thread timing).
    let c = spatial();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let target = c.fk(&random_q(&c, &mut rng, 0.1)).unwrap();
    let seed = random_q(&c, &mut rng, 0.0);
    for strategy in [IkStrategy::Kdl, IkStrategy::Optimisation] {
        let o = RobustIkOptions {
            strategy,
            ..options()
        };
        let a = c.ik_robust(&target, &seed, &o).unwrap();
        let b = c.ik_robust(&target, &seed, &o).unwrap();
        assert_eq!(a, b, "{strategy:?}");
    }
}

#[test]
fn closest_to_seed_is_no_farther_than_first() {
    let c = spatial();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let dist = |a: &[f64], b: &[f64]| -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    for _ in 0..5 {
        let target = c.fk(&random_q(&c, &mut rng, 0.1)).unwrap();
        let seed = random_q(&c, &mut rng, 0.0);
        // One solver, so that both picks see the same sequence of attempts.
        let kdl = RobustIkOptions {
            strategy: IkStrategy::Kdl,
            ..options()
        };
        let first = c.ik_robust(&target, &seed, &kdl).unwrap();
        let o = RobustIkOptions {
            pick: IkPick::ClosestToSeed,
            max_attempts: 40,
            ..kdl
        };
        let closest = c.ik_robust(&target, &seed, &o).unwrap();
        assert!(dist(&closest, &seed) <= dist(&first, &seed) + 1e-12);
        let (dp, dr) = pose_error(&c.fk(&closest).unwrap(), &target);
        assert!(dp <= 1e-5 && dr <= 1e-4);
    }
}

#[test]
fn position_only_targets_ignore_orientation() {
    let c = spatial();
    let q = [0.3, 0.4, -0.5, 0.6, 0.7, 0.1];
    let reached = c.fk(&q).unwrap();
    // Same position, an orientation the arm cannot have there in general.
    let target = Isometry3::from_parts(reached.translation, nalgebra::UnitQuaternion::identity());
    let o = RobustIkOptions {
        position_only: true,
        ..options()
    };
    let solution = c.ik_robust(&target, &[0.0; 6], &o).unwrap();
    let (dp, _) = pose_error(&c.fk(&solution).unwrap(), &target);
    assert!(dp <= 1e-5, "{dp}");
}

#[test]
fn unreachable_target_exhausts_the_attempts() {
    let c = spatial();
    let far = Isometry3::translation(5.0, 0.0, 0.0);
    let o = RobustIkOptions {
        max_attempts: 6,
        ..options()
    };
    match c.ik_robust(&far, &[0.0; 6], &o).unwrap_err() {
        KinematicsError::NoIkSolution { attempts } => assert_eq!(attempts, 6),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        c.ik_robust(&far, &[0.0; 5], &o).unwrap_err(),
        KinematicsError::JointCount {
            input: 5,
            required: 6
        }
    ));
}

#[test]
fn nr_jl_alone_and_lma_with_nr_jl_repair_also_solve() {
    let c = spatial();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for (lma, nr_jl) in [(0, 60), (40, 30)] {
        for i in 0..10 {
            let target = c.fk(&random_q(&c, &mut rng, 0.1)).unwrap();
            let seed = random_q(&c, &mut rng, 0.0);
            let o = RobustIkOptions {
                rng_seed: i,
                lma_max_iterations: lma,
                nr_jl_max_iterations: nr_jl,
                strategy: IkStrategy::Kdl,
                ..options()
            };
            let q = c.ik_robust(&target, &seed, &o).unwrap();
            let (dp, dr) = pose_error(&c.fk(&q).unwrap(), &target);
            assert!(
                dp <= 1e-5 && dr <= 1e-4 && c.within_limits(&q),
                "lma {lma} nr_jl {nr_jl}"
            );
        }
    }
    let none = RobustIkOptions {
        lma_max_iterations: 0,
        nr_jl_max_iterations: 0,
        optimisation_max_iterations: 0,
        ..options()
    };
    assert!(matches!(
        c.ik_robust(&c.fk(&[0.0; 6]).unwrap(), &[0.0; 6], &none)
            .unwrap_err(),
        KinematicsError::NoIkSolution { attempts: 0 }
    ));
}
