//! Benchmark support for the `motion` crate, kept out of its library API: the fixtures and
//! measurements that `relay bench`, motion's criterion benches, examples and tests share.
//!
//! - [`cell`]: the Panda cell (2 to 8 Pandas round a shared table).
//! - [`queries`]: seeded random multi-arm start/goal queries in the arms' shared workspace.
//! - [`compare`]: prioritised against centralised planning on the same queries.
//! - [`synthetic`]: a joint-space problem with box obstacles (`../shared/bench/synthetic7d.json`
//!   is one) and the exact segment/box test its validity uses.
//! - [`stats`]: the median and percentiles every benchmark reports (the `relay-stats` crate).
#![forbid(unsafe_code)]

pub mod cell;
pub mod compare;
pub mod queries;
pub mod synthetic;

pub use relay_stats as stats;

pub use cell::{panda_cell, panda_cell_world};
pub use compare::{Mode, ModeReport, compare_modes, compare_modes_in, compare_modes_on};
pub use queries::{MultiQuery, QuerySpace, random_queries};
