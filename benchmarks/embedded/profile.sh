#!/usr/bin/env bash
# Where one kernel call's instructions go on a Cortex-M (docs/benchmarks.md "Where the autopilot's cycles and
# instructions go"): the harness image built with -g (same code: -g does not change GCC's output),
# run under qemu-system-arm with one instruction per translation block and an execution trace, then
# profile_trace.py averages the kernel's timed calls and attributes every executed instruction to
# its source (addr2line, inlining chain) and its class (objdump). On the Cortex-M7 the executed
# instruction streams also go through LLVM's Cortex-M7 scheduling model (llvm-mca, profile_trace.py
# --model): the cycle estimate of docs/benchmarks.md.
#   benchmarks/embedded/profile.sh OUTDIR [TARGET] [KERNEL] [SKIP]
# TARGET: cortex-m7 (default) or cortex-m4; KERNEL: a wrapper symbol (default kernel_autopilot_f, the
# whole adaptive autopilot step; its first variant is the all-loops-400Hz worst tick); SKIP: timed
# calls to pass over first (32 per variant: 32 profiles the autopilot's px4-schedule variant).
# Writes OUTDIR/profile-TARGET-KERNEL[-skipSKIP].md. Takes about a minute (the trace is ~400 MB,
# deleted after). TOP (default 25): rows per table.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${1:?usage: benchmarks/embedded/profile.sh OUTDIR [TARGET] [KERNEL] [SKIP]}
TARGET=${2:-cortex-m7}
KERNEL=${3:-kernel_autopilot_f}
SKIP=${4:-0}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
model=()
if [ "$TARGET" = cortex-m7 ]; then model=(--model); scripts/deps.sh build embedded model; else scripts/deps.sh build embedded; fi
build=${BUILD_DIR:-build-prof-${TARGET#cortex-}}
RCAC_ARM_DEBUG_INFO=1 cmake -S benchmarks/embedded -B "$build" \
  -DCMAKE_TOOLCHAIN_FILE="$PWD/benchmarks/embedded/$TARGET.cmake" >/dev/null
RCAC_ARM_DEBUG_INFO=1 cmake --build "$build" -j "${JOBS:-2}" >/dev/null
elf="$build/rcac_bench_$TARGET.elf"
machine=$(sed -n 's/^set(RCAC_QEMU_MACHINE \(.*\))/\1/p' "benchmarks/embedded/$TARGET.cmake")
cpu=$(sed -n 's/^set(RCAC_QEMU_CPU \(.*\))/\1/p' "benchmarks/embedded/$TARGET.cmake")
trace=$(mktemp -d)
trap 'rm -rf "$trace"' EXIT
timeout 900 qemu-system-arm -machine "$machine" -cpu "$cpu" -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -icount shift=10,align=off,sleep=off \
  -singlestep -d exec,nochain -D "$trace/exec.log" -kernel "$elf" >"$trace/run.txt" 2>&1
grep -q '^END 0$' "$trace/run.txt" || { echo "profile.sh: the harness failed; see its output:" >&2; cat "$trace/run.txt" >&2; exit 1; }
report="$OUT/profile-$TARGET-$KERNEL.md"
[ "$SKIP" = 0 ] || report="$OUT/profile-$TARGET-$KERNEL-skip$SKIP.md"
/usr/bin/python3 benchmarks/embedded/profile_trace.py "$trace/exec.log" "$elf" --kernel "$KERNEL" --skip "$SKIP" --top "${TOP:-25}" "${model[@]}" >"$report"
echo "profile.sh: $report"
