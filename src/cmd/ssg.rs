//! `relay ssg SCENARIO [--step K] [--json | --dot] [--svg FILE]`: the scenario's Shared Space
//! Graph (thesis ch. 3-4) at step `K`: each arm (base, reach sphere, obstacles in its
//! workspace), each edge (the lens where two reach spheres cut and its handover point), each
//! task (the arms reaching the object's start and its goal, the fewest-handover chain or why
//! there is none) and the connected components.
//!
//! Output: a summary for people (default), one JSON line (`--json`, type `ssg`) or Graphviz
//! DOT (`--dot`) on stdout; `--svg FILE` also writes a top view to FILE (whole or not at all).
//!
//! Exit codes: 0 whenever the graph was built, even when a task has no route: what `relay ssg`
//! says about tasks is advisory (whether an arm can really grasp there is for `relay plan`);
//! 2 on bad input (a malformed scenario, an unwritable SVG file).
//!
//! Steps: a mobile base stands at its `base_steps` pose from that step on and stays at its
//! last one after it (`World::base_pose_at`), so every `K` is meaningful: a step after the
//! last base move gives the graph of that last move (the summary says so). Scripted `events`
//! are not applied; only `base_steps` move bases here.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;
use clap::Args;
use nalgebra::{Isometry3, Point3};
use relay::graph::{Reaches, ScenarioGraph, TaskReach};
use relay::planfile::PoseJson;
use relay::scenario::Scenario;
use relay::svg::{Footprint, Marker, TopView};
use serde::Serialize;
use ssg::Overlap;

use crate::exit::CmdResult;

/// Arguments of `relay ssg`.
#[derive(Debug, Args)]
pub struct SsgArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// The step `k` of the dynamic SSG: mobile bases stand where their `base_steps` put them.
    /// A step after the last base move keeps every base at its last pose (not an error).
    #[arg(long, default_value_t = 0)]
    pub step: usize,
    /// Print one JSON line `{"type":"ssg","data":{scenario, step, arms:[{id, base:{xyz,quat},
    /// reach:{centre,radius}, obstacles}], edges:[{from, to, lens:{kind, centre, normal,
    /// radius, handover_point}}], tasks:[{object, start, goal, reach_start, reach_goal, route,
    /// route_error}], components}}` (types of lines may be added over time).
    #[arg(long, conflicts_with = "dot")]
    pub json: bool,
    /// Print the graph in Graphviz DOT (nodes named by robot id).
    #[arg(long)]
    pub dot: bool,
    /// Also write a top view (x right, y up) to FILE as SVG: bases, workspaces, edges,
    /// obstacle footprints, each task's start (filled), goal (hollow) and route.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Serialize)]
struct ReachJson {
    centre: [f64; 3],
    radius: f64,
}

#[derive(Debug, Serialize)]
struct ArmJson {
    id: String,
    base: PoseJson,
    reach: ReachJson,
    obstacles: Vec<String>,
}

/// The shared region of an edge. `kind` is `lens` (two reach spheres cut: `centre`, `normal`
/// and `radius` of the intersection circle), `nested` (one sphere inside the other: the inner
/// ball's centre and radius, no normal) or `witness` (a point in both, neither normal nor
/// radius).
#[derive(Debug, Serialize)]
struct LensJson {
    kind: &'static str,
    centre: [f64; 3],
    normal: Option<[f64; 3]>,
    radius: Option<f64>,
    handover_point: [f64; 3],
}

#[derive(Debug, Serialize)]
struct EdgeJson {
    from: String,
    to: String,
    lens: LensJson,
}

#[derive(Debug, Serialize)]
struct TaskJson {
    object: String,
    start: PoseJson,
    goal: PoseJson,
    reach_start: Vec<String>,
    reach_goal: Vec<String>,
    route: Option<Vec<String>>,
    route_error: Option<String>,
}

#[derive(Debug, Serialize)]
struct SsgJson {
    scenario: String,
    step: usize,
    arms: Vec<ArmJson>,
    edges: Vec<EdgeJson>,
    tasks: Vec<TaskJson>,
    components: Vec<Vec<String>>,
}

fn p3(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

fn lens_json(o: &Overlap) -> LensJson {
    let handover_point = p3(&o.handover_point());
    match o {
        Overlap::Lens(l) => LensJson {
            kind: "lens",
            centre: p3(&l.circle_center),
            normal: Some([l.normal.x, l.normal.y, l.normal.z]),
            radius: Some(l.circle_radius),
            handover_point,
        },
        Overlap::Nested { inner } => LensJson {
            kind: "nested",
            centre: p3(&inner.center),
            normal: None,
            radius: Some(inner.radius),
            handover_point,
        },
        _ => LensJson {
            kind: "witness",
            centre: handover_point,
            normal: None,
            radius: None,
            handover_point,
        },
    }
}

fn data(scenario: &Scenario, g: &ScenarioGraph, tasks: &[TaskReach]) -> SsgJson {
    SsgJson {
        scenario: scenario.name.clone(),
        step: g.step,
        arms: g
            .arms
            .iter()
            .map(|a| ArmJson {
                id: a.robot.clone(),
                base: PoseJson::from(&a.base),
                reach: ReachJson {
                    centre: p3(&a.reach.centre),
                    radius: a.reach.radius,
                },
                obstacles: g.obstacles_in(scenario, a.id),
            })
            .collect(),
        edges: g
            .edges()
            .into_iter()
            .map(|r| {
                let [a, b] = r.arms();
                EdgeJson {
                    from: g.robot(a).to_owned(),
                    to: g.robot(b).to_owned(),
                    lens: lens_json(r.overlap()),
                }
            })
            .collect(),
        tasks: tasks
            .iter()
            .map(|t| TaskJson {
                object: t.object.clone(),
                start: PoseJson::from(&t.start),
                goal: PoseJson::from(&t.goal),
                reach_start: t.reach_start.clone(),
                reach_goal: t.reach_goal.clone(),
                route: t.route.as_ref().ok().map(|r| g.robots(&r.arms)),
                route_error: t.route.as_ref().err().map(|e| g.explain(e)),
            })
            .collect(),
        components: g.components(),
    }
}

fn xy(p: &Point3<f64>) -> [f64; 2] {
    [p.x, p.y]
}

fn xy_of(p: &Isometry3<f64>) -> [f64; 2] {
    [p.translation.x, p.translation.y]
}

/// The top view: obstacles, workspaces, edges between bases, bases, and per task its start,
/// goal and route — the object's way from its start through the handover points to its goal,
/// each leg in the colour of the arm that carries it.
pub(crate) fn top_view(scenario: &Scenario, g: &ScenarioGraph, tasks: &[TaskReach]) -> TopView {
    let mut v = TopView::new();
    v.set_title(&format!("{} — SSG at step {}", scenario.name, g.step));
    for o in &scenario.obstacles {
        v.add_obstacle(Footprint::of(&o.geometry, &o.pose), Some(&o.id));
    }
    for (i, a) in g.arms.iter().enumerate() {
        v.add_workspace(xy(&a.reach.centre), a.reach.radius, TopView::colour(i));
    }
    for r in g.edges() {
        let [a, b] = r.arms();
        v.add_edge(
            xy_of(&g.arms[a.0 as usize].base),
            xy_of(&g.arms[b.0 as usize].base),
        );
    }
    for (i, a) in g.arms.iter().enumerate() {
        v.add_base(xy_of(&a.base), &a.robot, TopView::colour(i));
    }
    for t in tasks {
        let (start, goal) = (xy_of(&t.start), xy_of(&t.goal));
        let first = t
            .route
            .as_ref()
            .ok()
            .and_then(|r| r.arms.first())
            .map_or(7, |a| a.0 as usize);
        let last = t
            .route
            .as_ref()
            .ok()
            .and_then(|r| r.arms.last())
            .map_or(7, |a| a.0 as usize);
        if let Ok(route) = &t.route {
            let mut from = start;
            for (k, arm) in route.arms.iter().enumerate() {
                let to = route.handovers.get(k).map_or(goal, |h| xy(&h.point));
                v.add_polyline("route", &[from, to], TopView::colour(arm.0 as usize), false);
                from = to;
            }
            for h in &route.handovers {
                v.add_point(
                    xy(&h.point),
                    Marker::Diamond,
                    TopView::colour(h.to.0 as usize),
                    None,
                );
            }
        }
        v.add_point(
            start,
            Marker::Filled,
            TopView::colour(first),
            Some(&t.object),
        );
        v.add_point(goal, Marker::Hollow, TopView::colour(last), None);
    }
    v
}

/// `(x, y, z)` to the millimetre, without a `-0.000`.
fn f3(p: &[f64; 3]) -> String {
    let c = |v: f64| {
        let s = format!("{v:.3}");
        if s == "-0.000" { "0.000".into() } else { s }
    };
    format!("({}, {}, {})", c(p[0]), c(p[1]), c(p[2]))
}

/// `n thing` or `n things`.
fn count(n: usize, thing: &str) -> String {
    format!("{n} {thing}{}", if n == 1 { "" } else { "s" })
}

fn list(v: &[String]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

fn summary(out: &mut impl Write, d: &SsgJson, steps: usize, file: &str) -> anyhow::Result<()> {
    writeln!(
        out,
        "{} ({file}): SSG at step {} — {}, {}, {}",
        d.scenario,
        d.step,
        count(d.arms.len(), "arm"),
        count(d.edges.len(), "edge"),
        count(d.components.len(), "component")
    )?;
    if steps <= 1 && d.step > 0 {
        writeln!(
            out,
            "  (no base moves in this scenario: every step has this graph)"
        )?;
    } else if d.step >= steps {
        writeln!(
            out,
            "  (the last base move is at step {}; every base stays at its pose from then on)",
            steps - 1
        )?;
    }
    writeln!(out, "arms:")?;
    for a in &d.arms {
        writeln!(
            out,
            "  {}: base {}, reach centre {} radius {:.3}, obstacles in workspace: {}",
            a.id,
            f3(&a.base.xyz),
            f3(&a.reach.centre),
            a.reach.radius,
            list(&a.obstacles)
        )?;
    }
    writeln!(out, "edges:")?;
    if d.edges.is_empty() {
        writeln!(out, "  none")?;
    }
    for e in &d.edges {
        let l = &e.lens;
        let shape = match (l.kind, l.radius) {
            ("lens", Some(r)) => format!("lens circle centre {} radius {r:.3}", f3(&l.centre)),
            ("nested", Some(r)) => format!("nested: inner ball {} radius {r:.3}", f3(&l.centre)),
            _ => format!("shared point {}", f3(&l.centre)),
        };
        writeln!(
            out,
            "  {} -- {}: {shape}, handover point {}",
            e.from,
            e.to,
            f3(&l.handover_point)
        )?;
    }
    writeln!(out, "tasks (advisory):")?;
    if d.tasks.is_empty() {
        writeln!(out, "  none")?;
    }
    for t in &d.tasks {
        writeln!(
            out,
            "  {}: start {} -> goal {}",
            t.object,
            f3(&t.start.xyz),
            f3(&t.goal.xyz)
        )?;
        writeln!(
            out,
            "    reach the start: {}; reach the goal: {}",
            list(&t.reach_start),
            list(&t.reach_goal)
        )?;
        match (&t.route, &t.route_error) {
            (Some(r), _) => writeln!(
                out,
                "    fewest handovers: {} ({})",
                r.join(" -> "),
                count(r.len() - 1, "handover")
            )?,
            (None, Some(e)) => writeln!(out, "    no route: {e}")?,
            (None, None) => {}
        }
    }
    writeln!(out, "components:")?;
    for c in &d.components {
        writeln!(out, "  [{}]", c.join(", "))?;
    }
    Ok(())
}

/// Runs `relay ssg`.
pub fn run(args: &SsgArgs) -> CmdResult {
    let scenario = Scenario::load(&args.scenario)?;
    let world = Arc::new(scenario.build_world()?);
    let reaches = Reaches::estimate(&scenario, &world)?;
    let g = ScenarioGraph::build(&scenario, &world, &reaches, args.step)?;
    let tasks = g.tasks(&scenario)?;
    let d = data(&scenario, &g, &tasks);
    if let Some(path) = &args.svg {
        top_view(&scenario, &g, &tasks)
            .write(path)
            .context("--svg")?;
    }
    let mut out = std::io::stdout().lock();
    if args.json {
        crate::json::line(&mut out, "ssg", &d)?;
    } else if args.dot {
        out.write_all(g.to_dot().as_bytes())?;
    } else {
        summary(
            &mut out,
            &d,
            world.steps(),
            &args.scenario.display().to_string(),
        )?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}
