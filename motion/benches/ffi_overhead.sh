#!/usr/bin/env bash
# Side-by-side measurement of the cost of planning through Relay's wrapper against a native
# C++ program calling the same OMPL with the same validity test, on shared/bench/synthetic7d.json.
#
#   motion/benches/ffi_overhead.sh [PLANNER] [RUNS] [ROUNDS]
#
# Runs both ROUNDS times, alternating, RUNS solves each, and prints every JSON line plus the
# ratio of the medians (Rust / C++) over all rounds. Not part of the test suite.
set -euo pipefail
cd "$(dirname "$0")/../.."
planner=${1:-RRTConnect}
runs=${2:-200}
rounds=${3:-3}
problem=${PROBLEM:-motion/benches/data/synthetic7d.json}
out=${CARGO_TARGET_DIR:-target}/ffi-bench
mkdir -p "$out"
cargo build --release -q -p motion --example synthetic7d
g++ -O3 -DNDEBUG -std=c++17 motion/benches/native_synthetic7d.cpp \
    $(pkg-config --cflags ompl | sed 's/-std=c++14//') -lompl -o "$out/native_synthetic7d"
rust="${CARGO_TARGET_DIR:-target}/release/examples/synthetic7d"
: >"$out/rust.jsonl"
: >"$out/native.jsonl"
for r in $(seq "$rounds"); do
    "$out/native_synthetic7d" "$problem" "$planner" "$runs" "$r" 1.0 | tee -a "$out/native.jsonl"
    "$rust" --problem "$problem" --planner "$planner" --runs "$runs" --seed "$r" | tee -a "$out/rust.jsonl"
done
python3 - "$out/rust.jsonl" "$out/native.jsonl" <<'PY'
import json, statistics, sys
rust = [json.loads(l) for l in open(sys.argv[1])]
native = [json.loads(l) for l in open(sys.argv[2])]
def med(rows, key): return statistics.median(r[key] for r in rows)
for key in ("median_ms", "p95_ms", "median_wall_ms"):
    print(f"{key}: rust {med(rust, key):.3f} native {med(native, key):.3f} ratio {med(rust, key) / med(native, key):.3f}")
print(f"checks_per_s: rust {med(rust, 'checks_per_s'):.0f} native {med(native, 'checks_per_s'):.0f} ratio {med(rust, 'checks_per_s') / med(native, 'checks_per_s'):.3f}")
PY
