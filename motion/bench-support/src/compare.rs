//! Prioritised against centralised planning on the same queries, each plan re-checked finely.
use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use motion::multi::{Move, PrioritisedOptions, check_sequence, plan_centralised, plan_prioritised};
use motion::scene::{Scene, SceneError};
use motion::{MotionCheck, PlannerConfig};

use crate::queries::{MultiQuery, QuerySpace, random_queries};
use relay_stats::median;

/// How a multi-arm query was solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// [`plan_prioritised`]: one arm after another, retreats as needed.
    Prioritised,
    /// [`plan_centralised`]: all arms in one composite space.
    Centralised,
}

/// One mode's results over the queries of [`compare_modes`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeReport {
    /// Number of arms.
    pub arms: usize,
    /// The mode.
    pub mode: Mode,
    /// Number of queries.
    pub queries: usize,
    /// Fraction of the queries solved, in [0, 1].
    pub success_rate: f64,
    /// Median wall-clock time per query in milliseconds, over all queries (a failed query
    /// counts the time it took, at least the time limit).
    pub median_ms: f64,
}

/// Centralised against prioritised planning on the same queries: [`random_queries`] in the
/// arms' shared workspace ([`QuerySpace::Shared`]) with `seed`, solved and re-checked as
/// [`compare_modes_on`] does. Returns one report per mode, prioritised first.
pub fn compare_modes(
    scene: &Scene,
    robots: &[&str],
    queries: usize,
    seed: u64,
    config: &PlannerConfig,
) -> Result<Vec<ModeReport>, SceneError> {
    compare_modes_in(scene, robots, queries, seed, QuerySpace::Shared, config)
}

/// [`compare_modes`] on queries drawn in `space`.
pub fn compare_modes_in(
    scene: &Scene,
    robots: &[&str],
    queries: usize,
    seed: u64,
    space: QuerySpace,
    config: &PlannerConfig,
) -> Result<Vec<ModeReport>, SceneError> {
    let qs = random_queries(scene, robots, queries, seed, space)?;
    compare_modes_on(scene, robots, &qs, config)
}

/// Centralised against prioritised planning on the given queries (a query may repeat: each
/// runs with its own seed). Query `i` is solved by [`plan_prioritised`] (every arm to its
/// goal, in the order of `robots`, with [`PrioritisedOptions::default`]) and by
/// [`plan_centralised`], both with `config` and seed `config.seed + i` (its time limit per
/// solve: a prioritised query makes one or more solves, a centralised one exactly one). A
/// query counts as solved only when its plan also passes a re-check at a quarter of the
/// scene's edge resolution ([`check_sequence`] for the prioritised motions, all arms moving
/// at once along the composite path for the centralised one). Returns one report per mode,
/// prioritised first. Starts and goals are checked first: each arm's must be valid, and all arms' starts
/// (and all goals) valid together.
pub fn compare_modes_on(
    scene: &Scene,
    robots: &[&str],
    queries: &[MultiQuery],
    config: &PlannerConfig,
) -> Result<Vec<ModeReport>, SceneError> {
    for (i, (start, goal)) in queries.iter().enumerate() {
        for (what, qs) in [("start", start), ("goal", goal)] {
            if qs.len() != robots.len() {
                return Err(SceneError::InvalidArgument(format!(
                    "query {i}: {} robots but {} {what} joint vectors",
                    robots.len(),
                    qs.len()
                )));
            }
            let refs: Vec<&[f64]> = qs.iter().map(Vec::as_slice).collect();
            if !scene.is_valid_together(robots, &refs)? {
                return Err(SceneError::InvalidArgument(format!(
                    "query {i}: the {what}s of {} are not valid together",
                    robots.join(", ")
                )));
            }
        }
    }
    let at = |qs: &[Vec<f64>]| -> Result<Scene, SceneError> {
        let mut s = scene.clone();
        for (id, q) in robots.iter().zip(qs) {
            s.set_configuration(id, q)?;
        }
        Ok(s)
    };
    let fine = scene.world().edge_resolution() / 4.0;
    let (mut pt, mut ct, mut ps, mut cs) = (Vec::new(), Vec::new(), 0usize, 0usize);
    let options = PrioritisedOptions::default();
    for (i, (start, goal)) in queries.iter().enumerate() {
        let mut config = config.clone();
        config.seed = config.seed.wrapping_add(i as u64);
        let from = at(start)?;
        let moves: Vec<Move> = robots
            .iter()
            .zip(goal)
            .map(|(id, g)| Move::joints(*id, g.clone()))
            .collect();
        let t = Instant::now();
        let out = plan_prioritised(&from, &moves, &options, &config)?;
        pt.push(t.elapsed().as_secs_f64() * 1e3);
        if out.is_complete() {
            let mut s = from.clone();
            match check_sequence(&mut s, &out.motions, fine)? {
                None => ps += 1,
                Some(v) => tracing::warn!(query = i, ?v, "prioritised plan fails the re-check"),
            }
        }

        let from = Arc::new(from);
        let t = Instant::now();
        let plan = plan_centralised(&from, robots, goal, &config)?;
        ct.push(t.elapsed().as_secs_f64() * 1e3);
        if let Some(path) = plan.solution.outcome.exact_path() {
            let mut ok = true;
            for (a, b) in path.states().zip(path.states().skip(1)) {
                if from.check_motion_together(robots, a, b, fine)? != MotionCheck::Valid {
                    ok = false;
                    break;
                }
            }
            if ok {
                cs += 1;
            } else {
                tracing::warn!(query = i, "centralised path fails the re-check");
            }
        }
    }
    let n = queries.len();
    let rate = |s: usize| if n == 0 { 0.0 } else { s as f64 / n as f64 };
    Ok(vec![
        ModeReport {
            arms: robots.len(),
            mode: Mode::Prioritised,
            queries: n,
            success_rate: rate(ps),
            median_ms: median(pt),
        },
        ModeReport {
            arms: robots.len(),
            mode: Mode::Centralised,
            queries: n,
            success_rate: rate(cs),
            median_ms: median(ct),
        },
    ])
}
