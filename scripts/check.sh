#!/usr/bin/env bash
# The test suite in another build: the same CTest run as scripts/test.sh.
#   scripts/check.sh sanitize   clang++ (SANITIZE_CXX=g++: GCC), -fsanitize=address,undefined (any
#                               report fails the test), -O1 with line tables; the library's tests
#                               (SANITIZE_ALL=1: every test executable)
#   scripts/check.sh clang      clang++ (Debian clang), Release, every test executable
# Build directories build-sanitize/ and build-clang/ (BUILD_DIR overrides); extra arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:?usage: scripts/check.sh sanitize|clang [ctest args]}
shift
JOBS=${JOBS:-$(nproc)}
case "$mode" in
  sanitize)
    CXX_SAN=${SANITIZE_CXX:-clang++}
    case "$CXX_SAN" in
      clang++*) scripts/deps.sh test clang; lines=-gline-tables-only ;;
      *) scripts/deps.sh test; lines=-g1 ;;
    esac
    BUILD=${BUILD_DIR:-build-sanitize}
    # -O1: the sanitizers' cost is in the run time; line tables only: enough for the reports' stack
    # traces (full -g nearly doubled the compile time); -fno-sanitize-recover: a UBSan report aborts.
    flags="-O1 $lines -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all"
    cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_COMPILER="$CXX_SAN" -DCMAKE_CXX_FLAGS="$flags" \
      -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DRCAC_BUILD_TESTS=ON -DRCAC_BUILD_EXAMPLES=ON \
      -DRCAC_BUILD_BENCHMARKS=OFF >/dev/null
    export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
    export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
    ;;
  clang)
    scripts/deps.sh test clang
    BUILD=${BUILD_DIR:-build-clang}
    cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DRCAC_BUILD_TESTS=ON \
      -DRCAC_BUILD_EXAMPLES=ON -DRCAC_BUILD_BENCHMARKS=OFF >/dev/null
    ;;
  *) echo "check.sh: unknown mode '$mode' (sanitize, clang)" >&2; exit 2 ;;
esac
if [ "$mode" = sanitize ] && [ -z "${SANITIZE_ALL:-}" ]; then
  # The library's own tests (RCAC_LIBRARY_TESTS in tests/CMakeLists.txt: the core, the control layer
  # and the closed loop through the vehicle layer), so that the stage stays within CI's time budget
  # on 2 cores; SANITIZE_ALL=1 builds and runs every test executable, the programs' tests included.
  # One target: make builds a list of targets given on its command line one after the other.
  cmake --build "$BUILD" -j "$JOBS" --target library_tests
  ctest --test-dir "$BUILD" --output-on-failure --no-tests=error -j "$JOBS" -L '^library$' "$@"
  exit 0
fi
cmake --build "$BUILD" -j "$JOBS"
ctest --test-dir "$BUILD" --output-on-failure --no-tests=error -j "$JOBS" "$@"
