//! Robot kinematics from URDF through the system Orocos KDL.
//!
//! - [`Chain`]: a serial chain between two links of a URDF model ([`Chain::from_urdf_file`],
//!   [`Chain::from_urdf_str`]) or built from [`ChainSegment`]s; joint names, types and limits.
//! - Forward kinematics: [`Chain::fk`] (tip), [`Chain::fk_all`] (every segment),
//!   [`Chain::fk_link`]; the Jacobian: [`Chain::jacobian`].
//! - Inverse kinematics with KDL's LMA and NR_JL solvers: [`Chain::ik`],
//!   [`Chain::ik_with_options`], [`IkSolverKind`], [`IkOptions`]; with seeded random restarts,
//!   a time budget and FK verification: [`Chain::ik_robust`], [`RobustIkOptions`], where (as in
//!   TRAC-IK) the KDL restarts race an optimisation-based solver — bounded Levenberg-Marquardt
//!   on the pose error with the joint limits as bounds, on a pure-Rust FK/Jacobian — and the
//!   first solution or the one closest to the seed is returned ([`IkStrategy`], [`IkPick`]).
//! - Measures: [`Chain::manipulability`], [`Chain::position_manipulability`], [`Chain::reach`]
//!   (sampled estimate), [`Chain::reach_bound`] (proven bound, [`ReachBound`]).
//! - Reachability maps: [`ReachabilityMap`] — voxels × tool orientations (approach directions
//!   × roll angles), deterministic optimisation IK, rayon-parallel over rows of voxels swept
//!   with warm starts, with a progress bar, pruned by the proven reach bound and a position
//!   check ([`BuildReport`]), saved in a checksummed binary format or JSON, queried by point in
//!   O(1) ([`ReachabilityMap::reachable`], [`ReachabilityMap::score`]), checked against a chain
//!   ([`ReachabilityMap::check_chain`]); options in [`ReachabilityOptions`], file errors in
//!   [`MapFileError`].
//! - [`Kinematics`]: the trait other crates code against (implemented by [`Chain`]).
//! - Errors: [`KinematicsError`], KDL solver status [`SolverCode`].
//!
//! Poses are `nalgebra::Isometry3<f64>` in the chain's base frame; joint vectors are `&[f64]`
//! in [`Chain::joint_names`] order (radians, metres). URDF is parsed in Rust (urdf-rs); the
//! numeric work goes through `kdl-sys`, whose C shim catches every C++ exception, except the
//! optimisation IK solver's inner loop, which is pure Rust.
//!
//! ```
//! use kinematics::{Chain, IkSolverKind};
//!
//! let urdf = r#"<robot name="arm">
//!   <link name="base"/><link name="upper"/><link name="tool"/>
//!   <joint name="shoulder" type="revolute">
//!     <parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
//!     <limit lower="-3" upper="3" effort="1" velocity="1"/>
//!   </joint>
//!   <joint name="flange" type="fixed">
//!     <parent link="upper"/><child link="tool"/><origin xyz="0.5 0 0"/>
//!   </joint>
//! </robot>"#;
//! let arm = Chain::from_urdf_str(urdf, "base", "tool")?;
//! assert_eq!(arm.joint_names(), ["shoulder"]);
//! let tip = arm.fk(&[std::f64::consts::FRAC_PI_2])?;
//! assert!((tip.translation.y - 0.5).abs() < 1e-12);
//! let q = arm.ik(&tip, &[0.0], IkSolverKind::Lma)?;
//! assert!((q[0] - std::f64::consts::FRAC_PI_2).abs() < 1e-4);
//! # Ok::<(), kinematics::KinematicsError>(())
//! ```

// The modules in dependency order (the declarations below are alphabetical): each imports
// only modules named before it in this list, so there are no import cycles.
// 1. Plain data, importing nothing of the crate: `joint` (joint and segment types),
//    `ik_options` (options of every IK call).
// 2. `error`; `convert` (KDL frames, URDF poses, IK parameters at the edge); `ffi` (the only
//    module with `unsafe`); `race` (what two racing IK solvers share: the stop signal, the
//    attempt count, the KDL worker thread); `rust_fk` (pure-Rust FK/Jacobian); `lm_ik`
//    (bounded Levenberg-Marquardt IK on it).
// 3. `chain`: the `Chain` type.
// 4. `Chain`'s methods by topic: `fk`, `ik` (KDL's solvers), `robust` (restarts and the race),
//    `measures`; then `model` (the `Kinematics` trait) and `reach_map`.
// 5. Tests only: `test_arms` (the shipped arm models as chains).
mod chain;
mod convert;
mod error;
mod ffi;
mod fk;
mod ik;
mod ik_options;
mod joint;
mod lm_ik;
mod measures;
mod model;
mod race;
mod reach_map;
mod robust;
mod rust_fk;
#[cfg(test)]
mod test_arms;

pub use chain::Chain;
pub use error::{KinematicsError, MapFileError, SolverCode};
pub use ik_options::{IkOptions, IkPick, IkSolverKind, IkStrategy, RobustIkOptions};
pub use joint::{ChainSegment, JointLimit, JointType};
pub use measures::{Reach, ReachBound};
pub use model::Kinematics;
pub use reach_map::{BuildReport, ReachabilityMap, ReachabilityOptions, Voxel, Witness};

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
