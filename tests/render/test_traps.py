"""The command line's traps, fixed: each test here failed on 0.1 (commit 55be440).

Self-contained on purpose (only ``assembly_sim.cli.main``, numpy and scenario files
written here), so that the same file runs against an older tree to show the failure.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import assembly_sim
from assembly_sim.cli import main

KINEMATIC = """
name = "tiny"
engine = "discrete"
seed = 3
steps = 20
[robots]
count = 8
delta = 0.3
[start]
shape = "circle"
center = [0.0, 0.0]
radius = 20.0
headings = "random"
[goal]
shape = "point"
center = [0.0, 0.0]
"""

CONTINUOUS = """
name = "flow"
engine = "continuous"
[robots]
count = 6
[start]
shape = "circle"
center = [0.0, 0.0]
radius = 2.0
headings = "polar"
[goal]
shape = "point"
center = [0.0, 0.0]
[continuous]
t_end = 5.0
samples = 30
"""

ROOT = Path(assembly_sim.__file__).resolve().parent.parent
HEXAGON = ROOT / "scenarios" / "assembly_hexagon.toml"


@pytest.fixture
def files(tmp_path):
    paths = {}
    for name, text in (("kinematic", KINEMATIC), ("continuous", CONTINUOUS)):
        paths[name] = tmp_path / f"{name}.toml"
        paths[name].write_text(text, encoding="utf-8")
    return paths


def _error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    return err


def _history(run_dir: Path) -> dict[str, np.ndarray]:
    with np.load(run_dir / "history.npz") as data:
        return {key: data[key] for key in data.files}


def test_steps_on_the_continuous_engine_is_an_error(files, tmp_path, capsys):
    """0.1 ignored --steps and ran to t_end, printing "1000 steps"."""
    assert main(["run", str(files["continuous"]), "--steps", "5",
                 "--out", str(tmp_path / "r")]) == 2
    assert "--steps does not apply to the continuous engine" in _error(capsys)
    assert not (tmp_path / "r").exists()
    assert main(["run", str(files["continuous"]), "--out", str(tmp_path / "r")]) == 0
    assert "30 solver samples" in capsys.readouterr().out


def test_options_that_do_not_apply_are_errors(files, tmp_path, capsys):
    """0.1 drew physics runs without trails, and ignored --fps without --video."""
    out = ["--out", str(tmp_path / "r")]
    assert main(["run", str(HEXAGON), "--steps", "2", "--still", str(tmp_path / "s.png"),
                 "--trails", "0", *out]) == 2
    assert "--trails does not apply to the physics engine" in _error(capsys)
    assert main(["run", str(files["kinematic"]), "--fps", "10", *out]) == 2
    assert "--fps applies to --video" in _error(capsys)
    assert main(["run", str(files["kinematic"]), "--video", str(tmp_path / "v.gif"),
                 "--frame", "3", *out]) == 2
    assert "--frame applies to --still" in _error(capsys)
    assert not (tmp_path / "r").exists()


def test_out_is_optional_and_nothing_is_written_without_it(files, tmp_path, monkeypatch,
                                                         capsys):
    """0.1 required --out even for a quick look."""
    monkeypatch.chdir(tmp_path)
    before = sorted(tmp_path.iterdir())
    assert main(["run", str(files["kinematic"])]) == 0
    out = capsys.readouterr().out
    assert "tiny: 8 robots, 20 control steps" in out and "nothing written" in out
    assert sorted(tmp_path.iterdir()) == before


def test_still_with_trails_records_the_path(files, tmp_path):
    """0.1 recorded only the start and the end, and drew straight lines as trails."""
    out, still = tmp_path / "r", tmp_path / "s.png"
    assert main(["run", str(files["kinematic"]), "--out", str(out), "--still", str(still),
                 "--trails", "0,1", "--quiet"]) == 0
    assert still.stat().st_size > 0
    assert list(_history(out)["pose_step"]) == list(range(21))


def test_render_refuses_trails_a_run_did_not_record(files, tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["run", str(files["kinematic"]), "--out", str(out), "--quiet"]) == 0
    assert main(["render", str(out), "--still", str(tmp_path / "s.png"), "--trails", "0"]) == 2
    assert "only at the start and the end" in _error(capsys)
    assert not (tmp_path / "s.png").exists()


def test_frame_counts_control_steps(files, tmp_path, capsys):
    """0.1's --frame N drew the N-th pose sample, not step N."""
    out = tmp_path / "r"
    assert main(["run", str(files["kinematic"]), "--out", str(out), "--quiet",
                 "--set", "record.poses_every=5"]) == 0
    # step 10 is pose sample 2 of 0, 5, 10, 15, 20
    assert main(["render", str(out), "--still", str(tmp_path / "a.png"), "--frame", "10",
                 "--size", "200x200", "--quiet"]) == 0
    from assembly_sim.render import render_still
    from assembly_sim.storage import read_history, read_summary

    render_still(read_summary(out), read_history(out), tmp_path / "b.png", frame=2,
                 size=(200, 200))
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
    assert main(["render", str(out), "--still", str(tmp_path / "c.png"), "--frame", "7"]) == 2
    assert "step 7 was not recorded" in _error(capsys)
    # run --still --frame records the step it draws
    assert main(["run", str(files["kinematic"]), "--out", str(tmp_path / "r2"), "--quiet",
                 "--still", str(tmp_path / "d.png"), "--frame", "7"]) == 0
    assert 7 in _history(tmp_path / "r2")["pose_step"]


def test_continuous_error_plot_is_against_time(files, tmp_path, monkeypatch):
    """0.1 labelled a continuous run's x axis "control step" (it was a sample index)."""
    out = tmp_path / "r"
    assert main(["run", str(files["continuous"]), "--out", str(out), "--quiet"]) == 0
    drawn = []
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: drawn.append(self))
    assert main(["plot", str(out), "--quiet"]) == 0
    (ax,) = drawn[-1].axes
    assert ax.get_xlabel().startswith("time")
    np.testing.assert_array_equal(ax.get_lines()[0].get_xdata(), _history(out)["error_time"])


def test_plot_kinds_and_overlays(files, tmp_path):
    """0.1's plot took one run and drew only its error curves."""
    runs = []
    for name in ("kinematic", "continuous"):
        runs.append(tmp_path / name)
        assert main(["run", str(files[name]), "--out", str(runs[-1]), "--quiet"]) == 0
    assert main(["run", str(HEXAGON), "--steps", "3", "--out", str(tmp_path / "hex"),
                 "--quiet"]) == 0
    runs.append(tmp_path / "hex")
    for run_dir in runs:
        assert main(["plot", str(run_dir), "--kind", "trajectories", "--quiet"]) == 0
        assert (run_dir / "trajectories.png").stat().st_size > 0
    second = tmp_path / "k2"
    assert main(["run", str(files["kinematic"]), "--seed", "4", "--out", str(second),
                 "--quiet"]) == 0
    assert main(["plot", str(runs[0]), str(second), "--out", str(tmp_path / "o.png"),
                 "--quiet"]) == 0
    assert (tmp_path / "o.png").stat().st_size > 0
