#!/usr/bin/env bash
# Builds the library's tests and runs them through CTest (the README's test command).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh test tune  # tune: tests/tune (scripts/tune.py on Optuna)
BUILD=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
# Explicit switches: scripts/run.sh shares build/ and configures it without tests.
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_TESTS=ON -DRCAC_BUILD_EXAMPLES=ON \
  -DRCAC_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$BUILD" -j "$JOBS"
ctest --test-dir "$BUILD" --output-on-failure --no-tests=error -j "$JOBS" "$@"
