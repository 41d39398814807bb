//! Pure-Rust forward kinematics and Jacobian of a chain, computed from its segments.
//!
//! This is what the optimisation-based IK solver ([`crate::lm_ik`]) iterates on: it needs no
//! lock and no FFI call, so it runs beside the KDL solver in another thread, and it is cheaper
//! than a round trip through the shim. Its results match KDL's to 1e-12 on the shipped arm
//! models (the test `rust_fk_and_jacobian_match_kdl` in `fk.rs`).

use nalgebra::{Isometry3, Matrix6xX, Translation3, Unit, UnitQuaternion, Vector3};

use crate::joint::{ChainSegment, JointType};

/// One movable joint: the transform from the previous movable joint's child frame (or the
/// base) to this joint's frame, fixed segments in between folded in.
#[derive(Debug, Clone)]
struct MovableJoint {
    pre: Isometry3<f64>,
    axis: Unit<Vector3<f64>>,
    prismatic: bool,
}

/// The chain's kinematics as a product of isometries, and its joint limits.
#[derive(Debug, Clone)]
pub(crate) struct RustFk {
    joints: Vec<MovableJoint>,
    /// From the last movable joint's child frame to the tip.
    tail: Isometry3<f64>,
    /// Lower limit of each movable joint, in joint-vector order.
    lower: Vec<f64>,
    /// Upper limit of each movable joint, in joint-vector order.
    upper: Vec<f64>,
}

impl RustFk {
    /// Folds the segments (already validated by `Chain::from_segments`: finite origins,
    /// non-zero finite axes) into movable joints and a fixed tail.
    pub(crate) fn new(segments: &[ChainSegment]) -> Self {
        let mut joints = Vec::new();
        let (mut lower, mut upper) = (Vec::new(), Vec::new());
        let mut pending = Isometry3::identity();
        for s in segments {
            pending *= s.origin;
            if s.joint_type.is_movable() {
                joints.push(MovableJoint {
                    pre: pending,
                    axis: Unit::new_normalize(s.axis),
                    prismatic: s.joint_type == JointType::Prismatic,
                });
                lower.push(s.limit.lower);
                upper.push(s.limit.upper);
                pending = Isometry3::identity();
            }
        }
        RustFk {
            joints,
            tail: pending,
            lower,
            upper,
        }
    }

    /// Number of movable joints.
    pub(crate) fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Lower limits of the movable joints (`-inf` for continuous joints).
    pub(crate) fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper limits of the movable joints (`+inf` for continuous joints).
    pub(crate) fn upper(&self) -> &[f64] {
        &self.upper
    }

    fn motion(joint: &MovableJoint, value: f64) -> Isometry3<f64> {
        if joint.prismatic {
            Isometry3::from_parts(
                Translation3::from(joint.axis.into_inner() * value),
                UnitQuaternion::identity(),
            )
        } else {
            Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&joint.axis, value),
            )
        }
    }

    /// The tip pose at `q` (`q.len()` must be [`RustFk::dof`]).
    pub(crate) fn fk(&self, q: &[f64]) -> Isometry3<f64> {
        debug_assert_eq!(q.len(), self.joints.len());
        let mut t = Isometry3::identity();
        for (joint, &value) in self.joints.iter().zip(q) {
            t = t * joint.pre * Self::motion(joint, value);
        }
        t * self.tail
    }

    /// The tip pose at `q`, and the geometric Jacobian written into `jac` (6 × dof: vx vy vz
    /// wx wy wz, base frame, tip origin as reference point, like [`crate::Chain::jacobian`]).
    pub(crate) fn fk_jacobian(&self, q: &[f64], jac: &mut Matrix6xX<f64>) -> Isometry3<f64> {
        debug_assert_eq!(q.len(), self.joints.len());
        debug_assert_eq!(jac.ncols(), self.joints.len());
        let mut t = Isometry3::identity();
        for (i, (joint, &value)) in self.joints.iter().zip(q).enumerate() {
            t *= joint.pre;
            let axis = t.rotation * joint.axis.into_inner();
            let origin = t.translation.vector;
            let mut col = jac.column_mut(i);
            // Temporarily: the axis in rows 3..6 and its origin in rows 0..3.
            col.fixed_rows_mut::<3>(0).copy_from(&origin);
            col.fixed_rows_mut::<3>(3).copy_from(&axis);
            t *= Self::motion(joint, value);
        }
        let tip = t * self.tail;
        let p = tip.translation.vector;
        for (i, joint) in self.joints.iter().enumerate() {
            let mut col = jac.column_mut(i);
            let origin: Vector3<f64> = col.fixed_rows::<3>(0).into_owned();
            let axis: Vector3<f64> = col.fixed_rows::<3>(3).into_owned();
            if joint.prismatic {
                col.fixed_rows_mut::<3>(0).copy_from(&axis);
                col.fixed_rows_mut::<3>(3).fill(0.0);
            } else {
                col.fixed_rows_mut::<3>(0)
                    .copy_from(&axis.cross(&(p - origin)));
            }
        }
        tip
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joint::JointLimit;

    #[test]
    fn prismatic_columns_are_the_axis() {
        let limit = JointLimit {
            lower: -1.0,
            upper: 1.0,
            velocity: 1.0,
            effort: 1.0,
        };
        let segments = vec![ChainSegment {
            link: "slider".into(),
            joint: "lift".into(),
            joint_type: JointType::Prismatic,
            origin: Isometry3::translation(0.0, 0.0, 0.5),
            axis: Vector3::new(0.0, 0.0, 2.0),
            limit,
        }];
        let fk = RustFk::new(&segments);
        assert_eq!((fk.lower(), fk.upper()), (&[-1.0][..], &[1.0][..]));
        let mut jac = Matrix6xX::zeros(1);
        let tip = fk.fk_jacobian(&[0.25], &mut jac);
        assert!((tip.translation.z - 0.75).abs() < 1e-15);
        assert_eq!(jac.column(0).as_slice(), &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    }
}
