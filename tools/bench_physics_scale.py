"""Physics at scale (issue 10, targets 7 and 8): swarm_clearing from 10 to 1000 robots.

Usage::

    .venv/bin/python tools/bench_physics_scale.py [--robots 10 30 100 300 1000] [--steps 50]
        [--scaling both|density|box] [--sleep on|off|both] [--repeat R]
        [--png docs/img/perf_physics.png] [--json]

Two ways to scale the bundled ``swarm_clearing`` (120 diamonds in 10 rows, a 400 x 240
box, 1000 robots in a 60 x 200 start grid), both the bundled scenario at 1000 robots:

- ``density`` (the definition of target 8): **the same robot density**. A user who scales
  a swarm gives the larger swarm a larger field: the robots keep their spacing, and each
  robot has as many parts ahead of it. The world keeps k = n / 100 of the 10 rows of
  diamonds (at least one), the box is 22 k + 20 high, and the start grid (200 n / 1000
  high) and the goal strip are centred in it; the crossing (400 wide) is the same, so
  every count takes as many physics steps.
- ``box``: **the same box**: 120 diamonds and the 60 x 200 start grid at any n, so more
  robots stand closer (3.3 x 3.6 apart at 1000, 10 x 11 at 100): the robots crowd, touch
  each other and the parts more often (contacts per robot grow), and with sleeping
  bodies they wake more of the 120 parts. Its curve mixes the engine's scaling with a
  workload that grows faster than n; it is printed beside the first.

Each run is headless through the public ``Run`` loop, and this prints:

- ``us/step``: CPU time per physics step inside chipmunk's ``cpSpaceStep`` (the thread's
  CPU time, so that other processes on a shared machine inflate it less than wall time;
  ``wall``: the same in wall time), and ``ratio``: its growth against the smallest
  count's, next to the robot ratio. **Target 8: from 100 to 1000 robots the step time
  grows no worse than linearly** (ratio <= 10);
- ``outside``: the part of the run's CPU time outside ``cpSpaceStep`` (the control loop,
  impulses, pose reads, recording, the summary), **target 7: <= 25 % at 1000 robots**;
- ``contacts``: colliding pairs per robot (mean over the control steps) and ``awake``:
  parts awake (mean), which is what the work per step grows with.

Timing: ``--repeat`` rounds (default 3), each running every count once in turn, so a
noisy neighbour hits all counts alike; every run's time is kept and the **median** is
shown. Sleeping (``physics.sleep_time = 0.5``, as bundled: chipmunk skips resting
bodies) and every body awake (``sleep_time = inf``) are both measured by default.

``--png`` writes the scaling curves (time per physics step against robots, log-log, with
a line of slope 1 through the 100-robot point; needs matplotlib).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "scenarios" / "swarm_clearing.toml"
#: the bundled world's rows of diamonds: row j at y = 20 + 22 j, 10 of them in a 240 box
ROWS, ROW_Y0, ROW_GAP = 10, 20.0, 22.0


def same_density(robots: int) -> dict[str, Any]:
    """Scenario changes for ``robots`` at the bundled robot density (``density`` scaling).

    k = robots / 100 of the 10 rows of diamonds (1 to 10), a box 22 k + 20 high, the start
    grid 200 robots / 1000 high and the goal strip centred in it; 1000 robots: the bundled
    world.
    """
    parts = tomllib.loads(SCENARIO.read_text())["physics"]["parts"]
    k = max(1, min(ROWS, round(robots / 100)))
    height = ROW_GAP * k + ROW_Y0
    return {"physics.box": [0.0, 0.0, 400.0, height],
            "physics.parts": [q for q in parts if q[1] < ROW_Y0 + ROW_GAP * (k - 0.5)],
            "start.center": [40.0, height / 2], "start.height": 200.0 * robots / 1000,
            "goal.center": [385.0, height / 2], "goal.height": height - 20.0}


def measure(robots: int, steps: int, sleep: bool, scaling: str) -> dict[str, Any]:
    """One headless run of swarm_clearing with ``robots`` robots and ``steps`` control steps
    (``sleep``: as bundled, resting bodies sleep; else every body stays awake; ``scaling``:
    ``density`` or ``box``, see the module docstring)."""
    sys.path.insert(0, str(ROOT))  # this checkout's assembly_sim
    import assembly_sim
    from assembly_sim.runtime.loop import Run

    changes: dict[str, Any] = {"robots.count": robots, "steps": steps}
    if scaling == "density":
        changes.update(same_density(robots))
    if not sleep:
        changes["physics.sleep_time"] = math.inf
    scenario = assembly_sim.load("swarm_clearing", changes)
    began = time.perf_counter()
    run = Run(scenario)
    run.reset()
    build = time.perf_counter() - began
    world = run.setup.plant.world  # type: ignore[union-attr]
    inner, cpu = world.step, [0.0]

    def step(n: int = 1) -> None:  # the thread's CPU time inside the physics steps
        t = time.thread_time()
        inner(n)
        cpu[0] += time.thread_time() - t

    world.step = step  # type: ignore[method-assign]
    space, parts = world.space, world.parts
    contacts = awake = samples = 0
    cpu_began, began = time.thread_time(), time.perf_counter()
    for _ in run:
        contacts += len(space._get_arbiters())  # ~1 % of a run: once per control step
        awake += sum(not b.is_sleeping for b in parts)
        samples += 1
    summary = run.result().summary
    wall, run_cpu = time.perf_counter() - began, time.thread_time() - cpu_began
    run.close()
    physics_steps = max(int(summary["physics_steps"]), 1)
    return {
        "robots": robots, "sleep": sleep, "scaling": scaling, "parts": len(parts),
        "control_steps": steps, "physics_steps": physics_steps, "build_s": build,
        "run_s": wall, "run_cpu_s": run_cpu, "in_step_s": float(world.step_seconds),
        "in_step_cpu_s": cpu[0], "outside": 1.0 - cpu[0] / run_cpu,
        "outside_wall": 1.0 - float(world.step_seconds) / wall,
        "us_per_step": 1e6 * cpu[0] / physics_steps,
        "wall_us_per_step": 1e6 * float(world.step_seconds) / physics_steps,
        "contacts_per_robot": contacts / max(samples, 1) / robots,
        "awake_parts": awake / max(samples, 1), "final_error": float(summary["final_error"]),
    }


def median_row(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The runs of one configuration: their medians, with every run's step time kept."""
    row = dict(runs[0])
    for key in ("build_s", "run_s", "run_cpu_s", "in_step_s", "in_step_cpu_s", "outside",
                "outside_wall", "us_per_step", "wall_us_per_step"):
        row[key] = statistics.median(r[key] for r in runs)
    row["us_per_step_runs"] = [r["us_per_step"] for r in runs]
    return row


def curve_key(scaling: str, sleep: bool) -> str:
    """``density_sleep``, ``density_awake``, ``box_sleep`` or ``box_awake`` (--json keys)."""
    return f"{scaling}_{'sleep' if sleep else 'awake'}"


def _label(scaling: str, sleep: bool) -> str:
    what = "same density" if scaling == "density" else "same box"
    return f"{what}, {'sleeping (as bundled)' if sleep else 'every body awake'}"


def verdicts(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Targets 7 and 8 for each curve that has the counts they need."""
    out = []
    for scaling, sleep in {(r["scaling"], r["sleep"]) for r in rows}:
        by_n = {r["robots"]: r for r in rows if r["scaling"] == scaling and r["sleep"] is sleep}
        v: dict[str, Any] = {"scaling": scaling, "sleep": sleep}
        if 1000 in by_n:
            v["outside_1000"] = by_n[1000]["outside"]
        if 100 in by_n and 1000 in by_n:
            v["growth_100_1000"] = by_n[1000]["us_per_step"] / by_n[100]["us_per_step"]
            v["growth_runs"] = [b / a for a, b in zip(by_n[100]["us_per_step_runs"],
                                                      by_n[1000]["us_per_step_runs"],
                                                      strict=False)]
        out.append(v)
    return sorted(out, key=lambda v: (v["scaling"] != "density", not v["sleep"]))


def table(rows: list[dict[str, Any]]) -> str:
    lines = [f"{'scaling':>8} {'sleep':>5} {'robots':>6} {'parts':>5} {'phys st':>7} "
             f"{'run s':>6} {'outside':>7} {'us/step':>8} {'wall':>7} {'ratio':>6} "
             f"{'robots x':>8} {'contacts':>8} {'awake':>5}"]
    for scaling in ("density", "box"):
        for sleep in (True, False):
            group = [r for r in rows if r["scaling"] == scaling and r["sleep"] is sleep]
            if not group:
                continue
            base = group[0]
            for r in group:
                lines.append(
                    f"{scaling:>8} {'on' if sleep else 'off':>5} {r['robots']:>6} "
                    f"{r['parts']:>5} {r['physics_steps']:>7} {r['run_s']:>6.2f} "
                    f"{100 * r['outside']:>6.1f}% {r['us_per_step']:>8.1f} "
                    f"{r['wall_us_per_step']:>7.1f} "
                    f"{r['us_per_step'] / base['us_per_step']:>6.2f} "
                    f"{r['robots'] / base['robots']:>8.1f} {r['contacts_per_robot']:>8.2f} "
                    f"{r['awake_parts']:>5.0f}")
    for v in verdicts(rows):
        label = _label(v["scaling"], v["sleep"])
        if "outside_1000" in v:
            lines.append(f"7  {label}: CPU time outside cpSpaceStep at 1000 robots "
                         f"{100 * v['outside_1000']:.1f} %  (must <= 25 %)")
        if "growth_100_1000" in v:
            each = ", ".join(f"{g:.2f}" for g in v["growth_runs"])
            lines.append(f"8  {label}: step time 100 -> 1000 robots x{v['growth_100_1000']:.2f}"
                         f" for x10 robots (medians; round by round {each})  (must <= 10)")
    return "\n".join(lines)


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    """The scaling curves as a PNG (matplotlib imported only here)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    styles = {("density", True): "o-", ("density", False): "s-", ("box", True): "o--",
              ("box", False): "s--"}
    ref = None
    for (scaling, sleep), style in styles.items():
        group = [r for r in rows if r["scaling"] == scaling and r["sleep"] is sleep]
        if not group:
            continue
        n = [r["robots"] for r in group]
        ax.loglog(n, [r["us_per_step"] for r in group], style, label=_label(scaling, sleep))
        if ref is None:
            ref = (n, next((r for r in group if r["robots"] == 100), group[0]))
    if ref is not None:
        n, r100 = ref
        ax.loglog(n, [r100["us_per_step"] * k / r100["robots"] for k in n], ":", color="0.5",
                  label="linear in robots (through 100)")
    ax.set_xlabel("robots (swarm_clearing; 1000: the bundled 120 diamonds, 400 x 240 box)")
    ax.set_ylabel("CPU time per physics step [us]")
    ax.set_title("swarm_clearing: time per physics step, medians", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[10, 30, 100, 300, 1000])
    parser.add_argument("--steps", type=int, default=50, help="control steps per run (50)")
    parser.add_argument("--repeat", type=int, default=3,
                        help="rounds over all counts; medians are shown (3)")
    parser.add_argument("--png", type=Path, help="write the scaling curves here")
    parser.add_argument("--scaling", choices=("both", "density", "box"), default="both",
                        help="same robot density (target 8's), same box, or both (default)")
    parser.add_argument("--sleep", choices=("both", "on", "off"), default="both",
                        help="as bundled (on), every body awake (off), or both (default)")
    parser.add_argument("--json", action="store_true", help="print one JSON object, last")
    args = parser.parse_args(argv)
    sleeps = {"both": (True, False), "on": (True,), "off": (False,)}[args.sleep]
    scalings = {"both": ("density", "box"), "density": ("density",), "box": ("box",)}
    configs = [(sc, sl, n) for sc in scalings[args.scaling] for sl in sleeps
               for n in sorted(set(args.robots))]
    runs: dict[tuple, list[dict[str, Any]]] = {c: [] for c in configs}
    for _ in range(max(1, args.repeat)):  # round by round: load hits every count alike
        for scaling, sleep, n in configs:
            runs[(scaling, sleep, n)].append(measure(n, args.steps, sleep, scaling))
    rows = [median_row(runs[c]) for c in configs]
    print(table(rows))
    if args.png is not None:
        plot(rows, args.png)
    if args.json:
        curves: dict[str, list[dict[str, Any]]] = {}
        for r in rows:
            curves.setdefault(curve_key(r["scaling"], r["sleep"]), []).append(r)
        print(json.dumps({"repeat": args.repeat, "steps": args.steps, "curves": curves,
                          "verdicts": {curve_key(v["scaling"], v["sleep"]): v
                                       for v in verdicts(rows)}}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
