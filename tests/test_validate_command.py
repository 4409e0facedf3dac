"""``assembly-sim validate``: checks without running, prints memory and step estimates."""

from __future__ import annotations

import json
import time

import pytest

import assembly_sim as a
from assembly_sim.core.errors import ScenarioError
from assembly_sim.runtime.validate import validate


def test_the_hexagon_validates_with_its_physics_steps(cli):
    proc = cli("validate", "assembly_hexagon")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "assembly_hexagon: valid" in out
    assert "control steps: 2600" in out
    assert "physics steps (at most):" in out and "estimated memory:" in out
    assert "limit 8.0 GiB" in out


def test_json_output_and_overrides(cli):
    proc = cli("validate", "thesis/robotics_to_illinois", "--json", "--steps", "500",
               "--set", "robots.count=60", "--seed", "3")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert report["control_steps"] == 500 and report["robots"] == 60
    assert report["robot_steps"] == 500 * 60
    assert report["memory_bytes"] == sum(report["memory_items"].values())
    assert report["memory_bytes"] < report["memory_limit_bytes"]


def test_a_rejected_scenario_is_exit_2_with_one_line(cli):
    proc = cli("validate", "assembly_hexagon", "--set", "physics.dt=1e6")
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "tunnelling" in proc.stderr


def test_memory_beyond_the_limit_is_exit_2_with_the_amount(cli):
    proc = cli("validate", "thesis/least_squares", "--set", "robots.count=1000000",
               "--set", "start.shape=circle", "--set", "goal.shape=circle")
    assert proc.returncode == 2
    assert "GiB of memory" in proc.stderr and "control.horizon" in proc.stderr


def test_steps_on_the_continuous_engine_is_an_error(cli):
    assert cli("validate", "thesis/point_to_point", "--steps", "5").returncode == 2
    proc = cli("validate", "thesis/point_to_point")
    assert proc.returncode == 0 and "solver samples" in proc.stdout


def test_validate_checks_the_robot_starts_that_loading_cannot():
    points = [[-30.0, 35.0]] + [[-4.0 + 2 * i, 3.0] for i in range(5)]
    s = a.load("assembly_hexagon", [f"start.points={points}"])
    with pytest.raises(ScenarioError, match="robot 0 .* overlaps physics.parts"):
        validate(s)


def test_validate_does_not_run_a_long_scenario():
    s = a.load("thesis/robotics_to_illinois", ["steps=10000000", "robots.count=1000"])
    began = time.perf_counter()
    budget = validate(s)
    assert time.perf_counter() - began < 2.0
    assert budget.control_steps == 10_000_000 and budget.robot_steps == 10**10


def test_every_bundled_scenario_validates():
    from assembly_sim.config.bundled import bundled_names

    for name, _ in bundled_names():
        validate(a.load(name))


def test_json_keys_are_all_snake_case(cli):
    proc = cli("validate", "assembly_hexagon", "--json")
    report = json.loads(proc.stdout)
    assert all(key.isidentifier() and key == key.lower() for key in report), list(report)
    assert report["physics_steps_per_command_at_most"] > 0
