//! The dynamic SSG (ch. 4): base poses `x_i(k)` and obstacles `e_p(k)` indexed by the step `k`;
//! edges appear and disappear as bases move, and the graph is updated incrementally.

use crate::error::SsgError;
use crate::graph::{Arm, EdgeDiff, SharedSpaceGraph};
use crate::ids::ArmId;
use crate::obstacle::Obstacle;
use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// The layout at one step `k` (ch. 4's `x_i(k)` and `e_p(k)`): the base poses that are set at
/// this step (an arm not listed keeps the pose it had at `k - 1`, or its initial pose) and
/// the obstacles present.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    /// Base poses set at this step.
    pub bases: BTreeMap<ArmId, Isometry3<f64>>,
    /// Every obstacle present at this step.
    pub obstacles: Vec<Obstacle>,
}

/// What changed between two steps.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepDiff {
    /// The step before.
    pub from_step: usize,
    /// The step after.
    pub to_step: usize,
    /// Arms whose base moved, sorted.
    pub moved: Vec<ArmId>,
    /// Edges that appeared and disappeared.
    pub edges: EdgeDiff,
    /// Arms whose obstacle count or obstacle volume changed, sorted.
    pub cost_changed: Vec<ArmId>,
    /// Whether the obstacle list changed.
    pub obstacles_changed: bool,
}

/// A Shared Space Graph that follows a sequence of [`Layout`]s (Algorithm 2's loop over `k`).
///
/// ```
/// use nalgebra::Isometry3;
/// use ssg::{Arm, ArmId, DynamicSsg, Layout};
/// let arms = vec![
///     Arm::reach_sphere(1, [0.0, 0.0, 0.0], 0.3).unwrap(),
///     Arm::reach_sphere(2, [2.0, 0.0, 0.0], 0.3).unwrap(),
/// ];
/// let mut step1 = Layout::default();
/// step1.bases.insert(ArmId(2), Isometry3::translation(0.5, 0.0, 0.0)); // the mobile base drives up
/// let mut d = DynamicSsg::new(arms, vec![Layout::default(), step1]).unwrap();
/// assert_eq!(d.graph().edge_count(), 0);
/// let diff = d.advance().unwrap().unwrap();
/// assert_eq!(diff.edges.added, vec![(ArmId(1), ArmId(2))]);
/// assert!(d.advance().unwrap().is_none()); // no step 2
/// ```
#[derive(Clone, Debug)]
pub struct DynamicSsg {
    graph: SharedSpaceGraph,
    initial: HashMap<ArmId, Isometry3<f64>>,
    layouts: Vec<Layout>,
    step: usize,
}

impl DynamicSsg {
    /// The graph of `arms` at step 0 of `layouts` (an empty list means one empty layout).
    pub fn new(arms: Vec<Arm>, mut layouts: Vec<Layout>) -> Result<Self, SsgError> {
        if layouts.is_empty() {
            layouts.push(Layout::default());
        }
        let initial: HashMap<ArmId, Isometry3<f64>> =
            arms.iter().map(|a| (a.id(), *a.base())).collect();
        let mut graph = SharedSpaceGraph::build(arms, [])?;
        for l in &layouts {
            check_layout(&graph, l)?;
        }
        // Step 0: place the arms the first layout moves, then its obstacles.
        for (&id, &base) in &layouts[0].bases {
            graph.move_arm(id, base)?;
        }
        graph.set_obstacles(layouts[0].obstacles.iter().copied())?;
        Ok(Self {
            graph,
            initial,
            layouts,
            step: 0,
        })
    }

    /// Appends a step.
    pub fn push_layout(&mut self, layout: Layout) -> Result<(), SsgError> {
        check_layout(&self.graph, &layout)?;
        self.layouts.push(layout);
        Ok(())
    }

    /// The current step `k`.
    pub fn step(&self) -> usize {
        self.step
    }

    /// The number of steps.
    pub fn len(&self) -> usize {
        self.layouts.len()
    }

    /// Always false: there is at least one step.
    pub fn is_empty(&self) -> bool {
        self.layouts.is_empty()
    }

    /// The layout of step `k`.
    pub fn layout(&self, k: usize) -> Option<&Layout> {
        self.layouts.get(k)
    }

    /// The graph at the current step.
    pub fn graph(&self) -> &SharedSpaceGraph {
        &self.graph
    }

    /// Goes to step `k + 1` incrementally; `None` at the last step.
    pub fn advance(&mut self) -> Result<Option<StepDiff>, SsgError> {
        if self.step + 1 >= self.layouts.len() {
            return Ok(None);
        }
        self.seek(self.step + 1).map(Some)
    }

    /// Goes to any step `k` (forwards or backwards) by moving only the arms whose pose differs
    /// and recomputing costs only if the obstacles differ.
    pub fn seek(&mut self, k: usize) -> Result<StepDiff, SsgError> {
        let target = self.poses_at(k)?;
        let from_step = self.step;
        let mut moved: Vec<ArmId> = target
            .iter()
            .filter(|(id, pose)| self.graph.arm(**id).is_some_and(|a| a.base() != *pose))
            .map(|(&id, _)| id)
            .collect();
        moved.sort_unstable();
        let incident = |g: &SharedSpaceGraph| -> BTreeSet<(ArmId, ArmId)> {
            moved
                .iter()
                .flat_map(|&id| {
                    g.neighbors(id)
                        .unwrap_or_default()
                        .into_iter()
                        .map(move |m| if id <= m { (id, m) } else { (m, id) })
                })
                .collect()
        };
        let before_edges = incident(&self.graph);
        let before_costs: HashMap<ArmId, (usize, f64)> = self
            .graph
            .arms()
            .map(|a| (a.id(), (a.obstacle_count(), a.obstacle_volume())))
            .collect();
        for &id in &moved {
            self.graph.move_arm(id, target[&id])?;
        }
        let obstacles_changed = self.graph.obstacles() != self.layouts[k].obstacles.as_slice();
        if obstacles_changed {
            self.graph
                .set_obstacles(self.layouts[k].obstacles.iter().copied())?;
        }
        let after_edges = incident(&self.graph);
        let mut cost_changed: Vec<ArmId> = self
            .graph
            .arms()
            .filter(|a| {
                before_costs.get(&a.id()) != Some(&(a.obstacle_count(), a.obstacle_volume()))
            })
            .map(|a| a.id())
            .collect();
        cost_changed.sort_unstable();
        self.step = k;
        Ok(StepDiff {
            from_step,
            to_step: k,
            moved,
            edges: EdgeDiff::between(&before_edges, &after_edges),
            cost_changed,
            obstacles_changed,
        })
    }

    /// The graph of step `k` built from scratch (what [`seek`](Self::seek) must agree with).
    pub fn rebuild_at(&self, k: usize) -> Result<SharedSpaceGraph, SsgError> {
        let poses = self.poses_at(k)?;
        let arms: Vec<Arm> = self
            .graph
            .arms()
            .map(|a| {
                let mut a = a.clone();
                a.set_base_unchecked(poses[&a.id()]);
                a
            })
            .collect();
        SharedSpaceGraph::build(arms, self.layouts[k].obstacles.iter().copied())
    }

    /// Every arm's base pose at step `k`.
    pub fn poses_at(&self, k: usize) -> Result<HashMap<ArmId, Isometry3<f64>>, SsgError> {
        if k >= self.layouts.len() {
            return Err(SsgError::UnknownStep {
                step: k,
                steps: self.layouts.len(),
            });
        }
        let mut poses = self.initial.clone();
        for s in &self.layouts[..=k] {
            poses.extend(s.bases.iter().map(|(&id, &p)| (id, p)));
        }
        Ok(poses)
    }
}

fn check_layout(g: &SharedSpaceGraph, l: &Layout) -> Result<(), SsgError> {
    if let Some(id) = l.bases.keys().find(|id| g.arm(**id).is_none()) {
        return Err(SsgError::UnknownArm(*id));
    }
    for (index, o) in l.obstacles.iter().enumerate() {
        o.validate()
            .map_err(|source| SsgError::Obstacle { index, source })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dynamic_graphs_can_be_shared_between_threads() {
        fn send_sync<T: Send + Sync>() {}
        send_sync::<DynamicSsg>();
        send_sync::<Layout>();
    }
}
