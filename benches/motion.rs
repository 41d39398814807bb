//! Single-arm planning in the shipped VAMP scenes (`scenarios/panda_cage.toml`,
//! `scenarios/panda_shelves.toml`): RRTConnect, range 1.0, each iteration one query with the
//! next seed, paths certified as the scenarios ask (`edge_tolerance`), beside the same queries
//! with the discrete edge check only; and collision checks per second of random
//! configurations in each scene (criterion's elements/s). `relay bench motion` reports the
//! medians, p95s and success rates of the same queries.
use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use motion::scene::{Scene, plan_joint_motion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use relay::scenario::{QueryGoal, Scenario};

/// 1000 uniform joint vectors within `bounds`.
fn random_states(bounds: &motion::JointBounds, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    (0..1000).map(|_| bounds.sample(rng)).collect()
}

fn bench(c: &mut Criterion) {
    for name in ["panda_cage", "panda_shelves"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.toml"));
        let scenario = Scenario::load(&path).expect("the scenario loads");
        let q = &scenario.queries[0];
        let QueryGoal::Joints(goal) = &q.goal else {
            panic!("{name}: a joint goal");
        };
        let certified = Arc::new(scenario.build_scene().expect("the scene builds"));
        let mut world = scenario.build_world().expect("the world builds");
        world.set_edge_tolerance(None).expect("no tolerance");
        let state = scenario.initial_state(&world).expect("the state");
        let plain = Arc::new(Scene::new(Arc::new(world), state).expect("the scene"));
        let mut g = c.benchmark_group(format!("motion/{name}"));
        g.sample_size(50);
        for (label, scene) in [("certified", &certified), ("discrete", &plain)] {
            let mut seed = 0;
            g.bench_function(format!("RRTConnect/{label}"), |b| {
                b.iter(|| {
                    let mut config = scenario.planner.clone();
                    config.seed = seed;
                    seed += 1;
                    black_box(plan_joint_motion(scene, &q.robot, &q.start, goal, &config))
                })
            });
        }
        let bounds = plain.world().joint_bounds(&q.robot).expect("the robot");
        let states = random_states(&bounds, &mut ChaCha8Rng::seed_from_u64(1));
        g.throughput(Throughput::Elements(states.len() as u64));
        g.bench_function("is_valid", |b| {
            b.iter(|| {
                states
                    .iter()
                    .filter(|s| plain.is_valid(&q.robot, s).expect("valid input"))
                    .count()
            })
        });
        g.finish();
    }
}

/// Collision checks per second of random configurations as a scene fills with obstacles: the
/// Panda table scene plus 10, 100 and 1000 small boxes scattered over an 8 m x 8 m x 3 m hall
/// (the broad phase: a linear scan of AABBs up to 32 obstacles, the BVH beyond).
fn many_obstacles(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/panda_table.toml");
    let scenario = Scenario::load(&path).expect("the scenario loads");
    let robot = scenario.robots[0].id.clone();
    let mut g = c.benchmark_group("motion/many_obstacles");
    g.sample_size(30);
    for n in [10usize, 100, 1000] {
        let mut world = scenario.build_world().expect("the world builds");
        let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
        for i in 0..n {
            let pose = nalgebra::Isometry3::translation(
                rng.random_range(-4.0..4.0),
                rng.random_range(-4.0..4.0),
                rng.random_range(0.0..3.0),
            );
            let size = motion::scene::Geometry::cuboid(0.1, 0.1, 0.1);
            world
                .add_obstacle(&format!("clutter{i}"), size, pose)
                .expect("a new obstacle");
        }
        let state = scenario.initial_state(&world).expect("the state");
        let scene = Scene::new(Arc::new(world), state).expect("the scene");
        let bounds = scene.world().joint_bounds(&robot).expect("the robot");
        let states = random_states(&bounds, &mut rng);
        g.throughput(Throughput::Elements(states.len() as u64));
        g.bench_function(format!("is_valid/{n}"), |b| {
            b.iter(|| {
                states
                    .iter()
                    .filter(|s| scene.is_valid(&robot, s).expect("valid input"))
                    .count()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench, many_obstacles);
criterion_main!(benches);
