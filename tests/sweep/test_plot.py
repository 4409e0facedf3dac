"""``assembly-sim plot DIR`` on a sweep's --out draws the sweep (assembly_sim.sweep.plot)."""

from __future__ import annotations

import pytest

from assembly_sim.cli import main
from assembly_sim.sweep import build_sweep, run_sweep

SETS = ["robots.count=20", "steps=50", "noise.alpha1=0.01"]


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "s"
    sweep, _ = build_sweep("thesis/obstacles", ["noise.alpha2=0,0.01"], "2", SETS)
    run_sweep(sweep, out, keep_runs=True)
    return out


def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_plot_dir_on_a_sweep_draws_the_metric_and_the_curves(sweep_dir, capsys):
    assert main(["plot", str(sweep_dir)]) == 0
    path = sweep_dir / "sweep.png"
    assert capsys.readouterr().out.strip() == f"wrote {path}"
    width, height = _png_size(path)
    # two panels (final_error against noise.alpha2, the kept runs' error curves) side by side
    assert width > 1.8 * height


def test_plot_dir_passes_the_metric_and_out(sweep_dir, tmp_path, monkeypatch):
    import assembly_sim.sweep as sweep_pkg

    calls = []
    monkeypatch.setattr(sweep_pkg, "plot_sweep", lambda d, o, m=None: calls.append((d, o, m))
                        or o)
    target = tmp_path / "clear.png"
    assert main(["plot", str(sweep_dir), "--metric", "min_obstacle_clearance", "--out",
                 str(target), "--quiet"]) == 0
    assert calls == [(str(sweep_dir), target, "min_obstacle_clearance")]


@pytest.mark.parametrize("extra, words", [
    (["--metric", "no_such"], "no metric 'no_such'"),
    (["--kind", "trajectories"], "--kind and --robots apply to run directories"),
    (["--out", "x.svg"], "plots are PNG"),
])
def test_plot_sweep_misuse_is_one_line(sweep_dir, tmp_path, capsys, extra, words):
    assert main(["plot", str(sweep_dir), *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err


def test_a_sweep_is_not_overlaid_with_runs(sweep_dir, capsys):
    run = sweep_dir / "runs" / "000000"
    assert main(["plot", str(run), str(sweep_dir)]) == 2
    assert "plot it alone" in capsys.readouterr().err
    assert main(["plot", str(run), "--metric", "final_error"]) == 2
    assert "--metric applies to a sweep folder" in capsys.readouterr().err
