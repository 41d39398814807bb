//! The optimisation-based IK solver that races KDL's in [`crate::Chain::ik_robust`]: bounded
//! Levenberg-Marquardt on the pose error, joint limits as box bounds, in pure Rust.
//!
//! It minimises `½‖W e(q)‖²` over `lower ≤ q ≤ upper`, where `e` is the 6-D pose error (target
//! position minus tip position; rotation vector of `R_target · R_tipᵀ`) and `W` weights the
//! orientation rows (0 for position-only targets). Each step solves the damped normal equations
//! in task space, `dq = Jᵀ (J Jᵀ + λI)⁻¹ e`, with the columns of joints that sit on a bound and
//! would leave it frozen (a one-pass active set), and projects `q + dq` onto the bounds. A step
//! that lowers the error is accepted and λ shrinks; otherwise λ grows, and once it exceeds its
//! ceiling the run is stuck in a local minimum and gives up (the caller restarts it). The pure-
//! Rust FK/Jacobian ([`RustFk`]) keeps every iteration free of locks and FFI.

use nalgebra::{Isometry3, Matrix6, Matrix6xX, Vector6};

use crate::race::Halt;
use crate::rust_fk::RustFk;

/// Parameters of one run.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LmParams {
    /// Iterations (accepted or rejected steps) before the run gives up.
    pub(crate) max_iterations: u32,
    /// Ignore the orientation rows.
    pub(crate) position_only: bool,
    /// Converged when the position error is at most this (m).
    pub(crate) position_eps: f64,
    /// ... and the orientation error at most this (rad).
    pub(crate) orientation_eps: f64,
    /// Give up when the error falls too slowly (a restart is cheaper). `false`: run until
    /// converged, stuck (no step lowers the error) or out of iterations, so that a stuck run's
    /// error is that of a local minimum ([`Scratch::outcome`]).
    pub(crate) give_up_when_slow: bool,
    /// Every this many iterations the error must have halved, or the run gives up (with
    /// `give_up_when_slow`).
    pub(crate) stall_window: u32,
}

/// How the last run ended ([`Scratch::outcome`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Outcome {
    Converged,
    /// No step lowered the error, however damped: a (projected) stationary point.
    Stuck,
    /// Gave up before converging or getting stuck: slow progress, iterations, a halt, or a
    /// singular system.
    Inconclusive,
}

/// Weight of the orientation rows against the position rows (metres per radian) in the
/// minimised error: 0.5 m, about an arm's reach (convergence is still checked unweighted;
/// the comparison with 1.0 is in `kinematics/RESULTS.md`).
const ORIENTATION_WEIGHT: f64 = 0.5;
const LAMBDA_START: f64 = 1e-3;
const LAMBDA_MIN: f64 = 1e-10;
const LAMBDA_MAX: f64 = 1e3;
const LAMBDA_DOWN: f64 = 0.2;
const LAMBDA_UP: f64 = 6.0;
/// Every this many iterations the error must have fallen (the default of
/// [`LmParams::stall_window`]) ...
pub(crate) const STALL_WINDOW: u32 = 10;
/// ... to below this fraction of its value at the previous check (squared norms).
const STALL_RATIO: f64 = 0.5;

/// Reusable buffers of one solver thread.
#[derive(Debug)]
pub(crate) struct Scratch {
    jac: Matrix6xX<f64>,
    trial_jac: Matrix6xX<f64>,
    masked: Matrix6xX<f64>,
    q: Vec<f64>,
    trial: Vec<f64>,
    dq: Vec<f64>,
    /// How the last run ended, and its final position error (m).
    pub(crate) outcome: (Outcome, f64),
}

impl Scratch {
    pub(crate) fn new(dof: usize) -> Self {
        Scratch {
            jac: Matrix6xX::zeros(dof),
            trial_jac: Matrix6xX::zeros(dof),
            masked: Matrix6xX::zeros(dof),
            q: vec![0.0; dof],
            trial: vec![0.0; dof],
            dq: vec![0.0; dof],
            outcome: (Outcome::Inconclusive, f64::INFINITY),
        }
    }
}

/// The pose error `target ⊖ reached` (position rows, then rotation vector), orientation rows
/// zero for position-only targets.
fn pose_error(
    reached: &Isometry3<f64>,
    target: &Isometry3<f64>,
    position_only: bool,
) -> Vector6<f64> {
    let dp = target.translation.vector - reached.translation.vector;
    let mut e = Vector6::zeros();
    e.fixed_rows_mut::<3>(0).copy_from(&dp);
    if !position_only {
        let dr = (target.rotation * reached.rotation.inverse()).scaled_axis();
        e.fixed_rows_mut::<3>(3).copy_from(&dr);
    }
    e
}

/// The error as minimised: orientation rows scaled by [`ORIENTATION_WEIGHT`].
fn weighted(e: &Vector6<f64>) -> Vector6<f64> {
    let mut w = *e;
    w.fixed_rows_mut::<3>(3).scale_mut(ORIENTATION_WEIGHT);
    w
}

fn converged(e: &Vector6<f64>, params: &LmParams) -> bool {
    e.fixed_rows::<3>(0).norm() <= params.position_eps
        && e.fixed_rows::<3>(3).norm() <= params.orientation_eps
}

/// The damped least-squares step `Jᵀ (J Jᵀ + λI)⁻¹ e` of the unmasked columns into `dq`.
fn damped_step(masked: &Matrix6xX<f64>, e: &Vector6<f64>, lambda: f64, dq: &mut [f64]) -> bool {
    // J Jᵀ as a sum of the columns' outer products: fixed-size, no allocation.
    let mut a = Matrix6::<f64>::from_diagonal_element(lambda);
    for col in masked.column_iter() {
        a.ger(1.0, &col, &col, 1.0);
    }
    let Some(chol) = a.cholesky() else {
        return false;
    };
    let y = chol.solve(e);
    for (i, d) in dq.iter_mut().enumerate() {
        *d = masked.column(i).dot(&y);
    }
    dq.iter().all(|d| d.is_finite())
}

/// One bounded LM run from `start` (clamped into the chain's joint limits). `Some(q)`: `q` is
/// within the limits and its pure-Rust FK is within the `eps` of `params`; `None`: stuck, out
/// of iterations, or `halt` fired (checked every iteration).
pub(crate) fn solve(
    chain: &RustFk,
    target: &Isometry3<f64>,
    start: &[f64],
    params: &LmParams,
    halt: Halt<'_>,
    ws: &mut Scratch,
) -> Option<Vec<f64>> {
    let (outcome, e) = run(chain, target, start, params, halt, ws);
    ws.outcome = (outcome, e.fixed_rows::<3>(0).norm());
    (outcome == Outcome::Converged).then(|| ws.q.clone())
}

/// The run of [`solve`]: how it ended and the final error (the final joint values in `ws.q`).
fn run(
    chain: &RustFk,
    target: &Isometry3<f64>,
    start: &[f64],
    params: &LmParams,
    halt: Halt<'_>,
    ws: &mut Scratch,
) -> (Outcome, Vector6<f64>) {
    let n = chain.dof();
    let (lower, upper) = (chain.lower(), chain.upper());
    for i in 0..n {
        ws.q[i] = start[i].clamp(lower[i], upper[i]);
    }
    let reached = chain.fk_jacobian(&ws.q, &mut ws.jac);
    let mut e = pose_error(&reached, target, params.position_only);
    let mut cost = weighted(&e).norm_squared();
    let mut lambda = LAMBDA_START;
    let mut checkpoint = cost;
    for iteration in 1..=params.max_iterations {
        if converged(&e, params) {
            return (Outcome::Converged, e);
        }
        if halt.now() {
            return (Outcome::Inconclusive, e);
        }
        // Slow progress means a local minimum or a long way round: a restart is cheaper.
        if params.give_up_when_slow && iteration % params.stall_window == 0 {
            if cost > checkpoint * STALL_RATIO {
                return (Outcome::Inconclusive, e);
            }
            checkpoint = cost;
        }
        ws.masked.copy_from(&ws.jac);
        if params.position_only {
            ws.masked.fixed_rows_mut::<3>(3).fill(0.0);
        } else {
            ws.masked
                .fixed_rows_mut::<3>(3)
                .scale_mut(ORIENTATION_WEIGHT);
        }
        let we = weighted(&e);
        if !damped_step(&ws.masked, &we, lambda, &mut ws.dq) {
            return (Outcome::Inconclusive, e);
        }
        // Freeze joints on a bound that the step would push outwards, and solve again.
        let mut frozen = false;
        for i in 0..n {
            let at_lower = ws.q[i] <= lower[i] && ws.dq[i] < 0.0;
            let at_upper = ws.q[i] >= upper[i] && ws.dq[i] > 0.0;
            if at_lower || at_upper {
                ws.masked.column_mut(i).fill(0.0);
                frozen = true;
            }
        }
        if frozen && !damped_step(&ws.masked, &we, lambda, &mut ws.dq) {
            return (Outcome::Inconclusive, e);
        }
        for i in 0..n {
            ws.trial[i] = (ws.q[i] + ws.dq[i]).clamp(lower[i], upper[i]);
        }
        let reached = chain.fk_jacobian(&ws.trial, &mut ws.trial_jac);
        let trial_e = pose_error(&reached, target, params.position_only);
        let trial_cost = weighted(&trial_e).norm_squared();
        if trial_cost < cost {
            std::mem::swap(&mut ws.q, &mut ws.trial);
            std::mem::swap(&mut ws.jac, &mut ws.trial_jac);
            e = trial_e;
            cost = trial_cost;
            lambda = (lambda * LAMBDA_DOWN).max(LAMBDA_MIN);
        } else {
            lambda *= LAMBDA_UP;
            if lambda > LAMBDA_MAX {
                return (Outcome::Stuck, e);
            }
        }
    }
    if converged(&e, params) {
        (Outcome::Converged, e)
    } else {
        (Outcome::Inconclusive, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_arms::arms;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::sync::atomic::AtomicBool;
    use std::time::Instant;

    fn params(position_only: bool) -> LmParams {
        LmParams {
            max_iterations: 200,
            position_only,
            position_eps: 1e-7,
            orientation_eps: 1e-6,
            give_up_when_slow: true,
            stall_window: STALL_WINDOW,
        }
    }

    #[test]
    fn converges_from_a_nearby_start_within_the_bounds() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let flag = AtomicBool::new(false);
        let halt = Halt {
            flag: &flag,
            deadline: None,
        };
        for chain in arms() {
            let fk = RustFk::new(chain.segments());
            let mut ws = Scratch::new(chain.dof());
            for _ in 0..20 {
                let q = chain.random_joint_vector(&mut rng);
                let target = fk.fk(&q);
                let start: Vec<f64> = q.iter().map(|v| v + 0.05).collect();
                let solved = solve(&fk, &target, &start, &params(false), halt, &mut ws)
                    .expect("a nearby start converges");
                assert!(chain.within_limits(&solved));
                let reached = fk.fk(&solved);
                assert!((reached.translation.vector - target.translation.vector).norm() <= 1e-7);
                assert!(reached.rotation.angle_to(&target.rotation) <= 1e-6);
            }
        }
    }

    #[test]
    fn a_raised_stop_flag_ends_the_run() {
        let chain = &arms()[0];
        let fk = RustFk::new(chain.segments());
        let mut ws = Scratch::new(chain.dof());
        let target = Isometry3::translation(0.4, 0.1, 0.5);
        let start = vec![0.0; 7];
        let flag = AtomicBool::new(true);
        let halt = Halt {
            flag: &flag,
            deadline: None,
        };
        assert!(solve(&fk, &target, &start, &params(true), halt, &mut ws).is_none());
        // A deadline in the past halts as well.
        let down = AtomicBool::new(false);
        let late = Halt {
            flag: &down,
            deadline: Some(Instant::now()),
        };
        assert!(solve(&fk, &target, &start, &params(true), late, &mut ws).is_none());
    }
}
