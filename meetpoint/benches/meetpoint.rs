//! Criterion benches of `solve`, named by regime: two Pandas close together (large lens), far
//! apart (thin lens), and the thesis's planar 3-link pair.
//!
//!   cargo bench -p meetpoint --bench meetpoint

use std::f64::consts::{FRAC_PI_2, PI};
use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::Chain;
use meetpoint::{Arm, HandoverProblem, MeetpointOptions, Relation, Support, solve};
use nalgebra::{Isometry3, Rotation3, UnitQuaternion, Vector3};

fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/robots")
}

fn panda_pair(chain: &Chain, d: f64) -> HandoverProblem<'_> {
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

fn bench(c: &mut Criterion) {
    let panda = Chain::from_urdf_file(robots().join("panda.urdf"), "panda_link0", "panda_hand_tcp")
        .unwrap();
    let planar =
        Chain::from_urdf_file(robots().join("planar_3link.urdf"), "base_link", "tool").unwrap();
    let options = MeetpointOptions::default();
    let fast = MeetpointOptions {
        seeds_per_candidate: 1,
        max_evaluations: 40,
        ..MeetpointOptions::default()
    };
    for (name, d) in [("close_arms", 0.6), ("far_arms", 1.5)] {
        let p = panda_pair(&panda, d);
        c.bench_function(name, |b| b.iter(|| solve(black_box(&p), &options).unwrap()));
        c.bench_function(&format!("{name}_fast"), |b| {
            b.iter(|| solve(black_box(&p), &fast).unwrap())
        });
    }
    let tool = Isometry3::from_parts(
        Default::default(),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_basis_unchecked(&[
            Vector3::y(),
            Vector3::z(),
            Vector3::x(),
        ])),
    );
    let b1 = Isometry3::new(Vector3::new(0.68, -0.65, 0.0), Vector3::z() * FRAC_PI_2);
    let b2 = Isometry3::new(Vector3::new(0.78, 0.65, 0.0), Vector3::z() * -FRAC_PI_2);
    let p = HandoverProblem::new(
        Arm::new(&planar, b1, tool).unwrap(),
        Arm::new(&planar, b2, tool).unwrap(),
        Relation::facing(Isometry3::identity(), 0.05).unwrap(),
    );
    c.bench_function("planar_pair", |b| {
        b.iter(|| solve(black_box(&p), &options).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
