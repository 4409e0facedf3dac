"""What chipmunk itself offers for target 8 (issue 10): its step time from 100 to 1000 bodies.

Usage::

    .venv/bin/python tools/probe_chipmunk_scaling.py [--bodies 100 1000] [--steps 1500]
        [--rounds 3] [--json]

A raw pymunk world, no assembly_sim in it, so that only chipmunk is measured: n discs of
radius 1 in a square grid 2.1 apart, in a box just around the grid (so the density
stays the same at every n), each tied to the static body by the project's
top-down friction joints (a pivot and a gear joint, ``max_bias = 0``, ``max_force`` 1.5,
as ``physics.world`` adds them), 10 solver iterations, 60 Hz, and every 50 steps one
random impulse per disc (a fixed seed), so that the discs keep moving and touching as
the swarm's robots do. Each variant is one knob pymunk exposes:

- ``tree``: as the project runs it (chipmunk's bounding-box tree, one thread);
- ``hash_2``, ``hash_4``: ``Space.use_spatial_hash`` with cells of 2 and 4 units, 4 cells
  per body;
- ``random_order``: the discs created in a shuffled order instead of row by row (does
  the memory layout of chipmunk's bodies, shapes and joints matter?);
- ``threads_2``: ``Space(threaded=True)`` with ``threads = 2``, chipmunk's "hasty"
  solver, stepped by its own ``Space.step``.

Printed per variant and size: the process CPU time per step (all threads) and the wall
time per step, the steps alone, medians over ``--rounds`` interleaved rounds (see
``probe``); the growth from the smallest to the largest size; colliding pairs per disc
(the work per body, which should not grow); and whether all the runs ended with
bit-identical body positions (the project's determinism rule: a variant that is not
deterministic cannot be used, whatever its speed).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import random
import statistics
import struct
import time
from collections.abc import Callable
from typing import Any

import pymunk

RADIUS, SPACING, FRICTION, HZ, KICK_EVERY = 1.0, 2.1, 1.5, 60.0, 50


def build(n: int, variant: str) -> tuple[pymunk.Space, list[pymunk.Body]]:
    """The probe world of ``n`` discs for ``variant``."""
    space = pymunk.Space(threaded=variant == "threads_2")
    if variant == "threads_2":
        space.threads = 2
    space.iterations = 10
    if variant.startswith("hash_"):
        space.use_spatial_hash(float(variant.removeprefix("hash_")), 4 * n)
    side = int(n ** 0.5) + 1
    order = list(range(n))
    if variant == "random_order":
        random.Random(1).shuffle(order)
    bodies = []
    for i in order:
        body = pymunk.Body(1.0, 1.0)
        body.position = (SPACING * (i % side), SPACING * (i // side))
        pivot = pymunk.PivotJoint(space.static_body, body, (0.0, 0.0), (0.0, 0.0))
        gear = pymunk.GearJoint(space.static_body, body, 0.0, 1.0)
        for joint in (pivot, gear):
            joint.max_bias, joint.max_force = 0.0, FRICTION
        space.add(body, pymunk.Circle(body, RADIUS), pivot, gear)
        bodies.append(body)
    # a box around the grid keeps the density: the discs cannot drift apart
    lo, hi = -SPACING / 2, SPACING * (side - 0.5)
    corners = [(lo, lo), (hi, lo), (hi, hi), (lo, hi)]
    for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
        space.add(pymunk.Segment(space.static_body, a, b, 0.0))
    bodies.sort(key=lambda b: (b.position.y, b.position.x))  # the same kicks in any order
    return space, bodies


def one_run(n: int, variant: str, steps: int) -> tuple[float, float, float, str]:
    """Process CPU and wall seconds per step (the steps alone, not the kicks), contacts per
    disc (mean over the kicks) and a digest of the final positions."""
    space, bodies = build(n, variant)
    kicks = random.Random(5)
    step: Callable[[float], None] = space.step
    cpu = wall = 0.0
    contacts = 0
    for j in range(0, steps, KICK_EVERY):
        for body in bodies:
            body.apply_impulse_at_local_point((kicks.uniform(-3, 3), kicks.uniform(-3, 3)))
        cpu_began, wall_began = time.process_time(), time.perf_counter()
        for _ in range(min(KICK_EVERY, steps - j)):
            step(1.0 / HZ)
        cpu += time.process_time() - cpu_began
        wall += time.perf_counter() - wall_began
        contacts += len(space._get_arbiters())
    digest = hashlib.sha256(b"".join(struct.pack("<dd", *b.position) for b in bodies))
    kicks_done = -(-steps // KICK_EVERY)
    return cpu / steps, wall / steps, contacts / kicks_done / n, digest.hexdigest()


VARIANTS = ("tree", "hash_2", "hash_4", "random_order", "threads_2")


def probe(sizes: list[int], steps: int, verbose: bool, rounds: int = 3) -> dict[str, Any]:
    """Every variant at every size: the JSON that ``--json`` prints.

    ``rounds`` rounds each run every variant at every size in turn, so that a noisy
    neighbour hits them alike; below 1000 bodies a round runs a size 1000 / n times, so
    that each size gets as much stepping (the 100-disc runs are short: one alone is at
    the mercy of a single interruption). Per (variant, size): the median of all its runs.
    """
    runs: dict[tuple[str, int], list[tuple[float, float, float, str]]] = {}
    for _ in range(rounds):
        for variant in VARIANTS:
            for n in sizes:
                for _ in range(max(1, round(1000 / n))):
                    runs.setdefault((variant, n), []).append(one_run(n, variant, steps))
    if verbose:
        print(f"{'variant':>12} {'bodies':>6} {'cpu us/step':>11} {'wall us/step':>12} "
              f"{'growth':>6} {'contacts':>8} deterministic")
    out: dict[str, Any] = {"bodies": sizes, "steps": steps, "rounds": rounds, "variants": {}}
    for variant in VARIANTS:
        rows = []
        for n in sizes:
            got = runs[(variant, n)]
            rows.append({"bodies": n, "runs": len(got),
                         "cpu_us": 1e6 * statistics.median(r[0] for r in got),
                         "wall_us": 1e6 * statistics.median(r[1] for r in got),
                         "contacts_per_body": got[0][2],
                         "deterministic": len({r[3] for r in got}) == 1})
            row = rows[-1]
            if verbose:
                print(f"{variant:>12} {n:6d} {row['cpu_us']:11.1f} {row['wall_us']:12.1f} "
                      f"{row['cpu_us'] / rows[0]['cpu_us']:6.2f} "
                      f"{row['contacts_per_body']:8.2f} "
                      f"{'yes' if row['deterministic'] else 'NO'}", flush=True)
        cpu = {row["bodies"]: row["cpu_us"] for row in rows}
        out["variants"][variant] = {
            "rows": rows, "growth": rows[-1]["cpu_us"] / rows[0]["cpu_us"],
            "deterministic": all(r["deterministic"] for r in rows)}
        if 100 in cpu and 1000 in cpu:  # target 8's range
            out["variants"][variant]["growth_100_1000"] = cpu[1000] / cpu[100]
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bodies", type=int, nargs="+", default=[100, 1000])
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--json", action="store_true", help="print one JSON line only")
    args = parser.parse_args(argv)
    result = probe(args.bodies, args.steps, verbose=not args.json, rounds=args.rounds)
    if args.json:
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
