//! Random grocery problems (the thesis's ch. 5 study, Fig. 5.13): from a template cell — a
//! scenario with a `[pddl]` table whose places cover its tables, its objects the catalogue of
//! item shapes, and its mobile robots' `base_steps` the poses a base may be moved to — `N`
//! items on random places, a random target item and a random free goal place, and the change
//! applied after planning (before the first action):
//!
//! - `object`: the target item moved to a free place that no arm reaching its start reaches
//!   (out of its arm's reach; some other arm reaches it);
//! - `base`: the mobile robots' bases moved to one of their `base_steps` poses;
//! - `both`.
//!
//! The output is a scenario (TOML, paths absolute) and its PDDL problem (every fact
//! geometric, so `:init` is empty). Deterministic for a seed.
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rand::Rng;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::run::facts::stand_pose;
use crate::run::{RunError, place_clear, place_reach};
use crate::scenario::{ActionMotion, Role, Scenario, ScenarioError};

/// What changes after planning.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    /// Nothing.
    None,
    /// The target item is moved out of its arm's reach.
    Object,
    /// The mobile bases move.
    Base,
    /// Both.
    Both,
}

impl Change {
    /// Parses `none`, `object`, `base` or `both`.
    pub fn parse(s: &str) -> Option<Change> {
        Some(match s {
            "none" => Change::None,
            "object" => Change::Object,
            "base" => Change::Base,
            "both" => Change::Both,
            _ => return None,
        })
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Change::None => "none",
            Change::Object => "object",
            Change::Base => "base",
            Change::Both => "both",
        }
    }
}

/// A generated problem.
#[derive(Debug, Clone)]
pub struct Generated {
    /// Its name (`grocery-<N>-<change>-<seed>`).
    pub name: String,
    /// The scenario (TOML).
    pub scenario: String,
    /// The PDDL problem.
    pub problem: String,
    /// The target item, its start and goal places.
    pub target: (String, String, String),
    /// The target's index among the generated objects, and where it stands at its goal.
    pub goal: (usize, nalgebra::Isometry3<f64>),
    /// Where the object change puts it, if any.
    pub moved: Option<nalgebra::Isometry3<f64>>,
    /// The base change: the robots and their new base pose, if any.
    pub base: Option<(Vec<usize>, nalgebra::Isometry3<f64>)>,
}

/// Whether a generated problem is feasible in its clutter (every item can be picked where it
/// stands, the target put at its goal — held there and above it — and after the change still picked and put there; the
/// moved target out of reach of the arms that reached it): `Err(why)` when not.
pub fn feasible(scenario: &Scenario, g: &Generated) -> Result<Result<(), String>, GenError> {
    let mut probe = crate::run::Probe::new(scenario)?;
    for o in 0..scenario.objects.len() {
        let pose = probe.pose(o)?;
        if probe.holders(o, &pose)?.is_empty() {
            return Ok(Err(format!(
                "no arm can pick {} where it stands",
                scenario.objects[o].solid.id
            )));
        }
    }
    let (t, goal) = g.goal;
    let start = probe.pose(t)?;
    if probe.placers(t, &goal)?.is_empty() {
        return Ok(Err("no arm can put the target at its goal".into()));
    }
    let mut at = start;
    if let Some(m) = g.moved {
        let before = probe.holders(t, &start)?;
        let after = probe.holders(t, &m)?;
        if after.is_empty() || after.iter().any(|r| before.contains(r)) {
            return Ok(Err(
                "the moved target is not out of reach of its arms, or reached by none".into(),
            ));
        }
        at = m;
    }
    if let Some((robots, pose)) = &g.base {
        for &r in robots {
            probe.move_base(r, *pose)?;
        }
        if probe.holders(t, &at)?.is_empty() || probe.placers(t, &goal)?.is_empty() {
            return Ok(Err(
                "after the base moved no arm can pick the target or put it at its goal".into(),
            ));
        }
    }
    Ok(Ok(()))
}

/// Why nothing was generated.
#[derive(Debug, thiserror::Error)]
pub enum GenError {
    /// The template is not a usable cell (exit 2).
    #[error(transparent)]
    Template(#[from] ScenarioError),
    /// The reach test failed.
    #[error(transparent)]
    Run(#[from] RunError),
}

fn bad(s: &Scenario, place: &str, message: impl Into<String>) -> GenError {
    GenError::Template(ScenarioError {
        file: s.path.clone(),
        place: place.into(),
        message: message.into(),
    })
}

fn abs(dir: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    }
}

/// Generates one problem from `template` with `objects` items; `problem_path`: where the
/// problem will be written (the scenario names it).
pub fn grocery(
    template: &Scenario,
    objects: usize,
    change: Change,
    seed: u64,
    problem_path: &Path,
) -> Result<Generated, GenError> {
    let spec = template
        .pddl
        .as_ref()
        .ok_or_else(|| bad(template, "pddl", "the template has no [pddl] table"))?;
    if template.objects.is_empty() {
        return Err(bad(
            template,
            "objects",
            "the template has no objects (the catalogue of item shapes)",
        ));
    }
    if spec.places.len() < objects + 2 {
        return Err(bad(
            template,
            "pddl.places",
            format!(
                "{} places cannot hold {objects} items and two free places",
                spec.places.len()
            ),
        ));
    }
    // The PDDL parameter types of the mapped pick action: arm, item, place.
    let pick = spec
        .actions
        .iter()
        .find(|a| a.motion == ActionMotion::Pick)
        .ok_or_else(|| {
            bad(
                template,
                "pddl.actions",
                "the template maps no action to a pick",
            )
        })?;
    let (domain, _) = taskplan::cli::load(&spec.domain, &spec.problem).map_err(RunError::from)?;
    let action = domain
        .actions
        .iter()
        .find(|a| a.name == pick.action)
        .ok_or_else(|| {
            bad(
                template,
                "pddl.actions",
                "the pick action is not in the domain",
            )
        })?;
    let ty = |role: Role| -> String {
        pick.args
            .iter()
            .position(|r| *r == role)
            .and_then(|k| action.params[k].ty.first().cloned())
            .unwrap_or_else(|| "object".into())
    };
    let at = spec
        .geometric
        .iter()
        .find(|g| g.test == crate::scenario::GeoTest::At)
        .ok_or_else(|| {
            bad(
                template,
                "pddl.geometric",
                "the template has no 'at' predicate",
            )
        })?;

    // Only places where any item stands clear of the robots at their starts.
    let clear = place_clear(template)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut order: Vec<usize> = (0..spec.places.len()).filter(|&p| clear[p]).collect();
    if order.len() < objects + 2 {
        return Err(bad(
            template,
            "pddl.places",
            format!(
                "{} places are clear of the robots at their starts: too few for {objects} items and two free places",
                order.len()
            ),
        ));
    }
    order.shuffle(&mut rng);
    // Who reaches each catalogue shape at each place (the scenario's start).
    let reach = place_reach(template)?;
    let cat = template.objects.len();
    let usable = |p: usize, k: usize| !reach[p][k % cat].is_empty();
    // Items on the first unused clear places their shape can be picked from.
    let mut item_places: Vec<usize> = Vec::with_capacity(objects);
    for k in 0..objects {
        let Some(&p) = order
            .iter()
            .find(|&&p| !item_places.contains(&p) && usable(p, k))
        else {
            return Err(bad(
                template,
                "pddl.places",
                format!(
                    "no place left from which an arm can pick item {} (a {})",
                    k + 1,
                    template.objects[k % cat].solid.id
                ),
            ));
        };
        item_places.push(p);
    }
    let free: Vec<usize> = order
        .iter()
        .copied()
        .filter(|p| !item_places.contains(p))
        .collect();
    // A target with a goal (and, for an object change, a place out of its arms' reach).
    let mut targets: Vec<usize> = (0..objects).collect();
    targets.shuffle(&mut rng);
    let mut chosen = None;
    for &t in &targets {
        let start = item_places[t];
        let out_of_reach: Vec<usize> = free
            .iter()
            .copied()
            .filter(|&p| {
                usable(p, t)
                    && reach[p][t % cat]
                        .iter()
                        .all(|r| !reach[start][t % cat].contains(r))
            })
            .collect();
        let needs_move = matches!(change, Change::Object | Change::Both);
        if needs_move && out_of_reach.is_empty() {
            continue;
        }
        let moved = needs_move.then(|| out_of_reach[rng.random_range(0..out_of_reach.len())]);
        let goals: Vec<usize> = free
            .iter()
            .copied()
            .filter(|&p| usable(p, t) && Some(p) != moved)
            .collect();
        if goals.is_empty() {
            continue;
        }
        chosen = Some((t, goals[rng.random_range(0..goals.len())], moved));
        break;
    }
    let Some((target, goal, moved)) = chosen else {
        return Err(bad(
            template,
            "pddl.places",
            "no item has a free goal place (and, for an object change, a free place out of the reach of the arms reaching it)",
        ));
    };
    let mobile: Vec<usize> = (0..template.robots.len())
        .filter(|&r| !template.robots[r].base_steps.is_empty())
        .collect();

    let name = format!("grocery-{objects}-{}-{seed}", change.name());
    let item_id = |k: usize| format!("item-{:02}", k + 1);
    let shape = |k: usize| &template.objects[k % template.objects.len()];

    // The template's text without its objects and events, paths made absolute.
    let text = std::fs::read_to_string(&template.path)
        .map_err(|e| bad(template, "file", format!("cannot read: {e}")))?;
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| bad(template, "file", e.to_string()))?;
    let dir = template.path.parent().unwrap_or(Path::new("."));
    let dir = std::fs::canonicalize(if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    })
    .map_err(|e| bad(template, "file", e.to_string()))?;
    if let Some(toml::Value::Array(robots)) = table.get_mut("robots") {
        for r in robots {
            if let Some(toml::Value::String(u)) = r.get_mut("urdf") {
                *u = abs(&dir, Path::new(u)).display().to_string();
            }
        }
    }
    table.remove("objects");
    table.remove("events");
    table.remove("tasks");
    table.insert("name".into(), toml::Value::String(name.clone()));
    if let Some(toml::Value::Table(p)) = table.get_mut("pddl") {
        let domain = std::fs::canonicalize(&spec.domain)
            .map_err(|e| bad(template, "pddl.domain", e.to_string()))?;
        p.insert(
            "domain".into(),
            toml::Value::String(domain.display().to_string()),
        );
        p.insert(
            "problem".into(),
            toml::Value::String(problem_path.display().to_string()),
        );
    }
    let mut out = format!(
        "# Generated by `relay gen grocery --objects {objects} --change {} --seed {seed}` from {}.\n# Target: {} from {} to {}.\n",
        change.name(),
        template.path.display(),
        item_id(target),
        spec.places[item_places[target]].0,
        spec.places[goal].0
    );
    out.push_str(&toml::to_string(&table).map_err(|e| bad(template, "file", e.to_string()))?);
    for (k, &p) in item_places.iter().enumerate() {
        let o = shape(k);
        let pose = stand_pose(&spec.places[p].1, &o.solid.geometry, spec.clearance);
        let _ = writeln!(out, "\n[[objects]]\nid = \"{}\"", item_id(k));
        let _ = writeln!(out, "# a {} at {}", o.solid.id, spec.places[p].0);
        out.push_str(&solid_keys(&o.solid.geometry).ok_or_else(|| {
            bad(
                template,
                "objects",
                format!("object '{}': the catalogue takes primitive shapes (box, cylinder, capsule, sphere)", o.solid.id),
            )
        })?);
        let t = pose.translation.vector;
        let q = pose.rotation.quaternion();
        let _ = writeln!(
            out,
            "xyz = [{}, {}, {}]\nquat = [{}, {}, {}, {}]",
            t.x, t.y, t.z, q.w, q.i, q.j, q.k
        );
        out.push_str("grasps = [\n");
        for (g, gp) in &o.grasps {
            let t = gp.translation.vector;
            let q = gp.rotation.quaternion();
            let _ = writeln!(
                out,
                "  {{ id = \"{g}\", xyz = [{}, {}, {}], quat = [{}, {}, {}, {}] }},",
                t.x, t.y, t.z, q.w, q.i, q.j, q.k
            );
        }
        out.push_str("]\n");
    }
    // The change, before the first action.
    if matches!(change, Change::Object | Change::Both) {
        let to = moved.expect("chosen with the target");
        let o = shape(target);
        let pose = stand_pose(&spec.places[to].1, &o.solid.geometry, spec.clearance);
        let t = pose.translation.vector;
        let q = pose.rotation.quaternion();
        let _ = writeln!(
            out,
            "\n# The target item moved to {} after planning.\n[[events]]\nstep = 1\nkind = \"move_object\"\ntarget = \"{}\"\npose = {{ xyz = [{}, {}, {}], quat = [{}, {}, {}, {}] }}",
            spec.places[to].0,
            item_id(target),
            t.x,
            t.y,
            t.z,
            q.w,
            q.i,
            q.j,
            q.k
        );
    }
    let mut base_event = None;
    if matches!(change, Change::Base | Change::Both) {
        if mobile.is_empty() {
            return Err(bad(
                template,
                "robots",
                "no robot has base_steps (the poses a base may be moved to)",
            ));
        }
        let steps = &template.robots[mobile[0]].base_steps;
        let (_, pose) = steps[rng.random_range(0..steps.len())];
        base_event = Some((mobile.clone(), pose));
        let t = pose.translation.vector;
        let q = pose.rotation.quaternion();
        let robots: Vec<String> = mobile
            .iter()
            .map(|&r| format!("\"{}\"", template.robots[r].id))
            .collect();
        let _ = writeln!(
            out,
            "\n# The mobile base moved after planning.\n[[events]]\nstep = 1\nkind = \"move_base\"\nrobots = [{}]\npose = {{ xyz = [{}, {}, {}], quat = [{}, {}, {}, {}] }}",
            robots.join(", "),
            t.x,
            t.y,
            t.z,
            q.w,
            q.i,
            q.j,
            q.k
        );
    }

    // The problem: every fact geometric.
    let name_of = |id: &str| -> String {
        spec.names
            .iter()
            .find(|(_, v)| v.as_str() == id)
            .map_or(id.to_owned(), |(k, _)| k.clone())
    };
    let mut problem = format!(
        ";; Generated by relay gen grocery (see {}): {objects} items, change {}, seed {seed}.\n;; Every predicate is geometric: the scene gives :init.\n(define (problem {name})\n  (:domain {})\n  (:objects\n",
        template.path.display(),
        change.name(),
        domain.name
    );
    let arms: Vec<String> = template.robots.iter().map(|r| name_of(&r.id)).collect();
    let _ = writeln!(problem, "    {} - {}", arms.join(" "), ty(Role::Arm));
    let items: Vec<String> = (0..objects).map(item_id).collect();
    let _ = writeln!(problem, "    {} - {}", items.join(" "), ty(Role::Object));
    let places: Vec<&str> = spec.places.iter().map(|(n, _)| n.as_str()).collect();
    let _ = writeln!(problem, "    {} - {})", places.join(" "), ty(Role::Place));
    let (pi, oi) = (
        at.args.iter().position(|r| *r == Role::Place).unwrap_or(0),
        at.args.iter().position(|r| *r == Role::Object).unwrap_or(1),
    );
    let mut args = vec![String::new(); 2];
    args[pi] = spec.places[goal].0.clone();
    args[oi] = item_id(target);
    let _ = writeln!(
        problem,
        "  (:init)\n  (:goal (and ({} {} {}))))",
        at.predicate, args[0], args[1]
    );
    let goal_pose = stand_pose(
        &spec.places[goal].1,
        &shape(target).solid.geometry,
        spec.clearance,
    );
    let moved_pose = moved.map(|m| {
        stand_pose(
            &spec.places[m].1,
            &shape(target).solid.geometry,
            spec.clearance,
        )
    });
    let base = if matches!(change, Change::Base | Change::Both) {
        base_event
    } else {
        None
    };
    Ok(Generated {
        name,
        goal: (target, goal_pose),
        moved: moved_pose,
        base,
        scenario: out,
        problem,
        target: (
            item_id(target),
            spec.places[item_places[target]].0.clone(),
            spec.places[goal].0.clone(),
        ),
    })
}

/// The TOML keys of a shape.
fn solid_keys(g: &motion::scene::Geometry) -> Option<String> {
    use motion::scene::Geometry;
    Some(match g {
        Geometry::Box { size } => format!(
            "shape = \"box\"\nsize = [{}, {}, {}]\n",
            size.x, size.y, size.z
        ),
        Geometry::Cylinder { radius, length } => {
            format!("shape = \"cylinder\"\nradius = {radius}\nlength = {length}\n")
        }
        Geometry::Capsule { radius, length } => {
            format!("shape = \"capsule\"\nradius = {radius}\nlength = {length}\n")
        }
        Geometry::Sphere { radius } => format!("shape = \"sphere\"\nradius = {radius}\n"),
        Geometry::ConvexMesh { .. } | Geometry::TriangleMesh { .. } => return None,
    })
}
