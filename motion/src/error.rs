//! Errors of the motion crate.
use thiserror::Error;

/// A status code of the OMPL shim (see `ffi/ompl-sys/shim/ompl_shim.h`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ShimStatus {
    /// A null pointer, a wrong dimension or a non-finite value reached the shim.
    BadArgument,
    /// The planner name is not one the shim can construct.
    UnknownPlanner,
    /// The planner has no parameter of that name.
    UnknownParam,
    /// OMPL could not parse a parameter value.
    BadParamValue,
    /// A call came before what it needs (a planner, a start, a goal, a path).
    NotReady,
    /// An output buffer was too small.
    BufferTooSmall,
    /// OMPL (or the C++ standard library) threw a `std::exception`.
    Exception,
    /// Something that is not a `std::exception` was thrown.
    UnknownException,
    /// A status this version of the wrapper does not know.
    Unknown(i32),
}

impl ShimStatus {
    pub(crate) fn from_code(code: i32) -> Self {
        use ompl_sys::*;
        match code {
            OMPL_SHIM_BAD_ARGUMENT => Self::BadArgument,
            OMPL_SHIM_UNKNOWN_PLANNER => Self::UnknownPlanner,
            OMPL_SHIM_UNKNOWN_PARAM => Self::UnknownParam,
            OMPL_SHIM_BAD_PARAM_VALUE => Self::BadParamValue,
            OMPL_SHIM_NOT_READY => Self::NotReady,
            OMPL_SHIM_BUFFER_TOO_SMALL => Self::BufferTooSmall,
            OMPL_SHIM_EXCEPTION => Self::Exception,
            OMPL_SHIM_UNKNOWN_EXCEPTION => Self::UnknownException,
            other => Self::Unknown(other),
        }
    }
}

/// Everything that can go wrong configuring or running a planner. "No path" is not an error:
/// it is a [`crate::PlanOutcome`].
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MotionError {
    /// The planner name is not an OMPL geometric planner this build can construct.
    #[error("unknown planner '{name}'; valid planners: {}", known.join(", "))]
    UnknownPlanner {
        /// The name asked for.
        name: String,
        /// Every valid name.
        known: Vec<String>,
    },
    /// The planner exists in OMPL but needs more than a state space to be constructed.
    #[error("planner '{name}' is not available: it {reason}")]
    UnsupportedPlanner {
        /// The name asked for.
        name: String,
        /// Why it cannot be constructed here.
        reason: String,
    },
    /// The planner has no parameter of this name.
    #[error("planner '{planner}' has no parameter '{key}'; its parameters: {}", known.join(", "))]
    UnknownParam {
        /// The planner.
        planner: String,
        /// The key asked for.
        key: String,
        /// The planner's parameter names, from OMPL's ParamSet.
        known: Vec<String>,
    },
    /// OMPL cannot parse the value for this parameter.
    #[error(
        "planner '{planner}': bad value '{value}' for parameter '{key}' (OMPL suggests the range '{range_suggestion}')"
    )]
    BadParamValue {
        /// The planner.
        planner: String,
        /// The parameter.
        key: String,
        /// The value given.
        value: String,
        /// OMPL's range suggestion for the parameter.
        range_suggestion: String,
    },
    /// OMPL rejected a parameter value by throwing (for example a fraction out of range).
    #[error("planner '{planner}': OMPL rejected {key} = '{value}': {message}")]
    ParamRejected {
        /// The planner.
        planner: String,
        /// The parameter.
        key: String,
        /// The value given.
        value: String,
        /// OMPL's message.
        message: String,
    },
    /// A configuration value is out of its domain.
    #[error("invalid planner configuration: {0}")]
    InvalidConfig(String),
    /// A state or bound vector has the wrong length.
    #[error("{what} has {got} values, the space has {expected} dimensions")]
    DimensionMismatch {
        /// What was passed.
        what: &'static str,
        /// The space's dimension.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A state or bound contains NaN or an infinity.
    #[error("{what}: value {index} is not finite")]
    NonFinite {
        /// What was passed.
        what: &'static str,
        /// The offending index.
        index: usize,
    },
    /// A Rust callback (state validity, motion validity, goal distance) panicked during solve.
    /// The solve was aborted; the panic did not unwind into C++.
    #[error("the {callback} callback panicked: {message}")]
    CallbackPanicked {
        /// Which callback.
        callback: &'static str,
        /// The panic message.
        message: String,
    },
    /// The shim reported a failure (including every C++ exception OMPL threw).
    #[error("OMPL shim: {message} ({status:?})")]
    Ffi {
        /// The shim's status.
        status: ShimStatus,
        /// The message from OMPL or the shim.
        message: String,
    },
}
