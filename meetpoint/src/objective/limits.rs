//! Joint-limit proximity of both arms.

use kinematics::JointLimit;

use super::{Evaluation, Objective};

/// `weight · mean((2q − (u + l)) / (u − l))²` per arm, over the joints with finite limits.
pub(crate) struct LimitProximity {
    pub giver: Vec<JointLimit>,
    pub taker: Vec<JointLimit>,
    pub weight: f64,
}

fn term(q: &[f64], limits: &[JointLimit], weight: f64, grad: Option<&mut [f64]>) -> f64 {
    let n = q.len().max(1) as f64;
    let mut value = 0.0;
    let mut grad = grad;
    for (i, (v, l)) in q.iter().zip(limits).enumerate() {
        let range = l.upper - l.lower;
        if !(range.is_finite() && range > 0.0) {
            continue;
        }
        let s = (2.0 * v - (l.upper + l.lower)) / range;
        value += s * s;
        if let Some(g) = grad.as_deref_mut() {
            g[i] += weight * 2.0 * s * 2.0 / range / n;
        }
    }
    weight * value / n
}

impl Objective for LimitProximity {
    fn add(&self, eval: &Evaluation, grad: Option<&mut [f64]>) -> f64 {
        let n1 = eval.n1;
        match grad {
            Some(g) => {
                let (g1, g2) = g.split_at_mut(n1);
                term(eval.q_giver(), &self.giver, self.weight, Some(g1))
                    + term(eval.q_taker(), &self.taker, self.weight, Some(g2))
            }
            None => {
                term(eval.q_giver(), &self.giver, self.weight, None)
                    + term(eval.q_taker(), &self.taker, self.weight, None)
            }
        }
    }
}
