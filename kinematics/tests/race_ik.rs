//! The optimisation-based solver and the race against KDL on the shipped arm models (Panda,
//! Jaco2, LR Mate): round trips with fixed seeds, joint limits, position-only targets, the
//! time budget as an outcome, and closest-to-seed picking. No timing assertions: the tests
//! use attempt limits, and a budget only where its expiry is the point.

mod common;

use std::path::PathBuf;
use std::time::Duration;

use common::pose_error;
use kinematics::{Chain, IkPick, IkStrategy, KinematicsError, RobustIkOptions};
use nalgebra::{Isometry3, UnitQuaternion};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn arms() -> Vec<Chain> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/robots");
    [
        ("panda.urdf", "panda_link0", "panda_hand_tcp"),
        (
            "jaco2_7dof.urdf",
            "j2s7s300_link_base",
            "j2s7s300_end_effector",
        ),
        ("lrmate200ic.urdf", "base_link", "tool0"),
    ]
    .iter()
    .map(|(file, base, tip)| Chain::from_urdf_file(dir.join(file), base, tip).unwrap())
    .collect()
}

fn options(strategy: IkStrategy) -> RobustIkOptions {
    RobustIkOptions {
        timeout: None,
        max_attempts: 2000,
        strategy,
        ..RobustIkOptions::default()
    }
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// FK of a random joint vector as target, another random joint vector as seed.
fn cases(chain: &Chain, rng_seed: u64, n: usize) -> Vec<(Isometry3<f64>, Vec<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(rng_seed);
    (0..n)
        .map(|_| {
            let q = chain.random_joint_vector(&mut rng);
            let seed = chain.random_joint_vector(&mut rng);
            (chain.fk(&q).unwrap(), seed)
        })
        .collect()
}

#[test]
fn optimisation_solver_round_trips_on_every_arm() {
    for chain in arms() {
        for (i, (target, seed)) in cases(&chain, 21, 30).into_iter().enumerate() {
            let o = RobustIkOptions {
                rng_seed: i as u64,
                ..options(IkStrategy::Optimisation)
            };
            let q = chain
                .ik_robust(&target, &seed, &o)
                .unwrap_or_else(|e| panic!("{} case {i}: {e}", chain.tip()));
            assert!(chain.within_limits(&q), "{} case {i}: {q:?}", chain.tip());
            let (dp, dr) = pose_error(&chain.fk(&q).unwrap(), &target);
            assert!(
                dp <= 1e-5 && dr <= 1e-4,
                "{} case {i}: {dp} {dr}",
                chain.tip()
            );
        }
    }
}

#[test]
fn race_round_trips_on_every_arm_and_respects_the_limits() {
    for chain in arms() {
        for pick in [IkPick::First, IkPick::ClosestToSeed] {
            for (i, (target, seed)) in cases(&chain, 22, 15).into_iter().enumerate() {
                let o = RobustIkOptions {
                    rng_seed: i as u64,
                    pick,
                    max_attempts: if pick == IkPick::First { 2000 } else { 30 },
                    ..options(IkStrategy::Race)
                };
                let q = chain
                    .ik_robust(&target, &seed, &o)
                    .unwrap_or_else(|e| panic!("{} case {i} {pick:?}: {e}", chain.tip()));
                assert!(chain.within_limits(&q), "{} case {i}: {q:?}", chain.tip());
                let (dp, dr) = pose_error(&chain.fk(&q).unwrap(), &target);
                assert!(
                    dp <= 1e-5 && dr <= 1e-4,
                    "{} case {i}: {dp} {dr}",
                    chain.tip()
                );
            }
        }
    }
}

#[test]
fn solutions_stay_inside_narrowed_limits() {
    // The Panda's joint 4 and 6 ranges are asymmetric; targets near the limits must not come
    // back with values just outside them.
    for chain in arms() {
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        for i in 0..20 {
            let mut q = chain.random_joint_vector(&mut rng);
            // Put one joint on a limit (continuous joints have none).
            let j = i % chain.dof();
            let l = chain.limits()[j];
            let on_limit = if i % 2 == 0 { l.lower } else { l.upper };
            if on_limit.is_finite() {
                q[j] = on_limit;
            }
            let target = chain.fk(&q).unwrap();
            let seed = chain.random_joint_vector(&mut rng);
            for strategy in [IkStrategy::Optimisation, IkStrategy::Race] {
                let o = RobustIkOptions {
                    rng_seed: i as u64,
                    ..options(strategy)
                };
                let solution = chain.ik_robust(&target, &seed, &o).unwrap();
                assert!(chain.within_limits(&solution), "{solution:?}");
                let (dp, dr) = pose_error(&chain.fk(&solution).unwrap(), &target);
                assert!(dp <= 1e-5 && dr <= 1e-4);
            }
        }
    }
}

#[test]
fn position_only_targets_on_every_arm() {
    for chain in arms() {
        let mut rng = ChaCha8Rng::seed_from_u64(24);
        for i in 0..10 {
            let reached = chain.fk(&chain.random_joint_vector(&mut rng)).unwrap();
            // A reachable position with an arbitrary orientation, which the arm will not
            // generally have there.
            let target = Isometry3::from_parts(
                reached.translation,
                UnitQuaternion::from_euler_angles(0.3, -1.0, 2.0),
            );
            let seed = chain.random_joint_vector(&mut rng);
            for strategy in [IkStrategy::Optimisation, IkStrategy::Race] {
                let o = RobustIkOptions {
                    rng_seed: i,
                    position_only: true,
                    ..options(strategy)
                };
                let q = chain.ik_robust(&target, &seed, &o).unwrap();
                assert!(chain.within_limits(&q));
                let (dp, _) = pose_error(&chain.fk(&q).unwrap(), &target);
                assert!(dp <= 1e-5, "{} {strategy:?}: {dp}", chain.tip());
            }
        }
    }
}

#[test]
fn an_exhausted_time_budget_is_an_outcome() {
    let chain = &arms()[0];
    let (target, seed) = cases(chain, 25, 1).remove(0);
    for strategy in [IkStrategy::Race, IkStrategy::Kdl, IkStrategy::Optimisation] {
        // No time at all: no attempt is made.
        let o = RobustIkOptions {
            timeout: Some(Duration::ZERO),
            max_attempts: usize::MAX,
            strategy,
            ..RobustIkOptions::default()
        };
        match chain.ik_robust(&target, &seed, &o) {
            Err(KinematicsError::NoIkSolution { attempts }) => assert_eq!(attempts, 0),
            other => panic!("{strategy:?}: {other:?}"),
        }
        // An unreachable target and unlimited attempts: the budget ends the call.
        let far = Isometry3::translation(3.0, 0.0, 0.0);
        let o = RobustIkOptions {
            timeout: Some(Duration::from_millis(2)),
            ..o
        };
        assert!(matches!(
            chain.ik_robust(&far, &seed, &o),
            Err(KinematicsError::NoIkSolution { .. })
        ));
        // Closest-to-seed runs until the budget ends; whatever was verified by then is the
        // answer (or none, on a slow machine).
        let o = RobustIkOptions {
            pick: IkPick::ClosestToSeed,
            ..o
        };
        match chain.ik_robust(&target, &seed, &o) {
            Ok(q) => {
                assert!(chain.within_limits(&q));
                let (dp, dr) = pose_error(&chain.fk(&q).unwrap(), &target);
                assert!(dp <= 1e-5 && dr <= 1e-4);
            }
            Err(KinematicsError::NoIkSolution { .. }) => {}
            Err(other) => panic!("{strategy:?}: {other:?}"),
        }
    }
}

/// First-found and closest-to-seed make the same attempts in the same order, so they succeed
/// or fail together (a mismatch fails the test); where both succeed, closest-to-seed is no
/// farther from the seed. Of the 36 cases (3 arms, 2 strategies, 6 targets) at least 30 must
/// be compared, so that the comparison cannot be skipped wholesale.
#[test]
fn closest_to_seed_is_no_farther_than_first_found() {
    let (mut compared, mut both_failed) = (0, 0);
    for chain in arms() {
        for strategy in [IkStrategy::Optimisation, IkStrategy::Kdl] {
            for (i, (target, seed)) in cases(&chain, 26, 6).into_iter().enumerate() {
                let first = RobustIkOptions {
                    rng_seed: i as u64,
                    max_attempts: 60,
                    ..options(strategy)
                };
                let closest = RobustIkOptions {
                    pick: IkPick::ClosestToSeed,
                    ..first.clone()
                };
                let what = format!("{} {strategy:?} case {i}", chain.tip());
                match (
                    chain.ik_robust(&target, &seed, &first),
                    chain.ik_robust(&target, &seed, &closest),
                ) {
                    (Ok(a), Ok(b)) => {
                        compared += 1;
                        assert!(distance(&b, &seed) <= distance(&a, &seed) + 1e-12, "{what}");
                        let (dp, dr) = pose_error(&chain.fk(&b).unwrap(), &target);
                        assert!(dp <= 1e-5 && dr <= 1e-4, "{what}: {dp} {dr}");
                    }
                    // The same attempts failed in both modes.
                    (
                        Err(KinematicsError::NoIkSolution { attempts: x }),
                        Err(KinematicsError::NoIkSolution { attempts: y }),
                    ) => {
                        assert_eq!((x, y), (60, 60), "{what}");
                        both_failed += 1;
                    }
                    (a, b) => panic!("{what}: first found {a:?}, closest to seed {b:?}"),
                }
            }
        }
    }
    eprintln!("{compared} compared, {both_failed} failed in both modes");
    assert_eq!(compared + both_failed, 36);
    assert!(
        compared >= 30,
        "{compared} compared, {both_failed} failed in both modes"
    );
}

#[test]
fn closest_to_seed_returns_the_seed_when_it_solves() {
    for chain in arms() {
        let mut rng = ChaCha8Rng::seed_from_u64(27);
        let q = chain.random_joint_vector(&mut rng);
        let target = chain.fk(&q).unwrap();
        let o = RobustIkOptions {
            pick: IkPick::ClosestToSeed,
            max_attempts: 50,
            ..options(IkStrategy::Race)
        };
        let solution = chain.ik_robust(&target, &q, &o).unwrap();
        assert!(distance(&solution, &q) < 1e-6, "{}", chain.tip());
    }
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let chain = &arms()[1];
    let o = options(IkStrategy::Race);
    let target = chain.fk(&[0.0; 7]).unwrap();
    assert!(matches!(
        chain.ik_robust(&target, &[0.0; 3], &o),
        Err(KinematicsError::JointCount { .. })
    ));
    let mut seed = vec![0.0; 7];
    seed[2] = f64::NAN;
    assert!(matches!(
        chain.ik_robust(&target, &seed, &o),
        Err(KinematicsError::NotFinite { .. })
    ));
    let nan = Isometry3::translation(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        chain.ik_robust(&nan, &[0.0; 7], &o),
        Err(KinematicsError::NotFinite { .. })
    ));
}
