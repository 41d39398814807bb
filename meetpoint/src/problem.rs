//! A handover problem: two arms, the relation between their tools, and the constraints on
//! where the handover may happen.

use std::fmt;

use nalgebra::{Isometry3, Point3, Vector3};

use crate::arm::Arm;
use crate::error::MeetpointError;
use crate::guess::Support;
use crate::relation::Relation;

/// The state a clearance check looks at: both arms' joint vectors and the object's pose.
#[derive(Debug, Clone, Copy)]
pub struct HandoverState<'s> {
    /// The giver's joint vector (chain order).
    pub q_giver: &'s [f64],
    /// The taker's joint vector (chain order).
    pub q_taker: &'s [f64],
    /// The object's pose in the world.
    pub object: &'s Isometry3<f64>,
}

/// The caller's view of the world (e.g. the root crate's motion scene): how far both arms and
/// the held object are from everything else. Implemented for closures
/// `Fn(&HandoverState) -> f64`; wrap a boolean check in [`CollisionCheck`].
pub trait Clearance {
    /// Signed clearance in metres: the smallest distance between the arms (and the object)
    /// and the world, negative when in contact; `f64::INFINITY` when nothing is near. A NaN
    /// counts as not clear.
    fn clearance(&self, state: &HandoverState<'_>) -> f64;

    /// Whether [`Clearance::clearance`] is smooth enough to be a constraint of the
    /// optimiser, with gradients by forward differences (default: true). A `false` check is
    /// applied to the refined meet points only.
    fn is_smooth(&self) -> bool {
        true
    }

    /// The body that blocks `state`, for the explanation when nothing is found (default:
    /// none known).
    fn blocking_body(&self, state: &HandoverState<'_>) -> Option<String> {
        let _ = state;
        None
    }
}

impl<F: Fn(&HandoverState<'_>) -> f64> Clearance for F {
    fn clearance(&self, state: &HandoverState<'_>) -> f64 {
        self(state)
    }
}

/// A boolean collision check as a [`Clearance`]: `true` (collision-free) is `+∞`, `false` is
/// `−∞`; not smooth, so it filters the refined meet points only.
#[derive(Debug, Clone, Copy)]
pub struct CollisionCheck<F>(pub F);

impl<F: Fn(&HandoverState<'_>) -> bool> Clearance for CollisionCheck<F> {
    fn clearance(&self, state: &HandoverState<'_>) -> f64 {
        if (self.0)(state) {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        }
    }

    fn is_smooth(&self) -> bool {
        false
    }
}

/// An axis-aligned box in the world frame (e.g. another arm's work area) that the object must
/// stay out of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Minimum corner.
    pub min: Point3<f64>,
    /// Maximum corner.
    pub max: Point3<f64>,
}

impl Aabb {
    /// A box from its corners (any order per axis).
    pub fn new(a: Point3<f64>, b: Point3<f64>) -> Aabb {
        Aabb {
            min: a.inf(&b),
            max: a.sup(&b),
        }
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        (0..3).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }

    /// Signed distance of `p` from the box (positive outside, negative inside) and its
    /// gradient with respect to `p`.
    pub fn signed_distance(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let closest = Point3::from(Vector3::from_fn(|i, _| {
            p[i].clamp(self.min[i], self.max[i])
        }));
        let out = p - closest;
        let d = out.norm();
        if d > 0.0 {
            return (d, out / d);
        }
        // Inside: the nearest face.
        let mut best = (f64::INFINITY, Vector3::zeros());
        for i in 0..3 {
            let lo = p[i] - self.min[i];
            let hi = self.max[i] - p[i];
            if lo < best.0 {
                best = (lo, -Vector3::ith(i, 1.0));
            }
            if hi < best.0 {
                best = (hi, Vector3::ith(i, 1.0));
            }
        }
        (-best.0, best.1)
    }
}

/// Everything that defines one handover: who gives, who takes, how they hold the object, and
/// where the handover may happen. `Send + Sync` (the kinematics and the clearance check are
/// `Sync`), so problems can be solved in parallel.
#[derive(Clone)]
pub struct HandoverProblem<'a> {
    /// The arm that holds the object first.
    pub giver: Arm<'a>,
    /// The arm that takes it.
    pub taker: Arm<'a>,
    /// Both tools relative to the object.
    pub relation: Relation,
    /// A support surface the object must stay above.
    pub support: Option<Support>,
    /// Boxes the object must stay out of.
    pub keep_out: Vec<Aabb>,
    /// The world's clearance (none: every state is clear).
    pub clearance: Option<&'a (dyn Clearance + Sync)>,
    /// A first guess to use instead of the analytic one.
    pub guess: Option<Point3<f64>>,
}

impl fmt::Debug for HandoverProblem<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("HandoverProblem")
            .field("giver", &self.giver)
            .field("taker", &self.taker)
            .field("relation", &self.relation)
            .field("support", &self.support)
            .field("keep_out", &self.keep_out)
            .field("clearance", &self.clearance.is_some())
            .field("guess", &self.guess)
            .finish()
    }
}

impl<'a> HandoverProblem<'a> {
    /// A problem without support, keep-out boxes or clearance check.
    pub fn new(giver: Arm<'a>, taker: Arm<'a>, relation: Relation) -> HandoverProblem<'a> {
        HandoverProblem {
            giver,
            taker,
            relation,
            support: None,
            keep_out: Vec::new(),
            clearance: None,
            guess: None,
        }
    }

    /// With a support surface.
    pub fn with_support(mut self, support: Support) -> Self {
        self.support = Some(support);
        self
    }

    /// With one more keep-out box.
    pub fn with_keep_out(mut self, aabb: Aabb) -> Self {
        self.keep_out.push(aabb);
        self
    }

    /// With a clearance check.
    pub fn with_clearance(mut self, clearance: &'a (dyn Clearance + Sync)) -> Self {
        self.clearance = Some(clearance);
        self
    }

    /// With a given first guess (the object's position, world frame).
    pub fn with_guess(mut self, guess: Point3<f64>) -> Self {
        self.guess = Some(guess);
        self
    }

    pub(crate) fn check(&self) -> Result<(), MeetpointError> {
        const _: () = {
            const fn send_sync<T: Send + Sync>() {}
            send_sync::<HandoverProblem<'static>>();
        };
        if let Some(s) = &self.support
            && !(s.height.is_finite() && s.clearance.is_finite())
        {
            return Err(MeetpointError::NotFinite { what: "support" });
        }
        for b in &self.keep_out {
            if !(b.min.coords.iter().chain(b.max.coords.iter())).all(|v| v.is_finite()) {
                return Err(MeetpointError::NotFinite {
                    what: "keep-out box",
                });
            }
        }
        if let Some(g) = &self.guess
            && !g.coords.iter().all(|v| v.is_finite())
        {
            return Err(MeetpointError::NotFinite { what: "guess" });
        }
        crate::relation::check_pose("giver grasp", &self.relation.giver_grasp)?;
        crate::relation::check_pose("taker grasp", &self.relation.taker_grasp)?;
        Ok(())
    }

    /// Whether `p` lies in a keep-out box.
    pub fn in_keep_out(&self, p: &Point3<f64>) -> bool {
        self.keep_out.iter().any(|b| b.contains(p))
    }
}
