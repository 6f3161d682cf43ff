"""matplotlib's pyplot with the Agg backend: figures are only ever written to files."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["plt"]
