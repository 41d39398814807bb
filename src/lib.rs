//! Relay: plans pick-and-place work for teams of robot arms sharing a workspace.
#![forbid(unsafe_code)]

pub mod arena;
pub mod generate;
pub mod graph;
pub mod pipeline;
pub mod planfile;
pub mod run;
pub mod scenario;
pub mod svg;
pub mod validate;
pub mod view;
