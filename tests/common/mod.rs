//! What the root package's end-to-end tests share: running the `relay` binary and reading what
//! it printed.
#![allow(dead_code)] // each test binary uses a part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

/// Runs the `relay` binary with `args` in the repository's root.
pub fn relay(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_relay"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run relay")
}

/// What it printed on stdout.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// What it printed on stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Its stdout as one JSON value.
pub fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

/// A path in the repository.
pub fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// `text` written to a file `name` in a directory of this test process.
pub fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("relay-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The `# route: a -> b -> c` header lines of a scenario's text, in order: the chain of arms
/// each task must go through.
pub fn promised_routes(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter_map(|l| l.trim().strip_prefix('#')?.trim().strip_prefix("route:"))
        .map(|r| r.split("->").map(|s| s.trim().to_owned()).collect())
        .collect()
}

/// A pose of a plan file, `{"xyz": [x, y, z], "quat": [w, x, y, z]}`.
pub fn pose(v: &serde_json::Value) -> Isometry3<f64> {
    let x: Vec<f64> = serde_json::from_value(v["xyz"].clone()).unwrap();
    let q: Vec<f64> = serde_json::from_value(v["quat"].clone()).unwrap();
    Isometry3::from_parts(
        Translation3::new(x[0], x[1], x[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
    )
}
