#!/usr/bin/python3
"""A small synthetic `longjump run` results folder from a `longjump simulate` output.

usage: make_results_fixture.py --longjump BIN --subject S [--variant 2d+|3d]
           [--phases flight,touchdown:toe_r,contact:toe_r,flight] [--duration 0.2,...]
           [--measured] [--stand-in TEXT] [--board-x X] OUTDIR

Simulates (zero torques, a forward speed), then writes into OUTDIR what the runner writes
(scripts/plot_experiment.py's contract): summary.json, trajectory.csv (+ .csv.json sidecar)
with the simulate columns plus <dof>_taudot (zeros), ref_<dof> (q plus a small offset) and,
for a model with a prosthesis, rsp_torque; nodes.csv (every 20 ms of each phase); and with
--measured a measured_grf.csv (the model's force, scaled, delayed and noisy). The numbers
are not a solution of anything: they only exercise the plotting. Debian's python3 + numpy.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
import numpy as np  # noqa: E402

from longjump_table import read_table  # noqa: E402

TABLE_FORMAT = "longjump-table-metadata-1"
trapz = getattr(np, "trapezoid", None) or np.trapz  # numpy 2 renamed it


def run_json(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def write_table(path, names, cols, comments=None):
    """A longjump CSV table; with comments also its PATH.json sidecar."""
    data = np.column_stack([np.asarray(cols[n], dtype=float) for n in names])
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(names) + "\n")
        for row in data:
            f.write(",".join(f"{v:.9g}" for v in row) + "\n")
    if comments is not None:
        meta = {"format": TABLE_FORMAT, "table": os.path.basename(path), "columns": names,
                "rows": len(data), "comments": comments}
        with open(path + ".json", "w", encoding="utf-8") as f:
            json.dump(meta, f, indent=2)


def correlation(a, b):
    if len(a) < 2 or np.std(a) == 0 or np.std(b) == 0:
        return None
    return float(np.corrcoef(a, b)[0, 1])


def make_fixture(longjump, outdir, subject, variant="2d+",
                 phases="flight,touchdown:toe_r,contact:toe_r,flight",
                 durations="0.2,0.1,0.2,0.2", measured=False, stand_in=None, board_x=None,
                 speed=5.0, height=0.02, seed=1):
    os.makedirs(outdir, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        sim_csv = os.path.join(tmp, "sim.csv")
        sim = run_json([longjump, "simulate", "--subject", subject, "--variant", variant,
                        "--phases", phases, "--duration", durations, "--speed", str(speed),
                        "--height", str(height), "-o", sim_csv, "--json"])
        comments, data = read_table(sim_csv)
    model = run_json([longjump, "model", subject, "--variant", variant, "--json"])
    names = list(data.dtype.names)
    col = {n: np.asarray(data[n], dtype=float) for n in names}
    t = col["t"]
    dofs = [d["name"] for d in model["dofs"]]
    actuated = [d["name"] for d in model["dofs"] if d.get("actuated")]
    mass = float(model["mass_kg"])
    rng = np.random.default_rng(seed)

    # The reference: q plus a small offset (1 cm, 2 deg) and a slow wobble.
    for k, dof in enumerate(dofs):
        translation = dof.endswith(("_tx", "_ty", "_tz"))
        amp = 0.01 if translation else math.radians(2.0)
        col["ref_" + dof] = col[dof] + amp * (1 + 0.5 * np.sin(2 * math.pi * 3 * t + k))
        col[dof + "_taudot"] = np.zeros_like(t)
    extra = [a + "_taudot" for a in actuated] + ["ref_" + d for d in dofs]
    passive = model.get("passive_ankle")
    if passive:
        q, qd = col[passive["dof"]], col[passive["dof"] + "_qdot"]
        col["rsp_torque"] = (-passive["stiffness_Nm_per_rad"] * (q - passive["rest_angle_rad"])
                             - passive["damping_Nms_per_rad"] * qd)
        extra.append("rsp_torque")
    traj_names = names + extra
    comments = [f"longjump run: fixture {subject}/{variant}"] + comments[1:]
    write_table(os.path.join(outdir, "trajectory.csv"), traj_names, col, comments)

    # Phases and contacts of the summary, from the simulate summary.
    counts, summary_phases, contacts = {}, [], []
    grf_rows = []
    for k, p in enumerate(sim["phases"]):
        kind, _, point = p["phase"].partition(":")
        counts[kind] = counts.get(kind, 0) + 1
        name = f"{kind}_{counts[kind]}"
        summary_phases.append({"name": name, "kind": kind, "point": point,
                               "start_s": p["t_start_s"], "end_s": p["t_end_s"]})
        if kind != "contact":
            continue
        rows = col["phase"] == k
        tc, fz, fx = t[rows], col["grf_z"][rows], col["grf_x"][rows]
        side = ("right" if point.endswith("_r") else "left" if point.endswith("_l") else
                "right" if model.get("amputation") in (None, "right") else "left")
        contact = {"phase": name, "point": point, "side": side, "start_s": p["t_start_s"],
                   "end_s": p["t_end_s"], "contact_time_s": p["t_end_s"] - p["t_start_s"],
                   "peak_grf_N": float(fz.max()) if len(fz) else 0.0,
                   "vertical_impulse_Ns": float(trapz(fz, tc)) if len(fz) > 1 else 0.0,
                   "measured": None}
        if measured and len(tc) > 1:
            delay = 0.002
            mz = 0.95 * np.interp(tc - delay, tc, fz, left=0.0) + rng.normal(0, 15, len(tc))
            mx = 0.9 * np.interp(tc - delay, tc, fx, left=0.0) + rng.normal(0, 10, len(tc))
            my = rng.normal(0, 5, len(tc))
            grf_rows.append((tc, np.full(len(tc), len(contacts) + 1), mx, my, mz))
            bw = mass * 9.81
            rz, rx = math.sqrt(np.mean((fz - mz) ** 2)), math.sqrt(np.mean((fx - mx) ** 2))
            contact["measured"] = {
                "contact_time_s": float(tc[-1] - tc[0]), "peak_grf_N": float(mz.max()),
                "vertical_impulse_Ns": float(trapz(mz, tc)),
                "r_vertical": correlation(fz, mz), "r_horizontal": correlation(fx, mx),
                "rmse_vertical_N": rz, "rmse_vertical_pct_bw": 100 * rz / bw,
                "rmse_horizontal_N": rx, "rmse_horizontal_pct_bw": 100 * rx / bw}
        contacts.append(contact)
    if grf_rows:
        stacked = [np.concatenate(c) for c in zip(*grf_rows)]
        write_table(os.path.join(outdir, "measured_grf.csv"),
                    ["t", "contact", "force_x", "force_y", "force_z"],
                    dict(zip(["t", "contact", "force_x", "force_y", "force_z"], stacked)))

    # Shooting nodes: every 20 ms of each phase (and its end).
    node_cols = {"phase": [], "node": [], "t": []}
    states = dofs + [d + "_qdot" for d in dofs]
    controls = [a + "_taudot" for a in actuated] + ["ref_" + d for d in dofs]
    loads = ["grf_x", "grf_y", "grf_z"]
    for c in states + controls + loads:
        node_cols[c] = []
    for k, p in enumerate(summary_phases):
        rows = np.flatnonzero(col["phase"] == k)
        if not len(rows):
            continue
        picks = np.unique(np.append(rows[::20], rows[-1]))
        for j, i in enumerate(picks):
            node_cols["phase"].append(k)
            node_cols["node"].append(j)
            for c in ["t"] + states + controls + loads:
                node_cols[c].append(col[c][i])
    node_names = list(node_cols)
    write_table(os.path.join(outdir, "nodes.csv"), node_names, node_cols)

    # Reconstruction errors, as the runner would report them.
    trans = [d for d in dofs if d.endswith(("_tx", "_ty", "_tz"))]
    rots = [d for d in dofs if d not in trans]

    def rmse(group):
        return float(math.sqrt(np.mean([np.mean((col[d] - col["ref_" + d]) ** 2)
                                        for d in group]))) if group else None

    summary = {
        "experiment_name": f"fixture-{subject}-{variant}",
        "subject": subject, "variant": variant, "status": "converged",
        "stand_in": stand_in, "body_mass_kg": mass, "phases": summary_phases,
        "contacts": contacts, "board_x_m": board_x,
        "rmse_translation_m": rmse(trans), "rmse_rotation_rad": rmse(rots),
        "jump_distance_m": (float(col["com_x"][-1] - board_x) if board_x is not None
                            else None),
        "solver": {"iterations": 0, "note": "fixture: not a solution"},
    }
    with open(os.path.join(outdir, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=2)
    return outdir


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir")
    ap.add_argument("--longjump", required=True, help="the longjump executable")
    ap.add_argument("--subject", required=True)
    ap.add_argument("--variant", default="2d+")
    ap.add_argument("--phases", default="flight,touchdown:toe_r,contact:toe_r,flight")
    ap.add_argument("--duration", default="0.2,0.1,0.2,0.2")
    ap.add_argument("--measured", action="store_true", help="write measured_grf.csv")
    ap.add_argument("--stand-in", default=None)
    ap.add_argument("--board-x", type=float, default=None)
    a = ap.parse_args()
    print(make_fixture(a.longjump, a.outdir, a.subject, a.variant, a.phases, a.duration,
                       a.measured, a.stand_in, a.board_x))


if __name__ == "__main__":
    main()
