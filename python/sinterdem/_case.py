"""Case files: loading with overrides (the `--set` syntax), the resolved TOML and the check."""

import math
import os

from . import _native


def toml_value(value):
    """VALUE as the TOML text of a `--set KEY=VALUE` override: bools, numbers (inf and nan too),
    strings, lists and dicts (inline tables); a str is always a TOML string."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        escaped = value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return f'"{escaped}"'
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {toml_value(v)}" for k, v in value.items()) + "}"
    if hasattr(value, "tolist"):  # a NumPy array or scalar
        return toml_value(value.tolist())
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write a {type(value).__name__} as a TOML value: {value!r}")


def _toml_key(key):
    key = str(key)
    return key if key and all(c.isalnum() or c in "-_" for c in key) else toml_value(key)


def override_texts(overrides):
    """A dict {key: value} (values in Python, or TOML text given as a str for the key) or a list of
    "KEY=VALUE" strings as the reader's list of overrides."""
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{k}={toml_value(v)}" for k, v in overrides.items()]
    return [str(o) for o in overrides]


class Case:
    """A validated case: a case file and the overrides set on it. Every change is validated at
    once, so a bad key or value raises InputError naming it."""

    def __init__(self, path, overrides=()):
        self._path = os.fspath(path)
        self._overrides = list(overrides)
        self._data = _native().load_case(self._path, self._overrides)

    @classmethod
    def load(cls, path, overrides=None):
        """The case file at PATH with OVERRIDES ({key: value} or ["KEY=VALUE", ...])."""
        return cls(path, override_texts(overrides))

    @property
    def path(self):
        return self._path

    @property
    def overrides(self):
        """The overrides, as `--set` would be given them: ["KEY=VALUE", ...]."""
        return list(self._overrides)

    @property
    def stage_names(self):
        return list(self._data.stage_names)

    def set(self, key, value):
        """Sets KEY (the `--set` key syntax: "stage.sintering.temperature",
        "material.NiAl.density", "interaction.0.friction") to VALUE (Python, written as TOML);
        returns the case. Raises InputError when the case is then invalid."""
        overrides = self._overrides + [f"{key}={toml_value(value)}"]
        self._data = _native().load_case(self._path, overrides)
        self._overrides = overrides
        return self

    def to_toml(self):
        """The resolved case (every default filled in), as `sinterdem check` prints it."""
        return self._data.to_toml()

    def check(self):
        """What `sinterdem check` reports, as a dict: resolved_toml, time_step (s, None when
        unknown before the run), warnings, and the numbers of materials, particles, walls and
        stages."""
        return dict(self._data.check())

    def __repr__(self):
        return f"Case({self._path!r}, overrides={self._overrides!r})"


def as_case(case_or_path, overrides=None):
    """A Case from a Case (with OVERRIDES added) or a path."""
    if isinstance(case_or_path, Case):
        if not overrides:
            return case_or_path
        return Case(case_or_path.path, case_or_path.overrides + override_texts(overrides))
    return Case.load(case_or_path, overrides)
