//! `relay ssg` with reachability maps named by the scenario (`robots[i].reach_map`): the edges
//! and reach sets follow the maps (brute force over the maps' voxels, and KDL's IK at the
//! handover points and task positions as the independent oracle), the sphere stays the
//! default, and bad map files are exit 2 naming the file and the key.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use kinematics::{Chain, IkStrategy, ReachabilityMap, ReachabilityOptions, RobustIkOptions};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use serde_json::Value;

mod common;
use common::{relay, repo, stderr, stdout};

/// A directory of this test process.
fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("relay-reach-map-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn panda() -> Chain {
    Chain::from_urdf_file(
        repo("assets/robots/panda.urdf"),
        "panda_link0",
        "panda_hand_tcp",
    )
    .unwrap()
}

/// A coarse Panda map, built once per test binary and saved in `dir()`.
fn panda_map() -> (PathBuf, ReachabilityMap) {
    static MAP: std::sync::OnceLock<(PathBuf, ReachabilityMap)> = std::sync::OnceLock::new();
    MAP.get_or_init(|| {
        let options = ReachabilityOptions {
            voxel_size: 0.15,
            directions: 4,
            rolls: 1,
            reach_samples: 300,
            rng_seed: 2,
            ..ReachabilityOptions::default()
        };
        let map = ReachabilityMap::build(&panda(), &options).unwrap();
        let path = dir().join("panda.map");
        map.save(&path).unwrap();
        (path, map)
    })
    .clone()
}

/// Base x positions of the three Pandas (all facing +x, on the floor): `a` and `b` 1.0 m apart,
/// `c` 1.75 m beyond `b`, where the reach spheres still overlap but the maps (the real reach)
/// may not; `d` far away.
const BASES: [(&str, f64); 4] = [("a", 0.0), ("b", 1.0), ("c", 2.75), ("d", 6.0)];

/// The scenario: the Pandas of [`BASES`], each with `extra` lines (e.g. its map), one object
/// between `a` and `b` and its goal beside `b`.
fn scenario(name: &str, extra: &dyn Fn(usize) -> String) -> PathBuf {
    let urdf = repo("assets/robots/panda.urdf");
    let mut text = format!("name = \"{name}\"\n");
    for (i, (id, x)) in BASES.iter().enumerate() {
        text += &format!(
            "[[robots]]\nid = \"{id}\"\nurdf = \"{}\"\nbase_link = \"panda_link0\"\n\
             tip_link = \"panda_hand_tcp\"\nbase = {{ xyz = [{x}, 0.0, 0.0] }}\n{}\n",
            urdf.display(),
            extra(i)
        );
    }
    text += "[[objects]]\nid = \"box\"\nshape = \"box\"\nsize = [0.04, 0.04, 0.04]\n\
             xyz = [0.5, 0.1, 0.3]\n\n[[tasks]]\nobject = \"box\"\n\
             goal = { xyz = [1.6, 0.0, 0.4] }\n\n\
             [[objects]]\nid = \"tight\"\nshape = \"box\"\nsize = [0.04, 0.04, 0.04]\n\
             xyz = [2.75, 0.0, 0.36]\n\n[[tasks]]\nobject = \"tight\"\n\
             goal = { xyz = [2.75, 0.0, 0.36] }\n";
    let path = dir().join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn ssg_json(path: &Path) -> Value {
    let o = relay(&["ssg", path.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    v["data"].clone()
}

fn edges(d: &Value) -> BTreeSet<(String, String)> {
    d["edges"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let (a, b) = (e["from"].as_str().unwrap(), e["to"].as_str().unwrap());
            (a.min(b).to_owned(), a.max(b).to_owned())
        })
        .collect()
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_owned())
        .collect()
}

fn base(i: usize) -> Isometry3<f64> {
    Isometry3::translation(BASES[i].1, 0.0, 0.0)
}

/// Brute force over the maps: arms `i` and `j` share reachable voxels when a reachable voxel
/// centre of one, in the world, lies in a reachable voxel of the other.
fn share(map: &ReachabilityMap, i: usize, j: usize) -> bool {
    let one_way = |from: usize, to: usize| {
        map.voxels().iter().enumerate().any(|(k, v)| {
            v.reachable_orientations > 0 && {
                let w = base(from) * map.centre_of(k);
                map.score(&base(to).inverse_transform_point(&w)) > 0.0
            }
        })
    };
    one_way(i, j) || one_way(j, i)
}

/// KDL's position-only LMA with restarts (the oracle): whether the arm at base `i` puts its
/// tip at world point `p`.
fn ik_reaches(chain: &Chain, i: usize, p: &Point3<f64>) -> bool {
    let options = RobustIkOptions {
        timeout: None,
        max_attempts: 64,
        position_only: true,
        strategy: IkStrategy::Kdl,
        rng_seed: 5,
        ..RobustIkOptions::default()
    };
    let local = base(i).inverse_transform_point(p);
    let target =
        Isometry3::from_parts(Translation3::from(local.coords), UnitQuaternion::identity());
    let seed = vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    chain.ik_robust(&target, &seed, &options).is_ok()
}

fn index(id: &str) -> usize {
    BASES.iter().position(|(b, _)| *b == id).unwrap()
}

#[test]
fn edges_and_reach_sets_follow_the_maps_and_ik_confirms_them() {
    let (path, map) = panda_map();
    let with_maps = scenario("with_maps", &|_| {
        format!("reach_map = \"{}\"", path.display())
    });
    let spheres = scenario("spheres", &|_| String::new());
    let d = ssg_json(&with_maps);
    let s = ssg_json(&spheres);

    // Edges: exactly the pairs whose maps share reachable voxels.
    let mut expected = BTreeSet::new();
    for (i, (a, _)) in BASES.iter().enumerate() {
        for (j, (b, _)) in BASES.iter().enumerate().skip(i + 1) {
            if share(&map, i, j) {
                expected.insert(((*a).to_owned(), (*b).to_owned()));
            }
        }
    }
    assert_eq!(edges(&d), expected);
    assert!(expected.contains(&("a".to_owned(), "b".to_owned())));
    // The maps decide: b and c's spheres overlap, their maps do not.
    let sphere_edges = edges(&s);
    assert!(
        sphere_edges.contains(&("b".to_owned(), "c".to_owned())),
        "{sphere_edges:?}"
    );
    assert!(
        !expected.contains(&("b".to_owned(), "c".to_owned())),
        "{expected:?}"
    );

    // IK at every edge's handover point: a reachable voxel centre of one arm (its IK reaches
    // the point) inside a reachable voxel of the other (its IK reaches that voxel's centre,
    // within half a voxel diagonal of the point).
    let chain = panda();
    let half_diagonal = map.voxel_size() * 3f64.sqrt() / 2.0;
    for e in d["edges"].as_array().unwrap() {
        let p: Vec<f64> = serde_json::from_value(e["lens"]["handover_point"].clone()).unwrap();
        let p = Point3::new(p[0], p[1], p[2]);
        let arms = [
            index(e["from"].as_str().unwrap()),
            index(e["to"].as_str().unwrap()),
        ];
        let exact = arms.iter().filter(|&&i| ik_reaches(&chain, i, &p)).count();
        assert!(
            exact >= 1,
            "{e}: neither arm's IK reaches the handover point"
        );
        for &i in &arms {
            let local = base(i).inverse_transform_point(&p);
            let k = map.index_of(&local).expect("inside the grid");
            let centre = base(i) * map.centre_of(k);
            assert!((centre - p).norm() <= half_diagonal + 1e-9);
            assert!(
                ik_reaches(&chain, i, &centre),
                "{e}: arm {i} misses {centre}"
            );
        }
    }

    // Reach sets: the arms whose map scores the point above 0; IK confirms them (the second
    // task's object sits next to c's shoulder).
    let chain_points = [
        (
            "box",
            Point3::new(0.5, 0.1, 0.3),
            Point3::new(1.6, 0.0, 0.4),
        ),
        (
            "tight",
            Point3::new(2.75, 0.0, 0.36),
            Point3::new(2.75, 0.0, 0.36),
        ),
    ];
    let mut checked = 0;
    for (n, (object, start, goal)) in chain_points.iter().enumerate() {
        let t = &d["tasks"][n];
        assert_eq!(t["object"], *object);
        for (key, p) in [("reach_start", start), ("reach_goal", goal)] {
            let expected: Vec<String> = (0..BASES.len())
                .filter(|&i| map.score(&base(i).inverse_transform_point(p)) > 0.0)
                .map(|i| BASES[i].0.to_owned())
                .collect();
            assert_eq!(strings(&t[key]), expected, "{object} {key}");
            for id in &expected {
                let i = index(id);
                let k = map.index_of(&base(i).inverse_transform_point(p)).unwrap();
                let centre = base(i) * map.centre_of(k);
                assert!(ik_reaches(&chain, i, &centre), "{object} {key} {id}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 3, "{checked}");
    assert_eq!(strings(&d["tasks"][0]["reach_start"]), ["a", "b"]);
    assert_eq!(strings(&d["tasks"][0]["reach_goal"]), ["b"]);
    assert_eq!(strings(&s["tasks"][1]["reach_start"]), ["c"]);
}

#[test]
fn bad_map_files_are_exit_2_naming_the_file_and_the_key() {
    let (path, _) = panda_map();
    let bytes = std::fs::read(&path).unwrap();
    let cases: Vec<(&str, String, Vec<&str>)> = {
        let truncated = dir().join("truncated.map");
        std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
        let garbage = dir().join("garbage.map");
        std::fs::write(&garbage, b"not a map at all").unwrap();
        // A map of another chain: the kinematics test robot's spatial arm.
        let other = dir().join("other.map");
        let spatial = Chain::from_urdf_file(
            repo("kinematics/tests/fixtures/test_robot.urdf"),
            "base_link",
            "s_tip",
        )
        .unwrap();
        let options = ReachabilityOptions {
            voxel_size: 0.5,
            directions: 2,
            rolls: 1,
            reach_samples: 100,
            ..ReachabilityOptions::default()
        };
        ReachabilityMap::build(&spatial, &options)
            .unwrap()
            .save(&other)
            .unwrap();
        vec![
            (
                "missing",
                "reach_map = \"nowhere.map\"".into(),
                vec!["nowhere.map", "no such file"],
            ),
            (
                "truncated",
                format!("reach_map = \"{}\"", truncated.display()),
                vec!["truncated.map", "truncated"],
            ),
            (
                "garbage",
                format!("reach_map = \"{}\"", garbage.display()),
                vec!["garbage.map", "magic"],
            ),
            (
                "other_robot",
                format!("reach_map = \"{}\"", other.display()),
                vec!["other.map", "not of this chain"],
            ),
            (
                "tool_offset",
                format!(
                    "reach_map = \"{}\"\ntool = {{ xyz = [0.0, 0.0, 0.1] }}",
                    path.display()
                ),
                vec!["panda.map", "tool"],
            ),
        ]
    };
    for (name, line, words) in cases {
        // Only the second robot has the bad map.
        let p = scenario(name, &|i| if i == 1 { line.clone() } else { String::new() });
        let o = relay(&["ssg", p.to_str().unwrap(), "--json"]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(stdout(&o).is_empty(), "{name}");
        assert!(e.contains(&format!("{name}.toml")), "{name}: {e}");
        assert!(e.contains("robots[1].reach_map"), "{name}: {e}");
        for w in words {
            assert!(e.contains(w), "{name}: '{w}' not in {e}");
        }
        assert!(!e.contains("panicked"), "{name}: {e}");
    }
}

#[test]
fn relay_reach_build_writes_a_map_the_scenario_can_name() {
    let plain = scenario("to_map", &|_| String::new());
    let out = dir().join("built.map");
    let o = relay(&[
        "reach",
        "build",
        plain.to_str().unwrap(),
        "--robot",
        "b",
        "-o",
        out.to_str().unwrap(),
        "--voxel",
        "0.3",
        "--directions",
        "2",
        "--rolls",
        "1",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    let map = ReachabilityMap::load(&out).unwrap();
    map.check_chain(&panda()).unwrap();
    assert_eq!(v["reachable_voxels"], map.reachable_voxel_count());
    assert!(map.reachable_voxel_count() > 0);
    assert_eq!(map.orientation_count(), 2);
    // The same seed, the same map: built again by the library, byte for byte.
    let again = ReachabilityMap::build(
        &panda(),
        &ReachabilityOptions {
            voxel_size: 0.3,
            directions: 2,
            rolls: 1,
            ..ReachabilityOptions::default()
        },
    )
    .unwrap();
    assert!(again == map);
    // Named by a relative path, it is used.
    let named = scenario("named", &|i| {
        if i == 0 {
            "reach_map = \"built.map\"".into()
        } else {
            String::new()
        }
    });
    let d = ssg_json(&named);
    assert_eq!(d["arms"].as_array().unwrap().len(), BASES.len());
    // An unknown robot: exit 2, nothing written.
    let none = dir().join("none.map");
    let o = relay(&[
        "reach",
        "build",
        plain.to_str().unwrap(),
        "--robot",
        "zz",
        "-o",
        none.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--robot") && stderr(&o).contains("zz"),
        "{}",
        stderr(&o)
    );
    assert!(!none.exists());
}
