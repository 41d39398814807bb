//! Loading a robot from URDF: the chain, the links the scene knows and their collision
//! shapes (capsules fused from cylinder-and-sphere parts), the sweep-bound tables.
use super::speed::{frame_reach, reach_with_offset};
use super::*;

impl Robot {
    /// Loads a robot from a URDF file: the chain from `base` to `tip` and the collision shapes
    /// of the base, the chain's links, links attached to them by fixed joints, and every link
    /// below the tip (hand, fingers). Movable joints below the tip are held at 0 (or the limit
    /// nearest to 0) — they are not part of the chain's joint vector.
    pub(crate) fn from_urdf_file(
        id: &str,
        path: &Path,
        base: &str,
        tip: &str,
    ) -> Result<Self, SceneError> {
        let model = urdf_rs::read_file(path).map_err(|e| SceneError::UrdfFile {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_urdf_robot(id, &model, base, tip)
    }

    /// Builds a robot from a parsed URDF model (see [`Robot::from_urdf_file`]).
    pub(crate) fn from_urdf_robot(
        id: &str,
        model: &urdf_rs::Robot,
        base: &str,
        tip: &str,
    ) -> Result<Self, SceneError> {
        let chain =
            Chain::from_urdf_robot(model, base, tip).map_err(|source| SceneError::Kinematics {
                robot: id.to_owned(),
                source,
            })?;
        let segments: Vec<Segment> = chain
            .segments()
            .iter()
            .map(|s| Segment {
                origin: s.origin,
                origin_frame: Frame::from_isometry(&s.origin),
                origin_turn: signed_permutation(&Frame::from_isometry(&s.origin).rot),
                motion: match s.joint_type {
                    JointType::Fixed => Motion::Fixed,
                    JointType::Revolute | JointType::Continuous => {
                        Motion::Revolute(Unit::new_normalize(s.axis))
                    }
                    JointType::Prismatic => Motion::Prismatic(Unit::new_normalize(s.axis)),
                },
            })
            .collect();
        let limits: Vec<(f64, f64)> = chain.limits().iter().map(|l| (l.lower, l.upper)).collect();
        let bounds: Vec<(f64, f64)> = chain
            .limits()
            .iter()
            .map(|l| {
                (
                    l.lower.max(-std::f64::consts::PI),
                    l.upper.min(std::f64::consts::PI),
                )
            })
            .zip(&limits)
            .map(|(b, l)| {
                if l.0.is_finite() && l.1.is_finite() {
                    *l
                } else {
                    b
                }
            })
            .collect();

        // The chain's links, with their frame and rigid group.
        let mut links: Vec<LinkInfo> = Vec::new();
        let mut index: HashMap<String, usize> = HashMap::new();
        fn push(links: &mut Vec<LinkInfo>, index: &mut HashMap<String, usize>, info: LinkInfo) {
            index.insert(info.name.clone(), links.len());
            links.push(info);
        }
        push(
            &mut links,
            &mut index,
            LinkInfo {
                name: base.to_owned(),
                frame: 0,
                offset: Isometry3::identity(),
                group: 0,
            },
        );
        let mut group = 0;
        for (k, s) in chain.segments().iter().enumerate() {
            if s.joint_type.is_movable() {
                group += 1;
            }
            push(
                &mut links,
                &mut index,
                LinkInfo {
                    name: s.link.clone(),
                    frame: k + 1,
                    offset: Isometry3::identity(),
                    group,
                },
            );
        }
        let chain_count = links.len();

        // Links hanging off the chain: through fixed joints anywhere, through any joint below
        // the tip.
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &model.joints {
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        let mut parent_of: Vec<Option<usize>> = vec![None; chain_count];
        for (i, p) in parent_of.iter_mut().enumerate().skip(1) {
            *p = Some(i - 1);
        }
        // Chain links rigidly attached to the tip (same group) count as "below the tip": a
        // hand link before a fixed TCP frame carries the fingers.
        let tip_group = links[chain_count - 1].group;
        let mut stack: Vec<(usize, bool)> = (0..chain_count)
            .map(|i| (i, links[i].group == tip_group))
            .collect();
        while let Some((i, below_tip)) = stack.pop() {
            let name = links[i].name.clone();
            for j in children.get(name.as_str()).into_iter().flatten() {
                if index.contains_key(&j.child.link) {
                    continue;
                }
                let fixed = matches!(j.joint_type, urdf_rs::JointType::Fixed);
                if !fixed && !below_tip {
                    continue;
                }
                let held = held_motion(j);
                let info = LinkInfo {
                    name: j.child.link.clone(),
                    frame: links[i].frame,
                    offset: links[i].offset * isometry_from_urdf(&j.origin) * held,
                    group: links[i].group,
                };
                let child = links.len();
                push(&mut links, &mut index, info);
                parent_of.push(Some(i));
                stack.push((child, below_tip));
            }
        }

        let mut neighbours = vec![Vec::new(); links.len()];
        for (c, p) in parent_of.iter().enumerate() {
            if let Some(p) = *p {
                neighbours[c].push(p);
                neighbours[p].push(c);
            }
        }

        let mut shapes = Vec::new();
        let by_name: HashMap<&str, &urdf_rs::Link> =
            model.links.iter().map(|l| (l.name.as_str(), l)).collect();
        for (li, info) in links.iter().enumerate() {
            let Some(link) = by_name.get(info.name.as_str()) else {
                continue;
            };
            let mut parts = Vec::with_capacity(link.collision.len());
            for c in &link.collision {
                parts.push((
                    Geometry::from_urdf(&info.name, &c.geometry)?,
                    isometry_from_urdf(&c.origin),
                ));
            }
            for (geometry, origin) in fuse_capsules(parts) {
                let (shape, inner) =
                    geometry
                        .to_parry()
                        .map_err(|e| SceneError::UnsupportedGeometry {
                            link: info.name.clone(),
                            what: e.to_string(),
                        })?;
                let local_aabb = shape.compute_local_aabb();
                let local = info.offset * origin * inner;
                let placement = LocalShape::new(shape.as_ref(), &local);
                let core = match placement {
                    LocalShape::Capsule { a, b, r } => ([a, b], r),
                    _ => {
                        let sphere = shape.compute_local_bounding_sphere();
                        let c = local * sphere.center;
                        ([c, c], sphere.radius)
                    }
                };
                shapes.push(LinkShape {
                    link: li,
                    frame: info.frame,
                    local,
                    placement,
                    shape,
                    local_aabb,
                    core,
                });
            }
        }

        let frame_reach = frame_reach(&segments, &limits);
        let shape_reach: Vec<Vec<f64>> = shapes
            .iter()
            .map(|s| {
                let sphere = s.shape.compute_local_bounding_sphere();
                let extent = (s.local * sphere.center).coords.norm() + sphere.radius;
                reach_with_offset(&frame_reach[s.frame], &segments, s.frame, extent)
            })
            .collect();
        let mut link_spans: Vec<(usize, std::ops::Range<usize>)> = Vec::new();
        for (i, s) in shapes.iter().enumerate() {
            match link_spans.last_mut() {
                Some((l, range)) if *l == s.link => range.end = i + 1,
                _ => link_spans.push((s.link, i..i + 1)),
            }
        }
        let span_cores = link_spans
            .iter()
            .map(|(_, range)| {
                let clustered = range.len() > 1
                    && shapes[range.clone()]
                        .iter()
                        .all(|s| !matches!(s.placement, LocalShape::Capsule { .. }));
                clustered.then(|| {
                    let mut bb = Aabb::new_invalid();
                    for s in &shapes[range.clone()] {
                        bb.merge(&s.local_aabb.transform_by(&s.local));
                    }
                    let c = bb.center();
                    ([c, c], bb.half_extents().norm())
                })
            })
            .collect();
        let mut span_of = vec![usize::MAX; links.len()];
        for (k, (l, _)) in link_spans.iter().enumerate() {
            span_of[*l] = k;
        }
        Ok(Robot {
            id: id.to_owned(),
            chain,
            segments,
            limits,
            bounds,
            links,
            shapes,
            frame_reach,
            shape_reach,
            link_spans,
            span_cores,
            span_of,
            neighbours,
        })
    }
}

/// `rot` as a signed permutation — per column `j`, the `(i, sign)` with `rot[(i, j)] =
/// sign` and zeros elsewhere — if it is one (to 1e-12).
pub(super) fn signed_permutation(rot: &nalgebra::Matrix3<f64>) -> Option<[(usize, f64); 3]> {
    let mut out = [(0, 1.0); 3];
    for (j, entry) in out.iter_mut().enumerate() {
        let col = rot.column(j);
        let i = col.iamax();
        if (col[i].abs() - 1.0).abs() > 1e-12 || (0..3).any(|k| k != i && col[k].abs() > 1e-12) {
            return None;
        }
        *entry = (i, col[i].signum());
    }
    Some(out)
}

/// Replaces each cylinder capped by two spheres of its radius centred on its end faces — how
/// franka_description and others model a link — by the one capsule that is exactly their
/// union: one narrow-phase test instead of three, and capsule tests are analytic.
pub(super) fn fuse_capsules(
    parts: Vec<(Geometry, Isometry3<f64>)>,
) -> Vec<(Geometry, Isometry3<f64>)> {
    let mut used = vec![false; parts.len()];
    let mut out = Vec::with_capacity(parts.len());
    for (i, (g, pose)) in parts.iter().enumerate() {
        let &Geometry::Cylinder { radius, length } = g else {
            continue;
        };
        let tol = 1e-9 * (radius + length).max(1.0);
        let end = |sign: f64| pose * nalgebra::Point3::new(0.0, 0.0, sign * length / 2.0);
        let cap = |used: &[bool], at: nalgebra::Point3<f64>| {
            parts.iter().enumerate().position(|(k, (h, p))| {
                !used[k]
                    && matches!(h, Geometry::Sphere { radius: rr } if (rr - radius).abs() <= tol)
                    && (p.translation.vector - at.coords).norm() <= tol
            })
        };
        let Some(a) = cap(&used, end(1.0)) else {
            continue;
        };
        used[a] = true;
        let Some(b) = cap(&used, end(-1.0)) else {
            used[a] = false;
            continue;
        };
        used[b] = true;
        used[i] = true;
        out.push((Geometry::Capsule { radius, length }, *pose));
    }
    out.extend(
        parts
            .into_iter()
            .zip(used)
            .filter(|(_, u)| !u)
            .map(|(p, _)| p),
    );
    out
}

/// The motion of a joint below the tip held at 0 (or the limit nearest to 0).
pub(super) fn held_motion(j: &urdf_rs::Joint) -> Isometry3<f64> {
    let value = || {
        let (lo, hi) = (j.limit.lower, j.limit.upper);
        if lo <= hi { 0.0_f64.clamp(lo, hi) } else { 0.0 }
    };
    let [x, y, z] = j.axis.xyz.0;
    let axis = Vector3::new(x, y, z);
    match j.joint_type {
        urdf_rs::JointType::Prismatic if axis.norm() > 0.0 => {
            Translation3::from(axis.normalize() * value()).into()
        }
        urdf_rs::JointType::Revolute if axis.norm() > 0.0 => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), value()),
        ),
        _ => Isometry3::identity(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cylinder_capped_by_two_spheres_of_its_radius_becomes_one_capsule() {
        let pose = Isometry3::new(Vector3::new(0.1, 0.0, 0.2), Vector3::new(0.3, 0.0, 0.0));
        let cap = |z: f64, r: f64| {
            (
                Geometry::Sphere { radius: r },
                Isometry3::from_parts(
                    (pose * nalgebra::Point3::new(0.0, 0.0, z)).coords.into(),
                    UnitQuaternion::identity(),
                ),
            )
        };
        let cyl = (
            Geometry::Cylinder {
                radius: 0.06,
                length: 0.2,
            },
            pose,
        );
        let fused = fuse_capsules(vec![cap(0.1, 0.06), cyl.clone(), cap(-0.1, 0.06)]);
        assert_eq!(
            fused,
            vec![(
                Geometry::Capsule {
                    radius: 0.06,
                    length: 0.2
                },
                pose
            )]
        );
        // Another radius, or a sphere off the end face: nothing is fused.
        let parts = vec![cap(0.1, 0.05), cyl.clone(), cap(-0.1, 0.06)];
        assert_eq!(fuse_capsules(parts.clone()).len(), 3);
        let parts = vec![cap(0.12, 0.06), cyl, cap(-0.1, 0.06)];
        assert_eq!(fuse_capsules(parts).len(), 3);
        // The Panda's links are capsules now: 41 URDF collision elements, 19 shapes.
        let r = Robot::from_urdf_file("p", &panda_path(), "panda_link0", "panda_hand_tcp").unwrap();
        assert!(r.shapes.len() < 25, "{}", r.shapes.len());
    }
}
