"""Benchmark the kinematic engine against a straightforward numpy step, in one process.

The baseline is the thesis' ``ApplyControlLaw`` written plainly in numpy (one (n, 3) state
array, every noise term drawn every stage). The engine is assembly_sim's run loop: policy
-> Turn/Translate -> KinematicEnsemble. Both run the same ROBOTICS -> ILLINOIS task with
the same noise; the batch rows advance B independent ensembles in one call.

Prints robot-steps per second of each and the ratio engine / baseline. Usage:

    python tools/bench_kinematic.py [--steps 2000] [--big 1000000]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from assembly_sim.control.ensemble import EnsemblePolicy, Observation
from assembly_sim.core.commands import Translate, Turn
from assembly_sim.goals.formations import word
from assembly_sim.kinematic.ensemble import KinematicEnsemble, OdometryNoise

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_kinematic_fast import ALPHA  # noqa: E402
from bench_kinematic_fast import baseline as _baseline  # noqa: E402


def baseline(start, goal, eps, steps, rng):
    """ApplyControlLaw, transliterated: the straightforward numpy step (the one of
    ``tools/bench_kinematic_fast.py``, all four alphas ``ALPHA``), from headings 0."""
    return _baseline(start[:, 0], start[:, 1], np.zeros(len(start)), eps, goal[:, 0],
                     goal[:, 1], steps, [ALPHA] * 4, rng)


def engine(start, goal, eps, steps, rng, batch=()):
    shape = (*batch, len(start))
    x = np.broadcast_to(start[:, 0], shape)
    y = np.broadcast_to(start[:, 1], shape)
    plant = KinematicEnsemble(x, y, np.zeros(shape), eps, OdometryNoise(*[ALPHA] * 4), rng)
    policy = EnsemblePolicy(eps, saturation=20.0)
    gx, gy = goal[:, 0], goal[:, 1]
    for _ in range(steps):
        plant.execute(Turn(math.pi / 2))
        u = policy.translation(Observation(plant.x, plant.y, plant.theta, gx, gy))
        plant.execute(Translate(u))
    return plant


def timed(fn, *args, **kw):
    began = time.perf_counter()
    fn(*args, **kw)
    return time.perf_counter() - began


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--big", type=int, default=1_000_000, help="robots in the large case")
    ap.add_argument("--batch", type=int, default=64, help="ensembles advanced together")
    args = ap.parse_args()
    print(f"{'case':<34}{'baseline r-steps/s':>20}{'engine r-steps/s':>18}{'ratio':>8}")
    cases = [(120, args.steps, ()), (120, args.steps // 4, (args.batch,)),
             (args.big, max(2, args.steps // 200), ())]
    for n, steps, batch in cases:
        start = word("ROBOTICS", n, (200.0, 120.0), 400.0)
        goal = word("ILLINOIS", n, (200.0, 120.0), 400.0)
        eps = np.linspace(0.5, 1.5, n)
        reps = int(np.prod(batch)) if batch else 1
        t_base = timed(baseline, start, goal, eps, steps, np.random.default_rng(0)) * reps
        t_eng = timed(engine, start, goal, eps, steps, np.random.default_rng(0), batch)
        work = n * steps * reps
        label = f"n={n:,} x {reps} ensemble(s), {steps} steps"
        print(f"{label:<34}{work / t_base:>20,.0f}{work / t_eng:>18,.0f}{t_base / t_eng:>8.2f}")
    print("(baseline batch time = one ensemble's time x B: it has no batch axis)")


if __name__ == "__main__":
    main()
