//! A robot of the scene: its kinematic chain, link collision shapes and pure-Rust link poses
//! (this file); loading it from URDF ([`load`]); how fast its points move along an edge, the
//! sweep bounds of certified edge checks ([`speed`]).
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

mod load;
mod speed;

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
}

impl Robot {
    /// The links an object held by link `l` may touch: `l`, the links rigidly joined to it
    /// and its URDF parent and children (sorted indices).
    pub(crate) fn touch_links(&self, l: usize) -> Vec<usize> {
        let mut touch: Vec<usize> = (0..self.links.len())
            .filter(|&k| self.links[k].group == self.links[l].group)
            .collect();
        touch.extend(&self.neighbours[l]);
        touch.push(l);
        touch.sort_unstable();
        touch.dedup();
        touch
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

    /// World frames (0 = base, at `base`; `k + 1` = end of segment `k`) at `q` (length
    /// checked by the caller).
    pub(crate) fn frames(&self, base: &Frame, q: &[f64], out: &mut Vec<Frame>) {
        out.clear();
        let mut t = *base;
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

    /// Poses every shape at `q`, the base at `base`.
    pub(crate) fn pose(&self, base: &Frame, q: &[f64], out: &mut Posed) {
        self.pose_frames(base, q, out);
        for k in 0..self.link_spans.len() {
            self.pose_span(k, out);
        }
    }

    /// Poses the frames at `q` and none of the shapes yet: a collision pass poses them link
    /// by link ([`Robot::pose_span`]) as it reaches them, so a state rejected early costs
    /// only the links it looked at.
    pub(crate) fn pose_frames(&self, base: &Frame, q: &[f64], out: &mut Posed) {
        self.frames(base, q, &mut out.frames);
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

    /// The joint values the robot stands at when added to a world: 0, clamped into the
    /// planner bounds.
    pub(crate) fn home(&self) -> Vec<f64> {
        self.bounds
            .iter()
            .map(|&(lo, hi)| 0.0_f64.clamp(lo, hi))
            .collect()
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

#[cfg(test)]
pub(super) fn panda_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/robots/panda.urdf")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rust_link_poses_match_kdl() {
        let r = Robot::from_urdf_file("p", &panda_path(), "panda_link0", "panda_link8").unwrap();
        let q = [0.3, -0.5, 0.7, -2.0, 0.4, 1.9, -0.6];
        let kdl = r.chain.fk_all(&q).unwrap();
        let mut frames = Vec::new();
        r.frames(&Frame::identity(), &q, &mut frames);
        assert_eq!(frames.len(), kdl.len() + 1);
        for (a, b) in frames[1..].iter().zip(&kdl) {
            let a = a.isometry();
            assert!((a.translation.vector - b.translation.vector).norm() < 1e-9);
            assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
        }
    }

    #[test]
    fn hand_and_fingers_hang_below_the_tip() {
        let r = Robot::from_urdf_file("p", &panda_path(), "panda_link0", "panda_link8").unwrap();
        let names: Vec<&str> = r.links.iter().map(|l| l.name.as_str()).collect();
        for l in ["panda_hand", "panda_leftfinger", "panda_rightfinger"] {
            assert!(names.contains(&l), "{l} missing from {names:?}");
        }
        let hand = r.link_index("panda_hand").unwrap();
        let link7 = r.link_index("panda_link7").unwrap();
        assert_eq!(r.links[hand].group, r.links[link7].group);
        // At q = 0 panda_link8 is at (0.088, 0, 0.926).
        let mut frames = Vec::new();
        r.frames(&Frame::identity(), &[0.0; 7], &mut frames);
        let p = r.link_pose(&frames, hand).translation.vector;
        assert!((p - Vector3::new(0.088, 0.0, 0.926)).norm() < 1e-9, "{p}");
    }

    #[test]
    fn fingers_count_with_a_tcp_tip_and_a_fixed_finger_joint_is_not_a_joint() {
        let r = Robot::from_urdf_file("p", &panda_path(), "panda_link0", "panda_hand_tcp").unwrap();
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
