#!/usr/bin/env bash
# The README's run command: builds the programs (quadcopter, rcac-replay, siso; Release, in
# build/ of the checkout) and runs `quadcopter` with the arguments given, in the caller's folder
# (so relative paths such as --log f.csv are the caller's). With none, it flies the order-2
# Hilbert mission on the X500 preset and prints J_r, J_omega, the mission's duration and the
# real-time factor.
#   scripts/run.sh [quadcopter options]        e.g. scripts/run.sh --alpha 0.5 --log flight.csv
#   scripts/run.sh experiment --out DIR ...    the experiment subcommand
# BUILD_DIR (relative to the checkout) and JOBS as for scripts/test.sh. Build messages go to
# stderr; the program's output is its own.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD_DIR:-build}
case "$BUILD" in /*) ;; *) BUILD="$ROOT/$BUILD" ;; esac
JOBS=${JOBS:-$(nproc)}
"$ROOT/scripts/deps.sh" run
# Tests and benchmarks are not configured: only the programs' dependencies are needed.
echo "run.sh: configuring $BUILD (Release, programs only)" >&2
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_TESTS=OFF \
  -DRCAC_BUILD_BENCHMARKS=OFF -DRCAC_BUILD_EXAMPLES=ON >/dev/null
echo "run.sh: building quadcopter, rcac-replay, siso with $JOBS jobs (a few minutes the first time)" >&2
if ! log=$(cmake --build "$BUILD" --target quadcopter rcac-replay siso -j "$JOBS" 2>&1); then
  echo "$log" >&2
  echo "run.sh: the build failed (output above)" >&2
  exit 1
fi
echo "run.sh: built $BUILD/examples/{quadcopter/quadcopter,replay/rcac-replay,siso/siso}" >&2
exec "$BUILD/examples/quadcopter/quadcopter" "$@"
