//! Position inverse kinematics through KDL's solvers.

use std::f64::consts::TAU;

use nalgebra::Isometry3;

use crate::chain::Chain;
use crate::convert::{frame_from_isometry, ik_params};
use crate::error::KinematicsError;
use crate::ik_options::{IkOptions, IkSolverKind};
use crate::joint::JointType;

/// Slack within which a solved value just outside a limit is clamped onto it.
const LIMIT_SLACK: f64 = 1e-9;

/// Applies [`IkOptions::enforce_limits`] to a solution in place.
pub(crate) fn enforce_limits(chain: &Chain, q: &mut [f64]) -> Result<(), KinematicsError> {
    for (i, value) in q.iter_mut().enumerate() {
        let limit = &chain.limits()[i];
        let (lower, upper) = (limit.lower, limit.upper);
        if chain.joint_types()[i] == JointType::Revolute && (*value < lower || *value > upper) {
            // The representative of value modulo 2π in [lower, lower + 2π).
            let shifted = lower + (*value - lower).rem_euclid(TAU);
            if shifted <= upper + LIMIT_SLACK {
                *value = shifted;
            } else if shifted - TAU >= lower - LIMIT_SLACK {
                *value = shifted - TAU;
            }
        }
        if *value < lower && *value >= lower - LIMIT_SLACK {
            *value = lower;
        } else if *value > upper && *value <= upper + LIMIT_SLACK {
            *value = upper;
        }
        if !(lower..=upper).contains(value) {
            return Err(KinematicsError::OutsideLimits {
                joint: chain.joint_names()[i].clone(),
                value: *value,
                lower,
                upper,
            });
        }
    }
    Ok(())
}

impl Chain {
    /// Joint values that put the tip at `target` (in the base frame), starting from `seed`,
    /// with KDL's default parameters of `solver` (see [`IkOptions::kdl_default`]).
    pub fn ik(
        &self,
        target: &Isometry3<f64>,
        seed: &[f64],
        solver: IkSolverKind,
    ) -> Result<Vec<f64>, KinematicsError> {
        self.ik_with_options(target, seed, solver, &IkOptions::kdl_default(solver))
    }

    /// [`Chain::ik`] with explicit options.
    ///
    /// Failure to converge is a [`KinematicsError::Solver`] error with KDL's code and message;
    /// with [`IkOptions::enforce_limits`], a converged solution that cannot be brought into the
    /// joint limits is [`KinematicsError::OutsideLimits`]. Changing the options of a solver
    /// rebuilds it inside KDL (once; calls with the same options reuse it).
    pub fn ik_with_options(
        &self,
        target: &Isometry3<f64>,
        seed: &[f64],
        solver: IkSolverKind,
        options: &IkOptions,
    ) -> Result<Vec<f64>, KinematicsError> {
        self.check_joint_vector("seed", seed)?;
        check_pose("target", target)?;
        let frame = frame_from_isometry(target);
        let mut q = self.with_inner(|inner| {
            if !inner.configured[solver.index()].same_solver(options, solver) {
                inner.handle.ik_configure(solver, &ik_params(options))?;
                inner.configured[solver.index()] = *options;
            }
            inner.handle.ik(solver, &frame, seed, self.dof())
        })?;
        if options.enforce_limits {
            enforce_limits(self, &mut q)?;
        }
        Ok(q)
    }
}

/// Rejects a pose with a NaN or infinite component (translation x, y, z = indices 0..3, then
/// the quaternion's i, j, k, w = 3..7).
pub(crate) fn check_pose(
    argument: &'static str,
    pose: &Isometry3<f64>,
) -> Result<(), KinematicsError> {
    let values = pose
        .translation
        .vector
        .iter()
        .chain(pose.rotation.coords.iter());
    for (index, &value) in values.enumerate() {
        if !value.is_finite() {
            return Err(KinematicsError::NotFinite {
                argument,
                index,
                value,
            });
        }
    }
    Ok(())
}
