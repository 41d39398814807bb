//! Argument parsing and dispatch to the subcommands (exit codes in `exit`). Errors print as one
//! line with their cause chain.
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::cmd;
use crate::exit::{CmdResult, EXIT_ERROR};

/// Relay plans pick-and-place work for teams of robot arms sharing a workspace.
#[derive(Debug, Parser)]
#[command(name = "relay", version, about, max_term_width = 100)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Each subcommand lives in its own module under `cmd/`.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List every OMPL planner with its parameters and defaults, read from OMPL at run time.
    Planners(cmd::planners::PlannersArgs),
    /// Plan one motion in a joint space with box obstacles (a small, complete problem).
    Joints(cmd::joints::JointsArgs),
    /// Plan a PDDL problem (IPC plan format; `--schedule` for a parallel schedule).
    Pddl(cmd::pddl::PddlCmdArgs),
    /// Plan one arm in a scenario's scene to joint values or a tool pose; prints the timed
    /// trajectory.
    Motion(cmd::motion::MotionArgs),
    /// Where one robot can hand an object to another: verified meet points (object pose, both
    /// arms' joints) per grasp pair, or why there are none.
    Meetpoint(cmd::meetpoint::MeetpointArgs),
    /// Relay every task's object through a chain of arms: SSG route, meet points, motions,
    /// schedule; writes the plan file.
    Plan(cmd::plan::PlanArgs),
    /// The scenario's Shared Space Graph at a step: arms, overlaps, each task's arms and
    /// fewest-handover chain (advisory: exit 0 even without a route); `--json`, `--dot`, `--svg`.
    Ssg(cmd::ssg::SsgArgs),
    /// Reachability maps of a scenario's robots (`reach build SCENARIO --robot ID -o FILE`),
    /// for their `reach_map` key.
    Reach(cmd::reach::ReachArgs),
    /// Benchmarks (`bench motion SCENARIO`): medians, p95s, success rates; `--json` lines.
    Bench(cmd::bench::BenchArgs),
    /// Plan the scenario's PDDL problem and dispatch it through a kinematic simulation: events
    /// happen, failed actions are repaired by an arm relay; `--json` report.
    Run(cmd::run::RunArgs),
    /// Generate random case-study problems (`gen grocery`: items, target, change).
    Gen(cmd::generate::GenArgs),
    /// Replay a plan file with every arm moving at once and check it: collisions, joint and
    /// velocity limits, grasps, objects at their goals (exit 1 on the first violation).
    Validate(cmd::validate::ValidateArgs),
    /// The plan in 3-D: one self-contained HTML page that plays it (`-o`), or a screenshot of
    /// it at a time by headless Chromium (`--png FILE [--at T]`).
    View(cmd::view::ViewArgs),
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(EXIT_ERROR)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_env("RELAY_LOG"))
        .with_writer(std::io::stderr)
        .init();
    let result: CmdResult = match &cli.command {
        Command::Planners(args) => cmd::planners::run(args),
        Command::Joints(args) => cmd::joints::run(args),
        Command::Pddl(args) => cmd::pddl::run(args),
        Command::Bench(args) => cmd::bench::run(args),
        Command::Motion(args) => cmd::motion::run(args),
        Command::Plan(args) => cmd::plan::run(args),
        Command::Meetpoint(args) => cmd::meetpoint::run(args),
        Command::Ssg(args) => cmd::ssg::run(args),
        Command::Reach(args) => cmd::reach::run(args),
        Command::Validate(args) => cmd::validate::run(args),
        Command::Run(args) => cmd::run::run(args),
        Command::Gen(args) => cmd::generate::run(args),
        Command::View(args) => cmd::view::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            // A closed pipe (`relay planners | head`) is not an error.
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) {
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {e:#}");
            ExitCode::from(EXIT_ERROR)
        }
    }
}
