//! Forward kinematics from the command line.
//!
//! ```text
//! cargo run --release -p kinematics --example fk -- --robot URDF --base LINK --tip LINK
//! ```
//!
//! Reads one JSON array of joint values per line on stdin and prints one JSON line per input:
//! `{"position":[x,y,z],"quaternion":[w,x,y,z]}` (the tip in the base frame), or
//! `{"error":"..."}` for a line that is not a valid joint vector; it then goes on with the next
//! line. A bad URDF or unknown link is reported on stderr with exit status 2.

mod common;

use std::io::{self, BufRead, BufWriter, Write};
use std::process::ExitCode;

use clap::Parser;
use common::{ChainArgs, full_message};
use kinematics::Chain;
use serde_json::json;

#[derive(Parser, Debug)]
#[command(
    name = "fk",
    about = "Forward kinematics of a URDF chain, one JSON line per input line"
)]
struct Args {
    #[command(flatten)]
    chain: ChainArgs,
}

fn line_result(chain: &Chain, line: &str) -> serde_json::Value {
    let q: Vec<f64> = match serde_json::from_str(line) {
        Ok(q) => q,
        Err(e) => return json!({ "error": format!("not a JSON array of numbers: {e}") }),
    };
    match chain.fk(&q) {
        Ok(pose) => {
            let t = pose.translation.vector;
            let r = pose.rotation;
            json!({
                "position": [t.x, t.y, t.z],
                "quaternion": [r.w, r.i, r.j, r.k],
            })
        }
        Err(e) => json!({ "error": full_message(&e) }),
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    let chain = match args.chain.load("fk") {
        Ok(chain) => chain,
        Err(code) => return code,
    };
    let stdin = io::stdin();
    let mut out = BufWriter::new(io::stdout().lock());
    for line in stdin.lock().lines() {
        let line = match line {
            Ok(line) => line,
            Err(e) => {
                eprintln!("fk: cannot read stdin: {e}");
                return ExitCode::from(2);
            }
        };
        if line.trim().is_empty() {
            continue;
        }
        let written = writeln!(out, "{}", line_result(&chain, &line)).and_then(|()| out.flush());
        if let Err(e) = written {
            if e.kind() == io::ErrorKind::BrokenPipe {
                return ExitCode::SUCCESS;
            }
            eprintln!("fk: cannot write stdout: {e}");
            return ExitCode::from(2);
        }
    }
    ExitCode::SUCCESS
}
