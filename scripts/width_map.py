#!/usr/bin/python3
"""The pitch-rate deadzone's width against the gyro noise: which widths keep each deadzone free of
the drift-driven oscillation, at which noise level, with gusts off and on (docs/results.md "The
deadzone width").

    width_map.py PROGRAM OUT [--sigmas LIST] [--gusts LIST] [--widths LIST] [--seeds LIST]
                 [--duration S] [--jobs N] [--rule n1=K,n2=K,n3=K] [--figure PNG]

PROGRAM is the built quadcopter program. Every flight is one run of `quadcopter experiment`'s
configurations (fixed, adaptive, adaptive-n1/-n2/-n3: the paper's augmentations at alpha 1),
flown by `quadcopter fly` with the arguments the experiment itself lists for that run
(summary.json "fly"), the gyro noise, gust, seed, duration and pitch-rate deadzone width set per
cell. Per (gyro sigma, gust) cell and seed it flies:

  - fixed: the fixed gains, whose summary gives pitch_error_sigma, the noise floor sigma-hat of the
    pitch-rate loop's own error (rate set-point - filtered gyro) over the hover: the measured
    quantity the width rule is stated in;
  - adaptive without deadzone, and with PX4's gain compression (--gain-compression on);
  - each deadzone (N1 s; N2 s1 = s, a 1000; N3 s1 = s, s2 = 2 s) at every --widths s, fixed;
  - each deadzone with the width set on line (--dz-width auto, started from 0.02 rad/s), alone and
    with the gain compression.

The width rule checked (--rule, default n1=4,n2=0,n3=3): a fixed width s >= k * floor, with floor
the cell's median pitch_error_sigma of the fixed gains, must leave every flight free.

A flight counts as oscillating when the program's measure reports a sustained oscillation
(oscillation.hpp) or the vehicle touched the ground before the end (a crash). Writes
OUT/flights.jsonl (one line per flight, read back on a rerun so that finished flights are not
flown again), OUT/map.json, OUT/map.md (the tables) and OUT/map.png (the figure; python3-matplotlib).
Flights run --jobs at a time. Exit status: 0 done, 1 a flight failed to run, 2 a usage error.
"""
import argparse
import concurrent.futures as cf
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

DEADZONES = ("n1", "n2", "n3")
NAMES = {"n1": "𝒩₁", "n2": "𝒩₂", "n3": "𝒩₃"}
AUTO_START = 0.02  # rad/s: the auto width starts from the paper's width


def parse_list(text, kind, what):
    out = []
    for part in text.split(","):
        part = part.strip()
        try:
            if kind is int and "-" in part:
                lo, hi = (int(x) for x in part.split("-"))
                if lo > hi:
                    raise ValueError
                out.extend(range(lo, hi + 1))
            else:
                out.append(kind(part))
        except ValueError:
            sys.exit("width_map.py: %s: '%s' is not a list of %s" %
                     (what, text, "integers" if kind is int else "numbers"))
    if not out or any(not math.isfinite(x) or x < 0 for x in out):
        sys.exit("width_map.py: %s: every value must be finite and >= 0" % what)
    return out


def experiment_arguments(program):
    """The `quadcopter fly` arguments of the experiment's runs, by configuration name, from the
    experiment's own summary.json (a 0.1 s run)."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [program, "experiment", "--out", tmp, "--alpha", "1", "--seeds", "1",
               "--duration", "0.1", "--threads", "1", "--log-seeds", "1"]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit("width_map.py: '%s' failed (exit %d): %s" %
                     (" ".join(cmd), r.returncode, r.stderr.strip()[-500:]))
        with open(os.path.join(tmp, "summary.json")) as f:
            runs = json.load(f)["runs"]
    args = {run["config"]: run["fly"] for run in runs}
    for need in ("fixed", "adaptive") + tuple("adaptive-" + d for d in DEADZONES):
        if need not in args:
            sys.exit("width_map.py: the experiment has no configuration '%s'" % need)
    return args


def set_flag(args, flag, value):
    """args with flag's value replaced (appended when absent)."""
    out = list(args)
    if flag in out:
        out[out.index(flag) + 1] = value
    else:
        out += [flag, value]
    return out


def flight_key(f):
    return json.dumps(f, sort_keys=True)


def flights(o):
    """Every flight of the map, as a dict of its settings."""
    out = []
    for sigma in o.sigmas:
        for gust in o.gusts:
            for seed in o.seeds:
                cell = {"sigma": sigma, "gust": gust, "seed": seed}
                out.append(dict(cell, config="fixed"))
                out.append(dict(cell, config="none"))
                out.append(dict(cell, config="none", gc=True))
                for dz in DEADZONES:
                    for w in o.widths:
                        out.append(dict(cell, config=dz, width=w))
                    out.append(dict(cell, config=dz, width="auto"))
                    out.append(dict(cell, config=dz, width="auto", gc=True))
    return out


def command(o, base, f):
    name = {"fixed": "fixed", "none": "adaptive"}.get(f["config"], "adaptive-" + f["config"])
    a = list(base[name])
    for flag, value in (("--seed", str(f["seed"])), ("--gyro-noise", repr(f["sigma"])),
                        ("--duration", repr(o.duration)),
                        ("--gain-compression", "on" if f.get("gc") else "off")):
        a = set_flag(a, flag, value)
    if "--log-every" in a:
        i = a.index("--log-every")
        del a[i:i + 2]
    if f["gust"] > 0:
        a += ["--gust", repr(f["gust"])]
    if f["config"] in DEADZONES:
        s = AUTO_START if f["width"] == "auto" else f["width"]
        for flag, value in (("--dz-s", s), ("--dz-s1", s), ("--dz-s2", 2 * s), ("--dz-a", 1000)):
            a = set_flag(a, flag, repr(value))
        a = set_flag(a, "--dz-width", "auto" if f["width"] == "auto" else "fixed")
    return [o.program] + a + ["--allow-incomplete", "-q", "--summary", "-"]


def fly(o, base, f):
    cmd = command(o, base, f)
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("'%s' failed (exit %d): %s" % (" ".join(cmd), r.returncode,
                                                        r.stderr.strip()[-400:]))
    d = json.loads(r.stdout)
    osc = d["oscillation"]
    return dict(f, oscillating=bool(osc["detected"]), onset_s=osc["onset_s"],
                frequency_hz=osc["frequency_hz"], peak_to_floor=osc["peak_to_floor"],
                crashed=d["unplanned_touchdowns"] > 0, J_r=d["J_r"], J_omega=d["J_omega"],
                pitch_gain_drift=d["pitch_gain_drift"], pitch_gain_growth=d["pitch_gain_growth"],
                pitch_error_sigma=d.get("pitch_error_sigma"),
                pitch_deadzone_width=d.get("pitch_deadzone_width"),
                pitch_noise_sigma=d.get("pitch_noise_sigma"))


def run_all(o, base):
    path = os.path.join(o.out, "flights.jsonl")
    done = {}
    if os.path.exists(path):
        with open(path) as fh:
            for line in fh:
                line = line.strip()
                if line:
                    r = json.loads(line)
                    key = {k: r[k] for k in ("sigma", "gust", "seed", "config", "width", "gc") if k in r}
                    done[flight_key(key)] = r
    todo = [f for f in flights(o) if flight_key(f) not in done]
    print("width_map.py: %d flights, %d flown before, %d to fly" %
          (len(todo) + len(done), len(done), len(todo)), file=sys.stderr, flush=True)
    failed = 0
    with open(path, "a") as fh, cf.ThreadPoolExecutor(o.jobs) as ex:
        futures = {ex.submit(fly, o, base, f): f for f in todo}
        for n, fut in enumerate(cf.as_completed(futures), 1):
            try:
                r = fut.result()
            except RuntimeError as e:
                print("width_map.py: %s" % e, file=sys.stderr)
                failed += 1
                continue
            fh.write(json.dumps(r, sort_keys=True) + "\n")
            fh.flush()
            done[flight_key({k: r[k] for k in ("sigma", "gust", "seed", "config", "width", "gc")
                             if k in r})] = r
            if n % 50 == 0 or n == len(todo):
                print("width_map.py: %d of %d flown" % (n, len(todo)), file=sys.stderr, flush=True)
    if failed:
        sys.exit("width_map.py: %d flights failed to run" % failed)
    return [done[flight_key(f)] for f in flights(o)]


def bad(r):
    return r["oscillating"] or r["crashed"]


def summarise(o, results):
    """map.json: per cell, the error floor and each configuration's count of bad flights."""
    cells = []
    for sigma in o.sigmas:
        for gust in o.gusts:
            rs = [r for r in results if r["sigma"] == sigma and r["gust"] == gust]
            fixed = [r["pitch_error_sigma"] for r in rs if r["config"] == "fixed"]
            floor = statistics.median(fixed) if all(x is not None for x in fixed) else None
            row = {"sigma": sigma, "gust": gust, "floor": floor, "floor_max": max(fixed),
                   "seeds": len(o.seeds), "configs": {}}

            def add(label, sel):
                g = [r for r in rs if sel(r)]
                row["configs"][label] = {
                    "bad": sum(bad(r) for r in g), "crashed": sum(r["crashed"] for r in g),
                    "n": len(g), "J_omega": statistics.mean(r["J_omega"] for r in g),
                    "drift": max(r["pitch_gain_drift"] for r in g),
                    "width": (statistics.median(r["pitch_deadzone_width"] for r in g)
                              if g and g[0].get("pitch_deadzone_width") is not None else None),
                    "onsets": sorted(round(r["onset_s"]) for r in g if r["oscillating"])}

            add("none", lambda r: r["config"] == "none" and not r.get("gc"))
            add("none+gc", lambda r: r["config"] == "none" and r.get("gc"))
            for dz in DEADZONES:
                for w in o.widths:
                    add("%s@%g" % (dz, w), lambda r, dz=dz, w=w: r["config"] == dz and r.get("width") == w)
                add(dz + "@auto", lambda r, dz=dz: r["config"] == dz and r.get("width") == "auto"
                    and not r.get("gc"))
                add(dz + "@auto+gc", lambda r, dz=dz: r["config"] == dz and r.get("width") == "auto"
                    and r.get("gc"))
            cells.append(row)
    # The rule checked: per deadzone, every fixed width w >= k * floor (k of --rule) must be free
    # in every cell; the largest w / floor of a cell with a bad flight is how tight k is.
    rule = {}
    for dz in DEADZONES:
        k = o.rule[dz]
        ratios_bad = [w / c["floor"] for c in cells for w in o.widths
                      if c["configs"]["%s@%g" % (dz, w)]["bad"] > 0]
        covered = [(c, w) for c in cells for w in o.widths if w >= k * c["floor"]]
        violations = [{"sigma": c["sigma"], "gust": c["gust"], "width": w}
                      for c, w in covered if c["configs"]["%s@%g" % (dz, w)]["bad"] > 0]
        rule[dz] = {"k": k, "largest_failing_ratio": max(ratios_bad) if ratios_bad else None,
                    "failing_cells": len(ratios_bad), "cells_at_or_above_rule": len(covered),
                    "violations": violations, "holds": not violations}
    return {"settings": {"sigmas": o.sigmas, "gusts": o.gusts, "widths": o.widths, "seeds": o.seeds,
                         "duration_s": o.duration, "auto_start": AUTO_START, "rule": o.rule,
                         "program": os.path.basename(o.program)},
            "cells": cells, "rule": rule}


def fmt_count(c):
    text = "%d/%d" % (c["bad"], c["n"])
    if c["crashed"]:
        text += " (%d crash)" % c["crashed"]
    return text


def write_md(o, m, path):
    L = []
    L.append("Flights of %g s, alpha 1, seeds %s; a cell is oscillating-or-crashed flights of those "
             "flown; floor = median over seeds of the fixed gains' pitch_error_sigma [rad/s]." %
             (o.duration, ",".join(str(s) for s in o.seeds)))
    L.append("")
    head = "| gyro σ | gust | floor | none | none + GC |"
    for dz in DEADZONES:
        head += " %s auto | %s auto + GC |" % (NAMES[dz], NAMES[dz])
    L.append(head)
    L.append("|" + "---|" * (head.count("|") - 1))
    for c in m["cells"]:
        row = "| %g | %g | %.4f | %s | %s |" % (c["sigma"], c["gust"], c["floor"],
                                               fmt_count(c["configs"]["none"]),
                                               fmt_count(c["configs"]["none+gc"]))
        for dz in DEADZONES:
            a = c["configs"][dz + "@auto"]
            row += " %s (s %.3f) | %s |" % (fmt_count(a), a["width"] or float("nan"),
                                            fmt_count(c["configs"][dz + "@auto+gc"]))
        L.append(row)
    for dz in DEADZONES:
        L.append("")
        L.append("%s, fixed width s [rad/s] (s/floor in brackets):" % NAMES[dz])
        L.append("")
        head = "| gyro σ | gust |" + "".join(" %g |" % w for w in o.widths)
        L.append(head)
        L.append("|" + "---|" * (head.count("|") - 1))
        for c in m["cells"]:
            L.append("| %g | %g |" % (c["sigma"], c["gust"]) + "".join(
                " %s [%.1f] |" % (fmt_count(c["configs"]["%s@%g" % (dz, w)]), w / c["floor"])
                for w in o.widths))
    L.append("")
    L.append("The rule s >= k · floor, checked on every fixed-width cell:")
    L.append("")
    for dz in DEADZONES:
        r = m["rule"][dz]
        L.append("- %s, k = %g: %s (%d cells at or above it; %d cells with a bad flight%s)" % (
            NAMES[dz], r["k"], "holds" if r["holds"] else "VIOLATED in %d cells: %s" % (
                len(r["violations"]), r["violations"]),
            r["cells_at_or_above_rule"], r["failing_cells"],
            ", the largest of them at s/floor %.2f" % r["largest_failing_ratio"]
            if r["largest_failing_ratio"] is not None else ""))
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")


def plot(o, m, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("width_map.py: the figure needs python3-matplotlib (scripts/deps.sh plots)")
    gusts = o.gusts
    fig, axes = plt.subplots(len(gusts), 3, figsize=(12, 3.6 * len(gusts)), squeeze=False,
                             sharex=True, sharey=True)
    for gi, gust in enumerate(gusts):
        cells = [c for c in m["cells"] if c["gust"] == gust]
        for di, dz in enumerate(DEADZONES):
            ax = axes[gi][di]
            for c in cells:
                for w in o.widths:
                    k = c["configs"]["%s@%g" % (dz, w)]
                    frac = k["bad"] / k["n"]
                    ax.scatter(c["sigma"], w, s=90, marker="s", c=[[frac, 0.2 * (1 - frac), 1 - frac]],
                               edgecolors="k", linewidths=0.5)
                a = c["configs"][dz + "@auto"]
                if a["width"] is not None:
                    ax.scatter(c["sigma"], a["width"], s=60, marker="*",
                               c="red" if a["bad"] else "gold", edgecolors="k", linewidths=0.5,
                               zorder=3)
            xs = [c["sigma"] for c in cells]
            k = m["rule"][dz]["k"]
            if k > 0:
                ax.plot(xs, [k * c["floor"] for c in cells], "k--", lw=1)
                ax.text(xs[0], 1.08 * k * cells[0]["floor"], "the rule: %g × floor" % k, fontsize=7)
            ax.plot(xs, [3 * x for x in xs], ":", color="gray", lw=1,
                    label="3 × gyro σ" if gi == 0 and di == 0 else None)
            ax.set_title("N%s, gust %g m/s" % (dz[1], gust))
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.grid(True, which="both", alpha=0.3)
            if gi == len(gusts) - 1:
                ax.set_xlabel("gyro noise σ [rad/s]")
            if di == 0:
                ax.set_ylabel("deadzone width s [rad/s]")
    fig.suptitle("Oscillating or crashed share of %d seeds (blue: none, red: all); stars: the "
                 "on-line width (gold free, red not); dashed: the rule; dotted: 3 × gyro σ"
                 % len(o.seeds), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("program", help="the built quadcopter program")
    ap.add_argument("out", help="results folder (created if missing)")
    ap.add_argument("--sigmas", default="0.01,0.02,0.03,0.05,0.08,0.1", help="gyro noise sigmas, rad/s")
    ap.add_argument("--gusts", default="0,1.5", help="gust sigmas, m/s (0: none)")
    ap.add_argument("--widths", default="0.02,0.05,0.08,0.1,0.12,0.15,0.2,0.3",
                    help="fixed deadzone widths s, rad/s")
    ap.add_argument("--seeds", default="101-105", help="seeds, e.g. 101-105 or 1,4,9")
    ap.add_argument("--duration", type=float, default=400.0, help="seconds per flight, > 86")
    ap.add_argument("--jobs", type=int, default=2, help="flights in parallel, >= 1")
    ap.add_argument("--rule", default="n1=4,n2=0,n3=3",
                    help="the width rule checked: per deadzone k, s >= k * floor (0: any width)")
    ap.add_argument("--figure", default="", help="where to write the figure (default OUT/map.png)")
    o = ap.parse_args()
    rule = {}
    for part in o.rule.split(","):
        name, _, value = part.partition("=")
        try:
            rule[name.strip()] = float(value)
        except ValueError:
            sys.exit("width_map.py: --rule: '%s' is not DEADZONE=K" % part)
    if sorted(rule) != sorted(DEADZONES) or any(not math.isfinite(k) or k < 0 for k in rule.values()):
        sys.exit("width_map.py: --rule: give n1=K,n2=K,n3=K, each K finite and >= 0")
    o.rule = rule
    o.sigmas = parse_list(o.sigmas, float, "--sigmas")
    o.gusts = parse_list(o.gusts, float, "--gusts")
    o.widths = parse_list(o.widths, float, "--widths")
    if any(w <= 0 for w in o.widths):
        sys.exit("width_map.py: --widths: every width must be > 0")
    o.seeds = parse_list(o.seeds, int, "--seeds")
    if not (math.isfinite(o.duration) and o.duration > 86.0):
        sys.exit("width_map.py: --duration must be finite and > 86 s (the mission is ~76 s)")
    if o.jobs < 1:
        sys.exit("width_map.py: --jobs must be >= 1")
    if not (os.path.isfile(o.program) and os.access(o.program, os.X_OK)):
        sys.exit("width_map.py: %s is not an executable program" % o.program)
    o.program = os.path.abspath(o.program)
    if os.path.exists(o.out) and not os.path.isdir(o.out):
        sys.exit("width_map.py: %s is not a folder" % o.out)
    os.makedirs(o.out, exist_ok=True)
    base = experiment_arguments(o.program)
    results = run_all(o, base)
    m = summarise(o, results)
    with open(os.path.join(o.out, "map.json"), "w") as f:
        json.dump(m, f, indent=1, sort_keys=True)
    write_md(o, m, os.path.join(o.out, "map.md"))
    plot(o, m, o.figure or os.path.join(o.out, "map.png"))
    print("width_map.py: wrote %s, %s, %s" % (os.path.join(o.out, "map.md"),
                                              os.path.join(o.out, "map.json"),
                                              o.figure or os.path.join(o.out, "map.png")),
          file=sys.stderr)


if __name__ == "__main__":
    main()
