//! IK with random restarts, TRAC-IK style: two solvers race within one time budget and the
//! first verified solution (or the one closest to the seed) wins.
//!
//! - The KDL solver: short runs of KDL's LMA (optionally followed by NR_JL to repair a
//!   joint-limit violation) from the caller's seed and then from seeded random joint vectors.
//! - The optimisation solver ([`crate::lm_ik`]): bounded Levenberg-Marquardt on the pose error
//!   with the joint limits as box bounds, on a pure-Rust FK/Jacobian, from the same seed and
//!   then from its own seeded random joint vectors.
//!
//! With [`IkStrategy::Race`] (the default) the optimisation solver runs on the calling thread
//! and the KDL solver on a worker thread that the chain keeps; they share a stop flag, an
//! attempt counter and the deadline ([`crate::race`]). Every returned solution is within the
//! joint limits and verified by KDL's FK.

use std::f64::consts::PI;
use std::sync::atomic::Ordering;
use std::sync::{Arc, PoisonError, mpsc};
use std::time::Instant;

use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::chain::Chain;
use crate::error::KinematicsError;
use crate::ik::{check_pose, enforce_limits};
use crate::ik_options::{IkOptions, IkPick, IkSolverKind, IkStrategy, RobustIkOptions};
use crate::joint::JointType;
use crate::lm_ik::{self, LmParams, Scratch};
use crate::race::{Candidate, Job, KdlWorker, Race, closer};

/// The per-attempt options of each KDL solver: LMA with equal weights (so orientation is held
/// to the same accuracy as position) and a tight `eps`, NR_JL with KDL's tolerances; both with
/// the iteration counts of `options`.
fn attempt_options(kind: IkSolverKind, options: &RobustIkOptions) -> IkOptions {
    let mut o = IkOptions::kdl_default(kind);
    o.enforce_limits = true;
    match kind {
        IkSolverKind::Lma => {
            o.eps = 1e-7;
            o.max_iterations = options.lma_max_iterations;
            o.lma_weights = if options.position_only {
                [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
            } else {
                [1.0; 6]
            };
        }
        IkSolverKind::NrJl => o.max_iterations = options.nr_jl_max_iterations,
    }
    o
}

/// The random restarts of one solver: stream `stream` of the ChaCha generator seeded with
/// [`RobustIkOptions::rng_seed`], so the two racing solvers draw different start points.
fn restart_rng(options: &RobustIkOptions, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(options.rng_seed);
    rng.set_stream(stream);
    rng
}

impl Chain {
    /// IK that restarts from random joint vectors until a verified solution is found, with
    /// KDL's solvers, the optimisation solver, or both racing ([`RobustIkOptions::strategy`]).
    /// Each solver's first attempt starts from `seed`, later ones from uniformly random joint
    /// vectors within the limits (continuous joints within [-π, π]). A KDL attempt runs LMA
    /// and, when LMA's answer lies outside the joint limits, optionally NR_JL from that answer
    /// clamped into them; an optimisation attempt is one bounded Levenberg-Marquardt run.
    ///
    /// With [`IkStrategy::Race`] the KDL side runs (from the optimisation solver's first
    /// restart on) on a worker thread that the chain starts on first use and keeps (one per
    /// chain, with its own copy of the KDL objects; concurrent callers on one chain queue for
    /// it). If it cannot be started, the two solvers run one after the other on the calling
    /// thread within the same budget.
    ///
    /// Every solution is within the joint limits and its FK (KDL's) is within
    /// [`RobustIkOptions::position_tolerance`] and [`RobustIkOptions::orientation_tolerance`]
    /// of `target` (position only with [`RobustIkOptions::position_only`]).
    ///
    /// No solution within the attempts and time (an exhausted [`RobustIkOptions::timeout`]
    /// included): [`KinematicsError::NoIkSolution`].
    pub fn ik_robust(
        &self,
        target: &Isometry3<f64>,
        seed: &[f64],
        options: &RobustIkOptions,
    ) -> Result<Vec<f64>, KinematicsError> {
        self.check_joint_vector("seed", seed)?;
        check_pose("target", target)?;
        let start = Instant::now();
        let race = Arc::new(Race::new(
            *target,
            seed.to_vec(),
            options.clone(),
            options.timeout.and_then(|t| start.checked_add(t)),
        ));
        let kdl_usable = options.lma_max_iterations > 0
            || (options.nr_jl_max_iterations > 0 && !options.position_only);
        let optimisation_usable = options.optimisation_max_iterations > 0;
        let found = match options.strategy {
            IkStrategy::Kdl => self.kdl_solver(&race)?,
            IkStrategy::Optimisation => self.optimisation_solver(&race, || {}),
            IkStrategy::Race if !kdl_usable => self.optimisation_solver(&race, || {}),
            IkStrategy::Race if !optimisation_usable => self.kdl_solver(&race)?,
            IkStrategy::Race => self.race(&race)?,
        };
        let attempts = race.attempts.load(Ordering::Relaxed);
        match found {
            // The final, independent check: KDL's FK of the chosen solution.
            Some((_, q)) if self.verify(target, &q, options)? => Ok(q),
            _ => Err(KinematicsError::NoIkSolution { attempts }),
        }
    }

    /// Both solvers: KDL on the worker thread, optimisation here. The optimisation solver's
    /// first attempt (from the seed, one short LM run) runs before the worker is woken, so
    /// that a target solved at once costs no hand-off between threads; from the first restart
    /// on, both race.
    fn race(&self, race: &Arc<Race>) -> Result<Option<Candidate>, KinematicsError> {
        let worker = self
            .kdl_worker()
            .get_or_init(|| {
                // The worker's own copy of the chain, so that it never waits for our lock.
                let copy = self.try_clone().ok()?;
                KdlWorker::spawn(move |race| copy.kdl_solver(race))
            })
            .as_ref();
        let (reply, kdl) = mpsc::sync_channel(1);
        let job = Job {
            race: Arc::clone(race),
            reply,
        };
        let mut dispatched = false;
        let ours = self.optimisation_solver(race, || {
            dispatched = worker.is_some_and(|w| w.send(job));
        });
        if ours.is_some() && race.options.pick == IkPick::First {
            race.stop.store(true, Ordering::Relaxed);
            return Ok(ours);
        }
        if !dispatched {
            // No worker (or the optimisation solver ended before its first restart): the KDL
            // solver here, within what is left of the budget and the attempts.
            let theirs = self.kdl_solver(race)?;
            return Ok(closer(ours, theirs));
        }
        // The KDL side won, or every solution found until the end counts: wait for it, but
        // not past the deadline (its current KDL call may end later; what it has verified so
        // far is in `kdl_best`). Without a deadline wait for its last attempt; a dead worker
        // counts as no result.
        let reply = match race.deadline {
            Some(deadline) => {
                let left = deadline.saturating_duration_since(Instant::now());
                kdl.recv_timeout(left).map_err(|_| ())
            }
            None => kdl.recv().map_err(|_| ()),
        };
        match reply {
            Ok(Ok(theirs)) => Ok(closer(ours, theirs)),
            Ok(Err(e)) if ours.is_none() => Err(e),
            Ok(Err(_)) => Ok(ours),
            Err(()) => {
                race.stop.store(true, Ordering::Relaxed);
                let theirs = race
                    .kdl_best
                    .lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .take();
                Ok(closer(ours, theirs))
            }
        }
    }

    /// The KDL solver's restart loop (random stream 0).
    fn kdl_solver(&self, race: &Race) -> Result<Option<Candidate>, KinematicsError> {
        let options = &race.options;
        let use_lma = options.lma_max_iterations > 0;
        let use_nr_jl = options.nr_jl_max_iterations > 0 && !options.position_only;
        if !use_lma && !use_nr_jl {
            return Ok(None);
        }
        let mut rng = restart_rng(options, 0);
        let mut lma = attempt_options(IkSolverKind::Lma, options);
        lma.enforce_limits = false;
        let nr_jl = attempt_options(IkSolverKind::NrJl, options);
        let mut best = None;
        let mut first = true;
        while race.claim() {
            let start_q = if first {
                race.seed.clone()
            } else {
                self.random_joint_vector(&mut rng)
            };
            first = false;
            let Some(q) = self.attempt(&race.target, &start_q, use_lma, use_nr_jl, &lma, &nr_jl)?
            else {
                continue;
            };
            if self.verify(&race.target, &q, options)? {
                let done = race.offer(q, &mut best);
                // Published for a caller that stops waiting at the deadline.
                *race.kdl_best.lock().unwrap_or_else(PoisonError::into_inner) = best.clone();
                if done {
                    break;
                }
            }
        }
        Ok(best)
    }

    /// The optimisation solver's restart loop (random stream 1): bounded Levenberg-Marquardt
    /// on the pure-Rust FK, converging to a tenth of the tolerances before the check.
    /// `before_restarts` runs once, after the attempt from the seed, if the loop goes on.
    fn optimisation_solver(
        &self,
        race: &Race,
        before_restarts: impl FnOnce(),
    ) -> Option<Candidate> {
        let options = &race.options;
        if options.optimisation_max_iterations == 0 {
            return None;
        }
        let rust_fk = self.rust_fk();
        let params = LmParams {
            max_iterations: options.optimisation_max_iterations,
            position_only: options.position_only,
            position_eps: options.position_tolerance * 0.1,
            orientation_eps: options.orientation_tolerance * 0.1,
            give_up_when_slow: true,
            stall_window: lm_ik::STALL_WINDOW,
        };
        let mut ws = Scratch::new(self.dof());
        let mut rng = restart_rng(options, 1);
        let mut best = None;
        let mut before_restarts = Some(before_restarts);
        while race.claim() {
            let start_q = if before_restarts.is_some() {
                race.seed.clone()
            } else {
                self.random_joint_vector(&mut rng)
            };
            let solved = lm_ik::solve(
                rust_fk,
                &race.target,
                &start_q,
                &params,
                race.halt(),
                &mut ws,
            );
            if let Some(q) = solved
                && self.verify_rust_fk(&race.target, &q, options)
                && race.offer(q, &mut best)
            {
                break;
            }
            if let Some(f) = before_restarts.take() {
                f();
            }
        }
        best
    }

    /// One attempt from `start_q`: LMA (fast, but blind to the limits); a result it cannot bring
    /// into the limits is clamped into them and polished by NR_JL, which respects them. Without
    /// LMA, NR_JL alone. `Ok(None)`: the attempt failed.
    fn attempt(
        &self,
        target: &Isometry3<f64>,
        start_q: &[f64],
        use_lma: bool,
        use_nr_jl: bool,
        lma: &IkOptions,
        nr_jl: &IkOptions,
    ) -> Result<Option<Vec<f64>>, KinematicsError> {
        let mut from = start_q.to_vec();
        if use_lma {
            match self.ik_with_options(target, start_q, IkSolverKind::Lma, lma) {
                Ok(mut q) => {
                    if enforce_limits(self, &mut q).is_ok() {
                        return Ok(Some(q));
                    }
                    // Out of the limits even after 2π shifts: clamp, then let NR_JL repair it.
                    for (v, l) in q.iter_mut().zip(self.limits()) {
                        *v = v.clamp(l.lower, l.upper);
                    }
                    from = q;
                }
                Err(KinematicsError::Solver { .. }) => return Ok(None),
                Err(other) => return Err(other),
            }
        }
        if !use_nr_jl {
            return Ok(None);
        }
        match self.ik_with_options(target, &from, IkSolverKind::NrJl, nr_jl) {
            Ok(q) => Ok(Some(q)),
            Err(KinematicsError::Solver { .. } | KinematicsError::OutsideLimits { .. }) => Ok(None),
            Err(other) => Err(other),
        }
    }

    /// A uniformly random joint vector within the limits (continuous joints within [-π, π]).
    pub fn random_joint_vector(&self, rng: &mut impl Rng) -> Vec<f64> {
        self.limits()
            .iter()
            .zip(self.joint_types())
            .map(|(l, t)| {
                let (lower, upper) = match t {
                    JointType::Continuous => (-PI, PI),
                    _ => (l.lower.max(-1e6), l.upper.min(1e6)),
                };
                if lower < upper {
                    rng.random_range(lower..=upper)
                } else {
                    lower
                }
            })
            .collect()
    }

    /// [`Chain::verify`] with the pure-Rust FK (no lock: usable while KDL works in another
    /// thread).
    pub(crate) fn verify_rust_fk(
        &self,
        target: &Isometry3<f64>,
        q: &[f64],
        options: &RobustIkOptions,
    ) -> bool {
        let reached = self.rust_fk().fk(q);
        let position_error = (reached.translation.vector - target.translation.vector).norm();
        let orientation_ok = options.position_only
            || reached.rotation.angle_to(&target.rotation) <= options.orientation_tolerance;
        position_error <= options.position_tolerance && orientation_ok && self.within_limits(q)
    }

    /// Whether FK of `q` reaches `target` within the tolerances of `options`.
    pub(crate) fn verify(
        &self,
        target: &Isometry3<f64>,
        q: &[f64],
        options: &RobustIkOptions,
    ) -> Result<bool, KinematicsError> {
        let reached = self.fk(q)?;
        let position_error = (reached.translation.vector - target.translation.vector).norm();
        let orientation_ok = options.position_only
            || reached.rotation.angle_to(&target.rotation) <= options.orientation_tolerance;
        Ok(position_error <= options.position_tolerance && orientation_ok && self.within_limits(q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attempt_options_follow_the_robust_options() {
        let mut options = RobustIkOptions {
            position_only: true,
            ..RobustIkOptions::default()
        };
        let o = attempt_options(IkSolverKind::Lma, &options);
        assert_eq!(&o.lma_weights[3..], &[0.0; 3]);
        assert_eq!(o.max_iterations, 40);
        options.nr_jl_max_iterations = 30;
        let n = attempt_options(IkSolverKind::NrJl, &options);
        assert_eq!(n.max_iterations, 30);
        assert_eq!(n.eps, IkOptions::kdl_default(IkSolverKind::NrJl).eps);
    }
}
