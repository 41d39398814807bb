//! `relay bench motion SCENARIO`: single-arm planning time and success per planner over the
//! scenario's queries (or seeded random valid queries when it lists none), and the collision
//! checks per second of its scene. Every returned path is re-checked at a quarter of the
//! scene's edge resolution, or at [`FINE_RECHECK`] if that is finer; a path that fails the
//! re-check counts as a failure. `--arena OUT.db` also writes every run to a Planner Arena
//! database (see [`relay::arena`] and the `runs` columns in `arena_run`).
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use motion::scene::collision_checks_on_this_thread;
use motion_bench::stats::percentile;
use motion_bench::{Mode, MultiQuery, QuerySpace, compare_modes_in, compare_modes_on};

/// The coarsest resolution (radians) at which benchmarked paths are re-checked.
const FINE_RECHECK: f64 = 0.01;
use motion::scene::{Scene, plan_joint_motion};
use motion::{MotionCheck, PlannerConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relay::arena::{ArenaWriter, Experiment, PlannerRuns, Run, Status, Value};
use relay::scenario::{QueryGoal, Scenario};

use crate::exit::CmdResult;

/// Arguments of `relay bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

/// What to benchmark.
#[derive(Debug, Subcommand)]
pub enum BenchWhat {
    /// Motion planning in a scenario's scene.
    Motion(MotionBenchArgs),
    /// The whole `relay plan` pipeline on scenarios with tasks.
    Plan(super::bench_plan::PlanBenchArgs),
    /// `relay run` on random grocery problems per change kind and item count (thesis Fig. 5.13).
    Grocery(super::bench_grocery::GroceryBenchArgs),
    /// Meet points on random arm pairs against the sampling baseline, with a dense ground truth.
    Meetpoint(super::bench_meetpoint::MeetpointBenchArgs),
}

/// Arguments of `relay bench motion`.
#[derive(Debug, Args)]
pub struct MotionBenchArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Planners to compare (OMPL class names or AStarGrid); repeat the flag for several
    /// (default: the scenario's planner).
    #[arg(long = "planner")]
    pub planners: Vec<String>,
    /// Queries per planner: the scenario's queries in turn, each run with its own seed (at
    /// least 1).
    #[arg(long, default_value_t = 100, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub queries: usize,
    /// First seed; query i runs with seed + i (wrapping round at 2^64).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Override the time limit per query (seconds).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Random configurations for the collision-check throughput (at least 1).
    #[arg(long, default_value_t = 100_000, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub checks: usize,
    /// Compare prioritised and centralised multi-arm planning on the scenario's first N
    /// robots (seeded random start/goal pairs; the other robots stand still) instead.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=8))]
    pub arms: Option<u16>,
    /// With `--arms`: where the queries put the tools — `shared` (over the arms' shared
    /// workspace), `exchange` (each goal where the next arm's tool starts), `anywhere`, or
    /// `scenario` (the scenario's `[[queries]]`: query k of each of the N arms together make
    /// the k-th multi-arm query, repeated in turn, each run with its own seed).
    #[arg(long, default_value = "shared")]
    pub queries_in: String,
    /// One JSON line per planner, `{"type":"bench_motion","data":{"scene","planner","queries",
    /// "success_rate","median_ms","p95_ms","checks_per_s"}}`; with `--arms`, one per mode,
    /// `{"type":"bench_modes","data":{"scene","arms","mode","queries","success_rate",
    /// "median_ms"}}`.
    #[arg(long)]
    pub json: bool,
    /// Also write every run to this Planner Arena database (OMPL's benchmark schema: one
    /// experiment for the scenario, one planner configuration per `--planner`, one row of
    /// `runs` per query; replaced if it exists, written whole or not at all). Not with
    /// `--arms`.
    #[arg(long, value_name = "OUT.db")]
    pub arena: Option<PathBuf>,
}

/// One query: robot, start and joint goal.
struct Query {
    robot: String,
    start: Vec<f64>,
    goal: Vec<f64>,
}

/// Runs `relay bench`.
pub fn run(args: &BenchArgs) -> CmdResult {
    match &args.what {
        BenchWhat::Motion(m) => motion(m),
        BenchWhat::Plan(p) => super::bench_plan::run(p),
        BenchWhat::Grocery(g) => super::bench_grocery::run_bench(g),
        BenchWhat::Meetpoint(m) => super::bench_meetpoint::run(m),
    }
}

/// Seeded random valid joint vectors of `robot`.
fn random_valid(scene: &Scene, robot: &str, rng: &mut ChaCha8Rng) -> anyhow::Result<Vec<f64>> {
    let bounds = scene.world().joint_bounds(robot)?;
    for _ in 0..100_000 {
        let q = bounds.sample(rng);
        if scene.is_valid(robot, &q)? {
            return Ok(q);
        }
    }
    bail!("robot '{robot}': no valid configuration in 100000 random samples")
}

fn queries(scenario: &Scenario, scene: &Scene, seed: u64) -> anyhow::Result<Vec<Query>> {
    let mut out = Vec::new();
    for (i, q) in scenario.queries.iter().enumerate() {
        let goal = match &q.goal {
            QueryGoal::Joints(g) => g.clone(),
            QueryGoal::Pose(_) => bail!(
                "{}: queries[{i}]: tool-pose goals are not benchmarked yet; give joint goals",
                scenario.path.display()
            ),
        };
        for (what, v) in [("start", &q.start), ("goal", &goal)] {
            if !scene.is_valid(&q.robot, v)? {
                bail!(
                    "{}: queries[{i}].{what} is in collision",
                    scenario.path.display()
                );
            }
        }
        out.push(Query {
            robot: q.robot.clone(),
            start: q.start.clone(),
            goal,
        });
    }
    if out.is_empty() {
        let robot = scenario
            .robots
            .first()
            .with_context(|| format!("{}: no robots", scenario.path.display()))?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..20 {
            out.push(Query {
                robot: robot.id.clone(),
                start: random_valid(scene, &robot.id, &mut rng)?,
                goal: random_valid(scene, &robot.id, &mut rng)?,
            });
        }
    }
    Ok(out)
}

/// Validity checks per second of single random configurations of `robot` (VAMP's measure).
fn checks_per_second(scene: &Scene, robot: &str, n: usize, seed: u64) -> anyhow::Result<f64> {
    let bounds = scene.world().joint_bounds(robot)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let states: Vec<Vec<f64>> = (0..n).map(|_| bounds.sample(&mut rng)).collect();
    let t = Instant::now();
    let mut valid = 0usize;
    for q in &states {
        valid += usize::from(scene.is_valid(robot, q)?);
    }
    let s = t.elapsed().as_secs_f64();
    tracing::debug!(valid, n, "collision throughput sample");
    Ok(states.len() as f64 / s)
}

/// Switches `config` to planner `name`, keeping the scenario's params that it also has
/// (`range`, ...).
fn retarget(config: &mut PlannerConfig, name: &str, dof: usize) -> anyhow::Result<()> {
    if config.name != name {
        let info = motion::describe_planner(name, dof)?;
        config.name = name.to_owned();
        config
            .params
            .retain(|k, _| info.params.iter().any(|p| p.name == *k));
    }
    Ok(())
}

/// The scenario's joint queries grouped for the arms `ids`: the k-th multi-arm query is the
/// k-th `[[queries]]` entry of each arm (as many as the arm with the fewest has).
fn scenario_queries(scenario: &Scenario, ids: &[&str]) -> anyhow::Result<Vec<MultiQuery>> {
    let file = scenario.path.display();
    let mut per_arm: Vec<Vec<(Vec<f64>, Vec<f64>)>> = vec![Vec::new(); ids.len()];
    for (i, q) in scenario.queries.iter().enumerate() {
        let Some(a) = ids.iter().position(|id| *id == q.robot) else {
            continue;
        };
        let goal = match &q.goal {
            QueryGoal::Joints(g) => g.clone(),
            QueryGoal::Pose(_) => bail!(
                "{file}: queries[{i}]: tool-pose goals are not benchmarked with --arms; give \
                 joint goals"
            ),
        };
        per_arm[a].push((q.start.clone(), goal));
    }
    if let Some(a) = per_arm.iter().position(Vec::is_empty) {
        bail!(
            "{file}: --queries-in scenario: no [[queries]] entry for robot '{}'",
            ids[a]
        );
    }
    let sets = per_arm.iter().map(Vec::len).min().unwrap_or(0);
    Ok((0..sets)
        .map(|k| {
            per_arm
                .iter()
                .map(|qs| qs[k].clone())
                .unzip::<Vec<f64>, Vec<f64>, Vec<_>, Vec<_>>()
        })
        .collect())
}

fn multi(args: &MotionBenchArgs, arms: usize) -> CmdResult {
    if let Some(db) = &args.arena {
        bail!(
            "{}: --arena is not written with --arms (multi-arm modes are not OMPL planner \
             runs); drop one of them",
            db.display()
        );
    }
    let scenario = Scenario::load(&args.scenario)?;
    let file = args.scenario.display();
    if scenario.robots.len() < arms {
        bail!(
            "{file}: --arms {arms}: the scenario has {} robots",
            scenario.robots.len()
        );
    }
    let space = match args.queries_in.as_str() {
        "shared" => Some(QuerySpace::Shared),
        "exchange" => Some(QuerySpace::Exchange),
        "anywhere" => Some(QuerySpace::Anywhere),
        "scenario" => None,
        other => {
            bail!("--queries-in: '{other}' is not one of shared, exchange, anywhere, scenario")
        }
    };
    let scene = scenario.build_scene()?;
    let ids: Vec<&str> = scenario.robots[..arms]
        .iter()
        .map(|r| r.id.as_str())
        .collect();
    let mut config = scenario.planner.clone();
    if let Some(p) = args.planners.first() {
        let dof = scene.world().dof(ids[0])?;
        retarget(&mut config, p, dof)?;
    }
    if let Some(t) = args.time_limit {
        config.time_limit = t;
    }
    config.seed = args.seed;
    let reports = match space {
        Some(space) => compare_modes_in(&scene, &ids, args.queries, args.seed, space, &config),
        None => {
            let sets = scenario_queries(&scenario, &ids)?;
            let qs: Vec<MultiQuery> = (0..args.queries)
                .map(|i| sets[i % sets.len()].clone())
                .collect();
            compare_modes_on(&scene, &ids, &qs, &config)
        }
    }
    .with_context(|| format!("{file}: --arms {arms}"))?;
    let mut out = std::io::stdout().lock();
    for r in reports {
        let mode = match r.mode {
            Mode::Prioritised => "prioritised",
            Mode::Centralised => "centralised",
        };
        if args.json {
            let data = serde_json::json!({
                "scene": scenario.name,
                "arms": r.arms,
                "mode": mode,
                "queries": r.queries,
                "success_rate": r.success_rate,
                "median_ms": r.median_ms,
            });
            crate::json::line(&mut out, "bench_modes", data)?;
        } else {
            writeln!(
                out,
                "{} {} arms {mode} ({}): {:.0}% of {} solved, median {:.3} ms",
                scenario.name,
                r.arms,
                config.name,
                r.success_rate * 100.0,
                r.queries,
                r.median_ms
            )?;
        }
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

fn motion(args: &MotionBenchArgs) -> CmdResult {
    super::numbers::check_seconds("--time-limit", args.time_limit)?;
    if let Some(arms) = args.arms {
        return multi(args, usize::from(arms));
    }
    // An unwritable database is bad input before anything is timed.
    let mut arena = args.arena.as_deref().map(ArenaWriter::create).transpose()?;
    let date = relay::arena::utc_now();
    let began = Instant::now();
    let scenario = Scenario::load(&args.scenario)?;
    let scene = Arc::new(scenario.build_scene()?);
    let queries = queries(&scenario, &scene, args.seed)?;
    let planners = if args.planners.is_empty() {
        vec![scenario.planner.name.clone()]
    } else {
        args.planners.clone()
    };
    let fine = (scene.world().edge_resolution() / 4.0).min(FINE_RECHECK);
    let checks_per_s = checks_per_second(&scene, &queries[0].robot, args.checks, args.seed)?;
    let mut out = std::io::stdout().lock();
    let mut planner_runs = Vec::new();
    for name in &planners {
        let mut config: PlannerConfig = scenario.planner.clone();
        retarget(&mut config, name, scene.world().dof(&queries[0].robot)?)?;
        if let Some(t) = args.time_limit {
            config.time_limit = t;
        }
        let bar = super::progress::bar(args.queries, name.clone(), args.json);
        let mut runs = Vec::with_capacity(if arena.is_some() { args.queries } else { 0 });
        let mut times = Vec::with_capacity(args.queries);
        let mut solved = 0usize;
        let mut states_checked = 0u64;
        let mut passes = 0u64;
        for i in 0..args.queries {
            let q = &queries[i % queries.len()];
            config.seed = args.seed.wrapping_add(i as u64);
            let before = collision_checks_on_this_thread();
            let t = Instant::now();
            let solution = plan_joint_motion(&scene, &q.robot, &q.start, &q.goal, &config)
                .with_context(|| format!("{}: [planner]", scenario.path.display()))?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let collision_checks = collision_checks_on_this_thread() - before;
            passes += collision_checks;
            states_checked += solution.stats.state_checks;
            let mut correct = None;
            if let Some(path) = solution.outcome.exact_path() {
                let ok = path.states().zip(path.states().skip(1)).all(|(a, b)| {
                    matches!(
                        scene.check_motion(&q.robot, a, b, fine),
                        Ok(MotionCheck::Valid)
                    )
                });
                correct = Some(ok);
                if ok {
                    solved += 1;
                } else {
                    tracing::warn!(planner = %name, query = i, "path fails the fine re-check");
                }
            }
            if arena.is_some() {
                runs.push(arena_run(
                    ms,
                    &solution,
                    correct,
                    collision_checks,
                    i % queries.len(),
                ));
            }
            times.push(ms);
            bar.inc(1);
        }
        bar.finish_and_clear();
        planner_runs.push(PlannerRuns {
            name: arena_planner_name(name),
            settings: arena_settings(&config),
            runs,
        });
        times.sort_by(f64::total_cmp);
        let median = percentile(&times, 0.5);
        let p95 = percentile(&times, 0.95);
        let rate = solved as f64 / args.queries.max(1) as f64;
        if args.json {
            let data = serde_json::json!({
                "scene": scenario.name,
                "planner": name,
                "queries": args.queries,
                "success_rate": rate,
                "median_ms": median,
                "p95_ms": p95,
                "checks_per_s": checks_per_s,
            });
            crate::json::line(&mut out, "bench_motion", data)?;
        } else {
            writeln!(
                out,
                "{} {name}: {solved}/{} solved, median {median:.3} ms, p95 {p95:.3} ms, \
                 {:.0} OMPL state checks and {:.0} collision checks (edges included) per \
                 query; {:.0} collision checks/s",
                scenario.name,
                args.queries,
                states_checked as f64 / args.queries.max(1) as f64,
                passes as f64 / args.queries.max(1) as f64,
                checks_per_s
            )?;
        }
    }
    out.flush()?;
    if let Some(mut db) = arena.take() {
        let robot = &queries[0].robot;
        let setup = format!(
            "relay bench motion {}\nrobot {robot}, {} queries in turn ({}), run i with seed \
             {} + i\nedge resolution {} rad, paths re-checked at {fine} rad\n",
            args.scenario.display(),
            queries.len(),
            if scenario.queries.is_empty() {
                "seeded random valid start/goal pairs"
            } else {
                "the scenario's [[queries]]"
            },
            args.seed,
            scene.world().edge_resolution(),
        );
        db.add_experiment(&Experiment {
            name: scenario.name.clone(),
            totaltime: began.elapsed().as_secs_f64(),
            timelimit: args.time_limit.unwrap_or(scenario.planner.time_limit),
            memorylimit: 0.0,
            runcount: args.queries as i64,
            version: arena_version(),
            hostname: relay::arena::hostname(),
            cpuinfo: relay::arena::cpu_info(),
            date,
            seed: args.seed.to_string(),
            setup,
            planners: planner_runs,
        })?;
        db.finish()?;
    }
    Ok(ExitCode::SUCCESS)
}

/// One query's row of `runs`: `time` (s, the wall time the JSON's median and p95 are over),
/// `solved` (an exact path that passed the fine re-check: the JSON's success; unlike OMPL's
/// `solved`, an approximate solution is not solved), `approximate_solution`,
/// `correct_solution` (the re-check of an exact path), `solution_length` (joint space, rad)
/// and `solution_segments` of the exact or approximate path, `status` (OMPL's
/// `PlannerStatus`), `solve_time` (inside OMPL's `solve`) and `postprocess_time` (s, both
/// within `time`), `state_checks`, `collision_checks`, and `query` (the index of the query in
/// turn). Run `i` of a planner used seed `experiments.seed + i`.
fn arena_run(
    ms: f64,
    solution: &motion::Solution,
    correct: Option<bool>,
    collision_checks: u64,
    query: usize,
) -> Run {
    let path = match &solution.outcome {
        motion::PlanOutcome::Exact(p) | motion::PlanOutcome::Approximate { path: p, .. } => Some(p),
        _ => None,
    };
    let int = |n: u64| Value::Integer(i64::try_from(n).ok());
    Run::default()
        .with("time", Value::Real(Some(ms / 1e3)))
        .with("solved", Value::Boolean(Some(correct == Some(true))))
        .with(
            "approximate_solution",
            Value::Boolean(Some(matches!(
                solution.outcome,
                motion::PlanOutcome::Approximate { .. }
            ))),
        )
        .with("correct_solution", Value::Boolean(correct))
        .with("solution_length", Value::Real(path.map(|p| p.length())))
        .with(
            "solution_segments",
            Value::Integer(path.map(|p| p.len().saturating_sub(1) as i64)),
        )
        .with("status", Status::of(&solution.outcome).value())
        .with(
            "solve_time",
            Value::Real(Some(solution.stats.planning_time.as_secs_f64())),
        )
        .with(
            "postprocess_time",
            Value::Real(Some(solution.stats.postprocess_time.as_secs_f64())),
        )
        .with("state_checks", int(solution.stats.state_checks))
        .with("collision_checks", int(collision_checks))
        .with("query", Value::Integer(Some(query as i64)))
}

/// OMPL's name for a planner in a benchmark log (`geometric_RRTConnect`); Relay's own
/// `AStarGrid` keeps its name.
pub(crate) fn arena_planner_name(name: &str) -> String {
    if name == "AStarGrid" {
        name.to_owned()
    } else {
        format!("geometric_{name}")
    }
}

/// A planner configuration's settings: its parameters, time limit and simplification.
pub(crate) fn arena_settings(config: &PlannerConfig) -> Vec<(String, String)> {
    let mut s: Vec<(String, String)> = config
        .params
        .iter()
        .map(|(k, v)| (k.clone(), v.to_string()))
        .collect();
    s.push(("time_limit".into(), config.time_limit.to_string()));
    s.push(("simplify".into(), config.simplify.to_string()));
    s
}

/// The `version` of Relay's experiments: Relay's and OMPL's versions.
pub(crate) fn arena_version() -> String {
    let (a, b, c) = motion::ompl_version();
    format!("Relay {} (OMPL {a}.{b}.{c})", env!("CARGO_PKG_VERSION"))
}
