"""The part-B thesis scenarios load, run deterministically and report their extra keys."""

from __future__ import annotations

import json

import pytest

from assembly_sim import load, run

from ..conftest import SCENARIOS

EXTRA_KEYS = {
    "obstacles": {"min_obstacle_clearance"},
    "three_trajectories": set(),
    "rmslab": set(),
    "gathering": set(),
    "dispersion": set(),
    "turning_radius": {"turning_radius", "vehicles_final"},
    "calibration": {"calibration"},
}


@pytest.mark.parametrize("name", sorted(EXTRA_KEYS))
def test_scenario_runs_deterministically_with_its_keys(name):
    scenario = load(SCENARIOS / "thesis" / f"{name}.toml", ("steps=30",))
    a, b = run(scenario).summary, run(scenario).summary
    for s in (a, b):
        s.pop("wall_seconds")
    assert a == b
    assert EXTRA_KEYS[name] <= set(a)
    json.dumps(a, allow_nan=False)


def test_cli_runs_a_part_b_scenario(cli, tmp_path):
    proc = cli("run", "thesis/obstacles", "--steps", "5", "--out", tmp_path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["min_obstacle_clearance"] > 0
