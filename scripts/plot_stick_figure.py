#!/usr/bin/python3
"""Stick figures of a `longjump simulate` CSV (sagittal view) and its ground reaction force.

    scripts/plot_stick_figure.py simulation.csv [-o figure.png] [--frames 12]

Reads the joint-centre and point columns the simulate command writes (*_origin_x/z,
<point>_x/z) and the segment tree from its '# segments:' comment line. Debian's python3
with numpy and matplotlib only.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from longjump_table import read_table  # noqa: E402


def read(path):
    comments, data = read_table(path)
    return comments, {name: data[name] for name in data.dtype.names}


def tree(comments, key):
    for c in comments:
        if c.startswith(key + ":"):
            return [item for item in c[len(key) + 1:].split()]
    sys.exit(f"missing '# {key}:' comment line: is this a longjump simulate CSV?")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("-o", "--output", default=None, help="PNG file (default: CSV name .png)")
    ap.add_argument("--frames", type=int, default=12, help="number of stick figures")
    args = ap.parse_args()
    comments, col = read(args.csv)
    segments = [s.split("<") for s in tree(comments, "segments")]
    points = [p.split("@") for p in tree(comments, "points")]
    t = col["t"]
    frames = np.unique(np.linspace(0, len(t) - 1, args.frames).astype(int))

    fig, (ax, axf) = plt.subplots(2, 1, figsize=(12, 8), gridspec_kw={"height_ratios": [2, 1]})
    cmap = plt.get_cmap("viridis")
    for k, i in enumerate(frames):
        color = cmap(k / max(1, len(frames) - 1))
        for name, parent in segments:
            if parent:
                ax.plot([col[parent + "_origin_x"][i], col[name + "_origin_x"][i]],
                        [col[parent + "_origin_z"][i], col[name + "_origin_z"][i]],
                        color=color, lw=1.5)
        for pname, seg in points:
            ax.plot([col[seg + "_origin_x"][i], col[pname + "_x"][i]],
                    [col[seg + "_origin_z"][i], col[pname + "_z"][i]], color=color, lw=1.5)
        feet = [(p, s) for p, s in points if p.startswith(("toe", "heel"))]
        for side in ("_r", "_l"):
            pts = [p for p, _ in feet if p.endswith(side)]
            if len(pts) == 2:
                ax.plot([col[pts[0] + "_x"][i], col[pts[1] + "_x"][i]],
                        [col[pts[0] + "_z"][i], col[pts[1] + "_z"][i]], color=color, lw=1.5)
        ax.plot(col["com_x"][i], col["com_z"][i], "o", color=color, ms=4)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (forward) / m")
    ax.set_ylabel("z (up) / m")
    ax.set_title(comments[0] if comments else args.csv)

    for c, label in (("grf_x", "anterior-posterior"), ("grf_z", "vertical")):
        axf.plot(t, col[c], label=label)
    axf.set_xlabel("t / s")
    axf.set_ylabel("ground reaction force / N")
    axf.legend()
    phases = col["phase"]
    for i in np.nonzero(np.diff(phases))[0]:
        axf.axvline(t[i + 1], color="grey", lw=0.5, ls="--")
    fig.tight_layout()
    out = args.output or args.csv.rsplit(".", 1)[0] + ".png"
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
