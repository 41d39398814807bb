//! The Shared Space Graph of a scenario (thesis ch. 3-4): each robot an arm with its real
//! workspace — the reach sphere of its tool, estimated from its kinematics (the tool
//! positions of seeded random joint vectors and the smallest ball around them,
//! [`meetpoint::Arm::new`]) — and the scenario's obstacles as bounding spheres for the
//! obstacle costs. At step `k` every mobile base stands where its `base_steps` put it.
//!
//! A robot whose scenario entry names a `reach_map` gets that map as its workspace instead
//! ([`MapWorkspace`]): the graph's edges, and the robots reaching a task's start and goal,
//! then follow the map's voxels. The reach sphere is still estimated for every robot (the meet
//! points' analytic guess uses it).
use std::any::Any;
use std::sync::Arc;

use kinematics::ReachabilityMap;
use meetpoint::Sphere;
use motion::scene::{Geometry, World};
use nalgebra::{Isometry3, Point3, Vector3};
use ssg::geometry::Ball;
use ssg::{
    Arm, ArmId, Obstacle, Overlap, ReachSphere, Route, RouteError, SharedRegion, SharedSpaceGraph,
    Workspace,
};

use crate::scenario::{Scenario, ScenarioError};

/// One robot as the graph sees it.
#[derive(Debug, Clone)]
pub struct ArmInfo {
    /// The scenario's robot id.
    pub robot: String,
    /// The graph's id (the robot's index in the scenario).
    pub id: ArmId,
    /// The chain's base pose at this step.
    pub base: Isometry3<f64>,
    /// The tool frame in the tip link's frame.
    pub tool: Isometry3<f64>,
    /// The tool's reach sphere in the world at this step.
    pub reach: Sphere,
    /// The robot's reachability map (base frame), when the scenario names one: then it, not
    /// the sphere, is the robot's workspace in the graph.
    pub map: Option<Arc<ReachabilityMap>>,
}

/// The SSG of a scenario at one step, with the robot behind every arm.
#[derive(Debug)]
pub struct ScenarioGraph {
    /// The step.
    pub step: usize,
    /// The graph (arm ids are robot indices).
    pub graph: SharedSpaceGraph,
    /// The arms, in scenario order.
    pub arms: Vec<ArmInfo>,
}

/// What the graph says about one of the scenario's tasks: the arms that reach the object's
/// start (its pose in the scenario) and its goal, and the fewest-handover chain between them.
#[derive(Debug, Clone)]
pub struct TaskReach {
    /// The object's id.
    pub object: String,
    /// The object's start: its pose in the scenario.
    pub start: Isometry3<f64>,
    /// The task's goal pose.
    pub goal: Isometry3<f64>,
    /// The robots whose workspace (reach sphere, or map score above 0) holds the start
    /// (`ArmSet_init`, Def. 4.2.2), in scenario order.
    pub reach_start: Vec<String>,
    /// The robots whose workspace holds the goal (`ArmSet_goal`, Def. 4.2.3).
    pub reach_goal: Vec<String>,
    /// The fewest-handover chain (BFS, Def. 4.2.4), or why there is none
    /// ([`ScenarioGraph::explain`] words it with robot ids).
    pub route: Result<Route, RouteError>,
}

/// The reach sphere of each robot in its base frame, estimated once (mobile bases move the
/// sphere with them), and the reachability maps the scenario names.
#[derive(Debug, Clone)]
pub struct Reaches {
    /// Centre (chain base frame) and radius per robot, scenario order.
    pub local: Vec<(Point3<f64>, f64)>,
    /// The reachability map per robot (`robots[i].reach_map`), scenario order.
    pub maps: Vec<Option<Arc<ReachabilityMap>>>,
}

impl Reaches {
    /// Estimates every robot's reach sphere from its kinematics (3000 seeded samples each) and
    /// reads the maps the scenario names, each checked against the robot's chain
    /// ([`ReachabilityMap::check_chain`]). A map file that cannot be read or is damaged, a map
    /// of another chain, and a map for a robot whose `tool` offset has a translation are
    /// errors at `robots[i].reach_map` naming the file.
    pub fn estimate(scenario: &Scenario, world: &World) -> Result<Reaches, ScenarioError> {
        let mut local = Vec::with_capacity(scenario.robots.len());
        let mut maps = Vec::with_capacity(scenario.robots.len());
        // Robots of one model (same URDF, chain and tool) share one estimate: it is in the
        // chain's base frame and seeded, so a copy is what estimating again would give.
        let mut seen: Vec<(usize, (Point3<f64>, f64))> = Vec::new();
        for (i, r) in scenario.robots.iter().enumerate() {
            let place = format!("robots[{i}]");
            let chain = world.chain(&r.id).map_err(|e| err(scenario, &place, e))?;
            let same = seen.iter().find(|(j, _)| {
                let o = &scenario.robots[*j];
                o.urdf == r.urdf
                    && o.base_link == r.base_link
                    && o.tip_link == r.tip_link
                    && o.tool == r.tool
            });
            let reach = match same {
                Some((_, reach)) => *reach,
                None => {
                    let arm = meetpoint::Arm::new(chain, Isometry3::identity(), r.tool)
                        .map_err(|e| err(scenario, &place, e))?;
                    let reach = (arm.reach.centre, arm.reach.radius);
                    seen.push((i, reach));
                    reach
                }
            };
            local.push(reach);
            maps.push(match &r.reach_map {
                Some(path) => Some(Arc::new(load_map(scenario, i, path, chain)?)),
                None => None,
            });
        }
        Ok(Reaches { local, maps })
    }
}

/// Reads robot `i`'s map and checks that it describes the robot's tool.
fn load_map(
    scenario: &Scenario,
    i: usize,
    path: &std::path::Path,
    chain: &kinematics::Chain,
) -> Result<ReachabilityMap, ScenarioError> {
    let place = format!("robots[{i}].reach_map");
    // KinematicsError::MapFile names the file itself.
    let map = ReachabilityMap::load(path).map_err(|e| err(scenario, &place, e))?;
    let in_file = |e: &dyn std::fmt::Display| {
        err(
            scenario,
            &place,
            format!("reachability map file {}: {e}", path.display()),
        )
    };
    map.check_chain(chain).map_err(|e| in_file(&e))?;
    let offset = scenario.robots[i].tool.translation.vector;
    if offset.norm() > 1e-9 {
        return Err(in_file(&format!(
            "the map covers the tip link '{}', but the robot's tool is {:.4} m from it              (robots[{i}].tool); a map of a tool offset with a translation is not supported",
            map.tip(),
            offset.norm()
        )));
    }
    Ok(map)
}

/// A robot's workspace from its reachability map (in the chain's base frame): the points
/// whose voxel has a score above 0 ([`ReachabilityMap::score`], O(1) per point).
///
/// [`Workspace::overlap`] is exact at the map's resolution: two arms overlap where a
/// reachable voxel centre of one lies in a reachable voxel of the other (both ways when both
/// are maps, so the answer does not depend on which arm is asked), and the handover point is
/// the hit nearest to the mean of the hits. With a reach sphere on the other side, the map's
/// reachable voxel centres inside the sphere.
#[derive(Debug, Clone)]
pub struct MapWorkspace {
    map: Arc<ReachabilityMap>,
}

impl MapWorkspace {
    /// The workspace of `map`.
    pub fn new(map: Arc<ReachabilityMap>) -> MapWorkspace {
        MapWorkspace { map }
    }

    /// The map.
    pub fn map(&self) -> &ReachabilityMap {
        &self.map
    }

    /// The world positions of the map's reachable voxel centres (base at `pose`) that lie in
    /// `other` placed at `other_pose`.
    fn centres_in(
        &self,
        pose: &Isometry3<f64>,
        other: &dyn Workspace,
        other_pose: &Isometry3<f64>,
    ) -> Vec<Point3<f64>> {
        let other_ball = ssg::world_ball(other.bounding_ball(), other_pose);
        (0..self.map.voxels().len())
            .filter(|&i| self.map.voxels()[i].reachable_orientations > 0)
            .map(|i| self.map.centre_of(i))
            .filter(|c| self.contains_local(c))
            .map(|c| pose * c)
            .filter(|p| (p - other_ball.center).norm() <= other_ball.radius)
            .filter(|p| other.contains(other_pose, p))
            .collect()
    }
}

impl Workspace for MapWorkspace {
    fn bounding_ball(&self) -> Ball {
        let b = self.map.reach_bound();
        Ball {
            center: b.centre,
            radius: b.radius,
        }
    }

    fn contains_local(&self, p: &Point3<f64>) -> bool {
        self.map.score(p) > 0.0
    }

    fn overlap(
        &self,
        pose: &Isometry3<f64>,
        other: &dyn Workspace,
        other_pose: &Isometry3<f64>,
    ) -> Option<Overlap> {
        let mut hits = self.centres_in(pose, other, other_pose);
        let cell = self.map.voxel_size().powi(3);
        let mut volume = hits.len() as f64 * cell;
        if let Some(them) = (other as &dyn Any).downcast_ref::<MapWorkspace>() {
            let theirs = them.centres_in(other_pose, self, pose);
            if hits.is_empty() {
                volume = theirs.len() as f64 * them.map.voxel_size().powi(3);
            }
            hits.extend(theirs);
        }
        if hits.is_empty() {
            return None;
        }
        let mean = hits.iter().fold(Vector3::zeros(), |acc, p| acc + p.coords) / hits.len() as f64;
        let point = *hits.iter().min_by(|a, b| {
            (a.coords - mean)
                .norm_squared()
                .total_cmp(&(b.coords - mean).norm_squared())
        })?;
        Some(Overlap::Witness {
            point,
            volume: Some(volume),
        })
    }
}

fn err(s: &Scenario, place: &str, e: impl std::fmt::Display) -> ScenarioError {
    ScenarioError {
        file: s.path.clone(),
        place: place.into(),
        message: e.to_string(),
    }
}

/// The bounding sphere of a shape at `pose`.
pub fn bounding_sphere(g: &Geometry, pose: &Isometry3<f64>) -> (Point3<f64>, f64) {
    let c = Point3::from(pose.translation.vector);
    let r = match g {
        Geometry::Box { size } => size.norm() / 2.0,
        Geometry::Sphere { radius } => *radius,
        Geometry::Cylinder { radius, length } => radius.hypot(length / 2.0),
        Geometry::Capsule { radius, length } => radius + length / 2.0,
        Geometry::ConvexMesh { points } => {
            points.iter().map(|p| p.coords.norm()).fold(0.0, f64::max)
        }
        Geometry::TriangleMesh { vertices, .. } => {
            vertices.iter().map(|p| p.coords.norm()).fold(0.0, f64::max)
        }
    };
    (c, r)
}

impl ScenarioGraph {
    /// The graph at step `step` (0: the scenario's base poses).
    pub fn build(
        scenario: &Scenario,
        world: &Arc<World>,
        reaches: &Reaches,
        step: usize,
    ) -> Result<ScenarioGraph, ScenarioError> {
        Self::build_with(scenario, world, reaches, step, &[], &|id| {
            world.base_pose_at(id, step)
        })
    }

    /// The graph with every base where `state` has it (a base moved by a scripted event) and
    /// the obstacles scripted events have `added` besides the scenario's (in the SSG's
    /// obstacle costs, after the scenario's).
    pub fn build_in(
        scenario: &Scenario,
        world: &Arc<World>,
        reaches: &Reaches,
        state: &motion::scene::State,
        added: &[crate::scenario::SolidSpec],
    ) -> Result<ScenarioGraph, ScenarioError> {
        Self::build_with(scenario, world, reaches, 0, added, &|id| {
            state.base_pose(world, id)
        })
    }

    fn build_with(
        scenario: &Scenario,
        world: &Arc<World>,
        reaches: &Reaches,
        step: usize,
        added: &[crate::scenario::SolidSpec],
        base_of: &dyn Fn(&str) -> Result<Isometry3<f64>, motion::scene::SceneError>,
    ) -> Result<ScenarioGraph, ScenarioError> {
        let _ = world;
        let mut arms = Vec::with_capacity(scenario.robots.len());
        let mut nodes = Vec::with_capacity(scenario.robots.len());
        for (i, r) in scenario.robots.iter().enumerate() {
            let place = format!("robots[{i}]");
            let base = base_of(&r.id).map_err(|e| err(scenario, &place, e))?;
            let (c, radius) = reaches.local[i];
            let id = ArmId(i as u32);
            let map = reaches.maps.get(i).cloned().flatten();
            let node = match &map {
                Some(m) => Arm::new(id, base, MapWorkspace::new(Arc::clone(m))),
                None => {
                    let ws = ReachSphere::with_center(c, radius)
                        .map_err(|e| err(scenario, &place, e))?;
                    Arm::new(id, base, ws)
                }
            };
            nodes.push(node.with_label(r.id.clone()));
            arms.push(ArmInfo {
                robot: r.id.clone(),
                id,
                base,
                tool: r.tool,
                reach: Sphere::new(base * c, radius),
                map,
            });
        }
        let obstacles = scenario
            .obstacles
            .iter()
            .chain(added)
            .enumerate()
            .map(|(i, o)| {
                let (c, r) = bounding_sphere(&o.geometry, &o.pose);
                let place = if i < scenario.obstacles.len() {
                    format!("obstacles[{i}]")
                } else {
                    format!("events (obstacle '{}')", o.id)
                };
                Obstacle::new(c, r).map_err(|e| err(scenario, &place, e))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let graph =
            SharedSpaceGraph::build(nodes, obstacles).map_err(|e| err(scenario, "robots", e))?;
        Ok(ScenarioGraph { step, graph, arms })
    }

    /// The robot id of a graph arm.
    pub fn robot(&self, id: ArmId) -> &str {
        &self.arms[id.0 as usize].robot
    }

    /// The robots whose workspace (reach sphere, or map score above 0) holds `p`.
    pub fn robots_reaching(&self, p: &Point3<f64>) -> Vec<String> {
        self.graph
            .arms_reaching(p)
            .into_iter()
            .map(|id| self.robot(id).to_owned())
            .collect()
    }

    /// The connected components, as robot ids.
    pub fn components(&self) -> Vec<Vec<String>> {
        self.graph
            .components()
            .into_iter()
            .map(|c| self.robots(&c))
            .collect()
    }

    /// The robot ids of graph arms.
    pub fn robots(&self, ids: &[ArmId]) -> Vec<String> {
        ids.iter().map(|&id| self.robot(id).to_owned()).collect()
    }

    /// The edges, sorted by their pair of arms (scenario order, the lower first; a lens's
    /// normal points from the first to the second).
    pub fn edges(&self) -> Vec<&SharedRegion> {
        let mut v: Vec<&SharedRegion> = self.graph.shared_regions().collect();
        v.sort_by_key(|r| r.arms());
        v
    }

    /// The ids of the scenario's obstacles whose centre lies in arm `id`'s workspace (those
    /// its obstacle cost counts, Def. 4.2.5). `scenario` must be the one the graph was built
    /// from.
    pub fn obstacles_in(&self, scenario: &Scenario, id: ArmId) -> Vec<String> {
        self.graph
            .obstacles_in(id)
            .unwrap_or_default()
            .into_iter()
            .filter_map(|o| scenario.obstacles.get(o.0 as usize))
            .map(|o| o.id.clone())
            .collect()
    }

    /// Every task of `scenario` (the one the graph was built from) as the graph sees it.
    pub fn tasks(&self, scenario: &Scenario) -> Result<Vec<TaskReach>, ScenarioError> {
        scenario
            .tasks
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let object = scenario
                    .objects
                    .iter()
                    .find(|o| o.solid.id == t.object)
                    .ok_or_else(|| {
                        err(
                            scenario,
                            &format!("tasks[{i}].object"),
                            format!("no object '{}'", t.object),
                        )
                    })?;
                let start = object.solid.pose;
                let (from, to) = (
                    Point3::from(start.translation.vector),
                    Point3::from(t.goal.translation.vector),
                );
                Ok(TaskReach {
                    object: t.object.clone(),
                    start,
                    goal: t.goal,
                    reach_start: self.robots_reaching(&from),
                    reach_goal: self.robots_reaching(&to),
                    route: self.graph.fewest_handovers(&from, &to),
                })
            })
            .collect()
    }

    /// Why there is no route, in robot ids (the text of [`RouteError`] names graph ids).
    pub fn explain(&self, e: &RouteError) -> String {
        let p = |p: &Point3<f64>| format!("({:.3}, {:.3}, {:.3})", p.x, p.y, p.z);
        let list = |ids: &[ArmId]| self.robots(ids).join(", ");
        match e {
            RouteError::NoArmReachesStart { point } => {
                format!("no robot reaches the start {}", p(point))
            }
            RouteError::NoArmReachesGoal { point } => {
                format!("no robot reaches the goal {}", p(point))
            }
            RouteError::Disconnected {
                start_arms,
                goal_arms,
                start_component,
            } => format!(
                "the robots reaching the start ({}) and those reaching the goal ({}) lie in \
                 different components of the graph; the start's component is [{}]",
                list(start_arms),
                list(goal_arms),
                list(start_component)
            ),
            other => other.to_string(),
        }
    }

    /// The graph in Graphviz DOT: an undirected graph `ssg` with one node per robot (named
    /// and labelled by its id, scenario order, with its obstacle count) and one edge per
    /// shared region (labelled with its handover point).
    pub fn to_dot(&self) -> String {
        use std::fmt::Write as _;
        let q = |s: &str| format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""));
        let mut s = String::from("graph ssg {\n");
        for a in &self.arms {
            let n = self.graph.arm(a.id).map_or(0, Arm::obstacle_count);
            let _ = writeln!(
                s,
                "    {} [label={} obstacles={n}];",
                q(&a.robot),
                q(&a.robot)
            );
        }
        for r in self.edges() {
            let [a, b] = r.arms();
            let h = r.handover_point();
            let _ = writeln!(
                s,
                "    {} -- {} [label=\"({:.3}, {:.3}, {:.3})\"];",
                q(self.robot(a)),
                q(self.robot(b)),
                h.x,
                h.y,
                h.z
            );
        }
        s.push_str("}\n");
        s
    }
}
