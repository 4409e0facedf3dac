"""Long fuzzing runs of every reader and decoder of untrusted bytes (not in the test suite).

Each target feeds one input to one reader and accepts only the error that reader
documents (``tests/hostile/test_readers_fuzz.py`` runs the same contract briefly on
every test run). Anything else is a finding: the input is saved to
``fuzz-crashes/<target>-<sha1>.bin`` and the run stops with exit code 1.

Engines:

* `atheris <https://github.com/google/atheris>`_ (coverage-guided libFuzzer), used when
  it is importable. Instrumenting the package makes it slower but much deeper::

      pip install atheris
      python tools/fuzz_readers.py --target history -- -max_total_time=600 corpus/

  Everything after ``--`` goes to libFuzzer (``-runs=N``, ``-max_len=...``, a corpus
  folder that it grows).
* otherwise a hypothesis loop: random bytes and mutations of a valid seed input, for
  ``--examples`` inputs per target (all targets by default)::

      python tools/fuzz_readers.py --examples 20000
      python tools/fuzz_readers.py --target relay --target natnet --examples 100000

Targets: ``scenario`` (TOML text), ``overrides`` (``--set`` strings), ``summary``,
``history``, ``golden``, ``sweep`` (sweep file), ``sweep_json``, ``natnet``, ``relay``,
``packet`` (Segbot packets, decoder and firmware parser), ``script``, ``runlog``.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from assembly_sim.core.errors import ScenarioError  # noqa: E402

CASES = ROOT / "tests" / "hostile" / "cases"
_TMP = Path(tempfile.mkdtemp(prefix="fuzz_readers."))


def _file(name: str, data: bytes) -> Path:
    path = _TMP / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


def _text(data: bytes) -> str:
    return data.decode("utf-8", errors="replace")


# -- the targets: input bytes -> None, raising only the documented error --------------------
def t_scenario(data: bytes) -> None:
    from assembly_sim.config.scenario import loads

    try:
        loads(_text(data), "fuzz")
    except ScenarioError:
        pass


def t_overrides(data: bytes) -> None:
    from assembly_sim.config.scenario import loads

    try:
        loads((CASES / "disc.toml").read_text(), "fuzz", _text(data).split("\0")[:4])
    except ScenarioError:
        pass


def t_summary(data: bytes) -> None:
    from assembly_sim.storage import read_summary

    _file("run/summary.json", data)
    try:
        read_summary(_TMP / "run")
    except ScenarioError:
        pass


def t_history(data: bytes) -> None:
    from assembly_sim.storage import read_history

    _file("run/history.npz", data)
    try:
        read_history(_TMP / "run")
    except ScenarioError:
        pass


def t_golden(data: bytes) -> None:
    from assembly_sim.golden import read_golden

    try:
        read_golden(_file("g.json", data))
    except ScenarioError:
        pass


def t_sweep(data: bytes) -> None:
    from assembly_sim.sweep.spec import read_sweep_file

    _file("disc.toml", (CASES / "disc.toml").read_bytes())
    try:
        read_sweep_file(_file("w.toml", data))
    except ScenarioError:
        pass


def t_sweep_json(data: bytes) -> None:
    from assembly_sim.sweep.results import read_rows, read_sweep_json
    from assembly_sim.sweep.spec import Sweep

    _file("sw/sweep.json", data)
    _file("sw/rows/000000.json", data)
    try:
        found = read_sweep_json(_TMP / "sw")
        if found is not None and isinstance(found.get("definition"), dict):
            Sweep.from_definition(found["definition"])
    except ScenarioError:
        pass
    try:
        read_rows(_TMP / "sw")
    except ScenarioError:
        pass


def _frame(fmt: str) -> Callable[[bytes], None]:
    def target(data: bytes) -> None:
        from assembly_sim.hardware.mocap import MocapError, parse_frame

        try:
            parse_frame(data, fmt)
        except MocapError:
            pass

    return target


def t_packet(data: bytes) -> None:
    from assembly_sim.hardware.firmware import PacketParser
    from assembly_sim.hardware.packets import PacketError, decode, parse_packet

    for reader in (parse_packet, decode):
        try:
            reader(data)
        except PacketError:
            pass
    for packet in PacketParser().feed(data):
        assert parse_packet(packet.to_bytes()) == packet


def t_script(data: bytes) -> None:
    from assembly_sim.hardware.script import ScriptError, parse_script

    try:
        parse_script(_text(data))
    except ScriptError:
        pass


def t_runlog(data: bytes) -> None:
    from assembly_sim.hardware.runlog import read_log

    try:
        list(read_log(_file("log.jsonl", data)))
    except ValueError:
        pass


TARGETS: dict[str, Callable[[bytes], None]] = {
    "scenario": t_scenario, "overrides": t_overrides, "summary": t_summary,
    "history": t_history, "golden": t_golden, "sweep": t_sweep, "sweep_json": t_sweep_json,
    "natnet": _frame("natnet"), "relay": _frame("relay"), "packet": t_packet,
    "script": t_script, "runlog": t_runlog,
}


def seeds() -> dict[str, bytes]:
    """One valid input per target: mutations of it reach past the first checks."""
    from assembly_sim import load, run
    from assembly_sim.core.commands import Translate, Turn
    from assembly_sim.hardware.mocap import Body, MocapFrame, encode_frame
    from assembly_sim.hardware.packets import encode
    from assembly_sim.storage import dumps_strict

    result = run(load(CASES / "disc.toml", ["record.poses_every=5", "steps=10"]))
    buf = io.BytesIO()
    np.savez(buf, **{k: np.asarray(v) for k, v in result.history.items()})
    frame = MocapFrame(7, (Body(1, (0.5, 0.0, -0.25), (0.0, 0.38, 0.0, 0.92)),))
    return {
        "scenario": (CASES / "disc.toml").read_bytes(),
        "overrides": b"robots.count=12\0goal.text=HI\0noise.alpha1=0.01",
        "summary": dumps_strict(result.summary, "summary").encode(),
        "history": buf.getvalue(),
        "golden": (CASES / "phys_golden.json").read_bytes(),
        "sweep": b'scenario = "disc.toml"\nseeds = "1-2"\n[grid]\n"robots.delta" = [0.1, 0.5]\n',
        "sweep_json": b'{"format": "assembly_sim.sweep/1", "definition": {"scenario": "x", '
                      b'"source": "x", "set": {}, "grid": [], "seeds": [1], '
                      b'"scenario_text": ""}, "index": 0, "points": []}',
        "natnet": encode_frame(frame, "natnet"),
        "relay": encode_frame(frame, "relay"),
        "packet": encode(Translate(0.25)) + encode(Turn(-1.0)),
        "script": b"turn 90deg\ndrive 0.3\n# comment\ndrive 1ft\n",
        "runlog": b'{"t": 0.0, "kind": "start"}\n{"t": 0.1, "kind": "end"}\n',
    }


def _save_crash(name: str, data: bytes, err: BaseException) -> None:
    folder = Path("fuzz-crashes")
    folder.mkdir(exist_ok=True)
    path = folder / f"{name}-{hashlib.sha1(data).hexdigest()[:12]}.bin"
    path.write_bytes(data)
    print(f"{name}: {type(err).__name__}: {str(err)[:200]} (input saved to {path})")


def _hypothesis_loop(names: list[str], examples: int) -> int:
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    valid = seeds()

    @st.composite
    def mutated(draw: st.DrawFn, seed: bytes) -> bytes:
        data = bytearray(seed)
        for _ in range(draw(st.integers(1, 12))):
            at = draw(st.integers(0, max(len(data) - 1, 0)))
            op = draw(st.integers(0, 4))
            if op == 0 and data:
                data[at] ^= 1 << draw(st.integers(0, 7))
            elif op == 1:
                data[at:at] = draw(st.binary(min_size=1, max_size=32))
            elif op == 2 and data:
                del data[at:at + draw(st.integers(1, 32))]
            elif op == 3 and data:
                data[at:at] = data[at:at + draw(st.integers(1, 64))] * draw(st.integers(1, 200))
            else:
                del data[at:]
        return bytes(data)

    def checker(name: str) -> Callable[[], None]:
        target = TARGETS[name]

        @settings(max_examples=examples, deadline=None, database=None,
                  suppress_health_check=list(HealthCheck))
        @given(st.one_of(st.binary(max_size=4096), mutated(valid[name])))
        def check(data: bytes) -> None:
            try:
                target(data)
            except Exception as err:
                _save_crash(name, data, err)
                raise

        return check

    failures = 0
    for name in names:
        began = time.monotonic()
        try:
            checker(name)()
        except Exception as err:  # noqa: BLE001  (crashes were saved; hypothesis shrank them)
            print(f"{name}: FAILED ({type(err).__name__}: {str(err).splitlines()[0][:200]})")
            failures += 1
            continue
        print(f"{name}: {examples} inputs, no undocumented error "
              f"({time.monotonic() - began:.1f} s)")
    return 1 if failures else 0


def _atheris(name: str, libfuzzer_args: list[str]) -> int:
    import atheris

    target = TARGETS[name]

    def one_input(data: bytes) -> None:
        try:
            target(data)
        except Exception as err:
            _save_crash(name, data, err)
            raise

    atheris.instrument_all()
    atheris.Setup([sys.argv[0], *libfuzzer_args], one_input)
    atheris.Fuzz()
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    argv = argv[:argv.index("--")] if "--" in argv else argv
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--target", action="append", choices=sorted(TARGETS),
                        help="what to fuzz (repeatable; default: all, hypothesis only)")
    parser.add_argument("--examples", type=int, default=2000,
                        help="inputs per target for the hypothesis loop (2000)")
    parser.add_argument("--engine", choices=("auto", "atheris", "hypothesis"), default="auto")
    args = parser.parse_args(argv)
    names = args.target or sorted(TARGETS)
    engine = args.engine
    if engine == "auto":
        try:
            import atheris  # noqa: F401
        except ImportError:
            engine = "hypothesis"
        else:
            engine = "atheris" if len(names) == 1 else "hypothesis"
    if engine == "atheris":
        if len(names) != 1:
            parser.error("atheris fuzzes one --target at a time")
        return _atheris(names[0], extra)
    print(f"hypothesis loop over {len(names)} targets (atheris: pip install atheris, one "
          "--target)")
    return _hypothesis_loop(names, args.examples)


if __name__ == "__main__":
    sys.exit(main())
