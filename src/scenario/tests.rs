use std::path::Path;

use super::*;

const PANDA: &str = r#"
[[robots]]
id = "panda"
urdf = "../assets/robots/panda.urdf"
base_link = "panda_link0"
tip_link = "panda_hand_tcp"
start = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
"#;

/// Parses `text` as if it were `scenarios/test.toml` of this repository.
fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/test.toml");
    Scenario::from_toml_str(text, &path)
}

fn err(text: &str) -> ScenarioError {
    parse(text).expect_err("the scenario should be rejected")
}

#[test]
fn a_full_scenario_parses_and_builds() {
    let text = format!(
        r#"
name = "t"
[scene]
safety_margin = 0.01
edge_resolution = 0.02
allow = [["panda/panda_hand", "object:cup"]]
{PANDA}
[[obstacles]]
id = "table"
shape = "box"
size = [0.8, 1.2, 0.05]
xyz = [0.5, 0.0, 0.2]
[[obstacles]]
id = "ball"
shape = "sphere"
radius = 0.1
xyz = [0.0, 0.6, 0.5]
[[objects]]
id = "cup"
shape = "cylinder"
radius = 0.03
length = 0.1
xyz = [0.5, 0.2, 0.3]
grasps = [{{ id = "side", rpy = [0.0, 1.5708, 0.0] }}]
[[tasks]]
object = "cup"
goal = {{ xyz = [0.5, -0.2, 0.3] }}
[[events]]
step = 1
kind = "move_object"
target = "cup"
pose = {{ xyz = [0.6, 0.2, 0.3], quat = [1.0, 0.0, 0.0, 0.0] }}
[[queries]]
robot = "panda"
start = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
goal = [1.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.785]
[planner]
name = "RRTstar"
time_limit = 0.5
"#
    );
    let s = parse(&text).unwrap();
    assert_eq!(s.name, "t");
    assert_eq!(s.robots.len(), 1);
    assert_eq!(s.obstacles.len(), 2);
    assert_eq!(s.objects[0].grasps[0].0, "side");
    assert_eq!(s.events.len(), 1);
    assert_eq!(s.planner.name, "RRTstar");
    let scene = s.build_scene().unwrap();
    assert_eq!(scene.world().obstacle_count(), 2);
    assert_eq!(scene.world().safety_margin(), 0.01);
    assert!(
        scene
            .is_collision_allowed(
                &Body::link("panda", "panda_hand"),
                &Body::Object("cup".into())
            )
            .unwrap()
    );
    assert_eq!(scene.configuration("panda").unwrap()[3], -2.356);
}

#[test]
fn syntax_errors_give_line_and_column() {
    let e = err("name = \"x\"\n[[robots]]\nid = \n");
    assert_eq!(e.place, "line 3, column 6", "{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("{}: line 3", e.file.display()))
    );
}

#[test]
fn unknown_keys_are_named() {
    let e = err("[scene]\nsafety_margn = 0.1\n");
    assert!(e.message.contains("safety_margn"), "{e}");
    assert!(e.place.starts_with("line 2"), "{e}");
}

#[test]
fn shapes_take_only_their_own_keys() {
    let e = err(
        "[[obstacles]]\nid = \"a\"\nshape = \"sphere\"\nradius = 0.1\nsize = [1.0, 1.0, 1.0]\n",
    );
    assert_eq!(e.place, "obstacles[0].size");
    assert!(e.message.contains("a sphere has no 'size'"), "{e}");
    let e = err("[[obstacles]]\nid = \"a\"\nshape = \"cone\"\n");
    assert_eq!(e.place, "obstacles[0].shape");
    let e = err("[[obstacles]]\nid = \"a\"\nshape = \"cylinder\"\nradius = 0.1\n");
    assert_eq!(e.place, "obstacles[0].length");
    let e = err("[[obstacles]]\nid = \"a\"\nshape = \"box\"\nsize = [1.0, -1.0, 1.0]\n");
    assert_eq!(e.place, "obstacles[0].size[1]");
    let e = err("[[obstacles]]\nid = \"a\"\nshape = \"mesh\"\nfile = \"nothing.stl\"\n");
    assert_eq!(e.place, "obstacles[0].file");
    assert!(e.message.contains("no such file"), "{e}");
}

#[test]
fn poses_are_checked() {
    let e = err("[[obstacles]]\nid = \"a\"\nshape = \"sphere\"\nradius = 0.1\nxyz = [0.0, 1.0]\n");
    assert_eq!(e.place, "obstacles[0].xyz");
    let e = err(
        "[[obstacles]]\nid = \"a\"\nshape = \"sphere\"\nradius = 0.1\nquat = [2.0, 0.0, 0.0, 0.0]\n",
    );
    assert!(e.message.contains("unit quaternion"), "{e}");
    let e = err(
        "[[obstacles]]\nid = \"a\"\nshape = \"sphere\"\nradius = 0.1\nrpy = [0.0, 0.0, 0.0]\nquat = [1.0, 0.0, 0.0, 0.0]\n",
    );
    assert!(e.message.contains("either rpy or quat"), "{e}");
    let e =
        err("[[obstacles]]\nid = \"a\"\nshape = \"sphere\"\nradius = 0.1\nxyz = [0.0, nan, 0.0]\n");
    assert_eq!(e.place, "obstacles[0].xyz[1]");
}

#[test]
fn references_are_checked() {
    let e = err(
        "[[obstacles]]\nid = \"a\"\nshape = \"sphere\"\nradius = 0.1\n[[obstacles]]\nid = \"a\"\nshape = \"sphere\"\nradius = 0.2\n",
    );
    assert_eq!(e.place, "obstacles[1].id");
    let e = err("[[tasks]]\nobject = \"cup\"\ngoal = {}\n");
    assert_eq!(e.place, "tasks[0].object");
    let e = err("[[queries]]\nrobot = \"r2\"\nstart = [0.0]\ngoal = [1.0]\n");
    assert_eq!(e.place, "queries[0].robot");
    let e = err(
        "[[robots]]\nid = \"r\"\nurdf = \"missing.urdf\"\nbase_link = \"a\"\ntip_link = \"b\"\n",
    );
    assert_eq!(e.place, "robots[0].urdf");
    let e = err("[[events]]\nkind = \"move_object\"\n");
    assert_eq!(e.place, "events[0]");
    let e = err("[scene]\nallow = [[\"panda\", \"object:cup\"]]\n");
    assert_eq!(e.place, "scene.allow[0]");
    let e = err("[planner]\nname = \"RRTConnect\"\ntime_limit = -1.0\n");
    assert_eq!(e.place, "planner");
}

#[test]
fn robot_errors_surface_at_build_time() {
    let bad_start = PANDA.replace("-2.356", "-3.5");
    let e = parse(&bad_start).unwrap().build_scene().unwrap_err();
    assert_eq!(e.place, "robots[0].start");
    assert!(e.message.contains("outside its limits"), "{e}");
    let bad_link = PANDA.replace("panda_hand_tcp", "panda_nope");
    let e = parse(&bad_link).unwrap().build_scene().unwrap_err();
    assert_eq!(e.place, "robots[0]");
    assert!(e.message.contains("panda_nope"), "{e}");
    let short = format!("{PANDA}[[queries]]\nrobot = \"panda\"\nstart = [0.0]\ngoal = [1.0]\n");
    let e = parse(&short).unwrap().build_scene().unwrap_err();
    assert_eq!(e.place, "queries[0].start");
}

/// Every shipped scenario with what it holds, counted by hand from its TOML: robots,
/// obstacles, objects, tasks, queries.
const SHIPPED: [(&str, [usize; 5]); 11] = [
    ("movo_tables", [2, 4, 1, 1, 2]),
    ("panda_cage", [1, 14, 0, 0, 1]),
    ("panda_cell4", [4, 1, 0, 0, 0]),
    ("panda_shelves", [1, 3, 0, 0, 1]),
    ("panda_shelves_cell", [4, 39, 0, 0, 4]),
    ("panda_table", [1, 7, 1, 1, 6]),
    ("planar_parallel4", [4, 0, 2, 2, 0]),
    ("planar_regions3", [3, 0, 1, 1, 0]),
    ("planar_ssg6", [6, 0, 1, 1, 0]),
    ("planar_two_arms", [2, 1, 1, 1, 0]),
    ("relay_line_hetero", [4, 5, 1, 1, 0]),
];

#[test]
fn shipped_scenarios_load_and_build() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        // `joint_boxes.toml` is a `relay joints` problem, not a scenario.
        if path.extension().is_some_and(|e| e == "toml") && text.contains("[[robots]]") {
            let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let scene = s.build_scene().unwrap_or_else(|e| panic!("{e}"));
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            let Some((_, counts)) = SHIPPED.iter().find(|(name, _)| *name == stem) else {
                panic!("{stem}: a shipped scenario missing from SHIPPED");
            };
            let got = [
                s.robots.len(),
                s.obstacles.len(),
                s.objects.len(),
                s.tasks.len(),
                s.queries.len(),
            ];
            assert_eq!(
                &got, counts,
                "{stem}: robots, obstacles, objects, tasks, queries"
            );
            assert_eq!(scene.world().robot_ids().len(), counts[0], "{stem}");
            assert_eq!(scene.world().obstacle_count(), counts[1], "{stem}");
            assert_eq!(scene.world().object_ids().len(), counts[2], "{stem}");
            seen.push(stem);
        }
    }
    seen.sort();
    let expected: Vec<&str> = SHIPPED.iter().map(|(name, _)| *name).collect();
    assert_eq!(seen, expected, "the scenarios in {}", dir.display());
}
