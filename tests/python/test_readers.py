"""The Python readers (python/mmd) against the files mmd wrote, read here
independently with the csv and json modules: every cell, NaN (never 0)
for a point or case that failed.  Run by test_python (make test) as
    MMD_BUILD=build python3 -m unittest discover -s tests/python
from the repository."""

import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.path.join(REPO, os.environ.get("MMD_BUILD", "build"))
MMD = os.path.join(BUILD, "mmd")
sys.path.insert(0, os.path.join(REPO, "python"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import mmd  # noqa: E402

# The columns written for every point (docs/outputs.md).
POINT = {"delta_deg", "handwheel_deg", "beta_deg", "converged", "sim_time_s",
         "rhs_evals", "status"}


def run(*args, ok=(0,)):
    p = subprocess.run([MMD] + list(args), stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
    if p.returncode not in ok:
        raise AssertionError("mmd %s: exit %d\n%s" % (" ".join(args),
                                                     p.returncode, p.stderr))
    return p


def csv_rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def number(cell):
    return math.nan if cell == "" else float(cell)


def same(a, b):
    return (math.isnan(a) and math.isnan(b)) or a == b


class Diagram(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="mmd-python-")
        cls.good = os.path.join(cls.tmp, "good")
        run("diagram", "--model", os.path.join(BUILD, "tests/plugins/good.so"),
            "--steer", "-4:4:2", "--beta", "-3:3:1.5", "--no-plot", "-q",
            "-o", cls.good)
        # fault_null.so dereferences NULL where |beta| > 5 deg: those points
        # crash (exit 4, the rest written)
        cls.faulty = os.path.join(cls.tmp, "faulty")
        run("diagram", "--model", os.path.join(BUILD, "tests/plugins/fault_null.so"),
            "--steer", "-4:4:2", "--beta", "-7.5:7.5:1.5", "--no-plot", "-q",
            "--min-converged", "0", "-o", cls.faulty, ok=(0, 4))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def check_cells(self, folder):
        d = mmd.read_diagram(folder)
        rows = csv_rows(os.path.join(folder, "mmd.csv"))
        self.assertEqual(len(d), len(rows))
        self.assertEqual(list(d.columns), list(rows[0].keys()))
        for i, row in enumerate(rows):
            for col, cell in row.items():
                got = d[col].iloc[i]
                if col == "status":
                    self.assertEqual(got, cell)
                else:
                    self.assertTrue(same(float(got), number(cell)),
                                    "row %d %s: %r against %r" % (i, col, got, cell))
        return d, rows

    def test_every_cell_is_the_files(self):
        d, rows = self.check_cells(self.good)
        self.assertEqual(len(rows), 5 * 5)
        self.assertTrue((d["converged"] == 1).all())

    def test_failed_points_are_nan_never_zero(self):
        d, rows = self.check_cells(self.faulty)
        failed = [i for i, r in enumerate(rows) if r["converged"] != "1"]
        # |beta| > 5: 7.5 and 6 on both sides, on each of 5 delta-lines
        self.assertEqual(len(failed), 4 * 5)
        results = [c for c in d.columns if c not in POINT]
        self.assertIn("ay_g", results)
        self.assertIn("cn", results)
        for i in failed:
            self.assertTrue(rows[i]["status"].startswith("crashed:"))
            self.assertGreater(abs(float(rows[i]["beta_deg"])), 5)
            for c in results:
                self.assertTrue(math.isnan(d[c].iloc[i]), "row %d %s" % (i, c))
        ok = [i for i in range(len(rows)) if i not in failed]
        self.assertTrue(all(not math.isnan(d["ay_g"].iloc[i]) for i in ok))

    def test_metrics_and_run_are_the_files(self):
        d = mmd.read_diagram(self.good)
        with open(os.path.join(self.good, "metrics.json")) as f:
            self.assertEqual(d.attrs["metrics"], json.load(f))
        with open(os.path.join(self.good, "run.json")) as f:
            self.assertEqual(d.attrs["run"], json.load(f))
        self.assertIn("understeer_gradient_deg_per_g", d.attrs["metrics"])

    def test_plot_draws_every_line_in_the_styles_colours(self):
        d = mmd.read_diagram(self.faulty)
        fig, ax = plt.subplots()
        mmd.plot_mmd(ax, d)
        delta = [ln for ln in ax.lines if ln.get_linestyle() == "-"
                 and ln.get_color() == mmd.style.rgb_hex(mmd.style.ROLES["delta"])]
        beta = [ln for ln in ax.lines if ln.get_linestyle() == "--"
                and ln.get_color() == mmd.style.rgb_hex(mmd.style.ROLES["beta"])]
        self.assertEqual(len(delta), 5)
        self.assertEqual(len(beta), 11)
        # a delta-line holds its points, NaN where the model crashed
        for ln in delta:
            y = list(ln.get_ydata())
            self.assertEqual(len(y), 11)
            self.assertEqual(sum(1 for v in y if math.isnan(v)), 4)
        self.assertEqual(ax.get_xlabel(), mmd.style.WORDS["ay"])
        self.assertEqual(ax.get_ylabel(), mmd.style.WORDS["cn"])
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        self.assertIn(mmd.style.WORDS["delta_lines"], labels)
        self.assertIn(mmd.style.WORDS["beta_lines"], labels)
        out = os.path.join(self.tmp, "plot.png")
        fig.savefig(out)
        plt.close(fig)
        self.assertGreater(os.path.getsize(out), 10000)


class Study(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="mmd-python-study-")
        good = os.path.join(BUILD, "tests/plugins/good.so")
        with open(os.path.join(cls.tmp, "scen.ini"), "w") as f:
            f.write("[scenario]\nmodel = %s\nspeed_kph = 70\n"
                    "[grid]\nsteer = -2:2:1\nbeta = -2:2:1\n" % good)
        with open(os.path.join(cls.tmp, "study.ini"), "w") as f:
            f.write("[sweep]\nscenario = scen.ini\nvary = speed_kph\n"
                    "speed_kph = 60 80\nsensitivity = vehicle.mass\n")
        cls.done = os.path.join(cls.tmp, "done")
        run("sweep", os.path.join(cls.tmp, "study.ini"), "-o", cls.done,
            "--no-plot", "-q", "-j", "2")
        # planned, never run: collect writes every case as missing (exit 4)
        cls.missing = os.path.join(cls.tmp, "missing")
        run("sweep", os.path.join(cls.tmp, "study.ini"), "-o", cls.missing,
            "--sbatch", "-q")
        run("sweep", "collect", cls.missing, "--no-plot", "-q", ok=(4,))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def check_cells(self, folder):
        s = mmd.read_study(folder)
        rows = csv_rows(os.path.join(folder, "study.csv"))
        self.assertEqual(len(s), len(rows))
        self.assertEqual(list(s.columns), list(rows[0].keys()))
        for i, row in enumerate(rows):
            for col, cell in row.items():
                got = s[col].iloc[i]
                if col in ("id", "status", "limit_balance"):
                    self.assertEqual(got, cell, "row %d %s" % (i, col))
                else:
                    self.assertTrue(same(float(got), number(cell)),
                                    "row %d %s: %r against %r" % (i, col, got, cell))
        return s, rows

    def test_every_cell_is_the_files(self):
        s, rows = self.check_cells(self.done)
        self.assertEqual(list(s["speed_kph"]), [60.0, 80.0])
        self.assertTrue((s["status"] == "ok").all())
        self.assertFalse(s["understeer_gradient_deg_per_g"].isna().any())
        with open(os.path.join(self.done, "study.json")) as f:
            self.assertEqual(s.attrs["study"], json.load(f))
        sens = csv_rows(os.path.join(self.done, "sensitivity.csv"))
        self.assertEqual(len(s.attrs["sensitivity"]), len(sens))
        self.assertEqual(list(s.attrs["sensitivity"]["metric"]),
                         [r["metric"] for r in sens])

    def test_missing_cases_are_nan_never_zero(self):
        s, rows = self.check_cells(self.missing)
        self.assertEqual(len(s), 2)
        self.assertTrue((s["status"] == "missing").all())
        for m in ("steer_gradient_deg_per_g", "understeer_gradient_deg_per_g",
                  "max_ay_g", "converged_fraction"):
            self.assertTrue(s[m].isna().all(), m)


if __name__ == "__main__":
    unittest.main()
