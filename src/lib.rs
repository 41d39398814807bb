//! Relay: plans pick-and-place work for teams of robot arms sharing a workspace.
#![forbid(unsafe_code)]

pub mod graph;
pub mod pipeline;
pub mod planfile;
pub mod scenario;
pub mod svg;
pub mod validate;
pub mod view;
