"""Throughput of a kinematic sweep, batched against unbatched, on 1 and 2 workers (issue 10/12).

The sweep: ``thesis/robotics_to_illinois`` (120 robots) at 10 noise levels x R/10 seeds,
``--steps`` control steps each, written to a temporary folder as ``assembly-sim sweep``
writes it. Unbatched, every row is its own task (still the fast path); batched, rows that
differ only in seed or noise share kernel calls. The rows are checked identical. With
``--plain N``, also N rows on the plain numpy path (``kinematic.path = "plain"``), one
worker, scaled to runs per second.

Usage::

    python tools/bench_sweep_batching.py [--runs 1000] [--steps 1000] [--plain 20]
"""

from __future__ import annotations

import argparse
import csv
import json
import tempfile
import time
from pathlib import Path

from assembly_sim.sweep import build_sweep, run_sweep
from assembly_sim.sweep.execute import InProcessExecutor, PoolExecutor
from assembly_sim.sweep.results import TIMING_COLUMNS

LEVELS = "0,1e-5,3e-5,1e-4,3e-4,0.001,0.003,0.01,0.03,0.1"


def table(out: Path) -> list[dict[str, str]]:
    with open(out / "results.csv", newline="") as fh:
        return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS}
                for r in csv.DictReader(fh)]


def timed(sweep, out: Path, executor) -> float:
    began = time.perf_counter()
    report = run_sweep(sweep, out, executor)
    wall = time.perf_counter() - began
    if report.failed or not report.complete:
        raise SystemExit(f"{out}: {report.failed} failed rows, {report.finished} finished")
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000, help="a multiple of 10")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--plain", type=int, default=20, help="rows on the plain path (0: none)")
    ap.add_argument("--json", action="store_true", help="also print the results as JSON, last")
    args = ap.parse_args()
    report: dict = {"runs": 0, "steps": args.steps, "cases": {}}
    seeds = f"0-{args.runs // 10 - 1}"
    sets = [f"steps={args.steps}", "record.error_samples=200"]
    grid = [f"noise.alpha1,noise.alpha2,noise.alpha3,noise.alpha4={LEVELS}"]
    sweep = build_sweep("thesis/robotics_to_illinois", grid, seeds, sets)[0]
    runs = len(sweep.rows())
    print(f"{runs} runs x 120 robots x {args.steps} steps (10 noise levels x {runs // 10} "
          "seeds)")
    print(f"  {'executor':<34}{'wall s':>9}{'runs/s':>10}{'vs unbatched, 1 worker':>25}")
    with tempfile.TemporaryDirectory() as tmp:
        cases = {
            "unbatched, 1 worker": InProcessExecutor(batch=False),
            "unbatched, 2 workers": PoolExecutor(2, batch=False),
            "batched, 1 worker": InProcessExecutor(),
            "batched, 2 workers": PoolExecutor(2),
        }
        walls, reference = {}, None
        for label, executor in cases.items():
            out = Path(tmp) / label.replace(" ", "").replace(",", "_")
            walls[label] = timed(sweep, out, executor)
            rows = table(out)
            reference = reference or rows
            if rows != reference:
                raise SystemExit(f"{label}: rows differ from the first case")
            base = walls["unbatched, 1 worker"]
            report["cases"][label.replace(", ", "_").replace(" ", "_")] = {
                "wall_s": walls[label], "runs_per_s": runs / walls[label],
                "vs_unbatched_1": base / walls[label]}
            print(f"  {label:<34}{walls[label]:>9.2f}{runs / walls[label]:>10.1f}"
                  f"{base / walls[label]:>24.1f}x")
        if args.plain:
            plain = build_sweep("thesis/robotics_to_illinois", grid, f"0-{args.plain // 10 - 1}",
                                [*sets, "kinematic.path=plain"])[0]
            wall = timed(plain, Path(tmp) / "plain", InProcessExecutor())
            n = len(plain.rows())
            print(f"  {f'plain numpy path, 1 worker ({n} runs)':<34}{wall:>9.2f}"
                  f"{n / wall:>10.1f}{(n / wall) / (runs / base):>24.2f}x")
            report["cases"]["plain_1_worker"] = {"wall_s": wall, "runs_per_s": n / wall,
                                                 "runs": n}
    report["runs"] = runs
    if args.json:
        print(json.dumps(report))


if __name__ == "__main__":
    main()
