//! The meet-point benchmark behind `relay bench meetpoint` and the crate's `bench` example:
//! random arm pairs on one table, [`solve`] against the sampling baseline of multi-arm planners
//! in the same process, and a dense ground truth where neither found a handover.
//!
//! A pair: the giver's base at the origin, the taker's 0.3–1.6 m away in a random direction
//! ([`BenchConfig::hard`]: 1.2–1.7 m, thin lenses), both at random yaws and heights 0–0.2 m
//! above one table (a [`Support`] at z = 0 with 5 cm clearance); the default facing relation
//! (identity grasp, 5 cm gap). Every pair draws from one seeded generator, so the pairs are the
//! same whatever the methods do.
//!
//! - **Ours:** [`solve`] with [`BenchConfig::options`] (seed = the pair's index).
//! - **Baseline:** random points (above the support, outside the keep-out box) and uniform
//!   random orientations in the lens, IK for the giver (4 restarts) and then the taker at the
//!   pose the relation requires, until both succeed or [`BenchConfig::baseline_draws`] points
//!   were drawn. Its pose must pass the same verification as `solve`'s (FK, relation within
//!   the options' tolerances, limits, support, keep-out, manipulability).
//! - **Ground truth:** a pair is feasible when either method returned a verified pose, or else
//!   when the dense search finds one: a 5 cm grid of the lens (above the support, outside the
//!   keep-out box) × 64 giver orientations (16 Fibonacci approach directions × 4 rolls), IK for
//!   both arms (8 restarts each), verified, until one passes or [`BenchConfig::truth_poses`]
//!   poses were tried (then the pair counts as infeasible and as [`PairReport::truth_gave_up`]).
//!
//! Times exclude building the arms ([`Arm::new`] estimates each reach sphere).

use std::f64::consts::PI;
use std::fmt;
use std::time::Instant;

use kinematics::Kinematics;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::MeetpointError;
use crate::feasibility::verify;
use crate::guess::{Candidate, CandidateKind, Lens, Support};
use crate::options::MeetpointOptions;
use crate::problem::{Aabb, HandoverProblem};
use crate::relation::Relation;
use crate::{Arm, solve};

/// A robot of the benchmark, with where its URDF is and which chain of it is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Robot {
    /// Franka Emika Panda, `panda_link0` to `panda_hand_tcp`.
    Panda,
    /// Kinova Jaco2 7-DOF, `j2s7s300_link_base` to `j2s7s300_end_effector`.
    Jaco2,
    /// FANUC LR Mate 200iC, `base_link` to `tool0`.
    LrMate,
}

impl Robot {
    /// The short name used in pair labels (`panda`, `jaco2`, `lrmate`).
    pub fn name(self) -> &'static str {
        match self {
            Robot::Panda => "panda",
            Robot::Jaco2 => "jaco2",
            Robot::LrMate => "lrmate",
        }
    }

    /// The URDF's file name in the repository's `assets/robots/`.
    pub fn urdf_file(self) -> &'static str {
        match self {
            Robot::Panda => "panda.urdf",
            Robot::Jaco2 => "jaco2_7dof.urdf",
            Robot::LrMate => "lrmate200ic.urdf",
        }
    }

    /// The chain's base and tip links.
    pub fn links(self) -> (&'static str, &'static str) {
        match self {
            Robot::Panda => ("panda_link0", "panda_hand_tcp"),
            Robot::Jaco2 => ("j2s7s300_link_base", "j2s7s300_end_effector"),
            Robot::LrMate => ("base_link", "tool0"),
        }
    }
}

/// The pair types of the benchmark (issue 13): giver and taker.
pub const PAIR_TYPES: [(Robot, Robot); 4] = [
    (Robot::Panda, Robot::Panda),
    (Robot::Panda, Robot::Jaco2),
    (Robot::Panda, Robot::LrMate),
    (Robot::Jaco2, Robot::LrMate),
];

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchConfig {
    /// Random pairs per pair type (at least 1).
    pub pairs: usize,
    /// Seed of the pairs (and of the baseline's draws).
    pub seed: u64,
    /// The options of [`solve`]; `seed` is set to the pair's index.
    pub options: MeetpointOptions,
    /// Bases 1.2–1.7 m apart (thin lenses) and a 30 cm keep-out cube over the centre of the
    /// intersection circle, which blocks the analytic guess (the baseline and the ground truth
    /// respect it too).
    pub hard: bool,
    /// Points the baseline draws at most per pair (default: 2000).
    pub baseline_draws: usize,
    /// Poses the dense ground truth tries at most per pair where neither method found one
    /// (default: 50 000).
    pub truth_poses: usize,
}

impl BenchConfig {
    /// `pairs` pairs from `seed`, the default options, the ordinary (not hard) pairs.
    pub fn new(pairs: usize, seed: u64) -> BenchConfig {
        BenchConfig {
            pairs,
            seed,
            options: MeetpointOptions::default(),
            hard: false,
            baseline_draws: 2000,
            truth_poses: 50_000,
        }
    }
}

/// The result for one pair type.
#[derive(Debug, Clone, PartialEq)]
pub struct PairReport {
    /// `giver-taker`, e.g. `panda-jaco2`.
    pub pair: String,
    /// Pairs run.
    pub pairs: usize,
    /// Pairs where a handover pose exists (either method's verified pose, or the dense
    /// search's).
    pub feasible: usize,
    /// Pairs where [`solve`] returned a meet point (all of them feasible).
    pub found: usize,
    /// Feasible pairs where [`solve`] returned none.
    pub false_none: usize,
    /// Pairs where the baseline found a verified pose.
    pub baseline_found: usize,
    /// Pairs where the dense search ran out of poses without finding one.
    pub truth_gave_up: usize,
    /// Wall time of [`solve`] per pair, in ms, in pair order.
    pub ms: Vec<f64>,
    /// Wall time of the baseline per pair, in ms, in pair order.
    pub baseline_ms: Vec<f64>,
    /// The smaller of the two arms' manipulability at [`solve`]'s pose, per pair found.
    pub min_manipulability: Vec<f64>,
    /// The same at the baseline's pose, per pair it found.
    pub baseline_min_manipulability: Vec<f64>,
    /// [`solve`]'s explanation for each pair (index) where it found nothing.
    pub explanations: Vec<(usize, String)>,
}

/// The `p`-quantile of unsorted `v`.
fn quantile(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    relay_stats::percentile(&s, p)
}

impl PairReport {
    /// `found / feasible` (0 without feasible pairs).
    pub fn success_rate(&self) -> f64 {
        self.rate(self.found)
    }

    /// `baseline_found / feasible` (0 without feasible pairs).
    pub fn baseline_success_rate(&self) -> f64 {
        self.rate(self.baseline_found)
    }

    fn rate(&self, n: usize) -> f64 {
        if self.feasible == 0 {
            0.0
        } else {
            n as f64 / self.feasible as f64
        }
    }

    /// Median time of [`solve`] (ms).
    pub fn median_ms(&self) -> f64 {
        quantile(&self.ms, 0.5)
    }

    /// 95th percentile of [`solve`]'s time (ms).
    pub fn p95_ms(&self) -> f64 {
        quantile(&self.ms, 0.95)
    }

    /// Median time of the baseline (ms).
    pub fn baseline_median_ms(&self) -> f64 {
        quantile(&self.baseline_ms, 0.5)
    }

    /// Median of [`PairReport::min_manipulability`] (NaN when nothing was found).
    pub fn median_min_manipulability(&self) -> f64 {
        quantile(&self.min_manipulability, 0.5)
    }

    /// Median of [`PairReport::baseline_min_manipulability`] (NaN when nothing was found).
    pub fn baseline_median_min_manipulability(&self) -> f64 {
        quantile(&self.baseline_min_manipulability, 0.5)
    }
}

impl fmt::Display for PairReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} pairs, {} feasible; solve found {} ({:.1}%, {} false none), median {:.2} ms, \
             p95 {:.2} ms; baseline found {} ({:.1}%), median {:.2} ms",
            self.pair,
            self.pairs,
            self.feasible,
            self.found,
            100.0 * self.success_rate(),
            self.false_none,
            self.median_ms(),
            self.p95_ms(),
            self.baseline_found,
            100.0 * self.baseline_success_rate(),
            self.baseline_median_ms(),
        )?;
        if self.truth_gave_up > 0 {
            write!(
                f,
                "; the dense search gave up on {} pairs",
                self.truth_gave_up
            )?;
        }
        Ok(())
    }
}

/// The lens's bounding box (intersection of the two spheres' boxes).
fn lens_box(lens: &Lens) -> (Vector3<f64>, Vector3<f64>) {
    let (a, b) = (lens.first, lens.second);
    let lo = (a.centre.coords - Vector3::repeat(a.radius))
        .sup(&(b.centre.coords - Vector3::repeat(b.radius)));
    let hi = (a.centre.coords + Vector3::repeat(a.radius))
        .inf(&(b.centre.coords + Vector3::repeat(b.radius)));
    (lo, hi)
}

/// Both arms' IK for the giver's tool at `t1` (the taker's from the relation), verified like
/// a meet point; the smaller manipulability when it passes.
fn pose_pair(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    t1: &Isometry3<f64>,
    attempts: usize,
    seed: u64,
) -> Option<f64> {
    let solve_arm = |arm: &Arm<'_>, t: &Isometry3<f64>, seed: u64| {
        let target = arm.base.inverse() * t * arm.tool.inverse();
        arm.kinematics
            .inverse_restarts(&target, &arm.middle(), attempts, seed)
            .ok()
    };
    let t2 = t1 * problem.relation.taker_in_giver();
    let mut x = solve_arm(&problem.giver, t1, seed)?;
    x.extend(solve_arm(&problem.taker, &t2, seed ^ 1)?);
    let candidate = Candidate {
        point: Point3::from(t1.translation.vector),
        kind: CandidateKind::Sampled,
    };
    let mp = verify(problem, options, &x, candidate).ok()?;
    Some(mp.manipulability[0].min(mp.manipulability[1]))
}

/// The giver's tool pose that puts the object at `p` with orientation `rot`.
fn giver_tool(
    problem: &HandoverProblem<'_>,
    p: &Point3<f64>,
    rot: UnitQuaternion<f64>,
) -> Isometry3<f64> {
    let grasp_inv = problem.relation.giver_grasp.inverse();
    Isometry3::from_parts(
        Translation3::from(p.coords - rot * grasp_inv.translation.vector),
        rot,
    )
}

/// The sampling baseline (see the module docs): the smaller manipulability at its first
/// verified pose.
pub fn baseline(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    draws: usize,
    rng: &mut ChaCha8Rng,
) -> Option<f64> {
    let lens = Lens::new(problem.giver.reach, problem.taker.reach).ok()?;
    let (lo, hi) = lens_box(&lens);
    for k in 0..draws as u64 {
        let p = Point3::from(Vector3::from_fn(|i, _| {
            if hi[i] > lo[i] {
                rng.random_range(lo[i]..hi[i])
            } else {
                lo[i]
            }
        }));
        if !lens.contains(&p)
            || problem.support.is_some_and(|s| !s.allows(&p))
            || problem.in_keep_out(&p)
        {
            continue;
        }
        // A uniform random rotation (normalised Gaussian quaternion).
        let q = Quaternion::new(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
        let t1 = giver_tool(problem, &p, UnitQuaternion::from_quaternion(q));
        if let Some(m) = pose_pair(problem, options, &t1, 4, k) {
            return Some(m);
        }
    }
    None
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    // Box-Muller.
    let u1: f64 = rng.random_range(1e-12..1.0);
    let u2: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// The dense ground truth (see the module docs): `Some(true)` when a verified pose exists on
/// the grid, `Some(false)` when none does, `None` when it gave up after `budget` poses.
pub fn dense_truth(
    problem: &HandoverProblem<'_>,
    options: &MeetpointOptions,
    budget: usize,
) -> Option<bool> {
    let Ok(lens) = Lens::new(problem.giver.reach, problem.taker.reach) else {
        return Some(false);
    };
    let (lo, hi) = lens_box(&lens);
    let step = 0.05;
    let n = ((hi - lo) / step).map(|v| v.max(0.0).ceil() as usize);
    let golden = PI * (3.0 - 5.0f64.sqrt());
    let mut rotations = Vec::new();
    for i in 0..16 {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / 16.0;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let dir = Vector3::new(
            r * (golden * i as f64).cos(),
            r * (golden * i as f64).sin(),
            z,
        );
        let align = UnitQuaternion::rotation_between(&Vector3::z(), &dir)
            .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI));
        for k in 0..4 {
            rotations.push(
                align * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), PI / 2.0 * k as f64),
            );
        }
    }
    let mut tried = 0usize;
    for ix in 0..=n.x {
        for iy in 0..=n.y {
            for iz in 0..=n.z {
                let p = Point3::from(lo + Vector3::new(ix as f64, iy as f64, iz as f64) * step);
                if !lens.contains(&p)
                    || problem.support.is_some_and(|s| !s.allows(&p))
                    || problem.in_keep_out(&p)
                {
                    continue;
                }
                for rot in &rotations {
                    if tried >= budget {
                        return None;
                    }
                    tried += 1;
                    let t1 = giver_tool(problem, &p, *rot);
                    if pose_pair(problem, options, &t1, 8, tried as u64).is_some() {
                        return Some(true);
                    }
                }
            }
        }
    }
    Some(false)
}

/// One random pair's bases, the giver's and the taker's, as the benchmark draws them: 0.3–1.6 m
/// apart (1.2–1.7 m for the `hard` set) in a random direction on one table, random yaws,
/// heights 0–0.2 m.
pub fn random_bases(rng: &mut ChaCha8Rng, hard: bool) -> (Isometry3<f64>, Isometry3<f64>) {
    let d = if hard {
        rng.random_range(1.2..1.7)
    } else {
        rng.random_range(0.3..1.6)
    };
    let dir = rng.random_range(-PI..PI);
    let b1 = Isometry3::new(
        Vector3::new(0.0, 0.0, rng.random_range(0.0..0.2)),
        Vector3::z() * rng.random_range(-PI..PI),
    );
    let b2 = Isometry3::new(
        Vector3::new(d * dir.cos(), d * dir.sin(), rng.random_range(0.0..0.2)),
        Vector3::z() * rng.random_range(-PI..PI),
    );
    (b1, b2)
}

/// Runs the benchmark for one pair type, `giver` handing to `taker` (`name` labels it).
/// Errors only for bad input (the options, kinematics that fail).
pub fn run_pair(
    name: &str,
    giver: &(dyn Kinematics + Sync),
    taker: &(dyn Kinematics + Sync),
    config: &BenchConfig,
) -> Result<PairReport, MeetpointError> {
    let support = Support {
        height: 0.0,
        clearance: 0.05,
    };
    let relation = Relation::facing(Isometry3::identity(), 0.05)?;
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let mut report = PairReport {
        pair: name.to_owned(),
        pairs: config.pairs,
        feasible: 0,
        found: 0,
        false_none: 0,
        baseline_found: 0,
        truth_gave_up: 0,
        ms: Vec::with_capacity(config.pairs),
        baseline_ms: Vec::with_capacity(config.pairs),
        min_manipulability: Vec::new(),
        baseline_min_manipulability: Vec::new(),
        explanations: Vec::new(),
    };
    for i in 0..config.pairs {
        let (b1, b2) = random_bases(&mut rng, config.hard);
        let g = Arm::new(giver, b1, Isometry3::identity())?;
        let t = Arm::new(taker, b2, Isometry3::identity())?;
        let mut problem = HandoverProblem::new(g, t, relation).with_support(support);
        if config.hard
            && let Ok(lens) = Lens::new(problem.giver.reach, problem.taker.reach)
        {
            // Block the analytic guess: a 30 cm cube over the circle centre.
            let c = lens.circle_centre;
            problem = problem.with_keep_out(Aabb::new(
                c - Vector3::repeat(0.15),
                c + Vector3::repeat(0.15),
            ));
        }
        let options = MeetpointOptions {
            seed: i as u64,
            ..config.options.clone()
        };
        let began = Instant::now();
        let ours = solve(&problem, &options)?;
        report.ms.push(began.elapsed().as_secs_f64() * 1e3);
        // Its own generator per pair, so that the pairs never depend on the baseline's draws.
        let mut base_rng = ChaCha8Rng::seed_from_u64(config.seed ^ (0xBA5E << 16) ^ i as u64);
        let began = Instant::now();
        let theirs = baseline(&problem, &options, config.baseline_draws, &mut base_rng);
        report.baseline_ms.push(began.elapsed().as_secs_f64() * 1e3);
        if let Some(mp) = ours.best() {
            report
                .min_manipulability
                .push(mp.manipulability[0].min(mp.manipulability[1]));
        } else {
            report.explanations.push((i, ours.explanation.to_string()));
        }
        if let Some(m) = theirs {
            report.baseline_min_manipulability.push(m);
        }
        let ok = !ours.is_none();
        let exists = ok
            || theirs.is_some()
            || match dense_truth(&problem, &options, config.truth_poses) {
                Some(e) => e,
                None => {
                    report.truth_gave_up += 1;
                    false
                }
            };
        report.found += usize::from(ok);
        report.baseline_found += usize::from(theirs.is_some());
        report.feasible += usize::from(exists);
        report.false_none += usize::from(exists && !ok);
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::Chain;

    fn chain(robot: Robot) -> Chain {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/");
        let (base, tip) = robot.links();
        Chain::from_urdf_file(format!("{dir}{}", robot.urdf_file()), base, tip).unwrap()
    }

    fn facing_pandas(chain: &Chain, d: f64) -> HandoverProblem<'_> {
        let giver = Arm::new(chain, Isometry3::identity(), Isometry3::identity()).unwrap();
        let taker = Arm::new(
            chain,
            Isometry3::new(Vector3::new(d, 0.0, 0.0), Vector3::z() * PI),
            Isometry3::identity(),
        )
        .unwrap();
        HandoverProblem::new(
            giver,
            taker,
            Relation::facing(Isometry3::identity(), 0.05).unwrap(),
        )
        .with_support(Support {
            height: 0.0,
            clearance: 0.05,
        })
    }

    /// Where `solve` returns a verified meet point a handover pose exists, so the dense search
    /// and the baseline find one too; a keep-out box over the whole lens leaves none (nothing
    /// to try: the exact answer), and a zero budget gives up.
    #[test]
    fn the_dense_truth_and_the_baseline_agree_with_known_answers() {
        let panda = chain(Robot::Panda);
        let options = MeetpointOptions::default();
        let problem = facing_pandas(&panda, 0.9);
        assert!(solve(&problem, &options).unwrap().best().is_some());
        assert_eq!(dense_truth(&problem, &options, 50_000), Some(true));
        assert_eq!(dense_truth(&problem, &options, 0), None);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let m = baseline(&problem, &options, 2000, &mut rng).expect("the baseline finds one");
        assert!(m >= options.min_manipulability);

        let lens = Lens::new(problem.giver.reach, problem.taker.reach).unwrap();
        let (lo, hi) = lens_box(&lens);
        let blocked = facing_pandas(&panda, 0.9).with_keep_out(Aabb::new(
            Point3::from(lo - Vector3::repeat(0.1)),
            Point3::from(hi + Vector3::repeat(0.1)),
        ));
        assert_eq!(dense_truth(&blocked, &options, 50_000), Some(false));
        assert_eq!(baseline(&blocked, &options, 200, &mut rng), None);
        assert!(solve(&blocked, &options).unwrap().is_none());
    }

    /// The report's counts are consistent on the hard set (thin lenses, the analytic guess
    /// blocked), and the same seed gives the same pairs and the same outcomes.
    #[test]
    fn run_pair_counts_are_consistent_and_deterministic() {
        let (p, l) = (chain(Robot::Panda), chain(Robot::LrMate));
        let mut config = BenchConfig::new(6, 1);
        config.hard = true;
        config.truth_poses = 2000;
        let a = run_pair("panda-lrmate", &p, &l, &config).unwrap();
        let b = run_pair("panda-lrmate", &p, &l, &config).unwrap();
        for r in [&a, &b] {
            assert_eq!(r.ms.len(), 6);
            assert_eq!(r.baseline_ms.len(), 6);
            assert!(r.found <= r.feasible && r.feasible <= r.pairs);
            assert!(r.baseline_found <= r.feasible);
            assert_eq!(r.found + r.false_none, r.feasible);
            assert_eq!(r.explanations.len(), r.pairs - r.found);
            assert_eq!(r.min_manipulability.len(), r.found);
        }
        assert_eq!(
            (a.feasible, a.found, a.baseline_found, a.truth_gave_up),
            (b.feasible, b.found, b.baseline_found, b.truth_gave_up)
        );
        assert_eq!(a.min_manipulability, b.min_manipulability);
    }
}
