"""The seed paper's study: Nosewicz, Rojek et al., Materials 13 (2020) 4015 (hot pressing of NiAl /
20 vol% Al2O3 at 30 MPa, 1400 °C, 30 min), against a run: its Tables 2-4, the neck stresses of its
Section 3.3, the viscous Poisson ratio its Table 2 implies and its findings, each checked by a
fixed criterion. The paper's numbers and the criteria are data, in nosewicz2020.toml beside this
file; the code here says what is compared and how.

Stages are matched by name (loading, heating, sintering, cooling, unloading), materials ignoring
case and punctuation; whatever a run lacks is shown as "—" with the reason.
"""

import math
import os
import tomllib

import numpy as np

from .. import viscous
from ..figure import plt
from ..markdown import DASH, components, finite, md_table, mpa, num, pct, tol_text, um
from ..rundir import column, same_material, stats, to_float
from ..sections import NECK_POPULATIONS, material_in_case, neck_values, stage_problem


def load_data(path=os.path.join(os.path.dirname(os.path.abspath(__file__)), "nosewicz2020.toml")):
    with open(path, "rb") as f:
        return tomllib.load(f)


DATA = load_data()
PAPER_TABLE2 = {d: tuple(v) for d, v in DATA["table2"].items()}  # direction: sintering, viscoelastic, total; residual
PAPER_TABLE3 = {s: tuple(v) for s, v in DATA["table3"].items()}  # stage: max, min
PAPER_TABLE4 = {(moment, phase): tuple(v) for moment, phases in DATA["table4"].items()
                for phase, v in phases.items()}  # (moment, phase): mean, std, max, min
PAPER_NECKS = DATA["necks"]
CRITERIA = DATA["findings"]
PHASES = ("NiAl", "Al2O3")

# The paper's end-of-sintering radial/axial ratio, from its Table 2 totals.
PAPER_RADIAL = (float(PAPER_TABLE2["xx"][2]) + float(PAPER_TABLE2["yy"][2])) / 2.0
PAPER_AXIAL = float(PAPER_TABLE2["zz"][2])

INTRO = ("Nosewicz, Rojek et al., *Materials* 13 (2020) 4015: NiAl/20 vol% Al2O3 hot pressed at 30 MPa, "
         "1400 °C, 30 min. The paper's stages are loading, heating, sintering, cooling and unloading; values "
         "are taken at the end of the stages of those names, and \"end of the process\" is the end of the "
         "case's last stage.")


# ---------------------------------------------------------------------------------------------
# Tables 2-4


def table2(run):
    notes = []
    sint = run.stage("sintering")
    unl = run.stage("unloading")
    p_sint = stage_problem(run, "sintering")
    p_unl = stage_problem(run, "unloading")
    ms = run.macro_at_end(sint) if p_sint is None else None
    mu = run.macro_at_end(unl) if p_unl is None else None
    if p_sint:
        notes.append(f"- {DASH} end of sintering: {p_sint}.")
    if p_unl:
        notes.append(f"- {DASH} residual: {p_unl}.")
    rows = []
    for k, d in enumerate(("xx", "yy", "zz")):
        paper = PAPER_TABLE2[d]
        cells = [d.upper()]
        for j, part in enumerate(("sintering", "viscoelastic", "total")):
            cells += [num(mpa(ms[part][k])) if ms else DASH, num(paper[j])]
        cells += [num(mpa(mu["total"][k])) if mu else DASH, num(paper[3])]
        rows.append(cells)
    head = ["direction", "sintering: ours", "paper", "viscoelastic: ours", "paper", "total: ours", "paper",
            "residual total: ours", "paper"]
    return "\n".join(["### Table 2: macroscopic stresses at the end of sintering and after unloading [MPa]", "",
                      md_table(head, rows)] + ([""] + notes if notes else []))


def snapshot_stats(run, stage, phase=None):
    snap = run.snapshots.get(stage)
    if snap is None:
        return None
    return stats(snap.hydrostatic_of(phase))


def table3(run):
    notes = []
    rows = {"maximum": ["maximum"], "p99": ["99th percentile"], "p01": ["1st percentile"], "minimum": ["minimum"]}
    for stage, (pmax, pmin) in PAPER_TABLE3.items():
        problem = stage_problem(run, stage, need_snapshot=True)
        s = snapshot_stats(run, stage) if problem is None else None
        if problem:
            notes.append(f"- {DASH} after {stage}: {problem}.")
        rows["maximum"] += [num(mpa(s["max"])) if s else DASH, num(pmax)]
        rows["p99"] += [num(mpa(s["p99"])) if s else DASH, DASH]
        rows["p01"] += [num(mpa(s["p01"])) if s else DASH, DASH]
        rows["minimum"] += [num(mpa(s["min"])) if s else DASH, num(pmin)]
    head = [""]
    for stage in PAPER_TABLE3:
        head += [f"after {stage}: ours", "paper"]
    return "\n".join(["### Table 3: maximum and minimum particle hydrostatic stress [MPa]", "",
                      md_table(head, rows.values()), "",
                      "The 1st and 99th percentiles (the paper gives none) beside the single-particle extremes: "
                      "they are the statistic that converges between runs."] + ([""] + notes if notes else []))


def table4(run):
    notes = []
    last = run.stages[-1].name if run.stages else None
    moments = [("sintering", "end of sintering", "sintering"), ("end", "end of the process", last)]
    cols = []
    for key, label, stage in moments:
        problem = stage_problem(run, stage, need_snapshot=True) if stage else "the case has no stages"
        if problem and key == "end" and stage:
            problem = f"the end of the process is the end of its last stage '{stage}', but {problem}"
        if problem:
            notes.append(f"- {DASH} {label}: {problem}.")
        for phase in PHASES:
            m = material_in_case(run, phase)
            s = None
            if problem is None:
                snap = run.snapshots[stage]
                m_snap = next((x for x in snap.materials(run.materials) if same_material(x, phase)), None)
                if m_snap is None:
                    if m is not None:
                        why = f"no particle of '{m}' is in the snapshot of '{stage}'"
                    elif run.materials:
                        why = f"the case has no material '{phase}' (its materials: {', '.join(run.materials)})"
                    else:
                        why = f"no particle of '{phase}' is in the snapshot of '{stage}'"
                    if not any(why in n for n in notes):
                        notes.append(f"- {DASH} {phase}: {why}.")
                else:
                    s = snapshot_stats(run, stage, m_snap)
            cols.append((s, PAPER_TABLE4[(key, phase)]))
    rows = []
    for q, j, name in (("mean", 0, "mean value"), ("std", 1, "standard deviation"), ("max", 2, "maximum value"),
                       ("p99", None, "99th percentile"), ("p01", None, "1st percentile"), ("min", 3, "minimum value")):
        cells = [name]
        for s, paper in cols:
            cells += [num(mpa(s[q])) if s else DASH, num(paper[j]) if j is not None else DASH]
        rows.append(cells)
    head = [""]
    for _, label, stage in moments:
        for phase in PHASES:
            head += [f"{label}, {phase}: ours", "paper"]
    return "\n".join(["### Table 4: particle hydrostatic stress per phase [MPa]", "", md_table(head, rows)]
                     + ([""] + notes if notes else []))



# ---------------------------------------------------------------------------------------------
# The viscous Poisson ratio in the die

VISCOUS_STAGES = ("heating", "sintering")


def viscous_poisson_rows(run):
    """(rows, why): the history rows of stages heating and sintering with the columns the die ratio needs,
    or (None, why there are none)."""
    need = ("relative_density", "sxx", "syy", "szz")
    if not all(run.has(c) for c in need):
        return None, "history.csv lacks one of " + ", ".join(need)
    rows = [i for i, st in enumerate(run.stage_of_row) if st in VISCOUS_STAGES]
    if not rows:
        return None, f"history.csv has no row of stage {' or '.join(repr(s) for s in VISCOUS_STAGES)}"
    return rows, None


def viscous_poisson_of_row(run, i, part=""):
    """(density, nu_v) of history row I from the total stress (PART "") or from the total less the
    sintering part (PART "viscous": the stress the viscous flow carries)."""
    r = run.rows[i]
    sig = [to_float(r.get(c)) for c in ("sxx", "syy", "szz")]
    if part == "viscous":
        sint = [to_float(r.get(c)) for c in ("sxx_sint", "syy_sint", "szz_sint")]
        sig = [a - b for a, b in zip(sig, sint)]
    return to_float(r.get("relative_density")), viscous.viscous_poisson_from_die((sig[0] + sig[1]) / 2.0, sig[2])


def draw_viscous_poisson(ax, series, grid, paper_ratio, paper_nu):
    """On AX: the DEM SERIES [(densities, nu_v, marker, size, colour, label)], the continuum models over
    the densities GRID and the paper's ratio sigma_r / sigma_z (PAPER_RATIO, giving PAPER_NU)."""
    for d, nu, style, ms, color, label in series:
        ax.plot(d, nu, style, ms=ms, color=color, label=label)
    ax.plot(grid, [viscous.skorohod_olevsky_viscous_poisson(x) for x in grid], "-", color="tab:red",
            label="Skorohod / Olevsky (1998): (3ρ − 1)/(3ρ + 1)")
    ax.plot(grid, [viscous.scherer_viscous_poisson(x) for x in grid], "--", color="tab:green",
            label="Scherer cylinder model (Bordia & Scherer 1988)")
    ax.axhline(paper_nu, color="k", ls=":", lw=1.0,
               label=f"paper, end of sintering: σ_r/σ_z = {paper_ratio:.2f} → ν_v = {paper_nu:.3f}")
    ax.set_xlabel("relative density [-]")
    ax.set_ylabel("viscous Poisson ratio ν_v [-]")
    ax.set_ylim(-0.1, 0.55)
    ax.set_title("Viscous Poisson ratio in the die during heating and sintering")
    ax.legend(fontsize=7, loc="lower right")


def plot_viscous_poisson(run, plots):
    rows, why = viscous_poisson_rows(run)
    if rows is None:
        return why
    necks = column(run.rows, "necks") if run.has("necks") else None
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    sintered = [i for i in rows if necks is None or necks[i] > 0]
    before = [i for i in rows if necks is not None and necks[i] <= 0]
    series = []
    for sel, style, label in ((sintered, "o", "DEM, σ_r / (σ_r + σ_z), sintering necks present"),
                              (before, "x", "DEM, before the first neck (not viscous yet)")):
        if sel:
            d, nu = zip(*(viscous_poisson_of_row(run, i) for i in sel))
            series.append((d, nu, style, 3.5, "tab:blue" if style == "o" else "0.6", label))
    if sintered and all(run.has(c) for c in ("sxx_sint", "syy_sint", "szz_sint")):
        d, nu = zip(*(viscous_poisson_of_row(run, i, "viscous") for i in sintered))
        series.append((d, nu, ".", 3, "tab:cyan", "DEM, with σ − σ_sint (the viscous part)"))
    dens = [to_float(run.rows[i].get("relative_density")) for i in rows]
    lo = max(0.34, min(d for d in dens if math.isfinite(d)) - 0.02) if any(math.isfinite(d) for d in dens) else 0.5
    draw_viscous_poisson(ax, series, np.linspace(lo, 0.999, 200), PAPER_RADIAL / PAPER_AXIAL,
                         viscous.viscous_poisson_from_die(PAPER_RADIAL, PAPER_AXIAL))
    fig.tight_layout()
    plots.save(fig, "viscous_poisson_ratio.png",
               "viscous Poisson ratio of the compact in the die, ν_v = σ_r / (σ_r + σ_z), against relative density, "
               "beside continuum sintering theory")
    return None


def viscous_poisson_section(run):
    title = "### Viscous Poisson ratio in the die"
    nu_paper = viscous.viscous_poisson_from_die(PAPER_RADIAL, PAPER_AXIAL)
    lines = [title, "",
             "In a rigid die a linear viscous compact has σ_r/σ_z = ν_v/(1 − ν_v), so ν_v = σ_r/(σ_r + σ_z) with "
             "σ_r = (σxx + σyy)/2 (Bordia & Scherer, Acta Metall. 36 (1988) 2393; the sintering stress, small "
             "against the punch pressure, left out). Continuum theory: Skorohod's porous body as Olevsky (Mater. "
             "Sci. Eng. R 23 (1998) 41) writes it, shear and bulk viscosities η0 φ and 2 η0 ψ with φ = ρ², "
             "ψ = (2/3) ρ³/(1 − ρ), gives ν_v = (3ψ − φ)/(6ψ + φ) = (3ρ − 1)/(3ρ + 1); Scherer's cylinder model "
             "(as given by Bordia & Scherer) ν_v = ½ √(ρ/(3 − 2ρ)). Plot: `plots/viscous_poisson_ratio.png`.", ""]
    paper = (f"The paper's radial/axial ratio at the end of sintering, σ_r/σ_z = {num(PAPER_RADIAL)}/{num(PAPER_AXIAL)} "
             f"= {PAPER_RADIAL / PAPER_AXIAL:.3f} (Table 2), implies ν_v = {nu_paper:.3f}")
    problem = stage_problem(run, "sintering")
    st = run.stage("sintering")
    if problem is None and st.end_row is None:
        problem = "history.csv has no row of stage 'sintering'"
    if problem:
        lines.append(f"- {paper}; ours: {DASH} {problem}.")
        return "\n".join(lines)
    d, nu = viscous_poisson_of_row(run, st.end_row)
    r = run.rows[st.end_row]
    sr = (to_float(r.get("sxx")) + to_float(r.get("syy"))) / 2.0
    sz = to_float(r.get("szz"))
    ours = (f"ours at the end of sintering (relative density {d:.4g}): σ_r/σ_z = {sr / sz:.3f}, ν_v = {nu:.3f}"
            if finite(d, nu, sr, sz) and sz != 0.0 else f"ours at the end of sintering: {DASH} no stresses")
    if all(run.has(c) for c in ("sxx_sint", "syy_sint", "szz_sint")):
        _, nu_visc = viscous_poisson_of_row(run, st.end_row, "viscous")
        if finite(nu_visc):
            ours += f" ({nu_visc:.3f} from σ − σ_sint)"
    theory = DASH
    if finite(d) and 0.0 < d < 1.0:
        so, sch = viscous.skorohod_olevsky_viscous_poisson(d), viscous.scherer_viscous_poisson(d)
        theory = (f"at that density theory gives ν_v = {so:.3f} (Skorohod/Olevsky; σ_r/σ_z = {viscous.die_ratio(so):.3f}) and "
                  f"{sch:.3f} (Scherer; σ_r/σ_z = {viscous.die_ratio(sch):.3f})")
    lines.append(f"- {paper}; {ours}; {theory}.")
    return "\n".join(lines)



# ---------------------------------------------------------------------------------------------
# The neck stresses of Section 3.3

def neck_paper_table(run):
    """The paper's Section 3.3 figures on the necks at the end of sintering, beside ours for both populations."""
    title = "### Neck stresses at the end of sintering (paper Section 3.3) [MPa]"
    problem = stage_problem(run, "sintering", need_snapshot=True)
    snap = run.snapshots.get("sintering") if problem is None else None
    if snap is not None and not snap.necks:
        problem = "necks.csv of 'sintering' has no rows"
    if problem:
        return "\n".join([title, "", f"{DASH} {problem}."])
    cols = []
    for population, label in NECK_POPULATIONS:
        sint = neck_values(snap, "sigma_sint", population)
        ve = neck_values(snap, "sigma_ve", population)
        cols.append((label, sint, ve))
    rows = []

    def cell(values, f):
        return DASH if values is None or len(values) == 0 else f(values)

    rows.append(["sintering-driving stress: mean"] + [cell(v, lambda x: num(mpa(float(np.mean(x))))) for _, v, _ in cols]
                + [PAPER_NECKS["sint_mean"]])
    rows.append(["sintering-driving stress: median"] + [cell(v, lambda x: num(mpa(float(np.median(x))))) for _, v, _ in cols]
                + [DASH])
    rows.append(["sintering-driving stress: share within 0–10 MPa"]
                + [cell(v, lambda x: pct(float(np.mean((x >= 0.0) & (x <= 10e6))))) for _, v, _ in cols]
                + [PAPER_NECKS["sint_0_10"]])
    rows.append(["viscoelastic stress: min / max"]
                + [cell(v, lambda x: f"{num(mpa(float(np.min(x))))} / {num(mpa(float(np.max(x))))}") for _, _, v in cols]
                + [PAPER_NECKS["ve_extreme"]])
    rows.append(["necks"] + [cell(v, lambda x: str(len(x))) for _, v, _ in cols] + [DASH])
    head = [""] + [f"ours: {label}" for label, _, _ in cols] + ["paper (active necks)"]
    return "\n".join([title, "", md_table(head, rows)])



# ---------------------------------------------------------------------------------------------
# The paper's findings, checked against the run

PASS, NOT_MET, NOT_AVAILABLE = "PASS", "NOT MET", "NOT AVAILABLE"
STUDY_PRESSURE = CRITERIA["study_pressure"]  # Pa: the punch pressure of the study, when case.toml gives none
WHY_DOC = CRITERIA["why_doc"]
AXES = ("σxx", "σyy", "σzz")


def verdict(ok):
    return PASS if ok else NOT_MET


def overall(parts):
    """A finding's verdict from its parts (verdict, label, text): NOT MET if one fails, PASS if all pass."""
    verdicts = [v for v, _, _ in parts]
    if NOT_MET in verdicts:
        return NOT_MET
    if verdicts and all(v == PASS for v in verdicts):
        return PASS
    return NOT_AVAILABLE


def macro_or_reason(run, name):
    """(macro stresses at the end of stage NAME, None), or (None, why they are missing)."""
    problem = stage_problem(run, name)
    if problem:
        return None, problem
    ms = run.macro_at_end(run.stage(name))
    return (ms, None) if ms else (None, f"history.csv has no row of stage '{name}'")


def isotropy(label, values, tolerance, names=AXES):
    """(verdict, label, text): each of the three VALUES within TOLERANCE (a fraction) of their mean."""
    if not finite(*values):
        return NOT_AVAILABLE, label, "a normal stress component is missing"
    mean = sum(values) / 3.0
    if mean == 0.0:
        return NOT_AVAILABLE, label, f"{components(names, values)}: the mean is 0, so no relative deviation"
    dev = max(abs(v - mean) for v in values) / abs(mean)
    return (verdict(dev <= tolerance), label,
            f"{components(names, values)}; mean {num(mpa(mean))} MPa, largest deviation {pct(dev)} of the mean")


def row_before_necks(run):
    """(index of the last history row before the first sintering neck, None), or (None, why there is none).

    With no neck in history at all, the last row before stage 'sintering' (or the last row, while the run has
    not reached it) is taken."""
    if not run.rows:
        return None, "history.csv has no rows"
    if not run.has("necks"):
        return None, "history.csv has no necks column"
    first = next((i for i, n in enumerate(column(run.rows, "necks")) if n > 0), None)
    if first is None and run.stage("sintering") is None:
        return None, "no neck appears in history.csv, and the case has no stage 'sintering' to be before"
    if first is None:
        first = next((i for i, s in enumerate(run.stage_of_row) if s == "sintering"), len(run.rows))
    if first == 0:
        return None, "the first history row already has necks (or is in stage 'sintering')"
    return first - 1, None


def finding_isotropic_before_sintering(run):
    tol = CRITERIA["isotropic_before_sintering"]["tolerance"]
    ms, why = macro_or_reason(run, "loading")
    parts = [isotropy("end of loading", ms["total"], tol) if ms else (NOT_AVAILABLE, "end of loading", why)]
    i, why = row_before_necks(run)
    if i is None:
        parts.append((NOT_AVAILABLE, "last history row before any neck", why))
    else:
        label = f"last history row before any neck (t = {num(float(run.time[i]))} s, stage '{run.stage_of_row[i]}')"
        parts.append(isotropy(label, [to_float(run.rows[i].get(c)) for c in ("sxx", "syy", "szz")], tol))
    criterion = (f"each of σxx, σyy, σzz within {tol_text(tol)} of their mean, at both moments")
    return "Before sintering σxx ≈ σyy ≈ σzz", criterion, parts


def punch_target(run):
    """(p in Pa, where it comes from): the last pressure of wall 'punch' in stage 'sintering', else 30 MPa."""
    st = run.stage("sintering")
    control = st.walls.get("punch") if st is not None and isinstance(st.walls, dict) else None
    p = control.get("pressure") if isinstance(control, dict) else None
    if isinstance(p, list) and p:
        p = p[-1]
    if isinstance(p, (int, float)) and not isinstance(p, bool) and math.isfinite(p) and p > 0:
        return float(p), "the punch pressure of stage 'sintering' in case.toml"
    return STUDY_PRESSURE, "the study's value; case.toml gives no punch pressure for stage 'sintering'"


def finding_axial_stress(run):
    tol = CRITERIA["axial_stress"]["tolerance"]
    p, source = punch_target(run)
    criterion = f"σzz within {tol_text(tol)} of −p, p = {num(mpa(p))} MPa ({source})"
    ms, why = macro_or_reason(run, "sintering")
    szz = ms["total"][2] if ms else math.nan
    if ms is None:
        part = (NOT_AVAILABLE, "end of sintering", why)
    elif not finite(szz):
        part = (NOT_AVAILABLE, "end of sintering", "no σzz value")
    else:
        dev = abs(szz + p) / p
        part = (verdict(dev <= tol), "end of sintering", f"σzz {num(mpa(szz))} MPa, {pct(dev)} of p away from −p")
    return f"At the end of sintering σzz ≈ −{num(mpa(p))} MPa", criterion, [part]


def finding_sintering_stress(run):
    c = CRITERIA["sintering_stress"]
    tol, lo, hi = c["tolerance"], c["min"], c["max"]
    criterion = (f"each of σxx_sint, σyy_sint, σzz_sint within {tol_text(tol)} of their mean, and the mean "
                 f"between {num(mpa(lo))} and {num(mpa(hi))} MPa")
    title = f"At the end of sintering the sintering-driving stress is isotropic and {num(mpa(lo))}–{num(mpa(hi))} MPa"
    ms, why = macro_or_reason(run, "sintering")
    if ms is None:
        return title, criterion, [(NOT_AVAILABLE, "end of sintering", why)]
    v = ms["sintering"]
    iso, label, text = isotropy("end of sintering", v, tol, ("σxx_sint", "σyy_sint", "σzz_sint"))
    if iso == NOT_AVAILABLE:
        return title, criterion, [(iso, label, text)]
    in_range = lo <= sum(v) / 3.0 <= hi
    text += f"; mean {'inside' if in_range else 'outside'} {num(mpa(lo))}–{num(mpa(hi))} MPa"
    return title, criterion, [(verdict(iso == PASS and in_range), label, text)]


def finding_radial_smaller(run):
    limit = CRITERIA["radial_smaller"]["max_ratio"]
    criterion = f"|σxx| and |σyy| < {limit:g} |σzz|, i.e. the ratio max(|σxx|, |σyy|) / |σzz| < {limit:g}"
    ms, why = macro_or_reason(run, "sintering")
    if ms is None:
        part = (NOT_AVAILABLE, "end of sintering", why)
    elif not finite(*ms["total"]):
        part = (NOT_AVAILABLE, "end of sintering", "a normal stress component is missing")
    else:
        sxx, syy, szz = ms["total"]
        ratio = max(abs(sxx), abs(syy)) / abs(szz) if szz != 0.0 else math.inf
        part = (verdict(ratio < limit), "end of sintering", f"{components(AXES, ms['total'])}; ratio {ratio:.3g}")
    return "At the end of sintering the radial stresses are much smaller than the axial", criterion, [part]


def finding_residual_macro(run):
    limit = CRITERIA["residual_macro"]["limit"]
    criterion = f"every component |σij| (xx, yy, zz, xy, xz, yz) < {num(mpa(limit))} MPa"
    title = f"After unloading every macro stress component is below {num(mpa(limit))} MPa"
    problem = stage_problem(run, "unloading")
    s = run.macro_tensor_at_end(run.stage("unloading")) if problem is None else None
    if problem or s is None or not finite(*s):
        why = problem or "a stress component is missing from summary.json and history.csv"
        return title, criterion, [(NOT_AVAILABLE, "end of unloading", why)]
    k = max(range(6), key=lambda j: abs(s[j]))
    names = ("σxx", "σyy", "σzz", "σxy", "σxz", "σyz")
    text = f"{components(names, s)}; largest |{names[k]}| = {num(mpa(abs(s[k])))} MPa"
    return title, criterion, [(verdict(abs(s[k]) < limit), "end of unloading", text)]


def phase_in_snapshot(run, snap, phase):
    """The snapshot's material matching PHASE, or None."""
    return next((m for m in snap.materials(run.materials) if same_material(m, phase)), None)


def phase_means(run, stage):
    """({phase: (mean particle hydrostatic stress, count)} for NiAl and Al2O3 in the snapshot of STAGE, None),
    or (None, the first phase without a particle)."""
    snap = run.snapshots[stage]
    means = {}
    for phase in PHASES:
        m = phase_in_snapshot(run, snap, phase)
        v = snap.hydrostatic_of(m) if m is not None else []
        if len(v) == 0:
            return None, phase
        means[phase] = (float(np.mean(v)), len(v))
    return means, None


def phase_signs(run, stage):
    """(verdict, label, text) of NiAl mean hydrostatic > 0 and Al2O3 mean < 0 at the end of STAGE."""
    label = f"end of {stage}"
    problem = stage_problem(run, stage, need_snapshot=True)
    if problem:
        return NOT_AVAILABLE, label, problem
    means, missing = phase_means(run, stage)
    if missing:
        return NOT_AVAILABLE, label, f"no particle of {missing} with a hydrostatic stress in the snapshot of '{stage}'"
    ok = means["NiAl"][0] > 0.0 and means["Al2O3"][0] < 0.0
    text = "; ".join(f"{p} mean {num(mpa(mean))} MPa ({n} particles)" for p, (mean, n) in means.items())
    return verdict(ok), label, text


def finding_phase_signs(run):
    criterion = "per-phase mean of the particle hydrostatic stress: NiAl > 0 (tensile), Al2O3 < 0 (compressive)"
    return ("After cooling and after unloading NiAl is in tension and Al2O3 in compression", criterion,
            [phase_signs(run, "cooling"), phase_signs(run, "unloading")])


def finding_density(run):
    c = CRITERIA["density"]
    lo, hi, final = c["initial_min"], c["initial_max"], c["final_min"]
    criterion = f"first history row within {lo:g}–{hi:g}; end of sintering > {final:g}"
    parts = []
    d0 = to_float(run.rows[0].get("relative_density")) if run.rows else math.nan
    if not finite(d0):
        parts.append((NOT_AVAILABLE, "first history row", "history.csv has no relative density"))
    else:
        parts.append((verdict(lo <= d0 <= hi), "first history row", f"relative density {d0:.4g}"))
    problem = stage_problem(run, "sintering")
    d = run.row_value(run.stage("sintering"), "relative_density") if problem is None else math.nan
    if problem or not finite(d):
        parts.append((NOT_AVAILABLE, "end of sintering", problem or "history.csv has no relative density"))
    else:
        parts.append((verdict(d > final), "end of sintering", f"relative density {d:.4g}"))
    return f"Relative density from about 0.6 to above {final:g} by the end of sintering", criterion, parts


def size_effect(run, stage, label):
    """(verdict, label, text): the smallest fifth by radius has the larger mean |σh|, and the particle of the
    largest |σh| is in the smaller half by radius."""
    problem = stage_problem(run, stage, need_snapshot=True) if stage else "the case has no stages"
    if problem:
        return NOT_AVAILABLE, label, problem
    snap = run.snapshots[stage]
    ok = np.isfinite(snap.radius) & np.isfinite(snap.hydrostatic)
    r, h = snap.radius[ok], np.abs(snap.hydrostatic[ok])
    if len(r) < 5:
        return NOT_AVAILABLE, label, f"fewer than 5 particles with a radius and a hydrostatic stress in '{stage}'"
    if float(np.min(r)) == float(np.max(r)):
        return NOT_AVAILABLE, label, f"all particles of '{stage}' have the same radius"
    order = np.argsort(r, kind="stable")
    k = len(r) // 5
    small, large = float(np.mean(h[order[:k]])), float(np.mean(h[order[-k:]]))
    i = int(np.argmax(h))
    median = float(np.median(r))
    fifths_ok, half_ok = small > large, bool(r[i] <= median)
    text = (f"mean |σh| of the smallest fifth ({k} particles, r ≤ {um(r[order[k - 1]])}) {num(mpa(small))} MPa, "
            f"of the largest fifth (r ≥ {um(r[order[-k]])}) {num(mpa(large))} MPa: "
            f"{'higher' if fifths_ok else 'not higher'}; largest |σh| {num(mpa(float(h[i])))} MPa at r = {um(r[i])} "
            f"(median r {um(median)}; {pct(float(np.mean(r < r[i])))} of the particles are smaller): "
            f"{'in' if half_ok else 'not in'} the smaller half")
    return verdict(fifths_ok and half_ok), label, text


def finding_small_particles(run):
    last = run.stages[-1].name if run.stages else None
    criterion = ("mean |σh| of the smallest-radius fifth > that of the largest-radius fifth, and the particle of "
                 "the largest |σh| has a radius ≤ the median; at both moments")
    parts = [size_effect(run, "sintering", "end of sintering")]
    if last != "sintering":
        parts.append(size_effect(run, last, f"end of the process ('{last}')" if last else "end of the process"))
    return "The largest local stresses sit in the smallest particles", criterion, parts


def shear_viscosity_ratios(run):
    """The tangential_viscosity_ratio of each sintering interaction in case.toml (default 0.01), as text."""
    values = []
    for ia in run.case.get("interaction", []):
        sc = ia.get("sintering") if isinstance(ia, dict) else None
        if isinstance(sc, dict):
            v = sc.get("tangential_viscosity_ratio", 0.01)
            values.append(f"{'–'.join(ia.get('materials', []))} {num(v) if isinstance(v, (int, float)) else v}")
    return ", ".join(values) or DASH


def why_shear_viscosity(run):
    return (f"the neck shear viscosity η_t (`tangential_viscosity_ratio`: {shear_viscosity_ratios(run)} in this run; "
            f"the paper gives no value) sets both the radial/axial ratio (finding 4) and the densification (finding 7): "
            f"stiffer shear lowers the radial stress but also the density. {WHY_DOC}, \"The neck shear viscosity\", "
            f"measures both against it")


def why_phase_signs(run):
    """With the punch still pressing, the particle stresses average to the macro stress; the phase means
    relative to the macro mean stress then show the sign of the mismatch stresses."""
    stage = "cooling"
    ms, problem = macro_or_reason(run, stage)
    if ms is None or stage_problem(run, stage, need_snapshot=True) or not finite(*ms["total"]):
        return None
    mean = sum(ms["total"]) / 3.0
    means, missing = phase_means(run, stage)
    if missing:
        return None
    rel = {phase: m - mean for phase, (m, _) in means.items()}
    signs = "have" if rel["NiAl"] > 0.0 > rel["Al2O3"] else "do not have"
    return (f"at the end of cooling the punch still presses, so the volume average of the particle stresses is the "
            f"macro stress (Eq. 13 = Eq. 17), whose mean is {num(mpa(mean))} MPa here; relative to it the phases "
            f"are {', '.join(f'{p} {num(mpa(r))} MPa' for p, r in rel.items())}, i.e. the mismatch stresses "
            f"{signs} the paper's signs")


WHY = {4: why_shear_viscosity, 6: why_phase_signs, 7: why_shear_viscosity}


FINDINGS = (finding_isotropic_before_sintering, finding_axial_stress, finding_sintering_stress,
            finding_radial_smaller, finding_residual_macro, finding_phase_signs, finding_density,
            finding_small_particles)


def findings_section(run):
    rows, notes = [], []
    for k, check in enumerate(FINDINGS, 1):
        title, criterion, parts = check(run)
        v = overall(parts)
        measured = "; ".join(f"{label}: {text}" if len(parts) == 1 else f"{label} ({pv}): {text}"
                             for pv, label, text in parts)
        rows.append([str(k), title, measured, criterion, f"**{v}**"])
        if v == NOT_MET:
            why = WHY[k](run) if k in WHY else None
            notes.append(f"- {k}. {title}: NOT MET — " + (f"{why}." if why else f"see {WHY_DOC} for why."))
    esc = lambda cell: cell.replace("|", "\\|")
    return "\n".join(["## Findings of the paper, checked", "",
                      "The findings of the paper's Section 3, each measured on this run. σ is the macroscopic (RVE) "
                      "stress (summary.json, else the stage's last history.csv row), σh the particle hydrostatic "
                      "stress (snapshots/<stage>/particles.csv); MPa, tension positive. The tolerances are fixed "
                      "here, not fitted to the run. A finding is PASS when every moment it names meets the "
                      "criterion, NOT MET when one does not, and NOT AVAILABLE when a moment is missing (the reason "
                      "is given) and none fails.", "",
                      md_table(["#", "finding", "ours", "criterion", "verdict"],
                               [[esc(c) for c in r] for r in rows])] + ([""] + notes if notes else []))


# ---------------------------------------------------------------------------------------------
# What the report takes from this study

# (what, function(run, plots)) drawn after the generic figures.
PLOTS = (("viscous Poisson ratio", plot_viscous_poisson),)


def sections(run):
    """The study's part of report.md."""
    return ["## Comparison with the paper", "", INTRO, "", table2(run), "", table3(run), "", table4(run), "",
            neck_paper_table(run), "", viscous_poisson_section(run), "", findings_section(run)]
