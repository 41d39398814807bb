//! One arm of a handover: its kinematics, where its base stands, its tool, its reach.

use std::f64::consts::PI;
use std::fmt;
use std::sync::Arc;

use kinematics::{Kinematics, KinematicsError, ReachabilityMap};
use nalgebra::{Isometry3, Matrix3, Matrix6xX, Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::MeetpointError;
use crate::guess::Sphere;
use crate::relation::check_pose;

/// An arm: a [`Kinematics`] chain (joint vectors in chain order, base to tip), the world pose
/// of the chain's base frame, the tool frame in the tip link's frame, the reach sphere in the
/// world, and optionally a reachability map of the chain (in its base frame).
#[derive(Clone)]
pub struct Arm<'a> {
    /// FK, Jacobian and IK of the chain.
    pub kinematics: &'a (dyn Kinematics + Sync),
    /// The chain's base frame in the world.
    pub base: Isometry3<f64>,
    /// The tool frame in the tip link's frame (identity: the tip link is the tool).
    pub tool: Isometry3<f64>,
    /// Where the tool can be (world frame): the analytic guess works on these spheres.
    pub reach: Sphere,
    /// A reachability map of the chain's tip (base frame), to rank sampled candidates.
    pub reach_map: Option<&'a ReachabilityMap>,
    /// The plane the tool moves in, as a point and a unit normal (world frame), for a planar
    /// arm: then sampled candidates lie in it. Found by [`Arm::new`] from the sampled tool
    /// positions (their covariance has a zero eigenvalue).
    pub plane: Option<(Point3<f64>, Vector3<f64>)>,
    /// Where the tool tends to point, from the reach estimate's samples ([`Arm::new`]; `None`
    /// from [`Arm::with_reach`]): orders the orientations tried for the IK seeds.
    pub approach_prior: Option<ApproachPrior>,
}

/// Bins of [`ApproachPrior`] over the distance from the reach centre (relative to the radius).
const PRIOR_DISTANCE_BINS: usize = 10;
/// Bins of [`ApproachPrior`] over the cosine of the angle between the approach axis and the
/// direction from the reach centre.
const PRIOR_ANGLE_BINS: usize = 10;
/// Bins of [`ApproachPrior`] over the approach axis's vertical component.
const PRIOR_VERTICAL_BINS: usize = 4;
const PRIOR_BINS: usize = PRIOR_DISTANCE_BINS * PRIOR_ANGLE_BINS * PRIOR_VERTICAL_BINS;

/// The first joint's axis in the world (a unit direction and a point on it), when it is
/// revolute: turning it turns the whole arm about that line.
type Axis = (Vector3<f64>, Point3<f64>);

/// A start of [`ApproachPrior`]: the sample's manipulability, joint vector and tool position.
type Start = (f64, Vec<f64>, Point3<f64>);

/// How well an arm can hold its tool at a given distance from its reach centre with its
/// approach axis (tool z) at a given angle to the outward radial direction and a given
/// vertical component: the summed Yoshikawa manipulability of the sampled joint vectors that
/// put the tool there (a 10 × 10 × 4 histogram, largest bin 1), and for each bin and side
/// (approach turned one way or the other about the vertical from the radial direction) the
/// best-conditioned sampled joint vector, a start for the IK. Built by [`Arm::new`] from the
/// samples of its reach estimate. A heuristic for the order and the starts of the IK seeds,
/// never a feasibility check.
#[derive(Debug, Clone, PartialEq)]
pub struct ApproachPrior {
    // Shared, so that cloning an `Arm` (and a `HandoverProblem`) stays cheap.
    bins: Arc<[f64]>,
    /// Per bin and side: the best-conditioned sample.
    starts: Arc<[Option<Start>]>,
    /// The first joint's axis, to turn a start about it towards the target.
    first_axis: Option<Axis>,
}

impl ApproachPrior {
    /// The bin of a tool pose and the side of its approach (0 or 1).
    fn bin(reach: &Sphere, tool: &Isometry3<f64>) -> (usize, usize) {
        Self::bin_at(
            reach,
            &tool.translation.vector,
            &(tool.rotation * Vector3::z()),
        )
    }

    /// [`ApproachPrior::bin`] of the tool at `position` with approach axis `z` (unit).
    fn bin_at(reach: &Sphere, position: &Vector3<f64>, z: &Vector3<f64>) -> (usize, usize) {
        let d: Vector3<f64> = position - reach.centre.coords;
        let rho = d.norm() / reach.radius;
        let cos = if d.norm() > 1e-9 {
            z.dot(&d) / d.norm()
        } else {
            0.0
        };
        let i = ((rho * PRIOR_DISTANCE_BINS as f64) as usize).min(PRIOR_DISTANCE_BINS - 1);
        let j = (((cos + 1.0) * 0.5 * PRIOR_ANGLE_BINS as f64) as usize).min(PRIOR_ANGLE_BINS - 1);
        let k = (((z.z + 1.0) * 0.5 * PRIOR_VERTICAL_BINS as f64) as usize)
            .min(PRIOR_VERTICAL_BINS - 1);
        let side = usize::from(d.cross(z).z >= 0.0);
        ((i * PRIOR_ANGLE_BINS + j) * PRIOR_VERTICAL_BINS + k, side)
    }

    /// The prior from sampled joint vectors (`qs`, `dof` values each, one after the other),
    /// their tool poses (world frame) and manipulability.
    fn from_samples(
        reach: &Sphere,
        samples: &[(Isometry3<f64>, f64)],
        qs: &[f64],
        dof: usize,
        first_axis: Option<Axis>,
    ) -> ApproachPrior {
        let mut bins = vec![0.0; PRIOR_BINS];
        let mut best: Vec<Option<(f64, usize)>> = vec![None; 2 * PRIOR_BINS];
        for (i, (tool, m)) in samples.iter().enumerate() {
            if !m.is_finite() {
                continue;
            }
            let (b, side) = Self::bin(reach, tool);
            bins[b] += m;
            let slot = &mut best[2 * b + side];
            if slot.is_none_or(|(top, _)| *m > top) {
                *slot = Some((*m, i));
            }
        }
        let starts = best
            .iter()
            .map(|slot| {
                slot.map(|(m, i)| {
                    let q = qs[i * dof..(i + 1) * dof].to_vec();
                    (m, q, Point3::from(samples[i].0.translation.vector))
                })
            })
            .collect();
        let max = bins.iter().copied().fold(0.0, f64::max);
        if max > 0.0 {
            bins.iter_mut().for_each(|b| *b /= max);
        }
        ApproachPrior {
            bins: bins.into(),
            starts,
            first_axis,
        }
    }

    /// The prior's value (0–1) for the tool at world pose `tool`, the arm's reach sphere
    /// `reach`.
    pub fn score(&self, reach: &Sphere, tool: &Isometry3<f64>) -> f64 {
        self.bins[Self::bin(reach, tool).0]
    }

    /// [`ApproachPrior::score`] of the tool at world `position` with unit approach axis `z`
    /// (the score depends on nothing else).
    pub fn score_at(&self, reach: &Sphere, position: &Vector3<f64>, z: &Vector3<f64>) -> f64 {
        self.bins[Self::bin_at(reach, position, z).0]
    }

    /// A start for the IK of the tool at world pose `tool`: the best-conditioned sample of
    /// its bin and side (else of the other side), its first joint turned so that the sample's
    /// tool position turns about the first joint's axis towards the target's (kept within
    /// `limits`); `None` when the bin holds no sample.
    pub fn start(
        &self,
        reach: &Sphere,
        tool: &Isometry3<f64>,
        limits: &[kinematics::JointLimit],
    ) -> Option<Vec<f64>> {
        let (b, side) = Self::bin(reach, tool);
        let (_, q, at) = self.starts[2 * b + side]
            .as_ref()
            .or(self.starts[2 * b + 1 - side].as_ref())?;
        let mut q = q.clone();
        if let (Some((w, a)), Some(l0)) = (self.first_axis, limits.first()) {
            let target = Point3::from(tool.translation.vector);
            let flat = |p: &Point3<f64>| {
                let v = p - a;
                v - w * v.dot(&w)
            };
            let (u, v) = (flat(at), flat(&target));
            if u.norm() > 1e-6 && v.norm() > 1e-6 {
                let angle = u.cross(&v).dot(&w).atan2(u.dot(&v));
                let mut q0 = q[0] + angle;
                for shift in [0.0, 2.0 * PI, -2.0 * PI] {
                    if l0.contains(q0 + shift) {
                        q0 += shift;
                        break;
                    }
                }
                q[0] = q0.clamp(l0.lower, l0.upper);
            }
        }
        Some(q)
    }
}

impl fmt::Debug for Arm<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Arm")
            .field("dof", &self.kinematics.dof())
            .field("base", &self.base)
            .field("tool", &self.tool)
            .field("reach", &self.reach)
            .field("reach_map", &self.reach_map.is_some())
            .field("plane", &self.plane)
            .field("approach_prior", &self.approach_prior.is_some())
            .finish()
    }
}

/// Number of joint samples of the reach estimate.
const REACH_SAMPLES: usize = 3000;

impl<'a> Arm<'a> {
    /// An arm whose reach sphere is estimated from the kinematics: the tool positions at
    /// 3000 seeded random joint vectors (plus the zero vector), and the smallest ball around
    /// them (Bădoiu–Clarkson iterations), so the centre lands near the shoulder. A sampled
    /// estimate, slightly inside the true reach; use [`Arm::with_reach`] to give one.
    pub fn new(
        kinematics: &'a (dyn Kinematics + Sync),
        base: Isometry3<f64>,
        tool: Isometry3<f64>,
    ) -> Result<Arm<'a>, MeetpointError> {
        check_pose("arm base", &base)?;
        check_pose("arm tool", &tool)?;
        let mut arm = Arm {
            kinematics,
            base,
            tool,
            reach: Sphere::new(Point3::from(base.translation.vector), 1.0),
            reach_map: None,
            plane: None,
            approach_prior: None,
        };
        let (reach, plane, prior) = arm.estimate_reach(REACH_SAMPLES, 0)?;
        (arm.reach, arm.plane, arm.approach_prior) = (reach, plane, Some(prior));
        Ok(arm)
    }

    /// An arm with a given reach sphere (world frame).
    pub fn with_reach(
        kinematics: &'a (dyn Kinematics + Sync),
        base: Isometry3<f64>,
        tool: Isometry3<f64>,
        reach: Sphere,
    ) -> Result<Arm<'a>, MeetpointError> {
        check_pose("arm base", &base)?;
        check_pose("arm tool", &tool)?;
        if !(reach.centre.coords.iter().all(|v| v.is_finite())
            && reach.radius.is_finite()
            && reach.radius > 0.0)
        {
            return Err(MeetpointError::Invalid {
                what: "reach sphere",
                reason: format!("centre {:?}, radius {}", reach.centre, reach.radius),
            });
        }
        Ok(Arm {
            kinematics,
            base,
            tool,
            reach,
            reach_map: None,
            plane: None,
            approach_prior: None,
        })
    }

    /// The same arm with a reachability map for ranking candidates.
    pub fn with_map(mut self, map: &'a ReachabilityMap) -> Arm<'a> {
        self.reach_map = Some(map);
        self
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.kinematics.dof()
    }

    /// The tool's world pose at `q`.
    pub fn tool_pose(&self, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError> {
        Ok(self.base * self.kinematics.forward(q)? * self.tool)
    }

    /// The tool's world pose at `q` and its geometric Jacobian in the world frame with the
    /// tool origin as reference point (rows vx vy vz wx wy wz).
    pub fn tool_jacobian(
        &self,
        q: &[f64],
    ) -> Result<(Isometry3<f64>, Matrix6xX<f64>), KinematicsError> {
        let (tip, local) = self.kinematics.forward_with_jacobian(q)?;
        let r: Matrix3<f64> = self.base.rotation.to_rotation_matrix().into_inner();
        let world_tip = self.base * tip;
        let offset: Vector3<f64> = world_tip.rotation * self.tool.translation.vector;
        let mut j = Matrix6xX::zeros(local.ncols());
        for c in 0..local.ncols() {
            let v: Vector3<f64> = r * local.fixed_view::<3, 1>(0, c);
            let w: Vector3<f64> = r * local.fixed_view::<3, 1>(3, c);
            j.fixed_view_mut::<3, 1>(0, c)
                .copy_from(&(v + w.cross(&offset)));
            j.fixed_view_mut::<3, 1>(3, c).copy_from(&w);
        }
        Ok((world_tip * self.tool, j))
    }

    /// The joint vector in the middle of the limits (0 for continuous joints).
    pub fn middle(&self) -> Vec<f64> {
        self.kinematics
            .joint_limits()
            .iter()
            .map(|l| {
                if l.lower.is_finite() && l.upper.is_finite() {
                    0.5 * (l.lower + l.upper)
                } else {
                    0.0f64.clamp(l.lower, l.upper)
                }
            })
            .collect()
    }

    /// A uniform random joint vector within the limits (continuous joints within [-π, π]).
    pub fn random_q(&self, rng: &mut impl Rng) -> Vec<f64> {
        self.kinematics
            .joint_limits()
            .iter()
            .map(|l| {
                let lo = if l.lower.is_finite() { l.lower } else { -PI };
                let hi = if l.upper.is_finite() { l.upper } else { PI };
                if lo < hi {
                    rng.random_range(lo..=hi)
                } else {
                    lo
                }
            })
            .collect()
    }

    /// Whether `q` has the arm's length and lies within its limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.dof()
            && q.iter()
                .zip(self.kinematics.joint_limits())
                .all(|(v, l)| l.contains(*v))
    }

    /// The world normal `n` of the plane a planar arm's tool turns in, with the tool's world
    /// rotation at the middle of the joint ranges, when every joint's axis is parallel to `n`
    /// (revolute) or its motion perpendicular to it (prismatic): then every orientation the
    /// tool can take is a rotation about `n` of that one, so only those are worth an IK
    /// attempt. Exact, from one Jacobian (joint axes stay parallel to `n` at every `q` when
    /// they are at one). `None` for a spatial arm, or one whose tool cannot turn.
    pub fn orientation_axis(&self) -> Option<(Vector3<f64>, nalgebra::UnitQuaternion<f64>)> {
        let (pose, j) = self.tool_jacobian(&self.middle()).ok()?;
        let mut n: Option<Vector3<f64>> = None;
        for c in 0..j.ncols() {
            let w: Vector3<f64> = j.fixed_view::<3, 1>(3, c).into_owned();
            if w.norm() < 1e-9 {
                continue;
            }
            match n {
                None => n = Some(w.normalize()),
                Some(n) if w.normalize().cross(&n).norm() > 1e-9 => return None,
                Some(_) => {}
            }
        }
        let n = n?;
        for c in 0..j.ncols() {
            let w: Vector3<f64> = j.fixed_view::<3, 1>(3, c).into_owned();
            let v: Vector3<f64> = j.fixed_view::<3, 1>(0, c).into_owned();
            if w.norm() < 1e-9 && v.dot(&n).abs() > 1e-9 * v.norm().max(1.0) {
                return None;
            }
        }
        Some((n, pose.rotation))
    }

    /// The reach-map score of a world point (1 without a map).
    pub fn map_score(&self, p: &Point3<f64>) -> f64 {
        match self.reach_map {
            None => 1.0,
            Some(map) => map.score(&(self.base.inverse() * p)),
        }
    }

    /// The best manipulability the map records near a world point (1 without a map).
    pub fn map_manipulability(&self, p: &Point3<f64>) -> f64 {
        match self.reach_map {
            None => 1.0,
            Some(map) => map
                .voxel_at(&(self.base.inverse() * p))
                .map_or(0.0, |v| v.manipulability),
        }
    }

    /// The first joint's axis in the world when it is revolute (from the Jacobian's first
    /// column at the middle of the ranges: angular part `w`, linear part `w × (tool − a)`).
    fn first_axis(&self) -> Option<Axis> {
        let (pose, j) = self.tool_jacobian(&self.middle()).ok()?;
        if j.ncols() == 0 {
            return None;
        }
        let w: Vector3<f64> = j.fixed_view::<3, 1>(3, 0).into_owned();
        let v: Vector3<f64> = j.fixed_view::<3, 1>(0, 0).into_owned();
        if w.norm() < 1e-9 {
            return None;
        }
        // v = w × (p − a) ⇒ the component of (p − a) perpendicular to w is (v × w) / |w|².
        let p = Point3::from(pose.translation.vector);
        let a = p - v.cross(&w) / w.norm_squared();
        Some((w.normalize(), a))
    }

    #[allow(clippy::type_complexity)]
    fn estimate_reach(
        &self,
        samples: usize,
        seed: u64,
    ) -> Result<(Sphere, Option<(Point3<f64>, Vector3<f64>)>, ApproachPrior), MeetpointError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let kin = |source| MeetpointError::Kinematics { arm: "arm", source };
        let zero: Vec<f64> = self
            .kinematics
            .joint_limits()
            .iter()
            .map(|l| 0.0f64.clamp(l.lower, l.upper))
            .collect();
        // Poses and Jacobians through `forward_with_jacobian` (pure Rust for a `Chain`).
        // The joint vectors in one flat buffer (not one allocation kept per sample).
        let dof = self.dof();
        let mut qs = Vec::with_capacity((samples + 1) * dof);
        let mut poses = Vec::with_capacity(samples + 1);
        let mut sample = |q: &[f64]| -> Result<(), MeetpointError> {
            let (pose, j) = self.tool_jacobian(q).map_err(kin)?;
            qs.extend_from_slice(q);
            poses.push((pose, crate::objective::manipulability(&j)));
            Ok(())
        };
        sample(&zero)?;
        for _ in 0..samples {
            let q = self.random_q(&mut rng);
            sample(&q)?;
        }
        let points: Vec<Vector3<f64>> = poses.iter().map(|(p, _)| p.translation.vector).collect();
        // Bădoiu–Clarkson: move towards the farthest point by 1/(i+1); converges to the
        // minimum enclosing ball.
        let mut c: Vector3<f64> = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
        let farthest = |c: &Vector3<f64>| {
            let mut best = (-1.0, *c);
            for p in &points {
                let d = (p - c).norm_squared();
                if d > best.0 {
                    best = (d, *p);
                }
            }
            best.1
        };
        for i in 1..=200 {
            let f = farthest(&c);
            c += (f - c) / (i as f64 + 1.0);
        }
        let radius = (farthest(&c) - c).norm();
        if radius.is_nan() || radius <= 0.0 {
            return Err(MeetpointError::Invalid {
                what: "arm",
                reason: "the tool does not move, so the arm has no reach".into(),
            });
        }
        // A planar workspace: the sampled positions' covariance has a (numerically) zero
        // eigenvalue.
        let mean: Vector3<f64> = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
        let cov = points
            .iter()
            .map(|p| (p - mean) * (p - mean).transpose())
            .sum::<Matrix3<f64>>()
            / points.len() as f64;
        let eig = cov.symmetric_eigen();
        let (i, smallest) = eig
            .eigenvalues
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, v)| (i, *v))
            .unwrap_or((0, 1.0));
        let plane = (smallest <= 1e-12 * radius * radius).then(|| {
            let n: Vector3<f64> = eig.eigenvectors.column(i).into_owned();
            (Point3::from(mean), n.normalize())
        });
        let reach = Sphere::new(Point3::from(c), radius);
        let prior = ApproachPrior::from_samples(&reach, &poses, &qs, dof, self.first_axis());
        Ok((reach, plane, prior))
    }
}
