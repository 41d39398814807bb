//! Time parametrisation: the analytic durations, limits respected by finite differences of the
//! samples, joints synchronised on the straight segment, typed errors, the `{t, q}` wire form,
//! and a property test over random paths and limits.
mod common;
use motion::Path;
use motion::timing::{Acceleration, TimedState, TimingError, TimingLimits, Trajectory};
use proptest::prelude::*;

fn path(dim: usize, data: &[f64]) -> Path {
    Path::from_flat(dim, data.to_vec()).unwrap()
}

fn one_joint(d: f64, v: f64, a: f64) -> Trajectory {
    let limits = TimingLimits::new(vec![v], Acceleration::Uniform(a)).unwrap();
    Trajectory::from_path(&path(1, &[0.3, 0.3 + d]), &limits, 1.0).unwrap()
}

/// Each joint's own minimum rest-to-rest time for distance `d`.
fn min_time(d: f64, v: f64, a: f64) -> f64 {
    if d == 0.0 {
        0.0
    } else if d > v * v / a {
        d / v + v / a
    } else {
        2.0 * (d / a).sqrt()
    }
}

/// Checks the samples' finite-difference velocities and accelerations against the limits
/// (relative tolerance for rounding) and returns the largest ratios seen.
fn check_limits(samples: &[TimedState], limits: &TimingLimits) -> (f64, f64) {
    let (mut worst_v, mut worst_a) = (0.0f64, 0.0f64);
    let n = limits.dim();
    let vel = |k: usize, i: usize| {
        (samples[k + 1].q[i] - samples[k].q[i]) / (samples[k + 1].t - samples[k].t)
    };
    for k in 0..samples.len().saturating_sub(1) {
        assert!(samples[k + 1].t > samples[k].t, "times increase at {k}");
        for i in 0..n {
            let r = vel(k, i).abs() / limits.velocity()[i];
            assert!(
                r <= 1.0 + 1e-6,
                "joint {i} at t = {}: {r} x vmax",
                samples[k].t
            );
            worst_v = worst_v.max(r);
        }
    }
    for k in 0..samples.len().saturating_sub(2) {
        let h = 0.5 * (samples[k + 2].t - samples[k].t);
        for i in 0..n {
            let acc = (vel(k + 1, i) - vel(k, i)) / h;
            let r = acc.abs() / limits.acceleration()[i];
            assert!(
                r <= 1.0 + 1e-4,
                "joint {i} at t = {}: {r} x amax",
                samples[k].t
            );
            worst_a = worst_a.max(r);
        }
    }
    (worst_v, worst_a)
}

#[test]
fn one_joint_trapezoid_and_triangle_durations() {
    // d > v^2/a: trapezoid, d/v + v/a.
    let t = one_joint(2.0, 1.0, 2.0);
    assert!((t.duration() - (2.0 / 1.0 + 1.0 / 2.0)).abs() < 1e-12);
    // d < v^2/a: triangle, 2 sqrt(d/a).
    let t = one_joint(0.1, 1.0, 2.0);
    assert!((t.duration() - 2.0 * (0.1f64 / 2.0).sqrt()).abs() < 1e-12);
    // The boundary d = v^2/a: both formulas agree (2 v/a).
    let t = one_joint(0.5, 1.0, 2.0);
    assert!((t.duration() - 1.0).abs() < 1e-12);
    // Moving backwards takes as long.
    let back = {
        let limits = TimingLimits::new(vec![1.0], Acceleration::Uniform(2.0)).unwrap();
        Trajectory::from_path(&path(1, &[2.0, 0.0]), &limits, 1.0).unwrap()
    };
    assert!((back.duration() - 2.5).abs() < 1e-12);
    // Halving the velocity: d/(v/2) + (v/2)/a.
    let limits = TimingLimits::new(vec![1.0], Acceleration::Uniform(2.0)).unwrap();
    let slow = Trajectory::from_path(&path(1, &[0.0, 2.0]), &limits, 0.5).unwrap();
    assert!((slow.duration() - (4.0 + 0.25)).abs() < 1e-12);
}

#[test]
fn trapezoid_reaches_the_velocity_limit_and_the_triangle_does_not() {
    let t = one_joint(2.0, 1.0, 2.0);
    let (v, a) = check_limits(
        &t.sample(0.001).unwrap(),
        &TimingLimits::new(vec![1.0], Acceleration::Uniform(2.0)).unwrap(),
    );
    assert!(v > 0.999 && a > 0.99, "{v} {a}");
    assert!((t.velocity_at(1.25).unwrap()[0] - 1.0).abs() < 1e-12);
    let t = one_joint(0.1, 1.0, 2.0);
    let peak = t.velocity_at(t.duration() / 2.0).unwrap()[0];
    assert!((peak - (2.0f64 * 0.1).sqrt()).abs() < 1e-12 && peak < 1.0);
}

#[test]
fn joints_are_synchronised_on_the_straight_segment() {
    // Joint 0 moves 2 rad at 1 rad/s (alone: 2/1 + 1/2 = 2.5 s), joint 1 moves 0.5 rad at
    // 2 rad/s (alone a triangle, 2 sqrt(0.5/2) = 1 s). Joint 0 sets Δ = 2.5 s.
    let limits = TimingLimits::new(vec![1.0, 2.0], Acceleration::Uniform(2.0)).unwrap();
    let p = path(2, &[0.0, 0.0, 2.0, 0.5]);
    let t = Trajectory::from_path(&p, &limits, 1.0).unwrap();
    assert!((t.duration() - 2.5).abs() < 1e-12);
    assert_eq!(t.segment_durations().len(), 1);
    for k in 0..=100 {
        let time = 2.5 * f64::from(k) / 100.0;
        let q = t.position_at(time).unwrap();
        // Both joints are at the same fraction of their motion: on the straight edge.
        assert!((q[0] / 2.0 - q[1] / 0.5).abs() < 1e-12, "t = {time}: {q:?}");
        let v = t.velocity_at(time).unwrap();
        assert!(v[0].abs() <= 1.0 + 1e-12 && v[1].abs() <= 2.0 + 1e-12);
    }
    // Both start and stop together.
    assert_eq!(t.velocity_at(0.0).unwrap(), vec![0.0, 0.0]);
    assert_eq!(t.velocity_at(2.5).unwrap(), vec![0.0, 0.0]);
    assert_eq!(t.position_at(2.5).unwrap(), vec![2.0, 0.5]);

    // When different joints bind speed and acceleration, Δ exceeds each joint's own time but
    // both limits hold: joint 0 is fast but weak, joint 1 slow but strong.
    let limits =
        TimingLimits::new(vec![10.0, 0.5], Acceleration::PerJoint(vec![0.5, 10.0])).unwrap();
    let p = path(2, &[0.0, 0.0, 1.0, 1.0]);
    let t = Trajectory::from_path(&p, &limits, 1.0).unwrap();
    let own = min_time(1.0, 10.0, 0.5).max(min_time(1.0, 0.5, 10.0));
    assert!(t.duration() > own, "{} vs {own}", t.duration());
    let (v, a) = check_limits(&t.sample(0.001).unwrap(), &limits);
    assert!(
        v > 0.999 && a > 0.99,
        "{v} {a}: the limits are reached, not undercut"
    );
}

#[test]
fn every_waypoint_is_a_stop_and_segments_add_up() {
    let limits = TimingLimits::new(
        vec![1.0, 1.5, 0.8],
        Acceleration::PerJoint(vec![2.0, 1.0, 3.0]),
    )
    .unwrap();
    let p = path(
        3,
        &[
            0.0, 0.0, 0.0, //
            1.0, -0.5, 0.2, //
            1.0, -0.5, 0.2, // a repeated waypoint: a segment of 0 s
            -0.3, 0.4, 1.1, //
        ],
    );
    let t = Trajectory::from_path(&p, &limits, 0.8).unwrap();
    let d = t.segment_durations();
    assert_eq!(d.len(), 3);
    assert_eq!(d[1], 0.0);
    assert!((d.iter().sum::<f64>() - t.duration()).abs() < 1e-12);
    let times = t.waypoint_times();
    let samples = t.sample(0.01).unwrap();
    for (tw, q) in times.iter().zip(p.states()) {
        assert_eq!(t.velocity_at(*tw).unwrap(), vec![0.0; 3]);
        assert!(
            samples.iter().any(|s| s.t == *tw && s.q == q),
            "waypoint at {tw}"
        );
    }
    // The repeated waypoint appears once.
    assert_eq!(samples.iter().filter(|s| s.t == times[1]).count(), 1);
    let last = samples.last().unwrap();
    assert_eq!((last.t, last.q.as_slice()), (t.duration(), p.state(3)));
    // 0, 0.01, 0.02, ... are all there (except those within 1 µs of a waypoint).
    let grid = (t.duration() / 0.01).ceil() as usize;
    assert!(
        samples.len() >= grid && samples.len() <= grid + times.len() + 1,
        "{} samples, grid {grid}, times {times:?}",
        samples.len()
    );
    let scaled = TimingLimits::new(
        limits.velocity().iter().map(|v| v * 0.8).collect(),
        Acceleration::PerJoint(limits.acceleration().to_vec()),
    )
    .unwrap();
    check_limits(&samples, &scaled);
}

#[test]
fn limits_from_the_urdf_and_missing_velocities() {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
    let chain = kinematics::Chain::from_urdf_file(urdf, "panda_link0", "panda_link8").unwrap();
    let limits = TimingLimits::from_chain(&chain, Acceleration::Uniform(3.0), None).unwrap();
    assert_eq!(limits.dim(), 7);
    assert_eq!(
        limits.velocity(),
        chain
            .limits()
            .iter()
            .map(|l| l.velocity)
            .collect::<Vec<_>>()
    );
    assert!(limits.velocity().iter().all(|v| *v > 0.0));

    let mut raw = chain.limits().to_vec();
    raw[2].velocity = 0.0;
    let names = chain.joint_names();
    let e =
        TimingLimits::from_joint_limits(&raw, names, Acceleration::Uniform(3.0), None).unwrap_err();
    assert_eq!(
        e,
        TimingError::MissingVelocityLimit {
            joint: 2,
            name: names[2].clone()
        }
    );
    assert!(e.to_string().contains(&names[2]), "{e}");
    let with_default =
        TimingLimits::from_joint_limits(&raw, names, Acceleration::Uniform(3.0), Some(0.7))
            .unwrap();
    assert_eq!(with_default.velocity()[2], 0.7);
    assert_eq!(
        TimingLimits::from_joint_limits(&raw, names, Acceleration::Uniform(3.0), Some(-1.0)),
        Err(TimingError::BadDefaultVelocity(-1.0))
    );
}

#[test]
fn bad_input_is_a_typed_error() {
    use Acceleration::{PerJoint, Uniform};
    assert!(matches!(
        TimingLimits::new(vec![1.0, 0.0], Uniform(1.0)),
        Err(TimingError::NonPositiveLimit {
            what: "velocity limit",
            joint: 1,
            ..
        })
    ));
    assert!(matches!(
        TimingLimits::new(vec![1.0, -2.0], Uniform(1.0)),
        Err(TimingError::NonPositiveLimit { joint: 1, .. })
    ));
    assert!(matches!(
        TimingLimits::new(vec![1.0, 1.0], PerJoint(vec![1.0, f64::NAN])),
        Err(TimingError::NonFinite {
            what: "acceleration limit",
            index: 1
        })
    ));
    assert!(matches!(
        TimingLimits::new(vec![1.0, 1.0], Uniform(0.0)),
        Err(TimingError::NonPositiveLimit {
            what: "acceleration limit",
            joint: 0,
            ..
        })
    ));
    assert!(matches!(
        TimingLimits::new(vec![1.0, 1.0], PerJoint(vec![1.0])),
        Err(TimingError::DimensionMismatch {
            expected: 2,
            got: 1,
            ..
        })
    ));
    let limits = TimingLimits::new(vec![1.0, 1.0], Uniform(1.0)).unwrap();
    assert!(matches!(
        Trajectory::from_path(&path(3, &[0.0; 6]), &limits, 1.0),
        Err(TimingError::DimensionMismatch {
            expected: 2,
            got: 3,
            ..
        })
    ));
    assert_eq!(
        Trajectory::from_path(&path(2, &[0.0, 0.0, 1.0, f64::NAN]), &limits, 1.0),
        Err(TimingError::NonFinite {
            what: "path",
            index: 3
        })
    );
    assert_eq!(
        Trajectory::from_path(&path(2, &[]), &limits, 1.0),
        Err(TimingError::EmptyPath)
    );
    for scale in [0.0, -0.5, 1.5, f64::NAN] {
        assert!(matches!(
            Trajectory::from_path(&path(2, &[0.0; 4]), &limits, scale),
            Err(TimingError::BadVelocityScale(_))
        ));
    }
    let t = Trajectory::from_path(&path(2, &[0.0, 0.0, 1.0, 1.0]), &limits, 1.0).unwrap();
    for dt in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert!(matches!(t.sample(dt), Err(TimingError::BadTimeStep(_))));
    }
    assert!(matches!(
        t.sample(1e-12),
        Err(TimingError::TooManySamples { .. })
    ));
    assert!(matches!(
        t.position_at(f64::NAN),
        Err(TimingError::NonFinite { what: "time", .. })
    ));
    // Out of range times clamp to the ends.
    assert_eq!(t.position_at(-1.0).unwrap(), vec![0.0, 0.0]);
    assert_eq!(t.position_at(1e9).unwrap(), vec![1.0, 1.0]);
}

#[test]
fn timed_states_serialise_as_t_and_q() {
    let s = TimedState {
        t: 0.25,
        q: vec![1.0, -2.5],
    };
    let json = serde_json::to_string(&s).unwrap();
    assert_eq!(json, r#"{"t":0.25,"q":[1.0,-2.5]}"#);
    let back: TimedState = serde_json::from_str(&json).unwrap();
    assert_eq!(back, s);
    assert!(serde_json::from_str::<TimedState>(r#"{"t":0.25,"q":[1.0],"v":[0.0]}"#).is_err());
    // A whole trajectory as the plan file's `trajectory: [{t, q}]`.
    let limits = TimingLimits::new(vec![1.0], Acceleration::Uniform(1.0)).unwrap();
    let t = Trajectory::from_path(&path(1, &[0.0, 1.0]), &limits, 1.0).unwrap();
    let v: serde_json::Value = serde_json::to_value(t.sample(0.5).unwrap()).unwrap();
    assert_eq!(v[0], serde_json::json!({"t": 0.0, "q": [0.0]}));
    assert_eq!(v.as_array().unwrap().len(), 5);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    /// Over random paths and limits: the segments add up, each lasts at least its slowest
    /// joint's own time, the samples hold every waypoint and keep within the limits, and every
    /// sample lies on its segment's straight edge.
    #[test]
    fn random_paths_respect_their_limits(
        dim in 1usize..4,
        raw in prop::collection::vec(-2.0f64..2.0, 2 * 4..6 * 4),
        v in prop::collection::vec(0.2f64..3.0, 4),
        a in prop::collection::vec(0.2f64..8.0, 4),
        scale in 0.1f64..1.0,
    ) {
        let states = raw.len() / 4;
        let data: Vec<f64> = raw.chunks_exact(4).take(states).flat_map(|c| c[..dim].to_vec()).collect();
        let p = Path::from_flat(dim, data).unwrap();
        let limits = TimingLimits::new(v[..dim].to_vec(), Acceleration::PerJoint(a[..dim].to_vec())).unwrap();
        let t = Trajectory::from_path(&p, &limits, scale).unwrap();
        let d = t.segment_durations();
        prop_assert_eq!(d.len(), p.len() - 1);
        prop_assert!((d.iter().sum::<f64>() - t.duration()).abs() <= 1e-9 * t.duration().max(1.0));
        for (k, (qa, qb)) in p.states().zip(p.states().skip(1)).enumerate() {
            let own = (0..dim)
                .map(|i| min_time((qb[i] - qa[i]).abs(), scale * v[i], a[i]))
                .fold(0.0, f64::max);
            prop_assert!(d[k] >= own * (1.0 - 1e-12), "segment {}: {} < {}", k, d[k], own);
        }
        let dt = (t.duration() / 300.0).max(1e-3);
        let samples = t.sample(dt).unwrap();
        let times = t.waypoint_times();
        for (tw, q) in times.iter().zip(p.states()) {
            prop_assert!(samples.iter().any(|s| s.t == *tw && s.q == q));
        }
        let scaled = TimingLimits::new(
            limits.velocity().iter().map(|x| x * scale).collect(),
            Acceleration::PerJoint(limits.acceleration().to_vec()),
        ).unwrap();
        check_limits(&samples, &scaled);
        for s in &samples {
            let k = times.partition_point(|&x| x <= s.t).clamp(1, p.len() - 1) - 1;
            let (qa, qb) = (p.state(k), p.state(k + 1));
            // On the edge qa -> qb: one fraction for every moving joint, within [0, 1].
            let fr: Vec<f64> = (0..dim)
                .filter(|&i| (qb[i] - qa[i]).abs() > 1e-6)
                .map(|i| (s.q[i] - qa[i]) / (qb[i] - qa[i]))
                .collect();
            for f in &fr {
                prop_assert!((f - fr[0]).abs() < 1e-6 && (-1e-9..=1.0 + 1e-9).contains(f));
            }
        }
    }
}

/// A path planned in the scene, timed with the URDF's velocity limits: every sampled state lies
/// on a checked edge, so it is collision-free too.
#[test]
fn a_planned_path_timed_with_the_urdf_limits_stays_collision_free() {
    use motion::PlannerConfig;
    use motion::scene::plan_joint_motion;
    use std::sync::Arc;

    let world = common::planar_arm_and_post();
    let scene = Arc::new(world.into_scene());
    let mut config = PlannerConfig::new("AStarGrid").param("step", 0.2);
    config.simplify = true;
    let s = plan_joint_motion(
        &scene,
        "arm",
        &[-1.0, 0.3, 0.2],
        &[1.0, -0.3, -0.2],
        &config,
    )
    .unwrap();
    let path = s.outcome.exact_path().expect("an exact path");
    let chain = scene.world().chain("arm").unwrap();
    let limits = TimingLimits::from_chain(chain, Acceleration::Uniform(2.0), None).unwrap();
    let traj = Trajectory::from_path(path, &limits, 1.0).unwrap();
    assert_eq!(traj.segment_durations().len(), path.len() - 1);
    let samples = traj.sample(0.02).unwrap();
    for st in &samples {
        assert!(
            scene.is_valid("arm", &st.q).unwrap(),
            "t = {}: {:?}",
            st.t,
            st.q
        );
    }
    check_limits(&samples, &limits);
}
