//! meetpoint against the `Kinematics` trait alone: a pure-Rust mock arm (no KDL), a 6-DOF
//! gantry — prismatic x, y, z, then rotations about z, y and x (ZYX Euler) at the tool point —
//! with closed-form FK, Jacobian and IK.

use kinematics::{JointLimit, Kinematics, KinematicsError};
use meetpoint::{Arm, HandoverProblem, MeetpointOptions, Relation, k_best};
use nalgebra::{Isometry3, Matrix6xX, Translation3, UnitQuaternion, Vector3};

struct Gantry {
    limits: Vec<JointLimit>,
}

impl Gantry {
    fn new() -> Self {
        let l = |lower, upper| JointLimit {
            lower,
            upper,
            velocity: 1.0,
            effort: 1.0,
        };
        Gantry {
            limits: vec![
                l(-0.5, 0.5),
                l(-0.5, 0.5),
                l(0.0, 0.8),
                l(-3.1, 3.1),
                l(-1.5, 1.5),
                l(-3.1, 3.1),
            ],
        }
    }

    fn rotation(q: &[f64]) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[3])
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), q[4])
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), q[5])
    }

    fn check(&self, q: &[f64]) -> Result<(), KinematicsError> {
        if q.len() != 6 {
            return Err(KinematicsError::JointCount {
                input: q.len(),
                required: 6,
            });
        }
        Ok(())
    }
}

impl Kinematics for Gantry {
    fn dof(&self) -> usize {
        6
    }

    fn joint_limits(&self) -> &[JointLimit] {
        &self.limits
    }

    fn forward(&self, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError> {
        self.check(q)?;
        Ok(Isometry3::from_parts(
            Translation3::new(q[0], q[1], q[2]),
            Self::rotation(q),
        ))
    }

    fn jacobian_at(&self, q: &[f64]) -> Result<Matrix6xX<f64>, KinematicsError> {
        self.check(q)?;
        let mut j = Matrix6xX::zeros(6);
        for i in 0..3 {
            j[(i, i)] = 1.0;
        }
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[3]);
        let ry = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), q[4]);
        let axes = [Vector3::z(), rz * Vector3::y(), rz * ry * Vector3::x()];
        for (c, a) in axes.iter().enumerate() {
            j.fixed_view_mut::<3, 1>(3, 3 + c).copy_from(a);
        }
        Ok(j)
    }

    fn inverse(&self, target: &Isometry3<f64>, _seed: &[f64]) -> Result<Vec<f64>, KinematicsError> {
        let t = target.translation.vector;
        let (roll, pitch, yaw) = target.rotation.euler_angles();
        let q = vec![t.x, t.y, t.z, yaw, pitch, roll];
        let ok = q.iter().zip(&self.limits).all(|(v, l)| l.contains(*v));
        if ok {
            Ok(q)
        } else {
            Err(KinematicsError::NoIkSolution { attempts: 1 })
        }
    }
}

#[test]
fn a_mock_arm_gets_verified_meet_points() {
    let (a, b) = (Gantry::new(), Gantry::new());
    // Reach spheres given: each gantry's box of tool positions, enclosed.
    let giver = Arm::new(
        &a,
        Isometry3::translation(0.0, 0.0, 0.0),
        Isometry3::identity(),
    )
    .unwrap();
    let taker = Arm::new(
        &b,
        Isometry3::new(
            Vector3::new(0.7, 0.0, 0.0),
            Vector3::z() * std::f64::consts::PI,
        ),
        Isometry3::identity(),
    )
    .unwrap();
    let problem = HandoverProblem::new(
        giver,
        taker,
        Relation::facing(Isometry3::identity(), 0.05).unwrap(),
    );
    let out = k_best(&problem, 3, &MeetpointOptions::default()).unwrap();
    assert_eq!(out.meet_points.len(), 3, "{}", out.explanation);
    for m in &out.meet_points {
        // The mock's own FK.
        let t1 = problem.giver.base * a.forward(&m.q_giver).unwrap();
        let t2 = problem.taker.base * b.forward(&m.q_taker).unwrap();
        let rel = t1.inverse() * t2;
        let want = problem.relation.taker_in_giver();
        assert!((rel.translation.vector - want.translation.vector).norm() <= 1e-4);
        assert!(rel.rotation.angle_to(&want.rotation) <= 1e-3);
        assert!(
            m.q_giver
                .iter()
                .zip(a.joint_limits())
                .all(|(v, l)| l.contains(*v))
        );
        assert!(
            m.q_taker
                .iter()
                .zip(b.joint_limits())
                .all(|(v, l)| l.contains(*v))
        );
        // Both tools inside the gantries' boxes, so the object is between the bases.
        assert!(
            m.position().x > -0.5 && m.position().x < 1.2,
            "{:?}",
            m.position()
        );
    }
}
