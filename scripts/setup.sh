#!/usr/bin/env bash
# Installs the Debian 12 packages Relay builds against, if any is missing (idempotent).
#   OMPL 1.5.2 (libompl-dev), Orocos KDL 1.5.1 (liborocos-kdl-dev), Eigen, libclang for bindgen,
#   pkg-config and a C++17 compiler; SQLite (libsqlite3-dev) for rusqlite's Planner Arena
#   databases, and OMPL's own ompl_benchmark_statistics (ompl-demos, with python3-matplotlib),
#   which tests/arena.rs runs on them; headless Chromium for `relay view --png` and the browser
#   test of the viewer (tests/view.rs; WebGL runs on the CPU, no GPU needed).
set -euo pipefail
packages=(libompl-dev liborocos-kdl-dev libeigen3-dev libclang-dev pkg-config g++ libsqlite3-dev ompl-demos chromium)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
    exit 0
fi
echo "setup: installing ${missing[*]}" >&2
if [ "$(id -u)" -eq 0 ]; then
    sudo=()
elif command -v sudo >/dev/null; then
    sudo=(sudo)
else
    echo "setup: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
fi
"${sudo[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
