"""Reading a run folder: history.csv, summary.json, case.toml and the snapshots, tolerant of a
partial run (a run still going, interrupted, or without snapshots)."""

import csv
import io
import math
import os

import numpy as np

from . import BadInput, warn
from .files import read_json

try:
    import tomllib  # Python >= 3.11 (Debian 12)
except ImportError:  # pragma: no cover - older interpreters: the case file is then not read
    tomllib = None


def read_text(path):
    """The file as text; bytes that are not UTF-8 (a damaged file) become U+FFFD, with a warning."""
    with open(path, "rb") as f:
        data = f.read()
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        warn(f"WARNING: {path} is not valid UTF-8 (byte {e.start}: damaged?); its unreadable "
             "bytes are ignored, and the values they belong to are left out")
        return data.decode("utf-8", "replace")


def read_csv(path):
    """(header, rows as dicts); rows of a file still being written may be cut: short rows are dropped."""
    with io.StringIO(read_text(path), newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:
            return [], []
        rows = []
        for r in reader:
            if len(r) == len(header):
                rows.append(dict(zip(header, r)))
    return header, rows


def to_float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def column(rows, name):
    return np.array([to_float(r.get(name)) for r in rows], dtype=float)


def read_case_toml(path):
    """The resolved case (dict) and the --set lines recorded in it; ({}, []) if unreadable."""
    overrides = []
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return {}, []
    for line in data.decode("utf-8", "replace").splitlines():
        if line.startswith("# --set "):
            overrides.append(line[2:])
    case = {}
    if tomllib is not None:
        try:
            case = tomllib.loads(data.decode("utf-8", "replace"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError):
            case = {}
    return case, overrides


def safe_name(text):
    out = []
    for ch in str(text):
        out.append(ch if ch.isalnum() or ch in "._+-" else "_")
    s = "".join(out).strip("_")
    return s or "stage"


def same_material(a, b):
    norm = lambda s: "".join(ch for ch in s.lower() if ch.isalnum())
    return norm(a) == norm(b)


class Stage:
    def __init__(self, name, duration=None, t_start=None, t_end=None, temperature=None, walls=None):
        self.name = name
        self.duration = duration
        self.t_start = t_start
        self.t_end = t_end
        self.temperature = temperature
        self.walls = walls or {}
        self.finished = False
        self.reached = False
        self.end_row = None  # the last history row of the stage


class Snapshot:
    def __init__(self, name, folder):
        self.name = name
        self.folder = folder
        self.material = []
        self.x = self.y = self.z = self.radius = self.hydrostatic = None
        self.necks = None  # dict of arrays: sigma_total, sigma_sint, sigma_ve
        self.summary = None  # the summary.json entry

    def load(self):
        _, rows = read_csv(os.path.join(self.folder, "particles.csv"))
        self.material = np.array([r.get("material", "") for r in rows], dtype=object)
        for c in ("x", "y", "z", "radius", "hydrostatic"):
            setattr(self, c, column(rows, c))
        necks = os.path.join(self.folder, "necks.csv")
        if os.path.isfile(necks):
            _, nrows = read_csv(necks)
            if nrows:
                self.necks = {c: column(nrows, c) for c in ("sigma_total", "sigma_sint", "sigma_ve", "neck_radius")}
                # active / equilibrium / bond (empty for a necks.csv written before the column existed)
                self.necks["population"] = np.array([r.get("population", "") for r in nrows], dtype=object)

    def materials(self, order=()):
        """The materials of the particles, in the case's order (ORDER) first."""
        present = set(self.material.tolist())
        seen = [m for m in order if m in present]
        for m in self.material:
            if m not in seen:
                seen.append(m)
        return seen

    def hydrostatic_of(self, material=None):
        if material is None:
            v = self.hydrostatic
        else:
            v = self.hydrostatic[self.material == material]
        return v[np.isfinite(v)]


def stats(values):
    """count, mean, std (population, as summary.json), min, max, and the 1st and 99th percentiles
    (linear interpolation between order statistics, as summary.json)."""
    if values is None or len(values) == 0:
        return None
    p01, p99 = np.percentile(values, [1.0, 99.0])
    return {
        "count": int(len(values)),
        "mean": float(np.mean(values)),
        "std": float(np.std(values)),
        "min": float(np.min(values)),
        "max": float(np.max(values)),
        "p01": float(p01),
        "p99": float(p99),
    }


class Run:
    """Everything the report needs from DIR, tolerant of a partial run."""

    def __init__(self, folder):
        self.folder = folder
        history = os.path.join(folder, "history.csv")
        if not os.path.isfile(history):
            raise BadInput(f"{folder} has no history.csv, so it is not the output folder of a run")
        self.header, self.rows = read_csv(history)
        self.summary = read_json(os.path.join(folder, "summary.json")) or {}
        self.case, self.overrides = read_case_toml(os.path.join(folder, "case.toml"))
        self.time = column(self.rows, "time")
        self.stage_of_row = [r.get("stage", "") for r in self.rows]
        self.stages = self._stages()
        self.snapshots = self._snapshots()
        self.materials = [m.get("name", "") for m in self.case.get("material", []) if isinstance(m, dict)]
        self.case_known = isinstance(self.case.get("stage"), list) and bool(self.case["stage"])

    def has(self, name):
        return name in self.header

    def _stages(self):
        stages = []
        t = 0.0
        for s in self.case.get("stage", []) if isinstance(self.case.get("stage"), list) else []:
            d = s.get("duration")
            st = Stage(s.get("name", "?"), d, t, t + d if isinstance(d, (int, float)) else None,
                       s.get("temperature"), s.get("walls"))
            t = st.t_end if st.t_end is not None else t
            stages.append(st)
        known = {s.name for s in stages}
        for name in self.stage_of_row:  # without a readable case.toml: the stages that history shows
            if name not in known:
                stages.append(Stage(name))
                known.add(name)
        by_name = {s.name: s for s in stages}
        for i, name in enumerate(self.stage_of_row):
            st = by_name[name]
            st.reached = True
            st.end_row = i
        # A stage is finished once a later stage has begun, or history reaches its end time, or
        # its snapshot exists.
        snaps = self.summary.get("snapshots", {}) if isinstance(self.summary.get("snapshots"), dict) else {}
        last_t = float(self.time[-1]) if len(self.time) else -math.inf
        for k, st in enumerate(stages):
            later = any(s.reached for s in stages[k + 1:])
            at_end = st.t_end is not None and last_t >= st.t_end * (1 - 1e-9) - 1e-15
            snap = st.name in snaps or os.path.isfile(os.path.join(self.folder, "snapshots", st.name, "particles.csv"))
            st.finished = st.reached and (later or at_end or snap)
            if st.t_start is None and st.end_row is not None:  # times from history alone
                rows = [i for i, n in enumerate(self.stage_of_row) if n == st.name]
                st.t_end = float(self.time[rows[-1]])
                prev = [s for s in stages[:k] if s.t_end is not None]
                st.t_start = prev[-1].t_end if prev else float(self.time[rows[0]])
        return stages

    def _snapshots(self):
        root = os.path.join(self.folder, "snapshots")
        names = []
        if os.path.isdir(root):
            present = [d for d in os.listdir(root) if os.path.isfile(os.path.join(root, d, "particles.csv"))]
            order = [s.name for s in self.stages]
            names = [n for n in order if n in present] + sorted(n for n in present if n not in order)
        snaps = {}
        summary = self.summary.get("snapshots", {}) if isinstance(self.summary.get("snapshots"), dict) else {}
        for n in names:
            s = Snapshot(n, os.path.join(root, n))
            try:
                s.load()
            except OSError as e:
                warn(f"skipping snapshot {n}: {e}")
                continue
            s.summary = summary.get(n)
            snaps[n] = s
        return snaps

    def stage(self, name):
        for s in self.stages:
            if s.name == name:
                return s
        return None

    def finished(self):
        return bool(self.stages) and all(s.finished for s in self.stages) and "snapshots" in self.summary

    def macro_at_end(self, stage):
        """{'total': [xx,yy,zz], 'sintering': [...], 'viscoelastic': [...]} in Pa at the end of STAGE, or None."""
        snap = self.summary.get("snapshots", {}).get(stage.name) if isinstance(self.summary.get("snapshots"), dict) else None
        if snap and isinstance(snap.get("macro_stress"), dict):
            ms = snap["macro_stress"]
            try:
                return {k: [float(ms[k][d][d]) for d in range(3)] for k in ("total", "sintering", "viscoelastic")}
            except (KeyError, IndexError, TypeError, ValueError):
                pass
        if stage.end_row is None:
            return None
        r = self.rows[stage.end_row]
        cols = {"total": ("sxx", "syy", "szz"), "sintering": ("sxx_sint", "syy_sint", "szz_sint"),
                "viscoelastic": ("sxx_ve", "syy_ve", "szz_ve")}
        return {k: [to_float(r.get(c)) for c in cs] for k, cs in cols.items()}

    def macro_tensor_at_end(self, stage):
        """The total macro stress [xx, yy, zz, xy, xz, yz] in Pa at the end of STAGE (summary.json, else history)."""
        snap = self.summary.get("snapshots", {}).get(stage.name) if isinstance(self.summary.get("snapshots"), dict) else None
        try:
            t = snap["macro_stress"]["total"]
            return [float(t[i][j]) for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))]
        except (KeyError, IndexError, TypeError, ValueError):
            pass
        if stage.end_row is None:
            return None
        r = self.rows[stage.end_row]
        return [to_float(r.get(c)) for c in ("sxx", "syy", "szz", "sxy", "sxz", "syz")]

    def row_value(self, stage, name):
        if stage.end_row is None:
            return math.nan
        return to_float(self.rows[stage.end_row].get(name))
