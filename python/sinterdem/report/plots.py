"""Generic plot functions: each draws its data on a matplotlib Axes it is given and knows nothing
of run folders. Stresses are passed in the unit they are drawn in."""

import numpy as np


def time_scale(t_max):
    """(factor, unit): ms, s, min or h, whichever suits a time axis reaching T_MAX seconds."""
    if t_max < 1.0:
        return 1e3, "ms"
    if t_max < 600.0:
        return 1.0, "s"
    if t_max < 36000.0:
        return 1.0 / 60.0, "min"
    return 1.0 / 3600.0, "h"


def shade_stages(ax, stages, factor):
    """Stage intervals as alternating bands, each labelled at the top. STAGES: objects with name,
    t_start, t_end (s) and reached; FACTOR converts seconds to the axis unit."""
    for k, st in enumerate(stages):
        if st.t_start is None or st.t_end is None or not st.reached:
            continue
        a, b = st.t_start * factor, st.t_end * factor
        if k % 2 == 0:
            ax.axvspan(a, b, color="0.92", zorder=0, lw=0)
        ax.axvline(b, color="0.7", lw=0.6, zorder=0)
        ax.text((a + b) / 2, 0.99, st.name, transform=ax.get_xaxis_transform(), ha="center", va="top", fontsize=7,
                color="0.35", rotation=90 if len(stages) > 4 else 0, clip_on=True)


def robust_range(v):
    """0.5-99.5 % range, so that a few extreme values do not flatten a histogram."""
    lo, hi = np.percentile(v, [0.5, 99.5])
    if not hi > lo:
        lo, hi = float(np.min(v)), float(np.max(v))
    if not hi > lo:
        lo, hi = lo - 1.0, hi + 1.0
    return lo, hi


def histogram(ax, values, label=None, color=None, step=False):
    """50 bins over the robust range of VALUES, the values beyond it counted in the end bins; a
    vertical line at 0."""
    lo, hi = robust_range(values)
    clipped = np.clip(values, lo, hi)
    if step:
        ax.hist(clipped, bins=50, range=(lo, hi), histtype="step", lw=1.4, label=label, color=color)
    else:
        ax.hist(clipped, bins=50, range=(lo, hi), color=color or "tab:blue", alpha=0.85, label=label)
    ax.axvline(0.0, color="k", lw=0.6)


def stats_box(ax, s, unit):
    """Count, mean, std, min and max of S (a dict as rundir.stats gives) in the top left corner."""
    ax.text(0.02, 0.97, f"n = {s['count']}\nmean {s['mean']:.4g}\nstd {s['std']:.4g}\n"
            f"min {s['min']:.4g}\nmax {s['max']:.4g} {unit}", transform=ax.transAxes, va="top",
            fontsize=7, family="monospace")


def overlaid_histograms(ax, series):
    """One step histogram per (label, values) of SERIES over the robust range of all of them, and a
    vertical line at 0; False (nothing drawn) when there are no values."""
    all_v = np.concatenate([v for _, v in series]) if series else np.array([])
    if len(all_v) == 0:
        return False
    lo, hi = robust_range(all_v)
    for label, v in series:
        if len(v):
            ax.hist(np.clip(v, lo, hi), bins=50, range=(lo, hi), histtype="step", lw=1.4, label=label)
    ax.axvline(0.0, color="k", lw=0.6)
    return True


def time_lines(ax, t, curves, ylabel, title, xlabel):
    """Curves (values, label, line style) against time T, a line at 0, labels and a legend."""
    for values, label, style in curves:
        ax.plot(t, values, ls=style, lw=1.5, label=label)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8)


def particles_3d(ax, x, y, z, value, radius, lim, rmax, base, spans, title):
    """Particles at X, Y, Z (axis units) coloured by VALUE on a symmetric scale of ±LIM and sized by
    (RADIUS / RMAX)^2 times BASE points; SPANS the box aspect. Returns the scatter (for a colour bar)."""
    sc = ax.scatter(x, y, z, c=value, cmap="coolwarm", vmin=-lim, vmax=lim, s=base * (radius / rmax) ** 2,
                    depthshade=False, edgecolors="none")
    ax.set_box_aspect([sp or 1.0 for sp in spans])
    ax.set_title(title, fontsize=9)
    return sc
