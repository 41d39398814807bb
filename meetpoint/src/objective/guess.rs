//! Distance of the object from the candidate point.

use nalgebra::Point3;

use super::{Evaluation, Objective};

/// `weight · |object − target|²`.
pub(crate) struct GuessDistance {
    pub target: Point3<f64>,
    pub weight: f64,
}

impl Objective for GuessDistance {
    fn add(&self, eval: &Evaluation, grad: Option<&mut [f64]>) -> f64 {
        let d = eval.object_position() - self.target;
        if let Some(g) = grad {
            let dj = eval.object_position_jacobian.transpose() * d;
            for (gi, v) in g.iter_mut().zip(dj.iter()) {
                *gi += 2.0 * self.weight * v;
            }
        }
        self.weight * d.norm_squared()
    }
}
