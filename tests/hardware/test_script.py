"""Manual-mode scripts: one command per line, units, comments, one-line errors."""

import io
import math

import pytest

from assembly_sim import ScenarioError, Translate, Turn
from assembly_sim.hardware.packets import FOOT_M, encode
from assembly_sim.hardware.script import ScriptError, parse_line, parse_script

SCRIPT = """\
# a square with 1 ft sides
drive 1ft
turn 90deg   # left
drive 0.3048

turn -1.5708
  DRIVE -300mm
turn 0.5 rad
drive 0.25 m
"""


def test_parses_every_form():
    commands = parse_script(SCRIPT)
    assert commands == [
        Translate(pytest.approx(FOOT_M)), Turn(pytest.approx(math.pi / 2)),
        Translate(0.3048), Turn(-1.5708), Translate(pytest.approx(-0.3)), Turn(0.5),
        Translate(0.25),
    ]


def test_bare_distances_are_scenario_units():
    in_feet = parse_script("drive 1\ndrive 0.3048m\n", unit_m=FOOT_M)
    assert [c.distance for c in in_feet] == pytest.approx([1.0, 1.0])
    assert encode(in_feet[0], FOOT_M) == encode(Translate(FOOT_M))


def test_reads_a_file_like_object():
    assert parse_script(io.StringIO("turn 1\n\n# x\ndrive 0.1\n")) == [Turn(1.0),
                                                                     Translate(0.1)]


def test_blank_and_comment_lines_are_not_commands():
    assert parse_line("   ") is None and parse_line("# turn 1") is None
    assert parse_script("") == []


@pytest.mark.parametrize("line, message", [
    ("trun 90deg", "unknown command 'trun'"),
    ("turn", "turn needs a value"),
    ("drive", "drive needs a value"),
    ("drive fast", "'fast' is not a number"),
    ("turn 90grad", "unknown unit 'grad'"),
    ("drive 1yd", "unknown unit 'yd'"),
    ("turn nan", "'nan' is not a number"),
    ("drive 1e400", "not a finite number"),
    ("turn 90", "more than one packet turns"),  # 90 rad: 'deg' forgotten
    ("turn 180deg", "split it over two lines"),
    ("drive 3ft", "more than one packet drives"),
])
def test_errors_name_the_line_and_its_text(line, message):
    text = f"drive 0.1\n# fine\n{line}  # here\n"
    with pytest.raises(ScriptError) as info:
        parse_script(text, source="moves.txt")
    msg = str(info.value)
    assert msg.startswith(f"moves.txt line 3: {(line + '  # here')!r}: ")
    assert message in msg and "\n" not in msg
    assert isinstance(info.value, ScenarioError)  # exit code 2 on the command line


def test_the_largest_packet_is_allowed():
    assert parse_line("drive 2.52ft") == Translate(pytest.approx(2.52 * FOOT_M))
    assert parse_line("turn -2.52") == Turn(-2.52)
