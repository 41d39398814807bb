//! Centralised against prioritised multi-arm planning in the Panda cell
//! ([`motion::multi::panda_cell`]: 2-4 Pandas around a shared round table, neighbouring bases
//! 1.0 m apart, facing the centre) on seeded random start/goal queries
//! ([`motion::multi::compare_modes`]); prints one JSON line per arm count and mode:
//!
//! ```text
//! cargo run --release -p motion --example multi_bench -- --arms 2,3,4 --queries 20 --seed 1
//! {"scene":"panda_cell","arms":2,"mode":"prioritised","queries":20,"success_rate":..,"median_ms":..}
//! {"scene":"panda_cell","arms":2,"mode":"centralised","queries":20,"success_rate":..,"median_ms":..}
//! ...
//! ```
//!
//! Measured (release, RRTConnect, 2 s per solve, 20 queries, seed 1; on the shared 2-core
//! machine at a load average of 6-7, so the absolute times are inflated and noisy — an
//! earlier run at load 10-12 gave 1.5-2x these times and the same picture):
//!
//! | arms | queries in | prioritised median | centralised median | success (both) |
//! |------|------------|--------------------|--------------------|----------------|
//! | 2    | shared     | 1.32 ms            | 1.12 ms            | 1.0            |
//! | 3    | shared     | 6.05 ms            | 4.23 ms            | 1.0            |
//! | 4    | shared     | 9.08 ms            | 6.65 ms            | 1.0            |
//! | 2    | exchange   | 6.96 ms            | 1.37 ms            | 1.0            |
//! | 3    | exchange   | 16.3 ms            | 6.02 ms            | 1.0            |
//! | 4    | exchange   | 23.5 ms            | 7.06 ms            | 1.0            |
//!
//! The centralised planner is not the slow baseline here: RRTConnect with whole-edge checks
//! in one call into Rust connects most of these composite problems in a few edges, checking
//! about as many arm states as the prioritised planner's one solve per arm; exchange queries
//! make every prioritised move wait for a retreat (three solves instead of one). The thesis's
//! 10x in favour of decoupled planning is not reproduced on this cell.
//!
//! `--time-limit` is the budget of each solve: a prioritised query makes one solve per arm (more
//! with retreats), a centralised one a single solve over the composite space.
use std::process::ExitCode;

use clap::Parser;
use motion::PlannerConfig;
use motion_bench::{QuerySpace, compare_modes_in, panda_cell};

const PANDA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");

#[derive(Debug, Parser)]
#[command(about = "Compare centralised and prioritised multi-arm planning; JSON lines")]
struct Args {
    /// Arm counts to run, comma separated (1 to 8).
    #[arg(long, value_delimiter = ',', default_value = "2,3,4")]
    arms: Vec<usize>,
    /// Random queries per arm count.
    #[arg(long, default_value_t = 20)]
    queries: usize,
    /// Seed of the queries and of the planners.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// OMPL planner class name.
    #[arg(long, default_value = "RRTConnect")]
    planner: String,
    /// Where the queries are: `shared` (each tool over the shared table) or `exchange` (each
    /// arm's goal where the next arm's tool starts).
    #[arg(long, default_value = "shared")]
    queries_in: String,
    /// Seconds per solve.
    #[arg(long, default_value_t = 2.0)]
    time_limit: f64,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let mut config = PlannerConfig::new(&args.planner);
    config.time_limit = args.time_limit;
    config.seed = args.seed;
    let space = match args.queries_in.as_str() {
        "shared" => QuerySpace::Shared,
        "exchange" => QuerySpace::Exchange,
        "anywhere" => QuerySpace::Anywhere,
        other => {
            eprintln!(
                "multi_bench: --queries-in: expected shared, exchange or anywhere, not '{other}'"
            );
            return ExitCode::from(2);
        }
    };
    let scene_name = format!("panda_cell_{}", args.queries_in);
    for &arms in &args.arms {
        let run = || -> Result<(), motion::scene::SceneError> {
            let scene = panda_cell(PANDA, arms)?;
            let ids: Vec<String> = scene.world().robot_ids().map(str::to_owned).collect();
            let ids: Vec<&str> = ids.iter().map(String::as_str).collect();
            for report in compare_modes_in(&scene, &ids, args.queries, args.seed, space, &config)? {
                let mode = serde_json::to_value(report.mode).expect("a mode serialises");
                println!(
                    "{{\"scene\":\"{scene_name}\",\"arms\":{},\"mode\":{mode},\"queries\":{},\"success_rate\":{:?},\"median_ms\":{:.3}}}",
                    report.arms, report.queries, report.success_rate, report.median_ms
                );
            }
            Ok(())
        };
        if let Err(e) = run() {
            eprintln!("multi_bench: {arms} arms: {e}");
            return ExitCode::from(2);
        }
    }
    ExitCode::SUCCESS
}
