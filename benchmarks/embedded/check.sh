#!/usr/bin/env bash
# CI gate: builds the Cortex-M4F/M7 images, runs the QEMU instruction counts, and fails if
#   - any kernel's instructions per call grew more than 10% over benchmarks/embedded/baseline.json,
#   - a kernel of the baseline is missing or failed its own check (status not `updated`),
#   - an image references the heap (malloc/free/new/delete/sbrk), or the harness failed,
#   - the object of a deployable layer (core, control, autopilot; each compiled alone for the M4F
#     from its own include roots, run_embedded.sh) references the heap; sim and analysis are host
#     only and not built.
#   benchmarks/embedded/check.sh [OUTDIR]      (default: a temporary directory)
# To accept a deliberate change, rerun benchmarks/run_embedded.sh and commit its embedded.json as
# benchmarks/embedded/baseline.json, saying why in the commit.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${1:-$(mktemp -d)}
BASE=${BASELINE:-benchmarks/embedded/baseline.json}
rc=0
benchmarks/embedded/run_embedded.sh "$OUT" >/dev/null || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "embedded check: run_embedded.sh failed (harness failure, or a heap reference in an image or a layer); see $OUT" >&2
  exit 1
fi
# Rows are one JSON object per line; key = target/kernel/impl/scalar/n_theta/form/variant.
rowkey='
  function field(s, name,   r) {
    if (match(s, "\"" name "\": \"[^\"]*\"")) { r = substr(s, RSTART, RLENGTH); sub(/^[^:]*: "/, "", r); sub(/"$/, "", r); return r }
    if (match(s, "\"" name "\": [^,}]*")) { r = substr(s, RSTART, RLENGTH); sub(/^[^:]*: /, "", r); return r }
    return ""
  }
  function key(s) { return field(s, "target") "/" field(s, "kernel") "/" field(s, "impl") "/" field(s, "scalar") "/" field(s, "n_theta") "/" field(s, "form") "/" field(s, "variant") }'
awk "$rowkey"'
  FNR == 1 { file++ }
  !/"kernel"/ { next }
  file == 1 { base[key($0)] = field($0, "instructions") + 0; order[++n] = key($0); next }
  { now[key($0)] = field($0, "instructions") + 0; ok[key($0)] = field($0, "ok"); heap[key($0)] = field($0, "heap_refs") + 0 }
  END {
    bad = 0
    for (i = 1; i <= n; ++i) {
      k = order[i]
      if (!(k in now)) { printf "MISSING  %s (baseline %.1f)\n", k, base[k]; bad++; continue }
      if (ok[k] != "true") { printf "FAILED   %s (the kernel did not do what it measures)\n", k; bad++ }
      if (heap[k] != 0) { printf "HEAP     %s: the image references the heap\n", k; bad++ }
      if (now[k] > 1.10 * base[k]) { printf "GREW     %s: %.1f instructions, baseline %.1f (+%.0f%%)\n", k, now[k], base[k], 100 * (now[k] / base[k] - 1); bad++ }
      else if (now[k] < 0.90 * base[k]) printf "faster   %s: %.1f instructions, baseline %.1f (update the baseline)\n", k, now[k], base[k]
    }
    printf "embedded check: %d baseline rows, %d failures\n", n, bad
    exit bad > 0 ? 1 : 0
  }' "$BASE" "$OUT/embedded.json"
