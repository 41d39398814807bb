//! The synthetic 7-D benchmark problem of `shared/bench/synthetic7d.json`: a box-bounded space
//! whose validity test is "outside every box", so that planning time is OMPL's and ours.
use serde::Deserialize;

use motion::{Goal, JointBounds, MotionCheck, MotionError, Planner, PlannerConfig};

/// An axis-aligned box in joint space.
#[derive(Debug, Clone, Deserialize)]
pub struct JointBox {
    /// Lower corner.
    pub min: Vec<f64>,
    /// Upper corner.
    pub max: Vec<f64>,
}

/// The problem as stored in the JSON file (unknown fields, such as the description, are
/// ignored).
#[derive(Debug, Clone, Deserialize)]
pub struct BoxProblem {
    /// Lower joint bounds.
    pub lower: Vec<f64>,
    /// Upper joint bounds.
    pub upper: Vec<f64>,
    /// Start state.
    pub start: Vec<f64>,
    /// Goal state.
    pub goal: Vec<f64>,
    /// OMPL's state validity checking resolution (fraction of the space's extent).
    pub state_validity_checking_resolution: f64,
    /// Invalid boxes: a state is valid iff it lies outside every closed box.
    pub boxes: Vec<JointBox>,
}

impl BoxProblem {
    /// Parses the JSON text, checking that every vector has the space's dimension.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let p: BoxProblem = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let n = p.lower.len();
        let check = |what: &str, v: &[f64]| {
            if v.len() != n {
                Err(format!("{what} has {} values, lower has {n}", v.len()))
            } else if v.iter().any(|x| !x.is_finite()) {
                Err(format!("{what} has a non-finite value"))
            } else {
                Ok(())
            }
        };
        check("upper", &p.upper)?;
        check("start", &p.start)?;
        check("goal", &p.goal)?;
        for (i, b) in p.boxes.iter().enumerate() {
            check(&format!("boxes[{i}].min"), &b.min)?;
            check(&format!("boxes[{i}].max"), &b.max)?;
        }
        Ok(p)
    }

    /// The validity test: outside every closed box.
    pub fn validity(&self) -> impl Fn(&[f64]) -> bool + Send + Sync + 'static {
        // Flattened for cache-friendly scanning: [min..., max...] per box.
        let n = self.lower.len();
        let flat: Vec<f64> = self
            .boxes
            .iter()
            .flat_map(|b| b.min.iter().chain(&b.max).copied())
            .collect();
        move |q: &[f64]| {
            flat.chunks_exact(2 * n).all(|b| {
                let (lo, hi) = b.split_at(n);
                q.iter()
                    .zip(lo.iter().zip(hi))
                    .any(|(x, (l, h))| x < l || x > h)
            })
        }
    }

    /// An exact whole-edge test: the segment `a -> b` against every closed box (slab
    /// method). Unlike OMPL's discrete validator it cannot step over a thin corner.
    pub fn motion_validator(
        &self,
    ) -> impl Fn(&[f64], &[f64]) -> MotionCheck + Send + Sync + 'static {
        let boxes = self.boxes.clone();
        move |a: &[f64], b: &[f64]| {
            let mut first_hit = f64::INFINITY;
            for bx in &boxes {
                if let Some(t) = segment_enters_box(a, b, &bx.min, &bx.max) {
                    first_hit = first_hit.min(t);
                }
            }
            if first_hit.is_finite() {
                // Known valid strictly before the first contact.
                MotionCheck::Invalid {
                    last_valid: (first_hit - 1e-9).max(0.0),
                }
            } else {
                MotionCheck::Valid
            }
        }
    }

    /// A planner for this problem with the given configuration (its resolution is the
    /// problem's unless the configuration sets one).
    pub fn planner(&self, config: &PlannerConfig) -> Result<Planner, MotionError> {
        let mut config = config.clone();
        config
            .resolution
            .get_or_insert(self.state_validity_checking_resolution);
        let bounds = JointBounds::new(self.lower.clone(), self.upper.clone())?;
        let mut planner = Planner::new(&bounds, &config)?;
        planner.set_state_validity(self.validity());
        planner.set_start(&self.start)?;
        planner.set_goal(Goal::State(self.goal.clone()))?;
        Ok(planner)
    }
}

/// The parameter `t` in `[0, 1]` at which `a + t (b - a)` first touches the closed box, if it
/// does (Liang-Barsky / slab clipping).
pub fn segment_enters_box(a: &[f64], b: &[f64], min: &[f64], max: &[f64]) -> Option<f64> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for i in 0..a.len() {
        let d = b[i] - a[i];
        if d == 0.0 {
            if a[i] < min[i] || a[i] > max[i] {
                return None;
            }
            continue;
        }
        let (mut lo, mut hi) = ((min[i] - a[i]) / d, (max[i] - a[i]) / d);
        if lo > hi {
            std::mem::swap(&mut lo, &mut hi);
        }
        t0 = t0.max(lo);
        t1 = t1.min(hi);
        if t0 > t1 {
            return None;
        }
    }
    Some(t0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn slab_clipping() {
        let (min, max) = ([0.0, 0.0], [1.0, 1.0]);
        assert_eq!(
            segment_enters_box(&[-1.0, 0.5], &[2.0, 0.5], &min, &max),
            Some(1.0 / 3.0)
        );
        assert_eq!(
            segment_enters_box(&[-1.0, 2.0], &[2.0, 2.0], &min, &max),
            None
        );
        assert_eq!(
            segment_enters_box(&[0.5, 0.5], &[3.0, 3.0], &min, &max),
            Some(0.0)
        );
        // A corner clip thinner than any discrete step is still found: the line
        // y = x + 1 - 1e-6 is inside the box only for x in [0, 1e-6].
        assert!(segment_enters_box(&[-1.0, -1e-6], &[1.0, 2.0 - 1e-6], &min, &max).is_some());
        assert!(segment_enters_box(&[-1.0, 1e-6], &[1.0, 2.0 + 1e-6], &min, &max).is_none());
    }

    proptest! {
        /// Dense sampling never finds a point inside the box that the slab test missed, and the
        /// first contact it reports is on the box.
        #[test]
        fn slab_agrees_with_dense_sampling(
            a in prop::array::uniform2(-2.0f64..2.0), b in prop::array::uniform2(-2.0f64..2.0)
        ) {
            let (min, max) = ([-0.5, -0.3], [0.4, 0.6]);
            let inside = |p: [f64; 2]| (0..2).all(|i| p[i] >= min[i] && p[i] <= max[i]);
            let hit = segment_enters_box(&a, &b, &min, &max);
            for k in 0..=2000 {
                let t = f64::from(k) / 2000.0;
                let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                if inside(p) {
                    prop_assert!(hit.is_some_and(|h| h <= t + 1e-12));
                }
            }
            if let Some(t) = hit {
                let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                prop_assert!((0..2).all(|i| p[i] >= min[i] - 1e-9 && p[i] <= max[i] + 1e-9));
            }
        }
    }
}
