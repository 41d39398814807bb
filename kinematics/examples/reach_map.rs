//! Builds a reachability map, saves it, reads it back and reports its size and build time.
//!
//! ```text
//! cargo run --release -p kinematics --example reach_map -- --robot assets/robots/panda.urdf \
//!     --base panda_link0 --tip panda_hand_tcp --voxel 0.05 --out /tmp/panda.map --progress
//! ```
//!
//! Prints one JSON line `{"robot","voxel","directions","rolls","orientations","ik_attempts",
//! "solver","threads","reach_radius","reach_bound","voxels","tried_voxels","reachable_voxels",
//! "solved_orientations","build_s","file_bytes","json_bytes","reloaded"}`: `tried_voxels` are
//! those that meet the
//! proven reach bound (all of them with `--no-prune`), `solved_orientations` the (voxel,
//! orientation) pairs with a verified solution, `file_bytes` the binary file's size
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
        ..ReachabilityOptions::default()
    };
    let start = Instant::now();
    let map = match ReachabilityMap::build(&chain, &options) {
        Ok(map) => map,
        Err(e) => return fail("reach_map", &e),
    };
    let build_s = start.elapsed().as_secs_f64();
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
    let tried = (0..map.voxels().len())
        .filter(|&i| !options.prune || map.meets_bound(i))
        .count();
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
            "tried_voxels": tried,
            "reachable_voxels": map.reachable_voxel_count(),
            "solved_orientations": map
                .voxels()
                .iter()
                .map(|v| u64::from(v.reachable_orientations))
                .sum::<u64>(),
            "build_s": build_s,
            "file_bytes": sizes[0],
            "json_bytes": sizes[1],
            "reloaded": reloaded,
        })
    );
    ExitCode::SUCCESS
}
