//! Meet-point benchmark (what `relay bench meetpoint` runs, see [`meetpoint::bench`]), with
//! the options as flags: random arm pairs on one table, `meetpoint::solve` against the
//! sampling baseline of multi-arm planners in the same process, a dense ground truth where
//! neither found a handover.
//!
//!   cargo run --release -p meetpoint --example bench -- --pairs 50 --seed 1
//!       [--seeds N] [--refined N] [--evaluations N] [--ik-only] [--w-guess W]
//!       [--w-limits W] [--w-manipulability W] [--hard] [--explain]
//!
//! `--hard`: bases 1.2–1.7 m apart (thin lenses) and a 30 cm keep-out cube over the centre of
//! the intersection circle, which blocks the analytic guess (the baseline respects it too).
//! `--explain`: print `solve`'s explanation for each pair it found nothing for (stderr).
//!
//! One JSON line per pair type: `{"pair","pairs","feasible","found","success_rate",
//! "false_none","median_ms","p95_ms","baseline_success_rate","baseline_median_ms",
//! "median_min_manipulability","baseline_median_min_manipulability","truth_gave_up"}`; the
//! manipulabilities are the medians over the pairs of the smaller of the two arms'
//! manipulability at the returned pose (what the optimisation buys), for both methods;
//! `truth_gave_up` counts the pairs where the dense search ran out of poses undecided.

use std::path::PathBuf;

use kinematics::Chain;
use meetpoint::bench::{BenchConfig, PAIR_TYPES, Robot, run_pair};
use meetpoint::{MeetpointOptions, SolverKind};

fn chain(robot: Robot) -> Chain {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/robots");
    let (base, tip) = robot.links();
    Chain::from_urdf_file(dir.join(robot.urdf_file()), base, tip).expect("shipped URDF")
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    let int = |name: &str, default: u64| -> u64 {
        value(name).map_or(default, |v| {
            v.parse()
                .unwrap_or_else(|_| panic!("{name}: '{v}' is not a whole number"))
        })
    };
    let real = |name: &str, default: f64| -> f64 {
        value(name).map_or(default, |v| {
            v.parse()
                .unwrap_or_else(|_| panic!("{name}: '{v}' is not a number"))
        })
    };
    let flag = |name: &str| args.iter().any(|a| a == name);
    let d = MeetpointOptions::default();
    let mut config = BenchConfig::new(int("--pairs", 20) as usize, int("--seed", 1));
    config.hard = flag("--hard");
    config.options = MeetpointOptions {
        solver: if flag("--ik-only") {
            SolverKind::IkOnly
        } else {
            SolverKind::Slsqp
        },
        weights: meetpoint::Weights {
            guess: real("--w-guess", d.weights.guess),
            limits: real("--w-limits", d.weights.limits),
            manipulability: real("--w-manipulability", d.weights.manipulability),
        },
        seeds_per_candidate: int("--seeds", d.seeds_per_candidate as u64) as usize,
        refined_seeds: int("--refined", d.refined_seeds as u64) as usize,
        max_evaluations: int("--evaluations", d.max_evaluations as u64) as usize,
        ..d
    };
    for (g, t) in PAIR_TYPES {
        let (gc, tc) = (chain(g), chain(t));
        let name = format!("{}-{}", g.name(), t.name());
        let r = run_pair(&name, &gc, &tc, &config).expect("valid input");
        if flag("--explain") {
            for (i, why) in &r.explanations {
                eprintln!("{name} pair {i}: {why}");
            }
        }
        println!(
            "{{\"pair\":\"{}\",\"pairs\":{},\"feasible\":{},\"found\":{},\
             \"success_rate\":{:.3},\"false_none\":{},\"median_ms\":{:.2},\
             \"p95_ms\":{:.2},\"baseline_success_rate\":{:.3},\"baseline_median_ms\":{:.2},\
             \"median_min_manipulability\":{:.4},\"baseline_median_min_manipulability\":{:.4},\
             \"truth_gave_up\":{}}}",
            r.pair,
            r.pairs,
            r.feasible,
            r.found,
            r.success_rate(),
            r.false_none,
            r.median_ms(),
            r.p95_ms(),
            r.baseline_success_rate(),
            r.baseline_median_ms(),
            r.median_min_manipulability(),
            r.baseline_median_min_manipulability(),
            r.truth_gave_up,
        );
    }
}
