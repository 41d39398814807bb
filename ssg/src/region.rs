//! Workspace regions (eq. 3.3.4): the workspace splits into regions by which arms reach them
//! (for three arms in a row: only R1; R1 and R2; only R2; R2 and R3; only R3), and deliveries
//! whose arm sets are disjoint run in parallel (Scheme 2).

use crate::cost::Cost;
use crate::error::RouteError;
use crate::graph::SharedSpaceGraph;
use crate::ids::{ArmId, RegionId};
use crate::route::Route;
use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

/// A region: the set of arms that can all work at its points, and no other arm. The empty set
/// is the part of space no arm reaches.
#[derive(Clone, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Region(pub BTreeSet<ArmId>);

impl Region {
    /// The arms, sorted.
    pub fn arms(&self) -> impl Iterator<Item = ArmId> + '_ {
        self.0.iter().copied()
    }

    /// Whether `arm` works in this region.
    pub fn contains(&self, arm: ArmId) -> bool {
        self.0.contains(&arm)
    }

    /// Whether no arm works here.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The number of arms that work here.
    pub fn len(&self) -> usize {
        self.0.len()
    }
}

impl<const N: usize> From<[u32; N]> for Region {
    fn from(ids: [u32; N]) -> Self {
        Region(ids.into_iter().map(ArmId).collect())
    }
}

impl fmt::Display for Region {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("{")?;
        for (i, a) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{a}")?;
        }
        f.write_str("}")
    }
}

/// One region found by [`SharedSpaceGraph::regions_on_grid`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionEntry {
    /// The arms of the region.
    pub region: Region,
    /// How many grid samples fell in it (see [`RegionMap::measure`]).
    pub samples: usize,
    /// One sample point in it.
    pub witness: Point3<f64>,
}

/// The distinct non-empty regions found on a sampling grid, numbered by [`RegionId`] in the
/// order of their arm sets.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RegionMap {
    entries: Vec<RegionEntry>,
    cell_measure: f64,
}

impl RegionMap {
    /// The number of regions.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no region was found.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The region with this id.
    pub fn get(&self, id: RegionId) -> Option<&RegionEntry> {
        self.entries.get(id.0 as usize)
    }

    /// The id of a region, if it was found.
    pub fn id_of(&self, region: &Region) -> Option<RegionId> {
        self.entries
            .binary_search_by(|e| e.region.cmp(region))
            .ok()
            .map(|i| RegionId(i as u32))
    }

    /// All regions with their ids.
    pub fn iter(&self) -> impl Iterator<Item = (RegionId, &RegionEntry)> + '_ {
        self.entries
            .iter()
            .enumerate()
            .map(|(i, e)| (RegionId(i as u32), e))
    }

    /// The estimated size of a region: its samples times the cell's measure, which is a
    /// volume for a 3-D grid and an area (or length) when the box is flat along some axes.
    pub fn measure(&self, id: RegionId) -> Option<f64> {
        self.get(id).map(|e| e.samples as f64 * self.cell_measure)
    }
}

/// A delivery: an object for the arms to relay from `from` to `to` (the thesis's `o_init`
/// and `o_goal`; Scheme 2 plans several at once).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Delivery {
    /// `o_init`.
    pub from: Point3<f64>,
    /// `o_goal`.
    pub to: Point3<f64>,
}

/// A delivery placed in a round, with the sequence chosen for it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannedDelivery {
    /// The delivery's index in the list given.
    pub index: usize,
    /// Its arm sequence.
    pub route: Route,
}

/// Deliveries that can run at the same time: their sequences share no arm.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ParallelRound {
    /// The deliveries.
    pub deliveries: Vec<PlannedDelivery>,
}

impl ParallelRound {
    /// Every arm busy in this round.
    pub fn arms(&self) -> BTreeSet<ArmId> {
        self.deliveries
            .iter()
            .flat_map(|d| d.route.arms.iter().copied())
            .collect()
    }
}

/// A delivery that has no arm sequence.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("delivery {index}: {error}")]
pub struct DeliveryRouteError {
    /// The delivery's index in the list given.
    pub index: usize,
    /// Why it has no sequence.
    #[source]
    pub error: RouteError,
}

impl SharedSpaceGraph {
    /// The region `p` falls in: the set of arms that can work at `p` (eq. 3.3.4).
    pub fn region_at(&self, p: &Point3<f64>) -> Region {
        Region(self.arms_reaching(p).into_iter().collect())
    }

    /// The distinct non-empty regions met by the centres of an `n[0]`×`n[1]`×`n[2]` grid of
    /// cells over the box `lo..hi` (use `n[2] = 1` and `lo.z == hi.z` for a planar layout).
    /// Regions smaller than a cell can be missed.
    pub fn regions_on_grid(&self, lo: &Point3<f64>, hi: &Point3<f64>, n: [usize; 3]) -> RegionMap {
        let n = n.map(|k| k.max(1));
        let step = (hi - lo).component_div(&nalgebra::Vector3::new(
            n[0] as f64,
            n[1] as f64,
            n[2] as f64,
        ));
        let mut found: BTreeMap<Region, (usize, Point3<f64>)> = BTreeMap::new();
        for i in 0..n[0] {
            for j in 0..n[1] {
                for k in 0..n[2] {
                    let p = Point3::new(
                        lo.x + (i as f64 + 0.5) * step.x,
                        lo.y + (j as f64 + 0.5) * step.y,
                        lo.z + (k as f64 + 0.5) * step.z,
                    );
                    let r = self.region_at(&p);
                    if !r.is_empty() {
                        found.entry(r).or_insert((0, p)).0 += 1;
                    }
                }
            }
        }
        RegionMap {
            entries: found
                .into_iter()
                .map(|(region, (samples, witness))| RegionEntry {
                    region,
                    samples,
                    witness,
                })
                .collect(),
            cell_measure: step
                .iter()
                .filter(|s| **s != 0.0)
                .fold(1.0, |acc, s| acc * s.abs()),
        }
    }

    /// Scheme 2: plans every delivery and groups them into rounds of deliveries that share no
    /// arm.
    ///
    /// Deliveries are taken in order. Each joins the first round in which it has a sequence
    /// (least cost under `cost`) that avoids every arm already busy in that round — the
    /// thesis's "when we calculate the path for the first object, robots R3 and R4 are
    /// ignored" — and opens a new round, with its unconstrained best sequence, otherwise. So a
    /// delivery may get a costlier sequence in exchange for running in parallel.
    pub fn schedule_parallel(
        &self,
        deliveries: &[Delivery],
        cost: &Cost<'_>,
    ) -> Result<Vec<ParallelRound>, DeliveryRouteError> {
        let mut rounds: Vec<(BTreeSet<ArmId>, ParallelRound)> = Vec::new();
        for (i, d) in deliveries.iter().enumerate() {
            let mut placed = false;
            for (busy, round) in rounds.iter_mut() {
                if let Ok(route) = self.least_cost_avoiding(&d.from, &d.to, cost, busy) {
                    busy.extend(route.arms.iter().copied());
                    round.deliveries.push(PlannedDelivery { index: i, route });
                    placed = true;
                    break;
                }
            }
            if !placed {
                let route = self
                    .least_cost(&d.from, &d.to, cost)
                    .map_err(|error| DeliveryRouteError { index: i, error })?;
                let busy = route.arms.iter().copied().collect();
                rounds.push((
                    busy,
                    ParallelRound {
                        deliveries: vec![PlannedDelivery { index: i, route }],
                    },
                ));
            }
        }
        Ok(rounds.into_iter().map(|(_, r)| r).collect())
    }
}
