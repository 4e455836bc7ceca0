#!/usr/bin/env python3
"""Figures (PNG) from a quadcopter program CSV log (examples/quadcopter, `--log FILE`).

  plot_flight.py mission LOG OUT.png       Hilbert mission: top view and altitude, setpoint vs
                                           actual, and the position error over time
  plot_flight.py step LOG OUT.png AXIS     step response of AXIS (x, y, z, yaw, roll, pitch):
                                           the stepped quantity, its setpoint, and the body rate
                                           with its setpoint (attitude axes) or the tilt

Needs python3-matplotlib and python3-numpy (scripts/deps.sh plots). The commands that made the
figures in docs/figures/ are in scripts/make_figures.sh.
"""
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


NEEDED = ["t", "x", "y", "z", "x_sp", "y_sp", "z_sp", "vx", "vy", "vz", "vx_sp", "vy_sp", "vz_sp",
          "roll", "pitch", "yaw", "roll_sp", "pitch_sp", "yaw_sp", "wx", "wy", "wz",
          "wx_sp", "wy_sp", "wz_sp"]


def fail(msg):
    sys.stderr.write(f"plot_flight.py: {msg}\n")
    sys.exit(2)


def load(path):
    """The columns the figures use, as a dict of arrays (reading only those keeps it fast)."""
    try:
        with open(path) as f:
            header = f.readline().strip().split(",")
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    missing = [c for c in NEEDED if c not in header]
    if missing:
        fail(f"{path}: not a quadcopter log (no column {missing[0]})")
    cols = [header.index(c) for c in NEEDED]
    data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
    if data.shape[0] == 0:
        fail(f"{path}: no rows")
    return {c: data[:, i] for i, c in enumerate(NEEDED)}


def mission(d, out):
    t = d["t"]
    # NED: north x, east y, altitude -z.
    fig = plt.figure(figsize=(11, 4.8))
    top = fig.add_subplot(1, 3, 1)
    top.plot(d["y_sp"], d["x_sp"], "k--", lw=1, label="setpoint")
    top.plot(d["y"], d["x"], "C0", lw=1.2, label="flown")
    top.set_xlabel("east (m)")
    top.set_ylabel("north (m)")
    top.set_aspect("equal", adjustable="datalim")
    top.set_title("top view")
    top.legend(loc="best", fontsize=8)
    top.grid(alpha=0.3)

    alt = fig.add_subplot(2, 3, (2, 3))
    alt.plot(t, -d["z_sp"], "k--", lw=1, label="setpoint")
    alt.plot(t, -d["z"], "C0", lw=1.2, label="flown")
    alt.set_ylabel("altitude (m)")
    alt.set_title("altitude")
    alt.legend(loc="best", fontsize=8)
    alt.grid(alpha=0.3)

    err = fig.add_subplot(2, 3, (5, 6), sharex=alt)
    e = np.sqrt((d["x_sp"] - d["x"]) ** 2 + (d["y_sp"] - d["y"]) ** 2 + (d["z_sp"] - d["z"]) ** 2)
    j_r = float(np.sqrt(np.mean(e**2)))
    err.plot(t, e, "C3", lw=1)
    err.set_xlabel("time (s)")
    err.set_ylabel("|r_sp - r| (m)")
    err.set_title(f"position error (J_r = {j_r:.3f} m)")
    err.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


STEP = {
    # axis: (column, setpoint column, unit, scale, rate column, rate setpoint column)
    "x": ("x", "x_sp", "m", 1.0, "vx", "vx_sp"),
    "y": ("y", "y_sp", "m", 1.0, "vy", "vy_sp"),
    "z": ("z", "z_sp", "m", -1.0, "vz", "vz_sp"),  # shown as altitude and climb rate
    "roll": ("roll", "roll_sp", "rad", 1.0, "wx", "wx_sp"),
    "pitch": ("pitch", "pitch_sp", "rad", 1.0, "wy", "wy_sp"),
    "yaw": ("yaw", "yaw_sp", "rad", 1.0, "wz", "wz_sp"),
}


def step(d, out, axis):
    if axis not in STEP:
        fail(f"unknown step axis '{axis}' ({', '.join(STEP)})")
    col, sp, unit, k, rate, rate_sp = STEP[axis]
    t = d["t"]
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    name = "altitude" if axis == "z" else axis
    a.plot(t, k * d[sp], "k--", lw=1, label="setpoint")
    a.plot(t, k * d[col], "C0", lw=1.4, label="response")
    a.set_ylabel(f"{name} ({unit})")
    a.set_title(f"{name} step response")
    a.legend(loc="best", fontsize=8)
    a.grid(alpha=0.3)
    if axis in ("roll", "pitch", "yaw"):
        b.plot(t, d[rate_sp], "k--", lw=1, label="rate setpoint (G_q output)")
        b.plot(t, d[rate], "C1", lw=1.2, label="body rate")
        b.set_ylabel(f"{rate} (rad/s)")
    else:
        vname = "climb rate" if axis == "z" else rate
        b.plot(t, k * d[rate_sp], "k--", lw=1, label="velocity setpoint (G_r output)")
        b.plot(t, k * d[rate], "C1", lw=1.2, label="velocity")
        b.set_ylabel(f"{vname} (m/s)")
    b.set_xlabel("time (s)")
    b.legend(loc="best", fontsize=8)
    b.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def main(argv):
    if len(argv) < 3 or argv[0] not in ("mission", "step") or (argv[0] == "step" and len(argv) != 4):
        sys.stderr.write(__doc__)
        return 2
    d = load(argv[1])
    if argv[0] == "mission":
        mission(d, argv[2])
    else:
        step(d, argv[2], argv[3])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
