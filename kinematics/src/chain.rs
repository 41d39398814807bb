//! Serial kinematic chains: built from URDF (or from segments), owning the KDL chain.

use std::collections::HashMap;
use std::ffi::CString;
use std::path::Path;
use std::sync::{Mutex, OnceLock, PoisonError};

use crate::convert::{frame_from_isometry, isometry_from_urdf_pose, vector_from_urdf};
use crate::error::KinematicsError;
use crate::ffi::{ChainHandle, SegmentDesc, ShimJoint};
use crate::ik_options::{IkOptions, IkSolverKind};
use crate::joint::{ChainSegment, JointLimit, JointType};
use crate::race::KdlWorker;
use crate::rust_fk::RustFk;

/// State behind the chain's lock: the KDL chain and its solvers, plus the parameters each IK
/// solver was last built with.
#[derive(Debug)]
pub(crate) struct Inner {
    pub(crate) handle: ChainHandle,
    pub(crate) configured: [IkOptions; 2],
}

/// A serial kinematic chain from a base link to a tip link, backed by a `KDL::Chain`.
///
/// FK, Jacobian and IK take `&self`. KDL's solvers keep scratch state (and `KDL::Joint` caches
/// its last pose), so the KDL objects sit behind a [`Mutex`]: calls on one `Chain` from several
/// threads are serialised, which makes `Chain` `Send + Sync` soundly. For parallel work give
/// each thread its own copy ([`Chain::try_clone`]). The chain also keeps a pure-Rust copy of its
/// kinematics (lock-free, used by the optimisation IK solver) and, once racing IK has been
/// used ([`crate::IkStrategy::Race`]), one worker thread with its own KDL copy, which ends when
/// the chain is dropped.
#[derive(Debug)]
pub struct Chain {
    base: String,
    tip: String,
    segments: Vec<ChainSegment>,
    joint_names: Vec<String>,
    joint_types: Vec<JointType>,
    limits: Vec<JointLimit>,
    /// Pure-Rust FK/Jacobian of the same segments (for the optimisation-based IK).
    rust_fk: RustFk,
    /// The KDL side of racing IK, started on first use (`None`: it could not be started).
    kdl_worker: OnceLock<Option<KdlWorker>>,
    inner: Mutex<Inner>,
}

impl Chain {
    /// Loads a URDF file and builds the chain from link `base` to link `tip`.
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        base: &str,
        tip: &str,
    ) -> Result<Chain, KinematicsError> {
        let path = path.as_ref();
        let robot = urdf_rs::read_file(path).map_err(|source| KinematicsError::UrdfFile {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_urdf_robot(&robot, base, tip)
    }

    /// Parses URDF XML and builds the chain from link `base` to link `tip`.
    pub fn from_urdf_str(xml: &str, base: &str, tip: &str) -> Result<Chain, KinematicsError> {
        let robot = urdf_rs::read_from_string(xml).map_err(KinematicsError::Urdf)?;
        Self::from_urdf_robot(&robot, base, tip)
    }

    /// Builds the chain from link `base` to link `tip` of a parsed URDF model.
    pub fn from_urdf_robot(
        robot: &urdf_rs::Robot,
        base: &str,
        tip: &str,
    ) -> Result<Chain, KinematicsError> {
        let segments = segments_from_urdf(robot, base, tip)?;
        Self::from_segments(base, tip, segments)
    }

    /// Builds a chain from its segments, base first (the URDF-free constructor). `tip` must be
    /// the last segment's link (or `base` for an empty chain).
    pub fn from_segments(
        base: &str,
        tip: &str,
        segments: Vec<ChainSegment>,
    ) -> Result<Chain, KinematicsError> {
        let expected_tip = segments.last().map_or(base, |s| s.link.as_str());
        if expected_tip != tip {
            return Err(KinematicsError::InvalidModel(format!(
                "the chain from '{base}' ends at link '{expected_tip}', not at '{tip}'"
            )));
        }
        let mut descs = Vec::with_capacity(segments.len());
        let mut joint_names = Vec::new();
        let mut joint_types = Vec::new();
        let mut limits = Vec::new();
        for s in &segments {
            descs.push(segment_desc(s)?);
            if s.joint_type.is_movable() {
                joint_names.push(s.joint.clone());
                joint_types.push(s.joint_type);
                limits.push(s.limit);
            }
        }
        let handle = ChainHandle::new(&descs)?;
        let (kdl_joints, kdl_segments) = handle.counts()?;
        if kdl_joints != joint_names.len() || kdl_segments != segments.len() {
            return Err(KinematicsError::Ffi {
                status: 0,
                message: format!(
                    "KDL built {kdl_joints} joints / {kdl_segments} segments, expected {} / {}",
                    joint_names.len(),
                    segments.len()
                ),
            });
        }
        for (i, s) in segments.iter().enumerate() {
            // One byte more than expected, so that a longer name cannot pass as equal.
            let kdl_name = handle.segment_name(i, s.link.len() + 1)?;
            if kdl_name != s.link {
                return Err(KinematicsError::Ffi {
                    status: 0,
                    message: format!("KDL segment {i} is '{kdl_name}', expected '{}'", s.link),
                });
            }
        }
        Ok(Chain {
            base: base.to_owned(),
            tip: tip.to_owned(),
            rust_fk: RustFk::new(&segments),
            kdl_worker: OnceLock::new(),
            segments,
            joint_names,
            joint_types,
            limits,
            inner: Mutex::new(Inner {
                handle,
                configured: [
                    IkOptions::kdl_default(IkSolverKind::Lma),
                    IkOptions::kdl_default(IkSolverKind::NrJl),
                ],
            }),
        })
    }

    /// A new, independent chain with the same segments (its own KDL objects), e.g. one per
    /// thread. IK options configured on `self` are not copied.
    pub fn try_clone(&self) -> Result<Chain, KinematicsError> {
        Self::from_segments(&self.base, &self.tip, self.segments.clone())
    }

    /// Number of movable joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Names of the movable joints, base to tip: the order of every joint vector.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Types of the movable joints, in joint-vector order.
    pub fn joint_types(&self) -> &[JointType] {
        &self.joint_types
    }

    /// Limits of the movable joints, in joint-vector order. Continuous joints have
    /// `lower = -inf`, `upper = +inf`.
    pub fn limits(&self) -> &[JointLimit] {
        &self.limits
    }

    /// Every segment, base to tip, including fixed ones: the order of [`Chain::fk_all`].
    pub fn segments(&self) -> &[ChainSegment] {
        &self.segments
    }

    /// The link at the end of each segment, in [`Chain::fk_all`] order.
    pub fn link_names(&self) -> impl ExactSizeIterator<Item = &str> {
        self.segments.iter().map(|s| s.link.as_str())
    }

    /// The base link (the frame every pose is expressed in).
    pub fn base(&self) -> &str {
        &self.base
    }

    /// The tip link.
    pub fn tip(&self) -> &str {
        &self.tip
    }

    /// Whether every value of `q` lies within its joint's limits (false on a length mismatch).
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.dof() && q.iter().zip(&self.limits).all(|(v, l)| l.contains(*v))
    }

    /// Checks that a joint vector has the chain's length and only finite values.
    pub(crate) fn check_joint_vector(
        &self,
        argument: &'static str,
        q: &[f64],
    ) -> Result<(), KinematicsError> {
        if q.len() != self.dof() {
            return Err(KinematicsError::JointCount {
                input: q.len(),
                required: self.dof(),
            });
        }
        if let Some((index, &value)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(KinematicsError::NotFinite {
                argument,
                index,
                value,
            });
        }
        Ok(())
    }

    /// The pure-Rust kinematics of the chain (no lock, no FFI).
    pub(crate) fn rust_fk(&self) -> &RustFk {
        &self.rust_fk
    }

    /// The racing IK's KDL worker slot.
    pub(crate) fn kdl_worker(&self) -> &OnceLock<Option<KdlWorker>> {
        &self.kdl_worker
    }

    /// Runs `f` with exclusive access to the KDL objects.
    pub(crate) fn with_inner<T>(&self, f: impl FnOnce(&mut Inner) -> T) -> T {
        // A panic while the lock was held cannot leave the KDL objects half-updated (every shim
        // call is complete when it returns), so a poisoned lock is still usable.
        let mut guard = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        f(&mut guard)
    }
}

fn segment_desc(s: &ChainSegment) -> Result<SegmentDesc, KinematicsError> {
    let c_name = |name: &str| {
        CString::new(name).map_err(|_| KinematicsError::InvalidJoint {
            joint: s.joint.clone(),
            reason: format!("name '{}' contains a NUL byte", name.escape_debug()),
        })
    };
    let invalid = |reason: String| KinematicsError::InvalidJoint {
        joint: s.joint.clone(),
        reason,
    };
    let joint = match s.joint_type {
        JointType::Fixed => ShimJoint::Fixed,
        JointType::Revolute | JointType::Continuous => ShimJoint::Revolute,
        JointType::Prismatic => ShimJoint::Prismatic,
    };
    if s.joint_type.is_movable() {
        if !s.axis.iter().all(|v| v.is_finite()) || s.axis.norm() < 1e-12 {
            return Err(invalid(format!(
                "axis {:?} is zero or not finite",
                s.axis.as_slice()
            )));
        }
        let l = &s.limit;
        if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
            return Err(invalid(format!(
                "lower limit {} is not <= upper limit {}",
                l.lower, l.upper
            )));
        }
    }
    let origin_ok = s.origin.translation.vector.iter().all(|v| v.is_finite())
        && s.origin.rotation.coords.iter().all(|v| v.is_finite());
    if !origin_ok {
        return Err(invalid("origin is not finite".into()));
    }
    let axis = s.axis.normalize();
    Ok(SegmentDesc {
        segment_name: c_name(&s.link)?,
        joint_name: c_name(&s.joint)?,
        joint,
        origin: frame_from_isometry(&s.origin),
        axis: [axis.x, axis.y, axis.z],
        lower: s.limit.lower,
        upper: s.limit.upper,
    })
}

/// The segments from `base` to `tip` of a URDF model, base first.
fn segments_from_urdf(
    robot: &urdf_rs::Robot,
    base: &str,
    tip: &str,
) -> Result<Vec<ChainSegment>, KinematicsError> {
    let known = || robot.links.iter().map(|l| l.name.clone()).collect();
    for name in [base, tip] {
        if !robot.links.iter().any(|l| l.name == name) {
            return Err(KinematicsError::UnknownLink {
                name: name.to_owned(),
                known: known(),
            });
        }
    }
    // child link -> the joint that carries it
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    for joint in &robot.joints {
        if let Some(other) = parent_joint.insert(joint.child.link.as_str(), joint) {
            return Err(KinematicsError::InvalidModel(format!(
                "link '{}' is the child of two joints, '{}' and '{}'",
                joint.child.link, other.name, joint.name
            )));
        }
    }
    let mut path = Vec::new();
    let mut link = tip;
    while link != base {
        let Some(joint) = parent_joint.get(link) else {
            // Reached the root without meeting `base`.
            return Err(KinematicsError::NotSerial {
                base: base.to_owned(),
                tip: tip.to_owned(),
            });
        };
        if path.len() > robot.joints.len() {
            return Err(KinematicsError::InvalidModel(format!(
                "the joints above link '{tip}' form a cycle"
            )));
        }
        path.push(*joint);
        link = joint.parent.link.as_str();
    }
    path.reverse();
    path.into_iter().map(segment_from_urdf).collect()
}

fn segment_from_urdf(joint: &urdf_rs::Joint) -> Result<ChainSegment, KinematicsError> {
    use urdf_rs::JointType as U;
    if let Some(mimic) = &joint.mimic {
        return Err(KinematicsError::MimicJoint {
            joint: joint.name.clone(),
            mimicked: mimic.joint.clone(),
        });
    }
    let joint_type = match joint.joint_type {
        U::Revolute => JointType::Revolute,
        U::Continuous => JointType::Continuous,
        U::Prismatic => JointType::Prismatic,
        U::Fixed => JointType::Fixed,
        U::Floating | U::Planar | U::Spherical => {
            let name = match joint.joint_type {
                U::Floating => "floating",
                U::Planar => "planar",
                _ => "spherical",
            };
            return Err(KinematicsError::UnsupportedJoint {
                joint: joint.name.clone(),
                joint_type: name.to_owned(),
            });
        }
    };
    let l = &joint.limit;
    let limit = match joint_type {
        JointType::Continuous => JointLimit {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: l.velocity,
            effort: l.effort,
        },
        JointType::Revolute | JointType::Prismatic => {
            // urdf-rs fills a missing <limit> with zeros; URDF requires one for these types.
            if l.lower == 0.0 && l.upper == 0.0 && l.velocity == 0.0 && l.effort == 0.0 {
                return Err(KinematicsError::InvalidJoint {
                    joint: joint.name.clone(),
                    reason: "a revolute or prismatic joint needs a <limit>".into(),
                });
            }
            JointLimit {
                lower: l.lower,
                upper: l.upper,
                velocity: l.velocity,
                effort: l.effort,
            }
        }
        JointType::Fixed => JointLimit {
            lower: 0.0,
            upper: 0.0,
            velocity: 0.0,
            effort: 0.0,
        },
    };
    Ok(ChainSegment {
        link: joint.child.link.clone(),
        joint: joint.name.clone(),
        joint_type,
        origin: isometry_from_urdf_pose(&joint.origin),
        axis: vector_from_urdf(&joint.axis.xyz),
        limit,
    })
}
