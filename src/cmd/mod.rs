//! One module per subcommand.
pub mod bench;
pub mod bench_grocery;
pub mod bench_meetpoint;
pub mod bench_plan;
pub mod generate;
pub mod joints;
pub mod meetpoint;
pub mod motion;
pub mod pddl;
pub mod plan;
pub mod plan_svg;
pub mod planners;
pub mod progress;
pub mod run;
pub mod ssg;
pub mod validate;
pub mod view;
