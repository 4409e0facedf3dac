"""results.csv and sweep.json: columns, aggregates, Wilson intervals, the plot."""

from __future__ import annotations

import csv
import json
import sys

import pytest

from assembly_sim.sweep import FORMAT, build_sweep, plot_sweep, run_sweep
from assembly_sim.sweep.results import aggregate, scalar_metrics, wilson, write_results_csv


@pytest.mark.parametrize("k, n, low, high", [
    (20, 20, 0.8389, 1.0),
    (0, 10, 0.0, 0.2775),
    (5, 10, 0.2366, 0.7634),
    (3, 4, 0.3006, 0.9544),
    (1, 1, 0.2065, 1.0),
])
def test_wilson_interval_values(k, n, low, high):
    lo, hi = wilson(k, n)
    assert lo == pytest.approx(low, abs=1e-4) and hi == pytest.approx(high, abs=1e-4)


def test_wilson_of_no_runs_is_none():
    assert wilson(0, 0) is None


def test_scalar_metrics_flatten_numbers_and_booleans_only():
    summary = {"seed": 3, "wall_seconds": 1.2, "version": "0.1", "final_error": 0.5,
               "robots": 6, "engine": "physics", "error": {"step": [0, 1]},
               "assembly": {"success": True, "corner_spread": 0.1, "meeting_point": [1, 2]},
               "world": {"box": [0, 0, 1, 1], "robot_radius": 0.6},
               "provenance": {"scenario": {"steps": 5}}}
    assert scalar_metrics(summary) == {"final_error": 0.5, "robots": 6,
                                       "assembly.success": True, "assembly.corner_spread": 0.1,
                                       "world.robot_radius": 0.6}


def _fake_rows(sweep):
    """Four seeds at each of two points; one failed row at the second point."""
    rows = {}
    errors = [1.0, 2.0, 3.0, 4.0, 10.0, 20.0, 30.0, None]
    success = [True, True, False, True, False, False, True, None]
    for r, e, s in zip(sweep.rows(), errors, success, strict=True):
        ok = e is not None
        rows[r.index] = {"index": r.index, "point": dict(r.point), "seed": r.seed,
                         "status": "ok" if ok else "failed", "reason": "" if ok else "E: x",
                         "metrics": {"final_error": e, "assembly.success": s,
                                     "robots": 6} if ok else {},
                         "wall_seconds": 0.1}
    return rows


def test_aggregates_per_point_over_ok_rows():
    sweep, _ = build_sweep("thesis/obstacles", ["noise.alpha1=0,0.1"], "4")
    first, second = aggregate(sweep, _fake_rows(sweep))
    assert first["point"] == {"noise.alpha1": 0.0}
    assert (first["runs"], first["ok"], first["failed"]) == (4, 4, 0)
    fe = first["metrics"]["final_error"]
    assert (fe["median"], fe["q1"], fe["q3"], fe["min"], fe["max"]) == (2.5, 1.75, 3.25, 1, 4)
    rate = first["metrics"]["assembly.success"]
    assert (rate["successes"], rate["n"], rate["rate"]) == (3, 4, 0.75)
    assert rate["wilson_low"] == pytest.approx(0.3006, abs=1e-4)
    assert (second["ok"], second["failed"]) == (3, 1)
    assert second["metrics"]["final_error"]["median"] == 20.0
    assert second["metrics"]["assembly.success"]["successes"] == 1


def test_results_csv_columns_and_cells(tmp_path):
    sweep, _ = build_sweep("thesis/obstacles", ["noise.alpha1=0,0.1"], "4")
    write_results_csv(tmp_path, sweep, _fake_rows(sweep))
    with open(tmp_path / "results.csv", newline="") as fh:
        table = list(csv.reader(fh))
    assert table[0] == ["row", "noise.alpha1", "seed", "status", "final_error",
                        "assembly.success", "robots", "wall_seconds", "reason"]
    assert table[1] == ["0", "0.0", "0", "ok", "1.0", "true", "6", "0.1", ""]
    assert table[8] == ["7", "0.1", "3", "failed", "", "", "", "0.1", "E: x"]


def test_sweep_json_and_plot_of_a_real_sweep(tmp_path):
    sweep, _ = build_sweep("thesis/obstacles", ["noise.alpha1=0,logspace(-3,-1,3)",
                                                 "robots.delta=0.3,0.5"], "2",
                           ["robots.count=20", "steps=50"])
    run_sweep(sweep, tmp_path / "s", keep_runs=True)
    data = json.loads((tmp_path / "s" / "sweep.json").read_text())
    assert data["format"] == FORMAT == "assembly_sim.sweep/1"
    assert data["complete"] and data["runs"] == data["finished"] == 16
    assert data["definition"]["grid"][0]["values"] == [0.0, 0.001, 0.01, 0.1]
    assert data["definition"]["seeds"] == [0, 1]
    assert len(data["points"]) == 8
    pyplot_loaded = "matplotlib.pyplot" in sys.modules
    png = plot_sweep(tmp_path / "s", tmp_path / "plot.png")
    assert png.stat().st_size > 10_000
    assert ("matplotlib.pyplot" in sys.modules) == pyplot_loaded  # Figure API only


def test_plot_axis_scales():
    from assembly_sim.sweep.plot import _x_scale

    assert _x_scale([0.0, 0.0001, 0.01, 1.0], False) == ("symlog", {"linthresh": 0.0001})
    assert _x_scale([0.001, 0.01, 0.1], False) == ("log", {})
    assert _x_scale([1.0, 2.0, 3.0], True) == ("log", {})
    assert _x_scale([0.0, 0.1, 0.2, 0.3], False) == ("linear", {})
    assert _x_scale([-1.0, 1.0, 100.0], False) == ("linear", {})
