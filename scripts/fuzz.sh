#!/usr/bin/env bash
# The fuzz targets of tests/fuzz (tests/fuzz/README.md) under libFuzzer with ASan and UBSan (clang):
# each runs FUZZ_SECONDS (default 40; the targets side by side) from its committed corpus and the
# inputs that once failed.
#   scripts/fuzz.sh [TARGET ...]     (default: updater maps replay)
# A failing input is left in build-fuzz/ (BUILD_DIR) and named on stderr: add it to
# tests/fuzz/regressions/TARGET/ with the fix, so that CTest replays it from then on.
# FUZZ_MERGE=1 also merges the new coverage into tests/fuzz/corpus/TARGET (to commit).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh build clang
BUILD=${BUILD_DIR:-build-fuzz}
SECONDS_EACH=${FUZZ_SECONDS:-40}
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(updater maps replay)
mkdir -p "$BUILD"
eigen=$(pkg-config --cflags eigen3 2>/dev/null || echo -I/usr/include/eigen3)
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
       -Iinclude -Iexamples -Itests/fuzz $eigen)
pids=()
for t in "${targets[@]}"; do
  [ -f "tests/fuzz/fuzz_$t.cpp" ] || { echo "fuzz.sh: no target '$t'" >&2; exit 2; }
  clang++ "${flags[@]}" "tests/fuzz/fuzz_$t.cpp" -o "$BUILD/fuzz_$t" & pids+=($!)
done
for p in "${pids[@]}"; do wait "$p"; done
# The targets run side by side (each for FUZZ_SECONDS of wall time), then their results are read.
run_one() {
  local t=$1 work="$BUILD/corpus-$1"
  mkdir -p "$work" "tests/fuzz/corpus/$t" "tests/fuzz/regressions/$t"
  rm -f "$BUILD"/failed-"$t"-*
  "$BUILD/fuzz_$t" -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$BUILD/failed-$t-" "$work" "tests/fuzz/corpus/$t" "tests/fuzz/regressions/$t" \
    >"$BUILD/fuzz-$t.log" 2>&1
}
echo "fuzz.sh: ${targets[*]} for ${SECONDS_EACH}s each, side by side" >&2
pids=()
for t in "${targets[@]}"; do run_one "$t" & pids+=($!); done
status=0
for i in "${!targets[@]}"; do
  t=${targets[$i]}
  if ! wait "${pids[$i]}"; then
    echo "fuzz.sh: $t FAILED; see $BUILD/fuzz-$t.log, input: $(ls "$BUILD"/failed-"$t"-* 2>/dev/null | head -1)" >&2
    tail -30 "$BUILD/fuzz-$t.log" >&2
    status=1
    continue
  fi
  echo "fuzz.sh: $t passed: $(grep -E "^stat::number_of_executed_units" "$BUILD/fuzz-$t.log" | awk '{print $2}') inputs" >&2
  if [ "${FUZZ_MERGE:-0}" = 1 ]; then
    "$BUILD/fuzz_$t" -merge=1 "tests/fuzz/corpus/$t" "$BUILD/corpus-$t" >/dev/null 2>&1
  fi
done
exit $status
