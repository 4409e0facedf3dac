"""Plant-agnostic extensions on the physics plant: online calibration learns the impulse scale."""

from __future__ import annotations

import numpy as np

from assembly_sim import load, run

from ..conftest import SCENARIOS


def test_online_calibration_learns_each_robots_slide_in_the_physics_world():
    """A robot given eps_i J slides c eps_i^2 d, so that is what calibration should learn."""
    s = run(load(SCENARIOS / "assembly_hexagon.toml", (
        "steps=400", "control.saturation=20", "calibration.enabled=true",
        "calibration.initial=ones", "calibration.max_distance=20"))).summary
    learned = np.array(s["calibration"]["final_estimate"])
    slide = 0.8 * np.array(s["epsilon"]) ** 2
    assert np.all(np.diff(learned) > 0)  # the order of the robots' strengths is found
    assert np.abs(learned - slide).mean() < 0.5 * np.abs(1.0 - slide).mean()
