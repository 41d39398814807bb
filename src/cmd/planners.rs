//! `relay planners [NAME] [--json]`: every OMPL planner with its parameters and defaults, read
//! from OMPL at run time (each planner is constructed and its `ParamSet` listed).
use std::io::Write;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use crate::exit::CmdResult;

/// Arguments of `relay planners`.
#[derive(Debug, Args)]
pub struct PlannersArgs {
    /// Show only this planner (OMPL's class name).
    pub name: Option<String>,
    /// Dimension of the joint space the planners are constructed over (some defaults depend
    /// on it; at least 1).
    #[arg(long, default_value_t = 7, value_parser = super::numbers::dimension)]
    pub dim: usize,
    /// One JSON object per line: `{"type":"planner","data":{"name":..,"params":[{"name","default","range"}]}}`,
    /// then `{"type":"unsupported_planner","data":{"name","reason"}}` lines.
    #[arg(long)]
    pub json: bool,
}

/// Runs `relay planners`.
pub fn run(args: &PlannersArgs) -> CmdResult {
    let infos = match &args.name {
        Some(name) => vec![motion::describe_planner(name, args.dim)?],
        None => motion::describe_all(args.dim)?,
    };
    let unsupported: Vec<(String, String)> = match &args.name {
        Some(_) => Vec::new(),
        None => motion::unsupported_planners(),
    };
    let mut out = std::io::stdout().lock();
    let (major, minor, patch) = motion::ompl_version();
    if args.json {
        for info in &infos {
            crate::json::line(&mut out, "planner", info)?;
        }
        for (name, reason) in &unsupported {
            let data = serde_json::json!({"name": name, "reason": reason});
            crate::json::line(&mut out, "unsupported_planner", data)?;
        }
    } else {
        let noun = if infos.len() == 1 {
            "planner"
        } else {
            "planners"
        };
        writeln!(
            out,
            "OMPL {major}.{minor}.{patch}: {} geometric {noun}",
            infos.len()
        )?;
        for info in &infos {
            writeln!(out, "\n{}", info.name)?;
            let width = info.params.iter().map(|p| p.name.len()).max().unwrap_or(0);
            for p in &info.params {
                let range = if p.range.is_empty() {
                    String::new()
                } else {
                    format!("  [{}]", p.range)
                };
                writeln!(out, "  {:width$} = {}{range}", p.name, p.default)?;
            }
        }
        if !unsupported.is_empty() {
            writeln!(out, "\nNot available here:")?;
            for (name, reason) in &unsupported {
                writeln!(out, "  {name}: {reason}")?;
            }
        }
    }
    out.flush().context("writing to stdout")?;
    Ok(ExitCode::SUCCESS)
}
