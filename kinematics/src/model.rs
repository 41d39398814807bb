//! The [`Kinematics`] trait: what crates such as `meetpoint` need from an arm, so that they can
//! be tested with a pure-Rust model or a mock instead of KDL.

use nalgebra::{Isometry3, Matrix6xX};

use crate::chain::Chain;
use crate::error::KinematicsError;
use crate::ik_options::{IkSolverKind, IkStrategy, RobustIkOptions};
use crate::joint::JointLimit;

/// Forward and inverse kinematics of one serial arm. Poses are the tip in the arm's base
/// frame; joint vectors have [`Kinematics::dof`] values.
///
/// The method names differ from [`Chain`]'s inherent ones (`forward` vs `fk`) so that calls
/// on a `Chain` are never ambiguous.
pub trait Kinematics {
    /// Number of joint values.
    fn dof(&self) -> usize;

    /// Limits of each joint, in joint-vector order.
    fn joint_limits(&self) -> &[JointLimit];

    /// The tip pose at `q`.
    fn forward(&self, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError>;

    /// The 6 x dof geometric Jacobian at `q` (rows vx vy vz wx wy wz, base frame, tip origin).
    fn jacobian_at(&self, q: &[f64]) -> Result<Matrix6xX<f64>, KinematicsError>;

    /// The tip pose and the Jacobian at `q` in one call (the default calls
    /// [`Kinematics::forward`] and [`Kinematics::jacobian_at`]; [`Chain`] uses its pure-Rust
    /// copy of the kinematics, which matches KDL's to 1e-12, without a lock or FFI call).
    fn forward_with_jacobian(
        &self,
        q: &[f64],
    ) -> Result<(Isometry3<f64>, Matrix6xX<f64>), KinematicsError> {
        Ok((self.forward(q)?, self.jacobian_at(q)?))
    }

    /// Joint values within the limits that reach `target`, starting from `seed`.
    fn inverse(&self, target: &Isometry3<f64>, seed: &[f64]) -> Result<Vec<f64>, KinematicsError>;

    /// Like [`Kinematics::inverse`], but with up to `attempts` deterministic restarts drawn
    /// from `rng_seed` (the same arguments, the same answer; no wall-clock budget). The
    /// default makes the one attempt of [`Kinematics::inverse`]; [`Chain`] runs
    /// [`Chain::ik_robust`] with the optimisation solver.
    fn inverse_restarts(
        &self,
        target: &Isometry3<f64>,
        seed: &[f64],
        attempts: usize,
        rng_seed: u64,
    ) -> Result<Vec<f64>, KinematicsError> {
        let _ = (attempts, rng_seed);
        self.inverse(target, seed)
    }
}

/// KDL-backed kinematics; `inverse` runs LMA and, if that fails, NR_JL from the same seed.
impl Kinematics for Chain {
    fn dof(&self) -> usize {
        Chain::dof(self)
    }

    fn joint_limits(&self) -> &[JointLimit] {
        self.limits()
    }

    fn forward(&self, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError> {
        self.fk(q)
    }

    fn jacobian_at(&self, q: &[f64]) -> Result<Matrix6xX<f64>, KinematicsError> {
        self.jacobian(q)
    }

    fn forward_with_jacobian(
        &self,
        q: &[f64],
    ) -> Result<(Isometry3<f64>, Matrix6xX<f64>), KinematicsError> {
        self.check_joint_vector("q", q)?;
        let mut jac = Matrix6xX::zeros(Chain::dof(self));
        let tip = self.rust_fk().fk_jacobian(q, &mut jac);
        Ok((tip, jac))
    }

    fn inverse(&self, target: &Isometry3<f64>, seed: &[f64]) -> Result<Vec<f64>, KinematicsError> {
        match self.ik(target, seed, IkSolverKind::Lma) {
            Ok(q) => Ok(q),
            Err(KinematicsError::Solver { .. } | KinematicsError::OutsideLimits { .. }) => {
                self.ik(target, seed, IkSolverKind::NrJl)
            }
            Err(other) => Err(other),
        }
    }

    fn inverse_restarts(
        &self,
        target: &Isometry3<f64>,
        seed: &[f64],
        attempts: usize,
        rng_seed: u64,
    ) -> Result<Vec<f64>, KinematicsError> {
        let options = RobustIkOptions {
            timeout: None,
            max_attempts: attempts.max(1),
            rng_seed,
            strategy: IkStrategy::Optimisation,
            ..RobustIkOptions::default()
        };
        self.ik_robust(target, seed, &options)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joint::{ChainSegment, JointType};
    use nalgebra::Vector3;

    fn one_joint() -> Chain {
        let limit = JointLimit {
            lower: -1.0,
            upper: 1.0,
            velocity: 1.0,
            effort: 1.0,
        };
        let segments = vec![
            ChainSegment {
                link: "l1".into(),
                joint: "j1".into(),
                joint_type: JointType::Revolute,
                origin: Isometry3::identity(),
                axis: Vector3::z(),
                limit,
            },
            ChainSegment {
                link: "tip".into(),
                joint: "fixed".into(),
                joint_type: JointType::Fixed,
                origin: Isometry3::translation(1.0, 0.0, 0.0),
                axis: Vector3::zeros(),
                limit,
            },
        ];
        Chain::from_segments("base", "tip", segments).unwrap()
    }

    /// Generic code sees the same answers as the inherent methods.
    fn tip_x<K: Kinematics + ?Sized>(k: &K, q: &[f64]) -> f64 {
        k.forward(q).unwrap().translation.x
    }

    #[test]
    fn chain_implements_the_trait() {
        let c = one_joint();
        let k: &dyn Kinematics = &c;
        assert_eq!(k.dof(), 1);
        assert_eq!(k.joint_limits()[0].upper, 1.0);
        assert_eq!(tip_x(k, &[0.0]), 1.0);
        assert_eq!(k.jacobian_at(&[0.2]).unwrap(), c.jacobian(&[0.2]).unwrap());
        let (pose, jac) = k.forward_with_jacobian(&[0.2]).unwrap();
        assert!(
            (pose.translation.vector - c.fk(&[0.2]).unwrap().translation.vector).norm() < 1e-12
        );
        assert!((jac - c.jacobian(&[0.2]).unwrap()).amax() < 1e-12);
        assert!(k.forward_with_jacobian(&[f64::NAN]).is_err());
        assert!(k.forward_with_jacobian(&[0.0, 0.0]).is_err());
        let target = c.fk(&[0.5]).unwrap();
        let q = k.inverse(&target, &[0.0]).unwrap();
        assert!((q[0] - 0.5).abs() < 1e-4, "{q:?}");
        let again = k.inverse_restarts(&target, &[0.0], 10, 3).unwrap();
        assert!((again[0] - 0.5).abs() < 1e-4, "{again:?}");
        assert_eq!(again, k.inverse_restarts(&target, &[0.0], 10, 3).unwrap());
        let far = Isometry3::translation(5.0, 0.0, 0.0);
        assert!(matches!(
            k.inverse_restarts(&far, &[0.0], 5, 0).unwrap_err(),
            KinematicsError::NoIkSolution { .. }
        ));
    }

    #[test]
    fn inverse_reports_failure_of_both_solvers() {
        let c = one_joint();
        let far = Isometry3::translation(5.0, 0.0, 0.0);
        assert!(matches!(
            c.inverse(&far, &[0.0]).unwrap_err(),
            KinematicsError::Solver { .. }
        ));
    }
}
