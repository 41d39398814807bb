//! The [`Kinematics`] trait: what crates such as `meetpoint` need from an arm, so that they can
//! be tested with a pure-Rust model or a mock instead of KDL.

use nalgebra::{Isometry3, Matrix6xX};

use crate::chain::Chain;
use crate::error::KinematicsError;
use crate::ik_options::IkSolverKind;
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

    /// Joint values within the limits that reach `target`, starting from `seed`.
    fn inverse(&self, target: &Isometry3<f64>, seed: &[f64]) -> Result<Vec<f64>, KinematicsError>;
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

    fn inverse(&self, target: &Isometry3<f64>, seed: &[f64]) -> Result<Vec<f64>, KinematicsError> {
        match self.ik(target, seed, IkSolverKind::Lma) {
            Ok(q) => Ok(q),
            Err(KinematicsError::Solver { .. } | KinematicsError::OutsideLimits { .. }) => {
                self.ik(target, seed, IkSolverKind::NrJl)
            }
            Err(other) => Err(other),
        }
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
        let target = c.fk(&[0.5]).unwrap();
        let q = k.inverse(&target, &[0.0]).unwrap();
        assert!((q[0] - 0.5).abs() < 1e-4, "{q:?}");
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
