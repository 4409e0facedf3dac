"""Results made for Python: plot into an axes, CSV and arrays, overlays, progress."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from assembly_sim import load, run
from assembly_sim.cli import main
from assembly_sim.core.errors import ScenarioError
from assembly_sim.storage import write_result


@pytest.fixture(scope="module")
def kinematic():
    return run(load("thesis/robotics_to_illinois",
                    {"steps": 60, "robots.count": 12, "record.poses_every": 5}))


@pytest.fixture(scope="module")
def hexagon():
    return run(load("assembly_hexagon", {"steps": 8, "record.poses_every": 2}))


@pytest.fixture(scope="module")
def continuous():
    return run(load("thesis/circle_to_point",
                    {"robots.count": 8, "continuous.t_end": 5.0, "continuous.samples": 40}))


def test_notebook_style_plot_into_a_given_ax_writes_nothing(kinematic, tmp_path,
                                                            monkeypatch):
    import matplotlib.pyplot as plt

    monkeypatch.chdir(tmp_path)
    figures_before = plt.get_fignums()
    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    assert kinematic.plot("error", ax=ax) is fig
    assert len(ax.get_lines()) == 3 and ax.get_xlabel() == "control step"
    np.testing.assert_array_equal(ax.get_lines()[0].get_xdata(),
                                  kinematic.history["error_step"])
    assert ax.get_legend() is not None
    assert list(tmp_path.iterdir()) == [] and plt.get_fignums() == figures_before


def test_repr_is_short(kinematic, hexagon, continuous):
    for result in (kinematic, hexagon, continuous):
        text = repr(result)
        assert len(text) < 300 and result.summary["scenario"] in text
    assert "assembled=False" in repr(hexagon)


def test_trajectories_in_thesis_style(kinematic):
    fig = kinematic.plot("trajectories", robots=[0, 3])
    (ax,) = fig.axes
    labels = {line.get_label(): line for line in ax.get_lines()}
    assert labels["start"].get_marker() == "+" and labels["end"].get_marker() == "o"
    np.testing.assert_array_equal(labels["start"].get_xdata(), kinematic.history["x"][0, [0, 3]])
    np.testing.assert_array_equal(labels["end"].get_ydata(), kinematic.history["y"][-1, [0, 3]])
    trails = [line for line in ax.get_lines() if line.get_label().startswith("_")]
    assert len(trails) == 2 and len(trails[0].get_xdata()) == 13  # steps 0, 5, ..., 60
    assert tuple(trails[0].get_color()) != tuple(trails[1].get_color())


def test_trajectories_of_a_run_without_pose_samples_draws_no_invented_paths():
    result = run(load("thesis/robotics_to_illinois", {"steps": 30, "robots.count": 6}))
    (ax,) = result.plot("trajectories").axes
    assert all(not line.get_label().startswith("_") for line in ax.get_lines())
    assert "start and end only" in ax.get_title()


def test_every_kind_works_for_every_engine(kinematic, hexagon, continuous):
    for result in (kinematic, hexagon, continuous):
        for kind in ("error", "trajectories", "final"):
            fig = result.plot(kind)
            assert fig.axes and fig.axes[0].get_xlabel()
    (ax,) = hexagon.plot("final").axes
    assert len(ax.patches) == 1 + 3  # the box and three diamonds
    with pytest.raises(ScenarioError, match="kind"):
        kinematic.plot("histogram")


def test_continuous_error_curves_are_drawn_against_time(continuous):
    (ax,) = continuous.plot().axes
    assert ax.get_xlabel().startswith("time")
    np.testing.assert_array_equal(ax.get_lines()[0].get_xdata(), continuous.history["error_time"])


def test_arrays_and_csv(hexagon, tmp_path):
    arrays = hexagon.arrays()
    np.testing.assert_array_equal(arrays["mean_distance"], hexagon.history["mean_distance"])
    assert arrays["final_poses"].shape == (6, 3) and arrays["final_parts"].shape == (3, 3)
    written = hexagon.to_csv(tmp_path / "tables")
    assert sorted(p.name for p in written) == ["errors.csv", "final.csv", "parts.csv"]
    rows = list(csv.reader(io.StringIO((tmp_path / "tables" / "final.csv").read_text())))
    assert rows[0] == ["robot", "x", "y", "theta", "goal_x", "goal_y", "epsilon"]
    assert len(rows) == 7
    assert float(rows[1][1]) == hexagon.summary["robots_final"][0][0]  # full precision
    (one,) = hexagon.to_csv(tmp_path / "errors_only.csv")
    errors = np.loadtxt(one, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(errors[:, 0], hexagon.history["error_step"])
    np.testing.assert_array_equal(errors[:, 1], hexagon.history["mean_distance"])


def test_plot_overlays_runs_with_a_legend(tmp_path, monkeypatch):
    drawn = []
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: drawn.append(self))
    dirs = []
    for name, alpha in (("quiet", 0.0), ("noisy", 0.01)):
        r = run(load("thesis/robotics_to_illinois",
                     {"steps": 40, "robots.count": 10, "noise.alpha1": alpha}))
        dirs.append(str(write_result(r, tmp_path / name)))
    assert main(["plot", *dirs, "--quiet", "--out", str(tmp_path / "both.png")]) == 0
    (ax,) = drawn[-1].axes
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["quiet", "noisy"]
    assert main(["plot", *dirs, "--kind", "trajectories", "--quiet"]) == 0
    assert len(drawn[-1].axes) == 2


def test_plot_refuses_to_overlay_different_time_axes(kinematic, continuous, tmp_path, capsys):
    a = write_result(kinematic, tmp_path / "a")
    b = write_result(continuous, tmp_path / "b")
    assert main(["plot", str(a), str(b)]) == 2
    assert "different x axes" in capsys.readouterr().err


def test_progress_auto_shows_a_bar_and_changes_nothing(capsys):
    scenario = load("thesis/robotics_to_illinois", {"steps": 50, "robots.count": 10})
    plain = run(scenario)
    capsys.readouterr()
    with_bar = run(scenario, progress="auto")
    err = capsys.readouterr().err
    assert "50/50" in err and scenario.name in err
    np.testing.assert_array_equal(plain.history["mean_distance"],
                                  with_bar.history["mean_distance"])
    with pytest.raises(ValueError, match="progress"):
        run(scenario, progress="bar")


def test_import_assembly_sim_stays_light():
    import subprocess
    import sys

    code = ("import sys, assembly_sim\n"
            "print(sorted(m for m in ('matplotlib', 'tqdm', 'gymnasium') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"
