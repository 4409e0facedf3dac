"""Validate nested TOML tables into frozen dataclasses, in one place.

A section is a frozen dataclass; its fields' type hints say what a key accepts, and
``field(metadata=...)`` adds limits: ``min`` / ``max`` (inclusive), ``gt`` / ``lt``
(exclusive), ``choices``. Every failure raises :class:`ScenarioError` with one line that
names the source, the dotted key, what was given and what is allowed; unknown keys get a
did-you-mean.

Every key also has the fixed limits of :mod:`config.limits`, metadata or not: a number's
magnitude (``MAX_ABS`` for floats, int64 for integers), a string's length (``chars``,
default ``MAX_TEXT``) and a list's length (``items``, default ``MAX_ITEMS``).
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import re
import types
import typing
from typing import Any, Literal, TypeGuard, get_args, get_origin, get_type_hints

from ..core.errors import ScenarioError
from .limits import MAX_ABS, MAX_ITEMS, MAX_SEED, MAX_TEXT

__all__ = [
    "ScenarioError", "bound", "check_fields", "describe", "dotted_keys", "parse", "value_type_of",
]



def bound(default: Any = dataclasses.MISSING, **limits: Any) -> Any:
    """A dataclass field with validation limits, e.g. ``bound(0.5, min=0, lt=1)``.

    Numbers must be finite unless ``inf=True`` allows +-inf (e.g. "no saturation").
    """
    if isinstance(default, (list, dict)):
        raise TypeError("use a tuple for sequence defaults")
    return dataclasses.field(default=default, metadata=limits)


def describe(hint: Any) -> str:
    """What a key of type ``hint`` accepts, in words (``an integer``)."""
    origin = get_origin(hint)
    if hint is bool:
        return "true or false"
    if hint is int:
        return "an integer"
    if hint is float:
        return "a number"
    if hint is str:
        return "a string"
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(hint))
    if origin in (types.UnionType, typing.Union):
        return " or ".join(describe(a) for a in get_args(hint) if a is not type(None))
    if origin is tuple:
        args = get_args(hint)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"a list of {_plural(args[0])}"
        return f"a list of {len(args)} {_plural(args[0])}"
    if dataclasses.is_dataclass(hint):
        return "a table"
    return str(hint)


def _plural(hint: Any) -> str:
    words = {float: "numbers", int: "integers", str: "strings", bool: "booleans"}
    if hint in words:
        return words[hint]
    if get_origin(hint) is tuple:
        return "lists"
    return "tables" if dataclasses.is_dataclass(hint) else describe(hint)


def _is_section(hint: Any) -> TypeGuard[type]:
    """Whether ``hint`` is a section class (a dataclass type, not an instance)."""
    return isinstance(hint, type) and dataclasses.is_dataclass(hint)


class _Fail(Exception):
    pass


def _coerce(value: Any, hint: Any, where: str, source: str) -> Any:
    origin = get_origin(hint)
    if origin in (types.UnionType, typing.Union):
        for arg in get_args(hint):
            if arg is type(None):
                continue
            try:
                return _coerce(value, arg, where, source)
            except _Fail:
                continue
        raise _Fail
    if hint is bool:
        if isinstance(value, bool):
            return value
        raise _Fail
    if hint is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise _Fail
    if hint is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if isinstance(value, int) and abs(value) > MAX_ABS:  # float() could overflow
                shown = repr(value) if value.bit_length() <= 128 else \
                    f"<{value.bit_length()}-bit integer>"
                raise ScenarioError(f"{source}: {where} = {shown} is out of range; allowed: "
                                    f"|x| <= {MAX_ABS:g}")
            if not math.isfinite(value) and not math.isinf(value):
                raise _Fail
            return float(value)
        raise _Fail
    if hint is str:
        if isinstance(value, str):
            return value
        raise _Fail
    if origin is Literal:
        if value in get_args(hint) and type(value) is type(get_args(hint)[0]):
            return value
        raise _Fail
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise _Fail
        args = get_args(hint)
        if len(args) == 2 and args[1] is Ellipsis:
            item_hints = [args[0]] * len(value)
        elif len(args) == len(value):
            item_hints = list(args)
        else:
            raise _Fail
        return tuple(
            _coerce(v, h, f"{where}[{i}]", source)
            for i, (v, h) in enumerate(zip(value, item_hints, strict=True))
        )
    if _is_section(hint):
        if not isinstance(value, dict):
            raise _Fail
        return parse(hint, value, source, where)
    raise TypeError(f"unsupported type hint {hint!r}")


def _check_size(value: Any, meta: typing.Mapping[str, Any], key: str, source: str) -> None:
    """A string's length and a list's length against ``chars`` / ``items`` (or the defaults)."""
    if isinstance(value, str) and len(value) > meta.get("chars", MAX_TEXT):
        raise ScenarioError(f"{source}: {key} has {len(value)} characters; at most "
                            f"{meta.get('chars', MAX_TEXT)} are allowed")
    if isinstance(value, tuple):
        if len(value) > meta.get("items", MAX_ITEMS):
            raise ScenarioError(f"{source}: {key} has {len(value)} entries; at most "
                                f"{meta.get('items', MAX_ITEMS)} are allowed")
        for item in value:
            if isinstance(item, (str, tuple)):
                _check_size(item, {}, key, source)


def _check_limits(value: Any, meta: typing.Mapping[str, Any], key: str, source: str,
                  top: bool = True) -> None:
    if top:
        _check_size(value, meta, key, source)
    items = value if isinstance(value, tuple) else (value,)
    for item in items:
        if isinstance(item, tuple):
            _check_limits(item, meta, key, source, top=False)
            continue
        if isinstance(item, float) and math.isinf(item) and not meta.get("inf"):
            raise ScenarioError(f"{source}: {key} = {item!r} is not allowed; expected a finite "
                                "number")
        # Fixed magnitudes, so that no input alone overflows a float or an int64.
        if isinstance(item, float) and math.isfinite(item) and abs(item) > MAX_ABS:
            raise ScenarioError(f"{source}: {key} = {item!r} is out of range; allowed: "
                                f"|x| <= {MAX_ABS:g}")
        if isinstance(item, int) and not isinstance(item, bool) and abs(item) > MAX_SEED:
            shown = repr(item) if item.bit_length() <= 128 else f"<{item.bit_length()}-bit integer>"
            raise ScenarioError(f"{source}: {key} = {shown} is out of range; allowed: "
                                f"|n| <= {MAX_SEED} (int64)")
        problems = {
            "min": lambda v, m: v >= m,
            "max": lambda v, m: v <= m,
            "gt": lambda v, m: v > m,
            "lt": lambda v, m: v < m,
        }
        for name, ok in problems.items():
            if name in meta and isinstance(item, (int, float)) and not ok(item, meta[name]):
                raise ScenarioError(
                    f"{source}: {key} = {item!r} is out of range; allowed: {_range(meta)}"
                )
    if "choices" in meta and value not in meta["choices"]:
        allowed = ", ".join(repr(c) for c in meta["choices"])
        raise ScenarioError(f"{source}: {key} = {value!r} is not allowed; allowed: {allowed}")


def check_fields(obj: Any, prefix: str) -> None:
    """Check every field of dataclass instance ``obj`` against its limits.

    Sections call this from ``__post_init__``, so one built directly in Python is held
    to the same bounds as one read from TOML (where :func:`parse` checked them first).
    """
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if value is not None:
            _check_limits(value, f.metadata, f"{prefix}.{f.name}", "parameters")


def _range(meta: typing.Mapping[str, Any]) -> str:
    parts = []
    for name, sym in (("min", ">="), ("gt", ">"), ("max", "<="), ("lt", "<")):
        if name in meta:
            parts.append(f"{sym} {meta[name]}")
    return " and ".join(parts)


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    """``get_type_hints(cls)``, once per class: it evaluates every annotation string each
    time (~5 ms a scenario, half the load time of a sweep row). Read, never modified."""
    return get_type_hints(cls)


def parse(cls: type, table: dict[str, Any], source: str, prefix: str = "") -> Any:
    """Build dataclass ``cls`` from a TOML table, raising :class:`ScenarioError`."""
    hints = _hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key in table:
        if key not in fields:
            full = f"{prefix}.{key}" if prefix else key
            close = difflib.get_close_matches(key, fields, n=1)
            suggestion = (prefix + "." if prefix else "") + close[0] if close else ""
            hint = f"; did you mean {suggestion!r}?" if close else ""
            allowed = ", ".join(sorted(fields))
            raise ScenarioError(f"{source}: unknown key {full!r}{hint} (allowed here: {allowed})")
    values = {}
    for name, f in fields.items():
        key = f"{prefix}.{name}" if prefix else name
        if name not in table:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ScenarioError(f"{source}: missing key {key!r} ({describe(hints[name])})")
            continue
        try:
            value = _coerce(table[name], hints[name], key, source)
        except _Fail:
            problem = "is not allowed" if get_origin(hints[name]) is Literal else \
                "has the wrong type"
            if _has_nan(table[name]):
                problem = "is not allowed (NaN is not a number a scenario can use)"
            raise ScenarioError(
                f"{source}: {key} = {_show(table[name])} {problem}; "
                f"expected {describe(hints[name])}"
            ) from None
        _check_limits(value, f.metadata, key, source)
        values[name] = value
    try:
        return cls(**values)
    except ScenarioError as err:
        # A section's own cross-field check names its keys relative to the section
        # ("until = 5 must exceed ..."), or speaks of the section as a whole.
        text = str(err)
        first = re.split(r"[ =.\[]", text, maxsplit=1)[0]
        where = "" if not prefix else f"{prefix}." if first in values else f"{prefix}: "
        raise ScenarioError(f"{source}: {where}{text}") from None


def _has_nan(value: Any) -> bool:
    if isinstance(value, float):
        return math.isnan(value)
    return isinstance(value, (list, tuple)) and any(_has_nan(v) for v in value)


def _show(value: Any) -> str:
    """``value`` for a message: Python's repr, but booleans as TOML writes them (``true``)."""
    text = _shown(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _shown(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_shown(v) for v in value) + "]"
    return repr(value)


def _section_hint(hint: Any) -> type | None:
    """The dataclass inside ``hint`` (``X`` or ``X | None``), if any."""
    if _is_section(hint):
        return hint
    if get_origin(hint) in (types.UnionType, typing.Union):
        for arg in get_args(hint):
            if _is_section(arg):
                return arg
    return None


def dotted_keys(cls: type, prefix: str = "") -> list[str]:
    """Every leaf key of ``cls`` as a dotted name, e.g. ``robots.count``."""
    keys = []
    for name, hint in _hints(cls).items():
        full = f"{prefix}.{name}" if prefix else name
        section = _section_hint(hint)
        keys.extend(dotted_keys(section, full) if section else [full])
    return keys


def value_type_of(cls: type, dotted: str) -> Any:
    """The type hint of a dotted key, or raise ``KeyError``. A whole-number part indexes a
    list (``obstacles.0.radius``: ``radius`` of the first ``[[obstacles]]`` entry)."""
    hint: Any = cls
    for part in dotted.split("."):
        if get_origin(hint) in (types.UnionType, typing.Union) and part.isdecimal():
            hint = next(a for a in get_args(hint) if a is not type(None))  # X | None
        args = get_args(hint) if get_origin(hint) is tuple else ()
        if part.isdecimal() and part.isascii() and len(args) == 2 and args[1] is Ellipsis:
            hint = args[0]
            continue
        section = _section_hint(hint)
        if section is None:
            raise KeyError(dotted)
        hints = _hints(section)
        if part not in hints:
            raise KeyError(dotted)
        hint = hints[part]
    return hint
