"""Number formats and Markdown tables of report.md: stresses in MPa, "—" for a value that cannot
be given."""

import math

DASH = "—"


def num(v, digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return DASH
    if isinstance(v, str):  # a paper value, shown as printed there
        return v
    if 100 <= abs(v) < 1e5:  # stresses in MPa: keep one decimal, as the paper does
        return f"{v:.1f}"
    return f"{v:.{digits}g}"


def mpa(v):
    return None if v is None else v * 1e-6


def md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] * len(header)) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return "\n".join(out)


def finite(*values):
    return all(v is not None and math.isfinite(v) for v in values)


def pct(fraction):
    return f"{100.0 * fraction:.1f} %" if finite(fraction) else DASH


def tol_text(fraction):
    return f"{100.0 * fraction:g} %"


def um(radius):
    return f"{radius * 1e6:.3g} µm"


def components(names, values):
    return ", ".join(f"{n} {num(mpa(v))}" for n, v in zip(names, values)) + " MPa"
