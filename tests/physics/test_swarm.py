"""Physics at scale: the bundled swarm_clearing scenario (1000 robots, 120 diamonds).

Its final poses are chaotic (a last-bit change of one input moves single diamonds by
~100 units, tools/golden_spread.py), so it is checked by what the sweep does to the
parts as a whole, not by a golden file.
"""

from __future__ import annotations

import numpy as np
import pytest

from assembly_sim import load, run
from assembly_sim.physics.engine import build_physics


def test_the_bundled_swarm_builds_a_thousand_robots_and_120_parts() -> None:
    scenario = load("swarm_clearing")
    assert scenario.robots.count == 1000 and len(scenario.physics.parts) == 120
    plant = build_physics(scenario, np.random.default_rng(0)).plant
    x, y, _ = plant.poses()
    assert x.shape == (1000,) and plant.part_poses().shape == (120, 3)
    x_min, y_min, x_max, y_max = scenario.physics.box
    assert x_min < x.min() and x.max() < 100.0 < plant.part_poses()[:, 0].min()


def test_a_small_swarm_pushes_the_parts_right() -> None:
    """100 robots, 15 control steps: the swarm advances and shoves diamonds ahead of it."""
    scenario = load("swarm_clearing", {"robots.count": 100, "steps": 15})
    summary = run(scenario).summary
    start = np.array(scenario.physics.parts)
    parts, robots = np.array(summary["parts_final"]), np.array(summary["robots_final"])
    assert robots[:, 0].mean() > 150.0  # from x = 40
    moved = parts[:, 0] - start[:, 0]
    assert moved.max() > 5.0 and moved.min() > -1.0  # pushed right, never back
    assert "assembly" not in summary  # the hexagon score is for three parts


@pytest.mark.slow
def test_the_bundled_swarm_clears_parts_to_the_right_wall() -> None:
    summary = run(load("swarm_clearing")).summary
    parts, robots = np.array(summary["parts_final"]), np.array(summary["robots_final"])
    assert (parts[:, 0] > 340.0).sum() >= 40  # 54 of 120 on this machine
    assert np.median(parts[:, 0]) > 310.0  # from 240
    assert robots[:, 0].mean() > 340.0
