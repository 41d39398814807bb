//! `relay bench grocery [--problems K] [--objects 5,11,21] [--changes object,base,both]
//! [--seed S] [--json]`: the thesis's Fig. 5.13 study — for each change kind and item count, K
//! random problems (`relay gen grocery`, seeds S..S+K) run through `relay run`; one line each
//! `{"change","objects","problems","success_rate","planning_ms_mean","planning_ms_median",
//! "execution_s_mean","repairs_mean","replans_mean"}`. A problem succeeds when its goal holds
//! in the geometric world at the end and its executed schedule passes the validator.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::bail;
use clap::Args;
use relay::generate::Change;
use relay::run::{RunOptions, run};
use relay::scenario::Scenario;
use serde::Serialize;

use crate::exit::CmdResult;

/// Arguments of `relay bench grocery`.
#[derive(Debug, Args)]
pub struct GroceryBenchArgs {
    /// Problems per change kind and item count.
    #[arg(long, default_value_t = 10, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub problems: usize,
    /// Item counts, comma separated.
    #[arg(long, default_value = "5,11,21", value_delimiter = ',', value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub objects: Vec<usize>,
    /// Change kinds, comma separated (none, object, base, both).
    #[arg(long, default_value = "object,base,both", value_delimiter = ',')]
    pub changes: Vec<String>,
    /// First seed; problem k is generated with seed + k (wrapping round at 2^64).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The cell.
    #[arg(long, default_value = "scenarios/grocery/grocery.toml")]
    pub template: PathBuf,
    /// Where the generated problems go.
    #[arg(long, default_value = "target/grocery-bench")]
    pub dir: PathBuf,
    /// JSON lines `{"type":"bench_grocery","data":{...}}`.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct Line {
    change: &'static str,
    objects: usize,
    problems: usize,
    success_rate: f64,
    planning_ms_mean: f64,
    planning_ms_median: f64,
    execution_s_mean: f64,
    repairs_mean: f64,
    replans_mean: f64,
    failures: Vec<String>,
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    match s.len() {
        0 => 0.0,
        n if n % 2 == 1 => s[n / 2],
        n => 0.5 * (s[n / 2 - 1] + s[n / 2]),
    }
}

/// Runs `relay bench grocery`.
pub fn run_bench(args: &GroceryBenchArgs) -> CmdResult {
    let mut changes = Vec::new();
    for c in &args.changes {
        match Change::parse(c) {
            Some(k) => changes.push(k),
            None => bail!("--changes {c}: not one of none, object, base, both"),
        }
    }
    // Also checked by clap; kept for callers that build the arguments themselves.
    if args.problems == 0 {
        bail!("--problems: must be at least 1");
    }
    if args.objects.contains(&0) {
        bail!("--objects: every item count must be at least 1");
    }
    let template = Scenario::load(&args.template)?;
    let mut out = std::io::stdout().lock();
    for &change in &changes {
        for &n in &args.objects {
            let (mut ok, mut plan_ms, mut exec, mut repairs, mut replans) =
                (0usize, Vec::new(), Vec::new(), Vec::new(), Vec::new());
            let mut failures = Vec::new();
            let bar = super::progress::bar(
                args.problems,
                format!("{} {n} items", change.name()),
                args.json,
            );
            for k in 0..args.problems {
                bar.inc(1);
                let seed = args.seed.wrapping_add(k as u64);
                let path = super::generate::generate_into(&template, n, change, seed, &args.dir)?;
                let scenario = Scenario::load(&path)?;
                let options = RunOptions::from_scenario(&scenario);
                match run(&scenario, &options) {
                    Ok(r) => {
                        plan_ms.push(r.report.totals.planning_ms);
                        exec.push(r.report.totals.execution_s);
                        repairs.push(r.report.totals.repairs as f64);
                        replans.push(r.report.totals.replans as f64);
                        if r.succeeded() {
                            ok += 1;
                        } else {
                            failures.push(format!(
                                "seed {seed}: {}",
                                r.report
                                    .reason
                                    .clone()
                                    .unwrap_or_else(|| "final check failed".into())
                            ));
                        }
                    }
                    Err(e) => failures.push(format!("seed {seed}: {e}")),
                }
            }
            bar.finish_and_clear();
            let line = Line {
                change: change.name(),
                objects: n,
                problems: args.problems,
                success_rate: ok as f64 / args.problems as f64,
                planning_ms_mean: mean(&plan_ms),
                planning_ms_median: median(&plan_ms),
                execution_s_mean: mean(&exec),
                repairs_mean: mean(&repairs),
                replans_mean: mean(&replans),
                failures,
            };
            if args.json {
                crate::json::line(&mut out, "bench_grocery", &line)?;
            } else {
                writeln!(
                    out,
                    "{:<7} {:>3} items: {:>3.0}% of {} solved, planning {:.0} ms mean ({:.0} median), execution {:.1} s, repairs {:.1}, re-plans {:.1}",
                    line.change,
                    n,
                    100.0 * line.success_rate,
                    line.problems,
                    line.planning_ms_mean,
                    line.planning_ms_median,
                    line.execution_s_mean,
                    line.repairs_mean,
                    line.replans_mean
                )?;
                for f in &line.failures {
                    writeln!(out, "    failed: {f}")?;
                }
            }
            out.flush()?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
