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
import time

import numpy as np

from assembly_sim.control.ensemble import EnsemblePolicy, Observation
from assembly_sim.core.commands import Translate, Turn
from assembly_sim.goals.formations import word
from assembly_sim.kinematic.ensemble import KinematicEnsemble, OdometryNoise

ALPHA = 1e-3


def baseline(start, goal, eps, steps, rng):
    """ApplyControlLaw, transliterated: the straightforward numpy step."""
    s = np.column_stack([start, np.zeros(len(start))])
    n, r1, a = len(s), math.pi / 2, ALPHA
    for _ in range(steps):
        u2 = r1 - math.sqrt(a * r1**2) * rng.standard_normal(n)
        s[:, 2] = s[:, 2] + eps * u2
        u1 = -math.sqrt(a * r1**2) * rng.standard_normal(n)
        s[:, 0] = s[:, 0] + u1 * eps * np.cos(s[:, 2])
        s[:, 1] = s[:, 1] + u1 * eps * np.sin(s[:, 2])
        trans = -np.sum((1 / eps) * ((s[:, 0] - goal[:, 0]) * np.cos(s[:, 2])
                                     + (s[:, 1] - goal[:, 1]) * np.sin(s[:, 2]))) / n
        trans = np.sign(trans) * min(20.0, abs(trans))
        s[:, 2] = s[:, 2] + eps * (-math.sqrt(a * trans**2) * rng.standard_normal(n))
        u1 = trans - math.sqrt(a * trans**2) * rng.standard_normal(n)
        s[:, 0] = s[:, 0] + u1 * eps * np.cos(s[:, 2])
        s[:, 1] = s[:, 1] + u1 * eps * np.sin(s[:, 2])
        s[:, 2] = s[:, 2] + eps * (-math.sqrt(a * trans**2) * rng.standard_normal(n))
    return s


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
