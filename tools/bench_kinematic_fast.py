"""Benchmark the fused kinematic fast path against plain numpy, in one process (issue 10).

The baseline is the thesis' ``ApplyControlLaw`` written plainly in numpy, one expression
per MATLAB line, as in ``tools/bench_kinematic.py``. The fast path is ``run_steps``: many
control steps of the core policy in one numba call. Both run the same task with all four
alphas at 1e-3 (saturation 20, 1/eps feedback) and record nothing the other does not
need; the fast path also records the error metrics at every 5th step (every step at 10^6),
as the runner would. Printed, each baseline and fast time taken in this run:

* target 2: 120 robots, marginal time per control step;
* target 4: 10^6 robots, marginal time per robot-step, 1 thread and all threads, beside
  the floor (the fast path's own random draws and trig alone, and the baseline's);
* target 3: 50 runs (10 seeds x 5 noise levels) x 120 robots x 10000 steps: 50 baseline
  runs one after another against one batched call;
* the JIT: cold (compiling, empty on-disk cache) and warm (loading the cache) first calls,
  each in a fresh process, and the peak RSS of a process running 10^6 robots x 10 steps.

With ``--scaling``, also the time per control step against n (10^2 .. 10^6) for the
baseline, the fast path and its floor, drawn into ``--png`` (docs/img/perf_kinematic.png).
The whole ``assembly-sim run`` process at 10^6 robots is ``tools/bench_kinematic_large.py``.
Usage::

    python tools/bench_kinematic_fast.py [--batch-steps 10000] [--skip-jit] [--scaling]
        [--png docs/img/perf_kinematic.png]
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

ALPHA = 1e-3
SATURATION = 20.0
HALF_PI = math.pi / 2


def fast_module():
    """The fast path: ``assembly_sim.kinematic.fast``."""
    from assembly_sim.kinematic import fast

    return fast


def baseline(x, y, theta, eps, gx, gy, steps, alphas, rng):
    """ApplyControlLaw (thesis Appendix A.1.2), transliterated: the straightforward numpy."""
    s = np.column_stack([x, y, theta])
    g = np.column_stack([gx, gy])
    n, r1 = len(s), HALF_PI
    a1, a2, a3, a4 = alphas
    for _ in range(steps):
        u2 = r1 - math.sqrt(a1 * r1**2) * rng.standard_normal(n)
        s[:, 2] = s[:, 2] + eps * u2
        u1 = -math.sqrt(a4 * r1**2) * rng.standard_normal(n)
        s[:, 0] = s[:, 0] + u1 * eps * np.cos(s[:, 2])
        s[:, 1] = s[:, 1] + u1 * eps * np.sin(s[:, 2])
        trans = -np.sum((1 / eps) * ((s[:, 0] - g[:, 0]) * np.cos(s[:, 2])
                                     + (s[:, 1] - g[:, 1]) * np.sin(s[:, 2]))) / n
        trans = np.sign(trans) * min(SATURATION, abs(trans))
        u2 = -math.sqrt(a2 * trans**2) * rng.standard_normal(n)
        s[:, 2] = s[:, 2] + eps * u2
        u1 = trans - math.sqrt(a3 * trans**2) * rng.standard_normal(n)
        s[:, 0] = s[:, 0] + u1 * eps * np.cos(s[:, 2])
        s[:, 1] = s[:, 1] + u1 * eps * np.sin(s[:, 2])
        u3 = -math.sqrt(a2 * trans**2) * rng.standard_normal(n)
        s[:, 2] = s[:, 2] + eps * u3
    return s


def numpy_floor(n, steps, rng):
    """The baseline's draws and trig alone: 5 normals, 2 cos and 2 sin per robot-step."""
    th = rng.uniform(0, 1e4, n)
    for _ in range(steps):
        for _ in range(5):
            rng.standard_normal(n)
        for _ in range(2):
            np.cos(th)
            np.sin(th)


def scene(n):
    """ROBOTICS -> ILLINOIS if the formations are importable, else random points."""
    try:
        try:
            from assembly_sim.goals.formations import word
        except ImportError:
            from assembly_sim.formations import word  # the layout before the restructure
        start = word("ROBOTICS", n, (200.0, 120.0), 400.0)
        goal = word("ILLINOIS", n, (200.0, 120.0), 400.0)
    except Exception:  # noqa: BLE001 - any failure: the cost does not depend on the shape
        rng = np.random.default_rng(0)
        start, goal = rng.uniform(0, 400, (n, 2)), rng.uniform(0, 400, (n, 2))
    return start[:, 0], start[:, 1], np.zeros(n), np.linspace(0.5, 1.5, n), goal[:, 0], goal[:, 1]


def best_of(fn, reps):
    best = math.inf
    for _ in range(reps):
        began = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - began)
    return best


def marginal(fn, short, long, reps=3):
    """(time(long) - time(short)) / (long - short): the cost of one more step."""
    return (best_of(lambda: fn(long), reps) - best_of(lambda: fn(short), reps)) / (long - short)


#: what --json prints: case -> baseline, fast, unit, ratio
RESULTS: dict = {}


def row(label, base, fast, unit, key=None):
    print(f"  {label:<44}{base:>12.3f}{fast:>12.3f}  {unit:<14}{base / fast:>7.1f}x")
    RESULTS[key or label] = {"baseline": base, "fast": fast, "unit": unit,
                             "ratio": base / fast}


def run_fast(fast, sc, steps, every=5, **kw):
    x, y, th, eps, gx, gy = sc
    return fast.run_steps(x, y, th, eps, eps, gx, gy, steps, saturation=SATURATION,
                          alphas=[ALPHA] * 4, seed=0, record_steps=range(0, steps + 1, every),
                          **kw)


def case_small(fast, steps):
    sc = scene(120)
    rng = np.random.default_rng(0)
    base = marginal(lambda s: baseline(*sc, s, [ALPHA] * 4, rng), steps // 10, steps)
    run_fast(fast, sc, 10, threads=1)
    quick = marginal(lambda s: run_fast(fast, sc, s, threads=1), steps, 11 * steps)
    row("120 robots: marginal time per control step", base * 1e6, quick * 1e6, "us", "small")


def case_big(fast, n):
    import numba

    sc = scene(n)
    rng = np.random.default_rng(0)
    base = marginal(lambda s: baseline(*sc, s, [ALPHA] * 4, rng), 1, 4, reps=2) / n
    run_fast(fast, sc, 1, every=1, threads=1)
    one = marginal(lambda s: run_fast(fast, sc, s, every=1, threads=1), 2, 12, reps=5) / n
    row(f"{n:,} robots: per robot-step, 1 thread", base * 1e9, one * 1e9, "ns", "big_1")
    threads = numba.config.NUMBA_NUM_THREADS
    if threads > 1:
        run_fast(fast, sc, 1, every=1, threads=threads)
        many = marginal(lambda s: run_fast(fast, sc, s, every=1, threads=threads), 2, 12,
                        reps=5) / n
        row(f"{n:,} robots: per robot-step, {threads} threads", base * 1e9, many * 1e9, "ns",
            "big_threads")
    m = min(n, 65_536)
    floor = importlib.import_module(fast.__name__ + ".floor")
    theta, eps = np.random.default_rng(1).uniform(0, 1e4, m), np.linspace(0.5, 1.5, m) * 1e-3
    floor.floor_draws(256, 1, np.uint64(1))
    floor.floor_trig(theta[:256], eps[:256], 1)
    draws = marginal(lambda s: floor.floor_draws(m, s, np.uint64(1)), 5, 45) / m
    trig = marginal(lambda s: floor.floor_trig(theta, eps, s), 5, 45) / m
    npf = marginal(lambda s: numpy_floor(m, s, rng), 2, 12) / m
    RESULTS["floor"] = {"draws_ns": draws * 1e9, "sincos_ns": trig * 1e9,
                        "total_ns": (draws + trig) * 1e9, "numpy_ns": npf * 1e9}
    print(f"  floor, 1 thread: fast path's 5 normals {draws * 1e9:.2f} ns + 2 float64 sincos "
          f"{trig * 1e9:.2f} ns = {(draws + trig) * 1e9:.2f} ns per robot-step "
          f"(numpy's: {npf * 1e9:.1f} ns)")


def scaling_row(fast, floor, n, threads):
    """(baseline, fast 1 thread, fast all threads, floor) seconds per control step at n."""
    sc = scene(n)
    rng = np.random.default_rng(0)
    long = max(4, 2_000_000 // n)
    base = marginal(lambda s: baseline(*sc, s, [ALPHA] * 4, rng), long // 4, long, reps=2)
    every = max(1, long // 2000)
    one = marginal(lambda s: run_fast(fast, sc, s, every=every, threads=1), long, 5 * long)
    many = marginal(lambda s: run_fast(fast, sc, s, every=every, threads=threads, wide_min=1),
                    long, 5 * long)
    theta, eps = rng.uniform(0, 1e4, n), np.linspace(0.5, 1.5, n) * 1e-3
    floor_step = (marginal(lambda s: floor.floor_draws(n, s, np.uint64(1)), long, 5 * long)
                  + marginal(lambda s: floor.floor_trig(theta, eps, s), long, 5 * long))
    return base, one, many, floor_step


SIZES = (100, 1_000, 10_000, 100_000, 1_000_000)


def case_scaling(fast, png=None):
    """Time per control step against n: baseline, fast (1 and all threads), the floor."""
    import numba

    floor = importlib.import_module(fast.__name__ + ".floor")
    threads = numba.config.NUMBA_NUM_THREADS
    print(f"  {'n':>9}{'baseline':>12}{'fast 1 thr':>12}{f'fast {threads} thr':>12}"
          f"{'floor':>12}   (us per control step; floor: draws + trig, 1 thread)")
    rows = []
    for n in SIZES:
        times = scaling_row(fast, floor, n, threads)
        rows.append(times)
        print(f"  {n:>9,}" + "".join(f"{t * 1e6:>12.2f}" for t in times))
    if png:
        plot_scaling(np.array(rows), threads, png)
        print(f"  wrote {png}")


def plot_scaling(rows, threads, png):
    """Log-log time per control step against n, with the floor, into ``png``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.2), dpi=110, layout="constrained")
    ax = fig.add_subplot()
    n = np.array(SIZES)
    styles = (("baseline: plain numpy ApplyControlLaw", "C3", "o-"),
              ("fast path, 1 thread", "C0", "s-"),
              (f"fast path, {threads} threads", "C2", "^-"),
              ("floor: the fast path's draws + trig alone", "0.4", "--"))
    for column, (label, color, style) in enumerate(styles):
        ax.loglog(n, rows[:, column] * 1e6, style, color=color, label=label, ms=4)
    ax.set_xlabel("robots n")
    ax.set_ylabel("time per control step [us]")
    ax.set_title(f"kinematic engine, noisy (alphas {ALPHA:g}), marginal time per step",
                 fontsize=10)
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(png)


def case_batch(fast, runs, steps):
    sc = scene(120)
    x, y, th, eps, gx, gy = sc
    levels = [0.0, 1e-4, 1e-3, 3e-3, 1e-2]
    alphas = [[levels[r % len(levels)]] * 4 for r in range(runs)]
    began = time.perf_counter()
    for r in range(runs):
        baseline(*sc, steps, alphas[r], np.random.default_rng(r))
    base = time.perf_counter() - began
    b = (runs, 120)
    args = (np.broadcast_to(x, b), np.broadcast_to(y, b), np.broadcast_to(th, b), eps, eps,
            gx, gy)
    kw = dict(saturation=SATURATION, alphas=alphas, seed=list(range(runs)))
    fast.run_steps(*args, 2, **kw)
    began = time.perf_counter()
    fast.run_steps(*args, steps, record_steps=range(0, steps + 1, 5), **kw)
    quick = time.perf_counter() - began
    row(f"{runs} runs x 120 robots x {steps} steps: total", base, quick, "s", "batch")


CHILD = r"""
import sys, time
began = time.perf_counter()
import numpy as np
sys.path[:0] = sys.argv[1:2]
from bench_kinematic_fast import fast_module, run_fast, scene
fast = fast_module()
t = {"import": time.perf_counter() - began}
small, wide = scene(120), scene(40000)
b = (2, 120)
x, y, th, eps, gx, gy = small
rows = (np.broadcast_to(x, b), np.broadcast_to(y, b), np.broadcast_to(th, b), eps, eps, gx, gy)
calls = {
    "one": lambda: run_fast(fast, small, 2, threads=1),
    "wide": lambda: run_fast(fast, wide, 2, threads=2),
    "batch": lambda: fast.run_steps(*rows, 2, alphas=[1e-3] * 4, seed=[0, 1]),
}
for label, call in calls.items():
    began = time.perf_counter()
    call()
    t[label] = time.perf_counter() - began
print(" ".join(f"{k}={v:.2f}s" for k, v in t.items()))
"""

BIG_CHILD = r"""
import sys, time
began = time.perf_counter()
import numpy as np
sys.path[:0] = sys.argv[1:2]
from bench_kinematic_fast import fast_module, run_fast, scene

def peak():
    # VmHWM, not ru_maxrss: ru_maxrss survives exec, so it would include the parent's peak
    with open("/proc/self/status") as status:
        line = next(s for s in status if s.startswith("VmHWM"))
    return int(line.split()[1]) / 1024

fast = fast_module()
run_fast(fast, scene(10), 1)
runtime = peak()
sc = [np.ascontiguousarray(a) for a in scene(1_000_000)]
before = peak()
r = run_fast(fast, sc, 10, every=1, inplace=True)
print(f"{time.perf_counter() - began:.2f} s; peak RSS {peak():.0f} MB (numpy + numba "
      f"runtime {runtime:.0f} MB, then the scene's arrays {before:.0f} MB)")
"""


def child(code, env):
    here = os.path.dirname(os.path.abspath(__file__))
    out = subprocess.run([sys.executable, "-c", code, here], env=env, capture_output=True,
                         text=True, check=True)
    return out.stdout.strip()


def case_jit():
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        print(f"  cold (compiling into an empty cache): {child(CHILD, env)}")
        print(f"  warm (loading the on-disk cache):     {child(CHILD, env)}")
        big = child(BIG_CHILD, env)
        print(f"  whole process, 10^6 robots x 10 steps (warm cache): {big}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000, help="steps for the 120-robot case")
    ap.add_argument("--big", type=int, default=1_000_000, help="robots in the large case")
    ap.add_argument("--runs", type=int, default=50, help="runs in the batch case")
    ap.add_argument("--batch-steps", type=int, default=10_000)
    ap.add_argument("--skip-jit", action="store_true", help="no cold/warm/RSS subprocesses")
    ap.add_argument("--scaling", action="store_true", help="also time per step vs n (~1 min)")
    ap.add_argument("--png", default=None, help="with --scaling: draw it into this PNG")
    ap.add_argument("--json", action="store_true", help="also print the results as JSON, last")
    args = ap.parse_args()
    import numba

    fast = fast_module()
    print(f"fast path: {fast.__name__}; numba {numba.__version__}, "
          f"{numba.config.NUMBA_NUM_THREADS} threads, noise alphas {ALPHA:g}")
    print(f"  {'case':<44}{'baseline':>12}{'fast':>12}  {'unit':<14}{'ratio':>8}")
    case_small(fast, args.steps)
    case_big(fast, args.big)
    case_batch(fast, args.runs, args.batch_steps)
    try:
        print(f"  (threading layer: {numba.threading_layer()})")
    except ValueError:  # no parallel region ran (one thread)
        pass
    if args.scaling:
        case_scaling(fast, args.png)
    if not args.skip_jit:
        case_jit()
    if args.json:
        import json

        print(json.dumps(RESULTS))


if __name__ == "__main__":
    main()
