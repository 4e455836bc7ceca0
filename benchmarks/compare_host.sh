#!/usr/bin/env bash
# Host Google Benchmark times of two commits side by side.
#   benchmarks/compare_host.sh BASE [HEAD]   (HEAD defaults to HEAD)
# Builds rcac_bench of each commit in a temporary worktree and build directory (Release, the same
# flags: the project's own plus EXTRA_CXX_FLAGS), then runs the two executables interleaved,
# A B A B ... (ROUNDS rounds, each a run of REPS repetitions with
# --benchmark_report_aggregates_only), so that a change of the machine's load during the
# measurement falls on both sides alike. Prints a Markdown table on stdout: per benchmark the median
# CPU time of each side (the median of the rounds' medians), the ratio after/before, the
# coefficient of variation of each side (every repetition of every round pooled: within-run and
# between-round spread), and "within spread" when the ranges of the rounds' medians of the two sides
# overlap. A benchmark that exists on one side only is listed as such. The machine (CPU model,
# nproc, load average before and after) is printed above the table.
# Environment: ROUNDS (default 5), REPS (default 5), MIN_TIME (--benchmark_min_time, default 0.1),
# FILTER (--benchmark_filter, default all), JOBS (default 2), EXTRA_CXX_FLAGS, KEEP=1 keeps the
# temporary directory (its path is printed on stderr).
set -euo pipefail
cd "$(dirname "$0")/.."
BASE=${1:?usage: benchmarks/compare_host.sh BASE [HEAD]}
HEAD_REV=${2:-HEAD}
ROUNDS=${ROUNDS:-5}
REPS=${REPS:-5}
MIN_TIME=${MIN_TIME:-0.1}
JOBS=${JOBS:-2}
for v in ROUNDS REPS JOBS; do
  [[ ${!v} =~ ^[1-9][0-9]*$ ]] || { echo "compare_host.sh: $v must be a positive integer, got '${!v}'" >&2; exit 2; }
done
A=$(git rev-parse --verify --quiet "$BASE^{commit}") || { echo "compare_host.sh: BASE '$BASE' is not a commit" >&2; exit 2; }
B=$(git rev-parse --verify --quiet "$HEAD_REV^{commit}") || { echo "compare_host.sh: HEAD '$HEAD_REV' is not a commit" >&2; exit 2; }
command -v python3 >/dev/null || { echo "compare_host.sh: python3 is needed to join the results" >&2; exit 2; }

TMP=$(mktemp -d "${TMPDIR:-/tmp}/rcac-compare.XXXXXX")
cleanup() {
  for side in a b; do
    [[ -d "$TMP/src-$side" ]] && git worktree remove --force "$TMP/src-$side" >/dev/null 2>&1 || true
  done
  if [[ ${KEEP:-0} == 1 ]]; then echo "compare_host.sh: kept $TMP" >&2; else rm -rf "$TMP"; fi
}
trap cleanup EXIT

build() {  # side commit
  local side=$1 commit=$2
  git worktree add --detach "$TMP/src-$side" "$commit" >/dev/null 2>&1
  cmake -S "$TMP/src-$side" -B "$TMP/build-$side" -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_BENCHMARKS=ON \
    -DRCAC_BUILD_TESTS=OFF -DRCAC_BUILD_EXAMPLES=OFF -DCMAKE_CXX_FLAGS="${EXTRA_CXX_FLAGS:-}" >"$TMP/cmake-$side.log"
  cmake --build "$TMP/build-$side" -j "$JOBS" --target rcac_bench >"$TMP/build-$side.log" 2>&1 ||
    { echo "compare_host.sh: building rcac_bench of $commit failed ($TMP/build-$side.log):" >&2
      tail -20 "$TMP/build-$side.log" >&2; KEEP=1; exit 1; }
  [[ -x "$TMP/build-$side/benchmarks/rcac_bench" ]] ||
    { echo "compare_host.sh: $commit has no rcac_bench (Google Benchmark not found? scripts/deps.sh bench)" >&2; exit 1; }
}
echo "compare_host.sh: building $A and $B ($(date -u +%T))" >&2
build a "$A"
build b "$B"

LOAD_BEFORE=$(uptime | sed 's/.*load average: *//')
ARGS=(--benchmark_min_time="$MIN_TIME" --benchmark_repetitions="$REPS" --benchmark_report_aggregates_only=true
      --benchmark_format=json)
[[ -n ${FILTER:-} ]] && ARGS+=(--benchmark_filter="$FILTER")
for r in $(seq 1 "$ROUNDS"); do
  for side in a b; do
    echo "compare_host.sh: round $r/$ROUNDS, side $side ($(date -u +%T))" >&2
    "$TMP/build-$side/benchmarks/rcac_bench" "${ARGS[@]}" >"$TMP/$side-$r.json" 2>"$TMP/$side-$r.log"
  done
done
LOAD_AFTER=$(uptime | sed 's/.*load average: *//')

echo "- Machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), nproc $(nproc), $(uname -sr);" \
  "load average (1, 5, 15 min) $LOAD_BEFORE before the runs, $LOAD_AFTER after."
echo "- Before: $(git log -1 --format='%h (%cs)' "$A"); after: $(git log -1 --format='%h (%cs)' "$B")."
echo "- Command: \`ROUNDS=$ROUNDS REPS=$REPS MIN_TIME=$MIN_TIME benchmarks/compare_host.sh $BASE $HEAD_REV\`" \
  "(Release, CPU time; $ROUNDS interleaved rounds of $REPS repetitions per side)."
echo
python3 - "$TMP" "$ROUNDS" <<'EOF'
import json, math, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])

def load(side):
    """name -> list of (mean, median, stddev) per round, in ns (CPU time)."""
    out, order = {}, []
    scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
    for r in range(1, rounds + 1):
        with open(f"{tmp}/{side}-{r}.json") as f:
            doc = json.load(f)
        agg = {}
        for b in doc["benchmarks"]:
            if b.get("run_type") != "aggregate":
                continue
            name = b["run_name"]
            agg.setdefault(name, {})[b["aggregate_name"]] = b["cpu_time"] * scale[b.get("time_unit", "ns")]
        for name, a in agg.items():
            if name not in out:
                out[name] = []
                order.append(name)
            out[name].append((a["mean"], a["median"], a.get("stddev", 0.0)))
    return out, order

def median(xs):
    s = sorted(xs)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])

def pooled_cv(rows):
    # every repetition of every round: the within-round variance plus the spread of the rounds' means
    grand = sum(m for m, _, _ in rows) / len(rows)
    var = sum(sd * sd + (m - grand) ** 2 for m, _, sd in rows) / len(rows)
    return math.sqrt(var) / grand if grand > 0 else float("nan")

a, order_a = load("a")
b, order_b = load("b")
names = order_a + [n for n in order_b if n not in a]
print("| benchmark | before median ns | after median ns | after/before | cv before | cv after | |")
print("|---|---:|---:|---:|---:|---:|---|")
for n in names:
    if n not in b:
        print(f"| {n} | {median([m for _, m, _ in a[n]]):.1f} | – | – | {100 * pooled_cv(a[n]):.1f} % | – | before only |")
        continue
    if n not in a:
        print(f"| {n} | – | {median([m for _, m, _ in b[n]]):.1f} | – | – | {100 * pooled_cv(b[n]):.1f} % | after only |")
        continue
    ma, mb = [m for _, m, _ in a[n]], [m for _, m, _ in b[n]]
    overlap = min(ma) <= max(mb) and min(mb) <= max(ma)
    note = "within spread" if overlap else ("faster" if median(mb) < median(ma) else "slower")
    print(f"| {n} | {median(ma):.1f} | {median(mb):.1f} | {median(mb) / median(ma):.3f} | "
          f"{100 * pooled_cv(a[n]):.1f} % | {100 * pooled_cv(b[n]):.1f} % | {note} |")
print()
print('"within spread": the ranges of the rounds\' medians of the two sides overlap; "faster"/"slower": they do not.')
EOF
