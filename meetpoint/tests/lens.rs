//! The lens formulas against the exact geometry, brute force and `ssg`'s lens.

use meetpoint::{CandidateKind, GuessError, Lens, Lens2, Sphere, Support};
use nalgebra::{Point2, Point3, Vector3};
use proptest::prelude::*;
use ssg::Overlap;
use ssg::geometry::Ball;

fn point() -> impl Strategy<Value = Point3<f64>> {
    (-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Every point the lens puts on the circle lies on both spheres; the centre and radius
    /// match ssg's independent lens; the midpoint is the middle of the overlap on the base line.
    #[test]
    fn circle_lies_on_both_spheres(c1 in point(), c2 in point(), r1 in 0.1..2.0f64, r2 in 0.1..2.0f64, angle in 0.0..6.3f64) {
        let (a, b) = (Sphere::new(c1, r1), Sphere::new(c2, r2));
        let d = (c2 - c1).norm();
        prop_assume!(d > (r1 - r2).abs() + 1e-3 && d < r1 + r2 - 1e-3);
        let lens = Lens::new(a, b).unwrap();
        let p = lens.circle_point(angle, 1.0);
        prop_assert!(((p - c1).norm() - r1).abs() < 1e-9);
        prop_assert!(((p - c2).norm() - r2).abs() < 1e-9);
        // The exact formula.
        let x = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
        prop_assert!((lens.plane_offset - x).abs() < 1e-12);
        let Some(Overlap::Lens(s)) = Overlap::of_balls(&Ball::new(c1, r1), &Ball::new(c2, r2)) else {
            panic!("ssg sees no lens");
        };
        prop_assert!((s.circle_center - lens.circle_centre).norm() < 1e-9);
        prop_assert!((s.circle_radius - lens.circle_radius).abs() < 1e-9);
        // Midpoint: the overlap on the base line is [d − r2, r1] from the first centre.
        let t = (lens.midpoint - c1).dot(&lens.axis);
        prop_assert!((t - 0.5 * ((d - r2).max(-r1) + r1.min(d + r2))).abs() < 1e-9);
        prop_assert!(lens.contains(&lens.midpoint) && lens.contains(&lens.circle_centre));
    }

    /// Disjoint spheres give the typed error with the distance and the reach sum.
    #[test]
    fn disjoint_spheres_are_a_typed_error(c1 in point(), dir in point(), r1 in 0.1..1.0f64, r2 in 0.1..1.0f64, gap in 0.0..1.0f64) {
        prop_assume!(dir.coords.norm() > 1e-3);
        let c2 = c1 + dir.coords.normalize() * (r1 + r2 + gap);
        match Lens::new(Sphere::new(c1, r1), Sphere::new(c2, r2)) {
            Err(GuessError::Disjoint { distance, reach_sum }) => {
                prop_assert!((distance - (r1 + r2 + gap)).abs() < 1e-9);
                prop_assert!((reach_sum - (r1 + r2)).abs() < 1e-12);
            }
            other => prop_assert!(false, "{other:?}"),
        }
    }

    /// One sphere inside the other gives the nested error, whichever comes first.
    #[test]
    fn nested_spheres_are_a_typed_error(c1 in point(), off in 0.0..0.5f64, r in 0.1..1.0f64) {
        let big = Sphere::new(c1, r + off + 0.01);
        let small = Sphere::new(c1 + Vector3::x() * off, r);
        for (a, b) in [(big, small), (small, big)] {
            let is_nested = matches!(Lens::new(a, b), Err(GuessError::Nested { .. }));
            prop_assert!(is_nested);
        }
    }
}

/// Brute force: points on the first sphere that are (nearly) on the second lie in the plane
/// `x` from the first centre, at the circle's radius from its centre.
#[test]
fn brute_force_circle() {
    let c1 = Point3::new(0.1, -0.2, 0.3);
    let c2 = Point3::new(0.9, 0.4, 0.1);
    let (r1, r2) = (0.8, 0.6);
    let lens = Lens::new(Sphere::new(c1, r1), Sphere::new(c2, r2)).unwrap();
    let mut hits = 0;
    let n = 400;
    for i in 0..n {
        for j in 0..(2 * n) {
            let theta = std::f64::consts::PI * (i as f64 + 0.5) / n as f64;
            let phi = std::f64::consts::PI * j as f64 / n as f64;
            let p = c1
                + Vector3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                ) * r1;
            if ((p - c2).norm() - r2).abs() < 1e-3 {
                hits += 1;
                let along = (p - c1).dot(&lens.axis);
                assert!((along - lens.plane_offset).abs() < 3e-3, "{along}");
                assert!(((p - lens.circle_centre).norm() - lens.circle_radius).abs() < 3e-3);
            }
        }
    }
    assert!(hits > 100, "{hits}");
}

#[test]
fn two_d_lens_matches_the_three_d_one() {
    let (c1, c2) = (Point2::new(0.68, -0.65), Point2::new(0.78, 0.65));
    let lens = Lens2::new(c1, 0.75, c2, 0.6).unwrap();
    for p in lens.crossings {
        assert!(((p - c1).norm() - 0.75).abs() < 1e-12);
        assert!(((p - c2).norm() - 0.6).abs() < 1e-12);
    }
    let mid = Point2::from((lens.crossings[0].coords + lens.crossings[1].coords) / 2.0);
    assert!((mid - lens.chord_centre).norm() < 1e-12);
    let d = (c2 - c1).norm();
    let x = (d * d + 0.75f64.powi(2) - 0.36) / (2.0 * d);
    assert!((lens.chord_offset - x).abs() < 1e-12);
    assert!(((lens.midpoint - c1).norm() - (0.75 + d - 0.6) / 2.0).abs() < 1e-12);
    let cands = lens.candidates();
    assert_eq!(cands.len(), 4);
    assert!(cands.iter().all(|c| c.point.z == 0.0));
    assert!(matches!(
        Lens2::new(c1, 0.3, c2, 0.3),
        Err(GuessError::Disjoint { .. })
    ));
}

#[test]
fn invalid_spheres_are_typed_errors() {
    let ok = Sphere::new(Point3::origin(), 1.0);
    for bad in [
        Sphere::new(Point3::new(f64::NAN, 0.0, 0.0), 1.0),
        Sphere::new(Point3::origin(), f64::NAN),
        Sphere::new(Point3::origin(), -1.0),
        Sphere::new(Point3::origin(), f64::INFINITY),
    ] {
        assert!(matches!(
            Lens::new(ok, bad),
            Err(GuessError::InvalidSphere { .. })
        ));
    }
}

/// With a support surface, every candidate lies above it, the ones below are dropped, and a
/// lifted centre is offered when the circle centre is too low.
#[test]
fn support_filters_candidates() {
    let a = Sphere::new(Point3::new(0.0, 0.0, 0.5), 0.8);
    let b = Sphere::new(Point3::new(1.0, 0.0, 0.5), 0.8);
    let lens = Lens::new(a, b).unwrap();
    let all = lens.candidates(None, 8, 1.0);
    assert_eq!(all.len(), 10);
    let support = Support {
        height: 0.5,
        clearance: 0.05,
    };
    let kept = lens.candidates(Some(&support), 8, 1.0);
    assert!(kept.iter().all(|c| c.point.z >= 0.55));
    let dropped = all.iter().filter(|c| c.point.z < 0.55).count();
    assert!(dropped >= 4, "{dropped}");
    let lifted: Vec<_> = kept
        .iter()
        .filter(|c| c.kind == CandidateKind::Lifted)
        .collect();
    assert_eq!(lifted.len(), 1);
    assert!((lifted[0].point.z - 0.55).abs() < 1e-12 && lens.contains(&lifted[0].point));
    assert_eq!(kept.len(), all.len() - dropped + 1);
}
