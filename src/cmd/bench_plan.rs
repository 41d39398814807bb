//! `relay bench plan SCENARIO... [--runs N] [--seed S] [--json]`: the whole pipeline, load to
//! validated plan, run `N` times per scenario with seeds `S, S+1, ...`; per scenario the
//! success rate, median and p95 wall time, the median of each stage and of the makespan.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use motion_bench::stats::{median, percentile};
use relay::pipeline::{PlanError, PlanOptions, plan};
use relay::scenario::Scenario;

use crate::exit::CmdResult;

/// Arguments of `relay bench plan`.
#[derive(Debug, Args)]
pub struct PlanBenchArgs {
    /// Scenario files (TOML), each with tasks.
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
    /// Runs per scenario (at least 1).
    #[arg(long, default_value_t = 10, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub runs: usize,
    /// Override every scenario's planner (OMPL's class name, or AStarGrid), with its default
    /// parameters.
    #[arg(long)]
    pub planner: Option<String>,
    /// First seed; run i plans with seed + i (wrapping round at 2^64).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// One JSON line per scenario: `{"type":"bench_plan","data":{"scenario","runs",
    /// "success_rate","median_ms","p95_ms","stages":{"ssg_ms","meetpoint_ms","motion_ms",
    /// "schedule_ms","validate_ms"},"makespan_s"}}` (medians over the successful runs).
    #[arg(long)]
    pub json: bool,
}

/// Runs `relay bench plan`.
pub fn run(args: &PlanBenchArgs) -> CmdResult {
    let mut out = std::io::stdout().lock();
    for path in &args.scenarios {
        // Bad input is an error before anything is timed.
        let scenario = Scenario::load(path)?;
        if scenario.tasks.is_empty() {
            anyhow::bail!(
                "{}: tasks: the scenario has no tasks to plan",
                path.display()
            );
        }
        let bar = if args.json {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(args.runs as u64).with_style(
                ProgressStyle::with_template("{msg} {bar:30} {pos}/{len} [{elapsed}]")
                    .expect("a valid template"),
            )
        };
        bar.set_message(scenario.name.clone());
        let mut times = Vec::new();
        let mut stages: [Vec<f64>; 5] = Default::default();
        let mut makespans = Vec::new();
        let mut solved = 0usize;
        for i in 0..args.runs {
            let t = Instant::now();
            let scenario = Scenario::load(path)?;
            let mut options = PlanOptions::from_scenario(&scenario);
            options.seed = args.seed.wrapping_add(i as u64);
            options.planner.seed = options.seed;
            if let Some(p) = &args.planner
                && *p != options.planner.name
            {
                options.planner.name = p.clone();
                options.planner.params.clear();
            }
            let result = plan(&scenario, &options);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            match result {
                Ok(p) => {
                    solved += 1;
                    times.push(ms);
                    let s = &p.plan.stages;
                    for (v, x) in stages.iter_mut().zip([
                        s.ssg_ms,
                        s.meetpoint_ms,
                        s.motion_ms,
                        s.schedule_ms,
                        s.validate_ms,
                    ]) {
                        v.push(x);
                    }
                    makespans.push(p.plan.makespan);
                }
                Err(PlanError::Infeasible(why)) => {
                    tracing::info!(run = i, "no plan: {why}");
                }
                Err(e) => return Err(anyhow::anyhow!("{}: {e}", path.display())),
            }
            bar.inc(1);
        }
        bar.finish_and_clear();
        let m = |v: &[f64]| {
            if v.is_empty() {
                f64::NAN
            } else {
                median(v.to_vec())
            }
        };
        let p95 = if times.is_empty() {
            f64::NAN
        } else {
            let mut sorted = times.clone();
            sorted.sort_by(f64::total_cmp);
            percentile(&sorted, 0.95)
        };
        let rate = solved as f64 / args.runs as f64;
        if args.json {
            let data = serde_json::json!({
                "scenario": scenario.name,
                "planner": args.planner.clone().unwrap_or_else(|| scenario.planner.name.clone()),
                "runs": args.runs,
                "success_rate": rate,
                "median_ms": m(&times),
                "p95_ms": p95,
                "stages": {
                    "ssg_ms": m(&stages[0]),
                    "meetpoint_ms": m(&stages[1]),
                    "motion_ms": m(&stages[2]),
                    "schedule_ms": m(&stages[3]),
                    "validate_ms": m(&stages[4]),
                },
                "makespan_s": m(&makespans),
            });
            crate::json::line(&mut out, "bench_plan", data)?;
        } else {
            writeln!(
                out,
                "{} ({}): {}/{} planned, median {:.1} ms, p95 {:.1} ms (ssg {:.1}, meet points {:.1}, motions {:.1}, schedule {:.1}, validate {:.1} ms), makespan {:.2} s",
                scenario.name,
                args.planner.as_deref().unwrap_or(&scenario.planner.name),
                solved,
                args.runs,
                m(&times),
                p95,
                m(&stages[0]),
                m(&stages[1]),
                m(&stages[2]),
                m(&stages[3]),
                m(&stages[4]),
                m(&makespans)
            )?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
