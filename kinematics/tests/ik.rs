//! IK round trips: FK of a random q within the limits, IK from another seed, FK of the result.

mod common;

use common::{planar, pose_error, random_q, spatial};
use kinematics::{Chain, IkOptions, IkSolverKind, KinematicsError, SolverCode};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Runs `n` round trips with seeds `q + noise` (|noise| <= `spread`) and returns the number
/// of successes; every success is checked against the target and the limits.
fn round_trips(
    chain: &Chain,
    kind: IkSolverKind,
    options: &IkOptions,
    rng_seed: u64,
    n: usize,
    spread: f64,
    (pos_tol, rot_tol): (f64, f64),
) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(rng_seed);
    let mut solved = 0;
    for _ in 0..n {
        let q = random_q(chain, &mut rng, 0.1);
        let target = chain.fk(&q).unwrap();
        let seed: Vec<f64> = q
            .iter()
            .zip(chain.limits())
            .map(|(v, l)| (v + rng.random_range(-spread..=spread)).clamp(l.lower, l.upper))
            .collect();
        let solution = match chain.ik_with_options(&target, &seed, kind, options) {
            Ok(solution) => solution,
            Err(KinematicsError::Solver { code, .. }) => {
                // A failure to converge is allowed; it must be a decoded KDL status.
                assert!(
                    !matches!(code, SolverCode::Unknown(_)),
                    "{kind:?}: {code:?}"
                );
                continue;
            }
            // LMA ignores the limits; a solution it cannot bring into them is reported.
            Err(KinematicsError::OutsideLimits { .. }) if kind == IkSolverKind::Lma => continue,
            Err(other) => panic!("{kind:?}: unexpected error {other}"),
        };
        let (dp, dr) = pose_error(&chain.fk(&solution).unwrap(), &target);
        assert!(
            dp < pos_tol && dr < rot_tol,
            "{kind:?}: q = {q:?}, seed = {seed:?} -> {solution:?}: {dp} m, {dr} rad"
        );
        assert!(
            chain.within_limits(&solution),
            "{kind:?}: {solution:?} outside limits"
        );
        solved += 1;
    }
    // The counts are in kinematics/RESULTS.md (`--nocapture` shows them).
    eprintln!("round trips: {kind:?}, rng seed {rng_seed}: {solved}/{n}");
    solved
}

#[test]
fn lma_round_trip_planar() {
    let c = planar();
    let options = IkOptions::kdl_default(IkSolverKind::Lma);
    // KDL's default LMA weights rotation by 0.01: orientation is accurate to ~eps / 0.01.
    let solved = round_trips(&c, IkSolverKind::Lma, &options, 1, 50, 0.5, (1e-5, 2e-3));
    assert_eq!(solved, 50);
}

#[test]
fn nr_jl_round_trip_planar() {
    let c = planar();
    let options = IkOptions::kdl_default(IkSolverKind::NrJl);
    let solved = round_trips(&c, IkSolverKind::NrJl, &options, 2, 50, 0.5, (1e-5, 1e-5));
    // A few hit E_MAX_ITERATIONS_EXCEEDED (the count is in RESULTS.md).
    assert!(solved >= 45, "{solved}/50");
}

#[test]
fn lma_round_trip_spatial_6dof() {
    let c = spatial();
    let mut options = IkOptions::kdl_default(IkSolverKind::Lma);
    options.lma_weights = [1.0; 6];
    let solved = round_trips(&c, IkSolverKind::Lma, &options, 3, 50, 0.4, (1e-5, 1e-5));
    assert_eq!(solved, 50);
}

#[test]
fn nr_jl_round_trip_spatial_6dof() {
    let c = spatial();
    let options = IkOptions::kdl_default(IkSolverKind::NrJl);
    let solved = round_trips(&c, IkSolverKind::NrJl, &options, 4, 50, 0.4, (1e-5, 1e-5));
    // Some hit E_MAX_ITERATIONS_EXCEEDED: NR_JL clamps its iterates onto the limits and can
    // stall there, and more iterations hardly help (the counts are in RESULTS.md).
    assert!(solved >= 40, "{solved}/50");
}

#[test]
fn ik_from_far_seeds_mostly_succeeds_and_never_lies() {
    // Seeds anywhere within the limits: failures are allowed (local minima, joint limits), but
    // every returned solution must reach the target. The count is deterministic for this seed.
    let c = spatial();
    for kind in IkSolverKind::ALL {
        let mut options = IkOptions::kdl_default(kind);
        options.lma_weights = [1.0; 6];
        let solved = round_trips(&c, kind, &options, 5, 40, 10.0, (1e-5, 1e-5));
        // The counts (about half) are in RESULTS.md.
        assert!(solved >= 10, "{kind:?}: only {solved}/40");
    }
}

#[test]
fn ik_is_deterministic() {
    let c = spatial();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let q = random_q(&c, &mut rng, 0.1);
    let target = c.fk(&q).unwrap();
    let seed = vec![0.0; 6];
    for kind in IkSolverKind::ALL {
        let a = c.ik(&target, &seed, kind);
        let b = c.ik(&target, &seed, kind);
        match (a, b) {
            (Ok(a), Ok(b)) => assert_eq!(a, b),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            (a, b) => panic!("{kind:?}: {a:?} vs {b:?}"),
        }
    }
}

#[test]
fn ik_at_the_solution_returns_it() {
    let c = spatial();
    let q = [0.2, -0.4, 0.9, 0.1, -0.7, 1.1];
    let target = c.fk(&q).unwrap();
    for kind in IkSolverKind::ALL {
        let solution = c.ik(&target, &q, kind).unwrap();
        for (a, b) in solution.iter().zip(q) {
            assert!((a - b).abs() < 1e-6, "{kind:?}: {solution:?}");
        }
    }
}

#[test]
fn lma_wraps_revolute_solutions_into_the_limits() {
    // Joint j1 of the planar arm is limited to [-3, 3]; a target at yaw 3.0 - 2π reached from
    // a seed near -3.3 (outside) must come back as a value within [-3, 3].
    let c = planar();
    let q = [2.9, 0.0, 0.0];
    let target = c.fk(&q).unwrap();
    let seed = [2.9 - std::f64::consts::TAU, 0.0, 0.0];
    let mut options = IkOptions::kdl_default(IkSolverKind::Lma);
    options.enforce_limits = false;
    let raw = c
        .ik_with_options(&target, &seed, IkSolverKind::Lma, &options)
        .unwrap();
    assert!(raw[0] < -3.0, "LMA should stay near its seed: {raw:?}");
    let wrapped = c.ik(&target, &seed, IkSolverKind::Lma).unwrap();
    assert!((wrapped[0] - 2.9).abs() < 1e-4, "{wrapped:?}");
    assert!(c.within_limits(&wrapped));
}
