#!/usr/bin/env bash
# Installs the Debian packages a task needs, only those that are missing.
#   scripts/deps.sh build|test|run|plots|robustness|bench|embedded|model|tune|postgres|clang|docs ...
set -euo pipefail

pkgs=()
for what in "$@"; do
  case "$what" in
    build)    pkgs+=(cmake make g++ libeigen3-dev) ;;
    test)     pkgs+=(cmake make g++ libeigen3-dev catch2 libcli11-dev nlohmann-json3-dev pkgconf) ;;  # pkgconf: the install test's pkg-config
    run)      pkgs+=(cmake make g++ libeigen3-dev libcli11-dev nlohmann-json3-dev) ;;
    plots)    pkgs+=(python3 python3-matplotlib python3-numpy) ;;
    robustness) pkgs+=(python3) ;;  # scripts/robustness.py (faults.sh, soak.sh)
    bench)    pkgs+=(libbenchmark-dev valgrind) ;;
    embedded) pkgs+=(gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm) ;;
    model)    pkgs+=(llvm) ;;  # llvm-mca: the Cortex-M7 cycle model of profile.sh
    timing)   pkgs+=(time) ;;  # /usr/bin/time -v: peak memory of benchmarks/replay_stream.sh
    tune)     pkgs+=(python3 python3-optuna python3-cmaes python3-matplotlib python3-numpy python3-sklearn) ;;  # scripts/tune.py (sklearn: Optuna's fANOVA importances)
    postgres) pkgs+=(postgresql python3-psycopg2) ;;  # tune.py --storage postgresql://, scripts/ci_postgres.sh
    clang)    pkgs+=(clang libclang-rt-14-dev) ;;  # scripts/check.sh clang, scripts/fuzz.sh (libFuzzer, sanitizers)
    docs)     pkgs+=(doxygen) ;;  # scripts/docs.sh: the API reference
    *) echo "deps.sh: unknown set '$what' (build, test, run, plots, robustness, bench, embedded, model, tune, postgres, clang, docs, timing)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "deps.sh: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
