//! Benchmark support: the Panda cell, seeded random multi-arm queries, and the comparison of
//! prioritised and centralised planning on them.
use std::path::Path as FsPath;
use std::time::Instant;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::{Move, PrioritisedOptions, check_sequence, plan_centralised, plan_prioritised};
use crate::MotionCheck;
use crate::scene::{Geometry, Scene, SceneError, World};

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

/// Where [`random_queries`] puts the arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum QuerySpace {
    /// Anywhere in the joint space (uniform joint vectors).
    Anywhere,
    /// In the arms' shared workspace (default): each arm's tool (its chain's tip) within
    /// `0.6 R` horizontally of the centroid of the arms' bases, `R` being the bases' mean
    /// horizontal distance from it (0.5 m if there is one arm), and between the bases' mean
    /// height and 0.6 m above it — the region over a table the arms share, where they pick and
    /// place and get in each other's way.
    #[default]
    Shared,
    /// The arms exchange places: starts as [`QuerySpace::Shared`], and each arm's goal puts its
    /// tool where the next arm's tool starts (arm `i` to arm `i + 1`'s, the last to the
    /// first's), found by position-only IK — the relay pattern, in which the straight line
    /// between start and goal runs the arms through each other.
    Exchange,
}

/// `queries` seeded random queries for `robots`: a start and a goal joint vector per arm,
/// all arms valid together at the start and at the goal (in the scene as it stands, the
/// other robots at their current configurations), sampled in `space` (rejection sampling of
/// uniform joint vectors, arm by arm). The same seed gives the same queries.
#[allow(clippy::type_complexity)]
pub fn random_queries(
    scene: &Scene,
    robots: &[&str],
    queries: usize,
    seed: u64,
    space: QuerySpace,
) -> Result<Vec<(Vec<Vec<f64>>, Vec<Vec<f64>>)>, SceneError> {
    let idx = scene.group_indices(robots)?;
    let bases: Vec<nalgebra::Vector3<f64>> = idx
        .iter()
        .map(|&r| scene.base_pose_index(r).translation.vector)
        .collect();
    let centre = bases.iter().sum::<nalgebra::Vector3<f64>>() / bases.len() as f64;
    let horizontal = |v: nalgebra::Vector3<f64>| (v.x * v.x + v.y * v.y).sqrt();
    let mean_r = bases.iter().map(|b| horizontal(b - centre)).sum::<f64>() / bases.len() as f64;
    let radius = 0.6 * if bases.len() > 1 { mean_r } else { 0.5 };
    let in_space = |r: usize, q: &[f64]| match space {
        QuerySpace::Anywhere => true,
        QuerySpace::Shared | QuerySpace::Exchange => {
            let d = scene.tip_position_index(r, q) - centre;
            horizontal(d) <= radius && (0.0..=0.6).contains(&d.z)
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let sample = |rng: &mut ChaCha8Rng| -> Option<Vec<Vec<f64>>> {
        'restart: for _ in 0..100 {
            let mut qs: Vec<Vec<f64>> = Vec::with_capacity(idx.len());
            for &r in &idx {
                let found = (0..20_000).find_map(|_| {
                    let q: Vec<f64> = scene
                        .bounds_index(r)
                        .iter()
                        .map(|&(lo, hi)| rng.random_range(lo..=hi))
                        .collect();
                    if !in_space(r, &q) {
                        return None;
                    }
                    let mut moving: Vec<(usize, &[f64])> = idx
                        .iter()
                        .copied()
                        .zip(qs.iter().map(Vec::as_slice))
                        .collect();
                    moving.push((r, &q));
                    scene.group_valid(&moving, &[]).then_some(q.clone())
                });
                match found {
                    Some(q) => qs.push(q),
                    None => continue 'restart,
                }
            }
            return Some(qs);
        }
        None
    };
    // Exchange goals: arm i's tool to arm i+1's start tool position, by IK from seeded
    // random joint vectors, each goal valid together with the goals before it.
    let exchange = |rng: &mut ChaCha8Rng,
                    start: &[Vec<f64>]|
     -> Result<Option<Vec<Vec<f64>>>, SceneError> {
        let n = idx.len();
        let mut goals: Vec<Vec<f64>> = Vec::with_capacity(n);
        for (i, &r) in idx.iter().enumerate() {
            let p = scene.tip_position_index(idx[(i + 1) % n], &start[(i + 1) % n]);
            let local = scene.base_pose_index(r).inverse() * Isometry3::translation(p.x, p.y, p.z);
            let chain = scene.world().chain(scene.robot_id(r))?;
            let mut found = None;
            for _ in 0..20 {
                let options = kinematics::RobustIkOptions {
                    timeout: None,
                    max_attempts: 20,
                    strategy: kinematics::IkStrategy::Optimisation,
                    position_only: true,
                    rng_seed: rng.random(),
                    ..kinematics::RobustIkOptions::default()
                };
                let seed = chain.random_joint_vector(rng);
                let Ok(q) = chain.ik_robust(&local, &seed, &options) else {
                    continue;
                };
                let mut moving: Vec<(usize, &[f64])> = idx
                    .iter()
                    .copied()
                    .zip(goals.iter().map(Vec::as_slice))
                    .collect();
                moving.push((r, &q));
                if scene.group_valid(&moving, &[]) {
                    found = Some(q);
                    break;
                }
            }
            match found {
                Some(q) => goals.push(q),
                None => return Ok(None),
            }
        }
        Ok(Some(goals))
    };
    let mut out = Vec::with_capacity(queries);
    let fail = || {
        SceneError::InvalidArgument(format!(
            "no valid joint configuration of {} found in {space:?} by rejection sampling",
            robots.join(", ")
        ))
    };
    for _ in 0..queries {
        if space == QuerySpace::Exchange {
            let mut pair = None;
            for _ in 0..100 {
                let a = sample(&mut rng).ok_or_else(fail)?;
                if let Some(b) = exchange(&mut rng, &a)? {
                    pair = Some((a, b));
                    break;
                }
            }
            out.push(pair.ok_or_else(fail)?);
            continue;
        }
        let (Some(a), Some(b)) = (sample(&mut rng), sample(&mut rng)) else {
            return Err(fail());
        };
        out.push((a, b));
    }
    Ok(out)
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Centralised against prioritised planning on the same queries: [`random_queries`] in the
/// arms' shared workspace ([`QuerySpace::Shared`]) with `seed`, solved and re-checked as
/// [`compare_modes_on`] does. Returns one report per mode, prioritised first.
pub fn compare_modes(
    scene: &Scene,
    robots: &[&str],
    queries: usize,
    seed: u64,
    config: &crate::PlannerConfig,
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
    config: &crate::PlannerConfig,
) -> Result<Vec<ModeReport>, SceneError> {
    let qs = random_queries(scene, robots, queries, seed, space)?;
    compare_modes_on(scene, robots, &qs, config)
}

/// One multi-arm query: each arm's start joint vector, and each arm's goal.
pub type MultiQuery = (Vec<Vec<f64>>, Vec<Vec<f64>>);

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
    config: &crate::PlannerConfig,
) -> Result<Vec<ModeReport>, SceneError> {
    let idx = scene.group_indices(robots)?;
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
    let _ = idx;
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

        let from = std::sync::Arc::new(from);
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

/// The benchmark cell: `arms` (1 to 8) Pandas from `urdf` (tool `panda_hand_tcp`) named
/// `arm0`, `arm1`, ..., their bases on a circle around a shared round table, facing its
/// centre, neighbouring bases 1.0 m apart (circle radius `0.5 / sin(pi / arms)`: 0.5 m for 2
/// arms, 0.577 m for 3, 0.707 m for 4), so the workspaces (0.855 m reach) overlap over the
/// table. The table top is at z = 0 (the bases' height), 5 cm thick, its radius 0.2 m short of
/// the bases. Every arm stands at Franka's ready pose `[0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4]`; a
/// 1 cm safety margin.
pub fn panda_cell(urdf: impl AsRef<FsPath>, arms: usize) -> Result<Scene, SceneError> {
    let world = panda_cell_world(urdf, arms)?;
    let ready = [
        0.0,
        -std::f64::consts::FRAC_PI_4,
        0.0,
        -3.0 * std::f64::consts::FRAC_PI_4,
        0.0,
        std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_4,
    ];
    let mut s = world.into_scene();
    for i in 0..arms {
        s.set_configuration(&format!("arm{i}"), &ready)?;
    }
    Ok(s)
}

/// The world of [`panda_cell`] (every arm at its home configuration in its initial state).
pub fn panda_cell_world(urdf: impl AsRef<FsPath>, arms: usize) -> Result<World, SceneError> {
    if !(1..=8).contains(&arms) {
        return Err(SceneError::InvalidArgument(format!(
            "the Panda cell has 1 to 8 arms, not {arms}"
        )));
    }
    let radius = if arms == 1 {
        0.5
    } else {
        0.5 / (std::f64::consts::PI / arms as f64).sin()
    };
    let model = urdf_rs::read_file(urdf.as_ref()).map_err(|e| SceneError::UrdfFile {
        path: urdf.as_ref().to_path_buf(),
        message: e.to_string(),
    })?;
    let mut s = World::new();
    for i in 0..arms {
        let a = std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / arms as f64;
        let base = Isometry3::from_parts(
            Translation3::new(radius * a.cos(), radius * a.sin(), 0.0),
            // Facing the centre: the base's x axis points from the base to the origin.
            UnitQuaternion::from_euler_angles(0.0, 0.0, a + std::f64::consts::PI),
        );
        let id = format!("arm{i}");
        s.add_robot_from_model(&id, &model, "panda_link0", "panda_hand_tcp", base)?;
    }
    s.add_obstacle(
        "table",
        Geometry::Cylinder {
            radius: radius - 0.2,
            length: 0.05,
        },
        Isometry3::translation(0.0, 0.0, -0.025),
    )?;
    s.set_safety_margin(0.01)?;
    Ok(s)
}
