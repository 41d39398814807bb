//! `relay reach build SCENARIO --robot ID -o FILE`: builds the reachability map of a scenario
//! robot's chain (`base_link` to `tip_link`, in the base link's frame) and writes it in the
//! binary format, for the robot's `reach_map` key (see the scenario module's docs). Prints one
//! line: voxels, reachable voxels, orientations, build time and the file (`--json`: one JSON
//! object `{"robot","file","voxel","orientations","voxels","tried_voxels","reachable_voxels",
//! "build_s"}`). Bad input (the scenario, an unknown robot, unusable options, an unwritable
//! file) is exit 2.
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use kinematics::{Chain, ReachabilityMap, ReachabilityOptions};
use relay::scenario::Scenario;

use crate::exit::CmdResult;

/// Arguments of `relay reach`.
#[derive(Debug, Args)]
pub struct ReachArgs {
    #[command(subcommand)]
    pub command: ReachCommand,
}

/// What `relay reach` does.
#[derive(Debug, Subcommand)]
pub enum ReachCommand {
    /// Build a robot's reachability map and write it (binary format).
    Build(BuildArgs),
}

/// Arguments of `relay reach build`.
#[derive(Debug, Args)]
pub struct BuildArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// The robot's id in the scenario.
    #[arg(long)]
    pub robot: String,
    /// Where to write the map.
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    pub out: PathBuf,
    /// Voxel edge in metres.
    #[arg(long, default_value_t = ReachabilityOptions::default().voxel_size)]
    pub voxel: f64,
    /// Approach directions (spherical Fibonacci lattice).
    #[arg(long, default_value_t = ReachabilityOptions::default().directions)]
    pub directions: usize,
    /// Roll angles about the tool axis per direction.
    #[arg(long, default_value_t = ReachabilityOptions::default().rolls)]
    pub rolls: usize,
    /// Seed of the IK restarts (the same seed, the same map).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Show progress on stderr.
    #[arg(long)]
    pub progress: bool,
    /// Print one JSON object instead of the summary line.
    #[arg(long)]
    pub json: bool,
}

/// Runs `relay reach`.
pub fn run(args: &ReachArgs) -> CmdResult {
    match &args.command {
        ReachCommand::Build(b) => build(b),
    }
}

fn build(args: &BuildArgs) -> CmdResult {
    let scenario = Scenario::load(&args.scenario)?;
    let Some(robot) = scenario.robots.iter().find(|r| r.id == args.robot) else {
        let known: Vec<&str> = scenario.robots.iter().map(|r| r.id.as_str()).collect();
        bail!(
            "--robot: no robot '{}' in {} (robots: {})",
            args.robot,
            args.scenario.display(),
            known.join(", ")
        );
    };
    let chain = Chain::from_urdf_file(&robot.urdf, &robot.base_link, &robot.tip_link)
        .with_context(|| format!("robot '{}' ({})", robot.id, robot.urdf.display()))?;
    let options = ReachabilityOptions {
        voxel_size: args.voxel,
        directions: args.directions,
        rolls: args.rolls,
        rng_seed: args.seed,
        progress: args.progress,
        ..ReachabilityOptions::default()
    };
    let start = Instant::now();
    let (map, report) = ReachabilityMap::build_with_report(&chain, &options)?;
    let build_s = start.elapsed().as_secs_f64();
    map.save(&args.out)?;
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "robot": robot.id,
                "file": args.out,
                "voxel": map.voxel_size(),
                "orientations": map.orientation_count(),
                "voxels": map.voxels().len(),
                "tried_voxels": report.tried_voxels,
                "reachable_voxels": map.reachable_voxel_count(),
                "build_s": build_s,
            })
        );
    } else {
        println!(
            "{}: {} of {} voxels reachable ({} tried, {} orientations, {} m), {:.1} s -> {}",
            robot.id,
            map.reachable_voxel_count(),
            map.voxels().len(),
            report.tried_voxels,
            map.orientation_count(),
            map.voxel_size(),
            build_s,
            args.out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
