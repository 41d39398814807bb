//! Building the SSG over a spatial grid: 100 to 100,000 arms at a constant, realistic density
//! (about one arm base per square metre of floor, bases 0-0.5 m high, reaches 0.6-0.9 m, i.e.
//! LR Mate to Panda sized arms), fixed seed. The edge counts and mean degrees it prints, and
//! measured times, are in `ssg/RESULTS.md`.
//!
//! `cargo bench -p ssg --bench build` (`-- --test` runs each benchmark once).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Isometry3, Point3};
use ssg::{Arm, ArmId, SharedSpaceGraph};
use std::hint::black_box;

/// SplitMix64: a seeded generator with no dependency.
struct SplitMix(u64);

impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` arms in a `sqrt(n)` m square.
fn arms(n: usize, seed: u64) -> Vec<Arm> {
    let side = (n as f64).sqrt();
    let mut rng = SplitMix(seed);
    (0..n)
        .map(|i| {
            let p = [
                rng.next_f64() * side,
                rng.next_f64() * side,
                rng.next_f64() * 0.5,
            ];
            let reach = 0.6 + 0.3 * rng.next_f64();
            Arm::reach_sphere(i as u32, p, reach).expect("valid reach")
        })
        .collect()
}

fn build(c: &mut Criterion) {
    let mut group = c.benchmark_group("build");
    for n in [100usize, 1_000, 10_000, 100_000] {
        let input = arms(n, 7);
        let g = SharedSpaceGraph::build(input.clone(), []).unwrap();
        eprintln!(
            "n = {n}: {} edges, mean degree {:.1}",
            g.edge_count(),
            2.0 * g.edge_count() as f64 / n as f64
        );
        if n >= 10_000 {
            group.sample_size(10);
        }
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &input, |b, input| {
            b.iter_batched(
                || input.clone(),
                |arms| black_box(SharedSpaceGraph::build(arms, []).unwrap()),
                criterion::BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

/// One mobile base moving in a 10,000-arm graph (incremental D-SSG update), and a relay query
/// across that graph.
fn update_and_query(c: &mut Criterion) {
    let n = 10_000;
    let mut g = SharedSpaceGraph::build(arms(n, 7), []).unwrap();
    let side = (n as f64).sqrt();
    let mut rng = SplitMix(11);
    c.bench_function("move_arm/10000", |b| {
        b.iter(|| {
            let id = ArmId((rng.next_f64() * n as f64) as u32);
            let to = Isometry3::translation(rng.next_f64() * side, rng.next_f64() * side, 0.25);
            black_box(g.move_arm(id, to).unwrap())
        })
    });
    // The query runs on an unmoved graph: from the left edge to the right edge of the floor.
    let g = SharedSpaceGraph::build(arms(n, 7), []).unwrap();
    let from = Point3::new(1.0, side / 2.0, 0.25);
    let to = Point3::new(side - 1.0, side / 2.0, 0.25);
    let route = g
        .fewest_handovers(&from, &to)
        .expect("the bench floor is connected");
    eprintln!("relay across {side:.0} m: {} arms", route.arms.len());
    c.bench_function("fewest_handovers/10000", |b| {
        b.iter(|| black_box(g.fewest_handovers(&from, &to).map(|r| r.arms.len())))
    });
}

criterion_group!(benches, build, update_and_query);
criterion_main!(benches);
