"""A noise sweep from Python: identical robots under rotational noise (thesis Fig. 3.8).

Run:  python examples/sweep_noise.py [--out DIR]

``build_sweep`` takes what ``assembly-sim sweep`` takes (a scenario, ``--grid`` axes,
``--seeds``, ``--set`` overrides); ``run_sweep`` runs its rows on an executor (this
process, local worker processes, or a Dask cluster with ``make_executor(scheduler=
"tcp://HOST:PORT")``) and writes results.csv and sweep.json. Every grid point sees the
same seeds (common random numbers), and each row is one ``assembly-sim run`` command.
Without ``--out`` the sweep goes to a temporary folder and only the table is printed.
"""

from __future__ import annotations

import csv
import json
import tempfile
from pathlib import Path

from _size import SMALL, out_dir, size

from assembly_sim.sweep import build_sweep, make_executor, plot_sweep, run_sweep
from assembly_sim.sweep.results import wilson

#: a run "converged" if its final mean distance to the goals is below this [length]
CONVERGED = 5.0


def main() -> None:
    out = out_dir(__doc__.splitlines()[0])
    sweep, _ = build_sweep(
        "thesis/identical_robots",
        grid=["noise.alpha1=0,0.01,0.1,1"],
        seeds=f"0-{size(9, 1)}",
        sets=[f"steps={size(10000, 300)}", f"robots.count={size(120, 30)}",
              "noise.alpha2=0.01", "noise.alpha3=0.01", "noise.alpha4=0.01"],
    )
    rows = sweep.rows()
    print(f"{len(sweep.points())} noise levels x {len(sweep.seeds)} seeds = {len(rows)} runs")
    print("row 0 again, alone:", sweep.command_for(rows[0]))
    with tempfile.TemporaryDirectory() as scratch:
        folder = out / "sweep" if out is not None else Path(scratch) / "sweep"
        executor = make_executor(workers=1 if SMALL else None)  # None: one per CPU
        report = run_sweep(sweep, folder, executor, keep_runs=out is not None)
        print(f"{report.ran} runs in {report.wall_seconds:.1f} s, {report.failed} failed")
        summary = json.loads((folder / "sweep.json").read_text())
        with open(folder / "results.csv", newline="") as fh:
            table = list(csv.DictReader(fh))
        print(f"{'alpha1':>8} {'median':>9} {'quartiles':>21}  converged (95 % Wilson)")
        for point in summary["points"]:
            alpha1 = point["point"]["noise.alpha1"]
            m = point["metrics"]["final_error"]
            mine = [float(r["final_error"]) for r in table
                    if float(r["noise.alpha1"]) == alpha1 and r["status"] == "ok"]
            hits = sum(e < CONVERGED for e in mine)
            low, high = wilson(hits, len(mine))
            print(f"{alpha1:>8g} {m['median']:>9.3g} {m['q1']:>10.3g} .. {m['q3']:<9.3g}"
                  f"  {hits}/{len(mine)} [{low:.2f}, {high:.2f}]")
        if out is not None:
            path = plot_sweep(folder, out / "sweep_noise.png")
            print(f"wrote {folder}/results.csv, sweep.json, runs/ and {path}")


if __name__ == "__main__":
    main()
