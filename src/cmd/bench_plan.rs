//! `relay bench plan SCENARIO... [--runs N] [--seed S] [--json]`: the whole pipeline, load to
//! validated plan, run `N` times per scenario with seeds `S, S+1, ...`; per scenario the
//! success rate, median and p95 wall time, the median of each stage and of the makespan.
//! `--arena OUT.db` also writes every run to a Planner Arena database: one experiment per
//! scenario (see [`relay::arena`] and the `runs` columns in `arena_run`).
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use motion_bench::stats::{median, percentile};
use relay::arena::{ArenaWriter, Experiment, PlannerRuns, Run, Value};
use relay::pipeline::{PlanError, PlanOptions, Planned, plan};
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
    /// Also write every run to this Planner Arena database (OMPL's benchmark schema: one
    /// experiment per scenario, its planner as the planner configuration, one row of `runs`
    /// per run with the task-level columns; replaced if it exists, written whole or not at
    /// all).
    #[arg(long, value_name = "OUT.db")]
    pub arena: Option<PathBuf>,
}

/// Runs `relay bench plan`.
pub fn run(args: &PlanBenchArgs) -> CmdResult {
    // An unwritable database is bad input before anything is timed.
    let mut arena = args.arena.as_deref().map(ArenaWriter::create).transpose()?;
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
        let date = relay::arena::utc_now();
        let began = Instant::now();
        let bar = super::progress::bar(args.runs, scenario.name.clone(), args.json);
        let mut runs = Vec::new();
        let mut config = None;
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
            config.get_or_insert_with(|| options.planner.clone());
            let result = plan(&scenario, &options);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            if arena.is_some() {
                runs.push(arena_run(ms, result.as_ref().ok(), scenario.tasks.len()));
            }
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
        if let (Some(db), Some(config)) = (arena.as_mut(), &config) {
            db.add_experiment(&Experiment {
                name: scenario.name.clone(),
                totaltime: began.elapsed().as_secs_f64(),
                timelimit: config.time_limit,
                memorylimit: 0.0,
                runcount: args.runs as i64,
                version: super::bench::arena_version(),
                hostname: relay::arena::hostname(),
                cpuinfo: relay::arena::cpu_info(),
                date,
                seed: args.seed.to_string(),
                setup: format!(
                    "relay bench plan {}\n{} tasks, run i with seed {} + i; timelimit is the \
                     planner's, per motion query\n",
                    path.display(),
                    scenario.tasks.len(),
                    args.seed
                ),
                planners: vec![PlannerRuns {
                    name: super::bench::arena_planner_name(&config.name),
                    settings: super::bench::arena_settings(config),
                    runs: std::mem::take(&mut runs),
                }],
            })?;
        }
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
            out.flush()?;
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
    out.flush()?;
    if let Some(db) = arena {
        db.finish()?;
    }
    Ok(ExitCode::SUCCESS)
}

/// One run's row of `runs`: `time` (s, load to validated plan, as the JSON's median and p95,
/// which are over the solved runs only), `solved` (a validated plan of every task), the
/// task-level `makespan` (s), `handovers` (meet points over all tasks), `tasks` (the
/// scenario's), and the stage times `ssg_time`, `meetpoint_time`, `motion_time`,
/// `schedule_time`, `validate_time` (s); NULL where the run has no plan. Run `i` used seed
/// `experiments.seed + i`.
fn arena_run(ms: f64, planned: Option<&Planned>, tasks: usize) -> Run {
    let p = planned.map(|p| &p.plan);
    let stage = |f: fn(&relay::planfile::Stages) -> f64| Value::Real(p.map(|p| f(&p.stages) / 1e3));
    Run::default()
        .with("time", Value::Real(Some(ms / 1e3)))
        .with("solved", Value::Boolean(Some(p.is_some())))
        .with("makespan", Value::Real(p.map(|p| p.makespan)))
        .with(
            "handovers",
            Value::Integer(p.map(|p| p.tasks.iter().map(|t| t.meet_points.len() as i64).sum())),
        )
        .with("tasks", Value::Integer(Some(tasks as i64)))
        .with("ssg_time", stage(|s| s.ssg_ms))
        .with("meetpoint_time", stage(|s| s.meetpoint_ms))
        .with("motion_time", stage(|s| s.motion_ms))
        .with("schedule_time", stage(|s| s.schedule_ms))
        .with("validate_time", stage(|s| s.validate_ms))
}
