#!/usr/bin/env bash
# The runs of docs/robustness.md: builds the quadcopter program (Release, in ${BUILD_DIR:-build})
# and runs scripts/robustness.py WHAT, which writes WHAT.md and WHAT.json into OUT_DIR.
#   scripts/robustness.sh faults|soak [OUT_DIR] [--duration S (soak)]   default OUT_DIR: build/robustness
# scripts/faults.sh and scripts/soak.sh are this with WHAT given.
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:?usage: scripts/robustness.sh faults|soak [OUT_DIR] [--duration S]}
out=${2:-build/robustness}
shift $(( $# < 2 ? $# : 2 ))
scripts/deps.sh run robustness
BUILD=${BUILD_DIR:-build}
# As scripts/run.sh: only the program's dependencies are needed.
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_TESTS=OFF -DRCAC_BUILD_BENCHMARKS=OFF \
  -DRCAC_BUILD_EXAMPLES=ON >/dev/null
cmake --build "$BUILD" --target quadcopter -j2 >/dev/null
"${PYTHON:-/usr/bin/python3}" scripts/robustness.py "$what" "$BUILD/examples/quadcopter/quadcopter" "$out" "$@"
