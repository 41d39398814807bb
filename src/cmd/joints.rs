//! `relay joints PROBLEM.toml`: one motion query in a joint space whose obstacles are boxes of
//! joint values. A small, complete planning problem: the `[planner]` table of the scenario
//! contract picks and tunes the OMPL planner; every edge is checked exactly against the boxes
//! by a whole-edge motion validator.
//!
//! ```toml
//! [space]
//! lower = [-3.14, -3.14]
//! upper = [3.14, 3.14]
//! start = [-2.0, 0.0]
//! goal = [2.0, 0.0]
//! resolution = 0.01          # OMPL's validity checking resolution (fraction of the extent)
//! [[space.boxes]]            # invalid regions: a state inside any closed box is in collision
//! min = [-0.5, -3.14]
//! max = [0.5, 2.5]
//! [planner]
//! name = "RRTConnect"
//! seed = 1
//! ```
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::Args;
use motion::{PlanOutcome, PlannerConfig};
use motion_bench::synthetic::{BoxProblem, JointBox};
use serde::Deserialize;

use crate::exit::{CmdResult, EXIT_NO_PLAN};

/// Arguments of `relay joints`.
#[derive(Debug, Args)]
pub struct JointsArgs {
    /// The problem file (TOML).
    pub problem: PathBuf,
    /// Override the planner (OMPL's class name).
    #[arg(long)]
    pub planner: Option<String>,
    /// Override the seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Print one JSON object: `{"type":"motion","data":{"outcome","planner","seed","planning_ms",
    /// "state_checks","length","path":[[..],..]}}`.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    space: Space,
    planner: PlannerConfig,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Space {
    lower: Vec<f64>,
    upper: Vec<f64>,
    start: Vec<f64>,
    goal: Vec<f64>,
    #[serde(default = "default_resolution")]
    resolution: f64,
    #[serde(default)]
    boxes: Vec<Box>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Box {
    min: Vec<f64>,
    max: Vec<f64>,
}

fn default_resolution() -> f64 {
    0.01
}

/// Reads and checks a problem file; every error names the file.
fn load(path: &Path) -> anyhow::Result<(BoxProblem, PlannerConfig)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let file: File = toml::from_str(&text)
        .with_context(|| format!("{}: invalid problem file", path.display()))?;
    let s = file.space;
    let n = s.lower.len();
    let check = |what: String, v: &[f64]| -> anyhow::Result<()> {
        if v.len() != n {
            bail!(
                "{}: {what} has {} values, space.lower has {n}",
                path.display(),
                v.len()
            );
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            bail!("{}: {what}[{i}] is not a finite number", path.display());
        }
        Ok(())
    };
    check("space.lower".into(), &s.lower)?;
    check("space.upper".into(), &s.upper)?;
    check("space.start".into(), &s.start)?;
    check("space.goal".into(), &s.goal)?;
    for (i, b) in s.boxes.iter().enumerate() {
        check(format!("space.boxes[{i}].min"), &b.min)?;
        check(format!("space.boxes[{i}].max"), &b.max)?;
    }
    file.planner
        .validate()
        .with_context(|| format!("{}: [planner]", path.display()))?;
    let problem = BoxProblem {
        lower: s.lower,
        upper: s.upper,
        start: s.start,
        goal: s.goal,
        state_validity_checking_resolution: s.resolution,
        boxes: s
            .boxes
            .into_iter()
            .map(|b| JointBox {
                min: b.min,
                max: b.max,
            })
            .collect(),
    };
    Ok((problem, file.planner))
}

/// Runs `relay joints`.
pub fn run(args: &JointsArgs) -> CmdResult {
    let (problem, mut config) = load(&args.problem)?;
    if let Some(name) = &args.planner {
        config.name = name.clone();
    }
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    let mut planner = problem
        .planner(&config)
        .with_context(|| format!("{}: [planner]", args.problem.display()))?;
    // Edges are checked exactly against the boxes (OMPL's discrete validator could step over
    // a thin corner); the state test stays for the states themselves.
    planner.set_motion_validator(problem.motion_validator());
    let solution = planner.solve()?;
    let stats = &solution.stats;
    let mut out = std::io::stdout().lock();
    let path = match &solution.outcome {
        PlanOutcome::Exact(p) | PlanOutcome::Approximate { path: p, .. } => Some(p),
        _ => None,
    };
    if args.json {
        let data = serde_json::json!({
            "outcome": solution.outcome.name(),
            "planner": config.name,
            "seed": config.seed,
            "planning_ms": stats.planning_time.as_secs_f64() * 1e3,
            "state_checks": stats.state_checks,
            "length": path.map(|p| p.length()),
            "path": path.map(|p| p.states().map(<[f64]>::to_vec).collect::<Vec<_>>()),
        });
        crate::json::line(&mut out, "motion", data)?;
    } else {
        writeln!(
            out,
            "{}: {} in {:.2} ms ({} state checks)",
            config.name,
            solution.outcome.name(),
            stats.planning_time.as_secs_f64() * 1e3,
            stats.state_checks
        )?;
        if let Some(p) = path {
            writeln!(
                out,
                "{} states, joint-space length {:.4}",
                p.len(),
                p.length()
            )?;
            for q in p.states() {
                let row: Vec<String> = q.iter().map(|x| format!("{x:.5}")).collect();
                writeln!(out, "  [{}]", row.join(", "))?;
            }
        }
    }
    out.flush()?;
    Ok(if solution.outcome.is_exact() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_NO_PLAN)
    })
}
