"""Benchmark the hexagon against the pybox2d port of the thesis' ``Assemble`` (issue 10, 1a/1b).

Usage::

    .venv/bin/python tools/bench_physics_vs_box2d.py [--repeat R] [--bare-steps N]
        [--set KEY=VALUE ...] [--env-bytecode] [--json]

Everything is timed in this one invocation, best of ``--repeat`` (interleaved, so a noisy
neighbour hits both sides alike):

- **1a, whole process**: ``python -m assembly_sim run assembly_hexagon --out <tmp>`` as a
  subprocess vs ``python tools/box2d_hexagon.py --preset thesis --json`` as a subprocess
  (the port at its own constants: FRICTION 50, radius 1, density 1, 60 Hz, 8/3 iterations,
  the C++'s signed wait). Target: ratio <= 1.0 (aim 0.5).
- **1b, time per physics step at equal constants**: the project's run (``wall_seconds /
  physics_steps`` from its summary.json) vs the port given the bundled scenario's friction,
  radius, density, dt, iterations and wait rule (read from the scenario, subprocess,
  control loop time / world steps). Also the bare worlds stepped ``--bare-steps`` times
  with no controller, in this process: the project's ``AssemblyWorld`` and the port's
  world with Box2D sleeping off (the bundled scenario does not sleep) and on (the
  testbed's default). Target: run ratio <= 1.0.

Both processes cache their bytecode in a temporary directory, filled by one untimed run
of each (``--env-bytecode``: as the environment says; see ``tools/_timing.py``).

Needs the ``Box2D`` package (pybox2d); without it the benchmark prints why and exits 0.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))

from _timing import checkout_env  # noqa: E402

SCENARIO = ROOT / "scenarios" / "assembly_hexagon.toml"
PORT = ROOT / "tools" / "box2d_hexagon.py"


#: Where both timed processes keep their bytecode (empty: as the environment says).
PYCACHE: list[str] = []


def _env() -> dict[str, str]:
    """This checkout's assembly_sim, bytecode cached in ``PYCACHE`` (``_timing.checkout_env``
    says why)."""
    return checkout_env(PYCACHE[0] if PYCACHE else None)


#: CPU seconds (user + system) of the last ``_timed`` subprocess.
LAST_CPU: list[float] = [0.0]


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _timed(cmd: list[str]) -> tuple[float, str]:
    """Wall time [s] of a subprocess and its stdout; raises with its stderr if it fails.

    Its CPU time goes to ``LAST_CPU`` (printed beside the wall times: on a shared machine
    it moves less with the neighbours' load than the wall time does)."""
    cpu = _children_cpu()
    began = time.perf_counter()
    done = subprocess.run(cmd, cwd=ROOT, env=_env(), capture_output=True, text=True)
    wall = time.perf_counter() - began
    LAST_CPU[0] = _children_cpu() - cpu
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}")
    return wall, done.stdout


#: ``--set KEY=VALUE`` overrides of the bundled scenario (none: the demo as shipped).
SETS: list[str] = []


def _scenario() -> Any:
    sys.path.insert(0, str(ROOT))  # this checkout's assembly_sim, as the subprocesses
    import assembly_sim

    return assembly_sim.load(SCENARIO, SETS)


def project_run() -> dict[str, Any]:
    """The bundled hexagon as a whole ``assembly_sim run`` process."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "hexagon"
        sets = [arg for kv in SETS for arg in ("--set", kv)]
        wall, _ = _timed([sys.executable, "-m", "assembly_sim", "run", "assembly_hexagon",
                          "--out", str(out), *sets])
        summary = json.loads((out / "summary.json").read_text())
    return {"process_s": wall, "process_cpu_s": LAST_CPU[0],
            "run_s": float(summary["wall_seconds"]),
            "physics_steps": int(summary["physics_steps"]),
            "assembled": summary.get("assembly", {}).get("success")}


def project_constants() -> list[str]:
    """The port's flags for the bundled scenario's friction, radius, density, iterations,
    rate and wait rule (pymunk's one iteration count taken as Box2D's velocity iterations)."""
    p = _scenario().physics
    return ["--friction", repr(p.friction), "--radius", repr(p.robot_radius),
            "--density", repr(p.robot_density), "--iterations", str(p.iterations),
            "--hz", repr(1.0 / p.dt), "--wait", p.wait]


def port_run(preset: str, extra: list[str] | None = None) -> dict[str, Any]:
    """The port as a whole process; its JSON holds the control loop's own time."""
    wall, out = _timed([sys.executable, str(PORT), "--preset", preset, "--json", *(extra or [])])
    result = json.loads(out)
    return {"process_s": wall, "process_cpu_s": LAST_CPU[0], "run_s": float(result["wall_s"]),
            "physics_steps": int(result["physics_steps"]),
            "assembled": (result["assembly"] or {}).get("success")}


def bare_project(n_steps: int, joints: bool = True) -> float:
    """Seconds for ``n_steps`` of the project's world with no controller (``joints=False``:
    without its friction joints, to show what they cost)."""
    scenario = _scenario()  # puts this checkout on sys.path first
    from assembly_sim.physics.engine import physics_params
    from assembly_sim.physics.world import AssemblyLayout, AssemblyWorld

    p = scenario.physics
    layout = AssemblyLayout(box=tuple(p.box), part_starts=tuple(map(tuple, p.parts)))
    world = AssemblyWorld(physics_params(scenario), layout)
    if not joints:
        world.space.remove(*world.space.constraints)
    began = time.perf_counter()
    world.step(n_steps)
    return time.perf_counter() - began


def split_run() -> dict[str, float]:
    """The bundled run in this process: its control loop's time and the part of it inside
    chipmunk's step (``AssemblyWorld.step_seconds``); the rest is this package's Python."""
    scenario = _scenario()
    from assembly_sim.runtime.loop import Run

    with Run(scenario) as loop:
        loop.reset()
        began = time.perf_counter()
        loop.run_to_end()
        run_s = time.perf_counter() - began
        world = loop.setup.plant.world
        commands = loop.setup.plant.commands
    return {"run_s": run_s, "step_s": world.step_seconds, "outside_s": run_s - world.step_seconds,
            "outside_us_per_command": 1e6 * (run_s - world.step_seconds) / commands}


def startup_floor() -> float:
    """Seconds of a process that only starts Python and imports numpy and pymunk."""
    wall, _ = _timed([sys.executable, "-c", "import numpy, numpy.random, pymunk"])
    return wall


def bare_port(n_steps: int, sleep: bool) -> float:
    """Seconds for ``n_steps`` of the port's world at the project's constants."""
    import box2d_hexagon  # tools/ is on sys.path (see the top)

    p = _scenario().physics
    params = dataclasses.replace(
        box2d_hexagon.PRESETS["project"], friction=p.friction, robot_radius=p.robot_radius,
        robot_density=p.robot_density, velocity_iterations=p.iterations, hz=1.0 / p.dt,
        wait=p.wait, sleep=sleep)
    return box2d_hexagon.step_bare(params, n_steps)


def bench(repeat: int, bare_steps: int) -> dict[str, Any]:
    """Best-of-``repeat`` measurements of every row."""
    best: dict[str, dict[str, Any]] = {}

    cpu: dict[str, float] = {}

    def keep(key: str, row: dict[str, Any]) -> None:
        cpu[key] = min(cpu.get(key, float("inf")), row["process_cpu_s"])
        if key not in best or row["process_s"] < best[key]["process_s"]:
            best[key] = row

    bare = {"project": float("inf"), "project_no_joints": float("inf"),
            "port_nosleep": float("inf"), "port_sleep": float("inf")}
    split: dict[str, float] = {}
    startup = float("inf")
    constants = project_constants()
    if PYCACHE:  # untimed: fill the bytecode cache of both sides
        project_run()
        port_run("thesis")
    for _ in range(repeat):
        keep("project", project_run())
        keep("port_thesis", port_run("thesis"))
        keep("port_project", port_run("project", constants))
        bare["project"] = min(bare["project"], bare_project(bare_steps))
        bare["project_no_joints"] = min(bare["project_no_joints"],
                                        bare_project(bare_steps, joints=False))
        row = split_run()
        if not split or row["run_s"] < split["run_s"]:
            split = row
        startup = min(startup, startup_floor())
        bare["port_nosleep"] = min(bare["port_nosleep"], bare_port(bare_steps, False))
        bare["port_sleep"] = min(bare["port_sleep"], bare_port(bare_steps, True))
    for key, row in best.items():
        row["us_per_step"] = 1e6 * row["run_s"] / row["physics_steps"]
        row["process_cpu_s"] = cpu[key]  # the least CPU time of the repeats
    us = {key: 1e6 * value / bare_steps for key, value in bare.items()}
    proj, thesis, pp = best["project"], best["port_thesis"], best["port_project"]
    return {
        "runs": best,
        "bare_us_per_step": us,
        "bare_steps": bare_steps,
        "ratio_1a_process": proj["process_s"] / thesis["process_s"],
        "ratio_1a_process_cpu": proj["process_cpu_s"] / thesis["process_cpu_s"],
        "ratio_1b_run_per_step": proj["us_per_step"] / pp["us_per_step"],
        "ratio_bare_vs_nosleep": us["project"] / us["port_nosleep"],
        "ratio_bare_vs_sleep": us["project"] / us["port_sleep"],
        "split": split,
        "startup_s": startup,
        # the lowest 1a chipmunk allows here: Python, numpy and pymunk started, the
        # hexagon's steps taken, and nothing else (no control, no scenario, no output)
        "floor_1a": (startup + split["step_s"]) / thesis["process_s"],
    }


def table(result: dict[str, Any]) -> str:
    """The human-readable table of ``bench``'s result."""
    runs = result["runs"]
    names = {"project": "assembly_sim run assembly_hexagon",
             "port_thesis": "box2d port, thesis constants (F 50, r 1, rho 1)",
             "port_project": "box2d port, the scenario's constants"}
    lines = [f"{'case':<52} {'process s':>9} {'cpu s':>6} {'run s':>7} {'steps':>8} "
             f"{'us/step':>8} assembled"]
    for key, name in names.items():
        r = runs[key]
        lines.append(f"{name:<52} {r['process_s']:9.3f} {r['process_cpu_s']:6.3f} "
                     f"{r['run_s']:7.3f} {r['physics_steps']:8d} {r['us_per_step']:8.2f} "
                     f"{r['assembled']}")
    bare = result["bare_us_per_step"]
    lines.append(f"bare world, {result['bare_steps']} steps, no controller (us/step): project "
                 f"{bare['project']:.2f}, port sleep off {bare['port_nosleep']:.2f}, "
                 f"port sleep on {bare['port_sleep']:.2f}")
    split = result["split"]
    lines.append(f"project run in this process: {split['run_s']:.3f} s, of it in cpSpaceStep "
                 f"{split['step_s']:.3f} s, Python outside it {split['outside_s']:.3f} s "
                 f"({split['outside_us_per_command']:.1f} us per command); bare world without "
                 f"its friction joints {bare['project_no_joints']:.2f} us/step")
    lines.append(f"floor: python + numpy + pymunk started {result['startup_s']:.3f} s; with the "
                 f"run's cpSpaceStep time {result['floor_1a']:.2f}x the port(thesis) process")
    lines.append(f"1a  whole process, project / port(thesis):        "
                 f"{result['ratio_1a_process']:.2f}x  (must <= 1.0, aim <= 0.5); "
                 f"CPU time {result['ratio_1a_process_cpu']:.2f}x")
    lines.append(f"1b  run time per step, project / port(project):   "
                 f"{result['ratio_1b_run_per_step']:.2f}x  (must <= 1.0)")
    lines.append(f"    bare step, project / port(sleep off, on):     "
                 f"{result['ratio_bare_vs_nosleep']:.2f}x, {result['ratio_bare_vs_sleep']:.2f}x")
    if "bytecode_cache" in result:
        how = ("cached for both (temporary prefix, untimed warm-up)" if result["bytecode_cache"]
               else "as the environment has it")
        lines.append(f"    bytecode: {how}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="best of R (3)")
    parser.add_argument("--bare-steps", type=int, default=100_000, help="bare world steps")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a key of the bundled scenario, e.g. physics.wait=signed"
                        " (the port follows its friction, radius, density, iterations, rate"
                        " and wait rule)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--env-bytecode", action="store_true",
                        help="leave bytecode caching as the environment has it (by default both"
                        " processes cache it in a temporary directory after an untimed run)")
    args = parser.parse_args(argv)
    SETS[:] = args.set
    try:
        import Box2D  # noqa: F401
    except ImportError:
        print("bench_physics_vs_box2d: skipped, the Box2D package (pybox2d) is not installed")
        return 0
    with tempfile.TemporaryDirectory() as cache:
        PYCACHE[:] = [] if args.env_bytecode else [cache]
        result = bench(max(1, args.repeat), max(1, args.bare_steps))
        result["bytecode_cache"] = not args.env_bytecode
    print(json.dumps(result) if args.json else table(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
