//! Medians and percentiles, the one way every benchmark of the workspace reports them. No
//! dependencies: the benches and examples of every crate (kinematics and meetpoint among them,
//! which must not build OMPL) use it.
#![forbid(unsafe_code)]

/// The `p`-quantile (`p` in [0, 1]) of `sorted` (ascending), by linear interpolation between
/// the closest ranks (numpy's default); NaN for an empty slice.
///
/// ```
/// use relay_stats::percentile;
/// assert_eq!(percentile(&[1.0, 2.0, 3.0, 4.0], 0.5), 2.5);
/// assert_eq!(percentile(&[1.0, 2.0, 3.0, 4.0], 1.0), 4.0);
/// assert!(percentile(&[], 0.5).is_nan());
/// ```
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = p.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (lo, hi) = (rank.floor() as usize, rank.ceil() as usize);
    sorted[lo] + (rank - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The median of `values` (sorted here); NaN for none.
///
/// ```
/// assert_eq!(relay_stats::median(vec![3.0, 1.0, 2.0]), 2.0);
/// ```
pub fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    percentile(&values, 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_match_numpy_linear_interpolation() {
        // numpy.percentile([10, 20, 30, 40, 50], [0, 25, 50, 90, 95, 100])
        let v = [10.0, 20.0, 30.0, 40.0, 50.0];
        let expected = [
            (0.0, 10.0),
            (0.25, 20.0),
            (0.5, 30.0),
            (0.9, 46.0),
            (0.95, 48.0),
            (1.0, 50.0),
        ];
        for (p, want) in expected {
            assert!((percentile(&v, p) - want).abs() < 1e-12, "p = {p}");
        }
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
    }
}
