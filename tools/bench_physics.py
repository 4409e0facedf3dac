"""Benchmark the physics engine: the bundled hexagon scenario vs. the bare pymunk world.

Usage::

    .venv/bin/python tools/bench_physics.py [--scenario scenarios/assembly_hexagon.toml]
        [--steps N] [--repeat R] [--json]

Reports, best of ``--repeat``:

- ``run``: wall time of ``runner.run`` on the scenario (headless, as ``assembly-sim run``
  without ``--video``), its physics steps and physics steps per second;
- ``baseline``: the same world (same bodies, joints, parameters) stepped the same number
  of times with no controller, measured in the same process;
- ``overhead``: run / baseline wall time, i.e. what the policy, impulses, observation and
  recording cost on top of pymunk itself;
- whether the run imported matplotlib (it must not).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def bench(scenario_path: Path, steps: int | None, repeat: int) -> dict[str, object]:
    from assembly_sim.config.scenario import load, with_changes
    from assembly_sim.physics import AssemblyLayout, AssemblyWorld
    from assembly_sim.physics.engine import physics_params
    from assembly_sim.runtime.loop import run

    scenario = load(scenario_path)
    if steps is not None:
        scenario = with_changes(scenario, steps=steps)
    run_wall, summary = float("inf"), {}
    for _ in range(repeat):
        began = time.perf_counter()
        summary = run(scenario).summary
        run_wall = min(run_wall, time.perf_counter() - began)
    physics_steps = int(summary["physics_steps"])
    matplotlib_loaded = "matplotlib" in sys.modules

    p = scenario.physics
    layout = AssemblyLayout(box=tuple(p.box), part_starts=tuple(map(tuple, p.parts)))
    base_wall = float("inf")
    for _ in range(repeat):
        world = AssemblyWorld(physics_params(scenario), layout)
        began = time.perf_counter()
        world.step(physics_steps)
        base_wall = min(base_wall, time.perf_counter() - began)
    return {
        "scenario": scenario.name,
        "control_steps": scenario.steps,
        "physics_steps": physics_steps,
        "sim_time_s": summary["sim_time"],
        "run_wall_s": round(run_wall, 3),
        "run_steps_per_s": round(physics_steps / run_wall),
        "baseline_wall_s": round(base_wall, 3),
        "baseline_steps_per_s": round(physics_steps / base_wall),
        "overhead": round(run_wall / base_wall, 3),
        "assembly_success": summary.get("assembly", {}).get("success"),
        "matplotlib_imported": matplotlib_loaded,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--scenario", type=Path, default=ROOT / "scenarios" / "assembly_hexagon.toml"
    )
    parser.add_argument("--steps", type=int, help="override the control steps")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    result = bench(args.scenario, args.steps, max(1, args.repeat))
    if args.json:
        print(json.dumps(result))
    else:
        width = max(map(len, result))
        for key, value in result.items():
            print(f"{key:<{width}}  {value}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
