"""The report's figures for scripts and notebooks: each draws on the matplotlib Axes it is given
(or on a new figure's) from a sinterdem.Results, a run folder or a rundir.Run, and returns the
Axes. Unlike the report's command line, nothing here chooses matplotlib's backend."""

import os

import numpy as np

from . import plots as draw
from .rundir import Run, column

MPA = 1e-6
PHASE_COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]


def run_of(results):
    """A rundir.Run of RESULTS (a Results, a Run or the path of a run folder)."""
    if isinstance(results, Run):
        return results
    return Run(os.fspath(getattr(results, "dir", results)))


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8, 4.5))
    return ax


def phase_color(run, material):
    """The same colour for a material in every figure."""
    k = run.materials.index(material) if material in run.materials else len(run.materials)
    return PHASE_COLORS[k % len(PHASE_COLORS)]


def draw_density_temperature(ax, run, temperature=True):
    """Relative density against time on AX, the stages shaded, and with TEMPERATURE the
    temperature on a second axis (cf. paper Fig. 6)."""
    f, unit = draw.time_scale(float(np.nanmax(run.time)) if len(run.time) else 1.0)
    draw.shade_stages(ax, run.stages, f)
    ax.plot(run.time * f, column(run.rows, "relative_density"), color="tab:blue", lw=1.6, label="relative density")
    ax.set_xlabel(f"time [{unit}]")
    ax.set_ylabel("relative density [-]", color="tab:blue")
    if temperature and run.has("temperature"):
        ax2 = ax.twinx()
        ax2.plot(run.time * f, column(run.rows, "temperature"), color="tab:red", lw=1.2, ls="--", label="temperature")
        ax2.set_ylabel("temperature [K]", color="tab:red")
    ax.set_title("Relative density and temperature")


def draw_macro_stress(ax, run, direction):
    """The total, sintering and viscoelastic macro stress of DIRECTION ("xx", "yy" or "zz")
    against time on AX (cf. paper Fig. 10)."""
    f, unit = draw.time_scale(float(np.nanmax(run.time)) if len(run.time) else 1.0)
    draw.shade_stages(ax, run.stages, f)
    curves = [(column(run.rows, col) * MPA, name, style)
              for name, col, style in (("total", f"s{direction}", "-"), ("sintering", f"s{direction}_sint", "--"),
                                       ("viscoelastic", f"s{direction}_ve", ":")) if run.has(col)]
    draw.time_lines(ax, run.time * f, curves, f"macroscopic stress $\\sigma_{{{direction}}}$ [MPa]",
                    f"Macroscopic stress, {direction} (tension positive)", f"time [{unit}]")


def plot_density(results, ax=None, temperature=True):
    """Relative density (and temperature) against time."""
    ax = _axes(ax)
    draw_density_temperature(ax, run_of(results), temperature)
    return ax


def plot_macro_stress(results, direction="zz", ax=None):
    """Total, sintering and viscoelastic macro stress of DIRECTION against time."""
    if direction not in ("xx", "yy", "zz"):
        raise ValueError(f"direction: expected 'xx', 'yy' or 'zz', got {direction!r}")
    ax = _axes(ax)
    draw_macro_stress(ax, run_of(results), direction)
    return ax


def plot_hydrostatic(results, stage, ax=None):
    """Histograms of the particles' hydrostatic stress per phase at the end of STAGE (cf. paper
    Fig. 14), over the 0.5-99.5 % range with the values beyond it counted in the end bins."""
    run = run_of(results)
    if stage not in run.snapshots:
        raise KeyError(f"no snapshot of stage '{stage}' in {run.folder} (snapshots: "
                       f"{', '.join(run.snapshots) or 'none yet'})")
    snap = run.snapshots[stage]
    ax = _axes(ax)
    series = [(m, snap.hydrostatic_of(m) * MPA) for m in snap.materials(run.materials)]
    draw.overlaid_histograms(ax, series)
    ax.set_xlabel("particle hydrostatic stress [MPa]")
    ax.set_ylabel("particles")
    ax.set_title(f"Particle hydrostatic stress at the end of '{stage}' (tension positive)")
    ax.legend(fontsize=8)
    return ax
