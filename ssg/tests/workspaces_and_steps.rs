//! A user workspace type in the graph, and the dynamic SSG over steps `k`.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use ssg::geometry::Ball;
use ssg::{
    Arm, ArmId, Cost, DynamicSsg, Layout, Obstacle, Overlap, ReachSphere, RouteError,
    SharedSpaceGraph, Workspace, WorkspaceShape,
};
use std::collections::BTreeMap;

/// A gantry's reach: an axis-aligned box in its base frame (half-extents), with an exact
/// overlap against reach spheres and other boxes of its kind.
#[derive(Debug)]
struct Gantry {
    half: Vector3<f64>,
}

impl Gantry {
    fn closest(&self, pose: &Isometry3<f64>, p: &Point3<f64>) -> Point3<f64> {
        let l = pose.inverse_transform_point(p);
        let c = Point3::new(
            l.x.clamp(-self.half.x, self.half.x),
            l.y.clamp(-self.half.y, self.half.y),
            l.z.clamp(-self.half.z, self.half.z),
        );
        pose.transform_point(&c)
    }
}

impl Workspace for Gantry {
    fn bounding_ball(&self) -> Ball {
        Ball::new(Point3::origin(), self.half.norm())
    }

    fn contains_local(&self, p: &Point3<f64>) -> bool {
        p.x.abs() < self.half.x && p.y.abs() < self.half.y && p.z.abs() < self.half.z
    }

    fn overlap(
        &self,
        pose: &Isometry3<f64>,
        other: &dyn Workspace,
        other_pose: &Isometry3<f64>,
    ) -> Option<Overlap> {
        let any: &dyn std::any::Any = other;
        if let Some(s) = any.downcast_ref::<ReachSphere>() {
            // Exact: the box point q closest to the sphere centre, moved towards the box centre
            // by less than the sphere's slack r - |q - c|: strictly inside both.
            let ball = s.world(other_pose);
            let q = self.closest(pose, &ball.center);
            let d = nalgebra::distance(&q, &ball.center);
            if d >= ball.radius {
                return None;
            }
            let inner = pose.transform_point(&Point3::origin());
            let span = nalgebra::distance(&q, &inner).max(f64::MIN_POSITIVE);
            let t = (0.5 * (ball.radius - d) / span).min(0.5);
            let point = q + (inner - q) * t;
            return (self.contains(pose, &point) && ball.contains(&point)).then_some(
                Overlap::Witness {
                    point,
                    volume: None,
                },
            );
        }
        ssg::sampled_overlap(
            &|p| self.contains(pose, p),
            &ssg::world_ball(self.bounding_ball(), pose),
            &|p| other.contains(other_pose, p),
            &ssg::world_ball(other.bounding_ball(), other_pose),
            16,
        )
    }
}

#[test]
fn a_user_workspace_joins_the_graph_whichever_id_is_lower() {
    let gantry = |id: u32, x: f64| {
        Arm::new(
            id,
            Isometry3::translation(x, 0.0, 0.0),
            Gantry {
                half: Vector3::new(0.5, 0.2, 0.2),
            },
        )
    };
    // Sphere 1 | gantry 2 | sphere 3 (the gantry has the higher id on one side, the lower on
    // the other), and a far gantry 4 that overlaps only sphere 5.
    let arms = [
        Arm::reach_sphere(1, [-0.7, 0.0, 0.0], 0.3).unwrap(),
        gantry(2, 0.0),
        Arm::reach_sphere(3, [0.7, 0.0, 0.0], 0.3).unwrap(),
        gantry(4, 5.0),
        Arm::reach_sphere(5, [5.75, 0.0, 0.0], 0.3).unwrap(),
    ];
    let g = SharedSpaceGraph::build(arms, []).unwrap();
    let edges: Vec<(u32, u32)> = g.edge_set().into_iter().map(|(a, b)| (a.0, b.0)).collect();
    assert_eq!(edges, vec![(1, 2), (2, 3), (4, 5)]);
    // The gantry's exact answer was used (a witness, not a sampled volume estimate), also
    // where the sphere was asked first (1 < 2).
    for (a, b) in [(1, 2), (2, 3)] {
        assert!(matches!(
            g.shared_region(ArmId(a), ArmId(b)).unwrap().overlap(),
            Overlap::Witness { volume: None, .. }
        ));
    }
    let (from, to) = (Point3::new(-0.9, 0.0, 0.0), Point3::new(0.9, 0.0, 0.0));
    let r = g.fewest_handovers(&from, &to).unwrap();
    assert_eq!(r.arms, vec![ArmId(1), ArmId(2), ArmId(3)]);
    g.check_route(&r, &from, &to).unwrap();
    assert!(matches!(
        g.snapshot().arms[1].workspace,
        WorkspaceShape::Custom { .. }
    ));
    // Obstacle volume inside a gantry comes from the sampled default.
    let mut g = g;
    g.add_obstacle(Obstacle::new(Point3::new(0.0, 0.0, 0.0), 0.1).unwrap())
        .unwrap();
    let v = g.arm(ArmId(2)).unwrap().obstacle_volume();
    let exact = 4.0 / 3.0 * std::f64::consts::PI * 1e-3;
    assert!((v - exact).abs() < 0.1 * exact, "{v} vs {exact}");
}

#[test]
fn workspaces_turn_with_the_base() {
    // A gantry turned by 90° about z reaches along y instead of x.
    let turned = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
    );
    let arm = Arm::new(
        1,
        turned,
        Gantry {
            half: Vector3::new(0.5, 0.1, 0.1),
        },
    );
    assert!(arm.contains(&Point3::new(0.0, 0.4, 0.0)));
    assert!(!arm.contains(&Point3::new(0.4, 0.0, 0.0)));
}

/// Ch. 4's situation: a mobile base (arm 3) drives between two fixed arms that cannot reach
/// each other; at step 1 the relay exists, at step 2 an obstacle clutters the mobile arm's
/// workspace, at step 3 it drives away again.
#[test]
fn dynamic_ssg_follows_a_mobile_base() {
    let arms = vec![
        Arm::reach_sphere(1, [0.0, 0.0, 0.0], 0.7).unwrap(),
        Arm::reach_sphere(2, [2.0, 0.0, 0.0], 0.7).unwrap(),
        Arm::reach_sphere(3, [1.0, 3.0, 0.0], 0.5).unwrap(),
    ];
    let at = |x: f64, y: f64| Isometry3::translation(x, y, 0.0);
    let clutter = vec![Obstacle::new(Point3::new(1.0, 0.2, 0.0), 0.1).unwrap()];
    let layouts = vec![
        Layout::default(),
        Layout {
            bases: BTreeMap::from([(ArmId(3), at(1.0, 0.0))]),
            obstacles: vec![],
        },
        Layout {
            bases: BTreeMap::new(),
            obstacles: clutter.clone(),
        },
        Layout {
            bases: BTreeMap::from([(ArmId(3), at(1.0, 3.0))]),
            obstacles: clutter,
        },
    ];
    let (from, to) = (Point3::new(-0.5, 0.0, 0.0), Point3::new(2.5, 0.0, 0.0));
    let mut d = DynamicSsg::new(arms, layouts).unwrap();
    assert!(matches!(
        d.graph().fewest_handovers(&from, &to),
        Err(RouteError::Disconnected { .. })
    ));

    let s1 = d.advance().unwrap().unwrap();
    assert_eq!((s1.from_step, s1.to_step), (0, 1));
    assert_eq!(s1.moved, vec![ArmId(3)]);
    assert_eq!(
        s1.edges.added,
        vec![(ArmId(1), ArmId(3)), (ArmId(2), ArmId(3))]
    );
    assert!(s1.edges.removed.is_empty() && !s1.obstacles_changed);
    let r = d
        .graph()
        .least_cost(&from, &to, &Cost::ObstacleCount)
        .unwrap();
    assert_eq!(r.arms, vec![ArmId(1), ArmId(3), ArmId(2)]);
    assert_eq!(r.cost, 0.0);

    let s2 = d.advance().unwrap().unwrap();
    assert!(s2.moved.is_empty() && s2.edges.is_empty() && s2.obstacles_changed);
    assert_eq!(s2.cost_changed, vec![ArmId(3)]);
    let r = d
        .graph()
        .least_cost(&from, &to, &Cost::ObstacleCount)
        .unwrap();
    assert_eq!(r.cost, 1.0);

    let s3 = d.advance().unwrap().unwrap();
    assert_eq!(
        s3.edges.removed,
        vec![(ArmId(1), ArmId(3)), (ArmId(2), ArmId(3))]
    );
    assert_eq!(s3.cost_changed, vec![ArmId(3)]);
    assert!(d.advance().unwrap().is_none());

    // Jumping back to step 1 gives the same graph as building step 1 from scratch.
    d.seek(1).unwrap();
    assert_eq!(d.graph().edge_set(), d.rebuild_at(1).unwrap().edge_set());
    assert!(d.seek(9).is_err());
    assert!(
        d.push_layout(Layout {
            bases: BTreeMap::from([(ArmId(42), at(0.0, 0.0))]),
            obstacles: vec![],
        })
        .is_err()
    );
}
