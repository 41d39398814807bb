//! `relay plan SCENARIO [-o PLAN.json] [--planner NAME] [--seed N] [--svg FILE] [--json]`: every task of
//! the scenario relayed through a chain of arms (SSG route, meet points, primitive tasks,
//! motions, schedule), then written as a plan file (written whole or not at all) with a
//! one-screen summary. Exit 0 with a plan, 1 when a task has no plan (with the explanation),
//! 2 on bad input.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use relay::pipeline::{PlanError, PlanOptions, plan};
use relay::scenario::Scenario;

use crate::exit::{CmdResult, EXIT_NO_PLAN};

/// Arguments of `relay plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Write the plan file here (JSON; the plan-file contract of DESIGN.md).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Override the planner (OMPL's class name, or AStarGrid), with its default parameters.
    #[arg(long)]
    pub planner: Option<String>,
    /// Override the seed of every random choice.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override the planner's time limit per motion (seconds).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Also draw the plan from above (SVG): workspaces, SSG edges, obstacles, each object's
    /// start, goal and meet points, every arm's tool path in its colour.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Schedule every step after the one before (no arms moving at once).
    #[arg(long)]
    pub sequential: bool,
    /// Print one JSON line `{"type":"plan","data":{scenario, makespan, planning_time_s,
    /// stages, tasks:[{object, arms, start, end, meet_points}], motions, grasp_events,
    /// output}}` instead of the summary.
    #[arg(long)]
    pub json: bool,
}

/// Runs `relay plan`.
pub fn run(args: &PlanArgs) -> CmdResult {
    super::numbers::check_seconds("--time-limit", args.time_limit)?;
    let scenario = Scenario::load(&args.scenario)?;
    let mut options = PlanOptions::from_scenario(&scenario);
    if let Some(p) = &args.planner
        && *p != options.planner.name
    {
        // The scenario's parameters belong to its own planner.
        options.planner.name = p.clone();
        options.planner.params.clear();
    }
    if let Some(s) = args.seed {
        options.seed = s;
        options.planner.seed = s;
    }
    if let Some(t) = args.time_limit {
        options.planner.time_limit = t;
    }
    options.sequential = args.sequential;
    // The pipeline plans every task in one call: a spinner with the elapsed time (on a
    // terminal, not under --json), not a bar over tasks.
    let spinner = super::progress::spinner(
        format!(
            "{}: planning {} task(s)",
            scenario.name,
            scenario.tasks.len()
        ),
        args.json,
    );
    let result = plan(&scenario, &options);
    spinner.finish_and_clear();
    let planned = match result {
        Ok(p) => p,
        Err(PlanError::Infeasible(why)) => {
            eprintln!("no plan: {}: {why}", args.scenario.display());
            return Ok(ExitCode::from(EXIT_NO_PLAN));
        }
        Err(e @ PlanError::Scenario(_)) => return Err(e.into()),
        Err(e) => return Err(anyhow::anyhow!("{}: {e}", args.scenario.display())),
    };
    let p = &planned.plan;
    if let Some(svg) = &args.svg {
        super::plan_svg::write(&scenario, p, svg)?;
    }
    if let Some(out) = &args.output {
        p.write(out)?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        let data = serde_json::json!({
            "scenario": p.scenario,
            "seed": p.seed,
            "planner": p.planner,
            "makespan": p.makespan,
            "planning_time_s": p.planning_time_s,
            "stages": p.stages,
            "tasks": p.tasks,
            "motions": p.motions.len(),
            "grasp_events": p.grasp_events.len(),
            "output": args.output,
        });
        crate::json::line(&mut out, "plan", data)?;
        return Ok(ExitCode::SUCCESS);
    }
    writeln!(
        out,
        "{}: {} task(s), makespan {:.2} s, planned in {:.3} s ({}, seed {})",
        p.scenario,
        p.tasks.len(),
        p.makespan,
        p.planning_time_s,
        p.planner,
        p.seed
    )?;
    for (i, t) in p.tasks.iter().enumerate() {
        writeln!(
            out,
            "  task {i}: {} via {} ({:.2}-{:.2} s)",
            t.object,
            t.arms.join(" -> "),
            t.start,
            t.end
        )?;
        for m in &t.meet_points {
            let [x, y, z] = m.object_pose.xyz;
            writeln!(
                out,
                "    meet point {} -> {}: [{x:.3}, {y:.3}, {z:.3}] (grasps {} / {})",
                m.from, m.to, m.grasp_from, m.grasp_to
            )?;
        }
        let s = &planned.tasks[i];
        if !s.failures.is_empty() {
            writeln!(out, "    recovered from: {}", s.failures.join("; "))?;
        }
    }
    let s = &p.stages;
    writeln!(
        out,
        "  stages: ssg {:.1} ms, meet points {:.1} ms, motions {:.1} ms, schedule {:.1} ms, validate {:.1} ms",
        s.ssg_ms, s.meetpoint_ms, s.motion_ms, s.schedule_ms, s.validate_ms
    )?;
    writeln!(
        out,
        "  {} motions, {} grasp events",
        p.motions.len(),
        p.grasp_events.len()
    )?;
    if let Some(o) = &args.output {
        writeln!(out, "  plan written to {}", o.display())?;
    }
    if let Some(o) = &args.svg {
        writeln!(out, "  top view written to {}", o.display())?;
    }
    Ok(ExitCode::SUCCESS)
}
