"""Wording of scenario errors: TOML's booleans, NaN named, goal-only start shapes."""

from __future__ import annotations

import pytest

from assembly_sim import ScenarioError, load

BASE = "thesis/robotics_to_illinois"


def _message(*sets: str) -> str:
    with pytest.raises(ScenarioError) as err:
        load(BASE, list(sets))
    return str(err.value)


def test_a_boolean_is_shown_as_toml_writes_it():
    message = _message("robots.count=true")
    assert "robots.count = true has the wrong type; expected an integer" in message
    assert "True" not in message
    assert "start.center = [true, 1]" in _message("start.center=[true, 1]")


@pytest.mark.parametrize("assignment", ["noise.alpha1=nan", "start.center=[nan, 1]"])
def test_nan_is_named_not_called_a_wrong_type(assignment):
    message = _message(assignment)
    assert "NaN is not a number a scenario can use" in message
    assert "wrong type" not in message


@pytest.mark.parametrize("shape", ["trajectory", "mean"])
def test_a_goal_only_start_shape_says_so(shape):
    message = _message(f"start.shape={shape}")
    assert f'start.shape = "{shape}" is only allowed for goal (a goal-only shape)' in message
    assert "points" not in message.split("the start is")[0]
