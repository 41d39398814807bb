//! Errors of the meetpoint crate. "No feasible meet point" is not an error: it is an
//! [`Outcome`](crate::Outcome) with no meet points and an [`Explanation`](crate::Explanation).

use kinematics::KinematicsError;

/// Why the analytic guess has no lens: the two reach spheres do not cut each other.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GuessError {
    /// The spheres are apart (or just touch): `distance >= reach_sum`.
    #[error(
        "the reach spheres do not overlap: centres {distance:.4} m apart, reaches sum to {reach_sum:.4} m"
    )]
    Disjoint {
        /// Distance between the centres, in metres.
        distance: f64,
        /// Sum of the two reach radii, in metres.
        reach_sum: f64,
    },
    /// One sphere lies inside the other (`distance <= |r1 - r2|`), so there is no
    /// intersection circle; the shared workspace is the smaller ball.
    #[error(
        "one reach sphere lies inside the other: centres {distance:.4} m apart, radii differ by {radius_difference:.4} m"
    )]
    Nested {
        /// Distance between the centres, in metres.
        distance: f64,
        /// `|r1 - r2|`, in metres.
        radius_difference: f64,
    },
    /// A centre or a radius is NaN or infinite, or a radius is not positive.
    #[error("invalid reach sphere: {what}")]
    InvalidSphere {
        /// What is wrong.
        what: &'static str,
    },
}

/// Everything that can go wrong when setting up or solving a meet-point problem.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeetpointError {
    /// A NaN or infinite value in the input.
    #[error("{what} is not finite")]
    NotFinite {
        /// Which input.
        what: &'static str,
    },
    /// An input value outside its domain (e.g. a negative gap, zero seeds).
    #[error("invalid {what}: {reason}")]
    Invalid {
        /// Which input or option.
        what: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The analytic guess failed.
    #[error(transparent)]
    Guess(#[from] GuessError),
    /// FK, Jacobian or IK of an arm failed for a reason other than "no solution".
    #[error("kinematics of the {arm}")]
    Kinematics {
        /// `"giver"` or `"taker"`.
        arm: &'static str,
        /// What the kinematics reported.
        #[source]
        source: KinematicsError,
    },
}
