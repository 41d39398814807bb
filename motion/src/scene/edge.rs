//! Continuous validity along a joint-space edge: discrete (states at a resolution in radians)
//! or certified (every configuration of the edge proven free, within a tolerance in metres).
use super::error::{SceneError, check_joint_vector};
use super::query::{Inflation, Pass};
use super::{Key, Scene, check_resolution};
use crate::{LastValid, MotionCheck};

/// Visits `1..=steps`: `steps` first, then by bisection, so a blocked edge is usually found
/// after a few visits; returns the first `i` for which `bad(i)` holds, if any — with
/// [`LastValid::Wanted`] searching `1..i` for an earlier one once one is found.
fn first_bad(
    steps: usize,
    last_valid: LastValid,
    mut bad: impl FnMut(usize) -> bool,
) -> Option<usize> {
    let earliest = |upto: usize, bad: &mut dyn FnMut(usize) -> bool| match last_valid {
        LastValid::Wanted => (1..=upto).find(|&i| bad(i)).unwrap_or(upto),
        LastValid::NotWanted => upto,
    };
    if bad(steps) {
        return Some(earliest(steps, &mut bad));
    }
    let mut queue = std::collections::VecDeque::from([(1usize, steps)]);
    while let Some((lo, hi)) = queue.pop_front() {
        if hi <= lo {
            continue;
        }
        let mid = lo + (hi - lo) / 2;
        if mid >= steps || mid < 1 {
            continue;
        }
        if bad(mid) {
            return Some(earliest(mid, &mut bad));
        }
        queue.push_back((lo, mid));
        queue.push_back((mid + 1, hi));
    }
    None
}

impl Scene {
    /// The index of robot `robot`, once the edge `a -> b` has its joint count and is finite.
    fn edge_robot(&self, robot: &str, a: &[f64], b: &[f64]) -> Result<usize, SceneError> {
        let r = self.robot_index(robot)?;
        let dof = self.robots[r].dof();
        check_joint_vector(robot, "a", a, dof)?;
        check_joint_vector(robot, "b", b, dof)?;
        Ok(r)
    }

    /// Checks the straight joint-space edge `a -> b` of robot `robot`: the edge is cut into
    /// `n` equal steps so that no joint moves more than `resolution_rad` per step, and every
    /// state after `a` is checked with [`Scene::is_valid`] (`a` itself is taken as valid, as
    /// OMPL's motion validators do). States are visited end first and then by bisection, so a
    /// blocked edge is usually rejected after a few checks; on rejection the first invalid
    /// step is found and `last_valid` is the fraction of the last valid step before it.
    ///
    /// Between two checked states the robot is not checked: a thin obstacle can slip
    /// through. [`Scene::check_motion_certified`] proves the whole edge free.
    pub fn check_motion(
        &self,
        robot: &str,
        a: &[f64],
        b: &[f64],
        resolution_rad: f64,
    ) -> Result<MotionCheck, SceneError> {
        let r = self.edge_robot(robot, a, b)?;
        check_resolution(resolution_rad)?;
        Ok(self.check_motion_index(r, a, b, resolution_rad, LastValid::Wanted))
    }

    /// [`Scene::check_motion`] of robot `r` (inputs checked by the caller). With
    /// [`LastValid::NotWanted`] the check stops at the first invalid state it finds, and an
    /// invalid edge's `last_valid` is the fraction before that state, which need not be the
    /// earliest: the edge up to it is not known valid.
    pub(crate) fn check_motion_index(
        &self,
        r: usize,
        a: &[f64],
        b: &[f64],
        resolution: f64,
        last_valid: LastValid,
    ) -> MotionCheck {
        let span = a
            .iter()
            .zip(b)
            .map(|(x, y)| (y - x).abs())
            .fold(0.0_f64, f64::max);
        // At least one step; a huge span is capped so a bad input cannot loop for ever.
        let steps = ((span / resolution).ceil() as usize).clamp(1, 1 << 24);
        let mut q = vec![0.0; a.len()];
        let bad = |i: usize| {
            let t = i as f64 / steps as f64;
            for ((v, x), y) in q.iter_mut().zip(a).zip(b) {
                *v = x + t * (y - x);
            }
            if i == steps {
                q.copy_from_slice(b);
            }
            !self.is_valid_index(r, &q)
        };
        match first_bad(steps, last_valid, bad) {
            None => MotionCheck::Valid,
            Some(i) => MotionCheck::Invalid {
                last_valid: (i - 1) as f64 / steps as f64,
            },
        }
    }

    /// Proves the straight joint-space edge `a -> b` of robot `robot` collision-free, or
    /// rejects it: every configuration on the edge, not only samples. The edge is cut into
    /// `n` stretches; over one stretch each joint moves at most `w_j` either side of the
    /// stretch's middle, so every point of a shape moves at most `eps = sum_j w_j R_j`, where
    /// `R_j` bounds the point's distance from joint `j`'s axis (from the chain's segment
    /// lengths and shape extents; 1 per metre for prismatic joints). The middle state is checked with every
    /// shape of the robot, and what it holds, grown by its `eps` (the safety margin on top
    /// for pairs with the rest of the scene): if that is free, so is the whole stretch. `n`
    /// is the smallest count that keeps every `eps` within `tolerance` metres — the price of
    /// the proof: a stretch closer than `eps` to an obstacle cannot be proven free, so it is
    /// halved (halving `eps`) up to 10 times before the edge is rejected — an edge that
    /// passes within about `tolerance / 1024` of an obstacle is rejected though it might just
    /// clear it. Joint limits are checked at both ends (the edge is straight, limits are
    /// boxes). On rejection `last_valid` is the start of the first stretch that failed.
    pub fn check_motion_certified(
        &self,
        robot: &str,
        a: &[f64],
        b: &[f64],
        tolerance: f64,
    ) -> Result<MotionCheck, SceneError> {
        let r = self.edge_robot(robot, a, b)?;
        check_tolerance(tolerance)?;
        Ok(self.check_motion_certified_index(r, a, b, tolerance))
    }

    pub(crate) fn check_motion_certified_index(
        &self,
        r: usize,
        a: &[f64],
        b: &[f64],
        tolerance: f64,
    ) -> MotionCheck {
        let robot = &self.robots[r];
        if !robot.within_limits(a) || !robot.within_limits(b) {
            return MotionCheck::Invalid { last_valid: 0.0 };
        }
        let delta: Vec<f64> = a.iter().zip(b).map(|(x, y)| (y - x).abs()).collect();
        // The whole edge's sweep per shape; a stretch of 1/n sweeps 1/(2n) of it either side.
        let whole: Vec<f64> = robot
            .shape_reach
            .iter()
            .map(|reach| reach.iter().zip(&delta).map(|(r, d)| r * d).sum())
            .collect();
        let worst = whole.iter().copied().fold(0.0_f64, f64::max);
        let steps = ((worst / (2.0 * tolerance)).ceil() as usize).clamp(1, 1 << 24);
        let mut inflation = Inflation {
            shapes: vec![0.0; whole.len()],
            links: vec![0.0; robot.links.len()],
            w: vec![0.0; delta.len()],
        };
        let mut q = vec![0.0; a.len()];
        let mut scratch = Vec::new();
        // Sets `inflation` and `q` for the stretch [t0, t1]: its middle, every shape grown by
        // what it sweeps over the stretch.
        let stretch = |t0: f64, t1: f64, inflation: &mut Inflation, q: &mut [f64]| {
            let half = 0.5 * (t1 - t0);
            for (e, w) in inflation.shapes.iter_mut().zip(&whole) {
                *e = w * half;
            }
            inflation.links.fill(0.0);
            for (s, e) in robot.shapes.iter().zip(&inflation.shapes) {
                inflation.links[s.link] = inflation.links[s.link].max(*e);
            }
            for (w, d) in inflation.w.iter_mut().zip(&delta) {
                *w = d * half;
            }
            let t = 0.5 * (t0 + t1);
            for ((v, x), y) in q.iter_mut().zip(a).zip(b) {
                *v = x + t * (y - x);
            }
        };
        // A stretch that fails is halved (halving what its shapes sweep) down to
        // REFINE_LEVELS times, so only a true contact, or a pass within about
        // tolerance / 2^REFINE_LEVELS, rejects the edge. A stretch's inflated check proves
        // every pair it does not report free over the whole stretch, so the halves re-test
        // only the pairs that failed ([`Scene::collide_pairs_inflated`]).
        let mut stack: Vec<Refinement> = Vec::new();
        for i in 0..steps {
            let (t0, t1) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
            stretch(t0, t1, &mut inflation, &mut q);
            scratch.clear();
            if !self.collide_inflated(r, &q, Pass::First, Some(&inflation), &mut scratch) {
                continue;
            }
            // Every pair that fails over this stretch.
            scratch.clear();
            self.collide_inflated(r, &q, Pass::All, Some(&inflation), &mut scratch);
            scratch.sort_unstable();
            scratch.dedup();
            stack.clear();
            stack.push((t0, t1, 0, std::mem::take(&mut scratch)));
            while let Some((s0, s1, level, pairs)) = stack.pop() {
                if level == REFINE_LEVELS {
                    return MotionCheck::Invalid { last_valid: t0 };
                }
                let mid = 0.5 * (s0 + s1);
                for (h0, h1) in [(mid, s1), (s0, mid)] {
                    stretch(h0, h1, &mut inflation, &mut q);
                    let mut failing = Vec::new();
                    self.collide_pairs_inflated(r, &q, &inflation, &pairs, &mut failing);
                    if !failing.is_empty() {
                        stack.push((h0, h1, level + 1, failing));
                    }
                }
            }
        }
        MotionCheck::Valid
    }
}

/// A stretch still to prove free in a certified check: its ends, its refinement level, and
/// the pairs that failed over its parent.
type Refinement = (f64, f64, u32, Vec<(Key, Key)>);

/// How often a rejected stretch of a certified edge is halved before the edge is rejected.
pub(crate) const REFINE_LEVELS: u32 = 10;

/// A certified edge check's tolerance must be a positive length.
pub(crate) fn check_tolerance(tolerance: f64) -> Result<(), SceneError> {
    if tolerance.is_finite() && tolerance > 0.0 {
        Ok(())
    } else {
        Err(SceneError::InvalidArgument(format!(
            "the edge tolerance must be a positive length in metres, not {tolerance}"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Geometry;
    use nalgebra::Isometry3;
    use rand::{Rng, SeedableRng};

    /// The certified check refining every pair of a failing stretch (the plain algorithm):
    /// the pair-by-pair refinement must decide every edge the same way.
    fn certified_reference(scene: &Scene, r: usize, a: &[f64], b: &[f64], tol: f64) -> bool {
        let robot = &scene.robots[r];
        let delta: Vec<f64> = a.iter().zip(b).map(|(x, y)| (y - x).abs()).collect();
        let whole: Vec<f64> = robot
            .shape_reach
            .iter()
            .map(|reach| reach.iter().zip(&delta).map(|(r, d)| r * d).sum())
            .collect();
        let worst = whole.iter().copied().fold(0.0_f64, f64::max);
        let steps = ((worst / (2.0 * tol)).ceil() as usize).clamp(1, 1 << 24);
        let mut stack: Vec<(f64, f64, u32)> = (0..steps)
            .map(|i| (i as f64 / steps as f64, (i + 1) as f64 / steps as f64, 0))
            .collect();
        while let Some((t0, t1, level)) = stack.pop() {
            let half = 0.5 * (t1 - t0);
            let shapes: Vec<f64> = whole.iter().map(|w| w * half).collect();
            let mut links = vec![0.0_f64; robot.links.len()];
            for (s, e) in robot.shapes.iter().zip(&shapes) {
                links[s.link] = links[s.link].max(*e);
            }
            let w: Vec<f64> = delta.iter().map(|d| d * half).collect();
            let inflation = Inflation { shapes, links, w };
            let t = 0.5 * (t0 + t1);
            let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect();
            if !scene.collide_inflated(r, &q, Pass::First, Some(&inflation), &mut Vec::new()) {
                continue;
            }
            if level == REFINE_LEVELS {
                return false;
            }
            let mid = 0.5 * (t0 + t1);
            stack.push((mid, t1, level + 1));
            stack.push((t0, mid, level + 1));
        }
        true
    }

    #[test]
    fn refining_only_the_failing_pairs_decides_edges_as_refining_all_of_them() {
        let mut scene = crate::scene::lone_panda();
        // A cage of spheres and a shelf board, as in the benchmark scenes.
        for (i, (x, y, z)) in [(0.55, 0.0, 0.25), (0.0, 0.55, 0.8), (-0.35, -0.35, 0.25)]
            .into_iter()
            .enumerate()
        {
            let pose = Isometry3::translation(x, y, z);
            scene
                .add_obstacle(&format!("s{i}"), Geometry::Sphere { radius: 0.2 }, pose)
                .unwrap();
        }
        let board = Isometry3::translation(0.55, -0.35, 0.8);
        scene
            .add_obstacle("board", Geometry::cuboid(0.5, 0.5, 0.04), board)
            .unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let r = 0;
        let bounds = scene.robots[r].bounds.clone();
        let sample = |rng: &mut rand_chacha::ChaCha8Rng| -> Vec<f64> {
            bounds
                .iter()
                .map(|(lo, hi)| rng.random_range(*lo..=*hi))
                .collect()
        };
        let (mut accepted, mut rejected) = (0, 0);
        while accepted + rejected < 150 {
            let a = sample(&mut rng);
            if !scene.is_valid_index(r, &a) {
                continue;
            }
            // Short edges, so that both outcomes are common.
            let b: Vec<f64> = sample(&mut rng)
                .iter()
                .zip(&a)
                .map(|(s, x)| x + 0.3 * (s - x))
                .collect();
            let ours = scene.check_motion_certified_index(r, &a, &b, 0.02) == MotionCheck::Valid;
            assert_eq!(
                ours,
                certified_reference(&scene, r, &a, &b, 0.02),
                "{a:?} -> {b:?}"
            );
            if ours {
                accepted += 1;
            } else {
                rejected += 1;
            }
        }
        assert!(
            accepted > 20 && rejected > 20,
            "{accepted} accepted, {rejected} rejected"
        );
    }

    #[test]
    fn the_earliest_bad_state_is_searched_only_when_wanted() {
        let bad = |i: usize| (3..=4).contains(&i) || (8..=10).contains(&i);
        assert_eq!(first_bad(10, LastValid::Wanted, bad), Some(3));
        // The end is checked first; without a last valid state wanted, that is the answer.
        assert_eq!(first_bad(10, LastValid::NotWanted, bad), Some(10));
        let inner = |i: usize| i == 4;
        assert_eq!(first_bad(10, LastValid::NotWanted, inner), Some(4));
        assert_eq!(first_bad(10, LastValid::NotWanted, |_| false), None);
        assert_eq!(first_bad(10, LastValid::Wanted, |_| false), None);
    }
}
