"""`sinterdem run` from Python."""

import os

from . import _native
from ._case import as_case
from ._errors import InputError
from ._results import Results


def run(case, out_dir, threads=None, overrides=None, progress=True, force=False, resume=False):
    """Runs CASE (a path or a Case) with OVERRIDES ({key: value} in the `--set` syntax) into
    OUT_DIR and returns its Results. The files are those `sinterdem run CASE --out OUT_DIR
    [--threads N] [--set ...] [--force | --resume]` writes. PROGRESS: progress lines on stderr.

    Raises InputError for bad input (exit code 2 of the command), RunError when the simulation
    fails (exit code 1; the checkpoint of the last good state is kept). Ctrl-C (SIGINT) writes a
    checkpoint and the outputs so far, then raises KeyboardInterrupt (continue with resume=True);
    SIGTERM likewise raises SystemExit(143). A second Ctrl-C before the checkpoint is written ends
    the process, as it ends the command. The interpreter runs other threads meanwhile.
    """
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 0):
        raise InputError(f"threads: expected a whole number of threads >= 0 (0: all cores), got {threads!r}")
    c = as_case(case, overrides)
    out_dir = os.fspath(out_dir)
    _native().run(c._data, out_dir, threads, not progress, force, resume)
    return Results(out_dir)
