//! The Shared Space Graph: arms as nodes, overlapping workspaces as edges (Def. 4.2.1).

use crate::error::SsgError;
use crate::geometry::Ball;
use crate::grid::{CellHasher, Entry, SpatialGrid};
use crate::ids::{ArmId, ObstacleId};
use crate::obstacle::Obstacle;
use crate::overlap::Overlap;
use crate::workspace::{InvalidWorkspace, ReachSphere, Workspace, world_ball};
use nalgebra::{Isometry3, Point3};
use petgraph::Undirected;
use petgraph::stable_graph::{EdgeIndex, NodeIndex, StableGraph};
use petgraph::visit::EdgeRef;
use serde::{Deserialize, Serialize};
use std::any::Any;
use std::collections::{BTreeSet, HashMap};
use std::fmt;
use std::hash::BuildHasherDefault;
use std::sync::Arc;

/// An arm: a node of the SSG. It has a stable [`ArmId`], a base pose and a workspace (given in
/// the base frame), plus the obstacle figures the graph keeps up to date for it.
#[derive(Clone, Debug)]
pub struct Arm {
    id: ArmId,
    label: Option<String>,
    base: Isometry3<f64>,
    workspace: Arc<dyn Workspace>,
    ball: Ball,
    sphere: bool,
    obstacle_count: usize,
    obstacle_volume: f64,
}

impl Arm {
    /// An arm with base pose `base` and workspace `workspace` (in the base frame).
    pub fn new(id: impl Into<ArmId>, base: Isometry3<f64>, workspace: impl Workspace) -> Self {
        Self::with_shared_workspace(id, base, Arc::new(workspace))
    }

    /// Like [`Arm::new`], sharing one workspace model between arms of the same type.
    pub fn with_shared_workspace(
        id: impl Into<ArmId>,
        base: Isometry3<f64>,
        workspace: Arc<dyn Workspace>,
    ) -> Self {
        let ball = world_ball(workspace.bounding_ball(), &base);
        let sphere = (&*workspace as &dyn Any).is::<ReachSphere>();
        Self {
            id: id.into(),
            label: None,
            base,
            workspace,
            ball,
            sphere,
            obstacle_count: 0,
            obstacle_volume: 0.0,
        }
    }

    /// The thesis's arm: base at `position` (no rotation), reach sphere of `reach` metres
    /// around it.
    ///
    /// ```
    /// let arm = ssg::Arm::reach_sphere(1, [0.0, 0.0, 0.0], 0.3).unwrap();
    /// assert!(arm.contains(&nalgebra::Point3::new(0.2, 0.0, 0.0)));
    /// ```
    pub fn reach_sphere(
        id: impl Into<ArmId>,
        position: [f64; 3],
        reach: f64,
    ) -> Result<Self, InvalidWorkspace> {
        let ws = ReachSphere::new(reach)?;
        Ok(Self::new(
            id,
            Isometry3::translation(position[0], position[1], position[2]),
            ws,
        ))
    }

    /// Gives the arm a human-readable name (used in exports).
    #[must_use]
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    /// The stable id.
    pub fn id(&self) -> ArmId {
        self.id
    }

    /// The label, if one was given.
    pub fn label(&self) -> Option<&str> {
        self.label.as_deref()
    }

    /// The label, or the id's display form.
    pub fn name(&self) -> String {
        self.label.clone().unwrap_or_else(|| self.id.to_string())
    }

    /// The base pose `x_i`.
    pub fn base(&self) -> &Isometry3<f64> {
        &self.base
    }

    /// The workspace model (base frame).
    pub fn workspace(&self) -> &dyn Workspace {
        &*self.workspace
    }

    /// The workspace's bounding ball in world coordinates.
    pub fn bounding_ball(&self) -> Ball {
        self.ball
    }

    /// Whether the world point `p` is in this arm's workspace.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        self.ball.radius > 0.0
            && nalgebra::distance_squared(&self.ball.center, p)
                < self.ball.radius * self.ball.radius
            && self.workspace.contains(&self.base, p)
    }

    /// The number of obstacles whose centre lies in the workspace (Def. 4.2.5), as of the
    /// graph this arm belongs to.
    pub fn obstacle_count(&self) -> usize {
        self.obstacle_count
    }

    /// The obstacle volume inside the workspace (m³), as of the graph this arm belongs to.
    pub fn obstacle_volume(&self) -> f64 {
        self.obstacle_volume
    }

    pub(crate) fn set_base_unchecked(&mut self, base: Isometry3<f64>) {
        self.set_base(base);
    }

    fn set_base(&mut self, base: Isometry3<f64>) {
        self.base = base;
        self.ball = world_ball(self.workspace.bounding_ball(), &base);
    }

    fn validate(&self) -> Result<(), SsgError> {
        let t = &self.base.translation.vector;
        let q = self.base.rotation.coords;
        if !(t.iter().all(|c| c.is_finite()) && q.iter().all(|c| c.is_finite())) {
            return Err(SsgError::NonFinitePose { arm: self.id });
        }
        let b = self.ball;
        if !(b.radius.is_finite() && b.radius > 0.0 && b.center.iter().all(|c| c.is_finite())) {
            return Err(SsgError::BadWorkspace { arm: self.id });
        }
        Ok(())
    }
}

impl fmt::Display for Arm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

/// An edge of the SSG: two arms whose workspaces overlap, and how (eq. 3.2.3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SharedRegion {
    arms: [ArmId; 2],
    overlap: Overlap,
}

impl SharedRegion {
    /// The two arms, lower id first. A lens's normal points from the first to the second.
    pub fn arms(&self) -> [ArmId; 2] {
        self.arms
    }

    /// The overlap.
    pub fn overlap(&self) -> &Overlap {
        &self.overlap
    }

    /// Where a handover between the two arms is first tried (see [`Overlap::handover_point`]).
    pub fn handover_point(&self) -> Point3<f64> {
        self.overlap.handover_point()
    }
}

impl fmt::Display for SharedRegion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = self.handover_point();
        write!(f, "({:.3}, {:.3}, {:.3})", p.x, p.y, p.z)
    }
}

/// Edges that appeared and disappeared between two states of a graph, as sorted pairs of arm
/// ids (lower first).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EdgeDiff {
    /// Edges present after but not before.
    pub added: Vec<(ArmId, ArmId)>,
    /// Edges present before but not after.
    pub removed: Vec<(ArmId, ArmId)>,
}

impl EdgeDiff {
    /// The diff that turns edge set `before` into `after`.
    pub fn between(before: &BTreeSet<(ArmId, ArmId)>, after: &BTreeSet<(ArmId, ArmId)>) -> Self {
        Self {
            added: after.difference(before).copied().collect(),
            removed: before.difference(after).copied().collect(),
        }
    }

    /// No edge changed.
    pub fn is_empty(&self) -> bool {
        self.added.is_empty() && self.removed.is_empty()
    }
}

fn pair(a: ArmId, b: ArmId) -> (ArmId, ArmId) {
    if a <= b { (a, b) } else { (b, a) }
}

/// The Shared Space Graph of a set of arms (ch. 3): one node per arm, one edge per pair of
/// overlapping workspaces, plus the obstacles that weigh the arms.
///
/// Arms are addressed by their [`ArmId`]; the petgraph indices behind them are never exposed.
/// Construction and updates use a uniform grid over the workspaces, so building costs about
/// `O(n · neighbours)` rather than `O(n²)`.
///
/// ```
/// use nalgebra::Point3;
/// use ssg::{Arm, SharedSpaceGraph};
/// let arms = [
///     Arm::reach_sphere(1, [0.0, 0.0, 0.0], 0.3).unwrap(),
///     Arm::reach_sphere(2, [0.5, 0.0, 0.0], 0.3).unwrap(),
///     Arm::reach_sphere(3, [1.0, 0.0, 0.0], 0.3).unwrap(),
/// ];
/// let g = SharedSpaceGraph::build(arms, []).unwrap();
/// assert_eq!(g.edge_count(), 2);
/// let route = g
///     .fewest_handovers(&Point3::new(-0.2, 0.0, 0.0), &Point3::new(1.2, 0.0, 0.0))
///     .unwrap();
/// assert_eq!(route.arms, vec![1.into(), 2.into(), 3.into()]);
/// assert!((route.handovers[0].point.x - 0.25).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct SharedSpaceGraph {
    pub(crate) graph: StableGraph<Arm, SharedRegion, Undirected>,
    pub(crate) index: HashMap<ArmId, NodeIndex, BuildHasherDefault<CellHasher>>,
    obstacles: Vec<Obstacle>,
    grid: SpatialGrid,
}

impl Default for SharedSpaceGraph {
    fn default() -> Self {
        Self::new()
    }
}

impl SharedSpaceGraph {
    /// An empty graph.
    pub fn new() -> Self {
        Self {
            graph: StableGraph::default(),
            index: HashMap::default(),
            obstacles: Vec::new(),
            grid: SpatialGrid::new(1.0),
        }
    }

    /// Builds the graph of `arms` with `obstacles` in one pass over a spatial grid whose cells
    /// are twice the largest reach.
    pub fn build(
        arms: impl IntoIterator<Item = Arm>,
        obstacles: impl IntoIterator<Item = Obstacle>,
    ) -> Result<Self, SsgError> {
        let mut arms: Vec<Arm> = arms.into_iter().collect();
        let mut max_r: f64 = 0.0;
        for a in &arms {
            a.validate()?;
            max_r = max_r.max(a.ball.radius);
        }
        let mut index = HashMap::with_capacity_and_hasher(arms.len(), Default::default());
        let mut graph = StableGraph::with_capacity(arms.len(), arms.len() * 4);
        let mut grid = SpatialGrid::with_capacity(2.0 * max_r, arms.len());
        // Store the nodes cell by cell (stable within a cell), so that the edge insertions below,
        // which go cell by cell, touch nearby nodes (a quarter off the build at 100,000 arms).
        arms.sort_by_cached_key(|a| grid.cell_of(&a.ball.center));
        for a in arms {
            let (id, sphere, ball) = (a.id, a.sphere, a.ball);
            let n = graph.add_node(a);
            if index.insert(id, n).is_some() {
                return Err(SsgError::DuplicateArm(id));
            }
            grid.insert(Entry {
                node: n,
                id,
                sphere,
                ball,
            });
        }
        let mut g = Self {
            graph,
            index,
            obstacles: Vec::new(),
            grid,
        };
        {
            let Self { graph, grid, .. } = &mut g;
            grid.for_each_overlapping_pair(|a, b| {
                let region = if a.sphere && b.sphere {
                    // Two reach spheres: the grid entries hold everything needed.
                    let (a, b) = if a.id <= b.id { (a, b) } else { (b, a) };
                    Overlap::of_balls(&a.ball, &b.ball).map(|overlap| SharedRegion {
                        arms: [a.id, b.id],
                        overlap,
                    })
                } else {
                    region_between(graph, a.node, b.node)
                };
                if let Some(region) = region {
                    graph.add_edge(a.node, b.node, region);
                }
            });
        }
        g.set_obstacles(obstacles)?;
        Ok(g)
    }

    /// Arms whose bounding balls overlap `n`'s (a superset of its neighbours), appended to
    /// `out`.
    fn candidates(&self, n: NodeIndex, out: &mut Vec<NodeIndex>) {
        let ball = self.graph[n].ball;
        self.grid.for_each_near(&ball.center, ball.radius, |e| {
            if e.node != n && ball.overlaps(&e.ball) {
                out.push(e.node);
            }
        });
    }

    /// The overlap of two arms' workspaces as an edge weight, lower id first.
    fn shared_region_of(&self, n: NodeIndex, m: NodeIndex) -> Option<SharedRegion> {
        region_between(&self.graph, n, m)
    }

    /// Adds an arm and its edges (only its neighbourhood is examined).
    pub fn add_arm(&mut self, mut arm: Arm) -> Result<(), SsgError> {
        arm.validate()?;
        if self.index.contains_key(&arm.id) {
            return Err(SsgError::DuplicateArm(arm.id));
        }
        if self.graph.node_count() == 0 {
            self.grid = SpatialGrid::new(2.0 * arm.ball.radius);
        }
        self.update_obstacle_figures(&mut arm);
        let e = Entry {
            node: NodeIndex::end(),
            id: arm.id,
            sphere: arm.sphere,
            ball: arm.ball,
        };
        let n = self.graph.add_node(arm);
        self.index.insert(e.id, n);
        self.grid.insert(Entry { node: n, ..e });
        self.connect(n);
        Ok(())
    }

    /// Removes an arm and its edges, returning it.
    pub fn remove_arm(&mut self, id: ArmId) -> Result<Arm, SsgError> {
        let n = self.index.remove(&id).ok_or(SsgError::UnknownArm(id))?;
        let c = self.graph[n].ball.center;
        self.grid.remove(n, &c);
        Ok(self.graph.remove_node(n).expect("indexed node exists"))
    }

    /// Moves one arm's base (a mobile base between steps `k` and `k+1`) and recomputes only
    /// that arm's edges and obstacle figures, using the spatial grid. Returns the edges that
    /// appeared and disappeared.
    pub fn move_arm(&mut self, id: ArmId, base: Isometry3<f64>) -> Result<EdgeDiff, SsgError> {
        let n = self.node(id)?;
        let mut moved = self.graph[n].clone();
        moved.set_base(base);
        moved.validate()?;
        let before = self.edges_of(n);
        let old_center = self.graph[n].ball.center;
        self.grid.remove(n, &old_center);
        self.update_obstacle_figures(&mut moved);
        let e = Entry {
            node: n,
            id,
            sphere: moved.sphere,
            ball: moved.ball,
        };
        self.graph[n] = moved;
        self.grid.insert(e);
        let old: Vec<EdgeIndex> = self.graph.edges(n).map(|e| e.id()).collect();
        for e in old {
            self.graph.remove_edge(e);
        }
        self.connect(n);
        Ok(EdgeDiff::between(&before, &self.edges_of(n)))
    }

    /// Adds the edges between `n` and every overlapping arm.
    fn connect(&mut self, n: NodeIndex) {
        let mut near = Vec::new();
        self.candidates(n, &mut near);
        near.sort_unstable();
        for m in near {
            if let Some(region) = self.shared_region_of(n, m) {
                self.graph.add_edge(n, m, region);
            }
        }
    }

    fn edges_of(&self, n: NodeIndex) -> BTreeSet<(ArmId, ArmId)> {
        self.graph
            .edges(n)
            .map(|e| {
                let [a, b] = e.weight().arms;
                (a, b)
            })
            .collect()
    }

    /// Replaces the obstacles and recomputes every arm's obstacle count and volume.
    pub fn set_obstacles(
        &mut self,
        obstacles: impl IntoIterator<Item = Obstacle>,
    ) -> Result<(), SsgError> {
        let obstacles: Vec<Obstacle> = obstacles.into_iter().collect();
        for (index, o) in obstacles.iter().enumerate() {
            o.validate()
                .map_err(|source| SsgError::Obstacle { index, source })?;
        }
        for a in self.graph.node_weights_mut() {
            a.obstacle_count = 0;
            a.obstacle_volume = 0.0;
        }
        self.obstacles = obstacles;
        for i in 0..self.obstacles.len() {
            self.account_obstacle(i);
        }
        Ok(())
    }

    /// Adds one obstacle, updating only the arms near it.
    pub fn add_obstacle(&mut self, obstacle: Obstacle) -> Result<ObstacleId, SsgError> {
        obstacle.validate().map_err(|source| SsgError::Obstacle {
            index: self.obstacles.len(),
            source,
        })?;
        self.obstacles.push(obstacle);
        let i = self.obstacles.len() - 1;
        self.account_obstacle(i);
        Ok(ObstacleId(i as u32))
    }

    fn account_obstacle(&mut self, i: usize) {
        let o = self.obstacles[i];
        let mut near = Vec::new();
        self.grid.for_each_near(&o.center, o.radius, |e| {
            if e.ball
                .overlaps(&Ball::new(o.center, o.radius.max(f64::MIN_POSITIVE)))
            {
                near.push(e.node);
            }
        });
        for m in near {
            let a = &mut self.graph[m];
            let (count, volume) = obstacle_figures(a, &o);
            a.obstacle_count += count;
            a.obstacle_volume += volume;
        }
    }

    fn update_obstacle_figures(&self, arm: &mut Arm) {
        arm.obstacle_count = 0;
        arm.obstacle_volume = 0.0;
        for o in &self.obstacles {
            let (c, v) = obstacle_figures(arm, o);
            arm.obstacle_count += c;
            arm.obstacle_volume += v;
        }
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The obstacles whose centre lies in an arm's workspace (those its cost counts).
    pub fn obstacles_in(&self, id: ArmId) -> Result<Vec<ObstacleId>, SsgError> {
        let a = self.arm(id).ok_or(SsgError::UnknownArm(id))?;
        Ok(self
            .obstacles
            .iter()
            .enumerate()
            .filter(|(_, o)| a.contains(&o.center))
            .map(|(i, _)| ObstacleId(i as u32))
            .collect())
    }

    pub(crate) fn node(&self, id: ArmId) -> Result<NodeIndex, SsgError> {
        self.index.get(&id).copied().ok_or(SsgError::UnknownArm(id))
    }

    /// The arm with this id.
    pub fn arm(&self, id: ArmId) -> Option<&Arm> {
        self.index.get(&id).map(|&n| &self.graph[n])
    }

    /// All arms, in the graph's storage order (spatial after [`build`](Self::build), then
    /// arms added later in the order added).
    pub fn arms(&self) -> impl Iterator<Item = &Arm> + '_ {
        self.graph.node_weights()
    }

    /// All arm ids, sorted.
    pub fn arm_ids(&self) -> Vec<ArmId> {
        let mut v: Vec<ArmId> = self.index.keys().copied().collect();
        v.sort_unstable();
        v
    }

    /// The number of arms.
    pub fn arm_count(&self) -> usize {
        self.graph.node_count()
    }

    /// The number of edges.
    pub fn edge_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// All edges.
    pub fn shared_regions(&self) -> impl Iterator<Item = &SharedRegion> + '_ {
        self.graph.edge_weights()
    }

    /// The edge between two arms, if their workspaces overlap.
    pub fn shared_region(&self, a: ArmId, b: ArmId) -> Option<&SharedRegion> {
        let (n, m) = (*self.index.get(&a)?, *self.index.get(&b)?);
        self.graph.find_edge(n, m).map(|e| &self.graph[e])
    }

    /// The arms whose workspaces overlap `id`'s, sorted.
    pub fn neighbors(&self, id: ArmId) -> Result<Vec<ArmId>, SsgError> {
        let n = self.node(id)?;
        let mut v: Vec<ArmId> = self.graph.neighbors(n).map(|m| self.graph[m].id).collect();
        v.sort_unstable();
        Ok(v)
    }

    /// Every edge as a sorted pair of ids.
    pub fn edge_set(&self) -> BTreeSet<(ArmId, ArmId)> {
        self.graph
            .edge_weights()
            .map(|r| pair(r.arms[0], r.arms[1]))
            .collect()
    }

    /// The edges that differ between `self` (before) and `other` (after).
    pub fn diff(&self, other: &SharedSpaceGraph) -> EdgeDiff {
        EdgeDiff::between(&self.edge_set(), &other.edge_set())
    }

    /// The arms whose workspace contains `p`, sorted (`ArmSet_init` / `ArmSet_goal`,
    /// Defs. 4.2.2-4.2.3). Uses the spatial grid.
    pub fn arms_reaching(&self, p: &Point3<f64>) -> Vec<ArmId> {
        let mut v = Vec::new();
        if !p.iter().all(|c| c.is_finite()) {
            return v;
        }
        self.grid.for_each_near(p, 0.0, |e| {
            if !e.ball.contains(p) {
                return;
            }
            let a = &self.graph[e.node];
            if a.contains(p) {
                v.push(a.id);
            }
        });
        v.sort_unstable();
        v
    }

    /// The connected components (each sorted; components ordered by their smallest id).
    pub fn components(&self) -> Vec<Vec<ArmId>> {
        let mut out: Vec<Vec<ArmId>> = crate::algo::connected_components(&self.graph)
            .into_iter()
            .map(|c| {
                let mut ids: Vec<ArmId> = c.into_iter().map(|n| self.graph[n].id).collect();
                ids.sort_unstable();
                ids
            })
            .collect();
        out.sort_unstable();
        out
    }
}

/// The overlap of two arms' workspaces as an edge weight, lower id first.
fn region_between(
    graph: &StableGraph<Arm, SharedRegion, Undirected>,
    n: NodeIndex,
    m: NodeIndex,
) -> Option<SharedRegion> {
    let (a, b) = (&graph[n], &graph[m]);
    let (a, b) = if a.id <= b.id { (a, b) } else { (b, a) };
    let overlap = if a.sphere && b.sphere {
        // What `ReachSphere::overlap` computes, without the virtual call.
        Overlap::of_balls(&a.ball, &b.ball)?
    } else {
        a.workspace.overlap(&a.base, &*b.workspace, &b.base)?
    };
    Some(SharedRegion {
        arms: [a.id, b.id],
        overlap,
    })
}

/// Obstacle figures of one arm for one obstacle: (1 if its centre is in the workspace,
/// volume inside the workspace).
fn obstacle_figures(arm: &Arm, o: &Obstacle) -> (usize, f64) {
    if !arm
        .ball
        .overlaps(&Ball::new(o.center, o.radius.max(f64::MIN_POSITIVE)))
    {
        return (0, 0.0);
    }
    let count = usize::from(arm.contains(&o.center));
    let volume = if o.radius > 0.0 {
        arm.workspace.volume_inside(&arm.base, &o.ball())
    } else {
        0.0
    };
    (count, volume)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm(id: u32, x: f64, y: f64, r: f64) -> Arm {
        Arm::reach_sphere(id, [x, y, 0.0], r).unwrap()
    }

    #[test]
    fn graphs_can_be_shared_between_threads() {
        fn send_sync<T: Send + Sync>() {}
        send_sync::<SharedSpaceGraph>();
    }

    #[test]
    fn edges_follow_def_4_2_1_strictly() {
        let g = SharedSpaceGraph::build(
            [
                arm(1, 0.0, 0.0, 0.3),
                arm(2, 0.6, 0.0, 0.3),
                arm(3, 0.59, 0.0, 0.3),
            ],
            [],
        )
        .unwrap();
        // d = 0.6 = l1 + l2: touching, no edge.
        assert!(g.shared_region(ArmId(1), ArmId(2)).is_none());
        let r = g.shared_region(ArmId(3), ArmId(1)).unwrap();
        assert_eq!(r.arms(), [ArmId(1), ArmId(3)]);
        assert_eq!(g.neighbors(ArmId(2)).unwrap(), vec![ArmId(3)]);
    }

    #[test]
    fn duplicate_and_unknown_ids_are_errors() {
        let e = SharedSpaceGraph::build([arm(1, 0.0, 0.0, 0.3), arm(1, 1.0, 0.0, 0.3)], []);
        assert_eq!(e.unwrap_err(), SsgError::DuplicateArm(ArmId(1)));
        let mut g = SharedSpaceGraph::new();
        assert_eq!(
            g.move_arm(ArmId(9), Isometry3::identity()).unwrap_err(),
            SsgError::UnknownArm(ArmId(9))
        );
        assert!(g.remove_arm(ArmId(9)).is_err());
    }

    #[test]
    fn non_finite_pose_is_rejected() {
        let mut g = SharedSpaceGraph::build([arm(1, 0.0, 0.0, 0.3)], []).unwrap();
        let bad = Isometry3::translation(f64::NAN, 0.0, 0.0);
        assert_eq!(
            g.move_arm(ArmId(1), bad).unwrap_err(),
            SsgError::NonFinitePose { arm: ArmId(1) }
        );
        // The failed move left the arm where it was.
        assert_eq!(g.arm(ArmId(1)).unwrap().base().translation.x, 0.0);
    }

    #[test]
    fn move_add_remove_keep_edges_consistent() {
        let mut g = SharedSpaceGraph::build(
            [
                arm(1, 0.0, 0.0, 0.3),
                arm(2, 0.5, 0.0, 0.3),
                arm(3, 2.0, 0.0, 0.3),
            ],
            [],
        )
        .unwrap();
        let d = g
            .move_arm(ArmId(3), Isometry3::translation(1.0, 0.0, 0.0))
            .unwrap();
        assert_eq!(d.added, vec![(ArmId(2), ArmId(3))]);
        assert!(d.removed.is_empty());
        let d = g
            .move_arm(ArmId(2), Isometry3::translation(0.0, 5.0, 0.0))
            .unwrap();
        assert_eq!(d.removed, vec![(ArmId(1), ArmId(2)), (ArmId(2), ArmId(3))]);
        g.add_arm(arm(4, 0.5, 0.0, 0.3)).unwrap();
        assert_eq!(g.neighbors(ArmId(4)).unwrap(), vec![ArmId(1), ArmId(3)]);
        g.remove_arm(ArmId(1)).unwrap();
        assert_eq!(g.neighbors(ArmId(4)).unwrap(), vec![ArmId(3)]);
        assert_eq!(g.arm_ids(), vec![ArmId(2), ArmId(3), ArmId(4)]);
    }

    #[test]
    fn obstacle_count_uses_centres_and_volume_is_exact() {
        let obstacles = [
            Obstacle::new(Point3::new(0.1, 0.0, 0.0), 0.05).unwrap(),
            // Centre outside, but the ball pokes in: no count, some volume.
            Obstacle::new(Point3::new(0.35, 0.0, 0.0), 0.1).unwrap(),
            Obstacle::new(Point3::new(3.0, 0.0, 0.0), 0.1).unwrap(),
        ];
        let g = SharedSpaceGraph::build([arm(1, 0.0, 0.0, 0.3)], obstacles).unwrap();
        let a = g.arm(ArmId(1)).unwrap();
        assert_eq!(a.obstacle_count(), 1);
        let expected = 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3)
            + crate::geometry::sphere_intersection_volume(0.3, 0.1, 0.35);
        assert!((a.obstacle_volume() - expected).abs() < 1e-15);
        assert_eq!(g.obstacles_in(ArmId(1)).unwrap(), vec![ObstacleId(0)]);
        let bad = Obstacle {
            center: Point3::origin(),
            radius: -1.0,
        };
        assert!(matches!(
            SharedSpaceGraph::build([], [bad]),
            Err(SsgError::Obstacle { index: 0, .. })
        ));
    }

    #[test]
    fn add_obstacle_and_move_update_the_figures() {
        let mut g =
            SharedSpaceGraph::build([arm(1, 0.0, 0.0, 0.3), arm(2, 1.0, 0.0, 0.3)], []).unwrap();
        g.add_obstacle(Obstacle::new(Point3::new(1.0, 0.1, 0.0), 0.0).unwrap())
            .unwrap();
        assert_eq!(g.arm(ArmId(2)).unwrap().obstacle_count(), 1);
        assert_eq!(g.arm(ArmId(1)).unwrap().obstacle_count(), 0);
        g.move_arm(ArmId(1), Isometry3::translation(0.9, 0.0, 0.0))
            .unwrap();
        assert_eq!(g.arm(ArmId(1)).unwrap().obstacle_count(), 1);
    }

    #[test]
    fn arms_reaching_matches_brute_force() {
        let arms: Vec<Arm> = (0..50)
            .map(|i| {
                arm(
                    i,
                    (i % 7) as f64 * 0.4,
                    (i / 7) as f64 * 0.45,
                    0.2 + 0.01 * (i % 5) as f64,
                )
            })
            .collect();
        let g = SharedSpaceGraph::build(arms.clone(), []).unwrap();
        for k in 0..200 {
            let p = Point3::new((k % 20) as f64 * 0.15, (k / 20) as f64 * 0.3, 0.05);
            let brute: Vec<ArmId> = arms
                .iter()
                .filter(|a| a.contains(&p))
                .map(|a| a.id())
                .collect();
            assert_eq!(g.arms_reaching(&p), brute);
        }
        assert!(g.arms_reaching(&Point3::new(f64::NAN, 0.0, 0.0)).is_empty());
    }

    #[test]
    fn components_are_sorted() {
        let g = SharedSpaceGraph::build(
            [
                arm(5, 0.0, 0.0, 0.3),
                arm(2, 5.0, 0.0, 0.3),
                arm(1, 0.4, 0.0, 0.3),
            ],
            [],
        )
        .unwrap();
        assert_eq!(
            g.components(),
            vec![vec![ArmId(1), ArmId(5)], vec![ArmId(2)]]
        );
    }
}
