#!/usr/bin/python3
"""Turns a `quadcopter experiment` results folder into the paper's figures (PNG).

    scripts/plot_experiment.py RESULTS_DIR [--out FIG_DIR] [--alpha A] [--seed K]

Needs python3 and Debian's python3-matplotlib (scripts/deps.sh plots). Reads RESULTS_DIR/summary.json,
the per-run logs <config>_a<alpha>_s<seed>.csv and their .spectrum.csv, and writes into FIG_DIR
(default RESULTS_DIR/figures):
  trajectory_a<alpha>.png      north/east track of the five configurations (and the setpoint)
  pitch_rate_error_a<alpha>.png  q_sp - q over time
  pitching_moment_a<alpha>.png   applied pitching moment M (N m) over time
  moment_spectrum_a<alpha>.png   one-sided amplitude spectrum of M
  pitch_gains_a<alpha>.png       adapted pitch-rate gains theta (K_p, K_i) over time, per adaptive config
  protections_a<alpha>.png       the drift protections compared: K_p and K_i over time (adaptive without
                                 deadzone, N1, and each protection), and per configuration the number of
                                 runs (all seeds) whose pitch-rate error oscillates
  costs.png                      bar chart of J_r and J_omega (mean, +- sd over seeds) per config and
                                 alpha, on log scales
A crash (the vehicle on the ground with its set-point in the air; the program then restarts RCAC)
is marked by a dotted vertical line in the time histories.
The time-history figures show the paper's five configurations; costs.png all of them.
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PAPER = ["fixed", "adaptive", "adaptive-n1", "adaptive-n2", "adaptive-n3"]
PROTECTIONS = ["adaptive-sigma", "adaptive-emod", "adaptive-projection", "adaptive-covbound"]
CONFIGS = PAPER + PROTECTIONS
LABELS = {"fixed": "fixed gain", "adaptive": "RCAC", "adaptive-n1": "RCAC + N1",
          "adaptive-n2": "RCAC + N2", "adaptive-n3": "RCAC + N3",
          "adaptive-sigma": "RCAC + sigma-mod", "adaptive-emod": "RCAC + e-mod",
          "adaptive-projection": "RCAC + projection", "adaptive-covbound": "RCAC + cov. bound"}
COLORS = {"fixed": "k", "adaptive": "tab:red", "adaptive-n1": "tab:blue",
          "adaptive-n2": "tab:green", "adaptive-n3": "tab:orange", "adaptive-sigma": "tab:purple",
          "adaptive-emod": "tab:brown", "adaptive-projection": "tab:pink", "adaptive-covbound": "tab:olive"}


def read_csv(path, columns):
    out = {c: [] for c in columns}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            for c in columns:
                out[c].append(float(row[c]))
    return out


def run_name(config, alpha, seed):
    return "%s_a%.2f_s%d" % (config, alpha, seed)


def crashes(d):
    """Times at which the vehicle reached the ground while its set-point was in the air (an
    unplanned touchdown: the crash after which the program restarts RCAC), one per episode.
    NED: z = 0 is the ground, the mission flies at negative z."""
    times, down = [], False
    for t, z, z_sp in zip(d["t"], d["z"], d["z_sp"]):
        now = z > -0.05 and z_sp < -1.0
        if now and not down:
            times.append(t)
        down = now
    return times


def mark_crashes(ax, d, label=True):
    """A vertical line at each crash of run d, labelled on the axes."""
    for t in crashes(d):
        ax.axvline(t, color="0.3", ls=":", lw=1)
        if label:
            ax.annotate("crash, RCAC restarted", (t, 1.0), xycoords=("data", "axes fraction"),
                        xytext=(-3, -3), textcoords="offset points", ha="right", va="top",
                        fontsize=6, color="0.3")


def panel_label(ax, text):
    """The configuration's name inside its panel (the y-axis carries the quantity and unit)."""
    ax.text(0.005, 0.95, text, transform=ax.transAxes, ha="left", va="top", fontsize=7,
            bbox=dict(facecolor="white", edgecolor="none", alpha=0.7, pad=1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results")
    ap.add_argument("--out")
    ap.add_argument("--alpha", type=float, action="append",
                    help="alpha of the time-history figures (default: every alpha)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the time-history figures")
    a = ap.parse_args()
    out = a.out or os.path.join(a.results, "figures")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(a.results, "summary.json")) as f:
        summary = json.load(f)
    alphas = a.alpha or summary["settings"]["alphas"]
    cols = ["t", "x", "y", "z", "x_sp", "y_sp", "z_sp", "e_w_pitch_true", "tau_y", "th_rate_pitch_p", "th_rate_pitch_i"]

    for alpha in alphas:
        all_logs = {}
        for c in CONFIGS:
            p = os.path.join(a.results, run_name(c, alpha, a.seed) + ".csv")
            if os.path.exists(p):
                all_logs[c] = read_csv(p, cols)
        logs = {c: d for c, d in all_logs.items() if c in PAPER}
        if not logs:
            continue
        tag = "a%.2f" % alpha

        fig, ax = plt.subplots(figsize=(6, 6))
        first = next(iter(logs.values()))
        ax.plot(first["y_sp"], first["x_sp"], "k--", lw=1, label="setpoint")
        for c, d in logs.items():
            ax.plot(d["y"], d["x"], color=COLORS[c], lw=0.8, label=LABELS[c])
        ax.set_xlabel("east [m]")
        ax.set_ylabel("north [m]")
        ax.set_aspect("equal")
        ax.legend(fontsize=8)
        ax.set_title("Hilbert mission, alpha = %.2f" % alpha)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "trajectory_%s.png" % tag), dpi=120)
        plt.close(fig)

        for key, name, ylabel, fn in [
            ("e_w_pitch_true", "pitch-rate error omega_sp - omega", "[rad/s]", "pitch_rate_error"),
            ("tau_y", "applied pitching moment M", "M [N m]", "pitching_moment"),
        ]:
            fig, axes = plt.subplots(len(logs), 1, figsize=(8, 1.6 * len(logs)), sharex=True, sharey=True)
            if len(logs) == 1:
                axes = [axes]
            for axx, (c, d) in zip(axes, logs.items()):
                axx.plot(d["t"], d[key], color=COLORS[c], lw=0.4)
                axx.set_ylabel(ylabel, fontsize=7)
                panel_label(axx, LABELS[c])
                mark_crashes(axx, d)
            axes[-1].set_xlabel("t [s]")
            fig.suptitle("%s, alpha = %.2f (dotted: a crash)" % (name, alpha), fontsize=9)
            fig.tight_layout()
            fig.savefig(os.path.join(out, "%s_%s.png" % (fn, tag)), dpi=120)
            plt.close(fig)

        fig, ax = plt.subplots(figsize=(8, 4))
        cutoff = summary["settings"].get("hf_cutoff_hz", 10.0)
        for c in PAPER:
            p = os.path.join(a.results, run_name(c, alpha, a.seed) + ".spectrum.csv")
            if os.path.exists(p):
                d = read_csv(p, ["f_hz", "amplitude_nm"])
                ax.semilogy(d["f_hz"], d["amplitude_nm"], color=COLORS[c], lw=0.7, label=LABELS[c])
        ax.axvline(cutoff, color="gray", ls=":", label="HF cutoff %.0f Hz" % cutoff)
        ax.set_xlabel("f [Hz]")
        ax.set_ylabel("|M(f)| [N m] (0.25 Hz bins)")
        ax.set_title("spectrum of the applied pitching moment, alpha = %.2f" % alpha)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "moment_spectrum_%s.png" % tag), dpi=120)
        plt.close(fig)

        adaptive = [c for c in CONFIGS[1:] if c in logs]
        fig, axes = plt.subplots(len(adaptive), 1, figsize=(8, 1.8 * len(adaptive)), sharex=True, sharey=True)
        if len(adaptive) == 1:
            axes = [axes]
        for axx, c in zip(axes, adaptive):
            d = logs[c]
            axx.plot(d["t"], d["th_rate_pitch_p"], color=COLORS[c], lw=1, label="K_p")
            axx.plot(d["t"], d["th_rate_pitch_i"], color=COLORS[c], lw=1, ls="--", label="K_i")
            axx.set_ylabel("theta", fontsize=7)
            panel_label(axx, LABELS[c])
            mark_crashes(axx, d)
            axx.legend(fontsize=7, loc="lower left")
        axes[-1].set_xlabel("t [s]")
        # G_omega's output is the normalised moment (+-1 = the vehicle's maximum): K_p multiplies
        # the rate error (rad/s), K_i its integral (rad).
        fig.suptitle("adapted pitch-rate gains theta, alpha = %.2f: K_p [normalised moment per rad/s], "
                     "K_i [normalised moment per rad] (dotted: a crash)" % alpha, fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "pitch_gains_%s.png" % tag), dpi=120)
        plt.close(fig)

        compared = [c for c in ["adaptive", "adaptive-n1"] + PROTECTIONS if c in all_logs]
        if compared:
            fig, axes = plt.subplots(1, 3, figsize=(14, 4))
            for k, (col, name) in enumerate([("th_rate_pitch_p", "K_p"), ("th_rate_pitch_i", "K_i")]):
                for c in compared:
                    axes[k].plot(all_logs[c]["t"], all_logs[c][col], color=COLORS[c], lw=0.9, label=LABELS[c])
                    mark_crashes(axes[k], all_logs[c], label=False)
                axes[k].set_xlabel("t [s] (dotted: a crash)")
                axes[k].set_ylabel("adapted pitch-rate %s" % name)
                axes[k].set_title("%s [%s]" % (name, "normalised moment per rad/s" if name == "K_p"
                                              else "normalised moment per rad"), fontsize=8)
            axes[0].legend(fontsize=7)
            counts, totals = [], []
            for c in compared:
                g = [r for r in summary["runs"] if r["config"] == c and abs(r["alpha"] - alpha) < 1e-9]
                counts.append(sum(1 for r in g if r["oscillation"]["detected"]))
                totals.append(len(g))
            axes[2].bar(range(len(compared)), totals, color="0.85", label="runs")
            axes[2].bar(range(len(compared)), counts, color=[COLORS[c] for c in compared], label="oscillating")
            axes[2].set_xticks(range(len(compared)))
            axes[2].set_xticklabels([LABELS[c] for c in compared], rotation=25, fontsize=7, ha="right")
            axes[2].set_ylabel("runs (all seeds)")
            axes[2].legend(fontsize=7)
            fig.suptitle("drift protections on G_omega, alpha = %.2f (gains: seed %d)" % (alpha, a.seed), fontsize=9)
            fig.tight_layout()
            fig.savefig(os.path.join(out, "protections_%s.png" % tag), dpi=120)
            plt.close(fig)

    agg = summary["aggregates"]
    all_alphas = summary["settings"]["alphas"]
    fig, axes = plt.subplots(1, 2, figsize=(14, 4.5))
    width = 0.8 / max(1, len(all_alphas))
    for k, (metric, ylabel) in enumerate([("J_r", "J_r [m]"), ("J_omega", "J_omega [rad/s]")]):
        ax = axes[k]
        for i, alpha in enumerate(all_alphas):
            xs, ms, sds = [], [], []
            for j, c in enumerate(CONFIGS):
                for g in agg:
                    if g["config"] == c and abs(g["alpha"] - alpha) < 1e-9:
                        xs.append(j + (i - (len(all_alphas) - 1) / 2) * width)
                        ms.append(g[metric]["mean"])
                        # null with one seed (no sample standard deviation): no error bar
                        sd = g[metric]["sd"]
                        sds.append(0.0 if sd is None else sd)
            ax.bar(xs, ms, width, yerr=sds, capsize=2, label="alpha = %.2f" % alpha)
        ax.set_xticks(range(len(CONFIGS)))
        ax.set_xticklabels([LABELS[c] for c in CONFIGS], rotation=20, fontsize=8)
        # Log scale: a configuration with a crashed run (J_r near 1 m) would flatten the others
        # (a few cm) to the axis.
        ax.set_yscale("log")
        ax.set_ylabel(ylabel + " (log scale)")
        ax.legend(fontsize=8)
    fig.suptitle("cost per configuration (mean +- sample sd over seeds)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "costs.png"), dpi=120)
    plt.close(fig)
    print("plot_experiment: figures in", out)


if __name__ == "__main__":
    main()
