#!/usr/bin/env bash
# Cortex-M4F and Cortex-M7 instruction counts of the benchmark kernels under QEMU.
#   benchmarks/run_embedded.sh OUTDIR    → OUTDIR/embedded.json, OUTDIR/embedded.md (and raw outputs)
# Environment: TARGETS (default "cortex-m4 cortex-m7"), JOBS (default 2), BUILD_PREFIX (default build-,
# giving build-m4 and build-m7).
# Per kernel: instructions per call (SysTick under -icount, empty call subtracted: harness.cpp);
# text_bytes = code reachable from the kernel's wrapper through direct branches (objdump) and defined in
# the kernels' object, i.e. the rcac/Eigen code; runtime_bytes = the libgcc/libc/libm code it reaches
# (listed); stack_bytes = measured (painted stack, empty call subtracted); stack_static_bytes = the
# worst path of GCC's -fcallgraph-info=su call graph; heap_refs = malloc/free/new/delete/sbrk symbols
# in the linked image (must be 0).
# The deployable layers (core, control, autopilot: what a flight computer links) are also checked one
# by one on the Cortex-M4F: benchmarks/embedded/CMakeLists.txt compiles one object per layer with
# every header of the layer and explicit instantiations of its templates, from that layer's include
# roots only; an allocator among an object's undefined symbols fails the run (OUT/layers.txt). sim
# and analysis (HOST_ONLY_LAYERS) are host only and never built for Cortex-M.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${1:?usage: benchmarks/run_embedded.sh OUTDIR}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
scripts/deps.sh build embedded
JOBS=${JOBS:-2}
TARGETS=${TARGETS:-"cortex-m4 cortex-m7"}
HEAP_RE=' (malloc|free|calloc|realloc|_malloc_r|_free_r|_calloc_r|_realloc_r|_sbrk|_sbrk_r|_Znwj|_Znaj|_ZdlPv|_ZdaPv|_ZdlPvj|_ZdaPvj|_ZnwjRKSt9nothrow_t|_ZnajRKSt9nothrow_t|_ZnwjSt11align_val_t|_ZnajSt11align_val_t|_ZdlPvSt11align_val_t|_ZdaPvSt11align_val_t)$'
DEPLOYABLE_LAYERS="core control autopilot"
HOST_ONLY_LAYERS="sim analysis"
LAYERS_TARGET=cortex-m4  # the core the layer objects are built for
: >"$OUT/layers.txt"

rows=()
status=0
for target in $TARGETS; do
  short=${target#cortex-}
  build=${BUILD_PREFIX:-build-}$short
  cmake -S benchmarks/embedded -B "$build" -DCMAKE_TOOLCHAIN_FILE="$PWD/benchmarks/embedded/$target.cmake" >/dev/null
  cmake --build "$build" -j "$JOBS" >/dev/null
  elf="$build/rcac_bench_$target.elf"
  machine=$(sed -n 's/^set(RCAC_QEMU_MACHINE \(.*\))/\1/p' "benchmarks/embedded/$target.cmake")
  cpu=$(sed -n 's/^set(RCAC_QEMU_CPU \(.*\))/\1/p' "benchmarks/embedded/$target.cmake")
  raw="$OUT/raw-$target.txt"
  rc=0
  timeout 300 qemu-system-arm -machine "$machine" -cpu "$cpu" -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount shift=10,align=off,sleep=off \
    -kernel "$elf" >"$raw" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ] || ! grep -q '^END 0$' "$raw"; then
    echo "run_embedded: $target: the harness failed (exit $rc); see $raw" >&2
    status=1
  fi

  objs=$(find "$build" -name 'kernels*.cpp.obj' | sort)
  cis=$(find "$build" -name 'kernels*.cpp.ci' | sort)
  # shellcheck disable=SC2086
  arm-none-eabi-nm --defined-only $objs | awk 'NF == 3 {print $3}' | sort -u >"$OUT/defined-$target.txt"
  arm-none-eabi-nm -S -t d "$elf" | awk 'NF == 4 {print $4, $2 + 0}' >"$OUT/sizes-$target.txt"
  arm-none-eabi-objdump -d "$elf" | awk '
    /^[0-9a-f]+ <.*>:$/ { f = $2; gsub(/[<>:]/, "", f); next }
    f != "" && $0 ~ /\tb[a-z.]*\t/ && match($0, /<[^>]+>/) {
      t = substr($0, RSTART + 1, RLENGTH - 2); sub(/\+0x[0-9a-f]+$/, "", t)
      if (t != f) print f, t
    }' | sort -u >"$OUT/calls-$target.txt"
  arm-none-eabi-nm "$elf" | grep -E "$HEAP_RE" >"$OUT/heap-$target.txt" || true
  # shellcheck disable=SC2086
  arm-none-eabi-nm -u $objs | awk 'NF == 2 {print $2}' | sort -u >"$OUT/undefined-$target.txt"
  heap_refs=$(wc -l <"$OUT/heap-$target.txt")
  [ "$heap_refs" -eq 0 ] || { echo "run_embedded: $target: the image references the heap:" >&2; cat "$OUT/heap-$target.txt" >&2; status=1; }
  if [ "$target" = "$LAYERS_TARGET" ]; then
    for layer in $DEPLOYABLE_LAYERS; do
      obj=$(find "$build" -name "layer_$layer.cpp.obj")
      if [ -z "$obj" ]; then
        echo "run_embedded: $target: no object for the $layer layer" >&2; status=1; continue
      fi
      # Functions the object defines: 0 would make the check vacuous.
      functions=$(arm-none-eabi-nm --defined-only "$obj" | grep -c ' [TtWw] ' || true)
      arm-none-eabi-nm -u "$obj" | grep -E "$HEAP_RE" >"$OUT/heap-layer-$layer.txt" || true
      refs=$(wc -l <"$OUT/heap-layer-$layer.txt")
      echo "$target $layer functions=$functions heap_refs=$refs undefined: $(arm-none-eabi-nm -u "$obj" | awk '{print $2}' | tr '\n' ' ')" >>"$OUT/layers.txt"
      if [ "$refs" -ne 0 ] || [ "$functions" -eq 0 ]; then
        echo "run_embedded: $target: the $layer layer references the heap (or compiled to nothing):" >&2
        cat "$OUT/heap-layer-$layer.txt" >&2; status=1
      fi
    done
  fi

  # GCC's call graph (.ci): node stack sizes and edges, titles without the "file:" prefix of local symbols.
  awk '
    /^node:/ { t = $0; sub(/.*title: "/, "", t); sub(/".*/, "", t); sub(/^[^:]*:/, "", t)
               s = 0; if (match($0, /[0-9]+ bytes \(static\)/)) s = substr($0, RSTART, RLENGTH) + 0
               print "N", t, s }
    /^edge:/ { a = $0; sub(/.*sourcename: "/, "", a); sub(/".*/, "", a); sub(/^[^:]*:/, "", a)
               b = $0; sub(/.*targetname: "/, "", b); sub(/".*/, "", b); sub(/^[^:]*:/, "", b)
               print "E", a, b }' $cis >"$OUT/callgraph-$target.txt"

  {
    sed 's/^/DEF /' "$OUT/defined-$target.txt"
    sed 's/^/SIZE /' "$OUT/sizes-$target.txt"
    sed 's/^/CALL /' "$OUT/calls-$target.txt"
    sed 's/^/CG /' "$OUT/callgraph-$target.txt"
    grep -E '^(RESULT|CALIBRATION|CHECK)' "$raw"
  } | awk -v target="$target" -v heap="$heap_refs" -v jsonl="$OUT/rows-$target.jsonl" -v mdl="$OUT/rows-$target.md" '
    $1 == "DEF" { def[$2] = 1; next }
    $1 == "SIZE" { size[$2] += $3; next }
    $1 == "CALL" { nc[$2]++; callee[$2, nc[$2]] = $3; next }
    $1 == "CG" && $2 == "N" { own[$3] = $4; next }
    $1 == "CG" && $2 == "E" { ne[$3]++; cge[$3, ne[$3]] = $4; next }
    function worst(f,   i, m, w) {
      if (f in memo) return memo[f]
      memo[f] = own[f] + 0; m = 0
      for (i = 1; i <= ne[f]; ++i) { w = worst(cge[f, i]); if (w > m) m = w }
      memo[f] = own[f] + m; return memo[f]
    }
    $1 == "RESULT" {
      sym = $9
      delete seen; delete queue; qh = 1; qt = 1; queue[1] = sym; seen[sym] = 1
      while (qh <= qt) { f = queue[qh++]; for (i = 1; i <= nc[f]; ++i) { g = callee[f, i]; if (!(g in seen)) { seen[g] = 1; queue[++qt] = g } } }
      text = 0; rt = 0; libs = ""
      for (g in seen) { if (g in def) text += size[g]; else { rt += size[g]; libs = libs (libs == "" ? "" : " ") g } }
      ins = $11 / 10.0; mn = $12 / 10.0; mx = $13 / 10.0
      v = $7 == "-" ? "" : $7
      ipf = $8 > 0 ? sprintf("%.2f", ins / $8) : "null"
      printf "  {\"kernel\": \"%s\", \"impl\": \"%s\", \"target\": \"%s\", \"scalar\": \"%s\", \"n_theta\": %d, \"form\": \"%s\", \"variant\": \"%s\", \"flops\": %d, \"instructions\": %.1f, \"instructions_min\": %.1f, \"instructions_max\": %.1f, \"instructions_per_flop\": %s, \"text_bytes\": %d, \"runtime_bytes\": %d, \"runtime_functions\": \"%s\", \"stack_bytes\": %d, \"stack_static_bytes\": %d, \"heap_refs\": %d, \"symbol\": \"%s\", \"ok\": %s}\n", \
        $2, $3, target, $4, $5, $6, v, $8, ins, mn, mx, ipf, text, rt, libs, $14, worst(sym), heap, sym, $15 == 1 ? "true" : "false" > jsonl
      printf "| %s | %s | %s | %s | %d | %s | %s | %d | %.1f | %s | %d | %d | %d | %d |\n", target, $2, $3, $4, $5, $6, v, $8, ins, ipf == "null" ? "–" : ipf, text, rt, $14, worst(sym) > mdl
    }'
  rows+=("$OUT/rows-$target.jsonl")
done

{
  echo "["
  cat "${rows[@]}" | sed '$!s/$/,/'
  echo "]"
} >"$OUT/embedded.json"
{
  echo "| target | kernel | impl | scalar | lθ | form | variant | flops | instructions | instr/flop | text B | runtime B | stack B | stack (static) B |"
  echo "|---|---|---|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|"
  for target in $TARGETS; do cat "$OUT/rows-$target.md"; done
  echo
  echo "QEMU $(qemu-system-arm --version | head -1 | sed 's/.*version //'), $(arm-none-eabi-gcc --version | head -1)."
  for target in $TARGETS; do
    echo "$target: $(grep '^CHECK' "$OUT/raw-$target.txt" | sed 's/^CHECK //'); heap symbols in the image: $(wc -l <"$OUT/heap-$target.txt"); undefined in the kernels' objects: $(tr '\n' ' ' <"$OUT/undefined-$target.txt")"
  done
  echo
  echo "Deployable layers, each compiled alone (every header, templates explicitly instantiated), heap symbols referenced:"
  awk '{ sub(/^functions=/, "", $3); sub(/^heap_refs=/, "", $4); printf "%s %s: %s functions, %s heap symbols\n", $1, $2, $3, $4 }' "$OUT/layers.txt"
  echo "Host only, not built for Cortex-M: $HOST_ONLY_LAYERS."
} >"$OUT/embedded.md"
cat "$OUT/embedded.md"
exit $status
