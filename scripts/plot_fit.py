#!/usr/bin/python3
"""Draws the report of `longjump fit-muscles`.

usage: plot_fit.py REPORT_JSON OUTPUT_PNG

One panel per fitted coordinate: tau_max and tau_min over the angle at zero speed before
(dashed) and after (solid) the fit, the bounds at the motion's own states after the fit
(small dots), and the demanded torques of the motion on top (black).
Debian's python3 with numpy and matplotlib only.
"""
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


from longjump_table import read_csv  # noqa: E402

DEG = 180.0 / math.pi


def read(path):
    return read_csv(path)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        report = json.load(f)
    dofs = report.get("dofs", [])
    if not dofs:
        sys.exit("no fitted coordinates in the report")
    cols = min(4, len(dofs))
    rows = int(math.ceil(len(dofs) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows), squeeze=False)
    for i, d in enumerate(dofs):
        ax = axes[i // cols][i % cols]
        c = read(d["curves_csv"])
        s = read(d["samples_csv"])
        q = c["q"] * DEG
        ax.plot(q, c["tau_max_before"], color="tab:red", linestyle="--", linewidth=1,
                label="tau_max, qdot = 0, defaults")
        ax.plot(q, c["tau_min_before"], color="tab:blue", linestyle="--", linewidth=1,
                label="tau_min, qdot = 0, defaults")
        ax.plot(q, c["tau_max_after"], color="tab:red", linewidth=1.5, label="tau_max, qdot = 0, fitted")
        ax.plot(q, c["tau_min_after"], color="tab:blue", linewidth=1.5, label="tau_min, qdot = 0, fitted")
        ax.scatter(s["q"] * DEG, s["tau_max_after"], s=4, color="salmon",
                   label="tau_max at the motion's speeds")
        ax.scatter(s["q"] * DEG, s["tau_min_after"], s=4, color="lightblue",
                   label="tau_min at the motion's speeds")
        ax.scatter(s["q"] * DEG, s["tau"], s=6, color="black", label="demanded torque")
        names = ", ".join(
            "%s %s" % (m["direction"], "%.2f->%.2f" % (m["max_activation_before"] or float("inf"),
                                                     m["max_activation_after"] or float("inf")))
            for m in d.get("muscles", []))
        ax.set_title("%s (a_max %s)\n%s" % (d["dof"], report["a_max"], names), fontsize=8)
        ax.axhline(0, color="grey", linewidth=0.5)
        ax.set_xlabel("q / deg", fontsize=8)
        ax.set_ylabel("torque / N m", fontsize=8)
        ax.tick_params(labelsize=7)
    for i in range(len(dofs), rows * cols):
        axes[i // cols][i % cols].axis("off")
    axes[0][0].legend(fontsize=6)
    fig.suptitle("Torque-muscle fit of %s (%s) to %s" % (report["subject"], report["variant"],
                                                        report["motion"]), fontsize=9)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
