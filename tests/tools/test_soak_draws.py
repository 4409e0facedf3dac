"""tools/soak.py drops a drawn key the scenario would refuse as having no effect, so the
rest of a random draw still runs (instead of most draws ending as 'rejected')."""

from __future__ import annotations

from ._tool import load_tool

soak = load_tool("soak")


def test_keys_without_effect_are_dropped_and_the_rest_kept() -> None:
    draw = {"physics.friction": 3.0, "continuous.t_end": 5.0, "steps": 5,
            "robots.count": 7}
    assert soak._applicable("thesis/robotics_to_illinois", draw) == {"steps": 5,
                                                                      "robots.count": 7}


def test_an_invalid_value_is_left_for_the_case_to_reject() -> None:
    draw = {"robots.count": -1, "steps": 5}
    assert soak._applicable("thesis/robotics_to_illinois", draw) == draw
    outcome, detail, _ = soak.run_case(("thesis/robotics_to_illinois", draw))
    assert outcome == "rejected" and "robots.count" in detail
