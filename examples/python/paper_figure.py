#!/usr/bin/python3
"""One of the seed paper's figures from a finished run (docs/python.md): Fig. 16, the particles'
hydrostatic stress per phase at the end of sintering and after unloading, beside the density and
temperature of the process (Fig. 6).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/paper_figure.py RUN_DIR [OUT.png]
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import sinterdem  # noqa: E402


def main(folder, out):
    r = sinterdem.read_results(folder)
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.5))
    sinterdem.report.plot_density(r, ax=axes[0])
    for ax, m in zip(axes[1:], ("NiAl", "Al2O3")):
        for stage in ("sintering", "unloading"):
            if stage not in r.stages:
                continue
            p = r.snapshot(stage)
            v = p["hydrostatic"][p["material"] == m] / 1e6
            ax.hist(v, bins=50, histtype="step", lw=1.4, label=f"end of {stage}")
        ax.axvline(0.0, color="k", lw=0.6)
        ax.set_xlabel("particle hydrostatic stress [MPa]")
        ax.set_ylabel("particles")
        ax.set_title(f"{m} (cf. paper Fig. 16)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2] if len(sys.argv) == 3 else "paper_fig16.png")
