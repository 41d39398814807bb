//! The CLI's exit codes and a subcommand's result: 0 = done (a plan was produced), 1 = no plan
//! exists or time ran out, 2 = bad input or an internal error.
use std::process::ExitCode;

/// A subcommand's result: `Ok(code)` for a normal outcome, `Err` for bad input or a failure.
pub type CmdResult = anyhow::Result<ExitCode>;

/// Exit code for "no plan exists / time ran out".
pub const EXIT_NO_PLAN: u8 = 1;
/// Exit code for bad input and internal errors.
pub const EXIT_ERROR: u8 = 2;
