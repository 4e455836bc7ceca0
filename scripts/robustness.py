#!/usr/bin/env python3
"""Fault table and one-hour soak of the quadcopter program (docs/robustness.md).

    robustness.py faults PROGRAM OUT_DIR    fault table: faults.md, faults.json
    robustness.py soak PROGRAM OUT_DIR [--duration S]   soak: soak.md, soak.json

PROGRAM is the built quadcopter program (scripts/faults.sh and scripts/soak.sh build it). Every
number in the output comes from the program's own JSON summary or decimated CSV log; nothing here
simulates. Flights run two at a time.
"""
import argparse
import concurrent.futures as cf
import csv
import json
import math
import os
import subprocess
import sys

# Columns of the fault table: the configurations compared (program flags).
# The paper's configuration: every protection the program adds switched off.
def paper(gate="off", att_box="0", rate_box="0"):
    return ["--controller", "adaptive", "--gate", gate, "--dz-att", "0", "--att-box", att_box,
            "--rate-box", rate_box, "--cascade-hold", "off"]


PAPER = paper()
CONFIGS = [
    ("fixed", ["--controller", "fixed"]),
    ("adaptive (paper)", PAPER),
    ("paper + gate", paper(gate="on")),
    ("paper + boxes", paper(att_box="4", rate_box="0.2")),
    ("adaptive (default)", ["--controller", "adaptive"]),
]

# Rows: the faults (order-2 mission, fault at t = 30 s, mid-leg).
FAULTS = [
    ("none", []),
    ("pitch gyro spike 20 rad/s, 1 sample", ["--gyro-spike", "pitch,20,30"]),
    ("pitch gyro spike 1000 rad/s, 1 sample", ["--gyro-spike", "pitch,1000,30"]),
    ("pitch gyro spike 20 rad/s, 10 samples", ["--gyro-spike", "pitch,20,30,10"]),
    ("gyro burst sigma 2 rad/s, 2 s", ["--gyro-burst", "2,30,32"]),
    ("pitch gyro NaN, 1 s", ["--sensor-nan", "gyro-q,30,31"]),
    ("pitch gyro NaN, 3 s", ["--sensor-nan", "gyro-q,30,33"]),
    ("attitude NaN, 1 s", ["--sensor-nan", "attitude,30,31"]),
    ("pitch gyro stuck, 1 s", ["--sensor-stuck", "gyro-q,30,31"]),
    ("attitude stuck, 1 s", ["--sensor-stuck", "attitude,30,31"]),
    ("gyro bias step 0.1 rad/s pitch", ["--gyro-bias-step", "0,0.1,0,30"]),
]

# The rotor cap sweep: rotor 0 capped at beta from t = 30 s.
BETAS = [0.7, 0.65, 0.6, 0.575, 0.55, 0.525, 0.5, 0.45, 0.4]


def fly(program, args):
    # --allow-incomplete: a flight the fault keeps from completing is a result here, not an error.
    out = subprocess.run([program, *args, "--summary", "-", "-q", "--allow-incomplete"],
                         capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit("robustness.py: %s %s failed: %s" % (program, " ".join(args), out.stderr.strip()))
    return json.loads(out.stdout)


def cell(s):
    keep = ("J_r", "J_omega", "max_position_error_m", "unplanned_touchdowns",
            "first_unplanned_touchdown_s", "max_impact_speed_mps", "completed")
    return {k: s[k] for k in keep}


def survived(c):
    return c["unplanned_touchdowns"] == 0


def text(c):
    if not survived(c):
        return "**crash** %.1f s, %.1f m/s" % (c["first_unplanned_touchdown_s"], c["max_impact_speed_mps"])
    return "%.3f / %.2f" % (c["J_r"], c["max_position_error_m"])


def faults(program, out_dir):
    jobs = {}
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        for fname, fargs in FAULTS:
            for cname, cargs in CONFIGS:
                jobs[(fname, cname)] = ex.submit(fly, program, cargs + fargs)
        for beta in BETAS:
            for cname, cargs in CONFIGS:
                jobs[("beta %g" % beta, cname)] = ex.submit(
                    fly, program, cargs + ["--rotor-fault", "0,%g,30" % beta])
    res = {k: cell(v.result()) for k, v in jobs.items()}
    names = [c for c, _ in CONFIGS]
    md = ["Order-2 Hilbert mission (X500, double, seed 1, gyro sigma 0.01 rad/s), fault at t = 30 s.",
          "Cell: J_r (m) / max position error (m) when the vehicle stayed in the air; **crash**: first",
          "unplanned touchdown time and the largest impact speed.", "",
          "| fault | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for fname, _ in FAULTS:
        md.append("| %s | %s |" % (fname, " | ".join(text(res[(fname, c)]) for c in names)))
    md += ["", "Rotor 0 capped at beta x max thrust from t = 30 s (commands peak at 0.69 without a fault):",
           "", "| beta | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for beta in BETAS:
        md.append("| %g | %s |" % (beta, " | ".join(text(res[("beta %g" % beta, c)]) for c in names)))
    md += ["", "Largest cap at which each configuration is lost (crash, or max error above 5 m):", ""]
    lost = {}
    for c in names:
        bad = [b for b in BETAS if not survived(res[("beta %g" % b, c)])
               or res[("beta %g" % b, c)]["max_position_error_m"] > 5.0]
        lost[c] = max(bad) if bad else None
        md.append("- %s: %s" % (c, "beta = %g" % lost[c] if bad else "not lost down to %g" % BETAS[-1]))
    nominal = nominal_cost(program)
    md += [""] + nominal["md"]
    sweep = attitude_gain_sweep(program, os.path.join(out_dir, "gq"))
    md += [""] + sweep["md"]
    hold = cascade_hold_effect(program, out_dir)
    md += [""] + hold["md"]
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "faults.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    table = {"configs": dict(CONFIGS), "faults": dict(FAULTS), "betas": BETAS, "lost_at_beta": lost,
             "nominal": nominal["runs"], "attitude_gain_sweep": sweep["runs"],
             "cascade_hold": hold["runs"],
             "cells": [{"fault": k[0], "config": k[1], **v} for k, v in res.items()]}
    with open(os.path.join(out_dir, "faults.json"), "w") as f:
        json.dump(table, f, indent=2)
    print("\n".join(md))


# The soak: a long hover (step flight of size 0: hover at 10 m) and the order-6 mission.
SOAK_CONFIGS = [
    ("fixed", ["--controller", "fixed"]),
    ("adaptive (paper)", PAPER),
    ("paper + n1 (3 sigma) on pitch rate", PAPER + ["--deadzone", "n1", "--dz-s", "0.15"]),
    ("adaptive (default)", ["--controller", "adaptive"]),
]
SOAK_FLIGHTS = [("hover", ["--step", "x:0"]), ("order-6 mission", ["--order", "6"])]
SOAK_COLUMNS = ["th_att_pitch", "th_rate_pitch_p", "th_rate_pitch_i", "th_vel_x_p", "th_vel_x_i",
                "th_pos_x", "P_rate_pitch_trace", "P_rate_pitch_min_eig", "P_att_pitch"]


def soak_one(program, args, log, duration):
    s = fly(program, args + ["--duration", str(duration), "--gyro-noise", "0.05", "--log", log,
                             "--log-every", "400"])
    rows = list(csv.DictReader(open(log)))
    windows = 6
    span = duration / windows
    out = {"summary": cell(s), "windows": []}
    for w in range(windows):
        sel = [r for r in rows if w * span <= float(r["t"]) < (w + 1) * span]
        e = [float(r["wy_sp"]) - float(r["wy"]) for r in sel]
        last = sel[-1]
        out["windows"].append({"t_end": (w + 1) * span,
                               "pitch_rate_error_rms": math.sqrt(sum(x * x for x in e) / len(e)),
                               **{c: float(last[c]) for c in SOAK_COLUMNS}})
    os.remove(log)
    return out


def soak(program, out_dir, duration):
    os.makedirs(out_dir, exist_ok=True)
    jobs = {}
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        for fname, fargs in SOAK_FLIGHTS:
            for cname, cargs in SOAK_CONFIGS:
                log = os.path.join(out_dir, "soak_%d_%d.csv" % (len(jobs), os.getpid()))
                jobs[(fname, cname)] = ex.submit(soak_one, program, cargs + fargs, log, duration)
    res = {k: v.result() for k, v in jobs.items()}
    md = ["%g s, gyro sigma 0.05 rad/s, X500, double, seed 1. Values at the end of each sixth of the"
          " flight (the log keeps one sample per second); pitch-rate error RMS over that sixth (true"
          " rates, rad/s). After an unplanned touchdown the vehicle takes off again and RCAC restarts"
          " from theta0." % duration, ""]
    for fname, _ in SOAK_FLIGHTS:
        for cname, _ in SOAK_CONFIGS:
            r = res[(fname, cname)]
            s = r["summary"]
            md += ["### %s, %s" % (fname, cname), "",
                   "J_r %.4f m, max error %.3f m, unplanned touchdowns %d%s." % (
                       s["J_r"], s["max_position_error_m"], s["unplanned_touchdowns"],
                       ", the first at %.0f s" % s["first_unplanned_touchdown_s"]
                       if s["unplanned_touchdowns"] else ""), "",
                   "| t (s) | rate err RMS | " + " | ".join(SOAK_COLUMNS) + " |",
                   "|---|---|" + "---|" * len(SOAK_COLUMNS)]
            for w in r["windows"]:
                md.append("| %g | %.3f | %s |" % (w["t_end"], w["pitch_rate_error_rms"],
                                                  " | ".join("%.4g" % w[c] for c in SOAK_COLUMNS)))
            md.append("")
    with open(os.path.join(out_dir, "soak.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    with open(os.path.join(out_dir, "soak.json"), "w") as f:
        json.dump({"duration_s": duration,
                   "runs": [{"flight": k[0], "config": k[1], **v} for k, v in res.items()]}, f, indent=2)
    print("\n".join(md))


# What the protections cost without a fault: the paper's configuration against the default on
# the order-2 mission (seeds 1-3, alpha 1 and 0.5) and on the experiment's 400 s flight (float,
# gyro sigma 0.05: mission, then hover, where the paper's gains drift).
NOMINAL = [("mission, alpha 1", ["--alpha", "1"]), ("mission, alpha 0.5", ["--alpha", "0.5"]),
           ("400 s, sigma 0.05, float, alpha 1",
            ["--alpha", "1", "--duration", "400", "--gyro-noise", "0.05", "--float"])]
NOMINAL_SEEDS = [1, 2, 3]


def nominal_cost(program):
    cfgs = [("adaptive (paper)", PAPER), ("adaptive (default)", ["--controller", "adaptive"])]
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        jobs = {(f, c, sd): ex.submit(fly, program, ca + fa + ["--seed", str(sd)])
                for f, fa in NOMINAL for c, ca in cfgs for sd in NOMINAL_SEEDS}
    runs = [{"flight": k[0], "config": k[1], "seed": k[2], **cell(v.result()),
             "oscillation": v.result()["oscillation"]["detected"]} for k, v in jobs.items()]
    md = ["Without a fault (seeds %s; cell: J_r (m) / J_omega (rad/s) per seed, or **crash**):"
          % ", ".join(map(str, NOMINAL_SEEDS)), "",
          "| flight | " + " | ".join(c for c, _ in cfgs) + " |", "|---|" + "---|" * len(cfgs)]
    for f, _ in NOMINAL:
        cells = []
        for c, _ in cfgs:
            rs = [r for r in runs if r["flight"] == f and r["config"] == c]
            cells.append(", ".join(("%.4f / %.4f%s" % (r["J_r"], r["J_omega"],
                                                      " (osc.)" if r["oscillation"] else ""))
                                   if survived(r) else "**crash** %.0f s" % r["first_unplanned_touchdown_s"]
                                   for r in rs))
        md.append("| %s | %s |" % (f, " | ".join(cells)))
    return {"md": md, "runs": runs}


# The attitude loop's gain limit: G_q's adaptive part frozen at theta (theta0 = theta, P0 1e-30,
# the other loops' adaptation off) adds theta to the fixed proportional gain 6.5; order-2
# mission, gyro sigma 0.05, 120 s.
GQ_THETAS = [4, 8, 12, 16, 20, 24, 28]


def attitude_gain_sweep(program, tmp_dir):
    os.makedirs(tmp_dir, exist_ok=True)
    base = json.loads(subprocess.run([program, "--write-rcac-config", "-"], capture_output=True,
                                     text=True, check=True).stdout)
    runs = []
    for th in GQ_THETAS:
        doc = json.loads(json.dumps(base))
        for loop in ("position", "velocity", "rate"):
            for ax in doc[loop].values():
                ax["enabled"] = False
        for ax in doc["attitude"].values():
            ax["updater"]["theta0"] = [float(th)]
            ax["updater"]["p0"] = 1e-30
        path = os.path.join(tmp_dir, "gq_%g.json" % th)
        with open(path, "w") as f:
            json.dump(doc, f)
        s = fly(program, ["--rcac-config", path, "--duration", "120", "--gyro-noise", "0.05"])
        runs.append({"theta": th, **cell(s), "oscillation": s["oscillation"]["detected"],
                     "frequency_hz": s["oscillation"]["frequency_hz"]})
        os.remove(path)
    os.rmdir(tmp_dir)
    md = ["G_q's gain frozen at theta on top of the fixed 6.5 (order-2 mission, gyro sigma 0.05,"
          " 120 s, no other adaptation):", "",
          "| theta | J_r (m) | J_omega (rad/s) | oscillation |", "|---|---|---|---|"]
    for r in runs:
        md.append("| %g | %.4f | %.3f | %s |" % (r["theta"], r["J_r"], r["J_omega"],
                                                "%.1f Hz" % r["frequency_hz"] if r["oscillation"] else "no"))
    return {"md": md, "runs": runs}


# The cascade hold's effect: the default configuration with and without it under a NaN pitch
# gyro; the largest |theta| of G_q pitch and G_v x (its K_p) from 1 s before the fault to 10 s
# after, from the log.
HOLD_FAULTS = [("pitch gyro NaN, 1 s", "gyro-q,30,31"), ("pitch gyro NaN, 3 s", "gyro-q,30,33")]


def cascade_hold_effect(program, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    runs = []
    for fname, spec in HOLD_FAULTS:
        for hold in ("on", "off"):
            log = os.path.join(out_dir, "hold_%d.csv" % os.getpid())
            s = fly(program, ["--controller", "adaptive", "--cascade-hold", hold, "--sensor-nan", spec,
                              "--log", log, "--log-every", "40"])
            rows = [r for r in csv.DictReader(open(log)) if 29.0 < float(r["t"]) < 40.0]
            os.remove(log)
            runs.append({"fault": fname, "cascade_hold": hold, **cell(s),
                         "max_theta_att_pitch": max(abs(float(r["th_att_pitch"])) for r in rows),
                         "max_theta_vel_x_p": max(abs(float(r["th_vel_x_p"])) for r in rows)})
    md = ["The default configuration with and without the cascade hold (`--cascade-hold`): largest"
          " |theta| of G_q pitch and of G_v x's K_p between 29 and 40 s, and J_r / max error (m):", "",
          "| fault | cascade hold | max G_q pitch theta | max G_v x theta_p | J_r / max error |",
          "|---|---|---|---|---|"]
    for r in runs:
        md.append("| %s | %s | %.3g | %.3g | %s |" % (r["fault"], r["cascade_hold"], r["max_theta_att_pitch"],
                                                  r["max_theta_vel_x_p"], text(r)))
    return {"md": md, "runs": runs}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["faults", "soak"])
    ap.add_argument("program")
    ap.add_argument("out_dir")
    ap.add_argument("--duration", type=float, default=3600.0, help="soak length, s (default 3600)")
    a = ap.parse_args()
    if not (a.duration >= 60.0 and math.isfinite(a.duration)):
        sys.exit("robustness.py: --duration: must be at least 60 s")
    if a.what == "faults":
        faults(a.program, a.out_dir)
    else:
        soak(a.program, a.out_dir, a.duration)


if __name__ == "__main__":
    main()
