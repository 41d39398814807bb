//! The state of both arms at one point of the joint space, and the cost terms of the
//! refinement (one file per term) behind the small [`Objective`] trait.

mod guess;
mod limits;
mod manipulability;

pub(crate) use guess::GuessDistance;
pub(crate) use limits::LimitProximity;
pub(crate) use manipulability::ManipulabilityLoss;
#[cfg(test)]
use manipulability::log_manipulability;
pub use manipulability::manipulability;

use kinematics::KinematicsError;
use nalgebra::{DMatrix, Isometry3, Matrix3, Matrix6xX, Point3, Vector3};

use crate::problem::HandoverProblem;

/// Both arms at `x = [q_giver; q_taker]`: tool poses and world Jacobians (tool origin as the
/// reference point), the object, the relation's residual and their derivatives.
#[derive(Debug, Clone)]
pub(crate) struct Evaluation {
    pub x: Vec<f64>,
    /// Number of giver joints (the taker's start at this index of `x`).
    pub n1: usize,
    pub giver_jacobian: Matrix6xX<f64>,
    pub taker_jacobian: Matrix6xX<f64>,
    pub object: Isometry3<f64>,
    /// ∂(object position)/∂q_giver (3 × n1).
    pub object_position_jacobian: DMatrix<f64>,
    /// Relation residual: the taker's tool position minus where the relation puts it, then
    /// `½ Σᵢ rᵢ × dᵢ` over the columns of the taker's actual (r) and required (d) rotation.
    pub residual: [f64; 6],
    /// ∂residual/∂x (6 × (n1 + n2)).
    pub residual_jacobian: DMatrix<f64>,
}

fn columns(j: &Matrix6xX<f64>, c: usize) -> (Vector3<f64>, Vector3<f64>) {
    (
        j.fixed_view::<3, 1>(0, c).into_owned(),
        j.fixed_view::<3, 1>(3, c).into_owned(),
    )
}

impl Evaluation {
    pub(crate) fn new(
        problem: &HandoverProblem<'_>,
        x: &[f64],
    ) -> Result<Evaluation, (&'static str, KinematicsError)> {
        let n1 = problem.giver.dof();
        let n = x.len();
        let (q1, q2) = x.split_at(n1);
        let (t1, j1) = problem.giver.tool_jacobian(q1).map_err(|e| ("giver", e))?;
        let (t2, j2) = problem.taker.tool_jacobian(q2).map_err(|e| ("taker", e))?;
        let rel = problem.relation.taker_in_giver();
        let object = problem.relation.object_from_giver(&t1);
        let desired = t1 * rel;
        let r1 = t1.rotation.to_rotation_matrix().into_inner();
        let a: Vector3<f64> = r1 * rel.translation.vector;
        let b: Vector3<f64> = r1 * problem.relation.giver_grasp.inverse().translation.vector;

        let mut object_position_jacobian = DMatrix::zeros(3, n1);
        let mut residual_jacobian = DMatrix::zeros(6, n);
        let rr: Matrix3<f64> = t2.rotation.to_rotation_matrix().into_inner();
        let dd: Matrix3<f64> = desired.rotation.to_rotation_matrix().into_inner();
        let trace = (rr.transpose() * dd).trace();
        let m2 = 0.5 * (rr * dd.transpose() - Matrix3::identity() * trace);
        let m1 = 0.5 * (Matrix3::identity() * trace - dd * rr.transpose());
        for c in 0..n1 {
            let (v, w) = columns(&j1, c);
            let dp_obj = v + w.cross(&b);
            object_position_jacobian
                .fixed_view_mut::<3, 1>(0, c)
                .copy_from(&dp_obj);
            let dp_des = v + w.cross(&a);
            residual_jacobian
                .fixed_view_mut::<3, 1>(0, c)
                .copy_from(&(-dp_des));
            residual_jacobian
                .fixed_view_mut::<3, 1>(3, c)
                .copy_from(&(m1 * w));
        }
        for c in 0..(n - n1) {
            let (v, w) = columns(&j2, c);
            residual_jacobian
                .fixed_view_mut::<3, 1>(0, n1 + c)
                .copy_from(&v);
            residual_jacobian
                .fixed_view_mut::<3, 1>(3, n1 + c)
                .copy_from(&(m2 * w));
        }
        let dp = t2.translation.vector - desired.translation.vector;
        let mut e = Vector3::zeros();
        for i in 0..3 {
            e += rr.column(i).cross(&dd.column(i));
        }
        e *= 0.5;
        Ok(Evaluation {
            x: x.to_vec(),
            n1,
            giver_jacobian: j1,
            taker_jacobian: j2,
            object,
            object_position_jacobian,
            residual: [dp.x, dp.y, dp.z, e.x, e.y, e.z],
            residual_jacobian,
        })
    }

    pub(crate) fn q_giver(&self) -> &[f64] {
        &self.x[..self.n1]
    }

    pub(crate) fn q_taker(&self) -> &[f64] {
        &self.x[self.n1..]
    }

    pub(crate) fn object_position(&self) -> Point3<f64> {
        Point3::from(self.object.translation.vector)
    }
}

/// One cost term: its value at an evaluation and, when asked, its gradient added to `grad`
/// (length n1 + n2).
pub(crate) trait Objective {
    fn add(&self, eval: &Evaluation, grad: Option<&mut [f64]>) -> f64;
}

/// The sum of the refinement's cost terms.
pub(crate) struct Cost<'p> {
    pub terms: Vec<Box<dyn Objective + 'p>>,
}

impl<'p> Cost<'p> {
    /// The refinement's cost for `problem`: distance of the object from `target` (the guess),
    /// joint-limit proximity and loss of manipulability of both arms, weighted by
    /// `options.weights`.
    pub(crate) fn of_problem(
        problem: &crate::problem::HandoverProblem<'_>,
        options: &crate::options::MeetpointOptions,
        target: nalgebra::Point3<f64>,
    ) -> Cost<'p> {
        let w = options.weights;
        Cost {
            terms: vec![
                Box::new(GuessDistance {
                    target,
                    weight: w.guess,
                }),
                Box::new(LimitProximity {
                    giver: problem.giver.kinematics.joint_limits().to_vec(),
                    taker: problem.taker.kinematics.joint_limits().to_vec(),
                    weight: w.limits,
                }),
                Box::new(ManipulabilityLoss {
                    weight: w.manipulability,
                }),
            ],
        }
    }

    pub(crate) fn value(&self, eval: &Evaluation, mut grad: Option<&mut [f64]>) -> f64 {
        if let Some(g) = grad.as_deref_mut() {
            g.fill(0.0);
        }
        self.terms
            .iter()
            .map(|t| t.add(eval, grad.as_deref_mut()))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::Arm;
    use crate::relation::Relation;
    use kinematics::Chain;
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn panda() -> Chain {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");
        Chain::from_urdf_file(urdf, "panda_link0", "panda_hand_tcp").unwrap()
    }

    /// Every analytic derivative against central differences at random joint vectors.
    #[test]
    fn analytic_gradients_match_finite_differences() {
        let chain = panda();
        let giver = Arm::new(
            &chain,
            Isometry3::new(Vector3::new(0.0, -0.4, 0.1), Vector3::z() * 0.3),
            Isometry3::new(Vector3::new(0.0, 0.01, 0.02), Vector3::x() * 0.2),
        )
        .unwrap();
        let taker = Arm::new(
            &chain,
            Isometry3::new(Vector3::new(0.2, 0.5, 0.0), Vector3::new(0.1, 0.0, -2.0)),
            Isometry3::identity(),
        )
        .unwrap();
        let grasp = Isometry3::new(Vector3::new(0.01, 0.02, -0.03), Vector3::new(3.0, 0.1, 0.0));
        let relation = Relation::facing(grasp, 0.07).unwrap();
        let problem = HandoverProblem::new(giver, taker, relation);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let h = 1e-6;
        let mut checked = 0;
        for _ in 0..10 {
            let mut x = problem.giver.random_q(&mut rng);
            x.extend(problem.taker.random_q(&mut rng));
            let e = Evaluation::new(&problem, &x).unwrap();
            let mut g1 = vec![0.0; 7];
            let lm1 = log_manipulability(&e.giver_jacobian, Some(&mut g1));
            for c in 0..x.len() {
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[c] += h;
                xm[c] -= h;
                let ep = Evaluation::new(&problem, &xp).unwrap();
                let em = Evaluation::new(&problem, &xm).unwrap();
                for row in 0..6 {
                    let fd = (ep.residual[row] - em.residual[row]) / (2.0 * h);
                    let an = e.residual_jacobian[(row, c)];
                    assert!(
                        (fd - an).abs() < 1e-6,
                        "residual row {row} col {c}: {fd} vs {an}"
                    );
                }
                if c < 7 {
                    let fd = (ep.object_position() - em.object_position()) / (2.0 * h);
                    let an = e.object_position_jacobian.column(c);
                    assert!((fd - an).norm() < 1e-6, "object col {c}");
                    let fdm = (log_manipulability(&ep.giver_jacobian, None)
                        - log_manipulability(&em.giver_jacobian, None))
                        / (2.0 * h);
                    assert!(
                        (fdm - g1[c]).abs() < 1e-5 * (1.0 + fdm.abs()),
                        "manipulability col {c}: {fdm} vs {}",
                        g1[c]
                    );
                }
                checked += 1;
            }
            assert!(lm1.is_finite());
        }
        assert_eq!(checked, 140);
    }

    /// The cost's gradient (all terms) against central differences.
    #[test]
    fn cost_gradient_matches_finite_differences() {
        let chain = panda();
        let giver = Arm::new(&chain, Isometry3::identity(), Isometry3::identity()).unwrap();
        let taker = Arm::new(
            &chain,
            Isometry3::new(Vector3::new(0.9, 0.0, 0.0), Vector3::z() * 3.0),
            Isometry3::identity(),
        )
        .unwrap();
        let problem = HandoverProblem::new(
            giver,
            taker,
            Relation::facing(Isometry3::identity(), 0.05).unwrap(),
        );
        let cost = Cost {
            terms: vec![
                Box::new(GuessDistance {
                    target: Point3::new(0.4, 0.1, 0.5),
                    weight: 10.0,
                }),
                Box::new(LimitProximity {
                    giver: chain.limits().to_vec(),
                    taker: chain.limits().to_vec(),
                    weight: 0.1,
                }),
                Box::new(ManipulabilityLoss { weight: 0.05 }),
            ],
        };
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..5 {
            let mut x = problem.giver.random_q(&mut rng);
            x.extend(problem.taker.random_q(&mut rng));
            let e = Evaluation::new(&problem, &x).unwrap();
            let mut g = vec![0.0; 14];
            cost.value(&e, Some(&mut g));
            for c in 0..14 {
                let h = 1e-6;
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[c] += h;
                xm[c] -= h;
                let fp = cost.value(&Evaluation::new(&problem, &xp).unwrap(), None);
                let fm = cost.value(&Evaluation::new(&problem, &xm).unwrap(), None);
                let fd = (fp - fm) / (2.0 * h);
                assert!(
                    (fd - g[c]).abs() < 1e-5 * (1.0 + fd.abs()),
                    "col {c}: {fd} vs {}",
                    g[c]
                );
            }
        }
    }
}
