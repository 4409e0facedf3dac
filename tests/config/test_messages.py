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


@pytest.mark.parametrize(("value", "expected"), [("x", "'x' is not a number"),
                                                 ("1.2.3", "'1.2.3' is not a number")])
def test_set_grid_and_sweep_values_are_parsed_by_one_function(value, expected):
    from assembly_sim.sweep.grid import parse_axis
    from assembly_sim.sweep.spec import parse_sets

    messages = []
    for attempt in (lambda: load(BASE, [f"noise.alpha1={value}"]),
                    lambda: parse_axis(f"noise.alpha1={value}"),
                    lambda: parse_sets([f"noise.alpha1={value}"])):
        with pytest.raises(ScenarioError) as err:
            attempt()
        messages.append(str(err.value))
    assert all(m.endswith(f"noise.alpha1={value}: {expected}") for m in messages), messages
    assert load(BASE, ["noise.alpha1=1"]).noise.alpha1 == parse_sets(["noise.alpha1=1"])[0][1]


def test_a_table_s_own_check_is_set_off_from_the_table_s_name():
    """A cross-field check that speaks of the whole table follows its name after a colon;
    one that names a key of the table is joined to it with a dot."""
    with pytest.raises(ScenarioError) as err:
        load("assembly_hexagon_planned",
             ["goal.phases.0.segments=[{hold=true, move_by=[1, 2]}]"])
    assert "goal.phases[0].segments[0]: a goal segment is exactly one of" in str(err.value)
