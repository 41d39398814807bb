//! Options of the meet-point search.

use crate::error::MeetpointError;

/// How a seed (both arms' IK at a candidate) becomes a meet point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SolverKind {
    /// One constrained problem over both arms' joints solved with SLSQP (the `slsqp` crate,
    /// Kraft's algorithm as in SciPy and NLopt) (default).
    #[default]
    Slsqp,
    /// No optimisation: the IK seeds themselves, verified (for cross-checks and baselines).
    IkOnly,
}

/// Weights of the cost terms (all dimensionless multipliers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Squared distance of the object from the candidate point, per m² (default: 1).
    pub guess: f64,
    /// Joint-limit proximity: mean squared normalised offset from the middle of each
    /// joint's range, per arm (default: 0.1).
    pub limits: f64,
    /// Loss of manipulability: `−ln(w)` of each arm's Yoshikawa measure (default: 0.5). With
    /// these defaults the refined poses' smaller manipulability is 1.5–2.3 times the sampling
    /// baseline's on random table-top pairs (`RESULTS.md`).
    pub manipulability: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            guess: 1.0,
            limits: 0.1,
            manipulability: 0.5,
        }
    }
}

/// Options of [`solve`](crate::solve) and [`k_best`](crate::k_best).
#[derive(Debug, Clone, PartialEq)]
pub struct MeetpointOptions {
    /// Seed of every random choice (default: 0): the same seed, the same meet points.
    pub seed: u64,
    /// The refinement (default: [`SolverKind::Slsqp`]).
    pub solver: SolverKind,
    /// Cost weights (default: [`Weights::default`]).
    pub weights: Weights,
    /// IK seeds found per candidate point (default: 1); they are refined lowest cost first.
    pub seeds_per_candidate: usize,
    /// Seeds refined per candidate point, lowest cost first, the best verified result kept
    /// (default: 1). A seed whose refinement and the seed itself all fail verification does
    /// not count, so the next seed is refined then.
    pub refined_seeds: usize,
    /// Giver approach directions tried per candidate for the IK seeds (default: 12): when both
    /// arms have an [`ApproachPrior`](crate::ApproachPrior) ([`Arm::new`](crate::Arm::new)),
    /// the best-scored of four times as many directions over the whole sphere; otherwise the
    /// ones nearest the line from the giver's reach centre to the taker's, starting along it.
    pub directions: usize,
    /// Roll angles about the approach axis per direction (default: 4).
    pub rolls: usize,
    /// IK restarts per arm and orientation (default: 8).
    pub ik_attempts: usize,
    /// Maximum SLSQP function evaluations per seed (default: 4). The best iterate that meets
    /// the constraints is kept, and the last iterate too when it costs less: a run cut short
    /// has lowered the cost (raised the manipulability) long before its iterates are back on
    /// the relation, and the taker's IK at the pose the relation requires (from the iterate's
    /// joints) puts them there before the verification. About 20 µs per evaluation on the
    /// benchmark's 13–14 joints; 60 evaluations converge fully (`RESULTS.md`).
    pub max_evaluations: usize,
    /// Accepted position error of the relation in a returned meet point, in metres
    /// (default: 1e-4).
    pub position_tolerance: f64,
    /// Accepted orientation error of the relation, in radians (default: 1e-3).
    pub orientation_tolerance: f64,
    /// Required clearance from the world (through the problem's clearance check), in metres
    /// (default: 0.0).
    pub margin: f64,
    /// Smallest allowed manipulability of each arm at a meet point (default: 1e-4): nearer a
    /// singularity counts as infeasible.
    pub min_manipulability: f64,
    /// Smallest distance between the object positions of two returned meet points, in metres
    /// (default: 0.05).
    pub min_separation: f64,
    /// Analytic candidates on the intersection circle (default: 4).
    pub circle_points: usize,
    /// Where those lie between the circle's centre (0) and the circle (1) (default: 0.5; on
    /// the circle itself both arms are fully stretched).
    pub circle_fraction: f64,
    /// Points sampled in the shared workspace for alternatives (default: 300).
    pub samples: usize,
    /// Candidates refined at most (analytic and sampled together) (default: 40).
    pub max_candidates: usize,
}

impl Default for MeetpointOptions {
    fn default() -> Self {
        MeetpointOptions {
            seed: 0,
            solver: SolverKind::Slsqp,
            weights: Weights::default(),
            seeds_per_candidate: 1,
            refined_seeds: 1,
            directions: 12,
            rolls: 4,
            ik_attempts: 8,
            max_evaluations: 4,
            position_tolerance: 1e-4,
            orientation_tolerance: 1e-3,
            margin: 0.0,
            min_manipulability: 1e-4,
            min_separation: 0.05,
            circle_points: 4,
            circle_fraction: 0.5,
            samples: 300,
            max_candidates: 40,
        }
    }
}

impl MeetpointOptions {
    pub(crate) fn check(&self) -> Result<(), MeetpointError> {
        let finite = [
            self.weights.guess,
            self.weights.limits,
            self.weights.manipulability,
            self.position_tolerance,
            self.orientation_tolerance,
            self.margin,
            self.min_manipulability,
            self.min_separation,
            self.circle_fraction,
        ];
        if !finite.iter().all(|v| v.is_finite()) {
            return Err(MeetpointError::NotFinite { what: "options" });
        }
        let positive = |what, v: f64| {
            if v > 0.0 {
                Ok(())
            } else {
                Err(MeetpointError::Invalid {
                    what,
                    reason: format!("{v} is not > 0"),
                })
            }
        };
        positive("position_tolerance", self.position_tolerance)?;
        positive("orientation_tolerance", self.orientation_tolerance)?;
        for (what, n) in [
            ("seeds_per_candidate", self.seeds_per_candidate),
            ("refined_seeds", self.refined_seeds),
            ("directions", self.directions),
            ("rolls", self.rolls),
            ("ik_attempts", self.ik_attempts),
            ("max_candidates", self.max_candidates),
        ] {
            if n == 0 {
                return Err(MeetpointError::Invalid {
                    what,
                    reason: "must be at least 1".into(),
                });
            }
        }
        if self.weights.guess < 0.0
            || self.weights.limits < 0.0
            || self.weights.manipulability < 0.0
        {
            return Err(MeetpointError::Invalid {
                what: "weights",
                reason: "weights must be >= 0".into(),
            });
        }
        if !(0.0..=1.0).contains(&self.circle_fraction) {
            return Err(MeetpointError::Invalid {
                what: "circle_fraction",
                reason: format!("{} is not in [0, 1]", self.circle_fraction),
            });
        }
        Ok(())
    }
}
