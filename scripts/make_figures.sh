#!/usr/bin/env bash
# Makes every figure in docs/figures/ from quadcopter program logs (docs/quadcopter.md "Figures").
# Builds the program (scripts/run.sh), flies each flight, plots with scripts/plot_flight.py.
#   scripts/make_figures.sh            (BUILD_DIR, JOBS as for scripts/run.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh run plots
OUT=docs/figures
LOGS=$(mktemp -d)
trap 'rm -rf "$LOGS"' EXIT
mkdir -p "$OUT"
run() { scripts/run.sh "$@"; }
# Debian's python3-matplotlib is for the system interpreter (not a pyenv/venv python3 on PATH).
PY=${PYTHON:-/usr/bin/python3}

# The order-2 Hilbert mission on the default loop (x500-gz), default sensor noise, seed 1.
run --log "$LOGS/hilbert.csv"
"$PY" scripts/plot_flight.py mission "$LOGS/hilbert.csv" "$OUT/hilbert_mission.png"
# Hover step: 1 m up from hover at 10 m, default noise.
run --step z:-1 --duration 6 --log "$LOGS/step_z.csv"
"$PY" scripts/plot_flight.py step "$LOGS/step_z.csv" "$OUT/step_hover_z.png" z
# Attitude step: pitch 0.2 rad from hover (outer loops open), default noise.
run --step pitch:0.2 --duration 3 --log "$LOGS/step_pitch.csv"
"$PY" scripts/plot_flight.py step "$LOGS/step_pitch.csv" "$OUT/step_pitch.png" pitch
ls -l "$OUT"
