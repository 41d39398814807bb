//! Workspaces: the region an arm can reach, as a trait with the thesis's reach sphere as the
//! built-in implementation.
//!
//! A workspace is described in its arm's **base frame**; the graph places it in the world with
//! the arm's base pose (`Isometry3<f64>`), so a mobile base moves its workspace with it. Every
//! method that answers a geometric question takes that pose and answers in world coordinates.

use crate::geometry::{self, Ball};
use crate::overlap::Overlap;
use nalgebra::{Isometry3, Point3};
use serde::{Deserialize, Serialize};
use std::any::Any;
use std::fmt;

/// Grid resolution (per axis) of the sampling fallbacks [`sampled_overlap`] and
/// [`sampled_volume`] used by the default methods of [`Workspace`].
pub const DEFAULT_SAMPLES_PER_AXIS: usize = 12;

/// What an arm can reach. Implement it to plug in a reachability map; the reach sphere
/// ([`ReachSphere`]) is the thesis's model.
///
/// Contract:
/// * [`bounding_ball`](Workspace::bounding_ball) contains every point for which
///   [`contains_local`](Workspace::contains_local) is true. The spatial index never tests two
///   workspaces whose bounding balls are disjoint, so a too-small ball loses edges.
/// * [`overlap`](Workspace::overlap) is symmetric in whether it returns `Some`, and a returned
///   overlap's [`handover_point`](Overlap::handover_point) lies in both workspaces.
/// * [`ReachSphere::overlap`] with a workspace of another type calls that type's `overlap`
///   (so an exact implementation is used whichever arm the graph asks first); such an
///   implementation must answer itself, not call back into the sphere's.
///
/// The default methods answer by sampling a regular grid (see [`sampled_overlap`]); override
/// them when the type can answer exactly.
pub trait Workspace: fmt::Debug + Send + Sync + Any {
    /// A ball, in the base frame, that contains the whole workspace.
    fn bounding_ball(&self) -> Ball;

    /// Whether `p`, given in the arm's base frame, lies in the workspace.
    fn contains_local(&self, p: &Point3<f64>) -> bool;

    /// Whether the world point `p` lies in the workspace placed at `pose`.
    fn contains(&self, pose: &Isometry3<f64>, p: &Point3<f64>) -> bool {
        self.contains_local(&pose.inverse_transform_point(p))
    }

    /// The overlap of this workspace placed at `pose` with `other` placed at `other_pose`, in
    /// world coordinates, or `None` when they share no point.
    fn overlap(
        &self,
        pose: &Isometry3<f64>,
        other: &dyn Workspace,
        other_pose: &Isometry3<f64>,
    ) -> Option<Overlap> {
        sampled_overlap(
            &|p| self.contains(pose, p),
            &world_ball(self.bounding_ball(), pose),
            &|p| other.contains(other_pose, p),
            &world_ball(other.bounding_ball(), other_pose),
            DEFAULT_SAMPLES_PER_AXIS,
        )
    }

    /// The volume of the part of `ball` (world frame) that lies inside this workspace placed at
    /// `pose`: the obstacle-volume cost of the thesis's future work.
    fn volume_inside(&self, pose: &Isometry3<f64>, ball: &Ball) -> f64 {
        sampled_volume(
            &|p| self.contains(pose, p),
            ball,
            2 * DEFAULT_SAMPLES_PER_AXIS,
        )
    }

    /// A serialisable description of the workspace, for export.
    fn describe(&self) -> WorkspaceShape {
        WorkspaceShape::Custom {
            bounding_ball: self.bounding_ball(),
        }
    }
}

/// Places a base-frame ball in the world.
pub fn world_ball(local: Ball, pose: &Isometry3<f64>) -> Ball {
    Ball {
        center: pose.transform_point(&local.center),
        radius: local.radius,
    }
}

/// A serialisable description of a workspace.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum WorkspaceShape {
    /// A reach sphere, in the base frame.
    Sphere {
        /// Centre in the base frame.
        center: Point3<f64>,
        /// Reach in metres.
        radius: f64,
    },
    /// A user workspace, described by its bounding ball in the base frame.
    Custom {
        /// The bounding ball in the base frame.
        bounding_ball: Ball,
    },
}

/// The thesis's workspace model: every point closer than `radius` to `center` (base frame) is
/// reachable (`||x_i - p|| < l_i`, Defs. 4.2.1-4.2.3). Use the arm's real reach for `radius`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReachSphere {
    center: Point3<f64>,
    radius: f64,
}

/// A workspace parameter that makes no sense.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("invalid workspace: {0}")]
pub struct InvalidWorkspace(pub String);

impl ReachSphere {
    /// A reach sphere centred on the base origin.
    ///
    /// ```
    /// let ws = ssg::ReachSphere::new(0.3).unwrap();
    /// assert_eq!(ws.radius(), 0.3);
    /// assert!(ssg::ReachSphere::new(-1.0).is_err());
    /// ```
    pub fn new(radius: f64) -> Result<Self, InvalidWorkspace> {
        Self::with_center(Point3::origin(), radius)
    }

    /// A reach sphere centred on `center`, given in the base frame (e.g. the shoulder joint).
    pub fn with_center(center: Point3<f64>, radius: f64) -> Result<Self, InvalidWorkspace> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(InvalidWorkspace(format!(
                "reach must be a finite positive number of metres, got {radius}"
            )));
        }
        if !center.iter().all(|c| c.is_finite()) {
            return Err(InvalidWorkspace(format!(
                "reach-sphere centre must be finite, got {center}"
            )));
        }
        Ok(Self { center, radius })
    }

    /// The reach in metres.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The centre in the base frame.
    pub fn center(&self) -> Point3<f64> {
        self.center
    }

    /// The sphere placed in the world at `pose`.
    pub fn world(&self, pose: &Isometry3<f64>) -> Ball {
        world_ball(self.bounding_ball(), pose)
    }
}

impl Workspace for ReachSphere {
    fn bounding_ball(&self) -> Ball {
        Ball {
            center: self.center,
            radius: self.radius,
        }
    }

    fn contains_local(&self, p: &Point3<f64>) -> bool {
        nalgebra::distance_squared(&self.center, p) < self.radius * self.radius
    }

    fn overlap(
        &self,
        pose: &Isometry3<f64>,
        other: &dyn Workspace,
        other_pose: &Isometry3<f64>,
    ) -> Option<Overlap> {
        if let Some(sphere) = (other as &dyn Any).downcast_ref::<ReachSphere>() {
            return Overlap::of_balls(&self.world(pose), &sphere.world(other_pose));
        }
        // Not a sphere: the other type knows best (its own exact answer, or the sampled
        // default). See the trait's contract: it must not hand the question back.
        other.overlap(other_pose, self, pose)
    }

    fn volume_inside(&self, pose: &Isometry3<f64>, ball: &Ball) -> f64 {
        let me = self.world(pose);
        geometry::sphere_intersection_volume(
            me.radius,
            ball.radius,
            nalgebra::distance(&me.center, &ball.center),
        )
    }

    fn describe(&self) -> WorkspaceShape {
        WorkspaceShape::Sphere {
            center: self.center,
            radius: self.radius,
        }
    }
}

/// Overlap of two workspaces given as membership tests, found by testing the centres of an
/// `n`×`n`×`n` grid over the box where their bounding balls meet.
///
/// Returns a [`Overlap::Witness`] whose point is the sample inside both that is closest to the
/// mean of all such samples, and whose volume is the number of such samples times the cell
/// volume. An overlap thinner than a grid cell can be missed: raise `n`, or implement
/// [`Workspace::overlap`] exactly.
pub fn sampled_overlap(
    contains_a: &dyn Fn(&Point3<f64>) -> bool,
    ball_a: &Ball,
    contains_b: &dyn Fn(&Point3<f64>) -> bool,
    ball_b: &Ball,
    n: usize,
) -> Option<Overlap> {
    let (lo, hi) = geometry::ball_pair_box(ball_a, ball_b)?;
    let n = n.max(1);
    let step = (hi - lo) / n as f64;
    let mut hits = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let p = Point3::new(
                    lo.x + (i as f64 + 0.5) * step.x,
                    lo.y + (j as f64 + 0.5) * step.y,
                    lo.z + (k as f64 + 0.5) * step.z,
                );
                if contains_a(&p) && contains_b(&p) {
                    hits.push(p);
                }
            }
        }
    }
    if hits.is_empty() {
        return None;
    }
    let mean = hits
        .iter()
        .fold(nalgebra::Vector3::zeros(), |acc, p| acc + p.coords)
        / hits.len() as f64;
    let mean = Point3::from(mean);
    let point = *hits
        .iter()
        .min_by(|p, q| {
            nalgebra::distance_squared(p, &mean).total_cmp(&nalgebra::distance_squared(q, &mean))
        })
        .expect("hits is not empty");
    Some(Overlap::Witness {
        point,
        volume: Some(hits.len() as f64 * step.x * step.y * step.z),
    })
}

/// Volume of the part of `ball` for which `contains` holds, estimated on an `n`×`n`×`n` grid of
/// cell centres over the ball's bounding cube.
pub fn sampled_volume(contains: &dyn Fn(&Point3<f64>) -> bool, ball: &Ball, n: usize) -> f64 {
    let n = n.max(1);
    let side = 2.0 * ball.radius / n as f64;
    let lo = ball.center - nalgebra::Vector3::repeat(ball.radius);
    let mut count = 0usize;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let p = Point3::new(
                    lo.x + (i as f64 + 0.5) * side,
                    lo.y + (j as f64 + 0.5) * side,
                    lo.z + (k as f64 + 0.5) * side,
                );
                if ball.contains(&p) && contains(&p) {
                    count += 1;
                }
            }
        }
    }
    count as f64 * side * side * side
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion, Vector3};

    #[test]
    fn reach_sphere_rejects_bad_radius() {
        assert!(ReachSphere::new(0.0).is_err());
        assert!(ReachSphere::new(f64::NAN).is_err());
        assert!(ReachSphere::new(f64::INFINITY).is_err());
        assert!(ReachSphere::with_center(Point3::new(f64::NAN, 0.0, 0.0), 1.0).is_err());
    }

    #[test]
    fn contains_follows_the_base_pose_and_is_strict() {
        let ws = ReachSphere::with_center(Point3::new(0.0, 0.0, 0.1), 0.3).unwrap();
        let pose = Isometry3::from_parts(
            Translation3::new(1.0, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        );
        // Shoulder at (1, 0, -0.1) after the flip about x.
        assert!(ws.contains(&pose, &Point3::new(1.0, 0.0, -0.35)));
        assert!(!ws.contains(&pose, &Point3::new(1.0, 0.0, 0.25)));
        // On the sphere itself: not inside (Def. 4.2.2 uses a strict inequality).
        assert!(!ws.contains(&Isometry3::identity(), &Point3::new(0.0, 0.0, 0.4)));
    }

    #[test]
    fn sphere_overlap_is_the_lens_of_the_placed_spheres() {
        // a: shoulder 0.2 above its base, the base flipped about x at (0.1, 0, 0), so the
        // sphere (r 0.3) is centred at (0.1, 0, -0.2); b: r 0.4 at (0.6, 0, -0.2), 0.5 away.
        let a = ReachSphere::with_center(Point3::new(0.0, 0.0, 0.2), 0.3).unwrap();
        let b = ReachSphere::new(0.4).unwrap();
        let pa = Isometry3::from_parts(
            Translation3::new(0.1, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        );
        let pb = Isometry3::translation(0.6, 0.0, -0.2);
        let Some(Overlap::Lens(lens)) = a.overlap(&pa, &b, &pb) else {
            panic!("{:?}", a.overlap(&pa, &b, &pb))
        };
        // By hand: the circle's plane is x = (0.5² + 0.3² - 0.4²) / (2 · 0.5) = 0.18 from a's
        // centre, radius sqrt(0.3² - 0.18²) = 0.24 (a 3-4-5 triangle); the lens is two caps
        // of heights 0.3 - 0.18 = 0.12 and 0.4 - 0.32 = 0.08, π h² (3r - h) / 3 each:
        // π (0.0144 · 0.78 + 0.0064 · 1.12) / 3 = 23π / 3750.
        let c = lens.circle_center;
        assert!((c - Point3::new(0.28, 0.0, -0.2)).norm() < 1e-12, "{c}");
        assert!(
            (lens.circle_radius - 0.24).abs() < 1e-12,
            "{}",
            lens.circle_radius
        );
        assert!((lens.normal.into_inner() - Vector3::x()).norm() < 1e-12);
        let v = 23.0 * std::f64::consts::PI / 3750.0;
        assert!(
            (lens.volume - v).abs() < 1e-12,
            "{} against {v}",
            lens.volume
        );
        let o = Overlap::Lens(lens);
        assert!(a.contains(&pa, &o.handover_point()) && b.contains(&pb, &o.handover_point()));
    }

    /// A box-shaped user workspace, to exercise the sampled fallbacks.
    #[derive(Debug)]
    struct Cube(f64);
    impl Workspace for Cube {
        fn bounding_ball(&self) -> Ball {
            Ball {
                center: Point3::origin(),
                radius: self.0 * 3f64.sqrt(),
            }
        }
        fn contains_local(&self, p: &Point3<f64>) -> bool {
            p.iter().all(|c| c.abs() < self.0)
        }
    }

    #[test]
    fn user_workspace_overlaps_by_sampling() {
        let cube = Cube(0.5);
        let sphere = ReachSphere::new(0.5).unwrap();
        let near = Isometry3::translation(0.8, 0.0, 0.0);
        let far = Isometry3::translation(1.2, 0.0, 0.0);
        let id = Isometry3::identity();
        let o = cube.overlap(&id, &sphere, &near).expect("overlap");
        let p = o.handover_point();
        assert!(cube.contains(&id, &p) && sphere.contains(&near, &p));
        // The sphere answers through the same fallback, and both sides agree.
        assert!(sphere.overlap(&near, &cube, &id).is_some());
        assert!(cube.overlap(&id, &sphere, &far).is_none());
        assert!(sphere.overlap(&far, &cube, &id).is_none());
    }

    #[test]
    fn sampled_volume_approaches_the_exact_one() {
        let sphere = ReachSphere::new(1.0).unwrap();
        let ball = Ball {
            center: Point3::new(1.2, 0.0, 0.0),
            radius: 0.7,
        };
        let exact = sphere.volume_inside(&Isometry3::identity(), &ball);
        let sampled = sampled_volume(&|p| sphere.contains(&Isometry3::identity(), p), &ball, 64);
        assert!(
            (exact - sampled).abs() < 0.02 * exact,
            "{exact} vs {sampled}"
        );
    }
}
