"""The plots of a calibration: DIR/plots/calibration_*.png from DIR/calibration.json and
DIR/calibration.csv (`sinterdem calibrate`)."""

import os
import sys

import numpy as np

from . import PROG, BadInput
from .figure import plt
from .files import Plots, manifest_add
from .rundir import column, read_csv, read_json, to_float


def history_columns(path):
    """history.csv as a mapping from column name to a list of floats (NaN where not a number)."""
    header, rows = read_csv(path)
    return {h: np.array([to_float(r.get(h, "")) for r in rows]) for h in header}


def make_calibration_plots(folder):
    """The objective against the run, and each target against the best run's value or curve."""
    info = read_json(os.path.join(folder, "calibration.json"))
    if not isinstance(info, dict) or "targets" not in info:
        raise BadInput(f"{folder} has no calibration.json, so it is not the output folder of a calibration")
    header, rows = read_csv(os.path.join(folder, "calibration.csv"))
    if not rows:
        raise BadInput(f"{folder}/calibration.csv has no rows")
    plots = Plots(folder)
    runs = np.arange(1, len(rows) + 1)
    objective = column(rows, "objective")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.semilogy(runs, np.maximum(objective, 1e-300), "o-", ms=3, label="run")
    ax.semilogy(runs, np.maximum(np.minimum.accumulate(objective), 1e-300), "k--", lw=1, label="best so far")
    best = int(info.get("best_run", 1))
    ax.semilogy([best], [max(objective[best - 1], 1e-300)], "r*", ms=12, label="best")
    ax.set_xlabel("run")
    ax.set_ylabel("objective [-]")
    ax.set_title("Calibration: objective against run")
    ax.legend(fontsize=8)
    fig.tight_layout()
    plots.save(fig, "calibration_objective.png", "objective against run")

    best_history = None
    best_folder = os.path.join(folder, info.get("best_folder", ""))
    if os.path.isfile(os.path.join(best_folder, "history.csv")):
        best_history = history_columns(os.path.join(best_folder, "history.csv"))
    for k, t in enumerate(info["targets"], start=1):
        fig, ax = plt.subplots(figsize=(7, 4.5))
        label = t["label"]
        if t["kind"] in ("point", "curve") and best_history is not None and t["column"] in best_history:
            ax.plot(best_history["time"], best_history[t["column"]], "-", label="best run")
            if t["kind"] == "point":
                ax.errorbar([t["time"]], [t["value"]], yerr=[t["tolerance"]], fmt="rs", label="target ± tolerance")
            else:
                pts = np.array(t["curve"], dtype=float)
                ax.plot(pts[:, 0], pts[:, 1], "rs", ms=4, label="measured")
            ax.set_xlabel("time [s]")
            ax.set_ylabel(t["column"])
        else:
            ax.plot(runs, column(rows, label), "o-", ms=3, label="run")
            if "value" in t:
                ax.axhline(t["value"], color="r", lw=1, label="target")
                ax.axhspan(t["value"] - t["tolerance"], t["value"] + t["tolerance"], color="r", alpha=0.15)
            ax.set_xlabel("run")
            ax.set_ylabel(label)
        ax.set_title(f"Target {k}: {label}")
        ax.legend(fontsize=8)
        fig.tight_layout()
        plots.save(fig, f"calibration_target_{k}.png", f"target {label} against its fit")
    manifest_add(folder, [p for p, _ in plots.written])
    print(f"{PROG}: {len(plots.written)} calibration plots in {os.path.join(folder, 'plots')}", file=sys.stderr)
