"""The cracks of a run with strengths (docs/cracks.md): cracks.csv against time and temperature per
interface and per material, a 3D view of where they are, and per stage the fraction of the neck
network lost (the bonds broken during the stage over the necks and bonds at its start, from
history.csv's necks and broken_bonds). Nothing is drawn or written for a run without cracks.csv."""

import os

import numpy as np

from . import plots as draw
from .figure import plt
from .markdown import md_table, pct
from .rundir import column, read_csv

COLORS = ["tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:gray"]


def read_cracks(run):
    path = os.path.join(run.folder, "cracks.csv")
    if not os.path.isfile(path):
        return None
    _, rows = read_csv(path)
    return rows


def interface(run, a, b):
    """'A-B' in the order of the case's [[interaction]] of the two materials (sorted without one)."""
    for ia in run.case.get("interaction", []) if isinstance(run.case.get("interaction"), list) else []:
        pair = ia.get("materials") if isinstance(ia, dict) else None
        if isinstance(pair, list) and len(pair) == 2 and sorted(pair) == sorted((a, b)):
            return f"{pair[0]}-{pair[1]}"
    return "-".join(sorted((a, b)))


def groups(run, rows):
    """{label: rows}: necks per interface ('A-B' as in summary.json), particles per material."""
    out = {}
    for r in rows:
        if r.get("kind") == "neck":
            label = "neck " + interface(run, r.get("material_i", ""), r.get("material_j", ""))
        else:
            label = "particle " + r.get("material_i", "")
        out.setdefault(label, []).append(r)
    return dict(sorted(out.items()))


def cracks_against_time(run, plots):
    rows = read_cracks(run)
    if rows is None:
        return "no cracks.csv (the case has no strengths)"
    if not rows:
        return "cracks.csv holds no failure"
    t_max = float(np.nanmax(run.time)) if len(run.time) else max(float(r["time"]) for r in rows)
    f, unit = draw.time_scale(t_max)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    draw.shade_stages(ax, run.stages, f)
    for k, (label, sel) in enumerate(groups(run, rows).items()):
        t = np.sort(column(sel, "time"))
        ax.step(t * f, np.arange(1, len(t) + 1), where="post", color=COLORS[k % len(COLORS)], label=label)
        temps = column(sel, "temperature")
        bx.scatter(temps, column(sel, "normal_stress") * 1e-6, s=6, color=COLORS[k % len(COLORS)], label=label)
    ax.set_xlabel(f"time [{unit}]")
    ax.set_ylabel("failures so far [-]")
    ax.set_title("Cracks against time")
    ax.legend(loc="best", fontsize=8)
    bx.set_xlabel("temperature at failure [K]")
    bx.set_ylabel("normal stress at failure [MPa]")
    bx.set_title("Cracks against temperature")
    bx.legend(loc="best", fontsize=8)
    fig.tight_layout()
    plots.save(fig, "cracks_time_temperature.png",
               "failures so far against time, and the normal stress at failure against the temperature, per "
               "interface and material")
    return None


def cracks_3d(run, plots):
    rows = read_cracks(run)
    if not rows:
        return "no failures in cracks.csv"
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    x, y, z = (column(rows, c) for c in ("x", "y", "z"))
    spans = [float(np.ptp(a)) or 1.0 for a in (x, y, z)]
    scale, unit = (1e3, "mm") if max(spans) < 0.1 else (1.0, "m")
    for k, (label, sel) in enumerate(groups(run, rows).items()):
        ax.scatter(column(sel, "x") * scale, column(sel, "y") * scale, column(sel, "z") * scale, s=8,
                   color=COLORS[k % len(COLORS)], label=f"{label} ({len(sel)})", depthshade=False)
    ax.set_box_aspect(spans)
    for set_label, c in ((ax.set_xlabel, "x"), (ax.set_ylabel, "y"), (ax.set_zlabel, "z")):
        set_label(f"{c} [{unit}]", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.legend(loc="upper left", fontsize=7)
    ax.set_title("Where the specimen failed (necks at the contact point, particles at the centre)")
    plots.save(fig, "cracks_3d.png", "failures in 3D, by interface and material")
    return None


def section(run):
    """'## Cracks': per stage, the necks and bonds at its start, the bonds broken during it, the
    fraction of the neck network lost, and the failures per interface and material."""
    rows = read_cracks(run)
    if rows is None or not run.has("broken_bonds") or not run.has("necks"):
        return []
    necks, broken = column(run.rows, "necks"), column(run.rows, "broken_bonds")
    table = []
    start = 0
    counts = run.summary.get("cracks", {}) if isinstance(run.summary.get("cracks"), dict) else {}
    for st in run.stages:
        if st.end_row is None:
            continue
        at_start, lost = necks[start], broken[st.end_row] - broken[start]
        per = counts.get(st.name, {})
        detail = ", ".join(f"{k} {v}" for kind in ("neck", "particle") for k, v in per.get(kind, {}).items())
        table.append([st.name, f"{at_start:.0f}", f"{lost:.0f}", pct(lost / at_start) if at_start > 0 else "—",
                      detail or "—"])
        start = st.end_row
    text = ["## Cracks", "",
            "Failures of necks and bonds and particles flagged cracked (docs/cracks.md). The neck network lost in a "
            "stage is the bonds broken during it over the necks and bonds at its start.", "",
            md_table(["stage", "necks at start", "bonds broken", "network lost", "failures per interface / material"],
                     table)]
    return text


PLOTS = (("cracks against time and temperature", cracks_against_time), ("3D view of the cracks", cracks_3d))
