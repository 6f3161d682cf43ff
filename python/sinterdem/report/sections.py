"""The generic sections of report.md, for any run: the run itself, the macro stresses at each
stage end, the particle and neck stress statistics per snapshot and the effective elastic
constants. Each takes a `rundir.Run` and returns Markdown text."""

import math
import os

import numpy as np

from . import elastic_bounds
from .markdown import DASH, md_table, mpa, num
from .rundir import same_material, stats


def stage_list(run):
    return ", ".join(f"'{s.name}'" for s in run.stages) or "none"


def stage_problem(run, name, need_snapshot=False):
    """Why values at the end of stage NAME are missing, or None if they are there."""
    st = run.stage(name)
    if st is None and not run.case_known:
        return (f"no stage '{name}' appears in history.csv, and there is no readable case.toml to tell whether the "
                "case has one")
    if st is None:
        return f"the case has no stage named '{name}' (its stages: {stage_list(run)})"
    if not st.finished:
        t = float(run.time[-1]) if len(run.time) else 0.0
        return f"the run has not finished stage '{name}' yet (history.csv reaches t = {t:.6g} s)"
    if need_snapshot and name not in run.snapshots:
        return f"there is no snapshots/{name}/particles.csv (output snapshots = \"none\", or not written yet)"
    return None


def material_in_case(run, phase):
    for m in run.materials:
        if same_material(m, phase):
            return m
    return None


def identity_section(run):
    s = run.summary
    case = run.case
    lines = ["## Run", ""]
    rows = [("folder", f"`{os.path.abspath(run.folder)}`")]
    particles = case.get("particles", {}) if isinstance(case.get("particles"), dict) else {}
    if particles.get("file"):
        rows.append(("particles file", f"`{particles['file']}`"))
    if "particles" in s:
        rows.append(("particles", str(s["particles"])))
    if run.materials:
        rows.append(("materials", ", ".join(run.materials)))
    rows.append(("stages", ", ".join(
        f"{st.name} ({num(st.duration)} s)" if st.duration is not None else st.name for st in run.stages) or DASH))
    if run.overrides:
        rows.append(("overrides", "; ".join(f"`{o}`" for o in run.overrides)))
    total = sum(st.duration for st in run.stages if isinstance(st.duration, (int, float)))
    t_now = float(run.time[-1]) if len(run.time) else 0.0
    if run.finished():
        rows.append(("status", "finished"))
    else:
        running = next((st.name for st in run.stages if not st.finished), None)
        of = f" of {total:g} s" if run.case_known else ""
        rows.append(("status", f"partial: history.csv reaches t = {t_now:.6g} s{of}"
                     + (f", in stage '{running}'" if running else "")))
    rows.append(("physical time", f"{num(t_now)} s"))
    if not s:
        rows.append(("summary.json", "missing (written at each stage end); the figures below come from history.csv"))
    else:
        rows.append(("steps", str(s.get("steps", DASH))))
        rows.append(("wall time", f"{num(s.get('wall_seconds'))} s"))
        dt = f"{num(s.get('time_step'))} s"
        if "time_step_min" in s and "time_step_max" in s:
            dt += f" (min {num(s['time_step_min'])}, max {num(s['time_step_max'])})"
        rows.append(("time step", dt))
        rows.append(("mass scaling", num(s.get("mass_scaling"))))
        if "threads" in s:
            rows.append(("threads", str(s["threads"])))
    lines.append(md_table(["", ""], rows))
    return "\n".join(lines)


def stages_section(run):
    rows = []
    for st in run.stages:
        ms = run.macro_at_end(st) if st.reached else None
        state = "done" if st.finished else ("running" if st.reached else "not reached")
        temp = st.temperature
        if isinstance(temp, list) and len(temp) == 2:
            temp = f"{temp[0]:g} → {temp[1]:g}" if temp[0] != temp[1] else f"{temp[0]:g}"
        elif isinstance(temp, (int, float)):
            temp = f"{temp:g}"
        else:
            temp = DASH
        cells = [st.name, state, num(st.t_end), temp, num(run.row_value(st, "relative_density"))]
        for part in ("total", "sintering", "viscoelastic"):
            cells += [num(mpa(v)) for v in ms[part]] if ms else [DASH] * 3
        rows.append(cells)
    if not rows:
        return "## Macro stresses at the end of each stage [MPa]\n\nNo stage yet: history.csv has no rows."
    head = ["stage", "state", "end time [s]", "T [K]", "rel. density",
            "total xx", "yy", "zz", "sintering xx", "yy", "zz", "viscoelastic xx", "yy", "zz"]
    return "\n".join(["## Macro stresses at the end of each stage [MPa]", "",
                      "RVE averages, tension positive; a running stage shows its latest history row.", "",
                      md_table(head, rows)])



def elastic_phases(run, stage):
    """[(solid volume fraction, E, nu, name)] of the particles' materials at STAGE's snapshot, from
    the case's materials; None (and why) when either is missing."""
    snap = run.snapshots.get(stage)
    if snap is None or snap.radius is None or not len(snap.radius):
        return None, f"there is no snapshot of stage '{stage}'"
    mats = {m.get("name", ""): m for m in run.case.get("material", []) if isinstance(m, dict)}
    volume = {}
    for m, r in zip(snap.material.tolist(), snap.radius.tolist()):
        volume[m] = volume.get(m, 0.0) + 4.0 / 3.0 * math.pi * r ** 3
    total = sum(volume.values())
    phases = []
    for m in snap.materials(run.materials):
        e, nu = mats.get(m, {}).get("young_modulus"), mats.get(m, {}).get("poisson_ratio")
        if not elastic_bounds.finite(e, nu):
            return None, f"case.toml gives no finite young_modulus and poisson_ratio of '{m}'"
        phases.append((volume[m] / total, float(e), float(nu), m))
    return phases, None


def elastic_section(run):
    """The measured effective elastic constants (summary.json, effective_elastic) against bounds for
    a porous composite of the case's materials at the measured density."""
    head = ["## Effective elastic constants", ""]
    ee = run.summary.get("effective_elastic")
    if not isinstance(ee, dict) or not elastic_bounds.finite(ee.get("young_modulus"), ee.get("poisson_ratio")):
        return "\n".join(head + ["Not measured: the case sets no `[output] elastic_probe = true` (or the run has not "
                                 "reached the stage it runs after)."])
    stage = ee.get("stage", "")
    density = ee.get("relative_density")
    phases, why = elastic_phases(run, stage)
    e, nu = ee["young_modulus"], ee["poisson_ratio"]
    lines = head + [
        f"Measured by the small-strain probe (±{num(ee.get('strain', float('nan')), 2)}, axial and lateral, "
        f"quasi-static) on the state at the end of stage '{stage}' (docs/design.md, \"Elastic probe\"): Young's "
        "modulus and Poisson's ratio for uniaxial stress along the die axis, beside bounds and a porosity law for "
        "the case's materials at the measured density and phase fractions. GPa.", ""]
    rows = [["this run (probe)", num(e / 1e9), num(nu, 3)]]
    ai, li = ee.get("axial_isotropic", {}), ee.get("lateral_isotropic", {})
    for label, d in (("axial probe read as isotropic", ai), ("lateral probe read as isotropic", li)):
        if elastic_bounds.finite(d.get("young_modulus"), d.get("poisson_ratio")):
            rows.append([label, num(d["young_modulus"] / 1e9), num(d["poisson_ratio"], 3)])
    notes = []
    if phases is None or not elastic_bounds.finite(density):
        notes.append(f"- Bounds not computed: {why or 'summary.json gives no relative_density of the probed state'}.")
    else:
        porosity = 1.0 - density
        solid = [(f * density, ee_, nu_) for f, ee_, nu_, _ in phases]
        (eu, nuu), _ = elastic_bounds.hashin_shtrikman(solid + [(porosity, 0.0, 0.0)])
        e0, nu0 = elastic_bounds.dense_composite([(f, ee_, nu_) for f, ee_, nu_, _ in phases])
        era, nura = elastic_bounds.ramakrishnan_arunachalam(e0, nu0, porosity)
        rows += [["Hashin–Shtrikman upper bound, with the pores (1963)", num(eu / 1e9), num(nuu, 3)],
                 ["Ramakrishnan–Arunachalam porosity law (1993)", num(era / 1e9), num(nura, 3)],
                 ["dense composite (mean of its HS bounds)", num(e0 / 1e9), num(nu0, 3)]]
        fractions = ", ".join(f"{name} {num(100 * f, 3)} %" for f, _, _, name in phases)
        notes += [f"- Relative density {num(density)} (porosity {num(porosity, 3)}); solid phases by volume: "
                  f"{fractions}; E and ν of each from case.toml.",
                  f"- E / E_HS+ = {num(e / eu, 3)}, E / E_RA = {num(e / era, 3)}. The Hashin–Shtrikman upper bound "
                  "is the stiffest any arrangement of these phases and this porosity can be (the lower bound is 0 "
                  "with pores); the porosity law is for isolated pores in a continuous solid. A sintered powder "
                  "carries load through its necks only and lies below both until the necks are large."]
    if elastic_bounds.finite(ee.get("isotropy")):
        notes.append(f"- Isotropy (C11 + C12)/(C33 + C13) = {num(ee['isotropy'], 3)} (1 for an isotropic medium); "
                     f"C33 = {num(ee.get('c33', float('nan')) / 1e9)}, C13 = {num(ee.get('c13', float('nan')) / 1e9)}, "
                     f"C11 + C12 = {num(ee.get('c11_plus_c12', float('nan')) / 1e9)} GPa.")
    notes.append(f"- Poisson's ratio in [0, 0.5): **{'yes' if 0.0 <= nu < 0.5 else 'no'}** ({num(nu, 3)}).")
    if ee.get("converged") is False:
        notes.append(f"- The probe's relaxations did not all reach their tolerance (worst unbalanced-force ratio "
                     f"{num(ee.get('max_unbalanced_force_ratio', float('nan')), 2)}).")
    return "\n".join(lines + [md_table(["", "E", "ν"], rows), ""] + notes)


def particle_section(run):
    if not run.snapshots:
        return "## Particle hydrostatic stress per snapshot\n\nNo snapshot yet (snapshots/<stage>/particles.csv)."
    rows = []
    for name, snap in run.snapshots.items():
        for m in [None] + snap.materials(run.materials):
            s = stats(snap.hydrostatic_of(m))
            if s:
                rows.append([name, m or "all", s["count"], num(mpa(s["mean"])), num(mpa(s["std"])),
                             num(mpa(s["min"])), num(mpa(s["p01"])), num(mpa(s["p99"])), num(mpa(s["max"]))])
    return "\n".join(["## Particle hydrostatic stress per snapshot [MPa]", "",
                      md_table(["stage", "phase", "particles", "mean", "std", "min", "p01", "p99", "max"], rows)])


NECK_POPULATIONS = (("all", "all necks and bonds"), ("active", "active necks (the paper's population)"))


def neck_values(snap, col, population):
    """The finite values of necks.csv column COL over POPULATION ("all", or a value of its population
    column), or None when necks.csv has no population column to select by."""
    v = snap.necks[col]
    keep = np.isfinite(v)
    if population != "all":
        pop = snap.necks["population"]
        if not any(pop):
            return None
        keep &= pop == population
    return v[keep]


def neck_section(run):
    rows = []
    for name, snap in run.snapshots.items():
        if not snap.necks:
            continue
        for population, label in NECK_POPULATIONS:
            values = {c: neck_values(snap, c, population) for c in ("sigma_total", "sigma_sint", "sigma_ve")}
            if values["sigma_total"] is None:
                rows.append([name, label, "necks.csv has no population column"] + [DASH] * 9)
                continue
            cells = [name, label, len(values["sigma_total"])]
            for col in ("sigma_total", "sigma_sint", "sigma_ve"):
                s = stats(values[col])
                cells += [num(mpa(s["mean"])), num(mpa(s["min"])), num(mpa(s["max"]))] if s else [DASH] * 3
            rows.append(cells)
    if not rows:
        return "## Neck stresses per snapshot\n\nNo sintering necks in any snapshot (necks.csv has no rows)."
    head = ["stage", "population", "necks", "total mean", "min", "max", "sintering mean", "min", "max",
            "viscoelastic mean", "min", "max"]
    return "\n".join(["## Neck stresses per snapshot [MPa]", "",
                      "Active necks have not reached their equilibrium radius (Eq. 8) and are the population the "
                      "paper evaluates (Section 3.3); the other necks are at equilibrium or are cohesive bonds "
                      "(below the sintering onset).", "", md_table(head, rows)])

