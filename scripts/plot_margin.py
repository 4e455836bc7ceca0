#!/usr/bin/python3
"""The margin figure: the adapted total pitch-rate gain against the loop's stability limit.

    scripts/plot_margin.py QUADCOPTER RESULTS_DIR --alpha A --seed K --out FIG.png

QUADCOPTER is the built program (build/examples/quadcopter/quadcopter), RESULTS_DIR a
`quadcopter experiment` folder with the per-run logs <config>_a<alpha>_s<seed>.csv. For each
adaptive configuration it runs `quadcopter margin --along` on that log (the limit K_p along the
flight, as theta_i moves it; docs/signal_path.md section 3) and `quadcopter margin --json` for the
margins against K_p, and draws
  top:    K_p,total = alpha * MC_PITCHRATE_P + theta_p over time, per configuration, with the
          limit computed along the no-deadzone run (dashed);
  bottom: the gain and phase margins of the loop against K_p,total at theta_i = 0.
Extra arguments after `--` are passed to both margin calls (e.g. --latency 1). Needs
python3-matplotlib (scripts/deps.sh plots).
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CONFIGS = ["adaptive", "adaptive-n1", "adaptive-n2", "adaptive-n3"]
LABELS = {"adaptive": "RCAC", "adaptive-n1": "RCAC + N1", "adaptive-n2": "RCAC + N2",
          "adaptive-n3": "RCAC + N3"}
COLORS = {"adaptive": "tab:red", "adaptive-n1": "tab:blue", "adaptive-n2": "tab:green",
          "adaptive-n3": "tab:orange"}


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]} if rows else {}


def align_zeros(a, b):
    """Sets the limits of twin axes a and b so that their zeros are at the same height (one
    zero line serves both): each range is widened to include 0, then the one with the smaller
    share below zero is extended downwards to the other's share."""
    ranges = []
    for ax in (a, b):
        lo, hi = ax.get_ylim()
        ranges.append((min(lo, 0.0), max(hi, 0.0)))
    below = max(-lo / (hi - lo) for lo, hi in ranges if hi > lo)
    below = min(below, 0.9)   # keep some room above zero when a range is all negative
    for ax, (lo, hi) in zip((a, b), ranges):
        if hi <= 0.0:
            hi = -lo * (1.0 - below) / below
        ax.set_ylim(min(lo, -below * hi / (1.0 - below)), hi)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("quadcopter")
    ap.add_argument("results")
    ap.add_argument("--alpha", default="1.00")
    ap.add_argument("--seed", default="1")
    ap.add_argument("--out", required=True)
    ap.add_argument("--every", default="2", help="seconds between limit evaluations")
    args, extra = ap.parse_known_args()
    extra = [e for e in extra if e != "--"]
    alpha = float(args.alpha)
    tmp = tempfile.mkdtemp(prefix="margin_")
    margin_json = os.path.join(tmp, "margin.json")
    subprocess.run([args.quadcopter, "margin", "--alpha", str(alpha), "--json", margin_json] + extra,
                   check=True, stdout=subprocess.DEVNULL)
    with open(margin_json) as f:
        table = json.load(f)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 7))
    drawn = False
    for cfg in CONFIGS:
        run = os.path.join(args.results, f"{cfg}_a{alpha:.2f}_s{args.seed}.csv")
        if not os.path.exists(run):
            continue
        out = os.path.join(tmp, f"{cfg}.csv")
        subprocess.run([args.quadcopter, "margin", "--alpha", str(alpha), "--along", run,
                        "--along-out", out, "--every", args.every] + extra,
                       check=True, stdout=subprocess.DEVNULL)
        d = read(out)
        ax1.plot(d["t"], d["kp_total"], color=COLORS[cfg], label=LABELS[cfg])
        # A crash (on the ground with the set-point in the air, NED z = 0 the ground): the
        # program restarts RCAC there, which is the drop of the gain.
        flight, down = read(run), False
        for t, z, z_sp in zip(flight["t"], flight["z"], flight["z_sp"]):
            if z > -0.05 and z_sp < -1.0 and not down:
                ax1.axvline(t, color=COLORS[cfg], ls=":", lw=1)
                ax1.annotate("crash, RCAC restarted", (t, 0.75), xycoords=("data", "axes fraction"),
                             xytext=(-3, 0), textcoords="offset points", ha="right", fontsize=7,
                             color=COLORS[cfg])
            down = z > -0.05 and z_sp < -1.0
        if cfg == "adaptive":
            ax1.plot(d["t"], d["kp_limit"], "k--", label="stability limit (along RCAC)")
        drawn = True
    if not drawn:
        sys.exit(f"plot_margin.py: no adaptive run logs for alpha {alpha:.2f}, seed {args.seed} "
                 f"in {args.results}")
    ax1.axhline(table["limit"]["kp"], color="0.6", lw=0.8,
                label=f"limit at theta_i = 0: {table['limit']['kp']:.3f} "
                      f"({table['limit']['frequency_hz']:.1f} Hz)")
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("total pitch-rate K_p")
    ax1.set_title(f"Drifting pitch-rate gain against the loop's stability limit (alpha {alpha:g})")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    kp = [r["kp"] for r in table["table"]]
    gm = [r["gain_margin_db"] if r["gain_margin_db"] is not None else float("nan")
          for r in table["table"]]
    pm = [r["phase_margin_deg"] if r["phase_margin_deg"] is not None else float("nan")
          for r in table["table"]]
    ax2.plot(kp, gm, "o-", color="tab:purple", label="gain margin [dB]")
    ax2.set_xlabel("total pitch-rate K_p")
    ax2.set_ylabel("gain margin [dB]", color="tab:purple")
    ax2.axhline(0, color="k", lw=0.8)
    ax3 = ax2.twinx()
    ax3.plot(kp, pm, "s-", color="tab:brown", label="phase margin [deg]")
    ax3.set_ylabel("phase margin [deg]", color="tab:brown")
    align_zeros(ax2, ax3)
    ax2.set_title("Margins of the linearised pitch-rate loop against the total K_p "
                  "(theta_i = 0; the loop is unstable below 0)", fontsize=10)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"plot_margin.py: wrote {args.out}")


if __name__ == "__main__":
    main()
