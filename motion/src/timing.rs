//! Time parametrisation of a joint path: synchronised trapezoidal velocity profiles from the
//! joints' velocity limits (the URDF's) and acceleration limits (configured; URDF has none).
//!
//! # The profile
//!
//! Every segment `a -> b` of the path is a rest-to-rest motion: the arm stops at each waypoint
//! (the thesis's primitive motions, each with its own duration `Δ`, eq. 2.1.1). Within a
//! segment all joints move in proportion, `q(t) = a + s(t) (b - a)` with one scalar profile
//! `s` from 0 to 1, so the arm stays on the straight joint-space edge the planner checked for
//! collisions. `s` is a trapezoid (accelerate, cruise, decelerate) with the largest speed `V`
//! and acceleration `A` every joint allows, `V = min_i v_i / |b_i - a_i|` and
//! `A = min_i a_i / |b_i - a_i|` over the joints that move; it is a triangle (no cruise) when
//! the segment is too short to reach `V` (`V^2 > A`). The segment's duration is then
//!
//! ```text
//! Δ = 1/V + V/A      if V^2 <= A    (trapezoid)
//! Δ = 2 sqrt(1/A)    otherwise      (triangle)
//! ```
//!
//! For one joint moving `d` with limits `v`, `a` this is the familiar `d/v + v/a` when
//! `d > v^2/a`, else `2 sqrt(d/a)`. With several joints, the slowest joint sets `Δ` and every
//! other joint is scaled to its profile, finishing together; `Δ` is exactly the slowest
//! joint's own minimum time when one joint binds both speed and acceleration (always so when
//! the ratios `v_i / a_i` are equal, e.g. one acceleration for all joints and equal velocity
//! limits), and otherwise the shortest duration for which the proportional motion keeps every
//! joint within both limits (never shorter than any joint's own minimum time). A segment that
//! does not move lasts 0.
//!
//! `velocity_scale` in `(0, 1]` multiplies every velocity limit (accelerations stay).
//!
//! ```
//! use motion::Path;
//! use motion::timing::{Acceleration, TimingLimits, Trajectory};
//!
//! // One joint, 2 rad at 1 rad/s and 2 rad/s^2: 2/1 + 1/2 = 2.5 s.
//! let path = Path::from_flat(1, vec![0.0, 2.0]).unwrap();
//! let limits = TimingLimits::new(vec![1.0], Acceleration::Uniform(2.0)).unwrap();
//! let traj = Trajectory::from_path(&path, &limits, 1.0).unwrap();
//! assert!((traj.duration() - 2.5).abs() < 1e-12);
//! assert_eq!(traj.position_at(2.5).unwrap(), vec![2.0]);
//! let samples = traj.sample(0.1).unwrap();
//! assert_eq!(samples.last().unwrap().t, traj.duration());
//! ```
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::outcome::Path;

/// Errors of time parametrisation: bad limits, bad paths, bad sample steps.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TimingError {
    /// A path value, limit or time is NaN or infinite.
    #[error("{what}: value {index} is not finite")]
    NonFinite {
        /// What was passed.
        what: &'static str,
        /// The offending index (joint, or state * dim + joint for paths).
        index: usize,
    },
    /// A velocity or acceleration limit is zero or negative.
    #[error("{what} of joint {joint} must be > 0, not {value}")]
    NonPositiveLimit {
        /// `"velocity limit"` or `"acceleration limit"`.
        what: &'static str,
        /// The joint's index.
        joint: usize,
        /// The value given.
        value: f64,
    },
    /// The URDF gives no velocity limit for a joint (0) and the caller gave no default.
    #[error(
        "joint {joint} ('{name}') has no velocity limit in the URDF (velocity = 0); give a default velocity"
    )]
    MissingVelocityLimit {
        /// The joint's index in the chain.
        joint: usize,
        /// The joint's name.
        name: String,
    },
    /// The default velocity for joints without a URDF limit is not a positive number.
    #[error("the default velocity must be > 0, not {0}")]
    BadDefaultVelocity(f64),
    /// Vectors of different lengths.
    #[error("{what} has {got} values, expected {expected}")]
    DimensionMismatch {
        /// What was passed.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// `velocity_scale` outside `(0, 1]`.
    #[error("velocity_scale must be in (0, 1], not {0}")]
    BadVelocityScale(f64),
    /// A sample step that is not a positive finite number.
    #[error("the sample step dt must be a positive number of seconds, not {0}")]
    BadTimeStep(f64),
    /// A sample step so small that the samples would not fit in memory.
    #[error("sampling {duration} s every {dt} s gives more than {max} states")]
    TooManySamples {
        /// The trajectory's duration.
        duration: f64,
        /// The step asked for.
        dt: f64,
        /// The most samples `sample` returns.
        max: usize,
    },
    /// The path has no state.
    #[error("the path has no state")]
    EmptyPath,
}

/// The most states [`Trajectory::sample`] returns.
pub const MAX_SAMPLES: usize = 10_000_000;

/// Acceleration limits (the URDF has none): one value for every joint, or one per joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Acceleration {
    /// The same limit (rad/s² or m/s²) for every joint.
    Uniform(f64),
    /// One limit per joint.
    PerJoint(Vec<f64>),
}

/// Per-joint velocity and acceleration limits, all finite and positive.
#[derive(Debug, Clone, PartialEq)]
pub struct TimingLimits {
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
}

impl TimingLimits {
    /// Limits from velocity limits (one per joint) and acceleration limits.
    pub fn new(velocity: Vec<f64>, acceleration: Acceleration) -> Result<Self, TimingError> {
        let n = velocity.len();
        let acceleration = match acceleration {
            Acceleration::Uniform(a) => vec![a; n],
            Acceleration::PerJoint(a) => {
                if a.len() != n {
                    return Err(TimingError::DimensionMismatch {
                        what: "acceleration limits",
                        expected: n,
                        got: a.len(),
                    });
                }
                a
            }
        };
        for (what, values) in [
            ("velocity limit", &velocity),
            ("acceleration limit", &acceleration),
        ] {
            for (joint, &value) in values.iter().enumerate() {
                if !value.is_finite() {
                    return Err(TimingError::NonFinite { what, index: joint });
                }
                if value <= 0.0 {
                    return Err(TimingError::NonPositiveLimit { what, joint, value });
                }
            }
        }
        Ok(TimingLimits {
            velocity,
            acceleration,
        })
    }

    /// Limits from a chain's URDF joint limits ([`kinematics::Chain::limits`]). A joint whose
    /// URDF velocity is 0 (not given) takes `default_velocity`, or is an error naming it.
    ///
    /// ```
    /// use motion::timing::{Acceleration, TimingLimits};
    ///
    /// let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/planar_3link.urdf");
    /// let chain = kinematics::Chain::from_urdf_file(urdf, "base_link", "tool").unwrap();
    /// let limits = TimingLimits::from_chain(&chain, Acceleration::Uniform(2.0), None).unwrap();
    /// assert_eq!(limits.velocity(), &[1.0, 1.0, 1.0]);
    /// ```
    pub fn from_chain(
        chain: &kinematics::Chain,
        acceleration: Acceleration,
        default_velocity: Option<f64>,
    ) -> Result<Self, TimingError> {
        Self::from_joint_limits(
            chain.limits(),
            chain.joint_names(),
            acceleration,
            default_velocity,
        )
    }

    /// [`TimingLimits::from_chain`] from the limits and joint names themselves.
    pub fn from_joint_limits(
        limits: &[kinematics::JointLimit],
        names: &[String],
        acceleration: Acceleration,
        default_velocity: Option<f64>,
    ) -> Result<Self, TimingError> {
        if let Some(v) = default_velocity
            && !(v.is_finite() && v > 0.0)
        {
            return Err(TimingError::BadDefaultVelocity(v));
        }
        let velocity = limits
            .iter()
            .enumerate()
            .map(|(joint, l)| {
                if l.velocity == 0.0 {
                    default_velocity.ok_or_else(|| TimingError::MissingVelocityLimit {
                        joint,
                        name: names.get(joint).cloned().unwrap_or_default(),
                    })
                } else {
                    Ok(l.velocity)
                }
            })
            .collect::<Result<Vec<f64>, _>>()?;
        Self::new(velocity, acceleration)
    }

    /// Number of joints.
    pub fn dim(&self) -> usize {
        self.velocity.len()
    }

    /// Velocity limits.
    pub fn velocity(&self) -> &[f64] {
        &self.velocity
    }

    /// Acceleration limits.
    pub fn acceleration(&self) -> &[f64] {
        &self.acceleration
    }
}

/// One state of a sampled trajectory: the plan file's `{t, q}` (seconds, joint values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimedState {
    /// Time from the trajectory's start (s).
    pub t: f64,
    /// Joint values.
    pub q: Vec<f64>,
}

/// The normalised profile of one segment: `s` from 0 to 1 in `duration`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Profile {
    /// Start time of the segment in the trajectory.
    start: f64,
    /// The segment's duration Δ.
    duration: f64,
    /// Acceleration of `s`.
    accel: f64,
    /// Time spent accelerating (and decelerating).
    t_acc: f64,
    /// Peak speed of `s`.
    peak: f64,
}

impl Profile {
    /// `(s, ds/dt)` at `tau` in `[0, duration]`.
    fn eval(&self, tau: f64) -> (f64, f64) {
        if self.duration <= 0.0 {
            return (1.0, 0.0);
        }
        let tau = tau.clamp(0.0, self.duration);
        let (a, ta) = (self.accel, self.t_acc);
        if tau <= ta {
            (0.5 * a * tau * tau, a * tau)
        } else if tau < self.duration - ta {
            (0.5 * a * ta * ta + self.peak * (tau - ta), self.peak)
        } else {
            let r = self.duration - tau;
            (1.0 - 0.5 * a * r * r, a * r)
        }
    }
}

/// A timed trajectory: the path's waypoints, each segment's rest-to-rest profile and duration.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    waypoints: Path,
    profiles: Vec<Profile>,
}

impl Trajectory {
    /// Times `path` with `limits`, velocities scaled by `velocity_scale` in `(0, 1]` (see the
    /// module docs for the profile).
    pub fn from_path(
        path: &Path,
        limits: &TimingLimits,
        velocity_scale: f64,
    ) -> Result<Self, TimingError> {
        if !(velocity_scale.is_finite() && velocity_scale > 0.0 && velocity_scale <= 1.0) {
            return Err(TimingError::BadVelocityScale(velocity_scale));
        }
        if path.dim() != limits.dim() {
            return Err(TimingError::DimensionMismatch {
                what: "the path's states",
                expected: limits.dim(),
                got: path.dim(),
            });
        }
        if path.is_empty() {
            return Err(TimingError::EmptyPath);
        }
        if let Some(index) = path.as_flat().iter().position(|x| !x.is_finite()) {
            return Err(TimingError::NonFinite {
                what: "path",
                index,
            });
        }
        let mut profiles = Vec::with_capacity(path.len().saturating_sub(1));
        let mut start = 0.0;
        for (a, b) in path.states().zip(path.states().skip(1)) {
            let (mut v, mut acc) = (f64::INFINITY, f64::INFINITY);
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                let d = (y - x).abs();
                if d > 0.0 {
                    v = v.min(velocity_scale * limits.velocity[i] / d);
                    acc = acc.min(limits.acceleration[i] / d);
                }
            }
            let p = if v.is_infinite() {
                Profile {
                    start,
                    duration: 0.0,
                    accel: 0.0,
                    t_acc: 0.0,
                    peak: 0.0,
                }
            } else if v * v <= acc {
                // Trapezoid: accelerate to v, cruise, decelerate.
                let t_acc = v / acc;
                Profile {
                    start,
                    duration: 1.0 / v + t_acc,
                    accel: acc,
                    t_acc,
                    peak: v,
                }
            } else {
                // Triangle: v is never reached.
                let t_acc = (1.0 / acc).sqrt();
                Profile {
                    start,
                    duration: 2.0 * t_acc,
                    accel: acc,
                    t_acc,
                    peak: acc * t_acc,
                }
            };
            start += p.duration;
            profiles.push(p);
        }
        Ok(Trajectory {
            waypoints: path.clone(),
            profiles,
        })
    }

    /// The waypoints (the path), where the arm is at rest.
    pub fn waypoints(&self) -> &Path {
        &self.waypoints
    }

    /// Each segment's duration Δ (s), in path order: one per pair of consecutive waypoints.
    pub fn segment_durations(&self) -> Vec<f64> {
        self.profiles.iter().map(|p| p.duration).collect()
    }

    /// The time (s) at which each waypoint is reached: `0`, then the running sums of the Δs.
    pub fn waypoint_times(&self) -> Vec<f64> {
        std::iter::once(0.0)
            .chain(self.profiles.iter().map(|p| p.start + p.duration))
            .collect()
    }

    /// Total duration (s): the sum of the segment durations.
    pub fn duration(&self) -> f64 {
        self.profiles.last().map_or(0.0, |p| p.start + p.duration)
    }

    /// The segment holding time `t` (clamped to the trajectory) and the time into it.
    fn locate(&self, t: f64) -> Result<Option<(usize, f64)>, TimingError> {
        if !t.is_finite() {
            return Err(TimingError::NonFinite {
                what: "time",
                index: 0,
            });
        }
        if self.profiles.is_empty() {
            return Ok(None);
        }
        let t = t.clamp(0.0, self.duration());
        // The last segment starting at or before t.
        let i = self
            .profiles
            .partition_point(|p| p.start <= t)
            .saturating_sub(1);
        Ok(Some((i, t - self.profiles[i].start)))
    }

    /// Joint values at time `t` (s), exact from the profiles; before 0 the start, after the end
    /// the last waypoint. NaN or infinite `t` is an error.
    pub fn position_at(&self, t: f64) -> Result<Vec<f64>, TimingError> {
        let Some((i, tau)) = self.locate(t)? else {
            return Ok(self.waypoints.state(0).to_vec());
        };
        let p = &self.profiles[i];
        let (a, b) = (self.waypoints.state(i), self.waypoints.state(i + 1));
        if tau >= p.duration {
            return Ok(b.to_vec());
        }
        let (s, _) = p.eval(tau);
        Ok(a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect())
    }

    /// Joint velocities at time `t` (s), exact from the profiles (0 at every waypoint).
    pub fn velocity_at(&self, t: f64) -> Result<Vec<f64>, TimingError> {
        let Some((i, tau)) = self.locate(t)? else {
            return Ok(vec![0.0; self.waypoints.dim()]);
        };
        let p = &self.profiles[i];
        let (a, b) = (self.waypoints.state(i), self.waypoints.state(i + 1));
        let (_, ds) = p.eval(tau);
        Ok(a.iter().zip(b).map(|(x, y)| ds * (y - x)).collect())
    }

    /// States every `dt` seconds (at `0, dt, 2 dt, ...`), plus every waypoint at the time it is
    /// reached and the last waypoint at the end, in time order; a sample closer than 1 µs to
    /// a waypoint is replaced by the waypoint. Waypoints are given exactly, as in the path.
    ///
    /// ```
    /// use motion::Path;
    /// use motion::timing::{Acceleration, TimingLimits, Trajectory};
    ///
    /// let path = Path::from_flat(2, vec![0.0, 0.0, 1.0, 0.5, 1.0, 1.0]).unwrap();
    /// let limits = TimingLimits::new(vec![1.0, 2.0], Acceleration::Uniform(4.0)).unwrap();
    /// let traj = Trajectory::from_path(&path, &limits, 0.5).unwrap();
    /// let samples = traj.sample(0.05).unwrap();
    /// let json = serde_json::to_string(&samples[0]).unwrap();
    /// assert_eq!(json, r#"{"t":0.0,"q":[0.0,0.0]}"#);
    /// for (t, q) in traj.waypoint_times().iter().zip(path.states()) {
    ///     assert!(samples.iter().any(|s| s.t == *t && s.q == q));
    /// }
    /// ```
    pub fn sample(&self, dt: f64) -> Result<Vec<TimedState>, TimingError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(TimingError::BadTimeStep(dt));
        }
        let total = self.duration();
        let count = total / dt;
        if count + self.waypoints.len() as f64 > MAX_SAMPLES as f64 {
            return Err(TimingError::TooManySamples {
                duration: total,
                dt,
                max: MAX_SAMPLES,
            });
        }
        const CLOSE: f64 = 1e-6;
        let times = self.waypoint_times();
        let mut out = Vec::with_capacity(count as usize + times.len() + 1);
        let mut k: u64 = 1;
        for (i, &tw) in times.iter().enumerate() {
            let q = self.waypoints.state(i).to_vec();
            // Two waypoints at one time (a segment that does not move) are one sample.
            if !out
                .last()
                .is_some_and(|s: &TimedState| s.t == tw && s.q == q)
            {
                out.push(TimedState { t: tw, q });
            }
            let Some(&next) = times.get(i + 1) else {
                break;
            };
            loop {
                let t = k as f64 * dt;
                if t >= next - CLOSE {
                    break;
                }
                k += 1;
                if t <= tw + CLOSE {
                    continue;
                }
                out.push(TimedState {
                    t,
                    q: self.position_at(t)?,
                });
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_is_continuous_at_its_phase_changes() {
        let path = Path::from_flat(1, vec![0.0, 3.0]).unwrap();
        let limits = TimingLimits::new(vec![1.0], Acceleration::Uniform(1.0)).unwrap();
        let traj = Trajectory::from_path(&path, &limits, 1.0).unwrap();
        // 3/1 + 1/1 = 4 s; accelerate for 1 s, cruise for 2 s.
        assert!((traj.duration() - 4.0).abs() < 1e-12);
        for t in [1.0, 3.0] {
            let before = traj.position_at(t - 1e-9).unwrap()[0];
            let after = traj.position_at(t + 1e-9).unwrap()[0];
            assert!((before - after).abs() < 1e-8);
        }
        assert!((traj.position_at(1.0).unwrap()[0] - 0.5).abs() < 1e-12);
        assert!((traj.position_at(2.0).unwrap()[0] - 1.5).abs() < 1e-12);
        assert!((traj.velocity_at(2.0).unwrap()[0] - 1.0).abs() < 1e-12);
        assert_eq!(traj.velocity_at(4.0).unwrap(), vec![0.0]);
    }

    #[test]
    fn a_single_state_lasts_zero() {
        let path = Path::from_flat(2, vec![0.5, 0.5]).unwrap();
        let limits = TimingLimits::new(vec![1.0, 1.0], Acceleration::Uniform(1.0)).unwrap();
        let traj = Trajectory::from_path(&path, &limits, 1.0).unwrap();
        assert_eq!(traj.duration(), 0.0);
        assert!(traj.segment_durations().is_empty());
        assert_eq!(
            traj.sample(0.1).unwrap(),
            vec![TimedState {
                t: 0.0,
                q: vec![0.5, 0.5]
            }]
        );
        assert_eq!(traj.position_at(3.0).unwrap(), vec![0.5, 0.5]);
    }
}
