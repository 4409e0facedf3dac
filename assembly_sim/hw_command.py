"""``assembly-sim hw ...``: the MATLAB's modes on the Segbot plant, real or emulated.

* ``hw run SCENARIO --out DIR``: automatic mode, as ``assembly-sim run``, plus ``log.jsonl``;
* ``hw calibrate SCENARIO --out DIR``: the calibrate mode (:mod:`.calibrate`); writes
  ``calibration.toml``, a fragment setting ``calibration.initial``;
* ``hw manual SCENARIO --script FILE --out DIR``: commands from a script (:mod:`.script`)
  or stdin (``-``), the poses after each printed and logged;
* ``hw emulate SCENARIO``: an emulated fleet behind pseudo-terminals and a UDP mocap stream,
  on the wall clock, for another program (the original MATLAB, a ROS node) to drive.

Every mode but ``emulate`` leaves ``DIR/log.jsonl`` (:mod:`.runlog`), never overwriting
one. A run that fails while running (a write timeout, a vanished port, a robot lost to
the mocap with ``on_stale = "stop"``) exits with code 3, its log closed with the reason
and every port and socket closed; bad input exits with code 2 before anything is sent.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .core.errors import RunError, ScenarioError
from .core.registry import HARDWARE_ENGINE

if TYPE_CHECKING:
    from .config.scenario import Scenario
    from .core.contracts import Setup
    from .hardware.plant import SegbotPlant
    from .hardware.runlog import RunLog

__all__ = ["add_hw_command", "calibrate_mode", "emulate_mode", "manual_mode", "run_mode"]

#: exit code of a run that failed while running
RUN_FAILED = 3


# -- shared pieces ------------------------------------------------------------------------
def _scenario(args: argparse.Namespace) -> Scenario:
    from .config.scenario import load

    scenario = load(args.scenario, tuple(args.set or ()))
    if scenario.engine != HARDWARE_ENGINE:
        raise ScenarioError(f"{scenario.name}: engine is {scenario.engine!r}; the hw commands "
                            f"drive engine {HARDWARE_ENGINE!r} scenarios")
    return scenario


def _out_dir(out: str | Path) -> Path:
    from .hardware.runlog import LOG_NAME
    from .storage import prepare_out_dir

    folder = prepare_out_dir(out)
    if (folder / LOG_NAME).exists():
        raise ScenarioError(f"--out {folder}: already holds a {LOG_NAME}; a hardware log is "
                            "never overwritten, choose a new folder")
    return folder


def _build(scenario: Scenario) -> Setup:
    from .runtime.loop import build

    return build(scenario, np.random.default_rng(scenario.seed))


def _plant(setup: Setup) -> SegbotPlant:
    from .hardware.plant import SegbotPlant

    plant = setup.plant
    if not isinstance(plant, SegbotPlant):
        raise ScenarioError(f"the setup's plant is a {type(plant).__name__}, not a SegbotPlant")
    return plant


def _open_log(folder: Path, plant: SegbotPlant, scenario: Scenario, mode: str,
              **extra: Any) -> RunLog:
    from .hardware.runlog import LOG_NAME, RunLog

    hw = scenario.hardware
    log = RunLog(folder / LOG_NAME, {
        "mode": mode, "scenario": scenario.name, "seed": scenario.seed,
        "emulated": hw.emulate, "links": list(hw.links), "bodies": plant.bodies,
        "unit_m": plant.unit_m, "timing": hw.timing,
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), **extra,
    }, clock=plant.clock)
    plant.runlog = log
    return log


def _write_json(path: Path, data: dict[str, Any]) -> None:
    from .storage import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")


def _drive(plant: SegbotPlant, log: RunLog, body: Callable[[], Any]) -> Any:
    """Run ``body``; whatever happens, close the ports and then the log (with the reason)."""
    try:
        outcome = body()
    except BaseException as err:
        _close_quietly(plant)
        message = str(err).splitlines()[0] if str(err) else type(err).__name__
        log.close("error", error=type(err).__name__, message=message)
        raise
    plant.close()
    log.close("ok")
    return outcome


def _close_quietly(plant: SegbotPlant) -> None:
    try:
        plant.close()
    except Exception:  # noqa: BLE001  (already failing: the first error is the one to show)
        pass


def _fmt(values: Iterable[float], digits: int = 4) -> str:
    return "[" + ", ".join(f"{v:.{digits}g}" for v in values) + "]"


# -- the modes (callable from Python with a prebuilt setup) --------------------------------
def run_mode(scenario: Scenario, out: str | Path, *, setup: Setup | None = None,
             quiet: bool = False) -> Path:
    """Automatic mode: ``scenario`` run to the end, with ``summary.json``, ``history.npz``
    and ``log.jsonl`` in ``out``."""
    from .runtime.loop import Run
    from .storage import write_result

    folder = _out_dir(out)
    setup = setup or _build(scenario)
    plant = _plant(setup)
    log = _open_log(folder, plant, scenario, "automatic", steps=scenario.steps)

    def body() -> Any:
        with Run(scenario, setup=setup) as run:
            for _ in run:
                pass
            return run.result()

    result = _drive(plant, log, body)
    write_result(result, folder)
    if not quiet:
        s, h = result.summary, result.summary["hardware"]
        print(f"{s['scenario']}: {s['robots']} Segbots, {s['steps']} steps, summed error "
              f"{s['robots'] * s['initial_error']:.4g} -> {s['robots'] * s['final_error']:.4g}"
              f"; {h['packets_sent']} packets, {h['mocap_frames']} frames, "
              f"{h['run_seconds']:.1f} s; wrote {folder}/summary.json and log.jsonl")
    return folder


def calibrate_mode(scenario: Scenario, out: str | Path, *, wait: float | None = None,
                   moves: int | None = None, setup: Setup | None = None,
                   quiet: bool = False) -> Path:
    """Calibrate mode: the MATLAB's moves; writes ``calibration.toml`` and ``log.jsonl``."""
    from .hardware.calibrate import MATLAB_MOVES, MATLAB_WAIT, calibrate
    from .storage import atomic_path

    folder = _out_dir(out)
    setup = setup or _build(scenario)
    plant = _plant(setup)
    wait = MATLAB_WAIT if wait is None else (None if math.isinf(wait) else wait)
    moves = MATLAB_MOVES if moves is None else moves
    log = _open_log(folder, plant, scenario, "calibrate", moves=moves, wait=wait)

    def body() -> tuple[Any, str]:
        result = calibrate(plant, moves=moves, wait=wait)
        problems = result.problems()
        if problems:  # a robot did not move: no usable fragment; one short line for all
            first = problems[0].split(";")[0]
            why = ("the emulated robots did not get to move: give a longer --wait" if
                   scenario.hardware.emulate else
                   "is each powered, on the radio's channel and tracked?")
            raise RunError(f"calibration unusable: {len(problems)} of {len(result.eps)} "
                           f"robots did not move ({first}); {why}")
        return result, result.toml()

    result, text = _drive(plant, log, body)
    with atomic_path(folder / "calibration.toml") as tmp:
        tmp.write_text(text, encoding="utf-8")
    summary: dict[str, Any] = {
        "mode": "calibrate", "scenario": scenario.name, "moves": moves, "wait": wait,
        "eps": result.eps.tolist(), "ratios": result.ratios.tolist(),
        "short_moves": result.short_moves.tolist(), "packets_sent": plant.packets_sent,
    }
    true_eps = np.asarray(setup.eps, dtype=float) if scenario.hardware.emulate else None
    if true_eps is not None:
        summary["true_eps"] = true_eps.tolist()
    _write_json(folder / "summary.json", summary)
    if not quiet:
        print(f"eps estimates {_fmt(result.eps)} from {moves} moves"
              + (f" (emulated, true {_fmt(true_eps)})" if true_eps is not None else ""))
        print(f"wrote {folder}/calibration.toml; use it with --set "
              f"'calibration.initial={_fmt(result.eps, 6)}'")
    return folder


def manual_mode(scenario: Scenario, script: str | Iterable[str], out: str | Path, *,
                source: str = "script", setup: Setup | None = None,
                quiet: bool = False) -> Path:
    """Manual mode: every command of ``script`` in order, the poses after each logged."""
    from .hardware.script import parse_script

    commands = parse_script(script, scenario.hardware.unit_m, source)  # exit 2 before any send
    folder = _out_dir(out)
    setup = setup or _build(scenario)
    plant = _plant(setup)
    log = _open_log(folder, plant, scenario, "manual", commands=len(commands), script=source)
    rows: list[list[float]] = []

    def show(label: str) -> None:
        x, y, theta = plant.poses()
        rows.append(np.column_stack([x, y, theta]).ravel().tolist())
        if not quiet:
            poses = "  ".join(f"({a:.3f}, {b:.3f}, {c:.3f})" for a, b, c in zip(x, y, theta,
                                                                               strict=True))
            print(f"{label:<18} {poses}")

    def body() -> None:
        show("start")
        for k, command in enumerate(commands, start=1):
            plant.execute(command)
            what = (f"turn {command.angle:.4g}" if hasattr(command, "angle")
                    else f"drive {command.distance:.4g}")
            show(f"{k}: {what}")

    _drive(plant, log, body)
    _write_json(folder / "summary.json", {
        "mode": "manual", "scenario": scenario.name, "commands": len(commands),
        "packets_sent": plant.packets_sent, "mocap_frames": plant.frames_read,
        "stale_pauses": plant.pauses, "poses": rows,
        "columns": "per robot: x, y, theta after each command (row 0: before the first)",
    })
    if not quiet:
        print(f"sent {plant.packets_sent} packets; wrote {folder}/log.jsonl")
    return folder


def emulate_mode(scenario: Scenario, *, seconds: float | None = None, rate: float = 100.0,
                 shared: bool = False, out: Callable[[str], None] = print) -> int:
    """An emulated fleet on ptys + UDP mocap on the wall clock; returns packets received."""
    from .goals.formations import formation_headings, formation_points
    from .hardware.emulator import EmulatedFleet
    from .hardware.engine import wheel_diameters
    from .hardware.mocap import UdpMocapSender
    from .hardware.packets import WheelGeometry
    from .hardware.pty import PtyRadio

    hw, n = scenario.hardware, scenario.robots.count
    rng = np.random.default_rng(scenario.seed)
    radios = [PtyRadio() for _ in range(1 if shared else n)]
    sender = UdpMocapSender(hw.mocap_port, hw.mocap_host)
    try:
        start = formation_points(scenario.start, n)
        poses = np.column_stack([start * hw.unit_m, formation_headings(scenario.start, start,
                                                                        rng)])
        bodies = list(hw.rigid_bodies) if hw.rigid_bodies else list(range(1, n + 1))
        fleet = EmulatedFleet(
            wheel_diameters(scenario).tolist(), poses, radios, sender, bodies=bodies,
            geometry=WheelGeometry(hw.nominal_diameter_mm, hw.ticks_per_rev, hw.wheel_base_mm),
            slip=hw.slip, mocap_noise=hw.mocap_noise, heading_noise=hw.heading_noise,
            mocap_format=hw.mocap_format, heading_offset=math.radians(hw.heading_offset_deg),
            up_axis=hw.mocap_up_axis, rng=rng,
        )
        paths = [r.path for r in radios]
        out(f"emulating {n} Segbots, wheels {_fmt(wheel_diameters(scenario))} mm")
        for i, path in enumerate(paths):
            out(f"radio {i}: {path}")
        out(f"mocap: {hw.mocap_format} frames to {hw.mocap_host}:{hw.mocap_port} at "
            f"{rate:g} Hz")
        links = json.dumps(paths)
        # the file's emulation noise keys need not be zeroed: turning emulate off by an
        # override lets them through (config.validation.EFFECTS, decided_by)
        out(f"drive it with: --set hardware.emulate=false --set 'hardware.links={links}'")
        out("Ctrl-C stops" if seconds is None else f"stopping after {seconds:g} s")
        sys.stdout.flush()
        began = time.monotonic()
        period = 1.0 / rate
        while seconds is None or time.monotonic() - began < seconds:
            fleet.advance_to(time.monotonic() - began)
            time.sleep(period)
        return sum(fleet.bytes_received) // 5
    finally:
        sender.close()
        for radio in radios:
            radio.close()


# -- the command line ---------------------------------------------------------------------
def _failed(err: BaseException) -> int:
    line = str(err).splitlines()[0] if str(err) else repr(err)  # (!r quoted both)
    print(f"assembly-sim: error: {line}", file=sys.stderr)
    return RUN_FAILED


def cmd_hw(args: argparse.Namespace) -> int:
    scenario = _scenario(args)
    try:
        if args.mode == "run":
            run_mode(scenario, args.out, quiet=args.quiet)
        elif args.mode == "calibrate":
            wait = math.inf if args.wait == "full" else float(args.wait)
            calibrate_mode(scenario, args.out, wait=wait, moves=args.moves, quiet=args.quiet)
        elif args.mode == "manual":
            if args.script == "-":
                manual_mode(scenario, sys.stdin, args.out, source="stdin", quiet=args.quiet)
            else:
                path = Path(args.script)
                try:
                    text = path.read_text(encoding="utf-8")
                except OSError as err:
                    raise ScenarioError(f"--script {path}: cannot read it ({err.strerror})") \
                        from None
                except UnicodeDecodeError as err:
                    raise ScenarioError(f"--script {path}: not UTF-8 text (byte {err.start})") \
                        from None
                manual_mode(scenario, text, args.out, source=str(path), quiet=args.quiet)
        else:
            seconds = args.seconds
            try:
                packets = emulate_mode(scenario, seconds=seconds, rate=args.rate,
                                       shared=args.shared)
            except KeyboardInterrupt:
                print("stopped", file=sys.stderr)
                return 0
            print(f"received {packets} packets")
    except ScenarioError:
        raise
    except (RunError, OSError) as err:
        return _failed(err)
    return 0


def _wait_arg(text: str) -> str:
    if text == "full":
        return text
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds or 'full'") \
            from None
    if not (math.isfinite(value) and 0 < value <= MAX_WAIT):
        # 0 s sends each move before the last one has started: no robot can be measured
        raise argparse.ArgumentTypeError(
            f"{text!r} is out of range; allowed: > 0 and <= {MAX_WAIT:g} seconds (the "
            "MATLAB's 2.5), or 'full'")
    return text


#: the longest ``hw calibrate --wait`` [s], as ``hardware.settle``'s bound
MAX_WAIT = 60.0


def _plain_text(rst: str) -> str:
    """A docstring paragraph for ``--help``: without RST's ````literal```` and ``:mod:`x```
    markup."""
    import re

    return re.sub(r":\w+:`([^`]*)`", r"\1", rst).replace("``", "")


def add_hw_command(sub: Any) -> None:
    """Register ``hw`` (``run``, ``calibrate``, ``manual``, ``emulate``) on the CLI."""
    hw = sub.add_parser("hw", help="the Segbot modes: automatic run, calibrate, manual, "
                        "emulate", description=_plain_text(__doc__.split("\n\n")[0]))
    modes = hw.add_subparsers(dest="mode", required=True, metavar="MODE")

    def scenario_args(p: argparse.ArgumentParser) -> None:
        p.add_argument("scenario", help=f"a {HARDWARE_ENGINE} scenario file, or a bundled name")
        p.add_argument("--set", action="append", metavar="KEY=VALUE",
                       help="override any scenario key, e.g. --set hardware.timing=matlab")

    def out_args(p: argparse.ArgumentParser) -> None:
        p.add_argument("--out", required=True, metavar="DIR",
                       help="where log.jsonl and the results go (a new log every time)")
        p.add_argument("--quiet", action="store_true", help="print nothing but errors")

    p = modes.add_parser("run", help="automatic mode: run the scenario, log every packet "
                         "and frame")
    scenario_args(p)
    out_args(p)
    p = modes.add_parser("calibrate", help="ten +-1 ft moves, the first backward; write "
                         "calibration.toml with the eps estimates")
    scenario_args(p)
    out_args(p)
    p.add_argument("--wait", type=_wait_arg, default="2.5", metavar="SECONDS",
                   help="seconds after each move (the MATLAB's 2.5, default), or 'full' to "
                   "wait for the whole motion (no 8 %% cut-short bias)")
    p.add_argument("--moves", type=int, default=None, help="number of moves (default 10)")
    p = modes.add_parser("manual", help="send commands from a script, one per line "
                         "('turn 90deg', 'drive 0.3'), logging the poses")
    scenario_args(p)
    out_args(p)
    p.add_argument("--script", required=True, metavar="FILE", help="the script, or - for stdin")
    p = modes.add_parser("emulate", help="an emulated fleet on pseudo-terminals and a UDP "
                         "mocap stream, for another program to drive")
    scenario_args(p)
    p.add_argument("--seconds", type=float, default=None, help="stop after this long "
                   "(default: until Ctrl-C)")
    p.add_argument("--rate", type=float, default=100.0, help="mocap frames per second")
    p.add_argument("--shared", action="store_true",
                   help="one radio for all robots (default: one per robot, like the MATLAB)")
    hw.set_defaults(func=cmd_hw)
