//! Per-joint bounds of a configuration space: the box planners sample in.
use crate::error::MotionError;

/// Per-joint bounds of the configuration space.
#[derive(Debug, Clone, PartialEq)]
pub struct JointBounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl JointBounds {
    /// Bounds from lower and upper limits (same length, finite, `lower < upper`).
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, MotionError> {
        if lower.len() != upper.len() {
            return Err(MotionError::DimensionMismatch {
                what: "upper bounds",
                expected: lower.len(),
                got: upper.len(),
            });
        }
        if lower.is_empty() {
            return Err(MotionError::InvalidConfig(
                "the space needs at least one joint".into(),
            ));
        }
        for (i, (l, u)) in lower.iter().zip(&upper).enumerate() {
            if !l.is_finite() || !u.is_finite() {
                return Err(MotionError::NonFinite {
                    what: "joint bounds",
                    index: i,
                });
            }
            if l >= u {
                return Err(MotionError::InvalidConfig(format!(
                    "joint {i}: lower bound {l} is not below upper bound {u}"
                )));
            }
        }
        Ok(JointBounds { lower, upper })
    }

    /// Number of joints.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// A joint vector drawn uniformly from the box, each joint in turn from `rng`.
    ///
    /// ```
    /// use rand::SeedableRng;
    /// let b = motion::JointBounds::new(vec![-1.0, 0.0], vec![1.0, 2.0]).unwrap();
    /// let q = b.sample(&mut rand_chacha::ChaCha8Rng::seed_from_u64(1));
    /// assert!((-1.0..=1.0).contains(&q[0]) && (0.0..=2.0).contains(&q[1]));
    /// ```
    pub fn sample(&self, rng: &mut impl rand::Rng) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(lo, hi)| rng.random_range(*lo..=*hi))
            .collect()
    }

    /// The bounds of several parts (arms) one after another: the bounds of the concatenated
    /// joint vector.
    pub fn concat(parts: &[JointBounds]) -> Result<Self, MotionError> {
        JointBounds::new(
            parts.iter().flat_map(|b| b.lower.iter().copied()).collect(),
            parts.iter().flat_map(|b| b.upper.iter().copied()).collect(),
        )
    }

    /// Lower limits.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper limits.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }
}
