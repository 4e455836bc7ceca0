#!/usr/bin/env bash
# The paper's experiment on the reference plant, as reported in docs/results.md: builds the
# quadcopter program, flies the nine configurations (fixed, the paper's four adaptive ones, and
# the adaptive autopilot without deadzone plus each drift protection) for alpha 1 and 0.5 and
# seeds 1-5, 400 s each on the default signal path, and makes the figures (logs of seed 1 only),
# the margin figures (margin_a1.00.png, margin_a0.50.png) included.
#   scripts/experiment.sh [RESULTS_DIR [FIG_DIR]]
# Defaults: RESULTS_DIR=build/experiment (logs, summary.json, summary.md),
#           FIG_DIR=docs/figures/results.
set -euo pipefail
cd "$(dirname "$0")/.."
results=${1:-build/experiment}
figs=${2:-docs/figures/results}
scripts/deps.sh run plots
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DRCAC_BUILD_TESTS=OFF -DRCAC_BUILD_BENCHMARKS=OFF -DRCAC_BUILD_EXAMPLES=ON >/dev/null
cmake --build build --target quadcopter -j2
# The settings of docs/results.md: the deadzones at the width rule's fixed widths (the defaults:
# N1 s 0.15, N2 s1 0.15 a 1000, N3 s1 0.15 s2 0.3 rad/s).
build/examples/quadcopter/quadcopter experiment --out "$results" \
  --alpha 1,0.5 --seeds 1-5 --duration 400 --gyro-noise 0.05 --dz-width fixed \
  --log-every 8 --log-seeds 1
# Debian's python3 (where python3-matplotlib is), not one earlier on PATH.
"${PYTHON:-/usr/bin/python3}" scripts/plot_experiment.py "$results" --out "$figs"
# The margin figure: seed 1's drifting total pitch-rate K_p against the loop's stability limit
# (quadcopter margin on the same default signal path; docs/signal_path.md section 3).
for a in 1.00 0.50; do
  "${PYTHON:-/usr/bin/python3}" scripts/plot_margin.py build/examples/quadcopter/quadcopter "$results" \
    --alpha "$a" --seed 1 --out "$figs/margin_a$a.png"
done
echo "experiment.sh: results in $results, figures in $figs"
