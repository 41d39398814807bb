//! Forward kinematics and the Jacobian.

use nalgebra::{Dyn, Isometry3, Matrix6xX, U6};

use crate::chain::Chain;
use crate::convert::isometry_from_frame;
use crate::error::KinematicsError;

impl Chain {
    /// The tip's pose in the base frame at joint values `q` (length [`Chain::dof`]).
    pub fn fk(&self, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError> {
        self.check_joint_vector("q", q)?;
        let frame = self.with_inner(|inner| inner.handle.fk(q, -1))?;
        Ok(isometry_from_frame(&frame))
    }

    /// The pose in the base frame of every segment's end link at joint values `q`, one per
    /// segment in [`Chain::segments`] order (fixed segments included); the last one is the tip.
    pub fn fk_all(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>, KinematicsError> {
        self.check_joint_vector("q", q)?;
        let n = self.segments().len();
        let frames = self.with_inner(|inner| inner.handle.fk_all(q, n))?;
        Ok(frames.iter().map(isometry_from_frame).collect())
    }

    /// The pose in the base frame of link `link` (the base or any link of the chain).
    pub fn fk_link(&self, q: &[f64], link: &str) -> Result<Isometry3<f64>, KinematicsError> {
        self.check_joint_vector("q", q)?;
        if link == self.base() {
            return Ok(Isometry3::identity());
        }
        let Some(index) = self.link_names().position(|l| l == link) else {
            let mut known = vec![self.base().to_owned()];
            known.extend(self.link_names().map(str::to_owned));
            return Err(KinematicsError::UnknownLink {
                name: link.to_owned(),
                known,
            });
        };
        // KDL counts segments: the first `index + 1` segments end at this link.
        let segment_nr = i32::try_from(index + 1).map_err(|_| {
            KinematicsError::InvalidModel(format!("link '{link}' is beyond KDL's segment range"))
        })?;
        let frame = self.with_inner(|inner| inner.handle.fk(q, segment_nr))?;
        Ok(isometry_from_frame(&frame))
    }

    /// The geometric Jacobian of the tip at `q`: 6 rows — linear velocity (vx, vy, vz) then
    /// angular velocity (wx, wy, wz) — and one column per joint, expressed in the base frame
    /// with the tip origin as reference point (KDL's convention).
    pub fn jacobian(&self, q: &[f64]) -> Result<Matrix6xX<f64>, KinematicsError> {
        self.check_joint_vector("q", q)?;
        let dof = self.dof();
        let data = self.with_inner(|inner| inner.handle.jacobian(q, dof))?;
        Ok(Matrix6xX::from_column_slice_generic(U6, Dyn(dof), &data))
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Matrix6xX;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use crate::rust_fk::RustFk;
    use crate::test_arms::arms;

    /// The pure-Rust FK and Jacobian that the optimisation IK iterates on agree with KDL's.
    #[test]
    fn rust_fk_and_jacobian_match_kdl() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for chain in arms() {
            let rust = RustFk::new(chain.segments());
            assert_eq!(rust.dof(), chain.dof());
            let mut jac = Matrix6xX::zeros(chain.dof());
            for _ in 0..50 {
                let q = chain.random_joint_vector(&mut rng);
                let kdl = chain.fk(&q).unwrap();
                let ours = rust.fk(&q);
                let with_jac = rust.fk_jacobian(&q, &mut jac);
                for pose in [ours, with_jac] {
                    assert!((pose.translation.vector - kdl.translation.vector).norm() < 1e-12);
                    assert!(pose.rotation.angle_to(&kdl.rotation) < 1e-9);
                }
                let kdl_jac = chain.jacobian(&q).unwrap();
                assert!((&jac - kdl_jac).amax() < 1e-12, "{}", chain.tip());
            }
        }
    }
}
