//! `relay ssg` end to end: the graph's edges, reach sets and routes against brute force over
//! the JSON's own reach spheres and against layouts computed by hand, the DOT and SVG outputs
//! counted element by element, steps of a mobile base, bad input, and a snapshot.

use std::collections::BTreeSet;

use serde_json::Value;

mod common;
use common::{relay, stderr, stdout, temp_file};

const SIX: &str = "tests/data/ssg6.toml";
const MOBILE: &str = "tests/data/ssg_mobile.toml";
const PLANAR: &str = "scenarios/planar_two_arms.toml";

/// `relay ssg ARGS --json`: exit 0, one line, type `ssg`; its data.
fn ssg_json(args: &[&str]) -> Value {
    let mut all = vec!["ssg"];
    all.extend_from_slice(args);
    all.push("--json");
    let o = relay(&all);
    assert_eq!(o.status.code(), Some(0), "{all:?}: {}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(out.lines().count(), 1, "one line: {out}");
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["type"], "ssg");
    v["data"].clone()
}

fn v3(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("three numbers");
    assert_eq!(a.len(), 3);
    [0, 1, 2].map(|i| a[i].as_f64().unwrap())
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_owned())
        .collect()
}

/// The arms as (id, reach centre, reach radius), in the JSON's order.
fn spheres(d: &Value) -> Vec<(String, [f64; 3], f64)> {
    d["arms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| {
            (
                a["id"].as_str().unwrap().to_owned(),
                v3(&a["reach"]["centre"]),
                a["reach"]["radius"].as_f64().unwrap(),
            )
        })
        .collect()
}

/// Def. 4.2.1 by brute force over every pair of the JSON's reach spheres.
fn brute_edges(d: &Value) -> BTreeSet<(String, String)> {
    let s = spheres(d);
    let mut e = BTreeSet::new();
    for i in 0..s.len() {
        for j in i + 1..s.len() {
            if dist(s[i].1, s[j].1) < s[i].2 + s[j].2 {
                e.insert((s[i].0.clone(), s[j].0.clone()));
            }
        }
    }
    e
}

fn json_edges(d: &Value) -> BTreeSet<(String, String)> {
    d["edges"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["from"].as_str().unwrap().to_owned(),
                e["to"].as_str().unwrap().to_owned(),
            )
        })
        .collect()
}

/// The robots whose reach sphere (from the JSON) holds `p`, in the JSON's order.
fn brute_reaching(d: &Value, p: [f64; 3]) -> Vec<String> {
    spheres(d)
        .into_iter()
        .filter(|(_, c, r)| dist(*c, p) < *r)
        .map(|(id, ..)| id)
        .collect()
}

fn pairs(v: &[(&str, &str)]) -> BTreeSet<(String, String)> {
    v.iter()
        .map(|(a, b)| ((*a).to_owned(), (*b).to_owned()))
        .collect()
}

fn task<'a>(d: &'a Value, object: &str) -> &'a Value {
    d["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["object"] == object)
        .unwrap_or_else(|| panic!("no task for {object}"))
}

#[test]
fn six_planar_arms_edges_reach_sets_and_route_1_6_5_match_brute_force() {
    let d = ssg_json(&[SIX]);
    assert_eq!(d["scenario"], "ssg6");
    assert_eq!(d["step"], 0);
    let s = spheres(&d);
    let ids: Vec<&str> = s.iter().map(|a| a.0.as_str()).collect();
    assert_eq!(ids, ["r1", "r2", "r3", "r4", "r5", "r6"]);
    // A planar 1-link arm of 0.3 m reaches exactly 0.3 m around its base.
    let bases = [
        [0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0],
        [0.5, 0.7, 0.0],
        [1.0, 0.5, 0.0],
        [1.0, 0.0, 0.0],
        [0.5, -0.1, 0.0],
    ];
    for ((id, c, r), b) in s.iter().zip(bases) {
        assert!((r - 0.3).abs() < 0.3 * 0.02, "{id}: reach radius {r}");
        assert!(dist(*c, b) < 0.006, "{id}: reach centre {c:?}, base {b:?}");
    }
    for (a, b) in d["arms"].as_array().unwrap().iter().zip(bases) {
        assert_eq!(v3(&a["base"]["xyz"]), b);
    }
    // Def. 4.2.1 over the JSON's own spheres, and the 6-cycle worked out by hand in the file.
    let edges = json_edges(&d);
    assert_eq!(edges, brute_edges(&d));
    assert_eq!(
        edges,
        pairs(&[
            ("r1", "r2"),
            ("r1", "r6"),
            ("r2", "r3"),
            ("r3", "r4"),
            ("r4", "r5"),
            ("r5", "r6"),
        ])
    );
    // Each handover point lies in both spheres; the lens normal points from `from` to `to`.
    for e in d["edges"].as_array().unwrap() {
        let find = |id: &Value| s.iter().find(|a| a.0 == id.as_str().unwrap()).unwrap();
        let (a, b) = (find(&e["from"]), find(&e["to"]));
        let h = v3(&e["lens"]["handover_point"]);
        assert!(dist(h, a.1) < a.2 && dist(h, b.1) < b.2, "{e}");
        assert_eq!(e["lens"]["kind"], "lens");
        let n = v3(&e["lens"]["normal"]);
        let ab = [b.1[0] - a.1[0], b.1[1] - a.1[1], b.1[2] - a.1[2]];
        let cos = (n[0] * ab[0] + n[1] * ab[1] + n[2] * ab[2]) / dist(a.1, b.1);
        assert!((cos - 1.0).abs() < 1e-9, "{e}");
        // Equal spheres: the circle is halfway, of radius sqrt(r^2 - (d/2)^2).
        let dd = dist(a.1, b.1);
        let r = e["lens"]["radius"].as_f64().unwrap();
        assert!((r - (a.2 * a.2 - dd * dd / 4.0).sqrt()).abs() < 1e-9, "{e}");
    }
    // Reach sets by brute force from the JSON's spheres, and by hand.
    // (object, start, goal, robots reaching the start, robots reaching the goal)
    type Hand = (
        &'static str,
        [f64; 3],
        [f64; 3],
        &'static [&'static str],
        &'static [&'static str],
    );
    let hand: [Hand; 3] = [
        ("o1", [-0.2, 0.0, 0.0], [1.2, 0.0, 0.0], &["r1"], &["r5"]),
        ("o2", [0.0, 0.75, 0.0], [1.0, 0.75, 0.0], &["r2"], &["r4"]),
        ("o3", [0.0, 0.1, 0.0], [3.0, 3.0, 0.0], &["r1"], &[]),
    ];
    for (object, start, goal, at_start, at_goal) in hand {
        let t = task(&d, object);
        assert_eq!(v3(&t["start"]["xyz"]), start, "{object}");
        assert_eq!(v3(&t["goal"]["xyz"]), goal, "{object}");
        assert_eq!(strings(&t["reach_start"]), brute_reaching(&d, start));
        assert_eq!(strings(&t["reach_goal"]), brute_reaching(&d, goal));
        assert_eq!(strings(&t["reach_start"]), at_start, "{object}");
        assert_eq!(strings(&t["reach_goal"]), at_goal, "{object}");
    }
    // Fewest handovers: r1 reaches o1's start alone and r5 its goal alone; around the cycle
    // that is r1-r6-r5 (2 handovers) against r1-r2-r3-r4-r5 (4). o2: r2-r3-r4 (2) against
    // r2-r1-r6-r5-r4 (4).
    assert_eq!(strings(&task(&d, "o1")["route"]), ["r1", "r6", "r5"]);
    assert_eq!(strings(&task(&d, "o2")["route"]), ["r2", "r3", "r4"]);
    for object in ["o1", "o2"] {
        let t = task(&d, object);
        assert!(t["route_error"].is_null());
        let route = strings(&t["route"]);
        for w in route.windows(2) {
            let e = (
                w[0].clone().min(w[1].clone()),
                w[0].clone().max(w[1].clone()),
            );
            assert!(edges.contains(&e), "{object}: {w:?} is not an edge");
        }
    }
    let o3 = task(&d, "o3");
    assert!(o3["route"].is_null());
    let why = o3["route_error"].as_str().unwrap();
    assert!(why.contains("no robot reaches the goal"), "{why}");
    // Obstacles whose centre is in a workspace (centres from the TOML).
    let obstacles = [("post", [0.55, 0.75, 0.0]), ("plate", [0.5, -0.05, -0.1])];
    for (a, (id, c, r)) in d["arms"].as_array().unwrap().iter().zip(&s) {
        let expected: Vec<&str> = obstacles
            .iter()
            .filter(|(_, p)| dist(*p, *c) < *r)
            .map(|(o, _)| *o)
            .collect();
        assert_eq!(strings(&a["obstacles"]), expected, "{id}");
    }
    assert_eq!(d["arms"][2]["obstacles"], serde_json::json!(["post"]));
    assert_eq!(d["arms"][5]["obstacles"], serde_json::json!(["plate"]));
    assert_eq!(
        d["components"],
        serde_json::json!([["r1", "r2", "r3", "r4", "r5", "r6"]])
    );
}

#[test]
fn the_summary_is_advisory_and_exits_0_even_without_a_route() {
    let o = relay(&["ssg", SIX]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("r1 -> r6 -> r5 (2 handovers)"), "{out}");
    assert!(out.contains("no route: no robot reaches the goal"), "{out}");
    assert!(out.contains("r1 -- r6: lens circle centre"), "{out}");
    assert!(out.contains("r3: base (0.500, 0.700, 0.000)"), "{out}");
    assert!(out.contains("obstacles in workspace: post"), "{out}");
    assert!(out.contains("[r1, r2, r3, r4, r5, r6]"), "{out}");
}

#[test]
fn a_planar_three_link_arm_reaches_0_75() {
    let d = ssg_json(&[PLANAR]);
    let s = spheres(&d);
    assert_eq!(s.len(), 2);
    // Links 0.3 + 0.3 + 0.15 = 0.75 m around the thesis's bases (0.68, -0.65) and
    // (0.78, 0.65).
    for ((id, c, r), b) in s.iter().zip([[0.68, -0.65, 0.0], [0.78, 0.65, 0.0]]) {
        assert!((r - 0.75).abs() < 0.75 * 0.02, "{id}: reach radius {r}");
        assert!(dist(*c, b) < 0.015, "{id}: reach centre {c:?}");
    }
    assert_eq!(json_edges(&d), brute_edges(&d));
    assert_eq!(json_edges(&d), pairs(&[("left", "right")]));
}

/// The statements of a DOT graph body: (node ids, edges), by a small reader of the subset of
/// DOT that `relay ssg --dot` writes (quoted ids, `--` edges, `[...]` attributes, `;` ends).
fn parse_dot(text: &str) -> (Vec<String>, Vec<(String, String)>) {
    let text = text.trim();
    assert!(
        text.starts_with("graph ") || text.starts_with("graph{"),
        "{text}"
    );
    let open = text.find('{').expect("a body");
    assert!(text.ends_with('}'), "{text}");
    let body = &text[open + 1..text.len() - 1];
    let (mut nodes, mut edges) = (Vec::new(), Vec::new());
    for stmt in body.split(";\n").map(str::trim).filter(|s| !s.is_empty()) {
        let stmt = stmt.trim_end_matches(';');
        // Drop the attribute list (labels may hold `--`-free text only inside quotes).
        let head = match stmt.find('[') {
            Some(i) => {
                assert!(stmt.ends_with(']'), "unclosed attributes: {stmt}");
                &stmt[..i]
            }
            None => stmt,
        };
        let ids: Vec<String> = head
            .split("--")
            .map(|id| {
                let id = id.trim();
                assert!(
                    id.len() >= 2 && id.starts_with('"') && id.ends_with('"'),
                    "bad id {id:?} in {stmt}"
                );
                id[1..id.len() - 1].to_owned()
            })
            .collect();
        match ids.as_slice() {
            [n] => nodes.push(n.clone()),
            [a, b] => edges.push((a.clone(), b.clone())),
            _ => panic!("unexpected statement {stmt}"),
        }
    }
    (nodes, edges)
}

#[test]
fn dot_output_is_a_graph_with_a_node_per_robot_and_an_edge_per_overlap() {
    let o = relay(&["ssg", SIX, "--dot"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (nodes, edges) = parse_dot(&stdout(&o));
    assert_eq!(nodes, ["r1", "r2", "r3", "r4", "r5", "r6"]);
    assert_eq!(edges.len(), 6);
    let set: BTreeSet<(String, String)> = edges.into_iter().collect();
    assert_eq!(set, brute_edges(&ssg_json(&[SIX])));
    // Edges name declared nodes only.
    for (a, b) in &set {
        assert!(nodes.contains(a) && nodes.contains(b));
    }
}

/// The values of attribute `name` of every element `<tag class="class" ...>` in `svg`.
fn attrs(svg: &str, tag: &str, class: &str, name: &str) -> Vec<f64> {
    let start = format!("<{tag} class=\"{class}\"");
    svg.match_indices(&start)
        .map(|(i, _)| {
            let el = &svg[i..i + svg[i..].find('>').unwrap()];
            let key = format!(" {name}=\"");
            let k = el.find(&key).unwrap_or_else(|| panic!("{name} in {el}")) + key.len();
            el[k..k + el[k..].find('"').unwrap()].parse().unwrap()
        })
        .collect()
}

/// Checks that `svg` is a well-nested tree of tags under one `<svg>` root and that text holds no
/// raw `<` or unescaped `&`.
fn assert_well_formed(svg: &str) {
    let mut stack: Vec<&str> = Vec::new();
    let mut rest = svg;
    let mut roots = 0;
    while let Some(i) = rest.find('<') {
        let text = &rest[..i];
        for (k, _) in text.match_indices('&') {
            let entity = &text[k..];
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                    .iter()
                    .any(|e| entity.starts_with(e)),
                "raw & in {text:?}"
            );
        }
        let j = rest[i..].find('>').expect("a closed tag") + i;
        let tag = &rest[i + 1..j];
        assert!(!tag.contains('<'), "< inside a tag: {tag}");
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop(), Some(name.trim()), "mismatched </{name}>");
        } else if !tag.ends_with('/') {
            let name = tag.split_whitespace().next().unwrap();
            if stack.is_empty() {
                roots += 1;
            }
            stack.push(name);
        }
        rest = &rest[j + 1..];
    }
    assert!(stack.is_empty(), "unclosed {stack:?}");
    assert_eq!(roots, 1);
}

#[test]
fn svg_draws_a_circle_per_workspace_a_line_per_edge_and_every_task() {
    let d = ssg_json(&[SIX]);
    let path = temp_file("ssg6.svg", "old");
    let o = relay(&["ssg", SIX, "--svg", path.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // --svg writes the file; --json still prints its line, the same as without --svg.
    let line: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert_eq!(line["data"], d);
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(
        svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""),
        "{svg}"
    );
    assert!(svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<svg").count(), 1);
    assert_well_formed(&svg);
    let count = |s: &str| svg.matches(s).count();
    assert_eq!(count("<circle class=\"workspace\""), 6);
    assert_eq!(count("<line class=\"edge\""), 6);
    assert_eq!(count("<line "), 6, "only edges are lines");
    assert_eq!(count("<circle class=\"base\""), 6);
    assert_eq!(count("<text class=\"base-label\""), 6);
    assert_eq!(count("<circle class=\"start\""), 3);
    assert_eq!(count("<circle class=\"goal\""), 3);
    // The post is a circle, the plate (turned 0.5 rad about z) a rectangle.
    assert_eq!(count("<circle class=\"obstacle\""), 1);
    assert_eq!(count("<polygon class=\"obstacle\""), 1);
    // Two routes of two handovers: three legs and two meet points each.
    assert_eq!(count("<polyline class=\"route\""), 6);
    assert_eq!(count("<polygon class=\"meet\""), 4);
    // Workspace circles are the reach spheres seen from above, y up (SVG y = -world y).
    let (cx, cy, r) = (
        attrs(&svg, "circle", "workspace", "cx"),
        attrs(&svg, "circle", "workspace", "cy"),
        attrs(&svg, "circle", "workspace", "r"),
    );
    for (i, (_, c, radius)) in spheres(&d).into_iter().enumerate() {
        assert!((cx[i] - c[0]).abs() < 2e-6, "{i}: cx");
        assert!((cy[i] + c[1]).abs() < 2e-6, "{i}: cy");
        assert!((r[i] - radius).abs() < 2e-6, "{i}: r");
    }
    // Edge lines join the bases of the JSON's edges.
    let x1 = attrs(&svg, "line", "edge", "x1");
    let y1 = attrs(&svg, "line", "edge", "y1");
    let x2 = attrs(&svg, "line", "edge", "x2");
    let y2 = attrs(&svg, "line", "edge", "y2");
    let base = |id: &str| {
        let a = d["arms"]
            .as_array()
            .unwrap()
            .iter()
            .find(|a| a["id"] == id)
            .unwrap();
        v3(&a["base"]["xyz"])
    };
    for (i, (a, b)) in json_edges(&d).iter().enumerate() {
        let (pa, pb) = (base(a), base(b));
        assert!(
            (x1[i] - pa[0]).abs() < 1e-6 && (y1[i] + pa[1]).abs() < 1e-6,
            "{a}"
        );
        assert!(
            (x2[i] - pb[0]).abs() < 1e-6 && (y2[i] + pb[1]).abs() < 1e-6,
            "{b}"
        );
    }
    // Every drawn circle lies inside the viewBox.
    let vb = svg.split("viewBox=\"").nth(1).unwrap();
    let vb: Vec<f64> = vb[..vb.find('"').unwrap()]
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    for (x, y) in cx.iter().zip(&cy) {
        assert!(*x > vb[0] && *x < vb[0] + vb[2] && *y > vb[1] && *y < vb[1] + vb[3]);
    }
}

#[test]
fn an_unwritable_svg_path_leaves_nothing_behind_and_exits_2() {
    let dir = std::env::temp_dir().join(format!("relay-ssg-unwritable-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // A missing directory: nothing can be created.
    let missing = dir.join("no/such/dir/out.svg");
    let o = relay(&["ssg", SIX, "--svg", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stdout(&o));
    assert!(stderr(&o).contains("out.svg"), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert!(stdout(&o).is_empty(), "no summary after a failed write");
    assert!(!dir.join("no").exists());
    // A directory in the way: the temporary file is created, the rename fails, and the
    // temporary file is removed again.
    let blocker = dir.join("blocker.svg");
    std::fs::create_dir_all(blocker.join("inside")).unwrap();
    let o = relay(&["ssg", SIX, "--svg", blocker.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(2), "{}", stdout(&o));
    assert!(stdout(&o).is_empty());
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["blocker.svg"], "nothing else left behind");
    assert!(blocker.join("inside").is_dir());
}

#[test]
fn a_step_of_a_scenario_without_mobile_bases_is_step_0() {
    let zero = ssg_json(&["scenarios/movo_tables.toml"]);
    let mut three = ssg_json(&["scenarios/movo_tables.toml", "--step", "3"]);
    assert_eq!(three["step"], 3);
    three["step"] = 0.into();
    assert_eq!(zero, three);
    assert_eq!(
        zero,
        ssg_json(&["scenarios/movo_tables.toml", "--step", "0"])
    );
}

#[test]
fn a_mobile_base_changes_the_edges_between_steps_as_brute_force_says() {
    // From the file: m at (0.5, 1.0) at step 0, (0.5, 0) from step 1, (1.4, 0) from step 3;
    // a at (0, 0), b at (1, 0); reach 0.3 each, so an edge needs bases < 0.6 m apart.
    // (step, m's base, the edges)
    type Case = (usize, [f64; 2], &'static [(&'static str, &'static str)]);
    let cases: [Case; 6] = [
        (0, [0.5, 1.0], &[]),
        (1, [0.5, 0.0], &[("a", "m"), ("b", "m")]),
        (2, [0.5, 0.0], &[("a", "m"), ("b", "m")]),
        (3, [1.4, 0.0], &[("b", "m")]),
        // After the last move the base stays where it is: a later step is the last one.
        (4, [1.4, 0.0], &[("b", "m")]),
        (40, [1.4, 0.0], &[("b", "m")]),
    ];
    let mut seen = BTreeSet::new();
    for (k, m, expected) in cases {
        let d = ssg_json(&[MOBILE, "--step", &k.to_string()]);
        assert_eq!(d["step"], k);
        let mb = v3(&d["arms"][2]["base"]["xyz"]);
        assert!(
            (mb[0] - m[0]).abs() < 1e-12 && (mb[1] - m[1]).abs() < 1e-12,
            "{k}: {mb:?}"
        );
        let edges = json_edges(&d);
        assert_eq!(edges, brute_edges(&d), "step {k}");
        assert_eq!(edges, pairs(expected), "step {k}");
        seen.insert(edges.into_iter().collect::<Vec<_>>());
        let t = &d["tasks"][0];
        let start = v3(&t["start"]["xyz"]);
        let goal = v3(&t["goal"]["xyz"]);
        assert_eq!(strings(&t["reach_start"]), brute_reaching(&d, start));
        assert_eq!(strings(&t["reach_goal"]), brute_reaching(&d, goal));
        // Only while m stands between a and b is there a chain from a's side to b's.
        if k == 1 || k == 2 {
            assert_eq!(strings(&t["route"]), ["a", "m", "b"], "step {k}");
        } else {
            assert!(t["route"].is_null(), "step {k}");
            let why = t["route_error"].as_str().unwrap();
            assert!(
                why.contains("different components") && why.contains("[a]"),
                "{why}"
            );
        }
    }
    assert_eq!(seen.len(), 3, "three different graphs over the steps");
    let text = stdout(&relay(&["ssg", MOBILE, "--step", "9"]));
    assert!(text.contains("the last base move is at step 3"), "{text}");
}

#[test]
fn bad_input_is_exit_2_naming_the_file_and_the_key() {
    let p = temp_file(
        "bad_ssg.toml",
        "[[robots]]\nid = \"r\"\nurdf = \"nowhere.urdf\"\nbase_link = \"b\"\ntip_link = \"t\"\n",
    );
    let o = relay(&["ssg", p.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("bad_ssg.toml") && e.contains("robots[0].urdf"),
        "{e}"
    );
    assert!(stdout(&o).is_empty());
    let o = relay(&["ssg", "no/such/scenario.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no/such/scenario.toml"),
        "{}",
        stderr(&o)
    );
    // --json and --dot both want stdout.
    let o = relay(&["ssg", SIX, "--json", "--dot"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot be used with"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
}

/// Every float rounded to 1e-6 (and -0 made 0), so that the snapshot holds what matters.
fn rounded(v: &Value) -> Value {
    match v {
        Value::Number(n) if !(n.is_i64() || n.is_u64()) => {
            let x = (n.as_f64().unwrap() * 1e6).round() / 1e6;
            serde_json::json!(if x == 0.0 { 0.0 } else { x })
        }
        Value::Array(a) => Value::Array(a.iter().map(rounded).collect()),
        Value::Object(o) => Value::Object(o.iter().map(|(k, v)| (k.clone(), rounded(v))).collect()),
        other => other.clone(),
    }
}

#[test]
fn planar_two_arms_json_snapshot() {
    let o = relay(&["ssg", PLANAR, "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    insta::assert_json_snapshot!("planar_two_arms_ssg_json", rounded(&v));
}
