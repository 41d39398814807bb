//! Options of the IK calls: which KDL solver and with what parameters ([`IkSolverKind`],
//! [`IkOptions`]), and how the robust, restarting IK runs ([`RobustIkOptions`], [`IkStrategy`],
//! [`IkPick`]). Plain data shared by the chain, the solvers, the errors and the reachability
//! maps (a leaf module: it imports nothing from the crate).

use std::time::Duration;

/// Which KDL position IK solver to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IkSolverKind {
    /// `KDL::ChainIkSolverPos_LMA`: Levenberg-Marquardt on a weighted task-space error. Robust
    /// near singularities; ignores joint limits (see [`IkOptions::enforce_limits`]).
    Lma,
    /// `KDL::ChainIkSolverPos_NR_JL`: Newton-Raphson with a pseudo-inverse velocity solver,
    /// clamping every iterate into the joint limits.
    NrJl,
}

impl IkSolverKind {
    /// Both solvers, for tests and benchmarks that try each.
    pub const ALL: [IkSolverKind; 2] = [IkSolverKind::Lma, IkSolverKind::NrJl];

    pub(crate) fn index(self) -> usize {
        match self {
            IkSolverKind::Lma => 0,
            IkSolverKind::NrJl => 1,
        }
    }
}

/// Tuning of a position IK call. [`IkOptions::kdl_default`] gives KDL's own defaults, which is
/// what [`Chain::ik`](crate::Chain::ik) uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Maximum number of iterations (default: 500 for LMA, 100 for NR_JL).
    pub max_iterations: u32,
    /// Convergence bound (default: 1e-5 for LMA, on the norm of the weighted 6-D error; 1e-6
    /// for NR_JL, on each component of the twist error).
    pub eps: f64,
    /// LMA only: stop when every joint increment is below this (default: 1e-15).
    pub lma_eps_joints: f64,
    /// LMA only: task-space weights of vx, vy, vz, wx, wy, wz (default: 1, 1, 1, 0.01, 0.01,
    /// 0.01, so the default orientation accuracy is about `eps / 0.01` rad).
    pub lma_weights: [f64; 6],
    /// NR_JL only: epsilon of the pseudo-inverse velocity solver (default: 1e-5).
    pub nr_jl_vel_eps: f64,
    /// NR_JL only: SVD iterations of the pseudo-inverse velocity solver (default: 150).
    pub nr_jl_vel_max_iterations: u32,
    /// Bring the solution into the joint limits: revolute values are shifted by multiples of
    /// 2π when that lands them inside their limits, and a value still outside is an
    /// [`KinematicsError::OutsideLimits`](crate::KinematicsError::OutsideLimits) error (default: true). Continuous joints are returned
    /// as solved.
    pub enforce_limits: bool,
}

impl IkOptions {
    /// KDL's default parameters of `kind` (chainiksolverpos_lma.hpp, chainiksolverpos_nr_jl.hpp,
    /// chainiksolvervel_pinv.hpp), with `enforce_limits` on.
    pub fn kdl_default(kind: IkSolverKind) -> Self {
        match kind {
            IkSolverKind::Lma => IkOptions {
                max_iterations: 500,
                eps: 1e-5,
                lma_eps_joints: 1e-15,
                lma_weights: [1.0, 1.0, 1.0, 0.01, 0.01, 0.01],
                nr_jl_vel_eps: 1e-5,
                nr_jl_vel_max_iterations: 150,
                enforce_limits: true,
            },
            IkSolverKind::NrJl => IkOptions {
                max_iterations: 100,
                eps: 1e-6,
                lma_eps_joints: 1e-15,
                lma_weights: [1.0, 1.0, 1.0, 0.01, 0.01, 0.01],
                nr_jl_vel_eps: 1e-5,
                nr_jl_vel_max_iterations: 150,
                enforce_limits: true,
            },
        }
    }

    /// Whether two option sets configure the KDL solver of `kind` identically.
    pub(crate) fn same_solver(&self, other: &IkOptions, kind: IkSolverKind) -> bool {
        let common = self.max_iterations == other.max_iterations && self.eps == other.eps;
        common
            && match kind {
                IkSolverKind::Lma => {
                    self.lma_eps_joints == other.lma_eps_joints
                        && self.lma_weights == other.lma_weights
                }
                IkSolverKind::NrJl => {
                    self.nr_jl_vel_eps == other.nr_jl_vel_eps
                        && self.nr_jl_vel_max_iterations == other.nr_jl_vel_max_iterations
                }
            }
    }
}

/// Which solution [`Chain::ik_robust`](crate::Chain::ik_robust) returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum IkPick {
    /// The first verified solution (default).
    #[default]
    First,
    /// The verified solution closest to the seed (Euclidean in joint space) among all found
    /// before the attempt limit or the time budget runs out.
    ClosestToSeed,
}

/// Which solvers [`Chain::ik_robust`](crate::Chain::ik_robust) runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum IkStrategy {
    /// Both, concurrently in two threads (default), as TRAC-IK does: the optimisation solver
    /// on the calling thread, KDL on the chain's worker thread, woken once the optimisation
    /// solver's attempt from the seed has not settled the call. With [`IkPick::First`] the
    /// result depends on which solver finishes first, so it can differ between runs.
    #[default]
    Race,
    /// KDL's LMA (and optionally NR_JL) with random restarts, on the calling thread.
    Kdl,
    /// The optimisation solver (bounded Levenberg-Marquardt on a pure-Rust FK) with random
    /// restarts, on the calling thread.
    Optimisation,
}

/// Options of [`Chain::ik_robust`](crate::Chain::ik_robust).
#[derive(Debug, Clone, PartialEq)]
pub struct RobustIkOptions {
    /// Wall-clock budget of one call (default: 5 ms; `None`: attempts only). With a budget the
    /// result can depend on the machine's speed; tests use `None`.
    pub timeout: Option<Duration>,
    /// Maximum number of attempts, the first of each solver from the caller's seed and each
    /// later one from a random restart (default: 1000); racing solvers share the count.
    pub max_attempts: usize,
    /// Seed of the random restarts (default: 0): the same seed, the same sequence of restarts
    /// for each solver (the KDL solver draws from ChaCha stream 0, the optimisation solver from
    /// stream 1). Without a time budget a single solver is deterministic; in a race, which
    /// solver wins depends on thread timing.
    pub rng_seed: u64,
    /// Which solution to return (default: [`IkPick::First`]).
    pub pick: IkPick,
    /// Only the tip position matters, not its orientation (default: false). The KDL solver
    /// runs LMA only, with zero orientation weights; the optimisation solver drops the
    /// orientation rows of its error.
    pub position_only: bool,
    /// Accepted position error of a solution, in metres (default: 1e-5).
    pub position_tolerance: f64,
    /// Accepted orientation error of a solution, in radians (default: 1e-4).
    pub orientation_tolerance: f64,
    /// Iterations of one LMA attempt (default: 40). Short attempts and many restarts beat
    /// long attempts that sit in a local minimum. 0: no LMA attempts.
    pub lma_max_iterations: u32,
    /// Iterations of NR_JL when it repairs an LMA answer outside the limits, or of a whole
    /// attempt when `lma_max_iterations` is 0 (default: 0, no NR_JL: on the Panda a restart
    /// solves more targets in the budget than the repair does; figures in
    /// `kinematics/RESULTS.md`). Position-only targets never use NR_JL.
    pub nr_jl_max_iterations: u32,
    /// Which solvers run (default: [`IkStrategy::Race`]).
    pub strategy: IkStrategy,
    /// Iterations (accepted or rejected steps) of one run of the optimisation solver before it
    /// restarts (default: 100; a run stuck in a local minimum restarts earlier). 0: the
    /// optimisation solver makes no attempts.
    pub optimisation_max_iterations: u32,
}

impl Default for RobustIkOptions {
    fn default() -> Self {
        RobustIkOptions {
            timeout: Some(Duration::from_millis(5)),
            max_attempts: 1000,
            rng_seed: 0,
            pick: IkPick::First,
            position_only: false,
            position_tolerance: 1e-5,
            orientation_tolerance: 1e-4,
            lma_max_iterations: 40,
            nr_jl_max_iterations: 0,
            strategy: IkStrategy::Race,
            optimisation_max_iterations: 100,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_solver_ignores_the_other_solvers_fields() {
        let a = IkOptions::kdl_default(IkSolverKind::Lma);
        let mut b = a;
        b.nr_jl_vel_eps = 0.5;
        b.enforce_limits = false;
        assert!(a.same_solver(&b, IkSolverKind::Lma));
        assert!(!a.same_solver(&b, IkSolverKind::NrJl));
        b.lma_weights[5] = 1.0;
        assert!(!a.same_solver(&b, IkSolverKind::Lma));
    }
}
