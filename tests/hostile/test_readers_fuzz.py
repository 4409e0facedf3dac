"""Property-based tests: every decoder and file reader raises only its documented error.

Each reader gets random inputs and mutations of a valid input (bits flipped, bytes
inserted, deleted or repeated, the input cut short), and must either return or raise the
one error its docstring names:

==========================================  ================================================
reader                                      documented error
==========================================  ================================================
``config.scenario.loads`` (+ ``--set``)     :class:`ScenarioError`
``storage.read_summary`` / ``read_history`` :class:`ScenarioError`
``golden.read_golden``                      :class:`ScenarioError`
``sweep.spec.read_sweep_file``              :class:`ScenarioError`
``sweep.results.read_sweep_json`` / rows    :class:`ScenarioError`
``hardware.mocap.parse_frame``              :class:`MocapError` (natnet and relay)
``hardware.packets.parse_packet`` /         :class:`PacketError`
``decode``; ``PacketParser.feed``           (``feed`` never raises: it counts rejects)
``hardware.script.parse_script``            :class:`ScriptError`
``hardware.runlog.read_log``                ``ValueError``
==========================================  ================================================

A deeper, longer fuzzing run of the same targets is ``tools/fuzz_readers.py``.
"""

from __future__ import annotations

import io
import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from assembly_sim.config.scenario import loads
from assembly_sim.core.commands import Translate, Turn
from assembly_sim.core.errors import ScenarioError
from assembly_sim.golden import read_golden
from assembly_sim.hardware.firmware import PacketParser
from assembly_sim.hardware.mocap import (
    Body,
    MocapError,
    MocapFrame,
    encode_frame,
    parse_frame,
)
from assembly_sim.hardware.packets import PacketError, decode, encode, parse_packet
from assembly_sim.hardware.runlog import read_log
from assembly_sim.hardware.script import ScriptError, parse_script
from assembly_sim.storage import read_history, read_summary
from assembly_sim.sweep.results import read_rows, read_sweep_json
from assembly_sim.sweep.spec import read_sweep_file

CASES = Path(__file__).resolve().parent / "cases"
FUZZ = settings(max_examples=150, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# -- mutations ----------------------------------------------------------------------------
@st.composite
def mutated(draw: st.DrawFn, seed: bytes, max_ops: int = 8) -> bytes:
    """``seed`` after a few random edits: flip, insert, delete, repeat, truncate."""
    data = bytearray(seed)
    for _ in range(draw(st.integers(1, max_ops))):
        op = draw(st.sampled_from(["flip", "set", "insert", "delete", "repeat", "truncate"]))
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        if op == "flip" and data:
            data[at] ^= 1 << draw(st.integers(0, 7))
        elif op == "set" and data:
            data[at] = draw(st.sampled_from([0, 0xFF, 0x7F, 0x80, ord("["), ord("{"),
                                             ord('"'), ord("\n"), ord("9")]))
        elif op == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=16))
        elif op == "delete" and data:
            del data[at:at + draw(st.integers(1, 16))]
        elif op == "repeat" and data:
            piece = data[at:at + draw(st.integers(1, 64))]
            data[at:at] = piece * draw(st.integers(1, 50))
        elif op == "truncate":
            del data[at:]
    return bytes(data)


def inputs(seed: bytes) -> st.SearchStrategy[bytes]:
    """Random bytes, or a mutation of the valid ``seed``."""
    return st.one_of(st.binary(max_size=512), mutated(seed))


# -- seeds: one valid input per reader ------------------------------------------------------
def _good_run() -> tuple[bytes, bytes]:
    """summary.json and history.npz of a small valid run (made once, in memory)."""
    from assembly_sim import load, run
    from assembly_sim.storage import dumps_strict

    result = run(load(CASES / "disc.toml", ["record.poses_every=5", "steps=10"]))
    buf = io.BytesIO()
    np.savez(buf, **{k: np.asarray(v) for k, v in result.history.items()})  # uncompressed:
    return dumps_strict(result.summary, "summary").encode(), buf.getvalue()  # mutations bite


SUMMARY, HISTORY = _good_run()
SCENARIO = (CASES / "disc.toml").read_bytes()
GOLDEN = (CASES / "phys_golden.json").read_bytes()
SWEEP = (b'scenario = "disc.toml"\nseeds = "1-2"\n[set]\nsteps = 3\n'
         b'[grid]\n"robots.delta" = [0.1, 0.5]\n')
FRAME = MocapFrame(7, (Body(1, (0.5, 0.0, -0.25), (0.0, 0.38, 0.0, 0.92)),
                       Body(2, (1.5, 0.0, -0.75), (0.0, 0.0, 0.0, 1.0))))
PACKET = encode(Translate(0.25)) + encode(Turn(-1.0))  # two valid packets back to back
SCRIPT = b"turn 90deg\ndrive 0.3\n# a comment\nturn -1.5rad\ndrive 1ft\n"
LOG = (b'{"t": 0.0, "kind": "start", "mode": "automatic"}\n'
       b'{"t": 0.1, "kind": "packet", "robot": 0, "bytes": "2a0105057e"}\n'
       b'{"t": 0.2, "kind": "end", "status": "ok"}\n')


def _text(data: bytes) -> str:
    return data.decode("utf-8", errors="replace")


def _in_dir(name: str, data: bytes, extra: dict[str, bytes] | None = None):
    """A temporary folder holding ``name`` = ``data`` (and ``extra`` files)."""
    folder = tempfile.TemporaryDirectory()
    root = Path(folder.name)
    for file, content in {name: data, **(extra or {})}.items():
        (root / file).parent.mkdir(parents=True, exist_ok=True)
        (root / file).write_bytes(content)
    return folder, root


# -- scenario text ----------------------------------------------------------------------------
@FUZZ
@given(inputs(SCENARIO))
def test_scenario_text(data: bytes) -> None:
    try:
        loads(_text(data), "fuzz")
    except ScenarioError:
        pass


@FUZZ
@given(st.lists(st.one_of(st.text(max_size=40), st.builds(
    lambda k, v: f"{k}={v}",
    st.sampled_from(["seed", "steps", "robots.count", "robots.delta", "goal.text",
                     "start.points", "goal.shape", "noise.alpha1", "name", "record.poses_every"]),
    st.one_of(st.text(max_size=30), st.integers().map(str), st.floats().map(repr),
              st.just("[" * 600), st.just("{a=" * 300))),
), max_size=3))
def test_set_overrides(assignments: list[str]) -> None:
    try:
        loads(_text(SCENARIO), "fuzz", assignments)
    except ScenarioError:
        pass


# -- saved runs ---------------------------------------------------------------------------
@FUZZ
@given(st.one_of(inputs(SUMMARY), st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner,
                                                                max_size=4),
    max_leaves=20).map(lambda v: json.dumps(v).encode())))
def test_read_summary(data: bytes) -> None:
    folder, root = _in_dir("summary.json", data)
    with folder:
        try:
            summary = read_summary(root)
        except ScenarioError:
            return
        assert isinstance(summary, dict)


@FUZZ
@given(inputs(HISTORY))
def test_read_history(data: bytes) -> None:
    folder, root = _in_dir("history.npz", data)
    with folder:
        try:
            history = read_history(root)
        except ScenarioError:
            return
        for value in history.values():
            assert value.dtype.kind in "biuf"
            assert value.dtype.kind != "f" or np.isfinite(value).all()


@FUZZ
@given(st.dictionaries(
    st.sampled_from(["pose_step", "x", "y", "theta", "goal_x", "goal_y", "parts", "phase",
                     "mean_distance", "error_step", "junk"]),
    st.one_of(
        st.integers(0, 3).flatmap(lambda nd: st.lists(st.integers(0, 4), min_size=nd,
                                                      max_size=nd)).map(
            lambda shape: np.zeros(shape)),
        st.lists(st.floats(), max_size=6).map(np.array),
        st.lists(st.integers(-5, 10**6), max_size=6).map(lambda v: np.array(v, dtype=np.int64)),
        st.just(np.array(["a", "b"])),
    ), max_size=8))
def test_read_history_structures(arrays: dict[str, np.ndarray]) -> None:
    """Well-formed archives whose arrays disagree: shapes, dtypes, non-finite values."""
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    folder, root = _in_dir("history.npz", buf.getvalue())
    with folder:
        try:
            read_history(root)
        except ScenarioError:
            pass


def test_read_history_refuses_pickles(tmp_path: Path) -> None:
    """An object array is never unpickled (np.load with allow_pickle=False)."""
    buf = io.BytesIO()
    np.savez(buf, x=np.array([{"a": 1}, None], dtype=object))
    (tmp_path / "history.npz").write_bytes(buf.getvalue())
    with pytest.raises(ScenarioError, match="object"):
        read_history(tmp_path)


# -- goldens ------------------------------------------------------------------------------
@FUZZ
@given(st.one_of(inputs(GOLDEN), st.builds(
    lambda key, raw: GOLDEN.replace(b'"seed": 0', f'"seed": 0, "{key}": {raw}'.encode())
    if key != "seed" else GOLDEN.replace(b'"seed": 0', f'"seed": {raw}'.encode()),
    st.sampled_from(["seed", "part_symmetry", "steps", "set", "assembly", "parts"]),
    st.sampled_from(["null", "0", "-1", "1e400", "1.5", "[]", "{}", '"x"', "true",
                     "[[1, 2]]", "99999999999999999999999", "[[1, 2, 1e308]]"]))))
def test_read_golden(data: bytes) -> None:
    folder, root = _in_dir("g.json", data)
    with folder:
        try:
            name, tol, runs = read_golden(root / "g.json")
        except ScenarioError:
            return
        for run in runs:  # what compare() then relies on
            assert 1 <= run.part_symmetry <= 12
            assert all(len(p) == 3 and all(math.isfinite(v) for v in p)
                       for p in (*run.parts, *run.robots))


# -- sweeps -------------------------------------------------------------------------------
@FUZZ
@given(inputs(SWEEP))
def test_read_sweep_file(data: bytes) -> None:
    folder, root = _in_dir("w.toml", data, {"disc.toml": SCENARIO})
    with folder:
        try:
            read_sweep_file(root / "w.toml")
        except ScenarioError:
            pass


@FUZZ
@given(inputs(b'{"format": "assembly_sim.sweep/1", "complete": true, "runs": 1, '
              b'"definition": {"scenario": "x", "source": "x", "set": {}, "grid": [], '
              b'"seeds": [1], "scenario_text": ""}, "points": []}'),
       inputs(b'{"index": 0, "point": {}, "seed": 1, "status": "ok", "metrics": {}}'))
def test_read_sweep_results(sweep_json: bytes, row: bytes) -> None:
    from assembly_sim.sweep.spec import Sweep

    folder, root = _in_dir("sweep.json", sweep_json, {"rows/000000.json": row})
    with folder:
        try:
            data = read_sweep_json(root)
            if data is not None and isinstance(data.get("definition"), dict):
                Sweep.from_definition(data["definition"])
        except ScenarioError:
            pass
        try:
            read_rows(root)
        except ScenarioError:
            pass


# -- hardware: mocap frames, Segbot packets, scripts, logs -----------------------------------
@FUZZ
@given(st.sampled_from(["natnet", "relay"]).flatmap(
    lambda fmt: st.tuples(st.just(fmt), inputs(encode_frame(FRAME, fmt)))))
def test_parse_frame(case: tuple[str, bytes]) -> None:
    fmt, data = case
    try:
        frame = parse_frame(data, fmt)
    except MocapError:
        return
    for body in frame.bodies:  # a NaN pose is passed on: the plant reads it as untracked
        assert isinstance(body.id, int)
        assert len(body.position) == 3 and len(body.quaternion) == 4


@FUZZ
@given(st.lists(st.floats(width=32), min_size=9, max_size=9))
def test_parse_relay_any_floats(values: list[float]) -> None:
    """Relay bodies are 9 float32: NaN / inf / huge ids and frame numbers included."""
    data = np.asarray(values, dtype="<f4").tobytes()
    try:
        parse_frame(data, "relay")
    except MocapError:
        pass


@FUZZ
@given(inputs(PACKET))
def test_segbot_packets(data: bytes) -> None:
    try:
        parse_packet(data)
    except PacketError:
        pass
    try:
        decode(data)
    except PacketError:
        pass
    parser = PacketParser()
    for packet in parser.feed(data):  # never raises; every packet it yields is valid
        assert parse_packet(packet.to_bytes()) == packet


@FUZZ
@given(inputs(SCRIPT))
def test_parse_script(data: bytes) -> None:
    try:
        parse_script(_text(data))
    except ScriptError:
        pass


@FUZZ
@given(inputs(LOG))
def test_read_log(data: bytes) -> None:
    folder, root = _in_dir("log.jsonl", data)
    with folder:
        try:
            list(read_log(root / "log.jsonl"))
        except ValueError:
            pass


def test_seeds_are_valid() -> None:
    """Every mutation starts from an input its reader accepts (so it explores near it)."""
    loads(_text(SCENARIO), "seed")
    for name, data, reader in (("summary.json", SUMMARY, read_summary),
                               ("history.npz", HISTORY, read_history)):
        folder, root = _in_dir(name, data)
        with folder:
            reader(root)
    folder, root = _in_dir("g.json", GOLDEN)
    with folder:
        assert read_golden(root / "g.json")[0] == "phys"
    folder, root = _in_dir("w.toml", SWEEP, {"disc.toml": SCENARIO})
    with folder:
        read_sweep_file(root / "w.toml")
    for fmt in ("natnet", "relay"):
        assert parse_frame(encode_frame(FRAME, fmt), fmt).frame == 7
    assert len(PacketParser().feed(PACKET)) == 2
    assert parse_packet(PACKET[:5])
    assert len(parse_script(_text(SCRIPT))) == 4
    folder, root = _in_dir("log.jsonl", LOG)
    with folder:
        assert len(list(read_log(root / "log.jsonl"))) == 3
