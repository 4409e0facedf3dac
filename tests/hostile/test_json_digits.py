"""A JSON file with an integer longer than Python converts is named as bad input in plain
words, not with int()'s advice to a programmer to raise sys.set_int_max_str_digits."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from assembly_sim.core.errors import ScenarioError
from assembly_sim.storage import read_json_file


def test_an_integer_beyond_the_digit_limit_is_one_plain_line(tmp_path: Path) -> None:
    path = tmp_path / "summary.json"
    path.write_text('{"steps": ' + "9" * (sys.get_int_max_str_digits() + 1) + "}")
    with pytest.raises(ScenarioError) as err:
        read_json_file(path)
    message = str(err.value)
    assert message == f"{path}: not valid JSON: an integer has more than 4300 digits"


def test_integers_within_the_limit_read_as_before(tmp_path: Path) -> None:
    path = tmp_path / "x.json"
    path.write_text('{"a": -' + "9" * 4300 + ', "b": 3}')
    data = read_json_file(path)
    assert data["b"] == 3 and data["a"] == -int("9" * 4300)
