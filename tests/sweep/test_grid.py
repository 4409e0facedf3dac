"""--grid / --seeds specs: splitting, ranges, typing, and values that --set reads back."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from assembly_sim import ScenarioError
from assembly_sim.config.scenario import key_type
from assembly_sim.sweep import build_sweep
from assembly_sim.sweep.grid import (
    cell_text,
    parse_axis,
    parse_seeds,
    split_values,
    toml_text,
    typed_value,
)


def test_split_values_keeps_brackets_parentheses_and_quotes_whole():
    assert split_values("[-40,0,40,80],[-60,0,60,80]") == ["[-40,0,40,80]", "[-60,0,60,80]"]
    assert split_values('0, linspace(0, 1, 3), "a,b", [[1, 2], [3, 4]]') == [
        "0", "linspace(0, 1, 3)", '"a,b"', "[[1, 2], [3, 4]]"]


@pytest.mark.parametrize("text, problem", [
    ("[1,2", "missing a closing ']'"),
    ("1,2]", "unbalanced ']'"),
    ("(1,2]", "unbalanced ']'"),
    ('"a,b', "missing a closing '\"'"),
    ("1,,2", "empty value"),
])
def test_split_values_errors_are_one_line(text, problem):
    with pytest.raises(ScenarioError, match="^x: .*" + problem.replace("[", r"\[")
                       .replace("]", r"\]").replace("(", r"\(")) as err:
        split_values(text, "x")
    assert "\n" not in str(err.value)


def test_list_values_for_a_tuple_key():
    axis = parse_axis("physics.box=[-40,0,40,80],[-60,0,60,80]")
    assert axis.keys == ("physics.box",)
    assert axis.values == ((-40, 0, 40, 80), (-60, 0, 60, 80))


def test_ranges_are_exact_decimal_values_rounded_once():
    # numpy.linspace(0, 0.3, 7)[1] is 0.049999999999999996; --set ...=0.05 gives 0.05
    assert parse_axis("physics.impulse_noise=linspace(0, 0.3, 7)").values == (
        0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3)
    log = parse_axis("noise.alpha1=logspace(-4,0,5)")
    assert log.values == (0.0001, 0.001, 0.01, 0.1, 1.0) and log.log
    assert parse_axis("robots.delta=range(0,0.3,0.1)").values == (0.0, 0.1, 0.2)
    assert parse_axis("noise.alpha1=linspace(2,5,1)").values == (2.0,)
    mixed = parse_axis("noise.alpha1=0,logspace(-2,-1,2)")
    assert mixed.values == (0.0, 0.01, 0.1) and not mixed.log


def test_values_take_the_type_of_their_key():
    count = parse_axis("robots.count=linspace(10,100,4)")
    assert count.values == (10, 40, 70, 100)
    assert all(type(v) is int for v in count.values)
    steps = parse_axis("steps=range(100,400,100)")
    assert steps.values == (100, 200, 300) and all(type(v) is int for v in steps.values)
    alpha = parse_axis("noise.alpha1=0,1")  # integers written for a float key
    assert alpha.values == (0.0, 1.0) and all(type(v) is float for v in alpha.values)
    assert parse_axis("control.unidirectional=true,false").values == (True, False)
    assert parse_axis('start.text=ROBOTICS,"A,B"').values == ("ROBOTICS", "A,B")


def test_bare_words_for_a_key_that_takes_a_word_or_numbers():
    """calibration.initial is 'known', 'ones' or a list: bare words as in ``run --set``."""
    axis = parse_axis("calibration.initial=known,ones,[1.0, 1.25]")
    assert axis.values == ("known", "ones", (1.0, 1.25))
    hint = key_type("calibration.initial", "t")
    assert typed_value("calibration.initial", hint, "ones", "t") == "ones"
    with pytest.raises(ScenarioError, match="--grid calibration.initial=sometimes: .*wrong type"):
        build_sweep("thesis/obstacles", ["calibration.initial=known,sometimes"], "1", [])


def test_tied_keys_share_one_axis():
    axis = parse_axis("noise.alpha1,noise.alpha2,noise.alpha3,noise.alpha4=0,0.1")
    assert axis.keys == ("noise.alpha1", "noise.alpha2", "noise.alpha3", "noise.alpha4")
    assert axis.values == (0.0, 0.1)
    assert axis.label == "noise.alpha1,noise.alpha2,noise.alpha3,noise.alpha4"


@pytest.mark.parametrize("spec, problem", [
    ("robots.count=linspace(1,2,3)", "gives 1.5; robots.count expects an integer"),
    ("robots.count=1.5", None),  # typed by TOML; the scenario check rejects it (spec tests)
    ("noise.alpha1=abc", "'abc' is not a number"),
    ("noise.alpa1=1", "unknown key 'noise.alpa1'; did you mean 'noise.alpha1'"),
    ("noise.alpha1=range(0,1,0)", "step must not be 0"),
    ("noise.alpha1=range(1,0,1)", "gives no values"),
    ("noise.alpha1=linspace(0,1)", "takes 3 numbers, got 2"),
    ("noise.alpha1=linspace(0,1,2.5)", "count must be a whole number"),
    ("noise.alpha1=linspace(0,1+1,3)", "'1\\+1' is not a plain number"),
    ("noise.alpha1=__import__('os')", "is not a number"),
    ("noise.alpha1=1,1.0", "a value is repeated"),
    ("control.unidirectional=range(0,2,1)", "expects true or false, not a range"),
    ("noise.alpha1", "expected KEY=VALUE"),
    ("seed=1", None),
    ("noise.alpha1,noise.alpha1=1", "a key is repeated"),
])
def test_bad_specs_are_one_line_scenario_errors(spec, problem):
    if problem is None:
        parse_axis(spec)  # accepted here; later checks decide
        return
    with pytest.raises(ScenarioError, match=problem) as err:
        parse_axis(spec)
    assert "\n" not in str(err.value) and str(err.value).startswith("--grid")


def test_seeds():
    assert parse_seeds("3") == (0, 1, 2)
    assert parse_seeds(2) == (0, 1)
    assert parse_seeds("5-7") == (5, 6, 7)
    assert parse_seeds("4-4") == (4,)
    for bad in ("0", "7-5", "a", "-3", "1-"):
        with pytest.raises(ScenarioError, match="--seeds"):
            parse_seeds(bad)


@settings(max_examples=200, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=True))
def test_a_float_written_for_a_row_reads_back_bit_for_bit(x):
    back = typed_value("noise.alpha1", float, cell_text(x), "t")
    assert math.copysign(1, back) == math.copysign(1, x) and back == x


@settings(max_examples=100, deadline=None)
@given(st.text(alphabet=st.characters(blacklist_categories=("Cs",)), min_size=1))
def test_a_string_written_for_a_row_reads_back(s):
    if "\n" in s or "\r" in s:
        return
    assert typed_value("start.text", str, cell_text(s), "t") == s
    assert typed_value("start.text", str, toml_text(s), "t") == s


def test_cell_text_leaves_plain_words_bare_and_quotes_the_rest():
    assert cell_text("ROBOTICS") == "ROBOTICS"
    assert cell_text("true") == '"true"'  # bare, --set would read a boolean
    assert cell_text((1.5, -2.0)) == "[1.5, -2.0]"
    assert cell_text(True) == "true"
