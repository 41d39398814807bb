//! Continuous validity along a joint-space edge: discrete (states at a resolution in radians)
//! or certified (every configuration of the edge proven free, within a tolerance in metres).
use super::error::{SceneError, check_joint_vector};
use super::placed::Frame;
use super::query::{Inflation, Pass, count_pass, with_posed};
use super::robot::{Posed, Robot, Twist};
use super::{Key, Scene, check_resolution};
use crate::{LastValid, MotionCheck};

/// Visits `1..=steps`: `steps` first, then coarse to fine (the odd multiples of each power
/// of two, the largest first), so a blocked edge is usually found after a few visits; returns the first `i` for which `bad(i)` holds, if any — with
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
    // Coarse to fine without a queue: the odd multiples of each power-of-two stride, the
    // largest stride first.
    if steps < 2 {
        return None;
    }
    let mut stride = 1usize << (usize::BITS - 1 - (steps - 1).leading_zeros());
    while stride >= 1 {
        let mut i = stride;
        while i < steps {
            if bad(i) {
                return Some(earliest(i, &mut bad));
            }
            i += 2 * stride;
        }
        stride /= 2;
    }
    None
}

/// The discrete check of the straight edge `a -> b` (one robot's or a composite joint
/// space): cut into `n` equal steps so that no coordinate moves more than `resolution` per
/// step, every state after `a` tested with `valid` (`a` itself is taken as valid, as OMPL's
/// motion validators do), the end state first and then coarse to fine, so a blocked edge is
/// usually rejected after a few tests. On rejection `last_valid` is the fraction of the last
/// valid step before the first invalid state found: with [`LastValid::Wanted`] the earliest
/// one (the edge up to it is valid); with [`LastValid::NotWanted`] the walk stops at the
/// first it meets, which need not be the earliest.
pub(crate) fn walk_edge(
    a: &[f64],
    b: &[f64],
    resolution: f64,
    last_valid: LastValid,
    mut valid: impl FnMut(&[f64]) -> bool,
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
        if i == steps {
            q.copy_from_slice(b);
        } else {
            let t = i as f64 / steps as f64;
            for ((v, x), y) in q.iter_mut().zip(a).zip(b) {
                *v = x + t * (y - x);
            }
        }
        !valid(&q)
    };
    match first_bad(steps, last_valid, bad) {
        None => MotionCheck::Valid,
        Some(i) => MotionCheck::Invalid {
            last_valid: (i - 1) as f64 / steps as f64,
        },
    }
}

impl Scene {
    /// The index of robot `robot`, once the edge `a -> b` has its joint count and is finite.
    fn edge_robot(&self, robot: &str, a: &[f64], b: &[f64]) -> Result<usize, SceneError> {
        let r = self.robot_index(robot)?;
        let dof = self.world.robots[r].dof();
        check_joint_vector(robot, "a", a, dof)?;
        check_joint_vector(robot, "b", b, dof)?;
        Ok(r)
    }

    /// Checks the straight joint-space edge `a -> b` of robot `robot`: the edge is cut into
    /// `n` equal steps so that no joint moves more than `resolution_rad` per step, and every
    /// state after `a` is checked with [`Scene::is_valid`] (`a` itself is taken as valid, as
    /// OMPL's motion validators do). States are visited end first and then coarse to fine
    /// (the one discrete walk of single and group checks), so a blocked edge is
    /// usually rejected after a few checks; on rejection the first invalid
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
        walk_edge(a, b, resolution, last_valid, |q| self.is_valid_index(r, q))
    }

    /// Proves the straight joint-space edge `a -> b` of robot `robot` collision-free, or
    /// rejects it: every configuration on the edge, not only samples. The edge is covered by
    /// stretches, each checked once at its middle with every shape of the robot (and what it
    /// holds) grown by how far its points can move over the stretch (the safety margin on
    /// top for pairs with the rest of the scene): if that is free, so is the whole stretch.
    ///
    /// A shape's sweep over `[c - h, c + h]` (edge parameter) is bounded two ways, and the
    /// smaller is used: `h sum_j R_j |b_j - a_j|` with `R_j` a bound on the shape's distance
    /// from joint `j`'s axis (from the chain's segment lengths and the shape's extent; 1 per
    /// metre for prismatic joints), whatever the configuration; and `h V + h^2 M / 2`, with
    /// `V` the largest speed of its points at the middle `c` (the chain's velocity
    /// propagation at that configuration, usually a few times smaller) and `M` a bound on
    /// how fast that speed can change (the robot's speed-change bound). Each stretch is about as
    /// long as keeps every shape's sweep within `tolerance` metres (as long as the speeds at
    /// the last middle allowed), so stretches lengthen where the arm moves slowly — the price of the
    /// proof: a stretch closer than its sweep to an
    /// obstacle cannot be proven free, so it is halved, re-testing only the pairs that
    /// failed, up to 10 times before the edge is rejected — an edge that passes within about
    /// `tolerance / 1024` of an obstacle is rejected though it might just clear it. Joint
    /// limits are checked at both ends (the edge is straight, limits are boxes). On
    /// rejection `last_valid` is where the proven part of the edge ends.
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
        let robot = &*self.world.robots[r];
        if !robot.within_limits(a) || !robot.within_limits(b) {
            return MotionCheck::Invalid { last_valid: 0.0 };
        }
        let mut sweep = Sweep::new(robot, &self.bases[r], a, b, tolerance);
        let mut scratch = Vec::new();
        // The edge is proven free up to `end`; `last` is the previous stretch's middle, whose
        // speeds bound the next one's.
        let (mut end, mut last) = (0.0_f64, None);
        let mut stack: Vec<Refinement> = Vec::new();
        let mut spans: Vec<usize> = Vec::new();
        let mut last_half = 0.0_f64;
        while end < 1.0 {
            // The next stretch is as long as the speeds at the last middle allowed (they
            // change slowly along an edge), or as long as they guarantee if that is longer.
            // When the speeds at its own middle allow less, its shapes sweep more than the
            // tolerance: the proof still holds, though near an obstacle it may need refining.
            let ahead = match last {
                None => sweep.static_half(),
                Some(c) => last_half.max(sweep.predicted_half(end - c)),
            }
            .min(0.5 * (1.0 - end));
            let c = end + ahead;
            scratch.clear();
            let (half, ideal, hit, touching) = sweep.at(c, |posed, speeds| {
                let ideal = speeds.largest_half();
                let half = ideal.min(ahead.max(1.0 - c)).max(ahead);
                let inflation = speeds.inflate(half);
                let hit = self.collide_posed(r, posed, Pass::First, Some(inflation), &mut scratch);
                let mut touching = false;
                if hit {
                    // Every pair that fails over this stretch.
                    scratch.clear();
                    self.collide_posed(r, posed, Pass::All, Some(inflation), &mut scratch);
                    // Does one of them collide at the middle itself? Then so does the edge.
                    let mut at_middle = Vec::new();
                    self.collide_pairs_posed(
                        r,
                        posed,
                        speeds.inflate(0.0),
                        &scratch,
                        &mut at_middle,
                    );
                    touching = !at_middle.is_empty();
                }
                (half, ideal, hit, touching)
            });
            if touching {
                return MotionCheck::Invalid { last_valid: end };
            }
            if hit {
                scratch.sort_unstable();
                scratch.dedup();
                // Only the part of the stretch not yet proven, within the edge, needs it.
                let (lo, hi) = (end, (c + half).min(1.0));
                stack.clear();
                stack.push((
                    0.5 * (lo + hi),
                    0.5 * (hi - lo),
                    0,
                    std::mem::take(&mut scratch),
                ));
                while let Some((m, h, level, pairs)) = stack.pop() {
                    if level == REFINE_LEVELS {
                        return MotionCheck::Invalid { last_valid: end };
                    }
                    let h = 0.5 * h;
                    // Only the links in these pairs need speeds and sweeps.
                    spans.clear();
                    for (ka, kb) in &pairs {
                        for k in [ka, kb] {
                            if let Key::Link(rr, l) = *k
                                && rr as usize == r
                            {
                                spans.push(robot.span_of[l as usize]);
                            }
                        }
                    }
                    let some = if pairs.iter().any(|(ka, kb)| {
                        matches!(ka, Key::Object(_)) || matches!(kb, Key::Object(_))
                    }) {
                        None
                    } else {
                        Some(&spans[..])
                    };
                    for m in [m + h, m - h] {
                        let mut failing = Vec::new();
                        sweep.at_spans(m, some, |posed, speeds| {
                            let inflation = speeds.inflate_spans(robot, h, some);
                            self.collide_pairs_posed(r, posed, inflation, &pairs, &mut failing);
                        });
                        if !failing.is_empty() {
                            stack.push((m, h, level + 1, failing));
                        }
                    }
                }
            }
            end = c + half;
            last = Some(c);
            last_half = ideal;
        }
        MotionCheck::Valid
    }
}

/// The sweep bounds of one certified edge ([`Scene::check_motion_certified`]) and the
/// buffers its stretches reuse.
struct Sweep<'a> {
    robot: &'a Robot,
    /// The robot's base.
    base: &'a Frame,
    a: &'a [f64],
    /// `b - a`: the joints' rates per unit of the edge parameter.
    rate: Vec<f64>,
    tolerance: f64,
    /// Per shape: the configuration-independent speed bound `sum_j R_j |rate_j|`.
    whole: Vec<f64>,
    /// Per shape: how fast its speed can change (the robot's speed-change bound).
    change: Vec<f64>,
    q: Vec<f64>,
    twists: Vec<Twist>,
    speeds: Speeds,
}

/// The shapes' speeds at one stretch's middle, and the inflation they give.
struct Speeds {
    /// Per shape, the largest speed of its points.
    speed: Vec<f64>,
    /// Copies of [`Sweep::whole`], [`Sweep::change`] and the rate's magnitudes.
    whole: Vec<f64>,
    change: Vec<f64>,
    delta: Vec<f64>,
    tolerance: f64,
    inflation: Inflation,
    /// Per shape, its link.
    links_of: Vec<usize>,
}

impl Speeds {
    /// The sweep of shape `s` over a stretch of half-length `h` around this middle.
    #[inline]
    fn sweep(&self, s: usize, h: f64) -> f64 {
        (h * self.speed[s] + 0.5 * h * h * self.change[s]).min(h * self.whole[s])
    }

    /// The longest half-length that keeps every shape's sweep within the tolerance.
    fn largest_half(&self) -> f64 {
        let tol = self.tolerance;
        (0..self.speed.len())
            .map(|s| {
                let (v, m) = (self.speed[s], self.change[s]);
                let by_speed = 2.0 * tol / (v + (v * v + 2.0 * m * tol).sqrt());
                by_speed.max(tol / self.whole[s])
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The inflation of a stretch of half-length `h` around this middle.
    /// [`Speeds::inflate`] of only the shapes of the link spans `spans` (all with `None`;
    /// the other shapes' sweeps are left stale), for a refinement that tests only their pairs.
    fn inflate_spans(&mut self, robot: &Robot, h: f64, spans: Option<&[usize]>) -> &Inflation {
        let Some(spans) = spans else {
            return self.inflate(h);
        };
        for &k in spans {
            let (link, range) = &robot.link_spans[k];
            let mut largest: f64 = 0.0;
            for s in range.clone() {
                self.inflation.shapes[s] = self.sweep(s, h);
                largest = largest.max(self.inflation.shapes[s]);
            }
            self.inflation.links[*link] = largest;
        }
        for (w, d) in self.inflation.w.iter_mut().zip(&self.delta) {
            *w = d * h;
        }
        &self.inflation
    }

    fn inflate(&mut self, h: f64) -> &Inflation {
        for s in 0..self.speed.len() {
            self.inflation.shapes[s] = self.sweep(s, h);
        }
        self.inflation.links.fill(0.0);
        for (l, e) in self.links_of.iter().zip(&self.inflation.shapes) {
            self.inflation.links[*l] = self.inflation.links[*l].max(*e);
        }
        for (w, d) in self.inflation.w.iter_mut().zip(&self.delta) {
            *w = d * h;
        }
        &self.inflation
    }
}

impl<'a> Sweep<'a> {
    fn new(robot: &'a Robot, base: &'a Frame, a: &'a [f64], b: &[f64], tolerance: f64) -> Self {
        let rate: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
        let delta: Vec<f64> = rate.iter().map(|d| d.abs()).collect();
        let whole: Vec<f64> = robot
            .shape_reach
            .iter()
            .map(|reach| reach.iter().zip(&delta).map(|(r, d)| r * d).sum())
            .collect();
        let change: Vec<f64> = robot
            .shape_reach
            .iter()
            .map(|reach| robot.speed_change(reach, &rate))
            .collect();
        let n = robot.shapes.len();
        let speeds = Speeds {
            speed: vec![0.0; n],
            whole: whole.clone(),
            change: change.clone(),
            delta,
            tolerance,
            inflation: Inflation {
                shapes: vec![0.0; n],
                links: vec![0.0; robot.links.len()],
                w: vec![0.0; a.len()],
            },
            links_of: robot.shapes.iter().map(|s| s.link).collect(),
        };
        Sweep {
            robot,
            base,
            a,
            rate,
            tolerance,
            whole,
            change,
            q: vec![0.0; a.len()],
            twists: Vec::new(),
            speeds,
        }
    }

    /// The half-length of the first stretch: the configuration-independent bound alone.
    fn static_half(&self) -> f64 {
        let worst = self.whole.iter().copied().fold(0.0_f64, f64::max);
        if worst > 0.0 {
            self.tolerance / worst
        } else {
            f64::INFINITY
        }
    }

    /// A half-length `h` that the stretch centred `gap + h` after the last stretch's middle
    /// is sure to allow, from the speeds there (each at most `V + (gap + h) M` at the new
    /// middle, whose sweep must stay within the tolerance).
    fn predicted_half(&self, gap: f64) -> f64 {
        let tol = self.tolerance;
        (0..self.whole.len())
            .map(|s| {
                let (v, m) = (self.speeds.speed[s], self.change[s]);
                let b = v + gap * m;
                let by_speed = 2.0 * tol / (b + (b * b + 6.0 * m * tol).sqrt());
                by_speed.max(tol / self.whole[s])
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Poses the robot at `a + t (b - a)`, computes its shapes' speeds there and runs `f`
    /// on the posed frames and the speeds (one collision pass counted).
    fn at<R>(&mut self, t: f64, f: impl FnOnce(&mut Posed, &mut Speeds) -> R) -> R {
        self.at_spans(t, None, f)
    }

    /// [`Sweep::at`] computing the speeds of only the link spans `spans` (all with `None`).
    fn at_spans<R>(
        &mut self,
        t: f64,
        spans: Option<&[usize]>,
        f: impl FnOnce(&mut Posed, &mut Speeds) -> R,
    ) -> R {
        for ((v, x), d) in self.q.iter_mut().zip(self.a).zip(&self.rate) {
            *v = x + t * d;
        }
        count_pass();
        let (robot, base, q, rate) = (self.robot, self.base, &self.q, &self.rate);
        let (twists, speeds) = (&mut self.twists, &mut self.speeds);
        with_posed(|posed| {
            robot.pose_frames(base, q, posed);
            robot.twists(&posed.frames, rate, twists);
            let count = spans.map_or(robot.link_spans.len(), <[usize]>::len);
            for i in 0..count {
                let k = spans.map_or(i, |s| s[i]);
                let range = &robot.link_spans[k].1;
                match &robot.span_cores[k] {
                    Some(core) => {
                        let f = robot.shapes[range.start].frame;
                        let v = Robot::core_speed(core, &posed.frames[f], &twists[f]);
                        speeds.speed[range.clone()].fill(v);
                    }
                    None => {
                        for s in range.clone() {
                            speeds.speed[s] = robot.shape_speed(s, &posed.frames, twists);
                        }
                    }
                }
            }
            f(posed, speeds)
        })
    }
}

/// A stretch still to prove free in a certified check: its middle and half-length, its
/// refinement level, and the pairs that failed over it.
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
        let robot = &scene.world.robots[r];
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
        let mut world = crate::scene::lone_panda_world();
        // A cage of spheres and a shelf board, as in the benchmark scenes.
        for (i, (x, y, z)) in [(0.55, 0.0, 0.25), (0.0, 0.55, 0.8), (-0.35, -0.35, 0.25)]
            .into_iter()
            .enumerate()
        {
            let pose = Isometry3::translation(x, y, z);
            world
                .add_obstacle(&format!("s{i}"), Geometry::Sphere { radius: 0.2 }, pose)
                .unwrap();
        }
        let board = Isometry3::translation(0.55, -0.35, 0.8);
        world
            .add_obstacle("board", Geometry::cuboid(0.5, 0.5, 0.04), board)
            .unwrap();
        let scene = world.into_scene();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let r = 0;
        let bounds = scene.world.robots[r].bounds.clone();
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

    /// The speed-based sweep of every shape bounds how far any of its points moves over the
    /// stretch, for random configurations, edges and stretch lengths: points of the shape
    /// (its core, pushed out by up to the core's radius, rigid with its frame) are followed
    /// at 200 parameters across the stretch.
    fn speed_sweeps_hold(robot: &Robot, seed: u64) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (mut fc, mut ft) = (Vec::new(), Vec::new());
        let mut worst: f64 = 0.0;
        for _ in 0..300 {
            let a: Vec<f64> = robot
                .bounds
                .iter()
                .map(|(lo, hi)| rng.random_range(*lo..=*hi))
                .collect();
            // Edges up to 1.5 rad per joint, stretches up to a fifth of them.
            let b: Vec<f64> = a.iter().map(|x| x + rng.random_range(-1.5..1.5)).collect();
            let (c, h) = (rng.random_range(0.0..1.0), rng.random_range(0.0..0.2));
            let base = Frame::identity();
            let mut sweep = Sweep::new(robot, &base, &a, &b, 0.02);
            let sweeps: Vec<f64> = sweep.at(c, |_, speeds| {
                (0..robot.shapes.len())
                    .map(|s| speeds.sweep(s, h))
                    .collect()
            });
            let at =
                |t: f64| -> Vec<f64> { a.iter().zip(&b).map(|(x, y)| x + t * (y - x)).collect() };
            robot.frames(&Frame::identity(), &at(c), &mut fc);
            for (s, shape) in robot.shapes.iter().enumerate() {
                let ([p0, p1], radius) = shape.core;
                let u: f64 = rng.random_range(0.0..=1.0);
                let dir = nalgebra::Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
                .normalize();
                let local = p0 + (p1 - p0) * u + dir * radius * rng.random_range(0.0..=1.0);
                let here = fc[shape.frame].apply(&local);
                for i in 0..=200 {
                    let t = c - h + 2.0 * h * i as f64 / 200.0;
                    robot.frames(&Frame::identity(), &at(t), &mut ft);
                    let moved = (ft[shape.frame].apply(&local) - here).norm();
                    assert!(
                        moved <= sweeps[s] + 1e-12,
                        "shape {s}: moved {moved} > sweep {}",
                        sweeps[s]
                    );
                    worst = worst.max(moved / sweeps[s].max(1e-300));
                }
            }
        }
        // The bound is not vacuous: some points come close to it.
        assert!(
            worst > 0.5,
            "the tightest case used only {worst} of the sweep"
        );
    }

    #[test]
    fn speed_sweeps_bound_every_point_of_every_shape() {
        let panda = crate::scene::lone_panda();
        speed_sweeps_hold(&panda.world.robots[0], 5);
        // A prismatic torso and a revolute arm.
        let movo = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/movo.urdf");
        let robot = Robot::from_urdf_file(
            "m",
            std::path::Path::new(movo),
            "base_link",
            "right_ee_link",
        )
        .unwrap();
        assert!(robot.dof() == 8, "{} joints", robot.dof());
        speed_sweeps_hold(&robot, 6);
    }

    #[test]
    fn every_state_of_an_edge_is_visited_once() {
        for steps in 1..70 {
            let mut seen = vec![0; steps + 1];
            assert_eq!(
                first_bad(steps, LastValid::NotWanted, |i| {
                    seen[i] += 1;
                    false
                }),
                None
            );
            assert!(seen[1..].iter().all(|&n| n == 1), "{steps}: {seen:?}");
        }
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
