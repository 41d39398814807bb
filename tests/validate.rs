//! `relay validate` end to end on hand-written plans: two planar 3-link arms hand a ball from
//! one to the other (tests/data/planar_handover.toml). Every plan here is built without any
//! planning code: configurations from the planar arm's closed-form inverse kinematics (checked
//! against the scene's forward kinematics), joint-space straight lines at a constant speed,
//! grasp poses from the scenario's objects and the tool poses.

mod common;
use common::{relay, repo, stderr, stdout, temp_file};

use std::collections::HashMap;

use motion::scene::{Body, Scene};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use relay::planfile::{
    GraspAction, GraspEvent, MotionEntry, MotionKindJson, PlanFile, PoseJson, RobotEntry, Sample,
    Stages,
};
use relay::scenario::Scenario;

const SCENARIO: &str = "tests/data/planar_handover.toml";
/// Joint speed of the hand-written motions (the URDF allows 1 rad/s).
const SPEED: f64 = 0.8;
/// Seconds between two samples of a trajectory (plus its end).
const SAMPLE: f64 = 0.1;
/// How far the tool backs off along its x axis (the planar tool's approach axis).
const BACK_OFF: f64 = 0.065;
const WAIT: f64 = 0.5;

fn wrap(a: f64) -> f64 {
    let mut a = a;
    while a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    }
    while a < -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// The planar arm (0.3, 0.3, 0.15 m) standing at `base` with its tool at `tool` (world),
/// elbow on the positive side (q2 > 0).
fn ik(base: &Isometry3<f64>, tool: &Isometry3<f64>) -> Vec<f64> {
    let local = base.inverse() * tool;
    let (x, y) = (local.translation.x, local.translation.y);
    let phi = local.rotation.euler_angles().2;
    let (wx, wy) = (x - 0.15 * phi.cos(), y - 0.15 * phi.sin());
    let c2 = (wx * wx + wy * wy - 0.18) / 0.18;
    assert!(c2.abs() <= 1.0, "out of reach: {local}");
    let q2 = c2.acos();
    let q1 = wy.atan2(wx) - (0.3 * q2.sin()).atan2(0.3 + 0.3 * q2.cos());
    vec![wrap(q1), q2, wrap(phi - q1 - q2)]
}

fn yaw(x: f64, y: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    )
}

/// The scenario, its scene, and the poses the plans are made of.
struct Cell {
    scenario: Scenario,
    scene: Scene,
    /// The left arm's grasp ("side") and the right arm's ("side/facing").
    g_left: Isometry3<f64>,
    g_right: Isometry3<f64>,
    /// Where the ball changes hands.
    meet: Isometry3<f64>,
}

impl Cell {
    fn new() -> Cell {
        let scenario = Scenario::load(repo(SCENARIO)).unwrap();
        let scene = scenario.build_scene().unwrap();
        let g_left = scenario.objects[0].grasps[0].1;
        let g_right = Isometry3::translation(0.015, 0.0, 0.0)
            * Isometry3::rotation(nalgebra::Vector3::z() * std::f64::consts::PI);
        Cell {
            scenario,
            scene,
            g_left,
            g_right,
            meet: yaw(0.45, 0.0, 0.0),
        }
    }

    fn base(&self, arm: &str) -> Isometry3<f64> {
        self.scenario.robot(arm).unwrap().base
    }

    fn start(&self, arm: &str) -> Vec<f64> {
        self.scenario.robot(arm).unwrap().start.clone().unwrap()
    }

    /// Joints putting `arm`'s tool at `tool`, checked with the scene's forward kinematics.
    fn reach(&self, arm: &str, tool: &Isometry3<f64>) -> Vec<f64> {
        let q = ik(&self.base(arm), tool);
        let fk = self.scene.link_pose(arm, &q, "tool").unwrap();
        assert!(
            (fk.translation.vector - tool.translation.vector).norm() < 1e-9
                && fk.rotation.angle_to(&tool.rotation) < 1e-6,
            "IK of {arm}: {fk} is not {tool}"
        );
        q
    }

    fn ball_start(&self) -> Isometry3<f64> {
        self.scenario.objects[0].solid.pose
    }

    fn goal(&self) -> Isometry3<f64> {
        self.scenario.tasks[0].goal
    }
}

/// A plan written motion by motion: each arm's clock and joints carried along.
struct Builder {
    motions: Vec<MotionEntry>,
    events: Vec<GraspEvent>,
    at: HashMap<String, Vec<f64>>,
}

impl Builder {
    fn new(cell: &Cell) -> Builder {
        let at = ["left", "right"]
            .into_iter()
            .map(|a| (a.to_owned(), cell.start(a)))
            .collect();
        Builder {
            motions: Vec::new(),
            events: Vec::new(),
            at,
        }
    }

    /// A straight joint-space motion of `arm` from where it is to `to`, starting at `start`,
    /// every joint at most at `speed`; returns when it ends.
    fn go(
        &mut self,
        arm: &str,
        kind: MotionKindJson,
        object: Option<&str>,
        start: f64,
        to: &[f64],
        speed: f64,
    ) -> f64 {
        let from = self.at[arm].clone();
        let far = from
            .iter()
            .zip(to)
            .map(|(a, b)| (b - a).abs())
            .fold(0.0, f64::max);
        let duration = far / speed;
        let n = (duration / SAMPLE).ceil().max(1.0) as usize;
        let trajectory = (0..=n)
            .map(|k| {
                let w = k as f64 / n as f64;
                Sample {
                    t: start + w * duration,
                    q: from.iter().zip(to).map(|(a, b)| a + w * (b - a)).collect(),
                }
            })
            .collect();
        self.motions.push(MotionEntry {
            arm: arm.into(),
            task: 0,
            kind,
            object: object.map(str::to_owned),
            start,
            duration,
            trajectory,
        });
        self.at.insert(arm.into(), to.to_vec());
        start + duration
    }

    fn grasp(&mut self, t: f64, arm: &str, grasp: &str, g: &Isometry3<f64>, action: GraspAction) {
        self.events.push(GraspEvent {
            t,
            arm: arm.into(),
            object: "ball".into(),
            grasp: grasp.into(),
            tool_in_object: PoseJson::from(g),
            action,
        });
    }

    fn plan(mut self, cell: &Cell) -> PlanFile {
        self.motions.sort_by(|a, b| a.start.total_cmp(&b.start));
        self.events.sort_by(|a, b| a.t.total_cmp(&b.t));
        let makespan = self
            .motions
            .iter()
            .map(|m| m.start + m.duration)
            .chain(self.events.iter().map(|e| e.t))
            .fold(0.0, f64::max);
        PlanFile {
            scenario: cell.scenario.name.clone(),
            seed: 0,
            planner: "by hand".into(),
            robots: ["left", "right"]
                .into_iter()
                .map(|id| RobotEntry {
                    id: id.into(),
                    joints: vec!["joint_1".into(), "joint_2".into(), "joint_3".into()],
                })
                .collect(),
            tasks: Vec::new(),
            motions: self.motions,
            grasp_events: self.events,
            base_moves: Vec::new(),
            object_moves: Vec::new(),
            obstacle_adds: Vec::new(),
            makespan,
            planning_time_s: 0.0,
            stages: Stages::default(),
        }
    }
}

/// What to change in the pick-handover-place plan.
#[derive(Default)]
struct Twist {
    /// Speed of the left arm's transfer (default [`SPEED`]).
    transfer_speed: Option<f64>,
    /// The right arm takes the ball this far (world) from where the left one holds it.
    taker_offset: Option<[f64; 2]>,
    /// The ball is put down this far (world) from its goal.
    goal_offset: Option<[f64; 2]>,
    /// The left arm's approach to the ball is written as a `transit`.
    pick_as_transit: bool,
}

/// Times of the plan's events.
#[derive(Debug)]
struct Times {
    pick_end: f64,
    attach: f64,
    handover: f64,
    release: f64,
}

/// The left arm picks the ball, hands it to the right one at the meet point, the right arm
/// places it at its goal; both retreat.
fn handover_plan(cell: &Cell, twist: &Twist) -> (PlanFile, Times) {
    let mut b = Builder::new(cell);
    let back = Isometry3::translation(-BACK_OFF, 0.0, 0.0);
    let q_pick = cell.reach("left", &(cell.ball_start() * cell.g_left));
    let q_give = cell.reach("left", &(cell.meet * cell.g_left));
    let [tx, ty] = twist.taker_offset.unwrap_or_default();
    let taken = Isometry3::translation(tx, ty, 0.0) * cell.meet;
    let q_take = cell.reach("right", &(taken * cell.g_right));
    let [gx, gy] = twist.goal_offset.unwrap_or_default();
    let put = Isometry3::translation(gx, gy, 0.0) * cell.goal();
    let q_place = cell.reach("right", &(put * cell.g_right));
    let q_above = cell.reach("right", &(put * cell.g_right * back));
    let q_left_back = cell.reach("left", &(cell.meet * cell.g_left * back));

    let pick = if twist.pick_as_transit {
        MotionKindJson::Transit
    } else {
        MotionKindJson::Pick
    };
    let pick_end = b.go("left", pick, Some("ball"), 0.0, &q_pick, SPEED);
    let attach = pick_end + WAIT;
    b.grasp(attach, "left", "side", &cell.g_left, GraspAction::Attach);
    let speed = twist.transfer_speed.unwrap_or(SPEED);
    let given = b.go(
        "left",
        MotionKindJson::Transfer,
        Some("ball"),
        attach,
        &q_give,
        speed,
    );
    let arrived = b.go(
        "right",
        MotionKindJson::Handover,
        Some("ball"),
        given,
        &q_take,
        SPEED,
    );
    let handover = arrived + 2.0 * WAIT;
    b.grasp(
        handover,
        "right",
        "side/facing",
        &cell.g_right,
        GraspAction::Attach,
    );
    b.grasp(handover, "left", "side", &cell.g_left, GraspAction::Detach);
    b.go(
        "left",
        MotionKindJson::Retreat,
        Some("ball"),
        handover,
        &q_left_back,
        SPEED,
    );
    let above = b.go(
        "right",
        MotionKindJson::Transfer,
        Some("ball"),
        handover,
        &q_above,
        SPEED,
    );
    let placed = b.go(
        "right",
        MotionKindJson::Place,
        Some("ball"),
        above,
        &q_place,
        SPEED,
    );
    let release = placed + WAIT;
    b.grasp(
        release,
        "right",
        "side/facing",
        &cell.g_right,
        GraspAction::Detach,
    );
    b.go(
        "right",
        MotionKindJson::Retreat,
        Some("ball"),
        release,
        &q_above,
        SPEED,
    );
    (
        b.plan(cell),
        Times {
            pick_end,
            attach,
            handover,
            release,
        },
    )
}

/// Runs `relay validate --json` on `plan` (written as `name`): exit code and the data.
fn validate_json(name: &str, plan: &PlanFile) -> (Option<i32>, serde_json::Value) {
    let path = temp_file(name, &serde_json::to_string_pretty(plan).unwrap());
    let o = relay(&["validate", SCENARIO, path.to_str().unwrap(), "--json"]);
    let line: serde_json::Value = serde_json::from_str(stdout(&o).trim())
        .unwrap_or_else(|e| panic!("{e}: {} / {}", stdout(&o), stderr(&o)));
    assert_eq!(line["type"], "validation");
    (o.status.code(), line["data"].clone())
}

/// Runs `relay validate` (text) on `plan`: exit code, stdout, stderr.
fn validate_text(name: &str, plan: &PlanFile) -> (Option<i32>, String, String) {
    let path = temp_file(name, &serde_json::to_string_pretty(plan).unwrap());
    let o = relay(&["validate", SCENARIO, path.to_str().unwrap()]);
    (o.status.code(), stdout(&o), stderr(&o))
}

/// The first violation of an invalid plan.
fn first(data: &serde_json::Value) -> &serde_json::Value {
    assert_eq!(data["valid"], false, "{data:#}");
    &data["violations"][0]
}

fn bodies(v: &serde_json::Value) -> Vec<String> {
    v["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b.as_str().unwrap().to_owned())
        .collect()
}

#[test]
fn a_hand_written_pick_handover_place_plan_is_valid() {
    let cell = Cell::new();
    let (plan, _) = handover_plan(&cell, &Twist::default());
    let (code, out, err) = validate_text("valid.json", &plan);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(
        out.starts_with("valid: 7 motions, 4 grasp events, makespan "),
        "{out}"
    );
    let (code, data) = validate_json("valid.json", &plan);
    assert_eq!(code, Some(0));
    assert_eq!(data["valid"], true);
    assert_eq!(data["violations"].as_array().unwrap().len(), 0);
    // At least every 5 ms of the makespan was checked.
    let instants = data["instants"].as_u64().unwrap() as f64;
    assert!(instants >= plan.makespan / 0.005, "{data}");
}

#[test]
fn an_arm_swung_through_the_other_is_a_collision_within_its_motion() {
    let cell = Cell::new();
    let mut b = Builder::new(&cell);
    // The left arm stretched along the x axis, through the right arm resting at the meet point.
    let end = b.go(
        "left",
        MotionKindJson::Transit,
        None,
        1.0,
        &[0.0, 0.0, 0.0],
        SPEED,
    );
    let plan = b.plan(&cell);
    let (code, data) = validate_json("through_arm.json", &plan);
    assert_eq!(code, Some(1), "{data}");
    let v = first(&data);
    assert_eq!(v["kind"], "collision", "{v}");
    let t = v["t"].as_f64().unwrap();
    assert!(1.0 < t && t <= end, "t={t} not in (1, {end}]");
    let names = bodies(v);
    assert!(
        names.iter().any(|b| b.starts_with("left/link_"))
            && names.iter().any(|b| b.starts_with("right/link_")),
        "{names:?}"
    );
    let (code, out, _) = validate_text("through_arm.json", &plan);
    assert_eq!(code, Some(1));
    assert!(
        out.starts_with(&format!("invalid at t={t:.3} s: collision (left/link_")),
        "{out}"
    );
    assert!(out.contains("right/link_"), "{out}");
}

#[test]
fn an_arm_swung_through_the_post_is_a_collision_with_the_obstacle() {
    let cell = Cell::new();
    let mut b = Builder::new(&cell);
    let mut q = cell.start("left");
    q[0] -= 2.5; // folded, turning clockwise past the post
    let end = b.go("left", MotionKindJson::Transit, None, 0.0, &q, SPEED);
    let (code, data) = validate_json("through_post.json", &b.plan(&cell));
    assert_eq!(code, Some(1));
    let v = first(&data);
    assert_eq!(v["kind"], "collision", "{v}");
    let t = v["t"].as_f64().unwrap();
    assert!(0.0 < t && t < end, "t={t}");
    let names = bodies(v);
    assert!(
        names.contains(&"obstacle post".to_owned()) && names.iter().any(|b| b.starts_with("left/")),
        "{names:?}"
    );
}

#[test]
fn the_same_path_in_half_the_time_breaks_the_velocity_limit() {
    let cell = Cell::new();
    let twist = Twist {
        transfer_speed: Some(2.0 * SPEED),
        ..Twist::default()
    };
    let (plan, times) = handover_plan(&cell, &twist);
    let (code, data) = validate_json("fast.json", &plan);
    assert_eq!(code, Some(1));
    let v = first(&data);
    assert_eq!(v["kind"], "velocity", "{v}");
    assert!(
        (v["t"].as_f64().unwrap() - times.attach).abs() < 1e-9,
        "{v}"
    );
    let what = v["what"].as_str().unwrap();
    assert!(
        what.contains("left joint_1 moves at 1.6000 rad/s in motion 1 (left transfer)")
            && what.contains("over its limit 1.0000 rad/s"),
        "{what}"
    );
}

#[test]
fn a_joint_beyond_its_limit_is_a_limit_violation_not_a_collision() {
    let cell = Cell::new();
    let mut b = Builder::new(&cell);
    let mut q = cell.start("left");
    q[0] = 3.3; // past pi, turning counter-clockwise away from everything
    b.go("left", MotionKindJson::Transit, None, 0.0, &q, SPEED);
    let plan = b.plan(&cell);
    let (code, data) = validate_json("limit.json", &plan);
    assert_eq!(code, Some(1));
    let v = first(&data);
    assert_eq!(v["kind"], "joint_limit", "{v}");
    assert!(v["what"].as_str().unwrap().contains("left joint_1"), "{v}");
    // The first sample past pi.
    let past = plan.motions[0]
        .trajectory
        .iter()
        .find(|s| s.q[0] > std::f64::consts::PI)
        .unwrap();
    assert!((v["t"].as_f64().unwrap() - past.t).abs() < 1e-12, "{v}");
    let kinds: Vec<&str> = data["violations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["kind"].as_str().unwrap())
        .collect();
    assert!(!kinds.contains(&"collision"), "{kinds:?}");
}

#[test]
fn an_object_put_down_beside_its_goal_is_invalid() {
    let cell = Cell::new();
    let twist = Twist {
        goal_offset: Some([0.0, 0.02]),
        ..Twist::default()
    };
    let (plan, _) = handover_plan(&cell, &twist);
    let (code, data) = validate_json("beside_goal.json", &plan);
    assert_eq!(code, Some(1));
    let v = first(&data);
    assert_eq!(v["kind"], "goal", "{v}");
    assert!((v["t"].as_f64().unwrap() - plan.makespan).abs() < 1e-12);
    assert!(
        v["what"].as_str().unwrap().contains("ball ends 20.0 mm"),
        "{v}"
    );
    assert_eq!(data["violations"].as_array().unwrap().len(), 1, "{data}");
}

#[test]
fn a_taker_5_mm_off_the_giver_is_a_grasp_violation_at_the_handover() {
    let cell = Cell::new();
    let twist = Twist {
        taker_offset: Some([0.0, 0.005]),
        ..Twist::default()
    };
    let (plan, times) = handover_plan(&cell, &twist);
    let (code, out, _) = validate_text("off.json", &plan);
    assert_eq!(code, Some(1));
    assert!(
        out.starts_with(&format!("invalid at t={:.3} s: ", times.handover))
            && out.contains("puts object ball 5.0 mm")
            && out.contains("from where left holds it"),
        "{out}"
    );
    let (_, data) = validate_json("off.json", &plan);
    let v = first(&data);
    assert_eq!(v["kind"], "grasp");
    assert_eq!(bodies(v), ["right", "left", "object ball"]);
}

#[test]
fn the_hand_may_touch_its_object_during_pick_but_not_during_transit() {
    let cell = Cell::new();
    // The grasp presses the ball into the last link: a free ball there collides.
    let q_pick = cell.reach("left", &(cell.ball_start() * cell.g_left));
    let pairs = cell.scene.colliding_pairs("left", &q_pick).unwrap();
    assert!(
        pairs.contains(&(Body::link("left", "link_3"), Body::Object("ball".into()))),
        "{pairs:?}"
    );
    let (plan, _) = handover_plan(&cell, &Twist::default());
    assert_eq!(plan.motions[0].kind, MotionKindJson::Pick);
    let (code, data) = validate_json("pick.json", &plan);
    assert_eq!(code, Some(0), "{data}");

    let twist = Twist {
        pick_as_transit: true,
        ..Twist::default()
    };
    let (plan, times) = handover_plan(&cell, &twist);
    let (code, data) = validate_json("transit.json", &plan);
    assert_eq!(code, Some(1));
    let v = first(&data);
    assert_eq!(v["kind"], "collision", "{v}");
    let t = v["t"].as_f64().unwrap();
    assert!(0.0 < t && t <= times.pick_end, "t={t}");
    assert_eq!(bodies(v), ["left/link_3", "object ball"]);
}

#[test]
fn a_motion_that_jumps_is_invalid() {
    let cell = Cell::new();
    let (mut plan, times) = handover_plan(&cell, &Twist::default());
    let last = plan.motions.last_mut().unwrap();
    assert_eq!(last.kind, MotionKindJson::Retreat);
    for s in &mut last.trajectory {
        s.q[0] += 0.05;
    }
    let (code, out, _) = validate_text("jump.json", &plan);
    assert_eq!(code, Some(1));
    assert!(
        out.starts_with(&format!(
            "invalid at t={:.3} s: right jumps 0.050000 rad (joint_1) at the start of motion 6 \
             (right retreat)",
            times.release
        )),
        "{out}"
    );
}

#[test]
fn malformed_plan_json_is_exit_2_with_file_line_and_column() {
    let path = temp_file(
        "plan.json",
        "{\n  \"scenario\": \"planar_handover\",\n  \"seed\": ,\n}\n",
    );
    let o = relay(&["validate", SCENARIO, path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("plan.json:3:11: not a plan file"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(stdout(&o).is_empty());
}

#[test]
fn an_unknown_robot_is_exit_2_naming_the_place() {
    let cell = Cell::new();
    let (mut plan, _) = handover_plan(&cell, &Twist::default());
    plan.motions[2].arm = "middle".into();
    let (code, out, err) = validate_text("unknown_robot.json", &plan);
    assert_eq!(code, Some(2), "{out}");
    assert!(
        err.contains("unknown_robot.json: motions[2].arm: no robot 'middle' in the scenario"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn bad_input_is_exit_2_not_a_violation() {
    let cell = Cell::new();
    let (plan, _) = handover_plan(&cell, &Twist::default());
    let mut cases: Vec<(PlanFile, &str)> = Vec::new();
    let mut p = plan.clone();
    p.scenario = "planar_two_arms".into();
    cases.push((
        p,
        "scenario: the plan is for scenario 'planar_two_arms', not 'planar_handover'",
    ));
    let mut p = plan.clone();
    p.motions[1].trajectory[1].q.pop();
    cases.push((
        p,
        "motions[1].trajectory[1].q: robot 'left' has 3 joints, found 2",
    ));
    let mut p = plan.clone();
    p.grasp_events[0].grasp = "top".into();
    cases.push((p, "grasp_events[0].grasp: object 'ball' has no grasp 'top'"));
    let mut p = plan.clone();
    p.grasp_events[0].object = "cup".into();
    cases.push((p, "grasp_events[0].object: no object 'cup' in the scenario"));
    for (i, (p, want)) in cases.iter().enumerate() {
        let (code, _, err) = validate_text(&format!("bad{i}.json"), p);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains(want), "{err} lacks {want}");
    }
    // NaN cannot be written as JSON: serde_json writes null, which is not a number.
    let mut p = plan;
    p.motions[0].trajectory[0].q[1] = f64::NAN;
    let (code, _, err) = validate_text("nan.json", &p);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("nan.json:"), "{err}");
}

#[test]
fn a_collision_between_two_far_apart_instants_is_found_by_subdividing() {
    let cell = Cell::new();
    let mut q = cell.start("left");
    q[0] -= 2.5; // through the post, as above, but written as two samples only
    let mut b = Builder::new(&cell);
    b.go("left", MotionKindJson::Transit, None, 0.0, &q, SPEED);
    let mut plan = b.plan(&cell);
    let m = &mut plan.motions[0];
    let last = m.trajectory.pop().unwrap();
    m.trajectory.truncate(1);
    m.trajectory.push(last);
    // A time step longer than the plan: only the two samples are instants of the grid, and
    // neither collides.
    let path = temp_file("sparse.json", &serde_json::to_string(&plan).unwrap());
    let o = relay(&[
        "validate",
        SCENARIO,
        path.to_str().unwrap(),
        "--dt",
        "100",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let line: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let v = first(&line["data"]);
    assert_eq!(v["kind"], "collision", "{v}");
    assert!(bodies(v).contains(&"obstacle post".to_owned()), "{v}");
    // 2.5 rad at the edge resolution of 0.02 rad: at least 125 instants.
    assert!(line["data"]["instants"].as_u64().unwrap() >= 125, "{line}");
}

#[test]
fn grasps_must_follow_who_holds_the_object() {
    let cell = Cell::new();
    let (plan, times) = handover_plan(&cell, &Twist::default());
    // The right arm takes the ball but the left one never lets go.
    let mut p = plan.clone();
    p.grasp_events
        .retain(|e| !(e.arm == "left" && e.action == GraspAction::Detach));
    let (code, out, _) = validate_text("no_release.json", &p);
    assert_eq!(code, Some(1));
    assert!(
        out.starts_with(&format!(
            "invalid at t={:.3} s: grasp event 1: right attaches object ball while left holds it \
             and does not let go at this instant",
            times.handover
        )),
        "{out}"
    );
    // The left arm lets go of the ball the right one holds.
    let mut p = plan.clone();
    p.grasp_events.last_mut().unwrap().arm = "left".into();
    let (code, data) = validate_json("wrong_release.json", &p);
    assert_eq!(code, Some(1));
    let v = first(&data);
    assert_eq!(v["kind"], "grasp");
    assert!((v["t"].as_f64().unwrap() - times.release).abs() < 1e-12);
    assert!(
        v["what"]
            .as_str()
            .unwrap()
            .contains("left lets go of object ball, which it does not hold"),
        "{v}"
    );
    // ... so the ball ends in the right arm's hand.
    let last = data["violations"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    assert_eq!(last["kind"], "goal");
    assert!(
        last["what"]
            .as_str()
            .unwrap()
            .contains("still held by right"),
        "{last}"
    );
}

#[test]
fn the_library_call_relay_plan_makes_agrees_with_the_binary() {
    use relay::validate::{ValidateOptions, ViolationKind, validate};
    let cell = Cell::new();
    let (plan, _) = handover_plan(&cell, &Twist::default());
    let report = validate(&cell.scenario, &plan, &ValidateOptions::default()).unwrap();
    assert!(report.is_valid(), "{:?}", report.first);
    let (_, data) = validate_json("valid_lib.json", &plan);
    assert_eq!(data["instants"].as_u64(), Some(report.instants as u64));
    let fast = Twist {
        transfer_speed: Some(2.0 * SPEED),
        ..Twist::default()
    };
    let (plan, _) = handover_plan(&cell, &fast);
    let report = validate(&cell.scenario, &plan, &ValidateOptions::default()).unwrap();
    assert_eq!(report.first.unwrap().kind, ViolationKind::Velocity);
    // Bad input is an error, not a report.
    let mut p = plan;
    p.motions[0].trajectory[0].q[0] = f64::NAN;
    let e = validate(&cell.scenario, &p, &ValidateOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "motions[0].trajectory[0].q[0]: not a finite number"
    );
    let e = validate(&cell.scenario, &p, &ValidateOptions { dt: 0.0 }).unwrap_err();
    assert!(e.to_string().contains("time step"), "{e}");
    // A step so fine the grid would not fit in memory is refused, not attempted.
    let (plan, _) = handover_plan(&cell, &Twist::default());
    let e = validate(&cell.scenario, &plan, &ValidateOptions { dt: 1e-9 }).unwrap_err();
    assert!(
        matches!(e, relay::validate::ValidateError::TooLong { .. }),
        "{e}"
    );
}

#[test]
fn overlapping_motions_of_one_arm_are_invalid() {
    let cell = Cell::new();
    let (mut plan, _) = handover_plan(&cell, &Twist::default());
    let place = plan
        .motions
        .iter_mut()
        .find(|m| m.kind == MotionKindJson::Place)
        .unwrap();
    place.start -= 0.1;
    for s in &mut place.trajectory {
        s.t -= 0.1;
    }
    let t = place.start;
    let (code, data) = validate_json("overlap.json", &plan);
    assert_eq!(code, Some(1));
    let v = first(&data);
    assert_eq!(v["kind"], "overlap", "{v}");
    assert!((v["t"].as_f64().unwrap() - t).abs() < 1e-12, "{v}");
    assert!(
        v["what"]
            .as_str()
            .unwrap()
            .contains("(right place) starts at"),
        "{v}"
    );
}

#[test]
fn a_grasp_named_after_a_scenario_grasp_must_be_that_grasp() {
    let cell = Cell::new();
    let (mut plan, times) = handover_plan(&cell, &Twist::default());
    let e = &mut plan.grasp_events[0];
    assert_eq!(e.grasp, "side");
    e.tool_in_object.xyz[1] += 1e-6; // well within the 1 mm of the pose check
    let (code, data) = validate_json("other_grasp.json", &plan);
    assert_eq!(code, Some(1));
    let v = first(&data);
    assert_eq!(v["kind"], "grasp", "{v}");
    assert!((v["t"].as_f64().unwrap() - times.attach).abs() < 1e-12);
    assert!(
        v["what"]
            .as_str()
            .unwrap()
            .contains("the tool_in_object of grasp 'side' is not the scenario's"),
        "{v}"
    );
    assert_eq!(data["violations"].as_array().unwrap().len(), 1, "{data}");
}

/// Both thin arms of tests/data/thin_arms.toml turning together from +0.25 to -0.35 rad at
/// 20 rad/s, sampled every 5 ms (0.1 rad): their links lie on opposite sides of the x axis at
/// every sample and swap sides between the samples at ±0.05 rad, passing through each other at
/// 0 rad, which is no sample.
fn crossing_plan() -> PlanFile {
    let samples: Vec<Sample> = (0..=6)
        .map(|k| Sample {
            t: 0.005 * k as f64,
            q: vec![0.25 - 0.1 * k as f64],
        })
        .collect();
    let motion = |arm: &str| MotionEntry {
        arm: arm.into(),
        task: 0,
        kind: MotionKindJson::Transit,
        object: None,
        start: 0.0,
        duration: 0.03,
        trajectory: samples.clone(),
    };
    PlanFile {
        scenario: "thin_arms".into(),
        seed: 0,
        planner: "by hand".into(),
        robots: ["left", "right"]
            .into_iter()
            .map(|id| RobotEntry {
                id: id.into(),
                joints: vec!["joint_1".into()],
            })
            .collect(),
        tasks: Vec::new(),
        motions: vec![motion("left"), motion("right")],
        grasp_events: Vec::new(),
        base_moves: Vec::new(),
        object_moves: Vec::new(),
        obstacle_adds: Vec::new(),
        makespan: 0.03,
        planning_time_s: 0.0,
        stages: Stages::default(),
    }
}

#[test]
fn arms_passing_through_each_other_between_two_samples_are_caught_by_certification() {
    const THIN: &str = "tests/data/thin_arms.toml";
    let scenario = Scenario::load(repo(THIN)).unwrap();
    let scene = scenario.build_scene().unwrap();
    let plan = crossing_plan();
    let ids = ["left", "right"];
    let at = |q: f64| [q, q];
    // The oracle, from the scene's plain queries: the arms collide at 0 rad (both links on the
    // x axis, overlapping by 0.15 m) ...
    assert!(!scene.is_valid_together(&ids, &[&[0.0], &[0.0]]).unwrap());
    // ... and a discrete check misses it: every sample is free, and so is every edge between
    // two samples checked at the scene's resolution (what the validator did before it
    // certified edges) and at the 5 ms instants.
    for w in plan.motions[0].trajectory.windows(2) {
        let (a, b) = (at(w[0].q[0]), at(w[1].q[0]));
        assert!(scene.is_valid_together(&ids, &[&a[..1], &a[1..]]).unwrap());
        assert_eq!(
            scene
                .check_motion_together(&ids, &a, &b, scene.world().edge_resolution())
                .unwrap(),
            motion::MotionCheck::Valid,
            "{a:?} -> {b:?}"
        );
    }
    // The validator certifies the edges at the scene's tolerance and finds the crossing
    // between the samples at 0.010 s (+0.05 rad) and 0.015 s (-0.05 rad).
    let path = temp_file(
        "crossing.json",
        &serde_json::to_string_pretty(&plan).unwrap(),
    );
    let o = relay(&["validate", THIN, path.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
    let line: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let data = &line["data"];
    assert_eq!(data["tolerance"], 0.01, "{data}");
    assert!(data["edges"].as_u64().unwrap() >= 1, "{data}");
    let v = first(data);
    assert_eq!(v["kind"], "collision", "{v}");
    let t = v["t"].as_f64().unwrap();
    assert!(0.010 < t && t < 0.015, "t={t}: {v}");
    let names = bodies(v);
    assert!(
        names.iter().any(|b| b.starts_with("left/"))
            && names.iter().any(|b| b.starts_with("right/")),
        "{names:?}"
    );
    // The left arm turning the other way (away from the right one, which rests) at the same
    // speed is valid: its edges are certified.
    let mut apart = plan.clone();
    apart.motions.truncate(1);
    for s in &mut apart.motions[0].trajectory {
        s.q[0] = 0.5 - s.q[0];
    }
    let path = temp_file("apart.json", &serde_json::to_string_pretty(&apart).unwrap());
    let o = relay(&["validate", THIN, path.to_str().unwrap(), "--json"]);
    let line: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(o.status.code(), Some(0), "{line}{}", stderr(&o));
    assert!(line["data"]["edges"].as_u64().unwrap() >= 1, "{line}");
}
