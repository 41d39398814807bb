//! `relay plan --svg FILE`: the plan seen from above, in the spirit of the thesis's figures —
//! the SSG's picture (obstacles, workspaces, edges, bases; `relay ssg --svg`), and over it
//! per task the object's start (filled) and goal (hollow), its way through the meet points
//! (diamonds) in the colour of the arm carrying each leg, and every arm's tool path in its
//! colour (dashed while its hand is empty). Tool positions come from the scene's forward
//! kinematics at every trajectory sample, with each base where the plan's base moves put it.
use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use motion::scene::Scene;
use nalgebra::Point3;
use relay::graph::{Reaches, ScenarioGraph};
use relay::planfile::PlanFile;
use relay::scenario::Scenario;
use relay::svg::{Marker, TopView};

/// Writes the top view of `plan` to `path` (whole or not at all).
pub fn write(scenario: &Scenario, plan: &PlanFile, path: &Path) -> anyhow::Result<()> {
    let world = Arc::new(scenario.build_world()?);
    let reaches = Reaches::estimate(scenario, &world)?;
    let graph = ScenarioGraph::build(scenario, &world, &reaches, 0)?;
    let mut v = super::ssg::top_view(scenario, &graph, &[]);
    v.set_title(&format!(
        "{} — plan, makespan {:.2} s",
        scenario.name, plan.makespan
    ));
    let colour = |robot: &str| {
        TopView::colour(
            scenario
                .robots
                .iter()
                .position(|r| r.id == robot)
                .unwrap_or(0),
        )
    };
    let mut scene = Scene::new(world.clone(), scenario.initial_state(&world)?)?;
    let mut moves = plan.base_moves.iter().peekable();
    let mut motions: Vec<_> = plan.motions.iter().collect();
    motions.sort_by(|a, b| a.start.total_cmp(&b.start));
    for m in motions {
        while let Some(bm) = moves.next_if(|bm| bm.t <= m.start + 1e-9) {
            for b in &bm.bases {
                let pose = b
                    .pose
                    .to_isometry()
                    .with_context(|| format!("base move of '{}'", b.id))?;
                scene.set_base_pose(&b.id, pose)?;
            }
        }
        let r = scenario
            .robot(&m.arm)
            .with_context(|| format!("no robot '{}'", m.arm))?;
        let mut pts = Vec::with_capacity(m.trajectory.len());
        for s in &m.trajectory {
            let tool = scene.link_pose(&m.arm, &s.q, &r.tip_link)? * r.tool;
            pts.push([tool.translation.x, tool.translation.y]);
        }
        let empty = m.object.is_none()
            || matches!(m.kind.name(), "transit" | "pick" | "handover" | "retreat");
        v.add_polyline("tool_path", &pts, colour(&m.arm), empty);
    }
    let mut where_is: std::collections::HashMap<&str, Point3<f64>> = scenario
        .objects
        .iter()
        .map(|o| {
            (
                o.solid.id.as_str(),
                Point3::from(o.solid.pose.translation.vector),
            )
        })
        .collect();
    for t in &plan.tasks {
        let start = where_is[t.object.as_str()];
        let goal = Point3::from(t.goal.xyz);
        let mut from = [start.x, start.y];
        for (k, arm) in t.arms.iter().enumerate() {
            let to = t.meet_points.get(k).map_or([goal.x, goal.y], |m| {
                [m.object_pose.xyz[0], m.object_pose.xyz[1]]
            });
            v.add_polyline("chain", &[from, to], colour(arm), false);
            from = to;
        }
        for m in &t.meet_points {
            v.add_point(
                [m.object_pose.xyz[0], m.object_pose.xyz[1]],
                Marker::Diamond,
                colour(&m.to),
                None,
            );
        }
        let first = t.arms.first().map_or("", String::as_str);
        let last = t.arms.last().map_or("", String::as_str);
        v.add_point(
            [start.x, start.y],
            Marker::Filled,
            colour(first),
            Some(&t.object),
        );
        v.add_point([goal.x, goal.y], Marker::Hollow, colour(last), None);
        where_is.insert(t.object.as_str(), goal);
    }
    v.write(path)?;
    Ok(())
}
