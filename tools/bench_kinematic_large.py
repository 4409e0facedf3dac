"""Benchmark a large kinematic run as a user starts it (issue 10, targets 5 and 6).

Target 6: the whole ``assembly-sim run`` process for 10^6 robots x 10 noisy control steps
(all alphas 1e-3, ``--out`` written) takes no longer than the plain numpy baseline's 10
steps alone (``bench_kinematic_fast.baseline``, timed in this run). Target 5: that
process' peak RSS stays below 400 MB.

How it is timed, so that a noisy neighbour on a shared machine hits both sides alike:

* the two sides alternate, ``--repeats`` pairs (default 7), and the order inside a pair
  flips every time (baseline first, then process first), so neither side always runs
  right after the other's memory traffic;
* every run is printed, and the verdict is on the **median** of the pairs' ratios (the
  median of each side and the best are printed too), not on the best run alone;
* each process is fresh. Before the timed pairs, one process runs with an empty numba
  cache (``NUMBA_CACHE_DIR`` set to a new folder: **cold**, the JIT compiles as on a fresh
  install) and one with the package's own cache (the **warm-up**: it fills that cache if
  it was empty). The targets hold warm, per the issue; cold is printed apart.

Each process also reports where its time goes (``phases``, medians over the warm runs):
interpreter start-up, imports and scenario load, the start formation (word sampling for
10^6 points), ``run_steps`` (the first call loads numba and its on-disk cache, then runs
the kernel), the rest of ``run`` (the trace and summary), ``write_result``
(``summary.json`` and ``history.npz``) and interpreter exit. Peak RSS is the process' own
VmHWM, read at exit (``ru_maxrss`` of a child also counts what it inherited from this
large parent).

Usage::

    python tools/bench_kinematic_large.py [--robots 1000000] [--steps 10] [--repeats 7]
        [--no-cold] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_kinematic_fast import ALPHA, baseline, scene  # noqa: E402

#: Runs ``python -m assembly_sim ARGS`` in this process with a clock around its phases,
#: and prints the phases and its VmHWM at exit (as JSON on the last line of stderr).
WRAPPER = r"""
import time
T = {"t0": time.time()}
import atexit, functools, json, runpy, sys

def timed(module, name, key):
    fn = getattr(module, name)
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        began = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            T[key] = T.get(key, 0.0) + time.perf_counter() - began
            T.setdefault(key + "_at", time.time() - (time.perf_counter() - began))
    setattr(module, name, wrapper)

import assembly_sim.kinematic.fast.runner as runner
import assembly_sim.runtime.loop as loop
import assembly_sim.storage as storage
timed(runner, "start_arrays", "start")
timed(runner, "run_steps", "run_steps")
timed(loop, "run", "run")
timed(storage, "write_result", "write")

def peak():
    with open("/proc/self/status") as status:
        line = next(s for s in status if s.startswith("VmHWM"))
    T["vmhwm_kb"] = int(line.split()[1])
    T["atexit"] = time.time()
    sys.stderr.write("\nBENCH_PHASES " + json.dumps(T) + "\n")
    sys.stderr.flush()

atexit.register(peak)
sys.argv = ["assembly-sim", *sys.argv[1:]]
runpy.run_module("assembly_sim", run_name="__main__")
"""

#: phase name -> what it is, in the order of a run
PHASES = {
    "startup": "interpreter start-up (to the first line)",
    "imports": "imports, scenario load (to run())",
    "start": "start formation (word sampling, headings, eps)",
    "run_steps": "run_steps: numba + cache load + kernel",
    "run_rest": "rest of run(): trace, summary",
    "write": "write_result: summary.json + history.npz",
    "exit": "after write_result to exit (incl. teardown)",
}


def cli_args(robots: int, steps: int, out: Path) -> list[str]:
    sets = [f"robots.count={robots}", f"steps={steps}"]
    sets += [f"noise.alpha{i}={ALPHA}" for i in range(1, 5)]
    return ["run", "thesis/robotics_to_illinois", *(f"--set={s}" for s in sets),
            "--out", str(out), "--quiet"]


def whole_process(robots: int, steps: int, folder: Path,
                  cache_dir: Path | None = None) -> dict[str, Any]:
    """One fresh ``assembly-sim run --out`` process: its wall time, phases and peak RSS."""
    out = folder / f"run{time.monotonic_ns()}"
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = str(cache_dir)
    launched = time.time()
    began = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", WRAPPER, *cli_args(robots, steps, out)],
                          capture_output=True, text=True, check=False, env=env)
    wall = time.perf_counter() - began
    ended = time.time()
    if proc.returncode != 0:
        raise SystemExit(f"assembly-sim run failed ({proc.returncode}): {proc.stderr[-2000:]}")
    t = json.loads(proc.stderr.rsplit("BENCH_PHASES", 1)[1].strip().splitlines()[0])
    summary = json.loads((out / "summary.json").read_text())
    sizes = {name: (out / name).stat().st_size for name in ("summary.json", "history.npz")}
    for name in sizes:
        (out / name).unlink()
    out.rmdir()
    write_end = t["write_at"] + t["write"]
    phases = {
        "startup": t["t0"] - launched,
        "imports": t["run_at"] - t["t0"],
        "start": t["start"],
        "run_steps": t["run_steps"],
        "run_rest": t["run"] - t["start"] - t["run_steps"],
        "write": t["write"],
        "exit": ended - write_end,
    }
    return {"wall_s": wall, "peak_rss_mb": t["vmhwm_kb"] / 1024,
            "run_s": float(summary["wall_seconds"]), "phases": phases,
            "summary_kib": sizes["summary.json"] / 1024,
            "history_mib": sizes["history.npz"] / 2**20}


def timed_baseline(sc: tuple, steps: int, seed: int) -> float:
    began = time.perf_counter()
    baseline(*sc, steps, [ALPHA] * 4, np.random.default_rng(seed))
    return time.perf_counter() - began


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=1_000_000)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=7,
                    help="timed pairs (baseline, process), order alternating (7)")
    ap.add_argument("--no-cold", action="store_true",
                    help="skip the process with an empty numba cache (it compiles ~10 s)")
    ap.add_argument("--json", action="store_true", help="also print the results as JSON, last")
    args = ap.parse_args()
    n, steps = args.robots, args.steps

    sc = scene(n)
    baseline(*sc, 1, [ALPHA] * 4, np.random.default_rng(0))  # warm numpy and the pages
    base: list[float] = []
    runs: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        cold = None
        if not args.no_cold:
            cold = whole_process(n, steps, folder, cache_dir=folder / "numba-cold")
        warmup = whole_process(n, steps, folder)
        for rep in range(args.repeats):
            if rep % 2 == 0:
                base.append(timed_baseline(sc, steps, rep))
                runs.append(whole_process(n, steps, folder))
            else:
                runs.append(whole_process(n, steps, folder))
                base.append(timed_baseline(sc, steps, rep))
    walls = [r["wall_s"] for r in runs]
    ratios = [b / w for b, w in zip(base, walls, strict=True)]
    med = statistics.median
    peak = max(r["peak_rss_mb"] for r in runs)
    phases = {k: med(r["phases"][k] for r in runs) for k in PHASES}

    print(f"{n:,} robots x {steps} noisy steps (alphas {ALPHA:g}), {os.cpu_count()} CPUs, "
          f"{args.repeats} interleaved pairs (order alternating), load average "
          f"{os.getloadavg()[0]:.2f} at the end")
    print(f"  {'pair':>4} {'baseline s':>10} {'process s':>10} {'speed':>6} {'run() s':>8} "
          f"{'RSS MB':>7}")
    for i, (b, r, q) in enumerate(zip(base, runs, ratios, strict=True)):
        print(f"  {i:>4} {b:>10.3f} {r['wall_s']:>10.3f} {q:>5.2f}x {r['run_s']:>8.3f} "
              f"{r['peak_rss_mb']:>7.0f}")
    w = 50
    print(f"  {'median baseline, plain numpy, ' f'{steps} steps alone':<{w}}{med(base):8.3f} s"
          f"   (best {min(base):.3f})")
    print(f"  {'median whole assembly-sim run --out process':<{w}}{med(walls):8.3f} s"
          f"   (best {min(walls):.3f})")
    print(f"  {'target 6: median of the pairs speed ratios':<{w}}{med(ratios):8.2f}x  "
          f"(must be >= 1; lowest pair {min(ratios):.2f}x)")
    print(f"  {'target 5: peak RSS, highest of the processes':<{w}}{peak:8.0f} MB  "
          f"(must be < 400 MB)")
    if cold is not None:
        print(f"  {'cold process (empty numba cache: JIT compiles)':<{w}}{cold['wall_s']:8.2f} s")
    print(f"  {'warm-up process (the package cache)':<{w}}{warmup['wall_s']:8.2f} s")
    print(f"  summary.json {runs[0]['summary_kib']:.1f} KiB, "
          f"history.npz {runs[0]['history_mib']:.0f} MiB")
    print("  where a warm process spends its time (medians):")
    for key, label in PHASES.items():
        print(f"    {label:<{w - 2}}{phases[key]:8.3f} s")
    if args.json:
        print(json.dumps({
            "robots": n, "steps": steps, "pairs": args.repeats,
            "baseline_s": med(base), "process_s": med(walls),
            "speed_vs_baseline": med(ratios), "lowest_speed_vs_baseline": min(ratios),
            "baseline_runs_s": base, "process_runs_s": walls,
            "run_s": med(r["run_s"] for r in runs), "peak_rss_mb": peak,
            "cold_process_s": None if cold is None else cold["wall_s"],
            "warmup_process_s": warmup["wall_s"], "phases_s": phases,
            "summary_kib": runs[0]["summary_kib"], "history_mib": runs[0]["history_mib"]}))


if __name__ == "__main__":
    main()
