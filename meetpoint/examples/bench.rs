//! Meet-point benchmark (a `relay bench meetpoint`-style run): random arm pairs on one table,
//! `meetpoint::solve` against the sampling baseline of multi-arm planners (random points and
//! orientations in the lens, IK for both arms until both succeed), in the same process.
//!
//!   cargo run --release -p meetpoint --example bench -- --pairs 50 --seed 1
//!       [--seeds N] [--evaluations N] [--ik-only] [--w-guess W] [--w-limits W]
//!       [--w-manipulability W] [--hard] [--explain]
//!
//! `--hard`: bases 1.2–1.7 m apart (thin lenses) and a 30 cm keep-out cube over the centre of
//! the intersection circle, which blocks the analytic guess (the baseline respects it too).
//! `--explain`: print `solve`'s explanation for each pair it found nothing for (stderr).
//! `--truth`: where neither method found a handover, a dense search (5 cm grid of the lens ×
//! 64 orientations, IK for both arms) decides whether one exists; `feasible` and `false_none`
//! then count it.
//!
//! One JSON line per pair type: `{"pair","pairs","feasible","found","success_rate",
//! "false_none","median_ms","p95_ms","baseline_success_rate","baseline_median_ms"}`.
//! `feasible` counts the pairs where either method found a verified handover (or, with
//! `--truth`, where the dense search found one); `false_none` the feasible pairs where `solve`
//! found none; `median_min_manipulability` the median over the pairs of
//! the smaller of the two arms' manipulability at the returned pose (what the optimisation
//! buys), for both methods.

use std::f64::consts::PI;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use kinematics::Chain;
use meetpoint::{
    Aabb, Arm, HandoverProblem, Lens, MeetpointOptions, Relation, SolverKind, Support,
    manipulability, solve,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const BASELINE_BUDGET: Duration = Duration::from_millis(200);

fn chain(name: &str) -> Chain {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/robots");
    let (file, base, tip) = match name {
        "panda" => ("panda.urdf", "panda_link0", "panda_hand_tcp"),
        "jaco2" => (
            "jaco2_7dof.urdf",
            "j2s7s300_link_base",
            "j2s7s300_end_effector",
        ),
        _ => ("lrmate200ic.urdf", "base_link", "tool0"),
    };
    Chain::from_urdf_file(dir.join(file), base, tip).expect("shipped URDF")
}

/// Dense ground truth: every point of a 5 cm grid in the lens (above the support, outside the
/// keep-out boxes) × 64 giver orientations (16 Fibonacci approach directions × 4 rolls), IK
/// for both arms (8 restarts each), until one pair succeeds. True when a handover pose exists
/// at that resolution.
fn dense_truth(problem: &HandoverProblem<'_>, support: &Support) -> bool {
    let Ok(lens) = Lens::new(problem.giver.reach, problem.taker.reach) else {
        return false;
    };
    let (a, b) = (lens.first, lens.second);
    let lo = (a.centre.coords - Vector3::repeat(a.radius))
        .sup(&(b.centre.coords - Vector3::repeat(b.radius)));
    let hi = (a.centre.coords + Vector3::repeat(a.radius))
        .inf(&(b.centre.coords + Vector3::repeat(b.radius)));
    let step = 0.05;
    let n = ((hi - lo) / step).map(|v| v.max(0.0).ceil() as usize);
    let rel = problem.relation.taker_in_giver();
    let grasp_inv = problem.relation.giver_grasp.inverse();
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
    let solve_arm = |arm: &Arm<'_>, t: &Isometry3<f64>, seed: u64| {
        let target = arm.base.inverse() * t * arm.tool.inverse();
        arm.kinematics
            .inverse_restarts(&target, &arm.middle(), 8, seed)
            .is_ok()
    };
    let mut k = 0u64;
    for ix in 0..=n.x {
        for iy in 0..=n.y {
            for iz in 0..=n.z {
                let p = Point3::from(lo + Vector3::new(ix as f64, iy as f64, iz as f64) * step);
                if !lens.contains(&p) || !support.allows(&p) || problem.in_keep_out(&p) {
                    continue;
                }
                for rot in &rotations {
                    k += 1;
                    let t1 = Isometry3::from_parts(
                        Translation3::from(p.coords - rot * grasp_inv.translation.vector),
                        *rot,
                    );
                    if solve_arm(&problem.giver, &t1, k)
                        && solve_arm(&problem.taker, &(t1 * rel), k)
                    {
                        return true;
                    }
                }
            }
        }
    }
    false
}

/// Random points (above the support) and random orientations in the lens, IK for the giver
/// and then the taker (the relation fixes the taker's pose), until both succeed or the budget
/// runs out. Returns the smaller of the two arms' manipulability at the first success.
fn baseline(problem: &HandoverProblem<'_>, support: &Support, rng: &mut ChaCha8Rng) -> Option<f64> {
    let Ok(lens) = Lens::new(problem.giver.reach, problem.taker.reach) else {
        return None;
    };
    let (a, b) = (lens.first, lens.second);
    let lo = (a.centre.coords - Vector3::repeat(a.radius))
        .sup(&(b.centre.coords - Vector3::repeat(b.radius)));
    let hi = (a.centre.coords + Vector3::repeat(a.radius))
        .inf(&(b.centre.coords + Vector3::repeat(b.radius)));
    let rel = problem.relation.taker_in_giver();
    let grasp_inv = problem.relation.giver_grasp.inverse();
    let start = Instant::now();
    let mut k = 0u64;
    while start.elapsed() < BASELINE_BUDGET {
        k += 1;
        let p = Point3::from(Vector3::from_fn(|i, _| {
            if hi[i] > lo[i] {
                rng.random_range(lo[i]..hi[i])
            } else {
                lo[i]
            }
        }));
        if !lens.contains(&p) || !support.allows(&p) || problem.in_keep_out(&p) {
            continue;
        }
        // A uniform random rotation (normalised Gaussian quaternion).
        let q = nalgebra::Quaternion::new(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
        let rot = UnitQuaternion::from_quaternion(q);
        let t1 = Isometry3::from_parts(
            Translation3::from(p.coords - rot * grasp_inv.translation.vector),
            rot,
        );
        let t2 = t1 * rel;
        let solve_arm = |arm: &Arm<'_>, t: &Isometry3<f64>, seed: u64| {
            let target = arm.base.inverse() * t * arm.tool.inverse();
            let q = arm
                .kinematics
                .inverse_restarts(&target, &arm.middle(), 4, seed)
                .ok()?;
            Some(manipulability(&arm.tool_jacobian(&q).ok()?.1))
        };
        if let Some(m1) = solve_arm(&problem.giver, &t1, k)
            && let Some(m2) = solve_arm(&problem.taker, &t2, k ^ 1)
        {
            return Some(m1.min(m2));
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

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str, default: u64| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let pairs = arg("--pairs", 20) as usize;
    let seed = arg("--seed", 1);
    let defaults = MeetpointOptions::default();
    let farg = |name: &str, default: f64| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let weights = meetpoint::Weights {
        guess: farg("--w-guess", defaults.weights.guess),
        limits: farg("--w-limits", defaults.weights.limits),
        manipulability: farg("--w-manipulability", defaults.weights.manipulability),
    };
    let seeds = arg("--seeds", defaults.seeds_per_candidate as u64) as usize;
    let evaluations = arg("--evaluations", defaults.max_evaluations as u64) as usize;
    let hard = args.iter().any(|a| a == "--hard");
    let truth = args.iter().any(|a| a == "--truth");
    let solver = if args.iter().any(|a| a == "--ik-only") {
        SolverKind::IkOnly
    } else {
        SolverKind::Slsqp
    };
    let support = Support {
        height: 0.0,
        clearance: 0.05,
    };
    for (ga, ta) in [
        ("panda", "panda"),
        ("panda", "jaco2"),
        ("panda", "lrmate"),
        ("jaco2", "lrmate"),
    ] {
        let (gc, tc) = (chain(ga), chain(ta));
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut found, mut feasible, mut false_none, mut base_found) = (0, 0, 0, 0);
        let (mut ms, mut base_ms) = (Vec::new(), Vec::new());
        let (mut manip, mut base_manip) = (Vec::new(), Vec::new());
        for i in 0..pairs {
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
            let giver = Arm::new(&gc, b1, Isometry3::identity()).expect("arm");
            let taker = Arm::new(&tc, b2, Isometry3::identity()).expect("arm");
            let relation = Relation::facing(Isometry3::identity(), 0.05).expect("relation");
            let mut problem = HandoverProblem::new(giver, taker, relation).with_support(support);
            if hard && let Ok(lens) = Lens::new(problem.giver.reach, problem.taker.reach) {
                // Block the analytic guess: a 30 cm cube over the circle centre.
                let c = lens.circle_centre;
                problem = problem.with_keep_out(Aabb::new(
                    c - Vector3::repeat(0.15),
                    c + Vector3::repeat(0.15),
                ));
            }
            let options = MeetpointOptions {
                seed: i as u64,
                solver,
                weights,
                seeds_per_candidate: seeds,
                max_evaluations: evaluations,
                ..MeetpointOptions::default()
            };
            let t = Instant::now();
            let ours = solve(&problem, &options).expect("valid input");
            ms.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            // Its own generator per pair, so that the pairs never depend on how many draws
            // the baseline made (its budget is wall-clock).
            let mut base_rng = ChaCha8Rng::seed_from_u64(seed ^ (0xBA5E << 16) ^ i as u64);
            let theirs = baseline(&problem, &support, &mut base_rng);
            base_ms.push(t.elapsed().as_secs_f64() * 1e3);
            if let Some(mp) = ours.best() {
                manip.push(mp.manipulability[0].min(mp.manipulability[1]));
            }
            if let Some(m) = theirs {
                base_manip.push(m);
            }
            let theirs = theirs.is_some();
            if ours.is_none() && args.iter().any(|a| a == "--explain") {
                eprintln!("{ga}-{ta} pair {i}: {}", ours.explanation);
            }
            let ok = !ours.is_none();
            found += usize::from(ok);
            base_found += usize::from(theirs);
            // With --truth, the dense search decides where neither method found one.
            let exists = ok || theirs || (truth && dense_truth(&problem, &support));
            feasible += usize::from(exists);
            false_none += usize::from(exists && !ok);
        }
        let rate = |n: usize| {
            if feasible == 0 {
                0.0
            } else {
                n as f64 / feasible as f64
            }
        };
        let median = percentile(&mut ms, 0.5);
        let p95 = percentile(&mut ms, 0.95);
        println!(
            "{{\"pair\":\"{ga}-{ta}\",\"pairs\":{pairs},\"feasible\":{feasible},\"found\":{found},\
             \"success_rate\":{:.3},\"false_none\":{false_none},\"median_ms\":{median:.2},\
             \"p95_ms\":{p95:.2},\"baseline_success_rate\":{:.3},\"baseline_median_ms\":{:.2},\
             \"median_min_manipulability\":{:.4},\"baseline_median_min_manipulability\":{:.4}}}",
            rate(found),
            rate(base_found),
            percentile(&mut base_ms, 0.5),
            percentile(&mut manip, 0.5),
            percentile(&mut base_manip, 0.5),
        );
    }
}

/// The `p`-quantile of `v` ([`relay_stats::percentile`], sorting `v` first).
fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    relay_stats::percentile(v, p)
}
