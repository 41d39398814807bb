//! Geometric facts: the `[pddl.geometric]` predicates evaluated in the current world.
//!
//! - `reachable(place, arm)`: for the object resting at the place (for an empty place: some
//!   object of the scenario, one of each shape and grasp set, standing there), the arm has a
//!   collision-free IK solution for one of its grasps, the hand allowed to touch it — with the arm's base where it is now, against the
//!   static obstacles only (idle arms in the way retreat when motions are planned; other
//!   objects are moved). It changes only when the arm's base moves: cached until then.
//! - `at(place, object)`: the object rests (no arm holds it) with its origin within the
//!   tolerance of where it stands at the place ([`stand_pose`]).
//! - `empty(place)` / `occupied(place)`: whether any object rests at the place.
//! - `holds(arm, object)`, `free(arm)`: who holds what.
use std::collections::{BTreeSet, HashMap};

use motion::scene::{Geometry, State};
use nalgebra::{Isometry3, Translation3};
use taskplan::pddl::GroundAtom;

use crate::pipeline::PlanError;
use crate::pipeline::chain::{Context, can_hand_over, can_hold_at, can_place, grasps_of};
use crate::scenario::{GeoTest, PddlSpec, Role, Scenario};

/// How far below its frame's origin an object's lowest point lies (its frame z up).
pub fn lowest(g: &Geometry) -> f64 {
    match g {
        Geometry::Box { size } => size.z / 2.0,
        Geometry::Cylinder { length, .. } => length / 2.0,
        Geometry::Capsule { radius, length } => length / 2.0 + radius,
        Geometry::Sphere { radius } => *radius,
        Geometry::ConvexMesh { points } => {
            -points.iter().map(|p| p.z).fold(f64::INFINITY, f64::min)
        }
        Geometry::TriangleMesh { vertices, .. } => {
            -vertices.iter().map(|p| p.z).fold(f64::INFINITY, f64::min)
        }
    }
}

/// Where an object of shape `g` stands at place `place` (a support point, z up): its lowest
/// point `clearance` above the surface.
pub fn stand_pose(place: &Isometry3<f64>, g: &Geometry, clearance: f64) -> Isometry3<f64> {
    place * Translation3::new(0.0, 0.0, lowest(g) + clearance)
}

/// A pose far below the floor for the `k`-th robot base (`robot`) or object moved out of a
/// probe's way, apart from every other.
pub fn out_of_the_way(k: usize, robot: bool) -> Isometry3<f64> {
    let x = 1000.0 + 10.0 * k as f64;
    Isometry3::translation(if robot { -x } else { x }, 0.0, -1000.0)
}

/// PDDL names by role: `(pddl name, index)` of the robots, objects and places it names.
#[derive(Debug, Clone, Default)]
pub struct Names {
    /// PDDL name and robot index.
    pub arms: Vec<(String, usize)>,
    /// PDDL name and object index.
    pub objects: Vec<(String, usize)>,
    /// PDDL name and place index (in `PddlSpec::places`).
    pub places: Vec<(String, usize)>,
}

impl Names {
    /// Every PDDL object (`objects`: problem objects and domain constants) that is a scenario
    /// robot, object or place.
    pub fn new(spec: &PddlSpec, scenario: &Scenario, objects: &[String]) -> Names {
        let mut n = Names::default();
        for name in objects {
            let id = spec.id(name);
            if let Some(r) = scenario.robots.iter().position(|r| r.id == id) {
                n.arms.push((name.clone(), r));
            } else if let Some(o) = scenario.objects.iter().position(|o| o.solid.id == id) {
                n.objects.push((name.clone(), o));
            } else if let Some(p) = spec.places.iter().position(|(p, _)| p == name) {
                n.places.push((name.clone(), p));
            }
        }
        n
    }

    fn of(&self, role: Role) -> &[(String, usize)] {
        match role {
            Role::Arm | Role::Giver | Role::Taker => &self.arms,
            Role::Object | Role::Blocker => &self.objects,
            Role::Place => &self.places,
            Role::Ignored => &[],
        }
    }
}

/// How far a hand reaches round its tool point (m): the `obstructs` test ignores blockers
/// farther than this (plus their size) from every grasp's tool point of the object.
const HAND_REACH: f64 = 0.25;

/// The geometric facts and the reachability cache.
pub struct Facts<'s> {
    scenario: &'s Scenario,
    spec: &'s PddlSpec,
    names: Names,
    /// (place, robot, the object tried or None for any) → reachable, for the current bases.
    reach: HashMap<(usize, usize, Option<usize>), bool>,
    /// (giver, taker) → the `handover` test.
    hand: HashMap<(usize, usize), bool>,
    /// Object indices with distinct shapes and grasps (the probes of `reachable`).
    probes: Vec<usize>,
    /// Reachability tests run (for the report).
    pub reach_tests: usize,
}

impl<'s> Facts<'s> {
    /// Facts for `spec` over the PDDL objects `names`.
    pub fn new(scenario: &'s Scenario, spec: &'s PddlSpec, names: Names) -> Facts<'s> {
        let mut probes: Vec<usize> = Vec::new();
        for (i, o) in scenario.objects.iter().enumerate() {
            if o.grasps.is_empty() {
                continue;
            }
            let same = probes.iter().any(|&j| {
                let p = &scenario.objects[j];
                p.solid.geometry == o.solid.geometry && p.grasps == o.grasps
            });
            if !same {
                probes.push(i);
            }
        }
        Facts {
            scenario,
            spec,
            names,
            reach: HashMap::new(),
            hand: HashMap::new(),
            probes,
            reach_tests: 0,
        }
    }

    /// Forgets the reachability of robots `moved` (their bases moved).
    pub fn bases_moved(&mut self, moved: &[usize]) {
        self.reach.retain(|(_, r, _), _| !moved.contains(r));
        self.hand
            .retain(|(g, t), _| !moved.contains(g) && !moved.contains(t));
    }

    /// The static world changed (an obstacle appeared): every reach fact is stale.
    pub fn world_changed(&mut self) {
        self.reach.clear();
        self.hand.clear();
    }

    /// Where object `o` stands at place `p`.
    pub fn stand(&self, o: usize, p: usize) -> Isometry3<f64> {
        stand_pose(
            &self.spec.places[p].1,
            &self.scenario.objects[o].solid.geometry,
            self.spec.clearance,
        )
    }

    /// Whether robot `r` reaches place `p` holding object `object` there (None: any object
    /// of the scenario), cached until its base moves.
    pub fn reachable(
        &mut self,
        cx: &mut Context<'_>,
        state: &State,
        p: usize,
        r: usize,
        object: Option<usize>,
    ) -> Result<bool, PlanError> {
        if let Some(&b) = self.reach.get(&(p, r, object)) {
            return Ok(b);
        }
        // The probe state: the arm where its base is now, at its start; every other arm and
        // every object out of the way (far below the floor, apart) — idle arms in the way
        // retreat when motions are planned, so reach is the arm's and the static world's.
        let probe = self.probe_state(cx, state, &[r])?;
        let mut ok = false;
        let reach = cx.arms[r].reach;
        let probes = match object {
            Some(o) => vec![o],
            None => self.probes.clone(),
        };
        for o in probes {
            let pose = self.stand(o, p);
            // No IK where every grasp's tool lies well outside the arm's reach sphere (the
            // smallest ball round 3000 sampled tool positions: 10 % and 2 cm of slack for
            // the extremes sampling misses).
            let bound = reach.radius * 1.1 + 0.02;
            let near = self.scenario.objects[o].grasps.iter().any(|(_, g)| {
                let tool = (pose * g).translation.vector;
                (tool - reach.centre.coords).norm() <= bound
            });
            if !near {
                continue;
            }
            self.reach_tests += 1;
            // Held there and above it (backed off along the grasp's approach axis): what a
            // pick's pre-grasp and a place's pre-place need too.
            for g in grasps_of(cx, o)? {
                if can_place(cx, &probe, r, o, &pose, &g)? {
                    ok = true;
                    break;
                }
            }
            if ok {
                break;
            }
        }
        self.reach.insert((p, r, object), ok);
        Ok(ok)
    }

    /// The probe state of the `reachable` test for the arms `keep` (where their bases are
    /// now, at their starts): every other arm and every object out of the way.
    fn probe_state(
        &self,
        cx: &Context<'_>,
        state: &State,
        keep: &[usize],
    ) -> Result<State, PlanError> {
        let world = cx.world.clone();
        let mut probe = self.scenario.initial_state(&world)?;
        for (k, id) in world.robot_ids().enumerate() {
            let pose = if keep.contains(&k) {
                state.base_pose(&world, id)?
            } else {
                out_of_the_way(k, true)
            };
            probe.set_base_pose(&world, id, pose)?;
        }
        for (k, o) in self.scenario.objects.iter().enumerate() {
            probe.set_object_pose(&world, &o.solid.id, out_of_the_way(k, false))?;
        }
        Ok(probe)
    }

    /// The `handover` test (cached until either base moves or the world changes).
    fn handover(
        &mut self,
        cx: &mut Context<'_>,
        state: &State,
        giver: usize,
        taker: usize,
    ) -> Result<bool, PlanError> {
        if giver == taker {
            return Ok(false);
        }
        if let Some(&b) = self.hand.get(&(giver, taker)) {
            return Ok(b);
        }
        let probe = self.probe_state(cx, state, &[giver, taker])?;
        let mut ok = false;
        for o in self.probes.clone() {
            self.reach_tests += 1;
            if can_hand_over(cx, &probe, giver, taker, o)? {
                ok = true;
                break;
            }
        }
        self.hand.insert((giver, taker), ok);
        Ok(ok)
    }

    /// The `obstructs` test: some arm holds `y` where it rests without `x` but not with it.
    /// Only a blocker within reach of one of `y`'s grasps (its bounding sphere, plus
    /// [`HAND_REACH`], from the tool point) is tried.
    fn obstructs(
        &mut self,
        cx: &mut Context<'_>,
        state: &State,
        x: usize,
        y: usize,
    ) -> Result<bool, PlanError> {
        let world = cx.world.clone();
        let (xid, yid) = (
            &self.scenario.objects[x].solid.id,
            &self.scenario.objects[y].solid.id,
        );
        let px = state.object_pose(&world, xid)?;
        let py = state.object_pose(&world, yid)?;
        let (shape, inner) = self.scenario.objects[x]
            .solid
            .geometry
            .to_parry()
            .map_err(PlanError::from)?;
        let sphere = shape.compute_local_bounding_sphere();
        let centre = px * inner * sphere.center;
        let near = self.scenario.objects[y].grasps.iter().any(|(_, g)| {
            ((py * g).translation.vector - centre.coords).norm() <= sphere.radius + HAND_REACH
        });
        if !near {
            return Ok(false);
        }
        let mut without = state.clone();
        without.set_object_pose(&world, xid, out_of_the_way(x, false))?;
        for r in 0..self.scenario.robots.len() {
            let reach = cx.arms[r].reach;
            if (py.translation.vector - reach.centre.coords).norm() > reach.radius * 1.1 + 0.02 {
                continue;
            }
            self.reach_tests += 1;
            if can_hold_at(cx, &without, r, y, &py, None)?
                && !can_hold_at(cx, state, r, y, &py, None)?
            {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Place index where object `o` rests now, if any.
    pub fn place_of(
        &self,
        cx: &Context<'_>,
        state: &State,
        o: usize,
    ) -> Result<Option<usize>, PlanError> {
        let id = &self.scenario.objects[o].solid.id;
        if state.holder(&cx.world, id)?.is_some() {
            return Ok(None);
        }
        let at = state.object_pose(&cx.world, id)?.translation.vector;
        Ok((0..self.spec.places.len())
            .find(|&p| (self.stand(o, p).translation.vector - at).norm() <= self.spec.tolerance))
    }

    /// Every true geometric fact in `state`.
    pub fn compute(
        &mut self,
        cx: &mut Context<'_>,
        state: &State,
    ) -> Result<BTreeSet<GroundAtom>, PlanError> {
        let world = cx.world.clone();
        let mut rests: Vec<Option<usize>> = Vec::with_capacity(self.scenario.objects.len());
        for o in 0..self.scenario.objects.len() {
            rests.push(self.place_of(cx, state, o)?);
        }
        let mut holder: Vec<Option<usize>> = Vec::new();
        for o in &self.scenario.objects {
            holder.push(
                state
                    .holder(&world, &o.solid.id)?
                    .and_then(|(r, _)| world.robot_ids().position(|x| x == r)),
            );
        }
        let mut out = BTreeSet::new();
        let spec = self.spec;
        for g in &spec.geometric {
            // Every combination of PDDL objects for the parameters' roles.
            let lists: Vec<Vec<(String, usize)>> =
                g.args.iter().map(|r| self.names.of(*r).to_vec()).collect();
            let total: usize = lists.iter().map(Vec::len).product();
            let mut idx = vec![0usize; lists.len()];
            for n in 0..total {
                let mut rem = n;
                for (k, l) in lists.iter().enumerate() {
                    idx[k] = rem % l.len();
                    rem /= l.len();
                }
                let pick = |role: Role| -> usize {
                    let k = g
                        .args
                        .iter()
                        .position(|r| *r == role)
                        .expect("checked roles");
                    lists[k][idx[k]].1
                };
                let holds = match g.test {
                    GeoTest::Reachable => {
                        let p = pick(Role::Place);
                        let occupant = rests.iter().position(|x| *x == Some(p));
                        self.reachable(cx, state, p, pick(Role::Arm), occupant)?
                    }
                    GeoTest::At => rests[pick(Role::Object)] == Some(pick(Role::Place)),
                    GeoTest::Empty => !rests.contains(&Some(pick(Role::Place))),
                    GeoTest::Occupied => rests.contains(&Some(pick(Role::Place))),
                    GeoTest::Holds => holder[pick(Role::Object)] == Some(pick(Role::Arm)),
                    GeoTest::Free => !holder.contains(&Some(pick(Role::Arm))),
                    GeoTest::Handover => {
                        self.handover(cx, state, pick(Role::Giver), pick(Role::Taker))?
                    }
                    GeoTest::Obstructs => {
                        let (x, y) = (pick(Role::Blocker), pick(Role::Object));
                        x != y
                            && holder[x].is_none()
                            && holder[y].is_none()
                            && self.obstructs(cx, state, x, y)?
                    }
                };
                if holds {
                    out.insert(GroundAtom {
                        pred: g.predicate.clone(),
                        args: idx
                            .iter()
                            .zip(&lists)
                            .map(|(&i, l)| l[i].0.clone())
                            .collect(),
                    });
                }
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::graph::{Reaches, ScenarioGraph};
    use crate::pipeline::chain::timing_limits;

    /// tests/data/run_planar.toml with absolute paths, its item `o` keeping only its south
    /// grasp (tool point 3 cm south of its axis), and `extra` appended.
    fn cell(name: &str, extra: &str) -> Scenario {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let data = root.join("tests/data");
        let text = std::fs::read_to_string(data.join("run_planar.toml"))
            .unwrap()
            .replace("\"../../", &format!("\"{}/", root.display()))
            .replace(
                "\"run_planar.pddl\"",
                &format!("\"{}/run_planar.pddl\"", data.display()),
            );
        let north = text
            .lines()
            .find(|l| l.contains("id = \"north\""))
            .unwrap()
            .to_owned();
        let text = text.replace(&format!("{north}\n"), "");
        let dir = std::env::temp_dir().join(format!("relay-facts-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, format!("{text}\n{extra}\n")).unwrap();
        Scenario::load(&path).unwrap()
    }

    /// Runs `f` with the facts, a context and the initial state of `s`.
    fn with_facts(s: &Scenario, f: impl FnOnce(&mut Facts<'_>, &mut Context<'_>, &mut State)) {
        let world = Arc::new(s.build_world().unwrap());
        let mut state = s.initial_state(&world).unwrap();
        let limits = timing_limits(s, &world).unwrap();
        let reaches = Reaches::estimate(s, &world).unwrap();
        let graph = ScenarioGraph::build_in(s, &world, &reaches, &state, &[]).unwrap();
        let mut cx = Context::new(s, &world, graph.arms.clone(), &s.planner, &limits, 0);
        let spec = s.pddl.as_ref().unwrap();
        let names: Vec<String> = ["left", "right", "o", "b"].map(String::from).to_vec();
        let mut facts = Facts::new(s, spec, Names::new(spec, s, &names));
        f(&mut facts, &mut cx, &mut state);
    }

    #[test]
    fn arms_hand_over_where_their_reach_spheres_meet_and_not_once_apart() {
        let s = cell("facts_hand.toml", "");
        with_facts(&s, |facts, cx, state| {
            // The plain run of this cell hands the item from left to right (tests/run.rs).
            assert!(facts.handover(cx, state, 0, 1).unwrap());
            assert!(facts.handover(cx, state, 1, 0).unwrap());
            assert!(!facts.handover(cx, state, 0, 0).unwrap());
            // right 3 m away: its 0.3 m arm's sphere cannot meet left's (exact: the bases
            // are farther apart than the two reaches together).
            let world = cx.world.clone();
            state
                .set_base_pose(&world, "right", Isometry3::translation(3.0, 3.0, 0.0))
                .unwrap();
            assert!(
                facts.handover(cx, state, 0, 1).unwrap(),
                "cached until the base is said to have moved"
            );
            // As relay run does after a move_base event: the SSG's arms where the bases are.
            let reaches = Reaches::estimate(&s, &world).unwrap();
            cx.arms = ScenarioGraph::build_in(&s, &world, &reaches, state, &[])
                .unwrap()
                .arms;
            facts.bases_moved(&[1]);
            assert!(!facts.handover(cx, state, 0, 1).unwrap());
        });
    }

    #[test]
    fn a_blocker_on_the_only_grasps_tool_point_obstructs_it_and_one_far_away_does_not() {
        // A 8 mm ball on the tool point of o's only grasp (3 cm south of o's axis, 1 cm off
        // its surface): every arm configuration with that grasp puts the end of link_3 (the
        // tool frame is on its end face) into the ball.
        let ball = |xyz: &str| {
            format!("[[objects]]\nid = \"b\"\nshape = \"sphere\"\nradius = 0.008\nxyz = {xyz}\n")
        };
        let near = cell("facts_near.toml", &ball("[0.6, -0.23, 0.0]"));
        with_facts(&near, |facts, cx, state| {
            assert!(facts.obstructs(cx, state, 1, 0).unwrap());
            // o does not obstruct the ball (it has no grasps), nor anything itself.
            assert!(!facts.obstructs(cx, state, 0, 1).unwrap());
        });
        let far = cell("facts_far.toml", &ball("[0.6, 0.5, 0.0]"));
        with_facts(&far, |facts, cx, state| {
            assert!(!facts.obstructs(cx, state, 1, 0).unwrap());
        });
    }
}
