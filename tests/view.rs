//! `relay view` end to end: a plan of `movo_tables` made by `relay plan`, shown by `relay view`,
//! opened by a real headless Chromium (Debian's `chromium`, WebGL on SwiftShader). The page must
//! raise no error, hold every body of the scenario (counted here from the URDFs and the
//! scenario, not from the viewer's code), and its screenshots at t = 0 and t = makespan must
//! differ where an arm moved and nowhere else. The pose data in the page is checked against
//! KDL's forward kinematics. Screenshots are kept in `target/tmp/view/` as artefacts.
//!
//! Chromium is required, not optional: scripts/setup.sh installs it (CI runs it first), and
//! without it these tests fail saying so.
mod common;

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use common::*;
use kinematics::Kinematics;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use relay::scenario::Scenario;
use serde_json::Value;

const MOVO: &str = "scenarios/movo_tables.toml";
/// The screenshots' size (`relay view --png`'s default).
const SIZE: (usize, usize) = (1024, 640);

/// Where this test binary keeps its artefacts (`target/tmp/view`).
fn artefacts() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("view");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The plan of movo_tables, made once per test binary by `relay plan`.
fn movo_plan() -> &'static Path {
    static PLAN: OnceLock<PathBuf> = OnceLock::new();
    PLAN.get_or_init(|| {
        let out = artefacts().join("movo_tables.plan.json");
        let o = relay(&["plan", MOVO, "-o", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
        out
    })
}

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// `relay view SCENARIO PLAN -o PAGE [extra]`, which must succeed; the page's path.
fn view_page(name: &str, extra: &[&str]) -> PathBuf {
    let page = artefacts().join(name);
    let mut args = vec![
        "view",
        MOVO,
        movo_plan().to_str().unwrap(),
        "-o",
        page.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = relay(&args);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    page
}

/// Headless Chromium as `relay view --png` runs it ([`relay::view::chromium_command`]), which
/// must be installed.
fn chromium(profile: &str) -> Command {
    let program = std::env::var("RELAY_CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let ok = Command::new(&program)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok,
        "'{program} --version' failed: these tests need headless Chromium; install Debian's \
         chromium (scripts/setup.sh does) or set RELAY_CHROMIUM"
    );
    let mut cmd = relay::view::chromium_command(&artefacts().join(format!("profile-{profile}")));
    cmd.arg(format!("--window-size={},{}", SIZE.0, SIZE.1));
    cmd
}

/// What the page says after loading at time `t` (`--dump-dom`): the text of `#errors` and the
/// JSON of `#status`.
fn open(page: &Path, t: f64, profile: &str) -> (String, Option<Value>) {
    open_url(
        &format!("file://{}#t={t}&size={}x{}", page.display(), SIZE.0, SIZE.1),
        profile,
    )
}

/// [`open`] of any address of a page (without `#t=`, the page plays).
fn open_url(url: &str, profile: &str) -> (String, Option<Value>) {
    let o = chromium(profile)
        .arg("--dump-dom")
        .arg(url)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let dom = stdout(&o);
    let text_of = |id: &str| {
        let open = dom.find(&format!("id=\"{id}\""))?;
        let start = open + dom[open..].find('>')? + 1;
        let end = start + dom[start..].find("</pre>")?;
        Some(
            dom[start..end]
                .replace("&quot;", "\"")
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&amp;", "&"),
        )
    };
    let errors = text_of("errors").expect("the page has #errors");
    let status = text_of("status")
        .filter(|s| !s.is_empty())
        .map(|s| serde_json::from_str(&s).expect("#status is JSON"));
    (errors, status)
}

/// The links of a robot that carry collision shapes, from its URDF: the chain from the base
/// link to the tip, every link below the tip, and links fixed to any of these.
fn links_with_collision(urdf: &Path, base: &str, tip: &str) -> BTreeSet<String> {
    let robot = urdf_rs::read_file(urdf).unwrap();
    let parent: HashMap<&str, &urdf_rs::Joint> = robot
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), j))
        .collect();
    let mut set = BTreeSet::new();
    let mut link = tip;
    loop {
        set.insert(link.to_owned());
        if link == base {
            break;
        }
        link = &parent[link].parent.link;
    }
    // Below the tip: everything; elsewhere: what hangs on a fixed joint.
    let mut below = BTreeSet::from([tip.to_owned()]);
    loop {
        let before = set.len() + below.len();
        for j in &robot.joints {
            let fixed = matches!(j.joint_type, urdf_rs::JointType::Fixed);
            if below.contains(&j.parent.link) {
                below.insert(j.child.link.clone());
            }
            if set.contains(&j.parent.link) && fixed {
                set.insert(j.child.link.clone());
            }
        }
        if set.len() + below.len() == before {
            break;
        }
    }
    set.extend(below);
    set.retain(|l| {
        robot
            .links
            .iter()
            .any(|k| k.name == *l && !k.collision.is_empty())
    });
    set
}

#[test]
fn the_page_opens_in_chromium_without_errors_and_holds_every_body() {
    let page = view_page("movo_tables.html", &[]);
    let s = Scenario::load(repo(MOVO)).unwrap();
    let links: usize = s
        .robots
        .iter()
        .map(|r| links_with_collision(&r.urdf, &r.base_link, &r.tip_link).len())
        .sum();
    assert_eq!(
        links, 20,
        "each MOVO arm: the upper body, two mounts, 7 arm links"
    );
    let (errors, status) = open(&page, 0.0, "bodies");
    assert_eq!(errors, "", "the page raised errors");
    let status = status.expect("the page reported its status");
    assert_eq!(status["ready"], true);
    assert_eq!(
        status["bodies"],
        serde_json::json!({
            "link": links,
            "obstacle": s.obstacles.len(),
            "object": s.objects.len(),
        })
    );
    assert_eq!(status["frame"], 0);
    let arms: Vec<&str> = status["arms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["id"].as_str().unwrap())
        .collect();
    assert_eq!(arms, ["left", "right"]);
    // Opened plain, it plays: the clock runs, and nothing fails on the way.
    let (errors, status) = open_url(&format!("file://{}", page.display()), "playing");
    assert_eq!(errors, "", "the playing page raised errors");
    let t = status.expect("status")["t"].as_f64().unwrap();
    assert!(t > 0.0, "the clock did not run: t = {t}");
}

#[test]
fn a_broken_page_fails_the_error_check() {
    let page = view_page("movo_tables_for_breaking.html", &[]);
    let html = std::fs::read_to_string(&page).unwrap();
    // An exception thrown while the scene is built, and a script that does not parse.
    let anchor = "const counts = {";
    assert!(html.contains(anchor));
    for (name, broken) in [
        (
            "throws",
            html.replacen(anchor, "undefinedFunction(); const counts = {", 1),
        ),
        (
            "syntax",
            html.replacen(
                "<div id=\"view\">",
                "<script>let = ;</script><div id=\"view\">",
                1,
            ),
        ),
    ] {
        let path = artefacts().join(format!("broken_{name}.html"));
        std::fs::write(&path, broken).unwrap();
        let (errors, _) = open(&path, 0.0, &format!("broken-{name}"));
        assert!(
            errors.contains("error:"),
            "{name}: the check must catch it, got {errors:?}"
        );
    }
}

/// An RGB(A) screenshot decoded: width, height, channels and pixels.
struct Image {
    width: usize,
    height: usize,
    channels: usize,
    pixels: Vec<u8>,
}

fn decode(path: &Path) -> Image {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let channels = info.line_size / info.width as usize;
    Image {
        width: info.width as usize,
        height: info.height as usize,
        channels,
        pixels,
    }
}

impl Image {
    /// Whether pixel (x, y) differs from `other`'s by more than 48 over R + G + B.
    fn differs(&self, other: &Image, x: usize, y: usize) -> bool {
        let i = (y * self.width + x) * self.channels;
        let j = (y * other.width + x) * other.channels;
        (0..3)
            .map(|c| (self.pixels[i + c] as i32 - other.pixels[j + c] as i32).abs())
            .sum::<i32>()
            > 48
    }
}

/// A screen box `[x0, y0, x1, y1]` from the page's status.
fn screen_box(v: &Value) -> [i64; 4] {
    let b: Vec<i64> = serde_json::from_value(v.clone()).unwrap();
    [b[0], b[1], b[2], b[3]]
}

fn inside(b: &[i64; 4], x: usize, y: usize, margin: i64) -> bool {
    let (x, y) = (x as i64, y as i64);
    b[0] - margin <= x && x <= b[2] + margin && b[1] - margin <= y && y <= b[3] + margin
}

#[test]
fn screenshots_at_the_start_and_the_end_differ_where_an_arm_moved_only() {
    let plan = read_json(movo_plan());
    let makespan = plan["makespan"].as_f64().unwrap();
    let page = view_page("movo_tables_shots.html", &[]);
    let mut shots = Vec::new();
    let mut statuses = Vec::new();
    for (name, t) in [("start", 0.0), ("end", makespan)] {
        let png = artefacts().join(format!("movo_tables_{name}.png"));
        let at = t.to_string();
        let o = relay(&[
            "view",
            MOVO,
            movo_plan().to_str().unwrap(),
            "--png",
            png.to_str().unwrap(),
            "--at",
            &at,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let img = decode(&png);
        assert_eq!((img.width, img.height), SIZE);
        shots.push(img);
        let (errors, status) = open(&page, t, &format!("shot-{name}"));
        assert_eq!(errors, "");
        statuses.push(status.expect("status"));
    }
    assert_eq!(statuses[0]["size"], serde_json::json!([SIZE.0, SIZE.1]));
    // Where things may change: each arm's and the objects' boxes at both times, the panel.
    let mut moving: Vec<[i64; 4]> = vec![screen_box(&statuses[0]["panel"])];
    for s in &statuses {
        moving.push(screen_box(&s["objects"]));
        for a in s["arms"].as_array().unwrap() {
            moving.push(screen_box(&a["box"]));
        }
    }
    let (a, b) = (&shots[0], &shots[1]);
    for (arm, name) in ["left", "right"].iter().enumerate() {
        // The arm's boxes at both times: where it was and where it is.
        let boxes = [
            screen_box(&statuses[0]["arms"][arm]["box"]),
            screen_box(&statuses[1]["arms"][arm]["box"]),
        ];
        let (mut changed, mut total) = (0, 0);
        for y in 0..a.height {
            for x in 0..a.width {
                if boxes.iter().any(|bx| inside(bx, x, y, 0)) {
                    total += 1;
                    changed += usize::from(a.differs(b, x, y));
                }
            }
        }
        eprintln!("arm {name}: {changed} of {total} pixels changed where it moved");
        assert!(
            changed * 20 > total,
            "arm {name}: only {changed} of {total} pixels changed where it moved"
        );
    }
    let (mut changed, mut total) = (0, 0);
    for y in 0..a.height {
        for x in 0..a.width {
            if !moving.iter().any(|bx| inside(bx, x, y, 4)) {
                total += 1;
                changed += usize::from(a.differs(b, x, y));
            }
        }
    }
    eprintln!("elsewhere: {changed} of {total} pixels changed");
    assert!(
        total > a.width * a.height / 3,
        "too little still background"
    );
    assert!(
        changed * 1000 < total,
        "{changed} of {total} pixels changed where nothing moved"
    );
}

fn page_pose(v: &Value) -> Isometry3<f64> {
    let p: Vec<f64> = serde_json::from_value(v.clone()).unwrap();
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(p[6], p[3], p[4], p[5])),
    )
}

/// The arm's joints at `t`, linear between samples (this test's own reading of the plan).
fn q_at(plan: &Value, arm: &str, t: f64, rest: &[f64]) -> Vec<f64> {
    let mut q = rest.to_vec();
    for m in plan["motions"].as_array().unwrap() {
        if m["arm"] != arm {
            continue;
        }
        let s = m["trajectory"].as_array().unwrap();
        let at = |k: usize| -> (f64, Vec<f64>) {
            (
                s[k]["t"].as_f64().unwrap(),
                serde_json::from_value(s[k]["q"].clone()).unwrap(),
            )
        };
        for k in 0..s.len() {
            let (tk, qk) = at(k);
            if tk <= t {
                q = qk;
            } else if k > 0 && at(k - 1).0 <= t {
                let (t0, q0) = at(k - 1);
                let w = (t - t0) / (tk - t0);
                q = q0.iter().zip(&qk).map(|(a, b)| a + w * (b - a)).collect();
            }
        }
    }
    q
}

fn close(a: &Isometry3<f64>, b: &Isometry3<f64>, what: &str) {
    let d = (a.translation.vector - b.translation.vector).norm();
    let r = a.rotation.angle_to(&b.rotation);
    assert!(d < 5e-4 && r < 1e-3, "{what}: {d} m and {r} rad apart");
}

#[test]
fn the_pages_poses_are_the_kinematics_of_the_plan() {
    let plan = read_json(movo_plan());
    let s = Scenario::load(repo(MOVO)).unwrap();
    let data = page_data(&view_page("movo_tables_10hz.html", &["--rate", "10"]));
    let makespan = plan["makespan"].as_f64().unwrap();
    let frames = (makespan * 10.0).ceil() as usize + 1;
    assert_eq!(data["frames"], frames);
    let tracks = data["tracks"].as_u64().unwrap() as usize;
    assert_eq!(data["poses"].as_array().unwrap().len(), frames * tracks * 7);
    let body = |name: &str| {
        data["bodies"]
            .as_array()
            .unwrap()
            .iter()
            .find(|b| b["name"] == name)
            .unwrap_or_else(|| panic!("no body {name}"))
            .clone()
    };
    let pose_at = |track: usize, frame: usize| {
        let i = (frame * tracks + track) * 7;
        page_pose(&Value::Array(
            data["poses"].as_array().unwrap()[i..i + 7].to_vec(),
        ))
    };
    // The held object, the left wrist and both tools, at a frame in every motion's middle.
    let holds = &plan["grasp_events"][0];
    assert_eq!(
        (holds["arm"].as_str(), holds["action"].as_str()),
        (Some("left"), Some("attach"))
    );
    let tool_in_object = pose(&holds["tool_in_object"]);
    let released = plan["grasp_events"][1]["t"].as_f64().unwrap();
    let object = body("can");
    let mut checked_held = 0;
    for m in plan["motions"].as_array().unwrap() {
        let t = m["start"].as_f64().unwrap() + m["duration"].as_f64().unwrap() / 2.0;
        let frame = (t * 10.0).round() as usize;
        let t = frame as f64 / 10.0;
        for (ri, r) in s.robots.iter().enumerate() {
            let q = q_at(&plan, &r.id, t, r.start.as_deref().unwrap());
            let chain =
                kinematics::Chain::from_urdf_file(&r.urdf, &r.base_link, &r.tip_link).unwrap();
            let tool = r.base * chain.forward(&q).unwrap() * r.tool;
            let path: Vec<f64> =
                serde_json::from_value(data["arms"][ri]["tool_path"].clone()).unwrap();
            let at =
                nalgebra::Vector3::new(path[frame * 3], path[frame * 3 + 1], path[frame * 3 + 2]);
            assert!(
                (at - tool.translation.vector).norm() < 5e-4,
                "{} tool at frame {frame}",
                r.id
            );
            let wrist = format!("{}_wrist_3_link", r.id);
            let sub = kinematics::Chain::from_urdf_file(&r.urdf, &r.base_link, &wrist).unwrap();
            let track = body(&format!("{}/{wrist}", r.id))["track"]
                .as_u64()
                .unwrap() as usize;
            close(
                &pose_at(track, frame),
                &(r.base * sub.forward(&q).unwrap()),
                &format!("{wrist} at frame {frame}"),
            );
            let attached = holds["t"].as_f64().unwrap();
            if r.id == "left" && attached < t && t < released {
                let track = object["track"].as_u64().unwrap() as usize;
                close(
                    &pose_at(track, frame),
                    &(tool * tool_in_object.inverse()),
                    &format!("the can held at frame {frame}"),
                );
                checked_held += 1;
            }
        }
    }
    assert!(checked_held > 0, "no frame with the can in the left hand");
}

/// The pose data written into a page.
fn page_data(page: &Path) -> Value {
    let html = std::fs::read_to_string(page).unwrap();
    let open_tag = "<script type=\"application/json\" id=\"plan-data\">";
    let start = html.find(open_tag).unwrap() + open_tag.len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

#[test]
fn a_base_move_moves_the_base_at_its_time() {
    let plan = artefacts().join("mobile.plan.json");
    let page = artefacts().join("mobile.html");
    let scenario = "tests/data/plan_mobile.toml";
    for args in [
        vec!["plan", scenario, "-o", plan.to_str().unwrap()],
        vec![
            "view",
            scenario,
            plan.to_str().unwrap(),
            "-o",
            page.to_str().unwrap(),
            "--rate",
            "10",
        ],
    ] {
        let o = relay(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let moves = read_json(&plan)["base_moves"].clone();
    let t = moves[0]["t"].as_f64().unwrap();
    let data = page_data(&page);
    let tracks = data["tracks"].as_u64().unwrap() as usize;
    let base = data["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["name"] == "right/link_1")
        .expect("the right arm's first link is drawn");
    let track = base["track"].as_u64().unwrap() as usize;
    // link_1 turns about the base's origin: its origin is the base's.
    let y_at = |frame: usize| {
        data["poses"][(frame * tracks + track) * 7 + 1]
            .as_f64()
            .unwrap()
    };
    let before = (t * 10.0).floor() as usize;
    assert!(before as f64 / 10.0 < t);
    assert!((y_at(before) - 0.65).abs() < 1e-4, "{}", y_at(before));
    assert!(
        (y_at(before + 1) - 0.95).abs() < 1e-4,
        "{}",
        y_at(before + 1)
    );
}

/// `tests/data/run_planar.toml` with two scripted events (poses written here, the oracle):
/// before step 1 the item is moved to (0.9, 0.1, 0) (on p_c, right's only place), before a
/// later step a 3 cm ball appears at (0.2, 0, 0), out of both arms' reach.
const RUN_EVENTS: &str = "\n[[events]]\nstep = 1\nkind = \"move_object\"\ntarget = \"o\"\n\
    pose = { xyz = [0.9, 0.1, 0.0] }\n\n[[events]]\nstep = 2\nkind = \"add_obstacle\"\n\
    obstacle = { id = \"ball\", shape = \"sphere\", radius = 0.03, xyz = [0.2, 0.0, 0.0] }\n";

#[test]
fn a_runs_scripted_object_move_and_added_obstacle_are_replayed_at_their_times() {
    let dir = repo("tests/data");
    let text = std::fs::read_to_string(dir.join("run_planar.toml"))
        .unwrap()
        .replace("\"../../", &format!("\"{}/../../", dir.display()))
        .replace(
            "\"run_planar.pddl\"",
            &format!("\"{}/run_planar.pddl\"", dir.display()),
        );
    let cell = artefacts().join("run_events.toml");
    std::fs::write(&cell, format!("{text}{RUN_EVENTS}")).unwrap();
    let cell = cell.to_str().unwrap();
    let (report, plan, page) = (
        artefacts().join("run_events.report.json"),
        artefacts().join("run_events.plan.json"),
        artefacts().join("run_events.html"),
    );
    let (report_s, plan_s, page_s) = (
        report.to_str().unwrap(),
        plan.to_str().unwrap(),
        page.to_str().unwrap(),
    );
    for args in [
        vec!["run", cell, "-o", report_s, "--plan", plan_s],
        vec!["validate", cell, plan_s],
        vec!["view", cell, plan_s, "-o", page_s, "--rate", "10"],
    ] {
        let o = relay(&args);
        assert!(o.status.success(), "{args:?}: {}{}", stdout(&o), stderr(&o));
    }
    // When each event happened: the start of the step the report lists it under.
    let report = read_json(&report);
    let when = |event: &str| {
        report["steps"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| {
                s["events"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|e| e.as_str().unwrap().starts_with(event))
            })
            .unwrap_or_else(|| panic!("{event} in no step: {report:#}"))["start_s"]
            .as_f64()
            .unwrap()
    };
    let (moved_at, added_at) = (when("events[0]:"), when("events[1]:"));
    assert!(
        added_at > 1.0,
        "the ball must come after the start: {added_at}"
    );
    let plan = read_json(&plan);
    let first_attach = plan["grasp_events"][0]["t"].as_f64().unwrap();
    assert!(
        first_attach > moved_at + 0.5,
        "{first_attach} vs {moved_at}"
    );

    let data = page_data(&page);
    let frames = data["frames"].as_u64().unwrap() as usize;
    let tracks = data["tracks"].as_u64().unwrap() as usize;
    let body = |name: &str| {
        data["bodies"]
            .as_array()
            .unwrap()
            .iter()
            .find(|b| b["name"] == name)
            .unwrap_or_else(|| panic!("no body {name}"))
            .clone()
    };
    let track = body("o")["track"].as_u64().unwrap() as usize;
    let xyz = |frame: usize| {
        let i = (frame * tracks + track) * 7;
        let p = &data["poses"].as_array().unwrap()[i..i + 3];
        nalgebra::Vector3::new(
            p[0].as_f64().unwrap(),
            p[1].as_f64().unwrap(),
            p[2].as_f64().unwrap(),
        )
    };
    // Resting where the event put it from its time until a hand takes it (not at its start
    // on p_a, (0.6, -0.2, 0)), then away with the hand.
    let moved = nalgebra::Vector3::new(0.9, 0.1, 0.0);
    let mut resting = 0;
    for k in 0..frames {
        let t = k as f64 / 10.0;
        if t >= moved_at && t < first_attach {
            assert!((xyz(k) - moved).norm() < 2e-4, "frame {k}: {:?}", xyz(k));
            resting += 1;
        }
    }
    assert!(
        resting >= 5,
        "{resting} frames between {moved_at} and {first_attach}"
    );
    let handover = plan["grasp_events"][1]["t"].as_f64().unwrap();
    let carried = ((first_attach + handover) / 2.0 * 10.0).round() as usize;
    assert!(
        (xyz(carried) - moved).norm() > 0.01,
        "the item stayed put in the hand"
    );
    // The ball: at the event's pose, hidden in the frames before its time, shown from it on.
    let ball = body("ball");
    assert_eq!(ball["kind"], "obstacle");
    assert_eq!(
        ball["pose"],
        serde_json::json!([0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    );
    let first_shown = (0..frames).find(|&k| k as f64 / 10.0 >= added_at).unwrap();
    assert_eq!(ball["shown_from"], first_shown, "added at {added_at} s");
    assert!(first_shown > 0);
    // The page hides it before its time and shows it after.
    for (t, hidden) in [(added_at - 0.5, vec!["ball"]), (added_at + 0.5, vec![])] {
        let (errors, status) = open(&page, t, &format!("run-events-{}", hidden.len()));
        assert_eq!(errors, "", "the page raised errors at t = {t}");
        let status = status.expect("status");
        assert_eq!(status["bodies"]["obstacle"], 1);
        assert_eq!(status["hidden"], serde_json::json!(hidden), "at t = {t}");
    }
}

#[test]
fn bad_input_is_one_line_and_exit_2_and_writes_nothing() {
    let plan = read_json(movo_plan());
    let out = artefacts().join("never.html");
    let _ = std::fs::remove_file(&out);
    let write = |name: &str, v: &Value| {
        let p = artefacts().join(name);
        std::fs::write(&p, v.to_string()).unwrap();
        p.to_str().unwrap().to_owned()
    };
    let mut ghost = plan.clone();
    ghost["motions"][0]["arm"] = "ghost".into();
    let ghost = write("ghost.json", &ghost);
    let mut other = plan.clone();
    other["scenario"] = "panda_table".into();
    let other = write("other.json", &other);
    let mut short = plan.clone();
    short["motions"][0]["trajectory"][0]["q"] = serde_json::json!([0.0]);
    let short = write("short.json", &short);
    let mut unscripted = plan.clone();
    unscripted["obstacle_adds"] = serde_json::json!([{ "t": 1.0, "obstacle": "ball", "event": 0 }]);
    let unscripted = write("unscripted.json", &unscripted);
    let broken = artefacts().join("broken.json");
    std::fs::write(&broken, "{\"scenario\": ").unwrap();
    let broken = broken.to_str().unwrap().to_owned();
    let good = movo_plan().to_str().unwrap().to_owned();
    let o = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["view", MOVO, "no/such/plan.json", "-o", o],
            "no/such/plan.json: cannot read",
        ),
        (vec!["view", MOVO, &broken, "-o", o], "broken.json:1:"),
        (
            vec!["view", MOVO, &ghost, "-o", o],
            "ghost.json: motions[0]: no robot 'ghost'",
        ),
        (
            vec!["view", MOVO, &other, "-o", o],
            "other.json: scenario: the plan is for scenario 'panda_table'",
        ),
        (
            vec!["view", MOVO, &short, "-o", o],
            "short.json: motions[0].trajectory[0].q: robot",
        ),
        (
            vec!["view", MOVO, &unscripted, "-o", o],
            "unscripted.json: obstacle_adds[0]: the scenario's events[0] does not add obstacle 'ball'",
        ),
        (vec!["view", "no/such.toml", &good, "-o", o], "no/such.toml"),
        (
            vec!["view", MOVO, &good, "-o", o, "--rate", "0"],
            "--rate: the rate must be a positive",
        ),
        (
            vec!["view", MOVO, &good, "-o", o, "--rate", "NaN"],
            "--rate: the rate must be a positive",
        ),
        (
            vec!["view", MOVO, &good, "--png", o, "--at=-1"],
            "--at: -1 is not a time of the plan",
        ),
        (
            vec!["view", MOVO, &good, "--png", o, "--at", "1e9"],
            "--at: 1000000000 is not a time of the plan",
        ),
    ];
    for (args, says) in cases {
        let r = relay(&args);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{args:?}: one line: {err}"
        );
        assert!(err.contains(says), "{args:?}: expected '{says}' in: {err}");
        assert!(!out.exists(), "{args:?} wrote {o}");
    }
    // Without Chromium, --png says how to get it, and writes nothing (not even the page).
    let png = artefacts().join("never.png");
    let _ = std::fs::remove_file(&png);
    let r = Command::new(env!("CARGO_BIN_EXE_relay"))
        .args(["view", MOVO, &good, "-o", o, "--png", png.to_str().unwrap()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("RELAY_CHROMIUM", "/no/such/chromium")
        .output()
        .unwrap();
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("/no/such/chromium: not found: --png needs headless Chromium"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(!out.exists() && !png.exists());
}
