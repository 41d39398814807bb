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

/// The arm's joints at `t` from the plan's motions (resting between them).
pub fn q_at(plan: &serde_json::Value, arm: &str, t: f64, start: &[f64]) -> Vec<f64> {
    let mut q = start.to_vec();
    let mut motions: Vec<&serde_json::Value> = plan["motions"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["arm"] == arm)
        .collect();
    motions.sort_by(|a, b| {
        a["start"]
            .as_f64()
            .unwrap()
            .total_cmp(&b["start"].as_f64().unwrap())
    });
    for m in motions {
        if m["start"].as_f64().unwrap() > t + 1e-12 {
            continue;
        }
        for s in m["trajectory"].as_array().unwrap() {
            if s["t"].as_f64().unwrap() <= t + 1e-12 {
                q = serde_json::from_value(s["q"].clone()).unwrap();
            }
        }
    }
    q
}

/// The arm's base pose at `t`: the scenario's, or the last of the plan's `base_moves` for it
/// at or before `t`.
pub fn base_at(
    s: &relay::scenario::Scenario,
    plan: &serde_json::Value,
    arm: &str,
    t: f64,
) -> Isometry3<f64> {
    let mut base = s.robot(arm).unwrap().base;
    let mut moves: Vec<&serde_json::Value> = plan["base_moves"]
        .as_array()
        .map(|m| m.iter().collect())
        .unwrap_or_default();
    moves.sort_by(|a, b| {
        a["t"]
            .as_f64()
            .unwrap()
            .total_cmp(&b["t"].as_f64().unwrap())
    });
    for m in moves {
        if m["t"].as_f64().unwrap() > t + 1e-12 {
            break;
        }
        for b in m["bases"].as_array().unwrap() {
            if b["id"] == arm {
                base = pose(&b["pose"]);
            }
        }
    }
    base
}

/// Where the grasp event `ev` (a detach) leaves its object: the arm's tool pose at the event
/// (KDL forward kinematics of the test's own, from the arm's base at that time, see
/// [`base_at`]) times the inverse of its grasp.
pub fn released_by(
    s: &relay::scenario::Scenario,
    plan: &serde_json::Value,
    ev: &serde_json::Value,
) -> nalgebra::Vector3<f64> {
    use kinematics::Kinematics;
    let arm = ev["arm"].as_str().unwrap();
    let r = s.robot(arm).unwrap();
    let q = q_at(
        plan,
        arm,
        ev["t"].as_f64().unwrap(),
        r.start.as_ref().unwrap(),
    );
    let chain = kinematics::Chain::from_urdf_file(&r.urdf, &r.base_link, &r.tip_link).unwrap();
    let base = base_at(s, plan, arm, ev["t"].as_f64().unwrap());
    let tool = base * chain.forward(&q).unwrap() * r.tool;
    (tool * pose(&ev["tool_in_object"]).inverse())
        .translation
        .vector
}
