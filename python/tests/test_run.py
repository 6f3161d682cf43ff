"""sinterdem.run against `sinterdem run`, read_results, and bad input."""

import filecmp
import json
import os

import numpy as np
import pytest

from conftest import EXAMPLE, TINY, copy_case

def without_wall_time(j):
    """summary.json without its fields of wall-clock time (wall_seconds, the generation's seconds),
    which differ between any two runs."""
    if isinstance(j, dict):
        return {k: without_wall_time(v) for k, v in j.items() if not k.endswith("seconds")}
    if isinstance(j, list):
        return [without_wall_time(v) for v in j]
    return j


def output_files(folder):
    files = []
    for root, _, names in os.walk(folder):
        for n in names:
            rel = os.path.relpath(os.path.join(root, n), folder)
            if not rel.startswith("checkpoint"):
                files.append(rel)
    return sorted(files)


def test_version_is_the_command_s(sinterdem, core):
    import subprocess

    from conftest import BINARY

    out = subprocess.run([BINARY, "--version"], capture_output=True, text=True, check=True).stdout
    assert out.splitlines()[0] == f"sinterdem {sinterdem.__version__}"
    assert core.version == sinterdem.__version__


def test_run_writes_the_files_of_the_command(command_run, package_run):
    names = output_files(command_run)
    assert names == output_files(package_run.dir)
    assert {"history.csv", "track.csv", "case.toml", "summary.json", "specimen.csv",
            "snapshots/cooling/particles.csv", "snapshots/cooling/necks.csv"} <= set(names)
    for n in names:
        if n == "summary.json":
            continue
        assert filecmp.cmp(command_run / n, os.path.join(package_run.dir, n), shallow=False), n
    with open(command_run / "summary.json") as a, open(os.path.join(package_run.dir, "summary.json")) as b:
        assert without_wall_time(json.load(a)) == without_wall_time(json.load(b))


def test_read_results_gives_the_csv_columns(package_run):
    r = package_run
    h = r.history
    assert r.status == "completed"
    assert h["stage"].dtype.kind == "U" and h["stage"][0] == "loading" and h["stage"][-1] == "unloading"
    assert h["step"].dtype == np.int64 and np.all(np.diff(h["step"]) >= 0)
    with open(os.path.join(r.dir, "history.csv")) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")
    assert list(h) == header
    assert all(len(v) == len(lines) - 1 for v in h.values())
    last = lines[-1].split(",")
    assert h["relative_density"][-1] == float(last[header.index("relative_density")])
    assert r.stages == ["loading", "heating", "sintering", "cooling", "unloading"]
    p = r.snapshot("sintering")
    assert len(p["id"]) == TINY["particles.generate.count"]
    assert set(p["material"]) == {"NiAl", "Al2O3"}
    # particles.csv's hydrostatic is the mean of the normal stresses.
    np.testing.assert_allclose(p["hydrostatic"], (p["sxx"] + p["syy"] + p["szz"]) / 3, rtol=1e-12, atol=1e-3)
    n = r.necks("sintering")
    assert len(n["i"]) == r.summary["snapshots"]["sintering"]["neck_stress"]["total"]["count"] > 0
    np.testing.assert_array_equal(n["sigma_total"], n["sigma_sint"] + n["sigma_ve"])
    with pytest.raises(KeyError, match="no snapshot of stage 'pressing'"):
        r.snapshot("pressing")


def test_read_results_of_a_partial_run(sinterdem, package_run, tmp_path):
    """A run cut after its second stage, as a kill leaves it: history.csv with a half-written last
    row, snapshots of the finished stages only."""
    src = package_run.dir
    dst = tmp_path / "partial"
    (dst / "snapshots").mkdir(parents=True)
    h = package_run.history
    keep = int(np.count_nonzero(np.isin(h["stage"], ["loading", "heating"])))
    with open(os.path.join(src, "history.csv")) as f:
        lines = f.read().splitlines(keepends=True)
    (dst / "history.csv").write_text("".join(lines[: keep + 1]) + lines[keep + 1][:20])
    for stage in ("loading", "heating"):
        os.symlink(os.path.join(src, "snapshots", stage), dst / "snapshots" / stage)
    r = sinterdem.read_results(dst)
    assert r.summary == {} and r.status is None
    assert len(r.history["time"]) == keep
    assert r.stages == ["loading", "heating"]
    assert len(r.snapshot("heating")["id"]) == TINY["particles.generate.count"]
    with pytest.raises(KeyError, match="snapshots: loading, heating"):
        r.necks("cooling")


def test_bad_key_raises_input_error_naming_it(sinterdem, core, tmp_path):
    with pytest.raises(sinterdem.InputError) as e:
        sinterdem.run(EXAMPLE, tmp_path / "out", overrides={"stage.sintering.temprature": 1573})
    assert isinstance(e.value, ValueError)
    assert e.value.key is not None and "temprature" in e.value.key
    assert "temprature" in str(e.value)
    assert not (tmp_path / "out").exists()


def test_bad_value_in_the_file_names_file_line_and_key(sinterdem, core, tmp_path):
    case = copy_case(tmp_path)
    text = case.read_text().replace("poisson_ratio = 0.34", "poisson_ratio = 0.7", 1)
    case.write_text(text)
    line = text.splitlines().index("poisson_ratio = 0.7") + 1
    with pytest.raises(sinterdem.InputError) as e:
        sinterdem.Case.load(case)
    assert e.value.file == str(case) and e.value.line == line
    assert e.value.key == "material[0].poisson_ratio"
    # The message is the command's.
    import subprocess

    from conftest import BINARY

    p = subprocess.run([BINARY, "check", str(case)], capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.strip() == f"sinterdem: {e.value}"


def test_case_set_and_to_toml_round_trip(sinterdem, core, tmp_path):
    c = sinterdem.Case.load(EXAMPLE).set("stage.sintering.temperature", 1573.0)
    c.set("material.NiAl.density", 5900).set("output.track", [3, 4])
    assert c.overrides[0] == "stage.sintering.temperature=1573.0"
    text = c.to_toml()
    assert "1573" in text and "5900" in text
    assert "# --set output.track=[3, 4]" in text.splitlines()  # the header names the overrides
    resolved = tmp_path / "resolved.toml"
    resolved.write_text(text)

    def keys(t):
        return [line for line in t.splitlines() if not line.startswith("#")]

    assert keys(sinterdem.Case.load(resolved).to_toml()) == keys(text)  # the writer is a fixed point
    with pytest.raises(sinterdem.InputError, match="friction"):
        c.set("interaction.0.friction", -1.0)
    assert c.to_toml() == text  # a refused override leaves the case as it was


def test_check_is_the_command_s_table(sinterdem, core):
    import subprocess

    from conftest import BINARY

    r = sinterdem.Case.load(EXAMPLE).check()
    p = subprocess.run([BINARY, "check", EXAMPLE], capture_output=True, text=True, check=True)
    assert r["resolved_toml"] == p.stdout
    assert (r["materials"], r["particles"], r["walls"], r["stages"]) == (3, 0, 3, 5)
    assert r["time_step"] is None  # a generated specimen: no particles before the run
    assert f"({r['materials']} materials, {r['particles']} particles, {r['walls']} walls, " in p.stderr


def test_run_time_failure_raises_run_error(sinterdem, core, tmp_path):
    """A time step above the stability limit of the contacts fails at run time (exit code 1 of the
    command), naming the particle and the time."""
    overrides = dict(TINY, **{"simulation.time_step": 0.03, "simulation.mass_scaling": 1})
    with pytest.raises(sinterdem.RunError, match=r"exceeds the stability limit .* at t = 0 s .* particle \d+"):
        sinterdem.run(EXAMPLE, tmp_path / "out", threads=2, overrides=overrides, progress=False)
    assert not issubclass(sinterdem.RunError, ValueError)
    r = sinterdem.read_results(tmp_path / "out")
    assert r.status == "failed" and "stability limit" in r.summary["error"]
