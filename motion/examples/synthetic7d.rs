//! Plans the synthetic 7-D problem many times and prints one JSON line of statistics:
//!
//! ```text
//! cargo run --release -p motion --example synthetic7d -- \
//!     --problem ../shared/bench/synthetic7d.json --planner RRTConnect --runs 200 --seed 1
//! {"planner":"RRTConnect","runs":200,"solved":200,"median_ms":..,"p95_ms":..,"checks_per_s":..}
//! ```
//!
//! Run `i` uses seed `seed + i`. Times are OMPL's `Planner::solve` (planning only); the wall
//! time per run including problem construction is reported as `median_wall_ms`.
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use motion::PlannerConfig;
use motion_bench::stats::percentile;
use motion_bench::synthetic::BoxProblem;

#[derive(Debug, Parser)]
#[command(about = "Plan the synthetic 7-D problem repeatedly and print timing statistics as JSON")]
struct Args {
    /// The problem file (`shared/bench/synthetic7d.json`).
    #[arg(long)]
    problem: PathBuf,
    /// OMPL planner class name.
    #[arg(long, default_value = "RRTConnect")]
    planner: String,
    /// Number of runs.
    #[arg(long, default_value_t = 200)]
    runs: u32,
    /// Seed of the first run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Seconds per run.
    #[arg(long, default_value_t = 1.0)]
    time_limit: f64,
    /// Simplify each solution with OMPL's PathSimplifier.
    #[arg(long)]
    simplify: bool,
    /// OMPL planner parameters, `key=value` (repeatable).
    #[arg(long = "param", value_parser = parse_kv)]
    params: Vec<(String, String)>,
}

fn parse_kv(s: &str) -> Result<(String, String), String> {
    s.split_once('=')
        .map(|(k, v)| (k.to_owned(), v.to_owned()))
        .ok_or_else(|| format!("expected key=value, got '{s}'"))
}

fn main() -> ExitCode {
    let args = Args::parse();
    let text = match std::fs::read_to_string(&args.problem) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot read {}: {e}", args.problem.display());
            return ExitCode::from(2);
        }
    };
    let problem = match BoxProblem::from_json(&text) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {}: {e}", args.problem.display());
            return ExitCode::from(2);
        }
    };
    let mut config = PlannerConfig::new(&args.planner);
    config.time_limit = args.time_limit;
    config.simplify = args.simplify;
    for (k, v) in &args.params {
        config = config.param(k.as_str(), v.as_str());
    }
    let (mut times, mut walls) = (Vec::new(), Vec::new());
    let (mut solved, mut checks, mut total) = (0u32, 0u64, 0.0f64);
    for i in 0..args.runs {
        config.seed = args.seed + u64::from(i);
        let wall = Instant::now();
        let solution = match problem.planner(&config).and_then(|mut p| p.solve()) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        walls.push(wall.elapsed().as_secs_f64() * 1e3);
        let t = solution.stats.planning_time.as_secs_f64();
        times.push(t * 1e3);
        total += t;
        checks += solution.stats.state_checks;
        solved += u32::from(solution.outcome.is_exact());
    }
    times.sort_by(f64::total_cmp);
    walls.sort_by(f64::total_cmp);
    let line = serde_json::json!({
        "planner": args.planner,
        "runs": args.runs,
        "solved": solved,
        "median_ms": percentile(&times, 0.5),
        "p95_ms": percentile(&times, 0.95),
        "checks_per_s": if total > 0.0 { checks as f64 / total } else { 0.0 },
        "median_wall_ms": percentile(&walls, 0.5),
    });
    println!("{line}");
    ExitCode::SUCCESS
}
