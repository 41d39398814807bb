//! Arm sequences from a start point to a goal point: fewest handovers (BFS, Def. 4.2.4), least
//! cost (Dijkstra, Def. 4.2.7), the k best alternatives (Yen), and the check of conditions
//! 3.2.1-3.2.3.

use crate::algo;
use crate::cost::{Cost, CostAndHops};
use crate::error::RouteError;
use crate::graph::SharedSpaceGraph;
use crate::ids::ArmId;
use crate::overlap::Overlap;
use nalgebra::Point3;
use petgraph::stable_graph::NodeIndex;
use petgraph::visit::EdgeRef;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::collections::{BTreeSet, HashSet};

/// One handover of a sequence: `from` gives the object to `to` in their shared region.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Handover {
    /// The giving arm.
    pub from: ArmId,
    /// The receiving arm.
    pub to: ArmId,
    /// The first meet-point guess: [`Overlap::handover_point`] of the shared region.
    pub point: Point3<f64>,
    /// The shared region.
    pub overlap: Overlap,
}

/// An arm sequence `S = {s_1, ..., s_K}` that relays an object from a start point to a goal
/// point, with the `K - 1` handovers between consecutive arms.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Route {
    /// The arms in order: the first reaches the start, the last the goal.
    pub arms: Vec<ArmId>,
    /// The handovers, `arms.len() - 1` of them.
    pub handovers: Vec<Handover>,
    /// The cost under the model the query used (handovers for a fewest-handover query).
    pub cost: f64,
}

impl Route {
    /// The number of handovers, `K - 1`.
    pub fn handover_count(&self) -> usize {
        self.handovers.len()
    }
}

/// A way in which a sequence breaks conditions 3.2.1-3.2.3.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RouteViolation {
    /// The sequence has no arm.
    #[error("the sequence is empty")]
    Empty,
    /// An arm of the sequence is not in the graph.
    #[error("arm {0} is not in the graph")]
    UnknownArm(ArmId),
    /// An arm appears twice.
    #[error("arm {0} appears twice")]
    RepeatedArm(ArmId),
    /// Eq. 3.2.1: the first arm does not reach the start.
    #[error("eq. 3.2.1: the first arm {0} does not reach the start")]
    StartNotReached(ArmId),
    /// Eq. 3.2.2: the last arm does not reach the goal.
    #[error("eq. 3.2.2: the last arm {0} does not reach the goal")]
    GoalNotReached(ArmId),
    /// Eq. 3.2.3: consecutive arms share no workspace.
    #[error("eq. 3.2.3: arms {0} and {1} share no workspace")]
    NoSharedWorkspace(ArmId, ArmId),
    /// The handover list does not match the arms, or a handover point is outside one of the
    /// two workspaces.
    #[error("handover {index} is not a point shared by arms {from} and {to}")]
    BadHandover {
        /// Its position in the list.
        index: usize,
        /// The giving arm.
        from: ArmId,
        /// The receiving arm.
        to: ArmId,
    },
}

impl SharedSpaceGraph {
    /// The sequence with the fewest handovers (BFS, Def. 4.2.4) from any arm that reaches
    /// `from` to any arm that reaches `to`; its cost is the number of handovers.
    pub fn fewest_handovers(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
    ) -> Result<Route, RouteError> {
        self.fewest_handovers_avoiding(from, to, &BTreeSet::new())
    }

    /// [`fewest_handovers`](Self::fewest_handovers) using no arm of `avoid` (arms busy with
    /// another delivery, Scheme 2).
    pub fn fewest_handovers_avoiding(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
        avoid: &BTreeSet<ArmId>,
    ) -> Result<Route, RouteError> {
        let (starts, goals) = self.endpoints(from, to, avoid)?;
        let goal_set: HashSet<NodeIndex> = goals.iter().copied().collect();
        let allowed = |n: NodeIndex| !avoid.contains(&self.graph[n].id());
        match algo::fewest_hops(
            &self.graph,
            starts.iter().copied(),
            |n| goal_set.contains(&n),
            allowed,
        ) {
            Some(nodes) => {
                let hops = nodes.len() - 1;
                Ok(self.route_from_nodes(&nodes, hops as f64))
            }
            None => Err(self.disconnected(&starts, &goals, avoid)),
        }
    }

    /// The least-cost sequence (Dijkstra, Def. 4.2.7) under `cost`; among equal costs, the one
    /// with the fewest handovers.
    pub fn least_cost(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
        cost: &Cost<'_>,
    ) -> Result<Route, RouteError> {
        self.least_cost_avoiding(from, to, cost, &BTreeSet::new())
    }

    /// [`least_cost`](Self::least_cost) using no arm of `avoid`.
    pub fn least_cost_avoiding(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
        cost: &Cost<'_>,
        avoid: &BTreeSet<ArmId>,
    ) -> Result<Route, RouteError> {
        let mut routes = self.k_best_avoiding(from, to, cost, 1, avoid)?;
        Ok(routes.remove(0))
    }

    /// Up to `k` least-cost sequences, best first, all different (Yen's algorithm): the
    /// alternatives to fall back on when a meet point of the best one fails later. Returns at
    /// least one route or an error.
    pub fn k_best(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
        cost: &Cost<'_>,
        k: usize,
    ) -> Result<Vec<Route>, RouteError> {
        self.k_best_avoiding(from, to, cost, k, &BTreeSet::new())
    }

    /// [`k_best`](Self::k_best) using no arm of `avoid`.
    pub fn k_best_avoiding(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
        cost: &Cost<'_>,
        k: usize,
        avoid: &BTreeSet<ArmId>,
    ) -> Result<Vec<Route>, RouteError> {
        let (starts, goals) = self.endpoints(from, to, avoid)?;
        let invalid: RefCell<Option<RouteError>> = RefCell::new(None);
        let check = |what: &dyn Fn() -> String, v: f64| -> Option<f64> {
            if v.is_finite() && v >= 0.0 {
                Some(v)
            } else {
                invalid
                    .borrow_mut()
                    .get_or_insert_with(|| RouteError::InvalidCost {
                        what: what(),
                        value: v,
                    });
                None
            }
        };
        let mut sources = Vec::with_capacity(starts.len());
        for &s in &starts {
            let arm = &self.graph[s];
            if let Some(c) = check(&|| arm.id().to_string(), cost.arm_cost(arm)) {
                sources.push((s, CostAndHops { cost: c, hops: 0 }));
            }
        }
        let goal_set: HashSet<NodeIndex> = goals.iter().copied().collect();
        let edge_cost =
            |e: petgraph::stable_graph::EdgeReference<'_, crate::graph::SharedRegion>| {
                let (a, b) = (&self.graph[e.source()], &self.graph[e.target()]);
                if avoid.contains(&b.id()) {
                    return None;
                }
                let h = check(
                    &|| format!("{} -> {}", a.id(), b.id()),
                    cost.handover_cost(a, b, e.weight()),
                )?;
                let n = check(&|| b.id().to_string(), cost.arm_cost(b))?;
                Some(CostAndHops {
                    cost: h + n,
                    hops: 1,
                })
            };
        let paths = algo::k_least_cost(
            &self.graph,
            &sources,
            |n| goal_set.contains(&n),
            edge_cost,
            k.max(1),
        );
        if let Some(e) = invalid.into_inner() {
            return Err(e);
        }
        if paths.is_empty() {
            return Err(self.disconnected(&starts, &goals, avoid));
        }
        Ok(paths
            .into_iter()
            .map(|p| self.route_from_nodes(&p.nodes, p.cost.cost))
            .collect())
    }

    /// The cost of the arm sequence `arms` under `cost`: the arm cost of each arm it lists
    /// plus the handover cost of each consecutive pair, the measure [`least_cost`] and
    /// [`k_best`] minimise (a returned route's [`Route::cost`]). An arm listed twice (a regrasp:
    /// the holder hands the object on and takes it back) counts twice. `None` when an arm is
    /// not in the graph, two consecutive arms share no workspace, or a cost is negative or
    /// not finite.
    ///
    /// [`least_cost`]: Self::least_cost
    /// [`k_best`]: Self::k_best
    ///
    /// ```
    /// use ssg::{Arm, ArmId, Cost, Obstacle, SharedSpaceGraph};
    /// use nalgebra::Point3;
    /// let g = SharedSpaceGraph::build(
    ///     [
    ///         Arm::reach_sphere(0, [0.0, 0.0, 0.0], 0.5).unwrap(),
    ///         Arm::reach_sphere(1, [0.8, 0.0, 0.0], 0.5).unwrap(),
    ///     ],
    ///     [Obstacle::new(Point3::new(0.8, 0.1, 0.0), 0.05).unwrap()],
    /// )
    /// .unwrap();
    /// let (a, b) = (ArmId(0), ArmId(1));
    /// assert_eq!(g.sequence_cost(&[a, b], &Cost::Hops), Some(1.0));
    /// assert_eq!(g.sequence_cost(&[a, b], &Cost::ObstacleCount), Some(1.0));
    /// assert_eq!(g.sequence_cost(&[a, b, a], &Cost::ObstacleCount), Some(1.0));
    /// assert_eq!(g.sequence_cost(&[a, ArmId(7)], &Cost::Hops), None);
    /// ```
    pub fn sequence_cost(&self, arms: &[ArmId], cost: &Cost<'_>) -> Option<f64> {
        let ok = |v: f64| (v.is_finite() && v >= 0.0).then_some(v);
        let mut total = 0.0;
        for (i, id) in arms.iter().enumerate() {
            let arm = self.arm(*id)?;
            total += ok(cost.arm_cost(arm))?;
            if i > 0 {
                let prev = self.arm(arms[i - 1])?;
                let shared = self.shared_region(arms[i - 1], *id)?;
                total += ok(cost.handover_cost(prev, arm, shared))?;
            }
        }
        Some(total)
    }

    /// `ArmSet_init` and `ArmSet_goal` as nodes, or the reason one is empty.
    fn endpoints(
        &self,
        from: &Point3<f64>,
        to: &Point3<f64>,
        avoid: &BTreeSet<ArmId>,
    ) -> Result<(Vec<NodeIndex>, Vec<NodeIndex>), RouteError> {
        for p in [from, to] {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(RouteError::NonFinitePoint(*p));
            }
        }
        let nodes = |p: &Point3<f64>| -> Vec<NodeIndex> {
            self.arms_reaching(p)
                .into_iter()
                .filter(|id| !avoid.contains(id))
                .map(|id| self.index[&id])
                .collect()
        };
        let starts = nodes(from);
        if starts.is_empty() {
            return Err(RouteError::NoArmReachesStart { point: *from });
        }
        let goals = nodes(to);
        if goals.is_empty() {
            return Err(RouteError::NoArmReachesGoal { point: *to });
        }
        Ok((starts, goals))
    }

    fn disconnected(
        &self,
        starts: &[NodeIndex],
        goals: &[NodeIndex],
        avoid: &BTreeSet<ArmId>,
    ) -> RouteError {
        let ids = |ns: &[NodeIndex]| -> Vec<ArmId> {
            let mut v: Vec<ArmId> = ns.iter().map(|&n| self.graph[n].id()).collect();
            v.sort_unstable();
            v
        };
        // Everything reachable from the starts (a search that never finds a goal).
        let mut component = Vec::new();
        let mut seen: HashSet<NodeIndex> = starts.iter().copied().collect();
        let mut stack: Vec<NodeIndex> = starts.to_vec();
        while let Some(n) = stack.pop() {
            component.push(n);
            for m in self.graph.neighbors(n) {
                if !avoid.contains(&self.graph[m].id()) && seen.insert(m) {
                    stack.push(m);
                }
            }
        }
        RouteError::Disconnected {
            start_arms: ids(starts),
            goal_arms: ids(goals),
            start_component: ids(&component),
        }
    }

    fn route_from_nodes(&self, nodes: &[NodeIndex], cost: f64) -> Route {
        let arms: Vec<ArmId> = nodes.iter().map(|&n| self.graph[n].id()).collect();
        let handovers = nodes
            .windows(2)
            .map(|w| {
                let e = self
                    .graph
                    .find_edge(w[0], w[1])
                    .expect("consecutive arms of a found path share an edge");
                let region = &self.graph[e];
                Handover {
                    from: self.graph[w[0]].id(),
                    to: self.graph[w[1]].id(),
                    point: region.handover_point(),
                    overlap: *region.overlap(),
                }
            })
            .collect();
        Route {
            arms,
            handovers,
            cost,
        }
    }

    /// Checks conditions 3.2.1-3.2.3 for `route` from `from` to `to` against this graph: the
    /// first arm reaches the start, the last the goal, consecutive arms share workspace, each
    /// handover point lies in both arms' workspaces, and no arm repeats.
    pub fn check_route(
        &self,
        route: &Route,
        from: &Point3<f64>,
        to: &Point3<f64>,
    ) -> Result<(), RouteViolation> {
        let (Some(&first), Some(&last)) = (route.arms.first(), route.arms.last()) else {
            return Err(RouteViolation::Empty);
        };
        let mut seen = HashSet::new();
        for &id in &route.arms {
            if self.arm(id).is_none() {
                return Err(RouteViolation::UnknownArm(id));
            }
            if !seen.insert(id) {
                return Err(RouteViolation::RepeatedArm(id));
            }
        }
        let arm = |id| self.arm(id).expect("checked above");
        if !arm(first).contains(from) {
            return Err(RouteViolation::StartNotReached(first));
        }
        if !arm(last).contains(to) {
            return Err(RouteViolation::GoalNotReached(last));
        }
        if route.handovers.len() + 1 != route.arms.len() {
            let index = route
                .handovers
                .len()
                .min(route.arms.len().saturating_sub(1));
            return Err(RouteViolation::BadHandover {
                index,
                from: first,
                to: last,
            });
        }
        for (i, (w, h)) in route.arms.windows(2).zip(&route.handovers).enumerate() {
            let (a, b) = (w[0], w[1]);
            if self.shared_region(a, b).is_none() {
                return Err(RouteViolation::NoSharedWorkspace(a, b));
            }
            if h.from != a || h.to != b || !arm(a).contains(&h.point) || !arm(b).contains(&h.point)
            {
                return Err(RouteViolation::BadHandover {
                    index: i,
                    from: a,
                    to: b,
                });
            }
        }
        Ok(())
    }
}
