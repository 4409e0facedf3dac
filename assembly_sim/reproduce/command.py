"""``assembly-sim reproduce``: run the thesis' experiments, draw its figures, check its claims.

:mod:`.experiments` lists the runs (bundled scenarios plus typed overrides) and runs them,
:mod:`.claims` turns the results into one row per thesis claim, :mod:`.plots` (the only
matplotlib user here) draws one PNG per figure, and :func:`reproduce` writes ``report.md``
and ``report.json``.

Sizes: the default uses the thesis' sizes (n = 1000 / 2000 robots to t = 1e5 in
continuous time, 10 000 / 20 000 discrete steps); ``quick`` shrinks them for a look in
seconds, and its claims are then checked on the small runs.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

from ..config.schema import ScenarioError
from .claims import claims
from .experiments import Sizes, experiments, run_experiments

__all__ = ["reproduce"]

def _markdown(rows: list[dict[str, Any]], meta: dict[str, Any]) -> str:
    mark = {True: "yes", False: "**no**", None: "**failed** (run did not finish)"}
    failed = meta["failed_runs"]
    lines = [
        "# Reproduction of the thesis' kinematic figures",
        "",
        f"Mode: {'quick (reduced sizes)' if meta['quick'] else 'full thesis sizes'}; "
        f"{meta['runs']} runs in {meta['wall_seconds']:.1f} s with {meta['jobs']} process(es); "
        + (f"**{len(failed)} of {meta['runs']} runs failed** (listed below)." if failed
           else "no run failed."),
        "Error = mean squared robot-to-goal distance for discrete runs (what the thesis' "
        "MATLAB plots), mean distance for continuous runs; V = eq. 2.11. 'tail' = median "
        "over the last 10 % of the samples. Order-of-magnitude claims count as reproduced "
        "within 3 decades.",
        "",
        "| figure | thesis claim | measured | reproduced |",
        "| --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(f"| {r['figure']} | {r['claim']} | {r['measured']} | "
                     f"{mark[r['reproduced']]} |")
    agree = sum(r["reproduced"] is True for r in rows)
    lines += ["", f"{agree} of {len(rows)} claims reproduced.", ""]
    if failed:
        lines += ["Runs that failed (their claims are marked failed):", ""]
        lines += [f"- `{key}`: {why}" for key, why in meta["failed_runs"].items()]
    lines += ["",
              "Figures: " + ", ".join(f"[{f}]({f})" for f in meta["figures"]), ""]
    return "\n".join(lines)


def _nulls_for_non_finite(value: Any) -> Any:
    """``value`` with infinite / NaN numbers as ``None`` (JSON null).

    A claim's numbers use infinity for "never reached" (the error never fell that far);
    strict JSON has no infinity, so the report says null: not reached, or not measured.
    """
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _nulls_for_non_finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_nulls_for_non_finite(v) for v in value]
    return value


def reproduce(
    out: str | Path, *, quick: bool = False, jobs: int | None = None,
    figures: bool = True, progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run everything, write ``out``/report.md, report.json and fig*.png; return the report.

    ``out`` is checked before any run and created only at the end; the figures and both
    reports appear together or (after an error or an interrupt) not at all.
    """
    from ..storage import Outputs, check_out_dir, dumps_strict

    out = check_out_dir(out)
    began = time.perf_counter()
    jobs = jobs if jobs is not None else min(4, os.cpu_count() or 1)
    sizes = Sizes.pick(quick)
    exps = experiments(sizes)
    results, failed = run_experiments(exps, jobs, progress)
    rows = claims(results, sizes, failed)
    with Outputs() as outputs:
        drawn: list[str] = []
        if figures:
            from .plots import draw_all

            scratch = outputs.scratch(out)
            drawn = draw_all(results, sizes, scratch)
            for name in drawn:
                outputs.adopt(scratch / name, out / name)
        meta = {"quick": quick, "jobs": jobs, "runs": len(exps), "figures": drawn,
                "failed_runs": failed, "wall_seconds": round(time.perf_counter() - began, 1)}
        report = {
            **meta,
            "sizes": asdict(sizes),
            "claims": _nulls_for_non_finite(rows),
            "runs_detail": {
                e.key: {"scenario": e.name, "overrides": dict(e.overrides),
                        "wall_seconds": results[e.key].summary["wall_seconds"]}
                for e in exps if e.key in results
            },
        }
        outputs.write_text(out / "report.json", dumps_strict(report, "report.json", indent=1)
                           + "\n")
        outputs.write_text(out / "report.md", _markdown(rows, meta))
    return report


def cmd_reproduce(args: Any) -> int:
    """``assembly-sim reproduce --out DIR [--quick] [--jobs N]``."""
    import sys

    if args.jobs is not None and args.jobs < 1:
        raise ScenarioError(f"--jobs {args.jobs}: expected a whole number >= 1")

    def say(key: str) -> None:
        if not args.quiet:
            print(f"  done {key}", file=sys.stderr, flush=True)

    report = reproduce(args.out, quick=args.quick, jobs=args.jobs, progress=say)
    agree = sum(r["reproduced"] is True for r in report["claims"])
    failed = report["failed_runs"]
    if not args.quiet:
        print(f"reproduce: {agree} of {len(report['claims'])} claims reproduced, "
              f"{len(report['figures'])} figures, {report['wall_seconds']:.1f} s; "
              f"wrote {args.out}/report.md")
    if failed:
        key, why = next(iter(failed.items()))
        print(f"reproduce: {len(failed)} of {report['runs']} runs failed; first: {key}: {why}",
              file=sys.stderr)
        return 3
    return 0


def add_reproduce_command(sub: Any) -> None:
    """Register the ``reproduce`` subcommand on the CLI's subparsers."""
    p = sub.add_parser("reproduce", help="run the thesis' experiments; write figures and a "
                       "claim-by-claim report")
    p.add_argument("--out", required=True, metavar="DIR", help="where report.md and PNGs go")
    p.add_argument("--quick", action="store_true", help="reduced sizes (seconds, not minutes)")
    p.add_argument("--jobs", type=int, metavar="N",
                   help="parallel processes (default: up to 4, one per CPU)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_reproduce)
