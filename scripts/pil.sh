#!/usr/bin/env bash
# Processor-in-the-loop flights (docs/benchmarks.md "Processor in the loop"): the reference plant,
# sensors and mission on the host (quadcopter fly --pil), the float autopilot compiled for the
# Cortex-M (benchmarks/embedded/pil) under QEMU with -icount, one sensor sample in and one rotor
# command out per tick.
#   scripts/pil.sh OUT [--short] [--seed N] [--fault "FLAGS"] [--targets "cortex-m7 cortex-m4"]
#                      [--program QUADCOPTER] [--no-profile] [--figure PNG]
# Flies, per target: the order-2 mission with the fixed gains and with the adaptive autopilot, a
# hover stretch (adaptive, 20 s) and the mission with a fault (adaptive; default a fault-table row,
# --gyro-spike pitch,20,30), each
#   * on the flown image (GCC's default -ffp-contract=fast: fused multiply-adds): the instruction
#     count of every tick (OUT/ticks-TARGET-FLIGHT.csv) and the flight's summary;
#   * on the same image built with -ffp-contract=off (OUT/ticks-TARGET-FLIGHT-nofma.csv): the
#     arithmetic the host's float autopilot does, for the bit-for-bit comparison;
# and the host alone (quadcopter fly --float, OUT/host-FLIGHT.json) for J_r and J_omega; and
# newlib's float libm against the host's (benchmarks/embedded/pil/libm_probe.py, OUT/libm-TARGET.md). On the
# Cortex-M7 each flight's worst tick is replayed alone from the image's own state
# (--pil-replay-tick) under QEMU's execution log and handed to profile_trace.py --model (llvm-mca's
# Cortex-M7 model at 480 MHz): OUT/profile-FLIGHT.md, and so is the worst airborne tick but the
# first (OUT/profile-FLIGHT-air.md; a take-off and the first tick re-initialise every loop). pil_report.py then writes OUT/pil.md and
# OUT/pil.json, and with --figure PNG the figure (instructions per tick over the flight, Cortex-M7;
# docs/figures/pil_ticks.png is `scripts/pil.sh OUT --figure docs/figures/pil_ticks.png`).
# --short (the CTest entry pil:short): 3 s of the mission, fixed and adaptive, on the Cortex-M7;
# pil_report.py --check then fails unless every tick was counted, the replayed worst tick repeats
# the flight's count and command, the commands agree with the host's as pil_report.py states, and
# J_r, J_omega agree. Exits 77 (CTest's skip) when qemu-system-arm or arm-none-eabi-g++ is missing.
# Environment: BUILD_PREFIX (default build-: build-pil-m7, build-pil-m7-nofma, build-pil-host), JOBS.
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { echo "usage: scripts/pil.sh OUT [--short] [--seed N] [--fault \"FLAGS\"] [--targets \"cortex-m7 cortex-m4\"] [--program QUADCOPTER] [--no-profile] [--figure PNG]" >&2; exit 2; }
[ $# -ge 1 ] || usage
OUT=$1; shift
case "$OUT" in -*) usage ;; esac
figure=(); short=0; seed=1; fault="--gyro-spike pitch,20,30"; targets="cortex-m7 cortex-m4"; program=""; profile=1
while [ $# -gt 0 ]; do
  case "$1" in
    --short) short=1; targets="cortex-m7" ;;
    --seed) [ $# -ge 2 ] || usage; seed=$2; shift
            [[ "$seed" =~ ^[0-9]+$ ]] || { echo "pil.sh: --seed: '$seed' is not a non-negative integer" >&2; exit 2; } ;;
    --fault) [ $# -ge 2 ] || usage; fault=$2; shift ;;
    --targets) [ $# -ge 2 ] || usage; targets=$2; shift
               for t in $targets; do [ -f "benchmarks/embedded/$t.cmake" ] || { echo "pil.sh: --targets: no toolchain file benchmarks/embedded/$t.cmake" >&2; exit 2; }; done ;;
    --program) [ $# -ge 2 ] || usage; program=$2; shift
               [ -x "$program" ] || { echo "pil.sh: --program: $program is not an executable" >&2; exit 2; } ;;
    --no-profile) profile=0 ;;
    --figure) [ $# -ge 2 ] || usage; figure=(--figure "$(realpath -m "$2")"); shift
              [ -d "$(dirname "${figure[1]}")" ] || { echo "pil.sh: --figure: no folder $(dirname "${figure[1]}")" >&2; exit 2; } ;;
    *) echo "pil.sh: unknown option '$1'" >&2; usage ;;
  esac
  shift
done
for tool in qemu-system-arm arm-none-eabi-g++; do
  command -v "$tool" >/dev/null || { echo "pil.sh: $tool not found (scripts/deps.sh embedded): skipped" >&2; exit 77; }
done
if [ "$profile" = 1 ] && [[ " $targets " == *" cortex-m7 "* ]] && ! command -v llvm-mca >/dev/null; then
  echo "pil.sh: llvm-mca not found (scripts/deps.sh model): no cycle estimate" >&2; profile=0
fi
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
# A run's files only (a flight not flown this time must not be reported from an older run).
rm -f "$OUT"/ticks-*.csv "$OUT"/pil-*.json "$OUT"/pil-*.txt "$OUT"/host-*.json "$OUT"/wall-*.txt \
  "$OUT"/profile-*.md "$OUT"/replay-* "$OUT"/libm-*.md "$OUT"/flights.txt

PREFIX=${BUILD_PREFIX:-build-}
JOBS=${JOBS:-2}

if [ -z "$program" ]; then
  cmake -S . -B "${PREFIX}pil-host" -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_TESTS=OFF -DRCAC_BUILD_EXAMPLES=ON >/dev/null
  cmake --build "${PREFIX}pil-host" -j "$JOBS" --target quadcopter >/dev/null
  program="${PREFIX}pil-host/examples/quadcopter/quadcopter"
fi

# The flights: name, then quadcopter flags.
declare -A flights
if [ "$short" = 1 ]; then
  names="fixed adaptive"
  flights[fixed]="--controller fixed --duration 3"
  flights[adaptive]="--controller adaptive --duration 3"
else
  names="fixed adaptive hover fault"
  flights[fixed]="--controller fixed"
  flights[adaptive]="--controller adaptive"
  flights[hover]="--controller adaptive --step z:0 --duration 20"
  flights[fault]="--controller adaptive $fault"
fi
common=(--float --seed "$seed" -q --allow-incomplete)

# The images: the flown one (-g for profile_trace.py's source lines; -g does not change the code)
# and the one without contraction.
image() {  # target variant -> path of the ELF
  local target=$1 variant=$2 build="${PREFIX}pil-${1#cortex-}${2:+-$2}"
  if [ "$variant" = nofma ]; then
    cmake -S benchmarks/embedded -B "$build" -DCMAKE_TOOLCHAIN_FILE="$PWD/benchmarks/embedded/$target.cmake" \
      -DRCAC_PIL_FP_CONTRACT=off >/dev/null
  else
    RCAC_ARM_DEBUG_INFO=1 cmake -S benchmarks/embedded -B "$build" \
      -DCMAKE_TOOLCHAIN_FILE="$PWD/benchmarks/embedded/$target.cmake" >/dev/null
  fi
  cmake --build "$build" -j 1 --target "rcac_pil_$target.elf" >/dev/null
  echo "$build/rcac_pil_$target.elf"
}

: >"$OUT/flights.txt"
for name in $names; do
  echo "$name: quadcopter fly ${flights[$name]} ${common[*]}" >>"$OUT/flights.txt"
  # shellcheck disable=SC2086
  "$program" fly ${flights[$name]} "${common[@]}" --summary "$OUT/host-$name.json"
done
for target in $targets; do
  machine=$(sed -n 's/^set(RCAC_QEMU_MACHINE \(.*\))/\1/p' "benchmarks/embedded/$target.cmake")
  cpu=$(sed -n 's/^set(RCAC_QEMU_CPU \(.*\))/\1/p' "benchmarks/embedded/$target.cmake")
  # Both images at once (one compiler each).
  image "$target" "" >"$OUT/.image-flown" & job=$!
  image "$target" nofma >"$OUT/.image-nofma"
  wait "$job"
  flown=$(realpath "$(cat "$OUT/.image-flown")")
  nofma=$(cat "$OUT/.image-nofma")
  rm -f "$OUT/.image-flown" "$OUT/.image-nofma"
  # The image holds the autopilot layers only: no allocator (docs/embedded.md "Proving there is no heap").
  for elf in "$flown" "$nofma"; do
    if arm-none-eabi-nm "$elf" | grep -Eq ' (malloc|free|calloc|realloc|_sbrk|_sbrk_r|_Znwj|_Znaj|_ZdlPv|_ZdaPv)$'; then
      echo "pil.sh: $elf references the heap" >&2
      exit 1
    fi
  done
  pil=(--pil-machine "$machine" --pil-cpu "$cpu")
  # Newlib's float libm against the host's, on the functions the autopilot calls.
  probe_build="${PREFIX}pil-${target#cortex-}-nofma"
  cmake --build "$probe_build" -j "$JOBS" --target "rcac_libm_probe_$target.elf" >/dev/null
  /usr/bin/python3 benchmarks/embedded/pil/libm_probe.py "$probe_build/rcac_libm_probe_$target.elf" \
    "$machine" "$cpu" >"$OUT/libm-$target.md"
  for name in $names; do
    for variant in flown nofma; do
      elf=$flown; tag=""
      [ "$variant" = flown ] || { elf=$nofma; tag="-nofma"; }
      start=$(date +%s.%N)
      # shellcheck disable=SC2086
      "$program" fly ${flights[$name]} "${common[@]}" --pil "$elf" "${pil[@]}" \
        --pil-ticks "$OUT/ticks-$target-$name$tag.csv" --summary "$OUT/pil-$target-$name$tag.json" \
        2>"$OUT/pil-$target-$name$tag.txt"
      end=$(date +%s.%N)
      echo "$start $end" | awk '{printf "%.2f\n", $2 - $1}' >"$OUT/wall-$target-$name$tag.txt"
      cat "$OUT/pil-$target-$name$tag.txt" >&2
    done
    if [ "$profile" = 1 ] && [ "$target" = cortex-m7 ]; then
      # The worst tick of the flown image, and the worst airborne tick but the first (a take-off
      # and the first tick re-initialise every loop), each replayed alone under the execution log.
      worst=$(awk -F, 'NR > 1 && $3 > m { m = $3; k = $1 } END { print k }' "$OUT/ticks-$target-$name.csv")
      air=$(awk -F, 'NR > 2 && $5 == 0 && prev == 0 && $3 > m { m = $3; k = $1 } NR > 1 { prev = $5 } END { print k }' \
        "$OUT/ticks-$target-$name.csv")
      for which in worst air; do
        tick=$worst; [ "$which" = worst ] || tick=$air
        [ -n "$tick" ] || continue
        stem="$OUT/replay-$name${which/worst/}"
        [ "$which" = worst ] || stem="$OUT/replay-$name-air"
        # shellcheck disable=SC2086
        "$program" fly ${flights[$name]} "${common[@]}" --pil "$flown" "${pil[@]}" \
          --pil-replay-tick "$tick" --pil-replay "$stem.bin" 2>/dev/null
        run=$(mktemp -d)
        cp "$stem.bin" "$run/pil.in"
        (cd "$run" && timeout 600 qemu-system-arm -machine "$machine" -cpu "$cpu" -nographic -monitor none \
          -serial none -semihosting-config enable=on,target=native -icount shift=10,align=off,sleep=off \
          -singlestep -d exec,nochain -D exec.log -kernel "$flown")
        od -An -tu4 -v "$run/pil.out" | tr -s ' \n' '\n\n' | sed '/^$/d' >"$stem.out"
        kernel=pil_step_adaptive
        [ "$name" != fixed ] || kernel=pil_step_fixed
        /usr/bin/python3 benchmarks/embedded/profile_trace.py "$run/exec.log" "$flown" --kernel "$kernel" \
          --calls 1 --model --top 12 >"${stem/replay-/profile-}.md"
        echo "$tick" >"$stem.tick"
        rm -rf "$run" "$stem.bin"
      done
    fi
  done
done
check=()
[ "$short" = 0 ] || check=(--check)
# shellcheck disable=SC2086
/usr/bin/python3 scripts/pil_report.py "$OUT" --flights $names --targets $targets "${check[@]}" "${figure[@]}"
