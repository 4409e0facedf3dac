"""Values at the edges of the schema run or are refused, never crash (``tools/soak.py
--extremes``).

A word or box formation 1e-300 wide is valid (``width > 0``), but its segment lengths
squared underflow to 0, and ``_sample_polylines`` indexed an empty array: exit 70.
"""

from __future__ import annotations

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim.goals.formations import box, word


@pytest.mark.parametrize("size", [1e-300, 5e-324, 1e-160])
def test_tiny_formations_have_their_points(size: float) -> None:
    for points in (word("AB", 7, (1.0, 2.0), size), box(7, (1.0, 2.0), size, size)):
        assert points.shape == (7, 2)
        assert np.isfinite(points).all()
        assert np.allclose(points, [1.0, 2.0])


def test_tiny_formation_keeps_its_shape() -> None:
    # the same points as a formation of width 1, scaled (up to rounding)
    tiny, unit = word("AB", 50, (0.0, 0.0), 1e-300), word("AB", 50, (0.0, 0.0), 1.0)
    assert np.allclose(tiny / 1e-300, unit, rtol=1e-9, atol=1e-12)


def test_run_with_a_tiny_word_goal() -> None:
    scenario = a.load("thesis/robotics_to_illinois", {
        "goal.width": 1e-300, "steps": 5, "robots.count": 23})
    result = a.run(scenario)
    assert np.isfinite(result.summary["final_error"])


@pytest.mark.parametrize("overrides", [
    {"physics.robot_radius": 5e-324},   # mass 0: ZeroDivisionError in the timing check
    {"physics.part_density": 5e-324},   # part mass 0: NaN poses at physics step 18
    # friction / mass x dt underflows to 0 once wait_factor lets the wait check pass:
    # ZeroDivisionError in physics.plant._solved_floats (soak --extremes --seed 3)
    {"physics.friction": 5e-324, "physics.wait_factor": 1e-300},
])
def test_underflowing_physics_is_refused_at_load(overrides: dict[str, float]) -> None:
    with pytest.raises(a.ScenarioError, match="mass|friction"):
        a.load("assembly_hexagon", {"steps": 3, **overrides})


def test_golden_of_another_size_names_the_file(tmp_path) -> None:
    """A golden with the wrong number of robots: the one-line error names the file
    (it said only "golden has 0 robots but the run has 2"), found by the CLI fuzz."""
    import json
    from pathlib import Path

    from assembly_sim.golden import check

    cases = Path(__file__).resolve().parent / "cases"
    golden = json.loads((cases / "phys_golden.json").read_text("utf-8"))
    golden["runs"][0]["robots"] = []
    path = tmp_path / "g.json"
    path.write_text(json.dumps(golden), "utf-8")
    with pytest.raises(a.ScenarioError, match=r"g\.json: .*0 robots"):
        check(a.load(cases / "phys.toml"), str(path), ())
