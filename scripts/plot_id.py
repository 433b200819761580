#!/usr/bin/python3
"""Figure of an inverse-dynamics result (`longjump id ... -o OUT.csv`).

usage: plot_id.py OUT.csv [-o OUT.png]

Four panels over time: the summed measured loads (grf_x, grf_z), the residual loads at the
floating base (forces in N, moments in N m: what the measured loads leave unexplained), and
the sagittal hip, knee and ankle torques of both sides. Shaded: frames with a measured load.
Debian's /usr/bin/python3 with numpy and matplotlib.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from longjump_table import read_table  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("-o", "--output")
    a = ap.parse_args()
    comments, d = read_table(a.csv)
    names = d.dtype.names
    t = d["time"]
    loaded = np.hypot(d["grf_x"], d["grf_z"]) > 150.0  # above the filter's ringing

    fig, ax = plt.subplots(4, 1, figsize=(10, 11), sharex=True)

    def shade(axis):
        edges = np.flatnonzero(np.diff(loaded.astype(int)))
        starts = ([0] if loaded[0] else []) + [e + 1 for e in edges if not loaded[e]]
        ends = [e for e in edges if loaded[e]] + ([len(t) - 1] if loaded[-1] else [])
        for s, e in zip(starts, ends):
            axis.axvspan(t[s], t[e], color="0.9", zorder=0)

    ax[0].plot(t, d["grf_z"], label="vertical (z)")
    ax[0].plot(t, d["grf_x"], label="forward (x)")
    ax[0].set_ylabel("measured load / N")
    residuals = [n for n in names if n.startswith("residual_")]
    for n in residuals:
        dof = n[len("residual_"):]
        if dof.endswith(("_tx", "_ty", "_tz")):
            ax[1].plot(t, d[n], label=dof)
        else:
            ax[2].plot(t, d[n], label=dof)
    ax[1].set_ylabel("residual force / N")
    ax[2].set_ylabel("residual moment / N m")
    for joint, style in (("hip", "-"), ("knee", "--"), ("ankle", ":")):
        for side, colour in (("r", "C3"), ("l", "C0")):
            for n in (f"{joint}_{side}_flexion_tau", f"{joint}_{side}_tau"):
                if n in names:
                    ax[3].plot(t, d[n], style, color=colour, label=n[: -len("_tau")])
    ax[3].set_ylabel("joint torque / N m")
    ax[3].set_xlabel("time / s")
    for axis in ax:
        shade(axis)
        axis.axhline(0, color="0.6", lw=0.5)
        axis.grid(alpha=0.3)
        if axis.lines:
            axis.legend(fontsize=7, ncol=3, loc="upper right")
    title = comments[0] if comments else a.csv
    fig.suptitle(title + "\n(shaded: a measured load acts)", fontsize=9)
    fig.tight_layout()
    out = a.output or os.path.splitext(a.csv)[0] + ".png"
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
