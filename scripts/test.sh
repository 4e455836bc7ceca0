#!/usr/bin/env bash
# Builds the library's tests and the programs they run, and runs them through CTest (the README's
# test command). Arguments go to ctest (e.g. -R quadcopter). BUILD_DIR (relative to the checkout,
# default build) and JOBS (default: the number of cores) as for scripts/run.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh test tune  # tune: tests/tune (scripts/tune.py on Optuna)
BUILD=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
# Explicit switches: scripts/run.sh shares build/ and configures it without tests.
echo "test.sh: configuring $BUILD (Release, tests and programs)" >&2
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_TESTS=ON -DRCAC_BUILD_EXAMPLES=ON \
  -DRCAC_BUILD_BENCHMARKS=OFF >/dev/null
echo "test.sh: building every test and program with $JOBS jobs (the first build takes several minutes)" >&2
cmake --build "$BUILD" -j "$JOBS"
echo "test.sh: running the tests (ctest -j $JOBS)" >&2
ctest --test-dir "$BUILD" --output-on-failure --no-tests=error -j "$JOBS" "$@"
