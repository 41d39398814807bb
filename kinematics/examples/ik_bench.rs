//! IK success rate and time on random reachable targets.
//!
//! ```text
//! cargo run --release -p kinematics --example ik_bench -- --robot assets/robots/panda.urdf \
//!     --base panda_link0 --tip panda_hand_tcp --samples 10000 --timeout-ms 5 --seed 1
//! ```
//!
//! Targets are FK of random joint vectors within the limits; seeds are other random joint
//! vectors. Prints one JSON line
//! `{"robot","solver","samples","success_rate","mean_ms","median_ms","p95_ms"}` for the chosen
//! solver (`--solver robust`, the default: [`kinematics::Chain::ik_robust`] with the KDL and
//! optimisation solvers racing; `robust-kdl` / `robust-optimisation`: `ik_robust` with one of
//! them alone; `nr-jl` or `lma`: one plain KDL call from the seed). `--pick closest` returns
//! the solution closest to the seed found within the budget instead of the first. Success
//! means a solution within the limits whose FK is within 1e-5 m and 1e-4 rad of the target,
//! checked here independently of the solver.
//!
//! Measured figures for the shipped arms, each with its command line, are in
//! `kinematics/RESULTS.md`. The budget is wall-clock, so the success rates depend on the
//! machine's load.

mod common;

use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::{Parser, ValueEnum};
use common::ChainArgs;
use kinematics::{IkOptions, IkPick, IkSolverKind, IkStrategy, RobustIkOptions};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::json;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Solver {
    /// `ik_robust`: KDL restarts and the optimisation solver racing, FK-verified.
    Robust,
    /// `ik_robust` with KDL's solvers (LMA, optionally NR_JL) and restarts only.
    RobustKdl,
    /// `ik_robust` with the optimisation solver (bounded Levenberg-Marquardt) and restarts only.
    RobustOptimisation,
    /// KDL's NR_JL once, from the seed.
    NrJl,
    /// KDL's LMA once, from the seed.
    Lma,
}

#[derive(Parser, Debug)]
#[command(
    name = "ik_bench",
    about = "IK success rate and time on random reachable targets"
)]
struct Args {
    #[command(flatten)]
    chain: ChainArgs,
    /// Number of random targets.
    #[arg(long, default_value_t = 1000)]
    samples: usize,
    /// Time budget per IK call in milliseconds (robust solver).
    #[arg(long, default_value_t = 5.0)]
    timeout_ms: f64,
    /// Seed of the targets, the seeds and the restarts.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Which IK to measure.
    #[arg(long, value_enum, default_value = "robust")]
    solver: Solver,
    /// Iterations of one LMA attempt of the robust solver (0: none).
    #[arg(long, default_value_t = RobustIkOptions::default().lma_max_iterations)]
    lma_iterations: u32,
    /// Iterations of one NR_JL attempt of the robust solver (0: none).
    #[arg(long, default_value_t = RobustIkOptions::default().nr_jl_max_iterations)]
    nr_jl_iterations: u32,
    /// Iterations of one optimisation-solver run of the robust solver (0: none).
    #[arg(long, default_value_t = RobustIkOptions::default().optimisation_max_iterations)]
    optimisation_iterations: u32,
    /// Which solution the robust solver returns.
    #[arg(long, value_enum, default_value = "first")]
    pick: Pick,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Pick {
    /// The first verified solution.
    First,
    /// The verified solution closest to the seed within the budget.
    Closest,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let chain = match args.chain.load("ik_bench") {
        Ok(chain) => chain,
        Err(code) => return code,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let robust = RobustIkOptions {
        timeout: Some(Duration::from_secs_f64(args.timeout_ms / 1000.0)),
        max_attempts: usize::MAX,
        lma_max_iterations: args.lma_iterations,
        nr_jl_max_iterations: args.nr_jl_iterations,
        optimisation_max_iterations: args.optimisation_iterations,
        pick: match args.pick {
            Pick::First => IkPick::First,
            Pick::Closest => IkPick::ClosestToSeed,
        },
        ..RobustIkOptions::default()
    };
    let mut times_ms = Vec::with_capacity(args.samples);
    let mut solved = 0usize;
    for i in 0..args.samples {
        let q = chain.random_joint_vector(&mut rng);
        let seed = chain.random_joint_vector(&mut rng);
        let Ok(target) = chain.fk(&q) else { continue };
        let start = Instant::now();
        let result = match args.solver {
            Solver::Robust | Solver::RobustKdl | Solver::RobustOptimisation => {
                let o = RobustIkOptions {
                    rng_seed: args.seed ^ (i as u64),
                    strategy: match args.solver {
                        Solver::RobustKdl => IkStrategy::Kdl,
                        Solver::RobustOptimisation => IkStrategy::Optimisation,
                        _ => IkStrategy::Race,
                    },
                    ..robust.clone()
                };
                chain.ik_robust(&target, &seed, &o)
            }
            Solver::NrJl => chain.ik(&target, &seed, IkSolverKind::NrJl),
            Solver::Lma => {
                let mut o = IkOptions::kdl_default(IkSolverKind::Lma);
                o.lma_weights = [1.0; 6];
                chain.ik_with_options(&target, &seed, IkSolverKind::Lma, &o)
            }
        };
        times_ms.push(start.elapsed().as_secs_f64() * 1000.0);
        if let Ok(solution) = result {
            let ok = chain.fk(&solution).is_ok_and(|reached| {
                (reached.translation.vector - target.translation.vector).norm() <= 1e-5
                    && reached.rotation.angle_to(&target.rotation) <= 1e-4
            }) && chain.within_limits(&solution);
            if ok {
                solved += 1;
            }
        }
    }
    let mean = times_ms.iter().sum::<f64>() / times_ms.len().max(1) as f64;
    times_ms.sort_by(f64::total_cmp);
    let line = json!({
        "robot": args.chain.robot_name(),
        "solver": args.solver.to_possible_value().map(|v| v.get_name().to_owned()),
        "samples": args.samples,
        "success_rate": solved as f64 / args.samples.max(1) as f64,
        "mean_ms": mean,
        "median_ms": relay_stats::percentile(&times_ms, 0.5),
        "p95_ms": relay_stats::percentile(&times_ms, 0.95),
    });
    println!("{line}");
    ExitCode::SUCCESS
}
