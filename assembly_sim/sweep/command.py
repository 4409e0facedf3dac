"""``assembly-sim sweep``: the command line of the sweep package.

``add_sweep_command(subparsers)`` registers it on the main CLI; ``python -m
assembly_sim.sweep ...`` runs the same command on its own. Exit codes: 0 every row ran,
2 bad input (one line), 3 a run failed or the executor broke, 130 / 143 interrupted by
SIGINT / SIGTERM.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .. import ScenarioError

__all__ = ["add_sweep_command", "cmd_sweep", "main"]

SYNOPSIS = """\
Run SCENARIO once per grid point and seed; write DIR/results.csv (one row per run)
and DIR/sweep.json (aggregates per grid point). Values are split at commas outside
brackets and typed like --set; ranges: linspace(a,b,n), logspace(a,b,n) (10^a..10^b),
range(a,b,step). KEY1,KEY2=... moves several keys together. Row i's run is
`assembly-sim run SCENARIO --seed S --set K=V ...` with its values."""


def _add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", nargs="?", metavar="SCENARIO",
                   help="scenario file or bundled name (default: the --sweep file's)")
    p.add_argument("--sweep", metavar="FILE|NAME",
                   help="a sweep file, or a bundled sweep's name (fig3_6; see "
                        "scenarios/sweeps/): scenario, [set], [grid], seeds")
    p.add_argument("--grid", action="append", metavar="KEY=V1,V2,...",
                   help="one grid axis, e.g. noise.alpha1=logspace(-4,0,5); repeatable")
    p.add_argument("--seeds", metavar="N|A-B",
                   help="seeds 0..N-1, or A..B (default: the scenario's own seed)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="a fixed override for every run, as in `run --set`")
    p.add_argument("--out", required=True, metavar="DIR", help="where the results go")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="local worker processes (default: one per CPU; 1 = this process)")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                       help="run on this Dask distributed cluster (pip install '.[dask]')")
    p.add_argument("--resume", action="store_true",
                   help="run only the rows DIR does not have yet (alone: DIR's own sweep)")
    p.add_argument("--keep-runs", action="store_true",
                   help="also write each run's summary.json and history.npz to DIR/runs/")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary line")


def add_sweep_command(subparsers: Any) -> None:
    """Register ``sweep`` on the CLI's subparsers."""
    p = subparsers.add_parser(
        "sweep", help="run a scenario over a grid of values and seeds (local or Dask)",
        description=SYNOPSIS, formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_arguments(p)
    p.set_defaults(func=cmd_sweep)


def _sweep_from_args(args: argparse.Namespace):
    from .results import read_sweep_json
    from .spec import Sweep, build_sweep

    if args.resume and not args.scenario and not args.sweep:
        if args.grid or args.set or args.seeds:
            raise ScenarioError("--resume without SCENARIO or --sweep reruns DIR's own sweep; "
                                "--grid, --set and --seeds need a SCENARIO or --sweep")
        data = read_sweep_json(Path(args.out))
        if data is None:
            raise ScenarioError(f"--resume: {args.out} has no sweep.json; give the SCENARIO "
                                "or --sweep to start one")
        return Sweep.from_definition(data["definition"]), False
    return build_sweep(args.scenario, args.grid or (), args.seeds, args.set or (), args.sweep)


def cmd_sweep(args: argparse.Namespace) -> int:
    """Run the sweep the arguments describe; the exit code says whether every row ran."""
    from .driver import run_sweep
    from .execute import SweepAborted, make_executor
    from .results import read_rows

    sweep, file_keeps = _sweep_from_args(args)
    executor = make_executor(args.workers, args.scheduler)
    total = len(sweep.points()) * len(sweep.seeds)
    try:
        report = run_sweep(sweep, args.out, executor, resume=args.resume,
                           keep_runs=args.keep_runs or file_keeps, progress=not args.quiet)
    except KeyboardInterrupt as err:
        kept = len(read_rows(Path(args.out)))
        print(f"assembly-sim: sweep interrupted; {kept} of {total} rows kept in {args.out}; "
              "--resume runs the rest", file=sys.stderr)
        # 130 for SIGINT (Ctrl-C), 143 for SIGTERM (the CLI raises it with its number)
        return 128 + getattr(err, "signum", 2)
    except SweepAborted as err:
        print(f"assembly-sim: error: {err}", file=sys.stderr)
        return 3
    if not args.quiet:
        print(f"sweep {sweep.scenario}: {_count(report.ran, 'run')} in "
              f"{report.wall_seconds:.1f} s ({report.finished} of {_count(report.total, 'row')},"
              f" {report.failed} failed); wrote "
              f"{report.out}/results.csv and sweep.json")
    if report.failed:
        rows = read_rows(report.out)
        first = min(i for i, r in rows.items() if r["status"] != "ok")
        print(f"assembly-sim: {_count(report.failed, 'run')} failed, e.g. row {first}: "
              f"{rows[first]['reason']}", file=sys.stderr)
        return 3
    return 0


def _count(n: int, noun: str) -> str:
    """``1 run``, ``2 runs``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m assembly_sim.sweep``: the sweep command without the rest of the CLI."""
    parser = argparse.ArgumentParser(prog="assembly-sim sweep", description=SYNOPSIS,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return cmd_sweep(args)
    except ScenarioError as err:
        print(f"assembly-sim: error: {err}", file=sys.stderr)
        return 2
