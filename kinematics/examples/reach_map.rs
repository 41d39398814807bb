//! Builds a reachability map, saves it, reads it back and reports its size and build time.
//!
//! ```text
//! cargo run --release -p kinematics --example reach_map -- --robot assets/robots/panda.urdf \
//!     --base panda_link0 --tip panda_hand_tcp --voxel 0.05 --out /tmp/panda.map --progress
//! ```
//!
//! Prints one JSON line `{"robot","voxel","directions","rolls","orientations","ik_attempts",
//! "solver","threads","reach_radius","reach_bound","voxels","tried_voxels","position_skipped",
//! "warm_start","position_check","reachable_voxels","solved_orientations","build_s","cpu_s",
//! "baseline","file_bytes","json_bytes","reloaded"}`: `tried_voxels` are those that meet the
//! proven reach bound (all of them with `--no-prune`), `position_skipped` those of them the
//! position check declared unreachable, `solved_orientations` the (voxel, orientation) pairs
//! with a verified solution, `cpu_s` the CPU seconds of the build (all threads), `baseline`
//! (with `--compare-baseline`; else null) `{"build_s","cpu_s","reachable_voxels",
//! "solved_orientations"}` of the per-voxel build run first in the same process, `file_bytes` the binary file's size
//! (`--out`), `json_bytes` the JSON file's (`--json-out`), `reloaded` whether the files read
//! back equal to the built map. `--progress` shows a progress bar on stderr (one line per 10%
//! when stderr is not a terminal). Bad arguments or files: one line on stderr, exit status 2.
//!
//! Measured build times and map sizes for the Panda, each with its command line, are in
//! `kinematics/RESULTS.md`.

mod common;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, ValueEnum};
use common::{ChainArgs, fail};
use kinematics::{IkStrategy, ReachabilityMap, ReachabilityOptions};
use serde_json::json;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Solver {
    /// The optimisation solver (bounded Levenberg-Marquardt) alone.
    Optimisation,
    /// KDL's LMA restarts alone.
    Kdl,
}

#[derive(Parser, Debug)]
#[command(
    name = "reach_map",
    about = "Build a reachability map and report its size and build time"
)]
struct Args {
    #[command(flatten)]
    chain: ChainArgs,
    /// Voxel edge in metres.
    #[arg(long, default_value_t = ReachabilityOptions::default().voxel_size)]
    voxel: f64,
    /// Approach directions (spherical Fibonacci lattice).
    #[arg(long, default_value_t = ReachabilityOptions::default().directions)]
    directions: usize,
    /// Roll angles about the tool axis per direction.
    #[arg(long, default_value_t = ReachabilityOptions::default().rolls)]
    rolls: usize,
    /// IK attempts per voxel and orientation.
    #[arg(long, default_value_t = ReachabilityOptions::default().ik_attempts)]
    ik_attempts: usize,
    /// Second-pass attempts per unsolved orientation, seeded from nearby solved ones.
    #[arg(long, default_value_t = ReachabilityOptions::default().neighbour_seeds)]
    neighbour_seeds: usize,
    /// IK solver.
    #[arg(long, value_enum, default_value = "optimisation")]
    solver: Solver,
    /// Seed of the IK restarts.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Also try the voxels outside the proven reach bound.
    #[arg(long)]
    no_prune: bool,
    /// Where to save the map (binary format).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Where to save the map as JSON.
    #[arg(long)]
    json_out: Option<PathBuf>,
    /// Show progress on stderr.
    #[arg(long)]
    progress: bool,
    /// Solve every voxel alone (no warm starts from the previous voxel of the row).
    #[arg(long)]
    no_warm_start: bool,
    /// No position check before the orientations.
    #[arg(long)]
    no_position_check: bool,
    /// Also build, in the same process and before the map, the baseline: the per-voxel build
    /// (no warm starts, no position check) with the same other options; reports its time,
    /// its reachable voxels and solved orientations.
    #[arg(long)]
    compare_baseline: bool,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let chain = match args.chain.load("reach_map") {
        Ok(chain) => chain,
        Err(code) => return code,
    };
    let options = ReachabilityOptions {
        voxel_size: args.voxel,
        directions: args.directions,
        rolls: args.rolls,
        ik_attempts: args.ik_attempts,
        neighbour_seeds: args.neighbour_seeds,
        ik_strategy: match args.solver {
            Solver::Optimisation => IkStrategy::Optimisation,
            Solver::Kdl => IkStrategy::Kdl,
        },
        rng_seed: args.seed,
        prune: !args.no_prune,
        progress: args.progress,
        warm_start: !args.no_warm_start,
        position_check: !args.no_position_check,
        ..ReachabilityOptions::default()
    };
    let mut baseline = serde_json::Value::Null;
    if args.compare_baseline {
        let per_voxel = ReachabilityOptions {
            warm_start: false,
            position_check: false,
            ..options.clone()
        };
        let (start, cpu) = (Instant::now(), cpu_s());
        let map = match ReachabilityMap::build(&chain, &per_voxel) {
            Ok(map) => map,
            Err(e) => return fail("reach_map", &e),
        };
        baseline = json!({
            "build_s": start.elapsed().as_secs_f64(),
            "cpu_s": cpu_s().zip(cpu).map(|(b, a)| b - a),
            "reachable_voxels": map.reachable_voxel_count(),
            "solved_orientations": solved(&map),
        });
    }
    let (start, cpu) = (Instant::now(), cpu_s());
    let (map, report) = match ReachabilityMap::build_with_report(&chain, &options) {
        Ok(built) => built,
        Err(e) => return fail("reach_map", &e),
    };
    let build_s = start.elapsed().as_secs_f64();
    let build_cpu_s = cpu_s().zip(cpu).map(|(b, a)| b - a);
    let mut reloaded = None;
    let mut sizes = [None, None];
    let files = [(&args.out, false), (&args.json_out, true)];
    for (slot, (path, json)) in sizes.iter_mut().zip(files) {
        let Some(path) = path else { continue };
        let saved = if json {
            map.save_json(path)
        } else {
            map.save(path)
        };
        if let Err(e) = saved {
            return fail("reach_map", &e);
        }
        let back = if json {
            ReachabilityMap::load_json(path)
        } else {
            ReachabilityMap::load(path)
        };
        match back {
            Ok(back) => reloaded = Some(reloaded.unwrap_or(true) && back == map),
            Err(e) => return fail("reach_map", &e),
        }
        *slot = std::fs::metadata(path).ok().map(|m| m.len());
    }
    let bound = map.reach_bound();
    println!(
        "{}",
        json!({
            "robot": args.chain.robot_name(),
            "voxel": args.voxel,
            "directions": map.directions(),
            "rolls": map.rolls(),
            "orientations": map.orientation_count(),
            "ik_attempts": args.ik_attempts,
            "neighbour_seeds": args.neighbour_seeds,
            "solver": args.solver.to_possible_value().map(|v| v.get_name().to_owned()),
            "threads": rayon::current_num_threads(),
            "reach_radius": map.reach_radius(),
            "reach_bound": {
                "centre": [bound.centre.x, bound.centre.y, bound.centre.z],
                "radius": bound.radius,
            },
            "voxels": map.voxels().len(),
            "tried_voxels": report.tried_voxels,
            "position_skipped": report.position_skipped.len(),
            "warm_start": options.warm_start,
            "position_check": options.position_check,
            "reachable_voxels": map.reachable_voxel_count(),
            "solved_orientations": solved(&map),
            "build_s": build_s,
            "cpu_s": build_cpu_s,
            "baseline": baseline,
            "file_bytes": sizes[0],
            "json_bytes": sizes[1],
            "reloaded": reloaded,
        })
    );
    ExitCode::SUCCESS
}

/// CPU time of this process's threads so far (the sum of the first field of
/// `/proc/self/task/*/schedstat`, nanoseconds on the CPU), in seconds; `None` where that is
/// not readable (not Linux). The rayon pool's threads live as long as the process, so the
/// difference of two readings is the CPU time in between.
fn cpu_s() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

/// The (voxel, orientation) pairs with a verified solution.
fn solved(map: &ReachabilityMap) -> u64 {
    map.voxels()
        .iter()
        .map(|v| u64::from(v.reachable_orientations))
        .sum()
}
