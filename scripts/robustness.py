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
            "--rate-box", rate_box, "--vel-leak", "0", "--cascade-hold", "off", "--supervisor", "off",
            "--gain-compression", "off"]


PAPER = paper()
DEFAULT = ["--controller", "adaptive"]
CONFIGS = [
    ("fixed", ["--controller", "fixed"]),
    ("fixed + gyro check", ["--controller", "fixed", "--gyro-check", "on"]),
    ("adaptive (paper)", PAPER),
    ("default, no supervisor", DEFAULT + ["--supervisor", "off"]),
    ("adaptive (default)", DEFAULT),
]
# The rotor cap sweep keeps the protections apart, to show which does what.
CAP_CONFIGS = [
    ("fixed", ["--controller", "fixed"]),
    ("fixed + gyro check", ["--controller", "fixed", "--gyro-check", "on"]),
    ("adaptive (paper)", PAPER),
    ("paper + gate", paper(gate="on")),
    ("paper + boxes", paper(att_box="0.5", rate_box="0.2")),
    ("adaptive (default)", DEFAULT),
]
SEEDS = [1, 2, 3]

# Rows: sensor faults (order-2 mission, fault at t = 30 s, mid-leg, unless the row says otherwise).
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
    ("roll gyro stuck, 1.5 s at 63 s, gyro sigma 0.02", ["--sensor-stuck", "gyro-p,63,64.5",
                                                         "--gyro-noise", "0.02"]),
    ("attitude stuck, 1 s", ["--sensor-stuck", "attitude,30,31"]),
    ("gyro bias step 0.1 rad/s pitch", ["--gyro-bias-step", "0,0.1,0,30"]),
    ("gyro scale factor +20 %, all axes", ["--gyro-scale", "0.2,0.2,0.2,30"]),
    ("gyro scale factor -30 %, roll and pitch", ["--gyro-scale", "-0.3,-0.3,0,30"]),
    ("gyro lag 24 periods (30 ms), pitch, 10 s", ["--gyro-lag", "pitch,24,30,40"]),
    ("gyro lag 16 periods (20 ms), all axes, 10 s", ["--gyro-lag", "all,16,30,40"]),
    ("attitude estimate bias 0.05 rad roll and pitch", ["--attitude-bias", "0.05,0.05,0,30"]),
]
# Rows: the vehicle is not the one the gains (and the mixer, the hover thrust) were set up for.
CHANGES = [
    ("payload +25 %", ["--payload", "0.25"]),
    ("payload +50 %", ["--payload", "0.5"]),
    ("centre of mass 3 cm forward, 2 cm right", ["--com-offset", "0.03,0.02"]),
    ("inertia +30 %", ["--inertia-scale", "1.3"]),
    ("inertia -30 %", ["--inertia-scale", "0.7"]),
    ("rotor 0 loses 20 % at 30 s", ["--rotor-loss", "0,0.2,30"]),
    ("rotor 0 loses 40 % at 30 s", ["--rotor-loss", "0,0.4,30"]),
    ("motor time constants x2", ["--motor-tau-scale", "2"]),
    ("battery sag: -20 % thrust over the mission", ["--battery-sag", "0.2,0,87"]),
    ("X500 gains on the SIH preset", ["--preset", "sih"]),
    ("X500 gains on the jMAVSim preset", ["--preset", "jmavsim"]),
]

# The rotor cap sweep: rotor 0 capped at beta from t = 30 s.
BETAS = [0.7, 0.65, 0.6, 0.575, 0.55, 0.525, 0.5, 0.45, 0.4]

# The goal: the default configuration within 10 % of the fixed gains (or better) in mean J_r and
# mean max error, with no more crashes; on a vehicle change, better than them in both.
TOLERANCE = 1.10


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


def mean(v):
    return sum(v) / len(v)


def summary3(cells):
    """Mean J_r, mean and worst max error, crashes over the seeds."""
    up = [c for c in cells if survived(c)]
    return {"J_r": mean([c["J_r"] for c in cells]),
            "max_error": mean([c["max_position_error_m"] for c in cells]),
            "worst_max_error": max(c["max_position_error_m"] for c in cells),
            "crashes": len(cells) - len(up)}


def text3(m):
    t = "%.3f / %.2f" % (m["J_r"], m["max_error"])
    if m["crashes"]:
        t += " (**%d crash%s**)" % (m["crashes"], "es" if m["crashes"] > 1 else "")
    return t


def goal(fixed, default, change):
    if default["crashes"] > fixed["crashes"]:
        return "no"
    if change:
        ok = default["J_r"] < fixed["J_r"] and default["max_error"] < fixed["max_error"]
    else:
        ok = (default["J_r"] <= TOLERANCE * fixed["J_r"] and
              default["max_error"] <= TOLERANCE * fixed["max_error"])
    return "yes" if ok else "**no**"


def faults(program, out_dir):
    jobs = {}
    rows = [(n, a, False) for n, a in FAULTS] + [(n, a, True) for n, a in CHANGES]
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        for fname, fargs, _ in rows:
            for cname, cargs in CONFIGS:
                for seed in SEEDS:
                    jobs[(fname, cname, seed)] = ex.submit(
                        fly, program, cargs + fargs + ["--seed", str(seed)])
        for beta in BETAS:
            for cname, cargs in CAP_CONFIGS:
                jobs[("beta %g" % beta, cname, 1)] = ex.submit(
                    fly, program, cargs + ["--rotor-fault", "0,%g,30" % beta])
    res = {k: cell(v.result()) for k, v in jobs.items()}
    for k, v in jobs.items():
        res[k]["supervisor_alarms"] = v.result().get("supervisor_alarms", 0)
    names = [c for c, _ in CONFIGS]
    per = {}
    for fname, _, _ in rows:
        for c in names:
            per[(fname, c)] = summary3([res[(fname, c, s)] for s in SEEDS])
    md = ["Order-2 Hilbert mission (the default loop: PX4 v1.15 at 800 Hz, x500-gz preset unless the row",
          "says otherwise; double, gyro sigma",
          "0.01 rad/s unless the row says otherwise), seeds %s. Cell: mean J_r (m) / mean max"
          % ", ".join(str(s) for s in SEEDS),
          "position error (m) over the seeds, and the crashes (unplanned touchdowns) among them.",
          "Goal: adaptive (default) within 10 % of the fixed gains (or better) in both, with no more",
          "crashes; on a vehicle change, better than the fixed gains in both. Alarms: flights of",
          "adaptive (default) in which the supervisor raised an alarm.", "",
          "| fault | " + " | ".join(names) + " | alarms | goal |",
          "|---|" + "---|" * (len(names) + 2)]
    verdicts = {}
    for fname, _, change in rows:
        if fname == CHANGES[0][0]:
            md += ["", "| vehicle change | " + " | ".join(names) + " | alarms | goal |",
                   "|---|" + "---|" * (len(names) + 2)]
        alarms = sum(1 for s in SEEDS if res[(fname, "adaptive (default)", s)]["supervisor_alarms"])
        verdicts[fname] = goal(per[(fname, "fixed")], per[(fname, "adaptive (default)")], change)
        md.append("| %s | %s | %d | %s |" % (fname, " | ".join(text3(per[(fname, c)]) for c in names),
                                            alarms, verdicts[fname]))
    missed = [f for f, v in verdicts.items() if v != "yes"]
    md += ["", "Rows that miss the goal: %s." % (", ".join(missed) if missed else "none")]
    cap_names = [c for c, _ in CAP_CONFIGS]
    md += ["", "Rotor 0 capped at beta x max thrust from t = 30 s (seed 1; rotor 0's thrust peaks at"
           " 0.75 of max without a fault, the fixed gains' hover needs 0.59). Cell: J_r (m) / max position error (m), or **crash**: first unplanned"
           " touchdown time and the largest impact speed:",
           "", "| beta | " + " | ".join(cap_names) + " |", "|---|" + "---|" * len(cap_names)]
    for beta in BETAS:
        md.append("| %g | %s |" % (beta, " | ".join(text(res[("beta %g" % beta, c, 1)]) for c in cap_names)))
    md += ["", "Largest cap at which each configuration is lost (crash, or max error above 5 m):", ""]
    lost = {}
    for c in cap_names:
        bad = [b for b in BETAS if not survived(res[("beta %g" % b, c, 1)])
               or res[("beta %g" % b, c, 1)]["max_position_error_m"] > 5.0]
        lost[c] = max(bad) if bad else None
        md.append("- %s: %s" % (c, "beta = %g" % lost[c] if bad else "not lost down to %g" % BETAS[-1]))
    nominal = nominal_cost(program)
    md += [""] + nominal["md"]
    sweep = attitude_gain_sweep(program, os.path.join(out_dir, "gq"))
    md += [""] + sweep["md"]
    hold = cascade_hold_effect(program, out_dir)
    md += [""] + hold["md"]
    monitor = performance_monitor_view(program, out_dir)
    md += [""] + monitor["md"]
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "faults.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    table = {"configs": dict(CONFIGS), "cap_configs": dict(CAP_CONFIGS), "seeds": SEEDS,
             "faults": dict(FAULTS), "changes": dict(CHANGES), "betas": BETAS, "lost_at_beta": lost,
             "goal": verdicts, "nominal": nominal["runs"], "attitude_gain_sweep": sweep["runs"],
             "cascade_hold": hold["runs"], "performance_monitor_view": monitor["runs"],
             "rows": [{"row": f, "config": c, **per[(f, c)]} for f, _, _ in rows for c in names],
             "cells": [{"row": k[0], "config": k[1], "seed": k[2], **v} for k, v in res.items()]}
    with open(os.path.join(out_dir, "faults.json"), "w") as f:
        json.dump(table, f, indent=2)
    print("\n".join(md))


# What a performance monitor on the rate loop would see of a frozen roll gyro: the roll-rate
# error's RMS over 0.5 s windows, as the loop measures it (e_w_roll) and as it is (wx_sp - wx), in
# the default configuration without its supervisor, with the fault and without it (every step of
# the log).
MONITOR_FAULT = ["--sensor-stuck", "gyro-p,63,64.5", "--gyro-noise", "0.02", "--seed", "7"]


def performance_monitor_view(program, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    base = DEFAULT + ["--supervisor", "off"]
    flights = [("without a fault", base + MONITOR_FAULT[2:]), ("roll gyro frozen 63-64.5 s", base + MONITOR_FAULT)]
    runs = []
    for name, args in flights:
        log = os.path.join(out_dir, "monitor.csv")
        fly(program, args + ["--log", log])
        rows = [(float(r["t"]), float(r["e_w_roll"]), float(r["wx_sp"]) - float(r["wx"]))
                for r in csv.DictReader(open(log))]
        os.remove(log)
        w = max(1, round(0.5 / (rows[1][0] - rows[0][0])))  # 0.5 s of steps (400 at 800 Hz)
        wins = []
        for i in range(0, len(rows) - w + 1, w):
            seg = rows[i:i + w]
            wins.append({"t": seg[0][0], "measured": math.sqrt(sum(x[1] ** 2 for x in seg) / w),
                         "true": math.sqrt(sum(x[2] ** 2 for x in seg) / w)})
        after = sorted(x["measured"] for x in wins if x["t"] >= 5.0)
        runs.append({"flight": name, "median": after[len(after) // 2], "max": after[-1],
                     "windows": [x for x in wins if 62.0 <= x["t"] < 66.0]})
    md = ["What a performance monitor on the rate loop would see (default, no supervisor, gyro sigma"
          " 0.02, seed 7): roll-rate error RMS over 0.5 s windows after 5 s, rad/s, measured (what the"
          " loop sees) and true:", "",
          "| flight | measured median | measured max | windows 62-66 s: measured / true |", "|---|---|---|---|"]
    for r in runs:
        md.append("| %s | %.3f | %.3f | %s |" % (r["flight"], r["median"], r["max"], ", ".join(
            "%.1f s: %.2f / %.2f" % (x["t"], x["measured"], x["true"]) for x in r["windows"])))
    return {"md": md, "runs": runs}


# The soak: a long hover (step flight of size 0: hover at 10 m) and the order-6 mission.
SOAK_CONFIGS = [
    ("fixed", ["--controller", "fixed"]),
    ("fixed + gyro check", ["--controller", "fixed", "--gyro-check", "on"]),
    ("adaptive (paper)", PAPER),
    ("paper + n1 (3 sigma) on pitch rate", PAPER + ["--deadzone", "n1", "--dz-s", "0.15", "--dz-width", "fixed"]),
    ("adaptive (default)", ["--controller", "adaptive"]),
]
SOAK_FLIGHTS = [("hover", ["--step", "x:0"]), ("order-6 mission", ["--order", "6"])]
SOAK_COLUMNS = ["th_att_pitch", "th_rate_pitch_p", "th_rate_pitch_i", "th_vel_x_p", "th_vel_x_i",
                "th_pos_x", "P_rate_pitch_trace", "P_rate_pitch_min_eig", "P_att_pitch"]


def soak_one(program, args, log, duration):
    s = fly(program, args + ["--duration", str(duration), "--gyro-noise", "0.05", "--log", log,
                             "--log-every", "37"])
    rows = list(csv.DictReader(open(log)))
    windows = 6
    span = duration / windows
    out = {"summary": {**cell(s), "supervisor_alarms": s.get("supervisor_alarms", 0)}, "windows": []}
    for w in range(windows):
        sel = [r for r in rows if w * span <= float(r["t"]) < (w + 1) * span]
        e = [float(r["wy_sp"]) - float(r["wy"]) for r in sel]
        last = sel[-1]
        out["windows"].append({"t_end": (w + 1) * span,
                               "pitch_rate_error_rms": math.sqrt(sum(x * x for x in e) / len(e)),
                               **{c: float(last[c]) for c in SOAK_COLUMNS}})
    os.remove(log)
    return out


# Which loop's adaptation makes the pitch-rate error of a long mission rise: each loop adapting
# alone (the paper's hyperparameters, from a file the program writes; no protections), the
# default configuration before and after its long-mission protections, and the fixed gains.
ATTRIBUTION_LOOPS = ["position", "velocity", "attitude", "rate"]


def long_mission_attribution(program, out_dir, duration):
    base = os.path.join(out_dir, "rcac_base_%d.json" % os.getpid())
    subprocess.run([program, "--controller", "adaptive", "--write-rcac-config", base], check=True,
                   capture_output=True)
    cfg = json.load(open(base))
    os.remove(base)
    flights = [("fixed", ["--controller", "fixed"]),
               ("default before (G_q box 4, no G_v leakage)",
                ["--controller", "adaptive", "--att-box", "4", "--vel-leak", "0"]),
               ("adaptive (default)", ["--controller", "adaptive"])]
    files = []
    for loop in ATTRIBUTION_LOOPS:
        c = json.loads(json.dumps(cfg))
        for other in ATTRIBUTION_LOOPS:
            for axis in c[other].values():
                axis["enabled"] = other == loop
        f = os.path.join(out_dir, "rcac_%s_%d.json" % (loop, os.getpid()))
        json.dump(c, open(f, "w"))
        files.append(f)
        flights.append(("%s alone (paper's values)" % {"position": "G_r", "velocity": "G_v",
                                                        "attitude": "G_q", "rate": "G_omega"}[loop],
                        ["--rcac-config", f]))
    common = ["--order", "6", "--duration", str(duration), "--gyro-noise", "0.05"]
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        jobs = [(n, ex.submit(fly, program, a + common)) for n, a in flights]
        runs = [{"flight": n, **cell(j.result())} for n, j in jobs]
    for f in files:
        os.remove(f)
    md = ["Order-6 mission, %g s, gyro sigma 0.05 rad/s, seed 1: which loop's adaptation raises the"
          " pitch-rate error (J_omega, every step) and which lowers J_r:" % duration, "",
          "| flight | J_r (m) | J_omega (rad/s) |", "|---|---|---|"]
    for r in runs:
        md.append("| %s | %s |" % (r["flight"], "%.4f | %.4f" % (r["J_r"], r["J_omega"])
                                   if survived(r) else "**crash** at %.0f s | –" % r["first_unplanned_touchdown_s"]))
    return {"md": md, "runs": runs}


def soak(program, out_dir, duration):
    os.makedirs(out_dir, exist_ok=True)
    jobs = {}
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        for fname, fargs in SOAK_FLIGHTS:
            for cname, cargs in SOAK_CONFIGS:
                log = os.path.join(out_dir, "soak_%d_%d.csv" % (len(jobs), os.getpid()))
                jobs[(fname, cname)] = ex.submit(soak_one, program, cargs + fargs, log, duration)
    res = {k: v.result() for k, v in jobs.items()}
    attribution = long_mission_attribution(program, out_dir, min(duration, 1200.0))
    md = attribution["md"] + ["", "%g s, gyro sigma 0.05 rad/s, the default loop (PX4 v1.15 at 800 Hz, x500-gz), double, seed 1. Values at the end of each sixth of the"
          " flight; pitch-rate error RMS over that sixth (true rates, rad/s, from every 37th step of the"
          " log: a period prime to the mission's and the log's whole seconds). After an unplanned touchdown the vehicle takes off again and RCAC restarts"
          " from theta0." % duration, ""]
    for fname, _ in SOAK_FLIGHTS:
        for cname, _ in SOAK_CONFIGS:
            r = res[(fname, cname)]
            s = r["summary"]
            md += ["### %s, %s" % (fname, cname), "",
                   "J_r %.4f m, max error %.3f m, unplanned touchdowns %d%s; supervisor alarms %d." % (
                       s["J_r"], s["max_position_error_m"], s["unplanned_touchdowns"],
                       ", the first at %.0f s" % s["first_unplanned_touchdown_s"]
                       if s["unplanned_touchdowns"] else "", s["supervisor_alarms"]), "",
                   "| t (s) | rate err RMS | " + " | ".join(SOAK_COLUMNS) + " |",
                   "|---|---|" + "---|" * len(SOAK_COLUMNS)]
            for w in r["windows"]:
                md.append("| %g | %.3f | %s |" % (w["t_end"], w["pitch_rate_error_rms"],
                                                  " | ".join("%.4g" % w[c] for c in SOAK_COLUMNS)))
            md.append("")
    with open(os.path.join(out_dir, "soak.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    with open(os.path.join(out_dir, "soak.json"), "w") as f:
        json.dump({"duration_s": duration, "attribution": attribution["runs"],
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
    cfgs = [("fixed", ["--controller", "fixed"]), ("adaptive (paper)", PAPER),
            ("adaptive (default)", ["--controller", "adaptive"])]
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
            s = fly(program, ["--controller", "adaptive", "--supervisor", "off", "--cascade-hold", hold,
                              "--sensor-nan", spec,
                              "--log", log, "--log-every", "40"])
            rows = [r for r in csv.DictReader(open(log)) if 29.0 < float(r["t"]) < 40.0]
            os.remove(log)
            runs.append({"fault": fname, "cascade_hold": hold, **cell(s),
                         "max_theta_att_pitch": max(abs(float(r["th_att_pitch"])) for r in rows),
                         "max_theta_vel_x_p": max(abs(float(r["th_vel_x_p"])) for r in rows)})
    md = ["The default configuration without its supervisor (whose gyro check would fly the NaN axis"
          " on the observed rate, so that no loop distrusts its measurement), with and without the"
          " cascade hold (`--cascade-hold`): largest"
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
