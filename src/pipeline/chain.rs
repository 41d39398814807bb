//! One task through a chain of arms: the grasps each arm holds with, the meet points between
//! consecutive arms (meetpoint, the motion scene as the clearance check), and the thesis's
//! primitive tasks of every arm, planned one after another in a state that moves on
//! (transit, pick, transfer, handover, place, retreat).
use std::collections::HashMap;
use std::sync::Arc;

use meetpoint::{Arm, CollisionCheck, HandoverProblem, HandoverState, MeetpointOptions, Relation};
use motion::multi::{MotionKind, Move, PrioritisedOptions, plan_prioritised};
use motion::scene::{Body, Scene, State, World};
use motion::timing::{Acceleration, TimingLimits, Trajectory};
use motion::{Path, PlannerConfig};
use nalgebra::{Isometry3, Translation3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::PlanError;
use super::schedule::{Step, StepKind};
use crate::graph::ArmInfo;
use crate::planfile::{GraspAction, MotionKindJson};
use crate::scenario::{PlanSettings, Scenario};

/// Meet points asked for when the best one's legs fail.
const MEETPOINT_ALTERNATIVES: usize = 3;

/// Candidates the meet-point search refines at most per grasp pair.
const MEETPOINT_CANDIDATES: usize = 16;

/// A meet point as the plan records it.
#[derive(Debug, Clone)]
pub(crate) struct ChosenMeetPoint {
    pub from: usize,
    pub to: usize,
    pub object: Isometry3<f64>,
    pub q_from: Vec<f64>,
    pub q_to: Vec<f64>,
    pub grasp_from: String,
    pub grasp_to: String,
}

/// A grasp an arm holds with: its id and the tool pose in the object's frame.
#[derive(Debug, Clone)]
pub(crate) struct Grasp {
    pub id: String,
    pub pose: Isometry3<f64>,
}

/// Everything the legs of one task need.
pub(crate) struct Context<'a> {
    /// The world: replaced when a scripted event adds an obstacle (`relay run`).
    pub world: Arc<World>,
    /// The scenario file (for errors).
    pub scenario_path: std::path::PathBuf,
    /// The arms at the current step (bases move with the dynamic SSG).
    pub arms: Vec<ArmInfo>,
    pub settings: &'a PlanSettings,
    pub config: &'a PlannerConfig,
    pub limits: &'a [TimingLimits],
    pub seed: u64,
    /// Each robot's start configuration (empty when the scenario gives none): an IK seed
    /// after the caller's, since far from it a local solver may miss a pose the arm reaches
    /// from home.
    pub starts: Vec<Vec<f64>>,
    /// Worlds in which a robot's hand may touch an object: (robot, object) → world.
    pub touch_worlds: HashMap<(usize, usize), Arc<World>>,
    /// Motion-planning queries that may still fail before every further one fails at once
    /// (`None`: no limit). `relay run` bounds the work spent on one action this way: each
    /// failing query can take the planner's whole time limit.
    pub failure_budget: Option<usize>,
    /// Motion-planning time (s) and meet-point time (s) spent.
    pub motion_s: f64,
    pub meetpoint_s: f64,
    pub calls: u64,
}

/// The outcome of planning one task through one chain.
pub(crate) struct TaskLegs {
    pub steps: Vec<Step>,
    pub meet_points: Vec<ChosenMeetPoint>,
    pub end: State,
    /// The grasp the last arm holds the object with ([`Finish::Hold`]).
    pub held: Option<Grasp>,
}

/// How the object leaves a chain.
#[derive(Debug, Clone)]
pub(crate) enum Finish {
    /// The last arm puts it at this pose and backs off.
    Place(Isometry3<f64>),
    /// The last arm keeps it; it should be able to hold it at this pose later, if given
    /// (its grasp is chosen so).
    Hold(Option<Isometry3<f64>>),
}

impl<'a> Context<'a> {
    /// A context for `scenario`'s arms `arms` (at the current step), no time spent yet.
    pub(crate) fn new(
        scenario: &'a Scenario,
        world: &Arc<World>,
        arms: Vec<ArmInfo>,
        config: &'a PlannerConfig,
        limits: &'a [TimingLimits],
        seed: u64,
    ) -> Context<'a> {
        Context {
            world: world.clone(),
            scenario_path: scenario.path.clone(),
            arms,
            settings: &scenario.plan,
            config,
            limits,
            seed,
            starts: scenario
                .robots
                .iter()
                .map(|r| r.start.clone().unwrap_or_default())
                .collect(),
            touch_worlds: HashMap::new(),
            failure_budget: None,
            motion_s: 0.0,
            meetpoint_s: 0.0,
            calls: 0,
        }
    }
}

fn id_of_object(world: &World, o: usize) -> String {
    world.object_ids().nth(o).unwrap_or_default().to_owned()
}

fn id(world: &World, r: usize) -> String {
    world.robot_ids().nth(r).unwrap_or_default().to_owned()
}

impl Context<'_> {
    pub(crate) fn robot(&self, r: usize) -> String {
        id(&self.world, r)
    }

    fn tip(&self, r: usize) -> Result<String, PlanError> {
        Ok(self.world.chain(&self.robot(r))?.tip().to_owned())
    }

    /// The world where robot `r`'s hand may touch object `o`.
    fn touch_world(&mut self, r: usize, o: usize) -> Result<Arc<World>, PlanError> {
        if let Some(w) = self.touch_worlds.get(&(r, o)) {
            return Ok(w.clone());
        }
        let robot = self.robot(r);
        let tip = self.tip(r)?;
        let object = self
            .world
            .object_ids()
            .nth(o)
            .unwrap_or_default()
            .to_owned();
        let mut w = (*self.world).clone();
        for link in self.world.touch_links(&robot, &tip)? {
            w.allow_collision(&Body::Object(object.clone()), &Body::link(&robot, link))?;
        }
        let w = Arc::new(w);
        self.touch_worlds.insert((r, o), w.clone());
        Ok(w)
    }

    fn timed(&self, r: usize, path: &Path) -> Result<Trajectory, PlanError> {
        Trajectory::from_path(path, &self.limits[r], 1.0)
            .map_err(|e| PlanError::Internal(format!("robot '{}': {e}", self.robot(r))))
    }

    /// Chain-tip target in the world for a tool pose.
    fn tip_target(&self, r: usize, tool_pose: &Isometry3<f64>) -> Isometry3<f64> {
        tool_pose * self.arms[r].tool.inverse()
    }

    /// A joint vector reaching `tool_pose` (world) that `valid` accepts: IK from `seeds`, then
    /// from seeded random joint vectors.
    fn ik(
        &mut self,
        r: usize,
        tool_pose: &Isometry3<f64>,
        seeds: &[Vec<f64>],
        valid: &dyn Fn(&[f64]) -> bool,
    ) -> Result<Option<Vec<f64>>, PlanError> {
        use kinematics::Kinematics;
        let robot = self.robot(r);
        let chain = self.world.chain(&robot)?;
        let bounds = self.world.joint_bounds(&robot)?;
        let local = self.arms[r].base.inverse() * self.tip_target(r, tool_pose);
        self.calls += 1;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ (self.calls << 20));
        let mut tries: Vec<Vec<f64>> = seeds.to_vec();
        let given = tries.len();
        if let Some(home) = self
            .starts
            .get(r)
            .filter(|h| !h.is_empty() && !seeds.contains(h))
        {
            tries.push(home.clone());
        }
        for _ in 0..12 {
            tries.push(bounds.sample(&mut rng));
        }
        for (i, s) in tries.iter().enumerate() {
            let attempts = if i < given { 20 } else { 5 };
            let Ok(mut q) =
                chain.inverse_restarts(&local, s, attempts, self.seed.wrapping_add(i as u64))
            else {
                continue;
            };
            wrap_into(&mut q, &bounds);
            if q.iter()
                .zip(bounds.lower().iter().zip(bounds.upper()))
                .all(|(v, (lo, hi))| v >= lo && v <= hi)
                && valid(&q)
            {
                return Ok(Some(q));
            }
        }
        Ok(None)
    }
}

/// Continuous joints (and any revolute value a turn outside): shifted by whole turns into
/// the planner's bounds (`[-π, π]` for continuous joints), which changes no pose.
fn wrap_into(q: &mut [f64], bounds: &motion::JointBounds) {
    use std::f64::consts::TAU;
    for (v, (lo, hi)) in q.iter_mut().zip(bounds.lower().iter().zip(bounds.upper())) {
        while *v > *hi && *v - TAU >= *lo {
            *v -= TAU;
        }
        while *v < *lo && *v + TAU <= *hi {
            *v += TAU;
        }
    }
}

/// The tool pose backed off `d` along its own −z (the approach axis).
fn backed_off(tool: &Isometry3<f64>, d: f64) -> Isometry3<f64> {
    tool * Translation3::new(0.0, 0.0, -d)
}

/// A leg's failure: which arm (or arm pair), which primitive task, why.
#[derive(Debug, Clone, PartialEq)]
pub struct LegFailure {
    /// The arm, or `giver→taker` for a handover.
    pub arm: String,
    /// The primitive task (`pick`, `transfer to the meet point`, `handover`, ...).
    pub leg: String,
    /// Why it failed.
    pub why: String,
}

impl std::fmt::Display for LegFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}: {}", self.arm, self.leg, self.why)
    }
}

type LegResult<T> = Result<Result<T, LegFailure>, PlanError>;

/// The sequence being built for one task: steps and the state they leave.
struct Builder<'c, 'a> {
    cx: &'c mut Context<'a>,
    task: usize,
    object: usize,
    object_id: String,
    state: State,
    steps: Vec<Step>,
    /// Step index offset in the whole plan (deps are global indices).
    offset: usize,
}

impl<'c, 'a> Builder<'c, 'a> {
    /// A builder for task `task` moving object `object`, from `state`, numbering its steps
    /// from `offset`.
    fn new(
        cx: &'c mut Context<'a>,
        task: usize,
        object: usize,
        state: &State,
        offset: usize,
    ) -> Self {
        let object_id = id_of_object(&cx.world, object);
        Builder {
            cx,
            task,
            object,
            object_id,
            state: state.clone(),
            steps: Vec::new(),
            offset,
        }
    }

    fn scene(&self) -> Result<Scene, PlanError> {
        Ok(Scene::new(self.cx.world.clone(), self.state.clone())?)
    }

    fn touch_scene(&mut self, r: usize) -> Result<Scene, PlanError> {
        let w = self.cx.touch_world(r, self.object)?;
        Ok(Scene::new(w, self.state.clone())?)
    }

    fn q(&self, r: usize) -> Result<Vec<f64>, PlanError> {
        Ok(self
            .state
            .configuration(&self.cx.world, &self.cx.robot(r))?
            .to_vec())
    }

    fn push(&mut self, arm: usize, deps: Vec<usize>, what: StepKind) -> usize {
        self.steps.push(Step {
            arm,
            task: self.task,
            deps,
            what,
        });
        self.offset + self.steps.len() - 1
    }

    /// A joint vector of arm `r` reaching `tool_pose` that is valid in `scene` (IK seeded at
    /// `seed`, then at random), or the leg's failure: no collision-free IK solution `where_`.
    fn ik_in(
        &mut self,
        r: usize,
        tool_pose: &Isometry3<f64>,
        seed: &[f64],
        scene: &Scene,
        leg: impl Into<String>,
        where_: &str,
    ) -> LegResult<Vec<f64>> {
        let robot = self.cx.robot(r);
        let found = self.cx.ik(r, tool_pose, &[seed.to_vec()], &|q| {
            scene.is_valid(&robot, q).unwrap_or(false)
        })?;
        if let Some(q) = found {
            return Ok(Ok(q));
        }
        // Say what is in the way when the pose is reachable at all.
        let any = self.cx.ik(r, tool_pose, &[seed.to_vec()], &|_| true)?;
        let what = match any.map(|q| scene.colliding_pairs(&robot, &q)).transpose()? {
            Some(pairs) if !pairs.is_empty() => format!(
                " (a solution found without collision checks has {})",
                pairs
                    .iter()
                    .take(3)
                    .map(|(a, b)| format!("{a} touching {b}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Some(_) => String::new(),
            None => " (no IK solution at all)".to_owned(),
        };
        Ok(Err(LegFailure {
            arm: robot,
            leg: leg.into(),
            why: format!("no collision-free IK solution {where_}{what}"),
        }))
    }

    /// A planned motion of arm `r` to `goal` (prioritised: other arms in the way retreat).
    fn planned(
        &mut self,
        r: usize,
        goal: &[f64],
        kind: MotionKindJson,
        holding: bool,
        retreats: bool,
        leg: &str,
    ) -> LegResult<usize> {
        let robot = self.cx.robot(r);
        if self.cx.failure_budget == Some(0) {
            return Ok(Err(LegFailure {
                arm: robot,
                leg: leg.into(),
                why: "not planned: this action's failed motion queries reached their limit".into(),
            }));
        }
        let scene = self.scene()?;
        let options = PrioritisedOptions {
            retreats,
            seed: self.cx.seed.wrapping_add(self.cx.calls),
            ..PrioritisedOptions::default()
        };
        let mut config = self.cx.config.clone();
        config.seed = self.cx.config.seed.wrapping_add(self.cx.calls);
        self.cx.calls += 1;
        let began = std::time::Instant::now();
        let out = plan_prioritised(
            &scene,
            &[Move::joints(&robot, goal.to_vec())],
            &options,
            &config,
        )?;
        self.cx.motion_s += began.elapsed().as_secs_f64();
        if let Some(f) = &out.failure {
            if let Some(b) = &mut self.cx.failure_budget {
                *b = b.saturating_sub(1);
            }
            let start = scene.configuration(&robot)?.to_vec();
            let mut why = format!("{f:?}");
            if !scene.is_valid(&robot, &start)? {
                let pairs = scene.colliding_pairs(&robot, &start)?;
                why = format!(
                    "the start collides: {}",
                    pairs
                        .iter()
                        .map(|(a, b)| format!("{a} with {b}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            return Ok(Err(LegFailure {
                arm: robot,
                leg: leg.into(),
                why,
            }));
        }
        let mut last = usize::MAX;
        for m in &out.motions {
            let mr = self
                .cx
                .world
                .robot_ids()
                .position(|x| x == m.robot)
                .expect("a scene robot");
            let trajectory = self.cx.timed(mr, &m.path)?;
            let (k, object) = match m.kind {
                MotionKind::Retreat => (MotionKindJson::Retreat, None),
                MotionKind::Motion => (kind, holding.then(|| self.object_id.clone())),
            };
            last = self.push(
                mr,
                Vec::new(),
                StepKind::Motion {
                    kind: k,
                    object,
                    touch: None,
                    trajectory,
                },
            );
        }
        self.state = out.end;
        Ok(Ok(last))
    }

    /// A straight joint-space motion of arm `r` from where it stands to `goal`, checked in
    /// the scene where its hand may touch the task's object.
    fn straight(
        &mut self,
        r: usize,
        goal: &[f64],
        kind: MotionKindJson,
        holding: bool,
        deps: Vec<usize>,
        leg: &str,
    ) -> LegResult<usize> {
        let robot = self.cx.robot(r);
        let start = self.q(r)?;
        let scene = self.touch_scene(r)?;
        let res = self.cx.world.edge_resolution();
        if scene.check_motion(&robot, &start, goal, res)? != motion::MotionCheck::Valid {
            return Ok(Err(LegFailure {
                arm: robot,
                leg: leg.into(),
                why: "the straight approach collides".into(),
            }));
        }
        let mut flat = start.clone();
        flat.extend_from_slice(goal);
        let path = Path::from_flat(start.len(), flat).expect("two states");
        let trajectory = self.cx.timed(r, &path)?;
        let i = self.push(
            r,
            deps,
            StepKind::Motion {
                kind,
                object: Some(self.object_id.clone()),
                touch: Some(self.object),
                trajectory,
            },
        );
        let _ = holding;
        self.state.set_configuration(&self.cx.world, &robot, goal)?;
        Ok(Ok(i))
    }

    fn event(
        &mut self,
        r: usize,
        action: GraspAction,
        grasp: &Grasp,
        wait: f64,
        deps: Vec<usize>,
    ) -> Result<usize, PlanError> {
        let robot = self.cx.robot(r);
        let tip = self.cx.tip(r)?;
        let object_in_link = self.cx.arms[r].tool * grasp.pose.inverse();
        match action {
            GraspAction::Attach => {
                self.state.attach(
                    &self.cx.world,
                    &self.object_id,
                    &robot,
                    &tip,
                    object_in_link,
                )?;
            }
            // At a handover the taker has already taken hold: the giver's release leaves
            // the object with the taker.
            GraspAction::Detach => {
                let holder = self.state.holder(&self.cx.world, &self.object_id)?;
                if holder.is_some_and(|(h, _)| h == robot) {
                    self.state.detach(&self.cx.world, &self.object_id)?;
                }
            }
        }
        Ok(self.push(
            r,
            deps,
            StepKind::Event {
                object: self.object,
                action,
                grasp: grasp.id.clone(),
                tool_in_object: grasp.pose,
                object_in_link,
                wait,
            },
        ))
    }
}

/// The object's grasps as the pipeline uses them; an object with one grasp also offers
/// the taker's side of the facing relation (`<id>/facing`) for handovers.
fn grasp_options(grasps: &[(String, Isometry3<f64>)], gap: f64) -> Result<Vec<Grasp>, PlanError> {
    let mut out: Vec<Grasp> = grasps
        .iter()
        .map(|(id, pose)| Grasp {
            id: id.clone(),
            pose: *pose,
        })
        .collect();
    if let [(id, pose)] = grasps {
        let rel = Relation::facing(*pose, gap).map_err(|e| PlanError::Internal(e.to_string()))?;
        out.push(Grasp {
            id: format!("{id}/facing"),
            pose: rel.taker_grasp,
        });
    }
    Ok(out)
}

/// Whether arm `r` can hold object `object` at `pose` with some grasp (or with `only`): a collision-free IK
/// solution with the hand allowed to touch the object (the object resting there, or held
/// by the arm at the goal). The SSG's reach spheres only bound the workspace; this is the
/// real test of the thesis's `ArmSet_init` / `ArmSet_goal` membership.
pub(crate) fn can_hold_at(
    cx: &mut Context<'_>,
    state: &State,
    r: usize,
    object: usize,
    pose: &Isometry3<f64>,
    only: Option<&Grasp>,
) -> Result<bool, PlanError> {
    let object_id = cx
        .world
        .object_ids()
        .nth(object)
        .unwrap_or_default()
        .to_owned();
    let grasps: Vec<(String, Isometry3<f64>)> = match only {
        Some(g) => vec![(g.id.clone(), g.pose)],
        None => cx.world.grasps(&object_id)?.to_vec(),
    };
    let world = cx.touch_world(r, object)?;
    let robot = cx.robot(r);
    let mut st = state.clone();
    if st.holder(&world, &object_id)?.is_some() {
        st.detach(&world, &object_id)?;
    }
    st.set_object_pose(&world, &object_id, *pose)?;
    let scene = Scene::new(world, st)?;
    let here = scene.configuration(&robot)?.to_vec();
    for (_, g) in &grasps {
        let tool = pose * g;
        if cx
            .ik(r, &tool, std::slice::from_ref(&here), &|q| {
                scene.is_valid(&robot, q).unwrap_or(false)
            })?
            .is_some()
        {
            return Ok(true);
        }
    }
    Ok(false)
}

/// Whether a meet point exists at which arm `giver`, holding `object` with one of its grasps,
/// hands it to arm `taker` holding it with another (`state`: where everything is; the meet
/// point search's collision check sees it all).
pub(crate) fn can_hand_over(
    cx: &mut Context<'_>,
    state: &State,
    giver: usize,
    taker: usize,
    object: usize,
) -> Result<bool, PlanError> {
    let grasps = grasps_of(cx, object)?;
    let mut b = Builder::new(cx, 0, object, state, 0);
    for g in &grasps {
        for t in grasps.iter().filter(|t| t.id != g.id) {
            if !meet_points_of(&mut b, giver, taker, g, t, 1)?.is_empty() {
                return Ok(true);
            }
        }
    }
    Ok(false)
}

/// Whether arm `r` can put `object` down at `goal` holding it with `g`: it can hold it there
/// and above it (backed off along the grasp's approach axis), as the place leg needs.
pub(crate) fn can_place(
    cx: &mut Context<'_>,
    state: &State,
    r: usize,
    object: usize,
    goal: &Isometry3<f64>,
    g: &Grasp,
) -> Result<bool, PlanError> {
    let above =
        goal * g.pose * Translation3::new(0.0, 0.0, -cx.settings.approach) * g.pose.inverse();
    Ok(can_hold_at(cx, state, r, object, goal, Some(g))?
        && can_hold_at(cx, state, r, object, &above, Some(g))?)
}

/// Plans task `task` (object `object`, goal `goal`) through `chain` from `state`: every
/// grasp assignment in turn, and at each handover the meet points in order, until one set of
/// legs is complete. Steps are numbered from `offset`.
///
/// `held`: the first arm already holds the object with this grasp (no pick). `finish`: the
/// last arm places it, or keeps it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan_task(
    cx: &mut Context<'_>,
    task: usize,
    object: usize,
    held: Option<&Grasp>,
    finish: &Finish,
    chain: &[usize],
    state: &State,
    offset: usize,
    failures: &mut Vec<LegFailure>,
) -> Result<Option<TaskLegs>, PlanError> {
    let object_id = cx
        .world
        .object_ids()
        .nth(object)
        .unwrap_or_default()
        .to_owned();
    let grasps = cx.world.grasps(&object_id)?.to_vec();
    if grasps.is_empty() {
        return Err(PlanError::Scenario(crate::scenario::ScenarioError {
            file: cx.scenario_path.clone(),
            place: format!("objects (object '{object_id}')"),
            message: "the object has no grasps: give it `grasps` (tool poses in its frame)".into(),
        }));
    }
    let options = grasp_options(&grasps, cx.settings.handover_gap)?;
    // The first arm's grasps: the one it holds with, or every grasp of the object — for a
    // single arm that keeps the object, those it can later put it down at `then` with (all,
    // when none can).
    let firsts: Vec<Grasp> = match (held, finish) {
        (Some(g), _) => vec![g.clone()],
        (None, Finish::Hold(Some(then))) if chain.len() == 1 => {
            let mut good = Vec::new();
            let mut rest = Vec::new();
            for g in options.iter().take(grasps.len()) {
                if can_place(cx, state, chain[0], object, then, g)? {
                    good.push(g.clone());
                } else {
                    rest.push(g.clone());
                }
            }
            // A grasp it could not put the object down with later only when none can.
            if good.is_empty() { rest } else { good }
        }
        (None, _) => options.iter().take(grasps.len()).cloned().collect(),
    };
    for first in firsts {
        let mut b = Builder::new(cx, task, object, state, offset);
        match legs(&mut b, finish, chain, &options, first, held.is_some())? {
            Ok((meet_points, last)) => {
                return Ok(Some(TaskLegs {
                    steps: b.steps,
                    meet_points,
                    end: b.state,
                    held: matches!(finish, Finish::Hold(_)).then_some(last),
                }));
            }
            Err(f) => failures.push(f),
        }
    }
    Ok(None)
}

/// The legs of one chain, the first arm picking with `first` (or already holding the object
/// with it: `holding`); at each handover the taker's grasp is the first of the other grasps
/// that gives a meet point whose legs plan (the last arm's, when it places, only among those
/// it can place with). Returns the meet points and the last arm's grasp.
fn legs(
    b: &mut Builder<'_, '_>,
    finish: &Finish,
    chain: &[usize],
    options: &[Grasp],
    first: Grasp,
    holding: bool,
) -> LegResult<(Vec<ChosenMeetPoint>, Grasp)> {
    let mut grasps: Vec<Grasp> = vec![first];
    let keeps = chain.len() == 1 && matches!(finish, Finish::Hold(_));
    if !holding && let Err(f) = pick(b, chain[0], &grasps[0], keeps)? {
        return Ok(Err(f));
    }

    // 2. Handovers.
    let mut meet_points = Vec::new();
    for k in 0..chain.len() - 1 {
        let (giver, taker) = (chain[k], chain[k + 1]);
        let held = grasps[k].clone();
        let last_taker = k + 2 == chain.len();
        let mut done = None;
        let mut why = Vec::new();
        // Hands facing each other first: the taker's approach axis most nearly opposite the
        // giver's, in the object's frame (the thesis's handover relation).
        let mut candidates: Vec<&Grasp> = options.iter().filter(|g| g.id != held.id).collect();
        let axis = |g: &Grasp| g.pose.rotation * nalgebra::Vector3::z();
        candidates.sort_by(|a, b| {
            axis(a)
                .dot(&axis(&held))
                .total_cmp(&axis(b).dot(&axis(&held)))
        });
        // A last taker that keeps the object: the grasps it can put it down with later.
        if let (true, Finish::Hold(Some(then))) = (last_taker, finish) {
            let mut good = Vec::new();
            let mut rest = Vec::new();
            for g in candidates {
                if can_place(b.cx, &b.state, taker, b.object, then, g)? {
                    good.push(g);
                } else {
                    rest.push(g);
                }
            }
            // A grasp it could not put the object down with later only when none can: a
            // relay that ends with it only moves the failure to the next action.
            candidates = if good.is_empty() { rest } else { good };
        }
        for g_taker in candidates {
            // The last taker must be able to hold it at the goal and above it (backed off).
            if let (true, Finish::Place(goal)) = (last_taker, finish)
                && !can_place(b.cx, &b.state, taker, b.object, goal, g_taker)?
            {
                why.push(format!(
                    "{} cannot place with grasp '{}'",
                    b.cx.robot(taker),
                    g_taker.id
                ));
                continue;
            }
            let mut mps = meet_points_of(b, giver, taker, &held, g_taker, 1)?;
            if mps.is_empty() {
                why.push(format!(
                    "no meet point with grasps '{}' / '{}'",
                    held.id, g_taker.id
                ));
                continue;
            }
            let mut k = 0;
            loop {
                if k == 1 {
                    let first = mps[0].position();
                    let more =
                        meet_points_of(b, giver, taker, &held, g_taker, MEETPOINT_ALTERNATIVES)?;
                    mps.extend(
                        more.into_iter()
                            .filter(|m| (m.position() - first).norm() > 1e-6),
                    );
                }
                if k >= mps.len() {
                    break;
                }
                let mp = mps[k].clone();
                k += 1;
                let saved = (b.state.clone(), b.steps.len());
                match handover(b, giver, taker, &held, g_taker, &mp)? {
                    Ok(ev) => {
                        done = Some((mp, ev, g_taker.clone()));
                        break;
                    }
                    Err(f) => {
                        why.push(f.to_string());
                        b.state = saved.0;
                        b.steps.truncate(saved.1);
                    }
                }
            }
            if done.is_some() {
                break;
            }
        }
        let Some((mp, ev, g_taker)) = done else {
            return Ok(Err(LegFailure {
                arm: format!("{}→{}", b.cx.robot(giver), b.cx.robot(taker)),
                leg: "handover".into(),
                why: format!("giver holding '{}': {}", held.id, why.join("; ")),
            }));
        };
        let _ = ev;
        meet_points.push(ChosenMeetPoint {
            from: giver,
            to: taker,
            object: mp.object,
            q_from: mp.q_giver.clone(),
            q_to: mp.q_taker.clone(),
            grasp_from: held.id.clone(),
            grasp_to: g_taker.id.clone(),
        });
        grasps.push(g_taker);
    }

    // 3. Last arm: place.
    let last = *chain.last().expect("a chain has an arm");
    let g = grasps[chain.len() - 1].clone();
    if let Finish::Place(goal) = finish
        && let Err(f) = place(b, last, &g, goal)?
    {
        return Ok(Err(f));
    }
    Ok(Ok((meet_points, g)))
}

/// Arm `r` picks the task's object with `grasp`: transit to the pre-grasp, a straight
/// approach, attach; `lift`: then a straight lift (world z, by the approach distance) with
/// the object, for an arm that keeps it.
fn pick(b: &mut Builder<'_, '_>, first: usize, grasp: &Grasp, lift: bool) -> LegResult<()> {
    let approach = b.cx.settings.approach;
    let object_pose = b.state.object_pose(&b.cx.world, &b.object_id)?;
    let grasps = [grasp.clone()];
    let grasp_tool = object_pose * grasps[0].pose;
    let here = b.q(first)?;
    let touch = b.touch_scene(first)?;
    let leg = format!("pick (grasp '{}')", grasps[0].id);
    let q_pick = match b.ik_in(first, &grasp_tool, &here, &touch, leg, "at the grasp")? {
        Ok(q) => q,
        Err(f) => return Ok(Err(f)),
    };
    let scene = b.scene()?;
    let pre = backed_off(&grasp_tool, approach);
    let q_pre = match b.ik_in(first, &pre, &q_pick, &scene, "pick", "at the pre-grasp")? {
        Ok(q) => q,
        Err(f) => return Ok(Err(f)),
    };
    if let Err(f) = b.planned(
        first,
        &q_pre,
        MotionKindJson::Transit,
        false,
        true,
        "transit to the object",
    )? {
        return Ok(Err(f));
    }
    let pick = match b.straight(first, &q_pick, MotionKindJson::Pick, false, vec![], "pick")? {
        Ok(i) => i,
        Err(f) => return Ok(Err(f)),
    };
    let wait = b.cx.settings.pick_wait;
    b.event(first, GraspAction::Attach, &grasps[0], wait, vec![pick])?;
    if lift {
        // Straight up with the object when the arm can (a planar arm cannot: it then holds
        // the object where it took it, and its next motion starts there).
        let up = Translation3::new(0.0, 0.0, approach) * grasp_tool;
        let scene = b.scene()?;
        if let Ok(q_up) = b.ik_in(first, &up, &q_pick, &scene, "pick", "lifting the object")? {
            let saved = (b.state.clone(), b.steps.len());
            if b.straight(first, &q_up, MotionKindJson::Transfer, true, vec![], "lift")?
                .is_err()
            {
                b.state = saved.0;
                b.steps.truncate(saved.1);
            }
        }
    }
    Ok(Ok(()))
}

/// Arm `last`, holding the task's object with `g`, puts it at `goal`: transfer to above the
/// goal, a straight descent, release, a straight retreat.
fn place(b: &mut Builder<'_, '_>, last: usize, g: &Grasp, goal: &Isometry3<f64>) -> LegResult<()> {
    let approach = b.cx.settings.approach;
    let place_tool = goal * g.pose;
    let here = b.q(last)?;
    // The object is held: its pose follows the arm, so validity is checked with it attached.
    let scene = b.scene()?;
    let q_place = match b.ik_in(
        last,
        &place_tool,
        &here,
        &scene,
        "place",
        "placing the object at its goal",
    )? {
        Ok(q) => q,
        Err(f) => return Ok(Err(f)),
    };
    let above = backed_off(&place_tool, approach);
    let q_preplace = match b.ik_in(last, &above, &q_place, &scene, "place", "above the goal")? {
        Ok(q) => q,
        Err(f) => return Ok(Err(f)),
    };
    if let Err(f) = b.planned(
        last,
        &q_preplace,
        MotionKindJson::Transfer,
        true,
        true,
        "transfer to the goal",
    )? {
        return Ok(Err(f));
    }
    let place = match b.straight(last, &q_place, MotionKindJson::Place, true, vec![], "place")? {
        Ok(i) => i,
        Err(f) => return Ok(Err(f)),
    };
    let wait = b.cx.settings.release_wait;
    b.event(last, GraspAction::Detach, g, wait, vec![place])?;
    if let Err(f) = b.straight(
        last,
        &q_preplace,
        MotionKindJson::Retreat,
        false,
        vec![],
        "retreat from the goal",
    )? {
        return Ok(Err(f));
    }
    Ok(Ok(()))
}

/// The meet points of a handover, best first (up to three, for alternatives).
fn meet_points_of(
    b: &mut Builder<'_, '_>,
    giver: usize,
    taker: usize,
    g_giver: &Grasp,
    g_taker: &Grasp,
    k: usize,
) -> Result<Vec<meetpoint::MeetPoint>, PlanError> {
    Ok(meet_points_explained(b, giver, taker, g_giver, g_taker, k)?.0)
}

/// [`meet_points_of`] with the search's explanation (empty when some were found).
fn meet_points_explained(
    b: &mut Builder<'_, '_>,
    giver: usize,
    taker: usize,
    g_giver: &Grasp,
    g_taker: &Grasp,
    k: usize,
) -> Result<(Vec<meetpoint::MeetPoint>, String), PlanError> {
    let began = std::time::Instant::now();
    let world = b.cx.touch_world(taker, b.object)?;
    let (gid, tid) = (b.cx.robot(giver), b.cx.robot(taker));
    let (gtip, ttip) = (b.cx.tip(giver)?, b.cx.tip(taker)?);
    let object_id = b.object_id.clone();
    let giver_in_link = b.cx.arms[giver].tool * g_giver.pose.inverse();
    let base_state = b.state.clone();
    let check = CollisionCheck(|s: &HandoverState<'_>| {
        let mut st = base_state.clone();
        let ok = st.set_configuration(&world, &gid, s.q_giver).is_ok()
            && st.set_configuration(&world, &tid, s.q_taker).is_ok()
            && st
                .attach(&world, &object_id, &gid, &gtip, giver_in_link)
                .is_ok();
        if !ok {
            return false;
        }
        let Ok(scene) = Scene::new(world.clone(), st) else {
            return false;
        };
        scene
            .is_valid_together(&[&gid, &tid], &[s.q_giver, s.q_taker])
            .unwrap_or(false)
    });
    let _ = ttip;
    let gchain = b.cx.world.chain(&gid)?;
    let tchain = b.cx.world.chain(&tid)?;
    let (ga, ta) = (&b.cx.arms[giver], &b.cx.arms[taker]);
    let to_err = |e: meetpoint::MeetpointError| PlanError::Internal(e.to_string());
    let garm = Arm::with_reach(gchain, ga.base, ga.tool, ga.reach).map_err(to_err)?;
    let tarm = Arm::with_reach(tchain, ta.base, ta.tool, ta.reach).map_err(to_err)?;
    let relation = Relation::from_grasps(g_giver.pose, g_taker.pose).map_err(to_err)?;
    let problem = HandoverProblem::new(garm, tarm, relation).with_clearance(&check);
    // Fewer candidates than the crate's default: a grasp pair without a meet point is common
    // here (the pipeline tries the pairs in turn), and the search refines every candidate
    // before it gives up.
    // Two seeds refined instead of the crate's one: the meet point shapes every later motion
    // and the schedule, which cost far more than the refinement (`RESULTS.md`).
    let options = MeetpointOptions {
        seed: b.cx.seed,
        max_candidates: MEETPOINT_CANDIDATES,
        refined_seeds: 2,
        // The crate's defaults before its speed work (issue 13: 1 seed, 4 evaluations), kept
        // here for the same reason.
        seeds_per_candidate: 2,
        max_evaluations: 60,
        ..MeetpointOptions::default()
    };
    let out = meetpoint::k_best(&problem, k, &options).map_err(to_err)?;
    b.cx.meetpoint_s += began.elapsed().as_secs_f64();
    let (gb, tb) = (
        b.cx.world.joint_bounds(&gid)?,
        b.cx.world.joint_bounds(&tid)?,
    );
    let mut out = out;
    for mp in &mut out.meet_points {
        wrap_into(&mut mp.q_giver, &gb);
        wrap_into(&mut mp.q_taker, &tb);
    }
    if out.is_none() {
        tracing::info!(giver = %gid, taker = %tid, "no meet point: {}", out.explanation);
    }
    let why = if out.is_none() {
        out.explanation.to_string()
    } else {
        String::new()
    };
    Ok((out.meet_points, why))
}

/// One handover: the giver carries the object to the meet point, the taker comes to its
/// pre-grasp there and approaches, takes hold, the giver lets go and backs off. Returns the
/// taker's attach step.
fn handover(
    b: &mut Builder<'_, '_>,
    giver: usize,
    taker: usize,
    g_giver: &Grasp,
    g_taker: &Grasp,
    mp: &meetpoint::MeetPoint,
) -> LegResult<usize> {
    let approach = b.cx.settings.approach;
    // Giver: carry to the meet point.
    let arrive = match b.planned(
        giver,
        &mp.q_giver,
        MotionKindJson::Transfer,
        true,
        true,
        "transfer to the meet point",
    )? {
        Ok(i) => i,
        Err(f) => return Ok(Err(f)),
    };
    // Taker: to its pre-grasp at the meet point (the giver stays: no retreats).
    let taker_tool = mp.object * g_taker.pose;
    let scene = b.scene()?;
    let pre = backed_off(&taker_tool, approach);
    let before = "before the meet point";
    let q_pre = match b.ik_in(taker, &pre, &mp.q_taker, &scene, "handover", before)? {
        Ok(q) => q,
        Err(f) => return Ok(Err(f)),
    };
    if let Err(f) = b.planned(
        taker,
        &q_pre,
        MotionKindJson::Transit,
        false,
        false,
        "transit to the meet point",
    )? {
        return Ok(Err(f));
    }
    let approach_step = match b.straight(
        taker,
        &mp.q_taker,
        MotionKindJson::Handover,
        false,
        vec![arrive],
        "handover approach",
    )? {
        Ok(i) => i,
        Err(f) => return Ok(Err(f)),
    };
    let wait = b.cx.settings.handover_wait;
    let attach = b.event(
        taker,
        GraspAction::Attach,
        g_taker,
        wait,
        vec![approach_step, arrive],
    )?;
    b.event(giver, GraspAction::Detach, g_giver, 0.0, vec![attach])?;
    // Giver: back off along its approach axis (an idle arm still in someone's way later
    // gets a retreat from the prioritised planner).
    let giver_tool = mp.object * g_giver.pose;
    let scene = b.touch_scene(giver)?;
    let back = backed_off(&giver_tool, approach);
    let off = "backing off the meet point";
    let q_back = match b.ik_in(giver, &back, &mp.q_giver, &scene, "retreat", off)? {
        Ok(q) => q,
        Err(f) => return Ok(Err(f)),
    };
    if let Err(f) = b.straight(
        giver,
        &q_back,
        MotionKindJson::Retreat,
        false,
        vec![],
        "retreat from the meet point",
    )? {
        return Ok(Err(f));
    }
    Ok(Ok(attach))
}

/// Arm `r` (holding nothing) goes back to `home` with a planned motion (a retreat that frees
/// the arms that work next), from `state`; `Ok(None)` when no path was found (it stays).
/// Steps are numbered from `offset`.
pub(crate) fn retreat_home(
    cx: &mut Context<'_>,
    task: usize,
    object: usize,
    r: usize,
    home: &[f64],
    state: &State,
    offset: usize,
) -> Result<Option<(Vec<Step>, State)>, PlanError> {
    let mut b = Builder::new(cx, task, object, state, offset);
    match b.planned(
        r,
        home,
        MotionKindJson::Retreat,
        false,
        true,
        "retreat home",
    )? {
        Ok(_) => Ok(Some((b.steps, b.state))),
        Err(_) => Ok(None),
    }
}

/// The meet points of one handover in `state`: `giver` holding `object` with `g_giver`, the
/// taker taking it with `g_taker`, up to `k`, best first, each verified (FK, limits,
/// clearance in the motion scene), or the search's explanation when there is none.
#[allow(clippy::too_many_arguments)]
pub(crate) fn handover_meet_points(
    cx: &mut Context<'_>,
    state: &State,
    object: usize,
    giver: usize,
    taker: usize,
    g_giver: &Grasp,
    g_taker: &Grasp,
    k: usize,
) -> Result<(Vec<meetpoint::MeetPoint>, String), PlanError> {
    let mut b = Builder::new(cx, 0, object, state, 0);
    meet_points_explained(&mut b, giver, taker, g_giver, g_taker, k)
}

/// The object's grasps with the facing relation's grasp for a single one (see
/// [`grasp_options`]).
pub(crate) fn grasps_of(cx: &Context<'_>, object: usize) -> Result<Vec<Grasp>, PlanError> {
    let id = cx
        .world
        .object_ids()
        .nth(object)
        .unwrap_or_default()
        .to_owned();
    grasp_options(cx.world.grasps(&id)?, cx.settings.handover_gap)
}

/// Timing limits per robot (scenario order).
pub(crate) fn timing_limits(
    scenario: &Scenario,
    world: &World,
) -> Result<Vec<TimingLimits>, PlanError> {
    scenario
        .robots
        .iter()
        .map(|r| {
            TimingLimits::from_chain(
                world.chain(&r.id)?,
                Acceleration::Uniform(scenario.plan.acceleration),
                scenario.plan.default_velocity,
            )
            .map_err(|e| {
                PlanError::Scenario(crate::scenario::ScenarioError {
                    file: scenario.path.clone(),
                    place: format!(
                        "robots[{}]",
                        scenario
                            .robots
                            .iter()
                            .position(|x| x.id == r.id)
                            .unwrap_or(0)
                    ),
                    message: format!("{e} (set [plan] default_velocity)"),
                })
            })
        })
        .collect()
}
