//! `relay run SCENARIO [--seed N] [--json] [-o REPORT.json] [--plan PLAN.json]`: the scenario's
//! PDDL problem planned and dispatched action by action through a kinematic simulation, the
//! scenario's events happening on the way, failed actions repaired by an arm relay (see
//! [`relay::run`]). Exit 0 when the goal holds in the geometric world and the executed
//! schedule is valid, 1 when the run failed (the reason is printed), 2 on bad input.
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use relay::pipeline::PlanError;
use relay::run::{RunError, RunOptions, run as run_scenario};
use relay::scenario::Scenario;

use crate::exit::{CmdResult, EXIT_NO_PLAN};

/// Arguments of `relay run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario file (TOML, with a [pddl] table).
    pub scenario: PathBuf,
    /// Override the seed of every random choice.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override the motion planner (OMPL's class name, or AStarGrid), with its defaults.
    #[arg(long)]
    pub planner: Option<String>,
    /// Write the report here (JSON, written whole or not at all).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Write the executed schedule here as a plan file (`relay validate` replays it).
    #[arg(long)]
    pub plan: Option<PathBuf>,
    /// Print the report as one JSON line `{"type":"run","data":{...}}` instead of the summary.
    #[arg(long)]
    pub json: bool,
}

fn write_json(path: &Path, value: &impl serde::Serialize) -> anyhow::Result<()> {
    relay::planfile::write_json_whole(path, value, "report")
}

/// Runs `relay run`.
pub fn run(args: &RunArgs) -> CmdResult {
    let scenario = Scenario::load(&args.scenario)?;
    let mut options = RunOptions::from_scenario(&scenario);
    if let Some(p) = &args.planner
        && *p != options.planner.name
    {
        options.planner.name = p.clone();
        options.planner.params.clear();
    }
    if let Some(s) = args.seed {
        options.seed = s;
        options.planner.seed = s;
    }
    let spinner = super::progress::spinner(format!("running {}", scenario.name), args.json);
    let result = run_scenario(&scenario, &options);
    spinner.finish_and_clear();
    let done = match result {
        Ok(r) => r,
        Err(RunError::Scenario(e)) => return Err(e.into()),
        Err(RunError::Pddl(e)) => return Err(e.into()),
        Err(RunError::Plan(e @ PlanError::Scenario(_))) => return Err(e.into()),
        Err(RunError::Plan(e)) => return Err(anyhow::anyhow!("{}: {e}", args.scenario.display())),
    };
    if let Some(o) = &args.output {
        write_json(o, &done.report)?;
    }
    if let Some(p) = &args.plan {
        done.plan.write(p)?;
    }
    let r = &done.report;
    let mut out = std::io::stdout().lock();
    if args.json {
        crate::json::line(&mut out, "run", r)?;
    } else {
        writeln!(
            out,
            "{}: {} ({} steps, {} repaired, {} re-plans), execution {:.2} s, planning {:.0} ms",
            r.scenario,
            r.outcome,
            r.totals.actions,
            r.totals.repairs,
            r.totals.replans,
            r.totals.execution_s,
            r.totals.planning_ms
        )?;
        for s in &r.steps {
            for e in &s.events {
                writeln!(out, "  ! {e}")?;
            }
            writeln!(
                out,
                "  {:>3} {:<40} {:<9} [{}] {:.2} s, {:.0} ms{}",
                s.step,
                s.action,
                format!("{:?}", s.outcome).to_lowercase(),
                s.arms.join(" -> "),
                s.execution_s,
                s.planning_ms,
                s.why
                    .as_ref()
                    .map(|w| format!(" ({w})"))
                    .unwrap_or_default()
            )?;
        }
        let f = &r.final_check;
        writeln!(
            out,
            "  final: goal {}{}, schedule {}",
            if f.goal { "holds" } else { "does not hold" },
            if f.goal_false.is_empty() {
                String::new()
            } else {
                format!(" (false: {})", f.goal_false.join(" "))
            },
            if f.valid {
                "valid".to_owned()
            } else {
                format!("invalid: {}", f.violation.clone().unwrap_or_default())
            }
        )?;
    }
    if done.succeeded() {
        Ok(ExitCode::SUCCESS)
    } else {
        if !args.json {
            eprintln!(
                "run failed: {}: {}",
                args.scenario.display(),
                r.reason
                    .clone()
                    .unwrap_or_else(|| "the final check failed".into())
            );
        }
        Ok(ExitCode::from(EXIT_NO_PLAN))
    }
}
