"""Robustness of the hexagon assembly: the hand-written open-loop plan against the same
demo executed closed-loop (issue 13), success rates over seeds at several impulse noises.

Both plans are run as sweeps (``assembly_sim.sweep``: the same seeds at every noise
level, each row an ``assembly-sim run`` of its own) on one executor, in one invocation:

- ``assembly_hexagon``: the thesis' four-phase plan, open loop, with
  ``control.saturation = 20`` (as the bundled ``hexagon_noise`` sweep: the physics check
  refuses noise >= 0.15 with the demo's infinite saturation; no hexagon translation
  reaches 20);
- ``assembly_hexagon_planned``: the demo's start and hexagon, goals anchored to the
  diamonds, re-planned by the supervisor.

A run succeeds when its ``assembly.success`` is true: the same targets and tolerances in
both scenarios (the hexagon formed: corner spread <= 0.3, orientation error <= 3 deg;
and placed: meeting point within 2 of (2.49, 49.93), rotation within 10 deg of 28.5).
Prints one Markdown table (successes, rate with its 95 % Wilson interval, the
closed loop's mean re-plans, wall time per run); ``--out DIR`` keeps both sweeps' folders
(results.csv, sweep.json).

Usage::

    python tools/bench_assembly_robustness.py [--seeds 30] [--levels 0.1,0.2,0.3]
        [--workers 2] [--out DIR]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from assembly_sim.sweep import build_sweep, make_executor, run_sweep
from assembly_sim.sweep.results import read_sweep_json

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _sweeps import level_key, noise_levels, success  # noqa: E402

PLANS = (
    ("hand-written, open loop", "assembly_hexagon", ["control.saturation=20.0"]),
    ("closed loop (supervisor)", "assembly_hexagon_planned", []),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30, help="seeds per noise level (0..N-1)")
    parser.add_argument("--levels", default="0.1,0.2,0.3",
                        help="physics.impulse_noise values, comma separated")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, help="keep the sweeps' folders here")
    parser.add_argument("--json", action="store_true", help="also print the table as JSON, last")
    args = parser.parse_args()
    table: dict[str, dict[str, dict[str, float]]] = {}
    levels = [float(v) for v in args.levels.split(",")]
    executor = make_executor(workers=args.workers)
    #: plan label -> its sweep's points by level_key (sweep.json's aggregates)
    points: dict[str, dict[str, dict]] = {}
    walls: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as scratch:
        root = args.out or Path(scratch)
        try:
            for label, scenario, sets in PLANS:
                sweep, _ = build_sweep(scenario, grid=[f"physics.impulse_noise={args.levels}"],
                                       seeds=f"0-{args.seeds - 1}", sets=sets)
                began = time.perf_counter()
                report = run_sweep(sweep, root / scenario, executor)
                walls[label] = time.perf_counter() - began
                if report.failed:
                    raise SystemExit(f"{scenario}: {report.failed} rows failed; see "
                                     f"{root / scenario}/results.csv")
                data = read_sweep_json(root / scenario)
                if data is None:
                    raise SystemExit(f"{scenario}: no sweep.json in {root / scenario}")
                points[label] = noise_levels(data)
        finally:
            executor.close()
    print(f"hexagon assembly, {args.seeds} seeds per level, {args.workers} workers\n")
    print("| plan | impulse noise | assembled | rate | 95 % Wilson | mean re-plans |")
    print("| --- | --- | --- | --- | --- | --- |")
    for label, _, _ in PLANS:
        for level in levels:
            point = points[label][level_key(level)]
            rate = success(point)
            replans = point["metrics"].get("supervisor.replans", {}).get("mean")
            mean = "-" if replans is None else f"{replans:.1f}"
            print(f"| {label} | {level:g} | {rate['successes']} of {rate['runs']} | "
                  f"{rate['rate']:.0%} | {rate['low']:.2f} .. {rate['high']:.2f} | {mean} |")
            key = "closed" if "closed" in label else "open"
            table.setdefault(key, {})[level_key(level)] = {
                "assembled": rate["successes"], "runs": rate["runs"], "rate": rate["rate"],
                "low": rate["low"], "high": rate["high"],
                "replans": 0.0 if replans is None else replans}
    runs = args.seeds * len(levels)
    print()
    for label, wall in walls.items():
        print(f"{label}: {runs} runs in {wall:.0f} s ({wall * args.workers / runs:.2f} s per "
              "run and worker)")
    if args.json:
        import json

        print(json.dumps(table))


if __name__ == "__main__":
    main()
