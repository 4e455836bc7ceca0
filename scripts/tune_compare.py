#!/usr/bin/python3
"""docs/tuning.md's generalisation check: the tuned hyperparameter file against the paper's values
(the program's defaults) on seeds and conditions the search did not use, over the whole mission,
and the paper's five-configuration experiment flown with each. Writes into OUT (default
docs/tuning): paper.json, generalisation.md, experiment_paper.md, experiment_tuned.md.

  scripts/tune_compare.py [--out docs/tuning] [--program build/examples/quadcopter/quadcopter]
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tune  # noqa: E402

# Conditions of the check: (name, extra quadcopter flags). Seeds 201-206 (the search: 101-103).
CONDITIONS = [
    ("held-out seeds", ""),
    ("gyro noise 0.02 rad/s (2x)", "--gyro-noise 0.02"),
    ("gust 1 m/s", "--gust 1"),
    ("constant gyro bias 0.02 rad/s pitch", "--gyro-bias 0,0.02,0"),
]
SEEDS = [201, 202, 203, 204, 205, 206]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(tune.ROOT, "docs", "tuning"))
    ap.add_argument("--program", default="")
    ap.add_argument("--experiment-seeds", default="1-3", help="the experiment's seed list")
    a = ap.parse_args()
    files = {"paper": os.path.join(a.out, "paper.json"), "tuned": os.path.join(a.out, "best.json")}
    base = tune.parser().parse_args(["score", "x", "--program", a.program])
    q = tune.program_path(base)
    subprocess.run([q, "--write-rcac-config", files["paper"]], check=True)
    lines = ["| condition | set | mean J_r [m] | mean J_omega [rad/s] | mean abs pitch_gain_growth | "
             "oscillations | objective | failed flights |", "|---|---|---|---|---|---|---|---|"]
    for name, flags in CONDITIONS:
        for label, path in files.items():
            args = tune.parser().parse_args(
                ["score", path, "--program", a.program, "--duration", "0",
                 "--seeds", ",".join(map(str, SEEDS)), "--flight-args", flags])
            doc = tune.json.load(open(path))
            value, flights = tune.evaluate(args, doc)
            jr = sum(f["J_r"] for f in flights) / len(flights)
            jw = sum(f["J_omega"] for f in flights) / len(flights)
            nf = sum(1 for f in flights if f["failed"])
            growth = sum(abs(f["pitch_gain_growth"] or 0.0) for f in flights) / len(flights)
            osc = sum(1 for f in flights if isinstance(f["oscillation"], dict) and f["oscillation"].get("detected"))
            lines.append("| %s | %s | %.4f | %.4f | %.4f | %d | %.4f | %d of %d |" % (
                name, label, jr, jw, growth, osc, value, nf, len(flights)))
            print(lines[-1], flush=True)
    with open(os.path.join(a.out, "generalisation.md"), "w") as f:
        f.write("Whole mission, alpha 1 and 0.5, seeds %s, float autopilot; objective as in the search "
                "(mean J_r + J_omega + penalties).\n\n" % ", ".join(map(str, SEEDS)))
        f.write("\n".join(lines) + "\n")
    for label, path in files.items():
        tmp = tempfile.mkdtemp(prefix="rcac_tune_exp_")
        try:
            cmd = [q, "experiment", "--out", tmp, "--seeds", a.experiment_seeds, "--threads", "1",
                   "--rcac-config", path]
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            if r.returncode not in (0, 3):
                sys.exit("tune_compare.py: %s: %s" % (" ".join(cmd), r.stderr))
            shutil.copy(os.path.join(tmp, "summary.md"), os.path.join(a.out, "experiment_%s.md" % label))
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
