//! `relay bench meetpoint --pairs N --seed S [--json]`: meet points on random arm pairs of
//! Panda–Panda, Panda–Jaco2, Panda–LR Mate and Jaco2–LR Mate on one table, `meetpoint::solve`
//! with its defaults against the sampling baseline in the same process, and a dense ground
//! truth where neither found a handover (the whole method in [`meetpoint::bench`]). The robots'
//! URDFs are the repository's `assets/robots/`, built into the binary.
use std::io::Write;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use kinematics::Chain;
use meetpoint::bench::{BenchConfig, PAIR_TYPES, Robot, run_pair};

use crate::exit::CmdResult;

/// Arguments of `relay bench meetpoint`.
#[derive(Debug, Args)]
pub struct MeetpointBenchArgs {
    /// Random pairs per pair type (at least 1).
    #[arg(long, default_value_t = 50, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub pairs: usize,
    /// Seed of the pairs and of the baseline's draws (pair i's search runs with seed i).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// One JSON line per pair type, `{"type":"bench_meetpoint","data":{"pair","pairs",
    /// "feasible","found","success_rate","false_none","median_ms","p95_ms",
    /// "baseline_success_rate","baseline_median_ms"}}`; rates are of the feasible pairs,
    /// times of `solve` (and of the baseline) per pair, without building the arms.
    #[arg(long)]
    pub json: bool,
}

/// A robot's chain from the URDF built into the binary.
fn chain(robot: Robot) -> anyhow::Result<Chain> {
    let urdf = match robot {
        Robot::Panda => include_str!("../../assets/robots/panda.urdf"),
        Robot::Jaco2 => include_str!("../../assets/robots/jaco2_7dof.urdf"),
        Robot::LrMate => include_str!("../../assets/robots/lrmate200ic.urdf"),
    };
    let (base, tip) = robot.links();
    Chain::from_urdf_str(urdf, base, tip)
        .with_context(|| format!("assets/robots/{}", robot.urdf_file()))
}

/// Runs `relay bench meetpoint`.
pub fn run(args: &MeetpointBenchArgs) -> CmdResult {
    let config = BenchConfig::new(args.pairs, args.seed);
    let mut out = std::io::stdout().lock();
    for (g, t) in PAIR_TYPES {
        let (gc, tc) = (chain(g)?, chain(t)?);
        let name = format!("{}-{}", g.name(), t.name());
        let bar = super::progress::spinner(format!("{name}: {} pairs", args.pairs), args.json);
        let report = run_pair(&name, &gc, &tc, &config).with_context(|| name.clone());
        bar.finish_and_clear();
        let report = report?;
        if args.json {
            let data = serde_json::json!({
                "pair": report.pair,
                "pairs": report.pairs,
                "feasible": report.feasible,
                "found": report.found,
                "success_rate": report.success_rate(),
                "false_none": report.false_none,
                "median_ms": report.median_ms(),
                "p95_ms": report.p95_ms(),
                "baseline_success_rate": report.baseline_success_rate(),
                "baseline_median_ms": report.baseline_median_ms(),
            });
            crate::json::line(&mut out, "bench_meetpoint", data)?;
        } else {
            writeln!(out, "{report}")?;
        }
        out.flush()?;
    }
    Ok(ExitCode::SUCCESS)
}
