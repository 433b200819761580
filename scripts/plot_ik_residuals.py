#!/usr/bin/python3
"""Marker residuals of a `longjump ik` fit over time.

Usage: /usr/bin/python3 scripts/plot_ik_residuals.py REFERENCE_residuals.csv [-o out.png]

Reads the residual table written beside a reference motion (columns time, rms_m, max_m,
markers_used, then one column per marker, metres, empty where the marker was missing)
and draws the per-frame RMS and maximum over the markers, the markers with the largest
RMS over the trial, and the number of markers in the fit. Debian's python3 with numpy and
matplotlib only.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_table(path):
    with open(path) as f:
        lines = [l for l in f if l.strip() and not l.startswith("#")]
    names = [n.strip() for n in lines[0].split(",")]
    data = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
    return names, data


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("residuals")
    ap.add_argument("-o", "--output", default=None)
    ap.add_argument("--top", type=int, default=6, help="markers with the largest RMS to draw")
    a = ap.parse_args()
    names, d = read_table(a.residuals)
    col = {n: i for i, n in enumerate(names)}
    t = d[:, col["time"]]
    markers = names[4:]
    res = d[:, 4:] * 1e3
    rms_marker = np.sqrt(np.nanmean(res ** 2, axis=0))
    order = np.argsort(-np.nan_to_num(rms_marker, nan=-1))[: a.top]

    fig, ax = plt.subplots(3, 1, figsize=(9, 8), sharex=True,
                           gridspec_kw={"height_ratios": [2, 2, 1]})
    ax[0].plot(t, d[:, col["rms_m"]] * 1e3, label="RMS over markers", color="k")
    ax[0].plot(t, d[:, col["max_m"]] * 1e3, label="largest marker", color="tab:red", lw=0.8)
    ax[0].set_ylabel("residual / mm")
    ax[0].legend(loc="upper right")
    ax[0].set_title("marker residuals: " + a.residuals.split("/")[-1], fontsize=10)
    for i in order:
        ax[1].plot(t, res[:, i], lw=0.9, label="%s (RMS %.1f mm)" % (markers[i], rms_marker[i]))
    ax[1].set_ylabel("residual / mm")
    ax[1].legend(loc="upper right", fontsize=8, ncol=2)
    ax[2].plot(t, d[:, col["markers_used"]], color="tab:blue")
    ax[2].set_ylabel("markers")
    ax[2].set_xlabel("time / s")
    for x in ax:
        x.grid(alpha=0.3)
    fig.tight_layout()
    out = a.output or a.residuals.rsplit(".", 1)[0] + ".png"
    fig.savefig(out, dpi=120)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
