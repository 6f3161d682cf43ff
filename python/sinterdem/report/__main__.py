#!/usr/bin/python3
"""Plots and report.md of a sinterdem run folder, and the plots of a sweep.

    python3 -m sinterdem.report run DIR     DIR/report.md and DIR/plots/*.png (finished or partial run)
    python3 -m sinterdem.report sweep DIR   DIR/plots/sweep_*.png from DIR/sweep.csv
    python3 -m sinterdem.report calibration DIR   DIR/plots/calibration_*.png from DIR/calibration.json and .csv

`sinterdem report DIR` and `sinterdem sweep` run this file by its path with /usr/bin/python3 -E
(then the folder holding the package sinterdem goes first on sys.path, in place of this file's
own folder). It needs only the standard library, numpy and matplotlib (Debian:
python3-matplotlib). Exit codes: 0 done, 1 missing tooling or failure, 2 bad input. Every file is
written under a temporary name and renamed, and nothing that this script did not write is ever
removed. The work is done by the package sinterdem.report that holds this file.
"""

import os
import sys

if not __package__:
    # Run by its path: import the package around this file, not modules of its folder by name.
    sys.path[0] = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sinterdem.report import PROG, BadInput  # noqa: E402


def fail(message, code):
    sys.stderr.write(f"{PROG}: {message}\n")
    sys.exit(code)


def check_plotting():
    """numpy and matplotlib, or exit 1 naming the Debian package."""
    try:
        import importlib

        importlib.import_module("numpy")
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot  # noqa: F401
    except ImportError as e:
        fail(
            f"{sys.executable} cannot import {e.name or 'matplotlib'}, which the plots need: install the Debian "
            "package python3-matplotlib (apt-get install python3-matplotlib)",
            1,
        )


def main(argv):
    usage = "usage: python3 -m sinterdem.report run DIR | sweep DIR | calibration DIR"
    if len(argv) != 3 or argv[1] not in ("run", "sweep", "calibration"):
        fail(usage, 2)
    folder = argv[2]
    if not os.path.isdir(folder):
        fail(f"{folder} is not a folder", 2)
    try:
        if argv[1] == "run":
            from sinterdem.report.files import refuse_foreign_report

            refuse_foreign_report(folder)  # before the plotting tools are looked for, as a bad folder is exit 2
            check_plotting()
            from sinterdem.report import run_report

            run_report.make_report(folder)
        else:
            check_plotting()
            if argv[1] == "calibration":
                from sinterdem.report import calibration

                calibration.make_calibration_plots(folder)
            else:
                from sinterdem.report import sweep

                sweep.make_sweep_plots(folder)
    except BadInput as e:
        fail(str(e), 2)
    except OSError as e:
        fail(f"cannot write the report: {e}", 1)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
