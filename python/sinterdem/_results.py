"""Reading a run folder (docs/interface.md §4) into NumPy arrays, also while or after a partial run."""

import csv
import io
import json
import os

import numpy as np

# Columns of whole numbers (the others are floats, or strings where a value is not a number).
_INTEGER_COLUMNS = {"step", "contacts", "necks", "id", "i", "j", "broken_bonds"}


def read_table(path):
    """A CSV file of the run as a dict: column name -> NumPy array (int64 for the counting
    columns, float64 for numbers, str for text such as `stage`). A last row cut short (a file
    being written) is left out."""
    with open(path, "rb") as f:
        text = f.read().decode("utf-8", "replace")
    reader = csv.reader(io.StringIO(text, newline=""))
    header = next(reader, None) or []
    rows = [r for r in reader if len(r) == len(header)]
    table = {}
    for k, name in enumerate(header):
        values = [r[k] for r in rows]
        table[name] = _column(name, values)
    return table


def _column(name, values):
    if name in _INTEGER_COLUMNS:
        try:
            return np.array([int(v) for v in values], dtype=np.int64)
        except ValueError:
            pass
    try:
        return np.array([float(v) for v in values], dtype=np.float64)
    except ValueError:
        return np.array(values, dtype=str)


class Results:
    """The outputs of a run in DIR, read when first asked for.

    history   history.csv: column name -> array (`stage` as strings)
    summary   summary.json as a dict ({} before the run wrote it)
    track     track.csv as history (empty without tracked particles)
    stages    the stages that have a snapshot, in the order of history.csv
    snapshot(stage), necks(stage)   snapshots/<stage>/particles.csv and necks.csv
    """

    def __init__(self, out_dir):
        self.dir = os.fspath(out_dir)
        if not os.path.isfile(os.path.join(self.dir, "history.csv")):
            raise FileNotFoundError(
                f"{self.dir} has no history.csv, so it is not the output folder of a run "
                "(sinterdem run ... --out DIR)")
        self._history = None
        self._tables = {}

    def __repr__(self):
        return f"Results({self.dir!r})"

    @property
    def history(self):
        if self._history is None:
            self._history = read_table(os.path.join(self.dir, "history.csv"))
        return self._history

    @property
    def summary(self):
        path = os.path.join(self.dir, "summary.json")
        if not os.path.isfile(path):
            return {}
        with open(path, encoding="utf-8") as f:
            return json.load(f)

    @property
    def status(self):
        """"completed", "running", "interrupted" or "failed" (summary.json), or None."""
        return self.summary.get("status")

    @property
    def track(self):
        path = os.path.join(self.dir, "track.csv")
        return read_table(path) if os.path.isfile(path) else {}

    @property
    def stages(self):
        root = os.path.join(self.dir, "snapshots")
        present = set()
        if os.path.isdir(root):
            present = {d for d in os.listdir(root) if os.path.isfile(os.path.join(root, d, "particles.csv"))}
        order = []
        for s in self.history.get("stage", []):
            if s not in order:
                order.append(str(s))
        return [s for s in order if s in present] + sorted(present - set(order))

    def _table(self, stage, name):
        path = os.path.join(self.dir, "snapshots", stage, name)
        if not os.path.isfile(path):
            raise KeyError(f"no snapshot of stage '{stage}' in {self.dir} (snapshots: "
                           f"{', '.join(self.stages) or 'none yet'})")
        key = (stage, name)
        if key not in self._tables:
            self._tables[key] = read_table(path)
        return self._tables[key]

    def snapshot(self, stage):
        """snapshots/STAGE/particles.csv: column -> array, in id order."""
        return self._table(stage, "particles.csv")

    def necks(self, stage):
        """snapshots/STAGE/necks.csv: column -> array, one row per neck or bond."""
        return self._table(stage, "necks.csv")


def read_results(out_dir):
    """The outputs of the run in OUT_DIR (finished, running, interrupted or failed)."""
    return Results(out_dir)
