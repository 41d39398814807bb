//! Reachability maps: the workspace around a chain's base voxelised; for every voxel, how many
//! of a fixed set of tool orientations have a verified IK solution at the voxel's centre, and the
//! best manipulability among those solutions (the thesis's Fig. A.7).
//!
//! - **Grid.** Axis-aligned cubes of edge [`ReachabilityOptions::voxel_size`] in the chain's base
//!   frame, their faces on integer multiples of the edge, covering the ball of
//!   [`Chain::reach_bound`] (a proven bound: around the first joint, the "shoulder").
//! - **Orientations.** [`ReachabilityOptions::directions`] approach directions — the tool's z
//!   axis along points of a spherical Fibonacci lattice — each with
//!   [`ReachabilityOptions::rolls`] evenly spaced roll angles about the tool's z axis
//!   ([`ReachabilityMap::orientation`]).
//! - **IK.** The optimisation solver (bounded Levenberg-Marquardt on a pure-Rust FK) or KDL's
//!   LMA ([`ReachabilityOptions::ik_strategy`]), no wall-clock budget, a fixed number of
//!   attempts and seeds derived from [`ReachabilityOptions::rng_seed`], the voxel and the
//!   orientation: the same options give the same map, bit for bit, whatever the thread count
//!   or the machine's load. Every solution is within the limits and checked by KDL's FK before
//!   it is counted, so scores are lower bounds: an orientation the IK missed counts as
//!   unreachable.
//! - **Sweep.** Each row of voxels along x is one job, its voxels solved in order, each
//!   orientation first from its solution in the previous voxel
//!   ([`ReachabilityOptions::warm_start`]): neighbouring voxels have neighbouring solutions.
//! - **Pruning.** A voxel none of whose points lies in the reach-bound ball is not tried
//!   (conservative: no point of it can be reached, so no solution is lost). A voxel whose
//!   centre no position-only run comes near is skipped too
//!   ([`ReachabilityOptions::position_check`]; tested, not proven, to lose nothing).
//! - **Files.** A compact, versioned, checksummed binary format ([`ReachabilityMap::save`],
//!   [`ReachabilityMap::load`]; layout in [`ReachabilityMap::to_bytes`]) and JSON
//!   ([`ReachabilityMap::save_json`], [`ReachabilityMap::load_json`]). Loading checks every field.
//!
//! Build times, map sizes and how much the IK settings change the scores are in
//! `kinematics/RESULTS.md`, each with its command.

mod format;
mod sweep;

/// Witness orientation index meaning "no witness" in a map file; also one more than the largest
/// voxel count and orientation count a map can hold (both are stored as `u32`).
const NO_WITNESS: u32 = u32::MAX;

use std::f64::consts::PI;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::chain::Chain;
use crate::error::{KinematicsError, MapFileError};
use crate::ik_options::{IkStrategy, RobustIkOptions};
use crate::measures::ReachBound;
use sweep::Sweep;

/// Options of [`ReachabilityMap::build`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReachabilityOptions {
    /// Edge of a voxel in metres (default: 0.05).
    pub voxel_size: f64,
    /// Number of approach directions: the tool's z axis along points spread evenly over the
    /// sphere (a spherical Fibonacci lattice) (default: 16).
    pub directions: usize,
    /// Number of roll angles about the tool's z axis per direction, evenly spaced over a full
    /// turn starting at 0 (default: 4, i.e. 0°, 90°, 180°, 270°). A symmetric gripper needs
    /// only half a turn, but the arm's joint limits are not symmetric, so the full turn is
    /// sampled.
    pub rolls: usize,
    /// IK attempts per voxel and orientation (default: 4): the first from the last solution
    /// found in the same voxel (or the joint-space origin clamped into the limits), the others
    /// from seeded random restarts.
    pub ik_attempts: usize,
    /// Second-pass IK attempts for an orientation that the first pass left unsolved, one from
    /// the solution of each of this many nearest solved orientations of the same voxel
    /// (default: 4; 0: no second pass).
    pub neighbour_seeds: usize,
    /// The IK solver (default: [`IkStrategy::Optimisation`]: on the Panda it finds the same
    /// reachable voxels as KDL's LMA restarts in a fraction of the time; figures in
    /// `kinematics/RESULTS.md`). [`IkStrategy::Kdl`] is also accepted;
    /// [`IkStrategy::Race`] is rejected because which racer wins depends on thread timing, so
    /// the map would not be reproducible.
    pub ik_strategy: IkStrategy,
    /// Samples of the reach-radius estimate ([`Chain::reach`], reported as
    /// [`ReachabilityMap::reach_radius`]) (default: 2000).
    pub reach_samples: usize,
    /// Seed of the IK restarts and of the reach estimate (default: 0).
    pub rng_seed: u64,
    /// Skip the voxels that lie wholly outside the proven reach bound (default: true). They
    /// are unreachable either way; `false` tries them anyway (for testing the bound).
    pub prune: bool,
    /// Report progress on stderr (default: false): an indicatif progress bar when stderr is a
    /// terminal, otherwise one line per 10% of the voxels tried.
    pub progress: bool,
    /// Sweep each row of voxels (along x) in order and start each orientation's IK from its
    /// solution in the previous voxel of the row, 5 cm away at the default size (default:
    /// true). Rows are the unit of parallelism, so the map is still deterministic. `false`
    /// (with `position_check` off too): every voxel alone, as before this option existed.
    pub warm_start: bool,
    /// Before the orientations, a position-only IK at the voxel centre (default: true):
    /// bounded Levenberg-Marquardt (the optimisation solver, whatever
    /// [`ReachabilityOptions::ik_strategy`]) run to convergence or to a local minimum, from
    /// the previous voxel's solutions, the joint-space origin and seeded random starts,
    /// [`ReachabilityOptions::position_attempts`] runs in all. Its solution seeds the
    /// orientations. The voxel is skipped as unreachable only when every run ended in a local
    /// minimum farther than half a voxel edge from the centre: no orientation can be reached
    /// where no position is, and a reachable centre would have to trap every run away from
    /// it. A run that converges slowly or runs out of iterations never skips. (This is a
    /// test, not a proof; `tests/reach_map.rs` counts that it skips no voxel that the full
    /// search reaches.)
    pub position_check: bool,
    /// Runs of the position check (default: 8).
    pub position_attempts: usize,
}

impl Default for ReachabilityOptions {
    fn default() -> Self {
        ReachabilityOptions {
            voxel_size: 0.05,
            directions: 16,
            rolls: 4,
            ik_attempts: 4,
            neighbour_seeds: 4,
            ik_strategy: IkStrategy::Optimisation,
            reach_samples: 2000,
            rng_seed: 0,
            prune: true,
            progress: false,
            warm_start: true,
            position_check: true,
            position_attempts: 8,
        }
    }
}

impl ReachabilityOptions {
    /// Orientations tried per voxel: `directions × rolls`.
    pub fn orientation_count(&self) -> usize {
        self.directions.saturating_mul(self.rolls)
    }

    fn check(&self) -> Result<(), KinematicsError> {
        let bad = |option, reason: &str| {
            Err(KinematicsError::InvalidOptions {
                option,
                reason: reason.to_owned(),
            })
        };
        if !self.voxel_size.is_finite() || self.voxel_size <= 0.0 {
            return bad("voxel_size", &format!("{} is not > 0", self.voxel_size));
        }
        if self.directions == 0 {
            return bad("directions", "at least one approach direction is needed");
        }
        if self.rolls == 0 {
            return bad("rolls", "at least one roll angle is needed");
        }
        if self.orientation_count() >= NO_WITNESS as usize {
            return bad("directions", "directions × rolls does not fit in 32 bits");
        }
        if self.ik_attempts == 0 {
            return bad("ik_attempts", "at least one IK attempt is needed");
        }
        if self.position_check && self.position_attempts == 0 {
            return bad(
                "position_attempts",
                "the position check needs at least one run (or turn it off)",
            );
        }
        if self.ik_strategy == IkStrategy::Race {
            return bad(
                "ik_strategy",
                "Race is not deterministic (the winner depends on thread timing); use \
                 Optimisation or Kdl",
            );
        }
        Ok(())
    }
}

/// What one [`ReachabilityMap::build_with_report`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BuildReport {
    /// Voxels tried (those meeting the reach bound, or all of them without pruning).
    pub tried_voxels: usize,
    /// Voxels (indices, increasing) that the position check
    /// ([`ReachabilityOptions::position_check`]) declared unreachable, so that no orientation
    /// was tried there.
    pub position_skipped: Vec<usize>,
}

/// An IK solution kept as evidence that a voxel is reachable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Witness {
    /// Index of the orientation (see [`ReachabilityMap::orientation`]).
    pub orientation: usize,
    /// Joint values that put the tip at the voxel centre with that orientation.
    pub q: Vec<f64>,
}

/// One voxel of a map.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Voxel {
    /// How many orientations have an IK solution at the centre.
    pub reachable_orientations: u32,
    /// Best manipulability ([`Chain::manipulability`]) among those solutions (0 if none).
    pub manipulability: f64,
    /// The solution with that manipulability (`Some` exactly when an orientation is reachable).
    pub witness: Option<Witness>,
}

/// A voxel grid in a chain's base frame with per-voxel reachability. Built by
/// [`ReachabilityMap::build`] or read from a file; every map, however obtained, has passed the
/// same consistency checks, so its queries never panic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReachabilityMap {
    base: String,
    tip: String,
    dof: usize,
    voxel_size: f64,
    /// Minimum corner of the grid.
    origin: [f64; 3],
    dims: [usize; 3],
    directions: usize,
    rolls: usize,
    reach_radius: f64,
    bound_centre: [f64; 3],
    bound_radius: f64,
    /// x-fastest order.
    voxels: Vec<Voxel>,
}

/// The unit approach direction of index `i` of `n`: the i-th point of a spherical Fibonacci
/// lattice (z from near 1 down to near −1, longitude advancing by the golden angle).
fn direction(i: usize, n: usize) -> Vector3<f64> {
    let golden = PI * (3.0 - 5.0f64.sqrt());
    let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = golden * i as f64;
    Vector3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Orientation `index` of `directions × rolls` (direction-major): the shortest rotation taking
/// the z axis to the direction, after a roll about the tool's own z axis.
fn orientation(index: usize, directions: usize, rolls: usize) -> UnitQuaternion<f64> {
    let (d, r) = (index / rolls, index % rolls);
    let dir = direction(d, directions);
    // The lattice never contains ±z exactly; the fallback only covers −z.
    let align = UnitQuaternion::rotation_between(&Vector3::z(), &dir)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI));
    let roll =
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 2.0 * PI * r as f64 / rolls as f64);
    align * roll
}

/// SplitMix64's finaliser: decorrelates the per-(voxel, orientation) IK seeds.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Progress reporting of one build.
enum Progress {
    Off,
    Bar(ProgressBar),
    /// stderr is not a terminal (indicatif would draw nothing): a line per 10%.
    Lines {
        total: usize,
        done: AtomicUsize,
        start: Instant,
    },
}

impl Progress {
    fn new(enabled: bool, total: usize) -> Self {
        if !enabled || total == 0 {
            return Progress::Off;
        }
        if !std::io::stderr().is_terminal() {
            return Progress::Lines {
                total,
                done: AtomicUsize::new(0),
                start: Instant::now(),
            };
        }
        let bar = ProgressBar::new(total as u64);
        if let Ok(style) = ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} voxels {percent}% (eta {eta})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        Progress::Bar(bar)
    }

    fn inc(&self) {
        match self {
            Progress::Off => {}
            Progress::Bar(bar) => bar.inc(1),
            Progress::Lines { total, done, start } => {
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                if d * 10 / total > (d - 1) * 10 / total {
                    eprintln!(
                        "reachability map: {}% ({d}/{total} voxels, {:.0} s)",
                        d * 100 / total,
                        start.elapsed().as_secs_f64()
                    );
                }
            }
        }
    }

    fn finish(&self) {
        if let Progress::Bar(bar) = self {
            bar.finish();
        }
    }
}

impl ReachabilityMap {
    /// Computes the map of `chain` in parallel (rayon, one copy of the chain per rayon job).
    ///
    /// Each voxel whose box meets the ball of [`Chain::reach_bound`] is tried at its centre:
    /// the position check, then every orientation (see [`ReachabilityOptions`]); the others
    /// stay empty (unless `prune` is off). Deterministic: the same chain and options give the
    /// same map, whatever the thread count. With `warm_start` and `position_check` both off,
    /// each voxel is solved alone with [`Chain::ik_robust`] (the build before those options
    /// existed, kept as the baseline of `kinematics/examples/reach_map.rs`).
    ///
    /// Errors: [`KinematicsError::InvalidOptions`] for unusable options or a grid of more than
    /// 2³² − 1 voxels; [`KinematicsError::InvalidModel`] for a chain whose reach is unbounded;
    /// any other error of the chain's FK, IK or Jacobian (not expected for a valid chain).
    pub fn build(
        chain: &Chain,
        options: &ReachabilityOptions,
    ) -> Result<ReachabilityMap, KinematicsError> {
        ReachabilityMap::build_with_report(chain, options).map(|(map, _)| map)
    }

    /// [`ReachabilityMap::build`], and what the build did ([`BuildReport`]).
    pub fn build_with_report(
        chain: &Chain,
        options: &ReachabilityOptions,
    ) -> Result<(ReachabilityMap, BuildReport), KinematicsError> {
        options.check()?;
        let reach = chain.reach(options.reach_samples, options.rng_seed)?;
        let bound = chain.reach_bound()?;
        let s = options.voxel_size;
        let mut origin = [0.0; 3];
        let mut dims = [0usize; 3];
        for axis in 0..3 {
            let lo = ((bound.centre[axis] - bound.radius) / s).floor();
            let hi = ((bound.centre[axis] + bound.radius) / s).ceil();
            let n = (hi - lo).max(1.0);
            if n > f64::from(u32::MAX) {
                return Err(KinematicsError::InvalidOptions {
                    option: "voxel_size",
                    reason: format!("{s} m makes {n} voxels along one axis"),
                });
            }
            origin[axis] = lo * s;
            dims[axis] = n as usize;
        }
        let total = dims
            .iter()
            .try_fold(1usize, |acc, &n| acc.checked_mul(n))
            .filter(|&t| t < NO_WITNESS as usize)
            .ok_or_else(|| KinematicsError::InvalidOptions {
                option: "voxel_size",
                reason: format!("{s} m makes a grid of {dims:?} voxels (more than 2^32 - 1)"),
            })?;
        let mut map = ReachabilityMap {
            base: chain.base().to_owned(),
            tip: chain.tip().to_owned(),
            dof: chain.dof(),
            voxel_size: s,
            origin,
            dims,
            directions: options.directions,
            rolls: options.rolls,
            reach_radius: reach.radius,
            bound_centre: bound.centre.coords.into(),
            bound_radius: bound.radius,
            voxels: Vec::new(),
        };
        let rotations: Vec<UnitQuaternion<f64>> = (0..options.orientation_count())
            .map(|i| orientation(i, options.directions, options.rolls))
            .collect();
        let seed_q: Vec<f64> = chain
            .limits()
            .iter()
            .map(|l| 0.0f64.clamp(l.lower, l.upper))
            .collect();
        // Progress counts the voxels that are tried (a pruned one costs nothing).
        let tried: Vec<bool> = (0..total)
            .map(|index| !options.prune || map.meets_bound(index))
            .collect();
        let progress = Progress::new(options.progress, tried.iter().filter(|&&t| t).count());
        let nx = dims[0];
        // Per row: its voxels, and those the position check skipped.
        type Row = (Vec<Voxel>, Vec<usize>);
        let rows: Result<Vec<Row>, KinematicsError> = (0..total / nx)
            .into_par_iter()
            .map_init(
                || chain.try_clone(),
                |worker, row| {
                    let worker = worker.as_ref().map_err(clone_error)?;
                    let mut sweep = Sweep::new(worker, &rotations, &seed_q, options);
                    let mut voxels = Vec::with_capacity(nx);
                    let mut skipped = Vec::new();
                    for (index, &try_it) in tried.iter().enumerate().skip(row * nx).take(nx) {
                        if !try_it {
                            sweep.forget();
                            voxels.push(Voxel::default());
                            continue;
                        }
                        let centre = map.centre_of(index);
                        let voxel = if options.warm_start || options.position_check {
                            let (voxel, was_skipped) = sweep.voxel(&centre, index)?;
                            if was_skipped {
                                skipped.push(index);
                            }
                            voxel
                        } else {
                            solve_voxel(worker, &centre, &rotations, &seed_q, options, index)?
                        };
                        progress.inc();
                        voxels.push(voxel);
                    }
                    Ok((voxels, skipped))
                },
            )
            .collect();
        progress.finish();
        let mut report = BuildReport {
            tried_voxels: tried.iter().filter(|&&t| t).count(),
            position_skipped: Vec::new(),
        };
        map.voxels.reserve(total);
        for (voxels, skipped) in rows? {
            map.voxels.extend(voxels);
            report.position_skipped.extend(skipped);
        }
        Ok((map, report))
    }

    /// Whether some point of voxel `index` lies within the proven reach bound (the point of
    /// the voxel's box nearest to the bound's centre is within its radius): the voxels that
    /// [`ReachabilityMap::build`] tries when it prunes. False for an index beyond the grid.
    pub fn meets_bound(&self, index: usize) -> bool {
        if index >= self.dims.iter().product() {
            return false;
        }
        let c = self.centre_of(index);
        let half = self.voxel_size / 2.0;
        let centre = self.reach_bound().centre;
        let nearest = Vector3::from_fn(|axis, _| {
            centre[axis].clamp(c[axis] - half, c[axis] + half) - centre[axis]
        });
        nearest.norm() <= self.bound_radius
    }

    /// Whether the map was built for `chain`: the same base and tip links, joint count and
    /// proven reach bound (which [`Chain::reach_bound`] computes from the joints' origins,
    /// axes and, for prismatic joints, limits; equal to 1e-9 m), so that a map of another
    /// robot, or of another version of the same URDF, is caught before it is used.
    /// [`KinematicsError::MapMismatch`] names the first difference.
    pub fn check_chain(&self, chain: &Chain) -> Result<(), KinematicsError> {
        let mismatch = |what, map: String, chain: String| {
            Err(KinematicsError::MapMismatch { what, map, chain })
        };
        if self.base != chain.base() {
            return mismatch("base link", self.base.clone(), chain.base().to_owned());
        }
        if self.tip != chain.tip() {
            return mismatch("tip link", self.tip.clone(), chain.tip().to_owned());
        }
        if self.dof != chain.dof() {
            return mismatch("joint count", self.dof.to_string(), chain.dof().to_string());
        }
        let bound = chain.reach_bound()?;
        let ours = self.reach_bound();
        if (bound.centre - ours.centre).norm() > 1e-9 || (bound.radius - ours.radius).abs() > 1e-9 {
            let show = |b: &ReachBound| {
                format!(
                    "a ball of {:.6} m around [{:.6}, {:.6}, {:.6}]",
                    b.radius, b.centre.x, b.centre.y, b.centre.z
                )
            };
            return mismatch("reach bound", show(&ours), show(&bound));
        }
        Ok(())
    }

    /// The base link the map is expressed in.
    pub fn base(&self) -> &str {
        &self.base
    }

    /// The tip link whose reach is mapped.
    pub fn tip(&self) -> &str {
        &self.tip
    }

    /// The chain's number of joints (the length of every witness).
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Voxel edge in metres.
    pub fn voxel_size(&self) -> f64 {
        self.voxel_size
    }

    /// The grid's minimum corner in the base frame.
    pub fn origin(&self) -> Point3<f64> {
        Point3::from(self.origin)
    }

    /// Voxels per axis.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Every voxel, in x-fastest order (index `ix + nx · (iy + ny · iz)`).
    pub fn voxels(&self) -> &[Voxel] {
        &self.voxels
    }

    /// How many voxels have at least one reachable orientation.
    pub fn reachable_voxel_count(&self) -> usize {
        self.voxels
            .iter()
            .filter(|v| v.reachable_orientations > 0)
            .count()
    }

    /// The number of approach directions.
    pub fn directions(&self) -> usize {
        self.directions
    }

    /// The number of roll angles per direction.
    pub fn rolls(&self) -> usize {
        self.rolls
    }

    /// Orientations tried per voxel (`directions × rolls`).
    pub fn orientation_count(&self) -> usize {
        self.directions * self.rolls
    }

    /// The estimated reach radius ([`Chain::reach`]: the largest distance from the base origin
    /// to the tip found by sampling, a lower bound of the true one).
    pub fn reach_radius(&self) -> f64 {
        self.reach_radius
    }

    /// The proven reach bound the grid covers ([`Chain::reach_bound`]).
    pub fn reach_bound(&self) -> ReachBound {
        ReachBound {
            centre: Point3::from(self.bound_centre),
            radius: self.bound_radius,
        }
    }

    /// Orientation `i` (direction-major: direction `i / rolls`, roll `i % rolls`): the shortest
    /// rotation taking the base's z axis to the approach direction, applied after a roll of
    /// `2π · (i % rolls) / rolls` about the tool's z axis. So the tool's z axis points along the
    /// direction, and the rolls of one direction differ only by a rotation about it. Indices
    /// beyond the set wrap around.
    pub fn orientation(&self, i: usize) -> UnitQuaternion<f64> {
        orientation(i % self.orientation_count(), self.directions, self.rolls)
    }

    /// The approach direction (the tool's z axis) of orientation `i`.
    pub fn approach_direction(&self, i: usize) -> Vector3<f64> {
        direction((i % self.orientation_count()) / self.rolls, self.directions)
    }

    /// Centre of voxel `index` (x-fastest order) in the base frame.
    pub fn centre_of(&self, index: usize) -> Point3<f64> {
        let [nx, ny, _] = self.dims;
        let ijk = [index % nx, (index / nx) % ny, index / (nx * ny)];
        Point3::from(std::array::from_fn(|axis| {
            self.origin[axis] + (ijk[axis] as f64 + 0.5) * self.voxel_size
        }))
    }

    /// The index of the voxel containing `point` (base frame); `None` outside the grid or for
    /// a non-finite point. A point on a face between two voxels belongs to the upper one.
    pub fn index_of(&self, point: &Point3<f64>) -> Option<usize> {
        let mut index = 0;
        let mut stride = 1;
        for axis in 0..3 {
            let n = self.dims[axis];
            let f = ((point[axis] - self.origin[axis]) / self.voxel_size).floor();
            // NaN fails this test too.
            if !(f >= 0.0 && f < n as f64) {
                return None;
            }
            index += (f as usize) * stride;
            stride *= n;
        }
        Some(index)
    }

    /// The voxel containing `point` (base frame), if inside the grid.
    pub fn voxel_at(&self, point: &Point3<f64>) -> Option<&Voxel> {
        self.index_of(point).and_then(|i| self.voxels.get(i))
    }

    /// Whether the tip can reach `point` in some orientation, at the map's resolution: the
    /// centre of `point`'s voxel has a verified solution in at least one orientation, and
    /// `point` itself is within the proven reach bound. False outside the grid and for
    /// non-finite points.
    pub fn reachable(&self, point: &Point3<f64>) -> bool {
        self.score(point) > 0.0
    }

    /// The fraction of orientations with a verified solution at the centre of `point`'s voxel,
    /// in [0, 1]; 0 outside the grid, beyond the proven reach bound and for non-finite points.
    pub fn score(&self, point: &Point3<f64>) -> f64 {
        let bound = self.reach_bound();
        if (point - bound.centre).norm() > bound.radius {
            return 0.0;
        }
        self.voxel_at(point).map_or(0.0, |v| {
            f64::from(v.reachable_orientations) / self.orientation_count() as f64
        })
    }

    /// Writes the map in the binary format ([`ReachabilityMap::to_bytes`]), to a temporary
    /// file beside `path` that is then renamed, so a failed save leaves no half-written map.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), KinematicsError> {
        let path = path.as_ref();
        let bytes = self.to_bytes().map_err(|kind| map_file_error(path, kind))?;
        write_atomically(path, &bytes)
    }

    /// Reads a map written by [`ReachabilityMap::save`], checking the magic bytes, the version,
    /// the lengths, the checksum and every field.
    pub fn load(path: impl AsRef<Path>) -> Result<ReachabilityMap, KinematicsError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| map_file_error(path, e.into()))?;
        ReachabilityMap::from_bytes(&bytes).map_err(|kind| map_file_error(path, kind))
    }

    /// Writes the map as JSON (about seven times the binary size; for inspection and other
    /// tools), atomically like [`ReachabilityMap::save`].
    pub fn save_json(&self, path: impl AsRef<Path>) -> Result<(), KinematicsError> {
        let path = path.as_ref();
        let bytes = serde_json::to_vec(self).map_err(|e| map_file_error(path, e.into()))?;
        write_atomically(path, &bytes)
    }

    /// Reads a map written by [`ReachabilityMap::save_json`], with the same field checks as
    /// [`ReachabilityMap::load`].
    pub fn load_json(path: impl AsRef<Path>) -> Result<ReachabilityMap, KinematicsError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| map_file_error(path, e.into()))?;
        let map: ReachabilityMap =
            serde_json::from_slice(&bytes).map_err(|e| map_file_error(path, e.into()))?;
        map.validate().map_err(|kind| map_file_error(path, kind))?;
        Ok(map)
    }

    /// Checks what [`ReachabilityMap::build`] guarantees, for maps that come from a file.
    fn validate(&self) -> Result<(), MapFileError> {
        let invalid = |what: &str, reason: String| {
            Err(MapFileError::Invalid {
                what: what.to_owned(),
                reason,
            })
        };
        if !(self.voxel_size.is_finite() && self.voxel_size > 0.0) {
            return invalid(
                "voxel size",
                format!("{} is not a positive number", self.voxel_size),
            );
        }
        if let Some(v) = self.origin.iter().find(|v| !v.is_finite()) {
            return invalid("grid origin", format!("{v} is not finite"));
        }
        if self.dims.contains(&0) {
            return invalid("dimensions", format!("{:?} has a zero", self.dims));
        }
        let total = self
            .dims
            .iter()
            .try_fold(1usize, |acc, &n| acc.checked_mul(n))
            .filter(|&t| t < NO_WITNESS as usize);
        if total != Some(self.voxels.len()) {
            return invalid(
                "voxel count",
                format!(
                    "{} voxels for dimensions {:?}",
                    self.voxels.len(),
                    self.dims
                ),
            );
        }
        let orientations = self.directions.checked_mul(self.rolls);
        if self.directions == 0
            || self.rolls == 0
            || orientations.is_none_or(|n| n >= NO_WITNESS as usize)
        {
            return invalid(
                "orientation set",
                format!("{} directions × {} rolls", self.directions, self.rolls),
            );
        }
        let orientations = self.directions * self.rolls;
        if !(self.reach_radius.is_finite() && self.reach_radius >= 0.0) {
            return invalid(
                "reach radius",
                format!("{} is not a distance", self.reach_radius),
            );
        }
        if let Some(v) = self.bound_centre.iter().find(|v| !v.is_finite()) {
            return invalid("reach-bound centre", format!("{v} is not finite"));
        }
        if !(self.bound_radius.is_finite() && self.bound_radius >= 0.0) {
            return invalid(
                "reach-bound radius",
                format!("{} is not a distance", self.bound_radius),
            );
        }
        for (i, v) in self.voxels.iter().enumerate() {
            let what = |field: &str| format!("voxel {i} {field}");
            if v.reachable_orientations as usize > orientations {
                return invalid(
                    &what("orientation count"),
                    format!("{} > {orientations} orientations", v.reachable_orientations),
                );
            }
            if !(v.manipulability.is_finite() && v.manipulability >= 0.0) {
                return invalid(
                    &what("manipulability"),
                    format!("{} is not >= 0", v.manipulability),
                );
            }
            match &v.witness {
                None if v.reachable_orientations > 0 => {
                    return invalid(&what("witness"), "a reachable voxel without one".into());
                }
                Some(_) if v.reachable_orientations == 0 => {
                    return invalid(&what("witness"), "an unreachable voxel with one".into());
                }
                None if v.manipulability != 0.0 => {
                    return invalid(&what("manipulability"), "non-zero without a witness".into());
                }
                None => {}
                Some(w) => {
                    if w.orientation >= orientations {
                        return invalid(
                            &what("witness orientation"),
                            format!("{} >= {orientations}", w.orientation),
                        );
                    }
                    if w.q.len() != self.dof {
                        return invalid(
                            &what("witness"),
                            format!("{} joint values, the chain has {}", w.q.len(), self.dof),
                        );
                    }
                    if let Some(x) = w.q.iter().find(|x| !x.is_finite()) {
                        return invalid(&what("witness"), format!("joint value {x} is not finite"));
                    }
                }
            }
        }
        Ok(())
    }
}

fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), KinematicsError> {
    let name = path
        .file_name()
        .map_or_else(|| "map".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let written = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = written {
        // The temporary file may not exist; nothing else to clean up.
        let _ = std::fs::remove_file(&tmp);
        return Err(map_file_error(path, e.into()));
    }
    Ok(())
}

fn map_file_error(path: &Path, kind: MapFileError) -> KinematicsError {
    KinematicsError::MapFile {
        path: path.to_path_buf(),
        kind,
    }
}

fn clone_error(e: &KinematicsError) -> KinematicsError {
    KinematicsError::InvalidModel(format!("cannot copy the chain for a worker: {e}"))
}

/// IK at `centre` for every orientation, in two passes. First, each orientation gets
/// [`ReachabilityOptions::ik_attempts`] attempts, the first from the last solution found in
/// this voxel. Then each orientation still unsolved gets one attempt from the solution of each
/// of the [`ReachabilityOptions::neighbour_seeds`] nearest solved orientations (by rotation
/// angle; nearby orientations tend to have nearby solutions), solutions of this pass included.
fn solve_voxel(
    chain: &Chain,
    centre: &Point3<f64>,
    rotations: &[UnitQuaternion<f64>],
    seed_q: &[f64],
    options: &ReachabilityOptions,
    index: usize,
) -> Result<Voxel, KinematicsError> {
    let voxel_seed = mix(options.rng_seed ^ mix(index as u64));
    let mut solutions: Vec<Option<Vec<f64>>> = vec![None; rotations.len()];
    let solve = |k: usize, start: &[f64], attempts: usize| {
        let target = Isometry3::from_parts(Translation3::from(centre.coords), rotations[k]);
        let ik = RobustIkOptions {
            timeout: None,
            max_attempts: attempts,
            rng_seed: mix(voxel_seed ^ k as u64),
            strategy: options.ik_strategy,
            ..RobustIkOptions::default()
        };
        match chain.ik_robust(&target, start, &ik) {
            Ok(q) => Ok(Some(q)),
            Err(KinematicsError::NoIkSolution { .. }) => Ok(None),
            Err(other) => Err(other),
        }
    };
    let mut start = seed_q.to_vec();
    for (k, slot) in solutions.iter_mut().enumerate() {
        if let Some(q) = solve(k, &start, options.ik_attempts)? {
            start.clone_from(&q);
            *slot = Some(q);
        }
    }
    if options.neighbour_seeds > 0 && solutions.iter().any(Option::is_some) {
        for k in 0..rotations.len() {
            if solutions[k].is_some() {
                continue;
            }
            let mut solved: Vec<(f64, usize)> = (0..rotations.len())
                .filter(|&j| solutions[j].is_some())
                .map(|j| (rotations[k].angle_to(&rotations[j]), j))
                .collect();
            solved.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(_, j) in solved.iter().take(options.neighbour_seeds) {
                let from = solutions[j].clone().unwrap_or_default();
                if let Some(q) = solve(k, &from, 1)? {
                    solutions[k] = Some(q);
                    break;
                }
            }
        }
    }
    let mut voxel = Voxel::default();
    for (k, q) in solutions.into_iter().enumerate() {
        let Some(q) = q else { continue };
        voxel.reachable_orientations += 1;
        let m = chain.manipulability(&q)?;
        if voxel.witness.is_none() || m > voxel.manipulability {
            voxel.manipulability = m;
            voxel.witness = Some(Witness { orientation: k, q });
        }
    }
    Ok(voxel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_spread_over_the_sphere() {
        let n = 16;
        let dirs: Vec<Vector3<f64>> = (0..n).map(|i| direction(i, n)).collect();
        for d in &dirs {
            assert!((d.norm() - 1.0).abs() < 1e-12);
        }
        // Spread: the mean direction is near zero, no two coincide.
        let mean: Vector3<f64> = dirs.iter().sum::<Vector3<f64>>() / n as f64;
        assert!(mean.norm() < 0.1, "{mean}");
        for (i, a) in dirs.iter().enumerate() {
            for b in &dirs[i + 1..] {
                assert!((a - b).norm() > 0.2);
            }
        }
    }

    #[test]
    fn rolls_turn_about_the_tool_axis() {
        let (directions, rolls) = (6, 4);
        for d in 0..directions {
            let dir = direction(d, directions);
            let first = orientation(d * rolls, directions, rolls);
            for r in 0..rolls {
                let o = orientation(d * rolls + r, directions, rolls);
                // The tool's z axis stays on the direction ...
                assert!((o * Vector3::z() - dir).norm() < 1e-12);
                // ... and the tool's x axis has turned by r quarter turns about it.
                let angle = (first * Vector3::x()).angle(&(o * Vector3::x()));
                let expected = [0.0, PI / 2.0, PI, PI / 2.0][r];
                assert!((angle - expected).abs() < 1e-9, "d {d} r {r}: {angle}");
                let turn = (first * Vector3::x()).cross(&(o * Vector3::x()));
                if r == 1 {
                    assert!(turn.dot(&dir) > 0.99, "a positive turn about the tool axis");
                }
            }
        }
    }

    #[test]
    fn seeds_differ_per_voxel_and_orientation() {
        let mut seen = std::collections::HashSet::new();
        for index in 0..50u64 {
            let v = mix(3 ^ mix(index));
            for k in 0..20u64 {
                assert!(seen.insert(mix(v ^ k)));
            }
        }
    }
}
