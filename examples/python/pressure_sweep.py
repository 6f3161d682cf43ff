#!/usr/bin/python3
"""Residual stress per phase against the hot-pressing pressure (docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/pressure_sweep.py OUT_DIR [COUNT]

Runs the paper's study (examples/niAl_al2o3_hot_pressing.toml) at 10, 20 and 30 MPa with COUNT
particles (default 500; the die is scaled to keep the packing's shape) into OUT_DIR/p<P>MPa, then
draws the mean hydrostatic stress of each phase after unloading against the pressure into
OUT_DIR/residual_stress.png. A run already finished in OUT_DIR is read, not run again.
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import sinterdem  # noqa: E402

CASE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "niAl_al2o3_hot_pressing.toml")
PRESSURES = [10e6, 20e6, 30e6]


def case_at(pressure, count):
    c = sinterdem.Case.load(CASE)
    c.set("particles.generate.count", count).set("wall.die.radius", 2.32e-5 * (count / 500) ** (1 / 3))
    for stage in ("heating", "sintering", "cooling"):
        c.set(f"stage.{stage}.walls.punch.pressure", pressure)
    c.set("stage.loading.walls.punch.pressure", [0.0, pressure])
    c.set("stage.loading.walls.die.pressure", [0.0, pressure])
    c.set("stage.unloading.walls.punch.pressure", [pressure, 0.0])
    return c


def main(out, count):
    residual = {}
    for p in PRESSURES:
        folder = os.path.join(out, f"p{p / 1e6:.0f}MPa")
        done = os.path.isfile(os.path.join(folder, "summary.json")) and \
            sinterdem.read_results(folder).status == "completed"
        r = sinterdem.read_results(folder) if done else sinterdem.run(case_at(p, count), folder, force=True)
        hydrostatic = r.summary["snapshots"]["unloading"]["particle_hydrostatic"]
        residual[p] = {m: hydrostatic[m]["mean"] for m in ("NiAl", "Al2O3")}
    fig, ax = plt.subplots(figsize=(6, 4))
    for m in ("NiAl", "Al2O3"):
        ax.plot(np.array(PRESSURES) / 1e6, [residual[p][m] / 1e6 for p in PRESSURES], "o-", label=m)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("hot-pressing pressure [MPa]")
    ax.set_ylabel("mean residual hydrostatic stress [MPa]")
    ax.set_title("Residual stress per phase after unloading (tension positive)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "residual_stress.png"), dpi=120)
    print(os.path.join(out, "residual_stress.png"))


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) == 3 else 500)
