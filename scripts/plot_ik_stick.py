#!/usr/bin/python3
"""Stick figure of a `longjump ik` fit over the recorded markers, for a few frames.

Usage: /usr/bin/python3 scripts/plot_ik_stick.py REFERENCE_overlay.csv [-o out.png]
                                                [--frames 6] [--times 3.70,3.75,...]

Reads the overlay table written beside a reference motion (seg_<segment>_x/_y/_z: segment
origins, i.e. joint centres; pt_<point>_x/...: named points such as toe_r, heel_l, head,
hand_r, rsp_tip; rec_<marker>_x/...: recorded markers; fit_<marker>_x/...: the model's
markers), and draws, per chosen frame, the sagittal (x-z) and frontal (y-z) views: the
model's segments as lines, recorded markers as dots and fitted markers as crosses, with a
thin line from each recorded marker to its fitted position. Debian's python3 with numpy
and matplotlib only.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Parent of each segment (docs/coordinates.md); a line joins their origins.
PARENT = {
    "mid_trunk": "lower_trunk", "upper_trunk": "mid_trunk", "head": "upper_trunk",
    "upper_arm_r": "upper_trunk", "forearm_r": "upper_arm_r", "hand_r": "forearm_r",
    "upper_arm_l": "upper_trunk", "forearm_l": "upper_arm_l", "hand_l": "forearm_l",
    "thigh_r": "lower_trunk", "shank_r": "thigh_r", "foot_r": "shank_r",
    "thigh_l": "lower_trunk", "shank_l": "thigh_l", "foot_l": "shank_l",
    "rsp_upper": "shank_r", "rsp_middle": "rsp_upper", "rsp_lower": "rsp_middle",
}
# Named points drawn from a segment origin: (segment, point).
ENDS = [("head", "head"), ("hand_r", "hand_r"), ("hand_l", "hand_l"), ("foot_r", "toe_r"),
        ("foot_r", "heel_r"), ("foot_l", "toe_l"), ("foot_l", "heel_l"), ("rsp_lower", "rsp_tip")]


def read_table(path):
    with open(path) as f:
        lines = [l for l in f if l.strip() and not l.startswith("#")]
    names = [n.strip() for n in lines[0].split(",")]
    data = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
    return {n: data[:, i] for i, n in enumerate(names)}, names


def xyz(t, prefix, name, r):
    k = prefix + name
    if k + "_x" not in t:
        return None
    return np.array([t[k + "_x"][r], t[k + "_y"][r], t[k + "_z"][r]])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("overlay")
    ap.add_argument("-o", "--output", default=None)
    ap.add_argument("--frames", type=int, default=6, help="number of evenly spaced frames")
    ap.add_argument("--times", default=None, help="comma-separated times (s) instead")
    a = ap.parse_args()
    t, names = read_table(a.overlay)
    time = t["time"]
    if a.times:
        rows = [int(np.argmin(np.abs(time - float(s)))) for s in a.times.split(",")]
    else:
        rows = list(np.linspace(0, len(time) - 1, a.frames).round().astype(int))
    markers = sorted({n[4:-2] for n in names if n.startswith("rec_") and n.endswith("_x")})
    segs = sorted({n[4:-2] for n in names if n.startswith("seg_") and n.endswith("_x")})

    fig, ax = plt.subplots(2, len(rows), figsize=(2.6 * len(rows), 8), squeeze=False,
                           gridspec_kw={"height_ratios": [3, 3]})
    for c, r in enumerate(rows):
        for row, (i, j, lab) in enumerate([(0, 2, "x"), (1, 2, "y")]):
            axis = ax[row][c]
            for s in segs:
                p = PARENT.get(s)
                if p and p in segs:
                    a0, a1 = xyz(t, "seg_", p, r), xyz(t, "seg_", s, r)
                    axis.plot([a0[i], a1[i]], [a0[j], a1[j]], color="k", lw=2)
            for s, pt in ENDS:
                a0, a1 = xyz(t, "seg_", s, r), xyz(t, "pt_", pt, r)
                if a0 is not None and a1 is not None:
                    axis.plot([a0[i], a1[i]], [a0[j], a1[j]], color="k", lw=2)
            for m in markers:
                pr, pf = xyz(t, "rec_", m, r), xyz(t, "fit_", m, r)
                if pr is None or not np.all(np.isfinite(pr)):
                    continue
                axis.plot([pr[i], pf[i]], [pr[j], pf[j]], color="tab:red", lw=0.7)
                axis.plot(pr[i], pr[j], "o", ms=3, color="tab:blue")
                axis.plot(pf[i], pf[j], "x", ms=4, color="tab:red")
            axis.set_aspect("equal")
            axis.set_xlabel(lab + " / m")
            if c == 0:
                axis.set_ylabel("z / m")
            axis.grid(alpha=0.3)
            if row == 0:
                axis.set_title("t = %.3f s" % time[r], fontsize=9)
    fig.suptitle("model (black), recorded markers (blue dots), fitted markers (red crosses): "
                 + a.overlay.split("/")[-1], fontsize=9)
    fig.tight_layout()
    out = a.output or a.overlay.rsplit(".", 1)[0] + "_stick.png"
    fig.savefig(out, dpi=110)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
