"""sinterdem from Python: run cases, step a simulation, read a run's outputs, draw the report.

    import sinterdem
    results = sinterdem.run("case.toml", "out", overrides={"stage.sintering.temperature": 1573})
    results.history["relative_density"]

docs/python.md describes the API. The package is built with the C++ library into build/python
(`PYTHONPATH=build/python /usr/bin/python3`); read_results, Results and the report need only
NumPy (and matplotlib for the report), so they work without the compiled module.
"""

from ._errors import InputError, RunError
from ._results import Results, read_results, read_table

try:
    from ._version import version as __version__  # written by the build
except ImportError:  # the source tree's package (the report run from it)
    __version__ = None

try:
    from . import _core
except ImportError as _e:  # the extension was not built (no pybind11) or not for this interpreter
    _core = None
    _core_error = _e
else:
    _core_error = None


def _native():
    """The compiled module, or ImportError saying why it is missing."""
    if _core is None:
        raise ImportError(
            "sinterdem's compiled module _core is not available here "
            f"({_core_error}); build it with pybind11 installed (Debian: pybind11-dev) and use "
            "PYTHONPATH=build/python /usr/bin/python3")
    return _core


from ._case import Case  # noqa: E402
from ._run import run  # noqa: E402
from ._simulation import REGIMES, Simulation  # noqa: E402
from . import report  # noqa: E402  (its plotting modules load matplotlib when first used)

__all__ = ["Case", "InputError", "REGIMES", "Results", "RunError", "Simulation", "read_results", "read_table",
           "report", "run", "__version__"]
