//! The grocery cell's reach table: which arm reaches which place (thesis ch. 5,
//! `is_pos_reachable ?p ?a`), computed on the geometry of `scenarios/grocery/grocery.toml`.
//!
//! ```text
//! cargo run --release --example grocery_reach -- \
//!     [--scenario scenarios/grocery/grocery.toml] [--places scenarios/grocery/places.toml] \
//!     [--bases scenarios/grocery/bases.toml --base NAME] [--seeds N] [--no-pattern]
//! ```
//!
//! A place is a support point on a table top (`{ xyz, rpy }`, z up). An object O stands at
//! place P at P · Translation(0, 0, lift), lift = half O's height + 0.015 m. Arm A reaches P
//! when, for some object standing at P (the one the scenario puts there; at an empty place,
//! any object of the scenario moved there, the others where they stand) and some grasp g of
//! it, a collision-free IK solution exists for A's tool at (object pose) · g, with A's hand
//! allowed to touch that object (the pipeline's `can_hold_at` test), every other arm at its
//! start. IK runs from the arm's start and from `--seeds` seeded random joint vectors
//! (default 40), 3 restarts each. A cell is the object and grasp that reached, or a "no":
//! `- far` (every grasp's chain-tip target lies beyond the arm's total link length from its
//! first joint: no IK solution exists at all), `- col` (IK solutions were found, every one
//! collides), `- ik` (none was found in all those tries).
//!
//! `--base NAME` puts the MOVO (robots `right_arm` and `left_arm`) at the pose NAME of the
//! bases file and prints the table there. Without it, the seven places of the thesis's
//! problem grocery-2 are checked against the problem's reach pattern (exit 1 if it does not
//! hold; `--no-pattern` skips that). The start configuration of every arm is checked for
//! collisions first (exit 1 if one collides).
use std::collections::BTreeMap;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::{Context, bail};
use kinematics::Kinematics;
use motion::scene::{Body, Geometry, Scene, World};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use relay::scenario::Scenario;

/// The reach pattern of the thesis's problem grocery-2 (its `is_pos_reachable` facts).
const PATTERN: [(&str, &[&str]); 7] = [
    ("pos-1", &["lrmate_larm"]),
    ("pos-2", &["lrmate_larm"]),
    ("pos-3", &["left_arm", "right_arm"]),
    ("pos-4", &["lrmate_rarm"]),
    ("pos-5", &["lrmate_rarm"]),
    ("pos-free", &["left_arm", "right_arm"]),
    (
        "pos-free2",
        &["left_arm", "lrmate_larm", "lrmate_rarm", "right_arm"],
    ),
];

/// Clearance under an object standing at a place (m).
const CLEARANCE: f64 = 0.015;

#[derive(Clone, Debug)]
enum Reach {
    Yes { object: String, grasp: String },
    Far,
    Collides,
    NoIk,
}

fn pose_from(v: &toml::Value, what: &str) -> anyhow::Result<Isometry3<f64>> {
    let get = |k: &str| -> anyhow::Result<[f64; 3]> {
        let Some(a) = v.get(k) else {
            return Ok([0.0; 3]);
        };
        let a = a
            .as_array()
            .with_context(|| format!("{what}.{k}: not an array"))?;
        if a.len() != 3 {
            bail!("{what}.{k}: needs 3 numbers");
        }
        let mut out = [0.0; 3];
        for (o, x) in out.iter_mut().zip(a) {
            *o = x
                .as_float()
                .or_else(|| x.as_integer().map(|i| i as f64))
                .with_context(|| format!("{what}.{k}: not a number"))?;
        }
        Ok(out)
    };
    let [x, y, z] = get("xyz")?;
    let [r, p, w] = get("rpy")?;
    Ok(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, w),
    ))
}

fn read_poses(path: &str) -> anyhow::Result<BTreeMap<String, Isometry3<f64>>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {path}"))?;
    let table: toml::Table = text.parse().with_context(|| format!("parsing {path}"))?;
    table
        .iter()
        .map(|(k, v)| Ok((k.clone(), pose_from(v, &format!("{path}: {k}"))?)))
        .collect()
}

/// Half the height of an object along its z axis.
fn half_height(g: &Geometry) -> anyhow::Result<f64> {
    Ok(match g {
        Geometry::Box { size } => size.z / 2.0,
        Geometry::Cylinder { length, .. } | Geometry::Capsule { length, .. } => length / 2.0,
        Geometry::Sphere { radius } => *radius,
        other => bail!("no height for {other:?}"),
    })
}

/// The sum of the chain's link lengths after its first movable joint, and that joint's
/// origin in the base frame: no tip pose farther than the sum from the origin has an IK
/// solution.
fn reach_bound(chain: &kinematics::Chain) -> (Vector3<f64>, f64) {
    let mut frame = Isometry3::identity();
    let mut first = None;
    let mut sum = 0.0;
    for s in chain.segments() {
        if first.is_none() {
            frame *= s.origin;
            if s.joint_type.is_movable() {
                first = Some(frame.translation.vector);
            }
        } else {
            sum += s.origin.translation.vector.norm();
        }
    }
    (first.unwrap_or_default(), sum)
}

fn wrap_into(q: &mut [f64], lo: &[f64], hi: &[f64]) -> bool {
    use std::f64::consts::TAU;
    for ((v, l), h) in q.iter_mut().zip(lo).zip(hi) {
        while *v > *h && *v - TAU >= *l {
            *v -= TAU;
        }
        while *v < *l && *v + TAU <= *h {
            *v += TAU;
        }
    }
    q.iter()
        .zip(lo.iter().zip(hi))
        .all(|(v, (l, h))| v >= l && v <= h)
}

struct Checker {
    scenario: Scenario,
    world: Arc<World>,
    seeds: usize,
    /// Per (robot, object): the world where the robot's hand may touch the object.
    touch: BTreeMap<(String, String), Arc<World>>,
}

impl Checker {
    fn touch_world(&mut self, robot: &str, object: &str) -> anyhow::Result<Arc<World>> {
        let key = (robot.to_owned(), object.to_owned());
        if let Some(w) = self.touch.get(&key) {
            return Ok(w.clone());
        }
        let tip = self.world.chain(robot)?.tip().to_owned();
        let mut w = (*self.world).clone();
        for link in self.world.touch_links(robot, &tip)? {
            w.allow_collision(&Body::Object(object.to_owned()), &Body::link(robot, link))?;
        }
        let w = Arc::new(w);
        self.touch.insert(key, w.clone());
        Ok(w)
    }

    /// Whether `robot` can hold `object` standing at `pose` with one of its grasps.
    fn reach(&mut self, robot: &str, object: &str, pose: &Isometry3<f64>) -> anyhow::Result<Reach> {
        let spec = self.scenario.robot(robot).context("robot")?.clone();
        let world = self.touch_world(robot, object)?;
        let mut state = self.scenario.initial_state(&world)?;
        state.set_object_pose(&world, object, *pose)?;
        let scene = Scene::new(world.clone(), state)?;
        let chain = world.chain(robot)?;
        let bounds = world.joint_bounds(robot)?;
        let (j1, bound) = reach_bound(chain);
        let start = scene.configuration(robot)?.to_vec();
        let grasps = world.grasps(object)?.to_vec();
        let mut any_ik = false;
        let mut any_near = false;
        for (gi, (gname, g)) in grasps.iter().enumerate() {
            let tip = pose * g * spec.tool.inverse();
            let local = spec.base.inverse() * tip;
            if (local.translation.vector - j1).norm() > bound {
                continue;
            }
            any_near = true;
            let mut rng = ChaCha8Rng::seed_from_u64(17 + gi as u64);
            let mut tries = vec![start.clone()];
            for _ in 0..self.seeds {
                tries.push(bounds.sample(&mut rng));
            }
            for (i, s) in tries.iter().enumerate() {
                let Ok(mut q) = chain.inverse_restarts(&local, s, 3, 1000 + i as u64) else {
                    continue;
                };
                if !wrap_into(&mut q, bounds.lower(), bounds.upper()) {
                    continue;
                }
                any_ik = true;
                if std::env::var_os("GROCERY_REACH_DEBUG").is_some() {
                    let pairs = scene.colliding_pairs(robot, &q)?;
                    eprintln!("{robot} {object} {gname}: {pairs:?}");
                }
                if scene.is_valid(robot, &q)? {
                    return Ok(Reach::Yes {
                        object: object.to_owned(),
                        grasp: gname.clone(),
                    });
                }
            }
        }
        Ok(if !any_near {
            Reach::Far
        } else if any_ik {
            Reach::Collides
        } else {
            Reach::NoIk
        })
    }
}

fn main() -> anyhow::Result<ExitCode> {
    let mut scenario_path = "scenarios/grocery/grocery.toml".to_owned();
    let mut places_path = "scenarios/grocery/places.toml".to_owned();
    let mut bases_path = "scenarios/grocery/bases.toml".to_owned();
    let mut base: Option<String> = None;
    let mut seeds = 40usize;
    let mut pattern = true;
    let mut find_start: Option<String> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().with_context(|| format!("{a}: needs a value"));
        match a.as_str() {
            "--scenario" => scenario_path = val()?,
            "--places" => places_path = val()?,
            "--bases" => bases_path = val()?,
            "--base" => base = Some(val()?),
            "--seeds" => seeds = val()?.parse().context("--seeds")?,
            "--no-pattern" => pattern = false,
            "--find-start" => find_start = Some(val()?),
            _ => bail!(
                "usage: grocery_reach [--scenario F] [--places F] [--bases F --base NAME] [--seeds N] [--no-pattern]"
            ),
        }
    }
    let mut scenario = Scenario::load(&scenario_path)?;
    if let Some(name) = &base {
        let bases = read_poses(&bases_path)?;
        let pose = *bases
            .get(name)
            .with_context(|| format!("{bases_path}: no base '{name}'"))?;
        for r in &mut scenario.robots {
            if r.id == "right_arm" || r.id == "left_arm" {
                r.base = pose;
            }
        }
        pattern = false;
    }
    let places = read_poses(&places_path)?;
    let world = Arc::new(scenario.build_world()?);
    let state = scenario.initial_state(&world)?;
    let scene = Scene::new(world.clone(), state)?;
    let robots: Vec<String> = world.robot_ids().map(str::to_owned).collect();
    let mut start_ok = true;
    for r in &robots {
        let q = scene.configuration(r)?.to_vec();
        let pairs = scene.colliding_pairs(r, &q)?;
        if !pairs.is_empty() {
            start_ok = false;
            let p: Vec<String> = pairs.iter().map(|(a, b)| format!("{a} with {b}")).collect();
            println!("START COLLIDES: {r}: {}", p.join(", "));
        }
    }
    if start_ok {
        println!("start: every arm collision-free");
    }
    if let Some(r) = &find_start {
        // The collision-free joint vector nearest the robot's start among samples around it
        // (others at their starts): a helper for choosing a start, not part of the table.
        let q0 = scene.configuration(r)?.to_vec();
        let bounds = world.joint_bounds(r)?;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut best: Option<(f64, Vec<f64>)> = None;
        for i in 0..20000 {
            let spread = 0.1 + 2.0 * (i as f64 / 20000.0);
            let s = bounds.sample(&mut rng);
            let q: Vec<f64> = q0
                .iter()
                .zip(&s)
                .zip(bounds.lower().iter().zip(bounds.upper()))
                .map(|((a, b), (l, h))| (a + spread * (b - a) / (h - l)).clamp(*l, *h))
                .collect();
            let d: f64 = q
                .iter()
                .zip(&q0)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            if best.as_ref().is_some_and(|(bd, _)| *bd <= d) {
                continue;
            }
            // The MOVO's arms: the other arm at the mirror image (q -> -q), as the thesis's
            // home is.
            let mut sc = scene.clone();
            let other = match r.as_str() {
                "right_arm" => Some("left_arm"),
                "left_arm" => Some("right_arm"),
                _ => None,
            };
            let mirror: Vec<f64> = q.iter().map(|v| -v).collect();
            if let Some(o) = other {
                sc.set_configuration(o, &mirror)?;
            }
            if sc.is_valid(r, &q)? && other.is_none_or(|o| sc.is_valid(o, &mirror).unwrap_or(false))
            {
                best = Some((d, q));
            }
        }
        match best {
            Some((d, q)) => {
                let q: Vec<String> = q.iter().map(|v| format!("{v:.3}")).collect();
                println!(
                    "{r}: nearest free start {d:.3} rad away: [{}]",
                    q.join(", ")
                );
            }
            None => println!("{r}: no free start found"),
        }
        return Ok(ExitCode::SUCCESS);
    }
    // Which object stands at which place initially (within 1 mm).
    let mut at: BTreeMap<String, String> = BTreeMap::new();
    let mut lifts: BTreeMap<String, f64> = BTreeMap::new();
    for o in &scenario.objects {
        let lift = half_height(&o.solid.geometry)? + CLEARANCE;
        lifts.insert(o.solid.id.clone(), lift);
        for (p, pose) in &places {
            let stand = pose * Translation3::new(0.0, 0.0, lift);
            if (stand.translation.vector - o.solid.pose.translation.vector).norm() < 1e-3 {
                let d = stand.rotation.angle_to(&o.solid.pose.rotation);
                if d > 1e-6 {
                    bail!(
                        "{} stands at {p} turned by {d} rad from the place's yaw",
                        o.solid.id
                    );
                }
                at.insert(p.clone(), o.solid.id.clone());
            }
        }
    }
    for (id, want) in [
        ("pringles", "pos-1"),
        ("cafe_beer", "pos-2"),
        ("tomato_sauce", "pos-3"),
        ("milk", "pos-4"),
        ("tea_box", "pos-5"),
    ] {
        if base.is_none() && at.get(want).map(String::as_str) != Some(id) {
            println!("MISPLACED: {id} does not stand exactly at {want}");
            start_ok = false;
        }
    }
    let mut checker = Checker {
        scenario: scenario.clone(),
        world: world.clone(),
        seeds,
        touch: BTreeMap::new(),
    };
    let objects: Vec<String> = world.object_ids().map(str::to_owned).collect();
    let began = std::time::Instant::now();
    let mut table: BTreeMap<String, BTreeMap<String, Reach>> = BTreeMap::new();
    let arms: Vec<String> = robots.clone();
    for (p, pose) in &places {
        let candidates: Vec<String> = match at.get(p) {
            Some(o) => vec![o.clone()],
            None => objects.clone(),
        };
        for a in &arms {
            let mut best = Reach::Far;
            for o in &candidates {
                let stand = pose * Translation3::new(0.0, 0.0, lifts[o]);
                let r = checker.reach(a, o, &stand)?;
                match (&r, &best) {
                    (Reach::Yes { .. }, _) => {
                        best = r;
                        break;
                    }
                    (Reach::Collides, _) => best = r,
                    (Reach::NoIk, Reach::Far) => best = r,
                    _ => {}
                }
            }
            table.entry(p.clone()).or_default().insert(a.clone(), best);
        }
    }
    let elapsed = began.elapsed().as_secs_f64();
    // Print: one row per place.
    let w = 13;
    print!("{:<10}", "place");
    for a in &arms {
        print!(" {a:<w$}");
    }
    println!(" reached by");
    let mut pattern_ok = true;
    let order = |p: &String| -> (usize, String) {
        match PATTERN.iter().position(|(n, _)| n == p) {
            Some(i) => (i, String::new()),
            None => (PATTERN.len(), p.clone()),
        }
    };
    let mut names: Vec<&String> = table.keys().collect();
    names.sort_by_key(|p| order(p));
    for p in names {
        let row = &table[p];
        print!("{p:<10}");
        let mut set = Vec::new();
        for a in &arms {
            let cell = match &row[a] {
                Reach::Yes { object, grasp } => {
                    set.push(a.as_str());
                    let short: String = object.chars().take(5).collect();
                    format!("{short}/{grasp}")
                }
                Reach::Far => "-  far".to_owned(),
                Reach::Collides => "-  col".to_owned(),
                Reach::NoIk => "-  ik".to_owned(),
            };
            print!(" {cell:<w$}");
        }
        set.sort_unstable();
        let mark = match PATTERN.iter().find(|(n, _)| n == p) {
            Some((_, want)) if pattern => {
                if set == *want {
                    " (as grocery-2)"
                } else {
                    pattern_ok = false;
                    " <-- NOT AS grocery-2"
                }
            }
            _ => "",
        };
        println!(" {}{mark}", set.join(","));
    }
    println!(
        "{} places x {} arms in {elapsed:.1} s ({} random IK seeds per grasp, 3 restarts each)",
        table.len(),
        arms.len(),
        seeds
    );
    let unreached: Vec<&String> = table
        .iter()
        .filter(|(_, r)| !r.values().any(|x| matches!(x, Reach::Yes { .. })))
        .map(|(p, _)| p)
        .collect();
    // Places a MOVO arm and a fixed arm both reach: where objects can pass between them
    // by a place and a pick (a relay also has the meet points in the air).
    let movo = |a: &str| a == "right_arm" || a == "left_arm";
    let shared: Vec<&String> = table
        .iter()
        .filter(|(_, r)| {
            let yes = |f: &dyn Fn(&str) -> bool| {
                r.iter()
                    .any(|(a, x)| f(a) && matches!(x, Reach::Yes { .. }))
            };
            yes(&|a| movo(a)) && yes(&|a| !movo(a))
        })
        .map(|(p, _)| p)
        .collect();
    println!("reached by a MOVO arm and a fixed arm: {shared:?}");
    if !unreached.is_empty() {
        println!("reached by no arm: {unreached:?}");
    }
    if !start_ok || (pattern && !pattern_ok) {
        println!("FAILED");
        return Ok(ExitCode::from(1));
    }
    if pattern {
        println!("the seven places of grocery-2 have the problem's reach pattern");
    }
    Ok(ExitCode::SUCCESS)
}
