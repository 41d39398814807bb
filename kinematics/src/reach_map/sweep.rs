//! The row sweep of [`ReachabilityMap::build`](super::ReachabilityMap::build): voxels of one
//! row (along x) in order, each orientation's IK warm-started from its solution in the
//! previous voxel, after a position check that skips voxels no position-only run can reach.

use std::sync::atomic::AtomicBool;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::{ReachabilityOptions, Voxel, Witness, mix};
use crate::chain::Chain;
use crate::error::KinematicsError;
use crate::ik_options::{IkStrategy, RobustIkOptions};
use crate::lm_ik::{self, LmParams, Scratch};
use crate::race::Halt;

/// Never raised: the sweep's LM runs have no deadline and no competitor.
static NEVER: AtomicBool = AtomicBool::new(false);

/// Iterations of one position-check run (it runs to convergence or a local minimum, and
/// position-only problems converge in a few dozen steps from anywhere).
const POSITION_ITERATIONS: u32 = 200;

/// The optimisation solver's orientation runs give up when the error has not halved in this
/// many iterations (`ik_robust` waits 10): most runs of a map's build fail (orientations out
/// of reach), and 6 spends about a third fewer iterations on them for the same reachable
/// voxels and solved orientations as the per-voxel build (`kinematics/RESULTS.md`). The
/// position check keeps 10: a voxel it gives up on too early could be skipped.
const ORIENTATION_STALL_WINDOW: u32 = 6;

/// What the position check found at a voxel centre.
enum Position {
    Solved(Vec<f64>),
    /// Every run ended in a local minimum farther than the margin: skip the voxel.
    Unreachable,
    /// Neither: the orientations are tried without a position seed.
    Unknown,
}

/// One worker's state along one row.
pub(super) struct Sweep<'a> {
    chain: &'a Chain,
    rotations: &'a [UnitQuaternion<f64>],
    seed_q: &'a [f64],
    options: &'a ReachabilityOptions,
    /// The IK options the solutions are verified with (and the KDL attempts run with).
    ik: RobustIkOptions,
    full: LmParams,
    position_only: LmParams,
    /// Each orientation's solution in the previous voxel of the row (all `None` after a voxel
    /// that was not tried or had none).
    prev: Vec<Option<Vec<f64>>>,
    ws: Scratch,
}

impl<'a> Sweep<'a> {
    pub(super) fn new(
        chain: &'a Chain,
        rotations: &'a [UnitQuaternion<f64>],
        seed_q: &'a [f64],
        options: &'a ReachabilityOptions,
    ) -> Self {
        let ik = RobustIkOptions {
            timeout: None,
            max_attempts: 1,
            strategy: options.ik_strategy,
            ..RobustIkOptions::default()
        };
        let full = LmParams {
            max_iterations: ik.optimisation_max_iterations,
            position_only: false,
            position_eps: ik.position_tolerance * 0.1,
            orientation_eps: ik.orientation_tolerance * 0.1,
            give_up_when_slow: true,
            stall_window: ORIENTATION_STALL_WINDOW,
        };
        let position_only = LmParams {
            max_iterations: POSITION_ITERATIONS,
            position_only: true,
            stall_window: lm_ik::STALL_WINDOW,
            ..full
        };
        Sweep {
            chain,
            rotations,
            seed_q,
            options,
            ik,
            full,
            position_only,
            prev: vec![None; rotations.len()],
            ws: Scratch::new(chain.dof()),
        }
    }

    /// A gap in the row: no warm starts for the next voxel.
    pub(super) fn forget(&mut self) {
        self.prev.iter_mut().for_each(|p| *p = None);
    }

    fn halt() -> Halt<'static> {
        Halt {
            flag: &NEVER,
            deadline: None,
        }
    }

    /// One IK attempt at `target` from `start` with the configured solver; `Some` only for a
    /// solution within the limits that KDL's FK confirms.
    fn attempt(
        &mut self,
        target: &Isometry3<f64>,
        start: &[f64],
    ) -> Result<Option<Vec<f64>>, KinematicsError> {
        match self.options.ik_strategy {
            IkStrategy::Kdl | IkStrategy::Race => {
                match self.chain.ik_robust(target, start, &self.ik) {
                    Ok(q) => Ok(Some(q)),
                    Err(KinematicsError::NoIkSolution { .. }) => Ok(None),
                    Err(other) => Err(other),
                }
            }
            IkStrategy::Optimisation => {
                let solved = lm_ik::solve(
                    self.chain.rust_fk(),
                    target,
                    start,
                    &self.full,
                    Self::halt(),
                    &mut self.ws,
                );
                match solved {
                    Some(q)
                        if self.chain.verify_rust_fk(target, &q, &self.ik)
                            && self.chain.verify(target, &q, &self.ik)? =>
                    {
                        Ok(Some(q))
                    }
                    _ => Ok(None),
                }
            }
        }
    }

    /// The position check at `centre` (see [`ReachabilityOptions::position_check`]).
    fn position(&mut self, centre: &Point3<f64>, voxel_seed: u64) -> Position {
        let target = Isometry3::from_parts(
            Translation3::from(centre.coords),
            UnitQuaternion::identity(),
        );
        let margin = 0.5 * self.options.voxel_size;
        let mut rng = ChaCha8Rng::seed_from_u64(voxel_seed);
        rng.set_stream(1);
        let warm = self.prev.iter().flatten().next().cloned();
        for run in 0..self.options.position_attempts {
            let start = match (run, &warm) {
                (0, Some(q)) => q.clone(),
                (0, None) | (1, Some(_)) => self.seed_q.to_vec(),
                _ => self.chain.random_joint_vector(&mut rng),
            };
            if let Some(q) = lm_ik::solve(
                self.chain.rust_fk(),
                &target,
                &start,
                &self.position_only,
                Self::halt(),
                &mut self.ws,
            ) {
                return Position::Solved(q);
            }
            // Any run's final error bounds the centre's distance to the workspace from above
            // only; one that ended near the centre is evidence enough not to skip.
            if self.ws.outcome.1 <= margin {
                return Position::Unknown;
            }
        }
        Position::Unreachable
    }

    /// The voxel `index` with centre `centre`, and whether the position check skipped it.
    ///
    /// Each orientation gets [`ReachabilityOptions::ik_attempts`] attempts: first from its
    /// solution in the previous voxel (with `warm_start`), from the last solution found in
    /// this voxel, and from the position check's solution, as far as they exist (the
    /// joint-space origin clamped into the limits when none does); the rest from seeded
    /// random joint vectors. Then the second pass of the per-voxel build: each orientation
    /// still unsolved gets one attempt from each of the
    /// [`ReachabilityOptions::neighbour_seeds`] nearest solved orientations.
    pub(super) fn voxel(
        &mut self,
        centre: &Point3<f64>,
        index: usize,
    ) -> Result<(Voxel, bool), KinematicsError> {
        let options = self.options;
        let voxel_seed = mix(options.rng_seed ^ mix(index as u64));
        let position = if options.position_check {
            match self.position(centre, voxel_seed) {
                Position::Unreachable => {
                    self.forget();
                    return Ok((Voxel::default(), true));
                }
                Position::Solved(q) => Some(q),
                Position::Unknown => None,
            }
        } else {
            None
        };
        let n = self.rotations.len();
        let prev = std::mem::take(&mut self.prev);
        let mut solutions: Vec<Option<Vec<f64>>> = vec![None; n];
        let mut last: Option<Vec<f64>> = None;
        for (k, slot) in solutions.iter_mut().enumerate() {
            let target =
                Isometry3::from_parts(Translation3::from(centre.coords), self.rotations[k]);
            let warm = if options.warm_start {
                prev.get(k).and_then(Option::as_ref)
            } else {
                None
            };
            let mut seeds: Vec<&[f64]> = [warm, last.as_ref(), position.as_ref()]
                .into_iter()
                .flatten()
                .map(Vec::as_slice)
                .collect();
            if seeds.is_empty() {
                seeds.push(self.seed_q);
            }
            let mut rng = ChaCha8Rng::seed_from_u64(mix(voxel_seed ^ k as u64));
            let mut found = None;
            for a in 0..options.ik_attempts {
                let random;
                let start = match seeds.get(a) {
                    Some(s) => *s,
                    None => {
                        random = self.chain.random_joint_vector(&mut rng);
                        &random
                    }
                };
                if let Some(q) = self.attempt(&target, start)? {
                    found = Some(q);
                    break;
                }
            }
            if let Some(q) = found {
                last = Some(q.clone());
                *slot = Some(q);
            }
        }
        if options.neighbour_seeds > 0 && solutions.iter().any(Option::is_some) {
            for k in 0..n {
                if solutions[k].is_some() {
                    continue;
                }
                let target =
                    Isometry3::from_parts(Translation3::from(centre.coords), self.rotations[k]);
                let mut solved: Vec<(f64, usize)> = (0..n)
                    .filter(|&j| solutions[j].is_some())
                    .map(|j| (self.rotations[k].angle_to(&self.rotations[j]), j))
                    .collect();
                solved.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                for &(_, j) in solved.iter().take(options.neighbour_seeds) {
                    let from = solutions[j].clone().unwrap_or_default();
                    if let Some(q) = self.attempt(&target, &from)? {
                        solutions[k] = Some(q);
                        break;
                    }
                }
            }
        }
        let mut voxel = Voxel::default();
        for (k, q) in solutions.iter().enumerate() {
            let Some(q) = q else { continue };
            voxel.reachable_orientations += 1;
            let m = self.chain.manipulability(q)?;
            if voxel.witness.is_none() || m > voxel.manipulability {
                voxel.manipulability = m;
                voxel.witness = Some(Witness {
                    orientation: k,
                    q: q.clone(),
                });
            }
        }
        if options.warm_start {
            self.prev = solutions;
        } else {
            self.prev = vec![None; n];
        }
        Ok((voxel, false))
    }
}
