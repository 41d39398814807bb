//! Criterion bench over `shared/bench/synthetic7d.json`: one RRTConnect solve per iteration
//! (fresh problem, seed cycling), so the cost of the wrapper and of OMPL is what is measured.
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use motion::PlannerConfig;
use motion_bench::synthetic::BoxProblem;

fn problem() -> Option<BoxProblem> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/bench/synthetic7d.json");
    let text = std::fs::read_to_string(&path).ok()?;
    BoxProblem::from_json(&text).ok()
}

fn bench(c: &mut Criterion) {
    let Some(problem) = problem() else {
        eprintln!("shared/bench/synthetic7d.json not found beside the repository; skipping");
        return;
    };
    let mut group = c.benchmark_group("synthetic7d");
    group.sample_size(30);
    for planner in ["RRTConnect", "KPIECE1"] {
        let mut seed = 0u64;
        group.bench_function(planner, |b| {
            b.iter(|| {
                seed += 1;
                let mut config = PlannerConfig::new(planner);
                config.seed = seed;
                let solution = problem
                    .planner(&config)
                    .and_then(|mut p| p.solve())
                    .unwrap();
                assert!(solution.outcome.is_exact());
            })
        });
    }
    group.bench_function("validity_check", |b| {
        let valid = problem.validity();
        let q = problem.start.clone();
        b.iter(|| valid(std::hint::black_box(&q)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
