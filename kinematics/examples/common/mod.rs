//! What the kinematics examples share: the `--robot/--base/--tip` arguments that name a chain,
//! loading it, and printing errors with their causes.
// Each example compiles its own copy of this module and uses only part of it.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use kinematics::Chain;

/// The chain an example works on: a URDF file and two of its links.
#[derive(Args, Debug, Clone)]
pub struct ChainArgs {
    /// URDF file of the robot.
    #[arg(long)]
    pub robot: PathBuf,
    /// Base link of the chain (poses are expressed in its frame).
    #[arg(long)]
    pub base: String,
    /// Tip link of the chain.
    #[arg(long)]
    pub tip: String,
}

impl ChainArgs {
    /// Loads the chain; on failure prints `PROGRAM: error: causes` on stderr and gives exit
    /// status 2 to return from `main`.
    pub fn load(&self, program: &str) -> Result<Chain, ExitCode> {
        Chain::from_urdf_file(&self.robot, &self.base, &self.tip).map_err(|e| fail(program, &e))
    }

    /// The robot's name for reports: the URDF file's stem.
    pub fn robot_name(&self) -> Option<String> {
        self.robot
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
    }
}

/// An error with its whole `source()` chain, on one line.
pub fn full_message(err: &dyn std::error::Error) -> String {
    let mut text = err.to_string();
    let mut source = err.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

/// Prints `PROGRAM: error` on stderr and returns exit status 2.
pub fn fail(program: &str, err: &dyn std::error::Error) -> ExitCode {
    eprintln!("{program}: {}", full_message(err));
    ExitCode::from(2)
}
