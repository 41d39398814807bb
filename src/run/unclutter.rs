//! The un-clutter repair of `relay run` (see [`Sim::unclutter`]): resting objects in the way
//! of a relay are moved to free places out of its way first.
use std::collections::BTreeSet;

use motion::scene::{Body, Scene, State};
use nalgebra::Isometry3;
use taskplan::plan::Step as PddlStep;
use taskplan::validate::World as Facts_;

use super::{Attempt, Cleared, MAX_FAILED_QUERIES, RelayEnd, Sim, facts};
use crate::pipeline::PlanError;
use crate::pipeline::chain::Finish;
use crate::pipeline::schedule::{Step, StepKind};
use crate::planfile::{GraspAction, MotionKindJson};

/// Resting objects the un-clutter repair moves at most for one action.
const MAX_CLEARED: usize = 2;
/// Free places tried at most per object the un-clutter repair moves.
const MAX_CLEAR_PLACES: usize = 3;
/// Joint-space step (rad) at which the un-clutter repair samples the motions of the relay
/// planned without the clutter, to find what they pass through.
const CLEAR_SAMPLE_RAD: f64 = 0.05;
/// Candidates the un-clutter repair's deletion filter tests at most.
const MAX_FILTER_TESTS: usize = 12;
/// Seconds the un-clutter repair's guide relay simplifies each path for.
pub(super) const GUIDE_SIMPLIFY_S: f64 = 0.1;
/// Configurations a planned relay passes through (the un-clutter repair's guide): each a
/// robot's joints with the index of the cell's state at that point.
struct Samples {
    states: Vec<State>,
    configurations: Vec<(usize, usize, Vec<f64>)>,
}

impl Samples {
    /// The (robot, joints) samples taken in state `k`.
    fn at(&self, k: usize) -> impl Iterator<Item = (usize, &[f64])> + '_ {
        self.configurations
            .iter()
            .filter(move |c| c.0 == k)
            .map(|c| (c.1, c.2.as_slice()))
    }
}

impl Sim<'_> {
    /// The un-clutter repair, for a step no relay (nor put-down regrasp) brings about:
    ///
    /// 1. The relay is planned in the cell without the resting objects (every one the goal
    ///    does not name moved out of the way), its paths shortened: the guide.
    /// 2. The resting objects the guide passes through are the candidates; each in turn is
    ///    put back, and when the guide's chain can still be planned without the others, it is
    ///    not needed (a deletion filter: what is left is a set the relay cannot do without).
    /// 3. Those left (at most [`MAX_CLEARED`]) are each moved by a relay of free arms to a
    ///    free place out of the last guide's way, and the step's relay is planned again with
    ///    everything where it is.
    ///
    /// Only geometry decides, and the guide only says what to move: what runs is planned in
    /// the real cell. Everything is taken back when it fails. `Ok(Ok(arms, cleared))` when it
    /// worked: the arms that moved things, then the relay's.
    pub(super) fn unclutter(
        &mut self,
        step: &PddlStep,
        world: &Facts_,
    ) -> Attempt<(Vec<usize>, Vec<Cleared>)> {
        let (object, end, finish) = match self.relay_goal(step) {
            Ok(g) => g,
            Err(why) => return Ok(Err(why)),
        };
        let aim = match &end {
            RelayEnd::Hand(a) => format!("hand {a}"),
            RelayEnd::At(p) => format!("at {:.3?}", p.translation.vector.as_slice()),
        };
        let key = (object, aim, world.clone());
        if self.unclutter_failed.contains(&key) {
            return Ok(Err(
                "it failed for the same object and aim in this world already".into(),
            ));
        }
        // The seeds of the planning calls after a failed attempt are those they would have
        // had without it: a repair that changed nothing leaves no trace.
        let calls = self.cx.calls;
        // Places the rest of the plan names (as any argument) stay free.
        let keep: BTreeSet<usize> = std::iter::once(step)
            .chain(&self.remaining)
            .flat_map(|s| &s.args)
            .filter_map(|a| self.spec.places.iter().position(|(p, _)| p == a))
            .collect();
        let out =
            self.unclutter_for(object, &end, &finish, &keep)?
                .map(|(mut arms, cleared, chain)| {
                    arms.extend(chain);
                    (arms, cleared)
                });
        if out.is_err() {
            self.unclutter_failed.push(key);
            self.cx.calls = calls;
        }
        Ok(out)
    }

    /// [`Sim::unclutter`] for `object`, to end as `end` and `finish`; `keep`: places nothing
    /// is moved to. Returns the arms that moved things, what they moved, and the relay's
    /// chain.
    fn unclutter_for(
        &mut self,
        object: usize,
        end: &RelayEnd,
        finish: &Finish,
        keep: &BTreeSet<usize>,
    ) -> Attempt<(Vec<usize>, Vec<Cleared>, Vec<usize>)> {
        let ids: Vec<String> = self
            .scenario
            .objects
            .iter()
            .map(|o| o.solid.id.clone())
            .collect();
        let movable: Vec<usize> = (0..ids.len())
            .filter(|o| *o != object && !self.held.contains_key(o) && !self.pinned.contains(o))
            .collect();
        if movable.is_empty() {
            return Ok(Err("nothing movable in the cell".into()));
        }
        // 1. The guide.
        let chains = self.relay_chains(object, end)?;
        if chains.is_empty() {
            return Ok(Err("no chain of free arms (SSG)".into()));
        }
        let (chain, planned) =
            match self.guide(object, end, finish, chains, &movable, MAX_FAILED_QUERIES)? {
                Ok(g) => g,
                Err(why) => return Ok(Err(format!("no relay even without the clutter: {why}"))),
            };
        let mut samples = self.replay_samples(object, &planned)?;
        let mut need = self.passed_through(&samples, &movable)?;
        if need.is_empty() {
            return Ok(Err(
                "the relay planned without the clutter passes through no resting object".into(),
            ));
        }
        // 2. The deletion filter, the objects the guide grazes least tried first.
        let mut tried = 0;
        let mut k = 0;
        while k < need.len() && tried < MAX_FILTER_TESTS {
            tried += 1;
            let without: Vec<usize> = need
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, &(o, _))| o)
                .collect();
            match self.guide(object, end, finish, vec![chain.clone()], &without, 1)? {
                Ok((_, p)) => {
                    samples = self.replay_samples(object, &p)?;
                    let crossed = self.passed_through(&samples, &without)?;
                    need.retain(|(o, _)| crossed.iter().any(|(c, _)| c == o));
                }
                Err(_) => k += 1,
            }
        }
        if need.len() > MAX_CLEARED {
            return Ok(Err(format!(
                "the relay needs {} resting objects moved (at most {MAX_CLEARED} are)",
                need.len()
            )));
        }
        // 3. Clear them, then the relay in the cell as it is now.
        let saved = self.save();
        let mut arms = Vec::new();
        let mut cleared = Vec::new();
        // One budget of failed motion queries for moving each.
        for &(b, _) in &need {
            self.cx.failure_budget = Some(MAX_FAILED_QUERIES);
            let out = self.clear_one(b, &samples, keep);
            self.cx.failure_budget = None;
            match out? {
                Ok((c, done)) => {
                    arms.extend(c);
                    cleared.push(done);
                }
                Err(why) => {
                    self.restore(saved);
                    return Ok(Err(format!("moving {} out of the way: {why}", ids[b])));
                }
            }
        }
        let chains = self.relay_chains(object, end)?;
        let relayed = if chains.is_empty() {
            Ok(Err("no chain of free arms (SSG)".to_owned()))
        } else {
            self.cx.failure_budget = Some(MAX_FAILED_QUERIES);
            let out = self.relay_through(object, end, finish, chains);
            self.cx.failure_budget = None;
            out
        };
        match relayed? {
            Ok(c) => Ok(Ok((arms, cleared, c))),
            Err(why) => {
                self.restore(saved);
                let moved: Vec<&str> = need.iter().map(|&(b, _)| ids[b].as_str()).collect();
                Ok(Err(format!(
                    "with {} moved out of the way: {why}",
                    moved.join(", ")
                )))
            }
        }
    }

    /// A relay for `object` through `chains` planned with the resting objects `without`
    /// moved out of the way and the guide planner (paths shortened), allowing `budget`
    /// failed motion queries; nothing of it is kept. `Ok(Ok(chain, steps))` when one worked.
    fn guide(
        &mut self,
        object: usize,
        end: &RelayEnd,
        finish: &Finish,
        chains: Vec<Vec<usize>>,
        without: &[usize],
        budget: usize,
    ) -> Attempt<(Vec<usize>, Vec<Step>)> {
        let world = self.cx.world.clone();
        let saved = self.save();
        for &o in without {
            let id = &self.scenario.objects[o].solid.id;
            self.state
                .set_object_pose(&world, id, facts::out_of_the_way(o, false))?;
        }
        let first = self.steps.len();
        let (planner, calls) = (self.cx.config, self.cx.calls);
        self.cx.config = self.guide;
        self.cx.failure_budget = Some(budget);
        let out = self.relay_through(object, end, finish, chains);
        self.cx.failure_budget = None;
        self.cx.config = planner;
        // A guide is not planned for real: the next real call gets the seed it would have.
        self.cx.calls = calls;
        let planned: Vec<Step> = self.steps[first..].to_vec();
        self.restore(saved);
        Ok(out?.map(|chain| (chain, planned)))
    }

    /// The objects of `among` that the configurations `samples` pass through, with how many
    /// samples do, fewest first.
    fn passed_through(
        &self,
        samples: &Samples,
        among: &[usize],
    ) -> Result<Vec<(usize, usize)>, PlanError> {
        let world = &self.cx.world;
        let mut count: Vec<(usize, usize)> = Vec::new();
        for (k, state) in samples.states.iter().enumerate() {
            let scene = Scene::new(world.clone(), state.clone())?;
            for (r, q) in samples.at(k) {
                for (_, b) in scene.colliding_pairs(&self.cx.robot(r), q)? {
                    let Body::Object(id) = b else { continue };
                    let Some(o) = among
                        .iter()
                        .copied()
                        .find(|&o| self.scenario.objects[o].solid.id == id)
                    else {
                        continue;
                    };
                    match count.iter_mut().find(|(x, _)| *x == o) {
                        Some((_, n)) => *n += 1,
                        None => count.push((o, 1)),
                    }
                }
            }
        }
        count.sort_by_key(|&(o, n)| (n, o));
        Ok(count)
    }

    /// The configurations the motions of `planned` (steps for `object`) pass through, every
    /// [`CLEAR_SAMPLE_RAD`], each with the cell's state at that point: the other arms where
    /// they are now, `object` held as the steps' events attach and release it (out of the way
    /// when it rests: it moves with the relay).
    fn replay_samples(&self, object: usize, planned: &[Step]) -> Result<Samples, PlanError> {
        let world = &self.cx.world;
        let id = self.scenario.objects[object].solid.id.clone();
        let mut state = self.state.clone();
        if state.holder(world, &id)?.is_none() {
            state.set_object_pose(world, &id, facts::out_of_the_way(object, false))?;
        }
        let mut out = Samples {
            states: vec![state.clone()],
            configurations: Vec::new(),
        };
        // A new state for the samples after each change of the cell.
        let changed = |out: &mut Samples, state: &State| {
            if out
                .configurations
                .iter()
                .any(|c| c.0 == out.states.len() - 1)
            {
                out.states.push(state.clone());
            } else if let Some(last) = out.states.last_mut() {
                *last = state.clone();
            }
        };
        for s in planned {
            let robot = self.cx.robot(s.arm);
            match &s.what {
                // Arms backing off or going home afterwards may stay where they are.
                StepKind::Motion {
                    kind: MotionKindJson::Retreat,
                    trajectory,
                    ..
                } => {
                    if let Some(q) = trajectory.waypoints().states().last() {
                        state.set_configuration(world, &robot, q)?;
                        changed(&mut out, &state);
                    }
                }
                StepKind::Motion { trajectory, .. } => {
                    let k = out.states.len() - 1;
                    let mut prev: Option<&[f64]> = None;
                    for q in trajectory.waypoints().states() {
                        if let Some(a) = prev {
                            let d = a
                                .iter()
                                .zip(q)
                                .map(|(x, y)| (x - y).abs())
                                .fold(0.0, f64::max);
                            let n = (d / CLEAR_SAMPLE_RAD).ceil().max(1.0) as usize;
                            for i in 1..n {
                                let t = i as f64 / n as f64;
                                let x = a.iter().zip(q).map(|(x, y)| x + t * (y - x)).collect();
                                out.configurations.push((k, s.arm, x));
                            }
                        }
                        out.configurations.push((k, s.arm, q.to_vec()));
                        prev = Some(q);
                    }
                    if let Some(q) = prev {
                        state.set_configuration(world, &robot, q)?;
                        changed(&mut out, &state);
                    }
                }
                StepKind::Event {
                    object: o,
                    action,
                    object_in_link,
                    ..
                } if *o == object => {
                    match action {
                        GraspAction::Attach => {
                            let tip = world.chain(&robot)?.tip().to_owned();
                            if state.holder(world, &id)?.is_some() {
                                state.detach(world, &id)?;
                            }
                            state.attach(world, &id, &robot, &tip, *object_in_link)?;
                        }
                        GraspAction::Detach => {
                            if state.holder(world, &id)?.is_some_and(|(h, _)| h == robot) {
                                state.detach(world, &id)?;
                                let away = facts::out_of_the_way(object, false);
                                state.set_object_pose(world, &id, away)?;
                            }
                        }
                    }
                    changed(&mut out, &state);
                }
                _ => {}
            }
        }
        Ok(out)
    }

    /// The free places of `[pddl.places]` (not one of `keep`) where resting object `b` would
    /// be clear of every configuration of `samples`, nearest to it first.
    fn clear_places(
        &self,
        b: usize,
        samples: &Samples,
        keep: &BTreeSet<usize>,
    ) -> Result<Vec<(usize, Isometry3<f64>)>, PlanError> {
        let world = self.cx.world.clone();
        let id = self.scenario.objects[b].solid.id.clone();
        let here = self.state.object_pose(&world, &id)?.translation.vector;
        let occupied = self.occupied_places()?;
        let mut places: Vec<(f64, usize, Isometry3<f64>)> = Vec::new();
        'places: for (p, &taken) in occupied.iter().enumerate() {
            if taken || keep.contains(&p) {
                continue;
            }
            let at = self.facts.stand(b, p);
            for (k, state) in samples.states.iter().enumerate() {
                let mut st = state.clone();
                st.set_object_pose(&world, &id, at)?;
                let scene = Scene::new(world.clone(), st)?;
                for (r, q) in samples.at(k) {
                    let hit = scene
                        .colliding_pairs(&self.cx.robot(r), q)?
                        .iter()
                        .any(|(_, x)| *x == Body::Object(id.clone()));
                    if hit {
                        continue 'places;
                    }
                }
            }
            places.push(((at.translation.vector - here).norm(), p, at));
        }
        places.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(places.into_iter().map(|(_, p, at)| (p, at)).collect())
    }

    /// Moves resting object `b` by a relay of free arms to a free place of `[pddl.places]`
    /// (not one of `keep`) where it is clear of every configuration of `samples`: the
    /// nearest such places first, at most [`MAX_CLEAR_PLACES`] tried, within the caller's
    /// failure budget.
    fn clear_one(
        &mut self,
        b: usize,
        samples: &Samples,
        keep: &BTreeSet<usize>,
    ) -> Attempt<(Vec<usize>, Cleared)> {
        let id = self.scenario.objects[b].solid.id.clone();
        let from = self.facts.place_of(&self.cx, &self.state, b)?;
        let places = self.clear_places(b, samples, keep)?;
        if places.is_empty() {
            return Ok(Err("no free place out of the relay's way".into()));
        }
        let mut why = Vec::new();
        for (p, at) in places.into_iter().take(MAX_CLEAR_PLACES) {
            let name = self.spec.places[p].0.clone();
            let end = RelayEnd::At(at);
            let chains = self.relay_chains(b, &end)?;
            if chains.is_empty() {
                why.push(format!("to {name}: no chain of free arms (SSG)"));
                continue;
            }
            match self.relay_through(b, &end, &Finish::Place(at), chains)? {
                Ok(chain) => {
                    let cleared = Cleared {
                        object: id,
                        from: from.map(|f| self.spec.places[f].0.clone()),
                        to: name,
                        arms: chain.iter().map(|&r| self.cx.robot(r)).collect(),
                    };
                    return Ok(Ok((chain, cleared)));
                }
                Err(w) => why.push(format!("to {name}: {w}")),
            }
        }
        Ok(Err(why.join("; ")))
    }
}
