#!/usr/bin/env bash
# Host per-step cost: Google Benchmark times and callgrind instruction counts of every kernel
# of benchmarks/suite.hpp and of the baseline, joined with the analytic flop counts.
#   benchmarks/run_host.sh OUTDIR      → OUTDIR/host.json, OUTDIR/host.md (and the raw outputs)
# Environment: BUILD_DIR (default build-bench), JOBS (default 2), MIN_TIME (Google Benchmark
# --benchmark_min_time, default 0.2 s), REPS (repetitions, median reported; default 3), EXTRA_CXX_FLAGS
# (added to the project's flags, e.g. "-mavx2 -mfma" with BUILD_DIR=build-bench-avx2; valgrind runs
# AVX2/FMA code, not AVX-512, so never -march=native on an AVX-512 machine).
# Also the closed-loop real-time factor of a 60 s mission (rcac_rtf, one thread pinned to one core
# with taskset when available): rows kernel closed_loop_60s, variant fixed / adaptive.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:?usage: benchmarks/run_host.sh OUTDIR}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
scripts/deps.sh build bench
BUILD=${BUILD_DIR:-build-bench}
JOBS=${JOBS:-2}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_BENCHMARKS=ON -DRCAC_BUILD_TESTS=OFF \
  -DRCAC_BUILD_EXAMPLES=OFF -DCMAKE_CXX_FLAGS="${EXTRA_CXX_FLAGS:-}" >/dev/null
cmake --build "$BUILD" -j "$JOBS" --target rcac_bench rcac_icount rcac_rtf >/dev/null

# 1. Instructions per call: callgrind, collection on only around each timed call (icount_host.cpp).
rm -rf "$OUT/callgrind" && mkdir -p "$OUT/callgrind"
valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file="$OUT/callgrind/cg.out" \
  "$BUILD/benchmarks/rcac_icount" >"$OUT/icount_cases.txt" 2>"$OUT/callgrind/valgrind.log"
for f in "$OUT"/callgrind/cg.out.*; do
  awk '/^desc: Trigger: Client Request: /{t=$5} /^summary:/{s=$2} END{print t, s}' "$f"
done >"$OUT/icount_totals.txt"

# 2. Times: Google Benchmark, median of REPS repetitions, CPU time in ns.
"$BUILD/benchmarks/rcac_bench" --benchmark_min_time="${MIN_TIME:-0.2}" --benchmark_repetitions="${REPS:-3}" \
  --benchmark_report_aggregates_only=true --benchmark_format=csv >"$OUT/host_bench.csv" 2>"$OUT/host_bench.log"

# 3. Real-time factor of the 60 s closed-loop mission, one thread on one core.
PIN=()
command -v taskset >/dev/null && PIN=(taskset -c 0)
"${PIN[@]}" "$BUILD/benchmarks/rcac_rtf" "${RTF_REPS:-5}" >"$OUT/rtf.txt"

# 4. Join: per case, instructions = (Ir(case) − Ir(case0)) / calls; ns = median CPU time.
{
  echo "MACHINE $(lscpu | sed -n 's/^Model name: *//p' | head -1) / $(nproc) cores / $(uname -sr)"
  cat "$OUT/icount_totals.txt" | sed 's/^/TOTAL /'
  cat "$OUT/icount_cases.txt"
  # one row per case: the _median aggregate, or the only run when REPS=1
  grep '^"' "$OUT/host_bench.csv" | grep -v -E '_(mean|stddev|cv)"' | sed 's/^/BENCH /'
  cat "$OUT/rtf.txt"
} | awk -v json="$OUT/host.json" -v md="$OUT/host.md" '
  $1 == "MACHINE" { sub(/^MACHINE /, ""); machine = $0; next }
  $1 == "TOTAL" { total[$2] = $3; next }
  $1 == "CASE" {
    key = $3 "/" $4 "/" $5 "/" $6 "/" $7 "/" $8
    order[++n] = key; idx[key] = $2; kernel[key] = $3; impl[key] = $4; scalar[key] = $5; nth[key] = $6
    form[key] = $7; variant[key] = $8; flops[key] = $9; symbol[key] = $10; calls[key] = $11; ok[key] = $12
    next
  }
  $1 == "BENCH" {
    split($2, f, ","); name = f[1]; gsub(/"/, "", name); sub(/_median$/, "", name); ns[name] = f[4]; next
  }
  $1 == "RTF" { nr++; rv[nr] = $2; rns[nr] = $3; rticks[nr] = $4; rmin[nr] = $5; rmax[nr] = $6; rerr[nr] = $7; next }
  END {
    empty_ir = total["case0"] / calls[order[1]]
    printf "[\n" > json
    print "| kernel | impl | scalar | lθ | form | variant | flops | ns | instructions | instr/flop | baseline/rcac (ns) |" > md
    print "|---|---|---|---:|---|---|---:|---:|---:|---:|---:|" > md
    first = 1
    for (i = 1; i <= n; ++i) {
      k = order[i]
      if (kernel[k] == "empty") { overhead_ns = ns[k]; continue }
      ins = (total["case" idx[k]] / calls[k]) - empty_ir
      ipf = flops[k] > 0 ? sprintf("%.2f", ins / flops[k]) : "null"
      base = "baseline/" scalar[k] "/" nth[k] "/" form[k] "/" variant[k]
      bk = kernel[k] "/" base
      ratio = (impl[k] == "rcac" && kernel[k] == "rcac_step" && (bk in ns) && ns[k] > 0) ? sprintf("%.1f", ns[bk] / ns[k]) : "null"
      v = variant[k] == "-" ? "" : variant[k]
      if (!first) printf ",\n" > json
      first = 0
      printf "  {\"kernel\": \"%s\", \"impl\": \"%s\", \"target\": \"host\", \"scalar\": \"%s\", \"n_theta\": %d, \"form\": \"%s\", \"variant\": \"%s\", \"flops\": %d, \"ns\": %.2f, \"instructions\": %.1f, \"instructions_per_flop\": %s, \"baseline_over_rcac_ns\": %s, \"symbol\": \"%s\", \"all_updated\": %s}", \
        kernel[k], impl[k], scalar[k], nth[k], form[k], v, flops[k], ns[k], ins, ipf, ratio, symbol[k], ok[k] ? "true" : "false" > json
      printf "| %s | %s | %s | %d | %s | %s | %d | %.1f | %.0f | %s | %s |\n", kernel[k], impl[k], scalar[k], nth[k], form[k], v, flops[k], ns[k], ins, ipf == "null" ? "–" : ipf, ratio == "null" ? "–" : ratio > md
    }
    for (i = 1; i <= nr; ++i) {
      rtf = 60.0e9 / rns[i]
      printf ",\n  {\"kernel\": \"closed_loop_60s\", \"impl\": \"rcac\", \"target\": \"host\", \"scalar\": \"float\", \"n_theta\": %d, \"form\": \"%s\", \"variant\": \"%s\", \"flops\": 0, \"ns\": %.0f, \"ns_min\": %.0f, \"ns_max\": %.0f, \"ticks\": %d, \"ns_per_tick\": %.1f, \"real_time_factor\": %.0f, \"final_position_error_m\": %s}", \
        rv[i] == "adaptive" ? 18 : 0, rv[i] == "adaptive" ? "two-row" : "-", rv[i], rns[i], rmin[i], rmax[i], rticks[i], rns[i] / rticks[i], rtf, rerr[i] > json
    }
    printf "\n]\n" > json
    if (nr > 0) {
      print "\n| closed loop, 60 s Hilbert mission | ticks (400 Hz) | wall ms (median) | min–max ms | µs per tick | real-time factor |" > md
      print "|---|---:|---:|---|---:|---:|" > md
      for (i = 1; i <= nr; ++i)
        printf "| %s | %d | %.1f | %.1f–%.1f | %.2f | %.0f× |\n", rv[i], rticks[i], rns[i] / 1e6, rmin[i] / 1e6, rmax[i] / 1e6, rns[i] / rticks[i] / 1e3, 60.0e9 / rns[i] > md
    }
    printf "\nMachine: %s. ns: median CPU time of Google Benchmark repetitions, including the wrapper call (empty call: %.1f ns). instructions: callgrind, per call, empty-call calibration (%.0f) subtracted.\n", machine, overhead_ns, empty_ir > md
  }'
cat "$OUT/host.md"
