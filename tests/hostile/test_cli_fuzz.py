"""Property-based tests of the command line itself: hostile files and option values.

``test_readers_fuzz.py`` fuzzes each reader function; here the same kinds of input go
through :func:`assembly_sim.cli.main` (in process), so the exit code the user sees is
checked: 0 or 2 (bad input), never 70 (an internal error), at most 3 lines on stderr,
no traceback, and nothing written under the work folder when rejected.

* scenario TOML for ``validate``: schema keys set to hostile values (huge integers
  beyond Python's 4300-digit parsing limit, 1e308, NaN / inf, datetimes, deep arrays,
  long keys and strings, unicode), random bytes, UTF-8 and UTF-16 byte order marks;
* ``sweep`` option text: ``--grid`` (ranges with huge counts), ``--set``, ``--seeds``
  (huge counts), parsed and planned but not run.

The default run is small (a few seconds); ``-m slow`` runs many more examples.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import io
import json
import math
import os
import tempfile
import tomllib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from assembly_sim.cli import main
from assembly_sim.config.scenario import Scenario

CASES = Path(__file__).resolve().parent / "cases"
BASES = {name: tomllib.loads((CASES / name).read_text("utf-8"))
         for name in ("disc.toml", "cont.toml", "phys.toml", "traj.toml")}


def _fuzz(examples: int) -> Any:
    return settings(max_examples=examples, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _keys(cls: type, prefix: str = "") -> list[str]:
    import dataclasses
    from typing import get_type_hints

    out = []
    hints = get_type_hints(cls)
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        key = f"{prefix}.{f.name}" if prefix else f.name
        hint = hints[f.name]
        out += _keys(hint, key) if dataclasses.is_dataclass(hint) else [key]
    return out


KEYS = _keys(Scenario)
#: more digits than int() parses by default (4300): tomllib raised a plain ValueError
LONG_DIGITS = "9" * 4400


class Raw(str):
    """TOML text written as it is (a number too long for ``str(int)``)."""


# -- TOML text of hostile values ----------------------------------------------------------
def _toml(value: Any) -> str:
    if isinstance(value, Raw):
        return str(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") \
            if math.isinf(value) else repr(value)
    if isinstance(value, (int, str)):
        return str(value) if isinstance(value, int) else json.dumps(value)
    if isinstance(value, (dt.date, dt.time)):
        return value.isoformat()
    if isinstance(value, list):
        return "[" + ", ".join(map(_toml, value)) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {_toml(v)}" for k, v in value.items()) + "}"


scalars = st.one_of(
    st.integers(-2**70, 2**70),
    st.sampled_from([2**63, -2**63 - 1, 10**400, Raw(LONG_DIGITS), 1e308, -1e308, 5e-324, 1e12 + 1,
                     -0.0, math.nan, math.inf, -math.inf, "", "\x00", "\ufeff", "😀",
                     "../../x", "a" * 5000, dt.datetime(2020, 1, 1), dt.date(1979, 5, 27),
                     dt.time(7, 32)]),
    st.floats(), st.text(max_size=12), st.booleans())
values = st.one_of(
    st.recursive(scalars, lambda inner: st.lists(inner, max_size=4)
                 | st.dictionaries(st.text(max_size=6), inner, max_size=3), max_leaves=10),
    st.builds(lambda n: json.loads("[" * n + "1" + "]" * n), st.integers(1, 300)),
    st.builds(lambda n, x: [x] * n, st.integers(0, 2000), scalars))


def _set(table: dict[str, Any], dotted: str, value: Any) -> None:
    *parents, leaf = dotted.split(".")
    node = table
    for key in parents:
        child = node.get(key)
        if not isinstance(child, dict):
            child = node[key] = {}
        node = child
    node[leaf] = value


@st.composite
def hostile_scenarios(draw: st.DrawFn) -> bytes:
    kind = draw(st.sampled_from(["keys", "keys", "keys", "bytes", "bom", "deep", "longkey"]))
    base = draw(st.sampled_from(sorted(BASES)))
    if kind == "bytes":
        return draw(st.binary(max_size=300))
    if kind == "bom":
        text = (CASES / base).read_text("utf-8")
        return draw(st.sampled_from([b"\xef\xbb\xbf" + text.encode(), text.encode("utf-16")]))
    if kind == "deep":
        n = draw(st.integers(1, 50_000))
        return b"name = 'x'\nrobots = " + b"[" * n + b"]" * n + b"\n"
    table = json.loads(json.dumps(BASES[base]))  # a deep copy
    if kind == "longkey":
        table["k" * draw(st.sampled_from([300, 100_000]))] = 1
    for _ in range(draw(st.integers(1, 3))):
        _set(table, draw(st.sampled_from(KEYS)), draw(values))
    return "".join(f"{json.dumps(k)} = {_toml(v)}\n" for k, v in table.items()).encode(
        "utf-8", "surrogatepass")


# -- running the CLI in process -------------------------------------------------------------
@contextlib.contextmanager
def _work() -> Iterator[Path]:
    old = Path.cwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        try:
            yield Path(tmp)
        finally:
            os.chdir(old)


def _cli(argv: list[str], work: Path, allowed: set[int]) -> None:
    before = sorted(p.name for p in work.iterdir())
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as stop:  # argparse's own usage errors
            code = stop.code if isinstance(stop.code, int) else 2
    text = err.getvalue()
    assert "Traceback" not in text, text[-2000:]
    assert code in allowed, f"exit {code}: {text[:500]}"
    assert len(text.strip().splitlines()) <= 3, text[:1000]
    if code == 2:
        assert text.strip(), "exit 2 without a message"
        assert sorted(p.name for p in work.iterdir()) == before, "rejected but wrote"


def _validate(data: bytes) -> None:
    with _work() as work:
        (work / "s.toml").write_bytes(data)
        _cli(["validate", "s.toml"], work, {0, 2})


@_fuzz(40)
@given(hostile_scenarios())
def test_validate_hostile_scenarios(data: bytes) -> None:
    _validate(data)


@pytest.mark.slow
@_fuzz(3000)
@given(hostile_scenarios())
def test_validate_hostile_scenarios_long(data: bytes) -> None:
    _validate(data)


# -- sweep options ------------------------------------------------------------------------------
numbers = st.one_of(st.integers(-10**20, 10**20), st.floats(), st.sampled_from(
    [10**12, LONG_DIGITS, "1e999", "nan", "-0", "1e-400", "0x10", ""])).map(str)
pieces = st.one_of(
    numbers,
    st.builds("{}({},{},{})".format, st.sampled_from(["linspace", "logspace", "range"]),
              numbers, numbers, numbers),
    st.sampled_from(["[1,2]", "[[", "(", "'", "true", "grid", "[0.0, 0.0]", "{a = 1}",
                     "range(0, 1, 1e-13)", "linspace(0, 1, 1000000000000)"]),
    st.text(max_size=8))
SWEEP_KEYS = ["steps", "robots.count", "noise.alpha1", "robots.delta", "goal.center",
              "start.shape", "name", "noise.alpha1,noise.alpha2", "nope", "seed"]
assignments = st.builds("{}={}".format, st.sampled_from(SWEEP_KEYS),
                        st.lists(pieces, max_size=4).map(",".join))
seeds = st.one_of(st.integers(0, 10**13).map(str), st.sampled_from(
    ["1-3", "3-1", "0-1000000000000", "a", "", "-", LONG_DIGITS]))


def _sweep(grid: list[str], sets: list[str], seed_text: str | None) -> None:
    """Plan the sweep as the CLI does (``_sweep_from_args``) without running its rows."""
    import argparse

    from assembly_sim.core.errors import ScenarioError
    from assembly_sim.sweep.command import _sweep_from_args

    args = argparse.Namespace(scenario=str(CASES / "disc.toml"), grid=grid, set=sets,
                              seeds=seed_text, sweep=None, resume=False, out="out")
    try:
        sweep, _ = _sweep_from_args(args)
    except ScenarioError:
        pass  # the CLI prints it on one line (cli._one_line)
    else:
        assert len(sweep.points()) * len(sweep.seeds) <= 10**6


@_fuzz(60)
@given(st.lists(assignments, max_size=2), st.lists(assignments, max_size=2),
       st.none() | seeds)
def test_sweep_options(grid: list[str], sets: list[str], seed_text: str | None) -> None:
    _sweep(grid, sets, seed_text)


@pytest.mark.slow
@_fuzz(3000)
@given(st.lists(assignments, max_size=3), st.lists(assignments, max_size=2),
       st.none() | seeds)
def test_sweep_options_long(grid: list[str], sets: list[str], seed_text: str | None) -> None:
    _sweep(grid, sets, seed_text)
