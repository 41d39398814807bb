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
use crate::pipeline::chain::{Context, can_hold_at};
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
            Role::Object => &self.objects,
            Role::Place => &self.places,
            Role::Ignored => &[],
        }
    }
}

/// The geometric facts and the reachability cache.
pub struct Facts<'s> {
    scenario: &'s Scenario,
    spec: &'s PddlSpec,
    names: Names,
    /// (place, robot, the object tried or None for any) → reachable, for the current bases.
    reach: HashMap<(usize, usize, Option<usize>), bool>,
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
            probes,
            reach_tests: 0,
        }
    }

    /// Forgets the reachability of robots `moved` (their bases moved).
    pub fn bases_moved(&mut self, moved: &[usize]) {
        self.reach.retain(|(_, r, _), _| !moved.contains(r));
    }

    /// The static world changed (an obstacle appeared): every reach fact is stale.
    pub fn world_changed(&mut self) {
        self.reach.clear();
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
        let world = cx.world.clone();
        // The probe state: the arm where its base is now, at its start; every other arm and
        // every object out of the way (far below the floor, apart) — idle arms in the way
        // retreat when motions are planned, so reach is the arm's and the static world's.
        let mut probe = self.scenario.initial_state(&world)?;
        for (k, id) in world.robot_ids().enumerate() {
            let pose = if k == r {
                state.base_pose(&world, id)?
            } else {
                out_of_the_way(k, true)
            };
            probe.set_base_pose(&world, id, pose)?;
        }
        for (k, o) in self.scenario.objects.iter().enumerate() {
            let away = out_of_the_way(k, false);
            probe.set_object_pose(&world, &o.solid.id, away)?;
        }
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
            if can_hold_at(cx, &probe, r, o, &pose, None)? {
                ok = true;
                break;
            }
        }
        self.reach.insert((p, r, object), ok);
        Ok(ok)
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
