//! Several robots posed together: joint validity and whole-edge checks over the composite
//! configuration of a group of robots, and single-robot checks with some robots left out.
//!
//! [`Scene::is_valid`] poses one robot and sees every other robot at its current
//! configuration. The centralised multi-arm planner needs the opposite: several robots posed
//! at once, at configurations that are not their current ones, checked against each other and
//! against everything else ([`Scene::is_valid_together`], [`Scene::check_motion_together`]).
//! The prioritised planner asks "would the mover be free if arm k were not there"
//! ([`Scene::is_valid_ignoring`]). Both go through one collision pass here, which follows the
//! rules of [`Scene::is_valid`] exactly (joint limits, self-collision without margin, held
//! objects, the allowed-collision matrix, the safety margin against everything else); a unit
//! test checks it against [`Scene::is_valid`] on random states.
use nalgebra::Isometry3;
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::shape::Shape;

use super::error::{SceneError, check_joint_vector};
use super::placed::Placed;
use super::query::Inflation;
use super::query::pair_collides;
use super::robot::Posed;
use super::{Key, Scene, check_resolution, walk_edge};
use crate::JointBounds;
use crate::{LastValid, MotionCheck};

/// One posed body of a moving robot (a link shape or a held object).
struct Posee<'a> {
    key: Key,
    shape: &'a dyn Shape,
    placed: Placed,
    /// The world AABB, grown by `eps`.
    aabb: Aabb,
    /// How far the body may sweep around this pose (a certified edge check; else 0).
    eps: f64,
}

impl Posee<'_> {
    fn hits(&self, scene: &Scene, other: &Posee<'_>, margin: f64) -> bool {
        self.aabb.loosened(margin).intersects(&other.aabb)
            && !scene.allowed(self.key, other.key)
            && pair_collides(
                (self.shape, &self.placed, &self.aabb),
                (other.shape, &other.placed, &other.aabb),
                margin + self.eps + other.eps,
            )
    }
}

impl Scene {
    /// Whether the robots `robots[i]` at `qs[i]` are valid together: each within its joint
    /// limits and free of self-collision, of obstacles, objects and the robots not in the group
    /// (at their current configurations), and of each other — the rules of
    /// [`Scene::is_valid`], with every robot of the group posed at once. A robot may appear
    /// only once.
    pub fn is_valid_together(&self, robots: &[&str], qs: &[&[f64]]) -> Result<bool, SceneError> {
        let idx = self.group_indices(robots)?;
        if qs.len() != robots.len() {
            return Err(SceneError::InvalidArgument(format!(
                "{} robots but {} joint vectors",
                robots.len(),
                qs.len()
            )));
        }
        for ((r, q), id) in idx.iter().zip(qs).zip(robots) {
            check_joint_vector(id, "q", q, self.world.robots[*r].dof())?;
        }
        let moving: Vec<(usize, &[f64])> = idx.iter().copied().zip(qs.iter().copied()).collect();
        Ok(self.group_valid(&moving, &[]))
    }

    /// Whether robot `robot` at `q` would be valid if the robots `ignored` were not in the
    /// scene (they and the objects they hold are left out; everything else as in
    /// [`Scene::is_valid`]).
    pub fn is_valid_ignoring(
        &self,
        robot: &str,
        q: &[f64],
        ignored: &[&str],
    ) -> Result<bool, SceneError> {
        let r = self.robot_index(robot)?;
        check_joint_vector(robot, "q", q, self.world.robots[r].dof())?;
        let ignored = ignored
            .iter()
            .map(|id| self.robot_index(id))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(self.group_valid(&[(r, q)], &ignored))
    }

    /// The indices of `robots`, once the composite edge `a -> b` has their joint count and is
    /// finite.
    fn edge_group(&self, robots: &[&str], a: &[f64], b: &[f64]) -> Result<Vec<usize>, SceneError> {
        let idx = self.group_indices(robots)?;
        let dim: usize = idx.iter().map(|&r| self.world.robots[r].dof()).sum();
        check_joint_vector(&robots.join("+"), "a", a, dim)?;
        check_joint_vector(&robots.join("+"), "b", b, dim)?;
        Ok(idx)
    }

    /// Checks the straight edge `a -> b` in the composite space of `robots` (their joint
    /// vectors concatenated in this order), all of them moving at once: cut into steps so that
    /// no joint moves more than `resolution_rad` per step, each state checked with
    /// [`Scene::is_valid_together`] (`a` itself taken as valid; end state first, then coarse
    /// to fine: the walk of [`Scene::check_motion`]).
    pub fn check_motion_together(
        &self,
        robots: &[&str],
        a: &[f64],
        b: &[f64],
        resolution_rad: f64,
    ) -> Result<MotionCheck, SceneError> {
        let idx = self.edge_group(robots, a, b)?;
        check_resolution(resolution_rad)?;
        Ok(walk_edge(a, b, resolution_rad, LastValid::Wanted, |q| {
            self.group_valid_flat(&idx, q)
        }))
    }

    /// Proves the straight edge `a -> b` in the composite space of `robots` collision-free,
    /// all of them moving at once, or rejects it: [`Scene::check_motion_certified`] for a
    /// group. Each stretch's middle is checked with every robot of the group grown by what its
    /// shapes sweep over the stretch (pairs of two moving robots by the sum of both sweeps), a
    /// stretch that fails halved up to 10 times.
    pub fn check_motion_together_certified(
        &self,
        robots: &[&str],
        a: &[f64],
        b: &[f64],
        tolerance: f64,
    ) -> Result<MotionCheck, SceneError> {
        let idx = self.edge_group(robots, a, b)?;
        super::edge::check_tolerance(tolerance)?;
        Ok(self.group_certified_flat(&idx, a, b, tolerance))
    }

    /// [`Scene::check_motion_together_certified`] by robot index (inputs checked).
    pub(crate) fn group_certified_flat(
        &self,
        idx: &[usize],
        a: &[f64],
        b: &[f64],
        tolerance: f64,
    ) -> MotionCheck {
        // Per robot: its slice of the composite vectors, joint changes and whole-edge sweeps.
        let mut parts = Vec::with_capacity(idx.len());
        let mut at = 0;
        for &r in idx {
            let robot = &self.world.robots[r];
            let n = robot.dof();
            let (ra, rb) = (&a[at..at + n], &b[at..at + n]);
            if !robot.within_limits(ra) || !robot.within_limits(rb) {
                return MotionCheck::Invalid { last_valid: 0.0 };
            }
            let delta: Vec<f64> = ra.iter().zip(rb).map(|(x, y)| (y - x).abs()).collect();
            let whole: Vec<f64> = robot
                .shape_reach
                .iter()
                .map(|reach| reach.iter().zip(&delta).map(|(r, d)| r * d).sum())
                .collect();
            parts.push((r, at, delta, whole));
            at += n;
        }
        let worst = parts
            .iter()
            .flat_map(|p| p.3.iter().copied())
            .fold(0.0_f64, f64::max);
        let steps = ((worst / (2.0 * tolerance)).ceil() as usize).clamp(1, 1 << 24);
        let mut inflations: Vec<Inflation> = parts
            .iter()
            .map(|(r, _, delta, whole)| Inflation {
                shapes: vec![0.0; whole.len()],
                links: vec![0.0; self.world.robots[*r].links.len()],
                w: vec![0.0; delta.len()],
            })
            .collect();
        let mut q = vec![0.0; a.len()];
        let mut free = |t0: f64, t1: f64| {
            let half = 0.5 * (t1 - t0);
            for ((r, _, delta, whole), f) in parts.iter().zip(&mut inflations) {
                for (e, w) in f.shapes.iter_mut().zip(whole) {
                    *e = w * half;
                }
                f.links.fill(0.0);
                for (s, e) in self.world.robots[*r].shapes.iter().zip(&f.shapes) {
                    f.links[s.link] = f.links[s.link].max(*e);
                }
                for (w, d) in f.w.iter_mut().zip(delta) {
                    *w = d * half;
                }
            }
            let t = 0.5 * (t0 + t1);
            for ((v, x), y) in q.iter_mut().zip(a).zip(b) {
                *v = x + t * (y - x);
            }
            let moving: Vec<(usize, &[f64])> = parts
                .iter()
                .map(|(r, at, delta, _)| (*r, &q[*at..*at + delta.len()]))
                .collect();
            self.group_valid_inflated(&moving, &[], Some(&inflations))
        };
        let mut stack: Vec<(f64, f64, u32)> = (0..steps)
            .rev()
            .map(|i| (i as f64 / steps as f64, (i + 1) as f64 / steps as f64, 0))
            .collect();
        while let Some((t0, t1, level)) = stack.pop() {
            if free(t0, t1) {
                continue;
            }
            if level == super::edge::REFINE_LEVELS {
                return MotionCheck::Invalid { last_valid: t0 };
            }
            let mid = 0.5 * (t0 + t1);
            stack.push((mid, t1, level + 1));
            stack.push((t0, mid, level + 1));
        }
        MotionCheck::Valid
    }

    /// The composite joint bounds of `robots`: their [`World::joint_bounds`](super::World::joint_bounds) concatenated.
    pub fn joint_bounds_together(&self, robots: &[&str]) -> Result<JointBounds, SceneError> {
        let idx = self.group_indices(robots)?;
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        for r in idx {
            for &(l, h) in &self.world.robots[r].bounds {
                lo.push(l);
                hi.push(h);
            }
        }
        Ok(JointBounds::new(lo, hi)?)
    }

    /// Indices of distinct robots.
    pub(crate) fn group_indices(&self, robots: &[&str]) -> Result<Vec<usize>, SceneError> {
        if robots.is_empty() {
            return Err(SceneError::InvalidArgument(
                "an empty group of robots".into(),
            ));
        }
        let idx = robots
            .iter()
            .map(|id| self.robot_index(id))
            .collect::<Result<Vec<_>, _>>()?;
        for (i, r) in idx.iter().enumerate() {
            if idx[..i].contains(r) {
                return Err(SceneError::InvalidArgument(format!(
                    "robot '{}' appears twice in the group",
                    robots[i]
                )));
            }
        }
        Ok(idx)
    }

    /// The robot's number of joints.
    pub(crate) fn dof_index(&self, r: usize) -> usize {
        self.world.robots[r].dof()
    }

    /// The robot's planner bounds (lower, upper) per joint.
    pub(crate) fn bounds_index(&self, r: usize) -> &[(f64, f64)] {
        &self.world.robots[r].bounds
    }

    /// The robot's current configuration.
    pub(crate) fn configuration_index(&self, r: usize) -> &[f64] {
        &self.state.q[r]
    }

    /// The number of robots.
    pub(crate) fn robot_count(&self) -> usize {
        self.world.robots.len()
    }

    /// The robot's base pose.
    pub(crate) fn base_pose_index(&self, r: usize) -> Isometry3<f64> {
        self.state.bases[r]
    }

    /// The robot's id.
    pub(crate) fn robot_id(&self, r: usize) -> &str {
        &self.world.robots[r].id
    }

    /// [`Scene::group_valid`] with the group's joint vectors concatenated in `q`.
    pub(crate) fn group_valid_flat(&self, robots: &[usize], q: &[f64]) -> bool {
        self.group_valid_flat_ignoring(robots, &[], q)
    }

    /// [`Scene::group_valid_flat`] with the robots `ignored` left out.
    pub(crate) fn group_valid_flat_ignoring(
        &self,
        robots: &[usize],
        ignored: &[usize],
        q: &[f64],
    ) -> bool {
        if let &[r] = robots {
            return self.group_valid(&[(r, q)], ignored);
        }
        let mut moving = Vec::with_capacity(robots.len());
        let mut at = 0;
        for &r in robots {
            let n = self.world.robots[r].dof();
            moving.push((r, &q[at..at + n]));
            at += n;
        }
        self.group_valid(&moving, ignored)
    }

    /// Robot `r`'s bodies (link shapes, then held objects) posed at `q`, grown by their sweep
    /// bounds under `inflation`; `posed` keeps the link frames and boxes.
    fn posed_bodies(
        &self,
        r: usize,
        q: &[f64],
        posed: &mut Posed,
        inflation: Option<&Inflation>,
    ) -> Vec<Posee<'_>> {
        let rb = &self.world.robots[r];
        rb.pose(&self.bases[r], q, posed);
        let mut v: Vec<Posee<'_>> = rb
            .shapes
            .iter()
            .zip(&posed.shapes)
            .enumerate()
            .map(|(i, (s, (placed, aabb)))| {
                let eps = inflation.map_or(0.0, |f| f.shapes[i]);
                Posee {
                    key: Key::Link(r as u32, s.link as u32),
                    shape: s.shape.as_ref(),
                    placed: *placed,
                    aabb: aabb.loosened(eps),
                    eps,
                }
            })
            .collect();
        for (o, obj) in self.objects.iter().enumerate() {
            if obj.attached.as_ref().is_some_and(|a| a.robot == r) {
                let (iso, eps) = self.held_pose(r, o, posed, inflation);
                v.push(Posee {
                    key: Key::Object(o as u32),
                    shape: obj.shape.as_ref(),
                    placed: Placed::new(obj.shape.as_ref(), &iso),
                    aabb: obj.shape.compute_aabb(&iso).loosened(eps),
                    eps,
                });
            }
        }
        v
    }

    /// Whether robot `r` moving along the straight edges of `path` (states `path[i]`, checked
    /// at `resolution`) stays clear of robot `k` standing at `qk` — only the pairs between the
    /// two robots (and what they hold), with the safety margin; each robot's own validity is
    /// the caller's business.
    pub(crate) fn path_clear_of_robot(
        &self,
        r: usize,
        path: &crate::Path,
        k: usize,
        qk: &[f64],
        resolution: f64,
    ) -> bool {
        let margin = self.world.margin;
        let mut posed = Posed::default();
        let other = self.posed_bodies(k, qk, &mut posed, None);
        let mut bound = Aabb::new_invalid();
        for b in &other {
            bound.merge(&b.aabb);
        }
        let bound = bound.loosened(margin);
        let mut mine = Posed::default();
        let mut clear = |q: &[f64]| {
            let v = self.posed_bodies(r, q, &mut mine, None);
            v.iter().all(|a| {
                !a.aabb.intersects(&bound) || !other.iter().any(|b| a.hits(self, b, margin))
            })
        };
        clear(path.state(0))
            && path.states().zip(path.states().skip(1)).all(|(a, b)| {
                walk_edge(a, b, resolution, LastValid::Wanted, &mut clear) == MotionCheck::Valid
            })
    }

    /// The collision pass: robots `moving` posed at their joint vectors (lengths checked by the
    /// caller), the robots in `ignored` left out, every other robot at its current
    /// configuration.
    pub(crate) fn group_valid(&self, moving: &[(usize, &[f64])], ignored: &[usize]) -> bool {
        self.group_valid_inflated(moving, ignored, None)
    }

    /// [`Scene::group_valid`] with each moving robot's bodies grown by their sweep bounds
    /// (`inflations[i]` for `moving[i]`): one stretch of a certified composite edge.
    pub(crate) fn group_valid_inflated(
        &self,
        moving: &[(usize, &[f64])],
        ignored: &[usize],
        inflations: Option<&[Inflation]>,
    ) -> bool {
        if moving
            .iter()
            .any(|&(r, q)| !self.world.robots[r].within_limits(q))
        {
            return false;
        }
        let margin = self.world.margin;
        let mut bodies: Vec<Vec<Posee<'_>>> = Vec::with_capacity(moving.len());
        let mut boxes: Vec<Aabb> = Vec::with_capacity(moving.len());
        let mut posed = Posed::default();
        for (m, &(r, q)) in moving.iter().enumerate() {
            let rb = &self.world.robots[r];
            let inflation = inflations.map(|f| &f[m]);
            let v = self.posed_bodies(r, q, &mut posed, inflation);
            let link_eps = |l: u32| inflation.map_or(0.0, |f| f.links[l as usize]);
            // Self-collision: the precomputed pairs (already filtered by the matrix), link
            // boxes first; then held objects against the robot and each other.
            for pair in &self.world.self_pairs[r] {
                if !posed.links[pair.a as usize]
                    .loosened(link_eps(pair.a) + link_eps(pair.b))
                    .intersects(&posed.links[pair.b as usize])
                {
                    continue;
                }
                for &(i, j) in &pair.shapes {
                    let (a, b) = (&v[i as usize], &v[j as usize]);
                    if pair_collides(
                        (a.shape, &a.placed, &a.aabb),
                        (b.shape, &b.placed, &b.aabb),
                        a.eps + b.eps,
                    ) {
                        return false;
                    }
                }
            }
            for i in rb.shapes.len()..v.len() {
                for j in 0..i {
                    if v[i].hits(self, &v[j], 0.0) {
                        return false;
                    }
                }
            }
            let mut all = Aabb::new_invalid();
            for b in &v {
                all.merge(&b.aabb);
            }
            boxes.push(all);
            bodies.push(v);
        }

        // Everything that stands still: free objects, robots outside the group and what they
        // hold; static obstacles through the BVH.
        let in_group = |r: usize| moving.iter().any(|m| m.0 == r) || ignored.contains(&r);
        // Grouped (the objects; each standing robot), each group behind its bounding box.
        let mut around: Vec<(Aabb, Vec<Posee<'_>>)> = Vec::new();
        let objects: Vec<Posee<'_>> = self
            .objects
            .iter()
            .enumerate()
            .filter(|(_, obj)| !obj.attached.as_ref().is_some_and(|a| in_group(a.robot)))
            .map(|(o, obj)| Posee {
                key: Key::Object(o as u32),
                shape: obj.shape.as_ref(),
                placed: obj.world.0,
                aabb: obj.world.1,
                eps: 0.0,
            })
            .collect();
        around.push((Aabb::new_invalid(), objects));
        for (k, other) in self.world.robots.iter().enumerate() {
            if in_group(k) {
                continue;
            }
            around.push((
                Aabb::new_invalid(),
                other
                    .shapes
                    .iter()
                    .zip(&self.posed[k].shapes)
                    .map(|(s, (placed, aabb))| Posee {
                        key: Key::Link(k as u32, s.link as u32),
                        shape: s.shape.as_ref(),
                        placed: *placed,
                        aabb: *aabb,
                        eps: 0.0,
                    })
                    .collect(),
            ));
        }
        for (bound, members) in &mut around {
            for m in members.iter() {
                bound.merge(&m.aabb);
            }
        }
        for (v, vbox) in bodies.iter().zip(&boxes) {
            let vbox = vbox.loosened(margin);
            for a in v {
                let grown = a.aabb.loosened(margin);
                for (bound, members) in &around {
                    if vbox.intersects(bound)
                        && grown.intersects(bound)
                        && members.iter().any(|b| a.hits(self, b, margin))
                    {
                        return false;
                    }
                }
                let region = a.aabb.loosened(margin);
                for o in self.world.bvh.intersect_aabb(&region) {
                    let ob = &self.world.obstacles[o as usize];
                    let b = Posee {
                        key: Key::Obstacle(o),
                        shape: ob.shape.as_ref(),
                        placed: ob.placed,
                        aabb: ob.aabb,
                        eps: 0.0,
                    };
                    if a.hits(self, &b, margin) {
                        return false;
                    }
                }
            }
        }
        // The group's robots against each other.
        for i in 0..bodies.len() {
            for j in i + 1..bodies.len() {
                if !boxes[i].loosened(margin).intersects(&boxes[j]) {
                    continue;
                }
                for a in &bodies[i] {
                    if !a.aabb.loosened(margin).intersects(&boxes[j]) {
                        continue;
                    }
                    if bodies[j].iter().any(|b| a.hits(self, b, margin)) {
                        return false;
                    }
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Body, Geometry};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const PANDA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/robots/panda.urdf");

    fn two_pandas_world() -> crate::scene::World {
        let mut s = crate::scene::World::new();
        s.add_robot(
            "a",
            PANDA,
            "panda_link0",
            "panda_hand_tcp",
            Isometry3::translation(-0.5, 0.0, 0.0),
        )
        .unwrap();
        let facing = Isometry3::new(
            nalgebra::Vector3::new(0.5, 0.0, 0.0),
            nalgebra::Vector3::z() * std::f64::consts::PI,
        );
        s.add_robot("b", PANDA, "panda_link0", "panda_hand_tcp", facing)
            .unwrap();
        s.add_obstacle(
            "table",
            Geometry::cuboid(0.6, 1.0, 0.05),
            Isometry3::translation(0.0, 0.0, -0.025),
        )
        .unwrap();
        s.set_safety_margin(0.01).unwrap();
        s
    }

    fn two_pandas() -> Scene {
        two_pandas_world().into_scene()
    }

    /// [`two_pandas`] with a free ball over the table and a box held in b's hand.
    fn two_pandas_with_objects() -> Scene {
        let mut w = two_pandas_world();
        w.add_object(
            "ball",
            Geometry::Sphere { radius: 0.08 },
            Isometry3::translation(0.0, 0.25, 0.3),
        )
        .unwrap();
        let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let hand = w
            .clone()
            .into_scene()
            .link_pose("b", &ready, "panda_hand_tcp")
            .unwrap();
        w.add_object("held", Geometry::cuboid(0.04, 0.04, 0.12), hand)
            .unwrap();
        let mut s = w.into_scene();
        s.set_configuration("b", &ready).unwrap();
        s.attach_object("held", "b", "panda_hand").unwrap();
        s
    }

    fn random_q(s: &Scene, r: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
        s.world.robots[r]
            .bounds
            .iter()
            .map(|&(l, h)| rng.random_range(l..=h))
            .collect()
    }

    #[test]
    fn group_pass_of_one_robot_agrees_with_is_valid() {
        let mut s = two_pandas_with_objects();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut valid, mut invalid, mut objects) = (0, 0, 0);
        for i in 0..600 {
            if i % 50 == 0 {
                let qb = random_q(&s, 1, &mut rng);
                s.set_configuration("b", &qb).unwrap();
            }
            let q = random_q(&s, 0, &mut rng);
            let expected = s.is_valid("a", &q).unwrap();
            assert_eq!(s.group_valid(&[(0, &q)], &[]), expected, "q = {q:?}");
            if expected {
                valid += 1
            } else {
                invalid += 1
            }
            let pairs = s.colliding_pairs("a", &q).unwrap();
            objects += usize::from(pairs.iter().any(|(_, o)| matches!(o, Body::Object(_))));
        }
        // Both answers occur often enough for the comparison to mean something, and the
        // objects (free and held by b) are among what a collides with.
        assert!(
            valid > 50 && invalid > 50 && objects > 5,
            "{valid} valid, {invalid} invalid, {objects} touching an object"
        );
    }

    #[test]
    fn two_robots_together_equal_each_one_against_the_other_set_there() {
        let mut s = two_pandas_with_objects();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (mut yes, mut no) = (0, 0);
        for _ in 0..400 {
            let qa = random_q(&s, 0, &mut rng);
            let qb = random_q(&s, 1, &mut rng);
            let together = s.is_valid_together(&["a", "b"], &[&qa, &qb]).unwrap();
            s.set_configuration("b", &qb).unwrap();
            s.set_configuration("a", &qa).unwrap();
            let each = s.is_valid("a", &qa).unwrap() && s.is_valid("b", &qb).unwrap();
            assert_eq!(together, each, "qa = {qa:?}, qb = {qb:?}");
            if together { yes += 1 } else { no += 1 }
        }
        assert!(yes > 30 && no > 30, "{yes} valid, {no} invalid");
    }

    #[test]
    fn ignoring_the_other_robot_frees_a_state_that_only_it_blocks() {
        let mut s = two_pandas();
        // Arm b reaching towards a's side; find a state of a that collides with b only.
        let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let reach = [0.0, 0.9, 0.0, -0.9, 0.0, 1.8, 0.785];
        s.set_configuration("b", &reach).unwrap();
        s.set_configuration("a", &ready).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let blocked = (0..5000)
            .map(|_| random_q(&s, 0, &mut rng))
            .find(|q| !s.is_valid("a", q).unwrap() && s.is_valid_ignoring("a", q, &["b"]).unwrap())
            .expect("a state of a blocked by b alone");
        let pairs = s.colliding_pairs("a", &blocked).unwrap();
        assert!(
            pairs
                .iter()
                .all(|(_, o)| matches!(o, crate::scene::Body::Link { robot, .. } if robot == "b")),
            "{pairs:?}"
        );
    }

    #[test]
    fn a_certified_composite_edge_is_free_at_every_state_along_it() {
        use rand::{Rng, SeedableRng};
        let s = two_pandas();
        let idx = s.group_indices(&["a", "b"]).unwrap();
        let (lo, hi) = (
            s.joint_bounds_together(&["a", "b"])
                .unwrap()
                .lower()
                .to_vec(),
            s.joint_bounds_together(&["a", "b"])
                .unwrap()
                .upper()
                .to_vec(),
        );
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let (mut accepted, mut rejected) = (0, 0);
        while accepted + rejected < 60 {
            let a: Vec<f64> = lo
                .iter()
                .zip(&hi)
                .map(|(l, h)| rng.random_range(*l..=*h))
                .collect();
            if !s.group_valid_flat(&idx, &a) {
                continue;
            }
            let b: Vec<f64> = a
                .iter()
                .zip(lo.iter().zip(&hi))
                .map(|(x, (l, h))| x + 0.9 * (rng.random_range(*l..=*h) - x))
                .collect();
            match s
                .check_motion_together_certified(&["a", "b"], &a, &b, 0.02)
                .unwrap()
            {
                MotionCheck::Valid => {
                    accepted += 1;
                    // Sound: every state along the edge is free (checked at 0.002 rad).
                    assert_eq!(
                        s.check_motion_together(&["a", "b"], &a, &b, 0.002).unwrap(),
                        MotionCheck::Valid
                    );
                }
                MotionCheck::Invalid { .. } => rejected += 1,
            }
        }
        assert!(
            accepted > 10 && rejected > 10,
            "{accepted} accepted, {rejected} rejected"
        );
        // The two arms stretched to the table centre at once collide on the way.
        let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let reach = [0.0, 1.0, 0.0, -0.8, 0.0, 1.8, 0.785];
        let a: Vec<f64> = ready.iter().chain(&ready).copied().collect();
        let b: Vec<f64> = reach.iter().chain(&reach).copied().collect();
        assert!(matches!(
            s.check_motion_together_certified(&["a", "b"], &a, &b, 0.02)
                .unwrap(),
            MotionCheck::Invalid { .. }
        ));
        assert!(
            s.check_motion_together_certified(&["a", "b"], &a, &b, -1.0)
                .is_err()
        );
    }

    #[test]
    fn composite_edge_check_finds_the_crossing() {
        let s = two_pandas();
        let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let reach = [0.0, 1.0, 0.0, -0.8, 0.0, 1.8, 0.785];
        let a: Vec<f64> = ready.iter().chain(&ready).copied().collect();
        let b: Vec<f64> = reach.iter().chain(&reach).copied().collect();
        assert!(s.is_valid_together(&["a", "b"], &[&ready, &ready]).unwrap());
        // Each arm alone may stretch to the table centre, both at once collide.
        assert!(s.is_valid_ignoring("a", &reach, &["b"]).unwrap());
        assert!(s.is_valid_ignoring("b", &reach, &["a"]).unwrap());
        assert!(!s.is_valid_together(&["a", "b"], &[&reach, &reach]).unwrap());
        assert!(matches!(
            s.check_motion_together(&["a", "b"], &a, &b, 0.02).unwrap(),
            MotionCheck::Invalid { .. }
        ));
        assert_eq!(
            s.check_motion_together(&["a", "b"], &a, &a, 0.02).unwrap(),
            MotionCheck::Valid
        );
        assert!(s.is_valid_together(&["a", "a"], &[&ready, &ready]).is_err());
    }

    #[test]
    fn a_path_is_clear_of_a_robot_turned_away_and_not_of_one_reaching_into_it() {
        let s = two_pandas();
        let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let reach = [0.0, 1.0, 0.0, -0.8, 0.0, 1.8, 0.785];
        let forward = [0.0, 0.4, 0.0, -1.8, 0.0, 2.2, 0.785];
        let away = [2.8, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let path =
            crate::Path::from_flat(7, ready.iter().chain(&forward).copied().collect()).unwrap();
        assert!(!s.path_clear_of_robot(0, &path, 1, &reach, 0.02));
        assert!(s.path_clear_of_robot(0, &path, 1, &away, 0.02));
        // The answer agrees with posing both robots together along the path.
        let mut compared = 0;
        for b in [reach, away, ready] {
            let together = (0..=100).all(|i| {
                let t = i as f64 / 100.0;
                let q: Vec<f64> = ready
                    .iter()
                    .zip(&forward)
                    .map(|(x, y)| x + t * (y - x))
                    .collect();
                s.is_valid_together(&["a", "b"], &[&q, &b]).unwrap()
            });
            let each_alone = s.is_valid_ignoring("b", &b, &["a"]).unwrap()
                && (0..=100).all(|i| {
                    let t = i as f64 / 100.0;
                    let q: Vec<f64> = ready
                        .iter()
                        .zip(&forward)
                        .map(|(x, y)| x + t * (y - x))
                        .collect();
                    s.is_valid_ignoring("a", &q, &["b"]).unwrap()
                });
            if each_alone {
                assert_eq!(
                    s.path_clear_of_robot(0, &path, 1, &b, 0.01),
                    together,
                    "{b:?}"
                );
                compared += 1;
            }
        }
        assert!(compared >= 2, "{compared}");
    }
}
