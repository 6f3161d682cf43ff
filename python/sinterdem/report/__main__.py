#!/usr/bin/python3
"""Plots and report.md of a sinterdem run folder, and the plots of a sweep.

    report.py run DIR     DIR/report.md and DIR/plots/*.png (finished or partial run)
    report.py sweep DIR   DIR/plots/sweep_*.png from DIR/sweep.csv
    report.py calibration DIR   DIR/plots/calibration_*.png from DIR/calibration.json and .csv

`sinterdem report DIR` and `sinterdem sweep` run this with /usr/bin/python3. It needs only the
standard library, numpy and matplotlib (Debian: python3-matplotlib). Exit codes: 0 done,
1 missing tooling or failure, 2 bad input. Every file is written under a temporary name and
renamed, and nothing that this script did not write is ever removed. The work is done by the
package sinterdem_report beside this file.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sinterdem_report import PROG, BadInput  # noqa: E402


def fail(message, code):
    sys.stderr.write(f"{PROG}: {message}\n")
    sys.exit(code)


def check_plotting():
    """numpy and matplotlib, or exit 1 naming the Debian package."""
    try:
        import numpy  # noqa: F401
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
    usage = "usage: report.py run DIR | report.py sweep DIR | report.py calibration DIR"
    if len(argv) != 3 or argv[1] not in ("run", "sweep", "calibration"):
        fail(usage, 2)
    folder = argv[2]
    if not os.path.isdir(folder):
        fail(f"{folder} is not a folder", 2)
    try:
        if argv[1] == "run":
            from sinterdem_report.files import refuse_foreign_report

            refuse_foreign_report(folder)  # before the plotting tools are looked for, as a bad folder is exit 2
            check_plotting()
            from sinterdem_report import run_report

            run_report.make_report(folder)
        else:
            check_plotting()
            if argv[1] == "calibration":
                from sinterdem_report import calibration

                calibration.make_calibration_plots(folder)
            else:
                from sinterdem_report import sweep

                sweep.make_sweep_plots(folder)
    except BadInput as e:
        fail(str(e), 2)
    except OSError as e:
        fail(f"cannot write the report: {e}", 1)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
