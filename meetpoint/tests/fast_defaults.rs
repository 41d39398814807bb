//! The fast defaults (issue 13's speed goal): the approach prior orders the IK seeds so that
//! fewer IK calls are needed, its starts turn the first joint towards the target, and the
//! short refinement (a few SLSQP evaluations, the last iterate put back on the relation by the
//! taker's IK) still raises the manipulability well above the IK seeds'. Counted, not timed.

mod common;

use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;
use kinematics::{Chain, JointLimit, Kinematics, KinematicsError};
use meetpoint::{Arm, HandoverProblem, MeetpointOptions, Relation, SolverKind, Support, solve};
use nalgebra::{Isometry3, Matrix6, Matrix6xX, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A chain that counts its IK calls.
struct Counting<'c> {
    chain: &'c Chain,
    ik_calls: AtomicUsize,
}

impl Kinematics for Counting<'_> {
    fn dof(&self) -> usize {
        Kinematics::dof(self.chain)
    }
    fn joint_limits(&self) -> &[JointLimit] {
        self.chain.joint_limits()
    }
    fn forward(&self, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError> {
        self.chain.forward(q)
    }
    fn jacobian_at(&self, q: &[f64]) -> Result<Matrix6xX<f64>, KinematicsError> {
        self.chain.jacobian_at(q)
    }
    fn forward_with_jacobian(
        &self,
        q: &[f64],
    ) -> Result<(Isometry3<f64>, Matrix6xX<f64>), KinematicsError> {
        self.chain.forward_with_jacobian(q)
    }
    fn inverse(&self, target: &Isometry3<f64>, seed: &[f64]) -> Result<Vec<f64>, KinematicsError> {
        self.ik_calls.fetch_add(1, Ordering::Relaxed);
        self.chain.inverse(target, seed)
    }
    fn inverse_restarts(
        &self,
        target: &Isometry3<f64>,
        seed: &[f64],
        attempts: usize,
        rng_seed: u64,
    ) -> Result<Vec<f64>, KinematicsError> {
        self.ik_calls.fetch_add(1, Ordering::Relaxed);
        self.chain
            .inverse_restarts(target, seed, attempts, rng_seed)
    }
}

const SUPPORT: Support = Support {
    height: 0.0,
    clearance: 0.05,
};

/// Yoshikawa's manipulability from KDL's Jacobian (not the crate's code): `sqrt(det(J Jᵀ))`.
/// The tool frame is the tip here, so the tip Jacobian is the tool's (the base's rotation
/// does not change the determinant).
fn kdl_manipulability(chain: &Chain, q: &[f64]) -> f64 {
    let j = chain.jacobian(q).unwrap();
    let mut g = Matrix6::zeros();
    for c in j.column_iter() {
        g.ger(1.0, &c, &c, 1.0);
    }
    g.determinant().max(0.0).sqrt()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// On 16 random Panda pairs the prior's order (arms from `Arm::new`) needs well under the IK
/// calls of the order along the line between the arms (the same arms and reach spheres
/// through `Arm::with_reach`, which has no prior), and every meet point of both passes the
/// chains' own FK check.
#[test]
fn the_approach_prior_needs_fewer_ik_calls_than_the_line_first_order() {
    let chain = panda();
    let counting = Counting {
        chain: &chain,
        ik_calls: AtomicUsize::new(0),
    };
    let relation = Relation::facing(Isometry3::identity(), 0.05).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut with_prior, mut without) = (0usize, 0usize);
    let mut found = [0usize; 2];
    for i in 0..16 {
        let (b1, b2) = meetpoint::bench::random_bases(&mut rng, false);
        let g = Arm::new(&counting, b1, Isometry3::identity()).unwrap();
        let t = Arm::new(&counting, b2, Isometry3::identity()).unwrap();
        assert!(g.approach_prior.is_some() && t.approach_prior.is_some());
        let g0 = Arm::with_reach(&counting, b1, Isometry3::identity(), g.reach).unwrap();
        let t0 = Arm::with_reach(&counting, b2, Isometry3::identity(), t.reach).unwrap();
        assert!(g0.approach_prior.is_none());
        let options = MeetpointOptions {
            seed: i,
            ..MeetpointOptions::default()
        };
        for (k, (g, t)) in [(g, t), (g0, t0)].into_iter().enumerate() {
            let problem = HandoverProblem::new(g, t, relation).with_support(SUPPORT);
            let before = counting.ik_calls.load(Ordering::Relaxed);
            let out = solve(&problem, &options).unwrap();
            let calls = counting.ik_calls.load(Ordering::Relaxed) - before;
            if k == 0 {
                with_prior += calls;
            } else {
                without += calls;
            }
            if let Some(mp) = out.best() {
                found[k] += 1;
                check_fk(&problem, &chain, &chain, mp);
                assert!(SUPPORT.allows(&mp.position()));
            }
        }
    }
    assert_eq!(found, [16, 16], "meet points with / without the prior");
    assert!(
        (with_prior as f64) < 0.6 * without as f64,
        "IK calls with the prior {with_prior}, without {without}"
    );
}

/// The prior's start for a reachable tool pose lies within the limits, and turning its first
/// joint brings the start's tool to the target's azimuth about the Panda's first axis (the
/// base's z through its origin), checked by KDL's FK; the score of reachable poses is in
/// (0, 1] for nearly all of them.
#[test]
fn the_prior_start_turns_the_first_joint_towards_the_target() {
    let chain = panda();
    let base = Isometry3::new(Vector3::new(0.3, -0.2, 0.1), Vector3::z() * 0.7);
    let arm = Arm::new(&chain, base, Isometry3::identity()).unwrap();
    let prior = arm.approach_prior.as_ref().unwrap();
    let limits = chain.limits();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut scored, mut turned) = (0usize, 0usize);
    let azimuth = |t: &Isometry3<f64>| {
        let local = base.inverse() * t;
        local.translation.y.atan2(local.translation.x)
    };
    for _ in 0..200 {
        let q: Vec<f64> = limits
            .iter()
            .map(|l| rng.random_range(l.lower..l.upper))
            .collect();
        let target = base * chain.fk(&q).unwrap();
        let s = prior.score(&arm.reach, &target);
        assert!((0.0..=1.0).contains(&s), "{s}");
        scored += usize::from(s > 0.0);
        let Some(start) = prior.start(&arm.reach, &target, limits) else {
            continue;
        };
        assert!(chain.within_limits(&start), "{start:?}");
        // Turned unless the first joint had to be clamped at a limit.
        let l0 = limits[0];
        if start[0] > l0.lower + 1e-9 && start[0] < l0.upper - 1e-9 {
            let reached = base * chain.fk(&start).unwrap();
            let local = base.inverse() * reached;
            if local.translation.vector.xy().norm() > 0.05 {
                let mut d = azimuth(&reached) - azimuth(&target);
                d = (d + PI).rem_euclid(2.0 * PI) - PI;
                assert!(d.abs() < 1e-6, "azimuth off by {d}");
                turned += 1;
            }
        }
    }
    assert!(scored >= 190, "{scored} of 200 reachable poses scored");
    assert!(turned >= 100, "{turned} starts checked");
}

/// With the default (short) refinement the median of the smaller manipulability (from KDL's
/// Jacobian) over 16 random Panda pairs is well above that of the IK seeds alone.
#[test]
fn the_short_refinement_raises_the_manipulability_over_the_seeds() {
    let chain = panda();
    let relation = Relation::facing(Isometry3::identity(), 0.05).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut refined, mut seeds) = (Vec::new(), Vec::new());
    for i in 0..16 {
        let (b1, b2) = meetpoint::bench::random_bases(&mut rng, false);
        let g = Arm::new(&chain, b1, Isometry3::identity()).unwrap();
        let t = Arm::new(&chain, b2, Isometry3::identity()).unwrap();
        let problem = HandoverProblem::new(g, t, relation).with_support(SUPPORT);
        for (solver, out) in [
            (SolverKind::Slsqp, &mut refined),
            (SolverKind::IkOnly, &mut seeds),
        ] {
            let options = MeetpointOptions {
                seed: i,
                solver,
                ..MeetpointOptions::default()
            };
            let mp = solve(&problem, &options).unwrap();
            let mp = mp.best().expect("a meet point");
            check_fk(&problem, &chain, &chain, mp);
            out.push(
                kdl_manipulability(&chain, &mp.q_giver)
                    .min(kdl_manipulability(&chain, &mp.q_taker)),
            );
        }
    }
    let (r, s) = (median(refined), median(seeds));
    assert!(r > 1.3 * s, "refined {r}, seeds {s}");
}
