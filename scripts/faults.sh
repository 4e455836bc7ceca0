#!/usr/bin/env bash
# The fault table of docs/robustness.md: builds the quadcopter program (Release, in
# ${BUILD_DIR:-build}) and runs scripts/robustness.py faults, which writes faults.md and faults.json.
#   scripts/faults.sh [OUT_DIR]      default OUT_DIR: build/robustness
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/robustness}
shift || true
scripts/deps.sh run robustness
BUILD=${BUILD_DIR:-build}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_EXAMPLES=ON >/dev/null
cmake --build "$BUILD" --target quadcopter -j2 >/dev/null
"${PYTHON:-/usr/bin/python3}" scripts/robustness.py faults "$BUILD/examples/quadcopter/quadcopter" "$out" "$@"
