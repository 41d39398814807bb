//! The `relay` command line. Thin: parsing lives in `cli`, each subcommand in `cmd/`.
use std::process::ExitCode;

mod cli;
mod cmd;
mod exit;
mod json;

fn main() -> ExitCode {
    cli::main()
}
