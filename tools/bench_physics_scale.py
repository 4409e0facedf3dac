"""Physics at scale (issue 10, targets 7 and 8): swarm_clearing from 10 to 1000 robots.

Usage::

    .venv/bin/python tools/bench_physics_scale.py [--robots 10 30 100 300 1000] [--steps 50]
        [--sleep both|on|off] [--repeat R] [--png docs/img/perf_physics.png] [--json]

For each robot count the bundled ``swarm_clearing`` scenario (120 diamonds in a 400 x 240
box, the start grid keeps its area, so fewer robots stand further apart) runs headless
through the public ``Run`` loop, and this prints:

- ``build s``: building the world (not part of the targets);
- ``run s``: the control loop plus the result (policy, impulses, pose reads, recording,
  summary), and ``in step s``, the part of it spent inside chipmunk's ``cpSpaceStep``;
- ``outside``: ``1 - in step / run``, **target 7: <= 25 % at 1000 robots**;
- ``us/step``: time per physics step, and ``ratio``: its growth against the smallest
  count's, next to the robot ratio. **Target 8: from 100 to 1000 robots the step time
  grows no worse than linearly** (ratio <= 10).

Each count runs twice: as bundled (``physics.sleep_time = 0.5``: chipmunk skips resting
bodies) and with every body awake (``sleep_time = inf``). Sleeping is faster at every
count, but more robots wake more of the 120 parts, so its curve mixes the engine's
scaling with a growing workload; the awake curve is the engine's own scaling.

``--png`` writes the scaling curve (time per physics step against robots, log-log, with
a line of slope 1 through the 100-robot point for reference; needs matplotlib).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


def measure(robots: int, steps: int, sleep: bool) -> dict[str, Any]:
    """One headless run of swarm_clearing with ``robots`` robots and ``steps`` control steps
    (``sleep``: as bundled, resting bodies sleep; else every body stays awake)."""
    sys.path.insert(0, str(ROOT))  # this checkout's assembly_sim
    import assembly_sim
    from assembly_sim.runtime.loop import Run

    changes: dict[str, Any] = {"robots.count": robots, "steps": steps}
    if not sleep:
        changes["physics.sleep_time"] = math.inf
    scenario = assembly_sim.load("swarm_clearing", changes)
    began = time.perf_counter()
    run = Run(scenario)
    run.reset()
    build = time.perf_counter() - began
    began = time.perf_counter()
    for _ in run:
        pass
    summary = run.result().summary
    wall = time.perf_counter() - began
    world = run.setup.plant.world  # type: ignore[union-attr]
    run.close()
    physics_steps = int(summary["physics_steps"])
    inside = float(world.step_seconds)
    return {
        "robots": robots, "sleep": sleep, "parts": len(scenario.physics.parts),
        "control_steps": steps,
        "physics_steps": physics_steps, "build_s": build, "run_s": wall, "in_step_s": inside,
        "outside": 1.0 - inside / wall, "us_per_step": 1e6 * inside / max(physics_steps, 1),
        "final_error": float(summary["final_error"]),
    }


def table(rows: list[dict[str, Any]]) -> str:
    lines = [f"{'sleep':>5} {'robots':>6} {'phys steps':>10} {'build s':>8} {'run s':>7} "
             f"{'in step s':>9} {'outside':>7} {'us/step':>8} {'ratio':>6} {'robots x':>8}"]
    verdicts = []
    for sleep in (True, False):
        group = [r for r in rows if r["sleep"] is sleep]
        if not group:
            continue
        base = group[0]
        for r in group:
            lines.append(
                f"{'on' if sleep else 'off':>5} {r['robots']:>6} {r['physics_steps']:>10} "
                f"{r['build_s']:>8.3f} {r['run_s']:>7.3f} {r['in_step_s']:>9.3f} "
                f"{100 * r['outside']:>6.1f}% {r['us_per_step']:>8.1f} "
                f"{r['us_per_step'] / base['us_per_step']:>6.2f} "
                f"{r['robots'] / base['robots']:>8.1f}")
        by_n = {r["robots"]: r for r in group}
        label = "as bundled (sleeping)" if sleep else "every body awake"
        if 1000 in by_n:
            verdicts.append(f"7  {label}: time outside cpSpaceStep at 1000 robots "
                            f"{100 * by_n[1000]['outside']:.1f} %  (must <= 25 %)")
        if 100 in by_n and 1000 in by_n:
            growth = by_n[1000]["us_per_step"] / by_n[100]["us_per_step"]
            verdicts.append(f"8  {label}: step time 100 -> 1000 robots x{growth:.2f} for x10 "
                            "robots  (must <= 10, no worse than linear)")
    return "\n".join(lines + verdicts)


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    """The scaling curve as a PNG (matplotlib imported only here)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.0, 4.0), dpi=120)
    for sleep, style in ((True, "o-"), (False, "s-")):
        group = [r for r in rows if r["sleep"] is sleep]
        if not group:
            continue
        n = [r["robots"] for r in group]
        us = [r["us_per_step"] for r in group]
        label = "as bundled (resting bodies sleep)" if sleep else "every body awake"
        ax.loglog(n, us, style, label=label)
        for r in group:
            ax.annotate(f"{100 * r['outside']:.0f} %", (r["robots"], r["us_per_step"]),
                        textcoords="offset points", xytext=(5, -10), fontsize=7)
        ref = next((r for r in group if r["robots"] == 100), group[0])
        if not sleep or len(rows) == len(group):
            ax.loglog(n, [ref["us_per_step"] * k / ref["robots"] for k in n], "--",
                      color="0.6", label="linear in robots (through 100)")
    ax.set_xlabel("robots (120 diamonds, 400 x 240 box)")
    ax.set_ylabel("time per physics step [us]")
    ax.set_title("swarm_clearing: time per physics step (labels: time outside it)",
                 fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[10, 30, 100, 300, 1000])
    parser.add_argument("--steps", type=int, default=50, help="control steps per run (50)")
    parser.add_argument("--repeat", type=int, default=1, help="best of R runs per count (1)")
    parser.add_argument("--png", type=Path, help="write the scaling curve here")
    parser.add_argument("--sleep", choices=("both", "on", "off"), default="both",
                        help="as bundled (on), every body awake (off), or both (default)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    modes = {"both": (True, False), "on": (True,), "off": (False,)}[args.sleep]
    rows = []
    for sleep in modes:
        for n in sorted(set(args.robots)):
            runs = [measure(n, args.steps, sleep) for _ in range(max(1, args.repeat))]
            rows.append(min(runs, key=lambda r: r["in_step_s"]))
    print(json.dumps(rows) if args.json else table(rows))
    if args.png is not None:
        plot(rows, args.png)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
