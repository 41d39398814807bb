//! Shared Space Graph (SSG) and dynamic SSG: a graph whose nodes are robot arms and whose edges
//! join arms whose workspaces overlap, used to choose the chain of arms that relays an object
//! from its start to its goal (the thesis's chapters 3-4).
//!
//! # Index
//! * Arms and their workspaces: [`Arm`], the [`Workspace`] trait and its reach-sphere
//!   implementation [`ReachSphere`] (plug in any reachability map).
//! * The graph: [`SharedSpaceGraph`] (nodes: arms by stable [`ArmId`]; edges: [`SharedRegion`]
//!   with the [`Overlap`], for spheres the [`Lens`]), built over a spatial grid.
//! * Obstacles and costs: [`Obstacle`], [`Cost`] (handovers, obstacle count of Def. 4.2.5,
//!   obstacle volume, user closures).
//! * Queries: [`SharedSpaceGraph::arms_reaching`],
//!   [`fewest_handovers`](SharedSpaceGraph::fewest_handovers) (BFS),
//!   [`least_cost`](SharedSpaceGraph::least_cost) (Dijkstra),
//!   [`k_best`](SharedSpaceGraph::k_best) (Yen); a [`Route`] carries its [`Handover`]s,
//!   [`RouteError`] says why there is none, [`SharedSpaceGraph::check_route`] checks
//!   eqs. 3.2.1-3.2.3.
//! * Regions (eq. 3.3.4): [`SharedSpaceGraph::region_at`], [`RegionMap`], and Scheme 2's
//!   parallel rounds of [`Delivery`]s, [`SharedSpaceGraph::schedule_parallel`].
//! * The dynamic SSG: [`DynamicSsg`] over [`Layout`]s indexed by step `k`, incremental
//!   [`SharedSpaceGraph::move_arm`], and [`EdgeDiff`] / [`StepDiff`].
//! * Export: [`SharedSpaceGraph::snapshot`] (serde) and [`SharedSpaceGraph::to_dot`]
//!   (Graphviz through petgraph).
//! * Algorithms generic over petgraph's visit traits: [`algo`].
#![forbid(unsafe_code)]

pub mod algo;
mod cost;
mod dynamic;
mod error;
mod export;
pub mod geometry;
mod graph;
mod grid;
mod ids;
mod obstacle;
mod overlap;
mod region;
mod route;
mod workspace;

pub use cost::{Cost, CostAndHops};
pub use dynamic::{DynamicSsg, Layout, StepDiff};
pub use error::{RouteError, SsgError};
pub use export::{ArmSnapshot, EdgeSnapshot, Snapshot};
pub use graph::{Arm, EdgeDiff, SharedRegion, SharedSpaceGraph};
pub use ids::{ArmId, ObstacleId, RegionId};
pub use obstacle::{InvalidObstacle, Obstacle};
pub use overlap::{Lens, Overlap};
pub use region::{
    Delivery, DeliveryRouteError, ParallelRound, PlannedDelivery, Region, RegionEntry, RegionMap,
};
pub use route::{Handover, Route, RouteViolation};
pub use workspace::{
    DEFAULT_SAMPLES_PER_AXIS, InvalidWorkspace, ReachSphere, Workspace, WorkspaceShape,
    sampled_overlap, sampled_volume, world_ball,
};

/// The README's examples, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
