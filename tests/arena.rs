//! `relay bench motion|plan ... --arena OUT.db`: Planner Arena databases. The file opens, its
//! schema is the one OMPL 1.5.2's `ompl_benchmark_statistics` creates (committed fixture
//! `tests/data/arena_schema.txt`, read back from a database that script made), the queries
//! Planner Arena runs work on it, OMPL's own script reads, plots and dumps it, and its numbers
//! are those of the `--json` lines of the same run. Also: progress bars never reach `--json`
//! output or a stderr that is not a terminal.
mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::{relay, stderr, stdout};
use motion_bench::stats::{median, percentile};
use rusqlite::Connection;

/// A fresh directory for one test.
fn dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("relay-arena-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn json_lines(out: &str) -> Vec<serde_json::Value> {
    out.lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}")))
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-3)
}

/// `relay bench motion scenarios/panda_shelves.toml` with two planners, `--json` and
/// `--arena` in one run.
fn bench_motion(db: &Path) -> Vec<serde_json::Value> {
    let o = relay(&[
        "bench",
        "motion",
        "scenarios/panda_shelves.toml",
        "--planner",
        "RRTConnect",
        "--planner",
        "RRT",
        "--queries",
        "4",
        "--time-limit",
        "0.5",
        "--checks",
        "1000",
        "--seed",
        "3",
        "--json",
        "--arena",
        db.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    json_lines(&stdout(&o))
}

/// `PRAGMA table_info` (as `table|cid|name|type|notnull|default|pk`), `PRAGMA
/// foreign_key_list` and `sqlite_master` lines, in the fixture's format.
fn schema_lines(conn: &Connection, runs_columns: Option<usize>) -> Vec<String> {
    let mut lines = Vec::new();
    for t in ["experiments", "plannerConfigs", "enums", "runs", "progress"] {
        let mut s = conn.prepare(&format!("PRAGMA table_info({t})")).unwrap();
        let rows = s
            .query_map([], |r| {
                Ok(format!(
                    "{t}|{}|{}|{}|{}|{}|{}",
                    r.get::<_, i64>(0)?,
                    r.get::<_, String>(1)?,
                    r.get::<_, String>(2)?,
                    r.get::<_, i64>(3)?,
                    r.get::<_, Option<String>>(4)?.unwrap_or_default(),
                    r.get::<_, i64>(5)?
                ))
            })
            .unwrap()
            .map(Result::unwrap);
        let rows: Vec<String> = rows.collect();
        let keep = if t == "runs" {
            runs_columns.unwrap_or(rows.len())
        } else {
            rows.len()
        };
        lines.extend(rows.into_iter().take(keep));
    }
    for t in ["runs", "progress"] {
        let mut s = conn
            .prepare(&format!("PRAGMA foreign_key_list({t})"))
            .unwrap();
        lines.extend(
            s.query_map([], |r| {
                Ok(format!(
                    "fk|{t}|{}|{}|{}|{}",
                    r.get::<_, String>(3)?,
                    r.get::<_, String>(2)?,
                    r.get::<_, String>(4)?,
                    r.get::<_, String>(6)?
                ))
            })
            .unwrap()
            .map(Result::unwrap),
        );
    }
    let mut s = conn
        .prepare(
            "SELECT 'object|' || type || '|' || name FROM sqlite_master \
             WHERE name NOT LIKE 'sqlite_%' ORDER BY type, name",
        )
        .unwrap();
    lines.extend(
        s.query_map([], |r| r.get::<_, String>(0))
            .unwrap()
            .map(Result::unwrap),
    );
    lines
}

fn fixture() -> Vec<String> {
    std::fs::read_to_string(common::repo("tests/data/arena_schema.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_owned)
        .collect()
}

/// The columns of `runs` after the three ids, with their declared types.
fn run_properties(conn: &Connection) -> Vec<(String, String)> {
    let mut s = conn.prepare("PRAGMA table_info(runs)").unwrap();
    let all: Vec<(String, String)> = s
        .query_map([], |r| Ok((r.get(1)?, r.get(2)?)))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    all[3..].to_vec()
}

/// The queries Planner Arena issues on a database it opens, and what it relies on in their
/// answers.
///
/// - Python Planner Arena, ompl/plannerarena `plannerarena/database.py` at commit
///   a1ddb5426f62a8bfaea75b1fb4e466aaf10ec9c0: `get_table` runs `SELECT * from {table}` for
///   `experiments`, `plannerConfigs`, `enums`, `runs` and `progress`; the attributes are
///   `runs.columns[3:]`, the problem parameters `experiments.columns[12:]`; it renames
///   `experiments.name` and `plannerConfigs.name`, casts `experiments.version`, joins runs to
///   planner configurations on `plannerid = id` and to experiments on `experimentid = id`, and
///   (`plannerarena/performance.py` at 50089c1bdf5a96d70faf22046fe1449bf989b2bc, `enums_plot`)
///   joins `runs.status` to `enums.value` for the enum named like the attribute.
/// - The R Shiny Planner Arena of OMPL 1.5, ompl/ompl `scripts/plannerarena/server.R` at commit
///   0b6fbdfee5ccc0625135dab3b37a5b439ca8fbbd: dbplyr's `tbl(con, "...") %>% collect()` of the
///   same five tables (`SELECT * FROM ...`), the first 3 columns of `runs` stripped as ids,
///   experiment columns past the 12th taken as problem parameters, the first 2 of `progress`
///   as run id and time, and the same joins.
fn planner_arena_reads(conn: &Connection) {
    let table = |t: &str| -> (Vec<String>, Vec<Vec<rusqlite::types::Value>>) {
        let mut s = conn.prepare(&format!("SELECT * from {t}")).unwrap();
        let names: Vec<String> = s.column_names().iter().map(|c| c.to_string()).collect();
        let n = names.len();
        let rows = s
            .query_map([], |r| {
                (0..n)
                    .map(|i| r.get::<_, rusqlite::types::Value>(i))
                    .collect()
            })
            .unwrap()
            .map(Result::unwrap)
            .collect();
        (names, rows)
    };
    let (exp_cols, experiments) = table("experiments");
    assert_eq!(
        exp_cols,
        [
            "id",
            "name",
            "totaltime",
            "timelimit",
            "memorylimit",
            "runcount",
            "version",
            "hostname",
            "cpuinfo",
            "date",
            "seed",
            "setup"
        ],
        "columns past the 12th would be taken as problem parameters"
    );
    assert!(!experiments.is_empty());
    let (pc_cols, configs) = table("plannerConfigs");
    assert_eq!(pc_cols, ["id", "name", "settings"]);
    let (enum_cols, enums) = table("enums");
    assert_eq!(enum_cols, ["name", "value", "description"]);
    let (run_cols, runs) = table("runs");
    assert_eq!(run_cols[..3], ["id", "experimentid", "plannerid"]);
    assert!(run_cols.len() > 3, "no attributes");
    let (prog_cols, _) = table("progress");
    assert_eq!(prog_cols[..2], ["runid", "time"]);
    use rusqlite::types::Value as V;
    let ids = |rows: &[Vec<V>]| -> Vec<i64> {
        rows.iter()
            .map(|r| match r[0] {
                V::Integer(i) => i,
                ref v => panic!("id {v:?}"),
            })
            .collect()
    };
    let (exp_ids, config_ids) = (ids(&experiments), ids(&configs));
    for e in &experiments {
        assert!(
            matches!(&e[6], V::Text(v) if !v.is_empty()),
            "version: {:?}",
            e[6]
        );
    }
    let status = run_cols.iter().position(|c| c == "status");
    let status_values: Vec<i64> = enums
        .iter()
        .filter(|r| r[0] == V::Text("status".into()))
        .map(|r| match r[1] {
            V::Integer(i) => i,
            ref v => panic!("enum value {v:?}"),
        })
        .collect();
    for r in &runs {
        assert!(
            matches!(r[1], V::Integer(e) if exp_ids.contains(&e)),
            "run {r:?}: experimentid joins no experiment"
        );
        assert!(
            matches!(r[2], V::Integer(p) if config_ids.contains(&p)),
            "run {r:?}: plannerid joins no planner configuration"
        );
        if let Some(s) = status {
            assert!(
                matches!(r[s], V::Integer(v) if status_values.contains(&v)),
                "run {r:?}: status joins no enums value"
            );
        }
    }
}

#[test]
fn bench_motion_arena_has_the_scripts_schema_planner_arenas_reads_and_its_json_numbers() {
    let d = dir("motion");
    let db = d.join("shelves.db");
    let lines = bench_motion(&db);
    assert_eq!(lines.len(), 2);
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        1,
        "only the database stays behind"
    );
    let conn = Connection::open_with_flags(&db, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
        .expect("the database opens");
    // Schema: the script's tables, keys and views; then Relay's run properties.
    assert_eq!(schema_lines(&conn, Some(3)), fixture());
    let props: BTreeMap<String, String> = run_properties(&conn).into_iter().collect();
    for (name, ty) in [
        ("time", "REAL"),
        ("solved", "BOOLEAN"),
        ("approximate_solution", "BOOLEAN"),
        ("correct_solution", "BOOLEAN"),
        ("solution_length", "REAL"),
        ("solution_segments", "INTEGER"),
        ("status", "ENUM"),
    ] {
        assert_eq!(props.get(name).map(String::as_str), Some(ty), "{name}");
    }
    assert!(
        props
            .values()
            .all(|t| ["REAL", "INTEGER", "BOOLEAN", "ENUM"].contains(&t.as_str())),
        "{props:?}"
    );
    let enums: Vec<(i64, String)> = conn
        .prepare("SELECT value, description FROM enums WHERE name = 'status' ORDER BY value")
        .unwrap()
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    assert_eq!(enums[4], (4, "Timeout".into()));
    assert_eq!(enums[6], (6, "Exact solution".into()));
    planner_arena_reads(&conn);
    // The experiment.
    let (name, runcount, seed, timelimit, version): (String, i64, String, f64, String) = conn
        .query_row(
            "SELECT name, runcount, seed, timelimit, version FROM experiments",
            [],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?)),
        )
        .unwrap();
    assert_eq!(
        (name.as_str(), runcount, seed.as_str(), timelimit),
        ("panda_shelves", 4, "3", 0.5)
    );
    assert!(
        version.starts_with("Relay ") && version.contains("OMPL 1.5"),
        "{version}"
    );
    // The numbers: per planner, those of its JSON line.
    for line in &lines {
        let data = &line["data"];
        let planner = data["planner"].as_str().unwrap();
        let id: i64 = conn
            .query_row(
                "SELECT id FROM plannerConfigs WHERE name = ?1",
                [format!("geometric_{planner}")],
                |r| r.get(0),
            )
            .unwrap_or_else(|e| panic!("{planner}: {e}"));
        let runs: Vec<(f64, bool, Option<f64>, i64)> = conn
            .prepare(
                "SELECT time, solved, solution_length, status FROM runs WHERE plannerid = ?1 \
                 ORDER BY id",
            )
            .unwrap()
            .query_map([id], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))
            .unwrap()
            .map(Result::unwrap)
            .collect();
        assert_eq!(runs.len() as u64, data["queries"].as_u64().unwrap());
        let rate = runs.iter().filter(|r| r.1).count() as f64 / runs.len() as f64;
        assert!(
            close(rate, data["success_rate"].as_f64().unwrap()),
            "{planner}"
        );
        let mut ms: Vec<f64> = runs.iter().map(|r| r.0 * 1e3).collect();
        ms.sort_by(f64::total_cmp);
        for (key, q) in [("median_ms", 0.5), ("p95_ms", 0.95)] {
            let want = data[key].as_f64().unwrap();
            assert!(
                close(percentile(&ms, q), want),
                "{planner} {key}: {ms:?} vs {want}"
            );
        }
        for (_, solved, length, status) in &runs {
            if *solved {
                assert_eq!(*status, 6, "{planner}: solved but not exact");
                assert!(
                    length.is_some_and(|l| l > 0.0),
                    "{planner}: solved, no length"
                );
            }
        }
    }
    drop(conn);
    std::fs::remove_dir_all(&d).unwrap();
}

/// OMPL's own tooling: Debian's `ompl_benchmark_statistics` (package `ompl-demos`, installed by
/// scripts/setup.sh) computes its views on, plots and dumps a database of `relay bench motion
/// scenarios/panda_shelves.toml`.
#[test]
fn ompl_benchmark_statistics_reads_plots_and_dumps_a_relay_database() {
    let script = Path::new("/usr/bin/ompl_benchmark_statistics");
    assert!(
        script.exists(),
        "{} is missing: run scripts/setup.sh (Debian package ompl-demos)",
        script.display()
    );
    let d = dir("ompl");
    let db = d.join("shelves.db");
    bench_motion(&db);
    let before = std::fs::read(&db).unwrap();
    // -v recomputes the views, -p plots every attribute to shelves.pdf (matplotlib), -m writes
    // a MySQL dump shelves.mysql.
    let o = Command::new(script)
        .args(["-d", db.to_str().unwrap(), "-v", "-p", "-m"])
        .current_dir(&d)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success(),
        "{}\n{err}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(!err.contains("Traceback"), "{err}");
    let pdf = std::fs::read(d.join("shelves.pdf")).expect("the plots");
    assert!(
        pdf.starts_with(b"%PDF") && pdf.len() > 5_000,
        "{} bytes",
        pdf.len()
    );
    let dump = std::fs::read_to_string(d.join("shelves.mysql")).expect("the dump");
    assert!(dump.contains("CREATE TABLE IF NOT EXISTS runs"), "{dump}");
    assert!(dump.contains("geometric_RRTConnect"));
    // Its views agree with the ones Relay wrote.
    let views = |bytes: &[u8]| -> Vec<(i64, f64, f64)> {
        let p = d.join("view.db");
        std::fs::write(&p, bytes).unwrap();
        let c = Connection::open(&p).unwrap();
        let v = c
            .prepare("SELECT plannerid, avg_solved, avg_total_time FROM bestPlannerConfigs")
            .unwrap()
            .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))
            .unwrap()
            .map(Result::unwrap)
            .collect();
        drop(c);
        std::fs::remove_file(&p).unwrap();
        v
    };
    let ours = views(&before);
    assert_eq!(ours.len(), 2);
    assert_eq!(ours, views(&std::fs::read(&db).unwrap()));

    // The same results as an OMPL benchmark log, read by the script into a database of its
    // own: the same tables, columns (run properties included) and types, the same rows.
    let log = d.join("shelves.log");
    std::fs::write(&log, ompl_log(&Connection::open(&db).unwrap())).unwrap();
    let theirs = d.join("theirs.db");
    let o = Command::new(script)
        .args(["-d", theirs.to_str().unwrap(), log.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ours, theirs) = (
        Connection::open(&db).unwrap(),
        Connection::open(&theirs).unwrap(),
    );
    assert_eq!(schema_lines(&ours, None), schema_lines(&theirs, None));
    for query in [
        "SELECT * FROM runs ORDER BY id",
        "SELECT * FROM plannerConfigs ORDER BY id",
        "SELECT * FROM enums ORDER BY name, value",
        "SELECT id, name, totaltime, timelimit, memorylimit, runcount, hostname, date, seed, \
         setup FROM experiments",
    ] {
        assert_eq!(rows(&ours, query), rows(&theirs, query), "{query}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// Every row of `query`.
fn rows(conn: &Connection, query: &str) -> Vec<Vec<rusqlite::types::Value>> {
    let mut s = conn.prepare(query).unwrap();
    let n = s.column_count();
    s.query_map([], |r| (0..n).map(|i| r.get(i)).collect())
        .unwrap()
        .map(Result::unwrap)
        .collect()
}

/// The database's one experiment as the benchmark log OMPL 1.5.2's `Benchmark::saveResultsToStream`
/// writes (the format `ompl_benchmark_statistics` parses).
fn ompl_log(conn: &Connection) -> String {
    use rusqlite::types::Value as V;
    use std::fmt::Write as _;
    let text = |v: &V| match v {
        V::Null => String::new(),
        V::Integer(i) => i.to_string(),
        V::Real(x) => x.to_string(),
        V::Text(t) => t.clone(),
        V::Blob(_) => panic!("a blob"),
    };
    let e = &rows(
        conn,
        "SELECT name, hostname, date, setup, cpuinfo, seed, timelimit, memorylimit, runcount, \
         totaltime FROM experiments",
    )[0];
    let e: Vec<String> = e.iter().map(text).collect();
    let mut log = String::new();
    writeln!(log, "Relay version 0.1.0\nExperiment {}", e[0]).unwrap();
    writeln!(log, "Running on {}\nStarting at {}", e[1], e[2]).unwrap();
    write!(log, "<<<|\n{}|>>>\n<<<|\n{}\n|>>>\n", e[3], e[4]).unwrap();
    writeln!(log, "{} is the random seed", e[5]).unwrap();
    writeln!(log, "{} seconds per run\n{} MB per run", e[6], e[7]).unwrap();
    writeln!(log, "{} runs per planner", e[8]).unwrap();
    writeln!(log, "{} seconds spent to collect the data", e[9]).unwrap();
    let descriptions: Vec<String> = rows(
        conn,
        "SELECT description FROM enums WHERE name = 'status' ORDER BY value",
    )
    .iter()
    .map(|r| text(&r[0]))
    .collect();
    writeln!(log, "1 enum type\nstatus|{}", descriptions.join("|")).unwrap();
    let props = run_properties(conn);
    let planners = rows(
        conn,
        "SELECT id, name, settings FROM plannerConfigs ORDER BY id",
    );
    writeln!(log, "{} planners", planners.len()).unwrap();
    for p in &planners {
        let settings = text(&p[2]);
        let settings: Vec<&str> = settings.split("\n;").filter(|l| !l.is_empty()).collect();
        writeln!(log, "{}\n{} common properties", text(&p[1]), settings.len()).unwrap();
        for l in settings {
            writeln!(log, "{l}").unwrap();
        }
        writeln!(log, "{} properties for each run", props.len()).unwrap();
        for (name, ty) in &props {
            writeln!(log, "{name} {ty}").unwrap();
        }
        let names: Vec<&str> = props.iter().map(|(n, _)| n.as_str()).collect();
        let runs = rows(
            conn,
            &format!(
                "SELECT {} FROM runs WHERE plannerid = {} ORDER BY id",
                names.join(", "),
                text(&p[0])
            ),
        );
        writeln!(log, "{} runs", runs.len()).unwrap();
        for r in runs {
            for v in r {
                write!(log, "{}; ", text(&v)).unwrap();
            }
            log.push('\n');
        }
        log.push_str(".\n");
    }
    log
}

#[test]
fn bench_plan_arena_has_the_task_columns_and_the_numbers_of_its_json() {
    let d = dir("plan");
    let db = d.join("plan.db");
    let o = relay(&[
        "bench",
        "plan",
        "scenarios/panda_table.toml",
        "--runs",
        "2",
        "--json",
        "--arena",
        db.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines = json_lines(&stdout(&o));
    assert_eq!(lines.len(), 1);
    let data = &lines[0]["data"];
    let conn = Connection::open(&db).unwrap();
    assert_eq!(schema_lines(&conn, Some(3)), fixture());
    planner_arena_reads(&conn);
    let props: BTreeMap<String, String> = run_properties(&conn).into_iter().collect();
    for (name, ty) in [
        ("time", "REAL"),
        ("solved", "BOOLEAN"),
        ("makespan", "REAL"),
        ("handovers", "INTEGER"),
        ("tasks", "INTEGER"),
        ("ssg_time", "REAL"),
        ("meetpoint_time", "REAL"),
        ("motion_time", "REAL"),
        ("schedule_time", "REAL"),
        ("validate_time", "REAL"),
    ] {
        assert_eq!(props.get(name).map(String::as_str), Some(ty), "{name}");
    }
    let (name, runcount): (String, i64) = conn
        .query_row("SELECT name, runcount FROM experiments", [], |r| {
            Ok((r.get(0)?, r.get(1)?))
        })
        .unwrap();
    assert_eq!(name, data["scenario"].as_str().unwrap());
    assert_eq!(runcount, 2);
    let column = |c: &str, solved_only: bool| -> Vec<f64> {
        conn.prepare(&format!(
            "SELECT {c} FROM runs{} ORDER BY id",
            if solved_only { " WHERE solved" } else { "" }
        ))
        .unwrap()
        .query_map([], |r| r.get::<_, f64>(0))
        .unwrap()
        .map(Result::unwrap)
        .collect()
    };
    let solved = column("solved", false);
    assert_eq!(solved.len(), 2);
    let rate = solved.iter().sum::<f64>() / 2.0;
    assert!(close(rate, data["success_rate"].as_f64().unwrap()));
    assert!(rate > 0.0, "panda_table plans");
    let med = |c: &str, scale: f64| median(column(c, true).iter().map(|x| x * scale).collect());
    assert!(close(med("time", 1e3), data["median_ms"].as_f64().unwrap()));
    assert!(close(
        med("makespan", 1.0),
        data["makespan_s"].as_f64().unwrap()
    ));
    for stage in ["ssg", "meetpoint", "motion", "schedule", "validate"] {
        let want = data["stages"][format!("{stage}_ms")].as_f64().unwrap();
        assert!(close(med(&format!("{stage}_time"), 1e3), want), "{stage}");
    }
    let handovers = column("handovers", true);
    assert!(handovers.iter().all(|h| *h >= 0.0));
    drop(conn);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_arena_paths_and_flags_are_exit_2_naming_the_file_leaving_nothing() {
    let d = dir("bad");
    let shelves = "scenarios/panda_shelves.toml";
    let missing = d.join("no/such/dir/out.db");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "bench",
            "motion",
            shelves,
            "--queries",
            "1",
            "--checks",
            "10",
        ];
        args.extend_from_slice(extra);
        relay(&args)
    };
    for (db, extra) in [
        (missing.clone(), vec![]),
        (d.clone(), vec![]),
        (d.join("arms.db"), vec!["--arms", "1"]),
    ] {
        let mut args = vec!["--arena", db.to_str().unwrap()];
        args.extend(extra);
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(db.to_str().unwrap()), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "nothing written");
    // An existing database is replaced by a good run and left as it was by a failed one.
    let db = d.join("out.db");
    std::fs::write(&db, b"not a database").unwrap();
    let o = run(&[
        "--arena",
        db.to_str().unwrap(),
        "--planner",
        "NoSuchPlanner",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(std::fs::read(&db).unwrap(), b"not a database");
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        1,
        "no temporary file"
    );
    let o = run(&["--arena", db.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read(&db)
            .unwrap()
            .starts_with(b"SQLite format 3\0")
    );
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
    let o = relay(&[
        "bench",
        "plan",
        "scenarios/panda_table.toml",
        "--arena",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(missing.to_str().unwrap()));
    std::fs::remove_dir_all(&d).unwrap();
}

/// Runs `relay ARGS` under `script(1)`, whose pseudo-terminal is stdout and stderr both, and
/// returns everything it printed there.
fn on_a_terminal(args: &[&str]) -> String {
    let cmd = std::iter::once(env!("CARGO_BIN_EXE_relay"))
        .chain(args.iter().copied())
        .map(|a| format!("'{a}'"))
        .collect::<Vec<_>>()
        .join(" ");
    let o = Command::new("script")
        .args(["-qfec", &cmd, "/dev/null"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("script(1) from util-linux");
    assert!(
        o.status.success(),
        "{cmd}: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Progress is drawn on a terminal only: piped stderr gets no byte of it, `--json` none even
/// on a terminal, and a terminal does get the bar (the control that the bar exists).
#[test]
fn progress_bars_only_on_a_terminal_and_never_under_json() {
    let bench = [
        "bench",
        "motion",
        "scenarios/panda_shelves.toml",
        "--queries",
        "40",
        "--checks",
        "100",
    ];
    let o = relay(&bench);
    assert!(o.status.success());
    assert!(
        o.stderr.is_empty(),
        "stderr not a terminal: {:?}",
        stderr(&o)
    );
    let tty = on_a_terminal(&bench);
    assert!(
        tty.contains("\x1b[") && tty.contains("/40"),
        "no bar on a terminal: {tty:?}"
    );
    let plan_json = ["plan", "scenarios/panda_table.toml", "--json"];
    let bench_json: Vec<&str> = bench.iter().copied().chain(["--json"]).collect();
    for args in [&bench_json[..], &plan_json[..]] {
        let o = relay(args);
        assert!(o.stderr.is_empty(), "{args:?}: {:?}", stderr(&o));
        let tty = on_a_terminal(args);
        assert!(!tty.contains('\x1b'), "{args:?}: escape codes: {tty:?}");
        for line in tty.lines().map(|l| l.trim_end_matches('\r')) {
            assert!(
                serde_json::from_str::<serde_json::Value>(line).is_ok(),
                "{args:?}: not a JSON line: {line:?}"
            );
        }
    }
}
