//! The Shared Space Graph of a scenario (thesis ch. 3-4): each robot an arm with its real
//! workspace — the reach sphere of its tool, estimated from its kinematics (the tool
//! positions of seeded random joint vectors and the smallest ball around them,
//! [`meetpoint::Arm::new`]) — and the scenario's obstacles as bounding spheres for the
//! obstacle costs. At step `k` every mobile base stands where its `base_steps` put it.
use std::sync::Arc;

use meetpoint::Sphere;
use motion::scene::{Geometry, World};
use nalgebra::{Isometry3, Point3};
use ssg::{Arm, ArmId, Obstacle, ReachSphere, Route, RouteError, SharedRegion, SharedSpaceGraph};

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
    /// The robots whose reach sphere holds the start (`ArmSet_init`, Def. 4.2.2), in
    /// scenario order.
    pub reach_start: Vec<String>,
    /// The robots whose reach sphere holds the goal (`ArmSet_goal`, Def. 4.2.3).
    pub reach_goal: Vec<String>,
    /// The fewest-handover chain (BFS, Def. 4.2.4), or why there is none
    /// ([`ScenarioGraph::explain`] words it with robot ids).
    pub route: Result<Route, RouteError>,
}

/// The reach sphere of each robot in its base frame, estimated once (mobile bases move the
/// sphere with them).
#[derive(Debug, Clone)]
pub struct Reaches {
    /// Centre (chain base frame) and radius per robot, scenario order.
    pub local: Vec<(Point3<f64>, f64)>,
}

impl Reaches {
    /// Estimates every robot's reach sphere from its kinematics (3000 seeded samples each).
    pub fn estimate(scenario: &Scenario, world: &World) -> Result<Reaches, ScenarioError> {
        let mut local = Vec::with_capacity(scenario.robots.len());
        for (i, r) in scenario.robots.iter().enumerate() {
            let place = format!("robots[{i}]");
            let chain = world.chain(&r.id).map_err(|e| err(scenario, &place, e))?;
            let arm = meetpoint::Arm::new(chain, Isometry3::identity(), r.tool)
                .map_err(|e| err(scenario, &place, e))?;
            local.push((arm.reach.centre, arm.reach.radius));
        }
        Ok(Reaches { local })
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
        Self::build_with(scenario, world, reaches, step, &|id| {
            world.base_pose_at(id, step)
        })
    }

    /// The graph with every base where `state` has it (a base moved by a scripted event).
    pub fn build_in(
        scenario: &Scenario,
        world: &Arc<World>,
        reaches: &Reaches,
        state: &motion::scene::State,
    ) -> Result<ScenarioGraph, ScenarioError> {
        Self::build_with(scenario, world, reaches, 0, &|id| {
            state.base_pose(world, id)
        })
    }

    fn build_with(
        scenario: &Scenario,
        world: &Arc<World>,
        reaches: &Reaches,
        step: usize,
        base_of: &dyn Fn(&str) -> Result<Isometry3<f64>, motion::scene::SceneError>,
    ) -> Result<ScenarioGraph, ScenarioError> {
        let _ = world;
        let mut arms = Vec::with_capacity(scenario.robots.len());
        let mut nodes = Vec::with_capacity(scenario.robots.len());
        for (i, r) in scenario.robots.iter().enumerate() {
            let place = format!("robots[{i}]");
            let base = base_of(&r.id).map_err(|e| err(scenario, &place, e))?;
            let (c, radius) = reaches.local[i];
            let ws = ReachSphere::with_center(c, radius).map_err(|e| err(scenario, &place, e))?;
            let id = ArmId(i as u32);
            nodes.push(Arm::new(id, base, ws).with_label(r.id.clone()));
            arms.push(ArmInfo {
                robot: r.id.clone(),
                id,
                base,
                tool: r.tool,
                reach: Sphere::new(base * c, radius),
            });
        }
        let obstacles = scenario
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let (c, r) = bounding_sphere(&o.geometry, &o.pose);
                Obstacle::new(c, r).map_err(|e| err(scenario, &format!("obstacles[{i}]"), e))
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

    /// The robots whose reach sphere holds `p`.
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
