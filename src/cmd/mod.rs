//! One module per subcommand.
pub mod bench;
pub mod joints;
pub mod motion;
pub mod pddl;
pub mod planners;
pub mod validate;
