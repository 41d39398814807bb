//! Collision checks per second for a Panda among 10 and 200 box obstacles: each iteration
//! checks a fixed batch of seeded random configurations with `Scene::is_valid` (criterion
//! reports elements/s = checks/s), beside the same batch through the exhaustive check (no
//! broad phase) to show what the AABB test and the obstacle BVH save, and the batch with the
//! sampled never-colliding link pairs allowed.
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motion::scene::{Body, Geometry, Scene, World};
use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const PANDA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
const BATCH: usize = 1000;

/// A Panda with `n` boxes (2-8 cm) scattered in a shell 0.35-1.0 m around its base.
fn world(n: usize, seed: u64) -> World {
    let mut s = World::new();
    s.add_robot(
        "panda",
        PANDA,
        "panda_link0",
        "panda_link8",
        Isometry3::identity(),
    )
    .expect("the Panda URDF loads");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in 0..n {
        let (r, phi, z) = (
            rng.random_range(0.35..1.0),
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            rng.random_range(0.0..1.2),
        );
        let size = rng.random_range(0.02..0.08);
        s.add_obstacle(
            &format!("box{i}"),
            Geometry::cuboid(size, size, size),
            Isometry3::translation(r * phi.cos(), r * phi.sin(), z),
        )
        .expect("a valid box");
    }
    s
}

fn scene(n: usize, seed: u64) -> Scene {
    world(n, seed).into_scene()
}

fn configurations(s: &Scene, seed: u64) -> Vec<Vec<f64>> {
    let bounds = s.world().joint_bounds("panda").expect("the robot exists");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..BATCH)
        .map(|_| {
            bounds
                .lower()
                .iter()
                .zip(bounds.upper())
                .map(|(lo, hi)| rng.random_range(*lo..*hi))
                .collect()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("scene");
    group.throughput(Throughput::Elements(BATCH as u64));
    group.sample_size(20);
    for n in [10usize, 200] {
        let s = scene(n, 1);
        let qs = configurations(&s, 2);
        let valid = qs
            .iter()
            .filter(|q| s.is_valid("panda", q).unwrap_or(false))
            .count();
        eprintln!("panda among {n} boxes: {valid} of {BATCH} random configurations valid");
        group.bench_function(format!("is_valid/{n}_boxes"), |b| {
            b.iter(|| {
                qs.iter()
                    .filter(|q| s.is_valid("panda", black_box(q)).unwrap_or(false))
                    .count()
            })
        });
        group.bench_function(format!("is_valid_exhaustive/{n}_boxes"), |b| {
            b.iter(|| {
                qs.iter()
                    .filter(|q| {
                        s.is_valid_exhaustive("panda", black_box(q))
                            .unwrap_or(false)
                    })
                    .count()
            })
        });
        // With the never-colliding link pairs found by sampling allowed, as a MoveIt setup
        // would ship them: fewer self-collision pairs reach the narrow phase.
        let mut tuned = world(n, 1);
        for (a, b) in tuned
            .never_colliding_pairs("panda", 10_000, 0)
            .expect("the robot exists")
        {
            tuned
                .allow_collision(&Body::link("panda", a), &Body::link("panda", b))
                .expect("known links");
        }
        let tuned = tuned.into_scene();
        group.bench_function(format!("is_valid_sampled_acm/{n}_boxes"), |b| {
            b.iter(|| {
                qs.iter()
                    .filter(|q| tuned.is_valid("panda", black_box(q)).unwrap_or(false))
                    .count()
            })
        });
        // A collision-free configuration: the worst case, every candidate pair is tested.
        if let Some(free) = qs.iter().find(|q| s.is_valid("panda", q).unwrap_or(false)) {
            group.bench_function(format!("is_valid_free_state/{n}_boxes"), |b| {
                b.iter(|| {
                    (0..BATCH)
                        .filter(|_| s.is_valid("panda", black_box(free)).unwrap_or(false))
                        .count()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
