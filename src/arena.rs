//! Planner Arena databases: benchmark results in the SQLite schema that OMPL 1.5.2's
//! `ompl_benchmark_statistics` (Debian: package `ompl-demos`) writes from OMPL's benchmark logs,
//! so that Planner Arena and that script read what `relay bench ... --arena OUT.db` writes.
//!
//! The schema, table by table (column names and declared types exactly as the script creates
//! them; `tests/data/arena_schema.txt` is the fixture the tests compare against):
//! - `experiments(id, name, totaltime, timelimit, memorylimit, runcount, version, hostname,
//!   cpuinfo, date, seed, setup)`: one row per [`Experiment`] (a scenario and its queries).
//! - `plannerConfigs(id, name, settings)`: one row per distinct planner name and settings.
//! - `enums(name, value, description)`: the `status` enum, OMPL's `PlannerStatus` values.
//! - `runs(id, experimentid, plannerid, ...)`: one row per [`Run`]; each run property is a
//!   column added with `ALTER TABLE runs ADD name TYPE`, as the script adds them.
//! - `progress(runid, time)`: planner progress; Relay records none, so it stays empty.
//! - the views `bestPlannerConfigsPerExperiment` and `bestPlannerConfigs` the script computes
//!   after reading logs.
//!
//! NaN and infinite values are stored as NULL (the script does the same with `nan` and `inf`).
//! The file is written whole or not at all: [`ArenaWriter`] builds it in a temporary file
//! beside the destination and renames it over the destination in [`ArenaWriter::finish`]; an
//! existing destination is replaced, as the script does without `--append`.
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

use rusqlite::Connection;
use rusqlite::types::Value as SqlValue;

/// An error writing a Planner Arena database; every one names the destination file (the cause,
/// where there is one, is the error's `source`).
#[derive(Debug, thiserror::Error)]
pub enum ArenaError {
    /// The destination is a directory, or has no file name.
    #[error("{}: not a database file name (a directory?)", path.display())]
    NotAFile {
        /// The destination given.
        path: PathBuf,
    },
    /// A file-system operation failed.
    #[error("{}: {what}", path.display())]
    Io {
        /// The destination database.
        path: PathBuf,
        /// What was being done.
        what: String,
        /// The cause.
        source: std::io::Error,
    },
    /// SQLite failed.
    #[error("{}: {what}", path.display())]
    Sqlite {
        /// The destination database.
        path: PathBuf,
        /// What was being done.
        what: String,
        /// The cause.
        source: rusqlite::Error,
    },
    /// A run property's name is not a plain SQL identifier, or is one of the reserved columns.
    #[error("{}: run property '{name}': not a column name ([A-Za-z_][A-Za-z0-9_]*, not id, experimentid or plannerid)", path.display())]
    BadProperty {
        /// The destination database.
        path: PathBuf,
        /// The property.
        name: String,
    },
    /// A run property was given with two types.
    #[error("{}: run property '{name}' is {first} in one run and {second} in another", path.display())]
    PropertyTypeClash {
        /// The destination database.
        path: PathBuf,
        /// The property.
        name: String,
        /// Its first declared type.
        first: &'static str,
        /// The other type.
        second: &'static str,
    },
}

/// The value of one run property, typed as OMPL's benchmark log declares properties (`None`: not
/// measured, stored as NULL).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// `REAL` (NaN and infinities are stored as NULL).
    Real(Option<f64>),
    /// `INTEGER`.
    Integer(Option<i64>),
    /// `BOOLEAN` (stored as 0 or 1).
    Boolean(Option<bool>),
    /// `ENUM`: a value of the enum of the same name in table `enums` (`status`: [`Status`]).
    Enum(Option<i64>),
}

impl Value {
    /// The column type the script declares for it.
    pub fn sql_type(&self) -> &'static str {
        match self {
            Value::Real(_) => "REAL",
            Value::Integer(_) => "INTEGER",
            Value::Boolean(_) => "BOOLEAN",
            Value::Enum(_) => "ENUM",
        }
    }

    fn to_sql(self) -> SqlValue {
        match self {
            Value::Real(Some(x)) if x.is_finite() => SqlValue::Real(x),
            Value::Integer(Some(i)) | Value::Enum(Some(i)) => SqlValue::Integer(i),
            Value::Boolean(Some(b)) => SqlValue::Integer(i64::from(b)),
            _ => SqlValue::Null,
        }
    }
}

/// OMPL 1.5.2's `ompl::base::PlannerStatus::StatusType`, the values of the `status` enum
/// (`Infeasible` is Relay's: planners that prove there is no path, such as `AStarGrid`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i64)]
pub enum Status {
    /// `UNKNOWN`.
    Unknown = 0,
    /// `INVALID_START`.
    InvalidStart = 1,
    /// `INVALID_GOAL`.
    InvalidGoal = 2,
    /// `UNRECOGNIZED_GOAL_TYPE`.
    UnrecognizedGoalType = 3,
    /// `TIMEOUT`.
    Timeout = 4,
    /// `APPROXIMATE_SOLUTION`.
    ApproximateSolution = 5,
    /// `EXACT_SOLUTION`.
    ExactSolution = 6,
    /// `CRASH`.
    Crash = 7,
    /// `ABORT`.
    Abort = 8,
    /// Relay's addition after OMPL's values: the planner proved there is no path.
    Infeasible = 9,
}

/// The descriptions of the `status` enum, by value (OMPL's `PlannerStatus::asString`, then
/// Relay's `Infeasible`).
pub const STATUS_DESCRIPTIONS: [&str; 10] = [
    "Unknown status",
    "Invalid start",
    "Invalid goal",
    "Unrecognized goal type",
    "Timeout",
    "Approximate solution",
    "Exact solution",
    "Crash",
    "Abort",
    "Infeasible",
];

impl Status {
    /// The status of a solve's outcome.
    pub fn of(outcome: &motion::PlanOutcome) -> Status {
        use motion::PlanOutcome as O;
        match outcome {
            O::Exact(_) => Status::ExactSolution,
            O::Approximate { .. } => Status::ApproximateSolution,
            O::Timeout => Status::Timeout,
            O::Infeasible => Status::Infeasible,
            O::InvalidStart => Status::InvalidStart,
            O::InvalidGoal => Status::InvalidGoal,
            O::UnrecognizedGoal => Status::UnrecognizedGoalType,
            O::Crash => Status::Crash,
            O::Abort => Status::Abort,
            O::Unknown => Status::Unknown,
        }
    }

    /// As a run property value.
    pub fn value(self) -> Value {
        Value::Enum(Some(self as i64))
    }
}

/// One run: its properties in column order (a column is added the first time a name is met).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Run {
    /// `(name, value)` pairs; names use `_` where OMPL's log has spaces (`solution_length`).
    pub properties: Vec<(String, Value)>,
}

impl Run {
    /// Adds property `name` (builder style).
    pub fn with(mut self, name: &str, value: Value) -> Self {
        self.properties.push((name.to_owned(), value));
        self
    }
}

/// One planner configuration of an experiment and its runs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlannerRuns {
    /// OMPL's naming: `geometric_RRTConnect`; Planner Arena strips the `geometric_` prefix.
    pub name: String,
    /// `(parameter, value)` pairs, written as the script writes OMPL's `key = value` lines.
    pub settings: Vec<(String, String)>,
    /// The runs, in order.
    pub runs: Vec<Run>,
}

/// One experiment: a scenario and its query set, every planner configuration run on it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Experiment {
    /// The experiment's name (Planner Arena's "motion planning problem").
    pub name: String,
    /// Wall time of the whole experiment, seconds.
    pub totaltime: f64,
    /// Time limit per run, seconds.
    pub timelimit: f64,
    /// Memory limit per run, MB (0: none).
    pub memorylimit: f64,
    /// Runs per planner.
    pub runcount: i64,
    /// The software and version (Planner Arena groups by it).
    pub version: String,
    /// The machine's name.
    pub hostname: String,
    /// A description of the CPU, if known.
    pub cpuinfo: Option<String>,
    /// When the experiment started (`YYYY-MM-DD HH:MM:SS` UTC).
    pub date: String,
    /// The first seed (stored as text, as the script does).
    pub seed: String,
    /// Free text describing the set-up.
    pub setup: String,
    /// The planner configurations and their runs.
    pub planners: Vec<PlannerRuns>,
}

/// The tables, exactly as the script creates them (column names, declared types and keys).
const SCHEMA: &str = "
CREATE TABLE experiments (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512),
    totaltime REAL, timelimit REAL, memorylimit REAL, runcount INTEGER, version VARCHAR(128),
    hostname VARCHAR(1024), cpuinfo TEXT, date DATETIME, seed VARCHAR(24), setup TEXT);
CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT,
    name VARCHAR(512) NOT NULL, settings TEXT);
CREATE TABLE enums (name VARCHAR(512), value INTEGER, description TEXT,
    PRIMARY KEY (name, value));
CREATE TABLE runs (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER,
    plannerid INTEGER,
    FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
    FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
CREATE TABLE progress (runid INTEGER, time REAL, PRIMARY KEY (runid, time),
    FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
";

/// The views the script computes after reading logs: per experiment and overall, each planner
/// name's configuration with the best success rate, then the least mean time (`time` alone:
/// Relay's `time` already includes post-processing, so there is no `simplification_time`).
const VIEWS: &str = "
CREATE VIEW bestPlannerConfigsPerExperiment AS
SELECT plannerid, experimentid, MIN(avg_solved) AS avg_solved, avg_total_time FROM (
    SELECT plannerid, plannerName, experimentid, AVG(solved) AS avg_solved,
        AVG(total_time) AS avg_total_time FROM (
        SELECT plannerid, plannerConfigs.name AS plannerName, experimentid, solved,
            time AS total_time
        FROM plannerConfigs INNER JOIN experiments INNER JOIN runs
        ON plannerConfigs.id = runs.plannerid AND experiments.id = runs.experimentid)
    GROUP BY plannerid, experimentid)
GROUP BY plannerName, experimentid ORDER BY avg_solved DESC, avg_total_time ASC;
CREATE VIEW bestPlannerConfigs AS
SELECT plannerid, MIN(avg_solved) AS avg_solved, avg_total_time FROM (
    SELECT plannerid, plannerName, AVG(solved) AS avg_solved,
        AVG(total_time) AS avg_total_time FROM (
        SELECT plannerid, plannerConfigs.name AS plannerName, experimentid, solved,
            time AS total_time
        FROM plannerConfigs INNER JOIN experiments INNER JOIN runs
        ON plannerConfigs.id = runs.plannerid AND experiments.id = runs.experimentid)
    GROUP BY plannerid)
GROUP BY plannerName ORDER BY avg_solved DESC, avg_total_time ASC;
";

/// Writes a Planner Arena database whole or not at all: created in a temporary file beside the
/// destination, renamed over it by [`ArenaWriter::finish`]; dropped unfinished, it removes the
/// temporary file and leaves the destination as it was.
#[derive(Debug)]
pub struct ArenaWriter {
    conn: Option<Connection>,
    path: PathBuf,
    temp: PathBuf,
    /// Column types of `runs` so far.
    columns: BTreeMap<String, &'static str>,
}

impl ArenaWriter {
    /// Starts a database that [`finish`](Self::finish) will write to `path`. Fails (naming
    /// `path`) if `path` is a directory or its directory cannot hold a new file.
    pub fn create(path: &Path) -> Result<ArenaWriter, ArenaError> {
        let io = |what: &str, source| ArenaError::Io {
            path: path.to_owned(),
            what: what.to_owned(),
            source,
        };
        let not_a_file = || ArenaError::NotAFile {
            path: path.to_owned(),
        };
        if path.is_dir() {
            return Err(not_a_file());
        }
        let name = path.file_name().ok_or_else(not_a_file)?;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
            _ => PathBuf::from("."),
        };
        let temp = dir.join(format!(
            ".{}.{}.tmp",
            name.to_string_lossy(),
            std::process::id()
        ));
        // A new, empty file first: SQLite's own open error does not say why.
        match std::fs::remove_file(&temp) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(io("cannot remove a stale temporary file", e)),
        }
        std::fs::File::create_new(&temp)
            .map_err(|e| io(&format!("cannot create a file in {}", dir.display()), e))?;
        let mut w = ArenaWriter {
            conn: None,
            path: path.to_owned(),
            temp,
            columns: BTreeMap::new(),
        };
        let conn = Connection::open(&w.temp).map_err(|e| w.sql("open", e))?;
        conn.execute_batch("PRAGMA foreign_keys = ON; BEGIN;")
            .and_then(|()| conn.execute_batch(SCHEMA))
            .map_err(|e| w.sql("create the tables", e))?;
        {
            let mut insert = conn
                .prepare("INSERT INTO enums VALUES (?1, ?2, ?3)")
                .map_err(|e| w.sql("enums", e))?;
            for (i, d) in STATUS_DESCRIPTIONS.iter().enumerate() {
                insert
                    .execute(rusqlite::params!["status", i as i64, d])
                    .map_err(|e| w.sql("enums", e))?;
            }
        }
        w.conn = Some(conn);
        Ok(w)
    }

    fn sql(&self, what: &str, source: rusqlite::Error) -> ArenaError {
        ArenaError::Sqlite {
            path: self.path.clone(),
            what: what.to_owned(),
            source,
        }
    }

    fn conn(&self) -> &Connection {
        self.conn.as_ref().expect("open until finish")
    }

    /// Adds `e`: its `experiments` row, a `plannerConfigs` row per new planner name and
    /// settings, and a `runs` row per run. Returns the experiment's id.
    pub fn add_experiment(&mut self, e: &Experiment) -> Result<i64, ArenaError> {
        // Columns first, so that a bad property leaves nothing of the experiment behind.
        let mut new_columns = Vec::new();
        for (name, value) in e
            .planners
            .iter()
            .flat_map(|p| &p.runs)
            .flat_map(|r| &r.properties)
        {
            let ty = value.sql_type();
            let known = self
                .columns
                .get(name)
                .copied()
                .or_else(|| new_columns.iter().find(|(n, _)| n == name).map(|(_, t)| *t));
            match known {
                Some(first) if first != ty => {
                    return Err(ArenaError::PropertyTypeClash {
                        path: self.path.clone(),
                        name: name.clone(),
                        first,
                        second: ty,
                    });
                }
                Some(_) => {}
                None => {
                    if !is_column_name(name) {
                        return Err(ArenaError::BadProperty {
                            path: self.path.clone(),
                            name: name.clone(),
                        });
                    }
                    new_columns.push((name.clone(), ty));
                }
            }
        }
        for (name, ty) in new_columns {
            self.conn()
                .execute_batch(&format!("ALTER TABLE runs ADD {name} {ty}"))
                .map_err(|err| self.sql("add a runs column", err))?;
            self.columns.insert(name, ty);
        }
        let conn = self.conn();
        let sql = |what: &str, err| self.sql(what, err);
        conn.execute(
            "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, \
             version, hostname, cpuinfo, date, seed, setup) \
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)",
            rusqlite::params![
                e.name,
                Value::Real(Some(e.totaltime)).to_sql(),
                Value::Real(Some(e.timelimit)).to_sql(),
                Value::Real(Some(e.memorylimit)).to_sql(),
                e.runcount,
                e.version,
                e.hostname,
                e.cpuinfo,
                e.date,
                e.seed,
                e.setup
            ],
        )
        .map_err(|err| sql("experiments", err))?;
        let experiment = conn.last_insert_rowid();
        for p in &e.planners {
            let settings: String = p
                .settings
                .iter()
                .map(|(k, v)| format!("{k} = {v}\n;"))
                .collect();
            let found: Option<i64> = conn
                .query_row(
                    "SELECT id FROM plannerConfigs WHERE name = ?1 AND settings = ?2",
                    rusqlite::params![p.name, settings],
                    |row| row.get(0),
                )
                .map(Some)
                .or_else(|err| match err {
                    rusqlite::Error::QueryReturnedNoRows => Ok(None),
                    other => Err(other),
                })
                .map_err(|err| sql("plannerConfigs", err))?;
            let planner = match found {
                Some(id) => id,
                None => {
                    conn.execute(
                        "INSERT INTO plannerConfigs (name, settings) VALUES (?1, ?2)",
                        rusqlite::params![p.name, settings],
                    )
                    .map_err(|err| sql("plannerConfigs", err))?;
                    conn.last_insert_rowid()
                }
            };
            for run in &p.runs {
                let names: Vec<&str> = run.properties.iter().map(|(n, _)| n.as_str()).collect();
                let mut seen = HashSet::new();
                if let Some(dup) = names.iter().find(|n| !seen.insert(**n)) {
                    return Err(ArenaError::BadProperty {
                        path: self.path.clone(),
                        name: format!("{dup} (given twice in one run)"),
                    });
                }
                let placeholders: String =
                    (0..names.len()).map(|i| format!(", ?{}", i + 3)).collect();
                let insert = format!(
                    "INSERT INTO runs (experimentid, plannerid{}) VALUES (?1, ?2{placeholders})",
                    names.iter().map(|n| format!(", {n}")).collect::<String>()
                );
                let mut values = vec![SqlValue::Integer(experiment), SqlValue::Integer(planner)];
                values.extend(run.properties.iter().map(|(_, v)| v.to_sql()));
                conn.prepare_cached(&insert)
                    .and_then(|mut s| s.execute(rusqlite::params_from_iter(values)))
                    .map_err(|err| sql("runs", err))?;
            }
        }
        Ok(experiment)
    }

    /// Creates the views, commits, and renames the file to its destination (replacing one that
    /// was there).
    pub fn finish(mut self) -> Result<(), ArenaError> {
        let conn = self.conn.take().expect("open until finish");
        conn.execute_batch(VIEWS)
            .and_then(|()| conn.execute_batch("COMMIT"))
            .map_err(|e| self.sql("commit", e))?;
        conn.close().map_err(|(_, e)| self.sql("close", e))?;
        std::fs::rename(&self.temp, &self.path).map_err(|source| ArenaError::Io {
            path: self.path.clone(),
            what: format!("cannot rename {} to it", self.temp.display()),
            source,
        })?;
        Ok(())
    }
}

impl Drop for ArenaWriter {
    fn drop(&mut self) {
        // Unfinished (or the rename failed): nothing half-written stays behind.
        drop(self.conn.take());
        let _ = std::fs::remove_file(&self.temp);
    }
}

fn is_column_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !["id", "experimentid", "plannerid"].contains(&name.to_ascii_lowercase().as_str())
}

/// The machine's name (`/proc/sys/kernel/hostname`, else `unknown`).
pub fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".to_owned())
}

/// The CPU's model and the number of logical CPUs, from `/proc/cpuinfo` (None elsewhere).
pub fn cpu_info() -> Option<String> {
    let text = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let model = text
        .lines()
        .find_map(|l| {
            l.strip_prefix("model name")?
                .split_once(':')
                .map(|(_, m)| m.trim())
        })
        .unwrap_or("unknown model");
    let n = text.lines().filter(|l| l.starts_with("processor")).count();
    Some(format!("{model}, {n} logical CPUs"))
}

/// The current time as `YYYY-MM-DD HH:MM:SS` (UTC).
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    utc_date(secs)
}

/// `secs` after the Unix epoch as `YYYY-MM-DD HH:MM:SS` (UTC; Howard Hinnant's civil-from-days).
fn utc_date(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_civil_utc() {
        assert_eq!(utc_date(0), "1970-01-01 00:00:00");
        assert_eq!(utc_date(951_782_400), "2000-02-29 00:00:00");
        assert_eq!(utc_date(1_798_513_636), "2026-12-29 03:07:16");
    }

    #[test]
    fn column_names_are_plain_identifiers() {
        assert!(is_column_name("solution_length"));
        assert!(!is_column_name("solution length"));
        assert!(!is_column_name("id"));
        assert!(!is_column_name("1x"));
        assert!(!is_column_name("x;DROP"));
    }

    #[test]
    fn an_unfinished_writer_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("relay-arena-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("out.db");
        let mut w = ArenaWriter::create(&out).unwrap();
        let bad = Experiment {
            planners: vec![PlannerRuns {
                runs: vec![Run::default().with("no good", Value::Real(Some(1.0)))],
                ..Default::default()
            }],
            ..Default::default()
        };
        assert!(matches!(
            w.add_experiment(&bad),
            Err(ArenaError::BadProperty { .. })
        ));
        drop(w);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir(&dir).unwrap();
    }
}
