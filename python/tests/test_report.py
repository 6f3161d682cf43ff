"""sinterdem.report from a script: the notebook functions draw the run's data, and the command's
report is the package's."""

import shutil
import subprocess

import numpy as np
import pytest

from conftest import BINARY


@pytest.fixture(scope="module")
def plt():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot

    return matplotlib.pyplot


def curves(ax):
    """The labelled lines of AX (not the stage boundaries)."""
    return [line for line in ax.get_lines() if not line.get_label().startswith("_")]


def test_plot_density_draws_the_history(sinterdem, package_run, plt):
    fig, ax = plt.subplots()
    assert sinterdem.report.plot_density(package_run, ax=ax, temperature=False) is ax
    (line,) = curves(ax)
    h = package_run.history
    np.testing.assert_array_equal(line.get_ydata(), h["relative_density"])
    np.testing.assert_array_equal(line.get_xdata(), h["time"])  # in s for a run below 10 minutes
    plt.close(fig)


def test_plot_macro_stress_and_hydrostatic(sinterdem, package_run, plt):
    fig, (a, b) = plt.subplots(1, 2)
    sinterdem.report.plot_macro_stress(package_run.dir, "zz", ax=a)
    assert [line.get_label() for line in curves(a)] == ["total", "sintering", "viscoelastic"]
    np.testing.assert_array_equal(curves(a)[0].get_ydata(), package_run.history["szz"] * 1e-6)
    sinterdem.report.plot_hydrostatic(package_run, "cooling", ax=b)
    assert [t.get_text() for t in b.get_legend().get_texts()] == ["NiAl", "Al2O3"]  # a histogram per phase
    with pytest.raises(KeyError, match="no snapshot of stage 'pressing'"):
        sinterdem.report.plot_hydrostatic(package_run, "pressing")
    plt.close(fig)


def test_the_command_runs_the_package_report(package_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(package_run.dir, run)  # the run itself stays as the run wrote it
    p = subprocess.run([BINARY, "report", str(run)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "# sinterdem report" in (run / "report.md").read_text()
    assert (run / "plots" / "density_temperature.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
