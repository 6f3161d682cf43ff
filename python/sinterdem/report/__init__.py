"""The report of a sinterdem run folder, and the plots of a sweep and of a calibration.

Modules, each usable on its own:
- rundir: reading a run folder (history.csv, summary.json, case.toml, snapshots) into a `Run`;
- files: the run's manifest and atomic writes (`Plots` saves figures into DIR/plots);
- plots: generic plot functions, each drawing data on a matplotlib Axes;
- run_plots: the generic figures of a run, drawn with them;
- markdown: number formats and Markdown tables;
- sections: the generic sections of report.md (run, stages, particle and neck statistics,
  elastic constants);
- elastic_bounds, viscous: closed-form composite and continuum formulas (standard library only);
- studies: comparisons of a run with one published study, its numbers in a data file beside it
  (studies/nosewicz2020.py and .toml: the seed paper's Tables 2-4 and findings);
- run_report, sweep, calibration: the three commands of tools/report/report.py.

Only the standard library, numpy and matplotlib (Debian's python3-matplotlib) are needed; nothing
here imports the C++ build.
"""

import sys

PROG = "sinterdem report"


class BadInput(Exception):
    """Raised for a folder that is not what the command expects (exit 2)."""


def warn(message):
    sys.stderr.write(f"{PROG}: {message}\n")
