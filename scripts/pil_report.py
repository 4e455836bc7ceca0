#!/usr/bin/env python3
"""The tables (and figure) of a processor-in-the-loop run (scripts/pil.sh; docs/benchmarks.md
"Processor in the loop").

    pil_report.py OUT --flights fixed adaptive ... --targets cortex-m7 ... [--check] [--figure PNG]

Reads what pil.sh wrote into OUT: ticks-TARGET-FLIGHT[-nofma].csv (every tick: its instruction count,
what it did, the image's and the host's command), pil-TARGET-FLIGHT[-nofma].json and host-FLIGHT.json
(the flight summaries), flights.txt (their flags), wall-*.txt, libm-TARGET.md (libm_probe.py's table), and on the Cortex-M7 profile-FLIGHT.md (llvm-mca's cycle estimate of
the worst tick, replayed alone), replay-FLIGHT.tick and replay-FLIGHT.out (that replay's answer). Writes
OUT/pil.md (Markdown tables) and OUT/pil.json. The micro-benchmark rows compared with are
benchmarks/embedded/baseline.json's autopilot_step rows.

--check (pil.sh --short, the CTest entry pil:short) exits 1 unless: every tick of every flight was
counted (one row per flight step, every count positive); the replayed worst tick repeats the flight's
instruction count and command bit for bit; with -ffp-contract=off the image's commands differ from the
host's on at most 5 % of the ticks and by at most 64 units in the last place (the libm differences
docs/benchmarks.md describes; the flown image's fused multiply-adds differ on most ticks and are only
reported); and J_r, J_omega of every PIL flight are within 0.1 % of the host's.
"""
import argparse
import csv
import json
import math
import os
import re
import struct
import sys

LOOPS = ["G_r", "G_v", "G_q", "G_w"]


def fail(msg):
    sys.exit("pil_report.py: " + msg)


def read_ticks(path):
    if not os.path.isfile(path):
        fail(f"{path}: no such file (did pil.sh fly this flight?)")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or "instructions" not in rows[0]:
        fail(f"{path}: not a --pil-ticks table")
    return rows


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")


def ordered(x):
    """float -> integer on the same line as the floats (for ULP distances)."""
    i = struct.unpack("<i", struct.pack("<f", x))[0]
    return i if i >= 0 else -(i & 0x7FFFFFFF)


def ulps(a, b):
    if math.isnan(a) or math.isnan(b):
        return 0 if (math.isnan(a) and math.isnan(b)) else 1 << 31
    return abs(ordered(a) - ordered(b))


def percentile(sorted_values, p):
    k = min(len(sorted_values) - 1, max(0, int(math.ceil(p / 100.0 * len(sorted_values))) - 1))
    return sorted_values[k]


def doing(rows, i):
    """What tick i did, in words."""
    r = rows[i]
    ran = int(float(r["ran"]))
    parts = ["loops " + " ".join(n for b, n in enumerate(LOOPS) if ran >> b & 1)]
    if i > 0 and float(rows[i - 1]["landed"]) == 1 and float(r["landed"]) == 0:
        parts.append("take-off (every loop and augmentation re-initialised)")
    if float(r["landed"]) == 1:
        parts.append("landed")
    n = int(float(r["updates"]))
    if n:
        parts.append(f"{n} RCAC updates")
    for key, words in (("gate_frozen", "rate axes gate-frozen"), ("held", "augmentations held (cascade hold)"),
                       ("suspended", "augmentations suspended (supervisor)")):
        if float(r[key]) > 0:
            parts.append(f"{int(float(r[key]))} {words}")
    if float(r["sup_state"]) > 0:
        parts.append("supervisor " + ("alarm" if float(r["sup_state"]) == 1 else "recovering"))
    if float(r["rate_suspect"]) > 0:
        parts.append("gyro suspect")
    if float(r["saturated"]) > 0:
        parts.append("mixer saturated")
    return ", ".join(parts)


def compare(rows):
    """Ticks whose commands differ from the host's, the first such tick, the largest ULP distance and the
    largest absolute difference."""
    differ, first, worst, worst_abs = 0, None, 0, 0.0
    for r in rows:
        d = max(ulps(float(r[f"u{i}"]), float(r[f"host_u{i}"])) for i in range(4))
        worst_abs = max([worst_abs] + [abs(float(r[f"u{i}"]) - float(r[f"host_u{i}"])) for i in range(4)])
        if float(r["equal"]) != 1:
            differ += 1
            if first is None:
                first = r
        worst = max(worst, d)
    return differ, first, worst, worst_abs


def micro_rows(target):
    path = os.path.join(os.path.dirname(__file__), "..", "benchmarks", "embedded", "baseline.json")
    rows = [r for r in read_json(path) if r["kernel"] == "autopilot_step" and r["target"] == target]
    return {r["variant"]: r for r in rows}


def profile_cycles(path):
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        m = re.search(r"(\d+) cycles per call.*?([\d.]+) µs at ([\d.]+) MHz", f.read())
    return (int(m.group(1)), float(m.group(2)), float(m.group(3))) if m else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--flights", nargs="+", required=True)
    ap.add_argument("--targets", nargs="+", required=True)
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--figure", help="PNG: instructions per tick over the flight, Cortex-M7 (matplotlib)")
    a = ap.parse_args()
    if not os.path.isdir(a.out):
        fail(f"{a.out}: not a folder")
    problems, report, md = [], {}, []
    md.append("| target | flight | ticks | min | median | mean | p99 | max | worst tick (t) | what it did | "
              "M7 model cycles (µs at 480 MHz) | worst airborne tick but the first (t): what it did | "
              "worst tick with the gate, a hold, the supervisor or the gyro check acting |")
    md.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    eq = ["| target | flight | image | ticks with a command differing from the host's | first (t, rotor: host → image) "
          "| largest difference, ULP (absolute) | J_r host / PIL, m | J_ω host / PIL, rad/s | wall time, s |",
          "|---|---|---|---|---|---|---|---|---|"]
    for target in a.targets:
        for flight in a.flights:
            host = read_json(os.path.join(a.out, f"host-{flight}.json"))
            for tag in ("", "-nofma"):
                rows = read_ticks(os.path.join(a.out, f"ticks-{target}-{flight}{tag}.csv"))
                summ = read_json(os.path.join(a.out, f"pil-{target}-{flight}{tag}.json"))
                counts = [int(float(r["instructions"])) for r in rows]
                key = f"{target}/{flight}{tag}"
                if len(rows) != summ["steps"]:
                    problems.append(f"{key}: {len(rows)} ticks counted, {summ['steps']} flown")
                if min(counts) <= 0:
                    problems.append(f"{key}: a tick counted {min(counts)} instructions")
                differ, first, worst_ulp, worst_abs = compare(rows)
                s = sorted(counts)
                k = max(range(len(counts)), key=lambda i: counts[i])
                entry = {"ticks": len(rows), "min": s[0], "median": percentile(s, 50), "mean": sum(s) / len(s),
                         "p99": percentile(s, 99),
                         "max": s[-1], "worst_tick": int(float(rows[k]["tick"])), "worst_t": float(rows[k]["t"]),
                         "worst_doing": doing(rows, k), "differing_ticks": differ, "max_ulp": worst_ulp,
                         "max_abs_difference": worst_abs,
                         "first_difference_tick": int(float(first["tick"])) if first else None,
                         "J_r": summ["J_r"], "J_omega": summ["J_omega"], "host_J_r": host["J_r"],
                         "host_J_omega": host["J_omega"]}
                wall = os.path.join(a.out, f"wall-{target}-{flight}{tag}.txt")
                entry["wall_s"] = float(open(wall).read()) if os.path.isfile(wall) else None
                for j in ("J_r", "J_omega"):
                    if not math.isclose(entry[j], entry["host_" + j], rel_tol=1e-3):
                        problems.append(f"{key}: {j} {entry[j]} against the host's {entry['host_' + j]}")
                if tag == "-nofma" and (differ > 0.05 * len(rows) or worst_ulp > 64):
                    problems.append(f"{key}: {differ} ticks differ from the host's, by up to {worst_ulp} ULP")
                if tag == "":
                    cyc = profile_cycles(os.path.join(a.out, f"profile-{flight}.md")) if target == "cortex-m7" else None
                    entry["model_cycles"] = cyc[0] if cyc else None
                    entry["model_us"] = cyc[1] if cyc else None
                    for stem in (f"replay-{flight}", f"replay-{flight}-air"):
                        replay_tick = os.path.join(a.out, stem + ".tick")
                        if target != "cortex-m7" or not os.path.isfile(replay_tick):
                            continue
                        w = [int(x) for x in open(os.path.join(a.out, stem + ".out")).read().split()]
                        # REDY, status, calibration, u0..u3 bits, SysTick ticks
                        t = int(open(replay_tick).read())
                        row = rows[t]
                        again = round((w[7] - w[2]) / 25.6)
                        bits = [struct.unpack("<I", struct.pack("<f", float(row[f"u{i}"])))[0] for i in range(4)]
                        entry[stem.replace(f"replay-{flight}", "replay") + "_instructions"] = again
                        if again != int(float(row["instructions"])) or w[3:7] != bits:
                            problems.append(f"{key}: the replayed tick {t} counted {again} instructions "
                                            f"(flight: {row['instructions']}) or commanded otherwise")
                    mc = f"{entry['model_cycles']:,} ({entry['model_us']:.1f})" if cyc else "–"
                    # The first tick of the flight and a take-off re-initialise everything: the worst
                    # of the other ticks in the air.
                    air = [i for i in range(1, len(rows)) if float(rows[i]["landed"]) == 0
                           and float(rows[i - 1]["landed"]) == 0]
                    if air:
                        j = max(air, key=lambda i: counts[i])
                        entry["worst_airborne"] = counts[j]
                        entry["worst_airborne_t"] = float(rows[j]["t"])
                        entry["worst_airborne_doing"] = doing(rows, j)
                        cyc_air = profile_cycles(os.path.join(a.out, f"profile-{flight}-air.md")) \
                            if target == "cortex-m7" else None
                        entry["airborne_model_cycles"] = cyc_air[0] if cyc_air else None
                        entry["airborne_model_us"] = cyc_air[1] if cyc_air else None
                        ma = f"; model {cyc_air[0]:,} cycles ({cyc_air[1]:.1f} µs)" if cyc_air else ""
                        wa = f"{counts[j]:,} ({float(rows[j]['t']):.3f} s{ma}): {doing(rows, j)}"
                    else:
                        wa = "–"
                    acting = [i for i in range(len(rows)) if any(float(rows[i][c]) > 0 for c in
                              ("gate_frozen", "held", "suspended", "sup_state", "rate_suspect"))]
                    if acting:
                        j = max(acting, key=lambda i: counts[i])
                        entry["worst_protected"] = counts[j]
                        entry["protected_ticks"] = len(acting)
                        wp = f"{counts[j]:,} ({float(rows[j]['t']):.3f} s, {len(acting):,} such ticks): {doing(rows, j)}"
                    else:
                        wp = "– (none)"
                    md.append(f"| {target} | {flight} | {len(rows):,} | {s[0]:,} | {entry['median']:,} | {entry['mean']:,.0f} | "
                              f"{entry['p99']:,} | {s[-1]:,} | {entry['worst_tick']:,} ({entry['worst_t']:.3f} s) | "
                              f"{entry['worst_doing']} | {mc} | {wa} | {wp} |")
                fd = "–"
                if first:
                    i = next(i for i in range(4) if float(first[f"u{i}"]) != float(first[f"host_u{i}"]))
                    fd = (f"{int(float(first['tick'])):,} ({float(first['t']):.4f} s, u{i}: "
                          f"{float(first[f'host_u{i}']):.9g} → {float(first[f'u{i}']):.9g})")
                wt = f"{entry['wall_s']:.1f}" if entry["wall_s"] is not None else "–"
                eq.append(f"| {target} | {flight} | {'-ffp-contract=off' if tag else 'flown'} | {differ:,} of "
                          f"{len(rows):,} | {fd} | {worst_ulp} ({worst_abs:.2g}) | {host['J_r']:.7g} / {entry['J_r']:.7g} | "
                          f"{host['J_omega']:.7g} / {entry['J_omega']:.7g} | {wt} |")
                report[key] = entry
    micro = ["| target | micro-benchmark row (baseline.json) | mean | min | max |", "|---|---|---|---|---|"]
    for target in a.targets:
        for variant, r in micro_rows(target).items():
            micro.append(f"| {target} | autopilot_step {variant} | {r['instructions']:,} | {r['instructions_min']:,.0f} | "
                         f"{r['instructions_max']:,.0f} |")
    with open(os.path.join(a.out, "pil.md"), "w") as f:
        flights = os.path.join(a.out, "flights.txt")
        if os.path.isfile(flights):
            f.write("Flights (each also with --pil IMAGE on the target)\n\n" +
                    "".join("    " + line for line in open(flights)) + "\n")
        f.write("Instructions per tick (flown image)\n\n" + "\n".join(md) + "\n\n")
        f.write("Commands and costs against the host\n\n" + "\n".join(eq) + "\n\n")
        f.write("Micro-benchmark rows\n\n" + "\n".join(micro) + "\n")
        for target in a.targets:
            probe = os.path.join(a.out, f"libm-{target}.md")
            if os.path.isfile(probe):
                f.write(f"\nNewlib's float libm on the {target} against the host's\n\n" + open(probe).read())
    with open(os.path.join(a.out, "pil.json"), "w") as f:
        json.dump(report, f, indent=1)
    print(open(os.path.join(a.out, "pil.md")).read())
    if a.figure:
        figure(a, a.figure)
    if a.check and problems:
        fail("check failed:\n  " + "\n  ".join(problems))
    if a.check:
        print("pil_report.py: check passed")


def figure(a, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    target = "cortex-m7" if "cortex-m7" in a.targets else a.targets[0]
    fig, axes = plt.subplots(len(a.flights), 1, figsize=(9, 2.2 * len(a.flights)), sharey=True, squeeze=False)
    for ax, flight in zip(axes[:, 0], a.flights):
        rows = read_ticks(os.path.join(a.out, f"ticks-{target}-{flight}.csv"))
        t = [float(r["t"]) for r in rows]
        n = [int(float(r["instructions"])) for r in rows]
        ax.plot(t, n, ",", color="tab:blue", rasterized=True)
        k = max(range(len(n)), key=lambda i: n[i])
        ax.plot([t[k]], [n[k]], "o", color="tab:red", ms=4)
        ax.annotate(f"worst {n[k]:,}", (t[k], n[k]), textcoords="offset points", xytext=(6, -10), fontsize=8)
        ax.set_title(f"{target}, {flight}", fontsize=9)
        ax.set_ylabel("instructions")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("flight time, s")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
