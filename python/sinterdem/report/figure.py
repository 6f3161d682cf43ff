"""matplotlib's pyplot for the report's figures, which are only ever written to files: with the Agg
backend, unless pyplot is in use already (a notebook calling make_report keeps its backend; every
figure of the report is closed once saved)."""

import sys

import matplotlib

if "matplotlib.pyplot" not in sys.modules:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["plt"]
