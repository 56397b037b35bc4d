"""mmd -- read what mmd wrote, in Python (docs/python.md).

    import mmd
    d = mmd.read_diagram("out/bigcar-70kph")   # mmd.csv as a DataFrame
    d.attrs["metrics"]["understeer_gradient_deg_per_g"]

read_diagram(dir)  a diagram folder (mmd.csv, metrics.json, run.json): one
                   row per grid point, NaN in every result cell of a point
                   that did not converge (never 0); the metrics and the run
                   in .attrs
read_study(dir)    a study folder (study.csv, study.json, sensitivity.csv):
                   one row per case, NaN where a case has no value
plot_mmd(ax, d)    the diagram's delta- and beta-lines on a matplotlib Axes,
                   in mmd's own colours and words (mmd.style)

Standard library, pandas and matplotlib only (Debian 12: python3-pandas,
python3-matplotlib).
"""

import json
import math
import os

import pandas as pd

from . import style

__all__ = ["read_diagram", "read_study", "plot_mmd", "style"]

# The columns of mmd.csv that are written for every point, converged or
# not (docs/outputs.md): where it was, what it cost and why it failed.
# Every other column is a result, empty for a point that did not converge.
POINT_COLUMNS = ("delta_deg", "handwheel_deg", "beta_deg", "converged",
                 "sim_time_s", "rhs_evals", "status")


def _json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def read_diagram(dir):
    """The diagram in folder `dir` as a pandas DataFrame.

    One row per grid point, in mmd.csv's order (delta-major), its columns
    those of mmd.csv with their units in the names (ay_g, cn, r_deg_s ...).
    A point that did not converge (converged 0) has NaN in every result
    column, whatever the file holds there; `status` says why.

    .attrs["metrics"] is metrics.json (a dict; {} if the folder has none),
    .attrs["run"] run.json (likewise), .attrs["dir"] the folder.
    """
    path = os.path.join(dir, "mmd.csv")
    d = pd.read_csv(path, keep_default_na=False,
                    na_values={c: [""] for c in _header(path)
                               if c != "status"})
    d["status"] = d["status"].astype(str)
    failed = d["converged"] != 1
    results = [c for c in d.columns if c not in POINT_COLUMNS]
    for c in results:
        d[c] = pd.to_numeric(d[c], errors="coerce").astype(float)
        d.loc[failed, c] = math.nan
    d.attrs["dir"] = dir
    for name in ("metrics", "run"):
        p = os.path.join(dir, name + ".json")
        d.attrs[name] = _json(p) if os.path.exists(p) else {}
    return d


def _header(path):
    with open(path, encoding="utf-8") as f:
        return f.readline().rstrip("\r\n").split(",")


def read_study(dir):
    """The study in folder `dir` as a pandas DataFrame: study.csv, one row
    per case of the product, indexed by nothing (the case id is the `id`
    column).  A metric a case does not have (it failed, or is missing) is
    NaN; `status` says why.

    .attrs["study"] is study.json (a dict), .attrs["sensitivity"]
    sensitivity.csv as a DataFrame (None without sensitivities),
    .attrs["dir"] the folder.
    """
    d = pd.read_csv(os.path.join(dir, "study.csv"),
                    dtype={"id": str, "status": str, "limit_balance": str},
                    keep_default_na=False, na_values=["", "nan", "NaN"])
    for c in ("status", "limit_balance"):
        if c in d.columns:
            d[c] = d[c].fillna("").astype(str)
    d.attrs["dir"] = dir
    p = os.path.join(dir, "study.json")
    d.attrs["study"] = _json(p) if os.path.exists(p) else {}
    p = os.path.join(dir, "sensitivity.csv")
    d.attrs["sensitivity"] = pd.read_csv(p) if os.path.exists(p) else None
    return d


def _every(values, at_most):
    """Every k-th of the sorted values, 0 among them if it is one, so that
    at most about at_most remain."""
    values = sorted(values)
    if len(values) <= at_most:
        return values
    k = math.ceil(len(values) / at_most)
    zero = min(range(len(values)), key=lambda i: abs(values[i]))
    return [v for i, v in enumerate(values) if (i - zero) % k == 0]


def plot_mmd(ax, diagram, beta_lines=19, delta_lines=41, legend=True):
    """Draw the diagram (from read_diagram) on matplotlib Axes `ax`: CN
    against AY, a delta-line (road-wheel steer held, sideslip varied) per
    steer angle, solid, and a beta-line per sideslip angle, dashed (at most
    beta_lines and delta_lines of them, 0 deg kept), broken where a point
    did not converge; the maximum AY of each side from metrics.json as a
    ring.  Colours and words are mmd's (mmd.style).  Returns ax."""
    d = diagram
    delta_c = style.rgb_hex(style.ROLES["delta"])
    beta_c = style.rgb_hex(style.ROLES["beta"])
    first = True
    for delta in _every(d["delta_deg"].unique(), delta_lines):
        line = d[d["delta_deg"] == delta].sort_values("beta_deg")
        ax.plot(line["ay_g"], line["cn"], color=delta_c, linewidth=1.2,
                linestyle="-",
                label=style.WORDS["delta_lines"] if first else None)
        first = False
    first = True
    for beta in _every(d["beta_deg"].unique(), beta_lines):
        line = d[d["beta_deg"] == beta].sort_values("delta_deg")
        ax.plot(line["ay_g"], line["cn"], color=beta_c, linewidth=0.9,
                linestyle="--",
                label=style.WORDS["beta_lines"] if first else None)
        first = False
    m = d.attrs.get("metrics", {})
    first = True
    for side in ("positive", "negative"):
        s = m.get(side, {})
        ay, cn = s.get("max_ay_g"), s.get("cn_at_max_ay")
        if isinstance(ay, (int, float)) and isinstance(cn, (int, float)):
            ax.plot([ay], [cn], linestyle="none", marker="o", markersize=11,
                    markerfacecolor="none", markeredgewidth=2,
                    color=style.rgb_hex(style.ROLES["maxay"]),
                    label=style.WORDS["maxay"] if first else None)
            first = False
    axis_c = style.rgb_hex(style.ROLES["axis"])
    ax.axhline(0, color=axis_c, linewidth=0.8, zorder=0)
    ax.axvline(0, color=axis_c, linewidth=0.8, zorder=0)
    ax.grid(True, color=style.rgb_hex(style.ROLES["grid"]), zorder=-1)
    ax.set_xlabel(style.WORDS["ay"])
    ax.set_ylabel(style.WORDS["cn"])
    failed = int((d["converged"] != 1).sum())
    if failed:
        ax.text(0.01, 0.01, "%d of %d points did not converge" % (failed, len(d)),
                transform=ax.transAxes, color=style.rgb_hex(style.ROLES["warn"]),
                fontsize=9, va="bottom")
    if legend:
        ax.legend(loc="best", fontsize=9)
    return ax
