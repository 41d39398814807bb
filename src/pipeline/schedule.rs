//! Scheduling (thesis eq. 2.1.1 and Scheme 2): the planned steps — motions, and grasp events
//! after their fixed waits — placed on one clock, each as early as its predecessors allow and
//! only where it collides with nothing already placed, with every arm moving at once.
//!
//! Steps are placed in planning order. A step's earliest start is the end of its
//! predecessors (the arm's previous step, and e.g. the giver's arrival for a taker's last
//! approach); a motion then tries that time and every later end of a placed step, and keeps
//! the first at which the world stays collision-free from there until everything placed so
//! far has ended. The last candidate — when every placed step has ended — is the state the
//! motion was planned in, so placement always succeeds: at worst the schedule is sequential.
use std::sync::Arc;

use motion::scene::{Body, Scene, State, World};
use motion::timing::Trajectory;
use nalgebra::Isometry3;

use crate::planfile::{GraspAction, MotionKindJson};

/// The `arm` of a step that belongs to no arm (a [`StepKind::Wait`] of a symbolic action).
pub(crate) const NO_ARM: usize = usize::MAX;

/// One planned step of an arm.
#[derive(Debug, Clone)]
pub(crate) struct Step {
    /// Robot index.
    pub arm: usize,
    /// Task index.
    pub task: usize,
    /// Steps that must end first (indices into the step list, all earlier).
    pub deps: Vec<usize>,
    /// What it is.
    pub what: StepKind,
}

#[derive(Debug, Clone)]
pub(crate) enum StepKind {
    Motion {
        kind: MotionKindJson,
        object: Option<String>,
        /// The object the arm's hand may touch during this motion.
        touch: Option<usize>,
        trajectory: Trajectory,
    },
    /// Every mobile base moves to its pose at `step` once all earlier steps have ended (a
    /// barrier: nothing after it starts before it).
    BaseMove { step: usize },
    /// Scripted event `event` of the scenario (`relay run`) moves these robots' bases and
    /// these (resting) objects once all earlier steps have ended (a barrier too).
    Change {
        event: usize,
        bases: Vec<(usize, Isometry3<f64>)>,
        objects: Vec<(usize, Isometry3<f64>)>,
        /// The world from then on, when the event adds an obstacle (its id).
        world: Option<(Arc<World>, String)>,
    },
    /// The arm ([`NO_ARM`]: nothing) is busy without moving for `duration` s: what is left
    /// of a durative action's duration after its motions, or the whole of a symbolic one's.
    Wait { duration: f64 },
    Event {
        object: usize,
        action: GraspAction,
        grasp: String,
        tool_in_object: Isometry3<f64>,
        /// The object's frame in the tip link's frame (attach only).
        object_in_link: Isometry3<f64>,
        /// Time the arm waits before the event (the gripper closing or opening).
        wait: f64,
    },
}

/// A step placed on the clock.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Placed {
    pub start: f64,
    pub end: f64,
}

/// The schedule being built: the placed steps and what the world looks like at any time.
pub(crate) struct Timeline<'a> {
    world: &'a Arc<World>,
    initial: &'a State,
    tips: Vec<String>,
    robot_ids: Vec<String>,
    /// Per robot: touch-link names of its tip.
    touch: Vec<Vec<String>>,
    steps: &'a [Step],
    placed: Vec<Placed>,
    /// Sampling step of the collision checks (s).
    dt: f64,
    /// Instants checked (for the stages' statistics).
    pub checks: usize,
}

impl<'a> Timeline<'a> {
    pub fn new(
        world: &'a Arc<World>,
        initial: &'a State,
        steps: &'a [Step],
        dt: f64,
    ) -> Result<Self, motion::scene::SceneError> {
        let robot_ids: Vec<String> = world.robot_ids().map(str::to_owned).collect();
        let mut tips = Vec::new();
        let mut touch = Vec::new();
        for r in &robot_ids {
            let tip = world.chain(r)?.tip().to_owned();
            touch.push(world.touch_links(r, &tip)?);
            tips.push(tip);
        }
        Ok(Timeline {
            world,
            initial,
            tips,
            robot_ids,
            touch,
            steps,
            placed: Vec::with_capacity(steps.len()),
            dt,
            checks: 0,
        })
    }

    /// The placed steps' times (index = step index).
    pub fn placed(&self) -> &[Placed] {
        &self.placed
    }

    fn horizon(&self) -> f64 {
        self.placed.iter().map(|p| p.end).fold(0.0, f64::max)
    }

    /// Places every step; `sequential` places each one after everything before it.
    pub fn place_all(
        &mut self,
        sequential: bool,
        task_starts: &[f64],
    ) -> Result<(), motion::scene::SceneError> {
        let mut barrier = 0.0f64;
        for i in 0..self.steps.len() {
            let step = &self.steps[i];
            let mut ready = task_starts[step.task].max(barrier);
            for &d in &step.deps {
                ready = ready.max(self.placed[d].end);
            }
            if step.arm != NO_ARM
                && let Some(prev) = (0..i).rev().find(|&j| self.steps[j].arm == step.arm)
            {
                ready = ready.max(self.placed[prev].end);
            }
            let horizon = self.horizon();
            if sequential {
                ready = ready.max(horizon);
            }
            let placed = match &step.what {
                StepKind::BaseMove { .. } | StepKind::Change { .. } => {
                    barrier = ready.max(horizon);
                    Placed {
                        start: barrier,
                        end: barrier,
                    }
                }
                StepKind::Event { wait, .. } => Placed {
                    start: ready,
                    end: ready + wait,
                },
                StepKind::Wait { duration } => Placed {
                    start: ready,
                    end: ready + duration,
                },
                StepKind::Motion { trajectory, .. } => {
                    let d = trajectory.duration();
                    let mut candidates: Vec<f64> = std::iter::once(ready)
                        .chain(self.placed.iter().map(|p| p.end).filter(|&e| e > ready))
                        .filter(|&t| t <= horizon)
                        .collect();
                    candidates.sort_by(f64::total_cmp);
                    candidates.dedup();
                    let mut chosen = ready.max(horizon);
                    for t in candidates {
                        if t >= horizon {
                            break;
                        }
                        if self.fits(i, t, d)? {
                            chosen = t;
                            break;
                        }
                    }
                    Placed {
                        start: chosen,
                        end: chosen + d,
                    }
                }
            };
            self.placed.push(placed);
        }
        Ok(())
    }

    /// Whether motion `i` starting at `t0` keeps the world valid until everything placed
    /// has ended. Only its arm (and what it holds) is checked: the steps placed before it are
    /// free of each other at every instant (each was checked against all placed before it,
    /// and an arm's rest after its last step was part of that), so a collision the new motion
    /// brings in involves its arm; [`Scene::is_valid`] checks that arm, and the object it holds,
    /// against everything else.
    fn fits(&mut self, i: usize, t0: f64, d: f64) -> Result<bool, motion::scene::SceneError> {
        let until = (t0 + d).max(self.horizon());
        let n = ((until - t0) / self.dt).ceil().max(1.0) as usize;
        let mut scene = Scene::new(self.world.clone(), self.initial.clone())?;
        for k in 0..=n {
            let t = (t0 + k as f64 * self.dt).min(until);
            let (state, touches) = self.state_at(t, Some((i, t0)))?;
            let world = self.world_at(t, Some((i, t0)));
            if Arc::ptr_eq(scene.world(), world) {
                scene.set_state(state)?;
            } else {
                scene = Scene::new(world.clone(), state)?;
            }
            self.checks += 1;
            if !self.valid(&scene, &touches, self.steps[i].arm)? {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Whether robot `r` (and what it holds) collides with nothing but the objects the hands
    /// in `touches` may touch.
    fn valid(
        &self,
        scene: &Scene,
        touches: &[(usize, usize)],
        r: usize,
    ) -> Result<bool, motion::scene::SceneError> {
        if let Some(id) = self.robot_ids.get(r) {
            let q = scene.configuration(id)?.to_vec();
            if scene.is_valid(id, &q)? {
                return Ok(true);
            }
            let pairs = scene.colliding_pairs(id, &q)?;
            let allowed = |a: &Body, b: &Body| {
                touches.iter().any(|&(tr, o)| {
                    let obj = Body::Object(self.object_id(o));
                    let hand =
                        |x: &Body| matches!(x, Body::Link { robot, link } if *robot == self.robot_ids[tr] && self.touch[tr].contains(link));
                    (*a == obj && hand(b)) || (*b == obj && hand(a))
                })
            };
            // Joint limits are never exceeded by construction (IK and planners keep them), so
            // an invalid state with only allowed pairs is valid.
            if pairs.is_empty() || pairs.iter().any(|(a, b)| !allowed(a, b)) {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The world at time `t`: the last obstacle event's that has happened by then.
    fn world_at(&self, t: f64, extra: Option<(usize, f64)>) -> &Arc<World> {
        let count = self.placed.len() + usize::from(extra.is_some());
        (0..count)
            .rev()
            .find_map(|j| match &self.steps[j].what {
                StepKind::Change {
                    world: Some((w, _)),
                    ..
                } if self.interval(j, extra).end <= t => Some(w),
                _ => None,
            })
            .unwrap_or(self.world)
    }

    fn object_id(&self, o: usize) -> String {
        self.world
            .object_ids()
            .nth(o)
            .unwrap_or_default()
            .to_owned()
    }

    /// Step `j`'s interval: placed, or `extra` (step `i` tried at `t0`).
    fn interval(&self, j: usize, extra: Option<(usize, f64)>) -> Placed {
        match extra {
            Some((i, t0)) if i == j => {
                let d = match &self.steps[i].what {
                    StepKind::Motion { trajectory, .. } => trajectory.duration(),
                    StepKind::Event { wait, .. } => *wait,
                    StepKind::Wait { duration } => *duration,
                    StepKind::BaseMove { .. } | StepKind::Change { .. } => 0.0,
                };
                Placed {
                    start: t0,
                    end: t0 + d,
                }
            }
            _ => self.placed[j],
        }
    }

    /// Arm `r`'s configuration at `t` (None: still at its start), from the steps `..count`.
    fn config_at(
        &self,
        r: usize,
        t: f64,
        count: usize,
        extra: Option<(usize, f64)>,
    ) -> Result<Option<Vec<f64>>, motion::scene::SceneError> {
        let last = (0..count).rev().find(|&j| {
            self.steps[j].arm == r
                && matches!(self.steps[j].what, StepKind::Motion { .. })
                && self.interval(j, extra).start <= t
        });
        let Some(j) = last else { return Ok(None) };
        let StepKind::Motion { trajectory, .. } = &self.steps[j].what else {
            unreachable!("filtered to motions")
        };
        let local = (t - self.interval(j, extra).start).min(trajectory.duration());
        trajectory
            .position_at(local)
            .map(Some)
            .map_err(|e| motion::scene::SceneError::InvalidArgument(e.to_string()))
    }

    /// The window in which motion `j`'s arm may touch the motion's `touch` object: a pick or
    /// handover from its start until the arm's next grasp event; a retreat from the arm's
    /// previous grasp event (the release) until its end.
    fn touch_window(&self, j: usize, count: usize, extra: Option<(usize, f64)>) -> (f64, f64) {
        let step = &self.steps[j];
        let p = self.interval(j, extra);
        let is_event = |k: usize| {
            self.steps[k].arm == step.arm && matches!(self.steps[k].what, StepKind::Event { .. })
        };
        if let StepKind::Motion {
            kind: MotionKindJson::Retreat,
            ..
        } = step.what
        {
            let from = (0..j)
                .rev()
                .find(|&k| is_event(k))
                .map_or(p.start, |k| self.interval(k, extra).end);
            return (from.min(p.start), p.end);
        }
        let until = (j + 1..count)
            .find(|&k| is_event(k))
            .map_or(f64::INFINITY, |k| self.interval(k, extra).end);
        (p.start, until)
    }

    /// The world at time `t` from the placed steps (and `extra`: step `i`, the next one,
    /// placed at `t0`), and the (robot, object) touches allowed then.
    pub fn state_at(
        &self,
        t: f64,
        extra: Option<(usize, f64)>,
    ) -> Result<(State, Vec<(usize, usize)>), motion::scene::SceneError> {
        let count = self.placed.len() + usize::from(extra.is_some());
        let mut state = self.initial.clone();
        for r in 0..self.robot_ids.len() {
            if let Some(q) = self.config_at(r, t, count, extra)? {
                state.set_configuration(self.world, &self.robot_ids[r], &q)?;
            }
        }
        let mut touches = Vec::new();
        let mut events: Vec<(f64, usize)> = Vec::new();
        for j in 0..count {
            match &self.steps[j].what {
                StepKind::Motion { touch: Some(o), .. } => {
                    let (a, b) = self.touch_window(j, count, extra);
                    if a <= t && t <= b {
                        touches.push((self.steps[j].arm, *o));
                    }
                }
                StepKind::Motion { .. } | StepKind::Wait { .. } => {}
                StepKind::BaseMove { step } => {
                    if self.interval(j, extra).end <= t {
                        state.set_step(self.world, *step);
                    }
                }
                StepKind::Change { bases, objects, .. } => {
                    if self.interval(j, extra).end <= t {
                        for (r, p) in bases {
                            state.set_base_pose(self.world, &self.robot_ids[*r], *p)?;
                        }
                        for (o, p) in objects {
                            state.set_object_pose(self.world, &self.object_id(*o), *p)?;
                        }
                    }
                }
                StepKind::Event { .. } => {
                    let end = self.interval(j, extra).end;
                    if end <= t {
                        events.push((end, j));
                    }
                }
            }
        }
        events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (te, j) in events {
            let step = &self.steps[j];
            let StepKind::Event {
                object,
                action,
                object_in_link,
                ..
            } = &step.what
            else {
                continue;
            };
            let oid = self.object_id(*object);
            let robot = &self.robot_ids[step.arm];
            match action {
                GraspAction::Attach => state.attach(
                    self.world,
                    &oid,
                    robot,
                    &self.tips[step.arm],
                    *object_in_link,
                )?,
                GraspAction::Detach
                    if state
                        .holder(self.world, &oid)?
                        .is_none_or(|(h, _)| h != *robot) =>
                {
                    // A giver letting go after the taker took hold.
                }
                GraspAction::Detach => {
                    // Released where the holder's hand was at the event.
                    let mut at_release = state.clone();
                    if let Some(q) = self.config_at(step.arm, te, count, extra)? {
                        at_release.set_configuration(self.world, robot, &q)?;
                    }
                    let pose = at_release.object_pose(self.world, &oid)?;
                    state.detach(self.world, &oid)?;
                    state.set_object_pose(self.world, &oid, pose)?;
                }
            }
        }
        Ok((state, touches))
    }
}
