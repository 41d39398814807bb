#!/usr/bin/env bash
# Instructions per certified single-arm query (plan + certify, examples/plan_certify.rs),
# counted by valgrind's callgrind: deterministic for a seed, so two builds can be compared
# on a shared, noisy machine where wall-clock medians move by 10%.
#
#   scripts/instructions-per-query.sh scenarios/panda_shelves.toml 30
#
# Needs valgrind (apt-get install valgrind). The scene's set-up is counted once with 0
# queries and taken off.
set -euo pipefail
scenario=${1:?usage: $0 SCENARIO [QUERIES]}
n=${2:-30}
cargo build --release --quiet --example plan_certify
bin=${CARGO_TARGET_DIR:-target}/release/examples/plan_certify
count() {
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$scenario" "$1" 2>&1 \
        | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
setup=$(count 0)
total=$(count "$n")
echo "$scenario: $(( (total - setup) / n )) instructions per query ($n queries)"
