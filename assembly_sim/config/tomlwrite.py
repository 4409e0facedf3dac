"""Scenario values written back as TOML text, for ``--set``, results.csv and planned scenarios.

What is written reads back (``tomllib``, hence ``--set KEY=...`` and a scenario file) as
the same value: floats by ``repr``, the shortest text that round-trips, so a sweep row or
a written scenario reproduces its run bit for bit.
"""

from __future__ import annotations

from typing import Any

__all__ = ["toml_string", "toml_text"]


def toml_string(text: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters escaped.

    >>> print(toml_string('say "hi"\\n'))
    "say \\"hi\\"\\u000a"
    """
    out = []
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def toml_text(value: Any) -> str:
    """``value`` (a bool, number, string, or a list, tuple or dict of them) as TOML.

    Dict keys are always quoted, so any key is valid TOML.

    >>> toml_text([1, 0.1, float("-inf"), True, "a"])
    '[1, 0.1, -inf, true, "a"]'
    >>> toml_text({"alpha": 1e-300})
    '{"alpha" = 1e-300}'
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)  # also TOML's nan, inf and -inf
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_text(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{toml_string(k)} = {toml_text(v)}"
                               for k, v in value.items()) + "}"
    raise TypeError(f"no TOML text for {value!r}")
