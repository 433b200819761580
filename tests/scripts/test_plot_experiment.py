#!/usr/bin/python3
"""Tests of scripts/plot_experiment.py on synthetic results folders (make_results_fixture.py).

usage: test_plot_experiment.py LONGJUMP_BINARY   (or LONGJUMP_CLI in the environment)

Exit status 77 (CTest: skipped) when numpy or matplotlib is absent. Debian's python3.
"""
import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "..", "scripts")
PLOTTER = os.path.join(SCRIPTS, "plot_experiment.py")
STICK = os.path.join(SCRIPTS, "plot_stick_figure.py")
SKIP = 77

try:
    import matplotlib  # noqa: F401
    import numpy  # noqa: F401
except ImportError as e:
    print(f"SKIPPED: {e} (the plotting scripts need numpy and matplotlib)")
    sys.exit(SKIP)

sys.path.insert(0, HERE)
sys.path.insert(0, SCRIPTS)
from make_results_fixture import make_fixture  # noqa: E402

LONGJUMP = os.environ.get("LONGJUMP_CLI")
ALL = ["reconstruction.png", "com.png", "grf.png", "stance_joints.png", "stick.png"]
FLIGHT_ONLY = ["reconstruction.png", "com.png", "stick.png"]
STAND_IN = ("no long jump of this subject was measured; the reference is the sprint step of "
            "sprinter-ja1 scaled to the subject's height, until the C3D is processed")


def plot(folder, *extra):
    return subprocess.run([sys.executable, PLOTTER, folder, *extra], capture_output=True,
                          text=True, timeout=120)


class PlotExperimentTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="plot_experiment_")
        d = lambda name: os.path.join(cls.tmp, name)  # noqa: E731
        # 2d+, two contacts, measured plates, a stand-in reference, a board.
        cls.two = make_fixture(
            LONGJUMP, d("nonamputee_2d"), "nonamputee", "2d+",
            "flight,touchdown:toe_r,contact:toe_r,flight,touchdown:toe_l,contact:toe_l,flight",
            "0.2,0.1,0.2,0.15,0.1,0.15,0.05", measured=True, stand_in=STAND_IN, board_x=0.4)
        # 3d with a prosthesis: a contact on rsp_tip, one on toe_l; no plates, no board.
        cls.rsp3d = make_fixture(
            LONGJUMP, d("amputee_3d"), "amputee", "3d",
            "flight,touchdown:rsp_tip,contact:rsp_tip,flight,touchdown:toe_l,contact:toe_l,flight",
            "0.2,0.1,0.2,0.15,0.1,0.15,0.05")
        # One phase: a flight, no contacts.
        cls.flight = make_fixture(LONGJUMP, d("flight_3d"), "nonamputee", "3d", "flight", "0.1")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def assertFigures(self, outdir, names, absent=()):
        for name in names:
            path = os.path.join(outdir, name)
            self.assertTrue(os.path.isfile(path), path)
            size = os.path.getsize(path)
            self.assertGreater(size, 1000, path)
            self.assertLess(size, 300 * 1024, path)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", path)
        for name in absent:
            self.assertFalse(os.path.exists(os.path.join(outdir, name)), name)

    def run_ok(self, folder, *extra):
        r = plot(folder, *extra)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        return r

    def copy(self, folder, name):
        dst = os.path.join(self.tmp, name)
        shutil.rmtree(dst, ignore_errors=True)
        shutil.copytree(folder, dst, ignore=shutil.ignore_patterns("*.png", "png"))
        return dst

    def test_2d_two_contacts_measured(self):
        self.run_ok(self.two)
        self.assertFigures(self.two, ALL)

    def test_3d_prosthesis_without_plates_into_outdir(self):
        out = os.path.join(self.rsp3d, "figures")
        self.run_ok(self.rsp3d, "-o", out)
        self.assertFigures(out, ALL)
        self.assertFalse(os.path.exists(os.path.join(self.rsp3d, "com.png")))

    def test_flight_only_skips_contact_figures(self):
        r = self.run_ok(self.flight)
        self.assertIn("skipped", r.stdout)
        self.assertFigures(self.flight, FLIGHT_ONLY, absent=["grf.png", "stance_joints.png"])

    def test_stand_in_in_every_title_and_stance_joints(self):
        import plot_experiment as pe

        with contextlib.redirect_stdout(io.StringIO()):
            res = pe.Results(self.two)
            lines = pe.header(res)
            self.assertEqual(len(lines), 2)
            self.assertIn("STAND-IN", lines[1])
            self.assertLess(len(lines[1]), 130)
            self.assertEqual(len(pe.header(pe.Results(self.rsp3d))), 1)
            # The prosthetic side: its ankle is rsp_ankle with the passive torque.
            res = pe.Results(self.rsp3d)
            side, joints = pe.stance_joints(res, res.contacts[0])
            self.assertEqual(side, "r")
            self.assertEqual(joints[2][1:], ("rsp_ankle", "rsp_torque"))
            side, joints = pe.stance_joints(res, res.contacts[1])
            self.assertEqual((side, joints[2][1:]), ("l", ("ankle_l_flexion",
                                                            "ankle_l_flexion_tau")))
            groups = dict(pe.dof_groups(res))
            self.assertIn("rsp_ankle", groups["right leg (RSP)"])

    def test_missing_or_malformed_file_exits_2(self):
        cases = []
        d = self.copy(self.two, "no_summary")
        os.remove(os.path.join(d, "summary.json"))
        cases.append((d, "summary.json"))
        d = self.copy(self.two, "no_trajectory")
        os.remove(os.path.join(d, "trajectory.csv"))
        cases.append((d, "trajectory.csv"))
        d = self.copy(self.two, "bad_summary")
        with open(os.path.join(d, "summary.json"), "w") as f:
            f.write('{"experiment_name": "x", ')
        cases.append((d, "summary.json"))
        d = self.copy(self.two, "summary_without_phases")
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        del s["phases"]
        with open(os.path.join(d, "summary.json"), "w") as f:
            json.dump(s, f)
        cases.append((d, "summary.json"))
        d = self.copy(self.two, "truncated_trajectory")
        with open(os.path.join(d, "trajectory.csv")) as f:
            head = f.readline()
        with open(os.path.join(d, "trajectory.csv"), "w") as f:
            f.write(head)
        cases.append((d, "trajectory.csv"))
        d = self.copy(self.two, "no_sidecar")
        os.remove(os.path.join(d, "trajectory.csv.json"))
        cases.append((d, "trajectory.csv"))
        d = self.copy(self.two, "bad_sidecar")
        with open(os.path.join(d, "trajectory.csv.json"), "w") as f:
            f.write("{")
        cases.append((d, "trajectory.csv.json"))
        d = self.copy(self.two, "bad_measured")
        with open(os.path.join(d, "measured_grf.csv"), "w") as f:
            f.write("t,contact,force_x,force_y,force_z\n0,9,0,0,0\n0.001,9,0,0,0\n")
        cases.append((d, "measured_grf.csv"))
        cases.append((os.path.join(self.tmp, "does_not_exist"), "does_not_exist"))
        # The exit status of the script itself; the other cases in-process (faster).
        r = plot(cases[0][0])
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn(cases[0][1], r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        import plot_experiment as pe

        for folder, name in cases:
            with self.subTest(folder=os.path.basename(folder)):
                err, out = io.StringIO(), io.StringIO()
                with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
                    status = pe.main([folder])
                self.assertEqual(status, 2, out.getvalue() + err.getvalue())
                self.assertIn(name, err.getvalue())
                self.assertEqual(len(err.getvalue().strip().splitlines()), 1, err.getvalue())
                self.assertFalse(os.path.exists(os.path.join(folder, "com.png")))

    def test_plot_stick_figure_cli_still_works(self):
        out = os.path.join(self.tmp, "stick_cli.png")
        r = subprocess.run([sys.executable, STICK, os.path.join(self.two, "trajectory.csv"),
                            "-o", out, "--frames", "6"], capture_output=True, text=True,
                           timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertFigures(self.tmp, ["stick_cli.png"])


if __name__ == "__main__":
    if len(sys.argv) > 1 and not sys.argv[1].startswith("-"):
        LONGJUMP = sys.argv.pop(1)
    if not LONGJUMP or not os.access(LONGJUMP, os.X_OK):
        print(f"usage: {sys.argv[0]} LONGJUMP_BINARY (or LONGJUMP_CLI): got {LONGJUMP!r}")
        sys.exit(2)
    unittest.main(verbosity=2)
