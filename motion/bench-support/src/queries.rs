//! Seeded random multi-arm queries: a start and a goal joint vector per arm, all arms valid
//! together at both.
use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use motion::scene::{Scene, SceneError};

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
    // Every robot known and none twice (the group check's errors).
    let home: Vec<Vec<f64>> = robots
        .iter()
        .map(|id| scene.configuration(id).map(<[f64]>::to_vec))
        .collect::<Result<_, _>>()?;
    let refs: Vec<&[f64]> = home.iter().map(Vec::as_slice).collect();
    scene.is_valid_together(robots, &refs)?;
    let bounds: Vec<motion::JointBounds> = robots
        .iter()
        .map(|id| scene.world().joint_bounds(id))
        .collect::<Result<_, _>>()?;
    let tips: Vec<String> = robots
        .iter()
        .map(|id| Ok(scene.world().chain(id)?.tip().to_owned()))
        .collect::<Result<_, SceneError>>()?;
    let tip = |i: usize, q: &[f64]| -> nalgebra::Vector3<f64> {
        scene
            .link_pose(robots[i], q, &tips[i])
            .expect("a valid joint vector")
            .translation
            .vector
    };
    let bases: Vec<nalgebra::Vector3<f64>> = robots
        .iter()
        .map(|id| Ok(scene.base_pose(id)?.translation.vector))
        .collect::<Result<_, SceneError>>()?;
    let centre = bases.iter().sum::<nalgebra::Vector3<f64>>() / bases.len() as f64;
    let horizontal = |v: nalgebra::Vector3<f64>| (v.x * v.x + v.y * v.y).sqrt();
    let mean_r = bases.iter().map(|b| horizontal(b - centre)).sum::<f64>() / bases.len() as f64;
    let radius = 0.6 * if bases.len() > 1 { mean_r } else { 0.5 };
    let in_space = |i: usize, q: &[f64]| match space {
        QuerySpace::Anywhere => true,
        QuerySpace::Shared | QuerySpace::Exchange => {
            let d = tip(i, q) - centre;
            horizontal(d) <= radius && (0.0..=0.6).contains(&d.z)
        }
    };
    let valid_together = |ids: &[&str], qs: &[&[f64]]| {
        scene
            .is_valid_together(ids, qs)
            .expect("joint vectors of the robots' lengths")
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let sample = |rng: &mut ChaCha8Rng| -> Option<Vec<Vec<f64>>> {
        'restart: for _ in 0..100 {
            let mut qs: Vec<Vec<f64>> = Vec::with_capacity(robots.len());
            for i in 0..robots.len() {
                let found = (0..20_000).find_map(|_| {
                    let q = bounds[i].sample(rng);
                    if !in_space(i, &q) {
                        return None;
                    }
                    let mut moving: Vec<&[f64]> = qs.iter().map(Vec::as_slice).collect();
                    moving.push(&q);
                    valid_together(&robots[..=i], &moving).then_some(q.clone())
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
    let exchange =
        |rng: &mut ChaCha8Rng, start: &[Vec<f64>]| -> Result<Option<Vec<Vec<f64>>>, SceneError> {
            let n = robots.len();
            let mut goals: Vec<Vec<f64>> = Vec::with_capacity(n);
            for i in 0..n {
                let p = tip((i + 1) % n, &start[(i + 1) % n]);
                let local =
                    scene.base_pose(robots[i])?.inverse() * Isometry3::translation(p.x, p.y, p.z);
                let chain = scene.world().chain(robots[i])?;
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
                    let mut moving: Vec<&[f64]> = goals.iter().map(Vec::as_slice).collect();
                    moving.push(&q);
                    if valid_together(&robots[..=i], &moving) {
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

/// One multi-arm query: each arm's start joint vector, and each arm's goal.
pub type MultiQuery = (Vec<Vec<f64>>, Vec<Vec<f64>>);
