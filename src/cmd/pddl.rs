//! `relay pddl DOMAIN PROBLEM`: plan with Relay's PDDL planner; IPC plan format on stdout.
//! Exit 0 with a plan, 1 when the problem is proved unsolvable or the time runs out, 2 on bad
//! input (file, line, column and what was expected).
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use taskplan::cli::{Outcome, PddlArgs};

use crate::exit::{CmdResult, EXIT_NO_PLAN};

/// Arguments of `relay pddl`.
#[derive(Debug, Args)]
pub struct PddlCmdArgs {
    /// The PDDL domain file.
    pub domain: PathBuf,
    /// The PDDL problem file.
    pub problem: PathBuf,
    /// Search: `ehc` (FF: enforced hill-climbing with helpful actions, then greedy best-first),
    /// `lazy_gbfs`, `gbfs`, `wastar`, `astar`, ... (see taskplan's registry).
    #[arg(long, default_value = "ehc")]
    pub search: String,
    /// Heuristic: `hff`, `hadd`, `hmax`, `lmcut`, `goal_count`, `blind`, ...
    #[arg(long, default_value = "hff")]
    pub heuristic: String,
    /// Time limit of the search in seconds.
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Check the plan (and the schedule) with the validator.
    #[arg(long)]
    pub validate: bool,
    /// Also print a parallel schedule (`start: (action args) [duration]`).
    #[arg(long)]
    pub schedule: bool,
    /// Types whose objects do one action at a time in the schedule (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "arm")]
    pub resource_types: Vec<String>,
    /// JSON Lines: `{"type":"task_plan","data":{..}}`.
    #[arg(long)]
    pub json: bool,
}

/// Runs `relay pddl`.
pub fn run(args: &PddlCmdArgs) -> CmdResult {
    super::numbers::check_seconds("--time-limit", args.time_limit)?;
    let mut p = PddlArgs::new(&args.domain, &args.problem);
    p.search = args.search.clone();
    p.heuristic = args.heuristic.clone();
    p.time_limit = args.time_limit;
    p.validate = args.validate;
    p.schedule = args.schedule;
    p.json = args.json;
    p.resource_types = args
        .resource_types
        .iter()
        .map(|s| s.trim().to_lowercase())
        .collect();
    // Buffer the output so that nothing is half-written when the job fails.
    let mut buf = Vec::new();
    let outcome = taskplan::cli::run(&p, &mut buf)?;
    let mut out = std::io::stdout().lock();
    out.write_all(&buf)?;
    out.flush()?;
    Ok(match outcome {
        Outcome::Solved => ExitCode::SUCCESS,
        Outcome::Unsolvable | Outcome::OutOfTime => ExitCode::from(EXIT_NO_PLAN),
    })
}
