#!/usr/bin/python3
"""docs/tuning.md's generalisation check: the tuned hyperparameter file (best.json) against the
paper's values (the program's defaults, paper.json) on the search's flight (400 s: the mission,
then a hover; gyro noise 0.05 rad/s; default signal path) with seeds the search did not use, and
on conditions it never flew; then docs/results.md's experiment flown with each file. A third set,
the tuned file without its pitch-rate deadzone (tuned_no_deadzone.json), tells what the tuned rate
loop does on its own. Writes into OUT (default docs/tuning): paper.json, tuned_no_deadzone.json,
generalisation.md, experiment_paper.md, experiment_tuned.md.

  scripts/tune_compare.py [--out docs/tuning] [--program build/examples/quadcopter/quadcopter]

The first condition is the search's own set (the settings stored in best.trial.json): there the
tuned file must score exactly the value the study recorded, which the script checks and writes.
"""
import argparse
import copy
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tune  # noqa: E402

HELD_OUT = [201, 202, 203, 204, 205, 206]   # the search: 101-103
# (name, changes to the search's settings). Every other setting is the search's.
CONDITIONS = [
    ("search set (seeds 101-103)", {}),
    ("held-out seeds", {"seeds": HELD_OUT}),
    ("gyro noise 0.1 rad/s (2x)", {"seeds": HELD_OUT, "gyro_noise": 0.1}),
    ("gust 1 m/s", {"seeds": HELD_OUT, "flight_args": ["--gust", "1"]}),
    ("constant gyro bias 0.02 rad/s pitch", {"seeds": HELD_OUT, "flight_args": ["--gyro-bias", "0,0.02,0"]}),
    ("800 s (hover twice as long)", {"seeds": HELD_OUT, "duration": 800.0}),
]
# docs/results.md's experiment (its deadzone widths come from each file); short CSV logs only.
EXPERIMENT = ["--alpha", "1,0.5", "--seeds", "1-5", "--duration", "400", "--gyro-noise", "0.05"]
LOGS = ["--log-every", "1000000", "--threads", "1"]


def mean(values):
    return sum(values) / len(values)


def rows(name, label, flights, alphas):
    out = []
    for alpha in alphas:
        fs = [f for f in flights if f["alpha"] == alpha]
        osc = sum(1 for f in fs if isinstance(f["oscillation"], dict) and f["oscillation"].get("detected"))
        crashed = sum(1 for f in fs if (f["unplanned_touchdowns"] or 0) > 0)
        failed = sum(1 for f in fs if f["failed"])
        out.append("| %s | %s | %g | %.4f | %.4f | %.4f | %d of %d | %d of %d | %d of %d | %.4f |" % (
            name, label, alpha, mean([f["J_r"] for f in fs]), mean([f["J_omega"] for f in fs]),
            mean([abs(f["pitch_gain_growth"] or 0.0) for f in fs]), osc, len(fs), crashed, len(fs),
            failed, len(fs), mean([f["score"] for f in fs])))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(tune.ROOT, "docs", "tuning"))
    ap.add_argument("--program", default="")
    a = ap.parse_args()
    files = {"paper": os.path.join(a.out, "paper.json"), "tuned": os.path.join(a.out, "best.json")}
    record = json.load(open(os.path.join(a.out, "best.trial.json")))
    search = tune.parser().parse_args(["score", files["tuned"], "--program", a.program])
    for key, value in record["settings"].items():
        setattr(search, key, value)
    q = tune.program_path(search)
    subprocess.run([q, "--write-rcac-config", files["paper"]], check=True)
    docs = {label: json.load(open(path)) for label, path in files.items()}
    bare = copy.deepcopy(docs["tuned"])
    bare["rate"]["pitch"]["deadzone"]["kind"] = "none"
    with open(os.path.join(a.out, "tuned_no_deadzone.json"), "w") as f:
        f.write(tune.config_text(bare))
    docs["tuned, no deadzone"] = bare
    t0 = time.time()
    lines = ["| condition | set | α | mean J_r [m] | mean J_ω [rad/s] | mean abs pitch_gain_growth | "
             "oscillating | crashed | failed | mean flight score |", "|---|---|---|---|---|---|---|---|---|---|"]
    objectives = []
    search_value = {}
    for name, changes in CONDITIONS:
        args = copy.copy(search)
        for key, value in changes.items():
            setattr(args, key, value)
        for label in docs:
            value, flights = tune.evaluate(args, docs[label])
            lines += rows(name, label, flights, args.alphas)
            objectives.append("| %s | %s | %.4f |" % (name, label, value))
            if not changes:
                search_value[label] = value
            print(lines[-1], flush=True)
    recorded = record["best"]["value"]
    same = search_value["tuned"] == recorded
    t1 = time.time()
    with open(os.path.join(a.out, "generalisation.md"), "w") as f:
        f.write("Written by scripts/tune_compare.py. Flights as in the search (settings of "
                "best.trial.json: %g s, gyro noise %g rad/s, alpha %s, float autopilot, default signal "
                "path) unless the condition says otherwise; held-out seeds %s. Per flight: "
                "*oscillating* = the summary's `oscillation.detected`, *crashed* = an unplanned "
                "touchdown, *failed* = scored %g by tune.py (a crash, non-finite command, more than "
                "%g m off the path, or a mission not completed); the flight score is the search's "
                "(J_r + %g J_ω + drift and oscillation penalties, or %g).\n\n" % (
                    search.duration, search.gyro_noise, ", ".join("%g" % x for x in search.alphas),
                    ", ".join(map(str, HELD_OUT)), tune.FAILED_PENALTY, search.max_position_error,
                    search.w_omega, tune.FAILED_PENALTY))
        f.write("\n".join(lines) + "\n\nObjective (mean flight score over both alphas):\n\n"
                "| condition | set | objective |\n|---|---|---|\n" + "\n".join(objectives) + "\n\n")
        f.write("Re-fly check: on the search set the tuned file scores %r; the study recorded %r "
                "for trial %d: %s.\n\n" % (search_value["tuned"], recorded, record["best"]["number"],
                                             "equal" if same else "NOT EQUAL"))
        f.write("%d flights in %.0f s wall time.\n" % (
            sum(len(docs) * len(search.alphas) * len(c.get("seeds", search.seeds)) for _, c in CONDITIONS),
            t1 - t0))
    if not same:
        sys.exit("tune_compare.py: the tuned file scores %r on the search set, the study recorded %r"
                 % (search_value["tuned"], recorded))
    # The same experiment without a file (the program's defaults, the paper's values and the width
    # rule's widths, fixed as a file's are, and the rate loop's plausibility gate on, which a file's
    # flights do not have): its runs against paper.json's tell whether the gate acted in any of them.
    defaults, _ = experiment(q, ["--dz-width", "fixed"])
    for label, path in files.items():
        runs, text = experiment(q, ["--rcac-config", path])
        with open(os.path.join(a.out, "experiment_%s.md" % label), "w") as dst:
            dst.write(text)
            if label == "paper":
                # Each run's "fly" arguments name the file or the default widths: not results.
                same_runs = ([{k: v for k, v in r.items() if k != "fly"} for r in runs] ==
                             [{k: v for k, v in r.items() if k != "fly"} for r in defaults])
                dst.write("\nThe same experiment without --rcac-config (the program's defaults, "
                          "--dz-width fixed: the same values with the rate loop's plausibility gate "
                          "on): %s.\n" % (
                              "every run's results (summary.json) identical to the last bit"
                              if same_runs else "the runs DIFFER"))


def experiment(q, extra):
    """(runs of summary.json, summary.md headed by its command) of one experiment."""
    tmp = tempfile.mkdtemp(prefix="rcac_tune_exp_")
    try:
        t = time.time()
        cmd = [q, "experiment", "--out", tmp] + EXPERIMENT + LOGS + extra
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if r.returncode not in (0, 3):
            sys.exit("tune_compare.py: %s: %s" % (" ".join(cmd), r.stderr))
        runs = json.load(open(os.path.join(tmp, "summary.json")))["runs"]
        with open(os.path.join(tmp, "summary.md")) as src:
            text = ("`quadcopter experiment %s` (scripts/tune_compare.py; %.0f s wall time)\n\n"
                    % (" ".join(EXPERIMENT + LOGS + [os.path.basename(x) for x in extra]),
                       time.time() - t)) + src.read()
        return runs, text
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
