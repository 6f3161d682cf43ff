"""Shared fixtures: a tiny case (the paper's study at 200 particles, its stages minutes long, about
55 000 steps) run once by the command and once through the package."""

import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLE = os.path.join(ROOT, "examples", "niAl_al2o3_hot_pressing.toml")
# The build's command line (tests/CMakeLists.txt passes it; PYTHONPATH=build/python finds the package).
BINARY = os.environ.get("SINTERDEM_BINARY", os.path.join(ROOT, "build", "sinterdem"))

TINY = {
    "particles.generate.count": 200,
    "wall.die.radius": 1.8e-5,
    "simulation.time_step": 0.006,
    "simulation.time_step_safety": 0.1,  # "auto" mass scaling for that step, with a stable margin
    "stage.loading.duration": 120.0,
    "stage.loading.walls.punch.ramp_time": 60.0,
    "stage.loading.walls.die.ramp_time": 60.0,
    "stage.heating.duration": 60.0,
    "stage.sintering.duration": 30.0,
    "stage.cooling.duration": 60.0,
    "stage.unloading.duration": 60.0,
    "stage.unloading.walls.punch.ramp_time": 30.0,
    "stage.unloading.walls.die.ramp_time": 30.0,
    "output.history_every": 5.0,
    "output.track_every": 50,
    "output.elastic_probe": False,
}


def tiny_set_options():
    from sinterdem._case import override_texts

    out = []
    for o in override_texts(TINY):
        out += ["--set", o]
    return out


@pytest.fixture(scope="session")
def sinterdem():
    return pytest.importorskip("sinterdem")


@pytest.fixture(scope="session")
def core(sinterdem):
    if sinterdem._core is None:
        pytest.skip(f"the compiled module is not built: {sinterdem._core_error}")
    return sinterdem._core


@pytest.fixture(scope="session")
def command_run(tmp_path_factory, core):
    """The tiny case run by `sinterdem run` on 2 threads."""
    out = tmp_path_factory.mktemp("command") / "out"
    subprocess.run([BINARY, "run", EXAMPLE, "--out", str(out), "--threads", "2", "--quiet"]
                   + tiny_set_options(), check=True)
    return out


@pytest.fixture(scope="session")
def package_run(tmp_path_factory, sinterdem, core):
    """The same case run by sinterdem.run."""
    out = tmp_path_factory.mktemp("package") / "out"
    return sinterdem.run(EXAMPLE, out, threads=2, overrides=TINY, progress=False)


def copy_case(tmp_path):
    """The example copied beside the tests' temporary files (a run never writes next to it, but a
    test that edits a case must not edit the repository's)."""
    dst = tmp_path / "case.toml"
    shutil.copy(EXAMPLE, dst)
    return dst
