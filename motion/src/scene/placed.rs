//! Shapes placed in the world, and the narrow phase between them.
//!
//! Robots in Relay are modelled, as in most URDFs made for planning, by spheres, capsules
//! (fused cylinders and end spheres) and a few boxes; obstacles are mostly boxes and spheres.
//! Between those primitives the distance has a closed form — a point or a segment against a
//! point, a segment or a box — which costs a few dozen flops, where parry's generic dispatch
//! (downcasts, GJK, support maps) costs several times that. [`Placed`] keeps a posed shape in
//! the form its closed-form tests need (world points for balls and capsules, a world rotation
//! matrix for boxes) and falls back to parry for everything else (meshes, cylinders, cones,
//! box against box). The closed forms are checked against parry's `query::distance` by
//! property tests below.
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::query::{self, ClosestPoints};
use parry3d_f64::shape::{Capsule, Shape};

/// A shape's placement in the world, in the form its narrow-phase tests need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Placed {
    /// A ball: its centre and radius.
    Ball { c: Point3<f64>, r: f64 },
    /// A capsule: its segment's end points and radius.
    Capsule {
        a: Point3<f64>,
        b: Point3<f64>,
        r: f64,
    },
    /// A box: its world rotation (columns are the box's axes), centre and half extents.
    Cuboid {
        rot: Matrix3<f64>,
        c: Point3<f64>,
        half: Vector3<f64>,
    },
    /// Any other shape, tested by parry at this pose.
    Other { iso: Isometry3<f64> },
}

/// A shape's placement relative to a frame, posed by [`LocalShape::place`] for each new pose
/// of the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LocalShape {
    Ball {
        c: Point3<f64>,
        r: f64,
    },
    Capsule {
        a: Point3<f64>,
        b: Point3<f64>,
        r: f64,
    },
    /// `aligned`: the box's axes are the frame's (`rot` is the identity), so placing it
    /// takes no rotation product.
    Cuboid {
        rot: Matrix3<f64>,
        c: Point3<f64>,
        half: Vector3<f64>,
        aligned: bool,
    },
    Other {
        iso: Isometry3<f64>,
    },
}

impl LocalShape {
    /// The placement of `shape` at pose `local` in a frame.
    pub(crate) fn new(shape: &dyn Shape, local: &Isometry3<f64>) -> Self {
        match Placed::new(shape, local) {
            Placed::Ball { c, r } => LocalShape::Ball { c, r },
            Placed::Capsule { a, b, r } => LocalShape::Capsule { a, b, r },
            Placed::Cuboid { rot, c, half } => LocalShape::Cuboid {
                rot,
                c,
                half,
                aligned: (rot - Matrix3::identity()).abs().max() < 1e-12,
            },
            Placed::Other { iso } => LocalShape::Other { iso },
        }
    }

    /// The shape placed in the world when its frame is at `frame`, with its world AABB
    /// (exact for balls, capsules and boxes; `other_aabb` computes the rest's from the pose).
    #[inline]
    pub(crate) fn place(
        &self,
        frame: &Frame,
        other_aabb: impl FnOnce(&Isometry3<f64>) -> Aabb,
    ) -> (Placed, Aabb) {
        match *self {
            LocalShape::Ball { c, r } => {
                let c = frame.apply(&c);
                let h = Vector3::repeat(r);
                (Placed::Ball { c, r }, Aabb::new(c - h, c + h))
            }
            LocalShape::Capsule { a, b, r } => {
                let (a, b) = (frame.apply(&a), frame.apply(&b));
                let h = Vector3::repeat(r);
                (
                    Placed::Capsule { a, b, r },
                    Aabb::new(a.inf(&b) - h, a.sup(&b) + h),
                )
            }
            LocalShape::Cuboid {
                rot,
                c,
                half,
                aligned,
            } => {
                let rot = if aligned { frame.rot } else { frame.rot * rot };
                let c = frame.apply(&c);
                let h = rot.abs() * half;
                (Placed::Cuboid { rot, c, half }, Aabb::new(c - h, c + h))
            }
            LocalShape::Other { iso } => {
                let iso = frame.isometry() * iso;
                (Placed::Other { iso }, other_aabb(&iso))
            }
        }
    }
}

/// A rigid frame as a rotation matrix and a translation: composing frames and moving points
/// with a matrix is cheaper than with a quaternion, and forward kinematics does little else.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    pub(crate) rot: Matrix3<f64>,
    pub(crate) t: Vector3<f64>,
}

impl Frame {
    /// The world frame itself.
    pub(crate) fn identity() -> Self {
        Frame {
            rot: nalgebra::Matrix3::identity(),
            t: nalgebra::Vector3::zeros(),
        }
    }

    pub(crate) fn from_isometry(iso: &Isometry3<f64>) -> Self {
        Frame {
            rot: iso.rotation.to_rotation_matrix().into_inner(),
            t: iso.translation.vector,
        }
    }

    /// The same frame as a parry isometry.
    pub(crate) fn isometry(&self) -> Isometry3<f64> {
        let rot = Rotation3::from_matrix_unchecked(self.rot);
        Isometry3::from_parts(
            Translation3::from(self.t),
            UnitQuaternion::from_rotation_matrix(&rot),
        )
    }

    #[inline]
    pub(crate) fn apply(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.rot * p.coords + self.t)
    }

    /// `self * other`.
    #[inline]
    pub(crate) fn then(&self, other: &Frame) -> Frame {
        Frame {
            rot: self.rot * other.rot,
            t: self.rot * other.t + self.t,
        }
    }

    /// `self` followed by a rotation of `angle` about the unit `axis` (in `self`'s frame).
    #[inline]
    pub(crate) fn rotated(&self, axis: &Vector3<f64>, angle: f64) -> Frame {
        let (s, c) = angle.sin_cos();
        let rot = if *axis == Vector3::z() {
            let (x, y) = (self.rot.column(0), self.rot.column(1));
            Matrix3::from_columns(&[x * c + y * s, y * c - x * s, self.rot.column(2).into()])
        } else {
            let k = axis;
            let kx = k.cross_matrix();
            self.rot * (Matrix3::identity() + kx * s + kx * kx * (1.0 - c))
        };
        Frame { rot, t: self.t }
    }

    /// `self` followed by a translation of `d` (in `self`'s frame).
    #[inline]
    pub(crate) fn translated(&self, d: &Vector3<f64>) -> Frame {
        Frame {
            rot: self.rot,
            t: self.rot * d + self.t,
        }
    }
}

impl Placed {
    /// The placement of `shape` at `iso`.
    pub(crate) fn new(shape: &dyn Shape, iso: &Isometry3<f64>) -> Self {
        if let Some(b) = shape.as_ball() {
            Placed::Ball {
                c: Point3::from(iso.translation.vector),
                r: b.radius,
            }
        } else if let Some(c) = shape.as_capsule() {
            Placed::Capsule {
                a: iso * c.segment.a,
                b: iso * c.segment.b,
                r: c.radius,
            }
        } else if let Some(b) = shape.as_cuboid() {
            Placed::Cuboid {
                rot: iso.rotation.to_rotation_matrix().into_inner(),
                c: Point3::from(iso.translation.vector),
                half: b.half_extents,
            }
        } else {
            Placed::Other { iso: *iso }
        }
    }

    /// Calls `f` with a parry shape and pose equal to this placement of `shape` (a capsule is
    /// rebuilt in world coordinates, the others use `shape` itself).
    fn with_parry<R>(
        &self,
        shape: &dyn Shape,
        f: impl FnOnce(&dyn Shape, &Isometry3<f64>) -> R,
    ) -> R {
        match *self {
            Placed::Ball { c, .. } => f(shape, &Isometry3::translation(c.x, c.y, c.z)),
            Placed::Capsule { a, b, r } => f(&Capsule::new(a, b, r), &Isometry3::identity()),
            Placed::Cuboid { rot, c, .. } => f(shape, &Frame { rot, t: c.coords }.isometry()),
            Placed::Other { iso } => f(shape, &iso),
        }
    }

    /// The squared distance between two primitives, when it has a closed form here; `None`
    /// sends the pair to parry. Overlapping shapes give 0 (penetration is not measured). The
    /// radii are not subtracted: the result is the squared distance between the cores
    /// (points, segments, boxes) and `rsum` the radii to subtract.
    #[inline]
    fn core_distance_sq(&self, other: &Placed) -> Option<(f64, f64)> {
        use Placed::*;
        Some(match (self, other) {
            (Ball { c: p, r: ra }, Ball { c: q, r: rb }) => ((p - q).norm_squared(), ra + rb),
            (Ball { c, r: ra }, Capsule { a, b, r: rb })
            | (Capsule { a, b, r: rb }, Ball { c, r: ra }) => (point_segment_sq(c, a, b), ra + rb),
            (
                Capsule {
                    a: a1,
                    b: b1,
                    r: ra,
                },
                Capsule {
                    a: a2,
                    b: b2,
                    r: rb,
                },
            ) => (segment_segment_sq(a1, b1, a2, b2), ra + rb),
            (Ball { c: p, r }, Cuboid { rot, c, half })
            | (Cuboid { rot, c, half }, Ball { c: p, r }) => {
                let local = rot.tr_mul(&(p - c));
                (point_box_sq(&local, half), *r)
            }
            (Capsule { a, b, r }, Cuboid { rot, c, half })
            | (Cuboid { rot, c, half }, Capsule { a, b, r }) => {
                let la = rot.tr_mul(&(a - c));
                let lb = rot.tr_mul(&(b - c));
                (segment_box_sq(&la, &lb, half), *r)
            }
            _ => return None,
        })
    }
}

/// Whether the shapes `sa` placed at `pa` and `sb` at `pb` are within `margin` of each other
/// (touching or overlapping when `margin` is 0).
#[inline]
pub(crate) fn within(
    sa: &dyn Shape,
    pa: &Placed,
    sb: &dyn Shape,
    pb: &Placed,
    margin: f64,
) -> bool {
    if let Some((d2, rsum)) = pa.core_distance_sq(pb) {
        let reach = rsum + margin;
        return d2 <= reach * reach;
    }
    if let (
        Placed::Cuboid {
            rot: ra,
            c: ca,
            half: ha,
        },
        Placed::Cuboid {
            rot: rb,
            c: cb,
            half: hb,
        },
    ) = (pa, pb)
    {
        // Box `a` grown by `margin` along its axes holds every point within `margin` of it:
        // boxes the separating-axis test keeps apart are farther than that, and boxes it
        // cannot part overlap. Only a pair between the two goes to parry.
        let grown = ha.add_scalar(margin.max(0.0));
        if boxes_apart(ra, ca, &grown, rb, cb, hb) {
            return false;
        }
        // No axis separates the boxes themselves: they overlap (the 15 axes decide it).
        if margin <= 0.0 || !boxes_apart(ra, ca, ha, rb, cb, hb) {
            return true;
        }
        // The smaller box lies within its bounding sphere: its centre's distance to the other
        // box, less the sphere's radius, bounds the boxes' distance from below, and the
        // centre's distance itself from above.
        let (small, big) = if ha.norm() <= hb.norm() {
            ((ca, ha), (rb, cb, hb))
        } else {
            ((cb, hb), (ra, ca, ha))
        };
        let centre = point_box_sq(&big.0.tr_mul(&(small.0 - big.1)), big.2).sqrt();
        if centre - small.1.norm() > margin {
            return false;
        }
        if centre <= margin {
            return true;
        }
    }
    pa.with_parry(sa, |sa, ia| {
        pb.with_parry(sb, |sb, ib| {
            if margin > 0.0 {
                // An unsupported pair is conservatively a collision (our shapes are all convex).
                match query::closest_points(ia, sa, ib, sb, margin) {
                    Ok(ClosestPoints::Disjoint) => false,
                    Ok(_) | Err(_) => true,
                }
            } else {
                query::intersection_test(ia, sa, ib, sb).unwrap_or(true)
            }
        })
    })
}

/// Whether two oriented boxes (axes as the columns of `ra`, `rb`; centres; half extents)
/// are kept apart by one of the 15 separating axes of the separating-axis test (Gottschalk
/// et al.; Ericson, Real-Time Collision Detection, 4.4.1), with a small allowance for
/// nearly parallel edges so that rounding never separates touching boxes.
fn boxes_apart(
    ra: &Matrix3<f64>,
    ca: &Point3<f64>,
    ha: &Vector3<f64>,
    rb: &Matrix3<f64>,
    cb: &Point3<f64>,
    hb: &Vector3<f64>,
) -> bool {
    // `b`'s axes and centre in `a`'s frame.
    let r = ra.tr_mul(rb);
    let t = ra.tr_mul(&(cb - ca));
    let abs = r.abs().add_scalar(1e-12);
    for i in 0..3 {
        let rb_i = hb[0] * abs[(i, 0)] + hb[1] * abs[(i, 1)] + hb[2] * abs[(i, 2)];
        if t[i].abs() > ha[i] + rb_i {
            return true;
        }
    }
    for j in 0..3 {
        let ra_j = ha[0] * abs[(0, j)] + ha[1] * abs[(1, j)] + ha[2] * abs[(2, j)];
        let tj = t[0] * r[(0, j)] + t[1] * r[(1, j)] + t[2] * r[(2, j)];
        if tj.abs() > ra_j + hb[j] {
            return true;
        }
    }
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra_ = ha[i1] * abs[(i2, j)] + ha[i2] * abs[(i1, j)];
            let rb_ = hb[j1] * abs[(i, j2)] + hb[j2] * abs[(i, j1)];
            let d = t[i2] * r[(i1, j)] - t[i1] * r[(i2, j)];
            if d.abs() > ra_ + rb_ {
                return true;
            }
        }
    }
    false
}

/// The distance between the shapes `sa` placed at `pa` and `sb` at `pb` (0 when they touch or
/// overlap).
pub(crate) fn distance(sa: &dyn Shape, pa: &Placed, sb: &dyn Shape, pb: &Placed) -> f64 {
    if let Some((d2, rsum)) = pa.core_distance_sq(pb) {
        return (d2.sqrt() - rsum).max(0.0);
    }
    pa.with_parry(sa, |sa, ia| {
        pb.with_parry(sb, |sb, ib| query::distance(ia, sa, ib, sb).unwrap_or(0.0))
    })
}

/// Squared distance from `p` to the segment `a b`.
#[inline]
fn point_segment_sq(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let d = b - a;
    let dd = d.norm_squared();
    let t = if dd > 0.0 {
        ((p - a).dot(&d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - p).norm_squared()
}

/// Squared distance between the segments `p1 q1` and `p2 q2` (Ericson, Real-Time Collision
/// Detection, 5.1.9; parallel segments take the closest point to `p1`'s projection).
#[inline]
fn segment_segment_sq(
    p1: &Point3<f64>,
    q1: &Point3<f64>,
    p2: &Point3<f64>,
    q2: &Point3<f64>,
) -> f64 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    let (s, t);
    if a <= f64::MIN_POSITIVE && e <= f64::MIN_POSITIVE {
        return r.norm_squared();
    }
    if a <= f64::MIN_POSITIVE {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= f64::MIN_POSITIVE {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let s0 = if denom > 1e-12 * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    ((p1 + d1 * s) - (p2 + d2 * t)).norm_squared()
}

/// Squared distance from `p` (in a box's frame) to the box of half extents `h` centred at
/// the origin (0 inside).
#[inline]
fn point_box_sq(p: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    let mut s = 0.0;
    for i in 0..3 {
        let g = (p[i].abs() - h[i]).max(0.0);
        s += g * g;
    }
    s
}

/// Squared distance from the segment `p0 p1` (in a box's frame) to the box of half extents
/// `h` centred at the origin. Along the segment the squared distance `f(t)` is convex and
/// quadratic between the parameters where a coordinate crosses a face plane (at most six):
/// each piece's minimum is found in closed form and the least is taken — exact, no iteration.
fn segment_box_sq(p0: &Vector3<f64>, p1: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    let d = p1 - p0;
    let mut ts = [0.0_f64; 8];
    ts[1] = 1.0;
    let mut n = 2;
    for i in 0..3 {
        if d[i] != 0.0 {
            for face in [-h[i], h[i]] {
                let t = (face - p0[i]) / d[i];
                if t > 0.0 && t < 1.0 {
                    ts[n] = t;
                    n += 1;
                }
            }
        }
    }
    let ts = &mut ts[..n];
    ts.sort_unstable_by(f64::total_cmp);
    let at = |t: f64| point_box_sq(&(p0 + d * t), h);
    let mut best = at(0.0).min(at(1.0));
    for w in ts.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        if hi <= lo {
            continue;
        }
        // On (lo, hi) each coordinate stays below, inside or above its slab.
        let mid = p0 + d * (0.5 * (lo + hi));
        let (mut num, mut den, mut outside) = (0.0, 0.0, false);
        for i in 0..3 {
            let s = if mid[i] > h[i] {
                1.0
            } else if mid[i] < -h[i] {
                -1.0
            } else {
                continue;
            };
            outside = true;
            // The term (s (p0 + t d) - h)^2; its derivative is 2 s d (s p0 + s t d - h).
            num += s * d[i] * (s * p0[i] - h[i]);
            den += d[i] * d[i];
        }
        if !outside {
            // Every coordinate inside its slab: the segment runs through the box.
            return 0.0;
        }
        let t = if den > 0.0 {
            (-num / den).clamp(lo, hi)
        } else {
            // Outside only along axes the segment runs parallel to: f is constant here.
            0.5 * (lo + hi)
        };
        best = best.min(at(t));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use parry3d_f64::shape::{Ball, Cuboid, SharedShape};
    use proptest::prelude::*;

    fn vec3(range: f64) -> impl Strategy<Value = Vector3<f64>> {
        (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vector3::new(x, y, z))
    }

    fn iso() -> impl Strategy<Value = Isometry3<f64>> {
        (vec3(0.6), vec3(3.2)).prop_map(|(t, r)| Isometry3::new(t, r))
    }

    /// A ball, a capsule or a box, of random size.
    fn shape() -> impl Strategy<Value = SharedShape> {
        prop_oneof![
            (0.01..0.3).prop_map(SharedShape::ball),
            (0.0..0.4, 0.01..0.2).prop_map(|(h, r)| SharedShape::capsule_z(h, r)),
            (0.005..0.4, 0.005..0.4, 0.005..0.4).prop_map(|(x, y, z)| SharedShape::cuboid(x, y, z)),
        ]
    }

    fn close(a: &Placed, b: &Placed) -> bool {
        let p = |x: &Point3<f64>, y: &Point3<f64>| (x - y).norm() < 1e-9;
        match (a, b) {
            (Placed::Ball { c, r }, Placed::Ball { c: c2, r: r2 }) => p(c, c2) && r == r2,
            (
                Placed::Capsule { a, b, r },
                Placed::Capsule {
                    a: a2,
                    b: b2,
                    r: r2,
                },
            ) => p(a, a2) && p(b, b2) && r == r2,
            (
                Placed::Cuboid { rot, c, half },
                Placed::Cuboid {
                    rot: rot2,
                    c: c2,
                    half: h2,
                },
            ) => (rot - rot2).norm() < 1e-9 && p(c, c2) && half == h2,
            _ => false,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(3000))]

        /// The closed forms agree with parry's distance for every pair of primitives (box
        /// against box goes to parry itself) and `within` with the distance.
        #[test]
        fn closed_forms_agree_with_parry(sa in shape(), ia in iso(), sb in shape(), ib in iso(), m in 0.0..0.1) {
            let (pa, pb) = (Placed::new(sa.as_ref(), &ia), Placed::new(sb.as_ref(), &ib));
            let ours = distance(sa.as_ref(), &pa, sb.as_ref(), &pb);
            let theirs = query::distance(&ia, sa.as_ref(), &ib, sb.as_ref()).unwrap();
            // Parry's GJK stops short of the exact distance by up to about 1e-5 m (capsule
            // pairs, checked against a brute-force search); the closed forms are exact.
            prop_assert!((ours - theirs).abs() <= 5e-5, "ours {ours} parry {theirs}");
            let hit = within(sa.as_ref(), &pa, sb.as_ref(), &pb, m);
            if (ours - m).abs() > 1e-9 {
                prop_assert_eq!(hit, ours <= m, "distance {} margin {}", ours, m);
            }
        }

        /// Boxes the separating-axis test keeps apart (grown by the margin) are farther
        /// apart than the margin by parry's distance; the boxes here are placed within a
        /// few centimetres of each other, where the test's answer matters.
        #[test]
        fn boxes_kept_apart_by_the_separating_axes_are_beyond_the_margin(
            ha in vec3(0.2), hb in vec3(0.2), ia in iso(), ib in iso(), m in 0.0..0.05,
        ) {
            let (ha, hb) = (ha.abs().add_scalar(0.005), hb.abs().add_scalar(0.005));
            let (sa, sb) = (SharedShape::cuboid(ha.x, ha.y, ha.z), SharedShape::cuboid(hb.x, hb.y, hb.z));
            let (pa, pb) = (Placed::new(sa.as_ref(), &ia), Placed::new(sb.as_ref(), &ib));
            let (Placed::Cuboid { rot: ra, c: ca, .. }, Placed::Cuboid { rot: rb, c: cb, .. }) = (pa, pb) else {
                panic!("boxes");
            };
            let d = query::distance(&ia, sa.as_ref(), &ib, sb.as_ref()).unwrap();
            if boxes_apart(&ra, &ca, &ha.add_scalar(m), &rb, &cb, &hb) {
                prop_assert!(d > m - 1e-9, "kept apart at distance {d}, margin {m}");
            }
            // And `within` answers as parry's distance does, with no margin too.
            if (d - m).abs() > 1e-6 {
                prop_assert_eq!(within(sa.as_ref(), &pa, sb.as_ref(), &pb, m), d <= m);
            }
            if d > 1e-6 {
                prop_assert!(!within(sa.as_ref(), &pa, sb.as_ref(), &pb, 0.0));
            }
            if !boxes_apart(&ra, &ca, &ha, &rb, &cb, &hb) {
                let deep = query::intersection_test(&ia, sa.as_ref(), &ib, sb.as_ref()).unwrap();
                prop_assert!(deep || d < 1e-9, "no separating axis, distance {d}");
                prop_assert!(within(sa.as_ref(), &pa, sb.as_ref(), &pb, 0.0));
            }
        }

        /// A frame placed by matrices puts a shape where the isometry puts it.
        #[test]
        fn placing_by_frame_matches_the_isometry(sa in shape(), frame in iso(), local in iso(), q in -3.2..3.2) {
            let axis = Vector3::z_axis();
            let moved = frame * UnitQuaternion::from_axis_angle(&axis, q);
            let f = Frame::from_isometry(&frame).rotated(&axis, q);
            let (placed, aabb) = LocalShape::new(sa.as_ref(), &local).place(&f, |i| sa.compute_aabb(i));
            let want = Placed::new(sa.as_ref(), &(moved * local));
            prop_assert!(close(&placed, &want), "{:?} vs {:?}", placed, want);
            let exact = sa.compute_aabb(&(moved * local));
            prop_assert!((aabb.mins - exact.mins).norm() < 1e-9 && (aabb.maxs - exact.maxs).norm() < 1e-9);
            let g = Frame::from_isometry(&frame).rotated(&Vector3::new(0.6, 0.0, 0.8).normalize(), q);
            let want = Frame::from_isometry(&(frame * UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::new(0.6, 0.0, 0.8)), q)));
            prop_assert!((g.rot - want.rot).norm() < 1e-12);
        }
    }

    #[test]
    fn a_segment_through_a_box_is_at_distance_zero() {
        let h = Vector3::new(0.1, 0.2, 0.3);
        let d = segment_box_sq(
            &Vector3::new(-1.0, 0.0, 0.0),
            &Vector3::new(1.0, 0.0, 0.0),
            &h,
        );
        assert_eq!(d, 0.0);
        // Passing 0.05 above the top face, diagonally.
        let d = segment_box_sq(
            &Vector3::new(-1.0, -1.0, 0.35),
            &Vector3::new(1.0, 1.0, 0.35),
            &h,
        );
        assert!((d.sqrt() - 0.05).abs() < 1e-12, "{d}");
        // Parallel to a face, outside the box only along y.
        let d = segment_box_sq(
            &Vector3::new(-1.0, 0.5, 0.0),
            &Vector3::new(1.0, 0.5, 0.0),
            &h,
        );
        assert!((d.sqrt() - 0.3).abs() < 1e-12, "{d}");
        let d = segment_box_sq(
            &Vector3::new(0.0, 0.5, 0.0),
            &Vector3::new(0.05, 0.5, 0.0),
            &h,
        );
        assert!((d.sqrt() - 0.3).abs() < 1e-12, "{d}");
        let ball = Ball::new(0.1);
        let cube = Cuboid::new(h);
        let pa = Placed::new(&ball, &Isometry3::translation(0.0, 0.0, 0.45));
        let pb = Placed::new(&cube, &Isometry3::identity());
        assert!(within(&ball, &pa, &cube, &pb, 0.05 + 1e-12));
        assert!(!within(&ball, &pa, &cube, &pb, 0.05 - 1e-9));
    }
}
