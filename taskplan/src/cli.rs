//! The whole `relay pddl DOMAIN PROBLEM [--search NAME] [--heuristic NAME] [--time-limit S]
//! [--validate] [--schedule] [--json]` job as a library call, so the binary only parses flags
//! and maps [`Outcome`] to an exit code (0 solved, 1 unsolvable or out of time/memory; errors →
//! 2).
//!
//! Text output: the plan in IPC format (`(action arg ...)` per line, then `; cost = N`), then
//! `;` comment lines with statistics; with `--schedule` (and always for durative domains) the
//! temporal plan as `start: (action args) [duration]` lines and `; makespan = X`. With `--json`
//! one JSON object per line (JSON Lines), `{"type": "task_plan", "data": {...}}`; fields may be
//! added over time.
//!
//! Durative tasks that *require* concurrency ([`requires_concurrency`]: an action adds at start
//! what it deletes at end), and durative tasks whose compressed actions are proved to have no
//! sequential plan, are planned by the snap-action planner ([`plan_concurrent`]); the
//! output is then the timed plan alone (`start: (action args) [duration]` lines, then
//! `; makespan = X`), since no sequential plan exists. `--search`/`--heuristic` do not apply
//! there (it is greedy best-first on h_FF of the snap task).

use crate::error::Error;
use crate::ground::{GroundOptions, ground};
use crate::pddl::{Domain, Problem, parse_domain, parse_problem};
use crate::plan::{CostedPlan, Plan};
use crate::registry::{self, SearchOptions};
use crate::search::{Limits, SearchOutcome, SearchStats, plan_cost};
use crate::task::Task;
use crate::temporal::{
    ScheduleOptions, TemporalOutcome, improve, plan_concurrent, requires_concurrency,
    validate_schedule,
};
use crate::validate::{Verdict, validate};
use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Options of `relay pddl`.
#[derive(Debug, Clone)]
pub struct PddlArgs {
    /// Domain file.
    pub domain: PathBuf,
    /// Problem file.
    pub problem: PathBuf,
    /// Search name (see [`registry::SEARCHES`]).
    pub search: String,
    /// Heuristic name (see [`registry::HEURISTICS`]).
    pub heuristic: String,
    /// Time limit in seconds for the search.
    pub time_limit: Option<f64>,
    /// Validate the plan (and the schedule) with the lifted validator.
    pub validate: bool,
    /// Print a parallel schedule.
    pub schedule: bool,
    /// JSON Lines output.
    pub json: bool,
    /// Types whose objects are resources for the scheduler.
    pub resource_types: Vec<String>,
}

impl PddlArgs {
    /// Defaults: `ehc` with `hff` (FF's configuration), no limits.
    pub fn new(domain: impl Into<PathBuf>, problem: impl Into<PathBuf>) -> PddlArgs {
        PddlArgs {
            domain: domain.into(),
            problem: problem.into(),
            search: "ehc".into(),
            heuristic: "hff".into(),
            time_limit: None,
            validate: false,
            schedule: false,
            json: false,
            resource_types: vec!["arm".into()],
        }
    }

    /// Parses `DOMAIN PROBLEM [flags]` (the arguments after the program name).
    pub fn parse(args: impl IntoIterator<Item = String>) -> Result<PddlArgs, Error> {
        let mut pos = Vec::new();
        let mut a = PddlArgs::new("", "");
        let mut it = args.into_iter();
        while let Some(x) = it.next() {
            let mut val = |name: &str| {
                it.next()
                    .ok_or_else(|| Error::Config(format!("{name} needs a value")))
            };
            match x.as_str() {
                "--search" => a.search = val("--search")?,
                "--heuristic" => a.heuristic = val("--heuristic")?,
                "--time-limit" => {
                    let v = val("--time-limit")?;
                    let t: f64 = v.parse().map_err(|_| {
                        Error::Config(format!("--time-limit: `{v}` is not a number of seconds"))
                    })?;
                    if !(t >= 0.0 && t.is_finite()) {
                        return Err(Error::Config(format!(
                            "--time-limit: `{v}` is not a number of seconds"
                        )));
                    }
                    a.time_limit = Some(t);
                }
                "--resource-types" => {
                    a.resource_types = val("--resource-types")?
                        .split(',')
                        .map(|s| s.trim().to_lowercase())
                        .collect()
                }
                "--validate" => a.validate = true,
                "--schedule" => a.schedule = true,
                "--json" => a.json = true,
                f if f.starts_with("--") => {
                    return Err(Error::Config(format!("unknown flag `{f}`")));
                }
                _ => pos.push(x),
            }
        }
        let [d, p]: [String; 2] = pos
            .try_into()
            .map_err(|_| Error::Config("expected DOMAIN PROBLEM".into()))?;
        a.domain = d.into();
        a.problem = p.into();
        Ok(a)
    }
}

/// How the job ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// A plan was printed.
    Solved,
    /// The problem is proved unsolvable.
    Unsolvable,
    /// The time or memory limit was hit.
    OutOfTime,
}

impl Outcome {
    /// Exit code: 0 solved, 1 otherwise.
    pub fn exit_code(self) -> i32 {
        match self {
            Outcome::Solved => 0,
            Outcome::Unsolvable | Outcome::OutOfTime => 1,
        }
    }
}

/// Reads and parses a domain/problem pair.
pub fn load(
    domain: &std::path::Path,
    problem: &std::path::Path,
) -> Result<(Domain, Problem), Error> {
    let read = |p: &std::path::Path| {
        std::fs::read_to_string(p).map_err(|source| Error::Io {
            path: p.display().to_string(),
            source,
        })
    };
    let d = parse_domain(&domain.display().to_string(), &read(domain)?)?;
    let p = parse_problem(&problem.display().to_string(), &read(problem)?)?;
    Ok((d, p))
}

/// Runs the job, writing the result to `out`.
pub fn run(args: &PddlArgs, out: &mut impl Write) -> Result<Outcome, Error> {
    // Checked before anything else (`Duration::from_secs_f64` panics on NaN or a negative
    // number): callers that build `PddlArgs` themselves, as `relay pddl` does, skip `parse`.
    if let Some(t) = args.time_limit
        && !(t >= 0.0 && t.is_finite())
    {
        return Err(Error::Config(format!(
            "--time-limit: `{t}` is not a number of seconds"
        )));
    }
    let t0 = Instant::now();
    let (d, p) = load(&args.domain, &args.problem)?;
    let t_parse = t0.elapsed();
    let task = ground(&d, &p, &GroundOptions::default())?;
    let t_ground = t0.elapsed() - t_parse;
    let mut h = registry::heuristic(&args.heuristic, &task)?;
    let mut s = registry::search(&args.search, &SearchOptions::default())?;
    let limits = match args.time_limit {
        Some(t) => Limits::with_time(Duration::from_secs_f64(t)),
        None => Limits::default(),
    };
    let mut stats = SearchStats::default();
    if task.temporal && requires_concurrency(&task) {
        return run_concurrent(args, (&d, &p, &task), &limits, (t_parse, t_ground), out);
    }
    let t1 = Instant::now();
    let outcome = s.search(&task, h.as_mut(), &limits, &mut stats);
    let t_search = t1.elapsed();
    let times = serde_json::json!({"parse_s": t_parse.as_secs_f64(), "ground_s": t_ground.as_secs_f64(), "search_s": t_search.as_secs_f64()});
    let info = serde_json::json!({"facts": task.num_facts(), "operators": task.operators.len()});
    let ops = match outcome {
        SearchOutcome::Solved(ops) => ops,
        // no sequential plan of the compressed actions: a timed plan may still exist with
        // actions overlapping, which only the snap-action planner can find
        SearchOutcome::Unsolvable(_) if task.temporal => {
            return run_concurrent(args, (&d, &p, &task), &limits, (t_parse, t_ground), out);
        }
        other => {
            let (kind, reason, res) = match other {
                SearchOutcome::Unsolvable(r) => ("unsolvable", r, Outcome::Unsolvable),
                SearchOutcome::OutOfTime => (
                    "out_of_time",
                    "the time limit was reached".into(),
                    Outcome::OutOfTime,
                ),
                _ => (
                    "out_of_memory",
                    "the state limit was reached".into(),
                    Outcome::OutOfTime,
                ),
            };
            let data = serde_json::json!({"outcome": kind, "reason": reason, "stats": stats, "times": times, "task": info});
            write_no_plan(args, out, &data, &stats)?;
            return Ok(res);
        }
    };
    let plan = Plan::from_ops(&task, &ops);
    let cost = plan_cost(&task, &ops);
    let verdict = if args.validate {
        let v = validate(&d, &p, &plan)?;
        if let Verdict::Invalid { .. } = v {
            return Err(Error::Plan(format!(
                "internal error: the planner returned a plan the validator rejects: {v}"
            )));
        }
        Some(v)
    } else {
        None
    };
    let schedule = if args.schedule || task.temporal {
        let mut so = ScheduleOptions::for_task(&task);
        so.resource_types = args.resource_types.clone();
        let (_, sch) = improve(&task, &ops, &so, 10);
        if args.validate {
            let v = validate_schedule(&d, &p, &sch, so.epsilon)?;
            if !v.is_valid() {
                return Err(Error::Plan(format!(
                    "internal error: the schedule does not validate: {v}"
                )));
            }
        }
        Some(sch)
    } else {
        None
    };
    if args.json {
        json_line(
            out,
            &serde_json::json!({
                "outcome": "solved", "plan": plan.steps.iter().map(|s| s.to_string()).collect::<Vec<_>>(), "cost": cost, "length": plan.len(),
                "valid": verdict.as_ref().map(|v| v.is_valid()), "schedule": schedule, "stats": stats, "times": times, "task": info,
                "search": args.search, "heuristic": args.heuristic}),
        )?;
    } else {
        write!(out, "{}", CostedPlan(&plan, cost, task.unit_cost))?;
        if let Some(v) = &verdict {
            writeln!(out, "; validated: {v}")?;
        }
        if let Some(sch) = &schedule {
            write!(out, "{sch}")?;
            if args.validate {
                writeln!(out, "; schedule validated")?;
            }
        }
        writeln!(
            out,
            "; {} + {}: {} facts, {} operators; expanded {} generated {} evaluated {}",
            args.search,
            args.heuristic,
            task.num_facts(),
            task.operators.len(),
            stats.expanded,
            stats.generated,
            stats.evaluated
        )?;
        writeln!(
            out,
            "; parse {:.3}s ground {:.3}s search {:.3}s",
            t_parse.as_secs_f64(),
            t_ground.as_secs_f64(),
            t_search.as_secs_f64()
        )?;
    }
    Ok(Outcome::Solved)
}

/// The job for a durative task that requires concurrency: the snap-action planner, the timed
/// plan validated against the lifted domain when asked.
/// Reports a run without a plan: one JSON record (`data` holds `outcome` and `reason`), or
/// IPC comment lines with the reason and the search statistics.
fn write_no_plan(
    args: &PddlArgs,
    out: &mut impl Write,
    data: &serde_json::Value,
    stats: &SearchStats,
) -> Result<(), Error> {
    if args.json {
        json_line(out, data)?;
    } else {
        let text = |k: &str| data[k].as_str().unwrap_or_default().to_owned();
        writeln!(out, "; {}: {}", text("outcome"), text("reason"))?;
        writeln!(
            out,
            "; expanded {} generated {} evaluated {}",
            stats.expanded, stats.generated, stats.evaluated
        )?;
    }
    Ok(())
}

fn run_concurrent(
    args: &PddlArgs,
    (d, p, task): (&Domain, &Problem, &Task),
    limits: &Limits,
    (t_parse, t_ground): (Duration, Duration),
    out: &mut impl Write,
) -> Result<Outcome, Error> {
    let mut so = ScheduleOptions::for_task(task);
    so.resource_types = args.resource_types.clone();
    let mut stats = SearchStats::default();
    let t1 = Instant::now();
    let outcome = plan_concurrent(task, &so, limits, &mut stats)?;
    let t_search = t1.elapsed();
    let times = serde_json::json!({"parse_s": t_parse.as_secs_f64(), "ground_s": t_ground.as_secs_f64(), "search_s": t_search.as_secs_f64()});
    let info = serde_json::json!({"facts": task.num_facts(), "operators": task.operators.len()});
    let sch = match outcome {
        TemporalOutcome::Solved(sch) => sch,
        other => {
            let (kind, reason, res) = match other {
                TemporalOutcome::Unsolvable(r) => ("unsolvable", r, Outcome::Unsolvable),
                TemporalOutcome::OutOfTime => (
                    "out_of_time",
                    "the time limit was reached".into(),
                    Outcome::OutOfTime,
                ),
                _ => (
                    "out_of_memory",
                    "the state limit was reached".into(),
                    Outcome::OutOfTime,
                ),
            };
            let data = serde_json::json!({"outcome": kind, "reason": reason, "planner": "snap", "stats": stats, "times": times, "task": info});
            write_no_plan(args, out, &data, &stats)?;
            return Ok(res);
        }
    };
    let valid = if args.validate {
        let v = validate_schedule(d, p, &sch, so.epsilon)?;
        if !v.is_valid() {
            return Err(Error::Plan(format!(
                "internal error: the temporal planner returned a timed plan the validator rejects: {v}"
            )));
        }
        Some(true)
    } else {
        None
    };
    if args.json {
        json_line(
            out,
            &serde_json::json!({
                "outcome": "solved", "planner": "snap", "schedule": sch, "makespan": sch.makespan,
                "valid": valid, "stats": stats, "times": times, "task": info}),
        )?;
    } else {
        write!(out, "{sch}")?;
        if valid.is_some() {
            writeln!(out, "; schedule validated")?;
        }
        writeln!(
            out,
            "; snap-action search + hff (required concurrency): {} facts, {} operators; expanded {} generated {} evaluated {}",
            task.num_facts(),
            task.operators.len(),
            stats.expanded,
            stats.generated,
            stats.evaluated
        )?;
        writeln!(
            out,
            "; parse {:.3}s ground {:.3}s search {:.3}s",
            t_parse.as_secs_f64(),
            t_ground.as_secs_f64(),
            t_search.as_secs_f64()
        )?;
    }
    Ok(Outcome::Solved)
}

/// Writes one JSON Lines record `{"type": "task_plan", "data": data}`: the envelope of every
/// `--json` output of the workspace's CLI (relay's `src/json.rs` writes the same for its other
/// commands; taskplan depends on no other crate of the workspace, so it has its own four lines).
fn json_line(out: &mut impl Write, data: &serde_json::Value) -> Result<(), Error> {
    let envelope = serde_json::json!({ "type": "task_plan", "data": data });
    writeln!(out, "{envelope}")?;
    Ok(())
}
