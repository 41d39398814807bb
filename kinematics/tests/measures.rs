//! Manipulability and reach radius against closed forms.

mod common;

use common::{chain, planar, spatial};

#[test]
fn planar_2r_position_manipulability_is_l1_l2_sin_q2() {
    // link1 -> tool: joints j2 and j3 with links 0.8 and 0.5.
    let c = chain("link1", "tool");
    assert_eq!(c.dof(), 2);
    for q2 in [0.0, 0.3, 1.2, -2.0] {
        let m = c.position_manipulability(&[0.7, q2]).unwrap();
        // A planar 2R arm: |det J| = l1 l2 |sin q2|, with J's z row zero (so the 3 x 2 Jacobian's
        // column volume is the same).
        assert!(
            (m - 0.8 * 0.5 * q2.sin().abs()).abs() < 1e-12,
            "q2 = {q2}: {m}"
        );
    }
}

/// The LR Mate 200iC's wrist singularity: joint 5's origin lies on joint 4's axis (both -x in
/// link 4's frame, joint 5 at x = 0.32) and joint 6's axis is -x again 0.08 further, so at
/// q5 = 0 the axes of joints 4 and 6 are one line. Their Jacobian columns `(ω × (p - o); ω)`
/// are then equal (same ω, and `o6 - o4` along ω), J has rank 5 and `sqrt(det(J Jᵀ))` is 0
/// in exact arithmetic. In floating point: forming `G = J Jᵀ` (6-term sums) and its LU
/// determinant perturb G's zero eigenvalue by at most about `c ε ‖J‖_F²` (c = 72 is generous:
/// 6 for the sums, 6 for the elimination, twice), and the other five eigenvalues multiply to at
/// most `(‖J‖_F² / 5)⁵` (AM-GM), so the computed value is below
/// `sqrt((‖J‖_F² / 5)⁵ · c ε ‖J‖_F²)` — under 1e-6 here, against 5e-3 off the singularity
/// (the old test's "stretched" pose of the spatial arm was not singular: its smallest
/// singular value is 0.006).
#[test]
fn manipulability_vanishes_at_a_singularity() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/robots");
    let c = kinematics::Chain::from_urdf_file(dir.join("lrmate200ic.urdf"), "base_link", "tool0")
        .unwrap();
    let regular = c.manipulability(&[0.3, -0.4, 0.5, 0.7, 0.8, -0.2]).unwrap();
    assert!(regular > 1e-3, "{regular}");
    for q in [
        [0.3, -0.4, 0.5, 0.7, 0.0, -0.2],
        [-1.0, 0.2, -0.3, 2.0, 0.0, 1.5],
    ] {
        let j = c.jacobian(&q).unwrap();
        let f2 = j.norm_squared();
        let bound = ((f2 / 5.0).powi(5) * 72.0 * f64::EPSILON * f2).sqrt();
        let m = c.manipulability(&q).unwrap();
        assert!(m <= bound, "{q:?}: {m} > {bound}");
        assert!(bound < 1e-3 * regular, "{bound}");
    }
}

#[test]
fn planar_reach_is_the_stretched_arm() {
    // Fully stretched: 2.3 m along x, 0.1 m up.
    let c = planar();
    let reach = c.reach(200, 1).unwrap();
    let expected = (2.3f64 * 2.3 + 0.1 * 0.1).sqrt();
    assert!((reach.radius - expected).abs() < 1e-6, "{}", reach.radius);
    assert!(c.within_limits(&reach.q));
    assert!((c.fk(&reach.q).unwrap().translation.vector.norm() - reach.radius).abs() < 1e-12);
}

#[test]
fn spatial_reach_bounds_every_sample_and_is_deterministic() {
    let c = spatial();
    let reach = c.reach(300, 7).unwrap();
    assert_eq!(reach, c.reach(300, 7).unwrap());
    // Upper bound: the sum of the segment offsets.
    let bound: f64 = c
        .segments()
        .iter()
        .map(|s| s.origin.translation.vector.norm())
        .sum();
    assert!(reach.radius <= bound + 1e-12);
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(99);
    for _ in 0..500 {
        let q = c.random_joint_vector(&mut rng);
        assert!(c.fk(&q).unwrap().translation.vector.norm() <= reach.radius + 1e-9);
    }
}
