//! A robot of the scene: its kinematic chain, link collision shapes and pure-Rust link poses.
//!
//! Link poses are computed here in Rust from the chain's segments (the URDF joint origins and
//! axes that [`kinematics::Chain::segments`] exposes), not through KDL: `Chain` serialises its
//! KDL calls behind a mutex, which would make every validity check of a parallel planner wait
//! for the others, and an FFI round trip per state costs more than the few quaternion products
//! of a 7-joint arm. A unit test checks these poses against [`kinematics::Chain::fk_all`].
use std::collections::{HashMap, HashSet};
use std::path::Path;

use kinematics::{Chain, JointType};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::shape::SharedShape;

use super::error::SceneError;
use super::geometry::{Geometry, isometry_from_urdf};
use super::placed::{Frame, LocalShape, Placed};

/// How a chain segment moves.
#[derive(Debug, Clone, Copy)]
enum Motion {
    Fixed,
    Revolute(Unit<Vector3<f64>>),
    Prismatic(Unit<Vector3<f64>>),
}

/// One chain segment: the joint origin in the parent frame and the joint's motion.
#[derive(Debug, Clone)]
struct Segment {
    origin: Isometry3<f64>,
    /// `origin` as a matrix frame, for forward kinematics.
    origin_frame: Frame,
    /// When `origin`'s rotation only permutes and flips axes (URDF joint origins are mostly
    /// identities and quarter turns): per column, the source column and its sign, so
    /// composing it moves columns instead of multiplying matrices.
    origin_turn: Option<[(usize, f64); 3]>,
    motion: Motion,
}

/// How a frame moves along an edge, per unit of the edge's parameter: its angular velocity
/// `w` and the velocity `v` of its origin.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Twist {
    pub(crate) w: Vector3<f64>,
    pub(crate) v: Vector3<f64>,
}

/// One collision shape of a robot link.
#[derive(Debug, Clone)]
pub(crate) struct LinkShape {
    /// Index into [`Robot::links`].
    pub(crate) link: usize,
    /// Frame index: 0 is the robot base, `k + 1` the end of chain segment `k`.
    pub(crate) frame: usize,
    /// The shape's pose in that frame.
    pub(crate) local: Isometry3<f64>,
    pub(crate) shape: SharedShape,
    /// The shape placed in its frame, in the form the narrow phase needs.
    pub(crate) placement: LocalShape,
    /// The shape's AABB in its own frame (the world AABB of shapes other than balls,
    /// capsules and boxes is this box's world AABB: a little looser than the shape's own,
    /// much cheaper to compute).
    pub(crate) local_aabb: Aabb,
    /// The shape as one or two points in its frame and a radius around them (a capsule's
    /// segment ends; else the centre of its bounding sphere): what
    /// [`Robot::shape_speed`] bounds the speed of.
    pub(crate) core: ([nalgebra::Point3<f64>; 2], f64),
}

impl LinkShape {
    /// The shape placed in the world when its frame is at `frame`, and its world AABB.
    #[inline]
    pub(crate) fn place(&self, frame: &Frame) -> (Placed, Aabb) {
        self.placement
            .place(frame, |iso| self.local_aabb.transform_by(iso))
    }
}

/// A link of the robot that the scene knows (the base, the chain's links, and links rigidly
/// attached to them or hanging below the tip).
#[derive(Debug, Clone)]
pub(crate) struct LinkInfo {
    pub(crate) name: String,
    /// Frame the link is rigidly attached to.
    pub(crate) frame: usize,
    /// The link's pose in that frame.
    pub(crate) offset: Isometry3<f64>,
    /// Number of movable chain joints between the base and this link: links with the same
    /// number move together rigidly.
    pub(crate) group: usize,
}

/// World poses and AABBs of a robot's shapes at one configuration.
#[derive(Debug, Clone, Default)]
pub(crate) struct Posed {
    pub(crate) frames: Vec<Frame>,
    pub(crate) shapes: Vec<(Placed, Aabb)>,
    /// Per link, the union of its shapes' AABBs (invalid for links without shapes).
    pub(crate) links: Vec<Aabb>,
    /// Per entry of [`Robot::link_spans`], whether its shapes are posed yet (see
    /// [`Robot::pose_frames`]).
    pub(crate) done: Vec<bool>,
}

/// The self-collision tests of one link pair: the pair's link AABBs first, then its shapes.
#[derive(Debug, Clone)]
pub(crate) struct SelfPair {
    pub(crate) a: u32,
    pub(crate) b: u32,
    pub(crate) shapes: Vec<(u32, u32)>,
}

/// A robot in the scene.
#[derive(Debug)]
pub(crate) struct Robot {
    pub(crate) id: String,
    pub(crate) chain: Chain,
    segments: Vec<Segment>,
    /// Lower / upper limit per joint (continuous joints: ±inf).
    pub(crate) limits: Vec<(f64, f64)>,
    /// Planner bounds per joint (continuous joints: [-pi, pi]).
    pub(crate) bounds: Vec<(f64, f64)>,
    pub(crate) links: Vec<LinkInfo>,
    pub(crate) shapes: Vec<LinkShape>,
    /// Sweep bounds: `frame_reach[f][j]` bounds how far a point at frame `f`'s origin moves
    /// per radian of joint `j` (per metre for a prismatic joint): 0 for frames upstream of
    /// the joint, else the distance from the joint's axis, bounded by the chain's segment
    /// lengths between them.
    pub(crate) frame_reach: Vec<Vec<f64>>,
    /// Per shape, the same bound for every point of the shape (its frame's bound plus the
    /// distance of its points from the frame's origin).
    pub(crate) shape_reach: Vec<Vec<f64>>,
    /// Each link with shapes and the range of its shapes in `shapes` (a link's shapes are
    /// contiguous).
    pub(crate) link_spans: Vec<(usize, std::ops::Range<usize>)>,
    /// Per link, its entry in `link_spans` (`usize::MAX` for a link without shapes).
    pub(crate) span_of: Vec<usize>,
    /// Per entry of `link_spans`: for a link of several small shapes that are not capsules
    /// (fingers of boxes), one sphere around them all, whose speed bounds each of theirs.
    pub(crate) span_cores: Vec<Option<([nalgebra::Point3<f64>; 2], f64)>>,
    /// URDF parent/child neighbours of each link (indices into `links`).
    pub(crate) neighbours: Vec<Vec<usize>>,
    pub(crate) base_pose: Isometry3<f64>,
    /// `base_pose` as a matrix frame.
    pub(crate) base_frame: Frame,
    /// The configuration the robot stands at when other robots are checked against it.
    pub(crate) q: Vec<f64>,
    /// Its shapes posed at `q`.
    pub(crate) posed: Posed,
    /// Pairs of shape indices on different links that the allowed-collision matrix does not
    /// exclude: the self-collision pairs to test (kept up to date by the scene).
    pub(crate) self_pairs: Vec<SelfPair>,
}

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
        base_pose: Isometry3<f64>,
    ) -> Result<Self, SceneError> {
        let model = urdf_rs::read_file(path).map_err(|e| SceneError::UrdfFile {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_urdf_robot(id, &model, base, tip, base_pose)
    }

    /// Builds a robot from a parsed URDF model (see [`Robot::from_urdf_file`]).
    pub(crate) fn from_urdf_robot(
        id: &str,
        model: &urdf_rs::Robot,
        base: &str,
        tip: &str,
        base_pose: Isometry3<f64>,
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
        let q: Vec<f64> = bounds
            .iter()
            .map(|&(lo, hi): &(f64, f64)| 0.0_f64.clamp(lo, hi))
            .collect();
        let mut robot = Robot {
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
            base_pose,
            base_frame: Frame::from_isometry(&base_pose),
            q: Vec::new(),
            posed: Posed::default(),
            self_pairs: Vec::new(),
        };
        robot.set_configuration(q);
        Ok(robot)
    }

    /// How far any point within `extent` of frame `frame`'s origin can move when each joint
    /// `j` moves by at most `w[j]` (radians or metres): the sweep bound of held objects.
    pub(crate) fn sweep(&self, frame: usize, extent: f64, w: &[f64]) -> f64 {
        reach_with_offset(&self.frame_reach[frame], &self.segments, frame, extent)
            .iter()
            .zip(w)
            .map(|(r, w)| r * w)
            .sum()
    }

    /// The twist of every frame (0 = base, as [`Robot::frames`]) posed at `frames` when the
    /// joints move at `rate` (per unit of an edge's parameter): the velocity propagation of
    /// the chain, one cross product per segment.
    pub(crate) fn twists(&self, frames: &[Frame], rate: &[f64], out: &mut Vec<Twist>) {
        out.clear();
        let mut cur = Twist::default();
        out.push(cur);
        let mut j = 0;
        for (k, s) in self.segments.iter().enumerate() {
            cur.v += cur.w.cross(&(frames[k + 1].t - frames[k].t));
            match s.motion {
                Motion::Fixed => {}
                Motion::Revolute(axis) => {
                    cur.w += frames[k + 1].rot * axis.into_inner() * rate[j];
                    j += 1;
                }
                Motion::Prismatic(axis) => {
                    cur.v += frames[k + 1].rot * axis.into_inner() * rate[j];
                    j += 1;
                }
            }
            out.push(cur);
        }
    }

    /// The largest speed of any point of shape `s` (its frame posed at `frames`, moving with
    /// `twists`, [`Robot::twists`]): the faster end of its core, plus the core's radius times
    /// the angular speed.
    #[inline]
    pub(crate) fn shape_speed(&self, s: usize, frames: &[Frame], twists: &[Twist]) -> f64 {
        let shape = &self.shapes[s];
        Self::core_speed(&shape.core, &frames[shape.frame], &twists[shape.frame])
    }

    /// The largest speed of any point within `core` (points in frame `f`, and a radius)
    /// when the frame moves with twist `tw`.
    #[inline]
    pub(crate) fn core_speed(
        core: &([nalgebra::Point3<f64>; 2], f64),
        f: &Frame,
        tw: &Twist,
    ) -> f64 {
        let ([a, b], r) = core;
        let speed2 =
            |p: &nalgebra::Point3<f64>| (tw.v + tw.w.cross(&(f.rot * p.coords))).norm_squared();
        let fastest = if a == b {
            speed2(a)
        } else {
            speed2(a).max(speed2(b))
        };
        fastest.sqrt() + r * tw.w.norm()
    }

    /// How fast the speed of any point of a shape with sweep bounds `reach` (a row of
    /// [`Robot::shape_reach`]) can change along an edge whose joints move at `rate`: with
    /// `u_j = z_j x (p - o_j)` the point's velocity per unit of joint `j`, the rate of change
    /// of `sum_j rate_j u_j` is at most `sum_j |rate_j| (W_j R_j + sum_{k >= j} |rate_k| R_k)`,
    /// `W_j` the angular speed of the joints before `j` and `R` the reach (prismatic joints:
    /// `|rate_j| W_j`). A point's displacement over `[c - h, c + h]` is then at most
    /// `h V + h^2 M / 2`, `V` its speed at `c`.
    pub(crate) fn speed_change(&self, reach: &[f64], rate: &[f64]) -> f64 {
        let mut tail: f64 = reach.iter().zip(rate).map(|(r, d)| r * d.abs()).sum();
        let (mut upstream, mut m) = (0.0, 0.0);
        let mut j = 0;
        for s in &self.segments {
            let revolute = match s.motion {
                Motion::Fixed => continue,
                Motion::Revolute(_) => true,
                Motion::Prismatic(_) => false,
            };
            let d = rate[j].abs();
            if revolute {
                m += d * (upstream * reach[j] + tail);
                upstream += d;
            } else {
                m += d * upstream * reach[j];
            }
            tail -= reach[j] * d;
            j += 1;
        }
        m
    }

    /// Number of joints.
    pub(crate) fn dof(&self) -> usize {
        self.limits.len()
    }

    /// Whether every joint value is within its limits.
    pub(crate) fn within_limits(&self, q: &[f64]) -> bool {
        q.iter()
            .zip(&self.limits)
            .all(|(v, (lo, hi))| (*lo..=*hi).contains(v))
    }

    /// World frames (0 = base, `k + 1` = end of segment `k`) at `q` (length checked by the
    /// caller).
    pub(crate) fn frames(&self, q: &[f64], out: &mut Vec<Frame>) {
        out.clear();
        let mut t = self.base_frame;
        out.push(t);
        let mut qi = 0;
        for s in &self.segments {
            t = match &s.origin_turn {
                Some(turn) => {
                    let col = |(i, sign): (usize, f64)| t.rot.column(i) * sign;
                    Frame {
                        rot: nalgebra::Matrix3::from_columns(&[
                            col(turn[0]),
                            col(turn[1]),
                            col(turn[2]),
                        ]),
                        t: t.rot * s.origin_frame.t + t.t,
                    }
                }
                None => t.then(&s.origin_frame),
            };
            match s.motion {
                Motion::Fixed => {}
                Motion::Revolute(axis) => {
                    t = t.rotated(&axis, q[qi]);
                    qi += 1;
                }
                Motion::Prismatic(axis) => {
                    t = t.translated(&(axis.into_inner() * q[qi]));
                    qi += 1;
                }
            }
            out.push(t);
        }
    }

    /// Poses every shape at `q`.
    pub(crate) fn pose(&self, q: &[f64], out: &mut Posed) {
        self.pose_frames(q, out);
        for k in 0..self.link_spans.len() {
            self.pose_span(k, out);
        }
    }

    /// Poses the frames at `q` and none of the shapes yet: a collision pass poses them link
    /// by link ([`Robot::pose_span`]) as it reaches them, so a state rejected early costs
    /// only the links it looked at.
    pub(crate) fn pose_frames(&self, q: &[f64], out: &mut Posed) {
        self.frames(q, &mut out.frames);
        let unposed = (
            Placed::Ball {
                c: nalgebra::Point3::origin(),
                r: 0.0,
            },
            Aabb::new_invalid(),
        );
        // Shapes and link AABBs are read only once their span is posed (which sets them), so
        // the buffers keep what they hold.
        out.shapes.resize(self.shapes.len(), unposed);
        out.links.resize(self.links.len(), Aabb::new_invalid());
        out.done.clear();
        out.done.resize(self.link_spans.len(), false);
    }

    /// Poses the shapes of `link_spans[k]` (frames posed by [`Robot::pose_frames`]).
    #[inline]
    pub(crate) fn pose_span(&self, k: usize, out: &mut Posed) {
        if out.done[k] {
            return;
        }
        let (link, range) = &self.link_spans[k];
        out.links[*link] = Aabb::new_invalid();
        for i in range.clone() {
            let s = &self.shapes[i];
            let (placed, aabb) = s.place(&out.frames[s.frame]);
            out.links[*link].merge(&aabb);
            out.shapes[i] = (placed, aabb);
        }
        out.done[k] = true;
    }

    /// Moves the robot to `q` (length and finiteness checked by the caller).
    pub(crate) fn set_configuration(&mut self, q: Vec<f64>) {
        let mut posed = std::mem::take(&mut self.posed);
        self.pose(&q, &mut posed);
        self.posed = posed;
        self.q = q;
    }

    /// The world pose of link `link` given posed frames.
    pub(crate) fn link_pose(&self, frames: &[Frame], link: usize) -> Isometry3<f64> {
        let l = &self.links[link];
        frames[l.frame].isometry() * l.offset
    }

    /// The index of a link by name.
    pub(crate) fn link_index(&self, name: &str) -> Result<usize, SceneError> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| SceneError::UnknownLink {
                robot: self.id.clone(),
                link: name.to_owned(),
                known: self.links.iter().map(|l| l.name.clone()).collect(),
            })
    }

    /// Link pairs allowed to collide by default: links that move rigidly together (same
    /// group) and links one movable joint apart (parent/child across a joint).
    pub(crate) fn default_allowed_pairs(&self) -> Vec<(usize, usize)> {
        let mut out = HashSet::new();
        for a in 0..self.links.len() {
            for b in a + 1..self.links.len() {
                if self.links[a].group.abs_diff(self.links[b].group) <= 1 {
                    out.insert((a, b));
                }
            }
        }
        let mut out: Vec<_> = out.into_iter().collect();
        out.sort_unstable();
        out
    }
}

/// `out[f][j]`: how far frame `f`'s origin moves per unit of joint `j` (see
/// [`Robot::frame_reach`]). Joint `j` of segment `k` turns about frame `k + 1`'s origin; the
/// distance from there to a frame `f > k + 1` is at most the sum of the segment origins'
/// translations in between (and the strokes of prismatic joints there), whatever the joint
/// values.
fn frame_reach(segments: &[Segment], limits: &[(f64, f64)]) -> Vec<Vec<f64>> {
    let mut out = vec![vec![0.0; limits.len()]; segments.len() + 1];
    // The largest |value| of each segment's prismatic joint, 0 for other segments.
    let mut slide = vec![0.0; segments.len()];
    let mut joint = 0;
    for (k, seg) in segments.iter().enumerate() {
        match seg.motion {
            Motion::Fixed => {}
            Motion::Revolute(_) => joint += 1,
            Motion::Prismatic(_) => {
                let (lo, hi) = limits[joint];
                slide[k] = lo.abs().max(hi.abs());
                joint += 1;
            }
        }
    }
    let mut joint = 0;
    for (k, seg) in segments.iter().enumerate() {
        let j = match seg.motion {
            Motion::Fixed => continue,
            Motion::Revolute(_) | Motion::Prismatic(_) => {
                joint += 1;
                joint - 1
            }
        };
        let prismatic = matches!(seg.motion, Motion::Prismatic(_));
        let mut dist = 0.0;
        for f in k + 1..=segments.len() {
            if f > k + 1 {
                dist += segments[f - 1].origin.translation.vector.norm() + slide[f - 1];
            }
            out[f][j] = if prismatic { 1.0 } else { dist };
        }
    }
    out
}

/// The sweep bound of points within `extent` of frame `frame`'s origin: the frame's bound
/// plus `extent` for every revolute joint upstream.
fn reach_with_offset(frame: &[f64], segments: &[Segment], f: usize, extent: f64) -> Vec<f64> {
    let mut out = frame.to_vec();
    let mut joint = 0;
    for (k, seg) in segments.iter().enumerate() {
        match seg.motion {
            Motion::Fixed => {}
            Motion::Revolute(_) => {
                if k < f {
                    out[joint] += extent;
                }
                joint += 1;
            }
            Motion::Prismatic(_) => joint += 1,
        }
    }
    out
}

/// `rot` as a signed permutation — per column `j`, the `(i, sign)` with `rot[(i, j)] =
/// sign` and zeros elsewhere — if it is one (to 1e-12).
fn signed_permutation(rot: &nalgebra::Matrix3<f64>) -> Option<[(usize, f64); 3]> {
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
fn fuse_capsules(parts: Vec<(Geometry, Isometry3<f64>)>) -> Vec<(Geometry, Isometry3<f64>)> {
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
fn held_motion(j: &urdf_rs::Joint) -> Isometry3<f64> {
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

    fn panda_path() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/robots/panda.urdf")
    }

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
        let r = Robot::from_urdf_file(
            "p",
            &panda_path(),
            "panda_link0",
            "panda_hand_tcp",
            Isometry3::identity(),
        )
        .unwrap();
        assert!(r.shapes.len() < 25, "{}", r.shapes.len());
    }

    #[test]
    fn sweep_bounds_hold_for_random_joint_steps() {
        use rand::{Rng, SeedableRng};
        let r = Robot::from_urdf_file(
            "p",
            &panda_path(),
            "panda_link0",
            "panda_hand_tcp",
            Isometry3::identity(),
        )
        .unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut fa, mut fb) = (Vec::new(), Vec::new());
        for _ in 0..2000 {
            let q: Vec<f64> = r
                .bounds
                .iter()
                .map(|(lo, hi)| rng.random_range(*lo..=*hi))
                .collect();
            let d: Vec<f64> = q.iter().map(|_| rng.random_range(-0.2..0.2)).collect();
            let q2: Vec<f64> = q.iter().zip(&d).map(|(a, b)| a + b).collect();
            r.frames(&q, &mut fa);
            r.frames(&q2, &mut fb);
            for (f, reach) in r.frame_reach.iter().enumerate() {
                let moved = (fa[f].t - fb[f].t).norm();
                let bound: f64 = reach.iter().zip(&d).map(|(r, d)| r * d.abs()).sum();
                assert!(
                    moved <= bound + 1e-12,
                    "frame {f}: moved {moved} > bound {bound}"
                );
            }
        }
    }

    #[test]
    fn rust_link_poses_match_kdl() {
        let r = Robot::from_urdf_file(
            "p",
            &panda_path(),
            "panda_link0",
            "panda_link8",
            Isometry3::identity(),
        )
        .unwrap();
        let q = [0.3, -0.5, 0.7, -2.0, 0.4, 1.9, -0.6];
        let kdl = r.chain.fk_all(&q).unwrap();
        let mut frames = Vec::new();
        r.frames(&q, &mut frames);
        assert_eq!(frames.len(), kdl.len() + 1);
        for (a, b) in frames[1..].iter().zip(&kdl) {
            let a = a.isometry();
            assert!((a.translation.vector - b.translation.vector).norm() < 1e-9);
            assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
        }
    }

    #[test]
    fn hand_and_fingers_hang_below_the_tip() {
        let r = Robot::from_urdf_file(
            "p",
            &panda_path(),
            "panda_link0",
            "panda_link8",
            Isometry3::identity(),
        )
        .unwrap();
        let names: Vec<&str> = r.links.iter().map(|l| l.name.as_str()).collect();
        for l in ["panda_hand", "panda_leftfinger", "panda_rightfinger"] {
            assert!(names.contains(&l), "{l} missing from {names:?}");
        }
        let hand = r.link_index("panda_hand").unwrap();
        let link7 = r.link_index("panda_link7").unwrap();
        assert_eq!(r.links[hand].group, r.links[link7].group);
        // At q = 0 panda_link8 is at (0.088, 0, 0.926).
        let mut frames = Vec::new();
        r.frames(&[0.0; 7], &mut frames);
        let p = r.link_pose(&frames, hand).translation.vector;
        assert!((p - Vector3::new(0.088, 0.0, 0.926)).norm() < 1e-9, "{p}");
    }

    #[test]
    fn fingers_count_with_a_tcp_tip_and_a_fixed_finger_joint_is_not_a_joint() {
        let r = Robot::from_urdf_file(
            "p",
            &panda_path(),
            "panda_link0",
            "panda_hand_tcp",
            Isometry3::identity(),
        )
        .unwrap();
        assert_eq!(r.dof(), 7);
        assert!(r.link_index("panda_leftfinger").is_ok());
        assert!(r.link_index("panda_rightfinger").is_ok());
        // The default ACM pairs rigidly joined links (hand, fingers, link 7) and neighbours
        // across one joint (link 6), but not link 5.
        let allowed = r.default_allowed_pairs();
        let idx = |n: &str| r.link_index(n).unwrap();
        let has = |a: usize, b: usize| allowed.contains(&(a.min(b), a.max(b)));
        assert!(has(idx("panda_leftfinger"), idx("panda_link7")));
        assert!(has(idx("panda_hand"), idx("panda_link6")));
        assert!(!has(idx("panda_hand"), idx("panda_link5")));
    }
}
