//! Reads reach-sphere arms and obstacles from a JSON file and prints the arm sequence that
//! relays an object from `from` to `to`.
//!
//! ```text
//! cargo run -p ssg --example query -- ssg/examples/six_arms.json
//! ```
//!
//! Input (`obstacles` may be left out; `cost` defaults to `"hops"`; unknown fields are errors):
//!
//! ```json
//! {"arms":[{"id":"r1","base":[x,y,z],"reach":r}],
//!  "obstacles":[{"center":[x,y,z],"radius":r}],
//!  "cost":"hops"|"obstacles"|"volume","from":[x,y,z],"to":[x,y,z]}
//! ```
//!
//! Output, one JSON object on one line:
//!
//! ```json
//! {"edges":[["r1","r2"]],"sequence":["r1","r2"],"cost":1,
//!  "handovers":[{"from":"r1","to":"r2","point":[x,y,z]}]}
//! ```
//!
//! * `edges`: every pair of arms whose reach spheres overlap (`d < r1 + r2`), each pair and the
//!   list in input order.
//! * `cost`: `hops` = handovers; `obstacles` = the number of obstacles whose centre lies inside
//!   each arm of the sequence, summed (Def. 4.2.5); `volume` = the obstacle volume inside each
//!   arm's sphere, summed (m³). Equal costs are broken by fewer handovers.
//! * each handover `point` is the centre of the circle where the two spheres intersect, on the
//!   line between the bases at `x = (d² + r1² − r2²)/(2d)` from the giver's base; when one
//!   sphere lies inside the other (no circle) it is the centre of the smaller sphere.
//! * no sequence: `"sequence":null`, `"cost":null`, `"handovers":[]` and a `"reason"`; exit
//!   code 1.
//!
//! Bad input (unreadable file, malformed JSON, a non-positive reach, duplicate ids, ...): one
//! message on stderr naming the file and what is wrong, exit code 2.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use ssg::{Arm, ArmId, Cost, Obstacle, RouteError, SharedSpaceGraph};
use std::collections::HashMap;
use std::process::ExitCode;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    arms: Vec<ArmIn>,
    #[serde(default)]
    obstacles: Vec<ObstacleIn>,
    #[serde(default)]
    cost: CostIn,
    from: [f64; 3],
    to: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmIn {
    id: String,
    base: [f64; 3],
    reach: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObstacleIn {
    center: [f64; 3],
    radius: f64,
}

#[derive(Deserialize, Default, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum CostIn {
    #[default]
    Hops,
    Obstacles,
    Volume,
}

/// The output object; fields serialise in this order.
#[derive(Serialize)]
struct Output<'a> {
    edges: Vec<[&'a str; 2]>,
    sequence: Option<Vec<&'a str>>,
    cost: Option<CostOut>,
    handovers: Vec<HandoverOut<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
}

#[derive(Serialize)]
#[serde(untagged)]
enum CostOut {
    Count(u64),
    Real(f64),
}

#[derive(Serialize)]
struct HandoverOut<'a> {
    from: &'a str,
    to: &'a str,
    point: [f64; 3],
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path] = args.as_slice() else {
        eprintln!("usage: query FILE.json   (see the example's documentation for the format)");
        return ExitCode::from(2);
    };
    match run(path) {
        Ok((out, found)) => {
            println!("{out}");
            if found {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
        Err(msg) => {
            eprintln!("error: {path}: {msg}");
            ExitCode::from(2)
        }
    }
}

/// The output object and whether a sequence was found, or the message for bad input.
pub fn run(path: &str) -> Result<(String, bool), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read the file: {e}"))?;
    let input: Input = serde_json::from_str(&text).map_err(|e| format!("invalid input: {e}"))?;

    let mut names: Vec<&str> = Vec::with_capacity(input.arms.len());
    let mut seen: HashMap<&str, usize> = HashMap::new();
    let mut arms = Vec::with_capacity(input.arms.len());
    for (i, a) in input.arms.iter().enumerate() {
        if a.id.is_empty() {
            return Err(format!("arms[{i}]: the id is empty"));
        }
        if let Some(j) = seen.insert(&a.id, i) {
            return Err(format!(
                "arms[{i}]: id {:?} is already used by arms[{j}]",
                a.id
            ));
        }
        let arm = Arm::reach_sphere(i as u32, a.base, a.reach)
            .map_err(|e| format!("arms[{i}] ({:?}): {e}", a.id))?
            .with_label(a.id.clone());
        names.push(&a.id);
        arms.push(arm);
    }
    let mut obstacles = Vec::with_capacity(input.obstacles.len());
    for (i, o) in input.obstacles.iter().enumerate() {
        obstacles.push(
            Obstacle::new(Point3::from(o.center), o.radius)
                .map_err(|e| format!("obstacles[{i}]: {e}"))?,
        );
    }
    let g = SharedSpaceGraph::build(arms, obstacles).map_err(|e| e.to_string())?;
    let name = |id: ArmId| names[id.0 as usize];

    let edges: Vec<[&str; 2]> = g
        .edge_set()
        .into_iter()
        .map(|(a, b)| [name(a), name(b)])
        .collect();
    let (from, to) = (Point3::from(input.from), Point3::from(input.to));
    let result = match input.cost {
        CostIn::Hops => g.fewest_handovers(&from, &to),
        CostIn::Obstacles => g.least_cost(&from, &to, &Cost::ObstacleCount),
        CostIn::Volume => g.least_cost(&from, &to, &Cost::ObstacleVolume),
    };
    let (out, found) = match result {
        Ok(route) => {
            let cost = match input.cost {
                CostIn::Hops | CostIn::Obstacles => CostOut::Count(route.cost.round() as u64),
                CostIn::Volume => CostOut::Real(route.cost),
            };
            let handovers = route
                .handovers
                .iter()
                .map(|h| HandoverOut {
                    from: name(h.from),
                    to: name(h.to),
                    point: [h.point.x, h.point.y, h.point.z],
                })
                .collect();
            let sequence = route.arms.iter().map(|&a| name(a)).collect();
            let out = Output {
                edges,
                sequence: Some(sequence),
                cost: Some(cost),
                handovers,
                reason: None,
            };
            (out, true)
        }
        Err(e) if e.is_no_route() => {
            let out = Output {
                edges,
                sequence: None,
                cost: None,
                handovers: Vec::new(),
                reason: Some(reason(&e, &names)),
            };
            (out, false)
        }
        Err(e) => return Err(e.to_string()),
    };
    let text = serde_json::to_string(&out).map_err(|e| format!("cannot write the output: {e}"))?;
    Ok((text, found))
}

/// The no-route reason in the input's own arm names.
fn reason(e: &RouteError, names: &[&str]) -> String {
    let name = |id: ArmId| names[id.0 as usize];
    let list = |ids: &[ArmId]| ids.iter().map(|&a| name(a)).collect::<Vec<_>>().join(", ");
    match e {
        RouteError::NoArmReachesStart { point } => {
            format!(
                "no arm reaches the start [{}, {}, {}]",
                point.x, point.y, point.z
            )
        }
        RouteError::NoArmReachesGoal { point } => {
            format!(
                "no arm reaches the goal [{}, {}, {}]",
                point.x, point.y, point.z
            )
        }
        RouteError::Disconnected {
            start_arms,
            goal_arms,
            start_component,
        } => format!(
            "disconnected: the arms reaching the start ({}) cannot relay to the arms reaching \
             the goal ({}); the start's component is {}",
            list(start_arms),
            list(goal_arms),
            list(start_component)
        ),
        other => other.to_string(),
    }
}
