//! How fast a robot's points move along a joint-space edge: the bounds certified edge checks
//! grow shapes by (static reach per joint, velocity propagation at a configuration, and how
//! fast that speed can change).
use super::*;

impl Robot {
    /// How far any point within `extent` of frame `frame`'s origin can move when each joint
    /// `j` moves by at most `w[j]` (radians or metres): the sweep bound of held objects.
    pub(crate) fn sweep(&self, frame: usize, extent: f64, w: &[f64]) -> f64 {
        reach_with_offset(&self.frame_reach[frame], &self.segments, frame, extent)
            .iter()
            .zip(w)
            .map(|(r, w)| r * w)
            .sum()
    }

    /// The twist of every frame (0 = base, as [`Robot::frames`]) posed at `frames` when the
    /// joints move at `rate` (per unit of an edge's parameter): the velocity propagation of
    /// the chain, one cross product per segment.
    pub(crate) fn twists(&self, frames: &[Frame], rate: &[f64], out: &mut Vec<Twist>) {
        out.clear();
        let mut cur = Twist::default();
        out.push(cur);
        let mut j = 0;
        for (k, s) in self.segments.iter().enumerate() {
            cur.v += cur.w.cross(&(frames[k + 1].t - frames[k].t));
            match s.motion {
                Motion::Fixed => {}
                Motion::Revolute(axis) => {
                    cur.w += frames[k + 1].rot * axis.into_inner() * rate[j];
                    j += 1;
                }
                Motion::Prismatic(axis) => {
                    cur.v += frames[k + 1].rot * axis.into_inner() * rate[j];
                    j += 1;
                }
            }
            out.push(cur);
        }
    }

    /// The largest speed of any point of shape `s` (its frame posed at `frames`, moving with
    /// `twists`, [`Robot::twists`]): the faster end of its core, plus the core's radius times
    /// the angular speed.
    #[inline]
    pub(crate) fn shape_speed(&self, s: usize, frames: &[Frame], twists: &[Twist]) -> f64 {
        let shape = &self.shapes[s];
        Self::core_speed(&shape.core, &frames[shape.frame], &twists[shape.frame])
    }

    /// The largest speed of any point within `core` (points in frame `f`, and a radius)
    /// when the frame moves with twist `tw`.
    #[inline]
    pub(crate) fn core_speed(
        core: &([nalgebra::Point3<f64>; 2], f64),
        f: &Frame,
        tw: &Twist,
    ) -> f64 {
        let ([a, b], r) = core;
        let speed2 =
            |p: &nalgebra::Point3<f64>| (tw.v + tw.w.cross(&(f.rot * p.coords))).norm_squared();
        let fastest = if a == b {
            speed2(a)
        } else {
            speed2(a).max(speed2(b))
        };
        fastest.sqrt() + r * tw.w.norm()
    }

    /// How fast the speed of any point of a shape with sweep bounds `reach` (a row of
    /// [`Robot::shape_reach`]) can change along an edge whose joints move at `rate`: with
    /// `u_j = z_j x (p - o_j)` the point's velocity per unit of joint `j`, the rate of change
    /// of `sum_j rate_j u_j` is at most `sum_j |rate_j| (W_j R_j + sum_{k >= j} |rate_k| R_k)`,
    /// `W_j` the angular speed of the joints before `j` and `R` the reach (prismatic joints:
    /// `|rate_j| W_j`). A point's displacement over `[c - h, c + h]` is then at most
    /// `h V + h^2 M / 2`, `V` its speed at `c`.
    pub(crate) fn speed_change(&self, reach: &[f64], rate: &[f64]) -> f64 {
        let mut tail: f64 = reach.iter().zip(rate).map(|(r, d)| r * d.abs()).sum();
        let (mut upstream, mut m) = (0.0, 0.0);
        let mut j = 0;
        for s in &self.segments {
            let revolute = match s.motion {
                Motion::Fixed => continue,
                Motion::Revolute(_) => true,
                Motion::Prismatic(_) => false,
            };
            let d = rate[j].abs();
            if revolute {
                m += d * (upstream * reach[j] + tail);
                upstream += d;
            } else {
                m += d * upstream * reach[j];
            }
            tail -= reach[j] * d;
            j += 1;
        }
        m
    }
}

/// `out[f][j]`: how far frame `f`'s origin moves per unit of joint `j` (see
/// [`Robot::frame_reach`]). Joint `j` of segment `k` turns about frame `k + 1`'s origin; the
/// distance from there to a frame `f > k + 1` is at most the sum of the segment origins'
/// translations in between (and the strokes of prismatic joints there), whatever the joint
/// values.
pub(super) fn frame_reach(segments: &[Segment], limits: &[(f64, f64)]) -> Vec<Vec<f64>> {
    let mut out = vec![vec![0.0; limits.len()]; segments.len() + 1];
    // The largest |value| of each segment's prismatic joint, 0 for other segments.
    let mut slide = vec![0.0; segments.len()];
    let mut joint = 0;
    for (k, seg) in segments.iter().enumerate() {
        match seg.motion {
            Motion::Fixed => {}
            Motion::Revolute(_) => joint += 1,
            Motion::Prismatic(_) => {
                let (lo, hi) = limits[joint];
                slide[k] = lo.abs().max(hi.abs());
                joint += 1;
            }
        }
    }
    let mut joint = 0;
    for (k, seg) in segments.iter().enumerate() {
        let j = match seg.motion {
            Motion::Fixed => continue,
            Motion::Revolute(_) | Motion::Prismatic(_) => {
                joint += 1;
                joint - 1
            }
        };
        let prismatic = matches!(seg.motion, Motion::Prismatic(_));
        let mut dist = 0.0;
        for f in k + 1..=segments.len() {
            if f > k + 1 {
                dist += segments[f - 1].origin.translation.vector.norm() + slide[f - 1];
            }
            out[f][j] = if prismatic { 1.0 } else { dist };
        }
    }
    out
}

/// The sweep bound of points within `extent` of frame `frame`'s origin: the frame's bound
/// plus `extent` for every revolute joint upstream.
pub(super) fn reach_with_offset(
    frame: &[f64],
    segments: &[Segment],
    f: usize,
    extent: f64,
) -> Vec<f64> {
    let mut out = frame.to_vec();
    let mut joint = 0;
    for (k, seg) in segments.iter().enumerate() {
        match seg.motion {
            Motion::Fixed => {}
            Motion::Revolute(_) => {
                if k < f {
                    out[joint] += extent;
                }
                joint += 1;
            }
            Motion::Prismatic(_) => joint += 1,
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_bounds_hold_for_random_joint_steps() {
        use rand::{Rng, SeedableRng};
        let r = Robot::from_urdf_file("p", &panda_path(), "panda_link0", "panda_hand_tcp").unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut fa, mut fb) = (Vec::new(), Vec::new());
        for _ in 0..2000 {
            let q: Vec<f64> = r
                .bounds
                .iter()
                .map(|(lo, hi)| rng.random_range(*lo..=*hi))
                .collect();
            let d: Vec<f64> = q.iter().map(|_| rng.random_range(-0.2..0.2)).collect();
            let q2: Vec<f64> = q.iter().zip(&d).map(|(a, b)| a + b).collect();
            r.frames(&Frame::identity(), &q, &mut fa);
            r.frames(&Frame::identity(), &q2, &mut fb);
            for (f, reach) in r.frame_reach.iter().enumerate() {
                let moved = (fa[f].t - fb[f].t).norm();
                let bound: f64 = reach.iter().zip(&d).map(|(r, d)| r * d.abs()).sum();
                assert!(
                    moved <= bound + 1e-12,
                    "frame {f}: moved {moved} > bound {bound}"
                );
            }
        }
    }
}
