"""Measure how far final poses move run-to-run, under ULP-sized perturbations and seed to seed.

This is how the golden tolerances in tests/goldens/ were chosen (see the README):

* run-to-run: the same scenario and seed twice (must be exactly 0);
* perturbed: physics numbers changed by a relative 1e-12, a stand-in for the last-bit
  differences another CPU, compiler or pymunk build may make;
* seed-to-seed: the seeds' spread with ``physics.impulse_noise`` on, the size of a change
  that a regression check must notice.

Usage: python tools/golden_spread.py [SCENARIO] [--seeds 10] [--noise 0.05]
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from assembly_sim import load, run


def final(args: tuple[str, tuple[str, ...]]) -> tuple[np.ndarray, np.ndarray]:
    path, overrides = args
    s = run(load(path, overrides)).summary
    return np.array(s["parts_final"]), np.array(s["robots_final"])


def deviation(a: np.ndarray, b: np.ndarray, period: float) -> tuple[float, float]:
    """Largest per-coordinate position difference and largest angle difference [deg]."""
    pos = float(np.abs(a[:, :2] - b[:, :2]).max())
    d = np.degrees(a[:, 2] - b[:, 2])
    ang = float(np.abs((d + period / 2) % period - period / 2).max())
    return pos, ang


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="scenarios/assembly_hexagon.toml")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--noise", type=float, default=0.05)
    args = ap.parse_args()
    base = load(args.scenario)
    p = base.physics
    jobs = {
        "again": (),
        "friction*(1+1e-12)": (f"physics.friction={p.friction * (1 + 1e-12)!r}",),
        "friction*(1-1e-12)": (f"physics.friction={p.friction * (1 - 1e-12)!r}",),
        "translate_gain*(1+1e-12)": (
            f"physics.translate_gain={p.translate_gain * (1 + 1e-12)!r}",),
    }
    seeds = [(f"seed={k}", f"physics.impulse_noise={args.noise}") for k in range(args.seeds)]
    work = [(args.scenario, ())] + [(args.scenario, o) for o in jobs.values()]
    work += [(args.scenario, o) for o in seeds]
    with ProcessPoolExecutor(2) as pool:
        results = list(pool.map(final, work))
    ref_parts, ref_robots = results[0]
    print(f"{'case':<28}{'part pos':>10}{'part deg':>10}{'robot pos':>11}{'robot deg':>11}")
    for name, (parts, robots) in zip(jobs, results[1:1 + len(jobs)], strict=True):
        pp, pa = deviation(parts, ref_parts, 180.0)
        rp, ra = deviation(robots, ref_robots, 360.0)
        print(f"{name:<28}{pp:>10.2e}{pa:>10.2e}{rp:>11.2e}{ra:>11.2e}")
    noisy = results[1 + len(jobs):]
    spread = np.array([
        (*deviation(parts, ref_parts, 180.0), *deviation(robots, ref_robots, 360.0))
        for parts, robots in noisy
    ])
    for label, row in (("seeds: median", np.median(spread, axis=0)),
                       ("seeds: min", spread.min(axis=0)), ("seeds: max", spread.max(axis=0))):
        print(f"{label:<28}{row[0]:>10.3f}{row[1]:>10.3f}{row[2]:>11.3f}{row[3]:>11.3f}")
    print(f"({args.seeds} seeds at impulse_noise={args.noise}, each against the noise-free run;"
          f" angles of parts modulo 180 deg, robots modulo 360 deg)")
    assert math.isfinite(float(spread.max()))


if __name__ == "__main__":
    main()
