//! `AStarGrid` against RRTConnect on the thesis's planar 3-link arm (`planar_3link.urdf`,
//! links 0.3/0.3/0.15 m, joints in [-pi, pi]) in the planning scene, with a post in front of
//! it that blocks the straight joint-space edge from start to goal. Both use the scene's
//! whole-edge check; RRTConnect is seeded (a different seed per iteration would measure the
//! spread instead; one seed keeps the two comparable run to run). Each bench prints the path
//! length and check counts once, beside criterion's times.
//!
//! `cargo bench -p motion --bench astar`
use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use motion::PlannerConfig;
use motion::scene::{Geometry, Scene, World, plan_joint_motion};
use nalgebra::{Isometry3, Translation3};

const URDF: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../assets/robots/planar_3link.urdf"
);
const START: [f64; 3] = [-1.0, 0.3, 0.2];
const GOAL: [f64; 3] = [1.0, -0.3, -0.2];

fn scene() -> Arc<Scene> {
    let mut s = World::new();
    s.add_robot("arm", URDF, "base_link", "tool", Isometry3::identity())
        .expect("the planar arm loads");
    s.add_obstacle(
        "post",
        Geometry::cuboid(0.1, 0.1, 0.5),
        Isometry3::from_parts(Translation3::new(0.45, 0.0, 0.0), Default::default()),
    )
    .expect("a valid box");
    Arc::new(s.into_scene())
}

fn configs() -> Vec<(&'static str, PlannerConfig)> {
    let mut rrt = PlannerConfig::new("RRTConnect");
    rrt.seed = 1;
    rrt.time_limit = 10.0;
    let lattice = |step: f64, connectivity: &str| {
        let mut c = PlannerConfig::new("AStarGrid")
            .param("step", step)
            .param("connectivity", connectivity);
        c.time_limit = 30.0;
        c
    };
    vec![
        ("RRTConnect", rrt.clone()),
        ("RRTConnect+simplify", {
            let mut c = rrt;
            c.simplify = true;
            c
        }),
        ("AStarGrid_step0.1_full", lattice(0.1, "full")),
        ("AStarGrid_step0.1_2n", lattice(0.1, "2n")),
        ("AStarGrid_step0.2_full", lattice(0.2, "full")),
        ("AStarGrid_step0.1_full+simplify", {
            let mut c = lattice(0.1, "full");
            c.simplify = true;
            c
        }),
    ]
}

fn planar3(c: &mut Criterion) {
    let scene = scene();
    let mut group = c.benchmark_group("planar3_post");
    group.sample_size(10);
    for (label, config) in configs() {
        let s = plan_joint_motion(&scene, "arm", &START, &GOAL, &config).expect("plans");
        let (states, length) = s
            .outcome
            .exact_path()
            .map_or((0, f64::NAN), |p| (p.len(), p.length()));
        eprintln!(
            "{label}: {}, {states} states, length {length:.3}, {} state checks, {} edge checks, {} expansions",
            s.outcome.name(),
            s.stats.state_checks,
            s.stats.motion_checks,
            s.stats.expansions
        );
        group.bench_function(label, |b| {
            b.iter(|| {
                black_box(plan_joint_motion(&scene, "arm", &START, &GOAL, &config).expect("plans"))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, planar3);
criterion_main!(benches);
