//! Centralised against prioritised planning in the two-arm Panda cell
//! ([`motion_bench::panda_cell`]): the same seeded random queries
//! ([`motion_bench::random_queries`]) solved by [`motion::multi::plan_prioritised`] and by
//! [`motion::multi::plan_centralised`] (RRTConnect, 2 s per solve). The full 2/3/4-arm table
//! with success rates comes from `cargo run --release -p motion --example multi_bench`.
use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use motion::PlannerConfig;
use motion::multi::{Move, PrioritisedOptions, plan_centralised, plan_prioritised};
use motion::scene::Scene;
use motion_bench::{QuerySpace, panda_cell, random_queries};

const PANDA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");

/// The cell with `ids` at `qs` (a state of the cell's shared world).
fn at(scene: &Scene, ids: &[&str], qs: &[Vec<f64>]) -> Arc<Scene> {
    let mut s = scene.clone();
    for (id, q) in ids.iter().zip(qs) {
        s.set_configuration(id, q).expect("a sampled configuration");
    }
    Arc::new(s)
}

fn modes(c: &mut Criterion) {
    let scene = panda_cell(PANDA, 2).expect("the Panda cell builds");
    let ids = ["arm0", "arm1"];
    let queries = random_queries(&scene, &ids, 8, 1, QuerySpace::Shared).expect("valid queries");
    let starts: Vec<Arc<Scene>> = queries
        .iter()
        .map(|(start, _)| at(&scene, &ids, start))
        .collect();
    let mut config = PlannerConfig::new("RRTConnect");
    config.time_limit = 2.0;
    config.seed = 1;
    let options = PrioritisedOptions::default();
    let mut group = c.benchmark_group("multi_2_pandas");
    group.sample_size(10);
    group.bench_function("prioritised", |b| {
        b.iter(|| {
            for (from, (_, goal)) in starts.iter().zip(&queries) {
                let moves: Vec<Move> = ids
                    .iter()
                    .zip(goal)
                    .map(|(id, g)| Move::joints(*id, g.clone()))
                    .collect();
                black_box(plan_prioritised(from, &moves, &options, &config).unwrap());
            }
        })
    });
    group.bench_function("centralised", |b| {
        b.iter(|| {
            for (from, (_, goal)) in starts.iter().zip(&queries) {
                black_box(plan_centralised(from, &ids, goal, &config).unwrap());
            }
        })
    });
    group.finish();
}

criterion_group!(benches, modes);
criterion_main!(benches);
