//! Collision geometry: the shapes a scene accepts and their conversion to parry shapes.
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::shape::SharedShape;

use super::error::SceneError;

/// A collision shape in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A box of the given full edge lengths (x, y, z), centred at the origin.
    Box {
        /// Full edge lengths (metres).
        size: Vector3<f64>,
    },
    /// A cylinder along z, centred at the origin (URDF's convention).
    Cylinder {
        /// Radius (metres).
        radius: f64,
        /// Length along z (metres).
        length: f64,
    },
    /// A capsule along z: a cylinder of `length` capped by two half-spheres of `radius`.
    Capsule {
        /// Radius (metres).
        radius: f64,
        /// Length of the cylindrical part along z (metres).
        length: f64,
    },
    /// A sphere centred at the origin.
    Sphere {
        /// Radius (metres).
        radius: f64,
    },
    /// The convex hull of these points (at least four, not all in one plane).
    ConvexMesh {
        /// The points, in the shape's frame.
        points: Vec<Point3<f64>>,
    },
    /// A triangle mesh (a surface, not a solid), e.g. from [`Geometry::from_obj_file`] or
    /// [`Geometry::from_stl_file`].
    TriangleMesh {
        /// The vertices, in the shape's frame.
        vertices: Vec<Point3<f64>>,
        /// Vertex indices of each triangle.
        triangles: Vec<[u32; 3]>,
    },
}

fn positive(what: &str, v: f64) -> Result<f64, SceneError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SceneError::InvalidShape(format!(
            "{what} must be positive and finite, not {v}"
        )))
    }
}

impl Geometry {
    /// A box from its full edge lengths.
    pub fn cuboid(x: f64, y: f64, z: f64) -> Self {
        Geometry::Box {
            size: Vector3::new(x, y, z),
        }
    }

    /// The parry shape and the pose of that shape in this geometry's frame (parry's cylinders
    /// and capsules run along y, ours along z). Errors on non-positive sizes, non-finite
    /// points and degenerate hulls.
    pub fn to_parry(&self) -> Result<(SharedShape, Isometry3<f64>), SceneError> {
        let along_z = Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        );
        Ok(match self {
            Geometry::Box { size } => (
                SharedShape::cuboid(
                    positive("box size x", size.x)? / 2.0,
                    positive("box size y", size.y)? / 2.0,
                    positive("box size z", size.z)? / 2.0,
                ),
                Isometry3::identity(),
            ),
            Geometry::Cylinder { radius, length } => (
                SharedShape::cylinder(
                    positive("cylinder length", *length)? / 2.0,
                    positive("cylinder radius", *radius)?,
                ),
                along_z,
            ),
            Geometry::Capsule { radius, length } => {
                let r = positive("capsule radius", *radius)?;
                if !(length.is_finite() && *length >= 0.0) {
                    return Err(SceneError::InvalidShape(format!(
                        "capsule length must be >= 0 and finite, not {length}"
                    )));
                }
                (
                    SharedShape::capsule_z(length / 2.0, r),
                    Isometry3::identity(),
                )
            }
            Geometry::Sphere { radius } => (
                SharedShape::ball(positive("sphere radius", *radius)?),
                Isometry3::identity(),
            ),
            Geometry::TriangleMesh {
                vertices,
                triangles,
            } => {
                if let Some(p) = vertices
                    .iter()
                    .find(|p| !p.coords.iter().all(|c| c.is_finite()))
                {
                    return Err(SceneError::InvalidShape(format!(
                        "triangle mesh vertex {p} is not finite"
                    )));
                }
                if let Some(t) = triangles
                    .iter()
                    .find(|t| t.iter().any(|&i| i as usize >= vertices.len()))
                {
                    return Err(SceneError::InvalidShape(format!(
                        "triangle {t:?} indexes past the {} vertices",
                        vertices.len()
                    )));
                }
                (
                    SharedShape::trimesh(vertices.clone(), triangles.clone())
                        .map_err(|e| SceneError::InvalidShape(format!("triangle mesh: {e}")))?,
                    Isometry3::identity(),
                )
            }
            Geometry::ConvexMesh { points } => {
                if let Some(p) = points
                    .iter()
                    .find(|p| !p.coords.iter().all(|c| c.is_finite()))
                {
                    return Err(SceneError::InvalidShape(format!(
                        "convex mesh point {p} is not finite"
                    )));
                }
                let hull = if points.len() >= 4 {
                    // parry panics on some degenerate inputs; a flat set is rejected here first.
                    if is_flat(points) {
                        None
                    } else {
                        SharedShape::convex_hull(points)
                    }
                } else {
                    None
                };
                (
                    hull.ok_or_else(|| {
                        SceneError::InvalidShape(format!(
                            "the convex hull of {} points is degenerate (needs 4 points not in one plane)",
                            points.len()
                        ))
                    })?,
                    Isometry3::identity(),
                )
            }
        })
    }

    /// The geometry of a URDF `<collision>` element of link `link`.
    pub(crate) fn from_urdf(link: &str, g: &urdf_rs::Geometry) -> Result<Self, SceneError> {
        Ok(match g {
            urdf_rs::Geometry::Box { size } => Geometry::Box {
                size: Vector3::new(size.0[0], size.0[1], size.0[2]),
            },
            urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
                radius: *radius,
                length: *length,
            },
            urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule {
                radius: *radius,
                length: *length,
            },
            urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius: *radius },
            urdf_rs::Geometry::Mesh { filename, .. } => {
                return Err(SceneError::UnsupportedGeometry {
                    link: link.to_owned(),
                    what: format!("mesh '{filename}' (use boxes, cylinders, capsules or spheres)"),
                });
            }
        })
    }
}

/// Whether every point lies (within 1e-9 relative to the extent) in one plane.
fn is_flat(points: &[Point3<f64>]) -> bool {
    let p0 = points[0];
    let extent = points
        .iter()
        .map(|p| (p - p0).norm())
        .fold(0.0_f64, f64::max);
    if extent == 0.0 {
        return true;
    }
    let tol = 1e-9 * extent;
    let Some(p1) = points.iter().find(|p| (*p - p0).norm() > tol) else {
        return true;
    };
    let u = p1 - p0;
    let Some(p2) = points
        .iter()
        .find(|p| u.cross(&(*p - p0)).norm() > tol * u.norm())
    else {
        return true;
    };
    let n = u.cross(&(p2 - p0)).normalize();
    points.iter().all(|p| n.dot(&(p - p0)).abs() <= tol)
}

/// A URDF `<origin>` as an isometry (URDF's fixed-axis roll-pitch-yaw).
pub(crate) fn isometry_from_urdf(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [r, p, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, yaw),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_sizes_and_flat_hulls_are_errors() {
        assert!(Geometry::cuboid(0.1, 0.0, 0.1).to_parry().is_err());
        assert!(Geometry::Sphere { radius: f64::NAN }.to_parry().is_err());
        let flat = Geometry::ConvexMesh {
            points: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(1.0, 1.0, 0.0),
            ],
        };
        assert!(matches!(flat.to_parry(), Err(SceneError::InvalidShape(_))));
        let tetra = Geometry::ConvexMesh {
            points: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
                Point3::new(0.0, 0.0, 1.0),
            ],
        };
        assert!(tetra.to_parry().is_ok());
    }

    #[test]
    fn cylinders_run_along_z() {
        let (shape, local) = Geometry::Cylinder {
            radius: 0.1,
            length: 2.0,
        }
        .to_parry()
        .unwrap();
        let aabb = shape.compute_aabb(&local);
        assert!((aabb.maxs.z - 1.0).abs() < 1e-12);
        assert!((aabb.maxs.y - 0.1).abs() < 1e-12);
    }
}
