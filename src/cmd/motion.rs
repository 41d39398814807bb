//! `relay motion SCENARIO --robot ID --to q1,q2,... | --to-pose x,y,z,roll,pitch,yaw`: plans one
//! arm in the scenario's scene (the other robots standing at their start configurations) with
//! the scenario's planner, times the path with the URDF's velocity limits and prints the timed
//! trajectory. Exit 0 with a path, 1 when none is found within the time limit, 2 on bad input
//! (an unknown robot, a wrong joint count, a start or goal in collision, an unreachable pose).
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use motion::scene::{PoseGoalOptions, PoseOutcome, Scene, plan_joint_motion, plan_pose_motion};
use motion::timing::{Acceleration, TimingLimits, Trajectory};
use motion::{Path, Solution};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use relay::scenario::Scenario;

use crate::exit::{CmdResult, EXIT_NO_PLAN};

/// Arguments of `relay motion`.
#[derive(Debug, Args)]
pub struct MotionArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// The robot to move (its id in the scenario).
    #[arg(long)]
    pub robot: String,
    /// Goal joint values, comma-separated (radians or metres).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        conflicts_with = "to_pose",
        required_unless_present = "to_pose"
    )]
    pub to: Option<Vec<f64>>,
    /// Goal tool pose in the world: x,y,z (metres), roll,pitch,yaw (radians, URDF's rpy).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub to_pose: Option<Vec<f64>>,
    /// Start joint values (default: the robot's start in the scenario).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub from: Option<Vec<f64>>,
    /// Override the planner (OMPL's class name, or AStarGrid).
    #[arg(long)]
    pub planner: Option<String>,
    /// Override the seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override the time limit (seconds).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Joint acceleration limit for the time parametrisation (rad/s² or m/s²; URDF has none).
    #[arg(long, default_value_t = 5.0)]
    pub acceleration: f64,
    /// Velocity for joints whose URDF gives none (rad/s or m/s); without it such a joint is
    /// an error.
    #[arg(long)]
    pub default_velocity: Option<f64>,
    /// Fraction of the velocity limits to use, in (0, 1].
    #[arg(long, default_value_t = 1.0)]
    pub velocity_scale: f64,
    /// Sampling period of the printed trajectory (seconds); every waypoint is included too.
    #[arg(long, default_value_t = 0.05)]
    pub dt: f64,
    /// Print one JSON object: `{"type":"motion","data":{"robot","outcome","planner","seed",
    /// "planning_ms","duration","waypoints","segment_durations","trajectory":[{"t","q"}]}}`.
    #[arg(long)]
    pub json: bool,
}

fn pairs_text(scene: &Scene, robot: &str, q: &[f64]) -> String {
    match scene.colliding_pairs(robot, q) {
        Ok(p) if !p.is_empty() => p
            .iter()
            .map(|(a, b)| format!("{a} with {b}"))
            .collect::<Vec<_>>()
            .join(", "),
        Ok(_) => "outside its joint limits".into(),
        Err(e) => e.to_string(),
    }
}

/// Runs `relay motion`.
pub fn run(args: &MotionArgs) -> CmdResult {
    super::numbers::check_seconds("--time-limit", args.time_limit)?;
    // The timing options are checked before anything is planned (not only when a path is
    // found).
    if !(args.acceleration.is_finite() && args.acceleration > 0.0) {
        bail!(
            "--acceleration: must be a positive number, not {}",
            args.acceleration
        );
    }
    if !(args.velocity_scale.is_finite() && args.velocity_scale > 0.0 && args.velocity_scale <= 1.0)
    {
        bail!(
            "--velocity-scale: must be in (0, 1], not {}",
            args.velocity_scale
        );
    }
    if !(args.dt.is_finite() && args.dt > 0.0) {
        bail!(
            "--dt: must be a positive number of seconds, not {}",
            args.dt
        );
    }
    if let Some(v) = args.default_velocity
        && !(v.is_finite() && v > 0.0)
    {
        bail!("--default-velocity: must be a positive number, not {v}");
    }
    for (flag, q) in [("--to", &args.to), ("--from", &args.from)] {
        if let Some(q) = q
            && let Some(j) = q.iter().position(|v| !v.is_finite())
        {
            bail!("{flag}: value {j} is {}, not a finite joint value", q[j]);
        }
    }
    let scenario = Scenario::load(&args.scenario)?;
    let file = args.scenario.display();
    let scene = Arc::new(scenario.build_scene()?);
    let robot = args.robot.as_str();
    let dof = scene
        .world()
        .dof(robot)
        .with_context(|| format!("{file}: --robot"))?;
    let start = match &args.from {
        Some(q) => q.clone(),
        None => scene.configuration(robot)?.to_vec(),
    };
    if start.len() != dof {
        bail!(
            "--from: robot '{robot}' has {dof} joints, got {} values",
            start.len()
        );
    }
    if !scene.is_valid(robot, &start)? {
        bail!(
            "{file}: the start of robot '{robot}' is not valid: {}",
            pairs_text(&scene, robot, &start)
        );
    }
    let mut config = scenario.planner.clone();
    if let Some(p) = &args.planner {
        config.name = p.clone();
    }
    if let Some(s) = args.seed {
        config.seed = s;
    }
    if let Some(t) = args.time_limit {
        config.time_limit = t;
    }
    config
        .validate()
        .with_context(|| format!("{file}: [planner]"))?;
    let began = Instant::now();
    let solution: Solution = match (&args.to, &args.to_pose) {
        (Some(goal), None) => {
            if goal.len() != dof {
                bail!(
                    "--to: robot '{robot}' has {dof} joints, got {} values",
                    goal.len()
                );
            }
            if !scene.is_valid(robot, goal)? {
                bail!(
                    "--to: the goal of robot '{robot}' is not valid: {}",
                    pairs_text(&scene, robot, goal)
                );
            }
            plan_joint_motion(&scene, robot, &start, goal, &config)
                .with_context(|| format!("{file}: [planner]"))?
        }
        (None, Some(p)) => {
            if p.len() != 6 || p.iter().any(|v| !v.is_finite()) {
                bail!("--to-pose: give six finite numbers x,y,z,roll,pitch,yaw");
            }
            let target = Isometry3::from_parts(
                Translation3::new(p[0], p[1], p[2]),
                UnitQuaternion::from_euler_angles(p[3], p[4], p[5]),
            );
            let options = PoseGoalOptions::default();
            match plan_pose_motion(&scene, robot, &start, &target, &options, &config)
                .with_context(|| format!("{file}: [planner]"))?
            {
                PoseOutcome::Planned(plan) => plan.solution,
                PoseOutcome::Unreachable { ik_calls } => bail!(
                    "--to-pose: the pose is out of reach of robot '{robot}' (no IK solution in \
                     {ik_calls} calls)"
                ),
                PoseOutcome::GoalsInCollision { goals } => bail!(
                    "--to-pose: every IK solution of robot '{robot}' found collides ({} \
                     solutions; the first: {})",
                    goals.len(),
                    goals
                        .first()
                        .map(|g| g
                            .pairs
                            .iter()
                            .map(|(a, b)| format!("{a} with {b}"))
                            .collect::<Vec<_>>()
                            .join(", "))
                        .unwrap_or_default()
                ),
            }
        }
        _ => bail!("give either --to or --to-pose"),
    };
    let planning_ms = began.elapsed().as_secs_f64() * 1e3;
    let chain = scene.world().chain(robot)?;
    let limits = TimingLimits::from_chain(
        chain,
        Acceleration::Uniform(args.acceleration),
        args.default_velocity,
    )
    .with_context(|| format!("robot '{robot}'"))?;
    let path: Option<&Path> = solution.outcome.exact_path();
    let trajectory = match path {
        Some(p) => Some(Trajectory::from_path(p, &limits, args.velocity_scale)?),
        None => None,
    };
    let samples = match &trajectory {
        Some(t) => t.sample(args.dt)?,
        None => Vec::new(),
    };
    let mut out = std::io::stdout().lock();
    if args.json {
        let data = serde_json::json!({
            "robot": robot,
            "outcome": solution.outcome.name(),
            "planner": config.name,
            "seed": config.seed,
            "planning_ms": planning_ms,
            "duration": trajectory.as_ref().map(Trajectory::duration),
            "waypoints": path.map(|p| p.states().map(<[f64]>::to_vec).collect::<Vec<_>>()),
            "segment_durations": trajectory.as_ref().map(Trajectory::segment_durations),
            "trajectory": samples,
        });
        crate::json::line(&mut out, "motion", data)?;
    } else {
        writeln!(
            out,
            "{robot}: {} with {} in {planning_ms:.2} ms",
            solution.outcome.name(),
            config.name
        )?;
        if let (Some(p), Some(t)) = (path, &trajectory) {
            writeln!(
                out,
                "{} waypoints, duration {:.3} s (segments: {})",
                p.len(),
                t.duration(),
                t.segment_durations()
                    .iter()
                    .map(|d| format!("{d:.3}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )?;
            for s in &samples {
                let q: Vec<String> = s.q.iter().map(|v| format!("{v:.5}")).collect();
                writeln!(out, "  t={:.3}  [{}]", s.t, q.join(", "))?;
            }
        }
    }
    out.flush()?;
    Ok(if path.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_NO_PLAN)
    })
}
