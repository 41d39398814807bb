//! The handover relation: where the two tools are relative to the object, and so relative to
//! each other.
//!
//! Tool frame convention: z is the approach axis (out of the gripper, towards the object), y the
//! closing direction of the fingers. A grasp is the tool pose in the object's frame, so with the
//! object at pose `X` the giver's tool is at `X · giver_grasp` and the taker's at
//! `X · taker_grasp`.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::error::MeetpointError;

/// The two grasps of one handover.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relation {
    /// The giver's tool pose in the object's frame.
    pub giver_grasp: Isometry3<f64>,
    /// The taker's tool pose in the object's frame.
    pub taker_grasp: Isometry3<f64>,
}

impl Relation {
    /// A relation from two grasps of the object (e.g. the scenario's `grasps`).
    pub fn from_grasps(
        giver_grasp: Isometry3<f64>,
        taker_grasp: Isometry3<f64>,
    ) -> Result<Relation, MeetpointError> {
        check_pose("giver grasp", &giver_grasp)?;
        check_pose("taker grasp", &taker_grasp)?;
        Ok(Relation {
            giver_grasp,
            taker_grasp,
        })
    }

    /// The default relation for an object with one grasp: the giver holds it with `grasp`;
    /// the taker's tool faces the giver's, `gap` metres further along the giver's approach
    /// axis, turned by π about the giver's x axis (so its approach axis points back at the
    /// giver) and then by π about its own approach axis. Overall the taker's frame is the
    /// giver's rotated by π about y: x and z reversed, the closing direction y shared.
    pub fn facing(grasp: Isometry3<f64>, gap: f64) -> Result<Relation, MeetpointError> {
        Self::facing_with_roll(grasp, gap, PI)
    }

    /// [`Relation::facing`] with another turn `roll` about the taker's approach axis.
    pub fn facing_with_roll(
        grasp: Isometry3<f64>,
        gap: f64,
        roll: f64,
    ) -> Result<Relation, MeetpointError> {
        check_pose("grasp", &grasp)?;
        if !gap.is_finite() || !roll.is_finite() {
            return Err(MeetpointError::NotFinite {
                what: "gap or roll",
            });
        }
        if gap < 0.0 {
            return Err(MeetpointError::Invalid {
                what: "gap",
                reason: format!("{gap} is negative"),
            });
        }
        Ok(Relation {
            giver_grasp: grasp,
            taker_grasp: grasp * facing_offset(gap, roll),
        })
    }

    /// The taker's tool pose in the giver's tool frame: `giver_grasp⁻¹ · taker_grasp`.
    pub fn taker_in_giver(&self) -> Isometry3<f64> {
        self.giver_grasp.inverse() * self.taker_grasp
    }

    /// The object's pose when the giver's tool is at `giver_tool`.
    pub fn object_from_giver(&self, giver_tool: &Isometry3<f64>) -> Isometry3<f64> {
        giver_tool * self.giver_grasp.inverse()
    }
}

/// The taker's tool in the giver's tool frame for [`Relation::facing_with_roll`].
pub(crate) fn facing_offset(gap: f64, roll: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.0, 0.0, gap),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), roll),
    )
}

pub(crate) fn check_pose(what: &'static str, pose: &Isometry3<f64>) -> Result<(), MeetpointError> {
    let finite = pose.translation.vector.iter().all(|v| v.is_finite())
        && pose.rotation.coords.iter().all(|v| v.is_finite());
    if finite {
        Ok(())
    } else {
        Err(MeetpointError::NotFinite { what })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn facing_relation_reverses_x_and_z_and_keeps_y() {
        let r = Relation::facing(Isometry3::identity(), 0.1).unwrap();
        let t = r.taker_in_giver();
        let m = t.rotation.to_rotation_matrix();
        assert!((m * Vector3::z() + Vector3::z()).norm() < 1e-12);
        assert!((m * Vector3::x() + Vector3::x()).norm() < 1e-12);
        assert!((m * Vector3::y() - Vector3::y()).norm() < 1e-12);
        assert!((t.translation.vector - Vector3::new(0.0, 0.0, 0.1)).norm() < 1e-12);
        // Symmetric: the giver seen from the taker is the same offset.
        assert!((t.inverse() * t).translation.vector.norm() < 1e-12);
        assert!((t.inverse().translation.vector - t.translation.vector).norm() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(Relation::facing(Isometry3::identity(), -0.1).is_err());
        assert!(Relation::facing(Isometry3::identity(), f64::NAN).is_err());
        let nan = Isometry3::translation(f64::NAN, 0.0, 0.0);
        assert!(matches!(
            Relation::from_grasps(nan, Isometry3::identity()),
            Err(MeetpointError::NotFinite { .. })
        ));
    }
}
