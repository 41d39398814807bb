//! Where a certified single-arm query's time goes: the discrete planning and the certification
//! of the returned path, separately, over seeds `0..N` of a scenario's first query.
//!
//! ```text
//! cargo run --release --example plan_certify -- scenarios/panda_shelves.toml 200
//! ```
//!
//! The scene plans with its discrete edge check only; each returned path is then certified
//! edge by edge at the scenario's `edge_tolerance` (without the repair a real query would
//! make). It prints the mean planning and certification times and collision passes per query,
//! the path's edges and joint-space length, and how many paths certified as they were. On a
//! shared machine, wall-clock times are noisy; `scripts/instructions-per-query.sh` counts
//! instructions instead.
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, bail};
use motion::MotionCheck;
use motion::scene::{Scene, collision_checks_on_this_thread, plan_joint_motion};
use relay::scenario::{QueryGoal, Scenario};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        bail!("usage: plan_certify SCENARIO [QUERIES]");
    };
    let n: u64 = match args.next() {
        Some(s) => s
            .parse()
            .with_context(|| format!("QUERIES: not a count: {s}"))?,
        None => 50,
    };
    let scenario = Scenario::load(&path)?;
    let Some(q) = scenario.queries.first() else {
        bail!("{path}: no [[queries]]");
    };
    let QueryGoal::Joints(goal) = &q.goal else {
        bail!("{path}: the first query needs a joint goal");
    };
    let mut world = scenario.build_world()?;
    let Some(tolerance) = world.edge_tolerance() else {
        bail!("{path}: [scene] has no edge_tolerance to certify with");
    };
    world.set_edge_tolerance(None)?;
    let world = Arc::new(world);
    let state = scenario.initial_state(&world)?;
    let scene = Arc::new(Scene::new(world, state)?);
    let (mut plan_s, mut cert_s, mut plan_checks, mut cert_checks) = (0.0, 0.0, 0, 0);
    let (mut edges, mut length, mut solved, mut certified) = (0, 0.0, 0, 0);
    for seed in 0..n {
        let mut config = scenario.planner.clone();
        config.seed = seed;
        let before = collision_checks_on_this_thread();
        let t = Instant::now();
        let solution = plan_joint_motion(&scene, &q.robot, &q.start, goal, &config)?;
        plan_s += t.elapsed().as_secs_f64();
        let planned = collision_checks_on_this_thread();
        plan_checks += planned - before;
        let Some(path) = solution.outcome.exact_path() else {
            continue;
        };
        solved += 1;
        let t = Instant::now();
        let mut all = true;
        for (a, b) in path.states().zip(path.states().skip(1)) {
            edges += 1;
            length += a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt();
            all &= scene.check_motion_certified(&q.robot, a, b, tolerance)? == MotionCheck::Valid;
        }
        cert_s += t.elapsed().as_secs_f64();
        cert_checks += collision_checks_on_this_thread() - planned;
        certified += usize::from(all);
    }
    let per = |x: f64| x / n.max(1) as f64;
    let per_path = |x: f64| x / solved.max(1) as f64;
    println!(
        "{}: plan {:.3} ms, {:.0} passes; certify {:.3} ms, {:.0} passes; {:.1} edges, length {:.2} rad per path; {certified}/{solved} paths certified as planned ({n} queries)",
        scenario.name,
        per(plan_s) * 1e3,
        per(plan_checks as f64),
        per(cert_s) * 1e3,
        per(cert_checks as f64),
        per_path(edges as f64),
        per_path(length),
    );
    Ok(())
}
