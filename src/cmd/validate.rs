//! `relay validate SCENARIO PLAN.json [--dt S] [--json]`: replays a plan file with every arm
//! moving at once on one clock ([`relay::validate::validate`]) and reports the first broken
//! rule, as VAL does: exit 0 and `valid: ...` when the plan holds, exit 1 and
//! `invalid at t=T s: <what> (<bodies>)` when it does not, exit 2 on bad input (one line
//! naming the file and the place).
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::anyhow;
use clap::Args;
use relay::planfile::PlanFile;
use relay::scenario::Scenario;
use relay::validate::{DEFAULT_DT, ValidateError, ValidateOptions, validate};

use crate::exit::{CmdResult, EXIT_NO_PLAN};

/// Exit code of a plan that breaks a rule.
const EXIT_INVALID: u8 = EXIT_NO_PLAN;

/// Arguments of `relay validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// The scenario file (TOML) the plan was made for.
    pub scenario: PathBuf,
    /// The plan file (JSON, as `relay plan` writes it).
    pub plan: PathBuf,
    /// Time step of the replay (seconds); between the instants every stretch is certified
    /// at the scene's edge tolerance (finer steps, at the edge resolution, where one is not
    /// proven free).
    #[arg(long, default_value_t = DEFAULT_DT)]
    pub dt: f64,
    /// Print one JSON line: `{"type":"validation","data":{"valid","violations":[{"t","kind",
    /// "what","bodies"}],"instants","edges","tolerance","makespan","motions","grasp_events",
    /// "dt"}}` (`edges`: stretches certified, at `tolerance` metres); kinds:
    /// timing, overlap, jump, joint_limit, velocity, collision, grasp, goal.
    #[arg(long)]
    pub json: bool,
}

/// Runs `relay validate`.
pub fn run(args: &ValidateArgs) -> CmdResult {
    let scenario = Scenario::load(&args.scenario)?;
    let plan = PlanFile::read(&args.plan)?;
    let options = ValidateOptions { dt: args.dt };
    let report = validate(&scenario, &plan, &options).map_err(|e| match e {
        ValidateError::BadPlan { .. } => anyhow!("{}: {e}", args.plan.display()),
        ValidateError::BadStep(_) | ValidateError::TooLong { .. } => anyhow!("--dt: {e}"),
        other => anyhow::Error::new(other),
    })?;
    let mut out = std::io::stdout().lock();
    if args.json {
        let data = serde_json::json!({
            "valid": report.is_valid(),
            "violations": report.violations,
            "instants": report.instants,
            "edges": report.edges,
            "tolerance": report.tolerance,
            "makespan": report.makespan,
            "motions": report.motions,
            "grasp_events": report.grasp_events,
            "dt": report.dt,
        });
        crate::json::line(&mut out, "validation", data)?;
    } else {
        match &report.first {
            None => writeln!(
                out,
                "valid: {} motions, {} grasp events, makespan {:.3} s, checked {} instants at \
                 dt {} s",
                report.motions, report.grasp_events, report.makespan, report.instants, report.dt
            )?,
            Some(v) => writeln!(out, "invalid at {v}")?,
        }
    }
    out.flush()?;
    Ok(if report.is_valid() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_INVALID)
    })
}
