"""Benchmark a large kinematic run as a user starts it (issue 10, targets 5 and 6).

Target 6: the whole ``assembly-sim run`` process for 10^6 robots x 10 noisy control steps
(all alphas 1e-3, ``--out`` written) takes no longer than the plain numpy baseline's 10
steps alone (``bench_kinematic_fast.baseline``, timed in this run). Target 5: that
process' peak RSS stays below 400 MB. Each process is fresh; the first one warms the
numba cache (its time is printed apart); baseline and processes alternate, best of each.
Peak RSS is the process' own VmHWM, read at exit (``ru_maxrss`` of a child also counts
what it inherited from this large parent).

Usage::

    python tools/bench_kinematic_large.py [--robots 1000000] [--steps 10] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_kinematic_fast import ALPHA, baseline, scene  # noqa: E402

#: Runs ``python -m assembly_sim ARGS`` in this process and prints its VmHWM at exit.
WRAPPER = r"""
import atexit, runpy, sys

def peak():
    with open("/proc/self/status") as status:
        line = next(s for s in status if s.startswith("VmHWM"))
    sys.stderr.write(f"\nVMHWM_KB {line.split()[1]}\n")

atexit.register(peak)
sys.argv = ["assembly-sim", *sys.argv[1:]]
runpy.run_module("assembly_sim", run_name="__main__")
"""


def cli_args(robots: int, steps: int, out: Path) -> list[str]:
    sets = [f"robots.count={robots}", f"steps={steps}"]
    sets += [f"noise.alpha{i}={ALPHA}" for i in range(1, 5)]
    return ["run", "thesis/robotics_to_illinois", *(f"--set={s}" for s in sets),
            "--out", str(out), "--quiet"]


def whole_process(robots: int, steps: int, folder: Path) -> tuple[float, float, float, int]:
    """(wall s, peak RSS MB, the run's own wall_seconds, summary.json bytes) of one process."""
    out = folder / f"run{time.monotonic_ns()}"
    began = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", WRAPPER, *cli_args(robots, steps, out)],
                          capture_output=True, text=True, check=False)
    wall = time.perf_counter() - began
    if proc.returncode != 0:
        raise SystemExit(f"assembly-sim run failed ({proc.returncode}): {proc.stderr[-2000:]}")
    peak_kb = int(proc.stderr.rsplit("VMHWM_KB", 1)[1].split()[0])
    summary = json.loads((out / "summary.json").read_text())
    size = (out / "summary.json").stat().st_size
    for name in ("summary.json", "history.npz"):
        (out / name).unlink()
    out.rmdir()
    return wall, peak_kb / 1024, float(summary["wall_seconds"]), size


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=1_000_000)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=3, help="warm processes (best is shown)")
    ap.add_argument("--json", action="store_true", help="also print the results as JSON, last")
    args = ap.parse_args()
    n, steps = args.robots, args.steps

    sc = scene(n)
    baseline(*sc, 1, [ALPHA] * 4, np.random.default_rng(0))
    best, runs = math.inf, []
    with tempfile.TemporaryDirectory() as tmp:
        first = whole_process(n, steps, Path(tmp))
        # interleaved, so that other load on the machine hits both alike
        for rep in range(args.repeats):
            began = time.perf_counter()
            baseline(*sc, steps, [ALPHA] * 4, np.random.default_rng(rep))
            best = min(best, time.perf_counter() - began)
            runs.append(whole_process(n, steps, Path(tmp)))
    wall, peak, inside, size = min(runs)
    print(f"{n:,} robots x {steps} noisy steps (alphas {ALPHA:g}), {os.cpu_count()} CPUs, "
          f"best of {args.repeats} each, interleaved")
    w = 50
    print(f"  {f'baseline, plain numpy, {steps} steps alone':<{w}}{best:8.2f} s")
    print(f"  {'whole assembly-sim run --out process (warm)':<{w}}{wall:8.2f} s   "
          f"{best / wall:.2f}x the baseline's speed (target 6: >= 1)")
    print(f"  {'  of which run() (summary wall_seconds)':<{w}}{inside:8.2f} s")
    print(f"  {'  first process (warms an empty numba cache)':<{w}}{first[0]:8.2f} s")
    print(f"  {'peak RSS of that process':<{w}}{peak:8.0f} MB  (target 5: < 400 MB)")
    print(f"  {'summary.json':<{w}}{size / 1024:8.1f} KiB")
    if args.json:
        print(json.dumps({"robots": n, "steps": steps, "baseline_s": best, "process_s": wall,
                          "run_s": inside, "first_process_s": first[0], "peak_rss_mb": peak,
                          "speed_vs_baseline": best / wall, "summary_kib": size / 1024}))

if __name__ == "__main__":
    main()
