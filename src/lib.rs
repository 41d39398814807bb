//! Relay: plans pick-and-place work for teams of robot arms sharing a workspace.
#![forbid(unsafe_code)]

pub mod graph;
pub mod planfile;
pub mod scenario;
pub mod validate;
