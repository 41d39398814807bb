//! The analytic first guess (thesis ch. 4, appendix A.2.1, corrected in the thesis notes): the
//! lens where two reach spheres (circles in 2-D) cut each other, and the candidate meet points
//! it suggests.

use std::f64::consts::PI;

use nalgebra::{Point2, Point3, Unit, Vector2, Vector3};

use crate::error::GuessError;

/// A reach sphere: the tool can only be where `|p - centre| <= radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre in the world frame.
    pub centre: Point3<f64>,
    /// Radius in metres.
    pub radius: f64,
}

impl Sphere {
    /// A sphere (unchecked; [`Lens::new`] checks).
    pub fn new(centre: Point3<f64>, radius: f64) -> Self {
        Sphere { centre, radius }
    }

    /// Whether `p` lies in the closed ball.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        (p - self.centre).norm() <= self.radius
    }

    fn check(&self) -> Result<(), GuessError> {
        if !self.centre.coords.iter().all(|v| v.is_finite()) {
            return Err(GuessError::InvalidSphere {
                what: "centre is not finite",
            });
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(GuessError::InvalidSphere {
                what: "radius is not finite and > 0",
            });
        }
        Ok(())
    }
}

/// A horizontal support surface (a table top) at world height `height`: the object must stay
/// at least `clearance` above it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Height of the surface (world z), in metres.
    pub height: f64,
    /// Required distance of the object's origin above the surface, in metres.
    pub clearance: f64,
}

impl Support {
    /// The lowest allowed object height: `height + clearance`.
    pub fn min_z(&self) -> f64 {
        self.height + self.clearance
    }

    /// Whether a point is high enough.
    pub fn allows(&self, p: &Point3<f64>) -> bool {
        p.z >= self.min_z()
    }
}

/// Where a candidate meet point came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CandidateKind {
    /// The centre of the intersection circle (the thesis's guess).
    CircleCentre,
    /// The lens's midpoint along the line between the centres.
    LensMidpoint,
    /// The circle centre raised to the support's lowest allowed height.
    Lifted,
    /// A point on the intersection circle (scaled towards its centre by a fraction), at
    /// `angle` radians from the horizontal.
    OnCircle {
        /// Angle about the base line, 0 horizontal, π/2 on top.
        angle: f64,
    },
    /// The centre of the smaller sphere when one lies inside the other.
    InnerCentre,
    /// A point sampled in the shared workspace.
    Sampled,
    /// A point given by the caller.
    Given,
}

/// A candidate meet point (the object's position) and how it was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Position in the world frame.
    pub point: Point3<f64>,
    /// Where it came from.
    pub kind: CandidateKind,
}

/// The lens where two reach spheres cut each other (`|r1 - r2| < d < r1 + r2`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lens {
    /// The first sphere.
    pub first: Sphere,
    /// The second sphere.
    pub second: Sphere,
    /// Distance between the centres.
    pub distance: f64,
    /// Unit vector from the first centre to the second.
    pub axis: Unit<Vector3<f64>>,
    /// Distance of the circle's plane from the first centre along `axis`:
    /// `x = (d² + r1² − r2²) / (2d)` (may be negative when the second sphere is much larger).
    pub plane_offset: f64,
    /// Centre of the intersection circle.
    pub circle_centre: Point3<f64>,
    /// Radius of the intersection circle, `sqrt(r1² − x²)`.
    pub circle_radius: f64,
    /// Midpoint of the lens along the base line, `(r1 + d − r2) / 2` from the first centre.
    pub midpoint: Point3<f64>,
}

impl Lens {
    /// The lens of two spheres. Errors: [`GuessError::Disjoint`] when `d >= r1 + r2`,
    /// [`GuessError::Nested`] when `d <= |r1 - r2|`, [`GuessError::InvalidSphere`] for NaN,
    /// infinite or non-positive inputs.
    pub fn new(first: Sphere, second: Sphere) -> Result<Lens, GuessError> {
        first.check()?;
        second.check()?;
        let delta = second.centre - first.centre;
        let d = delta.norm();
        let (r1, r2) = (first.radius, second.radius);
        if d >= r1 + r2 {
            return Err(GuessError::Disjoint {
                distance: d,
                reach_sum: r1 + r2,
            });
        }
        if d <= (r1 - r2).abs() {
            return Err(GuessError::Nested {
                distance: d,
                radius_difference: (r1 - r2).abs(),
            });
        }
        let axis = Unit::new_normalize(delta);
        let x = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
        let circle_radius = (r1 * r1 - x * x).max(0.0).sqrt();
        let mid = (r1 + d - r2) / 2.0;
        Ok(Lens {
            first,
            second,
            distance: d,
            axis,
            plane_offset: x,
            circle_centre: first.centre + axis.into_inner() * x,
            circle_radius,
            midpoint: first.centre + axis.into_inner() * mid,
        })
    }

    /// Two unit vectors spanning the circle's plane: `u` horizontal (perpendicular to the
    /// axis and to world z; world y-ish if the axis is vertical) and `v = axis × u`, which
    /// points upwards whenever the axis is not vertical.
    pub fn plane_basis(&self) -> (Vector3<f64>, Vector3<f64>) {
        let a = self.axis.into_inner();
        let mut u = Vector3::z().cross(&a);
        if u.norm() < 1e-9 {
            u = a.cross(&Vector3::x());
        }
        let u = u.normalize();
        let mut v = a.cross(&u);
        if v.z < 0.0 {
            v = -v;
        }
        (u, v)
    }

    /// The point of the circle at `angle` (0 and π horizontal, π/2 on top), scaled towards
    /// the circle's centre by `fraction` (1: on the circle itself).
    pub fn circle_point(&self, angle: f64, fraction: f64) -> Point3<f64> {
        let (u, v) = self.plane_basis();
        self.circle_centre + (u * angle.cos() + v * angle.sin()) * (self.circle_radius * fraction)
    }

    /// Whether `p` lies in both (closed) balls.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        self.first.contains(p) && self.second.contains(p)
    }

    /// The analytic candidates, best first: the circle centre, the lens midpoint, (with a
    /// support, the circle centre lifted to the lowest allowed height if that is still inside
    /// the lens,) and `circle_points` points on the circle scaled by `fraction`, starting
    /// with the horizontal ones. With a support, every candidate below `height + clearance` is
    /// dropped.
    pub fn candidates(
        &self,
        support: Option<&Support>,
        circle_points: usize,
        fraction: f64,
    ) -> Vec<Candidate> {
        let mut out = vec![
            Candidate {
                point: self.circle_centre,
                kind: CandidateKind::CircleCentre,
            },
            Candidate {
                point: self.midpoint,
                kind: CandidateKind::LensMidpoint,
            },
        ];
        if let Some(s) = support
            && !s.allows(&self.circle_centre)
        {
            let mut p = self.circle_centre;
            p.z = s.min_z();
            if self.contains(&p) {
                out.push(Candidate {
                    point: p,
                    kind: CandidateKind::Lifted,
                });
            }
        }
        for i in 0..circle_points {
            // 0, π, π/2, 3π/2, then the rest evenly: horizontal points first.
            let angle = match i {
                0 => 0.0,
                1 => PI,
                2 => PI / 2.0,
                3 => 1.5 * PI,
                _ => 2.0 * PI * (i as f64 + 0.5) / circle_points as f64,
            };
            out.push(Candidate {
                point: self.circle_point(angle, fraction),
                kind: CandidateKind::OnCircle { angle },
            });
        }
        if let Some(s) = support {
            out.retain(|c| s.allows(&c.point));
        }
        out
    }
}

/// The lens of two circles in a plane (planar arms).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lens2 {
    /// Centre of the first circle.
    pub first_centre: Point2<f64>,
    /// Centre of the second circle.
    pub second_centre: Point2<f64>,
    /// Distance between the centres.
    pub distance: f64,
    /// Distance of the common chord from the first centre along the base line,
    /// `(d² + r1² − r2²) / (2d)`.
    pub chord_offset: f64,
    /// Midpoint of the common chord (the 2-D circle centre of [`Lens`]).
    pub chord_centre: Point2<f64>,
    /// Half the chord's length.
    pub half_chord: f64,
    /// Midpoint of the lens along the base line, `(r1 + d − r2) / 2` from the first centre.
    pub midpoint: Point2<f64>,
    /// The two points where the circles cross, left of the base line first.
    pub crossings: [Point2<f64>; 2],
}

impl Lens2 {
    /// The lens of two circles; the same errors as [`Lens::new`].
    pub fn new(c1: Point2<f64>, r1: f64, c2: Point2<f64>, r2: f64) -> Result<Lens2, GuessError> {
        let lift = |c: Point2<f64>, r| Sphere::new(Point3::new(c.x, c.y, 0.0), r);
        let lens = Lens::new(lift(c1, r1), lift(c2, r2))?;
        let axis: Vector2<f64> = (c2 - c1) / lens.distance;
        let normal = Vector2::new(-axis.y, axis.x);
        let chord_centre = c1 + axis * lens.plane_offset;
        let h = lens.circle_radius;
        Ok(Lens2 {
            first_centre: c1,
            second_centre: c2,
            distance: lens.distance,
            chord_offset: lens.plane_offset,
            chord_centre,
            half_chord: h,
            midpoint: c1 + axis * ((r1 + lens.distance - r2) / 2.0),
            crossings: [chord_centre + normal * h, chord_centre - normal * h],
        })
    }

    /// The candidates: chord centre, lens midpoint, then the two crossings (as
    /// [`CandidateKind::OnCircle`] with angles π/2 and −π/2), in the plane z = 0.
    pub fn candidates(&self) -> Vec<Candidate> {
        let lift = |p: Point2<f64>| Point3::new(p.x, p.y, 0.0);
        vec![
            Candidate {
                point: lift(self.chord_centre),
                kind: CandidateKind::CircleCentre,
            },
            Candidate {
                point: lift(self.midpoint),
                kind: CandidateKind::LensMidpoint,
            },
            Candidate {
                point: lift(self.crossings[0]),
                kind: CandidateKind::OnCircle { angle: PI / 2.0 },
            },
            Candidate {
                point: lift(self.crossings[1]),
                kind: CandidateKind::OnCircle { angle: -PI / 2.0 },
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_orthonormal_and_up() {
        let a = Sphere::new(Point3::new(0.0, 0.0, 1.0), 0.8);
        let b = Sphere::new(Point3::new(1.0, 0.3, 1.2), 0.7);
        let lens = Lens::new(a, b).unwrap();
        let (u, v) = lens.plane_basis();
        let ax = lens.axis.into_inner();
        assert!(u.dot(&ax).abs() < 1e-12 && v.dot(&ax).abs() < 1e-12 && u.dot(&v).abs() < 1e-12);
        assert!((u.norm() - 1.0).abs() < 1e-12 && (v.norm() - 1.0).abs() < 1e-12);
        assert!(u.z.abs() < 1e-12 && v.z > 0.0);
        // A vertical axis still gives a basis.
        let c = Sphere::new(Point3::new(0.0, 0.0, 1.5), 0.8);
        let (u, v) = Lens::new(a, c).unwrap().plane_basis();
        assert!(u.z.abs() < 1e-12 && v.z.abs() < 1e-12 && u.dot(&v).abs() < 1e-12);
    }
}
