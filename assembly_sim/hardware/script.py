"""Manual-mode command scripts: one global command per line, for ``assembly-sim hw manual``.

The MATLAB's manual mode (Appendix A.2.1, ``S.manualMode == 1``) sends what joystick
buttons say: +-1 ft or +-1 rad. Here the commands come from a file (or stdin)::

    # square, 1 ft sides
    drive 1ft
    turn 90deg
    drive 0.3048      # scenario length units (metres at hardware.unit_m = 1)
    turn -1.5708      # radians; L (counter-clockwise) is positive

``turn ANGLE``: radians, or degrees with ``deg``; ``drive DISTANCE``: scenario length
units, or ``m`` / ``ft`` / ``mm``. ``#`` starts a comment; blank lines are skipped. A
value is checked against what one packet carries (2.52 ft, 2.52 rad): the robots would
otherwise silently stop at the limit. Every error is one line naming the line number and
its text; :class:`ScriptError` is a :class:`ScenarioError` (exit code 2).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable

from ..core.commands import Translate, Turn
from ..core.errors import ScenarioError
from .packets import FOOT_M, MAX_MAGNITUDE, SCALE

__all__ = ["ScriptError", "parse_line", "parse_script"]

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_VALUE = re.compile(rf"^({_NUMBER})\s*([A-Za-z]*)$")
#: length units a drive may be given in [m]
_LENGTHS = {"m": 1.0, "ft": FOOT_M, "mm": 1e-3}
_ANGLES = {"rad": 1.0, "deg": math.pi / 180}
_LARGEST = MAX_MAGNITUDE / SCALE  # ft or rad


class ScriptError(ScenarioError):
    """A script line that is not a command; the message names the line and its text."""


def _value(word: str, units: dict[str, float], default: float) -> float:
    """``word`` (a number and an optional unit) times the unit's scale (``default``: none)."""
    match = _VALUE.match(word)
    if match is None:
        raise ValueError(f"{word!r} is not a number")
    number, unit = match.groups()
    if unit and unit not in units:
        raise ValueError(f"unknown unit {unit!r}; expected one of "
                         + ", ".join(repr(u) for u in units))
    scale = units[unit] if unit else default
    value = float(number) * scale
    if not math.isfinite(value):
        raise ValueError(f"{word!r} is not a finite number")
    return value


def parse_line(text: str, line: int = 1, unit_m: float = 1.0,
               source: str = "script") -> Turn | Translate | None:
    """The command of one script line, or ``None`` for a blank or comment line.

    Parameters
    ----------
    text : the line, without or with its newline.
    line : its 1-based number (for the message).
    unit_m : metres per scenario length unit (a bare ``drive`` value is in these units).
    source : the script's name (for the message).
    """
    body = text.split("#", 1)[0].strip()
    if not body:
        return None
    where = f"{source} line {line}: {text.strip()!r}"
    words = body.split()
    verb = words[0].lower()
    arg = "".join(words[1:])  # "90 deg" and "90deg" alike
    if verb not in ("turn", "drive"):
        raise ScriptError(f"{where}: unknown command {words[0]!r}; expected 'turn ANGLE' "
                          "or 'drive DISTANCE'")
    if not arg:
        raise ScriptError(f"{where}: {verb} needs a value, e.g. "
                          + ("'turn 90deg'" if verb == "turn" else "'drive 0.3'"))
    try:
        if verb == "turn":
            angle = _value(arg, _ANGLES, 1.0)
            if abs(angle) > _LARGEST + 5e-3:
                raise ValueError(f"|{angle:.4g}| rad is more than one packet turns "
                                 f"({_LARGEST} rad = {math.degrees(_LARGEST):.1f} deg); "
                                 "split it over two lines")
            return Turn(angle)
        metres = _value(arg, _LENGTHS, unit_m)  # a bare number is in length units
        if abs(metres) > _LARGEST * FOOT_M + 5e-3 * FOOT_M:
            raise ValueError(f"|{metres:.4g}| m is more than one packet drives "
                             f"({_LARGEST} ft = {_LARGEST * FOOT_M:.4f} m); split it over "
                             "two lines")
        return Translate(metres / unit_m)
    except ValueError as err:
        raise ScriptError(f"{where}: {err}") from None


def parse_script(text: str | Iterable[str], unit_m: float = 1.0,
                 source: str = "script") -> list[Turn | Translate]:
    """Every command of a script, in order (see the module docstring for the syntax).

    ``text`` is the whole script or an iterable of lines (an open file, ``sys.stdin``).
    """
    lines = text.splitlines() if isinstance(text, str) else text
    out = []
    for number, line in enumerate(lines, start=1):
        command = parse_line(line, number, unit_m, source)
        if command is not None:
            out.append(command)
    return out
