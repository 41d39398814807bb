//! Joints and segments of a serial chain, described as URDF does: the plain data that the
//! chain, its pure-Rust FK, the IK solvers and the measures all share (a leaf module: it imports
//! nothing from the crate).

use nalgebra::{Isometry3, Vector3};

/// The type of a joint of a chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointType {
    /// Rotation about the axis within `[lower, upper]`.
    Revolute,
    /// Rotation about the axis without limits (limits are ±∞).
    Continuous,
    /// Translation along the axis within `[lower, upper]`.
    Prismatic,
    /// No motion; contributes a segment but no joint.
    Fixed,
}

impl JointType {
    /// Whether the joint moves (has a joint value).
    pub fn is_movable(self) -> bool {
        self != JointType::Fixed
    }
}

/// Limits of one movable joint, as in URDF `<limit>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Lowest position (rad or m); `-inf` for continuous joints.
    pub lower: f64,
    /// Highest position (rad or m); `+inf` for continuous joints.
    pub upper: f64,
    /// Maximum speed (rad/s or m/s), 0 when the URDF gives none.
    pub velocity: f64,
    /// Maximum effort (N·m or N), 0 when the URDF gives none.
    pub effort: f64,
}

impl JointLimit {
    /// Whether `value` lies within `[lower, upper]`.
    pub fn contains(&self, value: f64) -> bool {
        (self.lower..=self.upper).contains(&value)
    }
}

/// One segment of a serial chain: a joint and the link it carries, described as URDF does.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainSegment {
    /// Name of the link at the segment's end (the URDF child link).
    pub link: String,
    /// Name of the joint.
    pub joint: String,
    /// Type of the joint.
    pub joint_type: JointType,
    /// The joint frame in the parent link's frame (URDF `<origin>`); at joint value 0 it is
    /// also the child link's frame.
    pub origin: Isometry3<f64>,
    /// The joint axis in the joint frame (URDF `<axis>`); unused for fixed joints.
    pub axis: Vector3<f64>,
    /// Limits of a movable joint (unused for fixed joints).
    pub limit: JointLimit,
}
