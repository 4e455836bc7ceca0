#!/usr/bin/env bash
# rcac-replay's throughput and memory on a multi-GB log: generates a CSV of SIZE_GB GiB (default 2;
# a fraction such as 0.25 is allowed) into a temporary folder (removed at the end, with the
# replay's output), replays it (double and --float, lθ = 2, the flown
# rate-loop settings), and prints rows per second and the peak resident memory (GNU time's
# "Maximum resident set size") of each run. The tool streams, so the peak must not grow with SIZE_GB.
#   benchmarks/replay_stream.sh [SIZE_GB]        (BUILD_DIR as for scripts/run.sh; JOBS build jobs, 2)
# Results and the commands that made them: docs/benchmarks.md "Replaying a multi-GB log".
# Needs /usr/bin/time (Debian package time: scripts/deps.sh timing, called below).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SIZE_GB=${1:-2}
if ! target=$(awk -v g="$SIZE_GB" 'BEGIN { if (g !~ /^[0-9]*\.?[0-9]+$/ || g + 0 <= 0) exit 1;
                                            printf "%.0f", g * 1024 * 1024 * 1024 }'); then
  echo "replay_stream.sh: SIZE_GB must be a positive number of GiB (e.g. 2 or 0.5), got '$SIZE_GB'" >&2
  exit 2
fi
BUILD=${BUILD_DIR:-build}
case "$BUILD" in /*) ;; *) BUILD="$ROOT/$BUILD" ;; esac
"$ROOT/scripts/deps.sh" run timing
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_EXAMPLES=ON >/dev/null
cmake --build "$BUILD" --target rcac-replay -j "${JOBS:-2}" >/dev/null
REPLAY="$BUILD/examples/replay/rcac-replay"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
# A block of 100,000 distinct rows (z, phi_0, phi_1, u_prev: an error, its integral, the previous
# control), repeated until the file reaches SIZE_GB.
awk 'BEGIN { srand(1); i = 0; u = 0;
             for (k = 0; k < 100000; ++k) { e = 0.1 * sin(k / 50.0) + 0.01 * (rand() - 0.5);
               i += e * 0.0025; if (i > 0.3) i = 0.3; if (i < -0.3) i = -0.3;
               printf "%.9g,%.9g,%.9g,%.9g\n", e, e, i, u; u = 0.05 * e } }' >"$TMP/block.csv"
echo "z,phi_0,phi_1,u_prev" >"$TMP/log.csv"
block=$(stat -c %s "$TMP/block.csv")
reps=$(( (target + block - 1) / block ))
for _ in $(seq "$reps"); do cat "$TMP/block.csv"; done >>"$TMP/log.csv"
rows=$(( reps * 100000 ))
bytes=$(stat -c %s "$TMP/log.csv")
echo "log: $rows rows, $bytes bytes"
for precision in "" "--float"; do
  /usr/bin/time -v "$REPLAY" --filter=0,-10 --p0 1.1e-3 --ru 0.1 --normalize erf --nu 1.1 $precision \
    --output "$TMP/out.csv" "$TMP/log.csv" 2>"$TMP/time.txt"
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, t, ":"); s = 0;
                                                for (j = 1; j <= n; ++j) s = s * 60 + t[j]; print s }' "$TMP/time.txt")
  rss=$(awk -F': ' '/Maximum resident set size/ { print $2 }' "$TMP/time.txt")
  counts=$(grep '^rcac-replay:' "$TMP/time.txt")
  awk -v r="$rows" -v w="$wall" -v m="$rss" -v p="${precision:-double}" -v b="$bytes" \
    'BEGIN { printf "%-8s %.3g rows/s, %.0f MB/s of input, %.1f s, peak RSS %.1f MB\n", p, r / w, b / w / 1e6, w, m / 1024 }'
  echo "         $counts"
  rm -f "$TMP/out.csv"
done
