//! The final check of every returned meet point, independent of how it was found: FK of both
//! arms, the relation within tolerance, joint limits, support, keep-out boxes, manipulability
//! and the caller's clearance.

use nalgebra::{Isometry3, Point3};

use crate::guess::Candidate;
use crate::objective::manipulability;
use crate::options::MeetpointOptions;
use crate::problem::{HandoverProblem, HandoverState};

/// A verified handover pose.
#[derive(Debug, Clone, PartialEq)]
pub struct MeetPoint {
    /// The object's pose in the world.
    pub object: Isometry3<f64>,
    /// The giver's joint vector (chain order, base to tip).
    pub q_giver: Vec<f64>,
    /// The taker's joint vector (chain order, base to tip).
    pub q_taker: Vec<f64>,
    /// The giver's tool pose in the world (FK).
    pub tool_giver: Isometry3<f64>,
    /// The taker's tool pose in the world (FK).
    pub tool_taker: Isometry3<f64>,
    /// Distance between the taker's tool and where the relation puts it, in metres.
    pub residual_m: f64,
    /// Angle between the taker's tool and the orientation the relation requires, in radians.
    pub residual_rad: f64,
    /// Yoshikawa manipulability of the giver's and the taker's tool Jacobian.
    pub manipulability: [f64; 2],
    /// The clearance check's value (`∞` without one, or for a boolean check that passed).
    pub clearance: f64,
    /// The refinement's cost at this pose (lower is better): the weighted distance from the
    /// candidate point it was refined from, joint-limit proximity and loss of manipulability
    /// ([`Weights`](crate::Weights)).
    pub cost: f64,
    /// The candidate point it was refined from.
    pub candidate: Candidate,
}

impl MeetPoint {
    /// The object's position.
    pub fn position(&self) -> Point3<f64> {
        Point3::from(self.object.translation.vector)
    }
}

/// Why a joint-vector pair is not a meet point.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Rejection {
    Kinematics,
    OutsideLimits,
    Relation,
    BelowSupport,
    InKeepOut,
    NearSingular,
    Collision(Option<String>),
    /// Verified, but within the minimum separation of a meet point already found.
    Duplicate,
}

/// Checks `x = [q_giver; q_taker]`; `Ok` carries everything but the cost and candidate.
pub(crate) fn verify(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    x: &[f64],
    candidate: Candidate,
) -> Result<MeetPoint, Rejection> {
    let n1 = problem.giver.dof();
    if x.len() != n1 + problem.taker.dof() {
        return Err(Rejection::Kinematics);
    }
    let (q1, q2) = x.split_at(n1);
    if !(problem.giver.within_limits(q1) && problem.taker.within_limits(q2)) {
        return Err(Rejection::OutsideLimits);
    }
    let (Ok((_, j1)), Ok((_, j2))) = (
        problem.giver.tool_jacobian(q1),
        problem.taker.tool_jacobian(q2),
    ) else {
        return Err(Rejection::Kinematics);
    };
    // FK once more through `forward` alone (the Jacobian path is not trusted for the pose).
    let (Ok(f1), Ok(f2)) = (problem.giver.tool_pose(q1), problem.taker.tool_pose(q2)) else {
        return Err(Rejection::Kinematics);
    };
    let object = problem.relation.object_from_giver(&f1);
    let required = object * problem.relation.taker_grasp;
    let residual_m = (f2.translation.vector - required.translation.vector).norm();
    let residual_rad = f2.rotation.angle_to(&required.rotation);
    if !(residual_m <= options.position_tolerance && residual_rad <= options.orientation_tolerance)
    {
        return Err(Rejection::Relation);
    }
    let p = Point3::from(object.translation.vector);
    if problem.support.is_some_and(|s| !s.allows(&p)) {
        return Err(Rejection::BelowSupport);
    }
    if problem.in_keep_out(&p) {
        return Err(Rejection::InKeepOut);
    }
    let manipulability = [manipulability(&j1), manipulability(&j2)];
    if manipulability
        .iter()
        .any(|&m| m.is_nan() || m < options.min_manipulability)
    {
        return Err(Rejection::NearSingular);
    }
    let clearance = match problem.clearance {
        None => f64::INFINITY,
        Some(check) => {
            let state = HandoverState {
                q_giver: q1,
                q_taker: q2,
                object: &object,
            };
            let c = check.clearance(&state);
            if c.is_nan() || c < options.margin {
                return Err(Rejection::Collision(check.blocking_body(&state)));
            }
            c
        }
    };
    Ok(MeetPoint {
        object,
        q_giver: q1.to_vec(),
        q_taker: q2.to_vec(),
        tool_giver: f1,
        tool_taker: f2,
        residual_m,
        residual_rad,
        manipulability,
        clearance,
        cost: f64::INFINITY,
        candidate,
    })
}
