#!/usr/bin/env bash
# Opens a `relay bench motion scenarios/panda_shelves.toml --arena` database in Planner Arena
# itself (the Python app, PyPI package plannerarena 1.0.1, in a venv under target/): its
# load_database, then its performance page's status bar chart and time / solution-length box
# plots, saved as PNGs in target/plannerarena/. Not run by CI (it downloads the app and its
# dependencies, ~200 MB, from PyPI); tests/arena.rs runs Planner Arena's queries and OMPL's
# ompl_benchmark_statistics in CI.
#   scripts/plannerarena-check.sh [QUERIES]
set -euo pipefail
cd "$(dirname "$0")/.."
queries="${1:-20}"
out=target/plannerarena
venv=target/plannerarena-venv
mkdir -p "$out"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q plannerarena==1.0.1
fi
cargo build -q --bin relay
target/debug/relay bench motion scenarios/panda_shelves.toml --planner RRTConnect --planner RRT \
    --queries "$queries" --time-limit 0.5 --checks 1000 --seed 1 --arena "$out/shelves.db"
"$venv/bin/python" - "$out" <<'PY'
import sys
import polars as pl
from plannerarena import performance
from plannerarena.database import load_database

out = sys.argv[1]
d = load_database(f"{out}/shelves.db")
assert d["problem_names"] == ["panda_shelves"], d["problem_names"]
assert d["parameters"] == [], d["parameters"]
for a in ["time", "solved", "solution length", "status"]:
    assert a in d["attributes"], (a, d["attributes"])
runs = d["runs"]
print(runs.group_by("planner").agg(pl.len(), pl.col("solved").mean(), pl.col("time").median()))
status = d["enums"].filter(pl.col("name") == "status")
performance.enums_plot(runs, status, "").save(f"{out}/status.png", verbose=False)
performance.boxplot(runs, "time", "", "o", False).save(f"{out}/time.png", verbose=False)
performance.boxplot(runs, "solution length", "", "o", False).save(
    f"{out}/solution_length.png", verbose=False
)
print(f"Planner Arena read {out}/shelves.db; plots in {out}/")
PY
