//! `relay bench meetpoint` end to end: the JSON lines' shape and consistency, the text
//! summary, and exit 2 on bad input.

mod common;
use common::{relay, stderr, stdout};

const FIELDS: [&str; 10] = [
    "pair",
    "pairs",
    "feasible",
    "found",
    "success_rate",
    "false_none",
    "median_ms",
    "p95_ms",
    "baseline_success_rate",
    "baseline_median_ms",
];

#[test]
fn bench_meetpoint_json_lines_are_consistent_per_pair_type() {
    let o = relay(&[
        "bench",
        "meetpoint",
        "--pairs",
        "3",
        "--seed",
        "5",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    let pairs: Vec<&str> = lines
        .iter()
        .map(|l| {
            assert_eq!(l["type"], "bench_meetpoint", "{l}");
            l["data"]["pair"].as_str().expect("pair")
        })
        .collect();
    assert_eq!(
        pairs,
        ["panda-panda", "panda-jaco2", "panda-lrmate", "jaco2-lrmate"]
    );
    for l in &lines {
        let d = l["data"].as_object().expect("data object");
        let mut keys: Vec<&str> = d.keys().map(String::as_str).collect();
        keys.sort_unstable();
        let mut want = FIELDS.to_vec();
        want.sort_unstable();
        assert_eq!(keys, want, "{l}");
        let n = |k: &str| d[k].as_u64().unwrap_or_else(|| panic!("{k} in {l}"));
        let x = |k: &str| d[k].as_f64().unwrap_or_else(|| panic!("{k} in {l}"));
        assert_eq!(n("pairs"), 3);
        assert!(n("feasible") <= n("pairs"), "{l}");
        assert!(n("found") <= n("feasible"), "{l}");
        // Every feasible pair is either found or a false "none".
        assert_eq!(n("found") + n("false_none"), n("feasible"), "{l}");
        if n("feasible") > 0 {
            let rate = n("found") as f64 / n("feasible") as f64;
            assert!((x("success_rate") - rate).abs() < 1e-12, "{l}");
            assert!((0.0..=1.0).contains(&x("baseline_success_rate")), "{l}");
        }
        assert!(
            x("median_ms") >= 0.0 && x("median_ms") <= x("p95_ms"),
            "{l}"
        );
        assert!(x("baseline_median_ms") >= 0.0, "{l}");
    }
    // Same seed, same pairs: the counts repeat (times do not).
    let again = relay(&[
        "bench",
        "meetpoint",
        "--pairs",
        "3",
        "--seed",
        "5",
        "--json",
    ]);
    let counts = |s: &str| -> Vec<(u64, u64, u64)> {
        s.lines()
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).unwrap();
                let d = &v["data"];
                (
                    d["feasible"].as_u64().unwrap(),
                    d["found"].as_u64().unwrap(),
                    d["false_none"].as_u64().unwrap(),
                )
            })
            .collect()
    };
    assert_eq!(counts(&stdout(&o)), counts(&stdout(&again)));
}

#[test]
fn bench_meetpoint_prints_a_summary_per_pair_type() {
    let o = relay(&["bench", "meetpoint", "--pairs", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert_eq!(text.lines().count(), 4, "{text}");
    for pair in ["panda-panda", "panda-jaco2", "panda-lrmate", "jaco2-lrmate"] {
        assert!(
            text.lines()
                .any(|l| l.starts_with(&format!("{pair}: 1 pairs")) && l.contains("baseline")),
            "{text}"
        );
    }
}

#[test]
fn bench_meetpoint_bad_input_is_exit_2() {
    for args in [
        &["bench", "meetpoint", "--pairs", "0"][..],
        &["bench", "meetpoint", "--pairs", "NaN"],
        &["bench", "meetpoint", "--seed", "NaN"],
        &["bench", "meetpoint", "--pairs", "-3"],
        &["bench", "meetpoint", "--frobnicate"],
    ] {
        let o = relay(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).is_empty(), "{args:?}");
        assert!(!stderr(&o).is_empty(), "{args:?}");
    }
}
