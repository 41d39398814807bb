//! After the search: greedy shortcutting and OMPL's interpolation of the path.
use std::time::{Duration, Instant};

use super::{Checker, distance};
use crate::error::MotionError;

/// Greedy shortcutting: from each kept state, skip states while the straight edge to the
/// next one passes the edge check. Stops (keeping the rest as is) when the budget runs out.
pub(super) fn shortcut(
    states: Vec<Vec<f64>>,
    checker: &mut Checker<'_>,
    t0: Instant,
    budget: Duration,
) -> Result<Vec<Vec<f64>>, MotionError> {
    if states.len() < 3 {
        return Ok(states);
    }
    let last = states.len() - 1;
    let mut out = vec![states[0].clone()];
    let mut anchor = 0;
    let mut i = 1;
    while i < last {
        if t0.elapsed() > budget {
            out.extend(states[i..last].iter().cloned());
            break;
        }
        if !checker.edge(&states[anchor], &states[i + 1])? {
            out.push(states[i].clone());
            anchor = i;
        }
        i += 1;
    }
    out.push(states[last].clone());
    Ok(out)
}

/// OMPL's `PathGeometric::interpolate`: `0` adds states so that no segment is longer than
/// `segment`; `count` spreads states over the segments by length until there are `count`.
pub(super) fn interpolate(states: Vec<Vec<f64>>, count: usize, segment: f64) -> Vec<Vec<f64>> {
    if states.len() < 2 {
        return states;
    }
    let lerp = |a: &[f64], b: &[f64], t: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect()
    };
    let mut out = Vec::new();
    if count == 0 {
        for w in states.windows(2) {
            let pieces = (distance(&w[0], &w[1]) / segment).ceil().max(1.0);
            let pieces = if pieces.is_finite() {
                pieces.min(f64::from(1u32 << 24)) as u32
            } else {
                1
            };
            out.push(w[0].clone());
            for j in 1..pieces {
                out.push(lerp(&w[0], &w[1], f64::from(j) / f64::from(pieces)));
            }
        }
        out.push(states[states.len() - 1].clone());
        return out;
    }
    if count <= states.len() {
        return states;
    }
    // A port of OMPL 1.5.2's PathGeometric::interpolate(requestCount).
    let n1 = states.len() - 1;
    let mut remaining_length: f64 = states.windows(2).map(|w| distance(&w[0], &w[1])).sum();
    let mut left = count as i64;
    for i in 0..n1 {
        let (a, b) = (&states[i], &states[i + 1]);
        out.push(a.clone());
        let max_new = left + i as i64 - states.len() as i64;
        if max_new > 0 {
            let len = distance(a, b);
            let mut ns = if i + 1 == n1 {
                max_new + 2
            } else if remaining_length > 0.0 {
                (0.5 + left as f64 * len / remaining_length).floor() as i64 + 1
            } else {
                1
            };
            if ns > 2 {
                ns = (ns - 2).min(max_new);
                for j in 1..=ns {
                    out.push(lerp(a, b, j as f64 / (ns + 1) as f64));
                }
            } else {
                ns = 0;
            }
            left -= ns + 1;
            remaining_length -= len;
        } else {
            left -= 1;
        }
    }
    out.push(states[n1].clone());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolate_reaches_the_requested_count_and_keeps_the_ends() {
        let states = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 3.0]];
        let out = interpolate(states.clone(), 9, 0.1);
        assert_eq!(out.len(), 9);
        assert_eq!(out[0], states[0]);
        assert_eq!(out[8], states[2]);
        assert!(out.contains(&states[1]));
        let out = interpolate(states.clone(), 0, 0.5);
        // 2 pieces on the first segment, 6 on the second: 8 segments, 9 states.
        assert_eq!(out.len(), 9);
        assert_eq!(interpolate(states.clone(), 2, 0.1), states);
    }
}
