#!/usr/bin/env bash
# The README's run command: builds the `quadcopter` program only (Release, in build/) and runs it
# with the arguments given. With none, it flies the order-2 Hilbert mission on the X500 preset
# and prints J_r, J_omega, the mission's duration and the real-time factor.
#   scripts/run.sh [quadcopter options]        e.g. scripts/run.sh --alpha 0.5 --log flight.csv
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh run
BUILD=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
# Tests and benchmarks are not configured: only the program's dependencies are needed.
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_TESTS=OFF -DRCAC_BUILD_BENCHMARKS=OFF \
  -DRCAC_BUILD_EXAMPLES=ON >/dev/null
cmake --build "$BUILD" --target quadcopter -j "$JOBS" >/dev/null
exec "$BUILD/examples/quadcopter/quadcopter" "$@"
