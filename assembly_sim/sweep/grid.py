"""``--grid`` and ``--seeds`` specs: text in, typed scenario values out, nothing evaluated.

A grid axis is ``KEY=SPEC`` (or ``KEY1,KEY2=SPEC``: several keys that take the same
value together, e.g. all four noise alphas of Fig. 3.6). ``SPEC`` is split at commas
outside brackets, parentheses and quotes; each piece is one value in the ``--set``
syntax of that key (TOML, or a bare word for a string key), or a range:

- ``linspace(a, b, n)``: ``n`` evenly spaced numbers from ``a`` to ``b``, both included;
- ``logspace(a, b, n)``: ``10 ** linspace(a, b, n)`` (numpy's convention: exponents);
- ``range(a, b, step)``: ``a, a + step, ...`` up to but excluding ``b`` (Python's range).

Range arguments must be plain numbers. Ranges are computed exactly in decimal and each
value rounded once to the nearest float, so ``linspace(0, 0.3, 7)`` gives 0.05, the
value ``--set KEY=0.05`` gives. A range for an integer key must give whole numbers.
Every problem is a one-line :class:`~assembly_sim.ScenarioError`.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
import types
import typing
from dataclasses import dataclass
from decimal import Decimal, localcontext
from typing import Any, get_args, get_origin

from .. import ScenarioError
from ..config.limits import MAX_SEED, MAX_SWEEP_RUNS
from ..config.scenario import key_type, parse_value, takes_words, toml_loads
from ..config.schema import describe
from ..config.tomlwrite import toml_text

__all__ = [
    "Axis", "cell_text", "parse_assignment", "parse_axis", "parse_seeds", "split_values",
    "toml_text", "typed_value",
]

_OPEN = {"[": "]", "{": "}", "(": ")"}
_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_RANGE = re.compile(r"(linspace|logspace|range)\s*\((.*)\)", re.DOTALL)


@dataclass(frozen=True)
class Axis:
    """One grid dimension: ``keys`` all take ``values[i]`` together.

    ``spec`` is the text it came from (or None for a literal list from a sweep file);
    ``log`` says the values were written as one ``logspace``, so plots use a log axis.
    """

    keys: tuple[str, ...]
    values: tuple[Any, ...]
    spec: str | None = None
    log: bool = False

    @property
    def label(self) -> str:
        """The keys as written on the command line: ``noise.alpha1,noise.alpha2``."""
        return ",".join(self.keys)

    def as_dict(self) -> dict[str, Any]:
        return {"keys": list(self.keys), "values": [_jsonable(v) for v in self.values],
                "spec": self.spec, "log": self.log}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Axis:
        return cls(tuple(d["keys"]), tuple(_frozen(v) for v in d["values"]), d.get("spec"),
                   bool(d.get("log")))


def _jsonable(value: Any) -> Any:
    """Tuples as lists and non-finite numbers as their TOML text (``"inf"``): strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, tuple | list):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    return value


def _frozen(value: Any) -> Any:
    """Lists as tuples, so values compare and hash the same after a JSON round trip."""
    if isinstance(value, list):
        return tuple(_frozen(v) for v in value)
    return value


def split_values(text: str, where: str | None = None) -> list[str]:
    """Split ``text`` at commas outside ``[]``, ``{}``, ``()`` and quotes.

    >>> split_values("[-40,0,40,80],[-60,0,60,80]")
    ['[-40,0,40,80]', '[-60,0,60,80]']
    >>> split_values('linspace(0, 1, 3), "a,b"')
    ['linspace(0, 1, 3)', '"a,b"']
    """
    where = where or repr(text)
    pieces: list[str] = []
    stack: list[str] = []
    quote = ""
    start = 0
    escaped = False
    for i, ch in enumerate(text):
        if quote:
            if escaped:
                escaped = False
            elif ch == "\\" and quote == '"':
                escaped = True
            elif ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch in _OPEN:
            stack.append(_OPEN[ch])
        elif ch in ")]}":
            if not stack or stack.pop() != ch:
                raise ScenarioError(f"{where}: unbalanced {ch!r} at character {i + 1}")
        elif ch == "," and not stack:
            pieces.append(text[start:i].strip())
            start = i + 1
    if quote or stack:
        missing = quote or stack[-1]
        raise ScenarioError(f"{where}: missing a closing {missing!r}")
    pieces.append(text[start:].strip())
    if any(not p for p in pieces):
        raise ScenarioError(f"{where}: an empty value between commas")
    return pieces


def _options(hint: Any) -> tuple[Any, ...]:
    """The types a hint allows: ``float | None`` -> (float,); ``int`` -> (int,)."""
    if get_origin(hint) in (types.UnionType, typing.Union):
        return tuple(a for a in get_args(hint) if a is not type(None))
    return (hint,)


def _is_float(hint: Any) -> bool:
    return _options(hint) == (float,)


def _is_int(hint: Any) -> bool:
    return _options(hint) == (int,)


def typed_value(key: str, hint: Any, text: str, where: str) -> Any:
    """One value in ``--set`` syntax (:func:`config.scenario.parse_value`, the one parser),
    with lists as tuples so that values compare and hash."""
    return _frozen(parse_value(text, hint, where))


def _number(text: str, where: str) -> Decimal:
    text = text.strip()
    if not _NUMBER.fullmatch(text):
        raise ScenarioError(f"{where}: {text!r} is not a plain number")
    return Decimal(text)


def _expand_range(kind: str, args_text: str, where: str) -> list[int | float]:
    """A range's values, computed exactly in decimal on the numbers as written.

    Each value is then the float nearest the exact one, so ``linspace(0, 0.3, 7)`` gives
    0.05 (what ``--set ...=0.05`` gives), not numpy's 0.049999999999999996.
    """
    args = [_number(a, where) for a in split_values(args_text, where)] if args_text.strip() \
        else []
    if len(args) != 3:
        raise ScenarioError(f"{where}: {kind} takes 3 numbers, got {len(args)}")
    a, b, third = args
    with localcontext() as ctx:
        ctx.prec = 40
        if kind == "range":
            if third == 0:
                raise ScenarioError(f"{where}: range step must not be 0")
            count = max(0, math.ceil((b - a) / third))
            _check_count(count, where)
            exact = [a + i * third for i in range(count)]
        else:
            if third != third.to_integral_value() or third < 1:
                raise ScenarioError(f"{where}: {kind}'s count must be a whole number >= 1")
            n = int(third)
            _check_count(n, where)
            exact = [a + (b - a) * i / (n - 1) for i in range(n - 1)] + [b] if n > 1 else [a]
            if kind == "logspace":
                if max(abs(e) for e in exact) > 300:
                    raise ScenarioError(f"{where}: exponents beyond +-300 overflow a float")
                exact = [Decimal(10) ** e for e in exact]
    if not exact:
        raise ScenarioError(f"{where}: gives no values")
    whole = kind == "range" and all(x == x.to_integral_value() and "." not in str(x)
                                    and "E" not in str(x).upper() for x in args)
    return [int(x) if whole else float(x) for x in exact]


def _check_count(count: int, where: str) -> None:
    """Refuse a range of more values than a sweep may have runs, before building it."""
    if count > MAX_SWEEP_RUNS:
        shown = f"{count}" if count < 10**30 else "far more"  # str() of a huge int raises
        raise ScenarioError(f"{where}: gives {shown} values, more than the limit of "
                            f"{MAX_SWEEP_RUNS} runs of one sweep")


def _typed_number(key: str, hint: Any, value: int | float, where: str) -> Any:
    """A range's number as the key's type: whole floats to int for an int key."""
    if _is_int(hint):
        if float(value).is_integer():
            return int(value)
        raise ScenarioError(f"{where}: gives {value!r}; {key} expects {describe(hint)}")
    if _is_float(hint):
        return float(value)
    if hint is bool or takes_words(hint):
        raise ScenarioError(f"{where}: {key} expects {describe(hint)}, not a range of numbers")
    return value


def parse_assignment(text: str, flag: str) -> tuple[tuple[str, ...], str]:
    """``KEY[,KEY...]=SPEC`` -> (keys, spec), keys checked against the schema."""
    lhs, sep, spec = text.partition("=")
    keys = tuple(k.strip() for k in lhs.split(","))
    if not sep or not all(keys) or not spec.strip():
        raise ScenarioError(f"{flag} {text!r}: expected KEY=VALUE, e.g. "
                            f"{'noise.alpha1=0,0.01,0.1' if flag == '--grid' else 'steps=500'}")
    if len(set(keys)) != len(keys):
        raise ScenarioError(f"{flag} {text!r}: a key is repeated")
    for key in keys:
        key_type(key, flag)
    return keys, spec.strip()


def parse_axis(text: str) -> Axis:
    """One ``--grid KEY[,KEY...]=SPEC`` as an :class:`Axis` of typed values."""
    keys, spec = parse_assignment(text, "--grid")
    return axis_from_spec(keys, spec)


def axis_from_spec(keys: tuple[str, ...], spec: str) -> Axis:
    """The axis for ``keys`` from a spec string (the text after ``=``)."""
    hints = [key_type(k, "--grid") for k in keys]
    label = ",".join(keys)
    values: list[Any] = []
    pieces = split_values(spec, f"--grid {label}={spec}")
    for piece in pieces:
        where = f"--grid {label}={piece}"
        match = _RANGE.fullmatch(piece)
        if match:
            numbers = _expand_range(match.group(1), match.group(2), where)
            per_key = [[_typed_number(k, h, v, where) for v in numbers]
                       for k, h in zip(keys, hints, strict=True)]
            values.extend(_common(per_key, where))
        else:
            per_key = [[typed_value(k, h, piece, where)] for k, h in zip(keys, hints, strict=True)]
            values.extend(_common(per_key, where))
    if len(set(map(_hashable, values))) != len(values):
        raise ScenarioError(f"--grid {label}={spec}: a value is repeated")
    log = len(pieces) == 1 and pieces[0].startswith("logspace")
    return Axis(keys, tuple(values), spec, log)


def axis_from_list(keys: tuple[str, ...], items: list[Any], where: str) -> Axis:
    """An axis from a sweep file's TOML array: values already typed by TOML."""
    hints = [key_type(k, where) for k in keys]
    values = []
    for item in items:
        value = _frozen(item)
        for h in hints:
            if _is_float(h) and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
        values.append(value)
    if not values:
        raise ScenarioError(f"{where}: the list of values is empty")
    if len(set(map(_hashable, values))) != len(values):
        raise ScenarioError(f"{where}: a value is repeated")
    return Axis(keys, tuple(values), None, False)


def _common(per_key: list[list[Any]], where: str) -> list[Any]:
    """Tied keys must read the text as the same value (e.g. all floats)."""
    first = per_key[0]
    for other in per_key[1:]:
        if other != first or [type(v) for v in other] != [type(v) for v in first]:
            raise ScenarioError(f"{where}: the keys read this value differently; give them "
                                "separate --grid options")
    return first


def _hashable(value: Any) -> Any:
    return json.dumps(_jsonable(value), sort_keys=True)


def parse_seeds(text: str | int) -> tuple[int, ...]:
    """``N`` -> 0 .. N-1; ``A-B`` -> A .. B (both included).

    >>> parse_seeds("3"), parse_seeds("5-7")
    ((0, 1, 2), (5, 6, 7))
    """
    raw = str(text).strip()
    match = re.fullmatch(r"(\d+)(?:\s*-\s*(\d+))?", raw)
    if not match:
        raise ScenarioError(f"--seeds {raw!r}: expected N (seeds 0..N-1) or A-B (A..B)")
    if any(len(g) > len(str(MAX_SEED)) for g in match.groups() if g is not None):
        # before int(), which refuses more than 4300 digits with a ValueError
        raise ScenarioError(f"--seeds {raw[:30]}...: a seed is larger than {MAX_SEED}")
    if match.group(2) is None:
        a, b = 0, int(match.group(1)) - 1
        if b < a:
            raise ScenarioError(f"--seeds {raw}: expected at least 1 seed")
    else:
        a, b = int(match.group(1)), int(match.group(2))
        if b < a:
            raise ScenarioError(f"--seeds {raw}: the range is empty (B < A)")
    if b > MAX_SEED:
        raise ScenarioError(f"--seeds {raw}: a seed is larger than {MAX_SEED}")
    if b - a + 1 > MAX_SWEEP_RUNS:  # checked before the tuple is built
        raise ScenarioError(f"--seeds {raw}: {b - a + 1} seeds, more than the limit of "
                            f"{MAX_SWEEP_RUNS} runs of one sweep")
    return tuple(range(a, b + 1))


def cell_text(value: Any) -> str:
    """``value`` for a results.csv cell: the ``--set`` text, bare words left bare."""
    if isinstance(value, str) and value and value == value.strip() and "\n" not in value:
        try:
            toml_loads(f"v = {value}")
        except (tomllib.TOMLDecodeError, RecursionError):
            return value  # --set reads it back as this string
    return toml_text(value)
