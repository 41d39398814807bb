//! Joint-state queries: validity, colliding pairs, distance to the nearest body.
use std::cell::RefCell;

use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::shape::Shape;

use super::placed::{Placed, distance, within};

use super::error::check_joint_vector;
use super::robot::Posed;
use super::{Body, Key, Scene, ordered};

/// Up to this many static obstacles, a linear scan of their AABBs beats the BVH's traversal.
const LINEAR_SCAN_OBSTACLES: usize = 32;

thread_local! {
    static PASSES: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// The number of single-robot collision passes (one per state checked, plain or inflated,
/// whole or — in a certified check's refinement — of a few pairs) this thread has run: a deterministic measure of a planner's collision-checking work, for
/// benchmarks (the same seed gives the same count).
pub fn collision_checks_on_this_thread() -> u64 {
    PASSES.with(|c| c.get())
}

/// Counts one collision pass ([`collision_checks_on_this_thread`]).
pub(super) fn count_pass() {
    PASSES.with(|c| c.set(c.get() + 1));
}

/// Runs `f` with this thread's posing buffer (a fresh one if it is in use: a re-entrant call).
pub(super) fn with_posed<R>(f: impl FnOnce(&mut Posed) -> R) -> R {
    thread_local! {
        static POSED: RefCell<Posed> = RefCell::new(Posed::default());
    }
    POSED.with(|cell| match cell.try_borrow_mut() {
        Ok(mut p) => f(&mut p),
        Err(_) => f(&mut Posed::default()),
    })
}

/// The nearest pair of bodies found by [`Scene::distance`].
#[derive(Debug, Clone, PartialEq)]
pub struct Proximity {
    /// Distance between the two bodies (metres); 0 when they touch or overlap. The safety
    /// margin is not subtracted.
    pub distance: f64,
    /// The querying robot's body (a link or an object it holds).
    pub body: Body,
    /// The other body.
    pub other: Body,
}

/// One posed shape.
struct Inst<'a> {
    key: Key,
    shape: &'a dyn Shape,
    placed: Placed,
    aabb: Aabb,
    /// How far the shape may sweep around this pose (certified edge checks; else 0): it
    /// collides with anything closer than that.
    eps: f64,
}

/// The sweep bounds of one certified edge check ([`Scene::check_motion_certified`]): each
/// sample state stands for a stretch of the edge around it, over which every point of a
/// shape moves less than its bound.
#[derive(Debug, Default)]
pub(crate) struct Inflation {
    /// Per robot shape.
    pub(crate) shapes: Vec<f64>,
    /// Per link: the largest bound of its shapes.
    pub(crate) links: Vec<f64>,
    /// Per joint: the largest change of the joint over the stretch, either side.
    pub(crate) w: Vec<f64>,
}

/// How thorough a collision pass is.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Pass {
    /// Stop at the first colliding pair.
    First,
    /// Collect every colliding pair.
    All,
    /// Stop at the first pair, testing every pair in the narrow phase (no AABB test, no BVH).
    Exhaustive,
}

/// The robot's moving bodies (its shapes and the objects it holds) at a configuration, and the
/// rest of the scene around it.
struct Posing<'a> {
    moving: Vec<Inst<'a>>,
    around: Vec<Inst<'a>>,
}

impl Scene {
    fn posing<'a>(&'a self, r: usize, posed: &Posed) -> Posing<'a> {
        let robot = &self.world.robots[r];
        let ru = r as u32;
        let mut moving: Vec<Inst<'a>> = robot
            .shapes
            .iter()
            .zip(&posed.shapes)
            .map(|(s, (placed, aabb))| Inst {
                key: Key::Link(ru, s.link as u32),
                shape: s.shape.as_ref(),
                placed: *placed,
                aabb: *aabb,
                eps: 0.0,
            })
            .collect();
        let mut around = Vec::new();
        for (o, obj) in self.objects.iter().enumerate() {
            let key = Key::Object(o as u32);
            match &obj.attached {
                Some(a) if a.robot == r => {
                    let iso = robot.link_pose(&posed.frames, a.link) * a.grasp * obj.inner;
                    moving.push(Inst {
                        key,
                        shape: obj.shape.as_ref(),
                        placed: Placed::new(obj.shape.as_ref(), &iso),
                        aabb: obj.shape.compute_aabb(&iso),
                        eps: 0.0,
                    });
                }
                _ => around.push(Inst {
                    key,
                    shape: obj.shape.as_ref(),
                    placed: obj.world.0,
                    aabb: obj.world.1,
                    eps: 0.0,
                }),
            }
        }
        for (k, other) in self.world.robots.iter().enumerate() {
            if k == r {
                continue;
            }
            around.extend(other.shapes.iter().zip(&self.posed[k].shapes).map(
                |(s, (placed, aabb))| Inst {
                    key: Key::Link(k as u32, s.link as u32),
                    shape: s.shape.as_ref(),
                    placed: *placed,
                    aabb: *aabb,
                    eps: 0.0,
                },
            ));
        }
        Posing { moving, around }
    }

    /// Whether the pair `a`, `b` is excluded from checking: the same body, an ACM entry, or an
    /// attached object and a link it may touch.
    pub(crate) fn allowed(&self, a: Key, b: Key) -> bool {
        if a == b {
            return true;
        }
        let touching = |o: Key, l: Key| match (o, l) {
            (Key::Object(o), Key::Link(r, l)) => self.objects[o as usize]
                .attached
                .as_ref()
                .is_some_and(|at| at.robot == r as usize && at.touch.contains(&(l as usize))),
            _ => false,
        };
        touching(a, b) || touching(b, a) || self.world.acm.contains(&ordered(a, b))
    }

    /// Runs a collision pass; returns whether anything collides, pushing pairs to `out`.
    /// The robot is posed into a per-thread buffer, so a check allocates nothing.
    fn collide(&self, r: usize, q: &[f64], pass: Pass, out: &mut Vec<(Key, Key)>) -> bool {
        self.collide_inflated(r, q, pass, None, out)
    }

    /// [`Scene::collide`] with every shape of the robot (and what it holds) grown by its
    /// sweep bound: the check of one sample of a certified edge.
    pub(crate) fn collide_inflated(
        &self,
        r: usize,
        q: &[f64],
        pass: Pass,
        inflation: Option<&Inflation>,
        out: &mut Vec<(Key, Key)>,
    ) -> bool {
        count_pass();
        with_posed(|posed| {
            if pass == Pass::Exhaustive {
                self.world.robots[r].pose(&self.bases[r], q, posed);
                self.collide_reference(r, posed, out)
            } else {
                self.world.robots[r].pose_frames(&self.bases[r], q, posed);
                self.collide_posed(r, posed, pass, inflation, out)
            }
        })
    }

    /// Re-tests only `pairs` (pairs found by an inflated [`Pass::All`] check) with robot `r`
    /// posed in `posed` (frames done), its shapes grown by `inflation`: the refinement step of
    /// a certified edge check, where every other pair is already proven free over the whole
    /// stretch. Pushes the pairs that still collide to `out`; only the links in `pairs` are
    /// posed. Not counted as a pass here.
    pub(super) fn collide_pairs_posed(
        &self,
        r: usize,
        posed: &mut Posed,
        inflation: &Inflation,
        pairs: &[(Key, Key)],
        out: &mut Vec<(Key, Key)>,
    ) {
        let ru = r as u32;
        let mine = |k: Key| match k {
            Key::Link(rr, _) => rr == ru,
            Key::Object(o) => self.objects[o as usize]
                .attached
                .as_ref()
                .is_some_and(|a| a.robot == r),
            Key::Obstacle(_) => false,
        };
        let mut a_insts: Vec<Inst<'_>> = Vec::new();
        let mut b_insts: Vec<Inst<'_>> = Vec::new();
        for &(ka, kb) in pairs {
            self.insts_of(r, ka, posed, inflation, &mut a_insts);
            self.insts_of(r, kb, posed, inflation, &mut b_insts);
            // Within the robot (links and what it holds) no margin, as for self-collision.
            let m = if mine(ka) && mine(kb) {
                0.0
            } else {
                self.world.margin
            };
            let hit = a_insts.iter().any(|a| {
                b_insts.iter().any(|b| {
                    let m = m + a.eps + b.eps;
                    a.aabb.loosened(m).intersects(&b.aabb)
                        && within(a.shape, &a.placed, b.shape, &b.placed, m)
                })
            });
            if hit {
                out.push((ka, kb));
            }
        }
    }

    /// The posed shapes of body `k` (robot `r` posed in `posed`, frames done; its links are
    /// posed here as needed) into `out`, grown by `inflation` where they move with `r`.
    fn insts_of<'a>(
        &'a self,
        r: usize,
        k: Key,
        posed: &mut Posed,
        inflation: &Inflation,
        out: &mut Vec<Inst<'a>>,
    ) {
        out.clear();
        let robot = &self.world.robots[r];
        match k {
            Key::Link(rr, l) if rr as usize == r => {
                let Some(span) = robot
                    .link_spans
                    .iter()
                    .position(|(ll, _)| *ll == l as usize)
                else {
                    return;
                };
                robot.pose_span(span, posed);
                for i in robot.link_spans[span].1.clone() {
                    out.push(Inst {
                        key: k,
                        shape: robot.shapes[i].shape.as_ref(),
                        placed: posed.shapes[i].0,
                        aabb: posed.shapes[i].1,
                        eps: inflation.shapes[i],
                    });
                }
            }
            Key::Link(rr, l) => {
                let other = &self.world.robots[rr as usize];
                let other_posed = &self.posed[rr as usize];
                for (j, s) in other.shapes.iter().enumerate() {
                    if s.link == l as usize {
                        out.push(Inst {
                            key: k,
                            shape: s.shape.as_ref(),
                            placed: other_posed.shapes[j].0,
                            aabb: other_posed.shapes[j].1,
                            eps: 0.0,
                        });
                    }
                }
            }
            Key::Obstacle(o) => out.push(self.obstacle_inst(o as usize)),
            Key::Object(o) => {
                let obj = &self.objects[o as usize];
                match obj.attached.as_ref().filter(|a| a.robot == r) {
                    Some(_) => {
                        for k in 0..robot.link_spans.len() {
                            robot.pose_span(k, posed);
                        }
                        out.push(self.held_inst(r, o as usize, posed, Some(inflation)));
                    }
                    None => out.push(Inst {
                        key: k,
                        shape: obj.shape.as_ref(),
                        placed: obj.world.0,
                        aabb: obj.world.1,
                        eps: 0.0,
                    }),
                }
            }
        }
    }

    /// The world pose of object `o`, held by robot `r` (frames posed in `posed`), and how far
    /// it may sweep under `inflation` (0 without): the holding link's bound for a point as far
    /// from the link's frame as the object's bounding sphere reaches.
    pub(super) fn held_pose(
        &self,
        r: usize,
        o: usize,
        posed: &Posed,
        inflation: Option<&Inflation>,
    ) -> (nalgebra::Isometry3<f64>, f64) {
        let robot = &self.world.robots[r];
        let obj = &self.objects[o];
        let a = obj.attached.as_ref().expect("a held object");
        let iso = robot.link_pose(&posed.frames, a.link) * a.grasp * obj.inner;
        let eps = inflation.map_or(0.0, |f| {
            let local = robot.links[a.link].offset * a.grasp * obj.inner;
            let sphere = obj.shape.compute_local_bounding_sphere();
            let extent = (local * sphere.center).coords.norm() + sphere.radius;
            robot.sweep(robot.links[a.link].frame, extent, &f.w)
        });
        (iso, eps)
    }

    /// Object `o`, held by robot `r` (posed in `posed`), with its sweep bound under
    /// `inflation`.
    fn held_inst(
        &self,
        r: usize,
        o: usize,
        posed: &Posed,
        inflation: Option<&Inflation>,
    ) -> Inst<'_> {
        let obj = &self.objects[o];
        let (iso, eps) = self.held_pose(r, o, posed, inflation);
        Inst {
            key: Key::Object(o as u32),
            shape: obj.shape.as_ref(),
            placed: Placed::new(obj.shape.as_ref(), &iso),
            aabb: obj.shape.compute_aabb(&iso),
            eps,
        }
    }

    /// The collision pass with broad phases, cheapest and likeliest tests first: each link's
    /// AABB against the obstacles (a linear scan of their AABBs for small scenes, the BVH for
    /// large ones) and then its shapes, from the tip down — distal links sweep the most space
    /// and collide most often, and each link's shapes are posed only when the pass reaches
    /// it; the other robots link AABB by link AABB; free objects; self-collision by link
    /// pairs; held objects last. `posed` holds the frames ([`Robot::pose_frames`]).
    pub(super) fn collide_posed(
        &self,
        r: usize,
        posed: &mut Posed,
        pass: Pass,
        inflation: Option<&Inflation>,
        out: &mut Vec<(Key, Key)>,
    ) -> bool {
        let world = &*self.world;
        let robot = &world.robots[r];
        let ru = r as u32;
        let margin = world.margin;
        let mut hit = false;
        let inst_in = |posed: &Posed, i: usize| Inst {
            key: Key::Link(ru, robot.shapes[i].link as u32),
            shape: robot.shapes[i].shape.as_ref(),
            placed: posed.shapes[i].0,
            aabb: posed.shapes[i].1,
            eps: inflation.map_or(0.0, |f| f.shapes[i]),
        };
        let link_eps = |l: usize| inflation.map_or(0.0, |f| f.links[l]);
        let mut test = |a: &Inst<'_>, b: &Inst<'_>, m: f64, out: &mut Vec<(Key, Key)>| -> bool {
            let m = m + a.eps + b.eps;
            if !a.aabb.loosened(m).intersects(&b.aabb)
                || self.allowed(a.key, b.key)
                || !within(a.shape, &a.placed, b.shape, &b.placed, m)
            {
                return false;
            }
            hit = true;
            out.push(ordered(a.key, b.key));
            pass != Pass::All
        };
        // Static obstacles whose AABB meets `region`, without allocating.
        let linear = world.obstacles.len() <= LINEAR_SCAN_OBSTACLES;
        let near_obstacles = |region: &Aabb, f: &mut dyn FnMut(usize) -> bool| -> bool {
            if linear {
                for (o, ob) in world.obstacles.iter().enumerate() {
                    if region.intersects(&ob.aabb) && f(o) {
                        return true;
                    }
                }
            } else {
                for o in world.bvh.intersect_aabb(region) {
                    if f(o as usize) {
                        return true;
                    }
                }
            }
            false
        };
        // 1. Obstacles, link by link from the tip, posing each link's shapes on the way.
        for k in (0..robot.link_spans.len()).rev() {
            robot.pose_span(k, posed);
            let (link, span) = &robot.link_spans[k];
            let region = posed.links[*link].loosened(margin + link_eps(*link));
            let stop = near_obstacles(&region, &mut |o| {
                let b = self.obstacle_inst(o);
                span.clone()
                    .any(|i| test(&inst_in(posed, i), &b, margin, out))
            });
            if stop {
                return true;
            }
        }
        let posed: &Posed = posed;
        let inst = |i: usize| inst_in(posed, i);
        // Objects this robot holds (usually none: no allocation then).
        let mut held: Vec<Inst<'_>> = Vec::new();
        for (o, obj) in self.objects.iter().enumerate() {
            if obj.attached.as_ref().is_some_and(|a| a.robot == r) {
                held.push(self.held_inst(r, o, posed, inflation));
            }
        }
        for a in &held {
            let stop = near_obstacles(&a.aabb.loosened(margin + a.eps), &mut |o| {
                test(a, &self.obstacle_inst(o), margin, out)
            });
            if stop {
                return true;
            }
        }
        // 2. The other robots, at their current configurations.
        for (k, other) in world.robots.iter().enumerate() {
            if k == r {
                continue;
            }
            let other_posed = &self.posed[k];
            for (ol, ospan) in &other.link_spans {
                let oaabb = other_posed.links[*ol];
                let theirs = |j: usize| Inst {
                    key: Key::Link(k as u32, other.shapes[j].link as u32),
                    shape: other.shapes[j].shape.as_ref(),
                    placed: other_posed.shapes[j].0,
                    aabb: other_posed.shapes[j].1,
                    eps: 0.0,
                };
                for (link, span) in &robot.link_spans {
                    if !posed.links[*link]
                        .loosened(margin + link_eps(*link))
                        .intersects(&oaabb)
                    {
                        continue;
                    }
                    for i in span.clone() {
                        let a = inst(i);
                        for j in ospan.clone() {
                            if test(&a, &theirs(j), margin, out) {
                                return true;
                            }
                        }
                    }
                }
                for a in &held {
                    for j in ospan.clone() {
                        if test(a, &theirs(j), margin, out) {
                            return true;
                        }
                    }
                }
            }
        }
        // 3. Objects not held by this robot (free, or held by another robot).
        for (o, obj) in self.objects.iter().enumerate() {
            if obj.attached.as_ref().is_some_and(|a| a.robot == r) {
                continue;
            }
            let b = Inst {
                key: Key::Object(o as u32),
                shape: obj.shape.as_ref(),
                placed: obj.world.0,
                aabb: obj.world.1,
                eps: 0.0,
            };
            for (link, span) in &robot.link_spans {
                if !posed.links[*link]
                    .loosened(margin + link_eps(*link))
                    .intersects(&b.aabb)
                {
                    continue;
                }
                for i in span.clone() {
                    if test(&inst(i), &b, margin, out) {
                        return true;
                    }
                }
            }
            for a in &held {
                if test(a, &b, margin, out) {
                    return true;
                }
            }
        }
        // 4. Self-collision: pairs filtered by the matrix once (`Robot::self_pairs`), link
        //    AABBs first.
        for pair in &world.self_pairs[r] {
            let eps = link_eps(pair.a as usize) + link_eps(pair.b as usize);
            if !posed.links[pair.a as usize]
                .loosened(eps)
                .intersects(&posed.links[pair.b as usize])
            {
                continue;
            }
            for &(i, j) in &pair.shapes {
                if test(&inst(i as usize), &inst(j as usize), 0.0, out) {
                    return true;
                }
            }
        }
        // 5. Held objects against the robot's links and each other (no margin within the
        //    robot, as for self-collision).
        for (h, a) in held.iter().enumerate() {
            for i in 0..robot.shapes.len() {
                if test(&inst(i), a, 0.0, out) {
                    return true;
                }
            }
            for b in &held[..h] {
                if test(b, a, 0.0, out) {
                    return true;
                }
            }
        }
        hit
    }

    /// The straightforward collision pass over [`Scene::posing`]'s lists, without any broad
    /// phase: every moving body against every other body, through the narrow phase. It stops
    /// at the first colliding pair; it is the reference the fast pass is tested against.
    fn collide_reference(&self, r: usize, posed: &Posed, out: &mut Vec<(Key, Key)>) -> bool {
        let p = self.posing(r, posed);
        let margin = self.world.margin;
        let test = |a: &Inst<'_>, b: &Inst<'_>, m: f64, out: &mut Vec<(Key, Key)>| -> bool {
            if self.allowed(a.key, b.key) || !within(a.shape, &a.placed, b.shape, &b.placed, m) {
                return false;
            }
            out.push(ordered(a.key, b.key));
            true
        };
        for (i, a) in p.moving.iter().enumerate() {
            // Within the robot (links and held objects): no margin, as for self-collision.
            for b in &p.moving[i + 1..] {
                if test(a, b, 0.0, out) {
                    return true;
                }
            }
            for b in &p.around {
                if test(a, b, margin, out) {
                    return true;
                }
            }
            for o in 0..self.world.obstacles.len() {
                if test(a, &self.obstacle_inst(o), margin, out) {
                    return true;
                }
            }
        }
        false
    }

    fn obstacle_inst(&self, o: usize) -> Inst<'_> {
        let ob = &self.world.obstacles[o];
        Inst {
            key: Key::Obstacle(o as u32),
            shape: ob.shape.as_ref(),
            placed: ob.placed,
            aabb: ob.aabb,
            eps: 0.0,
        }
    }

    pub(crate) fn is_valid_index(&self, r: usize, q: &[f64]) -> bool {
        self.world.robots[r].within_limits(q) && !self.collide(r, q, Pass::First, &mut Vec::new())
    }

    /// Whether robot `robot` at joint values `q` is valid: within its joint limits, and free of
    /// self-collision, of the other robots (at their current configurations), of obstacles
    /// and objects, with the objects it holds counted. A pair between the robot (or what it
    /// holds) and anything else collides when closer than the safety margin; pairs within the
    /// robot (self-collision) collide only when they overlap. Errors only on bad input (unknown robot, wrong length, NaN).
    pub fn is_valid(&self, robot: &str, q: &[f64]) -> Result<bool, super::SceneError> {
        let r = self.robot_index(robot)?;
        check_joint_vector(robot, "q", q, self.world.robots[r].dof())?;
        Ok(self.is_valid_index(r, q))
    }

    /// [`Scene::is_valid`] without the broad phase: every pair goes through the narrow phase.
    /// The same answer, slower; for tests and audits of the broad phase.
    pub fn is_valid_exhaustive(&self, robot: &str, q: &[f64]) -> Result<bool, super::SceneError> {
        let r = self.robot_index(robot)?;
        check_joint_vector(robot, "q", q, self.world.robots[r].dof())?;
        Ok(self.world.robots[r].within_limits(q)
            && !self.collide(r, q, Pass::Exhaustive, &mut Vec::new()))
    }

    /// Every colliding pair of robot `robot` at `q` (one entry per pair of bodies, the robot's
    /// own body first), ignoring joint limits.
    pub fn colliding_pairs(
        &self,
        robot: &str,
        q: &[f64],
    ) -> Result<Vec<(Body, Body)>, super::SceneError> {
        let r = self.robot_index(robot)?;
        check_joint_vector(robot, "q", q, self.world.robots[r].dof())?;
        let mut keys = Vec::new();
        self.collide(r, q, Pass::All, &mut keys);
        keys.sort_unstable();
        keys.dedup();
        let mine = |k: Key| match k {
            Key::Link(rr, _) => rr as usize == r,
            Key::Object(o) => self.objects[o as usize]
                .attached
                .as_ref()
                .is_some_and(|a| a.robot == r),
            Key::Obstacle(_) => false,
        };
        Ok(keys
            .into_iter()
            .map(|(a, b)| {
                let (a, b) = if mine(a) { (a, b) } else { (b, a) };
                (self.body(a), self.body(b))
            })
            .collect())
    }

    /// The body nearest to robot `robot` at `q`: the closest pair between its links (and the
    /// objects it holds) and the rest of the scene — obstacles, free objects, the other robots
    /// at their current configurations — that the allowed-collision matrix does not exclude.
    /// Self-distance (the robot's links to each other) is not included. `None` if the scene
    /// holds nothing else.
    pub fn distance(&self, robot: &str, q: &[f64]) -> Result<Option<Proximity>, super::SceneError> {
        let r = self.robot_index(robot)?;
        check_joint_vector(robot, "q", q, self.world.robots[r].dof())?;
        let mut posed = Posed::default();
        self.world.robots[r].pose(&self.bases[r], q, &mut posed);
        let p = self.posing(r, &posed);
        let mut best: Option<(f64, Key, Key)> = None;
        let consider = |best: &mut Option<(f64, Key, Key)>, a: &Inst<'_>, b: &Inst<'_>| {
            if self.allowed(a.key, b.key) {
                return;
            }
            let bound = aabb_gap(&a.aabb, &b.aabb);
            if best.is_some_and(|(d, _, _)| bound >= d) {
                return;
            }
            let d = distance(a.shape, &a.placed, b.shape, &b.placed);
            if best.is_none_or(|(bd, _, _)| d < bd) {
                *best = Some((d, a.key, b.key));
            }
        };
        for a in &p.moving {
            for b in &p.around {
                consider(&mut best, a, b);
            }
            // Static obstacles: a best-first search of the BVH, pruned by the AABB gap and
            // bounded by the nearest pair found so far.
            let bound = best.map_or(f64::MAX, |(d, _, _)| d);
            let nearest = self.world.bvh.find_best(
                bound,
                |node, _| aabb_gap(&a.aabb, &node.aabb()),
                |o, _| {
                    let b = self.obstacle_inst(o as usize);
                    (!self.allowed(a.key, b.key))
                        .then(|| distance(a.shape, &a.placed, b.shape, &b.placed))
                },
            );
            if let Some((o, d)) = nearest
                && best.is_none_or(|(bd, _, _)| d < bd)
            {
                best = Some((d, a.key, Key::Obstacle(o)));
            }
        }
        Ok(best.map(|(distance, a, b)| Proximity {
            distance,
            body: self.body(a),
            other: self.body(b),
        }))
    }
}

/// Broad then narrow phase for one pair of placed shapes `(shape, placement, world AABB)`.
pub(crate) fn pair_collides(
    a: (&dyn Shape, &Placed, &Aabb),
    b: (&dyn Shape, &Placed, &Aabb),
    margin: f64,
) -> bool {
    a.2.loosened(margin).intersects(b.2) && within(a.0, a.1, b.0, b.1, margin)
}

/// Distance between two AABBs (0 if they overlap): a lower bound of the shapes' distance.
fn aabb_gap(a: &Aabb, b: &Aabb) -> f64 {
    let mut s = 0.0;
    for i in 0..3 {
        let g = (a.mins[i] - b.maxs[i]).max(b.mins[i] - a.maxs[i]).max(0.0);
        s += g * g;
    }
    s.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Geometry;
    use nalgebra::Isometry3;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_bvh_search_finds_the_nearest_of_hundreds_of_obstacles() {
        let mut world = crate::scene::lone_panda_world();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for i in 0..300 {
            let (x, y, z) = (
                rng.random_range(-1.5..1.5),
                rng.random_range(-1.5..1.5),
                rng.random_range(-0.5..1.8),
            );
            if f64::hypot(x, y) < 0.9 {
                continue;
            }
            let g = if i % 2 == 0 {
                Geometry::Sphere { radius: 0.05 }
            } else {
                Geometry::cuboid(0.1, 0.05, 0.2)
            };
            let pose = Isometry3::new(
                nalgebra::Vector3::new(x, y, z),
                nalgebra::Vector3::new(0.3 * i as f64, 0.1, 0.0),
            );
            world.add_obstacle(&format!("o{i}"), g, pose).unwrap();
        }
        assert!(world.obstacle_count() > 100);
        let scene = world.into_scene();
        let bounds = scene.world.robots[0].bounds.clone();
        for _ in 0..60 {
            let q: Vec<f64> = bounds
                .iter()
                .map(|(lo, hi)| rng.random_range(*lo..=*hi))
                .collect();
            let near = scene.distance("p", &q).unwrap().unwrap();
            // Every shape against every obstacle.
            let mut posed = Posed::default();
            scene.world.robots[0].pose(&scene.bases[0], &q, &mut posed);
            let p = scene.posing(0, &posed);
            let brute = p
                .moving
                .iter()
                .flat_map(|a| (0..scene.world.obstacles.len()).map(move |o| (a, o)))
                .map(|(a, o)| {
                    let b = scene.obstacle_inst(o);
                    distance(a.shape, &a.placed, b.shape, &b.placed)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                (near.distance - brute).abs() < 1e-12,
                "{} vs {brute}",
                near.distance
            );
            assert!(matches!(near.other, Body::Obstacle(_)));
        }
    }
}
