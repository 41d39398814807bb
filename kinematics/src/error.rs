//! Errors of the kinematics crate.

use std::fmt;
use std::path::PathBuf;

use crate::ik_options::IkSolverKind;

/// How many known names an [`KinematicsError::UnknownLink`] message lists before "and N more".
const LISTED_NAMES: usize = 8;

/// Everything that can go wrong when building a chain or running FK / Jacobian / IK.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// A URDF file could not be read or parsed.
    #[error("cannot load URDF file {}", path.display())]
    UrdfFile {
        /// The file that was read.
        path: PathBuf,
        /// What urdf-rs reported.
        source: urdf_rs::UrdfError,
    },
    /// A URDF string could not be parsed.
    #[error("cannot parse URDF")]
    Urdf(#[source] urdf_rs::UrdfError),
    /// The URDF is not a well-formed kinematic tree (e.g. a link with two parent joints).
    #[error("invalid robot model: {0}")]
    InvalidModel(String),
    /// A link name that the model does not have.
    #[error("unknown link '{name}' (known links: {})", NameList(known))]
    UnknownLink {
        /// The name asked for.
        name: String,
        /// Every link name of the model, in file order.
        known: Vec<String>,
    },
    /// `base` is not an ancestor of `tip`, so there is no serial chain from one to the other.
    #[error("no serial chain from '{base}' to '{tip}': '{base}' is not an ancestor of '{tip}'")]
    NotSerial {
        /// The requested base link.
        base: String,
        /// The requested tip link.
        tip: String,
    },
    /// A joint on the chain whose type KDL chains cannot represent here.
    #[error(
        "joint '{joint}' has unsupported type '{joint_type}' (supported: revolute, continuous, prismatic, fixed)"
    )]
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// Its URDF type (`floating`, `planar`, `spherical`).
        joint_type: String,
    },
    /// A mimic joint on the chain (not supported yet).
    #[error("joint '{joint}' mimics '{mimicked}': mimic joints are not supported")]
    MimicJoint {
        /// The mimicking joint.
        joint: String,
        /// The joint it follows.
        mimicked: String,
    },
    /// A joint whose description is unusable (zero axis, lower limit above upper, NUL in a name).
    #[error("joint '{joint}': {reason}")]
    InvalidJoint {
        /// The joint's name.
        joint: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A joint vector whose length is not the chain's number of joints.
    #[error("wrong joint-vector length: got {input} values, the chain has {required} joints")]
    JointCount {
        /// Length of the vector given.
        input: usize,
        /// Number of joints of the chain.
        required: usize,
    },
    /// A NaN or infinite input value.
    #[error("{argument}[{index}] is not finite ({value})")]
    NotFinite {
        /// Which argument (`q`, `seed`, `target`, ...).
        argument: &'static str,
        /// Index of the first offending value in that argument.
        index: usize,
        /// The value itself.
        value: f64,
    },
    /// An IK solution outside the joint limits that could not be wrapped into them.
    #[error(
        "IK solution violates the limits of joint '{joint}': {value} not in [{lower}, {upper}]"
    )]
    OutsideLimits {
        /// The joint's name.
        joint: String,
        /// The solved value.
        value: f64,
        /// Its lower limit.
        lower: f64,
        /// Its upper limit.
        upper: f64,
    },
    /// [`crate::Chain::ik_robust`] found no verified solution within its attempts and time.
    #[error("no IK solution found in {attempts} attempts")]
    NoIkSolution {
        /// Solver runs made.
        attempts: usize,
    },
    /// A reachability-map file could not be written or read, or its content is not a valid
    /// map (see [`MapFileError`] for what was wrong).
    #[error("reachability map file {}: {kind}", path.display())]
    MapFile {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        kind: MapFileError,
    },
    /// A reachability map used with a chain it was not built for
    /// ([`crate::ReachabilityMap::check_chain`]).
    #[error(
        "the reachability map is not of this chain: the map's {what} is {map}, the chain's {chain}"
    )]
    MapMismatch {
        /// What differs: "base link", "tip link", "joint count" or "reach bound".
        what: &'static str,
        /// The map's value.
        map: String,
        /// The chain's value.
        chain: String,
    },
    /// An option value that cannot be used (e.g. a voxel size of 0).
    #[error("invalid option {option}: {reason}")]
    InvalidOptions {
        /// The option's name (a field of the options struct).
        option: &'static str,
        /// Why it cannot be used.
        reason: String,
    },
    /// A KDL solver reported a failure.
    #[error("KDL solver failed ({code}): {message}")]
    Solver {
        /// The solver's status, decoded.
        code: SolverCode,
        /// KDL's own description (`strError`).
        message: String,
    },
    /// The shim rejected an argument or caught a C++ exception (or, with `status` 0, returned
    /// something inconsistent with what was asked for).
    #[error("KDL shim error {status}: {message}")]
    Ffi {
        /// The shim's status: `KDL_SHIM_BAD_ARGUMENT` (1001), `KDL_SHIM_EXCEPTION` (1002),
        /// `KDL_SHIM_UNKNOWN_EXCEPTION` (1003), or 0 for an inconsistent success.
        status: i32,
        /// The shim's message (for exceptions, the exception's text).
        message: String,
    },
}

/// What was wrong with a reachability-map file ([`KinematicsError::MapFile`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MapFileError {
    /// The file could not be created, written, opened or read.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The file does not start with the map format's magic bytes.
    #[error(
        "not a binary reachability map (starts with {found:02x?}, expected the magic bytes \"RELAYRCH\"{})",
        if found.first() == Some(&b'{') { "; a JSON map? read it with ReachabilityMap::load_json" } else { "" }
    )]
    BadMagic {
        /// The file's first bytes (at most 8).
        found: Vec<u8>,
    },
    /// The file's format version is not one this build reads.
    #[error("format version {found} is not supported (this build reads version {supported})")]
    UnsupportedVersion {
        /// The version in the file.
        found: u32,
        /// The version this build reads and writes.
        supported: u32,
    },
    /// The file ends inside a field.
    #[error("truncated: {what} needs {needed} bytes at offset {offset}, but the file has {len}")]
    Truncated {
        /// The field being read.
        what: &'static str,
        /// Its byte offset in the file.
        offset: usize,
        /// The bytes it needs.
        needed: usize,
        /// The file's length.
        len: usize,
    },
    /// The header's payload length disagrees with the file's length, or bytes follow the
    /// map's last record.
    #[error("length mismatch: {0}")]
    Length(String),
    /// The stored CRC-32 of the payload is not the computed one.
    #[error(
        "checksum mismatch: stored {stored:08x}, computed {computed:08x} (the file is corrupt)"
    )]
    Checksum {
        /// CRC-32 stored in the file.
        stored: u32,
        /// CRC-32 of the payload as read.
        computed: u32,
    },
    /// A field whose value is impossible (NaN, out of range, inconsistent with another field).
    #[error("invalid {what}: {reason}")]
    Invalid {
        /// The field (e.g. `voxel 812 manipulability`).
        what: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A JSON map that serde_json could not read or write.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
}

/// Status codes of KDL solvers (`KDL::SolverI` and the solver-specific codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SolverCode {
    /// `E_NO_CONVERGE` (-1).
    NoConverge,
    /// `E_UNDEFINED` (-2).
    Undefined,
    /// `E_NOT_UP_TO_DATE` (-3): solver out of sync with its chain.
    NotUpToDate,
    /// `E_SIZE_MISMATCH` (-4): input sizes do not match the chain.
    SizeMismatch,
    /// `E_MAX_ITERATIONS_EXCEEDED` (-5).
    MaxIterationsExceeded,
    /// `E_OUT_OF_RANGE` (-6): an index beyond the chain.
    OutOfRange,
    /// `E_NOT_IMPLEMENTED` (-7).
    NotImplemented,
    /// `E_SVD_FAILED` (-8).
    SvdFailed,
    /// LMA's `E_GRADIENT_JOINTS_TOO_SMALL` (-100): stuck at a local minimum.
    GradientJointsTooSmall,
    /// LMA's `E_INCREMENT_JOINTS_TOO_SMALL` (-101): joint steps vanished before convergence.
    IncrementJointsTooSmall,
    /// NR_JL's `E_IKSOLVERVEL_FAILED` (-100): its velocity IK failed.
    IkSolverVelFailed,
    /// NR_JL's `E_FKSOLVERPOS_FAILED` (-101): its FK failed.
    FkSolverPosFailed,
    /// Any other code.
    Unknown(i32),
}

impl SolverCode {
    /// Decodes a negative KDL status. Codes -100 and -101 mean different things per solver, so
    /// the IK solver that produced them is needed to decode them (`None`: FK or Jacobian).
    pub fn from_raw(code: i32, solver: Option<IkSolverKind>) -> Self {
        match (code, solver) {
            (-1, _) => Self::NoConverge,
            (-2, _) => Self::Undefined,
            (-3, _) => Self::NotUpToDate,
            (-4, _) => Self::SizeMismatch,
            (-5, _) => Self::MaxIterationsExceeded,
            (-6, _) => Self::OutOfRange,
            (-7, _) => Self::NotImplemented,
            (-8, _) => Self::SvdFailed,
            (-100, Some(IkSolverKind::Lma)) => Self::GradientJointsTooSmall,
            (-101, Some(IkSolverKind::Lma)) => Self::IncrementJointsTooSmall,
            (-100, Some(IkSolverKind::NrJl)) => Self::IkSolverVelFailed,
            (-101, Some(IkSolverKind::NrJl)) => Self::FkSolverPosFailed,
            (other, _) => Self::Unknown(other),
        }
    }

    /// The raw KDL status code.
    pub fn raw(self) -> i32 {
        match self {
            Self::NoConverge => -1,
            Self::Undefined => -2,
            Self::NotUpToDate => -3,
            Self::SizeMismatch => -4,
            Self::MaxIterationsExceeded => -5,
            Self::OutOfRange => -6,
            Self::NotImplemented => -7,
            Self::SvdFailed => -8,
            Self::GradientJointsTooSmall | Self::IkSolverVelFailed => -100,
            Self::IncrementJointsTooSmall | Self::FkSolverPosFailed => -101,
            Self::Unknown(code) => code,
        }
    }
}

impl fmt::Display for SolverCode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unknown(code) => write!(f, "unknown code {code}"),
            other => write!(f, "{other:?}, code {}", other.raw()),
        }
    }
}

/// Displays the first few names of a list, then how many more there are.
struct NameList<'a>(&'a [String]);

impl fmt::Display for NameList<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("none");
        }
        for (i, name) in self.0.iter().take(LISTED_NAMES).enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(name)?;
        }
        if self.0.len() > LISTED_NAMES {
            write!(f, " and {} more", self.0.len() - LISTED_NAMES)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solver_codes_round_trip() {
        for raw in [-1, -2, -3, -4, -5, -6, -7, -8] {
            assert_eq!(SolverCode::from_raw(raw, None).raw(), raw);
            assert!(!matches!(
                SolverCode::from_raw(raw, None),
                SolverCode::Unknown(_)
            ));
        }
        for kind in [IkSolverKind::Lma, IkSolverKind::NrJl] {
            for raw in [-100, -101] {
                let code = SolverCode::from_raw(raw, Some(kind));
                assert!(
                    !matches!(code, SolverCode::Unknown(_)),
                    "{raw} for {kind:?}"
                );
                assert_eq!(code.raw(), raw);
            }
        }
        assert_eq!(SolverCode::from_raw(-100, None), SolverCode::Unknown(-100));
        assert_eq!(SolverCode::from_raw(-42, None), SolverCode::Unknown(-42));
        assert_eq!(
            SolverCode::from_raw(-100, Some(IkSolverKind::Lma)),
            SolverCode::GradientJointsTooSmall
        );
        assert_eq!(
            SolverCode::from_raw(-101, Some(IkSolverKind::NrJl)),
            SolverCode::FkSolverPosFailed
        );
    }

    #[test]
    fn unknown_link_lists_a_few_names() {
        let known: Vec<String> = (0..12).map(|i| format!("l{i}")).collect();
        let e = KinematicsError::UnknownLink {
            name: "nope".into(),
            known,
        };
        assert_eq!(
            e.to_string(),
            "unknown link 'nope' (known links: l0, l1, l2, l3, l4, l5, l6, l7 and 4 more)"
        );
    }
}
