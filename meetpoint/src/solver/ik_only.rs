//! No optimisation: the IK seed is the answer.

pub(crate) fn refine(seed: &[f64]) -> Vec<Vec<f64>> {
    vec![seed.to_vec()]
}
