"""Scenario files: public key names, validation messages, --set overrides."""

from __future__ import annotations

import argparse
import math

import pytest

from assembly_sim.config.bundled import bundled_names
from assembly_sim.config.scenario import (
    ScenarioError,
    add_scenario_arguments,
    load,
    load_command_line,
    loads,
)

from ..conftest import SCENARIOS

BASE = 'name = "t"\n'


def error_of(text: str, overrides: tuple[str, ...] = ()) -> str:
    with pytest.raises(ScenarioError) as info:
        loads(text, "s.toml", overrides)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("s.toml")
    return message


@pytest.mark.parametrize("name", [name for name, _ in bundled_names()])
def test_every_bundled_scenario_loads(name):
    assert load(name).name == load(SCENARIOS / f"{name}.toml").name


def test_public_keys_of_the_thesis_scenario():
    s = load(SCENARIOS / "thesis" / "robotics_to_illinois.toml")
    assert (s.engine, s.robots.count, s.robots.delta, s.steps) == ("discrete", 120, 0.5, 10000)
    assert s.control.inverse_epsilon and not s.control.unidirectional
    assert s.control.saturation == 20.0 and math.isclose(s.control.turn, math.pi / 2)
    assert (s.noise.alpha1, s.noise.alpha2, s.noise.alpha3, s.noise.alpha4) == (0, 0, 0, 0)
    assert load(SCENARIOS / "thesis" / "identical_robots.toml").robots.delta == 0.0


def test_unknown_key_suggests_the_close_one():
    message = error_of(BASE + "[robots]\ncont = 3\n")
    assert "unknown key 'robots.cont'" in message and "did you mean 'robots.count'" in message


def test_unknown_top_level_key():
    assert "did you mean 'steps'" in error_of(BASE + "stepz = 3\n")


def test_wrong_type_names_key_value_and_expectation():
    message = error_of(BASE + '[robots]\ncount = "many"\n')
    assert "robots.count = 'many'" in message and "expected an integer" in message


def test_bool_is_not_a_number():
    assert "expected a number" in error_of(BASE + "[noise]\nalpha1 = true\n")


def test_out_of_range_names_the_allowed_range():
    message = error_of(BASE + "[robots]\ndelta = 1.0\n")
    assert "robots.delta = 1.0 is out of range" in message and "< 1.0" in message


def test_bad_choice_lists_the_choices():
    message = error_of(BASE + 'engine = "quantum"\n')
    assert "engine = 'quantum'" in message and "'discrete'" in message


def test_bad_choice_says_not_allowed():
    message = error_of(BASE + '[start]\nshape = "star"\n')
    assert "start.shape = 'star' is not allowed; expected one of 'word'" in message


def test_a_sections_own_check_names_its_full_key():
    assert "start.text is empty" in error_of(BASE + '[start]\ntext = " "\n')


def test_missing_name():
    assert "missing key 'name'" in error_of("seed = 1\n")


def test_epsilon_list_must_match_count():
    message = error_of(BASE + "[robots]\ncount = 3\nepsilon = [1.0, 2.0]\n")
    assert "robots.epsilon has 2 values" in message


def test_invalid_toml_is_one_line():
    assert "not valid TOML" in error_of("name = \n")


def test_set_is_typed_by_the_key():
    s = loads(BASE, "s.toml",
              ("robots.count=7", "control.unidirectional=true", "noise.alpha1=1e-3"))
    assert (s.robots.count, s.control.unidirectional, s.noise.alpha1) == (7, True, 1e-3)
    s = loads(BASE, "s.toml", ("goal.text=HELLO", "robots.epsilon=[0.5, 1.5]", "robots.count=2"))
    assert s.goal.text == "HELLO" and s.robots.epsilon == (0.5, 1.5)


def test_set_errors_are_the_same_as_in_a_file():
    with pytest.raises(ScenarioError, match="--set robots.count=x: 'x' is not an integer"):
        loads(BASE, "s.toml", ("robots.count=x",))
    with pytest.raises(ScenarioError, match="robots.count = 1.5 has the wrong type"):
        loads(BASE, "s.toml", ("robots.count=1.5",))
    with pytest.raises(ScenarioError, match="did you mean 'noise.alpha1'"):
        loads(BASE, "s.toml", ("noise.alpah1=1",))
    with pytest.raises(ScenarioError, match="expected KEY=VALUE"):
        loads(BASE, "s.toml", ("robots.count",))


def test_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load(tmp_path / "nope.toml")


def test_scenarios_are_frozen():
    s = loads(BASE)
    with pytest.raises(AttributeError):
        s.seed = 3  # type: ignore[misc]


def test_load_command_line_applies_seed_and_steps_after_set_and_refuses_options():
    parser = argparse.ArgumentParser()
    add_scenario_arguments(parser)
    args = parser.parse_args(["thesis/obstacles", "--set", "seed=1", "--seed", "4",
                              "--set", "steps=5", "--set", "robots.count=7"])
    s = load_command_line(args.scenario, args.set, args.seed, args.steps)
    assert (s.seed, s.steps, s.robots.count) == (4, 5, 7)  # --seed wins over --set seed
    assert load_command_line("thesis/obstacles", None, steps=9).steps == 9
    with pytest.raises(ScenarioError, match="^--steps does not apply to the continuous engine"):
        load_command_line("thesis/point_to_point", steps=9, given=["--steps"])
