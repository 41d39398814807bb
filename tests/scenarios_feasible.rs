//! Every shipped scenario with tasks is geometrically feasible, independent of `relay plan`:
//! the initial state is collision-free; for each task the SSG (reach spheres, step 0) has a
//! fewest-handover route, and it is the one the scenario's header promises (`# route: a -> b`
//! lines, one per task in task order) and, when it has handovers, the only one that short; the first arm has a collision-free IK solution at a
//! grasp of the object's start (the object held, checked against the world with the scene's
//! margin) and at its pre-grasp (backed off `[plan].approach` along the tool's -z, the object
//! free); the last arm likewise at the goal (place, and the retreat after release); and each
//! consecutive pair of arms has a meet point (`meetpoint::k_best`) where the giver holds the
//! object with one grasp and the taker takes it with another, both arms and the held object
//! free of everything. The grasps chain: the arm that takes with a grasp gives (or places)
//! with it. Iterates `scenarios/`, so a new scenario is covered without editing this file.
mod common;

use common::promised_routes;
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use kinematics::{IkStrategy, RobustIkOptions};
use meetpoint::{Arm, CollisionCheck, HandoverProblem, HandoverState, MeetpointOptions, Relation};
use motion::scene::{Body, Scene, World};
use nalgebra::{Isometry3, Point3, Translation3};
use relay::graph::{Reaches, ScenarioGraph};
use relay::scenario::{QueryGoal, Scenario};

/// The thesis's case studies: each must have tasks and a promised route per task.
const CASE_STUDIES: [&str; 6] = [
    "planar_ssg6",
    "planar_regions3",
    "planar_parallel4",
    "planar_two_arms",
    "movo_tables",
    "relay_line_hetero",
];

fn scenario_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

fn ik_options(seed: u64) -> RobustIkOptions {
    RobustIkOptions {
        timeout: None,
        max_attempts: 30,
        rng_seed: seed,
        strategy: IkStrategy::Optimisation,
        ..RobustIkOptions::default()
    }
}

/// A collision-free joint vector of `robot` with its tool at `tool_world` in `scene`, and one
/// for `pre_world` in `pre_scene` near it; `None` when no seed gives both.
fn ik_pair(
    scene: &Scene,
    pre_scene: &Scene,
    robot: &str,
    tool: &Isometry3<f64>,
    tool_world: &Isometry3<f64>,
    pre_world: &Isometry3<f64>,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let chain = scene.world().chain(robot).unwrap();
    let base = scene.base_pose(robot).unwrap();
    let to_chain = |t: &Isometry3<f64>| base.inverse() * t * tool.inverse();
    let target = to_chain(tool_world);
    let pre = to_chain(pre_world);
    let start = scene.configuration(robot).unwrap().to_vec();
    let (mut solved, mut free) = (0, 0);
    let mut blocked = Vec::new();
    for seed in 0..40 {
        let Ok(q) = chain.ik_robust(&target, &start, &ik_options(seed)) else {
            continue;
        };
        solved += 1;
        if !scene.is_valid(robot, &q).unwrap() {
            if blocked.len() < 3 {
                blocked.push(scene.colliding_pairs(robot, &q).unwrap());
            }
            continue;
        }
        free += 1;
        for s2 in 0..4 {
            if let Ok(qp) = chain.ik_robust(&pre, &q, &ik_options(1000 + s2)) {
                if pre_scene.is_valid(robot, &qp).unwrap() {
                    return Some((q, qp));
                }
                if blocked.len() < 3 {
                    blocked.push(pre_scene.colliding_pairs(robot, &qp).unwrap());
                }
            }
        }
    }
    println!(
        "    {robot}: {solved} of 40 IK seeds solved, {free} collision-free, none with a free \
         pre-pose; blocked by {blocked:?}"
    );
    None
}

/// The object's frame in `robot`'s tip link frame when its tool holds it with `grasp`.
fn object_in_tip(tool: &Isometry3<f64>, grasp: &Isometry3<f64>) -> Isometry3<f64> {
    tool * grasp.inverse()
}

struct Case<'a> {
    s: &'a Scenario,
    /// The world of picks and places.
    scene: Scene,
    /// Per taker, the world of its handovers: there the objects may touch the taker's touch
    /// links (its fingers close on an object the giver holds).
    taker_worlds: RefCell<HashMap<String, Arc<World>>>,
}

impl Case<'_> {
    fn tool(&self, robot: &str) -> Isometry3<f64> {
        self.s.robot(robot).unwrap().tool
    }
    fn tip(&self, robot: &str) -> &str {
        &self.s.robot(robot).unwrap().tip_link
    }

    fn taker_world(&self, taker: &str) -> Arc<World> {
        let mut worlds = self.taker_worlds.borrow_mut();
        let w = worlds.entry(taker.to_owned()).or_insert_with(|| {
            let mut w = self.s.build_world().unwrap();
            for l in w.touch_links(taker, self.tip(taker)).unwrap() {
                for o in &self.s.objects {
                    w.allow_collision(&Body::Object(o.solid.id.clone()), &Body::link(taker, &l))
                        .unwrap();
                }
            }
            Arc::new(w)
        });
        Arc::clone(w)
    }

    /// Pick (at the object's start) or place (at `at`) by `robot` with `grasp`.
    fn end(&self, robot: &str, object: &str, at: &Isometry3<f64>, grasp: &Isometry3<f64>) -> bool {
        let tool = self.tool(robot);
        let mut free = self.scene.clone();
        free.set_object_pose(object, *at).unwrap();
        let mut held = free.clone();
        held.attach_object_at(object, robot, self.tip(robot), object_in_tip(&tool, grasp))
            .unwrap();
        let approach = self.s.plan.approach;
        let t = at * grasp;
        let pre = t * Translation3::new(0.0, 0.0, -approach);
        match ik_pair(&held, &free, robot, &tool, &t, &pre) {
            Some((q, qp)) => {
                println!(
                    "    {robot} at {:?}: q {:.4?}, pre {:.4?}",
                    at.translation.vector.as_slice(),
                    q,
                    qp
                );
                true
            }
            None => false,
        }
    }

    /// A meet point of `giver` (holding with `gg`) and `taker` (taking with `tg`).
    fn handover(
        &self,
        giver: &str,
        taker: &str,
        object: &str,
        gg: &Isometry3<f64>,
        tg: &Isometry3<f64>,
    ) -> Option<Point3<f64>> {
        let w = &self.taker_world(taker);
        let mut scene = Scene::new(Arc::clone(w), self.scene.state().clone()).unwrap();
        let gtool = self.tool(giver);
        scene
            .attach_object_at(object, giver, self.tip(giver), object_in_tip(&gtool, gg))
            .unwrap();
        let check = CollisionCheck(|st: &HandoverState<'_>| {
            scene
                .is_valid_together(&[giver, taker], &[st.q_giver, st.q_taker])
                .unwrap_or(false)
        });
        let gchain = w.chain(giver).unwrap();
        let tchain = w.chain(taker).unwrap();
        let ga = Arm::new(gchain, scene.base_pose(giver).unwrap(), gtool).unwrap();
        let ta = Arm::new(tchain, scene.base_pose(taker).unwrap(), self.tool(taker)).unwrap();
        let problem = HandoverProblem::new(ga, ta, Relation::from_grasps(*gg, *tg).unwrap())
            .with_clearance(&check);
        let out = meetpoint::k_best(&problem, 1, &MeetpointOptions::default()).unwrap();
        match out.best() {
            Some(mp) => Some(mp.position()),
            None => {
                println!("    {giver} -> {taker}: no meet point: {}", out.explanation);
                None
            }
        }
    }
}

#[test]
fn every_scenario_with_tasks_is_feasible() {
    let mut with_tasks = 0;
    let mut failures = Vec::new();
    let mut seen_cases = Vec::new();
    for path in scenario_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        if !text.contains("[[tasks]]") {
            continue;
        }
        let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        if s.tasks.is_empty() {
            continue;
        }
        with_tasks += 1;
        println!("{}:", s.name);
        let promised = promised_routes(&text);
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        if CASE_STUDIES.contains(&stem.as_str()) {
            seen_cases.push(stem.clone());
            assert_eq!(
                promised.len(),
                s.tasks.len(),
                "{stem}: one '# route:' header line per task"
            );
        }
        let world = s.build_world().unwrap_or_else(|e| panic!("{e}"));
        let state = s.initial_state(&world).unwrap_or_else(|e| panic!("{e}"));
        let world = Arc::new(world);
        let scene = Scene::new(Arc::clone(&world), state).unwrap();
        for r in &s.robots {
            let q = scene.configuration(&r.id).unwrap();
            assert!(
                scene.is_valid(&r.id, q).unwrap(),
                "{}: robot {} collides at its start {q:?}: {:?}",
                s.name,
                r.id,
                scene.colliding_pairs(&r.id, q).unwrap()
            );
        }
        for (i, q) in s.queries.iter().enumerate() {
            assert!(
                scene.is_valid(&q.robot, &q.start).unwrap(),
                "{}: queries[{i}].start collides",
                s.name
            );
            if let QueryGoal::Joints(g) = &q.goal {
                assert!(
                    scene.is_valid(&q.robot, g).unwrap(),
                    "{}: queries[{i}].goal collides",
                    s.name
                );
            }
        }
        let reaches = Reaches::estimate(&s, &world).unwrap();
        let graph = ScenarioGraph::build(&s, &world, &reaches, 0).unwrap();
        for a in &graph.arms {
            println!(
                "  {} reach sphere: centre {:.3?}, radius {:.3}",
                a.robot,
                a.reach.centre.coords.as_slice(),
                a.reach.radius
            );
        }
        let case = Case {
            s: &s,
            scene,
            taker_worlds: RefCell::new(HashMap::new()),
        };
        for (ti, task) in s.tasks.iter().enumerate() {
            let obj = s
                .objects
                .iter()
                .find(|o| o.solid.id == task.object)
                .unwrap();
            let from = Point3::from(obj.solid.pose.translation.vector);
            let to = Point3::from(task.goal.translation.vector);
            let name = format!("{} task {ti} ({})", s.name, task.object);
            if graph.robots_reaching(&from).is_empty() || graph.robots_reaching(&to).is_empty() {
                failures.push(format!(
                    "{name}: no arm reaches the start or the goal (start: {:?}, goal: {:?})",
                    graph.robots_reaching(&from),
                    graph.robots_reaching(&to)
                ));
                continue;
            }
            let route = match graph.graph.fewest_handovers(&from, &to) {
                Ok(r) => r,
                Err(e) => {
                    failures.push(format!("{name}: no route: {e}"));
                    continue;
                }
            };
            let arms: Vec<String> = route
                .arms
                .iter()
                .map(|a| graph.robot(*a).to_owned())
                .collect();
            println!(
                "  task {ti}: {} from {:?} to {:?}, route {}",
                task.object,
                from.coords.as_slice(),
                to.coords.as_slice(),
                arms.join(" -> ")
            );
            // A relay's promised chain must be the only one with that few handovers.
            let best = graph.graph.k_best(&from, &to, &ssg::Cost::Hops, 2).unwrap();
            if arms.len() > 1
                && let Some(other) = best.iter().find(|r| r.arms != route.arms)
                && other.handover_count() == route.handover_count()
            {
                let other: Vec<&str> = other.arms.iter().map(|a| graph.robot(*a)).collect();
                failures.push(format!(
                    "{name}: {} ties with {}",
                    other.join(" -> "),
                    arms.join(" -> ")
                ));
            }
            if let Some(p) = promised.get(ti)
                && &arms != p
            {
                failures.push(format!(
                    "{name}: route {} is not the header's {}",
                    arms.join(" -> "),
                    p.join(" -> ")
                ));
            }
            if let Err(m) = chain_feasible(&case, &arms, &obj.solid.id, &obj.solid.pose, &task.goal)
            {
                failures.push(format!("{name}: {m}"));
            }
        }
    }
    for c in CASE_STUDIES {
        assert!(seen_cases.iter().any(|s| s == c), "{c}.toml has no tasks");
    }
    assert!(with_tasks >= 6, "only {with_tasks} scenarios with tasks");
    assert!(failures.is_empty(), "infeasible:\n{}", failures.join("\n"));
}

/// Finds a grasp sequence along `arms` (consecutive grasps distinct) for which the pick, every
/// handover and the place are feasible; memoised per step.
fn chain_feasible(
    case: &Case<'_>,
    arms: &[String],
    object: &str,
    start: &Isometry3<f64>,
    goal: &Isometry3<f64>,
) -> Result<(), String> {
    let grasps = &case
        .s
        .objects
        .iter()
        .find(|o| o.solid.id == object)
        .unwrap()
        .grasps;
    if arms.len() > 1 && grasps.len() < 2 {
        return Err(format!("{} handovers need two grasps", arms.len() - 1));
    }
    let n = grasps.len();
    let first = &arms[0];
    let mut memo: HashMap<(usize, usize, usize), bool> = HashMap::new();
    // Depth-first over the grasp held by arm i.
    #[allow(clippy::too_many_arguments)]
    fn go(
        case: &Case<'_>,
        arms: &[String],
        object: &str,
        goal: &Isometry3<f64>,
        grasps: &[(String, Isometry3<f64>)],
        i: usize,
        g: usize,
        memo: &mut HashMap<(usize, usize, usize), bool>,
    ) -> bool {
        if i + 1 == arms.len() {
            let key = (i, g, usize::MAX);
            if let Some(v) = memo.get(&key) {
                return *v;
            }
            let ok = case.end(&arms[i], object, goal, &grasps[g].1);
            println!(
                "    place by {} with grasp {}: {}",
                arms[i],
                grasps[g].0,
                if ok { "ok" } else { "INFEASIBLE" }
            );
            memo.insert(key, ok);
            return ok;
        }
        for h in 0..grasps.len() {
            if h == g {
                continue;
            }
            let key = (i, g, h);
            let ok = match memo.get(&key) {
                Some(v) => *v,
                None => {
                    let mp =
                        case.handover(&arms[i], &arms[i + 1], object, &grasps[g].1, &grasps[h].1);
                    println!(
                        "    meet point {} ({}) -> {} ({}): {}",
                        arms[i],
                        grasps[g].0,
                        arms[i + 1],
                        grasps[h].0,
                        match mp {
                            Some(p) => format!("{:.3?}", p.coords.as_slice()),
                            None => "none".into(),
                        }
                    );
                    memo.insert(key, mp.is_some());
                    mp.is_some()
                }
            };
            if ok && go(case, arms, object, goal, grasps, i + 1, h, memo) {
                return true;
            }
        }
        false
    }
    for g in 0..n {
        let ok = case.end(first, object, start, &grasps[g].1);
        println!(
            "    pick by {first} with grasp {}: {}",
            grasps[g].0,
            if ok { "ok" } else { "INFEASIBLE" }
        );
        if ok && go(case, arms, object, goal, grasps, 0, g, &mut memo) {
            return Ok(());
        }
    }
    Err(format!(
        "no grasp sequence along {} picks, hands over and places",
        arms.join(" -> ")
    ))
}
