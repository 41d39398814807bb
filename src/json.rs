//! The one writer of every `--json` output: JSON Lines, each line one envelope
//! `{"type": KIND, "data": {...}}` (snake_case field names), as `relay pddl --json` writes its
//! `task_plan` lines. Kinds: `planner`, `unsupported_planner` (`relay planners`), `motion`
//! (`relay joints`, `relay motion`), `bench_motion` and `bench_modes` (`relay bench motion`),
//! `validation` (`relay validate`), `ssg` (`relay ssg`), `plan` (`relay plan`), `bench_plan`
//! (`relay bench plan`), `meet_points` (`relay meetpoint`), `run` (`relay run`), `bench_grocery` (`relay bench grocery`),
//! `bench_meetpoint` (`relay bench meetpoint`).
use std::io::Write;

use serde::Serialize;

/// Writes `{"type": kind, "data": data}` and a newline to `out`.
pub fn line(out: &mut impl Write, kind: &str, data: impl Serialize) -> anyhow::Result<()> {
    let envelope = serde_json::json!({ "type": kind, "data": data });
    writeln!(out, "{envelope}")?;
    Ok(())
}
