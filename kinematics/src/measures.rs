//! Kinematic measures of a chain: Yoshikawa's manipulability and the reach radius.

use nalgebra::{DMatrix, Isometry3, Point3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::chain::Chain;
use crate::error::KinematicsError;
use crate::joint::JointType;

/// The farthest the tip gets from the base origin, and a joint vector that gets there.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// Distance from the base frame's origin to the tip origin, in metres.
    pub radius: f64,
    /// Joint values (within the limits) at which the tip is `radius` away.
    pub q: Vec<f64>,
}

/// A proven bound on where the tip can be: for every joint vector within the limits, the tip
/// origin lies in the ball of `radius` around `centre` ([`Chain::reach_bound`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachBound {
    /// The first movable joint's origin in the base frame (the "shoulder"; the tip itself for
    /// a chain without movable joints).
    pub centre: Point3<f64>,
    /// Upper bound of the tip's distance from `centre`, in metres.
    pub radius: f64,
}

/// Yoshikawa's measure of a Jacobian: `sqrt(det(J Jᵀ))` when J has at least as many columns as
/// rows, else `sqrt(det(Jᵀ J))` (the volume spanned by the columns), so that it is zero exactly
/// at singular configurations either way.
fn yoshikawa(j: &DMatrix<f64>) -> f64 {
    let gram = if j.ncols() >= j.nrows() {
        j * j.transpose()
    } else {
        j.transpose() * j
    };
    gram.determinant().max(0.0).sqrt()
}

impl Chain {
    /// Yoshikawa's manipulability of the full 6-D Jacobian at `q` (0 at singularities; see
    /// [`Chain::jacobian`] for the rows). Mixes metres and radians, as the measure does.
    pub fn manipulability(&self, q: &[f64]) -> Result<f64, KinematicsError> {
        let j = self.jacobian(q)?;
        Ok(yoshikawa(&DMatrix::from_column_slice(
            6,
            j.ncols(),
            j.as_slice(),
        )))
    }

    /// Yoshikawa's manipulability of the translational part of the Jacobian (rows vx, vy, vz).
    pub fn position_manipulability(&self, q: &[f64]) -> Result<f64, KinematicsError> {
        let j = self.jacobian(q)?;
        let jv = j.fixed_rows::<3>(0);
        Ok(yoshikawa(&DMatrix::from_iterator(
            3,
            jv.ncols(),
            jv.iter().copied(),
        )))
    }

    /// The reach radius: the largest distance from the base origin to the tip over the joint
    /// space (within the limits; continuous joints over a full turn). Estimated by `samples`
    /// seeded random joint vectors, the best few of which are refined by projected gradient
    /// ascent on the squared distance, so the result is a lower bound that is tight for the
    /// usual arms; the same `rng_seed`, the same result.
    pub fn reach(&self, samples: usize, rng_seed: u64) -> Result<Reach, KinematicsError> {
        let mut rng = ChaCha8Rng::seed_from_u64(rng_seed);
        let mut candidates: Vec<(f64, Vec<f64>)> = Vec::with_capacity(samples + 1);
        // The zero configuration (clamped into the limits) is often the stretched-out one.
        let zero: Vec<f64> = self
            .limits()
            .iter()
            .map(|l| 0.0f64.clamp(l.lower, l.upper))
            .collect();
        candidates.push((self.tip_distance(&zero)?, zero));
        for _ in 0..samples {
            let q = self.random_joint_vector(&mut rng);
            candidates.push((self.tip_distance(&q)?, q));
        }
        candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut best = Reach {
            radius: candidates[0].0,
            q: candidates[0].1.clone(),
        };
        for (_, q) in candidates.into_iter().take(8) {
            let refined = self.ascend_distance(q)?;
            if refined.radius > best.radius {
                best = refined;
            }
        }
        Ok(best)
    }

    /// A proven upper bound on the tip's reach: a ball around the first movable joint's origin
    /// (fixed in the base frame) that contains the tip origin at every joint vector within the
    /// limits. Unlike [`Chain::reach`], which samples and is a lower bound, this is exact
    /// arithmetic on the chain's structure: writing the tip as `c + M₁ (O₂ M₂ (O₃ M₃ ( ... )))`
    /// with the fixed segment origins `Oᵢ` (rotation `Rᵢ`, translation `tᵢ`) and the joint
    /// motions `Mᵢ` (a rotation about an axis through the local origin, or a translation along
    /// a unit axis), the triangle inequality gives `|tip − c| ≤ Σ |tᵢ| + Σ max(|lowerⱼ|,
    /// |upperⱼ|)` over the segments after the first joint and the prismatic joints. Revolute
    /// and continuous joints add nothing, since rotations about the local origin keep norms.
    ///
    /// A prismatic joint without finite limits: [`KinematicsError::InvalidModel`].
    pub fn reach_bound(&self) -> Result<ReachBound, KinematicsError> {
        let mut before = Isometry3::identity();
        let mut centre = None;
        let mut radius = 0.0f64;
        for s in self.segments() {
            match centre {
                None => {
                    before *= s.origin;
                    if s.joint_type.is_movable() {
                        centre = Some(Point3::from(before.translation.vector));
                    }
                }
                Some(_) => radius += s.origin.translation.vector.norm(),
            }
            if centre.is_some() && s.joint_type == JointType::Prismatic {
                let travel = s.limit.lower.abs().max(s.limit.upper.abs());
                if !travel.is_finite() {
                    return Err(KinematicsError::InvalidModel(format!(
                        "prismatic joint '{}' has no finite limits, so the reach is unbounded",
                        s.joint
                    )));
                }
                radius += travel;
            }
        }
        Ok(ReachBound {
            centre: centre.unwrap_or_else(|| Point3::from(before.translation.vector)),
            radius,
        })
    }

    fn tip_distance(&self, q: &[f64]) -> Result<f64, KinematicsError> {
        Ok(self.fk(q)?.translation.vector.norm())
    }

    /// Projected gradient ascent of |p(q)|² with a backtracking step.
    fn ascend_distance(&self, mut q: Vec<f64>) -> Result<Reach, KinematicsError> {
        let mut d = self.tip_distance(&q)?;
        let mut step = 0.5;
        for _ in 0..200 {
            let p: Vector3<f64> = self.fk(&q)?.translation.vector;
            let jv = self.jacobian(&q)?;
            // d|p|²/dq = 2 pᵀ J_v
            let grad: Vec<f64> = (0..self.dof())
                .map(|i| 2.0 * p.dot(&jv.fixed_view::<3, 1>(0, i).into_owned()))
                .collect();
            let norm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
            if norm < 1e-12 || step < 1e-10 {
                break;
            }
            let candidate: Vec<f64> = q
                .iter()
                .zip(&grad)
                .zip(self.limits())
                .map(|((v, g), l)| (v + step * g / norm).clamp(l.lower, l.upper))
                .collect();
            let dc = self.tip_distance(&candidate)?;
            if dc > d {
                q = candidate;
                d = dc;
                step *= 1.5;
            } else {
                step *= 0.5;
            }
        }
        Ok(Reach { radius: d, q })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yoshikawa_of_square_and_tall_matrices() {
        let square = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 3.0]);
        assert!((yoshikawa(&square) - 6.0).abs() < 1e-12);
        let tall = DMatrix::from_row_slice(3, 1, &[3.0, 4.0, 0.0]);
        assert!((yoshikawa(&tall) - 5.0).abs() < 1e-12);
        let singular = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0]);
        assert!(yoshikawa(&singular) < 1e-6);
    }
}
